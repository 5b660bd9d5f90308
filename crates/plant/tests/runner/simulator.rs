//! Tests of the simulator's integration: RK4 × 10 against the DP45 reference, the
//! period bookkeeping and the failure paths.

use fjr_plant::{
    CoulombConfig, FlexibleJointModel, Integrator, JointLimitsConfig, PerJoint, PlantEffects, PlantError, JointState, Simulator,
    SimulatorConfig,
};
use fjr_robots::generated::Quanser2dof;
use nalgebra::{SVector, Vector2};

use crate::support::{rig, rig_parameters, simulator};

/// A smooth open-loop torque, held over each period by the simulator.
fn open_loop(t: f64) -> Vector2<f64> {
    Vector2::new(0.2 + 0.6 * (2.0 * t).sin(), 0.3 * (3.0 * t).cos())
}

/// The states at every sample of `seconds` of the rig under [`open_loop`].
fn trajectory(integrator: Integrator, seconds: f64) -> Vec<JointState<2>> {
    trajectory_with(integrator, PlantEffects::default(), seconds)
}

/// [`trajectory`] with the plant effects `effects`.
fn trajectory_with(integrator: Integrator, effects: PlantEffects, seconds: f64) -> Vec<JointState<2>> {
    let config = SimulatorConfig { integrator, effects, ..Default::default() };
    let mut sim = simulator(rig(), JointState::at_rest(Vector2::new(0.1, -0.2)), &config);
    let mut out = vec![*sim.state()];
    for _ in 0..(seconds / sim.period()).round() as usize {
        sim.step(&open_loop(sim.time())).unwrap();
        out.push(*sim.state());
    }
    out
}

/// Coulomb friction on links and rotors (its tanh is steep: Fc/v_s = 50 N·m·s/rad on
/// the links) and hard stops at ±0.3 rad that [`open_loop`] drives the links into.
fn stiff_effects() -> PlantEffects {
    PlantEffects {
        coulomb: Some(CoulombConfig { link: PerJoint::All(0.05), rotor: PerJoint::All(0.02), velocity_scale: 1e-3 }),
        joint_limits: Some(JointLimitsConfig { lower: PerJoint::All(-0.3), upper: PerJoint::All(0.3), ..Default::default() }),
        ..Default::default()
    }
}

fn max_diff(a: &[JointState<2>], b: &[JointState<2>]) -> (f64, f64) {
    let diff = |x: &JointState<2>, y: &JointState<2>| {
        [x.ql - y.ql, x.qld - y.qld, x.qm - y.qm, x.qmd - y.qmd].iter().map(|v| v.amax()).fold(0.0, f64::max)
    };
    let size = a.iter().map(|x| [x.ql, x.qld, x.qm, x.qmd].iter().map(|v| v.amax()).fold(0.0, f64::max)).fold(0.0, f64::max);
    (a.iter().zip(b).map(|(x, y)| diff(x, y)).fold(0.0, f64::max), size)
}

/// Mean RK4 steps per period [`Integrator::Rk4Auto`] takes along `states`.
fn mean_auto_steps(states: &[JointState<2>], effects: &PlantEffects, h_lambda: f64) -> f64 {
    let config = SimulatorConfig { integrator: Integrator::Rk4Auto { h_lambda }, effects: effects.clone(), ..Default::default() };
    let steps: usize = states.iter().map(|x| simulator(rig(), *x, &config).auto_substeps(h_lambda).unwrap()).sum();
    steps as f64 / states.len() as f64
}

#[test]
fn rk4_auto_takes_one_step_where_the_rig_is_smooth_and_more_where_coulomb_friction_needs_them() {
    // Measured (3 s, against DP45 at rtol 1e-10; max |x|∞ ≈ 3–4):
    //   smooth:  auto (h·λ ≤ 1) 1 step/period 4.1e-10;  RK4 × 10 3.0e-13
    //   Coulomb: auto 6.0 steps/period 9.4e-8 (h·λ ≤ 0.5: 11.8, 6.9e-9);  RK4 × 1 1.4e-3, × 10 1.0e-8
    // (hard-stop impacts are not smooth: every fixed step is off by 1e-2–1e-1 there,
    // RK4 × 10 4.0e-2; see `rk4_auto_adds_steps_near_a_stop`).
    let seconds = 3.0;
    let reference = |effects: &PlantEffects| trajectory_with(Integrator::Dopri5 { rtol: 1e-10, atol: 1e-12 }, effects.clone(), seconds);
    let auto = Integrator::Rk4Auto { h_lambda: 1.0 };

    let smooth = PlantEffects::default();
    let states = trajectory_with(auto, smooth.clone(), seconds);
    let (e, size) = max_diff(&states, &reference(&smooth));
    assert!(e < 1e-9 * size, "smooth: {e:e}");
    assert_eq!(mean_auto_steps(&states, &smooth, 1.0), 1.0);

    let coulomb = PlantEffects { joint_limits: None, ..stiff_effects() };
    let dp = reference(&coulomb);
    let states = trajectory_with(auto, coulomb.clone(), seconds);
    let (e, size) = max_diff(&states, &dp);
    assert!(e < 1e-7 * size, "Coulomb: {e:e}");
    let steps = mean_auto_steps(&states, &coulomb, 1.0);
    assert!((2.0..20.0).contains(&steps), "Coulomb: {steps} steps/period");
    // One step per period, what a rule blind to the tanh's slope would take, is not enough.
    let (one, _) = max_diff(&trajectory_with(Integrator::Rk4 { substeps: 1 }, coulomb, seconds), &dp);
    assert!(one > 1e-4 * size, "RK4 × 1 with Coulomb friction: {one:e}");
}

#[test]
fn rk4_auto_adds_steps_near_a_stop() {
    let effects = stiff_effects();
    let config = SimulatorConfig { integrator: Integrator::Rk4Auto { h_lambda: 1.0 }, effects: PlantEffects { coulomb: None, ..effects }, ..Default::default() };
    let at = |q: [f64; 2], v: [f64; 2]| {
        let mut x = JointState::at_rest(Vector2::from(q));
        x.qld = Vector2::from(v);
        simulator(rig(), x, &config).auto_substeps(1.0).unwrap()
    };
    assert_eq!(at([0.0, 0.0], [0.0, 0.0]), 1, "far from the stops at ±0.3");
    assert!(at([0.31, 0.0], [0.0, 0.0]) > 1, "in contact");
    // 0.29 rad moving at 20 rad/s reaches 0.3 within the 1 ms period.
    assert!(at([0.29, 0.0], [20.0, 0.0]) > 1, "about to hit");
    assert_eq!(at([0.29, 0.0], [-20.0, 0.0]), at([0.29, 0.0], [20.0, 0.0]), "the reach is symmetric");
    assert_eq!(at([0.2, 0.0], [1.0, 0.0]), 1, "1 rad/s cannot reach the stop in 1 ms");
}

#[test]
fn rk4_x10_agrees_with_dopri5_on_the_rig() {
    let seconds = 3.0;
    let rk4 = trajectory(Integrator::Rk4 { substeps: 10 }, seconds);
    let rk4_fine = trajectory(Integrator::Rk4 { substeps: 20 }, seconds);
    let dp = trajectory(Integrator::Dopri5 { rtol: 1e-10, atol: 1e-12 }, seconds);
    let (err, size) = max_diff(&rk4, &dp);
    let (richardson, _) = max_diff(&rk4, &rk4_fine);
    println!(
        "rig, smooth open-loop torque, {seconds} s: max |x_RK4×10 − x_DP45(rtol 1e-10)|∞ = {err:.3e} \
         (max |x|∞ = {size:.3}); |x_RK4×10 − x_RK4×20|∞ = {richardson:.3e}"
    );
    // The bound. The rig's fastest mode is the elbow spring against the small link
    // inertia, ω ≈ √(k2 / λmin{M}) ≈ √(4.21 / 0.0091) ≈ 22 rad/s, so at h = 0.1 ms RK4's
    // local error is ≈ (ωh)⁵/120 ≈ 4e-16 of |x| per step: 3e4 steps give ≲ 1e-11·|x|,
    // i.e. RK4 × 10 is at round-off. What remains is DP45's own global error, which
    // tracks its tolerance (≈ 0.4–5 × tol in `integrate::dopri5_meets_its_tolerance`):
    // 10 × rtol × |x| bounds both with margin, and a modelling slip (torque not held
    // over the period, a wrong sub-step count) would show at 1e-6 or above.
    let bound = 10.0 * 1e-10 * size;
    assert!(err < bound, "{err:e} ≥ {bound:e}");
    // RK4 itself: halving h changes the result by less than the a-priori 1e-11·|x|.
    assert!(richardson < 1e-11 * size);
    // Coarser sub-stepping, for the speed/accuracy trade-off (reported, h⁴ scaling).
    for substeps in [1, 2, 5] {
        let (e, _) = max_diff(&trajectory(Integrator::Rk4 { substeps }, seconds), &dp);
        println!("  RK4 × {substeps}: max |x − x_DP45|∞ = {e:.3e}");
        assert!(e < 1e-6 * size);
    }
}

#[test]
fn time_is_counted_in_periods() {
    let mut sim = simulator(rig(), JointState::at_rest(SVector::zeros()), &SimulatorConfig::default());
    assert_eq!(sim.time(), 0.0);
    for _ in 0..1000 {
        sim.step(&Vector2::new(0.1, 0.0)).unwrap();
    }
    assert_eq!(sim.time(), 1.0);
    assert_eq!(sim.reading().measurement.t, 1.0);
}

#[test]
fn failures_leave_the_state_unchanged() {
    let mut sim = simulator(rig(), JointState::at_rest(Vector2::new(0.1, 0.2)), &SimulatorConfig::default());
    sim.step(&Vector2::new(0.3, 0.1)).unwrap();
    let (x, t) = (*sim.state(), sim.time());
    assert_eq!(sim.step(&Vector2::new(f64::NAN, 0.0)), Err(PlantError::NonFiniteTorque { t }));
    assert_eq!(sim.step(&Vector2::new(0.0, f64::INFINITY)), Err(PlantError::NonFiniteTorque { t }));
    assert_eq!((*sim.state(), sim.time()), (x, t));

    // θ3 < 0: M22 < 0, M is indefinite everywhere.
    let mut p = rig_parameters();
    p.beta[2] = -0.01;
    for integrator in [Integrator::Rk4 { substeps: 10 }, Integrator::Dopri5 { rtol: 1e-8, atol: 1e-10 }] {
        let config = SimulatorConfig { integrator, ..Default::default() };
        let x0 = JointState::at_rest(Vector2::new(0.1, 0.2));
        let mut bad = Simulator::new(FlexibleJointModel::<Quanser2dof, 2, 5>::new(p), x0, &config).unwrap();
        let err = bad.step(&SVector::zeros()).unwrap_err();
        println!("{err}");
        assert_eq!(err, PlantError::MassMatrixNotPositiveDefinite { t: 0.0, ql: vec![0.1, 0.2] });
        assert_eq!((*bad.state(), bad.time()), (x0, 0.0));
    }
}

#[test]
fn bad_simulator_configuration_is_rejected() {
    let x0 = JointState::at_rest(SVector::zeros());
    let try_config = |config: SimulatorConfig| Simulator::new(rig(), x0, &config).err();
    let base = SimulatorConfig::default();
    assert!(matches!(try_config(SimulatorConfig { period: 0.0, ..base.clone() }), Some(PlantError::Invalid { what: "period", .. })));
    assert!(matches!(
        try_config(SimulatorConfig { integrator: Integrator::Dopri5 { rtol: 0.0, atol: 0.0 }, ..base.clone() }),
        Some(PlantError::Invalid { .. })
    ));
    for h_lambda in [0.0, -1.0, f64::NAN] {
        assert!(matches!(
            try_config(SimulatorConfig { integrator: Integrator::Rk4Auto { h_lambda }, ..base.clone() }),
            Some(PlantError::Invalid { what: "rk4_auto h_lambda", .. })
        ));
    }
    let parsed: SimulatorConfig = toml::from_str("integrator = { rk4_auto = { h_lambda = 0.5 } }").unwrap();
    assert_eq!(parsed.integrator, Integrator::Rk4Auto { h_lambda: 0.5 });
    let mut nan = x0;
    nan.qmd[1] = f64::NAN;
    assert_eq!(Simulator::new(rig(), nan, &base).err(), Some(PlantError::NonFiniteState { t: 0.0 }));
}

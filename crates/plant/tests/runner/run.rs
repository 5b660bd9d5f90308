//! Tests of the closed-loop runner: setpoint tracking, the RMS figure of merit,
//! divergence detection and the CSV log.

use fjr_controller::{paper_rig, Controller, Fault, Jet, Measurement, ReferenceTrajectory};
use fjr_plant::{
    run_closed_loop, DivergenceCause, FlexibleJointModel, Integrator, PlantError, JointState, RunConfig, RunLog,
    SimulatorConfig,
};
use fjr_robots::generated::{Quanser2dof, ScaraRrpr};
use fjr_robots::RigidDynamics;
use nalgebra::{SVector, Vector2};

use crate::pd::PdMotor;
use crate::support::{rig, rig_parameters, scara, simulator};

/// A constant reference.
struct Setpoint<const N: usize>(SVector<f64, N>);

impl<const N: usize> ReferenceTrajectory<N> for Setpoint<N> {
    fn jet(&self, _t: f64) -> Jet<SVector<f64, N>, 5> {
        Jet::at_rest(self.0)
    }
}

/// No summary or sample of a log is NaN.
fn assert_no_nan<const N: usize>(log: &RunLog<N>) {
    for s in &log.samples {
        let all = [s.ql, s.qld, s.qm, s.qmd, s.tau_commanded, s.tau, s.reference, s.reference_velocity];
        assert!(s.t.is_finite() && all.iter().all(|v| v.iter().all(|x| x.is_finite())), "NaN at t = {}", s.t);
    }
    assert!(log.rms.is_none_or(|r| r.iter().all(|x| x.is_finite())));
    if let Some(d) = &log.divergence {
        assert!(d.t.is_finite());
    }
}

/// RK4 × 2 for the long runs: these tests are about the loop, not the integrator, and
/// `simulator::rk4_x10_agrees_with_dopri5_on_the_rig` measures RK4 × 2 at 3e-11 of
/// the DP45 reference — 5× fewer evaluations keep the suite fast in the test profile.
fn coarse() -> SimulatorConfig {
    SimulatorConfig { integrator: Integrator::Rk4 { substeps: 2 }, ..Default::default() }
}

fn short_window(t1: f64) -> RunConfig {
    RunConfig { rms_window: [t1 / 2.0, t1], ..Default::default() }
}

#[test]
fn pd_on_the_motors_holds_a_setpoint_on_the_rig() {
    let target = Vector2::new(0.6, -0.4);
    let mut sim = simulator(rig(), JointState::at_rest(SVector::zeros()), &SimulatorConfig::default());
    let mut pd = PdMotor::<2>::new(20.0, 4.0);
    let log = run_closed_loop(&mut sim, &mut pd, &Setpoint(target), 10.0, &short_window(10.0)).unwrap();
    assert_no_nan(&log);
    assert!(log.divergence.is_none());
    assert_eq!(log.samples.len(), 10_001);
    let last = log.samples.last().unwrap();
    let rms = log.rms.unwrap();
    println!(
        "rig PD: q_l(10 s) = {:.5?}, target {:.2?}, max RMS over 5–10 s {:.3e}",
        last.ql.as_slice(),
        target.as_slice(),
        rms.max()
    );
    assert!((last.ql - target).amax() < 1e-3 && (last.qm - target).amax() < 1e-3);
}

#[test]
fn pd_with_gravity_compensation_holds_a_setpoint_on_the_scara() {
    let model = scara();
    let beta = model.parameters().beta;
    let k = model.parameters().flexible.k;
    let target = SVector::<f64, 4>::from([0.5, -0.8, 0.1, 0.3]);
    let g = ScaraRrpr::gravity(&beta, &target);
    println!("SCARA gravity at the target: {:.3?}", g.as_slice());
    assert!(g.amax() > 1.0, "the quill carries weight");
    let mut pd = PdMotor::<4>::new(100.0, 20.0);
    pd.bias_torque = g;
    pd.bias_position = g.component_div(&k);
    let mut sim = simulator(model, JointState::at_rest(SVector::zeros()), &coarse());
    let log = run_closed_loop(&mut sim, &mut pd, &Setpoint(target), 15.0, &short_window(15.0)).unwrap();
    assert_no_nan(&log);
    assert!(log.divergence.is_none(), "{:?}", log.divergence);
    let last = log.samples.last().unwrap();
    println!(
        "SCARA PD + g(q_d): q_l(15 s) = {:.5?}, q_m − q_l = {:.4?}",
        last.ql.as_slice(),
        (last.qm - last.ql).as_slice()
    );
    assert!((last.ql - target).amax() < 1e-3);
    // The quill's spring carries the weight: q_m − q_l = −K⁻¹g.
    assert!((last.qm - last.ql - g.component_div(&k)).amax() < 1e-3);
}

#[test]
fn rms_is_over_the_window_of_the_error() {
    // The plant stays at rest at 0 under zero torque; the reference is 0.1 before
    // t = 1 s and 0.3 from then on: the RMS over [1, 2] is exactly 0.3.
    struct Step;
    impl ReferenceTrajectory<2> for Step {
        fn jet(&self, t: f64) -> Jet<SVector<f64, 2>, 5> {
            Jet::at_rest(SVector::repeat(if t < 1.0 - 1e-9 { 0.1 } else { 0.3 }))
        }
    }
    let mut sim = simulator(rig(), JointState::at_rest(SVector::zeros()), &SimulatorConfig::default());
    let mut idle = PdMotor::<2>::new(0.0, 0.0);
    let config = RunConfig { rms_window: [1.0, 2.0], ..Default::default() };
    let log = run_closed_loop(&mut sim, &mut idle, &Step, 2.0, &config).unwrap();
    let rms = log.rms.unwrap();
    assert!((rms - SVector::repeat(0.3)).amax() < 1e-13, "{rms}");
    // A run shorter than the window has no RMS.
    let mut sim = simulator(rig(), JointState::at_rest(SVector::zeros()), &SimulatorConfig::default());
    let log = run_closed_loop(&mut sim, &mut idle, &Step, 1.5, &config).unwrap();
    assert_eq!(log.rms, None);
}

#[test]
fn the_paper_window_is_the_default() {
    assert_eq!(RunConfig::default().rms_window, [20.0, 50.0]);
    let mut sim = simulator(rig(), JointState::at_rest(SVector::zeros()), &coarse());
    let mut pd = PdMotor::<2>::new(30.0, 3.0);
    let log = run_closed_loop(&mut sim, &mut pd, &paper_rig(), 50.0, &RunConfig::default()).unwrap();
    assert_no_nan(&log);
    assert_eq!(log.samples.len(), 50_001);
    assert!(log.samples.capacity() >= 50_001);
    let rms = log.rms.unwrap();
    println!("rig, paper trajectory (76)–(77), PD on the motors (Kp 30, Kd 3): RMS q̃l over 20–50 s = {:.4?}", rms.as_slice());
    assert!(rms.iter().all(|r| *r > 0.0 && *r < 0.5));
}

#[test]
fn divergence_is_detected_with_its_time() {
    // Positive feedback on the motors: exponential growth until the bound.
    let mut sim = simulator(rig(), JointState::at_rest(Vector2::new(0.01, 0.0)), &SimulatorConfig::default());
    let mut unstable = PdMotor::<2>::new(-50.0, 0.0);
    let config = RunConfig { position_bound: 10.0, ..Default::default() };
    let log = run_closed_loop(&mut sim, &mut unstable, &Setpoint(SVector::zeros()), 50.0, &config).unwrap();
    assert_no_nan(&log);
    let d = log.divergence.clone().expect("diverges");
    println!("unstable PD: divergence at t = {} s: {:?}", d.t, d.cause);
    assert!(matches!(d.cause, DivergenceCause::PositionBound { value, .. } if value.abs() > 10.0));
    assert!(d.t > 0.0 && d.t < 20.0);
    assert_eq!(log.rms, None, "diverged before the window's end");
    assert_eq!(log.samples.last().unwrap().t + 1e-3, d.t);

    // A controller that misbehaves from t = 0.25 s: NaN torque (the plant refuses
    // it) or a latched fault; the log stops there.
    #[derive(Clone, Copy)]
    enum Mode {
        Nan,
        Fault,
    }
    struct Misbehaving {
        at: f64,
        mode: Mode,
        fault: Option<Fault>,
    }
    impl Controller<2> for Misbehaving {
        fn name(&self) -> &'static str {
            "misbehaving"
        }
        fn step(&mut self, m: &Measurement<2>, _r: &Jet<SVector<f64, 2>, 5>) -> SVector<f64, 2> {
            match (m.t >= self.at, self.mode) {
                (false, _) => SVector::zeros(),
                (true, Mode::Nan) => SVector::repeat(f64::NAN),
                (true, Mode::Fault) => {
                    self.fault = Some(Fault::NonFiniteState);
                    SVector::zeros()
                }
            }
        }
        fn fault(&self) -> Option<Fault> {
            self.fault
        }
        fn reset(&mut self) {
            self.fault = None;
        }
    }
    for (mode, cause) in [
        (Mode::Nan, DivergenceCause::Plant(PlantError::NonFiniteTorque { t: 0.25 })),
        (Mode::Fault, DivergenceCause::ControllerFault(Fault::NonFiniteState)),
    ] {
        let mut sim = simulator(rig(), JointState::at_rest(SVector::zeros()), &SimulatorConfig::default());
        let mut c = Misbehaving { at: 0.25, mode, fault: None };
        let log = run_closed_loop(&mut sim, &mut c, &paper_rig(), 1.0, &RunConfig::default()).unwrap();
        assert_no_nan(&log);
        let d = log.divergence.unwrap();
        assert_eq!((d.t, d.cause), (0.25, cause));
        assert_eq!(log.samples.len(), 250);
        assert_eq!(log.rms, None);
    }

    // An indefinite M: the plant reports it at once, no NaN anywhere.
    let mut p = rig_parameters();
    p.beta[2] = -0.01;
    let model = FlexibleJointModel::<Quanser2dof, 2, 5>::new(p);
    let mut sim = simulator(model, JointState::at_rest(SVector::zeros()), &SimulatorConfig::default());
    let log = run_closed_loop(&mut sim, &mut PdMotor::<2>::new(10.0, 1.0), &paper_rig(), 1.0, &RunConfig::default()).unwrap();
    assert_no_nan(&log);
    assert!(matches!(log.divergence.unwrap().cause, DivergenceCause::Plant(PlantError::MassMatrixNotPositiveDefinite { .. })));
}

#[test]
fn bad_run_arguments_are_errors() {
    let mut sim = simulator(rig(), JointState::at_rest(SVector::zeros()), &SimulatorConfig::default());
    let mut pd = PdMotor::<2>::new(10.0, 1.0);
    let t = paper_rig();
    assert!(run_closed_loop(&mut sim, &mut pd, &t, -1.0, &RunConfig::default()).is_err());
    assert!(run_closed_loop(&mut sim, &mut pd, &t, f64::NAN, &RunConfig::default()).is_err());
    let inverted = RunConfig { rms_window: [5.0, 1.0], ..Default::default() };
    assert!(run_closed_loop(&mut sim, &mut pd, &t, 1.0, &inverted).is_err());
    let unbounded = RunConfig { position_bound: 0.0, ..Default::default() };
    assert!(run_closed_loop(&mut sim, &mut pd, &t, 1.0, &unbounded).is_err());
}

#[test]
fn the_log_writes_as_csv() {
    let mut sim = simulator(rig(), JointState::at_rest(SVector::zeros()), &SimulatorConfig::default());
    let mut pd = PdMotor::<2>::new(10.0, 1.0);
    let log = run_closed_loop(&mut sim, &mut pd, &paper_rig(), 0.1, &RunConfig::default()).unwrap();
    let path = std::env::temp_dir().join(format!("fjr-plant-run-{}.csv", std::process::id()));
    log.write_csv(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::remove_file(&path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + 101);
    assert!(lines[0].starts_with("t,ql_1,ql_2,qld_1,qld_2,qm_1,"));
    assert!(lines[0].ends_with("qrefd_1,qrefd_2,switch_1,switch_2"));
    let cols = lines[0].split(',').count();
    assert_eq!(cols, 1 + 9 * 2);
    let row: Vec<f64> = lines[51].split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!(row.len(), cols);
    let s = &log.samples[50];
    assert_eq!((row[0], row[1], row[14]), (s.t, s.ql[0], s.reference[1]));
}

//! The model-derived default gains are valid gains for every controller they serve,
//! the configurations they are designed from cover the joint ranges, and with them
//! every controller converges on a SCARA whose joints are stiff (the generic gains
//! they replace diverge there within milliseconds). `docs/gains.md` has the measured
//! table for every shipped robot.

#[allow(dead_code)]
#[path = "runner/sim.rs"]
mod sim;

use fjr_controller::design::spread_configuration;
use fjr_controller::{
    Ajtf, AjtfGains, Ann, AnnGains, Controller, Dcbd, DesignModel, FlexibleParameters, Mb, Nac, NacGains, PaperTrajectory, Setup,
};
use fjr_robots::generated::ScaraRrpr;
use fjr_robots::RigidDynamics;
use nalgebra::{SMatrix, SVector};
use sim::{run, Plant, State};

fn model(k: f64, j: f64, m: f64) -> DesignModel<3> {
    DesignModel { link_inertia: SVector::from([m, 2.0 * m, 0.01 * m]), effective_inertia: SVector::from([m, m, 0.01 * m]), flexible: FlexibleParameters::uniform(k, j, 0.1), link_friction: SVector::zeros(), regressor_row_norm2: SVector::from([1.0, 0.0, 100.0]), velocity_delay: 0.0 }
}

#[test]
fn designed_gains_pass_each_controllers_own_validation() {
    for (k, j, m) in [(9.4, 0.22, 0.2), (100.0, 0.1, 1.5), (2e4, 0.4, 3.0), (1.0, 0.01, 1e-3)] {
        let d = model(k, j, m);
        d.dcbd().validate().unwrap_or_else(|e| panic!("DC-BD at K = {k}: {e}"));
        let beta = SVector::<f64, 4>::from([0.2, -0.01, 0.0, 3.0]);
        let ajtf: AjtfGains<3, 4> = d.ajtf(&beta);
        ajtf.validate().unwrap_or_else(|e| panic!("AJTF at K = {k}: {e}"));
        // The projection interval contains the nominal β, a structural zero included.
        assert!((0..4).all(|b| ajtf.lower[b] < beta[b] && beta[b] < ajtf.upper[b]));
        let ann: AnnGains<3, 10> = d.ann();
        ann.validate().unwrap_or_else(|e| panic!("ANN at K = {k}: {e}"));
        // Row 2 of the regressor is zero along the reference: its Γ stays finite.
        let nac: NacGains<3, 4, 10> = d.nac(&[(0, 0), (1, 1), (2, 2), (3, 1)]);
        nac.validate().unwrap_or_else(|e| panic!("NAC at K = {k}: {e}"));
        assert!(nac.gamma_theta.iter().all(|g| g.is_finite() && *g < 1.0), "NAC's Γ at K = {k}: {:?}", nac.gamma_theta);
    }
}

#[test]
fn the_loops_sit_where_the_design_says() {
    // The rig's joint 2: K = 4.21, J = 0.217, M̄ = 0.0091 → ωⱼ ≈ 22 rad/s.
    let d = DesignModel { link_inertia: SVector::from([0.0091]), effective_inertia: SVector::from([0.0091]), flexible: FlexibleParameters::uniform(4.212811, 0.216776, 0.1), link_friction: SVector::zeros(), regressor_row_norm2: SVector::from([1.0]), velocity_delay: 0.0 };
    let w = d.resonance()[0];
    assert!((w - (4.212811f64 * (1.0 / 0.216776 + 1.0 / 0.0091)).sqrt()).abs() < 1e-12 && (21.0..23.0).contains(&w));
    assert!((d.link_bandwidth()[0] - w / 5.0).abs() < 1e-12);
    // ANN: all four poles of s⁴ + K4 s³ + K3 s² + K2 s + K1 at −min(2ωⱼ, 100).
    let ann: AnnGains<1, 10> = d.ann();
    let wa = (2.0 * w).min(100.0);
    let p = |s: f64| s.powi(4) + ann.k[3][(0, 0)] * s.powi(3) + ann.k[2][(0, 0)] * s * s + ann.k[1][(0, 0)] * s + ann.k[0][(0, 0)];
    let dp = |s: f64| 4.0 * s.powi(3) + 3.0 * ann.k[3][(0, 0)] * s * s + 2.0 * ann.k[2][(0, 0)] * s + ann.k[1][(0, 0)];
    assert!(p(-wa).abs() < 1e-9 * wa.powi(4) && dp(-wa).abs() < 1e-9 * wa.powi(3), "a repeated root at −ω_a");
    // A stiff joint's poles stop at 100 rad/s, a tenth of the sample rate.
    let stiff = DesignModel { link_inertia: SVector::from([0.01]), effective_inertia: SVector::from([0.01]), flexible: FlexibleParameters::uniform(2e4, 0.1, 0.1), link_friction: SVector::zeros(), regressor_row_norm2: SVector::from([1.0]), velocity_delay: 0.0 };
    let ann: AnnGains<1, 10> = stiff.ann();
    assert!((ann.k[3][(0, 0)] - 400.0).abs() < 1e-9);
}

#[test]
fn spread_configurations_cover_every_joint_range() {
    let ranges = [(-1.0, 2.0), (0.0, 0.04), (-3.0, -2.0), (-std::f64::consts::PI, std::f64::consts::PI)];
    let qs: Vec<SVector<f64, 4>> = (0..512).map(|s| spread_configuration(s, &ranges)).collect();
    for (i, &(lo, hi)) in ranges.iter().enumerate() {
        let (min, max) = qs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| (a.min(q[i]), b.max(q[i])));
        assert!(lo <= min && max <= hi, "joint {i} inside its range");
        assert!(min - lo < 0.01 * (hi - lo) && hi - max < 0.01 * (hi - lo), "joint {i} covers its range: {min}..{max}");
    }
    // Not a diagonal: every quadrant of joints 0 and 3 is visited.
    let quadrants = qs.iter().map(|q| (q[0] > 0.5, q[3] > 0.0)).collect::<std::collections::HashSet<_>>();
    assert_eq!(quadrants.len(), 4);
}

/// The SCARA's joint ranges (robots/scara_rrpr.toml).
const SCARA_RANGES: [(f64, f64); 4] = [(-2.5, 2.5), (-2.5, 2.5), (0.0, 0.2), (-std::f64::consts::PI, std::f64::consts::PI)];

/// Stiff joints: K = 3000 N·m/rad (N/m on the quill) and 30 on the wrist, J = 0.1
/// (0.01): joint resonances 180–320 rad/s, ωⱼT = 0.18–0.32 at 1 kHz — 30 times the
/// stiffness of the controller tests' SCARA, where the generic gains still worked.
fn stiff_scara() -> (DesignModel<4>, Setup<4, 12>) {
    scara_with_wrist_stiffness(30.0)
}

/// The stiff SCARA with wrist stiffness `k4`.
fn scara_with_wrist_stiffness(k4: f64) -> (DesignModel<4>, Setup<4, 12>) {
    let flexible = FlexibleParameters {
        k: SVector::from([3000.0, 3000.0, 3000.0, k4]),
        j: SVector::from([0.1, 0.1, 0.1, 0.01]),
        fvm: SVector::from([0.1, 0.1, 0.1, 0.01]),
    };
    let beta = ScaraRrpr::nominal_base_parameters();
    (DesignModel::of::<ScaraRrpr, 12>(&beta, flexible, &SCARA_RANGES, &scara_reference(), 6.0), Setup::nominal::<ScaraRrpr>(flexible))
}

/// The CLI's default reference form on the SCARA's ranges: b = m + 0.2 h, c = 0.08 h.
fn scara_reference() -> PaperTrajectory<4> {
    PaperTrajectory::new(
        SVector::from_fn(|i, _| (SCARA_RANGES[i].0 + SCARA_RANGES[i].1) / 2.0 + 0.1 * (SCARA_RANGES[i].1 - SCARA_RANGES[i].0)),
        SVector::from_fn(|i, _| 0.04 * (SCARA_RANGES[i].1 - SCARA_RANGES[i].0)),
        SVector::from([1.5, 2.0, 1.5, 2.0]),
    )
}

/// RMS of q̃l over 4–6 s of the CLI's default reference on the stiff SCARA, from rest
/// at q = 0 under gravity; `None` if the run diverged.
fn stiff_scara_rms<C: Controller<4>>(ctl: C) -> Option<f64> {
    scara_rms(ctl, &stiff_scara().0)
}

/// RMS of q̃l over 4–6 s on the SCARA with the flexible data of `d`.
fn scara_rms<C: Controller<4>>(mut ctl: C, d: &DesignModel<4>) -> Option<f64> {
    let traj = scara_reference();
    let mut plant = Plant::<ScaraRrpr, 4, 12>::new(ScaraRrpr::nominal_base_parameters(), d.flexible, State::at_rest(SVector::zeros()));
    let res = run(&mut ctl, &mut plant, &traj, 6.0, 1e-3, 4, 4.0, |_, _, _, _, _| {});
    println!("{}: {res:?}", ctl.name());
    res.diverged_at.is_none().then(|| res.rms.amax())
}

#[test]
fn designed_output_gains_make_mb_converge_where_generic_ones_diverge() {
    let (d, setup) = stiff_scara();
    let rms = stiff_scara_rms(Mb::<ScaraRrpr, 4, 12>::new(d.output(), setup).unwrap());
    assert!(rms.is_some_and(|r| r < 1e-3), "MB with the designed gains: {rms:?}");
    // The generic gains this design replaces (Kp = 2, Kd = 0.5: a link loop K·Kd/M
    // far beyond the sample rate) diverge.
    let eye = SMatrix::<f64, 4, 4>::identity();
    let generic = fjr_controller::OutputGains {
        kp0: SMatrix::from_diagonal(&(d.flexible.j * 200.0)),
        kp: eye * 2.0,
        kd: eye * 0.5,
        alpha1: eye * 0.48,
        alpha2: eye * 20.0,
        beta1: eye * 2.0,
        beta2: eye,
    };
    assert_eq!(stiff_scara_rms(Mb::<ScaraRrpr, 4, 12>::new(generic, setup).unwrap()), None);
}

#[test]
fn designed_gains_make_nac_converge_on_stiff_joints() {
    let (d, setup) = stiff_scara();
    let gains: NacGains<4, 23, 10> = d.nac(&<ScaraRrpr as fjr_robots::ScaledRegressor<4, 12, 23>>::THETA_LAYOUT);
    let rms = stiff_scara_rms(Nac::<ScaraRrpr, 4, 12, 23, 10, 25>::new(gains, setup).unwrap());
    assert!(rms.is_some_and(|r| r < 1e-2), "NAC with the designed gains: {rms:?}");
}

#[test]
fn designed_gains_make_the_comparison_controllers_converge_on_stiff_joints() {
    let (d, setup) = stiff_scara();
    let beta = ScaraRrpr::nominal_base_parameters();
    let rms = stiff_scara_rms(Dcbd::<ScaraRrpr, 4, 12>::new(d.dcbd(), setup).unwrap());
    assert!(rms.is_some_and(|r| r < 1e-2), "DC-BD: {rms:?}");
    let rms = stiff_scara_rms(Ajtf::<ScaraRrpr, 4, 12>::new(d.ajtf(&beta), setup).unwrap());
    assert!(rms.is_some_and(|r| r < 1e-2), "AJTF: {rms:?}");
    let rms = stiff_scara_rms(Ann::<ScaraRrpr, 4, 12, 10>::new(d.ann(), setup).unwrap());
    assert!(rms.is_some_and(|r| r < 1e-2), "ANN: {rms:?}");
}

#[test]
fn loops_stay_within_the_sample_rate_on_a_joint_too_stiff_for_it() {
    // The wrist's K = 3000 on its 3e-4 kg·m² link: ωⱼ ≈ 3200 rad/s, ωⱼT ≈ 3.2. Its fast
    // loops stop at 300 rad/s; at the resonance MB and AJTF diverge.
    let (d, setup) = scara_with_wrist_stiffness(3000.0);
    assert!(d.resonance()[3] * 1e-3 > 3.0);
    let beta = ScaraRrpr::nominal_base_parameters();
    let rms = scara_rms(Mb::<ScaraRrpr, 4, 12>::new(d.output(), setup).unwrap(), &d);
    assert!(rms.is_some_and(|r| r < 1e-2), "MB: {rms:?}");
    let rms = scara_rms(Ajtf::<ScaraRrpr, 4, 12>::new(d.ajtf(&beta), setup).unwrap(), &d);
    assert!(rms.is_some_and(|r| r < 1e-2), "AJTF: {rms:?}");
}

/// The sample period the design is for \[s\].
const T: f64 = 1e-3;

/// A `[flexible]` entry of an arm's configuration: one value for every joint or one each.
fn per_joint<const N: usize>(table: &toml::Table, key: &str) -> SVector<f64, N> {
    match &table[key] {
        toml::Value::Array(a) => SVector::from_fn(|i, _| a[i].as_float().unwrap()),
        v => SVector::repeat(v.as_float().unwrap()),
    }
}

/// The design data of shipped robot `R`: its description's joint ranges, the
/// flexible-joint data of `configs/arms/NAME.toml`, and a reference at rest.
fn shipped<R: RigidDynamics<N, P>, const N: usize, const P: usize>(name: &str) -> (DesignModel<N>, [(f64, f64); N]) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let model = fjr_description::load(&root.join(format!("robots/{name}.toml"))).unwrap();
    let limits: Vec<(f64, f64)> =
        model.coordinate_joints().map(|j| j.limits.map_or((-std::f64::consts::PI, std::f64::consts::PI), |l| (l.lower, l.upper))).collect();
    let ranges: [(f64, f64); N] = core::array::from_fn(|i| limits[i]);
    let config: toml::Table = std::fs::read_to_string(root.join(format!("configs/arms/{name}.toml"))).unwrap().parse().unwrap();
    let f = config["flexible"].as_table().unwrap();
    let flexible = FlexibleParameters { k: per_joint(f, "stiffness"), j: per_joint(f, "rotor_inertia"), fvm: per_joint(f, "rotor_friction") };
    let at_rest = PaperTrajectory::new(SVector::zeros(), SVector::zeros(), SVector::repeat(1.0));
    (DesignModel::of::<R, P>(&R::nominal_base_parameters(), flexible, &ranges, &at_rest, 0.0), ranges)
}

/// The largest real part and the largest modulus of the eigenvalues of MB's and the
/// NAC's zero dynamics with `gains` at configuration q, all joints coupled through
/// M(q) (y = 0 in (21)): with x = (q̃l, q̃̇l, q̃m), M q̃̈l = −(Fvl + K Kd) q̃̇l − K Kp q̃l
/// + K q̃m (the spring with qmd of (31)) and β2 q̃̇m = −α2 q̃m − β1 q̃̇l − α1 q̃l (y = 0).
fn zero_dynamics_spectrum<const N: usize>(
    gains: &fjr_controller::OutputGains<N>,
    d: &DesignModel<N>,
    mass: &SMatrix<f64, N, N>,
) -> (f64, f64) {
    let k = SMatrix::<f64, N, N>::from_diagonal(&d.flexible.k);
    let minv = mass.try_inverse().unwrap();
    let b2inv = gains.beta2.try_inverse().unwrap();
    let damping = SMatrix::<f64, N, N>::from_diagonal(&d.link_friction) + k * gains.kd;
    let mut a = nalgebra::DMatrix::<f64>::zeros(3 * N, 3 * N);
    a.view_mut((0, N), (N, N)).copy_from(&SMatrix::<f64, N, N>::identity());
    a.view_mut((N, 0), (N, N)).copy_from(&(-minv * k * gains.kp));
    a.view_mut((N, N), (N, N)).copy_from(&(-minv * damping));
    a.view_mut((N, 2 * N), (N, N)).copy_from(&(minv * k));
    a.view_mut((2 * N, 0), (N, N)).copy_from(&(-b2inv * gains.alpha1));
    a.view_mut((2 * N, N), (N, N)).copy_from(&(-b2inv * gains.beta1));
    a.view_mut((2 * N, 2 * N), (N, N)).copy_from(&(-b2inv * gains.alpha2));
    a.complex_eigenvalues().iter().fold((f64::NEG_INFINITY, 0.0f64), |(re, modulus), e| (re.max(e.re), modulus.max(e.norm())))
}

/// On robot `R`: at 64 configurations spread over its joint ranges MB's and the NAC's
/// designed zero dynamics are Hurwitz, and the output loop (21) Jβ2⁻¹ẏ = −Kp0 y runs
/// below 1 rad per sample; where MB's design accepts the robot, every zero-dynamics
/// pole is within 1 rad per sample too, and where it refuses one is not. Returns MB's
/// design.
fn designed_output_loops_hold_on<R: RigidDynamics<N, P>, const N: usize, const P: usize>(
    name: &str,
) -> Result<fjr_controller::OutputGains<N>, fjr_controller::design::DesignError> {
    let (d, ranges) = shipped::<R, N, P>(name);
    let gains = d.output();
    gains.validate().unwrap_or_else(|e| panic!("{name}: {e}"));
    let beta = R::nominal_base_parameters();
    let (mut re, mut modulus) = (f64::NEG_INFINITY, 0.0f64);
    for s in 0..64 {
        let (r, m) = zero_dynamics_spectrum(&gains, &d, &R::mass_matrix(&beta, &spread_configuration(s, &ranges)));
        (re, modulus) = (re.max(r), modulus.max(m));
    }
    let output_rate = (0..N).map(|i| gains.beta2[(i, i)] * gains.kp0[(i, i)] / d.flexible.j[i]).fold(0.0, f64::max);
    let mb = d.mb();
    println!("{name}: zero dynamics max Re = {re:.3e}, max |s| T = {:.3}; output loop rate T = {:.3}; MB designed: {}", modulus * T, output_rate * T, mb.is_ok());
    assert!(re < 0.0, "{name}: the zero dynamics have a pole at Re = {re}");
    assert!(output_rate * T < 1.0, "{name}: the output loop at {output_rate} rad/s");
    assert_eq!(mb.is_ok(), modulus * T < 1.0, "{name}: MB's design {mb:?} with a zero-dynamics pole at {modulus} rad/s");
    mb
}

#[test]
fn designed_zero_dynamics_are_hurwitz_within_the_sample_rate_on_every_shipped_robot() {
    use fjr_controller::design::DesignError;
    use fjr_robots::generated::{GripperArm, Iiwa14, Puma560, Ur5};
    assert!(designed_output_loops_hold_on::<ScaraRrpr, 4, 12>("scara_rrpr").is_ok());
    assert!(designed_output_loops_hold_on::<GripperArm, 4, 33>("gripper_arm").is_ok());
    assert!(designed_output_loops_hold_on::<Ur5, 6, 42>("ur5").is_ok());
    assert!(designed_output_loops_hold_on::<Iiwa14, 7, 50>("iiwa14").is_ok());
    // The PUMA's wrist: Fvl = 0.2158 on a link of ≈ 4e-5 kg·m², a friction pole of
    // ≈ 5 500 rad/s that MB's held cancellation cannot follow.
    let puma = designed_output_loops_hold_on::<Puma560, 6, 42>("puma560");
    assert!(matches!(puma, Err(DesignError::MbLinkPoleTooFast { joint: 5, rate, delay }) if rate * delay > 1.0 && delay == T), "{puma:?}");
    let message = puma.unwrap_err().to_string();
    assert!(message.contains("joint 6") && message.contains("over the loop's 1.0 ms delay"), "{message}");
}

#[test]
fn a_lagging_velocity_signal_slows_the_loops() {
    use fjr_controller::filters::{average_filter_delay, RIG_AVERAGE_ORDER};
    // A stiff joint (ωⱼ ≈ 1 400 rad/s): with exact velocities its fast loops stop at
    // 0.3 rad per 1 ms sample, with the rig's average filter (p = 4, lag 4.5 ms) at
    // 0.3 rad per 5.5 ms; the ANN's poles at 100 rad/s and at 0.2 rad per 5.5 ms.
    let exact = DesignModel { link_inertia: SVector::from([0.01]), effective_inertia: SVector::from([0.01]), flexible: FlexibleParameters::uniform(2e4, 0.1, 0.1), link_friction: SVector::zeros(), regressor_row_norm2: SVector::from([1.0]), velocity_delay: 0.0 };
    let lag = average_filter_delay(RIG_AVERAGE_ORDER, T);
    assert!((lag - 4.5e-3).abs() < 1e-15);
    let lagging = exact.with_velocity_delay(lag);
    assert!((exact.loop_delay() - T).abs() < 1e-15 && (lagging.loop_delay() - 5.5e-3).abs() < 1e-15);
    assert!((exact.fast_loop()[0] - 300.0).abs() < 1e-9, "{}", exact.fast_loop()[0]);
    assert!((lagging.fast_loop()[0] - 0.3 / 5.5e-3).abs() < 1e-9, "{}", lagging.fast_loop()[0]);
    assert!((lagging.link_bandwidth()[0] - 0.06 / 5.5e-3).abs() < 1e-9);
    let (fast, slow): (AnnGains<1, 10>, AnnGains<1, 10>) = (exact.ann(), lagging.ann());
    assert!((fast.k[3][(0, 0)] - 400.0).abs() < 1e-9 && (slow.k[3][(0, 0)] - 4.0 * 0.2 / 5.5e-3).abs() < 1e-9);
    // The output loop's Kp0 = 2 ω_f J follows ω_f.
    assert!((lagging.output().kp0[(0, 0)] - 2.0 * 0.1 * 0.3 / 5.5e-3).abs() < 1e-9);
    // A joint slower than every cap keeps its resonance.
    let soft = DesignModel { flexible: FlexibleParameters::uniform(1.0, 0.1, 0.1), ..lagging };
    assert!((soft.fast_loop()[0] - soft.resonance()[0]).abs() < 1e-12 && soft.resonance()[0] < 20.0);
}

#[test]
fn the_velocity_lag_refuses_ajtf_and_ann_where_it_outruns_a_wrists_friction() {
    use fjr_controller::design::DesignError;
    use fjr_controller::filters::{average_filter_delay, RIG_AVERAGE_ORDER};
    use fjr_robots::generated::{GripperArm, Iiwa14, Puma560, Ur5};
    let lag = average_filter_delay(RIG_AVERAGE_ORDER, T);
    for (name, exact, lagging) in [
        ("scara_rrpr", lag_checks::<ScaraRrpr, 4, 12>("scara_rrpr", "AJTF", lag)),
        ("gripper_arm", lag_checks::<GripperArm, 4, 33>("gripper_arm", "AJTF", lag)),
        ("ur5", lag_checks::<Ur5, 6, 42>("ur5", "ANN", lag)),
    ]
    .map(|(name, (exact, lagging))| (name, exact, lagging))
    {
        assert!(exact.is_ok() && lagging.is_ok(), "{name}: {exact:?} {lagging:?}");
    }
    // The iiwa 14's wrist: Fvl = 0.5 on ≈ 9e-4 kg·m², 555 rad/s, 2.5 rad over 4.5 ms.
    let iiwa = shipped::<Iiwa14, 7, 50>("iiwa14").0;
    assert!(iiwa.velocity_lag("ANN").is_ok());
    let refused = iiwa.with_velocity_delay(lag).velocity_lag("ANN");
    assert!(matches!(refused, Err(DesignError::VelocityLagsLinkFriction { controller: "ANN", joint: 6, rate, lag: l }) if (rate * l - 2.5).abs() < 0.1), "{refused:?}");
    let message = refused.unwrap_err().to_string();
    assert!(message.contains("no ANN gains") && message.contains("joint 7") && message.contains("4.5 ms lag"), "{message}");
    // MB's own check takes the whole loop delay: the iiwa's wrist passes it with exact
    // velocities (0.57 rad per 1 ms) and fails it with the filter's (3.1 rad per 5.5 ms).
    assert!(iiwa.mb().is_ok());
    assert!(matches!(iiwa.with_velocity_delay(lag).mb(), Err(DesignError::MbLinkPoleTooFast { joint: 6, .. })));
    // The PUMA 560: joint 4 (Fvl/m ≈ 258 rad/s) is the first beyond 1 rad.
    let puma = shipped::<Puma560, 6, 42>("puma560").0;
    assert!(puma.velocity_lag("AJTF").is_ok());
    assert!(matches!(puma.with_velocity_delay(lag).velocity_lag("AJTF"), Err(DesignError::VelocityLagsLinkFriction { joint: 3, .. })));
}

/// [`DesignModel::velocity_lag`] for `controller` on shipped robot `R`, with exact
/// velocities and with a velocity signal lagging by `lag`.
fn lag_checks<R: RigidDynamics<N, P>, const N: usize, const P: usize>(
    name: &str,
    controller: &'static str,
    lag: f64,
) -> (Result<(), fjr_controller::design::DesignError>, Result<(), fjr_controller::design::DesignError>) {
    let d = shipped::<R, N, P>(name).0;
    (d.velocity_lag(controller), d.with_velocity_delay(lag).velocity_lag(controller))
}

/// What each designed gain is for, as docs/gains.md states it, checked on the loop it
/// sets rather than on its formula: the rig's joint 2 (ωⱼ ≈ 22 rad/s, ω_c = ωⱼ/5).
#[test]
fn each_designed_gain_sets_its_loop_as_documented() {
    let (k, j, m): (f64, f64, f64) = (4.212811, 0.216776, 0.0091);
    let w = (k * (1.0 / j + 1.0 / m)).sqrt();
    let d = DesignModel { link_inertia: SVector::from([m, m]), effective_inertia: SVector::from([m, 0.5 * m]), flexible: FlexibleParameters::uniform(k, j, 0.1), link_friction: SVector::from([0.0, 0.01]), regressor_row_norm2: SVector::from([4.0, 0.0]), velocity_delay: 0.0 };
    let wc = d.link_bandwidth();
    // γ of (63): half the slowest link loop; α1 = γβ1 ((63)); γ below α2 (Routh).
    let gamma = d.output_rate();
    assert!((gamma - w / 10.0).abs() < 1e-12, "γ = {gamma}, ω_c = {}", w / 5.0);
    let o = d.output();
    for i in 0..2 {
        assert!((o.alpha1[(i, i)] - gamma * o.beta1[(i, i)]).abs() < 1e-15 && gamma < o.alpha2[(i, i)]);
        // The link factor m s² + (Fvl + K Kd) s + K Kp has a root at −ω_c.
        let (mi, fvl) = (d.effective_inertia[i], d.link_friction[i]);
        let s = -wc[i];
        assert!((mi * s * s + (fvl + k * o.kd[(i, i)]) * s + k * o.kp[(i, i)]).abs() < 1e-12);
    }
    // NAC (44): the adaptation adds the stiffness K Γ ‖Yᵢ‖² Kθ = ½ ω_c² m of row i; a row
    // the reference leaves at zero takes the largest row norm.
    let nac: NacGains<2, 3, 10> = d.nac(&[(0, 0), (1, 1), (2, 0)]);
    let stiffness = |row: usize, s: usize, norm2: f64| k * nac.gamma_theta[s] * norm2 * nac.k_theta[(row, row)];
    assert!((stiffness(0, 0, 4.0) - 0.5 * wc[0] * wc[0] * m).abs() < 1e-12 * m);
    assert!((stiffness(0, 2, 4.0) - 0.5 * wc[0] * wc[0] * m).abs() < 1e-12 * m, "every column of row 0");
    assert!((stiffness(1, 1, 4.0) - 0.5 * wc[1] * wc[1] * 0.5 * m).abs() < 1e-12 * m, "row 1 at the largest norm");
    assert_eq!(nac.gamma, gamma);
    // The network and robust term at the rig's scale (docs/gains.md): α = 10, Δ = 0.01,
    // κ = 15, N = 0.2.
    assert!(nac.alpha == SMatrix::<f64, 2, 2>::identity() * 10.0 && nac.delta == SMatrix::<f64, 2, 2>::identity() * 0.01);
    assert!(nac.kappa == 15.0 && nac.n.iter().all(|&n| n == 0.2));
    // A row with its own norm below the largest keeps its own.
    let own: NacGains<2, 3, 10> = DesignModel { regressor_row_norm2: SVector::from([1.0, 4.0]), ..d }.nac(&[(0, 0), (1, 1), (2, 0)]);
    assert!((k * own.gamma_theta[0] * 1.0 * own.k_theta[(0, 0)] - 0.5 * wc[0] * wc[0] * m).abs() < 1e-12 * m);
    // Every row zero: ‖Yᵢ‖² = 1.
    let silent: NacGains<2, 3, 10> = DesignModel { regressor_row_norm2: SVector::zeros(), ..d }.nac(&[(0, 0), (1, 1), (2, 0)]);
    assert!((k * silent.gamma_theta[0] * silent.k_theta[(0, 0)] - 0.5 * wc[0] * wc[0] * m).abs() < 1e-12 * m);
    // DC-BD: the deflection loop J s² + Kdζ s + (K + Kpζ) with damping ratio 1.5, Kpζ = K;
    // the link loop M̄ ṙ = −Ks r at 2 ω_c.
    let dc = d.dcbd();
    let zeta = dc.kd_zeta[(0, 0)] / (2.0 * ((k + dc.kp_zeta[(0, 0)]) * j).sqrt());
    assert!((zeta - 1.5).abs() < 1e-12 && dc.kp_zeta[(0, 0)] == k, "ζ = {zeta}");
    assert!((dc.ks[(0, 0)] / m - 2.0 * wc[0]).abs() < 1e-12 && dc.lambda[(1, 1)] == wc[1]);
    // AJTF: each θ̂ projected to β ± 50 %, a zero entry to ± 1e-6 of the largest |β|;
    // the torque loop at ω_f: KτD K / J = Λτ = ω_f; K_LD / m = 2 ω_c.
    let beta = SVector::<f64, 3>::from([0.2, -4.0, 0.0]);
    let a: AjtfGains<2, 3> = d.ajtf(&beta);
    assert!((a.lower[0] - 0.1).abs() < 1e-15 && (a.upper[0] - 0.3).abs() < 1e-15);
    assert!((a.lower[1] + 6.0).abs() < 1e-15 && (a.upper[1] + 2.0).abs() < 1e-15);
    assert!((a.lower[2] + 4e-6).abs() < 1e-18 && (a.upper[2] - 4e-6).abs() < 1e-18);
    assert!((a.k_tau_d[(0, 0)] * k / j - d.fast_loop()[0]).abs() < 1e-12 && a.lambda_tau[(0, 0)] == d.fast_loop()[0]);
    assert!((a.k_ld[(1, 1)] / (0.5 * m) - 2.0 * wc[1]).abs() < 1e-12);
    assert!((a.rho - 0.1 * j / k).abs() < 1e-15);
    // ANN: γ_ik = 0.01 on the diagonal, 0.05 off it.
    let ann: AnnGains<2, 10> = d.ann();
    assert!(ann.gamma_psi[(0, 0)] == 0.01 && ann.gamma_psi[(1, 1)] == 0.01 && ann.gamma_psi[(0, 1)] == 0.05 && ann.gamma_psi[(1, 0)] == 0.05);
}

/// MB's check adds the link loop to the friction rate: a joint whose Fvl/m alone is
/// within one rad per sample but Fvl/m + ω_c is not has no MB design.
#[test]
fn mbs_check_counts_the_link_loop_with_the_friction_rate() {
    let (k, j, m) = (4.212811, 0.216776, 0.0091);
    let base = DesignModel { link_inertia: SVector::from([m]), effective_inertia: SVector::from([m]), flexible: FlexibleParameters::uniform(k, j, 0.1), link_friction: SVector::zeros(), regressor_row_norm2: SVector::from([1.0]), velocity_delay: 0.0 };
    let wc = base.link_bandwidth()[0];
    let fvl = |rate: f64| DesignModel { link_friction: SVector::from([rate * m]), ..base };
    assert!(fvl(1.0 / T - 2.0 * wc).mb().is_ok());
    assert!(fvl(1.0 / T - 0.5 * wc).mb().is_err());
}

#[test]
fn the_first_spread_configuration_is_the_centre_of_the_ranges() {
    let ranges = [(-1.0, 3.0), (0.0, 0.04), (-std::f64::consts::PI, std::f64::consts::PI)];
    let q = spread_configuration(0, &ranges);
    assert!((q[0] - 1.0).abs() < 1e-15 && (q[1] - 0.02).abs() < 1e-15 && q[2].abs() < 1e-15, "{q:?}");
}

/// ‖Yᵢ‖² is the largest along the reference over [0, duration] and no further: over
/// the first second the envelope 1 − e^{−2t³} is still rising, so the largest row
/// norms are near its end and later times would give larger ones.
#[test]
fn the_regressor_row_norms_cover_the_whole_reference() {
    // No offsets: the motion grows with the envelope (b ≠ 0 would peak during its rise).
    let reference = PaperTrajectory::new(SVector::zeros(), SVector::from([0.2, 0.2, 0.02, 0.3]), SVector::from([1.5, 2.0, 1.5, 2.0]));
    let beta = ScaraRrpr::nominal_base_parameters();
    let flexible = FlexibleParameters::uniform(100.0, 0.1, 0.1);
    let d = DesignModel::of::<ScaraRrpr, 12>(&beta, flexible, &SCARA_RANGES, &reference, 1.0);
    let fine = (0..=1000).fold(SVector::<f64, 4>::zeros(), |m, k| {
        let r = fjr_controller::ReferenceTrajectory::jet(&reference, k as f64 * 1e-3);
        let y = ScaraRrpr::regressor(&r[0], &r[1], &r[1], &r[2]);
        m.sup(&SVector::from_fn(|i, _| y.row(i).norm_squared()))
    });
    for i in 0..4 {
        let (got, want) = (d.regressor_row_norm2[i], fine[i]);
        assert!(got <= want * (1.0 + 1e-12) && got > 0.95 * want, "row {i}: {got} against {want} on a 1 ms grid");
    }
}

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
    DesignModel { link_inertia: SVector::from([m, 2.0 * m, 0.01 * m]), effective_inertia: SVector::from([m, m, 0.01 * m]), flexible: FlexibleParameters::uniform(k, j, 0.1), link_friction: SVector::zeros(), regressor_row_norm2: SVector::from([1.0, 0.0, 100.0]) }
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
    }
}

#[test]
fn the_loops_sit_where_the_design_says() {
    // The rig's joint 2: K = 4.21, J = 0.217, M̄ = 0.0091 → ωⱼ ≈ 22 rad/s.
    let d = DesignModel { link_inertia: SVector::from([0.0091]), effective_inertia: SVector::from([0.0091]), flexible: FlexibleParameters::uniform(4.212811, 0.216776, 0.1), link_friction: SVector::zeros(), regressor_row_norm2: SVector::from([1.0]) };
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
    let stiff = DesignModel { link_inertia: SVector::from([0.01]), effective_inertia: SVector::from([0.01]), flexible: FlexibleParameters::uniform(2e4, 0.1, 0.1), link_friction: SVector::zeros(), regressor_row_norm2: SVector::from([1.0]) };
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

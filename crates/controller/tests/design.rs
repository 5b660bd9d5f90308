//! The model-derived default gains are valid gains for every controller they serve,
//! and the configurations they are designed from cover the joint ranges. (That they
//! make the loops converge is shown by `fjr simulate` on the SCARA:
//! `crates/cli/tests/experiment.rs`, and for every shipped robot in `docs/gains.md`.)

use fjr_controller::design::spread_configuration;
use fjr_controller::{AjtfGains, AnnGains, DesignModel, FlexibleParameters};
use nalgebra::SVector;

fn model(k: f64, j: f64, m: f64) -> DesignModel<3> {
    DesignModel { link_inertia: SVector::from([m, 2.0 * m, 0.01 * m]), flexible: FlexibleParameters::uniform(k, j, 0.1) }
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
    let d = DesignModel { link_inertia: SVector::from([0.0091]), flexible: FlexibleParameters::uniform(4.212811, 0.216776, 0.1) };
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
    let stiff = DesignModel { link_inertia: SVector::from([0.01]), flexible: FlexibleParameters::uniform(2e4, 0.1, 0.1) };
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

//! Property 1 (M symmetric positive definite; λmin, λmax over the workspace, eq (8)),
//! Property 2 (kC1 of eq (9)) and the reference-speed bound, beside the constants
//! printed in Sec. 5.1.

use fjr_codegen::derive::derive;
use fjr_codegen::numeric::NumericDynamics;
use fjr_numeric::testing::{robot_model, state};
use fjr_robots::{visit_every_robot, RigidDynamics};
use fjr_verification::constants::{
    christoffel_bound_range, christoffel_bounds, coriolis_gain, coriolis_gain_at_any, coriolis_gain_survey, mass_eigenvalue_range,
    frobenius_certificate, reference_speed,
};
use fjr_verification::identities::{is_symmetric_positive_definite_dyn, WorstMassDefiniteness};
use fjr_verification::conditions::Constants;
use fjr_verification::rig::{beta, configuration, trajectory, Rig, JOINT_LIMIT, RUN_END};
use fjr_verification::rounds_to;
use nalgebra::{DMatrix, SVector};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

const WS: (f64, f64) = (-JOINT_LIMIT, JOINT_LIMIT);

#[test]
fn mass_is_spd_on_every_shipped_robot() {
    for (robot, ratio) in visit_every_robot(&mut WorstMassDefiniteness { cases: 64, seed: 1 }) {
        println!("{robot:<14} min λmin{{M}}/λmax{{M}} over 64 random q: {ratio:.3e}");
        assert!(ratio > 0.0, "{robot}: M not SPD (or not symmetric)");
    }
}

proptest! {
    #![proptest_config(Config { cases: 12, ..Config::default() })]
    /// Random trees: the engine's M is SPD and equals the Featherstone oracle's CRBA.
    #[test]
    fn mass_is_spd_on_random_trees((model, s) in robot_model(1..=3).prop_flat_map(|m| { let n = m.dof(); (Just(m), state(n)) })) {
        let dynamics = derive(&model).expect("random trees derive");
        let engine = NumericDynamics::new(&dynamics).evaluate(&dynamics.nominal, &s.q, &s.qd, &s.qd, &s.qdd);
        let n = model.dof();
        let m = DMatrix::from_fn(n, n, |i, j| engine.mass[i][j]);
        prop_assert!(is_symmetric_positive_definite_dyn(&m, 1e-10), "engine M not SPD: {m}");
        let oracle = fjr_numeric::mass_matrix(&model, &s.q);
        prop_assert!((&m - &oracle).amax() <= 1e-9 * (1.0 + oracle.amax()), "engine {m} vs oracle {oracle}");
    }
}

#[test]
fn rig_inertia_eigenvalues_over_the_workspace() {
    let b = beta();
    // q1 does not enter M: the sweep over q2 alone covers the workspace.
    let (m0, m1) = (Rig::mass_matrix(&b, &SVector::from([0.0, 0.3])), Rig::mass_matrix(&b, &SVector::from([1.2, 0.3])));
    assert_eq!(m0, m1);
    let (min, max) = mass_eigenvalue_range::<Rig, 2, 5>(&b, configuration, WS);
    let printed = Constants::printed();
    println!("λmin{{M}} = {:.6} at q2 = {:.4} (paper {}), λmax{{M}} = {:.6} at q2 = {:.4} (paper {})", min.value, min.at, printed.mass_min, max.value, max.at, printed.mass_max);
    // Finding: both printed values are Table 1's, to the printed 4 decimals (at q2 = 0).
    assert!((min.value - printed.mass_min).abs() < 5e-5, "λmin {}", min.value);
    assert!((max.value - printed.mass_max).abs() < 5e-5, "λmax {}", max.value);
    // Eq (8) at random q2 and x: the extremes bound the Rayleigh quotient.
    let mut runner = TestRunner::default();
    runner
        .run(&(WS.0..WS.1, -1.0..1.0f64, -1.0..1.0f64), |(q2, a, c)| {
            let x = SVector::from([a, c]);
            let quotient = x.dot(&(Rig::mass_matrix(&b, &configuration(q2)) * x)) / x.norm_squared();
            prop_assert!(quotient >= min.value * (1.0 - 1e-12) && quotient <= max.value * (1.0 + 1e-12));
            Ok(())
        })
        .unwrap();
}

#[test]
fn rig_kc1_tight_value_analytic_bound_and_the_papers() {
    let b = beta();
    let tight = coriolis_gain::<Rig, 5>(&b, configuration, WS);
    let (frobenius, paper_style) = christoffel_bound_range::<Rig, 2, 5>(&b, configuration, WS);
    println!(
        "kC1: tight {:.6} (q2 = {:.4}), Christoffel Frobenius bound {:.6}, n²·max|c_ijk| {:.6}, paper {}",
        tight.value, tight.at, frobenius.value, paper_style.value, Constants::printed().kc1
    );
    assert!(tight.value <= frobenius.value * (1.0 + 1e-9), "the analytic bound must bound the tight value");
    assert!(frobenius.value <= paper_style.value, "Frobenius is the finer bound");
    // Finding: the printed 0.0703 is n²·max|c_ijk| = 4θ2, a valid but loose bound.
    assert!((paper_style.value - Constants::printed().kc1).abs() < 5e-5);
    assert!((paper_style.value - 4.0 * b[1]).abs() < 1e-12, "n²·max|c_ijk| = 4θ2");
    assert!(tight.value < 0.5 * Constants::printed().kc1);
    assert!(rounds_to(tight.value, "0.028910") && rounds_to(tight.at.abs(), "1.5708"), "tight {tight:?}");
    assert!(rounds_to(frobenius.value, "0.035160") && rounds_to(paper_style.value, "0.070320"), "{frobenius:?} {paper_style:?}");
    // Eq (9) with the tight constant at random (q2, x, y); the bound is attained.
    let mut runner = TestRunner::new(Config { cases: 512, ..Config::default() });
    runner
        .run(&(WS.0..WS.1, prop::array::uniform4(-1.0..1.0f64)), |(q2, [a, c, d, e])| {
            let (x, y) = (SVector::from([a, c]), SVector::from([d, e]));
            let lhs = (Rig::coriolis_matrix(&b, &configuration(q2), &x) * y).norm();
            prop_assert!(lhs <= tight.value * x.norm() * y.norm() * (1.0 + 1e-9) + 1e-15);
            prop_assert!(lhs <= christoffel_bounds::<Rig, 2, 5>(&b, &configuration(q2)).0 * x.norm() * y.norm() * (1.0 + 1e-12) + 1e-15);
            Ok(())
        })
        .unwrap();
}

#[test]
fn rig_reference_speed_bound() {
    let speed = reference_speed(&trajectory(), RUN_END);
    println!("sup ‖q̇ld‖ on [0, 50] s = {:.6} at t = {:.4} s (paper ≤ {})", speed.value, speed.at, Constants::printed().speed);
    // Finding: the printed bound is the supremum rounded *down* to 4 decimals, so as a
    // bound it is exceeded by ~3e-5 near t = 0.697 s (harmless for (67)–(69)).
    assert!((speed.value - Constants::printed().speed).abs() < 5e-5, "tight to the printed digits");
    assert!(speed.value > Constants::printed().speed, "the printed value is rounded down");
    assert!(rounds_to(speed.value, "2.125931") && rounds_to(speed.at, "0.697"), "{speed:?}");
    assert!(rounds_to(speed.value - Constants::printed().speed, "3e-5"), "exceeded by {}", speed.value - Constants::printed().speed);
}

#[test]
fn kc1_any_n_method_reproduces_the_rigs_sweep() {
    // The alternating maximization of `coriolis_gain_at_any` (used for every robot by
    // `summary::property2_all`) equals the rig's 2-D direction sweep, and its sampled
    // survey finds the same supremum (q1 does not enter M).
    let sweep = coriolis_gain::<Rig, 5>(&beta(), configuration, WS);
    let at_sweep = coriolis_gain_at_any::<Rig, 2, 5>(&beta(), &configuration(sweep.at), 4, 1);
    let survey = coriolis_gain_survey::<Rig, 2, 5>(&beta(), (16, 1), 1);
    println!("rig kC1: sweep {:.6}, alternating maximization there {at_sweep:.6}, sampled survey {:.6}", sweep.value, survey.tight);
    assert!((at_sweep - sweep.value).abs() < 1e-9 * sweep.value);
    assert!((survey.tight - sweep.value).abs() < 1e-6 * sweep.value);
}

#[test]
fn rig_kc1_certified_bound() {
    // ‖c(0, q2)‖_F² is a trigonometric polynomial of degree ≤ 4 in q2 (revolute
    // joints); the certificate bounds its supremum over every q2, not just a grid.
    let cert = frobenius_certificate::<Rig, 2, 5>(&beta(), configuration, 512, 4);
    let sampled = christoffel_bound_range::<Rig, 2, 5>(&beta(), configuration, WS).0.value;
    println!("rig: certified sup_q ‖c(q)‖_F ≤ {:.6} (high-degree DFT residue {:.1e}); sampled on the workspace {sampled:.6}; paper kC1 {}", cert.bound, cert.high_degree, Constants::printed().kc1);
    assert!(cert.high_degree < 1e-12, "not a trigonometric polynomial of degree ≤ 4: {}", cert.high_degree);
    assert!(cert.bound >= sampled && cert.bound < sampled * (1.0 + 1e-3));
    // MISPRINTS.md: "certified ≤ 0.035166" (the certificate is 0.0351653).
    assert!(cert.bound <= 0.035166 && rounds_to(cert.bound, "0.0351653"), "certified bound {}", cert.bound);
    // Hence the printed kC1 = 0.0703 is a valid (rigorous) constant for (9).
    assert!(cert.bound < Constants::printed().kc1);
}

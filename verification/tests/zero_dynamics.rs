//! V2 of (59) along the zero dynamics (56)–(58) with the true model: the re-derived
//! V̇2 equals the numerically differentiated V2 (the printed (63) does not), V̇2 ≤ the
//! bound (64) ≤ 0 inside B_r, and the initial parameter error of Sec. 5.1 is far
//! outside the level set the proof needs.

use fjr_controller::ReferenceTrajectory;
use fjr_verification::conditions::Config;
use fjr_verification::constants::rig_constants;
use fjr_verification::rig::trajectory;
use fjr_verification::zero_dynamics::{join, ZeroDynamics};
use nalgebra::SVector;

fn system() -> ZeroDynamics<impl ReferenceTrajectory<2>> {
    ZeroDynamics::new(Config::paper(), trajectory())
}

#[test]
fn v2_derivative_matches_closed_form() {
    let z = system();
    let sampled = z.worst_rate_mismatch(200, 1);
    assert!(sampled <= 1e-6, "re-derived V̇2 off the numerical derivative by {sampled} (relative)");
    let mut worst = 0.0f64;
    let mut printed_off = 0usize;
    // The printed (63) (+η3ᵀKβ2⁻¹α2η3) is off at every state with η3 ≠ 0.
    for k in 0..50 {
        let t = 0.5 + k as f64;
        let e = SVector::from([0.01 * (k as f64).sin(), 0.01]);
        let x = join(e, e * 0.5, e, SVector::zeros());
        let (closed, numeric, printed) = (z.v2_rate(t, &x), z.numeric_rate(t, &x, 1e-5), z.v2_rate_printed(t, &x));
        worst = worst.max((closed - numeric).abs() / closed.abs());
        if (printed - numeric).abs() > 0.1 * numeric.abs() {
            printed_off += 1;
        }
    }
    println!("V̇2: worst relative mismatch of the derived form {worst:.2e}; printed (63) off at {printed_off}/50 states");
    assert_eq!(printed_off, 50);
}

#[test]
fn v2_rate_nonpositive_inside_the_ball() {
    let z = system();
    let r = z.radius();
    let (above, bound_max) = z.worst_in_ball(500, 1);
    assert!(above <= 1e-15, "V̇2 above the bound (64) by {above}");
    assert!(bound_max <= 0.0, "bound (64) {bound_max} positive inside B_r");
    let mut worst_margin = f64::NEG_INFINITY;
    // Margin of the bound at the rim of the ball (where Q loses definiteness).
    for k in 0..200 {
        let t = 0.25 * k as f64;
        let e = SVector::from([(k as f64).cos(), (k as f64).sin()]) * (r / 3f64.sqrt());
        worst_margin = worst_margin.max(z.v2_rate(t, &join(e, e, e, SVector::zeros())));
    }
    println!("r of (67) = {r:.6}; largest V̇2 on ‖η‖ = r: {worst_margin:.3e}");
    assert!(worst_margin <= 0.0);
}

#[test]
fn initial_parameter_error_is_outside_the_guaranteed_level() {
    // Theorem 1 is stated for η(0) ∈ B_r, but V2 contains ½θ̃ᵀΓ⁻¹θ̃: the proof covers
    // only {V2 < ½λmin{P}r²} ⊂ B_r. With θ̂(0) = 0 (Sec. 5.1) θ̃(0) = θ alone puts
    // V2(0) far above that level, for the printed and the recomputed constants.
    for (label, config) in [("printed", Config::paper()), ("recomputed", Config { constants: rig_constants(), ..Config::paper() })] {
        let z = ZeroDynamics::new(config, trajectory());
        let x0 = join(SVector::zeros(), SVector::zeros(), SVector::zeros(), z.theta());
        let (v0, level) = (z.v2(0.0, &x0), z.guaranteed_level());
        println!("{label}: V2(0) with θ̂(0) = 0: {v0:.4e}; guaranteed level ½λmin{{P}}r²: {level:.4e}");
        assert!(v0 > level, "V2(0) = {v0} inside the guaranteed level {level}");
    }
}

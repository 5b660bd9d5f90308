//! V2 of (59) along the zero dynamics (56)–(58) with the true model: the re-derived
//! V̇2 equals the numerically differentiated V2 (the printed (63) does not), V̇2 ≤ the
//! bound (64) ≤ 0 inside B_r, and the initial parameter error of Sec. 5.1 is far
//! outside the level set the proof needs.

use fjr_verification::rig::paper_conditions;
use fjr_controller::{PaperTrajectory, ReferenceTrajectory};
use fjr_verification::conditions::Config;
use fjr_verification::rig::rig_constants;
use fjr_verification::rig::trajectory;
use fjr_verification::zero_dynamics::{join, State, ZeroDynamics};
use fjr_verification::rounds_to;
use nalgebra::{SMatrix, SVector};

fn system() -> ZeroDynamics<impl ReferenceTrajectory<2>> {
    ZeroDynamics::new(paper_conditions(), trajectory())
}

/// The re-derived V̇2 equals the central difference of V2 along the true model's flow
/// (to 1e-8 relative at 200 random states, 1e-10 at 50 states near the reference); the
/// printed (63) is off at every one of the 50 (η3 ≠ 0); and with the printed sign of
/// (48) (θ̃̇ = +ΓΦᵀK(γη1 + η2)) the θ̃ terms do not cancel: the difference quotient along
/// that flow is off the derived V̇2 by more than 1e-4 relative at each of 50 states with
/// θ̃ ≠ 0 (the derived form agrees to 1e-10 there).
#[test]
fn v2_derivative_matches_closed_form() {
    let z = system();
    let sampled = z.worst_rate_mismatch(200, 1);
    assert!(sampled <= 1e-8, "re-derived V̇2 off the numerical derivative by {sampled} (relative)");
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
    assert!(worst < 1e-10, "{worst}");
    assert_eq!(printed_off, 50);
    let mut least_off = f64::INFINITY;
    for k in 0..50 {
        let t = 0.5 + k as f64;
        let e = SVector::from([0.01 * (k as f64).sin(), 0.01]);
        let theta = SVector::from_fn(|i, _| 0.01 * ((i + k) as f64).cos());
        let x = join(e, e * 0.5, e, theta);
        let mut f = z.rate(t, &x);
        let mut theta_rate = f.fixed_rows_mut::<7>(6);
        theta_rate.neg_mut();
        let h = 1e-5;
        let numeric = (z.v2(t + h, &(x + f * h)) - z.v2(t - h, &(x - f * h))) / (2.0 * h);
        let off = (numeric - z.v2_rate(t, &x)).abs() / z.v2_rate(t, &x).abs();
        least_off = least_off.min(off);
    }
    println!("with the printed sign of (48) the difference quotient is off the derived V̇2 by ≥ {least_off:.2e} (relative)");
    assert!(least_off > 1e-4, "the printed sign of (48) leaves the θ̃ terms cancelled: {least_off}");
}

/// The paper's gains with β1 = diag(0.5, 2.4), β2 = diag(0.8, 0.8) (α1 = γβ1), where
/// the printed P33 = λmin{K}λmin{β2}/λmin{β1} and Q33 = λmin{K}λmin{α2}/λmax{β2} exceed
/// the true λmin{Kβ1⁻¹β2}, λmin{Kβ1⁻¹α2} (with the paper's gains P33 printed equals
/// the true value). At η = (0, 0, (0, 0.01)), θ̃ = 0: V2 lies below ½P33‖η3‖² with the
/// printed P33 and above it with the derived (/λmax{β1}); the true V̇2 (= the difference
/// quotient along the flow) lies above −Q33‖η3‖² with the printed Q33, below it with
/// the derived.
#[test]
fn printed_p33_and_q33_are_not_bounds() {
    let mut config = paper_conditions();
    let o = &mut config.gains.output;
    o.beta1 = SMatrix::from_diagonal(&SVector::from([0.5, 2.4]));
    o.beta2 = SMatrix::from_diagonal(&SVector::from([0.8, 0.8]));
    o.alpha1 = o.beta1 * config.gains.gamma;
    let (b1, b2, a2) = (o.beta1.diagonal(), o.beta2.diagonal(), o.alpha2.diagonal());
    let k = config.flexible.k;
    let p33_printed = k.min() * b2.min() / b1.min();
    let q33_printed = k.min() * a2.min() / b2.max();
    assert!(p33_printed > k.component_mul(&b2).component_div(&b1).min(), "printed P33 is a lower bound here");
    assert!(q33_printed > k.component_mul(&a2).component_div(&b1).min(), "printed Q33 is a lower bound here");
    let z = ZeroDynamics::new(config, trajectory());
    let e3 = SVector::from([0.0, 0.01]);
    let x = join(SVector::zeros(), SVector::zeros(), e3, SVector::zeros());
    let (v2, n2) = (z.v2(1.0, &x), e3.norm_squared());
    let (p33, q33) = (z.p_matrix()[(2, 2)], z.q_matrix(0.0)[(2, 2)]);
    println!("P33 printed {p33_printed:.4}, derived {p33:.4}; Q33 printed {q33_printed:.4}, derived {q33:.4}; V2 {v2:.4e}");
    let stated = [(p33_printed, "6.7405"), (p33, "1.4043"), (k.component_mul(&b2).component_div(&b1).min(), "1.4043"), (q33_printed, "52.6601"), (q33, "17.5534")];
    assert!(stated.iter().all(|(v, t)| rounds_to(*v, t)), "{stated:?}");
    // With the paper's gains the printed P33 equals the true λmin{Kβ1⁻¹β2}.
    let paper = paper_conditions().gains.output;
    let (pb1, pb2) = (paper.beta1.diagonal(), paper.beta2.diagonal());
    assert!((k.min() * pb2.min() / pb1.min() - k.component_mul(&pb2).component_div(&pb1).min()).abs() < 1e-12);
    assert!(v2 < 0.5 * p33_printed * n2 && v2 >= 0.5 * p33 * n2 * (1.0 - 1e-12), "V2 {v2}");
    let (rate, numeric) = (z.v2_rate(1.0, &x), z.numeric_rate(1.0, &x, 1e-5));
    assert!((rate - numeric).abs() < 1e-6 * rate.abs(), "{rate} vs {numeric}");
    assert!(rate > -q33_printed * n2 && rate <= -q33 * n2 * (1.0 - 1e-12), "V̇2 {rate}");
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
    for (label, config) in [("printed", paper_conditions()), ("recomputed", Config { constants: rig_constants(), ..paper_conditions() })] {
        let z = ZeroDynamics::new(config, trajectory());
        let x0 = join(SVector::zeros(), SVector::zeros(), SVector::zeros(), z.theta());
        let (v0, level) = (z.v2(0.0, &x0), z.guaranteed_level());
        println!("{label}: V2(0) with θ̂(0) = 0: {v0:.4e}; guaranteed level ½λmin{{P}}r²: {level:.4e}");
        assert!(v0 > level, "V2(0) = {v0} inside the guaranteed level {level}");
        let stated_level = if label == "printed" { "5.7e-7" } else { "1.9e-2" };
        assert!(rounds_to(v0, "0.120") && rounds_to(level, stated_level), "{label}: V2(0) {v0}, level {level}");
    }
}

/// The part of Theorem 1 the proof covers: from inside the guaranteed level set —
/// θ̂(0) = θ (θ̃(0) = 0) and η(0) with V2(0) = ½ · ½λmin{P}r² (printed constants) —
/// along the zero dynamics (56)–(58) with the true model (RK4, 1 ms, 50 s from
/// t = 0.5 s) V2 never increases (beyond rounding), η stays in B_r, and η → 0:
/// ‖η‖ falls below 5 % of ‖η(0)‖ (4.2 %; the θ̃ the adaptation picks up slows the
/// decay: 5.4 % at 25 s) and keeps falling.
#[test]
fn v2_decreases_and_eta_vanishes_from_inside_the_guaranteed_level() {
    let z = system();
    let direction = join(SVector::from([1.0, -0.5]), SVector::from([-0.3, 0.8]), SVector::from([0.6, 0.2]), SVector::zeros());
    let t0 = 0.5;
    let scale = (0.5 * z.guaranteed_level() / z.v2(t0, &direction)).sqrt();
    let mut x = direction * scale;
    let (v0, eta0) = (z.v2(t0, &x), ZeroDynamics::<PaperTrajectory<2>>::eta_norm(&x));
    let (h, steps) = (1e-3, 50_000);
    let (mut prev, mut worst_increase, mut largest_eta, mut eta_half) = (v0, f64::NEG_INFINITY, eta0, f64::NAN);
    for k in 0..steps {
        let t = t0 + k as f64 * h;
        x = fjr_plant::rk4_step(&mut |t, x: &State| z.rate(t, x), t, &x, h);
        let v = z.v2(t + h, &x);
        worst_increase = worst_increase.max(v - prev);
        prev = v;
        let eta = ZeroDynamics::<PaperTrajectory<2>>::eta_norm(&x);
        largest_eta = largest_eta.max(eta);
        if k == steps / 2 {
            eta_half = eta;
        }
    }
    let eta_end = ZeroDynamics::<PaperTrajectory<2>>::eta_norm(&x);
    println!("V2 {v0:.3e} → {prev:.3e} (level {:.3e}), largest step increase {worst_increase:.2e}; ‖η‖ {eta0:.3e} → {eta_half:.3e} (25 s) → {eta_end:.3e}, max {largest_eta:.3e}, r = {:.4}", z.guaranteed_level(), z.radius());
    assert!(v0 < z.guaranteed_level() && eta0 < z.radius());
    assert!(worst_increase <= 1e-12 * v0, "V2 increased by {worst_increase}");
    assert!(largest_eta < z.radius(), "left B_r: {largest_eta}");
    assert!(eta_end < 5e-2 * eta0 && eta_end < eta_half, "η does not vanish: {eta0} → {eta_half} → {eta_end}");
}

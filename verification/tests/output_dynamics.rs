//! V1 of (51) along the output dynamics (49)–(50), on a synthetic plant with an exact
//! ideal W (see `fjr_verification::output_dynamics`), what the printed steps get
//! wrong, and V1 along the rig's NAC closed loop with an estimated W
//! (`fjr_verification::rig_output`).

use fjr_verification::rig::paper_conditions;
use fjr_controller::NacGains;
use fjr_verification::conditions::{evaluate, Config};
use fjr_verification::output_dynamics::{OutputLoop, OutputState, Weights};
use fjr_verification::rig::RUN_END;
use fjr_verification::rig_output::{analyse, record, V1OnRig};
use fjr_verification::rounds_to;
use nalgebra::SVector;

fn initial() -> OutputState {
    OutputState { y: SVector::from([0.3, -0.2]), w: Weights::zeros() }
}

#[test]
fn v1_rate_matches_closed_form() {
    let sys = OutputLoop::example(0.3);
    let mut x = initial();
    let (h, mut worst) = (1e-6, 0.0f64);
    for k in 0..200 {
        let t = 0.01 * k as f64;
        x.w += Weights::from_fn(|i, j| 0.01 * ((i + 3 * j + k) as f64).sin());
        let f = sys.rate(t, &x);
        // Eq (49) as read is exactly what (37) + (38) give.
        assert!((f.y - sys.rate_eq49(t, &x)).amax() < 1e-12);
        let at = |s: f64| OutputState { y: x.y + f.y * s, w: x.w + f.w * s };
        let numeric = (sys.v1(&at(h)) - sys.v1(&at(-h))) / (2.0 * h);
        let closed = sys.v1_rate(&x);
        worst = worst.max((numeric - closed).abs() / closed.abs());
    }
    println!("V̇1 closed form vs numeric: worst relative mismatch {worst:.2e}");
    assert!(worst < 1e-10, "{worst}");
}

#[test]
fn v1_non_increasing_and_y_converges() {
    // ‖W‖_F = 0.3 < 0.3266, the derived (54) with ε̄ = 0.
    let sys = OutputLoop::example(0.3);
    let config = Config { ideal_weight_norm: sys.ideal.norm(), ..paper_conditions() };
    assert!(evaluate(&config).iter().filter(|r| r.name.starts_with("(54)")).all(|r| r.holds));
    let run = sys.simulate(&initial(), 1e-4, 200_000);
    let (v0, v1) = run.v1_first_last;
    let (_, y_half, y_end) = run.y_norms;
    println!("V1: {v0:.4e} → {v1:.4e}; largest step increase {:.2e}; largest V̇1 {:.2e}; ‖y(20 s)‖ = {y_end:.2e}", run.worst_increase, run.worst_rate);
    assert!(run.worst_rate <= 0.0, "V̇1 > 0 at a sample");
    // Steps across y_i = 0 (the discontinuous sign) may add O(h²) rounding.
    assert!(run.worst_increase <= 1e-9 * v0, "V1 increased by {}", run.worst_increase);
    // y → 0 (Barbalat): below 1 % of ‖y(0)‖ and still shrinking between 10 s and 20 s.
    assert!(y_end < 1e-2 * initial().y.norm() && y_end < y_half, "y: {y_half} at 10 s, {y_end} at 20 s");
}

/// ‖W‖_F² between 4λmin{α}λmin{Δ}/κ = 0.1067 and 4λmax{α}λmax{Δ}/κ = 0.12 (the
/// interval's ends found by the rows of (54) switching): the printed (54) holds, the
/// derived fails, and V̇1 > 0 at y = (0, s), W̃ = W/2.
#[test]
fn printed_condition_54_admits_increasing_v1() {
    let holds = |w2: f64, prefix: &str| {
        let rows = evaluate(&Config { ideal_weight_norm: w2.sqrt(), ..paper_conditions() });
        rows.iter().find(|r| r.name.starts_with(prefix)).expect("a (54) row").holds
    };
    let (derived, printed) = ("(54) derived: λmin", "(54) as printed");
    assert!(holds(0.10665, derived) && !holds(0.10668, derived), "derived (54) switches at 0.1067");
    assert!(holds(0.11995, printed) && !holds(0.12005, printed), "printed (54) switches at 0.12");
    let sys = OutputLoop::example(0.113f64.sqrt());
    let rows = evaluate(&Config { ideal_weight_norm: sys.ideal.norm(), ..paper_conditions() });
    assert!(rows.iter().find(|r| r.name.starts_with("(54) as printed")).is_some_and(|r| r.holds));
    assert!(rows.iter().find(|r| r.name.starts_with("(54) derived: λmin")).is_some_and(|r| !r.holds));
    let x = OutputState { y: SVector::from([0.0, 1e-3]), w: sys.ideal * 0.5 };
    let rate = sys.v1_rate(&x);
    println!("V̇1 at y = (0, 1e-3), W̃ = W/2: {rate:.3e}");
    assert!(rate > 0.0);
}

/// After (51): V̇1 along the loop (the closed form, equal to the numerical
/// derivative) exceeds the printed bound −λmax{α}λmax{Kp0}‖y‖² − κ‖y‖(‖W̃‖ − ‖W‖)² −
/// (λmax{α}λmax{Δ} − κ‖W‖²/4)‖y‖ at y = (0, 1e-3), W̃ = W/2, for ‖W‖_F = 0.1 and 0.3,
/// while staying below the re-derived bound.
#[test]
fn printed_bound_after_51_is_not_an_upper_bound() {
    for norm in [0.1, 0.3] {
        let sys = OutputLoop::example(norm);
        let x = OutputState { y: SVector::from([0.0, 1e-3]), w: sys.ideal * 0.5 };
        let f = sys.rate(1.0, &x);
        let h = 1e-7;
        let at = |s: f64| OutputState { y: x.y + f.y * s, w: x.w + f.w * s };
        let numeric = (sys.v1(&at(h)) - sys.v1(&at(-h))) / (2.0 * h);
        let (rate, printed, derived) = (sys.v1_rate(&x), sys.v1_rate_bound_printed(&x), sys.v1_rate_bound(&x, 0.0));
        println!("‖W‖_F = {norm}: V̇1 {rate:.4e} (numeric {numeric:.4e}), printed bound {printed:.4e}, derived bound {derived:.4e}");
        assert!((rate - numeric).abs() < 1e-6 * rate.abs(), "{rate} vs {numeric}");
        assert!(rate > printed && rate <= derived + 1e-12 * derived.abs(), "V̇1 {rate}, printed {printed}, derived {derived}");
    }
}

/// Prints and checks V1 of (51) along the rig's NAC run of `seconds` from zero
/// tracking errors (θ̂(0) = 0, Ŵ(0) = 0, Sec. 5.1).
fn rig_v1(seconds: f64) -> V1OnRig {
    let run = record(NacGains::paper_rig(), &SVector::zeros(), seconds, 2);
    assert!(run.diverged_at.is_none(), "diverged at {:?}", run.diverged_at);
    let a = analyse(&run, 5.0);
    println!("V1 on the rig's NAC loop, {seconds} s, {} samples:", a.samples);
    println!("  W* (least squares of F of (37) on σ): ‖W*‖_F = {:.3} (derived (54) admits < {:.4})", a.ideal_norm, a.admissible_norm);
    println!("  ε = F − W*ᵀσ: max ‖ε‖ = {:.4}, RMS ‖ε‖ = {:.4} (RMS ‖F‖ = {:.4})", a.max_epsilon, a.rms_epsilon, a.rms_f);
    println!("  (54) holds at {:.2} % of samples; no W satisfies it along the run: margin {:.4}", 100.0 * a.condition_54_fraction, a.unattainable_54_margin);
    println!("  V̇1 ≤ 0 at {:.2} % of samples (given (54): {:?}); worst V̇1 {:.4}; V1 {:.2} → {:.2}", 100.0 * a.decreasing_fraction, a.decreasing_given_54, a.worst_rate, a.v1_first_last.0, a.v1_first_last.1);
    println!("  V̇1 − Euler term (max {:.4}) vs the closed form with ε: max |Δ| = {:.4} (held torque, O(T)); difference quotient of the y term between its ends' derivatives at {:.3} % of periods", a.euler_term, a.worst_closed_form_mismatch, 100.0 * a.between_ends_fraction);
    println!("  bound with ‖ε(t)‖: closed form − bound ≤ {:.3e}; V̇1 − Euler − bound − one-period change ≤ {:.3e} (bound range {:.2})", a.worst_closed_form_excess, a.worst_bound_excess, a.bound_scale);
    println!("  RMS ‖y‖ first 5 s {:.4}, last 5 s {:.4}", a.y_rms_start_end.0, a.y_rms_start_end.1);
    // σ and y are rebuilt exactly as the NAC's (38) computes them.
    assert!(a.torque_residual < 1e-12, "torque residual {}", a.torque_residual);
    // (37) on the plant: by the mean value theorem the difference quotient of the y
    // term is its derivative yᵀα(F − τm) somewhere in the period; it lies between the
    // values at the two ends wherever that derivative is monotone over 1 ms and the
    // Euler jumps of θ̂ at the samples (which move y and F by O(TΓ)) are negligible:
    // measured at 99.5 % of periods (50 s), 99.8 % (200 s). A wrong F moves both ends
    // by yᵀαδ: with its Fvm q̇m term scaled by 0.9 the fraction drops to 11.8 %.
    assert!(a.between_ends_fraction > 0.99, "sandwich at {}", a.between_ends_fraction);
    // The ultimate-boundedness form: V̇1 ≤ the re-derived bound with ‖ε(t)‖ (+ the
    // Euler term and the one-period change of the held-torque derivative).
    assert!(a.worst_closed_form_excess <= 1e-9 * a.bound_scale, "closed form above its bound: {}", a.worst_closed_form_excess);
    assert!(a.worst_bound_excess <= 1e-9 * a.bound_scale, "V̇1 above its bound by {}", a.worst_bound_excess);
    a
}

#[test]
fn v1_on_the_rig_closed_loop() {
    let a = rig_v1(RUN_END);
    // Finding: (54) is unattainable on the rig — every W of admissible norm leaves an
    // ε larger than the derived (54) allows — so the paper's claim does not apply, and
    // indeed V1 is not non-increasing and y does not tend to zero within 50 s.
    assert_eq!(a.condition_54_fraction, 0.0);
    assert!(a.unattainable_54_margin > 0.0, "some W might satisfy (54): {}", a.unattainable_54_margin);
    assert!(a.worst_rate > 1.0 && a.decreasing_fraction < 0.9, "V1 non-increasing: {a:?}");
    assert!(a.y_rms_start_end.1 > 0.5 * a.y_rms_start_end.0, "y converges: {:?}", a.y_rms_start_end);
    // The numbers of MISPRINTS.md, "Sec. 5.1: (54) \"satisfied\" on the rig", at their
    // stated precision: ‖W‖_F < 0.3266 admitted, ε̄ ≤ 0.0089 at W = 0, missed by 2.97;
    // ‖W*‖_F = 39, max ‖ε‖ = 1.06; V̇1 ≤ 0 at 60 %, V1 3459 → 3463; RMS ‖y‖ 0.85, 1.08.
    let g = NacGains::paper_rig();
    let epsilon_at_zero = g.alpha.diagonal().min() * g.delta.diagonal().min() / g.alpha.diagonal().max();
    let stated = [
        (a.admissible_norm, "0.3266"),
        (epsilon_at_zero, "0.0089"),
        (a.unattainable_54_margin, "2.97"),
        (a.ideal_norm, "39"),
        (a.max_epsilon, "1.06"),
        (a.decreasing_fraction * 100.0, "60"),
        (a.v1_first_last.0, "3459"),
        (a.v1_first_last.1, "3463"),
        (a.y_rms_start_end.0, "0.85"),
        (a.y_rms_start_end.1, "1.08"),
    ];
    for (value, text) in stated {
        assert!(rounds_to(value, text), "{value} is not {text}");
    }
}

#[test]
#[ignore = "long run: cargo test -p fjr-verification -- --ignored"]
fn v1_on_the_rig_closed_loop_200_s() {
    let a = rig_v1(200.0);
    assert_eq!(a.condition_54_fraction, 0.0);
    assert!(a.unattainable_54_margin > 0.0);
}

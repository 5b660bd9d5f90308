//! Closed loops on the rig (Table 1, no sensor effects): the MB loop against the
//! linear normal form (32)–(33), and Theorem 1 — the NAC from initial tracking errors
//! inside and outside B_r of (67) (the runs of `fjr_verification::summary::theorem1`).

use fjr_verification::rig::paper_conditions;
use fjr_plant::JointState;
use fjr_controller::NacGains;
use fjr_verification::closed_loop::{mb_normal_form, nac_run_from_estimate};
use fjr_verification::conditions::radius;
use fjr_verification::rig::{trajectory, RUN_END};
use fjr_verification::rounds_to;
use fjr_verification::summary::{initial_errors, markdown, theorem1, theorem1_runs, Theorem1Run};
use fjr_verification::zero_dynamics::{join, ZeroDynamics};
use nalgebra::SVector;

#[test]
fn mb_closed_loop_matches_the_linear_normal_form() {
    let s0 = JointState { ql: SVector::from([0.05, -0.04]), qld: SVector::from([0.1, 0.0]), qm: SVector::from([0.02, 0.03]), qmd: SVector::zeros() };
    let samples = mb_normal_form(s0, &trajectory(), (0.5, 5.5), 1e-3, 100);
    let (mut worst, mut worst_printed) = (0.0f64, 0.0f64);
    for (_, simulated, linear, printed) in &samples {
        worst = worst.max((simulated - linear).amax());
        worst_printed = worst_printed.max((simulated - printed).amax());
    }
    println!("MB: max |ζ_sim − ζ_(32)–(33)| over 5 s = {worst:.2e}; with the printed Kp in (33): {worst_printed:.2e}");
    // MISPRINTS.md: to 1e-9 over 5 s; with the printed Kp off by more than 1 (8.0).
    assert!(worst < 1e-9, "normal form differs by {worst}");
    assert!(worst_printed > 1.0 && rounds_to(worst_printed, "8.0"), "printed (33): {worst_printed}");
}

/// Theorem 1 with θ̂(0) = 0 (Sec. 5.1): from ‖η(0)‖ = 0.5r, 0.99r (three directions
/// each, 50 s) no run diverges, every run leaves B_r (peak ‖x‖ > 10r; the peaks span
/// 0.72–0.79), and none tends to zero: max ‖q̃l‖ on 40–50 s spans 0.127–0.128 rad, and
/// max ‖x‖ there exceeds ‖x(0)‖ — the initial parameter error dominates (V2(0) is
/// outside the level set the proof needs, see zero_dynamics.rs).
#[test]
fn nac_from_inside_the_ball_leaves_it_and_does_not_converge() {
    let r = radius(&paper_conditions());
    let runs = theorem1_runs(true);
    println!("{}", markdown(&theorem1()[..2]));
    for run in &runs {
        assert!(run.diverged_at.is_none(), "{run:?}");
        assert!(run.peak > 10.0 * r && run.late > run.initial, "{run:?}");
    }
    let span = |f: fn(&Theorem1Run) -> f64| runs.iter().map(f).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let (peak, late) = (span(|x| x.peak), span(|x| x.late_link));
    assert!(rounds_to(peak.0, "0.72") && rounds_to(peak.1, "0.79"), "peaks {peak:?}");
    assert!(rounds_to(late.0, "0.127") && rounds_to(late.1, "0.128"), "late ‖q̃l‖ {late:?}");
}

/// Outside B_r (no claim of the paper): from 10r and 50r (three directions each,
/// 50 s) 5 of the 6 runs diverge (‖x‖ > 10), and the divergence is detected.
#[test]
fn nac_from_outside_the_ball_five_of_six_diverge() {
    let runs = theorem1_runs(false);
    for run in &runs {
        println!("{run:?}");
    }
    assert_eq!(runs.iter().filter(|x| x.diverged_at.is_some()).count(), 5);
}

/// From inside the level set the proof covers — θ̂(0) = θ, ‖η(0)‖ = 1e-4 (V2(0) =
/// 1.4e-8 below ½λmin{P}r² = 5.7e-7) — the NAC loop does not diverge but does not
/// converge either: the errors grow to a peak ‖x‖ of 0.88 and max ‖q̃l‖ on 40–50 s is
/// 0.130 rad, as from θ̂(0) = 0. (Along the zero dynamics, y ≡ 0, the same start has
/// V2 decreasing and η → 0: zero_dynamics.rs.)
#[test]
fn nac_from_inside_the_guaranteed_level_set_does_not_converge() {
    let z = ZeroDynamics::new(paper_conditions(), trajectory());
    let x0 = initial_errors(1e-4, 1);
    let e = |i: usize| -> SVector<f64, 2> { x0.fixed_rows::<2>(2 * i).into() };
    let v2 = z.v2(0.0, &join(e(0), e(1), e(2), SVector::zeros()));
    assert!(v2 < z.guaranteed_level() && rounds_to(v2, "1.4e-8") && rounds_to(z.guaranteed_level(), "5.7e-7"), "V2(0) {v2}");
    let run = nac_run_from_estimate(NacGains::paper_rig(), &z.theta(), &trajectory(), &x0, RUN_END, 2);
    let late = run.times.iter().zip(&run.errors).filter(|(t, _)| **t >= 40.0).map(|(_, e)| e.fixed_rows::<2>(0).norm()).fold(0.0, f64::max);
    println!("θ̂(0) = θ, ‖η(0)‖ = 1e-4: max ‖x‖ {:.4}, max ‖q̃l‖ on 40–50 s {late:.4}, diverged {:?}", run.worst_after(0.0), run.diverged_at);
    assert!(run.diverged_at.is_none(), "diverged at {:?}", run.diverged_at);
    assert!(rounds_to(run.worst_after(0.0), "0.88") && rounds_to(late, "0.130"), "peak {}, late ‖q̃l‖ {late}", run.worst_after(0.0));
}

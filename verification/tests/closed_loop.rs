//! Closed loops on the rig (Table 1, no sensor effects): the MB loop against the
//! linear normal form (32)–(33), and Theorem 1 — the NAC from initial tracking errors
//! inside and outside B_r of (67). `cargo test -p fjr-verification -- --ignored`
//! runs the long sweep (`fjr_verification::summary::theorem1` with the full budget).

use fjr_controller::NacGains;
use fjr_plant::PlantState;
use fjr_verification::closed_loop::{mb_normal_form, nac_run};
use fjr_verification::conditions::{radius, Config};
use fjr_verification::rig::trajectory;
use fjr_verification::summary::{initial_errors, markdown, theorem1, Budget};
use nalgebra::SVector;

#[test]
fn mb_closed_loop_matches_the_linear_normal_form() {
    let s0 = PlantState { ql: SVector::from([0.05, -0.04]), qld: SVector::from([0.1, 0.0]), qm: SVector::from([0.02, 0.03]), qmd: SVector::zeros() };
    let samples = mb_normal_form(s0, &trajectory(), (0.5, 5.5), 1e-3, 100);
    let (mut worst, mut worst_printed) = (0.0f64, 0.0f64);
    for (_, simulated, linear, printed) in &samples {
        worst = worst.max((simulated - linear).amax());
        worst_printed = worst_printed.max((simulated - printed).amax());
    }
    println!("MB: max |ζ_sim − ζ_(32)–(33)| over 5 s = {worst:.2e}; with the printed Kp in (33): {worst_printed:.2e}");
    assert!(worst < 1e-7, "normal form differs by {worst}");
    assert!(worst_printed > 1e-3, "printed (33) indistinguishable: {worst_printed}");
}

#[test]
fn nac_from_inside_the_ball_stays_bounded_but_leaves_it() {
    // Finding: with θ̂(0) = 0 (Sec. 5.1) the initial parameter error dominates: from
    // ‖η(0)‖ < r the errors grow far beyond r (V2(0) is outside the level set the
    // proof needs, see zero_dynamics.rs), stay bounded and shrink slowly.
    let r = radius(&Config::paper());
    let mut rows = Vec::new();
    for seed in 1..=2 {
        let x0 = initial_errors(0.9 * r, seed);
        let run = nac_run(NacGains::paper_rig(), &trajectory(), &x0, 10.0, 2);
        assert!(run.diverged_at.is_none(), "diverged at {:?}", run.diverged_at);
        let (early, late) = (run.worst_after(0.0), run.worst_after(8.0));
        rows.push((seed, x0.norm(), early, late));
        assert!(early > 10.0 * r, "seed {seed}: stayed near B_r ({early})");
        assert!(late < early, "seed {seed}: late {late} vs peak {early}");
    }
    for (seed, x0, peak, late) in rows {
        println!("NAC inside B_r (r = {r:.4}): seed {seed} ‖x(0)‖ = {x0:.4}, max ‖x‖ {peak:.4}, max ‖x‖ on [8, 10] s {late:.4}");
    }
}

#[test]
#[ignore = "long sweep: cargo test -p fjr-verification -- --ignored"]
fn theorem1_sweep_inside_and_outside_the_ball() {
    let outcomes = theorem1(Budget::Full);
    println!("{}", markdown(&outcomes));
    assert!(outcomes.iter().all(|o| o.as_expected()));
}

//! One record per claim of docs/equations.md §6 / Sec. 4.3 ([`Outcome`]): the claim, the robots
//! and cases tried, the worst margin found and whether it holds, beside whether the
//! paper's claim is expected to hold (`MISPRINTS.md` documents the failures). Each
//! claim is one function of a [`Budget`], built from the checks of the other modules;
//! the tests (`tests/summary.rs`) run the quick budget, the `verify_summary` binary
//! (`cargo xtask verify --full`) the full one and prints [`markdown`] and
//! [`constants_markdown`].

use fjr_controller::NacGains;
use fjr_plant::JointState;
use fjr_robots::visit_every_robot;
use nalgebra::SVector;

use crate::closed_loop::{mb_normal_form, nac_run};
use crate::conditions::{evaluate, radius, Config, Constants};
use crate::constants::{christoffel_bound_range, coriolis_gain, mass_eigenvalue_range, reference_speed, NominalCoriolisSurvey};
use crate::identities::{WorstMassDefiniteness, WorstResiduals};
use crate::output_dynamics::{OutputLoop, OutputState, Weights};
use crate::rig::{beta, configuration, paper_conditions, rig_constants, trajectory, Rig, JOINT_LIMIT, PRINTED_KD_MIN, RUN_END};
use crate::rig_output::{analyse, record};
use crate::zero_dynamics::{join, ZeroDynamics};

/// How much each claim tries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Budget {
    /// Seconds in all: the default test run.
    Quick,
    /// The long sweeps of `cargo xtask verify --full`.
    Full,
}

impl Budget {
    fn pick<T>(self, quick: T, full: T) -> T {
        match self {
            Self::Quick => quick,
            Self::Full => full,
        }
    }
}

/// The outcome of one claim.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The claim, with its equation.
    pub claim: String,
    /// The robots and cases tried.
    pub cases: String,
    /// The worst margin found (≥ 0 iff the claim holds; its unit is the claim's).
    pub margin: f64,
    /// Whether the claim holds on every case tried.
    pub holds: bool,
    /// Whether the claim is expected to hold (`false`: a documented finding of
    /// `MISPRINTS.md`).
    pub expected: bool,
    /// Per-case details printed under the table.
    pub details: Vec<String>,
}

impl Outcome {
    fn new(claim: &str, cases: String, margin: f64, expected: bool) -> Self {
        Self { claim: claim.to_string(), cases, margin, holds: margin >= 0.0, expected, details: Vec::new() }
    }

    /// Whether the outcome is the expected one.
    pub fn as_expected(&self) -> bool {
        self.expected == self.holds
    }
}

/// The robots this build has, for an outcome's "cases".
fn robot_names() -> String {
    fjr_robots::generated::ENABLED.join(", ")
}

/// Property 1 (eq (8)): M symmetric positive definite on every generated robot; margin
/// min λmin{M}/λmax{M} over random q ∈ (−π, π)ⁿ.
pub fn property1(budget: Budget) -> Outcome {
    let cases = budget.pick(64, 4096);
    let mut worst = f64::INFINITY;
    let mut details = Vec::new();
    for (robot, r) in visit_every_robot(&mut WorstMassDefiniteness { cases, seed: 1 }) {
        details.push(format!("{robot}: min λmin/λmax {r:.3e}"));
        worst = worst.min(r);
    }
    let mut o = Outcome::new("Property 1 (8): M = Mᵀ > 0", format!("{} × {cases} q", robot_names()), worst, true);
    o.holds = worst > 0.0;
    o.details = details;
    o
}

/// The rig's λmin{M}, λmax{M} over the workspace equal the printed 0.0091, 0.2464 to
/// their 4 decimals; margin 5e-5 − the larger deviation.
pub fn rig_mass_extremes() -> Outcome {
    let (min, max) = mass_eigenvalue_range::<Rig, 2, 5>(&beta(), configuration, (-JOINT_LIMIT, JOINT_LIMIT));
    let p = Constants::printed();
    let dev = (min.value - p.mass_min).abs().max((max.value - p.mass_max).abs());
    Outcome::new("Sec. 5.1: λmin{M} = 0.0091, λmax{M} = 0.2464", "rig, q2 ∈ [−90°, 90°] (grid + golden section)".into(), 5e-5 - dev, true)
}

/// Property 2 (eq (9)) on the rig with the printed kC1 = 0.0703: margin 0.0703 − the
/// tight sup ‖C(q,x)y‖/(‖x‖‖y‖); details give the analytic Christoffel bounds.
pub fn property2_rig() -> Outcome {
    let ws = (-JOINT_LIMIT, JOINT_LIMIT);
    let tight = coriolis_gain::<Rig, 5>(&beta(), configuration, ws);
    let (frobenius, n2) = christoffel_bound_range::<Rig, 2, 5>(&beta(), configuration, ws);
    let mut o = Outcome::new(
        "Property 2 (9): ‖C(q,x)y‖ ≤ kC1‖x‖‖y‖, kC1 = 0.0703",
        "rig, q2 ∈ [−90°, 90°] × unit x (grid + golden section)".into(),
        Constants::printed().kc1 - tight.value,
        true,
    );
    o.details = vec![format!(
        "kC1: tight {:.6} (q2 = {:.4}), Christoffel–Frobenius bound {:.6}, n²·max|c_ijk| {:.6} (the printed value's form)",
        tight.value, tight.at, frobenius.value, n2.value
    )];
    o
}

/// The printed kC1 = 0.0703 certified as a valid constant for (9) on the rig, for every
/// q: margin 0.0703 − the certified sup ‖c(q)‖_F ([`crate::constants::frobenius_certificate`],
/// degree 4, 512 points); fails if T is not of degree ≤ 4.
pub fn property2_certificate() -> Outcome {
    let cert = crate::constants::frobenius_certificate::<Rig, 2, 5>(&beta(), configuration, 512, 4);
    let mut o = Outcome::new(
        "Property 2 (9): kC1 = 0.0703 valid for all q (certified bound)",
        "rig, ‖c(0, q2)‖_F² as a trig. polynomial of degree ≤ 4, 512 points".into(),
        Constants::printed().kc1 - cert.bound,
        true,
    );
    o.holds &= cert.high_degree < 1e-12;
    o.details = vec![format!("certified sup_q ‖c(q)‖_F ≤ {:.7}; DFT residue above degree 4: {:.1e}", cert.bound, cert.high_degree)];
    o
}

/// Property 2 (eq (9)) on every generated robot: the tight kC1 estimated by
/// [`crate::constants::coriolis_gain_survey`], checked against the per-q
/// Christoffel–Frobenius bound ‖c(q)‖_F at every q evaluated; margin min over robots
/// and q of (‖c(q)‖_F − the gain at q)/‖c(q)‖_F. The details list kC1 per robot (a
/// sampled supremum, not a bound over all q).
pub fn property2_all(budget: Budget) -> Outcome {
    let (samples, sweeps) = budget.pick((8, 1), (512, 3));
    let mut worst = f64::INFINITY;
    let mut details = Vec::new();
    for (robot, (tight, frobenius, bound_margin)) in visit_every_robot(&mut NominalCoriolisSurvey { budget: (samples, sweeps), seed: 1 }) {
        details.push(format!("{robot}: kC1 ≥ {tight:.5} (sampled sup), max ‖c(q)‖_F at the q tried {frobenius:.5}"));
        worst = worst.min(bound_margin / frobenius);
    }
    let mut o = Outcome::new(
        "Property 2 (9): sup ‖C(q,x)y‖ ≤ ‖c(q)‖_F (any n)",
        format!("{} × {samples} q + {sweeps} refinement sweeps", robot_names()),
        worst,
        true,
    );
    o.holds = worst >= -1e-12;
    o.details = details;
    o
}

fn identities_claim(budget: Budget, claim: &str, pick: fn(&crate::identities::Residuals) -> f64) -> Outcome {
    let cases = budget.pick(48, 2000);
    let mut worst = 0.0f64;
    let mut details = Vec::new();
    for (robot, residuals) in visit_every_robot(&mut WorstResiduals { cases, seed: 1 }) {
        let r = pick(&residuals);
        details.push(format!("{robot}: worst relative residual {r:.2e}"));
        worst = worst.max(r);
    }
    let mut o = Outcome::new(claim, format!("{} × {cases} states", robot_names()), 1e-9 - worst, true);
    o.details = details;
    o
}

/// Property 3 (eqs (10)–(11)) and the Christoffel form of C on every generated robot;
/// margin 1e-9 − the worst relative residual.
pub fn property3(budget: Budget) -> Outcome {
    identities_claim(budget, "Property 3 (10)–(11): Ṁ − 2C skew, Ṁ = C + Cᵀ", |r| r.skew.max(r.split).max(r.christoffel))
}

/// Assumption 1 (eq (12)): Yβ equals the dynamics and Φθ = K⁻¹Yβ on every generated
/// robot; margin 1e-9 − the worst relative residual.
pub fn assumption1(budget: Budget) -> Outcome {
    identities_claim(budget, "Assumption 1 (12): Yβ = dynamics, Φθ = K⁻¹Yβ", |r| r.regressor.max(r.scaled))
}

/// The printed ‖q̇ld‖ ≤ 2.1259 for (76)–(77) on [0, 50] s; margin 2.1259 − sup ‖q̇ld‖
/// (expected to fail by 3e-5: the supremum rounded down).
pub fn reference_speed_bound() -> Outcome {
    let s = reference_speed(&trajectory(), RUN_END);
    let mut o = Outcome::new("Sec. 5.1: ‖q̇ld‖ ≤ 2.1259", "(76)–(77), t ∈ [0, 50] s (1 ms grid + golden section)".into(), Constants::printed().speed - s.value, false);
    o.details = vec![format!("sup ‖q̇ld‖ = {:.6} at t = {:.4} s", s.value, s.at)];
    o
}

/// The gain conditions (52)–(54), (61), (67)–(69) for the paper's gains: one outcome
/// per row of [`evaluate`] with the printed constants and, for (54), the ε̄ = max ‖ε‖
/// and ‖W‖_F = ‖W*‖_F of the rig's NAC loop ([`crate::rig_output`], 50 s from x(0) = 0;
/// expected to fail, `MISPRINTS.md` "(54) satisfied on the rig"; the largest ‖W‖_F
/// the derived (54) admits with ε̄ = 0 is reported in the details); margin left −
/// right. Then the worst row with the recomputed constants (ε̄ = ‖W‖ = 0).
pub fn gain_conditions() -> Vec<Outcome> {
    let a = analyse(&record(NacGains::paper_rig(), &SVector::zeros(), RUN_END, 2), 5.0);
    let rig = Config { epsilon: a.max_epsilon, ideal_weight_norm: a.ideal_norm, ..paper_conditions() };
    let cases = format!("paper's gains, printed constants, ε̄ = {:.3}, ‖W‖_F = {:.2} (rig loop)", a.max_epsilon, a.ideal_norm);
    let mut out: Vec<Outcome> = evaluate(&rig)
        .into_iter()
        .map(|r| {
            let expected = !r.name.starts_with("(54)");
            let mut o = Outcome::new(&r.name, cases.clone(), r.left - r.right, expected);
            if !expected {
                o.details = vec![format!("{:.6} vs {:.6}; admissible with ε̄ = 0: ‖W‖_F < {:.4}", r.left, r.right, a.admissible_norm)];
            }
            o
        })
        .collect();
    let rows = evaluate(&Config { constants: rig_constants(), ..paper_conditions() });
    let worst = rows.iter().min_by(|a, b| (a.left - a.right).total_cmp(&(b.left - b.right))).expect("rows");
    let mut o = Outcome::new("(52)–(69) with the recomputed constants", "paper's gains, tight kC1, workspace λ's, sup ‖q̇ld‖, ε̄ = ‖W‖ = 0".into(), worst.left - worst.right, true);
    o.details = vec![format!("tightest row: {} ({:.6} vs {:.6})", worst.name, worst.left, worst.right)];
    out.push(o);
    out
}

/// V1 of (51) along the synthetic output loop (49)–(50) with an exact ideal W
/// (‖W‖_F = 0.3, (54) holds): V̇1 ≤ 0 and y → 0; margin −max V̇1 (and −∞ if ‖y‖ did
/// not fall below 1 % of ‖y(0)‖).
pub fn v1_synthetic(budget: Budget) -> Outcome {
    let seconds = budget.pick(20.0, 60.0);
    let sys = OutputLoop::example(0.3);
    let x0 = OutputState { y: SVector::from([0.3, -0.2]), w: Weights::zeros() };
    let run = sys.simulate(&x0, 1e-4, (seconds * 1e4) as usize);
    let converged = run.y_norms.2 < 1e-2 * run.y_norms.0;
    let margin = if converged { -run.worst_rate } else { f64::NEG_INFINITY };
    let mut o = Outcome::new("V1 (51) non-increasing, y → 0 (synthetic, exact W)", format!("‖W‖_F = 0.3, RK4 1e-4 s, {seconds} s"), margin, true);
    o.details = vec![format!("V1 {:.4e} → {:.4e}; ‖y‖ {:.2e} → {:.2e}", run.v1_first_last.0, run.v1_first_last.1, run.y_norms.0, run.y_norms.2)];
    o
}

/// V1 of (51) along the rig's NAC loop with the least-squares W* ([`crate::rig_output`]):
/// (a) the derived (54) attainable by some W along the run (margin −the unattainability
/// margin; expected to fail), (b) the ultimate-boundedness form V̇1 ≤ bound with
/// ‖ε(t)‖ (margin −excess/bound range; holds also needs the closed form below its
/// bound, the (37) sandwich at > 99 % of periods and no divergence), (c) y → 0
/// (margin 0.01 − RMS‖y‖ last/first 5 s; expected to fail: (54) is unattainable).
pub fn v1_rig(budget: Budget) -> Vec<Outcome> {
    let seconds = budget.pick(RUN_END, 200.0);
    let run = record(NacGains::paper_rig(), &SVector::zeros(), seconds, 2);
    let a = analyse(&run, 5.0);
    let cases = format!("rig, NAC paper gains, x(0) = 0, {seconds} s at 1 kHz");
    let mut attainable = Outcome::new("(54) attainable along the rig's loop (some W, ε̄ = max‖ε‖)", cases.clone(), -a.unattainable_54_margin, false);
    attainable.details = vec![format!(
        "W* = LS fit of F (37): ‖W*‖_F = {:.3} (admissible < {:.4}), max ‖ε‖ = {:.4}, RMS ‖ε‖ {:.4} of RMS ‖F‖ {:.4}; (54) holds at {:.1} % of samples",
        a.ideal_norm, a.admissible_norm, a.max_epsilon, a.rms_epsilon, a.rms_f, 100.0 * a.condition_54_fraction
    )];
    let mut bounded = Outcome::new(
        "V̇1 ≤ re-derived bound with ‖ε(t)‖ (rig, ultimate boundedness)",
        cases.clone(),
        -a.worst_bound_excess / a.bound_scale,
        true,
    );
    // The closed form meets its bound (both 0) at y = 0: checked to rounding instead.
    bounded.holds &= run.diverged_at.is_none() && a.worst_closed_form_excess <= 1e-9 * a.bound_scale && a.between_ends_fraction > 0.99;
    bounded.details = vec![format!(
        "V̇1 ≤ 0 at {:.1} % of samples, worst V̇1 {:.3}, V1 {:.1} → {:.1}; (37) sandwich at {:.2} % of periods",
        100.0 * a.decreasing_fraction, a.worst_rate, a.v1_first_last.0, a.v1_first_last.1, 100.0 * a.between_ends_fraction
    )];
    let (start, end) = a.y_rms_start_end;
    let mut y = Outcome::new("y → 0 along the rig's loop (RMS ‖y‖ of the last 5 s < 1 % of the first 5 s)", cases, 0.01 - end / start, false);
    y.holds &= run.diverged_at.is_none();
    y.details = vec![format!("RMS ‖y‖ first 5 s {start:.4}, last 5 s {end:.4}; diverged: {:?}", run.diverged_at)];
    vec![attainable, bounded, y]
}

/// The re-derived V̇2 (the module docs of [`crate::zero_dynamics`]) equals the
/// numerical derivative of V2 (59) along the zero dynamics; margin 1e-6 − the worst
/// relative mismatch.
pub fn v2_closed_form(budget: Budget) -> Outcome {
    let cases = budget.pick(200, 20_000);
    let z = ZeroDynamics::new(paper_conditions(), trajectory());
    Outcome::new("V̇2 of (59) re-derived = d/dt V2 (printed (63) is not)", format!("rig, {cases} random states, ‖η‖ ≲ 0.1"), 1e-6 - z.worst_rate_mismatch(cases, 1), true)
}

/// V̇2 ≤ −‖η‖ᵀQ‖η‖ ≤ 0 inside B_r ((64)–(67), printed constants); margin −max of
/// (V̇2 − bound, bound).
pub fn v2_sign_in_ball(budget: Budget) -> Outcome {
    let cases = budget.pick(500, 50_000);
    let z = ZeroDynamics::new(paper_conditions(), trajectory());
    let (above, bound) = z.worst_in_ball(cases, 1);
    let mut o = Outcome::new("V̇2 ≤ −‖η‖ᵀQ‖η‖ ≤ 0 in B_r (64)–(67)", format!("rig, {cases} random states, r = {:.4}", z.radius()), -above.max(bound), true);
    o.holds = above <= 1e-15 && bound <= 0.0;
    o
}

/// The proof's level set: V2(0) with θ̂(0) = 0 (Sec. 5.1) below ½λmin{P}r², for the
/// printed and the recomputed constants; margin level − V2(0) (expected to fail).
pub fn initial_level() -> Outcome {
    let mut worst = f64::INFINITY;
    let mut details = Vec::new();
    for (label, config) in [("printed", paper_conditions()), ("recomputed", Config { constants: rig_constants(), ..paper_conditions() })] {
        let z = ZeroDynamics::new(config, trajectory());
        let x0 = join(SVector::zeros(), SVector::zeros(), SVector::zeros(), z.theta());
        let (v0, level) = (z.v2(0.0, &x0), z.guaranteed_level());
        details.push(format!("{label} constants: V2(0) = {v0:.4e}, level ½λmin{{P}}r² = {level:.4e}"));
        worst = worst.min(level - v0);
    }
    let mut o = Outcome::new("θ̂(0) = 0 inside the proof's level set {V2 < ½λmin{P}r²}", "rig, printed and recomputed constants".into(), worst, false);
    o.details = details;
    o
}

/// Initial errors with ‖(‖η1‖, ‖η2‖, ‖η3‖)‖ = `size` in a direction drawn from `seed`
/// (q̃̇m(0) entries of the same size).
pub fn initial_errors(size: f64, seed: u64) -> SVector<f64, 8> {
    let d: SVector<f64, 8> = crate::identities::uniform(seed, 1.0);
    let mut x = d * (size / d.fixed_rows::<6>(0).norm());
    x.fixed_rows_mut::<2>(6).copy_from(&(d.fixed_rows::<2>(6) * size));
    x
}

/// One NAC run of [`theorem1`]: paper gains, θ̂(0) = 0, Ŵ(0) = 0, initial errors
/// [`initial_errors`]`(size, seed)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Theorem1Run {
    /// ‖η(0)‖.
    pub size: f64,
    /// The seed of the initial errors' direction.
    pub seed: u64,
    /// ‖x(0)‖.
    pub initial: f64,
    /// max ‖x‖ over the run (up to divergence).
    pub peak: f64,
    /// max ‖x‖ over the last fifth of the run.
    pub late: f64,
    /// max ‖q̃l‖ over the last fifth of the run.
    pub late_link: f64,
    /// When the run diverged, if it did ([`crate::closed_loop::Run::diverged_at`]).
    pub diverged_at: Option<f64>,
}

impl Theorem1Run {
    /// Runs the NAC on the rig for `seconds` (2 RK4 steps per 1 ms sample).
    pub fn simulate(size: f64, seed: u64, seconds: f64) -> Self {
        let x0 = initial_errors(size, seed);
        let run = nac_run(NacGains::paper_rig(), &trajectory(), &x0, seconds, 2);
        let late_from = 0.8 * seconds;
        let late_link = run.times.iter().zip(&run.errors).filter(|(t, _)| **t >= late_from).map(|(_, e)| e.fixed_rows::<2>(0).norm()).fold(0.0, f64::max);
        Self { size, seed, initial: x0.norm(), peak: run.worst_after(0.0), late: run.worst_after(late_from), late_link, diverged_at: run.diverged_at }
    }

    fn detail(&self) -> String {
        let tail = match self.diverged_at {
            Some(t) => format!("diverged at {t:.2} s"),
            None => format!("on the last fifth {:.4} (‖q̃l‖ {:.4}), bounded", self.late, self.late_link),
        };
        format!("‖η(0)‖ = {:.4} seed {}: ‖x(0)‖ {:.4}, max ‖x‖ {:.4}, {tail}", self.size, self.seed, self.initial, self.peak)
    }
}

/// The runs of [`theorem1`], 50 s each, seeds 1–3: from inside B_r of (67) (printed
/// constants; ‖η(0)‖ = 0.5r, 0.99r) if `inside`, else from 10r and 50r.
pub fn theorem1_runs(inside: bool) -> Vec<Theorem1Run> {
    let r = radius(&paper_conditions());
    let sizes = if inside { [0.5 * r, 0.99 * r] } else { [10.0 * r, 50.0 * r] };
    sizes.iter().flat_map(|&size| (1..=3u64).map(move |seed| Theorem1Run::simulate(size, seed, RUN_END))).collect()
}

/// Theorem 1 on the rig (the runs are short enough for every budget): from ‖η(0)‖ <
/// r (a) no run diverges (margin −1 if one does; expected to hold), (b) the tracking
/// errors tend to zero (read: max ‖x‖ on the last fifth < ‖x(0)‖; margin the worst
/// ‖x(0)‖ − that; expected to fail, θ̂(0) = 0 is far outside the proof's level set);
/// (c) outside B_r (no claim of the paper) every run stays bounded (margin −the
/// number of diverging runs; expected to fail: 5 of 6 diverge).
pub fn theorem1() -> Vec<Outcome> {
    let r = radius(&paper_conditions());
    let (inside, outside) = (theorem1_runs(true), theorem1_runs(false));
    let cases = |runs: &[Theorem1Run]| format!("rig, {} runs of {RUN_END} s, r = {r:.4}", runs.len());
    let diverged = |runs: &[Theorem1Run]| runs.iter().filter(|x| x.diverged_at.is_some()).count() as f64;
    let details = |runs: &[Theorem1Run]| runs.iter().map(Theorem1Run::detail).collect::<Vec<_>>();
    let mut bounded = Outcome::new("Theorem 1, η(0) ∈ B_r (θ̂(0) = 0): no run diverges", cases(&inside), 0.0 - diverged(&inside), true);
    bounded.details = details(&inside);
    let converges = inside.iter().map(|x| if x.diverged_at.is_some() { f64::NEG_INFINITY } else { x.initial - x.late }).fold(f64::INFINITY, f64::min);
    let converged = Outcome::new("Theorem 1: x → 0 from η(0) ∈ B_r (θ̂(0) = 0)", cases(&inside), converges, false);
    let mut out_of_ball = Outcome::new("outside B_r (10r, 50r; no claim): runs stay bounded", cases(&outside), 0.0 - diverged(&outside), false);
    out_of_ball.details = details(&outside);
    vec![bounded, converged, out_of_ball]
}

/// The MB loop (35)–(36) equals its linear normal form (32)–(33) with Kp0; margin
/// 1e-7 − max |ζ_sim − ζ_(32)–(33)|.
pub fn mb_linear(budget: Budget) -> Outcome {
    let seconds = budget.pick(5.0, 20.0);
    let s0 = JointState { ql: SVector::from([0.05, -0.04]), qld: SVector::from([0.1, 0.0]), qm: SVector::from([0.02, 0.03]), qmd: SVector::zeros() };
    let samples = mb_normal_form(s0, &trajectory(), (0.5, 0.5 + seconds), 1e-3, 100);
    let worst = samples.iter().map(|(_, sim, lin, _)| (sim - lin).amax()).fold(0.0, f64::max);
    let printed = samples.iter().map(|(_, sim, _, p)| (sim - p).amax()).fold(0.0, f64::max);
    let mut o = Outcome::new("MB loop = linear normal form (32)–(33) (Kp0)", format!("rig, continuous-time MB, {seconds} s"), 1e-7 - worst, true);
    o.details = vec![format!("max |ζ_sim − ζ_(32)–(33)| = {worst:.2e}; with the printed Kp in (33): {printed:.2e}")];
    o
}

/// Every claim with `budget`, in the order of the paper.
pub fn all(budget: Budget) -> Vec<Outcome> {
    let mut out = vec![property1(budget), rig_mass_extremes(), property2_rig(), property2_certificate(), property2_all(budget), property3(budget), assumption1(budget), reference_speed_bound()];
    out.extend(gain_conditions());
    out.push(v1_synthetic(budget));
    out.extend(v1_rig(budget));
    out.extend([v2_closed_form(budget), v2_sign_in_ball(budget), initial_level()]);
    out.extend(theorem1());
    out.push(mb_linear(budget));
    out
}

/// The outcomes as a Markdown table (claim, cases, worst margin, holds, paper's claim
/// expected to hold), followed by the details.
pub fn markdown(outcomes: &[Outcome]) -> String {
    let mut s = String::from("| claim | robots / cases | worst margin | holds | expected |\n|---|---|---|---|---|\n");
    for o in outcomes {
        let expected = if o.expected { "holds" } else { "fails (MISPRINTS.md)" };
        let flag = if o.as_expected() { "" } else { " **UNEXPECTED**" };
        s += &format!("| {} | {} | {:.3e} | {} | {expected}{flag} |\n", o.claim, o.cases, o.margin, if o.holds { "yes" } else { "no" });
    }
    for o in outcomes.iter().filter(|o| !o.details.is_empty()) {
        s += &format!("\n{}:\n", o.claim);
        for d in &o.details {
            s += &format!("- {d}\n");
        }
    }
    s
}

/// The constants of Sec. 5.1 recomputed beside the printed ones, as a Markdown table.
pub fn constants_markdown() -> String {
    let (c, p) = (rig_constants(), Constants::printed());
    let ws = (-JOINT_LIMIT, JOINT_LIMIT);
    let (frobenius, n2) = christoffel_bound_range::<Rig, 2, 5>(&beta(), configuration, ws);
    let k_min = crate::rig::flexible().k.min();
    let recomputed = Config { constants: c, ..paper_conditions() };
    let rows: Vec<(&str, f64, String)> = vec![
        ("sup ‖q̇ld‖ on [0, 50] s", c.speed, format!("≤ {}", p.speed)),
        ("λmax{M} (workspace)", c.mass_max, format!("{}", p.mass_max)),
        ("λmin{M} (workspace)", c.mass_min, format!("{}", p.mass_min)),
        ("kC1, tight sup ‖C(q,x)y‖/(‖x‖‖y‖)", c.kc1, format!("{}", p.kc1)),
        ("kC1, Christoffel–Frobenius bound sup_q ‖c(q)‖_F (workspace)", frobenius.value, "—".into()),
        ("kC1, certified bound on sup_q ‖c(q)‖_F (all q)", crate::constants::frobenius_certificate::<Rig, 2, 5>(&beta(), configuration, 512, 4).bound, "—".into()),
        ("kC1, n²·max \\|c_ijk\\|", n2.value, format!("{}", p.kc1)),
        ("λmin{Kd} bound kC1‖q̇ld‖/λmin{K} (69), printed constants", p.kc1 * p.speed / k_min, format!("> {PRINTED_KD_MIN}")),
        ("λmin{Kd} bound (69), recomputed constants", c.kc1 * c.speed / k_min, format!("> {PRINTED_KD_MIN}")),
        ("r of (67), printed constants", radius(&paper_conditions()), "—".into()),
        ("r of (67), recomputed constants", radius(&recomputed), "—".into()),
    ];
    let mut s = String::from("| constant | computed | paper |\n|---|---|---|\n");
    for (name, value, paper) in rows {
        s += &format!("| {name} | {value:.6} | {paper} |\n");
    }
    s
}

//! V1 of (51) along the *rig's* NAC closed loop (Table 1, exact model, analytic q̇md,
//! q̈md, 1 kHz, torque held, as [`crate::closed_loop::nac_run`]), where no exact
//! ideal W exists.
//!
//! Recorded at every sample t_k: y, Ŵ(t_k) (the weights τm(t_k) used), σ = tanh(Vᵀx̄f)
//! rebuilt from the signals (checked against the applied τm, [`OutputRecord::torque_residual`])
//! and the function the network approximates, F of (37):
//!
//! F = Jβ2⁻¹(α1q̃̇l + α2q̃̇m + β1q̃̈l) + Jq̈md + Fvmq̇m + K(qm − ql)
//!
//! (= Jβ2⁻¹(α1q̃̇l + α2q̃̇m + β1f2 + β2f4) with f2 = q̃̈l, f4 of (17); q̈l from the
//! plant, q̈md the controller's). It does not depend on τm, and Jβ2⁻¹ẏ = F − τm.
//! The ideal W is *estimated*: W* = argmin Σ_k ‖F(t_k) − Wᵀσ(t_k)‖² over the run
//! ([`ideal_weights`]), leaving the residual ε(t_k) = F − W*ᵀσ of (49). With
//! W̃ = W* − Ŵ, V1 of (51) is evaluated at the samples, V̇1 by forward differences
//! (V1(t_k+1) − V1(t_k))/T and compared with the re-derived closed form with ε and
//! with its bound ([`crate::output_dynamics::OutputLoop::v1_rate_bound`]). Ŵ is
//! integrated by Euler, so the Tr term of V1 changes per sample by exactly
//! −T⟨W̃, N⁻¹Ŵ̇⟩ + ½‖ΔŴ‖²_{N⁻¹}: the second (Euler) term, ½‖ΔŴ‖²_{N⁻¹}/T per unit
//! time, is added to the continuous-time closed form and bound before comparing. The
//! y term's difference quotient differs from its derivative at t_k by O(T) (τm is
//! held while F moves); it is checked to lie between the derivative's values at the
//! two ends of the period, and the bound is allowed that one-period change.

use fjr_controller::NacGains;
use nalgebra::{SMatrix, SVector};

use crate::closed_loop::{nac_simulate, plant};
use crate::conditions::{evaluate, Config};
use crate::output_dynamics::{sign, OutputLoop, OutputState, Weights, INPUTS, NEURONS};
use crate::rig::{flexible, paper_conditions, trajectory};

type V2d = SVector<f64, 2>;

/// One sample of the rig's output loop.
#[derive(Debug, Clone, Copy)]
pub struct OutputRecord {
    /// Sample time.
    pub t: f64,
    /// The output y of (20).
    pub y: V2d,
    /// Ŵ(t), the weights of τm(t).
    pub w: Weights,
    /// σ = tanh(Vᵀx̄f) of (38).
    pub sigma: SVector<f64, NEURONS>,
    /// F of (37) (module docs).
    pub f: V2d,
    /// |τm − (Ŵᵀσ + Kp0y + Δ sign y)|∞: zero iff σ and y are rebuilt as the NAC's (38).
    pub torque_residual: f64,
}

/// A recorded NAC run on the rig.
#[derive(Debug, Clone)]
pub struct OutputRun {
    /// The gains of the run.
    pub gains: NacGains<2, 7, NEURONS>,
    /// The constant input weights V.
    pub v: SMatrix<f64, INPUTS, NEURONS>,
    /// One record per 1 ms sample.
    pub records: Vec<OutputRecord>,
    /// When the loop stopped being finite, if it did.
    pub diverged_at: Option<f64>,
}

/// Runs the NAC with `gains` on the rig from the initial tracking errors `x0` (as
/// [`crate::closed_loop::nac_run`]) for `t_end` seconds, recording the output loop.
pub fn record(gains: NacGains<2, 7, NEURONS>, x0: &SVector<f64, 8>, t_end: f64, substeps: usize) -> OutputRun {
    let (model, flex, o) = (plant(), flexible(), gains.output);
    let jb = flex.j.component_div(&o.beta2.diagonal());
    let mut records = Vec::with_capacity((t_end * 1000.0).round() as usize);
    let mut v = SMatrix::zeros();
    let diverged_at = nac_simulate(gains, &SVector::zeros(), &trajectory(), x0, t_end, substeps, |s| {
        v = s.nac.input_weights();
        let sig = s.nac.signals();
        let e = |i: usize| -> V2d { s.errors.fixed_rows::<2>(2 * i).into() };
        let (el, eld, em, emd) = (e(0), e(1), e(2), e(3));
        let qldd = model.accelerations(s.state, &s.torque, &V2d::zeros()).map_or(V2d::repeat(f64::NAN), |a| a.qldd);
        let f = jb.component_mul(&(o.alpha1 * eld + o.alpha2 * emd + o.beta1 * (s.reference[2] - qldd)))
            + flex.j.component_mul(&sig.qmd_dd)
            + flex.fvm.component_mul(&s.state.qmd)
            + flex.k.component_mul(&(s.state.qm - s.state.ql));
        let mut xf = SVector::<f64, INPUTS>::zeros();
        for (i, part) in [el, em, eld, emd, s.reference[2], sig.qmd_dd].iter().enumerate() {
            xf.fixed_rows_mut::<2>(2 * i).copy_from(part);
        }
        xf[INPUTS - 1] = 1.0;
        let sigma = (v.transpose() * xf).map(f64::tanh);
        let tau = s.weights.transpose() * sigma + o.kp0 * sig.y + gains.delta * sign(&sig.y);
        records.push(OutputRecord { t: s.t, y: sig.y, w: s.weights, sigma, f, torque_residual: (tau - s.torque).amax() });
    });
    OutputRun { gains, v, records, diverged_at }
}

/// The least-squares ideal weights W* = argmin Σ ‖F − Wᵀσ‖² over `records` (normal
/// equations (Σσσᵀ)W = ΣσFᵀ, solved by SVD).
pub fn ideal_weights(records: &[OutputRecord]) -> Weights {
    let mut gram = SMatrix::<f64, NEURONS, NEURONS>::zeros();
    let mut cross = Weights::zeros();
    for r in records {
        gram += r.sigma * r.sigma.transpose();
        cross += r.sigma * r.f.transpose();
    }
    gram.svd(true, true).solve(&cross, 1e-12 * gram.amax()).expect("SVD solve")
}

/// What V1 of (51) does along a recorded rig run with the estimated W*.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct V1OnRig {
    /// Samples with a forward-difference V̇1 (all but the last).
    pub samples: usize,
    /// ‖W*‖_F.
    pub ideal_norm: f64,
    /// The largest ‖W‖_F (54) admits with ε̄ = 0: √(4λmin{α}λmin{Δ}/κ).
    pub admissible_norm: f64,
    /// max_k ‖ε(t_k)‖.
    pub max_epsilon: f64,
    /// RMS of ‖F‖ over the run (the scale of ε).
    pub rms_f: f64,
    /// RMS of ‖ε‖ over the run.
    pub rms_epsilon: f64,
    /// A lower bound on min over ‖W‖_F = ω < [`V1OnRig::admissible_norm`] of
    /// max_k (‖F(t_k)‖ − ω‖σ(t_k)‖ − (λmin{α}λmin{Δ} − κω²/4)/λmax{α}): since
    /// ‖ε‖ ≥ ‖F‖ − ‖W‖_F‖σ‖, a positive value means *no* W satisfies the derived
    /// (54) with ε̄ = max‖ε‖ along this run (rigorous between the grid points of ω).
    pub unattainable_54_margin: f64,
    /// Fraction of samples where the derived (54) holds with ε̄ = ‖ε(t_k)‖, ‖W‖ = ‖W*‖.
    pub condition_54_fraction: f64,
    /// Among those, the fraction with V̇1 ≤ 0 (`None` if there are none).
    pub decreasing_given_54: Option<f64>,
    /// Fraction of all samples with V̇1 ≤ 0.
    pub decreasing_fraction: f64,
    /// max_k V̇1 (numerical).
    pub worst_rate: f64,
    /// max_k of the Euler term ½‖Ŵ(t_k+1) − Ŵ(t_k)‖²_{N⁻¹}/T (module docs).
    pub euler_term: f64,
    /// Fraction of periods where the difference quotient of ½yᵀαJβ2⁻¹y lies between
    /// yᵀα(F − τm) at the period's two ends (τm held): the mean value theorem's
    /// sandwich, which (37) implies whenever that derivative is monotone over 1 ms.
    pub between_ends_fraction: f64,
    /// max_k (closed form with ε(t_k) − its bound with ‖ε(t_k)‖): ≤ 0 by the derivation.
    pub worst_closed_form_excess: f64,
    /// max_k (V̇1 − Euler term − the bound with ‖ε(t_k)‖ − the change of yᵀα(F − τm)
    /// over the period): ≤ 0 wherever the sandwich holds.
    pub worst_bound_excess: f64,
    /// max_k |V̇1 − Euler term − closed form with ε(t_k)| (the held torque's O(T) error).
    pub worst_closed_form_mismatch: f64,
    /// max_k |bound| (the scale of the bound).
    pub bound_scale: f64,
    /// max_k of the torque residual of [`OutputRecord`].
    pub torque_residual: f64,
    /// V1 at the first and the last sample.
    pub v1_first_last: (f64, f64),
    /// RMS of ‖y‖ over the first and over the last `window` seconds.
    pub y_rms_start_end: (f64, f64),
}

/// Grid intervals of ω in [`V1OnRig::unattainable_54_margin`].
const OMEGA_GRID: usize = 200;

fn unattainable_54_margin(run: &OutputRun) -> f64 {
    let g = &run.gains;
    let (a_min, a_max, d_min) = (g.alpha.diagonal().min(), g.alpha.diagonal().max(), g.delta.diagonal().min());
    let top = (4.0 * a_min * d_min / g.kappa).sqrt();
    let e = |w: f64| (a_min * d_min - g.kappa * w * w / 4.0) / a_max;
    let norms: Vec<(f64, f64)> = run.records.iter().map(|r| (r.f.norm(), r.sigma.norm())).collect();
    // On [ω_i, ω_i+1]: ‖F‖ − ω‖σ‖ − e(ω) ≥ ‖F‖ − ω_i+1‖σ‖ − e(ω_i) (e decreases).
    (0..OMEGA_GRID)
        .map(|i| {
            let (lo, hi) = (top * i as f64 / OMEGA_GRID as f64, top * (i + 1) as f64 / OMEGA_GRID as f64);
            norms.iter().map(|(f, s)| f - hi * s).fold(f64::NEG_INFINITY, f64::max) - e(lo)
        })
        .fold(f64::INFINITY, f64::min)
}

fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, count) = values.fold((0.0, 0usize), |(s, c), v| (s + v * v, c + 1));
    (sum / count.max(1) as f64).sqrt()
}

/// Evaluates V1 of (51) along `run` with W* of [`ideal_weights`]; y's RMS over the
/// first and last `window` seconds.
pub fn analyse(run: &OutputRun, window: f64) -> V1OnRig {
    let rec = &run.records;
    let ideal = ideal_weights(rec);
    let sys = OutputLoop { gains: run.gains, j: flexible().j, ideal, v: run.v };
    let eps: Vec<V2d> = rec.iter().map(|r| r.f - ideal.transpose() * r.sigma).collect();
    let v1: Vec<f64> = rec.iter().map(|r| sys.v1(&OutputState { y: r.y, w: r.w })).collect();
    let g = &run.gains;
    let admissible = |e: f64| {
        let rows = evaluate(&Config { gains: *g, epsilon: e, ideal_weight_norm: ideal.norm(), ..paper_conditions() });
        rows.iter().find(|r| r.name.starts_with("(54) derived: λmin")).is_some_and(|r| r.holds)
    };
    let (mut holds54, mut dec54, mut dec) = (0usize, 0usize, 0usize);
    let (mut worst_rate, mut excess, mut mismatch, mut scale) = (f64::NEG_INFINITY, f64::NEG_INFINITY, 0.0f64, 0.0f64);
    let n = rec.len().saturating_sub(1);
    let (mut euler_max, mut inside, mut worst_closed) = (0.0f64, 0usize, f64::NEG_INFINITY);
    // ½yᵀαJβ2⁻¹y, the y term of V1 (V1 with W̃ = 0).
    let y_term = |y: &V2d| sys.v1(&OutputState { y: *y, w: ideal });
    for k in 0..n {
        let (now, next) = (&rec[k], &rec[k + 1]);
        let h = next.t - now.t;
        let rate = (v1[k + 1] - v1[k]) / h;
        let step = next.w - now.w;
        let euler = 0.5 * (0..NEURONS).map(|l| step.row(l).norm_squared() / g.n[l]).sum::<f64>() / h;
        // d/dt ½yᵀαJβ2⁻¹y = yᵀα(F − τm) at both ends of the period (τm held).
        let tau = now.w.transpose() * now.sigma + g.output.kp0 * now.y + g.delta * sign(&now.y);
        let (lo, hi) = (now.y.dot(&(g.alpha * (now.f - tau))), next.y.dot(&(g.alpha * (next.f - tau))));
        let quotient = (y_term(&next.y) - y_term(&now.y)) / h;
        let tol = 1e-9 * (1.0 + lo.abs() + hi.abs());
        inside += usize::from(quotient >= lo.min(hi) - tol && quotient <= lo.max(hi) + tol);
        let x = OutputState { y: now.y, w: now.w };
        let (closed, bound) = (sys.v1_rate_with_error(&x, &eps[k]), sys.v1_rate_bound(&x, eps[k].norm()));
        worst_rate = worst_rate.max(rate);
        euler_max = euler_max.max(euler);
        worst_closed = worst_closed.max(closed - bound);
        excess = excess.max(rate - euler - bound - (hi - lo).abs());
        mismatch = mismatch.max((rate - euler - closed).abs());
        scale = scale.max(bound.abs());
        dec += usize::from(rate <= 0.0);
        if admissible(eps[k].norm()) {
            holds54 += 1;
            dec54 += usize::from(rate <= 0.0);
        }
    }
    let t_end = rec.last().map_or(0.0, |r| r.t);
    let y_rms = |lo: f64, hi: f64| rms(rec.iter().filter(|r| r.t >= lo && r.t <= hi).map(|r| r.y.norm()));
    V1OnRig {
        samples: n,
        unattainable_54_margin: unattainable_54_margin(run),
        ideal_norm: ideal.norm(),
        admissible_norm: (4.0 * g.alpha.diagonal().min() * g.delta.diagonal().min() / g.kappa).sqrt(),
        max_epsilon: eps.iter().map(|e| e.norm()).fold(0.0, f64::max),
        rms_f: rms(rec.iter().map(|r| r.f.norm())),
        rms_epsilon: rms(eps.iter().map(|e| e.norm())),
        condition_54_fraction: holds54 as f64 / n.max(1) as f64,
        decreasing_given_54: (holds54 > 0).then(|| dec54 as f64 / holds54 as f64),
        decreasing_fraction: dec as f64 / n.max(1) as f64,
        worst_rate,
        euler_term: euler_max,
        between_ends_fraction: inside as f64 / n.max(1) as f64,
        worst_closed_form_excess: worst_closed,
        worst_bound_excess: excess,
        worst_closed_form_mismatch: mismatch,
        bound_scale: scale,
        torque_residual: rec.iter().map(|r| r.torque_residual).fold(0.0, f64::max),
        v1_first_last: (v1.first().copied().unwrap_or(f64::NAN), v1.last().copied().unwrap_or(f64::NAN)),
        y_rms_start_end: (y_rms(0.0, window), y_rms(t_end - window, t_end)),
    }
}

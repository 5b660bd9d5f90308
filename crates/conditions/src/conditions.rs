//! The gain conditions of Sec. 4.3 evaluated as rows (condition, left, right,
//! holds), each meaning "left > right", for a NAC's gains and a robot's constants.
//!
//! Re-derived (the verification suite checks these readings against the output and
//! zero dynamics, and lists the misprints):
//!
//! * V̇1 ≤ −λmin{α}λmin{Kp0}‖y‖² − κ‖y‖(‖W̃‖_F − ‖W‖_F/2)²
//!   − (λmin{α}λmin{Δ} − λmax{α}ε̄ − κ‖W‖_F²/4)‖y‖, so (54) reads
//!   λmin{Δ} > (λmax{α}ε̄ + κ‖W‖_F²/4)/λmin{α} (printed with λmax on the left and in
//!   the denominator); equivalently ‖W‖_F < √(4(λmin{α}λmin{Δ} − λmax{α}ε̄)/κ).
//! * (61): P of (60) is positive definite iff σ1 − σ2 < γ < σ1 + σ2 (as printed).
//! * (67): Q of (65) is positive definite iff ‖η‖ < r, r as printed; r > 0 iff (68)
//!   and λmin{K}λmin{Kd} > kC1‖q̇ld‖, i.e. (69) with kC1, not kC1² as printed (the
//!   printed number 0.0355 is kC1‖q̇ld‖/λmin{K}).

use fjr_controller::{FlexibleParameters, NacGains};
use nalgebra::SMatrix;


/// The constants of the robot's model the conditions use (Sec. 4.3; for the rig the
/// paper prints them at the end of Sec. 5.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constants {
    /// Bound on ‖q̇ld‖.
    pub speed: f64,
    /// λmax{M} over the workspace.
    pub mass_max: f64,
    /// λmin{M} over the workspace.
    pub mass_min: f64,
    /// kC1 of Property 2, eq (9).
    pub kc1: f64,
}

impl Constants {
    /// As printed for the rig at the end of Sec. 5.1: ‖q̇ld‖ ≤ 2.1259, λmax{M} = 0.2464,
    /// λmin{M} = 0.0091, kC1 = 0.0703.
    pub fn printed() -> Self {
        Self { speed: 2.1259, mass_max: 0.2464, mass_min: 0.0091, kc1: 0.0703 }
    }
}

/// One evaluated condition: `holds` iff `left > right`.
#[derive(Debug, Clone, PartialEq)]
pub struct ConditionRow {
    /// The condition, with its equation number.
    pub name: String,
    /// Left side.
    pub left: f64,
    /// Right side.
    pub right: f64,
    /// Whether left > right.
    pub holds: bool,
}

fn row(name: &str, left: f64, right: f64) -> ConditionRow {
    ConditionRow { name: name.to_string(), left, right, holds: left > right }
}

/// What the conditions depend on, for a robot of N joints (the rig's 2 by default),
/// S columns of Φ and L neurons (the verification suite's `rig::paper_conditions` is
/// the paper's setting).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Config<const N: usize = 2, const S: usize = 7, const L: usize = 10> {
    /// The NAC gains (α, Δ, κ, γ, Kp0, Kp, Kd, α2, β1, β2).
    pub gains: NacGains<N, S, L>,
    /// The plant's K (λmin{K}).
    pub flexible: FlexibleParameters<N>,
    /// λmin{M}, λmax{M}, kC1, ‖q̇ld‖.
    pub constants: Constants,
    /// ε̄, the bound of the network's approximation error (not given in the paper).
    pub epsilon: f64,
    /// ‖W‖_F of the ideal output weights (not given in the paper).
    pub ideal_weight_norm: f64,
}

impl<const N: usize, const S: usize, const L: usize> Config<N, S, L> {
    /// `gains` on a robot with `flexible` and `constants`, with ε̄ = ‖W‖_F = 0: the most
    /// favourable values for (54), since neither is known (the largest admissible ‖W‖_F
    /// is a row of its own).
    pub fn favourable(gains: NacGains<N, S, L>, flexible: FlexibleParameters<N>, constants: Constants) -> Self {
        Self { gains, flexible, constants, epsilon: 0.0, ideal_weight_norm: 0.0 }
    }
}

fn min_diag<const N: usize>(m: &SMatrix<f64, N, N>) -> f64 {
    m.diagonal().min()
}

fn max_diag<const N: usize>(m: &SMatrix<f64, N, N>) -> f64 {
    m.diagonal().max()
}

/// σ1, σ2 of (61).
pub fn sigmas<const N: usize, const S: usize, const L: usize>(config: &Config<N, S, L>) -> (f64, f64) {
    let c = &config.constants;
    let (k, kd, kp) = (config.flexible.k.min(), min_diag(&config.gains.output.kd), min_diag(&config.gains.output.kp));
    let a = k * kd * c.mass_min;
    let den = 2.0 * c.mass_max * c.mass_max;
    (a / den, (a * a + 4.0 * c.mass_max * c.mass_max * c.mass_min * k * kp).sqrt() / den)
}

/// The radius r of (67).
pub fn radius<const N: usize, const S: usize, const L: usize>(config: &Config<N, S, L>) -> f64 {
    let c = &config.constants;
    let g = config.gains.gamma;
    let (k, kd, kp) = (config.flexible.k.min(), min_diag(&config.gains.output.kd), min_diag(&config.gains.output.kp));
    let den = c.kc1 + 2.0 * g * c.kc1;
    (k * kd - g * c.mass_max - c.kc1 * c.speed) / den - g * c.kc1 * c.kc1 * c.speed * c.speed / (den * k * kp)
}

/// The right side of (68).
pub fn gamma_bound<const N: usize, const S: usize, const L: usize>(config: &Config<N, S, L>) -> f64 {
    let c = &config.constants;
    let (k, kd, kp) = (config.flexible.k.min(), min_diag(&config.gains.output.kd), min_diag(&config.gains.output.kp));
    (k * k * kd * kp - c.kc1 * k * kp * c.speed) / (c.mass_max * k * kp + c.kc1 * c.kc1 * c.speed * c.speed)
}

/// Every condition of (52)–(54), (61), (67)–(69) for `config`.
pub fn evaluate<const N: usize, const S: usize, const L: usize>(config: &Config<N, S, L>) -> Vec<ConditionRow> {
    let g = &config.gains;
    let c = &config.constants;
    let (a_min, a_max) = (min_diag(&g.alpha), max_diag(&g.alpha));
    let (d_min, d_max) = (min_diag(&g.delta), max_diag(&g.delta));
    let w2 = config.ideal_weight_norm * config.ideal_weight_norm;
    let k_min = config.flexible.k.min();
    let kd_min = min_diag(&g.output.kd);
    let (s1, s2) = sigmas(config);
    vec![
        row("(52) λmin{α} > 0", a_min, 0.0),
        row("(53) λmin{Kp0} > 0", min_diag(&g.output.kp0), 0.0),
        row(
            "(54) as printed: λmax{Δ} > (λmax{α}ε̄ + κ‖W‖²/4)/λmax{α}",
            d_max,
            (a_max * config.epsilon + g.kappa * w2 / 4.0) / a_max,
        ),
        row(
            "(54) derived: λmin{Δ} > (λmax{α}ε̄ + κ‖W‖²/4)/λmin{α}",
            d_min,
            (a_max * config.epsilon + g.kappa * w2 / 4.0) / a_min,
        ),
        row(
            "(54) derived: √(4(λmin{α}λmin{Δ} − λmax{α}ε̄)/κ) > ‖W‖_F",
            (4.0 * (a_min * d_min - a_max * config.epsilon) / g.kappa).max(0.0).sqrt(),
            config.ideal_weight_norm,
        ),
        row("(61) γ > σ1 − σ2", g.gamma, s1 - s2),
        row("(61) σ1 + σ2 > γ", s1 + s2, g.gamma),
        row("(67) r > 0", radius(config), 0.0),
        row("(68) right side > γ", gamma_bound(config), g.gamma),
        row("(69) as printed: λmin{Kd} > kC1²‖q̇ld‖/λmin{K}", kd_min, c.kc1 * c.kc1 * c.speed / k_min),
        row("(69) derived: λmin{Kd} > kC1‖q̇ld‖/λmin{K}", kd_min, c.kc1 * c.speed / k_min),
    ]
}

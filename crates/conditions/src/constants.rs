//! The constants of a robot's model the gain conditions use: λmin{M}, λmax{M} over the
//! workspace (Property 1, eq (8)), kC1 of Property 2 (eq (9)) and sup ‖q̇ld‖ of the
//! reference (76)–(77).
//!
//! **kC1.** C(q, x) y is bilinear in (x, y), so the tight constant is
//! kC1 = sup_q sup_{‖x‖=‖y‖=1} ‖C(q, x) y‖ = sup_q sup_{‖x‖=1} ‖C(q, x)‖₂
//! ([`coriolis_gain_at`]: for n = 2, x = (cos φ, sin φ), φ ∈ [0, π] since
//! C(q, −x) = −C(q, x); [`coriolis_gain_at_any`]: any n, by alternating maximization
//! of zᵀC(q, x)y over unit x, y, z; [`coriolis_gain_survey`]: sampled q plus local
//! refinement — a lower bound on the supremum).
//!
//! **Analytic upper bound** ([`christoffel_bounds`]). With the Christoffel symbols
//! c_ijk = ½(∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i), C(q, x)_ij = Σ_k c_ijk x_k, so
//! (C(q, x) y)_i = Σ_jk c_ijk x_k y_j = ⟨c_i, x ⊗ y⟩ and, by Cauchy–Schwarz per row,
//! ‖C(q, x) y‖² ≤ Σ_i ‖c_i‖_F² ‖x ⊗ y‖² = ‖c(q)‖_F² ‖x‖² ‖y‖². Hence
//! kC1 ≤ sup_q ‖c(q)‖_F, a bound from ∂M/∂q alone (∂M/∂q_k is the generated Ṁ at
//! q̇ = e_k). The bound the paper's number follows is the coarser
//! n² max_{ijk,q} |c_ijk| (|(Cy)_i| ≤ max|c| ‖x‖₁‖y‖₁ ≤ n max|c| ‖x‖‖y‖, then
//! ‖·‖ ≤ √n max_i |·|, which gives n^{3/2} max|c| ≤ n² max|c|).
//! The sup over q is taken on the workspace by [`crate::search`] (the rig: q1 does not
//! enter, a 1-D sweep of q2) or over sampled q ([`coriolis_gain_survey`]): the bound
//! ‖c(q)‖_F is rigorous at every q, its supremum over q is a numerical estimate —
//! except along a one-parameter family of revolute configurations (the rig's q2),
//! where [`frobenius_certificate`] bounds it over every q via Bernstein's inequality
//! for the trigonometric polynomial ‖c‖_F² (no such certificate for n > 2 here: a
//! tensor grid in n − 1 angles is too large).

use fjr_controller::ReferenceTrajectory;
use fjr_robots::{Jet, RigidDynamics, RobotVisitor, ScaledRegressor};
use nalgebra::{DMatrix, SMatrix, SVector, SymmetricEigen};

use crate::conditions::Constants;
use crate::search::{maximize, minimize, Extremum};

/// Grid points of the workspace sweeps (before refinement).
pub const WORKSPACE_GRID: usize = 2001;
/// Grid points of φ in [`coriolis_gain_at`].
pub const DIRECTION_GRID: usize = 181;

/// N pseudo-random entries uniform on (−`bound`, `bound`), reproducible from `seed`.
pub fn uniform<const N: usize>(seed: u64, bound: f64) -> SVector<f64, N> {
    fjr_controller::RandomWeights { seed, distribution: fjr_controller::WeightDistribution::Uniform, scale: bound }.draw()
}

/// The extreme eigenvalues of the symmetric part of M(q).
pub fn mass_eigenvalues<R: RigidDynamics<N, P>, const N: usize, const P: usize>(
    beta: &SVector<f64, P>,
    q: &SVector<f64, N>,
) -> (f64, f64) {
    let m = R::mass_matrix(beta, q);
    let sym = (m + m.transpose()) * 0.5;
    let e = SymmetricEigen::new(DMatrix::from_column_slice(N, N, sym.as_slice())).eigenvalues;
    (e.min(), e.max())
}

/// λmin{M} and λmax{M} over the configurations `config(s)`, s ∈ [lo, hi].
pub fn mass_eigenvalue_range<R: RigidDynamics<N, P>, const N: usize, const P: usize>(
    beta: &SVector<f64, P>,
    config: impl Fn(f64) -> SVector<f64, N>,
    (lo, hi): (f64, f64),
) -> (Extremum, Extremum) {
    let min = minimize(|s| mass_eigenvalues::<R, N, P>(beta, &config(s)).0, lo, hi, WORKSPACE_GRID);
    let max = maximize(|s| mass_eigenvalues::<R, N, P>(beta, &config(s)).1, lo, hi, WORKSPACE_GRID);
    (min, max)
}

/// sup over unit x of ‖C(q, x)‖₂ for a two-joint robot.
pub fn coriolis_gain_at<R: RigidDynamics<2, P>, const P: usize>(beta: &SVector<f64, P>, q: &SVector<f64, 2>) -> f64 {
    let gain = |phi: f64| {
        let x = SVector::from([phi.cos(), phi.sin()]);
        R::coriolis_matrix(beta, q, &x).singular_values().max()
    };
    maximize(gain, 0.0, core::f64::consts::PI, DIRECTION_GRID).value
}

/// The tight kC1 over the configurations `config(s)`, s ∈ [lo, hi].
pub fn coriolis_gain<R: RigidDynamics<2, P>, const P: usize>(
    beta: &SVector<f64, P>,
    config: impl Fn(f64) -> SVector<f64, 2>,
    (lo, hi): (f64, f64),
) -> Extremum {
    maximize(|s| coriolis_gain_at::<R, P>(beta, &config(s)), lo, hi, WORKSPACE_GRID / 10)
}

/// ∂M/∂q_k at q for every k: the generated Ṁ with q̇ = e_k (q̈ = q⃛ = 0).
pub fn mass_partials<R: RigidDynamics<N, P>, const N: usize, const P: usize>(
    beta: &SVector<f64, P>,
    q: &SVector<f64, N>,
) -> [SMatrix<f64, N, N>; N] {
    core::array::from_fn(|k| {
        let jet = Jet([*q, SVector::from_fn(|i, _| if i == k { 1.0 } else { 0.0 }), SVector::zeros(), SVector::zeros()]);
        R::mass_matrix_jet(beta, &jet)[1]
    })
}

/// c_ijk = ½(∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i), indexed `[k][(i, j)]`.
pub fn christoffel<R: RigidDynamics<N, P>, const N: usize, const P: usize>(
    beta: &SVector<f64, P>,
    q: &SVector<f64, N>,
) -> [SMatrix<f64, N, N>; N] {
    let d = mass_partials::<R, N, P>(beta, q);
    core::array::from_fn(|k| SMatrix::from_fn(|i, j| 0.5 * (d[k][(i, j)] + d[j][(i, k)] - d[i][(j, k)])))
}

/// At one q: (‖c(q)‖_F, n² max |c_ijk(q)|), the two upper bounds on sup ‖C(q,x)y‖.
pub fn christoffel_bounds<R: RigidDynamics<N, P>, const N: usize, const P: usize>(
    beta: &SVector<f64, P>,
    q: &SVector<f64, N>,
) -> (f64, f64) {
    let c = christoffel::<R, N, P>(beta, q);
    let frobenius = c.iter().map(|m| m.norm_squared()).sum::<f64>().sqrt();
    let max = c.iter().map(|m| m.amax()).fold(0.0, f64::max);
    (frobenius, (N * N) as f64 * max)
}

/// The analytic bounds of [`christoffel_bounds`], each maximized over the workspace.
pub fn christoffel_bound_range<R: RigidDynamics<N, P>, const N: usize, const P: usize>(
    beta: &SVector<f64, P>,
    config: impl Fn(f64) -> SVector<f64, N>,
    (lo, hi): (f64, f64),
) -> (Extremum, Extremum) {
    let f = maximize(|s| christoffel_bounds::<R, N, P>(beta, &config(s)).0, lo, hi, WORKSPACE_GRID);
    let n2 = maximize(|s| christoffel_bounds::<R, N, P>(beta, &config(s)).1, lo, hi, WORKSPACE_GRID);
    (f, n2)
}

/// sup ‖q̇ld(t)‖ over t ∈ [0, t_end], with the analytic jet, on a 1 ms grid plus refinement.
pub fn reference_speed<const N: usize>(reference: &impl ReferenceTrajectory<N>, t_end: f64) -> Extremum {
    let points = (t_end * 1000.0).round() as usize + 1;
    maximize(|t| reference.jet(t)[1].norm(), 0.0, t_end, points)
}

/// The constants of Sec. 4.3 for a 2-joint robot over its elbow's `range` (q1 enters
/// neither M nor C, so a 1-D sweep of q2 at q1 = 0 covers every configuration): λmin{M}
/// and λmax{M} ([`mass_eigenvalue_range`]), the tight kC1 ([`coriolis_gain`]) and
/// sup ‖q̇ld‖ of `reference` on [0, t_end] ([`reference_speed`]).
pub fn two_joint_constants<R: RigidDynamics<2, P>, const P: usize>(
    beta: &SVector<f64, P>,
    range: (f64, f64),
    reference: &impl ReferenceTrajectory<2>,
    t_end: f64,
) -> Constants {
    let elbow = |q2: f64| SVector::from([0.0, q2]);
    let (min, max) = mass_eigenvalue_range::<R, 2, P>(beta, elbow, range);
    Constants {
        speed: reference_speed(reference, t_end).value,
        mass_max: max.value,
        mass_min: min.value,
        kc1: coriolis_gain::<R, P>(beta, elbow, range).value,
    }
}

/// sup over unit x, y of ‖C(q, x) y‖ at one q for any number of joints: the largest
/// zᵀC(q, x)y over unit x, y, z by alternating maximization — for fixed x, (z, y) the
/// top singular pair of C(q, x); for fixed (y, z), x ∥ g with g_k = zᵀC(q, e_k)y (C is
/// linear in its second argument, which the verification suite checks) — from `restarts`
/// reproducible random x. Each step cannot decrease the value, so it converges to a
/// local maximum; the restarts make the global one likely (a lower bound in any case).
pub fn coriolis_gain_at_any<R: RigidDynamics<N, P>, const N: usize, const P: usize>(
    beta: &SVector<f64, P>,
    q: &SVector<f64, N>,
    restarts: usize,
    seed: u64,
) -> f64 {
    let basis: [SMatrix<f64, N, N>; N] =
        core::array::from_fn(|k| R::coriolis_matrix(beta, q, &SVector::from_fn(|i, _| if i == k { 1.0 } else { 0.0 })));
    let mut best = 0.0f64;
    for r in 0..restarts as u64 {
        let mut x = uniform::<N>((seed << 32) + r, 1.0).normalize();
        let mut value = 0.0f64;
        for _ in 0..200 {
            let c: SMatrix<f64, N, N> = (0..N).map(|k| basis[k] * x[k]).sum();
            let svd = DMatrix::from_column_slice(N, N, c.as_slice()).svd(true, true);
            let top = svd.singular_values.imax();
            let (u, v_t) = (svd.u.expect("u"), svd.v_t.expect("v"));
            let (z, y) = (SVector::<f64, N>::from_fn(|i, _| u[(i, top)]), SVector::<f64, N>::from_fn(|i, _| v_t[(top, i)]));
            let g = SVector::<f64, N>::from_fn(|k, _| z.dot(&(basis[k] * y)));
            let next = g.norm();
            if next == 0.0 {
                break;
            }
            x = g / next;
            let done = next - value <= 1e-13 * next;
            value = value.max(next);
            if done {
                break;
            }
        }
        best = best.max(value);
    }
    best
}

/// Property 2's tight kC1 estimated for any generated robot, and the per-q analytic
/// bound beside it ([`coriolis_gain_survey`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoriolisSurvey<const N: usize> {
    /// The largest [`coriolis_gain_at_any`] found (a lower bound on the tight kC1).
    pub tight: f64,
    /// Where.
    pub at: SVector<f64, N>,
    /// The largest ‖c(q)‖_F at the configurations evaluated (a sampled estimate of
    /// sup_q ‖c(q)‖_F: rigorous at each q, not over all q).
    pub frobenius: f64,
    /// min over the evaluated q of ‖c(q)‖_F − the gain at q (≥ 0: the bound holds there).
    pub bound_margin: f64,
}

/// [`coriolis_gain_survey`] of the robot it visits at its nominal β:
/// (the tight kC1 found, the largest ‖c(q)‖_F seen, the bound margin).
#[derive(Debug, Clone, Copy)]
pub struct NominalCoriolisSurvey {
    /// Random configurations, then refinement sweeps.
    pub budget: (usize, usize),
    /// Seed of the configurations.
    pub seed: u64,
}

impl RobotVisitor for NominalCoriolisSurvey {
    type Output = (f64, f64, f64);

    fn visit<R, const N: usize, const P: usize, const S: usize, const X: usize>(&mut self) -> (f64, f64, f64)
    where
        R: ScaledRegressor<N, P, S>,
    {
        let s = coriolis_gain_survey::<R, N, P>(&R::nominal_base_parameters(), self.budget, self.seed);
        (s.tight, s.frobenius, s.bound_margin)
    }
}

/// [`coriolis_gain_at_any`] (4 restarts) over `samples` reproducible random
/// q ∈ (−π, π)ⁿ (the generated robots carry no joint limits; prismatic coordinates
/// are sampled on the same interval), then `sweeps` sweeps of coordinate-wise
/// golden-section refinement on ±0.3 around the best q.
pub fn coriolis_gain_survey<R: RigidDynamics<N, P>, const N: usize, const P: usize>(
    beta: &SVector<f64, P>,
    (samples, sweeps): (usize, usize),
    seed: u64,
) -> CoriolisSurvey<N> {
    let gain = |q: &SVector<f64, N>| coriolis_gain_at_any::<R, N, P>(beta, q, 4, seed);
    let frobenius = |q: &SVector<f64, N>| christoffel_bounds::<R, N, P>(beta, q).0;
    let mut survey = CoriolisSurvey { tight: 0.0, at: SVector::zeros(), frobenius: 0.0, bound_margin: f64::INFINITY };
    let visit = |q: &SVector<f64, N>, s: &mut CoriolisSurvey<N>| {
        let (g, f) = (gain(q), frobenius(q));
        s.frobenius = s.frobenius.max(f);
        s.bound_margin = s.bound_margin.min(f - g);
        if g > s.tight {
            s.tight = g;
            s.at = *q;
        }
        g
    };
    for c in 0..samples as u64 {
        visit(&uniform::<N>((seed << 40) + c, core::f64::consts::PI), &mut survey);
    }
    for _ in 0..sweeps {
        for i in 0..N {
            let base = survey.at;
            let at = |s: f64| {
                let mut q = base;
                q[i] = s;
                q
            };
            let best = maximize(|s| gain(&at(s)), base[i] - 0.3, base[i] + 0.3, 11);
            visit(&at(best.at), &mut survey);
        }
    }
    survey
}

/// A certified upper bound on sup over all s of ‖c(q(s))‖_F along a 2π-periodic
/// one-parameter family `config` (the rig: q = (0, q2), q1 does not enter M).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrobeniusCertificate {
    /// The bound √(max_grid T / (1 − ½(dπ/m)²)), T = ‖c‖_F², on m points.
    pub bound: f64,
    /// The largest |Fourier coefficient| of T above degree d, relative to the largest
    /// one: ≈ 0 (rounding) confirms T is a trigonometric polynomial of degree ≤ d.
    pub high_degree: f64,
}

/// Certifies sup_s ‖c(q(s))‖_F for a family on which T(s) = ‖c(q(s))‖_F² is a
/// trigonometric polynomial of degree ≤ `degree` (true for revolute joints, whose M
/// is polynomial in their cos, sin; checked by the DFT of T on the `points` grid). At
/// the maximizer s* of T, T'(s*) = 0 and Bernstein's inequality ‖T''‖ ≤ d²‖T‖ give
/// T(s*) − T(g) ≤ ½d²‖T‖(π/m)² for the nearest of m equispaced grid points g, hence
/// ‖T‖ ≤ max_grid T / (1 − ½(dπ/m)²): an upper bound over all s, not only the grid.
pub fn frobenius_certificate<R: RigidDynamics<N, P>, const N: usize, const P: usize>(
    beta: &SVector<f64, P>,
    config: impl Fn(f64) -> SVector<f64, N>,
    points: usize,
    degree: usize,
) -> FrobeniusCertificate {
    let step = 2.0 * core::f64::consts::PI / points as f64;
    let t: Vec<f64> = (0..points).map(|i| christoffel_bounds::<R, N, P>(beta, &config(i as f64 * step)).0.powi(2)).collect();
    let coefficient = |k: usize| {
        let (c, s) = t.iter().enumerate().fold((0.0, 0.0), |(c, s), (i, v)| {
            let a = (k * i) as f64 * step;
            (c + v * a.cos(), s + v * a.sin())
        });
        (c * c + s * s).sqrt() / points as f64
    };
    let coefficients: Vec<f64> = (0..=points / 2).map(coefficient).collect();
    let largest = coefficients.iter().copied().fold(0.0, f64::max);
    let high = coefficients.iter().skip(degree + 1).copied().fold(0.0, f64::max);
    let max_grid = t.iter().copied().fold(0.0, f64::max);
    let shrink = 1.0 - 0.5 * (degree as f64 * core::f64::consts::PI / points as f64).powi(2);
    FrobeniusCertificate { bound: (max_grid / shrink).sqrt(), high_degree: high / largest }
}

/// The constants of Sec. 4.3 for any generated robot, by sampling: λmin{M}, λmax{M}
/// and kC1 ([`coriolis_gain_at_any`], 4 restarts) at `samples` configurations spread
/// over the joint `ranges` (a low-discrepancy Weyl sequence), and sup ‖q̇ld‖ of
/// `reference` on [0, t_end]. Sampled, not certified: the λ's are the extremes seen,
/// kC1 a lower bound on its supremum (see [`SampledConstants::frobenius`]).
pub fn sampled_constants<R: RigidDynamics<N, P>, const N: usize, const P: usize>(
    beta: &SVector<f64, P>,
    ranges: &[(f64, f64); N],
    reference: &impl ReferenceTrajectory<N>,
    t_end: f64,
    samples: usize,
) -> SampledConstants {
    let mut mass_min = f64::INFINITY;
    let (mut mass_max, mut kc1, mut frobenius) = (0.0f64, 0.0f64, 0.0f64);
    for s in 0..samples {
        let q = fjr_controller::design::spread_configuration(s, ranges);
        let (lo, hi) = mass_eigenvalues::<R, N, P>(beta, &q);
        mass_min = mass_min.min(lo);
        mass_max = mass_max.max(hi);
        kc1 = kc1.max(coriolis_gain_at_any::<R, N, P>(beta, &q, 4, s as u64));
        frobenius = frobenius.max(christoffel_bounds::<R, N, P>(beta, &q).0);
    }
    SampledConstants {
        constants: Constants { speed: reference_speed(reference, t_end).value, mass_max, mass_min, kc1 },
        frobenius,
        samples,
    }
}

/// [`sampled_constants`]' result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampledConstants {
    /// λ's, kC1 and ‖q̇ld‖ as used by the conditions.
    pub constants: Constants,
    /// The largest ‖c(q)‖_F at the same configurations: an upper bound on the gain at
    /// each of them (so kC1 ≤ it there), not over every q.
    pub frobenius: f64,
    /// How many configurations were evaluated.
    pub samples: usize,
}

//! **ANN** — adaptive neural-network feedback linearization, eqs (84)–(88) (Ge, Lee
//! & Tan 1998, ref. \[65\]), read as in docs/equations.md §3 ("read in full").
//!
//! Outputs y = (ql, q̇l, q̈l, q⃛l), y⁽⁴⁾ = f_y + M_y τm with M_y = M⁻¹KJ⁻¹ and f_y
//! re-derived ([`RobotModel::fourth_order`]; the printed (86) is garbled). With
//! e = qld − ql and x̃ = [e, ė, ë, e⃛]:
//!
//! * u_nn = M̂y⁻¹(−F̂y + qld⁽⁴⁾ + K1 e + K2 ė + K3 ë + K4 e⃛), (85) M̂y = M_y + ΔM̂,
//!   F̂y = f_y + ΔF̂;
//! * ΔF̂_i = φ̂_iᵀ η(x) and ΔM̂_ik = ψ̂_ikᵀ ξ(ql), RBF vectors
//!   a_j(z) = exp(−‖z − μ_j 1‖²/σ²) of the state x = (ql, q̇l, qm, q̇m) and of ql.
//!   Reading: the printed labels are swapped — the *vector* network φ̂ᵀE(x) is the
//!   correction of f_y and the *matrix* network Ψ̂ᵀ·Ξ(ql) that of M_y (a matrix cannot
//!   correct the vector f_y); the printed "μnn_i" in (88) is u_nn,k, the input the
//!   entry ΔM̂_ik multiplies;
//! * s = B_Tᵀ P x̃ with A_Tᵀ P + P A_T = −Q ([`lyapunov_companion`]);
//! * (87) φ̂̇_i = −γ_i0 η s_i, (88) ψ̂̇_ik = −γ_ik ξ u_nn,k s_i, u_rb = +δ s/‖s‖
//!   (0 where s = 0), τm = u_nn + u_rb. Reading: the printed signs (+ in (87)–(88),
//!   − in u_rb) are those of Ge et al.'s error x̃ = y − y_d; with x̃ = y_d − y
//!   (docs/equations.md §3; the sign u_nn's K-terms use) they flip, else V = x̃ᵀPx̃ + Σ‖φ̃‖²/γ
//!   gains +2sᵀ(…) terms (tested).
//!
//! Derivative signals: q̈l, q⃛l from the model ([`DerivativeSource::Analytic`],
//! [`RobotModel::link_jet`]) or G1²(ql), G1³(ql) ((75) and one more stage;
//! [`DerivativeSource::Filtered`]). Integration: explicit Euler at T.

use fjr_robots::RigidDynamics;
use nalgebra::{SMatrix, SVector};

use crate::controller::{all_finite, guarded_step, Controller, Fault, Measurement};
use crate::filters::DerivativeFilter;
use crate::model::{DerivativeSource, RobotModel, Setup};
use crate::params::{diagonal_positive, finite, positive_scalar, positive_vector, GainError};
use crate::jet::Jet;

/// The ANN gains of (84)–(88), N joints, LY neurons per network.
///
/// In a configuration (feature `serde`) K1 … K4 are written as their diagonals, γ_ik row by row
/// (`fjr_core::gain_format`). `Default` is every gain zero: the shape a configuration
/// is checked against, not gains a controller accepts.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct AnnGains<const N: usize, const LY: usize> {
    /// K1 … K4 of u_nn and A_T (diagonal).
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::diagonals"))]
    pub k: [SMatrix<f64, N, N>; 4],
    /// Diagonal of Q per derivative order: q\[0\] for e, … q\[3\] for e⃛.
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::entries_each"))]
    pub q: [SVector<f64, N>; 4],
    /// γ_i0 of (87).
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::entries"))]
    pub gamma_phi: SVector<f64, N>,
    /// γ_ik of (88).
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::rows"))]
    pub gamma_psi: SMatrix<f64, N, N>,
    /// RBF centres μ_j (each the vector μ_j·1).
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::entries"))]
    pub centres: SVector<f64, LY>,
    /// RBF width σ².
    pub width2: f64,
    /// δ of u_rb (not printed in Sec. 5.1).
    pub delta: f64,
}

impl<const N: usize, const LY: usize> Default for AnnGains<N, LY> {
    /// Every gain zero.
    fn default() -> Self {
        Self {
            k: [SMatrix::zeros(); 4],
            q: [SVector::zeros(); 4],
            gamma_phi: SVector::zeros(),
            gamma_psi: SMatrix::zeros(),
            centres: SVector::zeros(),
            width2: 0.0,
            delta: 0.0,
        }
    }
}

impl AnnGains<2, 10> {
    /// Sec. 5.1: K1 = diag(58320, 233280), K2 = diag(15336, 30672), K3 = diag(1908,
    /// 1908), K4 = diag(78, 78), Q = diag{1000, 1000, 10, …, 10}, γ10 = 5, γ20 = 10,
    /// γ11 = 0.01, γ12 = 0.05, γ21 = 0.05, γ22 = 0.01, μ = 0, σ² = 10, L_y = 10;
    /// δ = 0.01 (not printed).
    pub fn paper_rig() -> Self {
        let d = |a: f64, b: f64| SMatrix::from_diagonal(&SVector::from([a, b]));
        Self {
            k: [d(58320.0, 233280.0), d(15336.0, 30672.0), d(1908.0, 1908.0), d(78.0, 78.0)],
            q: [SVector::from([1000.0, 1000.0]), SVector::repeat(10.0), SVector::repeat(10.0), SVector::repeat(10.0)],
            gamma_phi: SVector::from([5.0, 10.0]),
            gamma_psi: SMatrix::from([[0.01, 0.05], [0.05, 0.01]]),
            centres: SVector::zeros(),
            width2: 10.0,
            delta: 0.01,
        }
    }
}

impl<const N: usize, const LY: usize> AnnGains<N, LY> {
    /// K_i diagonal positive definite with A_T Hurwitz on every joint, Q positive,
    /// γ's, σ², δ positive.
    pub fn validate(&self) -> Result<(), GainError> {
        const K: [&str; 4] = ["K1", "K2", "K3", "K4"];
        for (k, name) in self.k.iter().zip(K) {
            diagonal_positive(name, k)?;
        }
        for i in 0..N {
            if !companion_is_hurwitz([0, 1, 2, 3].map(|o| self.k[o][(i, i)])) {
                return Err(GainError::NotHurwitz("K1..K4"));
            }
        }
        for q in &self.q {
            positive_vector("Q", q)?;
        }
        positive_vector("gamma_i0", &self.gamma_phi)?;
        finite("gamma_ik", &self.gamma_psi)?;
        if self.gamma_psi.iter().any(|&x| x <= 0.0) {
            return Err(GainError::NonPositive("gamma_ik"));
        }
        finite("mu", &self.centres)?;
        positive_scalar("sigma^2", self.width2)?;
        positive_scalar("delta", self.delta)
    }
}

/// Solves A x = b by Gaussian elimination with partial pivoting; `None` if singular.
/// (nalgebra's LU needs `Const<N>: DimMin` bounds that a const-generic N cannot
/// state on stable Rust.)
pub(crate) fn solve<const D: usize>(mut a: SMatrix<f64, D, D>, mut b: SVector<f64, D>) -> Option<SVector<f64, D>> {
    for c in 0..D {
        let p = (c..D).max_by(|&i, &j| a[(i, c)].abs().total_cmp(&a[(j, c)].abs()))?;
        if a[(p, c)].abs().partial_cmp(&0.0) != Some(core::cmp::Ordering::Greater) {
            return None;
        }
        a.swap_rows(c, p);
        b.swap_rows(c, p);
        for r in c + 1..D {
            let f = a[(r, c)] / a[(c, c)];
            for k in c..D {
                a[(r, k)] -= f * a[(c, k)];
            }
            b[r] -= f * b[c];
        }
    }
    for c in (0..D).rev() {
        let s: f64 = (c + 1..D).map(|k| a[(c, k)] * b[k]).sum();
        b[c] = (b[c] - s) / a[(c, c)];
    }
    Some(b)
}

/// Whether s⁴ + k4 s³ + k3 s² + k2 s + k1 (`k = [k1, k2, k3, k4]`) is Hurwitz, by
/// the Routh–Hurwitz conditions for a quartic: every coefficient positive,
/// k4 k3 > k2 and k4 k3 k2 > k2² + k4² k1. A_T must be Hurwitz for (85)'s P to exist
/// and be positive definite; positive K1..K4 alone do not make it so (k = 1, 1, 1, 1
/// is not).
pub fn companion_is_hurwitz(k: [f64; 4]) -> bool {
    let [k1, k2, k3, k4] = k;
    k.iter().all(|&c| c > 0.0) && k4 * k3 > k2 && k4 * k3 * k2 > k2 * k2 + k4 * k4 * k1
}

/// P of A_Tᵀ P + P A_T = −Q for one joint: A = companion of s⁴ + k4 s³ + k3 s² +
/// k2 s + k1 (rows [0 1 0 0], [0 0 1 0], [0 0 0 1], [−k1 −k2 −k3 −k4]), Q = diag(q).
///
/// With diagonal K_i and Q the 4n×4n equation decouples into n such 4×4 equations
/// (permute x̃ joint by joint). Solved exactly by the Kronecker form
/// (I ⊗ Aᵀ + Aᵀ ⊗ I) vec P = −vec Q (16 × 16, pivoted elimination, one step of
/// iterative refinement; nalgebra's LU), then symmetrized. `None` unless the
/// solution exists and is positive definite (A Hurwitz and Q > 0).
pub fn lyapunov_companion(k: [f64; 4], q: [f64; 4]) -> Option<SMatrix<f64, 4, 4>> {
    let mut a = SMatrix::<f64, 4, 4>::zeros();
    for i in 0..3 {
        a[(i, i + 1)] = 1.0;
    }
    for j in 0..4 {
        a[(3, j)] = -k[j];
    }
    let mut l = SMatrix::<f64, 16, 16>::zeros();
    for i in 0..4 {
        for j in 0..4 {
            for m in 0..4 {
                l[(i + 4 * j, m + 4 * j)] += a[(m, i)];
                l[(i + 4 * j, i + 4 * m)] += a[(m, j)];
            }
        }
    }
    let rhs = SVector::<f64, 16>::from_fn(|r, _| if r % 5 == 0 { -q[r / 5] } else { 0.0 });
    let lu = l.lu();
    let x = lu.solve(&rhs)?;
    let x = x + lu.solve(&(rhs - l * x))?;
    let p = SMatrix::<f64, 4, 4>::from_column_slice(x.as_slice());
    let p = (p + p.transpose()) * 0.5;
    p.cholesky().map(|_| p)
}

#[derive(Debug, Clone, Copy)]
struct AnnFilters<const N: usize> {
    qdd: DerivativeFilter<N, 2>,
    qddd: DerivativeFilter<N, 3>,
}

#[derive(Debug, Clone, Copy)]
struct AnnState<const N: usize, const LY: usize> {
    /// Column i = φ̂_i.
    phi: SMatrix<f64, LY, N>,
    /// psi\[k\] column i = ψ̂_ik.
    psi: [SMatrix<f64, LY, N>; N],
    filters: Option<AnnFilters<N>>,
}

/// The ANN controller (84)–(88) for robot `R`, LY neurons per network.
#[derive(Debug, Clone, Copy)]
pub struct Ann<R, const N: usize, const P: usize, const LY: usize> {
    gains: AnnGains<N, LY>,
    model: RobotModel<R, N, P>,
    /// Per joint, the 4×4 Lyapunov block.
    p: [SMatrix<f64, 4, 4>; N],
    period: f64,
    initial: AnnState<N, LY>,
    state: AnnState<N, LY>,
    fault: Option<Fault>,
}

impl<R: RigidDynamics<N, P>, const N: usize, const P: usize, const LY: usize> Ann<R, N, P, LY> {
    /// The controller; φ̂(0) = 0, ψ̂(0) = 0 (Sec. 5.1); P solved once here.
    pub fn new(gains: AnnGains<N, LY>, setup: Setup<N, P>) -> Result<Self, GainError> {
        gains.validate()?;
        setup.validate()?;
        let mut p = [SMatrix::zeros(); N];
        for (i, pi) in p.iter_mut().enumerate() {
            let k = [0, 1, 2, 3].map(|o| gains.k[o][(i, i)]);
            let q = [0, 1, 2, 3].map(|o| gains.q[o][i]);
            *pi = lyapunov_companion(k, q).ok_or(GainError::NotHurwitz("K1..K4"))?;
        }
        let filters = match setup.derivatives {
            DerivativeSource::Analytic => None,
            DerivativeSource::Filtered => {
                Some(AnnFilters { qdd: setup.derivative_filter()?, qddd: setup.derivative_filter()? })
            }
        };
        let initial = AnnState { phi: SMatrix::zeros(), psi: [SMatrix::zeros(); N], filters };
        Ok(Self { gains, model: RobotModel::new(setup.parameters)?, p, period: setup.period, initial, state: initial, fault: None })
    }

    /// The per-joint Lyapunov blocks P_i (rows/columns: e_i, ė_i, ë_i, e⃛_i).
    pub fn lyapunov_blocks(&self) -> [SMatrix<f64, 4, 4>; N] {
        self.p
    }
}

/// The RBF vector a_j(z) = exp(−‖z − μ_j 1‖²/σ²) of the stacked vectors `z`.
fn rbf<const N: usize, const LY: usize>(z: &[SVector<f64, N>], centres: &SVector<f64, LY>, width2: f64) -> SVector<f64, LY> {
    centres.map(|c| libm::exp(-z.iter().map(|v| v.map(|x| (x - c) * (x - c)).sum()).sum::<f64>() / width2))
}

struct AnnCore<'a, R, const N: usize, const P: usize, const LY: usize> {
    g: &'a AnnGains<N, LY>,
    model: &'a RobotModel<R, N, P>,
    p: &'a [SMatrix<f64, 4, 4>; N],
    period: f64,
}

impl<R: RigidDynamics<N, P>, const N: usize, const P: usize, const LY: usize> AnnCore<'_, R, N, P, LY> {
    fn compute(&self, m: &Measurement<N>, r: &Jet<SVector<f64, N>, 5>, st: &AnnState<N, LY>) -> Option<(SVector<f64, N>, AnnState<N, LY>)> {
        let g = self.g;
        let mut next = *st;
        let jq = match &mut next.filters {
            None => self.model.link_jet(m)?,
            Some(f) => Jet([m.state.ql, m.state.qld, f.qdd.update(m.state.ql), f.qddd.update(m.state.ql)]),
        };
        let x = [r[0] - jq[0], r[1] - jq[1], r[2] - jq[2], r[3] - jq[3]];
        let fo = self.model.fourth_order(&jq, m)?;
        let eta = rbf(&[m.state.ql, m.state.qld, m.state.qm, m.state.qmd], &g.centres, g.width2);
        let xi = rbf(&[m.state.ql], &g.centres, g.width2);
        let f_hat = fo.f + st.phi.transpose() * eta;
        let m_hat = fo.m + SMatrix::<f64, N, N>::from_fn(|i, k| st.psi[k].column(i).dot(&xi));
        let v = r[4] + g.k[0] * x[0] + g.k[1] * x[1] + g.k[2] * x[2] + g.k[3] * x[3] - f_hat;
        let u_nn = solve(m_hat, v)?;
        let s = SVector::<f64, N>::from_fn(|i, _| (0..4).map(|o| self.p[i][(3, o)] * x[o][i]).sum());
        let ns = s.norm();
        let u_rb = if ns > 0.0 { s * (g.delta / ns) } else { SVector::zeros() };
        for i in 0..N {
            let rate = -g.gamma_phi[i] * s[i] * self.period;
            next.phi.column_mut(i).axpy(rate, &eta, 1.0);
            for k in 0..N {
                let rate = -g.gamma_psi[(i, k)] * u_nn[k] * s[i] * self.period;
                next.psi[k].column_mut(i).axpy(rate, &xi, 1.0);
            }
        }
        Some((u_nn + u_rb, next))
    }
}

impl<R: RigidDynamics<N, P>, const N: usize, const P: usize, const LY: usize> Controller<N> for Ann<R, N, P, LY> {
    fn name(&self) -> &'static str {
        "ANN"
    }

    fn step(&mut self, measurement: &Measurement<N>, reference: &Jet<SVector<f64, N>, 5>) -> SVector<f64, N> {
        let core = AnnCore { g: &self.gains, model: &self.model, p: &self.p, period: self.period };
        guarded_step(
            &mut self.fault,
            &mut self.state,
            measurement,
            reference,
            |s| all_finite(&s.phi) && s.psi.iter().all(all_finite),
            |s| core.compute(measurement, reference, s),
        )
    }

    fn fault(&self) -> Option<Fault> {
        self.fault
    }

    fn reset(&mut self) {
        self.state = self.initial;
        self.fault = None;
    }
}

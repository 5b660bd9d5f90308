//! Property 3 (eqs (10)–(11)) and Assumption 1 (eq (12), with Φθ = K⁻¹Yβ of
//! docs/equations.md §2) as relative residuals of the generated code of any robot, and the
//! Christoffel structure of C (C(q, x)_ij = Σ_k c_ijk x_k with c from ∂M/∂q).

use fjr_robots::{Jet, JointVector, RigidDynamics, RobotVisitor, ScaledRegressor};
use nalgebra::{SMatrix, SVector};

/// Relative residuals (max-entry norms, divided by the scale of the terms) at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Residuals {
    /// (Ṁ − 2C) + (Ṁ − 2C)ᵀ: zero iff xᵀ(½Ṁ − C)x = 0 for all x (10).
    pub skew: f64,
    /// Ṁ − C − Cᵀ (11).
    pub split: f64,
    /// C(q, q̇) − Σ_k c_ijk(q) q̇_k with c from the generated ∂M/∂q (Christoffel).
    pub christoffel: f64,
    /// Y(q, q̇, v, a)β − (M a + C v + Fvl v + g) (Assumption 1).
    pub regressor: f64,
    /// Φ(q, q̇, a)θ − K⁻¹ Y(q, q̇, q̇, a)β (12) with θ = β_b/k_row.
    pub scaled: f64,
}

impl Residuals {
    /// The largest of the residuals.
    pub fn worst(&self) -> f64 {
        [self.skew, self.split, self.christoffel, self.regressor, self.scaled].into_iter().fold(0.0, f64::max)
    }
}

fn relative(residual: f64, scale: f64) -> f64 {
    residual / (1.0 + scale)
}

/// The residuals of robot `R` at β, stiffnesses `k`, the joint jet (q, q̇, q̈) and the
/// Slotine–Li arguments v, a.
pub fn residuals<R: ScaledRegressor<N, P, S>, const N: usize, const P: usize, const S: usize>(
    beta: &SVector<f64, P>,
    k: &SVector<f64, N>,
    jet: &Jet<JointVector<N>, 4>,
    v: &SVector<f64, N>,
    a: &SVector<f64, N>,
) -> Residuals {
    let (q, qd) = (&jet[0], &jet[1]);
    let m = R::mass_matrix(beta, q);
    let m_dot = R::mass_matrix_jet(beta, jet)[1];
    let c = R::coriolis_matrix(beta, q, qd);
    let mc = m_dot - c * 2.0;
    let scale = m_dot.amax() + c.amax();
    let symbols = crate::constants::christoffel::<R, N, P>(beta, q);
    let from_symbols: SMatrix<f64, N, N> = (0..N).map(|kk| symbols[kk] * qd[kk]).sum();
    let dynamics = m * a + R::coriolis_matrix(beta, q, qd) * v + R::friction(beta, v) + R::gravity(beta, q);
    let yb = R::regressor(q, qd, v, a) * beta;
    let theta = R::scaled_parameters(beta, k);
    let w = R::regressor(q, qd, qd, a) * beta;
    let phi_theta = R::scaled_regressor(q, qd, a) * theta;
    Residuals {
        skew: relative((mc + mc.transpose()).amax(), scale),
        split: relative((m_dot - c - c.transpose()).amax(), scale),
        christoffel: relative((c - from_symbols).amax(), scale),
        regressor: relative((yb - dynamics).amax(), dynamics.amax()),
        scaled: relative((phi_theta - w.component_div(k)).amax(), w.component_div(k).amax()),
    }
}

/// Whether a dynamically sized M (the engine's, of random trees) is symmetric (to
/// `tol`, relative) and positive definite (Cholesky).
pub fn is_symmetric_positive_definite_dyn(m: &nalgebra::DMatrix<f64>, tol: f64) -> bool {
    (m - m.transpose()).amax() <= tol * m.amax() && m.clone().cholesky().is_some()
}

pub use fjr_conditions::constants::uniform;

/// The componentwise worst [`Residuals`] of robot `R` (nominal β) over `cases`
/// reproducible random states: q ∈ (−3.2, 3.2), q̇, v ∈ (−2, 2), q̈, a ∈ (−5, 5),
/// stiffnesses k ∈ (1, 11).
pub fn worst_residuals<R: ScaledRegressor<N, P, S>, const N: usize, const P: usize, const S: usize>(cases: usize, seed: u64) -> Residuals {
    let beta = R::nominal_base_parameters();
    let mut worst = Residuals { skew: 0.0, split: 0.0, christoffel: 0.0, regressor: 0.0, scaled: 0.0 };
    for c in 0..cases as u64 {
        let s = (seed << 32) + 8 * c;
        let jet = Jet([uniform(s, 3.2), uniform(s + 1, 2.0), uniform(s + 2, 5.0), SVector::zeros()]);
        let k = uniform::<N>(s + 5, 1.0).map(|x| 1.0 + 10.0 * x.abs());
        let r = residuals::<R, N, P, S>(&beta, &k, &jet, &uniform(s + 3, 2.0), &uniform(s + 4, 5.0));
        worst = Residuals {
            skew: worst.skew.max(r.skew),
            split: worst.split.max(r.split),
            christoffel: worst.christoffel.max(r.christoffel),
            regressor: worst.regressor.max(r.regressor),
            scaled: worst.scaled.max(r.scaled),
        };
    }
    worst
}

/// Property 1 on robot `R` (nominal β) over `cases` reproducible random q ∈ (−π, π):
/// min λmin{M}/λmax{M} (of the symmetric part), or −1 if some M is not symmetric to
/// 1e-12 relative.
pub fn worst_mass_definiteness<R: RigidDynamics<N, P>, const N: usize, const P: usize>(cases: usize, seed: u64) -> f64 {
    let beta = R::nominal_base_parameters();
    (0..cases as u64)
        .map(|c| {
            let q = uniform::<N>((seed << 32) + c, core::f64::consts::PI);
            let m = R::mass_matrix(&beta, &q);
            if (m - m.transpose()).amax() > 1e-12 * m.amax() {
                return -1.0;
            }
            let (lo, hi) = crate::constants::mass_eigenvalues::<R, N, P>(&beta, &q);
            lo / hi
        })
        .fold(f64::INFINITY, f64::min)
}

/// [`worst_residuals`] of the robot it visits, over `cases` states from `seed`.
#[derive(Debug, Clone, Copy)]
pub struct WorstResiduals {
    /// States tried.
    pub cases: usize,
    /// Seed of the states.
    pub seed: u64,
}

impl RobotVisitor for WorstResiduals {
    type Output = Residuals;

    fn visit<R, const N: usize, const P: usize, const S: usize, const X: usize>(&mut self) -> Residuals
    where
        R: ScaledRegressor<N, P, S>,
    {
        worst_residuals::<R, N, P, S>(self.cases, self.seed)
    }
}

/// [`worst_mass_definiteness`] of the robot it visits, over `cases` configurations from `seed`.
#[derive(Debug, Clone, Copy)]
pub struct WorstMassDefiniteness {
    /// Configurations tried.
    pub cases: usize,
    /// Seed of the configurations.
    pub seed: u64,
}

impl RobotVisitor for WorstMassDefiniteness {
    type Output = f64;

    fn visit<R, const N: usize, const P: usize, const S: usize, const X: usize>(&mut self) -> f64
    where
        R: ScaledRegressor<N, P, S>,
    {
        worst_mass_definiteness::<R, N, P>(self.cases, self.seed)
    }
}

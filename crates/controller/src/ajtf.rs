//! **AJTF** — adaptive control with joint torque feedback, eqs (80)–(83) (Tian &
//! Goldenberg 1995, ref. \[72\]), read as in docs/equations.md §3 ("read in full"):
//!
//! * τs = K(qm − ql), el = ql − qld, vl = q̇ld − Λ el, rl = q̇l − vl;
//! * (80) τsd = Y(ql, q̇l, vl, v̇l) θ̂ − K_LD rl, Y the generated Slotine–Li regressor
//!   (P base parameters, no K scaling; for the rig θ1, θ2, θ3, θ6, θ7);
//! * (81)–(82) θ̂̇ = −Γ2 Yᵀ rl, θ̂ reset into \[l, b\] after each Euler step;
//! * eτ = τs − τsd, vτ = τ̇sd − Λτ eτ, rτ = τ̇s − vτ;
//! * (83) τm = Φτ (θτ + Δμ) − KτD rτ, with θτ = [J, Fvm, 1, Fvm/K, J/K] from the
//!   nominal J, Fvm, K, Φτ's row i = [q̈li, q̇li, τsi, vτi, v̇τi] in the matching
//!   columns (docs/equations.md §3: from J K⁻¹ τ̈s + Fvm K⁻¹ τ̇s + τs + J q̈l + Fvm q̇l = τm with τ̈s,
//!   τ̇s → v̇τ, vτ), and the robust term Δμ = −ρ Φτᵀrτ/‖Φτᵀrτ‖ if ‖Φτᵀrτ‖ > ε2,
//!   −(ρ/ε2) Φτᵀrτ otherwise.
//!
//! Reading: (83) prints θτ − Δμ, which with the printed Δμ adds +ρΦτΦτᵀrτ/‖·‖ — a
//! term *along* rτ, destabilizing in the torque-error dynamics
//! J K⁻¹ ṙτ + Fvm K⁻¹ rτ = Φτ(…) − KτD rτ. The robust design (Spong's) is θτ + Δμ,
//! implemented here.
//!
//! Derivative signals. τ̇s = K(q̇m − q̇l) is measured in both modes. Analytic: with
//! q̈l, q⃛l from the model ([`crate::RobotModel::link_jet`], model-based),
//! v̇l = q̈ld − Λ ėl, v̈l = q⃛ld − Λ ël, v⃛l = qld⁽⁴⁾ − Λ e⃛l, ṙl = q̈l − v̇l,
//! r̈l = q⃛l − v̈l, (Y, Ẏ, Ÿ) the generated jet, θ̂̈ = −Γ2(Ẏᵀ rl + Yᵀ ṙl) (zero on
//! components held at a bound), τ̇sd = Ẏθ̂ + Yθ̂̇ − K_LD ṙl,
//! τ̈sd = Ÿθ̂ + 2Ẏθ̂̇ + Yθ̂̈ − K_LD r̈l, v̇τ = τ̈sd − Λτ(τ̇s − τ̇sd). Filtered (the rig):
//! q̈l = G1²(ql) (75), τ̇sd = G1(τsd), v̇τ = G1(vτ) (74), no model.

use fjr_robots::RigidDynamics;
use nalgebra::{SMatrix, SVector};

use crate::controller::{all_finite, guarded_step, Controller, Fault, Measurement};
use crate::filters::DerivativeFilter;
use crate::model::{DerivativeSource, RobotModel, Setup};
use crate::params::{diagonal_positive, finite, positive_scalar, positive_vector, GainError};
use crate::jet::Jet;

/// The AJTF gains of (80)–(83).
///
/// In a configuration (feature `serde`) matrix gains are written as their diagonals
/// (`fjr_core::gain_format`). `Default` is every gain zero: the shape a configuration
/// is checked against, not gains a controller accepts.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct AjtfGains<const N: usize, const P: usize> {
    /// K_LD of (80) (printed K_ID in Sec. 5.1).
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::diagonal"))]
    pub k_ld: SMatrix<f64, N, N>,
    /// KτD of (83).
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::diagonal"))]
    pub k_tau_d: SMatrix<f64, N, N>,
    /// Λ of vl.
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::diagonal"))]
    pub lambda: SMatrix<f64, N, N>,
    /// Λτ of vτ.
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::diagonal"))]
    pub lambda_tau: SMatrix<f64, N, N>,
    /// Diagonal of Γ2 (81).
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::entries"))]
    pub gamma2: SVector<f64, P>,
    /// Lower bounds l of (82).
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::entries"))]
    pub lower: SVector<f64, P>,
    /// Upper bounds b of (82).
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::entries"))]
    pub upper: SVector<f64, P>,
    /// ρ of Δμ.
    pub rho: f64,
    /// ε2 of Δμ.
    pub eps2: f64,
}

impl<const N: usize, const P: usize> Default for AjtfGains<N, P> {
    /// Every gain zero.
    fn default() -> Self {
        Self {
            k_ld: SMatrix::zeros(),
            k_tau_d: SMatrix::zeros(),
            lambda: SMatrix::zeros(),
            lambda_tau: SMatrix::zeros(),
            gamma2: SVector::zeros(),
            lower: SVector::zeros(),
            upper: SVector::zeros(),
            rho: 0.0,
            eps2: 0.0,
        }
    }
}

impl AjtfGains<2, 5> {
    /// Sec. 5.1: K_LD = diag(1.4, 0.5), KτD = diag(0.7, 0.08), Λ = diag(8, 10),
    /// Λτ = diag(9, 13), Γ2 = diag{0.03, 0.03, 0.01, 0.02, 0.03}, ρ = 0.01, ε2 = 0.001,
    /// and the bounds h = [0.05, 0.005, 0.005, 0.02, 0.001] read *around the nominal
    /// β* of `beta0`: l = β0 − h, b = β0 + h (the printed l = −h, b = h excludes
    /// Table 1's θ1 = 0.207 and θ7 = 0.0377).
    pub fn paper_rig(beta0: &SVector<f64, 5>) -> Self {
        let d = |a: f64, b: f64| SMatrix::from_diagonal(&SVector::from([a, b]));
        let h = SVector::from([0.05, 0.005, 0.005, 0.02, 0.001]);
        Self {
            k_ld: d(1.4, 0.5),
            k_tau_d: d(0.7, 0.08),
            lambda: d(8.0, 10.0),
            lambda_tau: d(9.0, 13.0),
            gamma2: SVector::from([0.03, 0.03, 0.01, 0.02, 0.03]),
            lower: beta0 - h,
            upper: beta0 + h,
            rho: 0.01,
            eps2: 0.001,
        }
    }
}

impl<const N: usize, const P: usize> AjtfGains<N, P> {
    /// Matrix gains diagonal positive definite, Γ2, ρ, ε2 positive, l < b.
    pub fn validate(&self) -> Result<(), GainError> {
        diagonal_positive("K_LD", &self.k_ld)?;
        diagonal_positive("K_tauD", &self.k_tau_d)?;
        diagonal_positive("Lambda", &self.lambda)?;
        diagonal_positive("Lambda_tau", &self.lambda_tau)?;
        positive_vector("Gamma2", &self.gamma2)?;
        finite("l", &self.lower)?;
        finite("b", &self.upper)?;
        if self.lower.iter().zip(self.upper.iter()).any(|(l, b)| l >= b) {
            return Err(GainError::EmptyInterval("l, b (82)"));
        }
        positive_scalar("rho", self.rho)?;
        positive_scalar("eps2", self.eps2)
    }
}

/// Filters of the rig's AJTF: G1²(ql), G1(τsd), G1(vτ).
#[derive(Debug, Clone, Copy)]
struct AjtfFilters<const N: usize> {
    qdd: DerivativeFilter<N, 2>,
    tau_sd: DerivativeFilter<N, 1>,
    v_tau: DerivativeFilter<N, 1>,
}

#[derive(Debug, Clone, Copy)]
struct AjtfState<const N: usize, const P: usize> {
    theta: SVector<f64, P>,
    filters: Option<AjtfFilters<N>>,
}

/// The AJTF controller (80)–(83) for robot `R`.
#[derive(Debug, Clone, Copy)]
pub struct Ajtf<R, const N: usize, const P: usize> {
    gains: AjtfGains<N, P>,
    model: RobotModel<R, N, P>,
    period: f64,
    initial: AjtfState<N, P>,
    state: AjtfState<N, P>,
    fault: Option<Fault>,
}

impl<R: RigidDynamics<N, P>, const N: usize, const P: usize> Ajtf<R, N, P> {
    /// The controller; θ̂(0) = the setup's β clamped into \[l, b\]; θτ from the setup's
    /// J, Fvm, K.
    pub fn new(gains: AjtfGains<N, P>, setup: Setup<N, P>) -> Result<Self, GainError> {
        gains.validate()?;
        setup.validate()?;
        let filters = match setup.derivatives {
            DerivativeSource::Analytic => None,
            DerivativeSource::Filtered => {
                Some(AjtfFilters {
                    qdd: setup.derivative_filter()?,
                    tau_sd: setup.derivative_filter()?,
                    v_tau: setup.derivative_filter()?,
                })
            }
        };
        let initial = AjtfState { theta: setup.parameters.beta.zip_zip_map(&gains.lower, &gains.upper, |x, l, b| x.clamp(l, b)), filters };
        Ok(Self { gains, model: RobotModel::new(setup.parameters)?, period: setup.period, initial, state: initial, fault: None })
    }

    /// The estimate θ̂τs.
    pub fn theta(&self) -> SVector<f64, P> {
        self.state.theta
    }
}

/// Whether component i is held by the projection (82): at a bound with its unprojected
/// rate pointing outward.
fn held<const P: usize>(i: usize, rate: &SVector<f64, P>, theta: &SVector<f64, P>, g_l: &SVector<f64, P>, g_b: &SVector<f64, P>) -> bool {
    (theta[i] <= g_l[i] && rate[i] < 0.0) || (theta[i] >= g_b[i] && rate[i] > 0.0)
}

/// θ̂̇ with the components held at a bound (and pushing outward) zeroed.
fn projected<const P: usize>(rate: SVector<f64, P>, theta: &SVector<f64, P>, g_l: &SVector<f64, P>, g_b: &SVector<f64, P>) -> SVector<f64, P> {
    SVector::from_fn(|i, _| if held(i, &rate, theta, g_l, g_b) { 0.0 } else { rate[i] })
}

/// τm of (83) from Φτ's entries (q̈l, q̇l, τs, vτ, v̇τ), rτ and the nominal J, Fvm, K.
fn torque_law<const N: usize>(
    g_rho: f64,
    g_eps2: f64,
    k_tau_d: &SMatrix<f64, N, N>,
    fl: &crate::params::FlexibleParameters<N>,
    columns: [SVector<f64, N>; 5],
    r_tau: &SVector<f64, N>,
) -> SVector<f64, N> {
    // Row i of Φτ holds columns[c][i] in column block c; θτ block c is:
    let theta = [fl.j, fl.fvm, SVector::repeat(1.0), fl.fvm.component_div(&fl.k), fl.j.component_div(&fl.k)];
    // Φτᵀ rτ, block c, joint i: columns[c][i] rτ[i]; ‖Φτ row i‖² = Σ_c columns[c][i]².
    let row_norm2 = SVector::<f64, N>::from_fn(|i, _| columns.iter().map(|c| c[i] * c[i]).sum());
    let norm = libm::sqrt(row_norm2.component_mul(&r_tau.component_mul(r_tau)).sum());
    // Φτ Δμ: row i, with Δμ = −ρ Φτᵀrτ / ‖Φτᵀrτ‖ (or / ε2 inside the boundary layer).
    let scale = if norm > g_eps2 { g_rho / norm } else { g_rho / g_eps2 };
    let robust = -row_norm2.component_mul(r_tau) * scale;
    let nominal = SVector::<f64, N>::from_fn(|i, _| (0..5).map(|c| columns[c][i] * theta[c][i]).sum());
    nominal + robust - k_tau_d * r_tau
}

/// One AJTF sample: the torque and the next state.
fn compute<R: RigidDynamics<N, P>, const N: usize, const P: usize>(
    g: &AjtfGains<N, P>,
    model: &RobotModel<R, N, P>,
    period: f64,
    m: &Measurement<N>,
    r: &Jet<SVector<f64, N>, 5>,
    st: &AjtfState<N, P>,
) -> Option<(SVector<f64, N>, AjtfState<N, P>)> {
    {
        let fl = &model.parameters.flexible;
        let (el, eld) = (m.state.ql - r[0], m.state.qld - r[1]);
        let vl = r[1] - g.lambda * el;
        let vld = r[2] - g.lambda * eld;
        let rl = m.state.qld - vl;
        let tau_s = fl.k.component_mul(&(m.state.qm - m.state.ql));
        let tau_s_d = fl.k.component_mul(&(m.state.qmd - m.state.qld));
        let mut next = *st;
        let (qdd, v_tau, v_tau_d, theta_d) = match &mut next.filters {
            None => {
                let lj = model.link_jet(m)?;
                let (eldd, elddd) = (lj[2] - r[2], lj[3] - r[3]);
                let vldd = r[3] - g.lambda * eldd;
                let vlddd = r[4] - g.lambda * elddd;
                let (rld, rldd) = (lj[2] - vld, lj[3] - vldd);
                let yj = R::regressor_jet(&lj, &Jet([vl, vld, vldd]), &Jet([vld, vldd, vlddd]));
                let rate = -g.gamma2.component_mul(&(yj[0].transpose() * rl));
                let theta_d = projected(rate, &st.theta, &g.lower, &g.upper);
                // θ̂̈ is zero only where (82) holds θ̂ — not wherever θ̂̇ happens to be 0
                // (rl = 0 gives θ̂̇ = 0 with θ̂̈ = −Γ2 Yᵀ ṙl ≠ 0).
                let theta_dd_raw = -g.gamma2.component_mul(&(yj[1].transpose() * rl + yj[0].transpose() * rld));
                let theta_dd = SVector::from_fn(|i, _| if held(i, &rate, &st.theta, &g.lower, &g.upper) { 0.0 } else { theta_dd_raw[i] });
                let tau_sd = yj[0] * st.theta - g.k_ld * rl;
                let tau_sd_d = yj[1] * st.theta + yj[0] * theta_d - g.k_ld * rld;
                let tau_sd_dd = yj[2] * st.theta + yj[1] * theta_d * 2.0 + yj[0] * theta_dd - g.k_ld * rldd;
                let v_tau = tau_sd_d - g.lambda_tau * (tau_s - tau_sd);
                let v_tau_d = tau_sd_dd - g.lambda_tau * (tau_s_d - tau_sd_d);
                (lj[2], v_tau, v_tau_d, theta_d)
            }
            Some(f) => {
                let y = R::regressor(&m.state.ql, &m.state.qld, &vl, &vld);
                let theta_d = projected(-g.gamma2.component_mul(&(y.transpose() * rl)), &st.theta, &g.lower, &g.upper);
                let tau_sd = y * st.theta - g.k_ld * rl;
                let v_tau = f.tau_sd.update(tau_sd) - g.lambda_tau * (tau_s - tau_sd);
                (f.qdd.update(m.state.ql), v_tau, f.v_tau.update(v_tau), theta_d)
            }
        };
        let r_tau = tau_s_d - v_tau;
        let tau = torque_law(g.rho, g.eps2, &g.k_tau_d, fl, [qdd, m.state.qld, tau_s, v_tau, v_tau_d], &r_tau);
        next.theta = (st.theta + theta_d * period).zip_zip_map(&g.lower, &g.upper, |x, l, b| x.clamp(l, b));
        Some((tau, next))
    }
}

impl<R: RigidDynamics<N, P>, const N: usize, const P: usize> Controller<N> for Ajtf<R, N, P> {
    fn name(&self) -> &'static str {
        "AJTF"
    }

    fn step(&mut self, measurement: &Measurement<N>, reference: &Jet<SVector<f64, N>, 5>) -> SVector<f64, N> {
        let (g, model, period) = (&self.gains, &self.model, self.period);
        guarded_step(&mut self.fault, &mut self.state, measurement, reference, |s| all_finite(&s.theta), |s| {
            compute(g, model, period, measurement, reference, s)
        })
    }

    fn fault(&self) -> Option<Fault> {
        self.fault
    }

    fn reset(&mut self) {
        self.state = self.initial;
        self.fault = None;
    }
}

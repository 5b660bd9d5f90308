//! **DC-BD** — desired compensation with backward difference, eqs (78)–(79)
//! (de Queiroz et al. 1998, ref. \[9\]), read as in docs/equations.md §3 ("read in full"):
//!
//! * ζ = qm − ql, ζ̇ by backward difference at T (ζ̇ = 0 on the first sample);
//! * (78) τm = K⁻¹(K + Kpζ) τd − Kpζ ζ − Kdζ ζ̇;
//! * (79) τd = M(qld)(q̈ld + Λ q̃̇l) + C(qld, q̇ld)(q̇ld + Λ q̃l) + Fvl q̇ld + g(qld)
//!   + K(K + Kpζ)⁻¹ (J(q̈ld + Λ q̃̇l) + Fvm q̇m) + Ks(q̃̇l + Λ q̃l).
//!
//! The printed (79) lost the tildes (Λ q̇l for Λ q̃̇l, Ks(q̇l + Λq̇l) for the filtered
//! tracking error r = q̃̇l + Λ q̃l). g(qld) is added for robots with gravity (the rig
//! is horizontal, g ≡ 0, so (79) prints none). Uses the model (β, K, J, Fvm);
//! needs no derivative signal beyond the measurement, so the derivative source of
//! the [`Setup`] is not used.

use fjr_robots::RigidDynamics;
use nalgebra::{SMatrix, SVector};

use crate::controller::{all_finite, guarded_step, Controller, Fault, Measurement};
use crate::model::{RobotModel, Setup};
use crate::params::{diagonal_positive, GainError};
use crate::jet::Jet;

/// The DC-BD gains of (78)–(79) (all diagonal positive definite).
///
/// In a configuration (feature `serde`) matrix gains are written as their diagonals
/// (`fjr_core::gain_format`). `Default` is every gain zero: the shape a configuration
/// is checked against, not gains a controller accepts.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct DcbdGains<const N: usize> {
    /// Λ.
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::diagonal"))]
    pub lambda: SMatrix<f64, N, N>,
    /// Kpζ.
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::diagonal"))]
    pub kp_zeta: SMatrix<f64, N, N>,
    /// Kdζ.
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::diagonal"))]
    pub kd_zeta: SMatrix<f64, N, N>,
    /// Ks.
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::diagonal"))]
    pub ks: SMatrix<f64, N, N>,
}

impl<const N: usize> Default for DcbdGains<N> {
    /// Every gain zero.
    fn default() -> Self {
        Self {
            lambda: SMatrix::zeros(),
            kp_zeta: SMatrix::zeros(),
            kd_zeta: SMatrix::zeros(),
            ks: SMatrix::zeros(),
        }
    }
}

impl DcbdGains<2> {
    /// Sec. 5.1: Λ = diag(0.5, 4.333), Kpζ = diag(7.125, 1.825), Kdζ = diag(7.8, 0.55),
    /// Ks = diag(12, 0.7).
    pub fn paper_rig() -> Self {
        let d = |a: f64, b: f64| SMatrix::from_diagonal(&SVector::from([a, b]));
        Self { lambda: d(0.5, 4.333), kp_zeta: d(7.125, 1.825), kd_zeta: d(7.8, 0.55), ks: d(12.0, 0.7) }
    }
}

impl<const N: usize> DcbdGains<N> {
    /// Every gain diagonal positive definite.
    pub fn validate(&self) -> Result<(), GainError> {
        diagonal_positive("Lambda", &self.lambda)?;
        diagonal_positive("Kp_zeta", &self.kp_zeta)?;
        diagonal_positive("Kd_zeta", &self.kd_zeta)?;
        diagonal_positive("Ks", &self.ks)
    }
}

/// The DC-BD state: the previous ζ for the backward difference.
#[derive(Debug, Clone, Copy)]
struct DcbdState<const N: usize> {
    zeta_prev: Option<SVector<f64, N>>,
}

/// The DC-BD controller (78)–(79) for robot `R`.
#[derive(Debug, Clone, Copy)]
pub struct Dcbd<R, const N: usize, const P: usize> {
    gains: DcbdGains<N>,
    model: RobotModel<R, N, P>,
    period: f64,
    state: DcbdState<N>,
    fault: Option<Fault>,
}

impl<R: RigidDynamics<N, P>, const N: usize, const P: usize> Dcbd<R, N, P> {
    /// The controller with validated gains and setup.
    pub fn new(gains: DcbdGains<N>, setup: Setup<N, P>) -> Result<Self, GainError> {
        gains.validate()?;
        setup.validate()?;
        Ok(Self {
            gains,
            model: RobotModel::new(setup.parameters)?,
            period: setup.period,
            state: DcbdState { zeta_prev: None },
            fault: None,
        })
    }
}

/// τd of (79) and τm of (78) at one sample, with ζ̇ given.
fn law<R: RigidDynamics<N, P>, const N: usize, const P: usize>(
    g: &DcbdGains<N>,
    model: &RobotModel<R, N, P>,
    m: &Measurement<N>,
    r: &Jet<SVector<f64, N>, 5>,
    zeta_d: &SVector<f64, N>,
) -> SVector<f64, N> {
    let (beta, fl) = (&model.parameters.beta, &model.parameters.flexible);
    let (e, ed) = (r[0] - m.state.ql, r[1] - m.state.qld);
    let a = r[2] + g.lambda * ed;
    let k = SMatrix::from_diagonal(&fl.k);
    let k_kp = k + g.kp_zeta;
    let k_kp_inv = SMatrix::from_diagonal(&k_kp.diagonal().map(|x| 1.0 / x));
    let tau_d = R::mass_matrix(beta, &r[0]) * a
        + R::coriolis_matrix(beta, &r[0], &r[1]) * (r[1] + g.lambda * e)
        + R::friction(beta, &r[1])
        + R::gravity(beta, &r[0])
        + k * k_kp_inv * (fl.j.component_mul(&a) + fl.fvm.component_mul(&m.state.qmd))
        + g.ks * (ed + g.lambda * e);
    let zeta = m.state.qm - m.state.ql;
    k_kp * tau_d.component_div(&fl.k) - g.kp_zeta * zeta - g.kd_zeta * zeta_d
}

impl<R: RigidDynamics<N, P>, const N: usize, const P: usize> Controller<N> for Dcbd<R, N, P> {
    fn name(&self) -> &'static str {
        "DC-BD"
    }

    fn step(&mut self, measurement: &Measurement<N>, reference: &Jet<SVector<f64, N>, 5>) -> SVector<f64, N> {
        let (g, model, period) = (&self.gains, &self.model, self.period);
        guarded_step(
            &mut self.fault,
            &mut self.state,
            measurement,
            reference,
            |s| s.zeta_prev.as_ref().is_none_or(all_finite),
            |s| {
                let zeta = measurement.state.qm - measurement.state.ql;
                let zeta_d = s.zeta_prev.map_or(SVector::zeros(), |p| (zeta - p) / period);
                Some((law(g, model, measurement, reference, &zeta_d), DcbdState { zeta_prev: Some(zeta) }))
            },
        )
    }

    fn fault(&self) -> Option<Fault> {
        self.fault
    }

    fn reset(&mut self) {
        self.state = DcbdState { zeta_prev: None };
        self.fault = None;
    }
}

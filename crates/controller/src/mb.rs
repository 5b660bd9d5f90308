//! **MB** — the model-based input–output feedback-linearizing controller,
//! eqs (20), (31), (35), (36), read as in docs/equations.md §3.
//!
//! With the errors q̃l = qld − ql, q̃m = qmd − qm (14):
//!
//! * output (§3.1): y = α1 q̃l + α2 q̃m + β1 q̃̇l + β2 q̃̇m;
//! * control (20)/(35): τm = Jβ2⁻¹α1 q̃̇l + Jβ2⁻¹α2 q̃̇m + Jβ2⁻¹β1 f2 + J f4 + Kp0 y,
//!   with (17) f2 = q̈ld + M⁻¹[C q̇l + Fvl q̇l + g + K(ql − qm)] and
//!   f4 = q̈md + J⁻¹[Fvm q̇m + K(qm − ql)], so that (18) ẏ = α1 q̃̇l + α2 q̃̇m + β1 f2
//!   + β2 f4 − β2 J⁻¹ τm and the output obeys (21) Jβ2⁻¹ ẏ = −Kp0 y;
//! * desired rotor position (31)/(36): qmd = K⁻¹(M q̈ld + C q̇l + Fvl q̇l + g) + ql
//!   + Kp q̃l + Kd q̃̇l.
//!
//! Analytic q̇md, q̈md (the remark after (36)). Write w := M q̈ld + C q̇l + Fvl q̇l + g
//! = Y(ql, q̇l, q̇l, q̈ld) β (Slotine–Li regressor, docs/equations.md §2). Then
//!
//! * q̇md = K⁻¹ ẇ + q̇l + Kp q̃̇l + Kd q̃̈l,
//! * q̈md = K⁻¹ ẅ + q̈l + Kp q̃̈l + Kd q̃⃛l,
//!
//! with (ẇ, ẅ) = (Ẏβ, Ÿβ) from the generated regressor jet along the link jet
//! (ql, q̇l, q̈l, q⃛l), v-jet (q̇l, q̈l, q⃛l) and a-jet (q̈ld, q⃛ld, qld⁽⁴⁾); ẇ equals
//! Ṁ q̈ld + M q⃛ld + Ċ q̇l + C q̈l + Fvl q̈l + ġ, ẅ the next derivative. q̈l and q⃛l are
//! the model's forward dynamics at the measurement, [`RobotModel::link_jet`]
//! (the paper's expression after (36), written without M⁻¹'s derivative:
//! q⃛l = M⁻¹(K(q̇m − q̇l) − ḣ − Ṁ q̈l)). f2 is model-based in both modes (it *is*
//! q̃̈l of the model: f2 = q̈ld − q̈l).

use fjr_robots::RigidDynamics;
use nalgebra::{SMatrix, SVector};

use crate::controller::{all_finite, guarded_step, Controller, Fault, Measurement};
use crate::model::{DerivativeSource, Differentiator, RobotModel, Setup};
use crate::params::{diagonal_positive, GainError};
use crate::jet::Jet;

/// The gains of the output function and the internal-dynamics stabilizer shared by
/// MB (20), (31) and NAC (38), (43): Kp0, Kp, Kd, α1, α2, β1, β2 (all diagonal).
///
/// In a configuration (feature `serde`) matrix gains are written as their diagonals
/// (`fjr_core::gain_format`). `Default` is every gain zero: the shape a configuration
/// is checked against, not gains a controller accepts.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct OutputGains<const N: usize> {
    /// Kp0, the output gain of (20)/(35) and (38) (printed Kp in (35) and (38)).
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::diagonal"))]
    pub kp0: SMatrix<f64, N, N>,
    /// Kp of qmd (31)/(36)/(43).
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::diagonal"))]
    pub kp: SMatrix<f64, N, N>,
    /// Kd of qmd (31)/(36)/(43) (the list labelled Kv in Sec. 5.1).
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::diagonal"))]
    pub kd: SMatrix<f64, N, N>,
    /// α1 of the output y (the paper sets α1 = γβ1, eq (63)).
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::diagonal"))]
    pub alpha1: SMatrix<f64, N, N>,
    /// α2 of the output y.
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::diagonal"))]
    pub alpha2: SMatrix<f64, N, N>,
    /// β1 of the output y.
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::diagonal"))]
    pub beta1: SMatrix<f64, N, N>,
    /// β2 of the output y.
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::diagonal"))]
    pub beta2: SMatrix<f64, N, N>,
}

impl<const N: usize> Default for OutputGains<N> {
    /// Every gain zero.
    fn default() -> Self {
        Self {
            kp0: SMatrix::zeros(),
            kp: SMatrix::zeros(),
            kd: SMatrix::zeros(),
            alpha1: SMatrix::zeros(),
            alpha2: SMatrix::zeros(),
            beta1: SMatrix::zeros(),
            beta2: SMatrix::zeros(),
        }
    }
}

/// The MB controller's gains (the output gains of Sec. 5.1).
pub type MbGains<const N: usize> = OutputGains<N>;

/// γ = 0.24 of Sec. 5.1 (α1 = γβ1, and the γ of the adaptation law (44)).
pub const PAPER_GAMMA: f64 = 0.24;

fn diag2(a: f64, b: f64) -> SMatrix<f64, 2, 2> {
    SMatrix::from_diagonal(&SVector::from([a, b]))
}

impl OutputGains<2> {
    /// Sec. 5.1: Kp0 = diag(1.1, 0.08), Kp = diag(2, 1.5), Kd = diag(0.1, 0.05)
    /// (printed "Kv"), α2 = diag(80, 10), β1 = diag(2.4, 0.5), β2 = diag(3, 0.8),
    /// α1 = γβ1 with γ = 0.24.
    pub fn paper_rig() -> Self {
        let beta1 = diag2(2.4, 0.5);
        Self {
            kp0: diag2(1.1, 0.08),
            kp: diag2(2.0, 1.5),
            kd: diag2(0.1, 0.05),
            alpha1: beta1 * PAPER_GAMMA,
            alpha2: diag2(80.0, 10.0),
            beta1,
            beta2: diag2(3.0, 0.8),
        }
    }
}

impl<const N: usize> OutputGains<N> {
    /// Every gain diagonal positive definite (β2 must be for Jβ2⁻¹ in (19); the
    /// others by (21), (31) and the zero-dynamics analysis (59)–(69)).
    pub fn validate(&self) -> Result<(), GainError> {
        diagonal_positive("Kp0", &self.kp0)?;
        diagonal_positive("Kp", &self.kp)?;
        diagonal_positive("Kd", &self.kd)?;
        diagonal_positive("alpha1", &self.alpha1)?;
        diagonal_positive("alpha2", &self.alpha2)?;
        diagonal_positive("beta1", &self.beta1)?;
        diagonal_positive("beta2", &self.beta2)
    }

    /// The output y = α1 q̃l + α2 q̃m + β1 q̃̇l + β2 q̃̇m (§3.1).
    pub fn output(&self, e: &TrackingErrors<N>) -> SVector<f64, N> {
        self.alpha1 * e.ql + self.alpha2 * e.qm + self.beta1 * e.qld + self.beta2 * e.qmd
    }
}

/// The tracking errors of (14): q̃l = qld − ql, q̃m = qmd − qm and their rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingErrors<const N: usize> {
    /// q̃l
    pub ql: SVector<f64, N>,
    /// q̃m
    pub qm: SVector<f64, N>,
    /// q̃̇l
    pub qld: SVector<f64, N>,
    /// q̃̇m
    pub qmd: SVector<f64, N>,
}

/// The desired rotor position and its first two derivatives, and how they are
/// differentiated (shared by MB and NAC).
#[derive(Debug, Clone, Copy)]
pub(crate) enum QmdSource<const N: usize> {
    Analytic,
    Filtered(Differentiator<N>),
}

impl<const N: usize> QmdSource<N> {
    pub(crate) fn new<const P: usize>(setup: &Setup<N, P>) -> Result<Self, GainError> {
        Ok(match setup.derivatives {
            DerivativeSource::Analytic => Self::Analytic,
            DerivativeSource::Filtered => Self::Filtered(Differentiator::new(setup)?),
        })
    }
}

/// The internal signals of one MB or NAC step, for logging and tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorSignals<const N: usize> {
    /// The output y.
    pub y: SVector<f64, N>,
    /// qmd.
    pub qmd: SVector<f64, N>,
    /// q̇md (analytic or filtered).
    pub qmd_d: SVector<f64, N>,
    /// q̈md (analytic or filtered).
    pub qmd_dd: SVector<f64, N>,
}

impl<const N: usize> RotorSignals<N> {
    fn zero() -> Self {
        let z = SVector::zeros();
        Self { y: z, qmd: z, qmd_d: z, qmd_dd: z }
    }

    pub(crate) fn is_finite(&self) -> bool {
        [self.y, self.qmd, self.qmd_d, self.qmd_dd].iter().all(all_finite)
    }
}

#[derive(Debug, Clone, Copy)]
struct MbState<const N: usize> {
    source: QmdSource<N>,
    signals: RotorSignals<N>,
}

/// The MB controller (20), (31), (35), (36) for robot `R` with N joints and P base
/// parameters. Uses the full model (β, K, J, Fvm) at run time.
#[derive(Debug, Clone, Copy)]
pub struct Mb<R, const N: usize, const P: usize> {
    core: MbCore<R, N, P>,
    initial: MbState<N>,
    state: MbState<N>,
    fault: Option<Fault>,
}

impl<R: RigidDynamics<N, P>, const N: usize, const P: usize> Mb<R, N, P> {
    /// The controller with validated `gains` and `setup` (model, T, derivative source).
    pub fn new(gains: MbGains<N>, setup: Setup<N, P>) -> Result<Self, GainError> {
        gains.validate()?;
        setup.validate()?;
        let initial = MbState {
            source: QmdSource::new(&setup)?,
            signals: RotorSignals::zero(),
        };
        Ok(Self {
            core: MbCore {
                gains,
                model: RobotModel::new(setup.parameters)?,
                beta2_inv: SMatrix::from_diagonal(&gains.beta2.diagonal().map(|b| 1.0 / b)),
            },
            initial,
            state: initial,
            fault: None,
        })
    }

    /// The signals (y, qmd, q̇md, q̈md) of the last successful step.
    pub fn signals(&self) -> RotorSignals<N> {
        self.state.signals
    }
}

/// The constant part of [`Mb`]: gains, model, β2⁻¹.
#[derive(Debug, Clone, Copy)]
struct MbCore<R, const N: usize, const P: usize> {
    gains: MbGains<N>,
    model: RobotModel<R, N, P>,
    beta2_inv: SMatrix<f64, N, N>,
}

impl<R: RigidDynamics<N, P>, const N: usize, const P: usize> MbCore<R, N, P> {
    fn compute(&self, m: &Measurement<N>, r: &Jet<SVector<f64, N>, 5>, st: &MbState<N>) -> Option<(SVector<f64, N>, MbState<N>)> {
        let g = &self.gains;
        let fl = &self.model.parameters.flexible;
        let beta = &self.model.parameters.beta;
        let lj = self.model.link_jet(m)?;
        let (e, ed, edd, eddd) = (r[0] - m.state.ql, r[1] - m.state.qld, r[2] - lj[2], r[3] - lj[3]);
        let a = Jet([r[2], r[3], r[4]]);
        let base = m.state.ql + g.kp * e + g.kd * ed;
        let mut next = *st;
        let (qmd, qmd_d, qmd_dd) = match &mut next.source {
            QmdSource::Analytic => {
                let v = Jet([m.state.qld, lj[2], lj[3]]);
                let yj = R::regressor_jet(&lj, &v, &a);
                let kinv = |w: SVector<f64, N>| w.component_div(&fl.k);
                (
                    kinv(yj[0] * beta) + base,
                    kinv(yj[1] * beta) + m.state.qld + g.kp * ed + g.kd * edd,
                    kinv(yj[2] * beta) + lj[2] + g.kp * edd + g.kd * eddd,
                )
            }
            QmdSource::Filtered(d) => {
                let w = R::regressor(&m.state.ql, &m.state.qld, &m.state.qld, &r[2]) * beta;
                let qmd = w.component_div(&fl.k) + base;
                let (d1, d2) = d.update(qmd);
                (qmd, d1, d2)
            }
        };
        let errors = TrackingErrors { ql: e, qm: qmd - m.state.qm, qld: ed, qmd: qmd_d - m.state.qmd };
        let y = g.output(&errors);
        let f2 = edd;
        let f4 = qmd_dd + (fl.fvm.component_mul(&m.state.qmd) + fl.k.component_mul(&(m.state.qm - m.state.ql))).component_div(&fl.j);
        let inner = self.beta2_inv * (g.alpha1 * errors.qld + g.alpha2 * errors.qmd + g.beta1 * f2);
        let tau = fl.j.component_mul(&(inner + f4)) + g.kp0 * y;
        next.signals = RotorSignals { y, qmd, qmd_d, qmd_dd };
        Some((tau, next))
    }
}

impl<R: RigidDynamics<N, P>, const N: usize, const P: usize> Controller<N> for Mb<R, N, P> {
    fn name(&self) -> &'static str {
        "MB"
    }

    fn step(&mut self, measurement: &Measurement<N>, reference: &Jet<SVector<f64, N>, 5>) -> SVector<f64, N> {
        guarded_step(
            &mut self.fault,
            &mut self.state,
            measurement,
            reference,
            |s| s.signals.is_finite(),
            |s| self.core.compute(measurement, reference, s),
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

//! **NAC** — the paper's combined adaptive controller, eqs (38), (39), (43), (44),
//! read as in docs/equations.md §3.
//!
//! * (38) τm = Ŵᵀ tanh(Vᵀ x̄f) + Kp0 y + Δ sign(y), x̄f = [q̃l, q̃m, q̃̇l, q̃̇m, q̈ld,
//!   q̈md, 1] ∈ R^{6n+1}, V ∈ R^{(6n+1)×L} constant and random (from a seed);
//! * (39) Ŵ̇ = N σ yᵀ α − N Ŵ κ ‖y‖, σ = tanh(Vᵀ x̄f);
//! * (43) qmd = Φ(ql, q̇l, q̈ld) θ̂ + ql + Kp q̃l + Kd q̃̇l;
//! * (44) θ̂̇ = Γ Φᵀ (γ Kθ q̃l + Kθ q̃̇l) (Φᵀ: the transpose lost in print).
//!
//! **No model parameter at run time.** The K of (44) is a *gain* here, Kθ, taken
//! from configuration ([`NacGains::k_theta`]; Sec. 5.1 uses Table 1's K). Φ is the
//! generated K⁻¹-scaled regressor (docs/equations.md §2), a function of the measured and desired
//! signals only. The one exception is [`DerivativeSource::Analytic`](crate::DerivativeSource::Analytic): the analytic
//! q̇md, q̈md below need q̈l and q⃛l, which are taken from the *model's* forward
//! dynamics at the measurement ([`RobotModel::link_jet`](crate::RobotModel::link_jet), β and K of the
//! [`Setup`]); in [`DerivativeSource::Filtered`](crate::DerivativeSource::Filtered) (the rig) the model is unused.
//!
//! Analytic q̇md, q̈md (the expressions after (44)), with e := γKθ q̃l + Kθ q̃̇l:
//!
//! * θ̂̈ = Γ Φ̇ᵀ e + Γ Φᵀ (γKθ q̃̇l + Kθ q̃̈l),
//! * q̇md = Φ θ̂̇ + Φ̇ θ̂ + q̇l + Kp q̃̇l + Kd q̃̈l,
//! * q̈md = Φ θ̂̈ + 2Φ̇ θ̂̇ + Φ̈ θ̂ + q̈l + Kp q̃̈l + Kd q̃⃛l,
//!
//! with (Φ, Φ̇, Φ̈) the generated jet along (ql, q̇l, q̈l, q⃛l) and a = (q̈ld, q⃛ld,
//! qld⁽⁴⁾) (printed Φ̇ᵀ and Φᵀ lost their transposes; the last printed term of q̈md
//! reads Kd q̃̈l for Kd q̃⃛l).
//!
//! The state (θ̂, Ŵ) is integrated at T by explicit Euler, as a 1 kHz rig does:
//! x(k+1) = x(k) + T ẋ(k), with ẋ(k) from the signals of sample k.

use fjr_robots::{JointVector, ScaledRegressor};
use nalgebra::{SMatrix, SVector};

use crate::controller::{all_finite, guarded_step, Controller, Fault, Measurement};
use crate::mb::{OutputGains, QmdSource, RotorSignals, PAPER_GAMMA};
use crate::model::{RobotModel, Setup};
use crate::params::{diagonal_positive, positive_scalar, positive_vector, GainError};
use crate::rng::{RandomWeights, WeightDistribution};
use crate::jet::Jet;

/// The NAC's gains: the output gains of (38)/(43) and the adaptation gains of (39)
/// and (44), for N joints, S columns of Φ and L neurons.
///
/// In a configuration (feature `serde`) matrix gains are written as their diagonals
/// (`fjr_core::gain_format`). `Default` is every gain zero: the shape a configuration
/// is checked against, not gains a controller accepts.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct NacGains<const N: usize, const S: usize, const L: usize> {
    /// Kp0, Kp, Kd, α1, α2, β1, β2.
    pub output: OutputGains<N>,
    /// α of (39) (diagonal).
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::diagonal"))]
    pub alpha: SMatrix<f64, N, N>,
    /// Δ of (38) (diagonal).
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::diagonal"))]
    pub delta: SMatrix<f64, N, N>,
    /// κ of (39).
    pub kappa: f64,
    /// Diagonal of N (L × L) in (39).
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::entries"))]
    pub n: SVector<f64, L>,
    /// Diagonal of Γ (S × S) in (44).
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::entries"))]
    pub gamma_theta: SVector<f64, S>,
    /// γ of (44).
    pub gamma: f64,
    /// Kθ, the K of (44), a gain (diagonal) — not the plant's stiffness at run time.
    #[cfg_attr(feature = "serde", serde(with = "fjr_core::gain_format::diagonal"))]
    pub k_theta: SMatrix<f64, N, N>,
    /// How V is drawn: seed, distribution, scale.
    #[cfg_attr(feature = "serde", serde(rename = "v"))]
    pub weights: RandomWeights,
}

impl<const N: usize, const S: usize, const L: usize> Default for NacGains<N, S, L> {
    /// Every gain zero.
    fn default() -> Self {
        Self {
            output: OutputGains::default(),
            alpha: SMatrix::zeros(),
            delta: SMatrix::zeros(),
            kappa: 0.0,
            n: SVector::zeros(),
            gamma_theta: SVector::zeros(),
            gamma: 0.0,
            k_theta: SMatrix::zeros(),
            weights: RandomWeights::default(),
        }
    }
}

impl NacGains<2, 7, 10> {
    /// Sec. 5.1: the output gains of [`OutputGains::paper_rig`], α = diag(45, 40),
    /// Δ = diag(0.01, 0.01), κ = 15, N = diag₁₀{0.22}, γ = 0.24,
    /// Γ = diag{0.005, 0.0004, 0.004, 0.005, 0.0009, 0.0008, 0.0008}, Kθ = Table 1's K.
    /// V is not printed: here uniform on \[−0.1, 0.1\], seed 1 — with scale 1 the
    /// simulated loop diverges (the output loop (38)–(39) first; see the tests).
    pub fn paper_rig() -> Self {
        let d = |a: f64, b: f64| SMatrix::from_diagonal(&SVector::from([a, b]));
        // The paper sets the gain Kθ to the rig's stiffness K of Table 1.
        let k = SVector::from([9.358730, 4.212811]);
        Self {
            output: OutputGains::paper_rig(),
            alpha: d(45.0, 40.0),
            delta: d(0.01, 0.01),
            kappa: 15.0,
            n: SVector::repeat(0.22),
            gamma_theta: SVector::from([0.005, 0.0004, 0.004, 0.005, 0.0009, 0.0008, 0.0008]),
            gamma: PAPER_GAMMA,
            k_theta: SMatrix::from_diagonal(&k),
            weights: RandomWeights { seed: 1, distribution: WeightDistribution::Uniform, scale: 0.1 },
        }
    }
}

impl<const N: usize, const S: usize, const L: usize> NacGains<N, S, L> {
    /// All matrix gains diagonal positive definite, κ, γ, N, Γ positive, the weight
    /// scale finite and non-negative (conditions (52), (53) and §4.1–4.2).
    pub fn validate(&self) -> Result<(), GainError> {
        self.output.validate()?;
        diagonal_positive("alpha", &self.alpha)?;
        diagonal_positive("Delta", &self.delta)?;
        diagonal_positive("K (44)", &self.k_theta)?;
        positive_scalar("kappa", self.kappa)?;
        positive_scalar("gamma", self.gamma)?;
        positive_vector("N", &self.n)?;
        positive_vector("Gamma", &self.gamma_theta)?;
        if !self.weights.scale.is_finite() {
            return Err(GainError::NonFinite("V scale"));
        }
        if self.weights.scale < 0.0 {
            return Err(GainError::NonPositive("V scale"));
        }
        Ok(())
    }
}

/// The NAC's adaptive state.
#[derive(Debug, Clone, Copy)]
struct NacState<const N: usize, const S: usize, const L: usize> {
    theta: SVector<f64, S>,
    w: SMatrix<f64, L, N>,
    source: QmdSource<N>,
    signals: RotorSignals<N>,
}

/// The constant part of [`Nac`].
#[derive(Debug, Clone, Copy)]
struct NacCore<R, const N: usize, const P: usize, const S: usize, const L: usize, const X: usize> {
    gains: NacGains<N, S, L>,
    diag: DiagonalGains<N>,
    /// Vᵀ (V itself is its transpose), stored so that Vᵀ x̄f is a sum of contiguous
    /// columns (not L strided dots).
    vt: SMatrix<f64, L, X>,
    model: RobotModel<R, N, P>,
    period: f64,
}

/// The diagonals of the NAC's matrix gains ([`NacGains::validate`] requires every
/// one diagonal), so that each gain product is N multiplications, not an N × N
/// matrix–vector product with zeros.
#[derive(Debug, Clone, Copy)]
struct DiagonalGains<const N: usize> {
    kp0: SVector<f64, N>,
    kp: SVector<f64, N>,
    kd: SVector<f64, N>,
    alpha1: SVector<f64, N>,
    alpha2: SVector<f64, N>,
    beta1: SVector<f64, N>,
    beta2: SVector<f64, N>,
    alpha: SVector<f64, N>,
    delta: SVector<f64, N>,
    k_theta: SVector<f64, N>,
}

impl<const N: usize> DiagonalGains<N> {
    fn of<const S: usize, const L: usize>(g: &NacGains<N, S, L>) -> Self {
        let o = &g.output;
        Self {
            kp0: o.kp0.diagonal(),
            kp: o.kp.diagonal(),
            kd: o.kd.diagonal(),
            alpha1: o.alpha1.diagonal(),
            alpha2: o.alpha2.diagonal(),
            beta1: o.beta1.diagonal(),
            beta2: o.beta2.diagonal(),
            alpha: g.alpha.diagonal(),
            delta: g.delta.diagonal(),
            k_theta: g.k_theta.diagonal(),
        }
    }
}

/// The NAC (38), (39), (43), (44) for robot `R`: N joints, P base parameters (only
/// for the analytic-derivative model), S columns of Φ, L neurons, X = 6N + 1 network
/// inputs (a separate const parameter because stable Rust cannot write 6N + 1).
#[derive(Debug, Clone, Copy)]
pub struct Nac<R, const N: usize, const P: usize, const S: usize, const L: usize, const X: usize> {
    core: NacCore<R, N, P, S, L, X>,
    initial: NacState<N, S, L>,
    state: NacState<N, S, L>,
    fault: Option<Fault>,
}

/// tanh for σ = tanh(Vᵀ x̄f) of (38)–(39), by the scheme of Cephes' `tanh` (and Go's
/// `math.Tanh`): Cody & Waite's form x + x³ P(x²)/Q(x²) with Cephes' coefficients for
/// |x| < 0.625, 1 − 2/(e^{2|x|} + 1) above (exactly ±1 once e^{2|x|} overflows; NaN
/// stays NaN). Within 2 ulp of libm's tanh (tested below); the point is cost: libm's
/// tanh calls expm1 for every argument, while the small arguments a small V gives
/// take the rational branch, a few multiplications and one division.
#[inline]
fn tanh(x: f64) -> f64 {
    if x.abs() < TANH_RATIONAL_BELOW {
        tanh_rational(x)
    } else {
        (1.0 - 2.0 / (libm::exp(2.0 * x.abs()) + 1.0)).copysign(x)
    }
}

/// Where [`tanh`] switches from the rational form to the exponential.
const TANH_RATIONAL_BELOW: f64 = 0.625;

/// [`tanh`] for |x| < [`TANH_RATIONAL_BELOW`]: branch-free (a select keeps −0), so a
/// whole vector of small arguments is evaluated with packed arithmetic.
#[inline]
// The coefficients as the source prints them (Cephes' tanh), 21 digits.
#[allow(clippy::excessive_precision)]
fn tanh_rational(x: f64) -> f64 {
    const P: [f64; 3] = [-9.64399179425052238628e-1, -9.92877231001918586564e1, -1.61468768441708447952e3];
    const Q: [f64; 3] = [1.12811678491632931402e2, 2.23548839060100448583e3, 4.84406305325125486048e3];
    let s = x * x;
    let p = (P[0] * s + P[1]) * s + P[2];
    let q = ((s + Q[0]) * s + Q[1]) * s + Q[2];
    let r = x + x * s * (p / q);
    if x == 0.0 {
        x
    } else {
        r
    }
}

/// σ = tanh(a) elementwise: [`tanh_rational`] on the whole vector when every |a_i| is
/// small (the usual case with a small V), else [`tanh`] element by element; the two
/// give identical values.
#[inline]
fn tanh_vector<const L: usize>(a: &SVector<f64, L>) -> SVector<f64, L> {
    if a.iter().all(|x| x.abs() < TANH_RATIONAL_BELOW) {
        a.map(tanh_rational)
    } else {
        a.map(tanh)
    }
}

/// sign(x) of (38): 1, 0 or −1.
#[inline]
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl<R, const N: usize, const P: usize, const S: usize, const L: usize, const X: usize>
    Nac<R, N, P, S, L, X>
where
    R: ScaledRegressor<N, P, S>,
{
    /// The controller with validated gains; θ̂(0) = 0, Ŵ(0) = 0 (Sec. 5.1); V drawn
    /// from `gains.weights`. `WrongSize` if X ≠ 6N + 1.
    pub fn new(gains: NacGains<N, S, L>, setup: Setup<N, P>) -> Result<Self, GainError> {
        if X != 6 * N + 1 {
            return Err(GainError::WrongSize("V (rows must be 6n + 1)"));
        }
        gains.validate()?;
        setup.validate()?;
        let initial = NacState {
            theta: SVector::zeros(),
            w: SMatrix::zeros(),
            source: QmdSource::new(&setup)?,
            signals: RotorSignals { y: SVector::zeros(), qmd: SVector::zeros(), qmd_d: SVector::zeros(), qmd_dd: SVector::zeros() },
        };
        let v: SMatrix<f64, X, L> = gains.weights.draw();
        Ok(Self {
            core: NacCore {
                gains,
                diag: DiagonalGains::of(&gains),
                vt: v.transpose(),
                model: RobotModel::new(setup.parameters)?,
                period: setup.period,
            },
            initial,
            state: initial,
            fault: None,
        })
    }

    /// The same controller started (and reset) from the parameter estimate `theta`
    /// instead of θ̂(0) = 0 — e.g. the true θ, inside the level set Theorem 1's proof
    /// covers.
    pub fn with_initial_estimate(mut self, theta: SVector<f64, S>) -> Self {
        self.initial.theta = theta;
        self.state = self.initial;
        self
    }

    /// The signals (y, qmd, q̇md, q̈md) of the last successful step.
    pub fn signals(&self) -> RotorSignals<N> {
        self.state.signals
    }

    /// The parameter estimate θ̂.
    pub fn theta(&self) -> SVector<f64, S> {
        self.state.theta
    }

    /// The output weights Ŵ.
    pub fn weights(&self) -> SMatrix<f64, L, N> {
        self.state.w
    }

    /// The constant input weights V.
    pub fn input_weights(&self) -> SMatrix<f64, X, L> {
        self.core.vt.transpose()
    }
}

impl<R, const N: usize, const P: usize, const S: usize, const L: usize, const X: usize>
    NacCore<R, N, P, S, L, X>
where
    R: ScaledRegressor<N, P, S>,
{
    fn compute(
        &self,
        m: &Measurement<N>,
        r: &Jet<SVector<f64, N>, 5>,
        st: &NacState<N, S, L>,
    ) -> Option<(SVector<f64, N>, NacState<N, S, L>)> {
        let g = &self.gains;
        let d = &self.diag;
        let (e, ed) = (r[0] - m.state.ql, r[1] - m.state.qld);
        let adapt = d.k_theta.component_mul(&(e * g.gamma + ed));
        // The next state is built field by field (no copy of the whole state first;
        // only the filters' state is copied, in the filtered case).
        let (qmd, theta_d, qmd_d, qmd_dd, source) = match &st.source {
            QmdSource::Analytic => {
                // One generated jet (Y, Ẏ, Ÿ) at v = q̇ gives Φ, Φ̇, Φ̈ as its row split; Φ is
                // never formed (R::split_mul, R::split_tr_mul walk its layout).
                let lj: Jet<JointVector<N>, 4> = self.model.link_jet(m)?;
                let (edd, eddd) = (r[2] - lj[2], r[3] - lj[3]);
                let v = Jet([lj[1], lj[2], lj[3]]);
                let a = Jet([r[2], r[3], r[4]]);
                let yj = R::regressor_jet(&lj, &v, &a);
                let theta_d = g.gamma_theta.component_mul(&R::split_tr_mul(&yj[0], &adapt));
                let theta_dd = g.gamma_theta.component_mul(
                    &(R::split_tr_mul(&yj[1], &adapt)
                        + R::split_tr_mul(&yj[0], &d.k_theta.component_mul(&(ed * g.gamma + edd)))),
                );
                (
                    R::split_mul(&yj[0], &st.theta) + m.state.ql + d.kp.component_mul(&e) + d.kd.component_mul(&ed),
                    theta_d,
                    R::split_mul(&yj[0], &theta_d)
                        + R::split_mul(&yj[1], &st.theta)
                        + m.state.qld
                        + d.kp.component_mul(&ed)
                        + d.kd.component_mul(&edd),
                    R::split_mul(&yj[0], &theta_dd)
                        + R::split_mul(&yj[1], &theta_d) * 2.0
                        + R::split_mul(&yj[2], &st.theta)
                        + lj[2]
                        + d.kp.component_mul(&edd)
                        + d.kd.component_mul(&eddd),
                    QmdSource::Analytic,
                )
            }
            QmdSource::Filtered(f) => {
                let y = R::regressor(&m.state.ql, &m.state.qld, &m.state.qld, &r[2]);
                let theta_d = g.gamma_theta.component_mul(&R::split_tr_mul(&y, &adapt));
                let qmd = R::split_mul(&y, &st.theta) + m.state.ql + d.kp.component_mul(&e) + d.kd.component_mul(&ed);
                let mut f = *f;
                let (qmd_d, qmd_dd) = f.update(qmd);
                (qmd, theta_d, qmd_d, qmd_dd, QmdSource::Filtered(f))
            }
        };
        let (em, emd) = (qmd - m.state.qm, qmd_d - m.state.qmd);
        // y = α1 q̃l + α2 q̃m + β1 q̃̇l + β2 q̃̇m (OutputGains::output, diagonal gains).
        let y = d.alpha1.component_mul(&e)
            + d.alpha2.component_mul(&em)
            + d.beta1.component_mul(&ed)
            + d.beta2.component_mul(&emd);
        let mut xf = SVector::<f64, X>::zeros();
        for i in 0..N {
            xf[i] = e[i];
            xf[N + i] = em[i];
            xf[2 * N + i] = ed[i];
            xf[3 * N + i] = emd[i];
            xf[4 * N + i] = r[2][i];
            xf[5 * N + i] = qmd_dd[i];
        }
        xf[6 * N] = 1.0;
        let sigma = tanh_vector(&(self.vt * xf));
        let tau = st.w.tr_mul(&sigma) + d.kp0.component_mul(&y) + d.delta.component_mul(&y.map(sign));
        // Ŵ(k+1) = Ŵ + T N (σ (αy)ᵀ − κ‖y‖ Ŵ), N diagonal: row i scaled by N_i.
        let ay = d.alpha.component_mul(&y);
        let ky = g.kappa * y.norm();
        let w = SMatrix::<f64, L, N>::from_fn(|i, j| {
            let w_dot = g.n[i] * (sigma[i] * ay[j] - st.w[(i, j)] * ky);
            st.w[(i, j)] + w_dot * self.period
        });
        let next = NacState {
            theta: st.theta + theta_d * self.period,
            w,
            source,
            signals: RotorSignals { y, qmd, qmd_d, qmd_dd },
        };
        Some((tau, next))
    }
}

impl<R, const N: usize, const P: usize, const S: usize, const L: usize, const X: usize> Controller<N>
    for Nac<R, N, P, S, L, X>
where
    R: ScaledRegressor<N, P, S>,
{
    fn name(&self) -> &'static str {
        "NAC"
    }

    fn step(&mut self, measurement: &Measurement<N>, reference: &Jet<SVector<f64, N>, 5>) -> SVector<f64, N> {
        guarded_step(
            &mut self.fault,
            &mut self.state,
            measurement,
            reference,
            |s| all_finite(&s.theta) && all_finite(&s.w) && s.signals.is_finite(),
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

#[cfg(test)]
mod tests {
    use super::{tanh, tanh_vector};
    use nalgebra::SVector;

    /// Distance in units in the last place (same sign assumed; ±0 are 0 apart).
    fn ulps(a: f64, b: f64) -> u64 {
        if a == b {
            return 0;
        }
        assert_eq!(a.is_sign_negative(), b.is_sign_negative(), "{a} {b}");
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    #[test]
    fn tanh_is_within_two_ulp_of_libm() {
        let mut worst = (0, 0.0);
        let mut check = |x: f64| {
            let u = ulps(tanh(x), libm::tanh(x));
            if u > worst.0 {
                worst = (u, x);
            }
        };
        // Dense on [−25, 25] (both branches, the switch at 0.625, saturation), and
        // logarithmically down to subnormals.
        for i in -2_500_000..=2_500_000 {
            check(i as f64 * 1e-5 + 3.7e-7);
        }
        for x in [0.625, 0.625f64.next_down(), 0.625f64.next_up(), 19.0, 22.0, 40.0, 400.0, 1e300, f64::MAX] {
            check(x);
            check(-x);
        }
        let mut x = 0.6;
        while x > 1e-310 {
            check(x);
            check(-x);
            x *= 0.93;
        }
        assert!(worst.0 <= 2, "{} ulp at {}", worst.0, worst.1);
        assert!(tanh(0.0).to_bits() == 0 && tanh(-0.0).to_bits() == (-0.0f64).to_bits());
        let small = SVector::<f64, 5>::from([0.3, -0.0, 0.0, -0.6, 1e-9]);
        let mixed = SVector::<f64, 5>::from([0.3, -0.0, 0.7, -30.0, f64::NAN]);
        for a in [small, mixed] {
            let (v, s) = (tanh_vector(&a), a.map(tanh));
            assert!(v.iter().zip(s.iter()).all(|(x, y)| x.to_bits() == y.to_bits()), "{v} {s}");
        }
        assert!(tanh(f64::INFINITY) == 1.0 && tanh(f64::NEG_INFINITY) == -1.0 && tanh(f64::NAN).is_nan());
    }
}

//! The rig's derivative signals (Sec. 5.1), all at sample period T.
//!
//! * [`AverageVelocityFilter`]: the average velocity filter (71)–(73) that turns
//!   encoder positions into velocities, p = 4, T = 1 ms on the rig.
//! * [`DerivativeFilter`]: the low-pass derivative filters (74)–(75),
//!   G1(s) = λs/(s + λ) for a first derivative and G1(s)² for a second one,
//!   λ = 10 rad/s, discretized at T by [`Discretization::Zoh`] (the default) or
//!   [`Discretization::Tustin`].
//!
//! The paper prints "T = 0.001 \[ms\]" for the sample period; that is a misprint for
//! T = 0.001 s = 1 ms (docs/equations.md §3 and §4: the controllers run at 1 kHz).
//!
//! Everything is `Copy` and fixed-size: no allocation, no panics on finite input.
//! A non-finite input propagates into the state; [`AverageVelocityFilter::reset`]
//! or [`DerivativeFilter::reset`] clears it.

use nalgebra::{RowSVector, SMatrix, SVector};

/// The rig's sample period T = 1 ms (the paper's "T = 0.001 \[ms\]" is a misprint for 1 ms).
pub const RIG_PERIOD: f64 = 1e-3;
/// The rig's averaging order p = 4 of the velocity filter (71)–(73).
pub const RIG_AVERAGE_ORDER: usize = 4;
/// The rig's derivative-filter bandwidth λ = 10 rad/s of (74)–(75).
pub const RIG_LAMBDA: f64 = 10.0;

/// Why a filter could not be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FilterError {
    /// The sample period is not finite and positive.
    InvalidPeriod,
    /// The bandwidth λ is not finite and positive.
    InvalidBandwidth,
    /// The averaging window p + 1 exceeds the filter's const capacity.
    WindowExceedsCapacity,
}

impl core::fmt::Display for FilterError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::InvalidPeriod => "the sample period T must be finite and positive",
            Self::InvalidBandwidth => "the filter bandwidth lambda must be finite and positive",
            Self::WindowExceedsCapacity => "the averaging window p + 1 exceeds the filter's capacity",
        })
    }
}

impl core::error::Error for FilterError {}

/// A moving average over the last `len` vectors, `len ≤ CAP` (a ring buffer).
///
/// The building block of both averages (71) and (73).
#[derive(Clone, Copy, Debug)]
struct MovingAverage<const N: usize, const CAP: usize> {
    buf: [SVector<f64, N>; CAP],
    len: usize,
    head: usize,
}

impl<const N: usize, const CAP: usize> MovingAverage<N, CAP> {
    /// A window of `len` samples, all equal to `v` (`1 ≤ len ≤ CAP` checked by the caller).
    fn filled(len: usize, v: SVector<f64, N>) -> Self {
        Self { buf: [v; CAP], len, head: 0 }
    }

    /// Pushes `v` (dropping the oldest sample) and returns the window's mean.
    fn push(&mut self, v: SVector<f64, N>) -> SVector<f64, N> {
        self.buf[self.head] = v;
        self.head = (self.head + 1) % self.len;
        let sum: SVector<f64, N> = self.buf[..self.len].iter().sum();
        sum / self.len as f64
    }
}

/// The average velocity filter (71)–(73):
///
/// * (71) q̄(k) = (1/(p+1)) Σ_{j=0..p} q(k−j),
/// * (72) q̄̇(k) = (q̄(k) − q̄(k−1)) / T,
/// * (73) q̇(k) ≈ (1/(p+1)) Σ_{j=0..p} q̄̇(k−j).
///
/// `CAP` is the capacity of the ring buffers: p + 1 ≤ CAP. The overall FIR has
/// 2p + 2 taps, (1/((p+1)²T)) Q(z⁻¹)(1 − z^{−(p+1)}), antisymmetric about
/// (p + ½) samples: the estimate is exact for ramps once 2p + 1 samples have come
/// in, and it is the true velocity delayed by (p + ½)T (4.5 ms on the rig).
/// The state is initialized from the first sample (as if the signal had been at
/// rest there), so there is no startup spike.
#[derive(Clone, Copy, Debug)]
pub struct AverageVelocityFilter<const N: usize, const CAP: usize> {
    positions: MovingAverage<N, CAP>,
    rates: MovingAverage<N, CAP>,
    prev_mean: SVector<f64, N>,
    period: f64,
    primed: bool,
}

/// The group delay (p + ½)·T \[s\] of the average velocity filter (71)–(73) of order
/// `p` at sample period `period`: its FIR is antisymmetric about p + ½ samples.
pub fn average_filter_delay(p: usize, period: f64) -> f64 {
    (p as f64 + 0.5) * period
}

/// The rig's velocity filter type: capacity 5 = p + 1 with p = 4.
pub type RigVelocityFilter<const N: usize> = AverageVelocityFilter<N, { RIG_AVERAGE_ORDER + 1 }>;

impl<const N: usize, const CAP: usize> AverageVelocityFilter<N, CAP> {
    /// A filter of order `p` (window p + 1 ≤ CAP) at sample period `period` \[s\];
    /// it primes itself with its first input.
    pub fn new(p: usize, period: f64) -> Result<Self, FilterError> {
        if !(period.is_finite() && period > 0.0) {
            return Err(FilterError::InvalidPeriod);
        }
        if p >= CAP {
            return Err(FilterError::WindowExceedsCapacity);
        }
        let zero = SVector::zeros();
        Ok(Self {
            positions: MovingAverage::filled(p + 1, zero),
            rates: MovingAverage::filled(p + 1, zero),
            prev_mean: zero,
            period,
            primed: false,
        })
    }

    /// The averaging order p.
    pub fn order(&self) -> usize {
        self.positions.len - 1
    }

    /// The filter's group delay (p + ½)·T \[s\] ([`average_filter_delay`]).
    pub fn group_delay(&self) -> f64 {
        average_filter_delay(self.order(), self.period)
    }

    /// Restarts the filter as if `q0` had been at rest forever (velocity 0).
    pub fn reset(&mut self, q0: SVector<f64, N>) {
        let len = self.positions.len;
        self.positions = MovingAverage::filled(len, q0);
        self.rates = MovingAverage::filled(len, SVector::zeros());
        self.prev_mean = q0;
        self.primed = true;
    }

    /// Takes the position sample q(k) and returns the velocity estimate q̇(k).
    pub fn update(&mut self, q: SVector<f64, N>) -> SVector<f64, N> {
        if !self.primed {
            self.reset(q);
        }
        let mean = self.positions.push(q);
        let rate = (mean - self.prev_mean) / self.period;
        self.prev_mean = mean;
        self.rates.push(rate)
    }
}

/// How a continuous filter is turned into a discrete one at period T.
///
/// The default is [`Discretization::Zoh`]. It is the exact sampled solution of the
/// filter's state equation when its input is held constant over each period —
/// which is what a signal computed by a 1 kHz controller (q_md, q_l) is: the
/// discrete filter then reproduces, at every sample, exactly what the continuous
/// filter (74)–(75) of the rig's block diagram outputs when fed that staircase.
/// The poles are exact (e^{−λT}), nothing is frequency-warped, and it is stable
/// for every λT.
///
/// The price, for a *smooth* signal: the staircase is not the signal. Because
/// G1 passes high frequencies with gain λ, the staircase's sawtooth (amplitude
/// ≈ q̇T/2) leaks through. To first order in T the ZOH filters are
/// H ≈ G1·(1 + λT/2) and H ≈ G1²·(1 + λT + λ²T/(2jω)): the first derivative is
/// 0.5 % high at every frequency on the rig (a unit ramp gives
/// λT/(1 − e^{−λT}) ≈ 1.005), and the second derivative carries a bias
/// ≈ (λ²T/2)·q̇ — 0.05 rad/s² per rad/s of q̇ on the rig (5 % of q̈ for sin t).
/// [`Discretization::Tustin`] (trapezoidal) has no such bias — it keeps the zeros
/// at z = 1, is exact for a ramp's steady state and O((ωT)²) accurate for smooth
/// inputs — but is not exact for held inputs (a step's first sample is off by
/// λT/2 relative) and warps frequency (ω → (2/T) tan(ωT/2)). The tests in
/// `tests/runner/filters.rs` measure both.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "snake_case"))]
pub enum Discretization {
    /// Zero-order hold of the input, exact sampled state-space solution (step invariant).
    #[default]
    Zoh,
    /// Bilinear (Tustin, trapezoidal) transform s = (2/T)(z − 1)/(z + 1).
    Tustin,
}

/// The derivative filters (74)–(75) a controller builds for its filtered derivative
/// signals: bandwidth λ and discretization. The default is the rig's (λ = 10 rad/s,
/// ZOH); other values exist to study how the closed loop depends on them (the
/// paper's λ was chosen on hardware).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(default, deny_unknown_fields))]
pub struct FilterSettings {
    /// λ \[rad/s\] of G1(s) = λs/(s + λ).
    pub lambda: f64,
    /// How G1^S is discretized at the sample period.
    pub discretization: Discretization,
}

impl Default for FilterSettings {
    /// The rig's: λ = 10 rad/s ([`RIG_LAMBDA`]), ZOH.
    fn default() -> Self {
        Self { lambda: RIG_LAMBDA, discretization: Discretization::Zoh }
    }
}

impl FilterSettings {
    /// The filter G1^S of these settings at `period`.
    pub fn build<const N: usize, const S: usize>(&self, period: f64) -> Result<DerivativeFilter<N, S>, FilterError> {
        DerivativeFilter::new(self.lambda, period, self.discretization)
    }
}

/// A continuous single-input single-output state-space system of order S:
/// x' = A x + B u, y = C x + D u.
#[derive(Clone, Copy, Debug)]
struct Continuous<const S: usize> {
    a: SMatrix<f64, S, S>,
    b: SVector<f64, S>,
    c: RowSVector<f64, S>,
    d: f64,
}

impl<const S: usize> Continuous<S> {
    /// The discrete system (Ad, Bd, Cd, Dd) at period `t` (T).
    ///
    /// ZOH: Ad = e^{AT}, Bd = ∫₀ᵀ e^{Aτ} dτ B, Cd = C, Dd = D.
    /// Tustin: with M = (I − AT/2)⁻¹, Ad = M(I + AT/2), Bd = M B T, Cd = C M,
    /// Dd = D + C M B T/2; its transfer function is G((2/T)(z − 1)/(z + 1)).
    fn discretize(&self, t: f64, method: Discretization) -> Continuous<S> {
        let id = SMatrix::<f64, S, S>::identity();
        match method {
            Discretization::Zoh => {
                let (e, phi1) = exp_and_phi1(self.a * t);
                Continuous { a: e, b: phi1 * self.b * t, c: self.c, d: self.d }
            }
            Discretization::Tustin => {
                // I − AT/2 is lower triangular with diagonal 1 + λT/2 > 0 for the
                // derivative filters: the inverse exists; identity is a defensive fallback.
                let m = (id - self.a * (t / 2.0)).try_inverse().unwrap_or(id);
                let cm = self.c * m;
                Continuous {
                    a: m * (id + self.a * (t / 2.0)),
                    b: m * self.b * t,
                    c: cm,
                    d: self.d + (cm * self.b)[0] * t / 2.0,
                }
            }
        }
    }
}

/// e^X and φ₁(X) = Σ_k X^k/(k+1)! (so ∫₀ᵀ e^{Aτ}dτ = T φ₁(AT)), by scaling and
/// squaring: Taylor series for X/2^s with ‖X/2^s‖ ≤ ½, then
/// e^{2Y} = (e^Y)², φ₁(2Y) = (I + e^Y) φ₁(Y) / 2.
fn exp_and_phi1<const S: usize>(x: SMatrix<f64, S, S>) -> (SMatrix<f64, S, S>, SMatrix<f64, S, S>) {
    let id = SMatrix::<f64, S, S>::identity();
    let norm = x.abs().row_sum().max(); // ∞-norm
    let mut squarings = 0u32;
    let mut scale = 1.0;
    while norm * scale > 0.5 && squarings < 1100 {
        scale *= 0.5;
        squarings += 1;
    }
    let y = x * scale;
    // Horner-free accumulation: term_k = Y^k / k!, φ₁ term = Y^k/(k+1)!.
    let (mut e, mut phi1, mut term) = (id, id, id);
    for k in 1..=20u32 {
        term = term * y / f64::from(k);
        e += term;
        phi1 += term / f64::from(k + 1);
    }
    for _ in 0..squarings {
        phi1 = (id + e) * phi1 * 0.5;
        e = e * e;
    }
    (e, phi1)
}

/// A discrete SISO state-space filter of order S applied channel-wise to N signals:
/// x(k+1) = Ad x(k) + Bd u(k), y(k) = Cd x(k) + Dd u(k).
#[derive(Clone, Copy, Debug)]
struct DiscreteFilter<const N: usize, const S: usize> {
    sys: Continuous<S>,
    /// The steady state per unit constant input, (I − Ad)⁻¹ Bd.
    x_per_unit: SVector<f64, S>,
    /// The state, one column per channel.
    x: SMatrix<f64, S, N>,
    primed: bool,
}

impl<const N: usize, const S: usize> DiscreteFilter<N, S> {
    fn new(sys: Continuous<S>) -> Self {
        let id = SMatrix::<f64, S, S>::identity();
        let x_per_unit = (id - sys.a)
            .try_inverse()
            .map_or_else(SVector::zeros, |m| m * sys.b);
        Self { sys, x_per_unit, x: SMatrix::zeros(), primed: false }
    }

    fn reset(&mut self, u0: SVector<f64, N>) {
        self.x = self.x_per_unit * u0.transpose();
        self.primed = true;
    }

    fn update(&mut self, u: SVector<f64, N>) -> SVector<f64, N> {
        if !self.primed {
            self.reset(u);
        }
        let ut = u.transpose();
        let y = self.sys.c * self.x + ut * self.sys.d;
        self.x = self.sys.a * self.x + self.sys.b * ut;
        y.transpose()
    }
}

/// The low-pass derivative filter G1(s)^S with G1(s) = λs/(s + λ), discretized at T:
/// S = 1 is (74) (first derivative), S = 2 is (75) (second derivative), channel-wise
/// on N signals.
///
/// Continuous realization (one state per first-order stage, x_i the low-passed input
/// of stage i, y_i = λ(y_{i−1} − x_i) = ẋ_i, y_0 = u):
/// * S = 1: x' = −λx + λu, y = λ(u − x), i.e. A = −λ, B = λ, C = −λ, D = λ;
/// * S = 2: the cascade, A = [[−λ, 0], [−λ², −λ]], B = [λ, λ²], C = [−λ², −λ], D = λ².
///
/// The second derivative is discretized as this one 2-state cascade: with ZOH that is
/// the exact step-invariant discretization of G1² (a cascade of two separately held
/// first-order stages would not be, since the first stage's output is not constant
/// between samples); with Tustin it equals the cascade of two Tustin stages.
///
/// The filter primes itself from its first input (steady state, output 0), so there
/// is no startup spike of λ·u(0).
#[derive(Clone, Copy, Debug)]
pub struct DerivativeFilter<const N: usize, const S: usize> {
    inner: DiscreteFilter<N, S>,
}

/// The first-derivative filter (74).
pub type FirstDerivativeFilter<const N: usize> = DerivativeFilter<N, 1>;
/// The second-derivative filter (75).
pub type SecondDerivativeFilter<const N: usize> = DerivativeFilter<N, 2>;

impl<const N: usize, const S: usize> DerivativeFilter<N, S> {
    /// G1(s)^S with bandwidth `lambda` \[rad/s\] at period `period` \[s\] by `method`.
    ///
    /// Orders other than 1 and 2 are built as the same cascade of S stages.
    pub fn new(lambda: f64, period: f64, method: Discretization) -> Result<Self, FilterError> {
        if !(lambda.is_finite() && lambda > 0.0) {
            return Err(FilterError::InvalidBandwidth);
        }
        if !(period.is_finite() && period > 0.0) {
            return Err(FilterError::InvalidPeriod);
        }
        Ok(Self { inner: DiscreteFilter::new(Self::continuous(lambda).discretize(period, method)) })
    }

    /// The rig's filter: λ = 10 rad/s, T = 1 ms, ZOH.
    pub fn rig() -> Self {
        let sys = Self::continuous(RIG_LAMBDA).discretize(RIG_PERIOD, Discretization::Zoh);
        Self { inner: DiscreteFilter::new(sys) }
    }

    /// The cascade of S stages λs/(s + λ) as one state-space system.
    fn continuous(lambda: f64) -> Continuous<S> {
        // Stage i: x_i' = λ(y_{i−1} − x_i), y_i = λ(y_{i−1} − x_i), with y_{i−1}
        // = (row i−1 of C) x + D_{i−1} u. Build rows of (C, D) stage by stage.
        let mut a = SMatrix::<f64, S, S>::zeros();
        let mut b = SVector::<f64, S>::zeros();
        let mut c = RowSVector::<f64, S>::zeros();
        let mut d = 1.0; // y_0 = u
        for i in 0..S {
            // x_i' = λ y_{i−1} − λ x_i
            let mut row = c * lambda;
            row[i] -= lambda;
            a.set_row(i, &row);
            b[i] = lambda * d;
            // y_i = λ y_{i−1} − λ x_i: the same row
            c = row;
            d *= lambda;
        }
        Continuous { a, b, c, d }
    }

    /// Restarts the filter in steady state at the constant input `u0` (output 0).
    pub fn reset(&mut self, u0: SVector<f64, N>) {
        self.inner.reset(u0);
    }

    /// Takes u(k) and returns the filtered derivative y(k).
    pub fn update(&mut self, u: SVector<f64, N>) -> SVector<f64, N> {
        self.inner.update(u)
    }
}

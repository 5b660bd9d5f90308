//! Default gains from a robot's own model, for the robots the paper's Sec. 5.1 gains
//! were not tuned on (they stay the rig's defaults).
//!
//! One time-scale design for all five controllers. Per joint i, with the largest
//! link inertia M̄ᵢ = max Mᵢᵢ(q) and the effective inertia mᵢ = 1/max (M⁻¹)ᵢᵢ(q)
//! over the joint ranges, the link friction Fvlᵢ and the joint's K, J:
//!
//! - the joint resonance ωⱼ = √(Kᵢ (1/Jᵢ + 1/M̄ᵢ)), the slowest frequency at which
//!   the spring couples link and rotor (the lowest over the configurations);
//! - the loop delay τ = T + the velocity signal's delay ([`DesignModel::loop_delay`]:
//!   1 ms with exact velocities, 5.5 ms with the rig's average filter (71)–(73));
//! - the fast (rotor, torque, deflection, output) loops run at ω_f = min(ωⱼ, 0.3/τ)
//!   ([`FAST_LOOP_PHASE`]: 300 rad/s with exact velocities, 55 rad/s with the
//!   filter's), the link loops at ω_c = ω_f / 5; the feedback-linearizing ANN places
//!   its four poles at min(2ωⱼ, 100 rad/s, 0.2/τ).
//!
//! Each gain is then the textbook choice for its loop (the formulas below; the
//! conditions that make MB's and the NAC's zero dynamics Hurwitz are at
//! [`DesignModel::output`]); the adaptation and robust gains are scaled to the
//! robot where the rig's values would not be rates of the same size.
//! `docs/gains.md` has the derivation and the closed loops these give on every
//! shipped robot.

use fjr_robots::RigidDynamics;
use nalgebra::{SMatrix, SVector};

use crate::filters::RIG_PERIOD;
use crate::trajectory::ReferenceTrajectory;

use crate::{AjtfGains, AnnGains, DcbdGains, FlexibleParameters, NacGains, OutputGains, RandomWeights, WeightDistribution};

/// The fraction of the joint resonance the link loops run at.
pub const LINK_BANDWIDTH_FRACTION: f64 = 0.2;
/// The phase (rad) the fastest loop may lose over the loop delay τ
/// ([`DesignModel::loop_delay`]): ω_f ≤ 0.3/τ, 300 rad/s (0.3 rad per 1 ms sample) with
/// exact velocities, 55 rad/s with the average filter's 4.5 ms lag. A joint whose
/// resonance is faster (a stiff joint on a light link) has its fast loops there and
/// its link loop at a fifth of it: the controllers then leave the spring's mode to
/// the plant's own damping instead of feeding it back with a gain the sampled,
/// delayed loop cannot hold.
pub const FAST_LOOP_PHASE: f64 = 0.3;
/// The ANN's poles relative to the joint resonance.
pub const ANN_POLE_FACTOR: f64 = 2.0;
/// The fastest ANN pole (rad/s): a tenth of the 1 kHz sample rate.
pub const ANN_POLE_MAX: f64 = 100.0;
/// The phase (rad) each of the ANN's four poles may lose over the loop delay τ:
/// ω_a ≤ 0.2/τ (36 rad/s with the average filter; with exact velocities
/// [`ANN_POLE_MAX`] is the tighter bound). Its four poles in series lose four times it.
pub const ANN_POLE_PHASE: f64 = 0.2;
/// The output loop's rate Kp0β2/J relative to the fast loop ω_f (MB (21); the NAC's
/// rotor servo J s² + Kp0β2 s + Kp0α2 then sits at √2 ω_f with damping ratio 0.7).
pub const SERVO_FACTOR: f64 = 2.0;
/// The stiffness the NAC's adaptation (44) adds to a link loop, as a fraction of the
/// loop's designed stiffness ω_c² M̄.
pub const ADAPTATION_STIFFNESS_FRACTION: f64 = 0.5;
/// The AJTF's robust radius ρ relative to the smallest J/K of θτ.
pub const AJTF_ROBUST_FRACTION: f64 = 0.1;
/// The fastest zero-dynamics pole MB's design accepts, in rad per loop delay
/// ([`DesignModel::loop_delay`]; see [`DesignModel::mb`]).
pub const MB_POLE_PER_SAMPLE_MAX: f64 = 1.0;
/// The most phase (rad) a joint's link friction rate Fvl/m may run over the velocity
/// signal's lag for AJTF and ANN ([`DesignModel::velocity_lag`]).
pub const VELOCITY_LAG_MAX: f64 = 1.0;
/// Damping ratio of the DC-BD deflection loop (over-damped: the backward difference
/// of ζ lags).
pub const DEFLECTION_DAMPING: f64 = 1.5;

/// Configuration number `index` of a low-discrepancy (Weyl) sequence spread over the
/// joint `ranges`: coordinate i steps by the fractional part of √(i-th prime) (16
/// primes, repeating beyond 16 joints), so consecutive indices cover the box evenly. Where the design and the
/// conditions sample M over a robot's joint ranges.
pub fn spread_configuration<const N: usize>(index: usize, ranges: &[(f64, f64); N]) -> SVector<f64, N> {
    const PRIMES: [f64; 16] = [2.0, 3.0, 5.0, 7.0, 11.0, 13.0, 17.0, 19.0, 23.0, 29.0, 31.0, 37.0, 41.0, 43.0, 47.0, 53.0];
    SVector::from_fn(|i, _| {
        let step = libm::sqrt(PRIMES[i % PRIMES.len()]);
        let (lo, hi) = ranges[i];
        let x = index as f64 * (step - libm::floor(step)) + 0.5;
        lo + (hi - lo) * (x - libm::floor(x))
    })
}

/// Why a controller's gains cannot be designed from a robot's model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DesignError {
    /// MB on joint `joint` (0-based): the link pole −(Fvl/m + ω_c) of its zero
    /// dynamics is `rate` rad/s, more than [`MB_POLE_PER_SAMPLE_MAX`] rad per loop
    /// delay `delay`.
    MbLinkPoleTooFast {
        /// The joint (0-based).
        joint: usize,
        /// Fvl/m + ω_c (rad/s).
        rate: f64,
        /// The loop delay τ \[s\] ([`DesignModel::loop_delay`]).
        delay: f64,
    },
    /// `controller` (AJTF or ANN) on joint `joint` (0-based): the link's friction rate
    /// Fvl/m is `rate` rad/s, more than [`VELOCITY_LAG_MAX`] rad over the velocity
    /// signal's lag `lag` \[s\].
    VelocityLagsLinkFriction {
        /// The controller's name.
        controller: &'static str,
        /// The joint (0-based).
        joint: usize,
        /// Fvl/m (rad/s).
        rate: f64,
        /// The velocity signal's delay \[s\] ([`DesignModel::velocity_delay`]).
        lag: f64,
    },
    /// `controller` (MB or NAC): with the designed gains the sampled loop linearized at
    /// rest on the robot's model has a mode at `frequency` rad/s that grows at `growth`
    /// 1/s (checked where the gains are used: `fjr_experiment::linearized`).
    SampledLoopGrows {
        /// The controller's name.
        controller: &'static str,
        /// The growing mode's frequency (rad/s).
        frequency: f64,
        /// Its growth rate ln|λ|/T (1/s).
        growth: f64,
        /// The velocity signal's delay \[s\] ([`DesignModel::velocity_delay`]).
        lag: f64,
    },
}

impl core::fmt::Display for DesignError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            Self::MbLinkPoleTooFast { joint, rate, delay } => write!(
                f,
                "no MB gains can be designed: joint {}'s link friction over its effective inertia puts a pole of MB's zero \
                 dynamics at {rate:.0} rad/s, {:.1} rad over the loop's {:.1} ms delay (one sample and the velocity \
                 signal's lag; the design needs at most {MB_POLE_PER_SAMPLE_MAX}): MB cancels the link dynamics with the \
                 model's link acceleration from the measured velocities, held over a sample, which cannot follow it \
                 (or give every [mb.output] gain)",
                joint + 1,
                rate * delay,
                delay * 1e3
            ),
            Self::VelocityLagsLinkFriction { controller, joint, rate, lag } => write!(
                f,
                "no {controller} gains can be designed with this velocity signal: joint {}'s link friction over its \
                 effective inertia is a rate of {rate:.0} rad/s, {:.1} rad over the measured velocity's {:.1} ms lag (the \
                 design needs at most {VELOCITY_LAG_MAX}): {controller}'s link loop acts on the measured link velocity \
                 through the model, and a lag that long against the link's own friction rate destabilizes the wrist \
                 within a tenth of a second (docs/gains.md); with exact velocities ([effects] sensing = \"ideal\") it has a design (or give every {controller} gain)",
                joint + 1,
                rate * lag,
                lag * 1e3
            ),
            Self::SampledLoopGrows { controller, frequency, growth, lag } => write!(
                f,
                "no {controller} gains can be designed with this velocity signal: with the designed gains the sampled loop \
                 linearized at rest on the robot's model (the command held over each 1 ms sample, the measured velocities \
                 {:.1} ms late) has a mode at {frequency:.0} rad/s growing {growth:.1}/s, which a run shows as a growing \
                 oscillation (docs/gains.md; or give every {controller} gain)",
                lag * 1e3
            ),
        }
    }
}

impl core::error::Error for DesignError {}

/// The first joint whose `rates` entry times `delay` is more than `max` rad (a NaN
/// rate counts as beyond), with that rate.
fn first_beyond<const N: usize>(rates: &SVector<f64, N>, delay: f64, max: f64) -> Option<(usize, f64)> {
    rates.iter().copied().enumerate().find(|&(_, rate)| rate.is_nan() || rate * delay > max)
}

/// Configurations [`DesignModel::of`] samples M at.
pub const DESIGN_SAMPLES: usize = 512;
/// The step \[s\] at which [`DesignModel::of`] samples the reference.
pub const REFERENCE_STEP: f64 = 0.01;

/// What the design needs of a robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignModel<const N: usize> {
    /// M̄ᵢ: the largest diagonal entry Mᵢᵢ(q) over the joint ranges (kg·m² or kg).
    pub link_inertia: SVector<f64, N>,
    /// mᵢ = 1 / max (M⁻¹)ᵢᵢ(q) over the joint ranges: the smallest inertia joint i's
    /// feedback acts on (≤ the smallest Mᵢᵢ; far below it where joints line up, as
    /// the iiwa's coaxial joints 1, 3, 5, 7 do at q = 0).
    pub effective_inertia: SVector<f64, N>,
    /// K, J, Fvm.
    pub flexible: FlexibleParameters<N>,
    /// Fvlᵢ: the link-side viscous friction of joint i (N·m·s/rad or N·s/m).
    pub link_friction: SVector<f64, N>,
    /// ‖Yᵢ‖²: the largest squared norm of row i of the regressor Y(qld, q̇ld, q̇ld, q̈ld)
    /// along the reference (the row of Φ the NAC's adaptation (44) of joint i sees).
    pub regressor_row_norm2: SVector<f64, N>,
    /// The delay \[s\] of the measured velocities the controllers get: 0 for exact ones,
    /// (p + ½)T = 4.5 ms for the rig's average filter (71)–(73). The loops are slowed
    /// to leave room for it ([`Self::loop_delay`]).
    pub velocity_delay: f64,
}

impl<const N: usize> DesignModel<N> {
    /// The design data of robot `R` with nominal `beta` and `flexible` data: M̄ over
    /// [`DESIGN_SAMPLES`] configurations spread over the joint `ranges`
    /// ([`spread_configuration`]), ‖Yᵢ‖² along `reference` every [`REFERENCE_STEP`]
    /// over [0, `duration`], for exact velocities ([`Self::with_velocity_delay`] for others).
    pub fn of<R: RigidDynamics<N, P>, const P: usize>(
        beta: &SVector<f64, P>,
        flexible: FlexibleParameters<N>,
        ranges: &[(f64, f64); N],
        reference: &impl ReferenceTrajectory<N>,
        duration: f64,
    ) -> Self {
        let (link_inertia, inverse_diagonal) = (0..DESIGN_SAMPLES).fold(
            (SVector::<f64, N>::zeros(), SVector::<f64, N>::zeros()),
            |(m, inv), s| {
                let mass = R::mass_matrix(beta, &spread_configuration(s, ranges));
                let inverse = mass.try_inverse().map_or(SVector::repeat(f64::INFINITY), |x| x.diagonal());
                (m.sup(&mass.diagonal()), inv.sup(&inverse))
            },
        );
        let effective_inertia = inverse_diagonal.map(|x| 1.0 / x);
        let steps = libm::ceil(duration / REFERENCE_STEP) as usize;
        let regressor_row_norm2 = (0..=steps).fold(SVector::zeros(), |m: SVector<f64, N>, k| {
            let r = reference.jet(k as f64 * REFERENCE_STEP);
            let y = R::regressor(&r[0], &r[1], &r[1], &r[2]);
            m.sup(&SVector::from_fn(|i, _| y.row(i).norm_squared()))
        });
        let link_friction = SVector::from_fn(|i, _| R::friction(beta, &SVector::from_fn(|k, _| if k == i { 1.0 } else { 0.0 }))[i]);
        Self { link_inertia, effective_inertia, flexible, link_friction, regressor_row_norm2, velocity_delay: 0.0 }
    }

    /// The same model for controllers whose measured velocities lag by `delay` \[s\].
    pub fn with_velocity_delay(self, delay: f64) -> Self {
        Self { velocity_delay: delay, ..self }
    }

    /// The loop delay τ \[s\]: one sample period [`RIG_PERIOD`] (the command is computed
    /// from the last sample and held over the next) plus the velocity signal's delay.
    /// A loop at ω loses ωτ of phase to it.
    pub fn loop_delay(&self) -> f64 {
        RIG_PERIOD + self.velocity_delay
    }

    /// ωⱼ per joint (rad/s).
    pub fn resonance(&self) -> SVector<f64, N> {
        let f = &self.flexible;
        SVector::from_fn(|i, _| libm::sqrt(f.k[i] * (1.0 / f.j[i] + 1.0 / self.link_inertia[i])))
    }

    /// The rate of the fast (rotor, torque, output) loops: ωⱼ, at most
    /// [`FAST_LOOP_PHASE`] / τ (rad/s, τ = [`Self::loop_delay`]).
    pub fn fast_loop(&self) -> SVector<f64, N> {
        let cap = FAST_LOOP_PHASE / self.loop_delay();
        self.resonance().map(|w| w.min(cap))
    }

    /// ω_c = ω_f / 5 per joint (rad/s), ω_f = [`Self::fast_loop`].
    pub fn link_bandwidth(&self) -> SVector<f64, N> {
        self.fast_loop() * LINK_BANDWIDTH_FRACTION
    }

    /// The rate a of the rotor-error filter in the output (γ of (63), α1 = γβ1, and of
    /// the adaptation law (44)): half the slowest link loop, γ = min ω_c / 2.
    pub fn output_rate(&self) -> f64 {
        0.5 * self.link_bandwidth().min()
    }

    /// MB (20), (31) and NAC (38), (43) output gains, per joint with m = the
    /// effective inertia, K, J, Fvl. With y = 0 the spring closes the link loop: qmd's
    /// Kp, Kd act through K, M q̃̈l + (Fvl + K Kd) q̃̇l + K Kp q̃l = K q̃m, and y = 0
    /// gives β2 q̃̇m + α2 q̃m = −(β1 q̃̇l + α1 q̃l), so the zero dynamics are the cubic
    /// (β2 s + α2)(m s² + (Fvl + K Kd) s + K Kp) + K (β1 s + α1). Kd = 2 ω_c m/K and
    /// Kp = ω_c (ω_c m + Fvl)/K give the link loop a pole at −ω_c (a double one
    /// without friction); β2 = 1, α2 = ω_f (ω_f = [`Self::fast_loop`]) put the rotor
    /// error's corner above it; β1 = Kp and α1 = γβ1 ((63), γ = [`Self::output_rate`]).
    /// With a2 = α2 + (Fvl + K Kd)/m, a1 = (α2 (Fvl + K Kd) + 2 K Kp)/m and
    /// a0 = K Kp (α2 + γ)/m, all positive, a2 a1 > 2 α2 K Kp/m > a0 because γ < α2:
    /// the cubic is Hurwitz (Routh). Kp0 = 2 ω_f J/β2 ([`SERVO_FACTOR`]) runs the
    /// output loop (21) Jβ2⁻¹ẏ = −Kp0 y at 2 ω_f ≤ 0.6/τ (τ = [`Self::loop_delay`]); the NAC's
    /// rotor servo J s² + Kp0β2 s + Kp0α2 is then at √2 ω_f, damping ratio 0.7.
    pub fn output(&self) -> OutputGains<N> {
        let f = &self.flexible;
        let wc = self.link_bandwidth();
        let gamma = self.output_rate();
        let m = &self.effective_inertia;
        let stiffness = SVector::from_fn(|i, _| wc[i] * (wc[i] * m[i] + self.link_friction[i]) / f.k[i]);
        let damping = SVector::from_fn(|i, _| 2.0 * wc[i] * m[i] / f.k[i]);
        let beta2 = SVector::repeat(1.0);
        let wf = self.fast_loop();
        OutputGains {
            kp0: SMatrix::from_diagonal(&(wf.component_mul(&f.j).component_div(&beta2) * SERVO_FACTOR)),
            kp: SMatrix::from_diagonal(&stiffness),
            kd: SMatrix::from_diagonal(&damping),
            alpha1: SMatrix::from_diagonal(&(stiffness * gamma)),
            alpha2: SMatrix::from_diagonal(&wf.component_mul(&beta2)),
            beta1: SMatrix::from_diagonal(&stiffness),
            beta2: SMatrix::from_diagonal(&beta2),
        }
    }

    /// MB (20), (31): the gains of [`Self::output`], where MB's sampled loop can follow
    /// them. Its zero dynamics' link factor m s² + (Fvl + K Kd) s + K Kp is
    /// (s + ω_c)(m s + Fvl + ω_c m): besides −ω_c a pole at −(Fvl/m + ω_c), the link's
    /// own friction rate, which no gain moves. MB cancels the spring and the link
    /// dynamics with the model's q̈l = M⁻¹(K(qm − ql) − C q̇l − Fvl q̇l − g) from the
    /// measured velocities, held over a sample, so that pole must lie within
    /// [`MB_POLE_PER_SAMPLE_MAX`] rad per loop delay τ ([`Self::loop_delay`]);
    /// [`DesignError::MbLinkPoleTooFast`] names the first joint where it does not (the
    /// PUMA 560's wrist: Fvl = 0.22 on a link of ≈ 4e-5 kg·m²; with the average
    /// filter's lag also the iiwa 14's: Fvl = 0.5 on ≈ 9e-4 kg·m²).
    pub fn mb(&self) -> Result<OutputGains<N>, DesignError> {
        let wc = self.link_bandwidth();
        let delay = self.loop_delay();
        let rates = self.link_friction_rate() + wc;
        match first_beyond(&rates, delay, MB_POLE_PER_SAMPLE_MAX) {
            Some((joint, rate)) => Err(DesignError::MbLinkPoleTooFast { joint, rate, delay }),
            None => Ok(self.output()),
        }
    }

    /// Fvlᵢ/mᵢ per joint (rad/s): the link's own friction rate, which no gain moves.
    fn link_friction_rate(&self) -> SVector<f64, N> {
        self.link_friction.component_div(&self.effective_inertia)
    }

    /// AJTF's and ANN's check of the velocity signal against the link's friction: every
    /// joint's Fvl/m times [`Self::velocity_delay`] at most [`VELOCITY_LAG_MAX`] rad, or
    /// [`DesignError::VelocityLagsLinkFriction`] naming the first joint beyond it. Both
    /// close their link loops on the measured link velocity through the model; with
    /// the rig's average filter (4.5 ms) they diverged within 0.1 s on the iiwa 14
    /// (wrist Fvl/m ≈ 555 rad/s, 2.5 rad) and the PUMA 560 (≈ 5 500 rad/s) and
    /// converged on the gripper arm (0.21 rad) and the SCARA (0.75 rad). Exact
    /// velocities always pass: their lag is 0.
    pub fn velocity_lag(&self, controller: &'static str) -> Result<(), DesignError> {
        let lag = self.velocity_delay;
        match first_beyond(&self.link_friction_rate(), lag, VELOCITY_LAG_MAX) {
            Some((joint, rate)) => Err(DesignError::VelocityLagsLinkFriction { controller, joint, rate, lag }),
            None => Ok(()),
        }
    }

    /// NAC (38), (39), (43), (44): the output gains of [`Self::output`], γ =
    /// [`Self::output_rate`], Kθ = K. The adaptation acts on the link loop through qmd
    /// and the spring: θ̃̇ = −ΓΦᵀKθ(γq̃l + q̃̇l) feeds K Φ θ̃ back, a stiffness
    /// K Γ ‖Φᵢ‖² Kθ (and its integral at rate γ). Γ of every column of row i makes that
    /// stiffness f·ω_c² mᵢ (f = [`ADAPTATION_STIFFNESS_FRACTION`]) at the largest
    /// ‖Φᵢ‖² of the reference: Γ = f ω_c² mᵢ / (Kᵢ Kθᵢ ‖Yᵢ‖²) (Φ's row is Y's, θ carries K⁻¹). `layout` is Φ's
    /// column → (β index, row) map (`ScaledRegressor::THETA_LAYOUT`). A row the reference
    /// leaves at zero takes the largest ‖Yⱼ‖² (1 if every row is zero): a slow, finite Γ. α, Δ, κ, N and V
    /// (uniform ±0.1, seed 1) as the rig's scale: the network and the robust term
    /// only supplement the output loop.
    pub fn nac<const S: usize, const L: usize>(&self, layout: &[(usize, usize); S]) -> NacGains<N, S, L> {
        let f = &self.flexible;
        let wc = self.link_bandwidth();
        let k_theta = f.k;
        let largest = self.regressor_row_norm2.max();
        let norm2 = |i: usize| match self.regressor_row_norm2[i] {
            x if x > 0.0 => x,
            _ if largest > 0.0 => largest,
            _ => 1.0,
        };
        let row_rate = SVector::<f64, N>::from_fn(|i, _| {
            ADAPTATION_STIFFNESS_FRACTION * wc[i] * wc[i] * self.effective_inertia[i] / (f.k[i] * k_theta[i] * norm2(i))
        });
        NacGains {
            output: self.output(),
            alpha: SMatrix::identity() * 10.0,
            delta: SMatrix::identity() * 0.01,
            kappa: 15.0,
            n: SVector::repeat(0.2),
            gamma_theta: SVector::from_fn(|s, _| row_rate[layout[s].1]),
            gamma: self.output_rate(),
            k_theta: SMatrix::from_diagonal(&k_theta),
            weights: RandomWeights { seed: 1, distribution: WeightDistribution::Uniform, scale: 0.1 },
        }
    }

    /// DC-BD (78)–(79): Λ = ω_c (the filtered error r = q̃̇ + Λq̃ as fast as the link
    /// loop), Ks = 2 ω_c M̄ (link damping M̄ ṙ = −Ks r at 2ω_c), Kpζ = K (the deflection
    /// loop's stiffness doubled), Kdζ = 2·1.5·√((K + Kpζ) J) (its damping).
    pub fn dcbd(&self) -> DcbdGains<N> {
        let f = &self.flexible;
        let wc = self.link_bandwidth();
        let kp_zeta = f.k;
        let kd_zeta = SVector::from_fn(|i, _| 2.0 * DEFLECTION_DAMPING * libm::sqrt((f.k[i] + kp_zeta[i]) * f.j[i]));
        DcbdGains {
            lambda: SMatrix::from_diagonal(&wc),
            kp_zeta: SMatrix::from_diagonal(&kp_zeta),
            kd_zeta: SMatrix::from_diagonal(&kd_zeta),
            ks: SMatrix::from_diagonal(&(2.0 * wc.component_mul(&self.link_inertia))),
        }
    }

    /// AJTF (80)–(83): the link loop Λ = ω_c with K_LD = 2 ω_c m; the spring-torque
    /// loop Λτ = ω_f ([`Self::fast_loop`]) with KτD = ω_f J / K (the torque dynamics
    /// J K⁻¹ τ̈s ≈ τm close at ω_f); the projection (82) keeps each θ̂ within ±50 % of the nominal β (at
    /// least 1e-6 of the largest |β|); Γ2 = 0.01 and ε2 = 0.001 as on the rig. The
    /// robust term Φτ Δμ of (83) has the size ρ‖Φτ row‖, dominated by the J/K v̇τ
    /// column on a stiff joint: ρ is an uncertainty radius in θτ = [J, Fvm, 1,
    /// Fvm/K, J/K], so ρ = 0.1 min J/K, a tenth of the smallest entry it perturbs
    /// (the rig's ρ = 0.01 is half the rig's J/K; on a joint with K = 3000, J = 0.1 it
    /// is 300 J/K, a term 300 times the torque feedforward that diverges in 5 ms).
    pub fn ajtf<const P: usize>(&self, beta: &SVector<f64, P>) -> AjtfGains<N, P> {
        let f = &self.flexible;
        let wc = self.link_bandwidth();
        let wj = self.fast_loop();
        let floor = 1e-6 * beta.amax().max(f64::MIN_POSITIVE);
        let half_width = beta.map(|b| (0.5 * b.abs()).max(floor));
        AjtfGains {
            k_ld: SMatrix::from_diagonal(&(2.0 * wc.component_mul(&self.effective_inertia))),
            k_tau_d: SMatrix::from_diagonal(&SVector::from_fn(|i, _| wj[i] * f.j[i] / f.k[i])),
            lambda: SMatrix::from_diagonal(&wc),
            lambda_tau: SMatrix::from_diagonal(&wj),
            gamma2: SVector::repeat(0.01),
            lower: beta - half_width,
            upper: beta + half_width,
            rho: AJTF_ROBUST_FRACTION * f.j.component_div(&f.k).min(),
            eps2: 0.001,
        }
    }

    /// ANN (84)–(88): the error dynamics e⁽⁴⁾ + K4 e⃛ + K3 ë + K2 ė + K1 e = 0 with all
    /// four poles at ω_a = min(2ωⱼ, [`ANN_POLE_MAX`], [`ANN_POLE_PHASE`]/τ) (τ =
    /// [`Self::loop_delay`]) — K1 = ω_a⁴, K2 = 4ω_a³, K3 = 6ω_a², K4 = 4ω_a;
    /// Q, the γ's, μ, σ² and δ as on the rig (γ_ik = 0.01 on the diagonal, 0.05 off).
    pub fn ann<const LY: usize>(&self) -> AnnGains<N, LY> {
        let cap = ANN_POLE_MAX.min(ANN_POLE_PHASE / self.loop_delay());
        let wa = self.resonance().map(|w| (ANN_POLE_FACTOR * w).min(cap));
        let pole = |k: f64, power: i32| SMatrix::from_diagonal(&wa.map(|w| k * libm::pow(w, f64::from(power))));
        AnnGains {
            k: [pole(1.0, 4), pole(4.0, 3), pole(6.0, 2), pole(4.0, 1)],
            q: [SVector::repeat(1000.0), SVector::repeat(10.0), SVector::repeat(10.0), SVector::repeat(10.0)],
            gamma_phi: SVector::repeat(5.0),
            gamma_psi: SMatrix::from_fn(|i, k| if i == k { 0.01 } else { 0.05 }),
            centres: SVector::zeros(),
            width2: 10.0,
            delta: 0.01,
        }
    }
}

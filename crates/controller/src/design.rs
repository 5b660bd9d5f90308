//! Default gains from a robot's own model, for the robots the paper's Sec. 5.1 gains
//! were not tuned on (they stay the rig's defaults).
//!
//! One time-scale design for all five controllers. Per joint i, with the largest
//! link inertia M̄ᵢ = max Mᵢᵢ(q) over the joint ranges and the joint's K, J:
//!
//! - the joint resonance ωⱼ = √(Kᵢ (1/Jᵢ + 1/M̄ᵢ)), the slowest frequency at which
//!   the spring couples link and rotor (the lowest over the configurations);
//! - the link loop runs at ω_c = ωⱼ / 5, below the resonance, where the links are
//!   rigid enough for a rigid-body design; the torque or deflection loops run at ωⱼ;
//!   the feedback-linearizing ANN places its four poles at 2ωⱼ (at most 100 rad/s,
//!   a tenth of the 1 kHz sample rate).
//!
//! Each gain is then the textbook choice for its loop (the formulas below), and the
//! adaptation and robust gains keep the paper's values, which are rates of their own
//! (the NAC's and MB's output gains have their generic defaults in the CLI).
//! `docs/gains.md` shows the closed loops these give on every shipped robot (DC-BD
//! and ANN converge on all of them; AJTF only while the joints are compliant).

use nalgebra::{SMatrix, SVector};

use crate::{AjtfGains, AnnGains, DcbdGains, FlexibleParameters};

/// The fraction of the joint resonance the link loops run at.
pub const LINK_BANDWIDTH_FRACTION: f64 = 0.2;
/// The ANN's poles relative to the joint resonance.
pub const ANN_POLE_FACTOR: f64 = 2.0;
/// The fastest ANN pole (rad/s): a tenth of the 1 kHz sample rate.
pub const ANN_POLE_MAX: f64 = 100.0;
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

/// What the design needs of a robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignModel<const N: usize> {
    /// M̄ᵢ: the largest diagonal entry Mᵢᵢ(q) over the joint ranges (kg·m² or kg).
    pub link_inertia: SVector<f64, N>,
    /// K, J, Fvm.
    pub flexible: FlexibleParameters<N>,
}

impl<const N: usize> DesignModel<N> {
    /// ωⱼ per joint (rad/s).
    pub fn resonance(&self) -> SVector<f64, N> {
        let f = &self.flexible;
        SVector::from_fn(|i, _| libm::sqrt(f.k[i] * (1.0 / f.j[i] + 1.0 / self.link_inertia[i])))
    }

    /// ω_c = ωⱼ / 5 per joint (rad/s).
    pub fn link_bandwidth(&self) -> SVector<f64, N> {
        self.resonance() * LINK_BANDWIDTH_FRACTION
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

    /// AJTF (80)–(83): the link loop Λ = ω_c with K_LD = 2 ω_c M̄; the spring-torque
    /// loop Λτ = ωⱼ with KτD = ωⱼ J / K (the torque dynamics J K⁻¹ τ̈s ≈ τm close
    /// at ωⱼ); the projection (82) keeps each θ̂ within ±50 % of the nominal β (at
    /// least 1e-6 of the largest |β|); Γ2 = 0.01, ρ = 0.01, ε2 = 0.001 as on the rig.
    pub fn ajtf<const P: usize>(&self, beta: &SVector<f64, P>) -> AjtfGains<N, P> {
        let f = &self.flexible;
        let wc = self.link_bandwidth();
        let wj = self.resonance();
        let floor = 1e-6 * beta.amax().max(f64::MIN_POSITIVE);
        let half_width = beta.map(|b| (0.5 * b.abs()).max(floor));
        AjtfGains {
            k_ld: SMatrix::from_diagonal(&(2.0 * wc.component_mul(&self.link_inertia))),
            k_tau_d: SMatrix::from_diagonal(&SVector::from_fn(|i, _| wj[i] * f.j[i] / f.k[i])),
            lambda: SMatrix::from_diagonal(&wc),
            lambda_tau: SMatrix::from_diagonal(&wj),
            gamma2: SVector::repeat(0.01),
            lower: beta - half_width,
            upper: beta + half_width,
            rho: 0.01,
            eps2: 0.001,
        }
    }

    /// ANN (84)–(88): the error dynamics e⁽⁴⁾ + K4 e⃛ + K3 ë + K2 ė + K1 e = 0 with all
    /// four poles at ω_a = min(2ωⱼ, 100) — K1 = ω_a⁴, K2 = 4ω_a³, K3 = 6ω_a², K4 = 4ω_a;
    /// Q, the γ's, μ, σ² and δ as on the rig (γ_ik = 0.01 on the diagonal, 0.05 off).
    pub fn ann<const LY: usize>(&self) -> AnnGains<N, LY> {
        let wa = self.resonance().map(|w| (ANN_POLE_FACTOR * w).min(ANN_POLE_MAX));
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

//! Joint limits with limit switches (paper Sec. 5.1: each link limited to ±90°).
//!
//! The stop is a **stiff, damped, one-sided spring** (a penalty contact), not an
//! inelastic velocity reset. Beyond a limit, by the penetration d > 0 and its rate ḋ,
//! the stop pushes the link back with τ = max(0, k_s·d + c_s·ḋ) — never pulling it
//! into the stop as it leaves. Why this choice: it keeps the right-hand side a
//! function of the state alone, so the fixed-step RK4 and the adaptive DP45 integrate
//! the same equations (an event-driven reset would need event location in both), and
//! the contact dissipates energy like the real rubber-padded stop.
//!
//! Defaults k_s = 1e4 N·m/rad, c_s = 20 N·m·s/rad: the static penetration under a
//! spring torque τ is τ/k_s (0.06° per N·m), and on the rig (λmin{M} ≈ 0.0091) the
//! contact frequency √(k_s/0.0091) ≈ 1050 rad/s with damping ratio ≈ 1 is resolved by
//! RK4 at h = 0.1 ms (ωh ≈ 0.1, c_s h/0.0091 ≈ 0.22, both far inside the stability
//! region). Stiffer stops need proportionally more sub-steps.
//!
//! A limit switch reads "on" while its link is at or beyond the limit.

use nalgebra::SVector;
use serde::Deserialize;

use crate::effects::PerJoint;
use crate::error::{nonnegative, positive, PlantError};

/// Joint limits as configured (part of [`crate::PlantEffects`]).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct JointLimitsConfig {
    /// Lower limits \[rad\]; default −π/2 on every joint.
    pub lower: PerJoint,
    /// Upper limits \[rad\]; default +π/2 on every joint.
    pub upper: PerJoint,
    /// Stop stiffness k_s \[N·m/rad\]; default 1e4.
    pub stiffness: f64,
    /// Stop damping c_s \[N·m·s/rad\]; default 20.
    pub damping: f64,
}

impl Default for JointLimitsConfig {
    /// The rig's ±90° with the default stop.
    fn default() -> Self {
        let half_pi = core::f64::consts::FRAC_PI_2;
        Self { lower: PerJoint::All(-half_pi), upper: PerJoint::All(half_pi), stiffness: 1e4, damping: 20.0 }
    }
}

/// Resolved hard stops and their limit switches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HardStops<const N: usize> {
    lower: SVector<f64, N>,
    upper: SVector<f64, N>,
    stiffness: f64,
    damping: f64,
}

impl<const N: usize> HardStops<N> {
    /// Checks the configuration: finite limits with lower < upper, positive stiffness,
    /// non-negative damping.
    pub fn new(config: &JointLimitsConfig) -> Result<Self, PlantError> {
        let lower = config.lower.resolve::<N>("joint_limits.lower")?;
        let upper = config.upper.resolve::<N>("joint_limits.upper")?;
        if (0..N).any(|i| !(lower[i].is_finite() && upper[i].is_finite() && lower[i] < upper[i])) {
            return Err(PlantError::Invalid { what: "joint_limits", reason: "need finite lower < upper" });
        }
        let stiffness = positive("joint_limits.stiffness", config.stiffness)?;
        let damping = nonnegative("joint_limits.damping", config.damping)?;
        Ok(Self { lower, upper, stiffness, damping })
    }

    /// Lower limits.
    pub fn lower(&self) -> &SVector<f64, N> {
        &self.lower
    }

    /// Upper limits.
    pub fn upper(&self) -> &SVector<f64, N> {
        &self.upper
    }

    /// The stops' torque on the links (τext of eq (1)) at positions `ql`, velocities `qld`.
    pub fn torque(&self, ql: &SVector<f64, N>, qld: &SVector<f64, N>) -> SVector<f64, N> {
        SVector::from_fn(|i, _| {
            let (q, v) = (ql[i], qld[i]);
            if q > self.upper[i] {
                -(self.stiffness * (q - self.upper[i]) + self.damping * v).max(0.0)
            } else if q < self.lower[i] {
                (self.stiffness * (self.lower[i] - q) - self.damping * v).max(0.0)
            } else {
                0.0
            }
        })
    }

    /// The stops' stiffness and damping if a link is at, beyond, or within `reach` of a
    /// limit (so that contact may start within the next period), else zeros.
    pub fn contact(&self, ql: &SVector<f64, N>, reach: &SVector<f64, N>) -> (f64, f64) {
        let near = (0..N).any(|i| ql[i] + reach[i] >= self.upper[i] || ql[i] - reach[i] <= self.lower[i]);
        if near {
            (self.stiffness, self.damping)
        } else {
            (0.0, 0.0)
        }
    }

    /// The limit switches at `ql`: on while the link is at or beyond a limit.
    pub fn switches(&self, ql: &SVector<f64, N>) -> [bool; N] {
        core::array::from_fn(|i| ql[i] >= self.upper[i] || ql[i] <= self.lower[i])
    }
}

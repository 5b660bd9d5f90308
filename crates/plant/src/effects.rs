//! The optional plant and sensor effects, each OFF by default, as deserializable
//! configuration (e.g. a `[effects]` table in a TOML experiment file):
//!
//! ```toml
//! sensing = "rig"                 # velocities by the average filter (71)–(73)
//! saturation = [5.0, 3.0]         # |τm_i| ≤ 5, 3 N·m
//! [coulomb]                       # Coulomb friction Fc·sgn(q̇)
//! link = 0.01
//! rotor = [0.02, 0.03]
//! [quantization]                  # the description's encoders (docs/equations.md §4) unless overridden
//! [noise]
//! seed = 7
//! position = 1e-5                 # σ on q_l, q_m [rad]
//! [joint_limits]                  # ±90° stops with limit switches
//! ```
//!
//! Per-joint values are a number (every joint) or a list (one per joint,
//! checked against the plant's joint count when the simulator is built).

use fjr_core::filters::{average_filter_delay, RIG_AVERAGE_ORDER};
use fjr_robots::RigidDynamics;
use nalgebra::SVector;
use serde::Deserialize;

use crate::error::{nonnegative, positive, PlantError};
use crate::model::CoulombFriction;
use crate::sensing::DEFAULT_QUADRATURE;
use crate::stops::JointLimitsConfig;

/// A per-joint value: one for every joint, or a list of n.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum PerJoint {
    /// The same value on every joint.
    All(f64),
    /// One value per joint, in tree order.
    Each(Vec<f64>),
}

impl PerJoint {
    /// The n values, or [`PlantError::WrongLength`] naming `what`.
    pub fn resolve<const N: usize>(&self, what: &'static str) -> Result<SVector<f64, N>, PlantError> {
        match self {
            Self::All(x) => Ok(SVector::repeat(*x)),
            Self::Each(v) if v.len() == N => Ok(SVector::from_column_slice(v)),
            Self::Each(v) => Err(PlantError::WrongLength { what, got: v.len(), expected: N }),
        }
    }
}

/// Where the measured velocities come from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sensing {
    /// The exact q̇_l, q̇_m of the plant state.
    #[default]
    Ideal,
    /// As on the rig: the average velocity filter (71)–(73), p = 4, at the control
    /// period, applied to the measured (quantized, noisy if enabled) positions.
    Rig,
}

impl Sensing {
    /// The delay \[s\] of the measured velocities at control period `period`: 0 for the
    /// exact ones, the average filter's group delay (p + ½)·T for the rig's (what a
    /// gain design must leave room for: `fjr_controller::DesignModel::velocity_delay`).
    pub fn velocity_delay(self, period: f64) -> f64 {
        match self {
            Self::Ideal => 0.0,
            Self::Rig => average_filter_delay(RIG_AVERAGE_ORDER, period),
        }
    }
}

/// Coulomb friction values (see [`crate::CoulombFriction`]).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CoulombConfig {
    /// Link-side Coulomb torques Fcl; default 0.
    pub link: PerJoint,
    /// Rotor-side Coulomb torques Fcm; default 0.
    pub rotor: PerJoint,
    /// The tanh velocity scale v_s; default 1e-3 (rad/s or m/s).
    pub velocity_scale: f64,
}

impl Default for CoulombConfig {
    fn default() -> Self {
        Self { link: PerJoint::All(0.0), rotor: PerJoint::All(0.0), velocity_scale: 1e-3 }
    }
}

impl CoulombConfig {
    /// The checked friction model for n joints.
    pub fn resolve<const N: usize>(&self) -> Result<CoulombFriction<N>, PlantError> {
        CoulombFriction::new(
            self.link.resolve("coulomb.link")?,
            self.rotor.resolve("coulomb.rotor")?,
            self.velocity_scale,
        )
    }
}

/// Encoder quantization of the measured positions (docs/equations.md §4, [`crate::Encoder`]).
/// What is left out comes from each joint's description (its encoder lines, link-encoder
/// ratio and motor gear ratio: `fjr_robots::FlexibleJoint`), the quadrature from
/// [`crate::sensing::DEFAULT_QUADRATURE`]; a robot whose description has no such data
/// must give them here.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EncoderConfig {
    /// Lines per encoder revolution (> 0), every encoder.
    pub counts_per_rev: Option<u32>,
    /// Quadrature factor (> 0).
    pub quadrature: Option<u32>,
    /// Link-encoder turns per link turn.
    pub link_ratio: Option<PerJoint>,
    /// Motor-encoder turns per turn of q_m (the motor gear ratio).
    pub motor_ratio: Option<PerJoint>,
}

/// Every joint's encoders as a run uses them: [`EncoderConfig`] with what it leaves
/// out taken from the robot's description.
#[derive(Clone, Debug, PartialEq)]
pub struct EncoderData<const N: usize> {
    /// Lines per revolution of each joint's encoders.
    pub counts_per_rev: [u32; N],
    /// Quadrature factor.
    pub quadrature: u32,
    /// Link-encoder turns per link turn, per joint.
    pub link_ratio: SVector<f64, N>,
    /// Motor-encoder turns per turn of q_m, per joint.
    pub motor_ratio: SVector<f64, N>,
}

impl EncoderConfig {
    /// The encoders of robot `R`: each value configured here, else its description's.
    ///
    /// Errors: a list of the wrong length, or a value neither configured nor described
    /// ([`PlantError::NoEncoderData`] names the robot, the joint and the key).
    pub fn resolve<R: RigidDynamics<N, P>, const N: usize, const P: usize>(&self) -> Result<EncoderData<N>, PlantError> {
        let configured = |ratio: &Option<PerJoint>, what| ratio.as_ref().map(|r| r.resolve::<N>(what)).transpose();
        let link_ratio = configured(&self.link_ratio, "quantization.link_ratio")?;
        let motor_ratio = configured(&self.motor_ratio, "quantization.motor_ratio")?;
        let mut data = EncoderData {
            counts_per_rev: [0; N],
            quadrature: self.quadrature.unwrap_or(DEFAULT_QUADRATURE),
            link_ratio: SVector::zeros(),
            motor_ratio: SVector::zeros(),
        };
        for (i, (joint, name)) in R::JOINTS.iter().zip(R::JOINT_NAMES).enumerate() {
            let described = |what| joint.flexible.ok_or(PlantError::NoEncoderData { robot: R::NAME, joint: name, what });
            data.counts_per_rev[i] = match self.counts_per_rev {
                Some(c) => c,
                None => described("counts_per_rev")?.encoder_counts_per_rev,
            };
            data.link_ratio[i] = match link_ratio {
                Some(r) => r[i],
                None => described("link_ratio")?.link_encoder_ratio,
            };
            data.motor_ratio[i] = match motor_ratio {
                Some(r) => r[i],
                None => described("motor_ratio")?.gear_ratio,
            };
        }
        Ok(data)
    }
}

/// Zero-mean Gaussian measurement noise, reproducible from `seed`
/// ([`crate::GaussianNoise`]). Added to the true positions before quantization and
/// to the velocities after the velocity source; a zero σ draws nothing.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NoiseConfig {
    /// Seed of the ChaCha8 stream.
    pub seed: u64,
    /// σ on q_l and q_m \[rad\].
    pub position: f64,
    /// σ on q̇_l and q̇_m \[rad/s\].
    pub velocity: f64,
}

impl NoiseConfig {
    /// Checks σ ≥ 0 and finite.
    pub(crate) fn validate(&self) -> Result<(), PlantError> {
        nonnegative("noise.position", self.position)?;
        nonnegative("noise.velocity", self.velocity)?;
        Ok(())
    }
}

/// The optional effects, every one OFF by default (`PlantEffects::default()` is the
/// bare model (1)–(2) with exact measurements).
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlantEffects {
    /// Coulomb friction on links and rotors; replaces the model's own when set.
    pub coulomb: Option<CoulombConfig>,
    /// Motor torque limits: the applied τm_i is clipped to ±limit_i (> 0).
    pub saturation: Option<PerJoint>,
    /// Encoder quantization of q_l and q_m.
    pub quantization: Option<EncoderConfig>,
    /// Gaussian measurement noise.
    pub noise: Option<NoiseConfig>,
    /// Joint limits: hard stops with limit switches ([`crate::stops`]).
    pub joint_limits: Option<JointLimitsConfig>,
    /// The velocity source of the measurement.
    pub sensing: Sensing,
}

/// The resolved, checked torque limits of [`PlantEffects::saturation`].
pub(crate) fn torque_limits<const N: usize>(limits: &PerJoint) -> Result<SVector<f64, N>, PlantError> {
    let v = limits.resolve::<N>("saturation")?;
    for x in v.iter() {
        positive("saturation", *x)?;
    }
    Ok(v)
}

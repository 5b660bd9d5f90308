//! The vocabulary the controllers (`fjr-controller`) and the simulated plant
//! (`fjr-plant`) share, so that neither depends on the other (no_std, no allocation):
//!
//! * [`robot`]: the traits every generated robot implements ([`RigidDynamics`],
//!   [`ScaledRegressor`]) and the description data they carry;
//! * [`jet`]: [`Jet`], a signal and its time derivatives;
//! * [`state`]: [`JointState`], link and rotor positions and velocities;
//! * [`controller`]: the [`Controller`] seam, its [`Measurement`] and [`Fault`];
//! * [`trajectory`]: the reference, the paper's trajectory (76)–(77);
//! * [`filters`]: the rig's velocity and derivative filters, eqs (71)–(75);
//! * [`params`]: a robot's parameters ([`RobotParameters`]: β and the flexible-joint
//!   K, J, Fvm) and the gain checks;
//! * [`spd`]: the LDLᵀ solve with M;
//! * [`rng`]: the seeded PRNG of the NAC's input weights and the sweeps' draws;
//! * `gain_format` (feature `serde`): how gains are written in a configuration.
#![no_std]

pub mod controller;
pub mod filters;
#[cfg(feature = "serde")]
pub mod gain_format;
pub mod jet;
pub mod robot;
pub mod params;
pub mod rng;
pub mod spd;
pub mod state;
pub mod trajectory;

pub use controller::{Controller, Fault, Measurement};
pub use filters::{
    AverageVelocityFilter, DerivativeFilter, Discretization, FilterError, FilterSettings, FirstDerivativeFilter,
    RigVelocityFilter, SecondDerivativeFilter,
};
pub use params::{FlexibleParameters, GainError, RobotParameters};
pub use rng::{RandomWeights, SplitMix64, WeightDistribution};
pub use jet::Jet;
pub use robot::{JointMatrix, JointVector, ParameterVector, RigidDynamics, ScaledRegressor};
pub use state::JointState;
pub use trajectory::{paper_rig, PaperTrajectory, ReferenceTrajectory};

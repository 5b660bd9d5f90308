//! The paper's controllers (no_std, no allocation), over the vocabulary they share with
//! the plant (`fjr-core`, re-exported here: [`trajectory`], [`filters`], [`controller`],
//! [`params`], [`spd`], [`rng`]):
//!
//! * [`model`]: the controllers' robot model and derivative sources;
//! * the five controllers of the paper's comparison (Sec. 5): [`mb`] (20), (31),
//!   (35)–(36); [`nac`] (38), (39), (43), (44); [`dcbd`] (78)–(79); [`ajtf`]
//!   (80)–(83); [`ann`] (84)–(88); [`design`]: their default gains from a robot's model;
#![no_std]

pub mod ajtf;
pub mod ann;
pub mod dcbd;
pub mod design;
pub mod mb;
pub mod model;
pub mod nac;

pub use fjr_core::{controller, filters, jet, params, rng, spd, state, trajectory};

pub use ajtf::{Ajtf, AjtfGains};
pub use ann::{lyapunov_companion, Ann, AnnGains};
pub use controller::{Controller, Fault, Measurement};
pub use dcbd::{Dcbd, DcbdGains};
pub use design::DesignModel;
pub use filters::{
    AverageVelocityFilter, DerivativeFilter, Discretization, FilterError, FilterSettings, FirstDerivativeFilter,
    RigVelocityFilter, SecondDerivativeFilter,
};
pub use mb::{Mb, MbGains, OutputGains, RotorSignals, TrackingErrors};
pub use model::{DerivativeSource, FourthOrder, RobotModel, Setup};
pub use nac::{Nac, NacGains};
pub use params::{FlexibleParameters, GainError, RobotParameters};
pub use rng::{RandomWeights, SplitMix64, WeightDistribution};
pub use jet::Jet;
pub use state::JointState;
pub use trajectory::{paper_rig, PaperTrajectory, ReferenceTrajectory};

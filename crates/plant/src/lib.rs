//! The simulated flexible-joint robot (docs/equations.md §1, §4, §5), its integrators, sensor model
//! and the closed-loop runner of the experiment.
//!
//! * [`model`]: the reduced (Spong) model, eqs (1)–(2), for any generated robot, with
//!   its true parameters and parameter error;
//! * [`integrate`]: fixed-step RK4 and adaptive Dormand–Prince 5(4);
//! * [`sensing`]: the rig's encoder quantization and seeded measurement noise (docs/equations.md §4);
//! * [`stops`]: ±90° joint limits as stiff damped stops with limit switches;
//! * [`effects`]: the optional effects (Coulomb friction, saturation, quantization,
//!   noise, joint limits, rig velocity sensing), all off by default;
//! * [`sensor`]: plant state → the controller's measurement;
//! * [`simulator`]: one control period at a time, torque held;
//! * [`run`]: the closed loop, its log, the RMS figure of merit and divergence.

pub mod effects;
pub mod error;
pub mod integrate;
pub mod model;
pub mod run;
pub mod sensing;
pub mod sensor;
pub mod simulator;
pub mod stops;

pub use effects::{CoulombConfig, EncoderConfig, EncoderData, NoiseConfig, PerJoint, PlantEffects, Sensing};
pub use error::PlantError;
pub use integrate::{
    dopri5, integrate_fixed, rk4_step, Dopri5Options, Dopri5Stats, IntegrateError,
};
pub use model::{
    Accelerations, CoulombFriction, FlexibleJointModel, IndefiniteMass, Perturbation,
};
pub use fjr_core::{JointState, RobotParameters};
pub use run::{run_closed_loop, Divergence, DivergenceCause, RunConfig, RunLog, Sample};
pub use sensing::{Encoder, GaussianNoise, SensorError};
pub use sensor::SensorReading;
pub use simulator::{Integrator, Simulator, SimulatorConfig};
pub use stops::{HardStops, JointLimitsConfig};

//! The one error type of the plant: bad parameters or configuration, and failures
//! while simulating (an indefinite inertia matrix, a non-finite state, an integrator
//! that gave up).

use fjr_core::GainError;

use crate::integrate::IntegrateError;
use crate::sensing::SensorError;

/// Why a plant could not be built or could not advance.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlantError {
    /// A parameter or configuration value is unusable (non-finite, out of range).
    #[error("invalid {what}: {reason}")]
    Invalid {
        /// The parameter or configuration field, e.g. `"K"` or `"effects.saturation"`.
        what: &'static str,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// A per-joint configuration list has the wrong length.
    #[error("{what}: {got} values given for {expected} joints")]
    WrongLength {
        /// The configuration field.
        what: &'static str,
        /// Values given.
        got: usize,
        /// Joints of the plant.
        expected: usize,
    },
    /// The rig's velocity filter (71)–(73) could not be built.
    #[error("velocity filter: {0}")]
    Filter(#[from] fjr_core::FilterError),
    /// A joint of the robot's description carries no flexible data (eqs (1)–(2) need
    /// k, J, Fvm).
    #[error("robot {robot}: joint \"{joint}\" has no flexible-joint data (stiffness, rotor inertia, rotor friction) in its description")]
    NotFlexible {
        /// The generated robot's name.
        robot: &'static str,
        /// The joint's name.
        joint: &'static str,
    },
    /// A joint's encoder data are neither configured nor in the robot's description.
    #[error("robot {robot}: joint \"{joint}\" has no {what} in its description: give `[effects.quantization] {what}`")]
    NoEncoderData {
        /// The generated robot's name.
        robot: &'static str,
        /// The joint's name.
        joint: &'static str,
        /// The missing quantity (a key of `[effects.quantization]`).
        what: &'static str,
    },
    /// M(q_l) is not symmetric positive definite (its Cholesky factorization failed),
    /// e.g. after a parameter error that made the base parameters physically impossible.
    #[error("inertia matrix M(q_l) is not positive definite at t = {t} s, q_l = {ql:?}")]
    MassMatrixNotPositiveDefinite {
        /// Simulation time of the period in which it happened \[s\].
        t: f64,
        /// The link positions at which the factorization failed.
        ql: Vec<f64>,
    },
    /// The state became NaN or infinite during a period; the plant kept its last
    /// finite state.
    #[error("plant state became non-finite during the period starting at t = {t} s")]
    NonFiniteState {
        /// Start of the period \[s\].
        t: f64,
    },
    /// The commanded motor torque is NaN or infinite.
    #[error("non-finite motor torque commanded at t = {t} s")]
    NonFiniteTorque {
        /// Sample time \[s\].
        t: f64,
    },
    /// The Dormand–Prince reference integrator stopped.
    #[error("integrator: {0}")]
    Integrator(#[from] IntegrateError),
    /// An encoder or noise model could not be built.
    #[error("sensor: {0}")]
    Sensor(#[from] SensorError),
}

/// A finite positive scalar, or [`PlantError::Invalid`].
pub(crate) fn positive(what: &'static str, x: f64) -> Result<f64, PlantError> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(PlantError::Invalid { what, reason: "must be finite and positive" })
    }
}

/// A finite non-negative scalar, or [`PlantError::Invalid`].
pub(crate) fn nonnegative(what: &'static str, x: f64) -> Result<f64, PlantError> {
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(PlantError::Invalid { what, reason: "must be finite and non-negative" })
    }
}

impl From<GainError> for PlantError {
    /// A rejected parameter (β, K, J, Fvm) as [`PlantError::Invalid`] naming it.
    fn from(e: GainError) -> Self {
        let (what, reason) = match e {
            GainError::NonFinite(what) => (what, "must be finite"),
            GainError::Negative(what) => (what, "must be non-negative"),
            GainError::NonPositive(what) => (what, "must be positive"),
            _ => ("robot parameters", "rejected"),
        };
        PlantError::Invalid { what, reason }
    }
}

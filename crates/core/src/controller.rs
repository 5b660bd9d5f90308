//! The controller seam: one `step` per sample, fixed-size state, no allocation, and a
//! defined, latched fault state on non-finite input (docs/equations.md §3, "Fault behaviour"; docs/architecture.md, "Code map").

use nalgebra::SVector;

use crate::jet::Jet;
use crate::state::JointState;

/// What the rig measures (or estimates) at one sample: the joint state, link and rotor
/// positions and velocities (velocities from the average filter (71)–(73) on the rig,
/// or exact), at sample time t.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement<const N: usize> {
    /// Sample time t (s).
    pub t: f64,
    /// q_l, q̇_l, q_m, q̇_m as measured.
    pub state: JointState<N>,
}

impl<const N: usize> Measurement<N> {
    /// Whether every number is finite.
    pub fn is_finite(&self) -> bool {
        self.t.is_finite() && self.state.is_finite()
    }
}

/// Why a controller stopped commanding torque. Latched until [`Controller::reset`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fault {
    /// A measurement was NaN or infinite.
    NonFiniteMeasurement,
    /// The reference was NaN or infinite.
    NonFiniteReference,
    /// The controller's own state or output became non-finite (it diverged).
    NonFiniteState,
}

/// A motor-torque controller of an N-joint flexible-joint robot.
pub trait Controller<const N: usize> {
    /// Short name (`MB`, `NAC`, `DC-BD`, `AJTF`, `ANN`).
    fn name(&self) -> &'static str;
    /// The motor torque τm for this sample, advancing the controller's state by one
    /// period. Once faulted, returns zero torque until [`Controller::reset`].
    fn step(&mut self, measurement: &Measurement<N>, reference: &Jet<SVector<f64, N>, 5>) -> SVector<f64, N>;
    /// The latched fault, if any.
    fn fault(&self) -> Option<Fault>;
    /// Back to the initial state, fault cleared.
    fn reset(&mut self);
}

/// The fault discipline every controller shares (docs/equations.md §3, "Fault behaviour").
///
/// Checks the inputs, runs `compute` on the current state, and commits the new
/// state only if it and the torque are finite (and `compute` succeeded, i.e. no
/// singular matrix was met). Otherwise the fault is latched and zero torque is
/// returned, now and on every later call until the controller is reset.
pub fn guarded_step<const N: usize, St: Copy>(
    fault: &mut Option<Fault>,
    state: &mut St,
    measurement: &Measurement<N>,
    reference: &Jet<SVector<f64, N>, 5>,
    state_is_finite: impl Fn(&St) -> bool,
    compute: impl FnOnce(&St) -> Option<(SVector<f64, N>, St)>,
) -> SVector<f64, N> {
    if fault.is_some() {
        return SVector::zeros();
    }
    if !measurement.is_finite() {
        *fault = Some(Fault::NonFiniteMeasurement);
        return SVector::zeros();
    }
    if !reference.is_finite() {
        *fault = Some(Fault::NonFiniteReference);
        return SVector::zeros();
    }
    match compute(state) {
        Some((tau, next)) if tau.iter().all(|x| x.is_finite()) && state_is_finite(&next) => {
            *state = next;
            tau
        }
        _ => {
            *fault = Some(Fault::NonFiniteState);
            SVector::zeros()
        }
    }
}

/// Whether every entry of a matrix is finite (for state checks).
pub fn all_finite<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>) -> bool {
    m.iter().all(|x| x.is_finite())
}

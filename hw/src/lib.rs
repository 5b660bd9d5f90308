//! The DAQ link between a controller and the rig.
//!
//! # Architecture
//!
//! - **no_std core.** Everything here runs without `std` and without allocation: the
//!   [`Daq`] trait and its [`Lifecycle`], [`RigCalibration`], the [`SafetyLayer`] and
//!   [`Safe`] wrapper, and the UDP frame [`protocol`]. Joint count is a const generic `N`;
//!   buffers are owned by the caller. [`SimulatedRig`] is the seam a simulated plant
//!   implements.
//! - **std side** (feature `std`, on by default): loading rig TOML files; the backends
//!   [`sim`] (in-process), [`udp`] (client of the versioned frame protocol) and, with
//!   the `quanser` feature, `quanser` (the Q8-USB through Quanser's HIL library, loaded
//!   at run time); the rig [`emulator`] (the server side of `udp`); the fixed-rate
//!   [`control_loop`] with its [`pacer`], [`realtime`] setup, timing [`histogram`]s and
//!   [`log`] writer; the `--daq` argument's grammar ([`daq_url`]); a new rig's
//!   [`bring_up`] checks; and [`testing`] fixtures.
//! - **Raw units at the trait.** A [`Daq`] speaks what the board speaks: encoder counts,
//!   limit-switch bits, the board clock in µs, and output volts.
//! - **Calibration in one place.** [`RigCalibration`] holds every conversion between raw
//!   units and the controller's SI units (link angle, motor angle at the link side,
//!   link-side torque); nothing else scales counts or volts.
//! - **Safety around every backend.** The loop owns a [`Safe`]`<D>`, never a bare
//!   backend: every sample is checked (limit switches, software joint limits, finiteness,
//!   watchdog) and every command is checked and clipped; a trip zeroes the output and
//!   latches until an explicit reset that succeeds only once its cause is gone.
//! - **Errors are small and `Copy`.** Every hardware call returns `Result<_, DaqError>`;
//!   [`DaqError::kind`] gives the category.
#![no_std]

#[cfg(any(test, feature = "std"))]
extern crate std;

#[cfg(feature = "std")]
pub mod bring_up;
mod calibration;
#[cfg(feature = "std")]
mod calibration_toml;
#[cfg(feature = "std")]
pub mod control_loop;
mod daq;
#[cfg(feature = "std")]
pub mod daq_url;
#[cfg(feature = "std")]
pub mod emulator;
#[cfg(feature = "std")]
pub mod histogram;
mod lifecycle;
#[cfg(feature = "std")]
pub mod log;
#[cfg(feature = "std")]
pub mod pacer;
pub mod protocol;
#[cfg(feature = "quanser")]
pub mod quanser;
#[cfg(feature = "std")]
pub mod realtime;
mod rig;
mod safe;
mod safety;
mod sequence;
#[cfg(feature = "std")]
pub mod sim;
#[cfg(feature = "std")]
pub mod testing;
#[cfg(feature = "std")]
pub mod udp;
mod validate;

pub use calibration::{RigCalibration, RigParams, QUADRATURE_FACTORS};
#[cfg(feature = "std")]
pub use calibration_toml::{RigFileError, QUANSER_2DOF_TOML};
pub use daq::{Daq, DaqError, ErrorKind, LimitSwitches, RawCommand, RawSample};
pub use lifecycle::{Lifecycle, LifecycleState, Transition};
pub use rig::SimulatedRig;
pub use safe::Safe;
pub use safety::{SafetyConfig, SafetyLayer, TripReason};
pub use sequence::{SequenceClass, SequenceStats, SequenceTracker};
pub use validate::{InvalidValue, Reason};

//! The `Daq` trait: one sample in, one command out, per cycle, in raw units.
//!
//! Raw means what the board sees: encoder counts, limit-switch bits, the board's
//! microsecond clock, and analog-output volts. Converting to radians and newton-metres
//! is [`RigCalibration`](crate::RigCalibration)'s job, and nothing else's.

use core::fmt;

use crate::lifecycle::{LifecycleState, Transition};

bitflags::bitflags! {
    /// The two limit switches of one joint, as a bit set: `bits()` as carried on the
    /// wire (bit 0 negative, bit 1 positive), `from_bits` refuses any other bit.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
    pub struct LimitSwitches: u8 {
        /// The switch at the negative end of travel.
        const NEGATIVE = 0b01;
        /// The switch at the positive end of travel.
        const POSITIVE = 0b10;
        /// Both switches (a wiring fault if ever seen).
        const BOTH = 0b11;
    }
}

impl LimitSwitches {
    /// Neither switch pressed.
    pub const NONE: Self = Self::empty();

    /// Whether the negative-end switch is pressed.
    pub const fn negative(self) -> bool {
        self.contains(Self::NEGATIVE)
    }

    /// Whether the positive-end switch is pressed.
    pub const fn positive(self) -> bool {
        self.contains(Self::POSITIVE)
    }

    /// Whether either switch is pressed.
    pub const fn any(self) -> bool {
        !self.is_empty()
    }
}

/// One sample from the board, in raw units.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RawSample<const N: usize> {
    /// Link-side encoder counts (quadrature-decoded), per joint.
    pub link_counts: [i32; N],
    /// Motor-side encoder counts (quadrature-decoded), per joint.
    pub motor_counts: [i32; N],
    /// Limit switches, per joint.
    pub limits: [LimitSwitches; N],
    /// The board's clock when the sample was latched, in microseconds.
    pub timestamp_us: u64,
}

impl<const N: usize> Default for RawSample<N> {
    fn default() -> Self {
        Self {
            link_counts: [0; N],
            motor_counts: [0; N],
            limits: [LimitSwitches::NONE; N],
            timestamp_us: 0,
        }
    }
}

/// One command to the board, in raw units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RawCommand<const N: usize> {
    /// Analog-output voltage per joint, in volts, as the DAC emits it. With a current
    /// amplifier (the rig's Quanser AMPAQ) this voltage is a current set-point: the
    /// motor current is `gain × volts` amperes; the gain lives in the calibration.
    pub volts: [f32; N],
}

impl<const N: usize> RawCommand<N> {
    /// All outputs at zero: the command every safe stop sends.
    pub const ZERO: Self = Self { volts: [0.0; N] };
}

/// What a [`DaqError`] is about, for callers that only branch on the category.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// The link to the board: lost or timed out.
    Link,
    /// Data arrived but was unusable.
    Data,
    /// The call is not allowed in the backend's lifecycle state.
    State,
    /// The board or amplifier reported a fault.
    Hardware,
    /// The safety layer is tripped and output is held at zero.
    Safety,
}

/// Why a [`Daq`] call failed. Small and `Copy`, so the real-time loop can pass it on freely.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DaqError {
    /// The link to the board is gone (device unplugged, socket closed, peer shut down).
    LinkLost,
    /// The board did not answer within the backend's deadline.
    Timeout,
    /// A frame arrived but failed validation (length, magic, version, CRC, field values).
    CorruptFrame,
    /// The requested lifecycle transition is illegal from the current state.
    InvalidTransition {
        /// The state the backend was in.
        from: LifecycleState,
        /// The transition that was refused.
        transition: Transition,
    },
    /// A read needs `Inactive` or `Active`.
    NotConfigured {
        /// The state the backend was in.
        state: LifecycleState,
    },
    /// A write needs `Active`.
    NotActive {
        /// The state the backend was in.
        state: LifecycleState,
    },
    /// The board or amplifier reported a fault, with its backend-specific code.
    HardwareFault {
        /// The vendor or backend fault code.
        code: u32,
    },
    /// The safety layer is tripped; zero was commanded instead. See
    /// [`Safe::trip`](crate::Safe::trip) for the reason.
    SafetyTrip,
}

impl DaqError {
    /// The category of this error.
    pub const fn kind(&self) -> ErrorKind {
        match self {
            Self::LinkLost | Self::Timeout => ErrorKind::Link,
            Self::CorruptFrame => ErrorKind::Data,
            Self::InvalidTransition { .. }
            | Self::NotConfigured { .. }
            | Self::NotActive { .. } => ErrorKind::State,
            Self::HardwareFault { .. } => ErrorKind::Hardware,
            Self::SafetyTrip => ErrorKind::Safety,
        }
    }
}

impl fmt::Display for DaqError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::LinkLost => f.write_str("link to the board lost"),
            Self::Timeout => f.write_str("board did not answer in time"),
            Self::CorruptFrame => f.write_str("corrupt frame from the board"),
            Self::InvalidTransition { from, transition } => {
                write!(f, "cannot {transition} from the {from} state")
            }
            Self::NotConfigured { state } => {
                write!(f, "cannot read while {state} (configure first)")
            }
            Self::NotActive { state } => write!(f, "cannot write while {state} (activate first)"),
            Self::HardwareFault { code } => write!(f, "hardware fault, code {code:#x}"),
            Self::SafetyTrip => f.write_str("safety layer tripped; output held at zero"),
        }
    }
}

impl core::error::Error for DaqError {}

/// A data-acquisition backend for an `N`-joint rig, in raw units.
///
/// One control cycle is [`read`](Daq::read) then [`write`](Daq::write). Backends embed a
/// [`Lifecycle`](crate::Lifecycle) and so share its rules: reads need `Inactive` or
/// `Active`, writes need `Active`, illegal transitions are refused.
///
/// Contract for implementors: `deactivate` and `shutdown` leave every output at zero
/// volts; no method panics or allocates on the real-time path.
pub trait Daq<const N: usize> {
    /// The current lifecycle state.
    fn state(&self) -> LifecycleState;

    /// `Unconfigured → Inactive`: open the link and start sampling.
    fn configure(&mut self) -> Result<(), DaqError>;

    /// `Inactive → Active`: enable the outputs.
    fn activate(&mut self) -> Result<(), DaqError>;

    /// `Active → Inactive`: zero and disable the outputs; reads continue.
    fn deactivate(&mut self) -> Result<(), DaqError>;

    /// Any state but `Finalized` → `Finalized`: zero the outputs and close the link.
    fn shutdown(&mut self) -> Result<(), DaqError>;

    /// The latest sample. Needs `Inactive` or `Active`.
    fn read(&mut self) -> Result<RawSample<N>, DaqError>;

    /// Send one command. Needs `Active`.
    fn write(&mut self, command: &RawCommand<N>) -> Result<(), DaqError>;

    /// Whether [`read`](Daq::read) blocks until the board's clock latches the next
    /// sample, so that the backend itself paces a fixed-rate loop (which then must not
    /// also sleep). `false` by default: the loop keeps time.
    fn paces_loop(&self) -> bool {
        false
    }

    /// Whether [`RawSample::limits`] come from real switches. `false` for a backend
    /// that reports none pressed because it does not read them (the `quanser` backend
    /// without digital inputs for the switches): bring-up then refuses to drive a
    /// joint towards a switch nobody watches. `true` by default.
    fn reads_limit_switches(&self) -> bool {
        true
    }

    /// What the last failure was, in the backend's own words, when its [`DaqError`]
    /// (small and `Copy`, a bare code) does not say it: e.g. the `quanser` backend's
    /// HIL error with Quanser's text. `None` by default.
    fn fault_detail(&self) -> Option<&dyn fmt::Display> {
        None
    }
}

/// A borrowed backend is a backend, so a loop can wrap `&mut D` and hand `D` back after.
impl<D: Daq<N> + ?Sized, const N: usize> Daq<N> for &mut D {
    fn state(&self) -> LifecycleState {
        (**self).state()
    }
    fn configure(&mut self) -> Result<(), DaqError> {
        (**self).configure()
    }
    fn activate(&mut self) -> Result<(), DaqError> {
        (**self).activate()
    }
    fn deactivate(&mut self) -> Result<(), DaqError> {
        (**self).deactivate()
    }
    fn shutdown(&mut self) -> Result<(), DaqError> {
        (**self).shutdown()
    }
    fn read(&mut self) -> Result<RawSample<N>, DaqError> {
        (**self).read()
    }
    fn write(&mut self, command: &RawCommand<N>) -> Result<(), DaqError> {
        (**self).write(command)
    }
    fn paces_loop(&self) -> bool {
        (**self).paces_loop()
    }
    fn reads_limit_switches(&self) -> bool {
        (**self).reads_limit_switches()
    }
    fn fault_detail(&self) -> Option<&dyn fmt::Display> {
        (**self).fault_detail()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limit_switch_bits() {
        assert_eq!(LimitSwitches::from_bits(0b100), None);
        let both = LimitSwitches::from_bits(3).unwrap();
        assert!(both.positive() && both.negative() && both.any());
        assert!(!LimitSwitches::NONE.any());
        assert!(LimitSwitches::POSITIVE.positive() && !LimitSwitches::POSITIVE.negative());
    }

    #[test]
    fn error_kinds_and_messages() {
        use std::string::ToString;
        let e = DaqError::NotActive {
            state: LifecycleState::Inactive,
        };
        assert_eq!(e.kind(), ErrorKind::State);
        assert_eq!(
            e.to_string(),
            "cannot write while inactive (activate first)"
        );
        assert_eq!(DaqError::Timeout.kind(), ErrorKind::Link);
        assert_eq!(
            DaqError::HardwareFault { code: 7 }.kind(),
            ErrorKind::Hardware
        );
        assert_eq!(DaqError::SafetyTrip.kind(), ErrorKind::Safety);
    }
}

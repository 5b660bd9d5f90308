//! The Quanser error codes this crate meets, with their values in Quanser's
//! `quanser_errors.h` (the `tag_error` enum: values are positions in a list Quanser
//! only ever appends to, so they are stable across releases). HIL functions return
//! the *negated* code.
//!
//! Values checked against `quanser_errors.h` and the enum generated from it in
//! Quanser-interface bindings in public repositories; the comments summarise
//! Quanser's description of each.
//!
//! Shared by the `quanser` backend and the simulated HIL library (`fjr-sim-hil`), so
//! both speak the same numbers.

/// A value is outside the valid range.
pub const QERR_OUT_OF_RANGE: i32 = 3;
/// One of the arguments is invalid.
pub const QERR_INVALID_ARGUMENT: i32 = 4;
/// The string buffer is too small for the result.
pub const QERR_STRING_TOO_SMALL: i32 = 17;
/// The operation is not valid in the object's current state.
pub const QERR_INVALID_STATE: i32 = 63;
/// The card handle is invalid (for instance, the card was closed).
pub const QERR_INVALID_CARD_HANDLE: i32 = 88;
/// The card argument (the out-pointer of `hil_open`) is NULL.
pub const QERR_CARD_ARGUMENT_IS_NULL: i32 = 92;
/// The task argument is NULL.
pub const QERR_TASK_ARGUMENT_IS_NULL: i32 = 104;
/// The task handle is invalid (for instance, the task was deleted).
pub const QERR_INVALID_TASK_HANDLE: i32 = 105;
/// The board could not be found.
pub const QERR_BOARD_NOT_FOUND: i32 = 108;
/// A reader task's buffer overflowed: samples were not read fast enough. In the
/// default error-on-overflow mode the next `hil_task_read_*` returns it and the task
/// must be stopped (`hil.h`, `hil_task_set_buffer_overflow_mode`).
pub const QERR_BUFFER_OVERFLOW: i32 = 111;
/// An encoder input channel is not valid for the card.
pub const QERR_INVALID_ENCODER_INPUT_CHANNEL: i32 = 124;
/// A digital input channel is not valid for the card.
pub const QERR_INVALID_DIGITAL_INPUT_CHANNEL: i32 = 127;
/// An analog output channel is not valid for the card.
pub const QERR_INVALID_ANALOG_OUTPUT_CHANNEL: i32 = 133;
/// A digital output channel is not valid for the card.
pub const QERR_INVALID_DIGITAL_OUTPUT_CHANNEL: i32 = 139;
/// The clock is not supported by the card.
pub const QERR_CLOCK_NOT_SUPPORTED: i32 = 144;
/// The hardware clock is already in use by another task.
pub const QERR_HARDWARE_CLOCK_IN_USE: i32 = 145;
/// The clock frequency is not positive.
pub const QERR_CLOCK_FREQUENCY_NOT_POSITIVE: i32 = 149;
/// The clock frequency is too high for the card.
pub const QERR_CLOCK_FREQUENCY_TOO_HIGH: i32 = 150;
/// More samples were asked for than the task's buffer holds.
pub const QERR_TOO_MANY_SAMPLES_FOR_BUFFER: i32 = 159;
/// No error message was found for the code.
pub const QERR_ERROR_MESSAGE_NOT_FOUND: i32 = 172;
/// The card type is not recognised.
pub const QERR_UNRECOGNIZED_BOARD_TYPE: i32 = 179;
/// The number of samples in a task buffer is invalid.
pub const QERR_INVALID_NUMBER_OF_SAMPLES_IN_BUFFER: i32 = 320;
/// The analog output range is not supported.
pub const QERR_INVALID_ANALOG_OUTPUT_RANGE: i32 = 398;
/// A buffer argument is NULL.
pub const QERR_BUFFER_IS_NULL: i32 = 429;
/// A card-specific option is not recognised.
pub const QERR_CARD_SPECIFIC_OPTION_NOT_RECOGNIZED: i32 = 573;
/// The value of a card-specific option is not recognised.
pub const QERR_CARD_SPECIFIC_OPTION_VALUE_NOT_RECOGNIZED: i32 = 574;
/// `hil_watchdog_clear` is not supported by the card. QUARC's generated HIL
/// Initialize code calls `hil_watchdog_clear` right after `hil_open` and ignores
/// exactly this error.
pub const QERR_HIL_WATCHDOG_CLEAR: i32 = 599;
/// A digital state is not one of low, high, tristate, no change.
pub const QERR_HIL_INVALID_DIGITAL_STATE: i32 = 600;
/// The board only supports resetting analog outputs to 0 V on watchdog expiry.
pub const QERR_ANALOG_EXPIRATION_STATE_NOT_ZERO: i32 = 601;
/// The board only supports tristating digital outputs on watchdog expiry.
pub const QERR_DIGITAL_EXPIRATION_STATE_NOT_TRISTATE: i32 = 602;
/// Some analog or digital output expiration states are not configured: the
/// Q8-series requires every analog and digital output channel to be configured to be
/// reset on watchdog expiry, not just some of them.
pub const QERR_Q8_SERIES_EXPIRATIONS_NOT_CONFIGURED: i32 = 614;

/// The name of a code this module knows (`QERR_…`), for messages when Quanser's own
/// text is unavailable.
pub fn name(code: i32) -> Option<&'static str> {
    Some(match code.unsigned_abs() as i32 {
        QERR_OUT_OF_RANGE => "QERR_OUT_OF_RANGE",
        QERR_INVALID_ARGUMENT => "QERR_INVALID_ARGUMENT",
        QERR_STRING_TOO_SMALL => "QERR_STRING_TOO_SMALL",
        QERR_INVALID_STATE => "QERR_INVALID_STATE",
        QERR_INVALID_CARD_HANDLE => "QERR_INVALID_CARD_HANDLE",
        QERR_CARD_ARGUMENT_IS_NULL => "QERR_CARD_ARGUMENT_IS_NULL",
        QERR_TASK_ARGUMENT_IS_NULL => "QERR_TASK_ARGUMENT_IS_NULL",
        QERR_INVALID_TASK_HANDLE => "QERR_INVALID_TASK_HANDLE",
        QERR_BOARD_NOT_FOUND => "QERR_BOARD_NOT_FOUND",
        QERR_BUFFER_OVERFLOW => "QERR_BUFFER_OVERFLOW",
        QERR_INVALID_ENCODER_INPUT_CHANNEL => "QERR_INVALID_ENCODER_INPUT_CHANNEL",
        QERR_INVALID_DIGITAL_INPUT_CHANNEL => "QERR_INVALID_DIGITAL_INPUT_CHANNEL",
        QERR_INVALID_ANALOG_OUTPUT_CHANNEL => "QERR_INVALID_ANALOG_OUTPUT_CHANNEL",
        QERR_INVALID_DIGITAL_OUTPUT_CHANNEL => "QERR_INVALID_DIGITAL_OUTPUT_CHANNEL",
        QERR_CLOCK_NOT_SUPPORTED => "QERR_CLOCK_NOT_SUPPORTED",
        QERR_HARDWARE_CLOCK_IN_USE => "QERR_HARDWARE_CLOCK_IN_USE",
        QERR_CLOCK_FREQUENCY_NOT_POSITIVE => "QERR_CLOCK_FREQUENCY_NOT_POSITIVE",
        QERR_CLOCK_FREQUENCY_TOO_HIGH => "QERR_CLOCK_FREQUENCY_TOO_HIGH",
        QERR_TOO_MANY_SAMPLES_FOR_BUFFER => "QERR_TOO_MANY_SAMPLES_FOR_BUFFER",
        QERR_ERROR_MESSAGE_NOT_FOUND => "QERR_ERROR_MESSAGE_NOT_FOUND",
        QERR_UNRECOGNIZED_BOARD_TYPE => "QERR_UNRECOGNIZED_BOARD_TYPE",
        QERR_INVALID_NUMBER_OF_SAMPLES_IN_BUFFER => "QERR_INVALID_NUMBER_OF_SAMPLES_IN_BUFFER",
        QERR_INVALID_ANALOG_OUTPUT_RANGE => "QERR_INVALID_ANALOG_OUTPUT_RANGE",
        QERR_BUFFER_IS_NULL => "QERR_BUFFER_IS_NULL",
        QERR_CARD_SPECIFIC_OPTION_NOT_RECOGNIZED => "QERR_CARD_SPECIFIC_OPTION_NOT_RECOGNIZED",
        QERR_CARD_SPECIFIC_OPTION_VALUE_NOT_RECOGNIZED => "QERR_CARD_SPECIFIC_OPTION_VALUE_NOT_RECOGNIZED",
        QERR_HIL_WATCHDOG_CLEAR => "QERR_HIL_WATCHDOG_CLEAR",
        QERR_HIL_INVALID_DIGITAL_STATE => "QERR_HIL_INVALID_DIGITAL_STATE",
        QERR_ANALOG_EXPIRATION_STATE_NOT_ZERO => "QERR_ANALOG_EXPIRATION_STATE_NOT_ZERO",
        QERR_DIGITAL_EXPIRATION_STATE_NOT_TRISTATE => "QERR_DIGITAL_EXPIRATION_STATE_NOT_TRISTATE",
        QERR_Q8_SERIES_EXPIRATIONS_NOT_CONFIGURED => "QERR_Q8_SERIES_EXPIRATIONS_NOT_CONFIGURED",
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn names_negated_and_plain_codes() {
        assert_eq!(super::name(-111), Some("QERR_BUFFER_OVERFLOW"));
        assert_eq!(super::name(614), Some("QERR_Q8_SERIES_EXPIRATIONS_NOT_CONFIGURED"));
        assert_eq!(super::name(-12345), None);
    }
}

//! The simulated libraries' text for Quanser's error codes, for their
//! `msg_get_error_messageA` ([`crate::message_export`]), tagged with which library
//! answered (`crate::LIBRARY`), so a test can tell the HIL library's text from the
//! separate runtime library's. Shared (by `#[path]`) with `fjr-sim-quanser-runtime`.

use fjr_hw::quanser::errors::{
    QERR_BUFFER_OVERFLOW, QERR_CLOCK_FREQUENCY_TOO_HIGH, QERR_INVALID_STATE, QERR_Q8_SERIES_EXPIRATIONS_NOT_CONFIGURED,
};

/// This library's text for `code` (positive), e.g. `… (simulated Q8-USB)`.
pub fn message(code: i32) -> Option<String> {
    let text = match code {
        QERR_INVALID_STATE => {
            "not valid in the current state: after a watchdog expiry the board refuses access until \
             hil_watchdog_clear (or, in strict mode, a call order Quanser documents as invalid)"
        }
        QERR_BUFFER_OVERFLOW => "the task's buffer overflowed: samples were not read fast enough; stop the task",
        QERR_Q8_SERIES_EXPIRATIONS_NOT_CONFIGURED => {
            "the Q8-series needs an expiration state on every analog and digital output before the watchdog starts"
        }
        QERR_CLOCK_FREQUENCY_TOO_HIGH => "the clock frequency is too high (above 1 kHz the Q8-USB needs update_rate=fast)",
        _ => return fjr_hw::quanser::errors::name(code).map(|n| format!("{n} ({})", crate::LIBRARY)),
    };
    Some(format!("{text} ({})", crate::LIBRARY))
}

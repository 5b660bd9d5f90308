//! A simulated `libquanser_runtime`: only `msg_get_error_messageA`, the function the
//! quanser backend takes from Quanser's runtime library, with the simulated board's
//! texts tagged "simulated quanser_runtime" (the HIL library's own say "simulated
//! Q8-USB"), so a test sees which library answered. With `fjr-sim-hil-split` it makes
//! the layout Quanser ships: HIL functions in one library, the error text in another.

#[path = "../../src/message_export.rs"]
mod message_export;
#[path = "../../src/messages.rs"]
mod messages;

/// Which simulated library answers `msg_get_error_messageA` (in its texts).
const LIBRARY: &str = "simulated quanser_runtime";

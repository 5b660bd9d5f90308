//! The simulated HIL library of `fjr-sim-hil`, the same sources, without
//! `msg_get_error_messageA`: laid out as Quanser ships its libraries, the HIL functions
//! in one (`libhil`) and the error text in another (`libquanser_runtime`, here
//! `fjr-sim-quanser-runtime`). The quanser backend then finds the text in the runtime
//! library next to the HIL library (`hw/tests/quanser/` tests both layouts, and a
//! split one with no runtime library).

#[path = "../../src/board.rs"]
pub mod board;
#[path = "../../src/exports.rs"]
mod exports;

pub use board::SimStatus;

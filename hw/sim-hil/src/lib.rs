//! A simulated Quanser HIL library: the C functions of Quanser's `hil.h` that the
//! `quanser` backend uses, with the documented semantics of a Q8-USB, and the
//! simulated rig behind them. Built as a `cdylib`, it stands in for `libhil`:
//!
//! ```sh
//! cargo build -p fjr-sim-hil
//! FJR_HIL_LIBRARY=target/debug/libfjr_sim_hil.so \
//!     cargo run --features quanser -- run --daq quanser://q8_usb/0 --controller MB --duration 3 --log run.csv
//! ```
//!
//! What it models ([`board`] has the rules and where each comes from):
//!
//! - **A Q8-USB** per `(card type, id)` (`q8_usb` only): 8 encoders, 8 analog outputs
//!   (±10 V, ranges settable), 8 digital outputs. The board outlives `hil_close`, as
//!   hardware does: a watchdog left running by a run that died keeps running, and
//!   expires.
//! - **The encoder-reader task** on `HARDWARE_CLOCK_0`: sample *k* is latched at
//!   *t₀ + k/f* on the host's monotonic clock into a buffer of the requested size; a
//!   read blocks until its samples are latched and returns the oldest unread ones
//!   (so a loop running behind reads old samples); a full buffer is
//!   `QERR_BUFFER_OVERFLOW` at the next read (the default error-on-overflow mode); a
//!   stopped task reads 0 samples. Above 1 kHz the board needs `update_rate=fast`.
//! - **The watchdog**: `hil_watchdog_start` needs every analog and digital output's
//!   expiration state (0 V, tristate); on expiry the outputs go to those states and
//!   the board refuses writes until `hil_watchdog_clear`; `hil_watchdog_reload`
//!   returns 0 once it has expired.
//! - **Quanser's error codes** (`fjr_hw::quanser::errors`), negated, and an
//!   `msg_get_error_messageA` with this library's own text for them (tagged
//!   "simulated Q8-USB"). Quanser ships that function in a separate
//!   `quanser_runtime` library: `fjr-sim-hil-split` (`hw/sim-hil/split`) is this
//!   library without it and `fjr-sim-quanser-runtime` (`hw/sim-hil/runtime`) a
//!   `libquanser_runtime` with it (tagged "simulated quanser_runtime"), so that the
//!   backend's lookup of the text in the runtime library next to the HIL library is
//!   tested too.
//! - **The rig**: `fjr-hw`'s two-mass flexible-joint rig (`testing::TwoMassRig`) with
//!   the shipped 2-DOF calibration, wired as `QuanserConfig::new` expects — link *j*
//!   on encoder *j*, motor *j* on encoder 2 + *j*, amplifier *j* on analog output *j*.
//!   It is stepped on the task's clock with the analog outputs held between writes.
//!   Its limit switches (at ±1.2 rad) are on the digital inputs, latched with the
//!   encoders by a `hil_task_create_reader` task: joint *j*'s negative end on input
//!   2*j*, its positive end on 2*j* + 1, 1 = pressed (`QuanserConfig`'s
//!   `LimitInputs::consecutive`). The board does not act on them, as a Q8-USB does not.
//! - **Strict mode** (the default; `FJR_SIM_HIL_STRICT=0` when a board is first
//!   opened turns it off): call orders Quanser documents as invalid fail instead of
//!   being tolerated as a card might.
//!
//! - **A stall** for tests of a whole program (`FJR_SIM_HIL_STALL=CALLS:MS` when a
//!   board is first opened): its `CALLS`-th `hil_write_analog` blocks for `MS` ms, as
//!   a stalled USB transfer or a descheduled host would.
//!
//! Plus a control API of its own for tests (`fjr_sim_hil_*`, and its safe wrapper
//! [`control`]): the board's state, stopping its tasks, a crash of the process that
//! held it, a cut wire on a digital input.

pub mod board;
pub mod control;
mod exports;
mod message_export;
mod messages;

/// Which simulated library answers `msg_get_error_messageA` (in its texts).
const LIBRARY: &str = "simulated Q8-USB";

pub use board::SimStatus;

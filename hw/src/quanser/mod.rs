//! The `quanser` backend: the Q8-USB through Quanser's HIL C library, loaded at run
//! time (so this builds, and CI runs, without it), in the vendor's hardware-timed style.
//!
//! The call sequence follows Quanser's documentation (`hil.h`), Quanser's C examples
//! (`quanser_sdk_examples`: `position_control_example.c`) and the HIL Initialize code
//! QUARC generates; each rule below says where it comes from.
//!
//! - `configure` loads the library ([`QuanserConfig::library`], else `$FJR_HIL_LIBRARY`,
//!   else [`DEFAULT_LIBRARY`] by bare name and in Quanser's install directories:
//!   [`library_candidates`]), opens the board, then, in QUARC's HIL Initialize order:
//!   - sets the Q8-USB's update rate ([`QuanserConfig::card_options`]): a loop above
//!     1 kHz needs `update_rate=fast`;
//!   - clears the watchdog, ignoring `QERR_HIL_WATCHDOG_CLEAR` (QUARC does exactly
//!     this right after `hil_open`): a watchdog left expired by a crashed run would
//!     otherwise refuse the first write;
//!   - sets the range of the analog outputs in use (`hil_set_analog_output_ranges`,
//!     ±10 V by default), zeroes the encoder counts and writes 0 V;
//!   - gives *every* analog output (0 V) and *every* digital output (tristate) of the
//!     board a watchdog expiration state: `hil.h` says the Q8-series resets analog
//!     outputs to 0 V only together with digital outputs going tristate, and
//!     `quanser_errors.h` has `QERR_Q8_SERIES_EXPIRATIONS_NOT_CONFIGURED` for a
//!     board where only some are configured;
//!   - creates an encoder-reader task whose buffer holds 0.1 s of samples (Quanser's
//!     example: `samples_in_buffer = 0.1 * frequency`) and starts it on the board's
//!     hardware clock.
//! - `read` blocks in `hil_task_read_encoder` until the board latches the next sample:
//!   the board's clock paces the loop ([`Daq::paces_loop`] is `true`); board time is
//!   the sample count × period. It returns the number of samples read: 0 means the
//!   task has stopped (Quanser's loop is `while (samples_read > 0)`), and is an error
//!   here ([`QuanserError::TaskStopped`]), never a new sample; `QERR_BUFFER_OVERFLOW`
//!   (the loop fell more than the buffer behind) is [`QuanserError::BufferOverflow`].
//!   While active, `read` then reloads the watchdog — at the top of the loop, right
//!   after reading, as `hil.h` says (`hil_watchdog_reload`: "typically called ... at
//!   the top of the control loop") — and a 0 from it (it had expired) is
//!   [`QuanserError::WatchdogExpired`].
//! - `activate` starts the watchdog; `write` writes the analog outputs; a refused
//!   write on an expired watchdog (`hil.h`: expiry "prevents further access to the
//!   hardware" until `hil_watchdog_clear`) is also reported as the watchdog.
//! - `deactivate` stops and clears the watchdog first, then writes 0 V, trying every
//!   step whatever fails before (after an expiry the write would be refused until the
//!   clear); `shutdown` (and dropping) also stops and deletes the task and closes.
//!
//! Errors are [`DaqError::HardwareFault`] with `code` the HIL error's magnitude, or one
//! of this module's codes; [`QuanserDaq::last_error`] (and [`Daq::fault_detail`]) says
//! what happened in words, with Quanser's own text (`msg_get_error_messageA`, from the HIL
//! library or else from Quanser's runtime library beside it, [`RUNTIME_LIBRARY`]); without
//! either, the code's name and number, and a note saying where the text was looked for.
//!
//! Limit switches are read from digital inputs when [`QuanserConfig::limit_inputs`]
//! names them: the reader task is then `hil_task_create_reader` of the encoders and
//! those lines, read with `hil_task_read`, so switches and encoders are latched on the
//! same clock tick (QUARC's HIL Read Timebase block does the same). Without them the
//! board cannot see the switches (samples report none pressed and
//! [`Daq::reads_limit_switches`] is `false`), and bring-up refuses to drive a joint
//! onto them. A Q8-USB does not act on its inputs: cutting the output on a pressed
//! switch is the host's (the safety layer's) job, or the amplifier's if the switches
//! are wired to it as well.

pub mod abi;
pub mod errors;
mod ffi;

use std::ffi::CString;
use std::fmt;
use std::path::{Path, PathBuf};
use std::string::{String, ToString};
use std::time::Duration;
use std::vec::Vec;

use crate::daq::{Daq, DaqError, LimitSwitches, RawCommand, RawSample};
use crate::lifecycle::{Lifecycle, LifecycleState, Transition};
use abi::{DIGITAL_STATE_TRISTATE, HARDWARE_CLOCK_0, INFINITE_SAMPLES, Q8_USB_NORMAL_MAX_HZ, UPDATE_RATE_FAST, UPDATE_RATE_NORMAL};
use errors::{QERR_BUFFER_OVERFLOW, QERR_HIL_WATCHDOG_CLEAR};
use ffi::{Card, Hil, Task};

/// The HIL library's file name on this OS.
#[cfg(target_os = "windows")]
pub const DEFAULT_LIBRARY: &str = "hil.dll";
/// The HIL library's file name on this OS.
#[cfg(target_os = "macos")]
pub const DEFAULT_LIBRARY: &str = "libhil.dylib";
/// The HIL library's file name on this OS.
#[cfg(not(any(target_os = "windows", target_os = "macos")))]
pub const DEFAULT_LIBRARY: &str = "libhil.so";

/// The file name of Quanser's runtime library (`msg_get_error_messageA`) on this OS.
#[cfg(target_os = "windows")]
pub const RUNTIME_LIBRARY: &str = "quanser_runtime.dll";
/// The file name of Quanser's runtime library (`msg_get_error_messageA`) on this OS.
#[cfg(target_os = "macos")]
pub const RUNTIME_LIBRARY: &str = "libquanser_runtime.dylib";
/// The file name of Quanser's runtime library (`msg_get_error_messageA`) on this OS.
#[cfg(not(any(target_os = "windows", target_os = "macos")))]
pub const RUNTIME_LIBRARY: &str = "libquanser_runtime.so";

/// The environment variable that overrides the library's path.
pub const LIBRARY_ENV: &str = "FJR_HIL_LIBRARY";

/// Most encoder channels one reader task reads (the Q8-USB has 8).
pub const MAX_ENCODERS: usize = abi::Q8_USB_ENCODERS as usize;

/// [`DaqError::HardwareFault`] code: the HIL library could not be loaded.
pub const CODE_LIBRARY_MISSING: u32 = 0x1000_0001;
/// Code: a function is missing from the library.
pub const CODE_SYMBOL_MISSING: u32 = 0x1000_0002;
/// Code: the board's watchdog had expired (the board cut the outputs).
pub const CODE_WATCHDOG_EXPIRED: u32 = 0x1000_0003;
/// Code: the configuration cannot be used (see the message).
pub const CODE_BAD_CONFIG: u32 = 0x1000_0004;
/// Code: the encoder-reader task has stopped (a read returned no sample).
pub const CODE_TASK_STOPPED: u32 = 0x1000_0005;

/// Where the HIL library is looked for, in order, when `explicit` (the configured
/// path, else `$FJR_HIL_LIBRARY`) is `None`: [`DEFAULT_LIBRARY`] by bare name (the
/// OS's search path), then in Quanser's install directories — `/usr/lib`,
/// `/opt/quanser/lib`, `/opt/quanser/hil_sdk/lib` on Linux and macOS,
/// `%CommonProgramFiles%\Quanser\bin` on Windows. An explicit path is the only
/// candidate.
pub fn library_candidates(explicit: Option<&Path>) -> Vec<PathBuf> {
    if let Some(path) = explicit {
        return std::vec![path.to_path_buf()];
    }
    let mut candidates = std::vec![PathBuf::from(DEFAULT_LIBRARY)];
    #[cfg(target_os = "windows")]
    if let Some(common) = std::env::var_os("CommonProgramFiles") {
        candidates.push(Path::new(&common).join("Quanser").join("bin").join(DEFAULT_LIBRARY));
    }
    #[cfg(not(target_os = "windows"))]
    for dir in ["/usr/lib", "/opt/quanser/lib", "/opt/quanser/hil_sdk/lib"] {
        candidates.push(Path::new(dir).join(DEFAULT_LIBRARY));
    }
    candidates
}

/// Board, channels and timing of a [`QuanserDaq`].
#[derive(Clone, Debug, PartialEq)]
pub struct QuanserConfig<const N: usize> {
    /// HIL card type, e.g. `q8_usb`.
    pub card_type: String,
    /// Board identifier, e.g. `0`.
    pub card_id: String,
    /// Encoder channel of each link.
    pub link_encoders: [u32; N],
    /// Encoder channel of each motor.
    pub motor_encoders: [u32; N],
    /// Analog-output channel of each joint's amplifier.
    pub analog_outputs: [u32; N],
    /// Range set on the analog outputs in use, volts (min, max).
    pub analog_range: (f64, f64),
    /// Analog outputs of the board: every one gets a 0 V watchdog expiration state.
    pub board_analog_outputs: u32,
    /// Digital outputs of the board: every one gets a tristate expiration state.
    pub board_digital_outputs: u32,
    /// Sampling rate of the board's clock, Hz.
    pub frequency_hz: f64,
    /// How much the reader task buffers: a loop that falls this far behind gets
    /// `QERR_BUFFER_OVERFLOW`.
    pub buffer: Duration,
    /// The board's watchdog: outputs are cut if not reloaded within this.
    pub watchdog_timeout: Duration,
    /// The library to load; `None`: `$FJR_HIL_LIBRARY`, else [`library_candidates`].
    pub library: Option<PathBuf>,
    /// The digital inputs of the limit switches; `None`: not read.
    pub limit_inputs: Option<LimitInputs<N>>,
    /// Digital inputs of the board.
    pub board_digital_inputs: u32,
}

/// Where a rig's limit switches enter the board.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LimitInputs<const N: usize> {
    /// Per joint, the digital input of its negative-end switch, then of its
    /// positive-end switch.
    pub lines: [[u32; 2]; N],
    /// A pressed switch reads 0 (normally-closed switches on pulled-up inputs: a
    /// broken wire then reads as pressed); else it reads 1.
    pub active_low: bool,
}

impl<const N: usize> LimitInputs<N> {
    /// Joint *j*'s negative switch on input 2*j*, its positive one on 2*j* + 1,
    /// active high (the simulated HIL library's wiring).
    pub fn consecutive() -> Self {
        Self {
            lines: core::array::from_fn(|j| [2 * j as u32, 2 * j as u32 + 1]),
            active_low: false,
        }
    }

    /// Parses `NEG0,POS0,NEG1,POS1,…` (one pair per joint), with an optional
    /// `:active-low` or `:active-high` suffix (default active high).
    pub fn parse(text: &str) -> Result<Self, String> {
        let (lines, polarity) = text.split_once(':').unwrap_or((text, "active-high"));
        let active_low = match polarity {
            "active-low" => true,
            "active-high" => false,
            other => return Err(std::format!("'{other}': the polarity is active-low or active-high")),
        };
        let numbers: Vec<u32> = lines
            .split(',')
            .map(|n| n.trim().parse().map_err(|_| std::format!("'{n}' is not a digital input number")))
            .collect::<Result<_, _>>()?;
        if numbers.len() != 2 * N {
            return Err(std::format!("{} inputs for {N} joints: give a negative and a positive switch's per joint", numbers.len()));
        }
        Ok(Self {
            lines: core::array::from_fn(|j| [numbers[2 * j], numbers[2 * j + 1]]),
            active_low,
        })
    }
}

impl<const N: usize> fmt::Display for LimitInputs<N> {
    /// `digital inputs NEG0,POS0,… (active high|low)`, the form [`parse`](Self::parse) reads.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let lines: Vec<String> = self.lines.iter().flatten().map(|l| l.to_string()).collect();
        write!(f, "{}:{}", lines.join(","), if self.active_low { "active-low" } else { "active-high" })
    }
}

impl<const N: usize> QuanserConfig<N> {
    /// Board `card_type`/`card_id` (a Q8-USB: 8 analog and 8 digital outputs, ±10 V)
    /// at 1 kHz with a 10 ms watchdog and a 0.1 s buffer; links on encoders `0..N`,
    /// motors on `N..2N`, amplifiers on analog outputs `0..N`.
    pub fn new(card_type: &str, card_id: &str) -> Self {
        let channel = |offset: usize| core::array::from_fn(|j| (offset + j) as u32);
        Self {
            card_type: card_type.into(),
            card_id: card_id.into(),
            link_encoders: channel(0),
            motor_encoders: channel(N),
            analog_outputs: channel(0),
            analog_range: abi::Q8_USB_ANALOG_RANGE,
            board_analog_outputs: abi::Q8_USB_ANALOG_OUTPUTS,
            board_digital_outputs: abi::Q8_USB_DIGITAL_OUTPUTS,
            frequency_hz: 1000.0,
            buffer: Duration::from_millis(100),
            watchdog_timeout: Duration::from_millis(10),
            library: None,
            limit_inputs: None,
            board_digital_inputs: abi::Q8_USB_DIGITAL_INPUTS,
        }
    }

    /// Samples the reader task buffers: [`buffer`](Self::buffer) × frequency, rounded
    /// up, at least 1.
    pub fn buffer_samples(&self) -> u32 {
        let samples = (self.buffer.as_secs_f64() * self.frequency_hz).ceil();
        if samples.is_finite() {
            samples.clamp(1.0, f64::from(u32::MAX)) as u32
        } else {
            1
        }
    }

    /// The card-specific options set at `configure`: on a Q8-USB its update rate,
    /// `update_rate=fast` above 1 kHz (the board's normal mode samples at most at
    /// 1 kHz), else QUARC's default `update_rate=normal`; `None` for other cards.
    pub fn card_options(&self) -> Option<&'static str> {
        (self.card_type == "q8_usb").then_some(if self.frequency_hz > Q8_USB_NORMAL_MAX_HZ {
            UPDATE_RATE_FAST
        } else {
            UPDATE_RATE_NORMAL
        })
    }

    fn library_candidates(&self) -> Vec<PathBuf> {
        let explicit = self.library.clone().or_else(|| std::env::var_os(LIBRARY_ENV).map(PathBuf::from));
        library_candidates(explicit.as_deref())
    }
}

/// What went wrong with the board, in words.
#[derive(Clone, Debug, PartialEq)]
pub enum QuanserError {
    /// The library could not be loaded from any candidate.
    LibraryMissing {
        /// Each file tried, with the loader's message.
        tried: Vec<(String, String)>,
    },
    /// The library lacks a function.
    SymbolMissing {
        /// The function.
        name: &'static str,
        /// The loader's message.
        reason: String,
    },
    /// A HIL call failed.
    Hil {
        /// The function.
        call: &'static str,
        /// Its (negative) error code.
        code: i32,
        /// Quanser's text for it (`msg_get_error_messageA`); else why there is none.
        message: Result<String, String>,
    },
    /// The board's watchdog had expired: it cut the outputs and refuses writes until
    /// cleared.
    WatchdogExpired {
        /// The call that found it.
        found_by: &'static str,
    },
    /// `hil_task_read_encoder` (or `hil_task_read`) read no sample: the reader task
    /// has stopped.
    TaskStopped,
    /// `hil_task_read_encoder` returned `QERR_BUFFER_OVERFLOW`: the loop fell more
    /// than the task's buffer behind the board's clock.
    BufferOverflow {
        /// The task's buffer, in samples.
        buffer_samples: u32,
        /// The sampling rate, Hz.
        frequency_hz: f64,
    },
    /// The configuration cannot be used.
    BadConfig(String),
}

impl QuanserError {
    /// The [`DaqError::HardwareFault`] code for this error.
    pub fn code(&self) -> u32 {
        match self {
            Self::LibraryMissing { .. } => CODE_LIBRARY_MISSING,
            Self::SymbolMissing { .. } => CODE_SYMBOL_MISSING,
            Self::Hil { code, .. } => code.unsigned_abs(),
            Self::WatchdogExpired { .. } => CODE_WATCHDOG_EXPIRED,
            Self::TaskStopped => CODE_TASK_STOPPED,
            Self::BufferOverflow { .. } => QERR_BUFFER_OVERFLOW.unsigned_abs(),
            Self::BadConfig(_) => CODE_BAD_CONFIG,
        }
    }
}

impl fmt::Display for QuanserError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::LibraryMissing { tried } => {
                f.write_str("Quanser HIL library not found: could not load")?;
                for (i, (file, reason)) in tried.iter().enumerate() {
                    write!(f, "{} '{file}' ({reason})", if i == 0 { "" } else { "," })?;
                }
                write!(f, "; install Quanser's HIL SDK or set {LIBRARY_ENV} to the library's path")
            }
            Self::SymbolMissing { name, reason } => {
                write!(f, "the Quanser HIL library has no '{name}' ({reason})")
            }
            Self::Hil { call, code, message } => {
                write!(f, "{call} failed with {} ({code})", errors::name(*code).unwrap_or("HIL error"))?;
                match message {
                    Ok(text) => write!(f, ": {text}"),
                    Err(why) => write!(f, " (no text for the code: {why})"),
                }
            }
            Self::WatchdogExpired { found_by } => write!(
                f,
                "the board's watchdog expired (found by {found_by}): the board cut every output to its expiration \
                 state (analog 0 V, digital tristate) and refuses writes until the watchdog is cleared"
            ),
            Self::TaskStopped => f.write_str(
                "the reader task has stopped: a read returned no sample (the last counts are stale, not a new sample)",
            ),
            Self::BufferOverflow { buffer_samples, frequency_hz } => write!(
                f,
                "the reader task's read failed with QERR_BUFFER_OVERFLOW: the loop fell more than the task's buffer \
                 ({buffer_samples} samples, {:.3} s) behind the board's clock; the task must be restarted",
                f64::from(*buffer_samples) / frequency_hz
            ),
            Self::BadConfig(why) => write!(f, "unusable Quanser configuration: {why}"),
        }
    }
}

impl std::error::Error for QuanserError {}

/// A Quanser board as a [`Daq`].
#[derive(Debug)]
pub struct QuanserDaq<const N: usize> {
    config: QuanserConfig<N>,
    lifecycle: Lifecycle,
    board: Option<Board>,
    error: Option<QuanserError>,
    samples: u64,
    encoders: [u32; MAX_ENCODERS],
    counts: [i32; MAX_ENCODERS],
    /// The limit switches' digital inputs, negative then positive per joint.
    lines: [u32; MAX_LINES],
    digital: [core::ffi::c_char; MAX_LINES],
}

/// Most digital inputs one reader task reads for the limit switches (a Q8-USB has 8).
pub const MAX_LINES: usize = abi::Q8_USB_DIGITAL_INPUTS as usize;

/// The open board and its running reader task.
#[derive(Debug)]
struct Board {
    task: Option<Task>,
    card: Option<Card>,
    hil: Hil,
}

/// A [`QuanserError::Hil`] for `call`, with Quanser's text for the code.
fn hil_error<'a>(hil: &'a Hil, call: &'static str) -> impl Fn(i32) -> QuanserError + 'a {
    move |code| QuanserError::Hil {
        call,
        code,
        message: hil.message(code),
    }
}

/// `hil_watchdog_clear`, where a card that cannot clear (`QERR_HIL_WATCHDOG_CLEAR`)
/// is not an error: QUARC's generated initialisation ignores exactly that code.
fn clear_watchdog(hil: &Hil, card: &Card) -> Result<(), i32> {
    match hil.watchdog_clear(card) {
        Err(code) if code == -QERR_HIL_WATCHDOG_CLEAR => Ok(()),
        other => other,
    }
}

/// The first of several best-effort steps' errors.
struct FirstError(Option<QuanserError>);

impl FirstError {
    fn note(&mut self, hil: &Hil, result: Result<(), i32>, call: &'static str) {
        if let (Err(code), None) = (result, &self.0) {
            self.0 = Some(hil_error(hil, call)(code));
        }
    }

    fn result(self) -> Result<(), QuanserError> {
        self.0.map_or(Ok(()), Err)
    }
}

impl<const N: usize> QuanserDaq<N> {
    /// A backend for the board in `config`; nothing is loaded before `configure`.
    pub fn new(config: QuanserConfig<N>) -> Self {
        let mut encoders = [0; MAX_ENCODERS];
        for (slot, &c) in encoders.iter_mut().zip(config.link_encoders.iter().chain(&config.motor_encoders)) {
            *slot = c;
        }
        let mut lines = [0; MAX_LINES];
        if let Some(inputs) = &config.limit_inputs {
            for (slot, &l) in lines.iter_mut().zip(inputs.lines.iter().flatten()) {
                *slot = l;
            }
        }
        Self {
            config,
            lifecycle: Lifecycle::new(),
            board: None,
            error: None,
            samples: 0,
            encoders,
            counts: [0; MAX_ENCODERS],
            lines,
            digital: [0; MAX_LINES],
        }
    }

    /// The last error in words (the `DaqError` carries only its code).
    pub const fn last_error(&self) -> Option<&QuanserError> {
        self.error.as_ref()
    }

    /// Records `error` as the last one — except a watchdog expiry already recorded: the
    /// zero command sent after the failure meets the same expiry, and the call that
    /// found it first is the one to report.
    fn fail(&mut self, error: QuanserError) -> DaqError {
        let code = error.code();
        let same_expiry = matches!(
            (&self.error, &error),
            (Some(QuanserError::WatchdogExpired { .. }), QuanserError::WatchdogExpired { .. })
        );
        if !same_expiry {
            self.error = Some(error);
        }
        DaqError::HardwareFault { code }
    }

    fn validate(&self) -> Result<(), QuanserError> {
        let c = &self.config;
        let bad = |why: String| Err(QuanserError::BadConfig(why));
        if 2 * N > MAX_ENCODERS {
            return bad(std::format!("{N} joints need {} encoders; a reader task reads at most {MAX_ENCODERS}", 2 * N));
        }
        if !(c.frequency_hz.is_finite() && c.frequency_hz > 0.0) || c.watchdog_timeout.is_zero() || c.buffer.is_zero() {
            return bad("frequency, buffer and watchdog timeout must be positive".into());
        }
        let (min, max) = c.analog_range;
        if !(min.is_finite() && max.is_finite() && min < max) {
            return bad(std::format!("analog range {min}..{max} V is not a finite, non-empty interval"));
        }
        if let Some(&channel) = c.analog_outputs.iter().find(|&&ch| ch >= c.board_analog_outputs) {
            return bad(std::format!("analog output {channel} is not one of the board's {}", c.board_analog_outputs));
        }
        if let Some(inputs) = &c.limit_inputs {
            if 2 * N > MAX_LINES {
                return bad(std::format!("{N} joints' limit switches need {} digital inputs; at most {MAX_LINES}", 2 * N));
            }
            let lines: Vec<u32> = inputs.lines.iter().flatten().copied().collect();
            if let Some(&line) = lines.iter().find(|&&l| l >= c.board_digital_inputs) {
                return bad(std::format!("digital input {line} is not one of the board's {}", c.board_digital_inputs));
            }
            if (1..lines.len()).any(|i| lines[..i].contains(&lines[i])) {
                return bad(std::format!("limit switches on digital inputs {lines:?}: each needs its own"));
            }
        }
        Ok(())
    }

    fn open(&mut self) -> Result<Board, QuanserError> {
        self.validate()?;
        let c = &self.config;
        let name = |s: &str| CString::new(s).map_err(|_| QuanserError::BadConfig(std::format!("NUL in '{s}'")));
        let (card_type, card_id) = (name(&c.card_type)?, name(&c.card_id)?);
        let options = c.card_options().map(name).transpose()?;
        let candidates = c.library_candidates();
        let runtime: Vec<PathBuf> = candidates.iter().map(|p| p.with_file_name(RUNTIME_LIBRARY)).collect();
        let hil = Hil::load(&candidates, &runtime)?;
        let card = hil.open(&card_type, &card_id).map_err(hil_error(&hil, "hil_open"))?;
        if c.card_options() == Some(UPDATE_RATE_FAST) {
            std::eprintln!(
                "note: {} Hz is above the Q8-USB's normal 1 kHz update rate: setting the board option {UPDATE_RATE_FAST}",
                c.frequency_hz
            );
        }
        let mut board = Board {
            task: None,
            card: Some(card),
            hil,
        };
        let encoders = &self.encoders[..2 * N];
        let lines = &self.lines[..if c.limit_inputs.is_some() { 2 * N } else { 0 }];
        let zero_volts = [0.0; N];
        let analog: Vec<u32> = (0..c.board_analog_outputs).collect();
        let digital: Vec<u32> = (0..c.board_digital_outputs).collect();
        let started = board.with_card(|hil, card| {
            if let Some(options) = &options {
                hil.set_card_specific_options(card, options)
                    .map_err(hil_error(hil, "hil_set_card_specific_options"))?;
            }
            clear_watchdog(hil, card).map_err(hil_error(hil, "hil_watchdog_clear"))?;
            let (min, max) = c.analog_range;
            hil.set_analog_output_ranges(card, &c.analog_outputs, &[min; N], &[max; N])
                .map_err(hil_error(hil, "hil_set_analog_output_ranges"))?;
            hil.set_encoder_counts(card, encoders, &[0; MAX_ENCODERS][..2 * N])
                .map_err(hil_error(hil, "hil_set_encoder_counts"))?;
            hil.write_analog(card, &c.analog_outputs, &zero_volts)
                .map_err(hil_error(hil, "hil_write_analog"))?;
            hil.watchdog_set_analog_expiration_state(card, &analog, &std::vec![0.0; analog.len()])
                .map_err(hil_error(hil, "hil_watchdog_set_analog_expiration_state"))?;
            hil.watchdog_set_digital_expiration_state(card, &digital, &std::vec![DIGITAL_STATE_TRISTATE; digital.len()])
                .map_err(hil_error(hil, "hil_watchdog_set_digital_expiration_state"))?;
            if lines.is_empty() {
                hil.create_encoder_reader(card, c.buffer_samples(), encoders)
                    .map_err(hil_error(hil, "hil_task_create_encoder_reader"))
            } else {
                hil.create_reader(card, c.buffer_samples(), encoders, lines)
                    .map_err(hil_error(hil, "hil_task_create_reader"))
            }
        });
        let result = started.and_then(|task| {
            let run = board.hil.task_start(&task, HARDWARE_CLOCK_0, c.frequency_hz, INFINITE_SAMPLES);
            board.task = Some(task);
            run.map_err(hil_error(&board.hil, "hil_task_start"))
        });
        match result {
            Ok(()) => Ok(board),
            Err(e) => {
                let _ = board.close();
                Err(e)
            }
        }
    }
}

impl Board {
    fn with_card<T>(&self, f: impl FnOnce(&Hil, &Card) -> Result<T, QuanserError>) -> Result<T, QuanserError> {
        match &self.card {
            Some(card) => f(&self.hil, card),
            None => Err(QuanserError::BadConfig("the board is closed".into())),
        }
    }

    /// Watchdog stopped and cleared, then 0 V out. Every step is tried whatever failed
    /// before (after an expiry the write is refused until the clear); the first error
    /// is returned.
    fn zero<const N: usize>(&self, outputs: &[u32; N]) -> Result<(), QuanserError> {
        self.with_card(|hil, card| {
            let mut first = FirstError(None);
            first.note(hil, hil.watchdog_stop(card), "hil_watchdog_stop");
            first.note(hil, clear_watchdog(hil, card), "hil_watchdog_clear");
            first.note(hil, hil.write_analog(card, outputs, &[0.0; N]), "hil_write_analog");
            first.result()
        })
    }

    /// Stops and deletes the task, closes the board. Best effort: the first error is
    /// returned after every step has been tried.
    fn close(mut self) -> Result<(), QuanserError> {
        let mut first = FirstError(None);
        if let Some(task) = self.task.take() {
            first.note(&self.hil, self.hil.task_stop(&task), "hil_task_stop");
            first.note(&self.hil, self.hil.task_delete(task), "hil_task_delete");
        }
        if let Some(card) = self.card.take() {
            first.note(&self.hil, self.hil.close(card), "hil_close");
        }
        first.result()
    }
}

impl<const N: usize> Daq<N> for QuanserDaq<N> {
    fn state(&self) -> LifecycleState {
        self.lifecycle.state()
    }

    fn configure(&mut self) -> Result<(), DaqError> {
        if self.lifecycle.state() != LifecycleState::Unconfigured {
            return self.lifecycle.run(Transition::Configure, || Ok(()));
        }
        match self.open() {
            Ok(board) => {
                self.board = Some(board);
                self.samples = 0;
                self.lifecycle.run(Transition::Configure, || Ok(()))
            }
            Err(e) => Err(self.fail(e)),
        }
    }

    /// Starts the board's watchdog (clearing an earlier expiry).
    fn activate(&mut self) -> Result<(), DaqError> {
        self.lifecycle.require_readable()?;
        if self.lifecycle.state() == LifecycleState::Inactive {
            let timeout = self.config.watchdog_timeout.as_secs_f64();
            let started = match &self.board {
                Some(b) => b.with_card(|hil, card| {
                    if hil.watchdog_is_expired(card).map_err(hil_error(hil, "hil_watchdog_is_expired"))? {
                        clear_watchdog(hil, card).map_err(hil_error(hil, "hil_watchdog_clear"))?;
                    }
                    hil.watchdog_start(card, timeout).map_err(hil_error(hil, "hil_watchdog_start"))
                }),
                None => Err(QuanserError::BadConfig("the board is closed".into())),
            };
            started.map_err(|e| self.fail(e))?;
            if matches!(self.error, Some(QuanserError::WatchdogExpired { .. })) {
                self.error = None; // the watchdog runs anew: a later expiry is a new one
            }
        }
        self.lifecycle.run(Transition::Activate, || Ok(()))
    }

    /// Watchdog stopped and cleared, 0 V out.
    fn deactivate(&mut self) -> Result<(), DaqError> {
        if self.lifecycle.state() == LifecycleState::Active {
            let zeroed = self.board.as_ref().map_or(Ok(()), |b| b.zero(&self.config.analog_outputs));
            self.lifecycle.run(Transition::Deactivate, || Ok(()))?;
            return zeroed.map_err(|e| self.fail(e));
        }
        self.lifecycle.run(Transition::Deactivate, || Ok(()))
    }

    /// Watchdog stopped and cleared, 0 V out, task stopped and deleted, board closed.
    fn shutdown(&mut self) -> Result<(), DaqError> {
        self.lifecycle.run(Transition::Shutdown, || Ok(()))?;
        let Some(board) = self.board.take() else {
            return Ok(());
        };
        let zeroed = board.zero(&self.config.analog_outputs);
        let closed = board.close();
        zeroed.and(closed).map_err(|e| self.fail(e))
    }

    /// The next sample of the reader task; while active, then reloads the watchdog
    /// (an expired one is [`CODE_WATCHDOG_EXPIRED`]). A stopped task is
    /// [`CODE_TASK_STOPPED`], an overflowed buffer `QERR_BUFFER_OVERFLOW`.
    fn read(&mut self) -> Result<RawSample<N>, DaqError> {
        self.lifecycle.require_readable()?;
        let active = self.lifecycle.state() == LifecycleState::Active;
        let counts = &mut self.counts[..2 * N];
        let switches = self.config.limit_inputs.is_some();
        let digital = &mut self.digital[..if switches { 2 * N } else { 0 }];
        let (call, result) = match &self.board {
            Some(Board { task: Some(task), hil, .. }) if switches => ("hil_task_read", hil.task_read(task, counts, digital)),
            Some(Board { task: Some(task), hil, .. }) => ("hil_task_read_encoder", hil.task_read_encoder(task, counts)),
            _ => ("", Err(0)),
        };
        let read = match &self.board {
            Some(Board {
                task: Some(_),
                card: Some(card),
                hil,
            }) => match result {
                Err(code) if code == -QERR_BUFFER_OVERFLOW => Err(QuanserError::BufferOverflow {
                    buffer_samples: self.config.buffer_samples(),
                    frequency_hz: self.config.frequency_hz,
                }),
                Err(code) => Err(hil_error(hil, call)(code)),
                Ok(0) => Err(QuanserError::TaskStopped),
                Ok(_) if active => match hil.watchdog_reload(card) {
                    Ok(true) => Ok(()),
                    Ok(false) => Err(QuanserError::WatchdogExpired {
                        found_by: "hil_watchdog_reload",
                    }),
                    Err(code) => Err(hil_error(hil, "hil_watchdog_reload")(code)),
                },
                Ok(_) => Ok(()),
            },
            _ => Err(QuanserError::BadConfig("the board is closed".into())),
        };
        read.map_err(|e| self.fail(e))?;
        let period_us = 1e6 / self.config.frequency_hz;
        let limits = match &self.config.limit_inputs {
            Some(inputs) => {
                let pressed = |line: usize| (self.digital[line] != 0) != inputs.active_low;
                core::array::from_fn(|j| match (pressed(2 * j), pressed(2 * j + 1)) {
                    (false, false) => LimitSwitches::NONE,
                    (true, false) => LimitSwitches::NEGATIVE,
                    (false, true) => LimitSwitches::POSITIVE,
                    (true, true) => LimitSwitches::BOTH,
                })
            }
            None => [LimitSwitches::NONE; N],
        };
        let sample = RawSample {
            link_counts: core::array::from_fn(|j| self.counts[j]),
            motor_counts: core::array::from_fn(|j| self.counts[N + j]),
            limits,
            timestamp_us: (self.samples as f64 * period_us) as u64,
        };
        self.samples += 1;
        Ok(sample)
    }

    /// Writes the outputs. A refused write on an expired watchdog is
    /// [`CODE_WATCHDOG_EXPIRED`]. Non-finite volts are refused ([`DaqError::CorruptFrame`]).
    fn write(&mut self, command: &RawCommand<N>) -> Result<(), DaqError> {
        self.lifecycle.require_active()?;
        if command.volts.iter().any(|v| !v.is_finite()) {
            return Err(DaqError::CorruptFrame);
        }
        let volts: [f64; N] = command.volts.map(f64::from);
        let outputs = &self.config.analog_outputs;
        let written = match &self.board {
            Some(b) => b.with_card(|hil, card| {
                hil.write_analog(card, outputs, &volts).map_err(|code| match hil.watchdog_is_expired(card) {
                    Ok(true) => QuanserError::WatchdogExpired {
                        found_by: "hil_write_analog",
                    },
                    _ => hil_error(hil, "hil_write_analog")(code),
                })
            }),
            None => Err(QuanserError::BadConfig("the board is closed".into())),
        };
        written.map_err(|e| self.fail(e))
    }

    /// `true`: the board's clock paces the loop.
    fn paces_loop(&self) -> bool {
        true
    }

    /// Whether [`QuanserConfig::limit_inputs`] names the switches' inputs.
    fn reads_limit_switches(&self) -> bool {
        self.config.limit_inputs.is_some()
    }

    /// [`QuanserDaq::last_error`].
    fn fault_detail(&self) -> Option<&dyn fmt::Display> {
        self.error.as_ref().map(|e| e as &dyn fmt::Display)
    }
}

impl<const N: usize> Drop for QuanserDaq<N> {
    /// Leaves the board at 0 V and closed, even if `shutdown` was never called.
    fn drop(&mut self) {
        if let Some(board) = self.board.take() {
            let _ = board.zero(&self.config.analog_outputs);
            let _ = board.close();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_library_is_looked_for_by_name_then_in_quansers_install_directories() {
        let candidates = library_candidates(None);
        assert_eq!(candidates[0], PathBuf::from(DEFAULT_LIBRARY));
        #[cfg(target_os = "linux")]
        for dir in ["/usr/lib", "/opt/quanser/lib", "/opt/quanser/hil_sdk/lib"] {
            assert!(candidates.contains(&Path::new(dir).join("libhil.so")), "{dir} in {candidates:?}");
        }
        assert_eq!(library_candidates(Some(Path::new("/x/libhil.so"))), [PathBuf::from("/x/libhil.so")]);
    }

    #[test]
    fn limit_inputs_parse_and_print_one_pair_per_joint() {
        let inputs = LimitInputs::<2>::parse("4,5,6,7:active-low").unwrap();
        assert_eq!(inputs, LimitInputs { lines: [[4, 5], [6, 7]], active_low: true });
        assert_eq!(inputs.to_string(), "4,5,6,7:active-low");
        assert_eq!(LimitInputs::<2>::parse("0,1,2,3").unwrap(), LimitInputs::consecutive());
        assert_eq!(LimitInputs::<2>::consecutive().to_string(), "0,1,2,3:active-high");
        for bad in ["0,1,2", "0,1,2,x", "0,1,2,3:inverted", ""] {
            assert!(LimitInputs::<2>::parse(bad).is_err(), "{bad}");
        }
        let mut c = QuanserConfig::<2>::new("q8_usb", "0");
        c.limit_inputs = Some(LimitInputs::parse("0,1,1,2").unwrap());
        assert!(matches!(QuanserDaq::new(c.clone()).validate(), Err(QuanserError::BadConfig(why)) if why.contains("its own")));
        c.limit_inputs = Some(LimitInputs::parse("0,1,2,8").unwrap());
        assert!(matches!(QuanserDaq::new(c).validate(), Err(QuanserError::BadConfig(why)) if why.contains("input 8")));
    }

    #[test]
    fn buffer_is_a_tenth_of_a_second_and_fast_mode_above_one_kilohertz() {
        let mut c = QuanserConfig::<2>::new("q8_usb", "0");
        assert_eq!(c.buffer_samples(), 100);
        assert_eq!(c.card_options(), Some(UPDATE_RATE_NORMAL));
        c.frequency_hz = 2000.0;
        assert_eq!((c.buffer_samples(), c.card_options()), (200, Some(UPDATE_RATE_FAST)));
        c.card_type = "q2_usb".into();
        assert_eq!(c.card_options(), None);
    }
}

//! Quanser's HIL C API, loaded at run time, behind safe wrappers.
//!
//! Signatures as declared in Quanser's `hil.h` (and `quanser_messages.h` for the error
//! text), which this code assumes and cannot check at build time:
//!
//! - `t_card`, `t_task`: opaque pointers; `t_error`: `int32`, negative on failure;
//!   channels `const t_uint32[]`, counts `t_int32[]`, voltages `t_double[]`,
//!   `t_digital_state` an `enum` (C `int`).
//! - `hil_open(const char *type, const char *id, t_card *card)`, `hil_close(card)`.
//! - `hil_set_card_specific_options(card, const char *options, size_t options_size)`.
//! - `hil_set_analog_output_ranges(card, channels, n, const t_double minimums[],
//!   const t_double maximums[])`.
//! - `hil_set_encoder_counts(card, channels, n, counts)`.
//! - `hil_write_analog(card, channels, n, volts)`.
//! - `hil_task_create_encoder_reader(card, samples_in_buffer, channels, n, t_task *task)`,
//!   `hil_task_start(task, t_clock clock, t_double frequency, t_uint32 num_samples)`,
//!   `hil_task_read_encoder(task, t_uint32 num_samples, t_int32 buffer[])` (blocks
//!   until the samples are available; returns the number read — 0 once the task has
//!   been stopped — or a negative error), `hil_task_stop(task)`, `hil_task_delete(task)`.
//! - `hil_task_create_reader(card, samples_in_buffer, analog_channels[], n_analog,
//!   encoder_channels[], n_encoder, digital_lines[], n_digital, other_channels[],
//!   n_other, t_task *task)` and `hil_task_read(task, num_samples, t_double analog[],
//!   t_int32 encoder[], t_boolean digital[], t_double other[])` (the same return
//!   values), for encoders and digital inputs sampled on the same clock tick; a
//!   `t_boolean` is a C `char` (`quanser_types.h`: "must always be 8 bits"); an unused
//!   kind of channel is a NULL array of 0 channels, as QUARC's generated code passes.
//! - `hil_watchdog_set_analog_expiration_state(card, channels, n, volts)`,
//!   `hil_watchdog_set_digital_expiration_state(card, channels, n, states)`,
//!   `hil_watchdog_start(card, t_double timeout_s)`, `hil_watchdog_reload(card)`
//!   (1 reloaded, 0 had already expired), `hil_watchdog_is_expired(card)` (1 expired),
//!   `hil_watchdog_stop(card)`, `hil_watchdog_clear(card)`.
//! - `msg_get_error_messageA(const char *locale, t_error code, char *buffer,
//!   size_t length)` (exported by `quanser_runtime`; optional here).
//!
//! Safety argument: the libraries stay loaded as long as [`Hil`] lives and every
//! function pointer is used only through it; card and task handles are only those the
//! library returned, are consumed by the call that frees them, and every array passed
//! is a live Rust slice whose length is the count passed with it.
#![allow(unsafe_code)]

use std::ffi::{c_char, c_void, CStr};
use std::path::PathBuf;
use std::string::{String, ToString};
use std::vec::Vec;

use libloading::Library;

use super::QuanserError;

type Handle = *mut c_void;
type OpenFn = unsafe extern "C" fn(*const c_char, *const c_char, *mut Handle) -> i32;
type HandleFn = unsafe extern "C" fn(Handle) -> i32;
type OptionsFn = unsafe extern "C" fn(Handle, *const c_char, usize) -> i32;
type RangesFn = unsafe extern "C" fn(Handle, *const u32, u32, *const f64, *const f64) -> i32;
type IntsFn = unsafe extern "C" fn(Handle, *const u32, u32, *const i32) -> i32;
type DoublesFn = unsafe extern "C" fn(Handle, *const u32, u32, *const f64) -> i32;
type CreateReaderFn = unsafe extern "C" fn(Handle, u32, *const u32, u32, *mut Handle) -> i32;
type StartFn = unsafe extern "C" fn(Handle, i32, f64, u32) -> i32;
type ReadEncoderFn = unsafe extern "C" fn(Handle, u32, *mut i32) -> i32;
type CreateFullReaderFn =
    unsafe extern "C" fn(Handle, u32, *const u32, u32, *const u32, u32, *const u32, u32, *const u32, u32, *mut Handle) -> i32;
type ReadFn = unsafe extern "C" fn(Handle, u32, *mut f64, *mut i32, *mut c_char, *mut f64) -> i32;
type WatchdogStartFn = unsafe extern "C" fn(Handle, f64) -> i32;
type MessageFn = unsafe extern "C" fn(*const c_char, i32, *mut c_char, usize) -> i32;

/// An open board (`t_card`).
#[derive(Debug)]
pub(super) struct Card(Handle);

/// A created reader task (`t_task`): its encoder channel count, and its digital
/// line count (0: an encoder reader, read with `hil_task_read_encoder`).
#[derive(Debug)]
pub(super) struct Task(Handle, usize, usize);

/// The loaded library and the functions used from it.
#[derive(Debug)]
pub(super) struct Hil {
    open: OpenFn,
    close: HandleFn,
    set_card_specific_options: OptionsFn,
    set_analog_output_ranges: RangesFn,
    set_encoder_counts: IntsFn,
    write_analog: DoublesFn,
    create_encoder_reader: CreateReaderFn,
    task_start: StartFn,
    task_read_encoder: ReadEncoderFn,
    create_reader: CreateFullReaderFn,
    task_read: ReadFn,
    task_stop: HandleFn,
    task_delete: HandleFn,
    watchdog_set_analog_expiration_state: DoublesFn,
    watchdog_set_digital_expiration_state: IntsFn,
    watchdog_start: WatchdogStartFn,
    watchdog_reload: HandleFn,
    watchdog_is_expired: HandleFn,
    watchdog_stop: HandleFn,
    watchdog_clear: HandleFn,
    /// `msg_get_error_messageA`, or why there is none (where it was looked for).
    message: Result<MessageFn, String>,
    // Last, so the pointers above are never outlived by a loaded library (drop order).
    _runtime: Option<Library>,
    _library: Library,
}

/// A HIL result: the non-negative return value, or the negative error code.
fn check(code: i32) -> Result<i32, i32> {
    if code < 0 {
        Err(code)
    } else {
        Ok(code)
    }
}

/// `channels.len()` as the `u32` count HIL takes, when `data` matches it.
fn count<T>(channels: &[u32], data: &[T]) -> Result<u32, i32> {
    const BAD_LENGTH: i32 = -super::errors::QERR_INVALID_ARGUMENT;
    if channels.len() == data.len() {
        u32::try_from(channels.len()).map_err(|_| BAD_LENGTH)
    } else {
        Err(BAD_LENGTH)
    }
}

/// Loads the first of `candidates` that loads; every failure is reported if none does.
fn load_first(candidates: &[PathBuf]) -> Result<Library, Vec<(String, String)>> {
    let mut tried = Vec::new();
    for path in candidates {
        // SAFETY: loading runs the library's initialisers; Quanser's HIL library (and a
        // library standing in for it) is designed to be loaded into a host process.
        match unsafe { Library::new(path) } {
            Ok(library) => return Ok(library),
            Err(e) => tried.push((path.to_string_lossy().into_owned(), e.to_string())),
        }
    }
    Err(tried)
}

impl Hil {
    /// Loads the HIL library from the first of `candidates` that loads (a bare file
    /// name is searched the OS's usual way) and binds every function by name; the error
    /// text function is looked for in it, else in `quanser_runtime` (`runtime`
    /// candidates), and is optional.
    pub(super) fn load(candidates: &[PathBuf], runtime: &[PathBuf]) -> Result<Self, QuanserError> {
        let library = load_first(candidates).map_err(|tried| QuanserError::LibraryMissing { tried })?;
        macro_rules! bind {
            ($lib:expr, $name:literal) => {
                // SAFETY: the symbol's type is the documented signature (module docs);
                // the copied pointer is kept next to the library, which outlives it.
                unsafe { $lib.get(concat!($name, "\0").as_bytes()) }.map(|s| *s)
            };
            ($name:literal) => {
                bind!(library, $name).map_err(|e| QuanserError::SymbolMissing {
                    name: $name,
                    reason: e.to_string(),
                })?
            };
        }
        let (message, runtime_library) = match bind!(library, "msg_get_error_messageA") {
            Ok(f) => (Ok(f), None),
            Err(_) => match load_first(runtime) {
                Ok(rt) => {
                    let f = bind!(rt, "msg_get_error_messageA").map_err(|e| std::format!("the runtime library has no msg_get_error_messageA ({e})"));
                    (f, Some(rt))
                }
                Err(tried) => {
                    let tried: Vec<&str> = tried.iter().map(|(path, _)| path.as_str()).collect();
                    let why = std::format!(
                        "msg_get_error_messageA is neither in the HIL library nor in a Quanser runtime library beside it \
                         (tried {})",
                        tried.join(", ")
                    );
                    (Err(why), None)
                }
            },
        };
        Ok(Self {
            open: bind!("hil_open"),
            close: bind!("hil_close"),
            set_card_specific_options: bind!("hil_set_card_specific_options"),
            set_analog_output_ranges: bind!("hil_set_analog_output_ranges"),
            set_encoder_counts: bind!("hil_set_encoder_counts"),
            write_analog: bind!("hil_write_analog"),
            create_encoder_reader: bind!("hil_task_create_encoder_reader"),
            task_start: bind!("hil_task_start"),
            task_read_encoder: bind!("hil_task_read_encoder"),
            create_reader: bind!("hil_task_create_reader"),
            task_read: bind!("hil_task_read"),
            task_stop: bind!("hil_task_stop"),
            task_delete: bind!("hil_task_delete"),
            watchdog_set_analog_expiration_state: bind!("hil_watchdog_set_analog_expiration_state"),
            watchdog_set_digital_expiration_state: bind!("hil_watchdog_set_digital_expiration_state"),
            watchdog_start: bind!("hil_watchdog_start"),
            watchdog_reload: bind!("hil_watchdog_reload"),
            watchdog_is_expired: bind!("hil_watchdog_is_expired"),
            watchdog_stop: bind!("hil_watchdog_stop"),
            watchdog_clear: bind!("hil_watchdog_clear"),
            message,
            _runtime: runtime_library,
            _library: library,
        })
    }

    /// Quanser's text for `code` (`msg_get_error_messageA`); else why there is none
    /// (no such function where it was looked for, or it knows no text for the code).
    pub(super) fn message(&self, code: i32) -> Result<String, String> {
        let message = self.message.as_ref().map_err(Clone::clone)?;
        let mut buffer = [0u8; 512];
        // SAFETY: a NULL locale asks for the default one; `buffer` is live and its
        // length is passed; the function NUL-terminates within it on success.
        let result = unsafe { message(std::ptr::null(), code, buffer.as_mut_ptr().cast(), buffer.len()) };
        if result < 0 {
            return Err(std::format!("msg_get_error_messageA has none (it failed with {result})"));
        }
        let text = CStr::from_bytes_until_nul(&buffer).map_or_else(|_| String::new(), |t| t.to_string_lossy().trim().to_string());
        if text.is_empty() {
            return Err("msg_get_error_messageA returned an empty text".into());
        }
        Ok(text)
    }

    /// `hil_open`.
    pub(super) fn open(&self, card_type: &CStr, id: &CStr) -> Result<Card, i32> {
        let mut card: Handle = std::ptr::null_mut();
        // SAFETY: both strings are NUL-terminated and live; `card` is a valid out-pointer.
        check(unsafe { (self.open)(card_type.as_ptr(), id.as_ptr(), &mut card) })?;
        Ok(Card(card))
    }

    /// `hil_close`; the card is gone afterwards whatever it returns.
    pub(super) fn close(&self, card: Card) -> Result<(), i32> {
        // SAFETY: `card` came from `hil_open` and is consumed here, so never reused.
        check(unsafe { (self.close)(card.0) }).map(drop)
    }

    /// `hil_set_card_specific_options`.
    pub(super) fn set_card_specific_options(&self, card: &Card, options: &CStr) -> Result<(), i32> {
        let bytes = options.to_bytes_with_nul();
        // SAFETY: open card; `options` is NUL-terminated and holds `bytes.len()` bytes.
        check(unsafe { (self.set_card_specific_options)(card.0, options.as_ptr(), bytes.len()) }).map(drop)
    }

    /// `hil_set_analog_output_ranges`.
    pub(super) fn set_analog_output_ranges(&self, card: &Card, channels: &[u32], minimums: &[f64], maximums: &[f64]) -> Result<(), i32> {
        let n = count(channels, minimums)?;
        count(channels, maximums)?;
        // SAFETY: open card; the three arrays are live and hold `n` elements.
        check(unsafe { (self.set_analog_output_ranges)(card.0, channels.as_ptr(), n, minimums.as_ptr(), maximums.as_ptr()) }).map(drop)
    }

    /// `hil_set_encoder_counts`.
    pub(super) fn set_encoder_counts(&self, card: &Card, channels: &[u32], counts: &[i32]) -> Result<(), i32> {
        let n = count(channels, counts)?;
        // SAFETY: open card; both arrays are live and hold `n` elements.
        check(unsafe { (self.set_encoder_counts)(card.0, channels.as_ptr(), n, counts.as_ptr()) }).map(drop)
    }

    /// `hil_write_analog`.
    pub(super) fn write_analog(&self, card: &Card, channels: &[u32], volts: &[f64]) -> Result<(), i32> {
        let n = count(channels, volts)?;
        // SAFETY: open card; both arrays are live and hold `n` elements.
        check(unsafe { (self.write_analog)(card.0, channels.as_ptr(), n, volts.as_ptr()) }).map(drop)
    }

    /// `hil_task_create_encoder_reader`.
    pub(super) fn create_encoder_reader(&self, card: &Card, buffer: u32, channels: &[u32]) -> Result<Task, i32> {
        let n = count(channels, channels)?;
        let mut task: Handle = std::ptr::null_mut();
        // SAFETY: open card; `channels` holds `n` elements; `task` is a valid out-pointer.
        check(unsafe { (self.create_encoder_reader)(card.0, buffer, channels.as_ptr(), n, &mut task) })?;
        Ok(Task(task, channels.len(), 0))
    }

    /// `hil_task_create_reader` of `encoders` and digital inputs `digital` (no analog
    /// or other channels).
    pub(super) fn create_reader(&self, card: &Card, buffer: u32, encoders: &[u32], digital: &[u32]) -> Result<Task, i32> {
        let n_encoders = count(encoders, encoders)?;
        let n_digital = count(digital, digital)?;
        let mut task: Handle = std::ptr::null_mut();
        let none: *const u32 = std::ptr::null();
        // SAFETY: open card; `encoders` and `digital` hold `n_encoders` and
        // `n_digital` elements; the analog and other channels are NULL with a count of
        // 0; `task` is a valid out-pointer.
        check(unsafe {
            (self.create_reader)(card.0, buffer, none, 0, encoders.as_ptr(), n_encoders, digital.as_ptr(), n_digital, none, 0, &mut task)
        })?;
        Ok(Task(task, encoders.len(), digital.len()))
    }

    /// `hil_task_start` on `clock` at `frequency` Hz for `samples` samples.
    pub(super) fn task_start(&self, task: &Task, clock: i32, frequency: f64, samples: u32) -> Result<(), i32> {
        // SAFETY: `task` came from `hil_task_create_encoder_reader` and is not deleted.
        check(unsafe { (self.task_start)(task.0, clock, frequency, samples) }).map(drop)
    }

    /// `hil_task_read_encoder` of one sample into `counts` (one per task channel);
    /// blocks until the board's clock has latched it. `Ok(samples read)`: 1, or 0 if
    /// the task has been stopped (nothing was read).
    pub(super) fn task_read_encoder(&self, task: &Task, counts: &mut [i32]) -> Result<i32, i32> {
        if counts.len() != task.1 {
            return Err(-super::errors::QERR_INVALID_ARGUMENT);
        }
        // SAFETY: live task; `counts` holds exactly one sample of `task.1` channels.
        check(unsafe { (self.task_read_encoder)(task.0, 1, counts.as_mut_ptr()) })
    }

    /// `hil_task_read` of one sample into `counts` (one per encoder channel) and
    /// `digital` (one `t_boolean` per digital line) of a task from
    /// [`create_reader`](Self::create_reader); blocks like `task_read_encoder`.
    pub(super) fn task_read(&self, task: &Task, counts: &mut [i32], digital: &mut [c_char]) -> Result<i32, i32> {
        if counts.len() != task.1 || digital.len() != task.2 {
            return Err(-super::errors::QERR_INVALID_ARGUMENT);
        }
        // SAFETY: live task; `counts` and `digital` hold exactly one sample of its
        // `task.1` encoder channels and `task.2` digital lines; it has no analog or
        // other channels, whose buffers are NULL.
        check(unsafe {
            (self.task_read)(task.0, 1, std::ptr::null_mut(), counts.as_mut_ptr(), digital.as_mut_ptr(), std::ptr::null_mut())
        })
    }

    /// `hil_task_stop`.
    pub(super) fn task_stop(&self, task: &Task) -> Result<(), i32> {
        // SAFETY: live task.
        check(unsafe { (self.task_stop)(task.0) }).map(drop)
    }

    /// `hil_task_delete`; the task is gone afterwards.
    pub(super) fn task_delete(&self, task: Task) -> Result<(), i32> {
        // SAFETY: live task, consumed here.
        check(unsafe { (self.task_delete)(task.0) }).map(drop)
    }

    /// `hil_watchdog_set_analog_expiration_state`.
    pub(super) fn watchdog_set_analog_expiration_state(&self, card: &Card, channels: &[u32], volts: &[f64]) -> Result<(), i32> {
        let n = count(channels, volts)?;
        // SAFETY: open card; both arrays are live and hold `n` elements.
        check(unsafe { (self.watchdog_set_analog_expiration_state)(card.0, channels.as_ptr(), n, volts.as_ptr()) })
            .map(drop)
    }

    /// `hil_watchdog_set_digital_expiration_state` (`states`: `t_digital_state`s).
    pub(super) fn watchdog_set_digital_expiration_state(&self, card: &Card, channels: &[u32], states: &[i32]) -> Result<(), i32> {
        let n = count(channels, states)?;
        // SAFETY: open card; both arrays are live and hold `n` elements; a
        // `t_digital_state` is a C enum, passed as `int`.
        check(unsafe { (self.watchdog_set_digital_expiration_state)(card.0, channels.as_ptr(), n, states.as_ptr()) })
            .map(drop)
    }

    /// `hil_watchdog_start` with a timeout in seconds.
    pub(super) fn watchdog_start(&self, card: &Card, timeout_s: f64) -> Result<(), i32> {
        // SAFETY: open card.
        check(unsafe { (self.watchdog_start)(card.0, timeout_s) }).map(drop)
    }

    /// `hil_watchdog_reload`: `Ok(false)` if the watchdog had already expired.
    pub(super) fn watchdog_reload(&self, card: &Card) -> Result<bool, i32> {
        // SAFETY: open card.
        check(unsafe { (self.watchdog_reload)(card.0) }).map(|r| r == 1)
    }

    /// `hil_watchdog_is_expired`.
    pub(super) fn watchdog_is_expired(&self, card: &Card) -> Result<bool, i32> {
        // SAFETY: open card.
        check(unsafe { (self.watchdog_is_expired)(card.0) }).map(|r| r == 1)
    }

    /// `hil_watchdog_stop`.
    pub(super) fn watchdog_stop(&self, card: &Card) -> Result<(), i32> {
        // SAFETY: open card.
        check(unsafe { (self.watchdog_stop)(card.0) }).map(drop)
    }

    /// `hil_watchdog_clear`: re-enables outputs after an expiry.
    pub(super) fn watchdog_clear(&self, card: &Card) -> Result<(), i32> {
        // SAFETY: open card.
        check(unsafe { (self.watchdog_clear)(card.0) }).map(drop)
    }
}

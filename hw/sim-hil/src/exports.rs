//! The C API: Quanser's `hil.h` functions the `quanser` backend binds (same names,
//! same signatures as `fjr_hw::quanser`'s `ffi` module documents) and this library's
//! control functions (`fjr_sim_hil_*`); `msg_get_error_messageA` is in
//! `message_export`, which the split build (`fjr-sim-hil-split`) leaves out.
//!
//! Handles are numbers (never addresses) looked up in one registry, so a stale or
//! foreign handle is `QERR_INVALID_CARD_HANDLE` / `QERR_INVALID_TASK_HANDLE`, never
//! undefined behaviour. A blocking read sleeps with the registry unlocked. No panic
//! crosses the C boundary: each function runs under `catch_unwind`.
#![allow(unsafe_code)]

use std::collections::HashMap;
use std::ffi::{c_char, c_void, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::{Mutex, MutexGuard};
use std::time::Instant;

use fjr_hw::quanser::errors::{
    QERR_BOARD_NOT_FOUND, QERR_BUFFER_IS_NULL, QERR_CARD_ARGUMENT_IS_NULL, QERR_INVALID_ARGUMENT,
    QERR_INVALID_CARD_HANDLE, QERR_INVALID_STATE, QERR_INVALID_TASK_HANDLE, QERR_TASK_ARGUMENT_IS_NULL,
    QERR_UNRECOGNIZED_BOARD_TYPE,
};

use crate::board::{parse_stall, Board, HilResult, ReadStep, SimStatus, CARD_TYPE, STALL_ENV, STRICT_ENV};

type Handle = *mut c_void;
type Key = (String, String);

/// Every board, and which board each card and task handle belongs to.
#[derive(Default)]
struct Registry {
    boards: HashMap<Key, Board>,
    cards: HashMap<u64, Key>,
    tasks: HashMap<u64, Key>,
    next: u64,
}

static REGISTRY: Mutex<Option<Registry>> = Mutex::new(None);

fn registry() -> MutexGuard<'static, Option<Registry>> {
    REGISTRY.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Runs `f` on the registry; `Err(code)` becomes `-code`; a panic becomes
/// `-QERR_INVALID_STATE`.
fn with<F: FnOnce(&mut Registry) -> HilResult<i32>>(f: F) -> i32 {
    let run = catch_unwind(AssertUnwindSafe(|| f(registry().get_or_insert_with(Registry::default))));
    match run {
        Ok(Ok(value)) => value,
        Ok(Err(code)) => -code,
        Err(_) => -QERR_INVALID_STATE,
    }
}

impl Registry {
    fn handle(&mut self) -> u64 {
        self.next += 1;
        self.next
    }

    fn card(&mut self, card: Handle) -> HilResult<(u64, &mut Board)> {
        let id = card as u64;
        let key = self.cards.get(&id).ok_or(QERR_INVALID_CARD_HANDLE)?;
        self.boards.get_mut(key).map(|b| (id, b)).ok_or(QERR_INVALID_CARD_HANDLE)
    }

    fn task(&mut self, task: Handle) -> HilResult<(u64, &mut Board)> {
        let id = task as u64;
        let key = self.tasks.get(&id).ok_or(QERR_INVALID_TASK_HANDLE)?;
        self.boards.get_mut(key).map(|b| (id, b)).ok_or(QERR_INVALID_TASK_HANDLE)
    }

    /// The board `key`, created (strict unless `$FJR_SIM_HIL_STRICT` is `0`; with the
    /// stall of `$FJR_SIM_HIL_STALL`) if new.
    fn board(&mut self, key: Key) -> HilResult<&mut Board> {
        if !self.boards.contains_key(&key) {
            let strict = std::env::var(STRICT_ENV).map_or(true, |v| v.trim() != "0");
            let mut board = Board::new(strict)?;
            board.set_stall(std::env::var(STALL_ENV).ok().as_deref().and_then(parse_stall));
            self.boards.insert(key.clone(), board);
        }
        self.boards.get_mut(&key).ok_or(QERR_BOARD_NOT_FOUND)
    }
}

/// The string at `p`.
///
/// # Safety
/// `p` is NULL or a NUL-terminated string live for the call.
unsafe fn string(p: *const c_char) -> HilResult<String> {
    if p.is_null() {
        return Err(QERR_INVALID_ARGUMENT);
    }
    // SAFETY: non-NULL and NUL-terminated by the caller's contract.
    Ok(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
}

/// `n` elements at `p` (empty if `n` is 0).
///
/// # Safety
/// `p` is NULL or points to `n` initialised elements live for the call.
unsafe fn slice<'a, T>(p: *const T, n: u32) -> HilResult<&'a [T]> {
    match (p.is_null(), n) {
        (_, 0) => Ok(&[]),
        (true, _) => Err(QERR_BUFFER_IS_NULL),
        // SAFETY: non-NULL, `n` elements by the caller's contract.
        (false, _) => Ok(unsafe { std::slice::from_raw_parts(p, n as usize) }),
    }
}

/// `hil_open(const char *card_type, const char *card_identifier, t_card *card)`.
///
/// # Safety
/// C contract of `hil.h`: NUL-terminated strings, `card` a valid out-pointer.
#[no_mangle]
pub unsafe extern "C" fn hil_open(card_type: *const c_char, card_id: *const c_char, card: *mut Handle) -> i32 {
    with(|r| {
        if card.is_null() {
            return Err(QERR_CARD_ARGUMENT_IS_NULL);
        }
        // SAFETY: the caller's contract.
        let (card_type, card_id) = unsafe { (string(card_type)?, string(card_id)?) };
        if card_type != CARD_TYPE {
            return Err(QERR_UNRECOGNIZED_BOARD_TYPE);
        }
        if card_id.is_empty() {
            return Err(QERR_BOARD_NOT_FOUND);
        }
        let id = r.handle();
        r.board((card_type.clone(), card_id.clone()))?.opened(id);
        r.cards.insert(id, (card_type, card_id));
        // SAFETY: `card` is a valid out-pointer (checked non-NULL).
        unsafe { *card = id as Handle };
        Ok(0)
    })
}

/// `hil_close(t_card card)`: deletes the card's tasks; the board carries on.
#[no_mangle]
pub extern "C" fn hil_close(card: Handle) -> i32 {
    with(|r| {
        let (id, board) = r.card(card)?;
        board.closed(id);
        r.cards.remove(&id);
        let Registry { boards, tasks, .. } = r;
        tasks.retain(|task, key| boards.get(key).is_some_and(|b| b.has_task(*task)));
        Ok(0)
    })
}

/// `hil_set_card_specific_options(t_card card, const char *options, size_t options_size)`.
///
/// # Safety
/// `options` points to `options_size` bytes (or is NUL-terminated within them).
#[no_mangle]
pub unsafe extern "C" fn hil_set_card_specific_options(card: Handle, options: *const c_char, size: usize) -> i32 {
    with(|r| {
        let (_, board) = r.card(card)?;
        // SAFETY: `size` bytes at `options` by the caller's contract.
        let bytes = unsafe { slice(options.cast::<u8>(), u32::try_from(size).map_err(|_| QERR_INVALID_ARGUMENT)?)? };
        let text = bytes.split(|&b| b == 0).next().unwrap_or(&[]);
        board.set_card_specific_options(&String::from_utf8_lossy(text)).map(|()| 0)
    })
}

/// `hil_set_analog_output_ranges(card, channels[], n, minimums[], maximums[])`.
///
/// # Safety
/// Each array holds `n` elements.
#[no_mangle]
pub unsafe extern "C" fn hil_set_analog_output_ranges(card: Handle, channels: *const u32, n: u32, min: *const f64, max: *const f64) -> i32 {
    with(|r| {
        let (_, board) = r.card(card)?;
        // SAFETY: `n` elements each, by the caller's contract.
        let (channels, min, max) = unsafe { (slice(channels, n)?, slice(min, n)?, slice(max, n)?) };
        board.set_analog_output_ranges(channels, min, max).map(|()| 0)
    })
}

/// `hil_set_encoder_counts(card, channels[], n, counts[])`.
///
/// # Safety
/// Each array holds `n` elements.
#[no_mangle]
pub unsafe extern "C" fn hil_set_encoder_counts(card: Handle, channels: *const u32, n: u32, counts: *const i32) -> i32 {
    with(|r| {
        let (_, board) = r.card(card)?;
        board.advance(Instant::now());
        // SAFETY: `n` elements each, by the caller's contract.
        let (channels, counts) = unsafe { (slice(channels, n)?, slice(counts, n)?) };
        board.set_encoder_counts(channels, counts).map(|()| 0)
    })
}

/// `hil_write_analog(card, channels[], n, volts[])`; blocks after writing if the
/// stall of `$FJR_SIM_HIL_STALL` is due (the registry unlocked meanwhile).
///
/// # Safety
/// Each array holds `n` elements.
#[no_mangle]
pub unsafe extern "C" fn hil_write_analog(card: Handle, channels: *const u32, n: u32, volts: *const f64) -> i32 {
    let mut stall = None;
    let result = with(|r| {
        let (_, board) = r.card(card)?;
        board.advance(Instant::now());
        // SAFETY: `n` elements each, by the caller's contract.
        let (channels, volts) = unsafe { (slice(channels, n)?, slice(volts, n)?) };
        board.write_analog(channels, volts)?;
        stall = board.write_stall();
        Ok(0)
    });
    if let Some(stall) = stall {
        std::thread::sleep(stall);
    }
    result
}

/// `hil_watchdog_set_analog_expiration_state(card, channels[], n, volts[])`.
///
/// # Safety
/// Each array holds `n` elements.
#[no_mangle]
pub unsafe extern "C" fn hil_watchdog_set_analog_expiration_state(card: Handle, channels: *const u32, n: u32, volts: *const f64) -> i32 {
    with(|r| {
        let (_, board) = r.card(card)?;
        // SAFETY: `n` elements each, by the caller's contract.
        let (channels, volts) = unsafe { (slice(channels, n)?, slice(volts, n)?) };
        board.set_analog_expiration(channels, volts).map(|()| 0)
    })
}

/// `hil_watchdog_set_digital_expiration_state(card, channels[], n, states[])`.
///
/// # Safety
/// Each array holds `n` elements (`t_digital_state`s as C `int`).
#[no_mangle]
pub unsafe extern "C" fn hil_watchdog_set_digital_expiration_state(card: Handle, channels: *const u32, n: u32, states: *const i32) -> i32 {
    with(|r| {
        let (_, board) = r.card(card)?;
        // SAFETY: `n` elements each, by the caller's contract.
        let (channels, states) = unsafe { (slice(channels, n)?, slice(states, n)?) };
        board.set_digital_expiration(channels, states).map(|()| 0)
    })
}

/// `hil_watchdog_start(card, t_double timeout)`.
#[no_mangle]
pub extern "C" fn hil_watchdog_start(card: Handle, timeout: f64) -> i32 {
    with(|r| {
        let now = Instant::now();
        let (_, board) = r.card(card)?;
        board.advance(now);
        board.watchdog_start(timeout, now).map(|()| 0)
    })
}

/// `hil_watchdog_reload(card)`: 1 reloaded, 0 had expired.
#[no_mangle]
pub extern "C" fn hil_watchdog_reload(card: Handle) -> i32 {
    with(|r| r.card(card)?.1.watchdog_reload(Instant::now()))
}

/// `hil_watchdog_is_expired(card)`.
#[no_mangle]
pub extern "C" fn hil_watchdog_is_expired(card: Handle) -> i32 {
    with(|r| Ok(r.card(card)?.1.watchdog_is_expired(Instant::now())))
}

/// `hil_watchdog_stop(card)`.
#[no_mangle]
pub extern "C" fn hil_watchdog_stop(card: Handle) -> i32 {
    with(|r| {
        r.card(card)?.1.watchdog_stop(Instant::now());
        Ok(0)
    })
}

/// `hil_watchdog_clear(card)`.
#[no_mangle]
pub extern "C" fn hil_watchdog_clear(card: Handle) -> i32 {
    with(|r| {
        r.card(card)?.1.watchdog_clear(Instant::now());
        Ok(0)
    })
}

/// `hil_task_create_encoder_reader(card, samples_in_buffer, channels[], n, t_task *task)`.
///
/// # Safety
/// `channels` holds `n` elements; `task` is a valid out-pointer.
#[no_mangle]
pub unsafe extern "C" fn hil_task_create_encoder_reader(card: Handle, buffer: u32, channels: *const u32, n: u32, task: *mut Handle) -> i32 {
    with(|r| {
        if task.is_null() {
            return Err(QERR_TASK_ARGUMENT_IS_NULL);
        }
        let id = r.handle();
        let (card_id, board) = r.card(card)?;
        // SAFETY: `n` elements by the caller's contract.
        let channels = unsafe { slice(channels, n)? };
        board.create_encoder_reader(id, card_id, buffer, channels)?;
        let key = r.cards.get(&card_id).cloned().ok_or(QERR_INVALID_CARD_HANDLE)?;
        r.tasks.insert(id, key);
        // SAFETY: valid out-pointer (checked non-NULL).
        unsafe { *task = id as Handle };
        Ok(0)
    })
}

/// `hil_task_create_reader(card, samples_in_buffer, analog[], n_analog, encoders[],
/// n_encoders, digital[], n_digital, other[], n_other, t_task *task)`: encoders and
/// digital inputs (no analog or other inputs are simulated: `QERR_INVALID_ARGUMENT`).
///
/// # Safety
/// Each array holds its count of elements; `task` is a valid out-pointer.
#[no_mangle]
#[allow(clippy::too_many_arguments)] // hil.h's signature
pub unsafe extern "C" fn hil_task_create_reader(
    card: Handle,
    buffer: u32,
    _analog: *const u32,
    n_analog: u32,
    encoders: *const u32,
    n_encoders: u32,
    digital: *const u32,
    n_digital: u32,
    _other: *const u32,
    n_other: u32,
    task: *mut Handle,
) -> i32 {
    with(|r| {
        if task.is_null() {
            return Err(QERR_TASK_ARGUMENT_IS_NULL);
        }
        if n_analog != 0 || n_other != 0 {
            return Err(QERR_INVALID_ARGUMENT);
        }
        let id = r.handle();
        let (card_id, board) = r.card(card)?;
        // SAFETY: each array holds its count by the caller's contract.
        let (encoders, digital) = unsafe { (slice(encoders, n_encoders)?, slice(digital, n_digital)?) };
        board.create_reader(id, card_id, buffer, encoders, digital)?;
        let key = r.cards.get(&card_id).cloned().ok_or(QERR_INVALID_CARD_HANDLE)?;
        r.tasks.insert(id, key);
        // SAFETY: valid out-pointer (checked non-NULL).
        unsafe { *task = id as Handle };
        Ok(0)
    })
}

/// `hil_task_start(task, t_clock clock, t_double frequency, t_uint32 num_samples)`.
#[no_mangle]
pub extern "C" fn hil_task_start(task: Handle, clock: i32, frequency: f64, _num_samples: u32) -> i32 {
    with(|r| {
        let (id, board) = r.task(task)?;
        board.task_start(id, clock, frequency, Instant::now()).map(|()| 0)
    })
}

/// `hil_task_read_encoder(task, t_uint32 num_samples, t_int32 buffer[])`: blocks
/// until the samples are latched; the number read (0: the task has stopped).
///
/// # Safety
/// `buffer` holds `num_samples` × the task's channel count elements.
#[no_mangle]
pub unsafe extern "C" fn hil_task_read_encoder(task: Handle, samples: u32, buffer: *mut i32) -> i32 {
    // SAFETY: the caller's contract; no digital lines are read.
    unsafe { read(task, samples, buffer, std::ptr::null_mut(), false) }
}

/// `hil_task_read(task, num_samples, t_double analog[], t_int32 encoder[], t_boolean
/// digital[], t_double other[])`: as `hil_task_read_encoder`, with the task's digital
/// inputs into `digital` (the analog and other buffers are not touched: the board
/// simulates none).
///
/// # Safety
/// `encoder` and `digital` hold `num_samples` × the task's encoder channels and
/// digital lines.
#[no_mangle]
pub unsafe extern "C" fn hil_task_read(task: Handle, samples: u32, _analog: *mut f64, encoder: *mut i32, digital: *mut c_char, _other: *mut f64) -> i32 {
    // SAFETY: the caller's contract.
    unsafe { read(task, samples, encoder, digital, true) }
}

/// The blocking read of both: with `with_digital`, into `digital` too.
///
/// # Safety
/// As `hil_task_read`.
unsafe fn read(task: Handle, samples: u32, buffer: *mut i32, digital: *mut c_char, with_digital: bool) -> i32 {
    loop {
        let mut wait = None;
        let result = with(|r| {
            let (id, board) = r.task(task)?;
            let (channels, lines) = board.task_channels(id)?;
            if buffer.is_null() || (with_digital && lines > 0 && digital.is_null()) {
                return Err(QERR_BUFFER_IS_NULL);
            }
            let len = (samples as usize).checked_mul(channels).ok_or(QERR_INVALID_ARGUMENT)?;
            let digital_len = if with_digital { (samples as usize).checked_mul(lines).ok_or(QERR_INVALID_ARGUMENT)? } else { 0 };
            // SAFETY: `len` elements at `buffer` by the caller's contract (non-NULL).
            let out = unsafe { std::slice::from_raw_parts_mut(buffer, len) };
            let inputs: &mut [c_char] = match digital_len {
                0 => &mut [],
                // SAFETY: `digital_len` elements at `digital` by the caller's contract (non-NULL).
                n => unsafe { std::slice::from_raw_parts_mut(digital, n) },
            };
            match board.task_read(id, samples, out, inputs, Instant::now())? {
                ReadStep::Done(n) => Ok(n),
                ReadStep::WaitUntil(at) => {
                    wait = Some(at);
                    Ok(0)
                }
            }
        });
        match wait {
            Some(at) => std::thread::sleep(at.saturating_duration_since(Instant::now())),
            None => return result,
        }
    }
}

/// `hil_task_stop(task)`.
#[no_mangle]
pub extern "C" fn hil_task_stop(task: Handle) -> i32 {
    with(|r| {
        let (id, board) = r.task(task)?;
        board.task_stop(id, Instant::now()).map(|()| 0)
    })
}

/// `hil_task_delete(task)`.
#[no_mangle]
pub extern "C" fn hil_task_delete(task: Handle) -> i32 {
    with(|r| {
        let (id, board) = r.task(task)?;
        board.task_delete(id)?;
        r.tasks.remove(&id);
        Ok(0)
    })
}

/// The board `card_type`/`card_id` (created if new).
///
/// # Safety
/// Both strings are NUL-terminated.
unsafe fn control_board(r: &mut Registry, card_type: *const c_char, card_id: *const c_char) -> HilResult<&mut Board> {
    // SAFETY: the caller's contract.
    let key = unsafe { (string(card_type)?, string(card_id)?) };
    if key.0 != CARD_TYPE {
        return Err(QERR_UNRECOGNIZED_BOARD_TYPE);
    }
    r.board(key)
}

/// Control: the state of board `card_type`/`card_id` into `*status`.
///
/// # Safety
/// NUL-terminated strings; `status` a valid out-pointer.
#[no_mangle]
pub unsafe extern "C" fn fjr_sim_hil_status(card_type: *const c_char, card_id: *const c_char, status: *mut SimStatus) -> i32 {
    with(|r| {
        if status.is_null() {
            return Err(QERR_BUFFER_IS_NULL);
        }
        // SAFETY: the caller's contract.
        let board = unsafe { control_board(r, card_type, card_id)? };
        let s = board.status(Instant::now());
        // SAFETY: valid out-pointer (checked non-NULL).
        unsafe { *status = s };
        Ok(0)
    })
}

/// Control: strict mode on (`strict` ≠ 0) or off for the board.
///
/// # Safety
/// NUL-terminated strings.
#[no_mangle]
pub unsafe extern "C" fn fjr_sim_hil_set_strict(card_type: *const c_char, card_id: *const c_char, strict: i32) -> i32 {
    with(|r| {
        // SAFETY: the caller's contract.
        unsafe { control_board(r, card_type, card_id)? }.set_strict(strict != 0);
        Ok(0)
    })
}

/// Control: stops every task of the board, as another thread's `hil_task_stop` would.
///
/// # Safety
/// NUL-terminated strings.
#[no_mangle]
pub unsafe extern "C" fn fjr_sim_hil_stop_tasks(card_type: *const c_char, card_id: *const c_char) -> i32 {
    with(|r| {
        // SAFETY: the caller's contract.
        unsafe { control_board(r, card_type, card_id)? }.stop_tasks(Instant::now());
        Ok(0)
    })
}

/// Control: digital input `line`'s wire cut (`cut` ≠ 0: it reads 0, as a broken or
/// unconnected limit switch does) or reconnected.
///
/// # Safety
/// NUL-terminated strings.
#[no_mangle]
pub unsafe extern "C" fn fjr_sim_hil_cut_input(card_type: *const c_char, card_id: *const c_char, line: u32, cut: i32) -> i32 {
    with(|r| {
        // SAFETY: the caller's contract.
        unsafe { control_board(r, card_type, card_id)? }.set_disconnected(line, cut != 0).map(|()| 0)
    })
}

/// Control: the process holding the board died — its cards and tasks are gone (their
/// handles invalid), the board and its watchdog carry on.
///
/// # Safety
/// NUL-terminated strings.
#[no_mangle]
pub unsafe extern "C" fn fjr_sim_hil_crash(card_type: *const c_char, card_id: *const c_char) -> i32 {
    with(|r| {
        // SAFETY: the caller's contract.
        let key = unsafe { (string(card_type)?, string(card_id)?) };
        // SAFETY: the caller's contract.
        unsafe { control_board(r, card_type, card_id)? }.crash(Instant::now());
        r.cards.retain(|_, k| *k != key);
        r.tasks.retain(|_, k| *k != key);
        Ok(0)
    })
}

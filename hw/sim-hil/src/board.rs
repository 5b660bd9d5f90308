//! The simulated Q8-USB: boards, their encoder-reader tasks and watchdog, in safe
//! Rust; `exports` puts the C API on top. Errors are Quanser's codes, positive
//! (`Err(QERR_…)`); the C layer negates them.
//!
//! Where each rule comes from:
//!
//! - Channels and ranges: a Q8-USB has 8 encoders, 8 analog outputs (±10 V) and 8
//!   digital outputs; other channel numbers are `QERR_INVALID_*_CHANNEL`.
//! - Expiration states (`hil.h`, `hil_watchdog_set_*_expiration_state`): a Q8-series
//!   board can only reset analog outputs to 0 V (`QERR_ANALOG_EXPIRATION_STATE_NOT_ZERO`)
//!   and digital outputs to tristate (`QERR_DIGITAL_EXPIRATION_STATE_NOT_TRISTATE`),
//!   and only all together: starting the watchdog with some but not all configured is
//!   `QERR_Q8_SERIES_EXPIRATIONS_NOT_CONFIGURED` (`quanser_errors.h`); with none
//!   configured the outputs are not changed on expiry.
//! - Expiry (`hil.h`, `hil_watchdog_clear`): the board sets the outputs to their
//!   expiration states and "prevents further access to the hardware" until cleared:
//!   writes, encoder-count and range settings and `hil_watchdog_start` are refused
//!   (`hil.h` names no code for it; this library answers `QERR_INVALID_STATE`).
//!   Encoder reads continue (Quanser reloads the watchdog *after* reading).
//!   `hil_watchdog_reload` returns 0 once expired, 1 otherwise; `hil_watchdog_stop`
//!   does not clear an expiry.
//! - Reader task (`hil.h`, `hil_task_set_buffer_overflow_mode`, and Quanser's examples'
//!   `while (samples_read > 0)`): see the crate docs; after `QERR_BUFFER_OVERFLOW`
//!   "the task should be stopped".
//! - Update rate: the Q8-USB samples at most at 1 kHz unless the card-specific option
//!   `update_rate=fast` is set; `hil_task_start` above that is
//!   `QERR_CLOCK_FREQUENCY_TOO_HIGH`.
//!
//! Strict mode adds, as errors (`QERR_INVALID_STATE` unless said), what Quanser
//! documents as invalid but a card may tolerate:
//! - `hil_watchdog_start` before any expiration state is set (`hil.h`: it "should only
//!   be called after the expiration states have been configured"):
//!   `QERR_Q8_SERIES_EXPIRATIONS_NOT_CONFIGURED`;
//! - reading a task that was never started (lenient: 0 samples);
//! - reading again after `QERR_BUFFER_OVERFLOW` without stopping the task (lenient:
//!   the overflow again);
//! - `hil_watchdog_reload` of a watchdog that is not running (lenient: 1).

use std::collections::VecDeque;
use std::ffi::c_char;
use std::time::{Duration, Instant};

use fjr_hw::quanser::abi::{
    DIGITAL_STATE_HIGH, DIGITAL_STATE_LOW, DIGITAL_STATE_NO_CHANGE, DIGITAL_STATE_TRISTATE, HARDWARE_CLOCK_0,
    Q8_USB_ANALOG_OUTPUTS, Q8_USB_ANALOG_RANGE, Q8_USB_DIGITAL_INPUTS, Q8_USB_DIGITAL_OUTPUTS, Q8_USB_ENCODERS,
    Q8_USB_NORMAL_MAX_HZ, UPDATE_RATE_FAST, UPDATE_RATE_NORMAL,
};
use fjr_hw::quanser::errors::*;
use fjr_hw::testing::{TwoMassParams, TwoMassRig};
use fjr_hw::{RawCommand, RigCalibration, SimulatedRig};

/// A HIL result: `Err` is a (positive) Quanser error code.
pub type HilResult<T> = Result<T, i32>;

const ENCODERS: usize = Q8_USB_ENCODERS as usize;
const ANALOG: usize = Q8_USB_ANALOG_OUTPUTS as usize;
const DIGITAL: usize = Q8_USB_DIGITAL_OUTPUTS as usize;
const DIGITAL_IN: usize = Q8_USB_DIGITAL_INPUTS as usize;
/// Joints of the simulated rig.
const JOINTS: usize = 2;

/// The card type this library simulates.
pub const CARD_TYPE: &str = "q8_usb";
/// The environment variable read when a board is first opened: `0` turns strict
/// mode off for it.
pub const STRICT_ENV: &str = "FJR_SIM_HIL_STRICT";
/// The environment variable read when a board is first opened: `CALLS:MS` makes its
/// `CALLS`-th `hil_write_analog` block for `MS` ms after writing (a stalled USB
/// transfer, or a host that stopped scheduling the loop), for tests of the watchdog
/// through a whole program.
pub const STALL_ENV: &str = "FJR_SIM_HIL_STALL";

/// A board's state as the control API reports it (`fjr_sim_hil_status`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SimStatus {
    /// 1 if strict mode is on.
    pub strict: i32,
    /// Cards (handles from `hil_open`) open on the board.
    pub open_cards: u32,
    /// 1 if the watchdog is running.
    pub watchdog_running: i32,
    /// 1 if the watchdog has expired and not been cleared.
    pub watchdog_expired: i32,
    /// Watchdog expiries so far.
    pub watchdog_trips: u32,
    /// The analog outputs just before the last expiry cut them.
    pub analog_before_trip: [f64; ANALOG],
    /// The analog outputs now, volts.
    pub analog: [f64; ANALOG],
    /// The digital outputs now (`t_digital_state`).
    pub digital: [i32; DIGITAL],
    /// Each analog output's range as set by `hil_set_analog_output_ranges`, minimum,
    /// volts (0 if never set; the DAC then has the board's ±10 V).
    pub analog_min: [f64; ANALOG],
    /// Each analog output's range as set, maximum, volts (0 if never set).
    pub analog_max: [f64; ANALOG],
    /// Bit `c` set: analog output `c` has an expiration state.
    pub analog_expirations: u32,
    /// Bit `c` set: digital output `c` has an expiration state.
    pub digital_expirations: u32,
    /// 1 if `update_rate=fast` is set.
    pub update_rate_fast: i32,
    /// The buffer, in samples, of the last task created.
    pub task_buffer_samples: u32,
    /// 1 if a task is running.
    pub task_running: i32,
    /// Samples latched by the running (or last) task.
    pub samples_latched: u64,
    /// Buffer overflows so far.
    pub overflows: u32,
    /// Calls strict mode refused so far.
    pub strict_violations: u32,
    /// The rig's exact link angles, rad.
    pub link_angle: [f64; JOINTS],
    /// Bit `l` set: digital input `l` reads 1 now (the limit switches: joint *j*'s
    /// negative end on input 2*j*, its positive end on 2*j* + 1, 1 = pressed).
    pub digital_inputs: u32,
}

/// The board's watchdog.
#[derive(Debug)]
struct Watchdog {
    /// The timeout while running.
    timeout: Option<Duration>,
    deadline: Instant,
    expired: bool,
    /// Whether expiry sets the outputs to their expiration states (all configured).
    cuts: bool,
}

/// An encoder-reader task.
#[derive(Debug)]
struct Task {
    card: u64,
    channels: Vec<u32>,
    /// Digital inputs read with the encoders (`hil_task_create_reader`).
    lines: Vec<u32>,
    capacity: usize,
    period: Duration,
    /// Set by `hil_task_start`.
    started: Option<Instant>,
    latched: u64,
    fifo: VecDeque<([i32; ENCODERS], [bool; DIGITAL_IN])>,
    overflowed: bool,
    overflow_reported: bool,
    stopped: bool,
}

impl Task {
    fn running(&self) -> bool {
        self.started.is_some() && !self.stopped
    }
}

/// What a read found.
#[derive(Debug, PartialEq)]
pub enum ReadStep {
    /// The samples were copied: this many.
    Done(i32),
    /// Not yet latched: try again at this instant.
    WaitUntil(Instant),
}

/// One simulated Q8-USB.
#[derive(Debug)]
pub struct Board {
    strict: bool,
    rig: TwoMassRig<JOINTS>,
    offsets: [i64; ENCODERS],
    analog: [f64; ANALOG],
    ranges: [Option<(f64, f64)>; ANALOG],
    digital: [i32; DIGITAL],
    analog_expiration: [Option<f64>; ANALOG],
    digital_expiration: [Option<i32>; DIGITAL],
    fast: bool,
    watchdog: Watchdog,
    tasks: Vec<(u64, Task)>,
    open_cards: Vec<u64>,
    trips: u32,
    analog_before_trip: [f64; ANALOG],
    overflows: u32,
    violations: u32,
    last_buffer: u32,
    /// Digital inputs whose wire is cut: they read 0.
    disconnected: u32,
    /// `hil_write_analog` calls left before the stall, and the stall ([`STALL_ENV`]).
    stall: Option<(u64, Duration)>,
}

/// `Err(code)` if `channel` is not below `count`.
fn channel(channel: u32, count: usize, code: i32) -> HilResult<usize> {
    usize::try_from(channel).ok().filter(|&c| c < count).ok_or(code)
}

/// `CALLS:MS` (see [`STALL_ENV`]).
pub fn parse_stall(text: &str) -> Option<(u64, Duration)> {
    let (calls, ms) = text.trim().split_once(':')?;
    Some((calls.parse().ok().filter(|&c| c > 0)?, Duration::from_millis(ms.parse().ok()?)))
}

impl Board {
    /// A board at rest: outputs at 0 V and low, the rig at zero; `strict` as given.
    pub fn new(strict: bool) -> HilResult<Self> {
        let calibration = RigCalibration::quanser_2dof().map_err(|_| QERR_BOARD_NOT_FOUND)?;
        let now = Instant::now();
        Ok(Self {
            strict,
            rig: TwoMassRig::new(calibration, TwoMassParams::default()),
            offsets: [0; ENCODERS],
            analog: [0.0; ANALOG],
            ranges: [None; ANALOG],
            digital: [DIGITAL_STATE_LOW; DIGITAL],
            analog_expiration: [None; ANALOG],
            digital_expiration: [None; DIGITAL],
            fast: false,
            watchdog: Watchdog {
                timeout: None,
                deadline: now,
                expired: false,
                cuts: false,
            },
            tasks: Vec::new(),
            open_cards: Vec::new(),
            trips: 0,
            analog_before_trip: [0.0; ANALOG],
            overflows: 0,
            violations: 0,
            last_buffer: 0,
            disconnected: 0,
            stall: None,
        })
    }

    /// Arms the stall of [`STALL_ENV`]: the `calls`-th write blocks for `duration`.
    pub fn set_stall(&mut self, stall: Option<(u64, Duration)>) {
        self.stall = stall;
    }

    /// Cuts (or reconnects) digital input `line`'s wire: it reads 0 while cut.
    pub fn set_disconnected(&mut self, line: u32, cut: bool) -> HilResult<()> {
        let bit = 1u32 << channel(line, DIGITAL_IN, QERR_INVALID_DIGITAL_INPUT_CHANNEL)?;
        self.disconnected = if cut { self.disconnected | bit } else { self.disconnected & !bit };
        Ok(())
    }

    /// Sets strict mode.
    pub fn set_strict(&mut self, strict: bool) {
        self.strict = strict;
    }

    /// A strict-mode refusal with `code`, counted; `Ok(lenient)` when not strict.
    fn strict_or<T>(&mut self, code: i32, lenient: T) -> HilResult<T> {
        if self.strict {
            self.violations += 1;
            Err(code)
        } else {
            Ok(lenient)
        }
    }

    /// Refused while the watchdog is expired (`hil.h`: no access until cleared).
    fn require_access(&self) -> HilResult<()> {
        if self.watchdog.expired {
            Err(QERR_INVALID_STATE)
        } else {
            Ok(())
        }
    }

    /// A card `id` was opened on this board.
    pub fn opened(&mut self, card: u64) {
        self.open_cards.push(card);
    }

    /// Card `id` closed: its tasks are deleted (stopped first).
    pub fn closed(&mut self, card: u64) {
        self.open_cards.retain(|&c| c != card);
        self.tasks.retain(|(_, t)| t.card != card);
    }

    /// Brings the board up to `now`: latches every sample due, stepping the rig one
    /// period per sample under the outputs held, and fires the watchdog when due.
    pub fn advance(&mut self, now: Instant) {
        let Some(index) = self.tasks.iter().position(|(_, t)| t.running() && !t.overflowed) else {
            self.poll_watchdog(now);
            return;
        };
        loop {
            let (due, first) = {
                let task = &self.tasks[index].1;
                let Some(started) = task.started else { break };
                let Some(offset) = task.period.checked_mul(u32::try_from(task.latched).unwrap_or(u32::MAX)) else {
                    break;
                };
                (started + offset, task.latched == 0)
            };
            if due > now {
                break;
            }
            self.poll_watchdog(due);
            if !first {
                let volts: [f32; JOINTS] = core::array::from_fn(|j| self.analog[j] as f32);
                let period = self.tasks[index].1.period.as_secs_f64();
                self.rig.step(&RawCommand { volts }, period);
            }
            let sample = (self.counts(), self.digital_inputs());
            let task = &mut self.tasks[index].1;
            if task.fifo.len() >= task.capacity {
                task.overflowed = true;
                self.overflows += 1;
                break;
            }
            task.fifo.push_back(sample);
            task.latched += 1;
        }
        self.poll_watchdog(now);
    }

    /// Fires the watchdog if its deadline is at or before `at`.
    fn poll_watchdog(&mut self, at: Instant) {
        let w = &mut self.watchdog;
        if w.timeout.is_some() && !w.expired && w.deadline <= at {
            w.expired = true;
            w.timeout = None;
            self.trips += 1;
            self.analog_before_trip = self.analog;
            if w.cuts {
                for (out, state) in self.analog.iter_mut().zip(&self.analog_expiration) {
                    *out = state.unwrap_or(*out);
                }
                for (out, state) in self.digital.iter_mut().zip(&self.digital_expiration) {
                    *out = state.unwrap_or(*out);
                }
            }
        }
    }

    /// Every encoder's count now: the rig's counts on channels 0–3 (links, motors),
    /// 0 elsewhere, plus what `hil_set_encoder_counts` set.
    fn counts(&self) -> [i32; ENCODERS] {
        let s = self.rig.sample();
        let raw = [s.link_counts[0], s.link_counts[1], s.motor_counts[0], s.motor_counts[1], 0, 0, 0, 0];
        core::array::from_fn(|c| (i64::from(raw[c]) + self.offsets[c]) as i32)
    }

    /// Every digital input now: the rig's limit switches on inputs 0–3 (joint *j*'s
    /// negative end on 2*j*, positive on 2*j* + 1; 1 = pressed), 0 elsewhere and on a
    /// cut wire.
    fn digital_inputs(&self) -> [bool; DIGITAL_IN] {
        let limits = self.rig.sample().limits;
        core::array::from_fn(|line| {
            let pressed = match (line / 2, line % 2) {
                (j, 0) if j < JOINTS => limits[j].negative(),
                (j, _) if j < JOINTS => limits[j].positive(),
                _ => false,
            };
            pressed && self.disconnected & (1 << line) == 0
        })
    }

    /// `hil_set_card_specific_options`: `update_rate=normal|fast`; other well-formed
    /// `key=value` options are accepted and have no effect here; malformed ones are
    /// refused.
    pub fn set_card_specific_options(&mut self, options: &str) -> HilResult<()> {
        for option in options.split(';').map(str::trim).filter(|o| !o.is_empty()) {
            let (key, value) = option.split_once('=').ok_or(QERR_CARD_SPECIFIC_OPTION_NOT_RECOGNIZED)?;
            if key == "update_rate" {
                self.fast = match option {
                    o if o == UPDATE_RATE_FAST => true,
                    o if o == UPDATE_RATE_NORMAL => false,
                    _ => return Err(QERR_CARD_SPECIFIC_OPTION_VALUE_NOT_RECOGNIZED),
                };
            } else if value.is_empty() {
                return Err(QERR_CARD_SPECIFIC_OPTION_VALUE_NOT_RECOGNIZED);
            }
        }
        Ok(())
    }

    /// `hil_set_analog_output_ranges`: within ±10 V, non-empty.
    pub fn set_analog_output_ranges(&mut self, channels: &[u32], min: &[f64], max: &[f64]) -> HilResult<()> {
        self.require_access()?;
        for ((&c, &lo), &hi) in channels.iter().zip(min).zip(max) {
            let c = channel(c, ANALOG, QERR_INVALID_ANALOG_OUTPUT_CHANNEL)?;
            let (board_lo, board_hi) = Q8_USB_ANALOG_RANGE;
            if !(lo.is_finite() && hi.is_finite() && board_lo <= lo && lo < hi && hi <= board_hi) {
                return Err(QERR_INVALID_ANALOG_OUTPUT_RANGE);
            }
            self.ranges[c] = Some((lo, hi));
        }
        Ok(())
    }

    /// `hil_set_encoder_counts`.
    pub fn set_encoder_counts(&mut self, channels: &[u32], counts: &[i32]) -> HilResult<()> {
        self.require_access()?;
        let now = self.counts();
        for (&c, &value) in channels.iter().zip(counts) {
            let c = channel(c, ENCODERS, QERR_INVALID_ENCODER_INPUT_CHANNEL)?;
            self.offsets[c] += i64::from(value) - i64::from(now[c]);
        }
        Ok(())
    }

    /// How long this write blocks after writing: the armed stall when its call comes.
    pub fn write_stall(&mut self) -> Option<Duration> {
        let (left, stall) = self.stall.as_mut()?;
        *left -= 1;
        (*left == 0).then_some(*stall).inspect(|_| self.stall = None)
    }

    /// `hil_write_analog`: each value clipped to its channel's range (the DAC
    /// saturates); refused while the watchdog is expired.
    pub fn write_analog(&mut self, channels: &[u32], volts: &[f64]) -> HilResult<()> {
        self.require_access()?;
        for &c in channels {
            channel(c, ANALOG, QERR_INVALID_ANALOG_OUTPUT_CHANNEL)?;
        }
        if volts.iter().any(|v| !v.is_finite()) {
            return Err(QERR_INVALID_ARGUMENT);
        }
        for (&c, &v) in channels.iter().zip(volts) {
            let (lo, hi) = self.ranges[c as usize].unwrap_or(Q8_USB_ANALOG_RANGE);
            self.analog[c as usize] = v.clamp(lo, hi);
        }
        Ok(())
    }

    /// `hil_watchdog_set_analog_expiration_state`: 0 V only.
    pub fn set_analog_expiration(&mut self, channels: &[u32], volts: &[f64]) -> HilResult<()> {
        for (&c, &v) in channels.iter().zip(volts) {
            let c = channel(c, ANALOG, QERR_INVALID_ANALOG_OUTPUT_CHANNEL)?;
            if v != 0.0 {
                return Err(QERR_ANALOG_EXPIRATION_STATE_NOT_ZERO);
            }
            self.analog_expiration[c] = Some(v);
        }
        Ok(())
    }

    /// `hil_watchdog_set_digital_expiration_state`: tristate only.
    pub fn set_digital_expiration(&mut self, channels: &[u32], states: &[i32]) -> HilResult<()> {
        for (&c, &s) in channels.iter().zip(states) {
            let c = channel(c, DIGITAL, QERR_INVALID_DIGITAL_OUTPUT_CHANNEL)?;
            match s {
                DIGITAL_STATE_TRISTATE => self.digital_expiration[c] = Some(s),
                DIGITAL_STATE_LOW | DIGITAL_STATE_HIGH | DIGITAL_STATE_NO_CHANGE => {
                    return Err(QERR_DIGITAL_EXPIRATION_STATE_NOT_TRISTATE)
                }
                _ => return Err(QERR_HIL_INVALID_DIGITAL_STATE),
            }
        }
        Ok(())
    }

    /// `hil_watchdog_start`.
    pub fn watchdog_start(&mut self, timeout_s: f64, now: Instant) -> HilResult<()> {
        let timeout = Duration::try_from_secs_f64(timeout_s).ok().filter(|t| !t.is_zero()).ok_or(QERR_INVALID_ARGUMENT)?;
        self.require_access()?;
        let analog = self.analog_expiration.iter().filter(|s| s.is_some()).count();
        let digital = self.digital_expiration.iter().filter(|s| s.is_some()).count();
        let cuts = match (analog, digital) {
            (ANALOG, DIGITAL) => true,
            (0, 0) => self.strict_or(QERR_Q8_SERIES_EXPIRATIONS_NOT_CONFIGURED, false)?,
            _ => return Err(QERR_Q8_SERIES_EXPIRATIONS_NOT_CONFIGURED),
        };
        self.watchdog = Watchdog {
            timeout: Some(timeout),
            deadline: now + timeout,
            expired: false,
            cuts,
        };
        Ok(())
    }

    /// `hil_watchdog_reload`: 1 reloaded, 0 had expired.
    pub fn watchdog_reload(&mut self, now: Instant) -> HilResult<i32> {
        self.advance(now);
        if self.watchdog.expired {
            return Ok(0);
        }
        match self.watchdog.timeout {
            Some(timeout) => {
                self.watchdog.deadline = now + timeout;
                Ok(1)
            }
            None => self.strict_or(QERR_INVALID_STATE, 1),
        }
    }

    /// `hil_watchdog_is_expired`.
    pub fn watchdog_is_expired(&mut self, now: Instant) -> i32 {
        self.advance(now);
        i32::from(self.watchdog.expired)
    }

    /// `hil_watchdog_stop`: stops the timer; an expiry stays until cleared.
    pub fn watchdog_stop(&mut self, now: Instant) {
        self.advance(now);
        self.watchdog.timeout = None;
    }

    /// `hil_watchdog_clear`: access restored; the timer stays stopped if it had fired.
    pub fn watchdog_clear(&mut self, now: Instant) {
        self.advance(now);
        self.watchdog.expired = false;
    }

    /// `hil_task_create_encoder_reader`: task `id` on `card`.
    pub fn create_encoder_reader(&mut self, id: u64, card: u64, buffer: u32, channels: &[u32]) -> HilResult<()> {
        self.create_reader(id, card, buffer, channels, &[])
    }

    /// `hil_task_create_reader` of encoders `channels` and digital inputs `lines`
    /// (this board simulates no analog or other inputs: the C layer refuses them).
    pub fn create_reader(&mut self, id: u64, card: u64, buffer: u32, channels: &[u32], lines: &[u32]) -> HilResult<()> {
        if buffer == 0 {
            return Err(QERR_INVALID_NUMBER_OF_SAMPLES_IN_BUFFER);
        }
        if channels.is_empty() || channels.len() > ENCODERS || lines.len() > DIGITAL_IN {
            return Err(QERR_INVALID_ARGUMENT);
        }
        for &c in channels {
            channel(c, ENCODERS, QERR_INVALID_ENCODER_INPUT_CHANNEL)?;
        }
        for &l in lines {
            channel(l, DIGITAL_IN, QERR_INVALID_DIGITAL_INPUT_CHANNEL)?;
        }
        self.last_buffer = buffer;
        self.tasks.push((
            id,
            Task {
                card,
                channels: channels.to_vec(),
                lines: lines.to_vec(),
                capacity: buffer as usize,
                period: Duration::ZERO,
                started: None,
                latched: 0,
                fifo: VecDeque::with_capacity(buffer as usize),
                overflowed: false,
                overflow_reported: false,
                stopped: false,
            },
        ));
        Ok(())
    }

    /// Whether task `id` exists on this board.
    pub fn has_task(&self, id: u64) -> bool {
        self.tasks.iter().any(|(t, _)| *t == id)
    }

    /// The encoder channel and digital line counts of task `id`.
    pub fn task_channels(&mut self, id: u64) -> HilResult<(usize, usize)> {
        let task = self.task(id)?;
        Ok((task.channels.len(), task.lines.len()))
    }

    fn task(&mut self, id: u64) -> HilResult<&mut Task> {
        self.tasks.iter_mut().find(|(t, _)| *t == id).map(|(_, t)| t).ok_or(QERR_INVALID_TASK_HANDLE)
    }

    /// `hil_task_start` on `clock` at `frequency` Hz (`num_samples` is not limited: the
    /// backend runs until stopped).
    pub fn task_start(&mut self, id: u64, clock: i32, frequency: f64, now: Instant) -> HilResult<()> {
        if clock != HARDWARE_CLOCK_0 {
            return Err(QERR_CLOCK_NOT_SUPPORTED);
        }
        if !(frequency.is_finite() && frequency > 0.0) {
            return Err(QERR_CLOCK_FREQUENCY_NOT_POSITIVE);
        }
        if frequency > Q8_USB_NORMAL_MAX_HZ && !self.fast {
            return Err(QERR_CLOCK_FREQUENCY_TOO_HIGH);
        }
        if self.tasks.iter().any(|(t, task)| *t != id && task.running()) {
            return Err(QERR_HARDWARE_CLOCK_IN_USE);
        }
        let task = self.task(id)?;
        if task.started.is_some() {
            return Err(QERR_INVALID_STATE);
        }
        task.period = Duration::from_secs_f64(1.0 / frequency);
        task.started = Some(now);
        task.stopped = false;
        Ok(())
    }

    /// One attempt of `hil_task_read_encoder` of `samples` samples into `out`
    /// (`samples` × the task's channels).
    pub fn task_read_encoder(&mut self, id: u64, samples: u32, out: &mut [i32], now: Instant) -> HilResult<ReadStep> {
        self.task_read(id, samples, out, &mut [], now)
    }

    /// One attempt of `hil_task_read` of `samples` samples into `out` (`samples` × the
    /// task's encoder channels) and `digital` (`samples` × its digital lines, 0 or 1;
    /// empty: not read).
    pub fn task_read(&mut self, id: u64, samples: u32, out: &mut [i32], digital: &mut [c_char], now: Instant) -> HilResult<ReadStep> {
        self.advance(now);
        let strict = self.strict;
        let task = self.task(id)?;
        let n = samples as usize;
        if n == 0 || out.len() != n * task.channels.len() || !(digital.is_empty() || digital.len() == n * task.lines.len()) {
            return Err(QERR_INVALID_ARGUMENT);
        }
        if n > task.capacity {
            return Err(QERR_TOO_MANY_SAMPLES_FOR_BUFFER);
        }
        if task.stopped {
            return Ok(ReadStep::Done(0));
        }
        if task.overflowed {
            // Reported once; after it "the task should be stopped" (hil.h).
            if !std::mem::replace(&mut task.overflow_reported, true) {
                return Err(QERR_BUFFER_OVERFLOW);
            }
            if strict {
                self.violations += 1;
                return Err(QERR_INVALID_STATE);
            }
            return Err(QERR_BUFFER_OVERFLOW);
        }
        let Some(started) = task.started else {
            return self.strict_or(QERR_INVALID_STATE, ReadStep::Done(0));
        };
        if task.fifo.len() >= n {
            let lines = task.lines.len().max(1);
            let mut digital = digital.chunks_mut(lines);
            for chunk in out.chunks_mut(task.channels.len()) {
                let (counts, inputs) = task.fifo.pop_front().unwrap_or(([0; ENCODERS], [false; DIGITAL_IN]));
                for (slot, &c) in chunk.iter_mut().zip(&task.channels) {
                    *slot = counts[c as usize];
                }
                if let Some(chunk) = digital.next() {
                    for (slot, &l) in chunk.iter_mut().zip(&task.lines) {
                        *slot = c_char::from(inputs[l as usize]);
                    }
                }
            }
            return Ok(ReadStep::Done(samples as i32));
        }
        let needed = task.latched + (n - task.fifo.len()) as u64 - 1;
        let at = task.period.checked_mul(u32::try_from(needed).unwrap_or(u32::MAX)).map_or(now, |d| started + d);
        Ok(ReadStep::WaitUntil(at.max(now)))
    }

    /// `hil_task_stop`.
    pub fn task_stop(&mut self, id: u64, now: Instant) -> HilResult<()> {
        self.advance(now);
        self.task(id)?.stopped = true;
        Ok(())
    }

    /// `hil_task_delete`.
    pub fn task_delete(&mut self, id: u64) -> HilResult<()> {
        self.task(id)?;
        self.tasks.retain(|(t, _)| *t != id);
        Ok(())
    }

    /// Stops every running task, as another thread's `hil_task_stop` would.
    pub fn stop_tasks(&mut self, now: Instant) {
        self.advance(now);
        for (_, task) in &mut self.tasks {
            task.stopped = true;
        }
    }

    /// The process holding the board died: the driver deletes its tasks and closes its
    /// cards; the board itself, its watchdog included, carries on.
    pub fn crash(&mut self, now: Instant) {
        self.advance(now);
        self.tasks.clear();
        self.open_cards.clear();
    }

    /// The board's state now.
    pub fn status(&mut self, now: Instant) -> SimStatus {
        self.advance(now);
        let running = self.tasks.iter().find(|(_, t)| t.running());
        let bits = |set: &[bool]| set.iter().enumerate().fold(0u32, |m, (c, &s)| m | (u32::from(s) << c));
        SimStatus {
            strict: i32::from(self.strict),
            open_cards: self.open_cards.len() as u32,
            watchdog_running: i32::from(self.watchdog.timeout.is_some()),
            watchdog_expired: i32::from(self.watchdog.expired),
            watchdog_trips: self.trips,
            analog_before_trip: self.analog_before_trip,
            analog: self.analog,
            digital: self.digital,
            analog_min: self.ranges.map(|r| r.map_or(0.0, |r| r.0)),
            analog_max: self.ranges.map(|r| r.map_or(0.0, |r| r.1)),
            analog_expirations: bits(&self.analog_expiration.map(|s| s.is_some())),
            digital_expirations: bits(&self.digital_expiration.map(|s| s.is_some())),
            update_rate_fast: i32::from(self.fast),
            task_buffer_samples: self.last_buffer,
            task_running: i32::from(running.is_some()),
            samples_latched: running.or(self.tasks.last()).map_or(0, |(_, t)| t.latched),
            overflows: self.overflows,
            strict_violations: self.violations,
            link_angle: self.rig.link_angle(),
            digital_inputs: self.digital_inputs().iter().enumerate().fold(0, |m, (l, &on)| m | (u32::from(on) << l)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn board() -> Board {
        Board::new(true).unwrap()
    }

    fn configure_expirations(b: &mut Board) {
        let ch: Vec<u32> = (0..8).collect();
        b.set_analog_expiration(&ch, &[0.0; 8]).unwrap();
        b.set_digital_expiration(&ch, &[DIGITAL_STATE_TRISTATE; 8]).unwrap();
    }

    #[test]
    fn watchdog_needs_every_expiration_state_and_cuts_the_outputs() {
        let t0 = Instant::now();
        let mut b = board();
        assert_eq!(b.watchdog_start(0.01, t0), Err(QERR_Q8_SERIES_EXPIRATIONS_NOT_CONFIGURED), "none: strict");
        b.set_analog_expiration(&[0, 1], &[0.0, 0.0]).unwrap();
        assert_eq!(b.watchdog_start(0.01, t0), Err(QERR_Q8_SERIES_EXPIRATIONS_NOT_CONFIGURED), "some");
        assert_eq!(b.set_analog_expiration(&[2], &[1.0]), Err(QERR_ANALOG_EXPIRATION_STATE_NOT_ZERO));
        assert_eq!(b.set_digital_expiration(&[0], &[DIGITAL_STATE_LOW]), Err(QERR_DIGITAL_EXPIRATION_STATE_NOT_TRISTATE));
        configure_expirations(&mut b);
        b.watchdog_start(0.01, t0).unwrap();
        b.write_analog(&[0, 1], &[2.0, -3.0]).unwrap();
        assert_eq!(b.watchdog_reload(t0 + Duration::from_millis(5)), Ok(1));
        let late = t0 + Duration::from_millis(30);
        assert_eq!(b.watchdog_reload(late), Ok(0));
        let s = b.status(late);
        assert_eq!((s.watchdog_trips, s.analog[0], s.digital[0]), (1, 0.0, DIGITAL_STATE_TRISTATE));
        assert_eq!(s.analog_before_trip[..2], [2.0, -3.0]);
        assert_eq!(b.write_analog(&[0], &[1.0]), Err(QERR_INVALID_STATE), "refused until cleared");
        b.watchdog_stop(late);
        assert_eq!(b.write_analog(&[0], &[1.0]), Err(QERR_INVALID_STATE), "stop does not clear");
        b.watchdog_clear(late);
        b.write_analog(&[0], &[1.0]).unwrap();
    }

    #[test]
    fn lenient_mode_starts_without_states_and_does_not_cut() {
        let t0 = Instant::now();
        let mut b = Board::new(false).unwrap();
        b.watchdog_start(0.01, t0).unwrap();
        b.write_analog(&[0], &[2.0]).unwrap();
        let s = b.status(t0 + Duration::from_millis(20));
        assert_eq!((s.watchdog_expired, s.analog[0]), (1, 2.0));
        assert_eq!(b.watchdog_reload(t0 + Duration::from_millis(20)), Ok(0));
    }

    #[test]
    fn task_latches_on_its_clock_reads_oldest_first_and_overflows() {
        let t0 = Instant::now();
        let mut b = board();
        b.create_encoder_reader(1, 1, 10, &[0, 1, 2, 3]).unwrap();
        let mut out = [0; 4];
        assert_eq!(b.task_read_encoder(1, 1, &mut out, t0), Err(QERR_INVALID_STATE), "strict: not started");
        b.task_start(1, HARDWARE_CLOCK_0, 1000.0, t0).unwrap();
        assert_eq!(b.task_read_encoder(1, 1, &mut out, t0), Ok(ReadStep::Done(1)), "sample 0 at t0");
        let next = b.task_read_encoder(1, 1, &mut out, t0).unwrap();
        assert_eq!(next, ReadStep::WaitUntil(t0 + Duration::from_millis(1)));
        let s = b.status(t0 + Duration::from_micros(5500));
        assert_eq!(s.samples_latched, 6);
        assert_eq!(b.task_read_encoder(1, 1, &mut out, t0 + Duration::from_millis(20)), Err(QERR_BUFFER_OVERFLOW));
        assert_eq!(b.task_read_encoder(1, 1, &mut out, t0 + Duration::from_millis(20)), Err(QERR_INVALID_STATE));
        b.task_stop(1, t0).unwrap();
        assert_eq!(b.task_read_encoder(1, 1, &mut out, t0 + Duration::from_millis(21)), Ok(ReadStep::Done(0)));
    }

    #[test]
    fn above_one_kilohertz_needs_fast_mode() {
        let t0 = Instant::now();
        let mut b = board();
        b.create_encoder_reader(1, 1, 200, &[0]).unwrap();
        assert_eq!(b.task_start(1, HARDWARE_CLOCK_0, 2000.0, t0), Err(QERR_CLOCK_FREQUENCY_TOO_HIGH));
        b.set_card_specific_options("update_rate=fast;decimation=1").unwrap();
        b.task_start(1, HARDWARE_CLOCK_0, 2000.0, t0).unwrap();
        assert_eq!(b.set_card_specific_options("update_rate=warp"), Err(QERR_CARD_SPECIFIC_OPTION_VALUE_NOT_RECOGNIZED));
    }

    #[test]
    fn held_volts_move_the_rig_and_counts_can_be_set() {
        let t0 = Instant::now();
        let mut b = board();
        b.create_encoder_reader(1, 1, 1000, &[0, 2]).unwrap();
        b.set_encoder_counts(&[0], &[100]).unwrap();
        b.task_start(1, HARDWARE_CLOCK_0, 1000.0, t0).unwrap();
        b.write_analog(&[0], &[20.0]).unwrap();
        assert_eq!(b.status(t0).analog[0], 10.0, "clipped to the range");
        let mut out = [0; 2];
        assert_eq!(b.task_read_encoder(1, 1, &mut out, t0), Ok(ReadStep::Done(1)));
        assert_eq!(out[0], 100);
        let s = b.status(t0 + Duration::from_millis(200));
        assert!(s.link_angle[0] > 0.01, "{:?}", s.link_angle);
    }
}

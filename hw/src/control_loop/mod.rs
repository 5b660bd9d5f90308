//! The fixed-rate control loop: read → controller → safety → write, once per period, on
//! absolute deadlines, with every cycle logged and timed.
//!
//! - **Pacing.** A self-paced backend (`sim`) gets absolute deadlines from a [`Pacer`];
//!   a backend whose read blocks on the board's clock ([`Daq::paces_loop`]: `udp`, where
//!   the rig's sensor stream sets the rate, and `quanser`, where the board's hardware
//!   clock does) paces the loop itself and the loop does not also sleep.
//! - **Safety.** The backend is wrapped in [`Safe`]: every sample is checked, the
//!   watchdog fed, every torque clipped. On the stop flag, the end of the duration, or
//!   any error, the loop commands zero torque and deactivates the backend (the caller
//!   shuts it down, and still owns it to ask for backend-specific counters).
//! - **No allocation, no blocking in the cycle** other than the backend's own I/O: the
//!   timing histograms are allocated before the first cycle, the log sink must not block.
//! - **Time for the controller** is board time since the loop's first sample, so a run
//!   is reproducible on `sim` and matches the same run through the rig emulator.

mod report;

use core::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

pub use report::{LoopError, LoopFailure, LoopReport};

use crate::calibration::RigCalibration;
use crate::daq::{Daq, DaqError};
use crate::histogram::Histogram;
use crate::lifecycle::LifecycleState;
use crate::log::{LogFlags, LogRecord, LogSink};
use crate::pacer::Pacer;
use crate::realtime::make_realtime;
use crate::safe::Safe;
use crate::safety::SafetyConfig;

/// A controller as the loop sees it: SI units in, link-side torque out, once a cycle.
/// The CLI adapts the project's controllers to it. Must not allocate or block.
pub trait CycleController<const N: usize> {
    /// The torque (N·m, link side) for time `t` (s since the loop's first sample), link
    /// angles and motor angles at the link side (rad).
    fn step(&mut self, t: f64, link_angle: &[f64; N], motor_angle: &[f64; N]) -> [f64; N];
}

/// How the loop runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LoopConfig {
    /// The control period (1 ms for 1 kHz).
    pub period: Duration,
    /// Run for this long (rounded up to whole periods), or until stopped if `None`.
    pub duration: Option<Duration>,
    /// Ask for `SCHED_FIFO`, locked memory and a dedicated CPU (warnings if refused).
    pub realtime: bool,
    /// The CPU to pin to when `realtime`; `None`: the last one the thread may use.
    pub cpu: Option<usize>,
}

impl Default for LoopConfig {
    /// 1 kHz, until stopped, without real-time setup.
    fn default() -> Self {
        Self {
            period: Duration::from_millis(1),
            duration: None,
            realtime: false,
            cpu: None,
        }
    }
}

/// Installs a Ctrl-C (SIGINT/SIGTERM) handler that sets `stop`; the loop then commands
/// zero torque and returns. Fails if a handler is already installed.
pub fn install_ctrlc_handler(stop: &'static AtomicBool) -> std::io::Result<()> {
    ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst)).map_err(std::io::Error::other)
}

/// Runs `controller` on `daq` until `config.duration` has elapsed or `stop` is set.
///
/// Configures the backend if it is unconfigured and activates it; wraps it in the
/// safety layer with `calibration` and `safety`; sends one [`LogRecord`] per cycle to
/// `log`. Returns the report, or the failure with the report up to it. Either way the
/// last command sent is zero and the backend is left inactive.
pub fn run_loop<D, C, L, const N: usize>(
    daq: &mut D,
    controller: &mut C,
    calibration: &RigCalibration<N>,
    safety: SafetyConfig<N>,
    config: &LoopConfig,
    log: &mut L,
    stop: &AtomicBool,
) -> Result<LoopReport<N>, LoopError<N>>
where
    D: Daq<N>,
    C: CycleController<N>,
    L: LogSink<N>,
{
    let realtime = config.realtime.then(|| {
        let status = make_realtime(config.cpu);
        for warning in status.warnings() {
            std::eprintln!("{warning}");
        }
        status
    });
    let mut run = Run::new(Safe::new(daq, *calibration, safety), *calibration, config);
    let outcome = match run.start() {
        Ok(()) => run.cycles(controller, log, stop),
        Err(e) => Err(LoopFailure::Setup(e)),
    };
    run.finish();
    let mut report = run.report(log.dropped());
    report.realtime = realtime;
    match outcome {
        Ok(stopped) => Ok(LoopReport { stopped, ..report }),
        Err(failure) => Err(LoopError {
            failure,
            report: std::boxed::Box::new(report),
        }),
    }
}

/// One run's state: the wrapped backend, the schedule and the statistics.
struct Run<D, const N: usize> {
    safe: Safe<D, N>,
    calibration: RigCalibration<N>,
    period: Duration,
    max_cycles: Option<u64>,
    cycles: u64,
    misses: u64,
    latency: Histogram,
    jitter: Histogram,
    execution: Histogram,
    last_sample_at: Option<Instant>,
    zeroed_at: Option<Instant>,
}

impl<D: Daq<N>, const N: usize> Run<D, N> {
    fn new(safe: Safe<D, N>, calibration: RigCalibration<N>, config: &LoopConfig) -> Self {
        let period = config.period.max(Duration::from_micros(1));
        let max_cycles = config
            .duration
            .map(|d| u64::try_from(d.as_nanos().div_ceil(period.as_nanos())).unwrap_or(u64::MAX));
        Self {
            safe,
            calibration,
            period,
            max_cycles,
            cycles: 0,
            misses: 0,
            latency: Histogram::new(),
            jitter: Histogram::new(),
            execution: Histogram::new(),
            last_sample_at: None,
            zeroed_at: None,
        }
    }

    fn start(&mut self) -> Result<(), DaqError> {
        if self.safe.state() == LifecycleState::Unconfigured {
            self.safe.configure()?;
        }
        if self.safe.state() == LifecycleState::Inactive {
            self.safe.activate()?;
        }
        Ok(())
    }

    /// The cycles; `Ok(true)` if the stop flag ended them, `Ok(false)` at the duration.
    fn cycles<C: CycleController<N>, L: LogSink<N>>(
        &mut self,
        controller: &mut C,
        log: &mut L,
        stop: &AtomicBool,
    ) -> Result<bool, LoopFailure> {
        let paced = self.safe.paces_loop();
        let period_us = u64::try_from(self.period.as_micros()).unwrap_or(u64::MAX).max(1);
        let mut pacer = Pacer::new(Instant::now(), self.period);
        let mut origin: Option<u64> = None;
        let mut previous: Option<(Instant, u64)> = None;
        loop {
            if stop.load(Ordering::Relaxed) {
                return Ok(true);
            }
            if self.max_cycles.is_some_and(|m| self.cycles >= m) {
                return Ok(false);
            }
            let tick = (!paced).then(|| pacer.wait());
            let sample = self.safe.read().map_err(|e| self.failure(e))?;
            let now = Instant::now();
            self.last_sample_at = Some(now);
            let start = tick.map_or(now, |t| t.woke);
            let board_us = sample.timestamp_us.saturating_sub(*origin.get_or_insert(sample.timestamp_us));

            let mut missed = match (tick, previous) {
                (Some(t), _) => t.skipped,
                // Board samples the loop never saw.
                (None, Some((_, prev_us))) => {
                    (sample.timestamp_us.saturating_sub(prev_us) / period_us).saturating_sub(1)
                }
                (None, None) => 0,
            };
            if let Some(t) = tick {
                self.latency.record(t.latency());
            }
            if let Some((prev_start, _)) = previous {
                let interval = start.saturating_duration_since(prev_start);
                self.jitter.record(interval.abs_diff(self.period));
            }
            previous = Some((start, sample.timestamp_us));

            let link_angle = self.calibration.link_angle(&sample.link_counts);
            let motor_angle = self.calibration.motor_angle(&sample.motor_counts);
            self.safe.feed();
            let t = board_us as f64 * 1e-6;
            let torque = controller.step(t, &link_angle, &motor_angle);
            let clipped_before = self.safe.layer().saturations();
            let written = self.safe.write_torque(&torque);
            let done = Instant::now();
            self.execution.record(done.saturating_duration_since(start));
            let next_deadline = if paced { start + self.period } else { pacer.deadline() };
            if done > next_deadline {
                missed += 1;
            }
            self.misses = self.misses.saturating_add(missed);
            let mut flags = LogFlags::empty();
            flags.set(LogFlags::DEADLINE_MISSED, missed > 0);
            flags.set(LogFlags::CLIPPED, self.safe.layer().saturations() != clipped_before);
            flags.set(LogFlags::TRIPPED, self.safe.trip().is_some());
            log.log(&LogRecord {
                t,
                link_angle,
                motor_angle,
                torque,
                flags,
            });
            self.cycles += 1;
            written.map_err(|e| self.failure(e))?;
        }
    }

    /// A backend error, or the safety trip behind it.
    fn failure(&self, error: DaqError) -> LoopFailure {
        match self.safe.trip() {
            Some(reason) => LoopFailure::SafetyTrip(reason),
            None => LoopFailure::Daq(error),
        }
    }

    /// Zero torque, then inactive. Errors are ignored: the link may be what failed, and
    /// the rig's own watchdog covers a command that cannot be delivered.
    fn finish(&mut self) {
        if self.safe.state() == LifecycleState::Active {
            let _ = self.safe.write_torque(&[0.0; N]);
            self.zeroed_at = Some(Instant::now());
            let _ = self.safe.deactivate();
        }
    }

    fn report(&self, log_dropped: u64) -> LoopReport<N> {
        LoopReport {
            cycles: self.cycles,
            deadline_misses: self.misses,
            latency: self.latency.percentiles(),
            jitter: self.jitter.percentiles(),
            execution: self.execution.percentiles(),
            log_dropped,
            saturations: self.safe.layer().saturations(),
            trip: self.safe.trip(),
            realtime: None,
            stopped: false,
            last_sample_to_exit: self
                .last_sample_at
                .map(|at| self.zeroed_at.unwrap_or_else(Instant::now).saturating_duration_since(at)),
        }
    }
}

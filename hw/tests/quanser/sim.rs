//! The `quanser` backend against the simulated HIL library (`fjr-sim-hil`, strict
//! mode): a closed loop with every sample logged, the watchdog (a stalled loop, found
//! by the write and by the reload; an expiry left by a crashed run), a stopped task,
//! a buffer overflow, the update rate above 1 kHz, and a partly configured watchdog
//! refused with Quanser's code and text.
//!
//! The library is the `cdylib` Cargo built for this test binary (`fjr-hw`
//! dev-depends on `fjr-sim-hil`); every test uses its own board id, so they run in
//! parallel against one loaded library without sharing a board.

use std::sync::atomic::AtomicBool;
use std::sync::OnceLock;
use std::thread::sleep;
use std::time::{Duration, Instant};

use fjr_hw::control_loop::{run_loop, CycleController, LoopConfig, LoopError, LoopFailure, LoopReport};
use fjr_hw::log::{LogRecord, LogSink};
use fjr_hw::quanser::abi::DIGITAL_STATE_TRISTATE;
use fjr_hw::quanser::errors::{QERR_BUFFER_OVERFLOW, QERR_Q8_SERIES_EXPIRATIONS_NOT_CONFIGURED};
use fjr_hw::quanser::{QuanserConfig, QuanserDaq, QuanserError, CODE_TASK_STOPPED, CODE_WATCHDOG_EXPIRED};
use fjr_hw::{Daq, DaqError, LifecycleState, RawCommand, SafetyConfig};
use fjr_sim_hil::control::{built_library, SimHil};
use fjr_sim_hil::SimStatus;

use super::support::{calibration, Pd};

const CARD: &str = "q8_usb";

/// The simulated library, loaded once.
fn sim() -> &'static SimHil {
    static SIM: OnceLock<SimHil> = OnceLock::new();
    SIM.get_or_init(|| SimHil::load(&built_library().unwrap()).unwrap())
}

fn status(id: &str) -> SimStatus {
    sim().status(CARD, id).unwrap()
}

/// The backend on board `id` of the simulated library.
fn config(id: &str) -> QuanserConfig<2> {
    let mut c = QuanserConfig::new(CARD, id);
    c.library = Some(sim().path().to_path_buf());
    c
}

/// As [`config`] with a watchdog generous for a loaded CI machine (the tests run in
/// parallel on shared cores), where the test is not about the 10 ms default.
fn relaxed(id: &str, watchdog_ms: u64) -> QuanserConfig<2> {
    QuanserConfig {
        watchdog_timeout: Duration::from_millis(watchdog_ms),
        ..config(id)
    }
}

fn run<C: CycleController<2>, L: LogSink<2>>(
    daq: &mut QuanserDaq<2>,
    controller: &mut C,
    log: &mut L,
    duration: Duration,
) -> Result<LoopReport<2>, LoopError<2>> {
    let cal = calibration();
    let config = LoopConfig {
        duration: Some(duration),
        ..LoopConfig::default()
    };
    run_loop(daq, controller, &cal, SafetyConfig::for_rig(&cal), &config, log, &AtomicBool::new(false))
}

#[test]
fn three_second_closed_loop_with_every_sample_logged() {
    let id = "10";
    let mut daq = QuanserDaq::new(relaxed(id, 200));
    let mut log: Vec<LogRecord<2>> = Vec::with_capacity(3000);
    let report = run(&mut daq, &mut Pd::new([0.3, 0.2]), &mut log, Duration::from_secs(3))
        .unwrap_or_else(|e| panic!("{e}: {:?}", daq.last_error()));
    eprintln!("3 s on the simulated Q8-USB:\n{report}");
    assert_eq!((report.cycles, log.len()), (3000, 3000));
    for (k, r) in log.iter().enumerate() {
        assert!((r.t - k as f64 * 1e-3).abs() < 1e-9, "sample {k} at board time {}", r.t);
    }
    let peak = log.iter().map(|r| r.link_angle[0].abs()).fold(0.0, f64::max);
    assert!(peak > 0.05, "the rig moved: peak {peak}");
    let s = status(id);
    assert_eq!((s.analog_expirations, s.digital_expirations), (0xff, 0xff), "every output has an expiration state");
    assert_eq!((&s.analog_min[..2], &s.analog_max[..2]), (&[-10.0; 2][..], &[10.0; 2][..]), "the output range was set");
    assert_eq!((s.task_buffer_samples, s.update_rate_fast), (100, 0), "0.1 s of samples, normal rate");
    assert_eq!((s.watchdog_trips, s.strict_violations), (0, 0));
    assert_eq!(s.watchdog_running, 0, "deactivated: watchdog stopped");
    assert_eq!(s.analog[..2], [0.0; 2]);
    daq.shutdown().unwrap();
    assert_eq!((status(id).open_cards, status(id).task_running), (0, 0));
}

/// A controller that stalls once, and looks at the board while stalled.
struct Stall {
    pd: Pd,
    at_cycle: u32,
    cycle: u32,
    stall: Duration,
    id: &'static str,
    seen: Option<SimStatus>,
}

impl CycleController<2> for Stall {
    fn step(&mut self, t: f64, link: &[f64; 2], motor: &[f64; 2]) -> [f64; 2] {
        self.cycle += 1;
        if self.cycle == self.at_cycle {
            sleep(self.stall);
            self.seen = Some(status(self.id));
        }
        self.pd.step(t, link, motor)
    }
}

/// The cycle that stalls, for [`STALL`]: longer than the watchdog's
/// [`STALL_WATCHDOG_MS`], shorter than the task's buffer ([`stall_config`]), which a
/// longer stall overflows first.
const STALL_AT: u32 = 100;
const STALL: Duration = Duration::from_millis(150);
const STALL_WATCHDOG_MS: u64 = 50;

fn stall_config(id: &str) -> QuanserConfig<2> {
    QuanserConfig {
        buffer: Duration::from_millis(500),
        ..relaxed(id, STALL_WATCHDOG_MS)
    }
}

fn stalling(id: &'static str, stall: Duration) -> Stall {
    Stall {
        pd: Pd::new([0.3, 0.2]),
        at_cycle: STALL_AT,
        cycle: 0,
        stall,
        id,
        seen: None,
    }
}

/// The run failed on the watchdog, in words; the board cut the outputs at expiry.
fn assert_watchdog_cut(daq: &QuanserDaq<2>, err: &LoopError<2>, seen: Option<SimStatus>, id: &str) -> &'static str {
    assert_eq!(err.failure, LoopFailure::Daq(DaqError::HardwareFault { code: CODE_WATCHDOG_EXPIRED }), "{err}");
    let detail = daq.fault_detail().map(|d| d.to_string()).unwrap_or_default();
    assert!(detail.contains("watchdog expired"), "{detail}");
    let seen = seen.expect("the board was looked at during the stall");
    assert_eq!(seen.watchdog_expired, 1, "expired during the stall");
    assert_eq!(seen.analog, [0.0; 8], "the board cut the outputs at expiry");
    assert_eq!(seen.digital, [DIGITAL_STATE_TRISTATE; 8], "digital outputs tristate");
    assert!(seen.analog_before_trip[..2].iter().any(|v| v.abs() > 1e-3), "they were driven before: {seen:?}");
    let s = status(id);
    assert_eq!((s.watchdog_trips, s.watchdog_expired, s.watchdog_running), (1, 0, 0), "stopped and cleared after");
    assert_eq!(s.strict_violations, 0);
    match daq.last_error() {
        Some(QuanserError::WatchdogExpired { found_by }) => found_by,
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_stall_between_reload_and_write_expires_the_watchdog_and_the_run_names_it() {
    let id = "11";
    let mut daq = QuanserDaq::new(stall_config(id));
    let mut controller = stalling(id, STALL);
    let err = run(&mut daq, &mut controller, &mut Vec::with_capacity(3000), Duration::from_secs(3)).unwrap_err();
    eprintln!("{err}: {}", daq.fault_detail().unwrap());
    let found_by = assert_watchdog_cut(&daq, &err, controller.seen, id);
    assert_eq!(found_by, "hil_write_analog", "the refused write is reported as the watchdog");
    assert_eq!(err.report.cycles, u64::from(STALL_AT));
    assert_eq!(daq.state(), LifecycleState::Inactive);
    daq.shutdown().unwrap();
}

/// A log sink that stalls once, after the cycle's write.
struct StallingLog {
    records: Vec<LogRecord<2>>,
    at: usize,
    id: &'static str,
    seen: Option<SimStatus>,
}

impl LogSink<2> for StallingLog {
    fn log(&mut self, record: &LogRecord<2>) {
        self.records.push(*record);
        if self.records.len() == self.at {
            sleep(STALL);
            self.seen = Some(status(self.id));
        }
    }
}

#[test]
fn a_stall_after_the_write_is_found_by_the_reload_at_the_top_of_the_next_cycle() {
    let id = "12";
    let mut daq = QuanserDaq::new(stall_config(id));
    let mut log = StallingLog {
        records: Vec::with_capacity(3000),
        at: STALL_AT as usize,
        id,
        seen: None,
    };
    let err = run(&mut daq, &mut Pd::new([0.3, 0.2]), &mut log, Duration::from_secs(3)).unwrap_err();
    let found_by = assert_watchdog_cut(&daq, &err, log.seen, id);
    assert_eq!(found_by, "hil_watchdog_reload", "reloaded right after the read, before any write");
    assert_eq!(log.records.len(), STALL_AT as usize, "no cycle ran on after the expiry");
    daq.shutdown().unwrap();
}

#[test]
fn a_stopped_task_is_an_error_not_a_stale_sample() {
    let id = "13";
    let mut daq = QuanserDaq::new(relaxed(id, 200));
    daq.configure().unwrap();
    daq.activate().unwrap();
    for _ in 0..5 {
        daq.read().unwrap();
        daq.write(&RawCommand { volts: [0.5, 0.5] }).unwrap();
    }
    sim().stop_tasks(CARD, id).unwrap();
    assert_eq!(daq.read(), Err(DaqError::HardwareFault { code: CODE_TASK_STOPPED }));
    assert_eq!(daq.last_error(), Some(&QuanserError::TaskStopped));
    assert!(daq.last_error().unwrap().to_string().contains("task has stopped"));
    daq.deactivate().unwrap();
    daq.shutdown().unwrap();
    assert_eq!(status(id).strict_violations, 0);
}

#[test]
fn a_loop_falling_behind_reads_old_samples_then_overflows_the_tenth_of_a_second_buffer() {
    let id = "14";
    let mut daq = QuanserDaq::new(config(id));
    daq.configure().unwrap();
    let first = daq.read().unwrap().timestamp_us;
    sleep(Duration::from_millis(50));
    // 50 samples are waiting: read without blocking, the oldest first, none lost.
    let started = Instant::now();
    for k in 1..=40 {
        assert_eq!(daq.read().unwrap().timestamp_us, first + k * 1000);
    }
    assert!(started.elapsed() < Duration::from_millis(20), "buffered reads do not wait: {:?}", started.elapsed());
    sleep(Duration::from_millis(150));
    assert_eq!(daq.read(), Err(DaqError::HardwareFault { code: QERR_BUFFER_OVERFLOW as u32 }));
    let error = daq.last_error().unwrap();
    assert!(matches!(error, QuanserError::BufferOverflow { buffer_samples: 100, .. }), "{error:?}");
    assert!(error.to_string().contains("QERR_BUFFER_OVERFLOW") && error.to_string().contains("0.100 s"), "{error}");
    assert_eq!(status(id).overflows, 1);
    daq.shutdown().unwrap();
    assert_eq!(status(id).strict_violations, 0, "the task was stopped after the overflow");
}

#[test]
fn an_expired_watchdog_left_by_a_crashed_run_is_cleared_at_open() {
    let id = "15";
    let mut crashed = QuanserDaq::new(config(id)); // the 10 ms watchdog
    crashed.configure().unwrap();
    crashed.activate().unwrap();
    crashed.read().unwrap();
    crashed.write(&RawCommand { volts: [1.0, 1.0] }).unwrap();
    // The process dies: nothing is stopped, zeroed or closed by it.
    std::mem::forget(crashed);
    sim().crash(CARD, id).unwrap();
    sleep(Duration::from_millis(30));
    assert_eq!(status(id).watchdog_expired, 1, "the board's watchdog expired after the crash");
    let mut daq = QuanserDaq::new(relaxed(id, 200));
    let report = run(&mut daq, &mut Pd::new([0.1, 0.1]), &mut Vec::with_capacity(300), Duration::from_millis(300))
        .unwrap_or_else(|e| panic!("{e}: {:?}", daq.last_error()));
    assert_eq!(report.cycles, 300);
    daq.shutdown().unwrap();
    assert_eq!(status(id).strict_violations, 0);
}

#[test]
fn above_one_kilohertz_the_q8_usb_is_set_to_its_fast_update_rate() {
    let id = "16";
    let mut c = config(id);
    c.frequency_hz = 2000.0;
    let mut daq = QuanserDaq::new(c);
    daq.configure().unwrap();
    let s = status(id);
    assert_eq!((s.update_rate_fast, s.task_buffer_samples), (1, 200));
    let started = Instant::now();
    let first = daq.read().unwrap().timestamp_us;
    let last = (0..200).map(|_| daq.read().unwrap().timestamp_us).last().unwrap();
    assert_eq!(last - first, 100_000, "200 samples 500 µs apart");
    assert!(started.elapsed() >= Duration::from_millis(99), "paced by the board's 2 kHz clock");
    daq.shutdown().unwrap();
}

#[test]
fn a_partly_configured_watchdog_is_refused_with_quansers_code_and_text() {
    let id = "17";
    let mut c = config(id);
    c.board_digital_outputs = 0; // only the analog outputs get expiration states
    let mut daq = QuanserDaq::new(c);
    daq.configure().unwrap();
    let code = QERR_Q8_SERIES_EXPIRATIONS_NOT_CONFIGURED as u32;
    assert_eq!(daq.activate(), Err(DaqError::HardwareFault { code }));
    let message = daq.last_error().unwrap().to_string();
    assert!(message.starts_with("hil_watchdog_start failed with QERR_Q8_SERIES_EXPIRATIONS_NOT_CONFIGURED (-614): "), "{message}");
    assert!(message.contains("every analog and digital output"), "the library's own text: {message}");
    assert!(message.ends_with("(simulated Q8-USB)"), "found in the HIL library itself: {message}");
    daq.shutdown().unwrap();
}

/// A partly configured watchdog on board `id` of the HIL library at `library`: the
/// error's text.
fn partly_configured_error(library: &std::path::Path, id: &str) -> String {
    let mut c = config(id);
    c.library = Some(library.to_path_buf());
    c.board_digital_outputs = 0;
    let mut daq = QuanserDaq::new(c);
    daq.configure().unwrap();
    assert!(daq.activate().is_err());
    let message = daq.last_error().unwrap().to_string();
    daq.shutdown().unwrap();
    message
}

#[test]
fn the_error_text_is_found_in_quanser_runtime_next_to_a_hil_library_without_it() {
    use fjr_sim_hil::control::{built, library_file};
    // Quanser's layout: the HIL functions in one library, msg_get_error_messageA in
    // libquanser_runtime beside it (Cargo builds both into this binary's deps/).
    let split = built("fjr_sim_hil_split").unwrap();
    assert!(split.with_file_name(library_file("quanser_runtime")).is_file());
    let message = partly_configured_error(&split, "19");
    assert!(message.starts_with("hil_watchdog_start failed with QERR_Q8_SERIES_EXPIRATIONS_NOT_CONFIGURED (-614): "), "{message}");
    assert!(message.ends_with("(simulated quanser_runtime)"), "the runtime library's text: {message}");

    // The same HIL library alone in a directory: the code's name and number, and a
    // note saying where the text was looked for.
    let dir = std::env::temp_dir().join(format!("fjr-split-hil-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let alone = dir.join(library_file("fjr_sim_hil_split"));
    std::fs::copy(&split, &alone).unwrap();
    let message = partly_configured_error(&alone, "19");
    std::fs::remove_dir_all(&dir).unwrap();
    let runtime = dir.join(library_file("quanser_runtime"));
    assert_eq!(
        message,
        format!(
            "hil_watchdog_start failed with QERR_Q8_SERIES_EXPIRATIONS_NOT_CONFIGURED (-614) (no text for the code: \
             msg_get_error_messageA is neither in the HIL library nor in a Quanser runtime library beside it (tried {}))",
            runtime.display()
        )
    );
}

/// Bring-up on board `id` with the limit switches on digital inputs 0–3 (`wired`),
/// or not read. Its limit-switch check runs a 1 kHz loop for some 20 s while the other
/// tests load the cores: a 100 ms watchdog (a 25 ms one tripped under that load), a
/// 0.5 s task buffer, and a 250 ms stall for the watchdog check — above the watchdog,
/// below the buffer, as on a rig with the defaults (10 ms, 0.1 s, 50 ms).
fn bring_up_on(id: &str, wired: bool) -> fjr_hw::bring_up::BringUpReport {
    use fjr_hw::bring_up::{bring_up, BringUpConfig};
    use fjr_hw::quanser::LimitInputs;
    let mut c = relaxed(id, 100);
    c.buffer = Duration::from_millis(500);
    c.limit_inputs = wired.then(LimitInputs::consecutive);
    let mut daq = QuanserDaq::new(c);
    let config = BringUpConfig {
        limits: super::support::quick_limits(),
        stall: Duration::from_millis(250),
        ..BringUpConfig::default()
    };
    let report = bring_up(&mut daq, &calibration(), &config);
    eprintln!("{report}");
    assert_eq!(daq.state(), LifecycleState::Inactive);
    daq.shutdown().unwrap();
    report
}

#[test]
fn bring_up_passes_on_the_simulated_q8_usb_its_switches_trip_and_its_watchdog_cuts_the_outputs() {
    let id = "18";
    let report = bring_up_on(id, true);
    assert!(report.passed(), "{report}");
    for (joint, side) in [(0, "positive"), (0, "negative"), (1, "positive"), (1, "negative")] {
        let check = report.check(&format!("limit switch joint {joint} {side}")).unwrap();
        assert!(check.detail.contains("no limit latch of its own"), "a Q8-USB does not act on its inputs: {check:?}");
    }
    assert!(report.check("watchdog").unwrap().detail.contains("watchdog expired"), "{report}");
    let s = status(id);
    assert_eq!((s.watchdog_trips, s.strict_violations, s.digital_inputs), (1, 0, 0));
    assert!(s.analog_before_trip[..2].iter().all(|v| v.abs() > 1e-3), "driven before the trip: {s:?}");
    // The pulses (≈ 0.17 rad) and the watchdog check's push through its stall moved the
    // joints from 0; each ended its limit check back where it started it, not at its
    // negative switch (-1.2 rad).
    assert!(s.link_angle.iter().all(|q| q.abs() < 0.6), "returned near the start: {s:?}");
}

#[test]
fn a_cut_limit_switch_wire_fails_bring_up_naming_the_joint() {
    let id = "20";
    sim().cut_input(CARD, id, 1, true).unwrap(); // joint 0's positive switch
    let report = bring_up_on(id, true);
    let dead = report.check("limit switch joint 0 positive").unwrap();
    assert!(!dead.passed && dead.detail.contains("NO TRIP: joint 0's positive limit switch never tripped"), "{report}");
    assert!(report.check("limit switch joint 1 negative").unwrap().passed, "{report}");
    assert!(!report.passed());
    assert_eq!(status(id).watchdog_trips, 0, "bring-up stopped at the failure");
}

#[test]
fn without_the_switches_inputs_bring_up_drives_no_joint_onto_them() {
    let id = "21";
    let report = bring_up_on(id, false);
    for joint in [0, 1] {
        let check = report.check(&format!("limit switch joint {joint} positive")).unwrap();
        assert!(!check.passed && check.detail.contains("reads no limit switches"), "{report}");
    }
    assert!(!report.passed());
    assert!(status(id).link_angle.iter().all(|q| q.abs() < 0.3), "no joint driven far: {:?}", status(id));
}

#[test]
fn the_limit_switches_are_read_from_the_digital_inputs_with_the_encoders() {
    use fjr_hw::quanser::LimitInputs;
    use fjr_hw::LimitSwitches;
    let id = "22";
    let mut c = relaxed(id, 200);
    c.limit_inputs = Some(LimitInputs::consecutive());
    let mut daq = QuanserDaq::new(c);
    daq.configure().unwrap();
    daq.activate().unwrap();
    let started = Instant::now();
    let sample = loop {
        let s = daq.read().unwrap();
        daq.write(&RawCommand { volts: [0.0, 1.0] }).unwrap(); // the elbow pushed positive
        if s.limits[1].any() || started.elapsed() > Duration::from_secs(5) {
            break s;
        }
    };
    assert_eq!(sample.limits, [LimitSwitches::NONE, LimitSwitches::POSITIVE], "{sample:?}");
    assert!(calibration().link_angle(&sample.link_counts)[1] >= 1.2 - 1e-3, "latched with the encoders: {sample:?}");
    assert_eq!(status(id).digital_inputs, 0b1000);
    daq.deactivate().unwrap();
    daq.shutdown().unwrap();
    // Active low: the same inputs read inverted.
    let mut c = relaxed("23", 200);
    c.limit_inputs = Some(LimitInputs { active_low: true, ..LimitInputs::consecutive() });
    let mut daq = QuanserDaq::new(c);
    daq.configure().unwrap();
    assert_eq!(daq.read().unwrap().limits, [LimitSwitches::BOTH; 2], "released switches read as pressed");
    daq.shutdown().unwrap();
}

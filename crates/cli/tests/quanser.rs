//! `fjr bring-up` and `fjr run` on `--daq quanser://q8_usb/0` through the binary,
//! against the simulated HIL library (`fjr-sim-hil`: Quanser's `hil.h` functions with a
//! Q8-USB's documented semantics, a two-mass rig with limit switches on digital inputs
//! 0–3 behind them), loaded as Quanser's would be, through `$FJR_HIL_LIBRARY`. Built
//! with `cargo test -p fjr --features quanser --test quanser` (CI does).
//!
//! The board's watchdog is 100 ms here (`WATCHDOG_MS`; the default, 10 ms, is for a
//! rig's dedicated host): a 1 kHz loop sharing two cores with other builds misses 10 ms
//! now and then, and a tripped watchdog would fail the run for the machine's sake, not
//! the program's. What the watchdog proves is kept: `a_stalled_run_is_cut_by_the_boards_watchdog`
//! stalls one write for longer than it and the run must stop on the board's expiry; the
//! `fjr-hw` quanser tests trip a 10 ms one.
#![cfg(feature = "quanser")]

use std::path::Path;
use std::process::{Command, Output};

use fjr_hw::bring_up::ReportFile;
use fjr_hw::quanser::LIBRARY_ENV;
use fjr_sim_hil::board::STALL_ENV;
use fjr_sim_hil::control::built_library;

const DAQ: &str = "quanser://q8_usb/0";
/// The board's watchdog for these runs, ms.
const WATCHDOG_MS: &str = "100";
/// The options of the rig: the watchdog, a task buffer above the bring-up's stall, the
/// switches' inputs (the simulated board's wiring).
const RIG: [&str; 6] = ["--watchdog-ms", WATCHDOG_MS, "--buffer-ms", "500", "--limit-inputs", "0,1,2,3"];

/// `fjr ARGS…` in `dir` against the simulated HIL library.
fn fjr(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fjr"))
        .env(LIBRARY_ENV, built_library().unwrap())
        .env_remove(STALL_ENV)
        .current_dir(dir)
        .args(args)
        .output()
        .expect("the fjr binary runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Bring-up of the simulated Q8-USB in `dir` (its report at the default path), at the
/// limit check's top speed and torque so it takes seconds, not minutes, allowing the
/// coast that speed gives (≈ 0.22 rad for the shoulder); the stall of the watchdog
/// check above the watchdog, below the buffer.
fn bring_up(dir: &Path) -> Output {
    let args = [
        "bring-up", "--daq", DAQ, "--stall-ms", "250", "--limit-speed", "1", "--limit-torque-fraction", "0.25", "--limit-overtravel", "0.4",
    ];
    fjr(dir, &[&args[..], &RIG[..]].concat())
}

fn run(dir: &Path, seconds: &str, extra: &[&str]) -> Output {
    let args = ["run", "--daq", DAQ, "--controller", "MB", "--duration", seconds, "--log", "run.csv"];
    fjr(dir, &[&args[..], &RIG[..], extra].concat())
}

/// The log's rows.
fn rows(dir: &Path) -> usize {
    let log = std::fs::read_to_string(dir.join("run.csv")).unwrap();
    assert!(log.starts_with("t,q_l_0,q_l_1,q_m_0,q_m_1,tau_0,tau_1,flags\n"), "{log}");
    log.lines().count() - 1
}

#[test]
fn bring_up_on_the_simulated_q8_usb_then_a_closed_loop_run() {
    let dir = tempfile::tempdir().unwrap();
    let refused = run(dir.path(), "1", &[]);
    assert!(!refused.status.success());
    let err = text(&refused.stderr);
    assert!(err.contains("no bring-up report for quanser://q8_usb/0 at bring-up-quanser-q8_usb-0.toml"), "{err}");
    assert!(!dir.path().join("run.csv").exists(), "refused before the run");

    let o = bring_up(dir.path());
    assert!(o.status.success(), "{}\n{}", text(&o.stdout), text(&o.stderr));
    let report = std::fs::read_to_string(dir.path().join("bring-up-quanser-q8_usb-0.toml")).unwrap();
    let file = ReportFile::parse(&report).unwrap();
    assert_eq!(file.rig.limit_switches, "digital inputs 0,1,2,3:active-high", "{file:?}");
    let watchdog = file.checks.iter().find(|c| c.name == "watchdog").unwrap();
    assert!(watchdog.passed && watchdog.detail.contains("watchdog expired"), "{watchdog:?}");

    let o = run(dir.path(), "2", &[]);
    assert!(o.status.success(), "{}\n{}", text(&o.stdout), text(&o.stderr));
    let stdout = text(&o.stdout);
    assert!(stdout.contains("2000 cycles"), "{stdout}");
    assert_eq!(rows(dir.path()), 2000);

    // The switches read elsewhere than at bring-up: not the rig that was brought up.
    let rewired = fjr(dir.path(), &["run", "--daq", DAQ, "--controller", "MB", "--duration", "1", "--log", "x.csv", "--limit-inputs", "4,5,6,7"]);
    assert!(!rewired.status.success());
    assert!(text(&rewired.stderr).contains("made with the limit switches on"), "{}", text(&rewired.stderr));
}

#[test]
fn a_stalled_run_is_cut_by_the_boards_watchdog() {
    let dir = tempfile::tempdir().unwrap();
    // The 500th write blocks 400 ms: four times the watchdog, below the 500 ms buffer.
    let o = Command::new(env!("CARGO_BIN_EXE_fjr"))
        .env(LIBRARY_ENV, built_library().unwrap())
        .env(STALL_ENV, "500:400")
        .current_dir(dir.path())
        .args(["run", "--daq", DAQ, "--controller", "MB", "--duration", "5", "--log", "run.csv", "--skip-bring-up-check"])
        .args(RIG)
        .output()
        .unwrap();
    assert!(!o.status.success(), "{}", text(&o.stdout));
    let err = text(&o.stderr);
    assert!(err.contains("watchdog expired"), "the board's expiry, in words: {err}");
    let rows = rows(dir.path());
    assert!((499..=501).contains(&rows), "stopped at the stall: {rows} rows");
}

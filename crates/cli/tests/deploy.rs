//! End-to-end tests of `fjr run`, `fjr bring-up` and `fjr rig-emulator` through the
//! binary: the `sim` backend, bring-up and then the UDP backend against the emulator on
//! loopback, a rig refused without a passing bring-up report for its calibration, a
//! link lost mid-run, and the refusals of an unavailable or malformed `--daq`.
//!
//! The real-time runs over loopback share the cores with the other tests (and, in CI,
//! other builds): they set the client's link timeout and the emulator's watchdog well
//! above a loaded machine's scheduling hiccups (`LINK_TIMEOUT_MS`, `EMULATOR_TIMEOUT_MS`;
//! the defaults, 8 ms and 5 ms, are for a rig's dedicated host). What those timeouts
//! prove is unchanged: `killing_the_emulator_mid_run_fails_fast_with_a_link_error` stops
//! within a second of the link going silent.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, ChildStdout, Command, Output, Stdio};
use std::time::{Duration, Instant};

use fjr_controller::{paper_rig, ReferenceTrajectory};

fn fjr() -> Command {
    Command::new(env!("CARGO_BIN_EXE_fjr"))
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// The client's link timeout for runs over loopback on a loaded machine, ms.
const LINK_TIMEOUT_MS: &str = "300";
/// The emulator's watchdog for the same runs, ms.
const EMULATOR_TIMEOUT_MS: &str = "100";

/// `fjr run --daq DAQ --controller MB --duration D --log LOG EXTRA…`, in LOG's directory
/// (where the default bring-up report is looked for).
fn run(daq: &str, duration: &str, log: &Path, extra: &[&str]) -> Output {
    fjr()
        .args(["run", "--daq", daq, "--controller", "MB", "--duration", duration, "--log"])
        .arg(log)
        .args(extra)
        .current_dir(log.parent().unwrap())
        .output()
        .expect("the fjr binary runs")
}

/// The emulator on a free loopback port, and that port. Killed on drop.
struct EmulatorProcess {
    child: Child,
    port: u16,
    _stdout: BufReader<ChildStdout>,
}

impl EmulatorProcess {
    fn start() -> Self {
        let mut child = fjr()
            .args(["rig-emulator", "--listen", "127.0.0.1:0", "--timeout-ms", EMULATOR_TIMEOUT_MS])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("the emulator starts");
        let mut stdout = BufReader::new(child.stdout.take().unwrap());
        let mut line = String::new();
        stdout.read_line(&mut line).unwrap();
        let port = line.trim().rsplit(':').next().and_then(|p| p.parse().ok()).unwrap_or_else(|| panic!("no port in {line:?}"));
        Self { child, port, _stdout: stdout }
    }

    fn url(&self) -> String {
        format!("udp://127.0.0.1:{}", self.port)
    }
}

impl Drop for EmulatorProcess {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The rows of a `fjr run` log: t and the link angles.
fn link_rows(log: &Path) -> Vec<(f64, [f64; 2])> {
    let body = std::fs::read_to_string(log).unwrap();
    let mut lines = body.lines();
    assert_eq!(lines.next(), Some("t,q_l_0,q_l_1,q_m_0,q_m_1,tau_0,tau_1,flags"));
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (v[0], [v[1], v[2]])
        })
        .collect()
}

#[test]
fn mb_on_sim_runs_a_second_and_tracks() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("mb.csv");
    // No bring-up report: `sim` needs none.
    let o = run("sim", "1", &log, &[]);
    assert!(o.status.success(), "{}\n{}", text(&o.stdout), text(&o.stderr));
    assert!(text(&o.stdout).contains("1000 cycles"), "{}", text(&o.stdout));
    let rows = link_rows(&log);
    assert_eq!(rows.len(), 1000);
    let trajectory = paper_rig();
    for (t, q) in rows {
        let r = trajectory.jet(t)[0];
        for j in 0..2 {
            assert!((q[j] - r[j]).abs() < 0.02, "joint {j} off by {} at t = {t}", q[j] - r[j]);
        }
    }
}

/// The shipped rig file with `torque_limit` replaced by `limits` and a comment added,
/// written to `dir/name`.
fn rig_file(dir: &Path, name: &str, limits: &str) -> std::path::PathBuf {
    let shipped = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../hw/rigs/quanser_2dof.toml")).unwrap();
    assert!(shipped.contains("torque_limit = [10.0, 1.5]"));
    let text = format!("# a copy, for a test\n{}", shipped.replace("torque_limit = [10.0, 1.5]", &format!("torque_limit = {limits}")));
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn bring_up_through_the_emulator_clears_mb_to_run_over_udp_for_that_calibration_only() {
    let emulator = EmulatorProcess::start();
    let dir = tempfile::tempdir().unwrap();
    let url = emulator.url();
    let o = fjr()
        .args(["bring-up", "--daq", &url, "--link-timeout-ms", LINK_TIMEOUT_MS, "--stall-ms", "250"])
        .args(["--limit-speed", "1", "--limit-torque-fraction", "0.25", "--limit-overtravel", "0.4"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}\n{}", text(&o.stdout), text(&o.stderr));
    let report = dir.path().join(format!("bring-up-udp-127.0.0.1-{}.toml", emulator.port));
    let file = fjr_hw::bring_up::ReportFile::parse(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert!(file.passed && file.rig.daq == url, "{file:?}");
    for check in ["limit switch joint 0 positive", "limit switch joint 1 negative", "watchdog"] {
        assert!(file.checks.iter().any(|c| c.name == check && c.passed), "{check} passed: {file:?}");
    }

    let timeout = ["--link-timeout-ms", LINK_TIMEOUT_MS];
    let log = dir.path().join("udp.csv");
    let o = run(&url, "1", &log, &timeout);
    assert!(o.status.success(), "{}\n{}", text(&o.stdout), text(&o.stderr));
    assert!(text(&o.stdout).contains("PASSED"), "the report was checked: {}", text(&o.stdout));
    let rows = link_rows(&log);
    assert!((990..=1000).contains(&rows.len()), "{} rows", rows.len());

    // The same values in a rig file laid out otherwise: the same calibration.
    let same = rig_file(dir.path(), "same.toml", "[10.0,   1.5]");
    let o = run(&url, "0.1", &log, &[&timeout[..], &["--rig", same.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}\n{}", text(&o.stdout), text(&o.stderr));
    // One value changed since bring-up: refused before any traffic, saying so.
    std::fs::remove_file(&log).unwrap();
    let changed = rig_file(dir.path(), "changed.toml", "[10.0, 1.4]");
    let o = run(&url, "1", &log, &[&timeout[..], &["--rig", changed.to_str().unwrap()]].concat());
    let err = text(&o.stderr);
    assert!(!o.status.success());
    for part in [&report.file_name().unwrap().to_string_lossy()[..], "another calibration", "the rig file changed since bring-up", "fjr bring-up --daq"] {
        assert!(err.contains(part), "{part:?} in {err}");
    }
    assert!(!log.exists(), "refused before the run");
}

#[test]
fn a_rig_without_a_bring_up_report_is_refused_naming_the_report_and_the_command() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("refused.csv");
    // Nothing listens on the discard port: the refusal must come before any traffic.
    let o = run("udp://127.0.0.1:9", "1", &log, &["--link-timeout-ms", "50"]);
    let err = text(&o.stderr);
    assert!(!o.status.success());
    for part in [
        "no bring-up report for udp://127.0.0.1:9 at bring-up-udp-127.0.0.1-9.toml",
        "fjr bring-up --daq udp://127.0.0.1:9 --link-timeout-ms 50 --report bring-up-udp-127.0.0.1-9.toml",
        "--skip-bring-up-check",
    ] {
        assert!(err.contains(part), "{part:?} in {err}");
    }
    assert!(!log.exists(), "refused before the run");

    // A report that is not one (e.g. the old plain-text form) is refused as such.
    std::fs::write(dir.path().join("old.txt"), "PASS at rest: still\nbring-up PASSED\n").unwrap();
    let o = run("udp://127.0.0.1:9", "1", &log, &["--bring-up-report", "old.txt"]);
    assert!(!o.status.success() && text(&o.stderr).contains("old.txt does not clear udp://127.0.0.1:9 to run: it is not a bring-up report"), "{}", text(&o.stderr));

    // The override: warned, then the run goes ahead (and finds no rig there).
    let o = run("udp://127.0.0.1:9", "1", &log, &["--skip-bring-up-check", "--link-timeout-ms", "50"]);
    let err = text(&o.stderr);
    assert!(err.contains("WARNING: --skip-bring-up-check: driving udp://127.0.0.1:9"), "{err}");
    assert!(!o.status.success() && err.contains("link"), "no rig there: {err}");
}

#[test]
fn killing_the_emulator_mid_run_fails_fast_with_a_link_error() {
    let mut emulator = EmulatorProcess::start();
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("cut.csv");
    let mut run = fjr()
        .args(["run", "--daq", &emulator.url(), "--controller", "MB", "--duration", "20", "--log"])
        .arg(&log)
        // The link timeout of the other loopback runs: the stop must still come fast.
        .args(["--skip-bring-up-check", "--link-timeout-ms", LINK_TIMEOUT_MS])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(700));
    emulator.child.kill().unwrap();
    let killed = Instant::now();
    let status = loop {
        if let Some(status) = run.try_wait().unwrap() {
            break status;
        }
        if killed.elapsed() > Duration::from_secs(3) {
            let _ = run.kill();
            panic!("fjr run still running 3 s after the emulator died");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let exited_after = killed.elapsed();
    let o = run.wait_with_output().unwrap();
    assert!(!status.success());
    assert!(exited_after < Duration::from_secs(1), "exited {exited_after:?} after the kill");
    let stderr = text(&o.stderr);
    assert!(stderr.contains("link"), "{stderr}");
    assert!(text(&o.stdout).contains("cycles"), "the report is printed: {}", text(&o.stdout));
}

#[cfg(not(feature = "quanser"))]
#[test]
fn quanser_without_the_feature_is_refused_clearly() {
    let dir = tempfile::tempdir().unwrap();
    // Said before the bring-up report is looked for.
    let o = run("quanser://q8_usb/0", "1", &dir.path().join("q.csv"), &[]);
    assert!(!o.status.success());
    assert!(text(&o.stderr).contains("built without the quanser feature"), "{}", text(&o.stderr));
}

#[test]
fn a_bad_daq_is_refused_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let o = run("tcp://127.0.0.1:1", "1", &dir.path().join("bad.csv"), &[]);
    assert!(!o.status.success());
    let stderr = text(&o.stderr);
    assert!(stderr.contains("expected sim, udp://HOST:PORT or quanser://CARD_TYPE/ID"), "{stderr}");
    assert!(!dir.path().join("bad.csv").exists());
}

#[test]
fn bring_up_on_the_simulated_plant_passes_every_check_but_the_watchdog_and_writes_its_report() {
    // The in-process plant (the paper's rig, coupled joints, ±90° hard stops with their
    // switches) has no watchdog: bring-up must fail on that check alone.
    let dir = tempfile::tempdir().unwrap();
    let report = dir.path().join("bring-up.toml");
    let o = fjr().args(["bring-up", "--daq", "sim", "--report"]).arg(&report).output().unwrap();
    assert!(!o.status.success());
    assert!(text(&o.stderr).contains("bring-up failed"), "{}", text(&o.stderr));
    let file = fjr_hw::bring_up::ReportFile::parse(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert!(!file.passed && file.rig.daq == "sim", "{file:?}");
    let failed: Vec<&str> = file.checks.iter().filter(|c| !c.passed).map(|c| c.name.as_str()).collect();
    assert_eq!(failed, ["watchdog"], "{file:?}");
    for check in ["at rest", "pulse joint 1", "pulse joint 0", "limit switches at rest", "limit switch joint 1 positive", "limit switch joint 0 negative"] {
        assert!(file.checks.iter().any(|c| c.name == check), "{check} in {file:?}");
    }
}

#[test]
fn settings_that_diverge_in_simulation_are_not_deployed_to_a_rig_without_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("nac.csv");
    // Nothing listens on the discard port: the refusal must come before any traffic.
    let nac = |extra: &[&str]| {
        fjr()
            .args(["run", "--daq", "udp://127.0.0.1:9", "--controller", "NAC", "--duration", "10", "--log"])
            .arg(&log)
            .arg("--skip-bring-up-check")
            .args(extra)
            .output()
            .unwrap()
    };
    let o = nac(&[]);
    let err = text(&o.stderr);
    assert!(!o.status.success());
    for part in ["NAC with these settings diverged at t = 6.5", "in simulation (10 s)", "nearest converging settings: derivative filters' λ × 3", "--deploy-diverging"] {
        assert!(err.contains(part), "{part:?} in {err}");
    }
    assert!(!log.exists(), "refused before the run");
    let o = nac(&["--deploy-diverging"]);
    let err = text(&o.stderr);
    assert!(err.contains("WARNING: NAC with these settings diverged") && err.contains("because of --deploy-diverging"), "{err}");
    assert!(!o.status.success(), "no rig there: {err}");
}

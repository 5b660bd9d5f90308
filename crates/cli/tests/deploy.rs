//! End-to-end tests of `fjr run` and `fjr rig-emulator` through the binary: the `sim`
//! backend, the UDP backend against the emulator on loopback, a link lost mid-run, and
//! the refusals of an unavailable or malformed `--daq`. Each takes a few seconds at most.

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

fn run(daq: &str, duration: &str, log: &Path) -> Output {
    fjr()
        .args(["run", "--daq", daq, "--controller", "MB", "--duration", duration, "--log"])
        .arg(log)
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
            .args(["rig-emulator", "--listen", "127.0.0.1:0"])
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
    let o = run("sim", "1", &log);
    assert!(o.status.success(), "{}\n{}", text(&o.stdout), text(&o.stderr));
    assert!(text(&o.stdout).contains("1000 cycles"), "{}", text(&o.stdout));
    let rows = link_rows(&log);
    assert_eq!(rows.len(), 1000);
    let trajectory = paper_rig();
    for (t, q) in rows {
        let r = trajectory.jet(t).q;
        for j in 0..2 {
            assert!((q[j] - r[j]).abs() < 0.02, "joint {j} off by {} at t = {t}", q[j] - r[j]);
        }
    }
}

#[test]
fn mb_over_udp_against_the_emulator() {
    let emulator = EmulatorProcess::start();
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("udp.csv");
    let o = run(&emulator.url(), "1", &log);
    assert!(o.status.success(), "{}\n{}", text(&o.stdout), text(&o.stderr));
    let rows = link_rows(&log);
    assert!((990..=1000).contains(&rows.len()), "{} rows", rows.len());
}

#[test]
fn killing_the_emulator_mid_run_fails_fast_with_a_link_error() {
    let mut emulator = EmulatorProcess::start();
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("cut.csv");
    let mut run = fjr()
        .args(["run", "--daq", &emulator.url(), "--controller", "MB", "--duration", "20", "--log"])
        .arg(&log)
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
    let o = run("quanser://q8_usb/0", "1", &dir.path().join("q.csv"));
    assert!(!o.status.success());
    assert!(text(&o.stderr).contains("built without the quanser feature"), "{}", text(&o.stderr));
}

#[test]
fn a_bad_daq_is_refused_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let o = run("tcp://127.0.0.1:1", "1", &dir.path().join("bad.csv"));
    assert!(!o.status.success());
    let stderr = text(&o.stderr);
    assert!(stderr.contains("expected sim, udp://HOST:PORT or quanser://CARD_TYPE/ID"), "{stderr}");
    assert!(!dir.path().join("bad.csv").exists());
}

#[test]
fn bring_up_on_the_simulated_plant_passes_every_check_but_the_watchdog_and_writes_its_report() {
    // The in-process plant (the paper's rig, coupled joints) has no watchdog: bring-up
    // must fail on that check alone. (Through the emulator it needs a client link
    // timeout above a loaded machine's hiccups, which `fjr` does not expose; the hw
    // crate's tests run it there.)
    let dir = tempfile::tempdir().unwrap();
    let report = dir.path().join("bring-up.txt");
    let o = fjr().args(["bring-up", "--daq", "sim", "--report"]).arg(&report).output().unwrap();
    assert!(!o.status.success());
    assert!(text(&o.stderr).contains("bring-up failed"), "{}", text(&o.stderr));
    let written = std::fs::read_to_string(&report).unwrap();
    for check in ["PASS at rest", "PASS pulse joint 1", "PASS pulse joint 0", "PASS limit switches", "FAIL watchdog"] {
        assert!(written.contains(check), "{check} in {written}");
    }
    assert!(written.trim_end().ends_with("bring-up FAILED"), "{written}");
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

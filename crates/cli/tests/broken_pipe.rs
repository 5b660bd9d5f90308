//! `fjr … | head -1`: a reader that closes standard output early must not make fjr
//! panic ("failed printing to stdout: Broken pipe"). On unix fjr restores the default
//! SIGPIPE action, so it ends quietly at its first write after the reader has gone —
//! as `cat` or `yes` do — and writes its files before it prints.

#![cfg(unix)]

use std::io::{BufRead, BufReader, Read};
use std::os::unix::process::ExitStatusExt;
use std::process::{Child, Command, ExitStatus, Stdio};

const SIGPIPE: i32 = 13;

fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_fjr"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the fjr binary runs")
}

/// Waits for `child` and returns its status and standard error.
fn finish(mut child: Child) -> (ExitStatus, String) {
    let mut stderr = String::new();
    child.stderr.take().expect("piped stderr").read_to_string(&mut stderr).expect("reading stderr");
    (child.wait().expect("fjr exits"), stderr)
}

/// No panic, no error message: the run ended by SIGPIPE (the closed pipe) or, if
/// every byte had already gone into the pipe, with success.
fn assert_quiet_end(what: &str, status: ExitStatus, stderr: &str, must_see_sigpipe: bool) {
    assert!(!stderr.contains("panicked") && !stderr.contains("Broken pipe"), "{what}: panic on a closed pipe:\n{stderr}");
    assert!(!stderr.contains("error:"), "{what}: an error on a closed pipe:\n{stderr}");
    assert_ne!(status.code(), Some(101), "{what}: exit status 101 is a panic");
    let by_sigpipe = status.signal() == Some(SIGPIPE);
    if must_see_sigpipe {
        assert!(by_sigpipe, "{what}: expected termination by SIGPIPE, got {status:?}\n{stderr}");
    } else {
        assert!(by_sigpipe || status.success(), "{what}: expected SIGPIPE or success, got {status:?}\n{stderr}");
    }
}

/// The read end closed before fjr writes anything: its first print meets a closed pipe.
fn closed_before_output(args: &[&str]) -> (ExitStatus, String) {
    let mut child = spawn(args);
    drop(child.stdout.take());
    finish(child)
}

#[test]
fn conditions_into_a_closed_pipe_ends_quietly() {
    let (status, stderr) = closed_before_output(&["conditions"]);
    assert_quiet_end("conditions", status, &stderr, true);
}

#[test]
fn simulate_into_a_closed_pipe_ends_quietly_after_writing_its_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let (status, stderr) = closed_before_output(&[
        "simulate", "--robot", "quanser_2dof", "--controller", "MB", "--duration", "0.2", "--out", out.to_str().unwrap(),
    ]);
    assert_quiet_end("simulate", status, &stderr, true);
    let csv = std::fs::read_to_string(out.join("simulate/quanser_2dof_mb/mb.csv")).expect("the CSV is written before any print");
    assert!(csv.starts_with("t,"));
}

/// `fjr dynamics … | head -1`: read one line, then close.
#[test]
fn dynamics_into_head_one_ends_quietly() {
    let dir = tempfile::tempdir().unwrap();
    let robot = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/quanser_2dof.toml");
    // Enough states that the JSON exceeds a pipe's buffer (64 KiB on Linux).
    let state = r#"{"q":[0.1,0.2],"qd":[0.3,0.4],"qdd":[0.5,0.6]}"#;
    let states = format!("{{\"states\":[{}]}}", vec![state; 400].join(","));
    let path = dir.path().join("states.json");
    std::fs::write(&path, states).unwrap();
    let mut child = spawn(&["dynamics", "--robot", robot, "--states", path.to_str().unwrap()]);
    let mut first = String::new();
    BufReader::new(child.stdout.take().expect("piped stdout")).read_line(&mut first).expect("one line");
    assert_eq!(first.trim(), "{");
    let (status, stderr) = finish(child);
    assert_quiet_end("dynamics | head -1", status, &stderr, false);
}

//! `fjr`: the command line of the workspace. Each subcommand parses its arguments,
//! calls `fjr-experiment` (or `fjr-hw`, `fjr-codegen`) and prints.

mod conditions;
mod deploy;
mod dynamics;
mod experiment;
mod simulate;
mod sweep;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// The fjr command line.
#[derive(Parser)]
#[command(name = "fjr", version, about = "Verified control of flexible-joint robots")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the link-side rigid dynamics (M, C, g, τ, friction) at given states, as JSON.
    Dynamics(dynamics::DynamicsArgs),
    /// The paper's comparison (Sec. 5) on the simulated rig: five controllers, 50 s,
    /// RMS of q̃l beside Table 2, CSV logs, a Markdown report and Figs. 4–8.
    Experiment(experiment::ExperimentArgs),
    /// One closed-loop run of one controller on any generated robot.
    Simulate(simulate::SimulateArgs),
    /// Where a controller converges: runs over one or two configuration keys and Monte
    /// Carlo draws, in parallel, into a CSV, a summary and maps (docs/sweep.md).
    Sweep(sweep::SweepArgs),
    /// The NAC's gain conditions (52)–(54), (61), (68), (69) and their constants.
    Conditions(conditions::ConditionsArgs),
    /// One controller on a real-time backend (sim, udp://HOST:PORT, quanser://TYPE/ID),
    /// with the safety layer and a per-cycle CSV log; on a rig (udp, quanser) only with
    /// a passing bring-up report for it.
    Run(deploy::RunArgs),
    /// A new rig's checks before its first trajectory (encoders at rest, a torque pulse
    /// per joint against the calibration, each joint driven slowly onto its limit
    /// switches, the watchdog), as the report `fjr run` requires.
    BringUp(deploy::BringUpArgs),
    /// Serve the simulated rig over UDP for `fjr run --daq udp://…`, until Ctrl-C.
    RigEmulator(deploy::RigEmulatorArgs),
}

fn main() -> ExitCode {
    restore_default_sigpipe();
    let result = match Cli::parse().command {
        Command::Dynamics(args) => dynamics::run(&args),
        Command::Experiment(args) => experiment::run(&args),
        Command::Simulate(args) => simulate::run(&args),
        Command::Sweep(args) => sweep::run(&args),
        Command::Conditions(args) => conditions::run(&args),
        Command::Run(args) => deploy::run(&args),
        Command::BringUp(args) => deploy::bring_up(&args),
        Command::RigEmulator(args) => deploy::emulator(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error:#}");
            ExitCode::FAILURE
        }
    }
}

/// Restores the default action of SIGPIPE (terminate) on unix, as a C program has.
///
/// The Rust runtime ignores SIGPIPE, so that a write to a closed pipe fails with
/// `BrokenPipe` instead — and `println!` turns that failure into a panic
/// ("failed printing to stdout: Broken pipe") in `fjr … | head -1`. With the default
/// action the process ends quietly at its first write after the reader has gone,
/// for every subcommand, the way `cat` or `yes` do (the shell reports status 141).
/// Every command writes its files before it prints to stdout, so a closed pipe cannot
/// cost its results; sockets are not affected (the UDP backends raise no SIGPIPE).
#[cfg(unix)]
#[allow(unsafe_code)]
fn restore_default_sigpipe() {
    // SAFETY: called first thing in `main`, before any other thread exists; SIG_DFL is
    // a valid disposition for SIGPIPE and no Rust code relies on SIGPIPE being ignored
    // (a write to a closed pipe then ends the process instead of returning EPIPE).
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// Elsewhere a closed pipe is not a signal; nothing to restore.
#[cfg(not(unix))]
fn restore_default_sigpipe() {}

//! The experiments behind the `fjr` command line, as a library: the five controllers
//! behind one interface ([`controllers::Kind`]) with their gains from a configuration
//! ([`settings`]) or designed from the robot's model, one closed-loop run and the
//! nearest-converging search ([`runner`]), the anatomy of a diverged run
//! ([`divergence`]), the report and figures ([`report`], [`plots`]), sweeps over
//! configuration keys ([`sweep`]) and the simulated plant as a rig for the real-time
//! loop ([`rig_adapter`]). The CLI parses arguments, calls these and prints.

pub mod controllers;
pub mod divergence;
pub mod linearized;
pub mod plots;
pub mod report;
pub mod rig_adapter;
pub mod robot;
pub mod runner;
pub mod settings;
pub mod sweep;

use indicatif::{ProgressBar, ProgressStyle};

/// A progress bar on standard error, hidden when it is not a terminal.
pub fn progress_bar(len: u64) -> ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len);
    if let Ok(style) = ProgressStyle::with_template("{spinner} [{elapsed_precise}] {wide_bar} {percent}% ({eta} left)") {
        bar.set_style(style);
    }
    bar
}

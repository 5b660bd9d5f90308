//! `fjr run`'s bring-up gate: on a rig, a passing bring-up report made for this
//! backend, calibration and limit-switch wiring, at `--bring-up-report` or the default
//! path where `fjr bring-up` writes it; else a refusal naming the report, why, and the
//! command that makes one.

use std::path::{Path, PathBuf};

use anyhow::{bail, Result};
use fjr_hw::bring_up::ReportFile;
use fjr_hw::daq_url::DaqUrl;
use fjr_hw::RigCalibration;

use super::{identity, RunArgs};

/// The default bring-up report of backend `daq`: `bring-up-<daq>.toml` in the working
/// directory, e.g. `bring-up-udp-127.0.0.1-9000.toml`, `bring-up-quanser-q8_usb-0.toml`.
pub(super) fn default_report(daq: &DaqUrl) -> PathBuf {
    let name: String = daq
        .to_string()
        .replace("://", "-")
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-') { c } else { '-' })
        .collect();
    PathBuf::from(format!("bring-up-{name}.toml"))
}

/// The rig file's name for the report and the messages.
pub(super) fn rig_file(path: Option<&Path>) -> String {
    path.map_or_else(|| "hw/rigs/quanser_2dof.toml (shipped)".to_string(), |p| p.display().to_string())
}

/// Before `fjr run` drives a rig: a passing bring-up report for it, unless skipped.
pub(super) fn require_bring_up(args: &RunArgs, calibration: &RigCalibration<2>) -> Result<()> {
    let rig = identity(&args.daq, calibration, &args.backend)?;
    let path = args.bring_up_report.clone().unwrap_or_else(|| default_report(&args.daq));
    if args.skip_bring_up_check {
        eprintln!(
            "WARNING: --skip-bring-up-check: driving {} without checking for a passing bring-up report ({})",
            args.daq,
            path.display()
        );
        return Ok(());
    }
    let how = format!(
        "bring the rig up with `fjr bring-up --daq {}{}{} --report {}` (it checks the encoders, drives each joint slowly onto \
         its limit switches and trips the watchdog), or pass --skip-bring-up-check if you know this rig is safe",
        args.daq,
        args.rig.as_ref().map(|r| format!(" --rig {}", r.display())).unwrap_or_default(),
        args.backend.command_line(),
        path.display()
    );
    let text = match std::fs::read_to_string(&path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            bail!("no bring-up report for {} at {}: {how}", args.daq, path.display())
        }
        Err(e) => bail!("cannot read the bring-up report {}: {e}", path.display()),
    };
    let accepted = ReportFile::parse(&text).and_then(|file| file.accept_for(&rig).map(|()| file));
    match accepted {
        Ok(file) => {
            println!("bring-up report {}: PASSED for {} (calibration {})", path.display(), file.rig.daq, file.rig.calibration);
            Ok(())
        }
        Err(refusal) => bail!("the bring-up report {} does not clear {} to run: {refusal}; {how}", path.display(), args.daq),
    }
}

//! Helpers of the end-to-end test (`tests/arm7.rs`): where the workspace and the
//! fixtures are, a copy of the workspace's tracked files to work in, and a command
//! run with its wall time.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};

/// The workspace root (two levels above this package).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().expect("the workspace root exists")
}

/// A fixture file of this package (`tests/e2e/fixtures/NAME`).
pub fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures").join(name)
}

/// Copies every file git tracks in the workspace `root` (the working-tree versions)
/// into `dest`: a workspace to add a robot to without touching this one.
pub fn copy_tracked_files(root: &Path, dest: &Path) -> Result<usize> {
    let listed = Command::new("git").arg("-C").arg(root).args(["ls-files", "-z"]).output().context("running git ls-files")?;
    if !listed.status.success() {
        bail!("git ls-files in {}: {}", root.display(), String::from_utf8_lossy(&listed.stderr));
    }
    let mut copied = 0;
    for name in listed.stdout.split(|&b| b == 0).filter(|n| !n.is_empty()) {
        let relative = Path::new(std::str::from_utf8(name).context("a tracked file name is not UTF-8")?);
        let (from, to) = (root.join(relative), dest.join(relative));
        if !from.is_file() {
            continue; // deleted in the working tree
        }
        std::fs::create_dir_all(to.parent().expect("a file has a parent")).with_context(|| format!("creating {}", to.display()))?;
        std::fs::copy(&from, &to).with_context(|| format!("copying {}", from.display()))?;
        copied += 1;
    }
    Ok(copied)
}

/// Runs `command`, failing with its output if it fails; returns its output and wall time.
pub fn timed(command: &mut Command) -> Result<(Output, Duration)> {
    let started = Instant::now();
    let output = command.output().with_context(|| format!("running {command:?}"))?;
    let elapsed = started.elapsed();
    if !output.status.success() {
        bail!(
            "{command:?} failed ({}):\n{}\n{}",
            output.status,
            String::from_utf8_lossy(&output.stdout),
            String::from_utf8_lossy(&output.stderr)
        );
    }
    Ok((output, elapsed))
}

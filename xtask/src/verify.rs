//! `cargo xtask verify [--full]`: the verification suite (`cargo test -p
//! fjr-verification`), then the summary of every claim (`verify_summary`: the claim,
//! robots and cases, worst margin, holds, expected; the constants of Sec. 5.1 beside
//! the paper's). Without `--full` the summary uses the quick budget; `--full` also
//! runs the `#[ignore]`d long tests and the summary with the full budget. Both are
//! built with the optimized test profile (release would optimize every generated
//! robot).

use std::process::Command;

use anyhow::{bail, Context, Result};
use clap::Args;

/// Arguments of `cargo xtask verify`.
#[derive(Args)]
pub struct VerifyArgs {
    /// Also run the long tests, and the summary with the full budget.
    #[arg(long)]
    full: bool,
}

fn cargo() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
}

fn run_checked(mut command: Command, what: &str) -> Result<()> {
    let status = command.status().with_context(|| format!("running {what}"))?;
    if !status.success() {
        bail!("{what} failed");
    }
    Ok(())
}

/// Runs `cargo xtask verify`.
pub fn run(args: &VerifyArgs) -> Result<()> {
    let mut tests = cargo();
    tests.args(["test", "-p", "fjr-verification", "--"]);
    if args.full {
        tests.args(["--include-ignored", "--nocapture", "--test-threads=1"]);
    }
    run_checked(tests, "the verification suite")?;
    let mut summary = cargo();
    summary.args(["run", "--profile", "test", "-p", "fjr-verification", "--bin", "verify_summary"]);
    if !args.full {
        summary.args(["--", "--quick"]);
    }
    run_checked(summary, "the claims summary")
}

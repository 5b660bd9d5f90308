//! `fjr conditions`: the gain conditions (52)–(54), (61), (68), (69) of Sec. 4.3 and
//! the constants they use, for the NAC gains of a configuration (the paper's by
//! default), as a table: condition, left side, right side, holds or not.
//!
//! The conditions are evaluated twice: with the constants printed in Sec. 5.1 and with
//! the constants recomputed for the rig (`fjr-verification`).

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use fjr_controller::FlexibleParameters;
use fjr_robots::generated::Quanser2dof;
use fjr_robots::RigidDynamics;
use fjr_verification::conditions::{self, ConditionRow};
use fjr_verification::constants::rig_constants;
use fjr_verification::rig::Constants;

use crate::controllers::{Kind, NacKind, RobotContext};
use crate::settings;

/// Arguments of `fjr conditions`.
#[derive(Args)]
pub struct ConditionsArgs {
    /// TOML configuration (as for `fjr experiment`; its `[nac]` gains are used).
    #[arg(long)]
    config: Option<PathBuf>,
}

/// Runs `fjr conditions`.
pub fn run(args: &ConditionsArgs) -> Result<()> {
    let config = match &args.config {
        Some(path) => settings::load(path)?,
        None => settings::Config::default(),
    };
    let context = RobotContext {
        rig: true,
        beta: Quanser2dof::nominal_base_parameters(),
        flexible: FlexibleParameters::paper_rig(),
        design: None,
    };
    // x̄f of (38) has 6n + 1 = 13 entries for the rig.
    let gains = <NacKind<13> as Kind<Quanser2dof, 2, 5, 7>>::gains(&config, &context)?;
    let computed = rig_constants();
    for (title, constants) in [("printed in Sec. 5.1", Constants::printed()), ("recomputed for the rig", computed)] {
        let setting = conditions::Config { gains, constants, ..conditions::Config::paper() };
        println!("Constants {title}: ‖q̇ld‖ ≤ {:.6}, λmax{{M}} = {:.6}, λmin{{M}} = {:.6}, kC1 = {:.6}", constants.speed, constants.mass_max, constants.mass_min, constants.kc1);
        print_table(&conditions::evaluate(&setting));
        println!();
    }
    Ok(())
}

fn print_table(rows: &[ConditionRow]) {
    let width = rows.iter().map(|r| r.name.chars().count()).max().unwrap_or(9).max(9);
    println!("| {:<width$} | {:>12} | {:>12} | holds |", "condition", "left", "right");
    println!("|{}|{}|{}|-------|", "-".repeat(width + 2), "-".repeat(14), "-".repeat(14));
    for r in rows {
        let holds = if r.holds { "yes" } else { "NO" };
        println!("| {:<width$} | {:>12.6} | {:>12.6} | {holds:>5} |", r.name, r.left, r.right);
    }
}

//! `fjr conditions`: the gain conditions (52)–(54), (61), (68), (69) of Sec. 4.3 and
//! the constants they use, for the NAC gains of a configuration (the paper's by
//! default), as a table: condition, left side, right side, holds or not.
//!
//! On the rig (the default) the conditions are evaluated twice: with the constants
//! printed in Sec. 5.1 and with the constants recomputed for the rig over its
//! elbow's range (`fjr-conditions`). On any other robot (`--robot NAME`) once, with its constants
//! sampled over its joint ranges and its default reference, for its NAC gains (the
//! configuration's or the defaults, see `controllers`).

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use fjr_robots::generated::{visit_robot, Quanser2dof};
use fjr_robots::{RigidDynamics, RobotVisitor, ScaledRegressor};
use fjr_conditions::conditions::{self, ConditionRow, Constants};
use fjr_conditions::constants::{sampled_constants, two_joint_constants};

use fjr_experiment::controllers::{Kind, NacKind};
use fjr_experiment::{robot, settings};

/// Arguments of `fjr conditions`.
#[derive(Args)]
pub struct ConditionsArgs {
    /// TOML configuration (as for `fjr experiment`; its `[nac]` gains are used).
    #[arg(long)]
    config: Option<PathBuf>,
    /// A generated robot; default the paper's rig `quanser_2dof`.
    #[arg(long)]
    robot: Option<String>,
}

/// Configurations the constants of a robot other than the rig are sampled at.
const SAMPLES: usize = 512;

/// Runs `fjr conditions`.
pub fn run(args: &ConditionsArgs) -> Result<()> {
    if let Some(robot) = args.robot.as_deref().filter(|r| *r != Quanser2dof::NAME) {
        let own = settings::load_table(args.config.as_deref())?;
        let mut conditions = RobotConditions(&own);
        return visit_robot(robot, &mut conditions).unwrap_or_else(|| Err(robot::unknown_robot(robot)));
    }
    let (config, context) = crate::experiment::rig_setup(args.config.as_deref())?;
    // x̄f of (38) has 6n + 1 = 13 entries for the rig.
    let gains = <NacKind<13> as Kind<Quanser2dof, 2, 5, 7>>::gains(&config, &context)?;
    let (parameters, duration) = (context.parameters, config.duration.unwrap_or(settings::DEFAULT_DURATION));
    let reference = settings::configured_trajectory(&config, robot::trajectory::<Quanser2dof, 2, 5>())?;
    let elbow = robot::joint_ranges::<Quanser2dof, 2, 5>()[1];
    let computed = two_joint_constants::<Quanser2dof, 5>(&parameters.beta, elbow, &reference, duration);
    for (title, constants) in [("printed in Sec. 5.1", Constants::printed()), ("recomputed for the rig", computed)] {
        let setting = conditions::Config::favourable(gains, parameters.flexible, constants);
        println!("Constants {title}: ‖q̇ld‖ ≤ {:.6}, λmax{{M}} = {:.6}, λmin{{M}} = {:.6}, kC1 = {:.6}", constants.speed, constants.mass_max, constants.mass_min, constants.kc1);
        print_table(&conditions::evaluate(&setting));
        println!();
    }
    Ok(())
}

/// `fjr conditions --robot` for the robot it visits, with this configuration (over the
/// robot's defaults).
struct RobotConditions<'a>(&'a toml::Table);

impl RobotVisitor for RobotConditions<'_> {
    type Output = Result<()>;

    fn visit<R, const N: usize, const P: usize, const S: usize, const X: usize>(&mut self) -> Result<()>
    where
        R: ScaledRegressor<N, P, S>,
    {
        robot_conditions::<R, N, P, S, X>(&settings::for_robot::<R, N, P>(self.0)?)
    }
}

/// The conditions for robot `R` with its sampled constants.
fn robot_conditions<R, const N: usize, const P: usize, const S: usize, const X: usize>(config: &settings::Config) -> Result<()>
where
    R: ScaledRegressor<N, P, S>,
{
    let context = robot::context::<R, N, P, S>(config)?;
    let (beta, flexible) = (context.parameters.beta, context.parameters.flexible);
    let gains = <NacKind<X> as Kind<R, N, P, S>>::gains(config, &context)?;
    let reference = robot::trajectory::<R, N, P>();
    let duration = config.duration.unwrap_or(settings::DEFAULT_DURATION);
    let sampled = sampled_constants::<R, N, P>(&beta, &robot::joint_ranges::<R, N, P>(), &reference, duration, SAMPLES);
    let c = sampled.constants;
    println!(
        "Constants of {} (sampled at {} configurations over the joint ranges; the default reference over [0, {duration}] s):",
        R::NAME,
        sampled.samples
    );
    println!(
        "  ‖q̇ld‖ ≤ {:.6}, λmax{{M}} = {:.6}, λmin{{M}} = {:.6} (extremes seen), kC1 = {:.6} (sampled: a lower bound on the supremum; ‖c(q)‖_F at the same samples ≤ {:.6})",
        c.speed, c.mass_max, c.mass_min, c.kc1, sampled.frobenius
    );
    println!("  ε̄ = ‖W‖_F = 0 in (54): the most favourable values (neither is known for this robot).");
    let setting = conditions::Config::favourable(gains, flexible, c);
    print_table(&conditions::evaluate(&setting));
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

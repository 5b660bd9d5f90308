//! `fjr simulate`: one closed-loop run of one controller on any generated robot.
//!
//! The configuration is layered over the robot's default configuration (the rig's: the
//! paper's gains and reference); the robot's flexible-joint data come from its
//! description (only the rig's has them) or the configuration's `[flexible]`, and the
//! defaults of the reference and of the gains neither sets are in
//! `fjr_experiment::robot` and `docs/gains.md`. Sensing is exact and the derivatives
//! analytic unless the configuration says otherwise.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use fjr_robots::generated::visit_robot;
use fjr_robots::{RigidDynamics, RobotVisitor, ScaledRegressor};

use fjr_experiment::controllers::{AjtfKind, AnnKind, DcbdKind, Kind, MbKind, NacKind};
use fjr_experiment::linearized::RestMode;
use fjr_experiment::robot::{context, trajectory, unknown_robot, ControllerName};
use fjr_experiment::runner::{rest_modes, run_configured, samples_per_run, DerivativePolicy, Env, Outcome, SensingMode};
use fjr_experiment::settings::{self, Config};
use fjr_experiment::{linearized, plots, progress_bar, report};
use toml::Table;

/// Arguments of `fjr simulate`.
#[derive(Args)]
pub struct SimulateArgs {
    /// A generated robot (`quanser_2dof`, `scara_rrpr`, …).
    #[arg(long)]
    robot: String,
    /// The controller: MB, NAC, DC-BD, AJTF or ANN (case-insensitive).
    #[arg(long, value_enum, ignore_case = true)]
    controller: ControllerName,
    /// TOML configuration (as for `fjr experiment`).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Run length [s] (overrides the configuration's `duration`).
    #[arg(long)]
    duration: Option<f64>,
    /// Output directory; results go to DIR/simulate/<robot>_<controller>.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Write one CSV row per K samples (K ≥ 1; 1: every sample) and always the last
    /// one. Decimates the CSV log only: the simulation, the RMS and the figures use
    /// every sample.
    #[arg(long, value_name = "K", default_value_t = report::DEFAULT_LOG_EVERY, value_parser = report::parse_log_every)]
    log_every: usize,
}

/// Runs `fjr simulate`.
pub fn run(args: &SimulateArgs) -> Result<()> {
    let mut own = settings::load_table(args.config.as_deref())?;
    if let Some(d) = args.duration {
        own.insert("duration".into(), d.into());
    }
    let mut run = Simulate { args, own: &own, name: args.controller };
    visit_robot(&args.robot, &mut run).unwrap_or_else(|| Err(unknown_robot(&args.robot)))
}

/// `fjr simulate` for the robot it visits.
struct Simulate<'a> {
    args: &'a SimulateArgs,
    /// The run's own configuration (over the robot's defaults).
    own: &'a Table,
    name: ControllerName,
}

impl RobotVisitor for Simulate<'_> {
    type Output = Result<()>;

    fn visit<R, const N: usize, const P: usize, const S: usize, const X: usize>(&mut self) -> Result<()>
    where
        R: ScaledRegressor<N, P, S>,
    {
        let config = settings::for_robot::<R, N, P>(self.own)?;
        simulate::<R, N, P, S, X>(self.args, &config, self.name)
    }
}

/// One run of controller `name` on robot `R`.
fn simulate<R, const N: usize, const P: usize, const S: usize, const X: usize>(
    args: &SimulateArgs,
    config: &Config,
    name: ControllerName,
) -> Result<()>
where
    R: ScaledRegressor<N, P, S>,
{
    let nominal = context::<R, N, P, S>(config)?;
    let env = Env::from_config(config, nominal, trajectory::<R, N, P>(), SensingMode::Ideal, DerivativePolicy::Configured)?;
    let (modes, outcome) = match name {
        ControllerName::Mb => linearized_and_run::<MbKind, R, N, P, S>(config, &env),
        ControllerName::Nac => linearized_and_run::<NacKind<X>, R, N, P, S>(config, &env),
        ControllerName::Dcbd => linearized_and_run::<DcbdKind, R, N, P, S>(config, &env),
        ControllerName::Ajtf => linearized_and_run::<AjtfKind, R, N, P, S>(config, &env),
        ControllerName::Ann => linearized_and_run::<AnnKind, R, N, P, S>(config, &env),
    }
    .with_context(|| format!("{} on {}", args.controller, R::NAME))?;
    let dir = args.out.join("simulate").join(format!("{}_{}", R::NAME, outcome.slug));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    // Files first, then standard output (as `fjr experiment`: see `main` on SIGPIPE).
    report::write_run_csv(&dir, &outcome, args.log_every)?;
    let lines = vec![(outcome.controller.to_string(), &outcome)];
    plots::joint_figure(&dir.join("link_positions.png"), "link position q_l", &lines, |s| s.ql, true)?;
    plots::joint_figure(&dir.join("torques.png"), "motor torque τ_m", &lines, |s| s.tau, false)?;
    println!("{} on {}: {} after {} s", outcome.controller, R::NAME, outcome.status(), env.duration);
    let [w0, w1] = env.run.rms_window;
    match &outcome.log.rms {
        Some(rms) => {
            let cells: Vec<String> = rms.iter().enumerate().map(|(i, x)| format!("joint {}: {x:.4e}", i + 1)).collect();
            println!("RMS of q̃l over {w0}–{w1} s: {}", cells.join(", "));
        }
        None => println!("RMS of q̃l over {w0}–{w1} s: n/a (the run does not cover the window)"),
    }
    println!("{}", linearized::summary(&modes));
    for line in report::effects_lines::<R, N, P>(&env)? {
        println!("  - {line}");
    }
    println!("wrote {}", dir.display());
    Ok(())
}

/// Kind `K`'s loop linearized at rest along the reference ([`linearized`]), then its run.
fn linearized_and_run<K, R, const N: usize, const P: usize, const S: usize>(config: &Config, env: &Env<N, P>) -> Result<(Vec<RestMode<N>>, Outcome<N>)>
where
    K: Kind<R, N, P, S>,
    R: RigidDynamics<N, P>,
{
    let modes = rest_modes::<K, R, N, P, S>(config, env, &linearized::configurations(&env.trajectory, env.duration))?;
    let progress = progress_bar(samples_per_run(env));
    let outcome = run_configured::<K, R, N, P, S>(config, env, &progress)?;
    progress.finish_and_clear();
    Ok((modes, outcome))
}

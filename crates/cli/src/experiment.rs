//! `fjr experiment`: the paper's comparison (Sec. 5) on the simulated rig — all five
//! controllers, 50 s at T = 1 ms, the trajectory (76)–(77) and the gains of Sec. 5.1 —
//! with the RMS of q̃l over 20–50 s beside the hardware's Table 2, per-run CSV logs,
//! a Markdown report and the plots of Figs. 4–8.
//!
//! By default the plant is sensed as on the rig (encoder quantization, the average
//! velocity filter (71)–(73)) and NAC, AJTF and ANN use the filtered derivatives
//! (74)–(75) (the paper names them for the NAC and the AJTF; the ANN's q̈l, q⃛l have no
//! other source on a rig); MB uses its model-based (analytic) q̇md, q̈md; DC-BD needs
//! none. `--ideal`: exact sensing and analytic derivatives everywhere.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;
use fjr_experiment::controllers::{AjtfKind, AnnKind, DcbdKind, MbKind, NacKind, RobotContext};
use fjr_experiment::runner::{run_searched, samples_per_run, DerivativePolicy, Env, Searched, SensingMode};
use fjr_experiment::settings::{self, Config};
use fjr_experiment::{plots, progress_bar, report, robot};
use fjr_robots::generated::Quanser2dof;

/// Arguments of `fjr experiment`.
#[derive(Args)]
pub struct ExperimentArgs {
    /// TOML configuration (gains, V, effects, duration, reference); every field optional.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Output directory; results go to DIR/experiment.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Exact sensing and analytic derivatives (replaces the configuration's
    /// `[effects]` and `derivatives`; a `parameter_error` still applies).
    #[arg(long)]
    ideal: bool,
    /// Write one CSV row per K samples (K ≥ 1; 1: every sample, 50 001 rows per 50 s
    /// run) and always the last one. Decimates the CSV logs only: the simulation, the
    /// RMS and the figures use every sample.
    #[arg(long, value_name = "K", default_value_t = report::DEFAULT_LOG_EVERY, value_parser = report::parse_log_every)]
    log_every: usize,
}

/// The rig's configuration and the controllers' context: the configuration file at
/// `path` (if any) over the rig's default configuration, the paper's.
pub(crate) fn rig_setup(path: Option<&Path>) -> Result<(Config, RobotContext<2, 5>)> {
    let config = settings::for_robot::<Quanser2dof, 2, 5>(&settings::load_table(path)?)?;
    let context = robot::context::<Quanser2dof, 2, 5, 7>(&config)?;
    Ok((config, context))
}

/// The rig's runs, in the order of Table 2's columns.
pub type RigRuns = Vec<Searched<2>>;

/// Runs `fjr experiment`.
pub fn run(args: &ExperimentArgs) -> Result<()> {
    let (config, nominal) = rig_setup(args.config.as_deref())?;
    let (mode, policy) = if args.ideal {
        (SensingMode::Ideal, DerivativePolicy::Analytic)
    } else {
        (SensingMode::Rig, DerivativePolicy::Paper)
    };
    let env = Env::from_config(&config, nominal, robot::trajectory::<Quanser2dof, 2, 5>(), mode, policy)?;
    let dir = args.out.join("experiment");
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;

    let progress = progress_bar(5 * samples_per_run(&env));
    type Q = Quanser2dof;
    let runs: RigRuns = vec![
        run_searched::<MbKind, Q, 2, 5, 7>(&config, &env, &progress)?,
        run_searched::<DcbdKind, Q, 2, 5, 7>(&config, &env, &progress)?,
        run_searched::<AjtfKind, Q, 2, 5, 7>(&config, &env, &progress)?,
        run_searched::<AnnKind, Q, 2, 5, 7>(&config, &env, &progress)?,
        run_searched::<NacKind<13>, Q, 2, 5, 7>(&config, &env, &progress)?,
    ];
    progress.finish_and_clear();

    // Files first, then standard output: a reader that leaves early (`| head`) ends
    // the process at its next print (SIGPIPE, see `main`), never before the results.
    let effects = report::effects_lines::<Quanser2dof, 2, 5>(&env)?;
    for outcome in runs.iter().flat_map(|s| std::iter::once(&s.configured).chain(&s.nearest)) {
        report::write_run_csv(&dir, outcome, args.log_every)?;
    }
    let figures = plots::experiment_figures(&dir, &runs)?;
    let path = dir.join("report.md");
    std::fs::write(&path, report::markdown(&runs, &env, &effects, &figures, args.ideal, args.log_every))
        .with_context(|| format!("writing {}", path.display()))?;
    print!("{}", report::table_text(&runs, &env, &effects));
    println!("wrote {} (CSV logs, {} figures)", path.display(), figures.len());
    Ok(())
}

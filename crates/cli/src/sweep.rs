//! `fjr sweep`: where a controller converges, and how well — one or two axes over any
//! configuration key and seeded Monte Carlo draws, every run as `fjr simulate` runs
//! its configuration, in parallel, into a CSV, a Markdown summary and PNG maps
//! (docs/sweep.md).
//!
//! The sweep itself is `fjr_experiment::sweep`.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use anyhow::{anyhow, bail, Context, Result};
use clap::Args;
use fjr_robots::generated::visit_robot;
use fjr_robots::{RobotVisitor, ScaledRegressor};
use toml::Table;

use fjr_experiment::controllers::{AjtfKind, AnnKind, DcbdKind, Kind, MbKind, NacKind};
use fjr_experiment::progress_bar;
use fjr_experiment::robot::{self, ControllerName};
use fjr_experiment::sweep::output::{self, About};
use fjr_experiment::sweep::spec::SweepTable;
use fjr_experiment::sweep::{maps, run};

/// Arguments of `fjr sweep`.
#[derive(Args)]
pub struct SweepArgs {
    /// A generated robot (`quanser_2dof`, `scara_rrpr`, …).
    #[arg(long)]
    robot: String,
    /// The controller: MB, NAC, DC-BD, AJTF or ANN (case-insensitive).
    #[arg(long, value_enum, ignore_case = true)]
    controller: ControllerName,
    /// A configuration with a `[sweep]` table (docs/sweep.md).
    #[arg(long)]
    config: PathBuf,
    /// Output directory; results go to DIR/sweep/<config file stem>.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Plan and check every point (its configuration, controller and plant), print
    /// the number of runs, and stop without running any.
    #[arg(long)]
    check: bool,
}

/// Runs `fjr sweep`.
pub fn run(args: &SweepArgs) -> Result<()> {
    // First, so that Ctrl-C from here on keeps what finished.
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst)).context("installing the Ctrl-C handler")?;
    let (spec, base) = load(&args.config)?;
    let name = args.controller;
    let mut sweep = Sweep { args, spec: &spec, base: &base, stop: &stop, name };
    visit_robot(&args.robot, &mut sweep).unwrap_or_else(|| Err(robot::unknown_robot(&args.robot)))
}

/// `fjr sweep` of one controller on the robot it visits.
struct Sweep<'a> {
    args: &'a SweepArgs,
    spec: &'a SweepTable,
    base: &'a Table,
    stop: &'a AtomicBool,
    name: ControllerName,
}

impl RobotVisitor for Sweep<'_> {
    type Output = Result<()>;

    fn visit<R, const N: usize, const P: usize, const S: usize, const X: usize>(&mut self) -> Result<()>
    where
        R: ScaledRegressor<N, P, S>,
    {
        let (args, spec, base, stop) = (self.args, self.spec, self.base, self.stop);
        match self.name {
            ControllerName::Mb => sweep::<MbKind, R, N, P, S>(args, spec, base, stop),
            ControllerName::Nac => sweep::<NacKind<X>, R, N, P, S>(args, spec, base, stop),
            ControllerName::Dcbd => sweep::<DcbdKind, R, N, P, S>(args, spec, base, stop),
            ControllerName::Ajtf => sweep::<AjtfKind, R, N, P, S>(args, spec, base, stop),
            ControllerName::Ann => sweep::<AnnKind, R, N, P, S>(args, spec, base, stop),
        }
    }
}

/// The `[sweep]` table and the rest of the configuration file.
fn load(path: &Path) -> Result<(SweepTable, Table)> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut table: Table = text.parse().with_context(|| format!("{}: invalid TOML", path.display()))?;
    let sweep = table.remove("sweep").ok_or_else(|| anyhow!("{}: no [sweep] table (docs/sweep.md)", path.display()))?;
    let spec: SweepTable = sweep.try_into().map_err(|e| anyhow!("{}: [sweep]: {}", path.display(), e.to_string().trim_end()))?;
    Ok((spec, table))
}

/// Plans, runs and writes the sweep of `K` on `R`.
fn sweep<K, R, const N: usize, const P: usize, const S: usize>(args: &SweepArgs, spec: &SweepTable, base: &Table, stop: &AtomicBool) -> Result<()>
where
    K: Kind<R, N, P, S>,
    R: ScaledRegressor<N, P, S>,
{
    let file = args.config.display();
    let plan = run::plan::<K, R, N, P, S>(spec, base).with_context(|| format!("{file}"))?;
    if args.check {
        println!("{file}: {} runs of {} on {}, every point checked", plan.runs.len(), K::NAME, R::NAME);
        return Ok(());
    }
    let threads = if args.threads == 0 { rayon::current_num_threads() } else { args.threads };
    eprintln!("sweep: {} runs of {} on {} ({} threads)", plan.runs.len(), K::NAME, R::NAME, threads);
    let progress = progress_bar(run::total_samples(&plan));
    let started = Instant::now();
    let results = run::execute::<K, R, N, P, S>(&plan, threads, &progress, stop)?;
    progress.finish_and_clear();
    let wall_s = started.elapsed().as_secs_f64();
    let interrupted = results.iter().any(Option::is_none);
    let stem = args.config.file_stem().map_or("sweep".into(), |s| s.to_string_lossy().into_owned());
    let dir = args.out.join("sweep").join(stem);
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    output::write(&dir.join("runs.csv"), &output::csv(&plan, &results)?)?;
    let cells = output::cells(&plan, &results);
    let mc = !plan.draws.is_empty();
    let mut figures = Vec::new();
    match &plan.axes[..] {
        [x, y] => {
            maps::heat_map(&dir.join("map.png"), x, y, &cells, N, mc)?;
            figures.push("map.png".to_string());
        }
        [x] => {
            maps::line_plot(&dir.join("map.png"), x, &cells, N, mc)?;
            figures.push("map.png".to_string());
        }
        _ => {}
    }
    let first = plan.runs.first().map(|r| (r.env.duration, r.env.run.rms_window)).unwrap_or((0.0, [0.0, 0.0]));
    let about = About {
        controller: K::NAME,
        robot: R::NAME,
        config: &args.config,
        threads,
        wall_s,
        interrupted,
        duration: first.0,
        window: first.1,
        figures: &figures,
    };
    output::write(&dir.join("summary.md"), &output::summary(&plan, &results, &about))?;
    let done = results.iter().filter(|r| r.is_some()).count();
    if interrupted {
        bail!("interrupted: {done} of {} runs finished, written to {}", plan.runs.len(), dir.display());
    }
    println!("{done} runs in {wall_s:.1} s on {threads} threads; wrote {}", dir.display());
    Ok(())
}

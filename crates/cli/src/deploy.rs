//! `fjr run`, `fjr bring-up` and `fjr rig-emulator`: a controller of the comparison on a real-time
//! backend — the in-process simulated rig (`sim`), a rig (or the emulator) over UDP,
//! or a Quanser board — and the rig emulator that serves the simulated plant over UDP.
//!
//! `fjr run` builds the controller exactly as `fjr experiment` does on the rig (the
//! same configuration file, gains and derivative sources, through [`Kind`]), senses
//! velocities with the rig's average filter (71)–(73), and runs the fixed-rate loop of
//! `fjr-hw` with its safety layer, writing one CSV row per cycle. Ctrl-C stops either
//! command cleanly (zero torque first).
//!
//! On a rig (`udp`, `quanser`) `fjr run` first requires a passing bring-up report made
//! for that backend, calibration and limit-switch wiring (`fjr bring-up` writes it; by
//! default both use `bring-up-<backend>.toml` in the working directory), unless
//! `--skip-bring-up-check`; then it checks the settings in simulation.

mod backend;
mod gate;

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use anyhow::{anyhow, bail, Context, Result};
use clap::Args;
use fjr_controller::{Controller, Setup};
use fjr_hw::bring_up::{BringUpConfig, LimitCheck, ReportFile};
use fjr_hw::control_loop::{install_ctrlc_handler, run_loop, LoopConfig};
use fjr_hw::daq_url::DaqUrl;
use fjr_hw::emulator::{Emulator, EmulatorConfig, EmulatorReport};
use fjr_hw::log::CsvLog;
use fjr_hw::{Daq, RigCalibration, SafetyConfig};
use fjr_robots::generated::Quanser2dof;
use indicatif::ProgressBar;

use fjr_experiment::controllers::{AjtfKind, AnnKind, DcbdKind, Kind, MbKind, NacKind};
use fjr_experiment::robot::{self, ControllerName};
use fjr_experiment::rig_adapter::{PlantRig, RigController};
use fjr_experiment::runner::{derivatives_for, run_searched, DerivativePolicy, Env, SensingMode};
use fjr_experiment::settings::Config;
use backend::{identity, with_daq, BackendArgs};
use gate::{default_report, require_bring_up, rig_file};

/// Set by Ctrl-C (SIGINT/SIGTERM); the loop and the emulator stop on it.
static STOP: AtomicBool = AtomicBool::new(false);

/// Arguments of `fjr run`.
#[derive(Args)]
pub struct RunArgs {
    /// The backend: `sim`, `udp://HOST:PORT` or `quanser://CARD_TYPE/ID`.
    #[arg(long)]
    daq: DaqUrl,
    /// The controller: MB, NAC, DC-BD, AJTF or ANN (case-insensitive).
    #[arg(long, value_enum, ignore_case = true)]
    controller: ControllerName,
    /// TOML configuration as for `fjr experiment` (gains, derivatives, trajectory).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Run length in seconds (else the configuration's `duration`, else until Ctrl-C).
    #[arg(long)]
    duration: Option<f64>,
    /// The CSV log, one row per cycle.
    #[arg(long)]
    log: PathBuf,
    /// The rig file (default: the shipped `hw/rigs/quanser_2dof.toml`).
    #[arg(long)]
    rig: Option<PathBuf>,
    /// Run on a rig (udp, quanser) even though these settings diverge in simulation.
    #[arg(long)]
    deploy_diverging: bool,
    /// The bring-up report a rig needs (default: `bring-up-<backend>.toml`, where
    /// `fjr bring-up` writes it).
    #[arg(long, value_name = "FILE")]
    bring_up_report: Option<PathBuf>,
    /// Run on a rig without a passing bring-up report for it: only if you know the
    /// rig's encoders, limit switches and watchdog work.
    #[arg(long)]
    skip_bring_up_check: bool,
    #[command(flatten)]
    backend: BackendArgs,
}

/// Arguments of `fjr bring-up`.
#[derive(Args)]
pub struct BringUpArgs {
    /// The backend: `udp://HOST:PORT` or `quanser://CARD_TYPE/ID` (`sim` has no watchdog,
    /// so its bring-up fails that check).
    #[arg(long)]
    daq: DaqUrl,
    /// Where to write the pass/fail report (default: `bring-up-<backend>.toml`, where
    /// `fjr run` looks for it).
    #[arg(long, value_name = "FILE")]
    report: Option<PathBuf>,
    /// The rig file (default: the shipped `hw/rigs/quanser_2dof.toml`).
    #[arg(long)]
    rig: Option<PathBuf>,
    /// The limit-switch check's speed, rad/s at the link (at most 1): each joint is
    /// driven onto both its switches at this speed.
    #[arg(long, value_name = "RAD_PER_S", default_value_t = LimitCheck::default().speed)]
    limit_speed: f64,
    /// The limit-switch check's torque bound, as a fraction of each joint's torque
    /// limit (at most 0.25).
    #[arg(long, value_name = "FRACTION", default_value_t = LimitCheck::default().torque_fraction)]
    limit_torque_fraction: f64,
    /// How far a joint may coast past its switch once the output is cut, rad (a
    /// faster `--limit-speed` coasts further).
    #[arg(long, value_name = "RAD", default_value_t = LimitCheck::default().max_overtravel)]
    limit_overtravel: f64,
    /// How long the watchdog check stops calling the backend: longer than the rig's
    /// watchdog, and for quanser shorter than its buffer (`--buffer-ms`, which overflows first).
    #[arg(long, value_name = "MS", default_value_t = 50)]
    stall_ms: u64,
    #[command(flatten)]
    backend: BackendArgs,
}

/// Runs `fjr bring-up`: `fjr_hw::bring_up`'s checks on the backend, the report written
/// (as a [`ReportFile`] naming the rig) and printed; an error if any check failed.
pub fn bring_up(args: &BringUpArgs) -> Result<()> {
    let calibration = calibration(args.rig.as_deref())?;
    args.backend.check_for(&args.daq)?;
    let config = BringUpConfig {
        limits: LimitCheck {
            speed: args.limit_speed,
            torque_fraction: args.limit_torque_fraction,
            max_overtravel: args.limit_overtravel,
            ..LimitCheck::default()
        },
        stall: Duration::from_millis(args.stall_ms),
        ..BringUpConfig::default()
    };
    config.limits.validate().map_err(|e| anyhow!("--limit-speed, --limit-torque-fraction, --limit-overtravel: {e}"))?;
    let rig = identity(&args.daq, &calibration, &args.backend)?;
    let path = args.report.clone().unwrap_or_else(|| default_report(&args.daq));
    // The checks run a 1 kHz cycle against the rig's watchdog: set up as `fjr run` does.
    for warning in fjr_hw::realtime::make_realtime(None).warnings() {
        eprintln!("{warning}");
    }
    println!(
        "bring-up of {} ({}): the limit-switch check drives each joint onto both its switches at {} rad/s with at most {} % \
         of its torque limit; keep the workspace clear",
        args.daq,
        rig_file(args.rig.as_deref()),
        config.limits.speed,
        config.limits.torque_fraction * 100.0
    );
    let report = with_daq(&args.daq, &calibration, Duration::from_millis(1), &args.backend, |daq| {
        let report = fjr_hw::bring_up::bring_up(daq, &calibration, &config);
        if let Err(e) = daq.shutdown() {
            eprintln!("warning: shutting the backend down: {e}");
        }
        Ok(report)
    })?;
    println!("{report}");
    let written = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs());
    let file = ReportFile::new(&report, rig, &rig_file(args.rig.as_deref()), written);
    std::fs::write(&path, file.to_toml()).with_context(|| format!("writing {}", path.display()))?;
    if !report.passed() {
        bail!("bring-up failed (report in {}): fix the rig before running a trajectory", path.display());
    }
    println!("report in {}: fjr run --daq {} can drive this rig", path.display(), args.daq);
    Ok(())
}

/// Arguments of `fjr rig-emulator`.
#[derive(Args)]
pub struct RigEmulatorArgs {
    /// The UDP address to serve on, e.g. `127.0.0.1:9000` (port 0: any free port).
    #[arg(long)]
    listen: String,
    /// The emulator's watchdog: zero the output after this long without a command (ms).
    #[arg(long, default_value_t = 5)]
    timeout_ms: u64,
    /// The rig file (default: the shipped `hw/rigs/quanser_2dof.toml`).
    #[arg(long)]
    rig: Option<PathBuf>,
}

/// The rig's calibration from `path`, or the shipped rig file.
fn calibration(path: Option<&Path>) -> Result<RigCalibration<2>> {
    match path {
        Some(p) => RigCalibration::from_toml_file(p).with_context(|| format!("rig file {}", p.display())),
        None => RigCalibration::quanser_2dof().context("the shipped rig file"),
    }
}

/// Runs `fjr rig-emulator`: serves the simulated rig until Ctrl-C, then prints its counts.
pub fn emulator(args: &RigEmulatorArgs) -> Result<()> {
    if args.timeout_ms == 0 {
        bail!("--timeout-ms must be positive");
    }
    let config = EmulatorConfig { timeout: Duration::from_millis(args.timeout_ms), ..EmulatorConfig::default() };
    let rig = PlantRig::<Quanser2dof, 5>::new(calibration(args.rig.as_deref())?, config.period.as_secs_f64())?;
    install_ctrlc_handler(&STOP).context("installing the Ctrl-C handler")?;
    let emulator = Emulator::bind(&args.listen, rig, config).with_context(|| format!("binding {}", args.listen))?;
    println!("rig emulator listening on {}", emulator.local_addr()?);
    let report = emulator.run(&STOP).context("the rig emulator failed")?;
    print!("{}", emulator_summary(&report));
    Ok(())
}

/// The emulator's counts, one line each.
fn emulator_summary(r: &EmulatorReport) -> String {
    let mut s = format!(
        "{} cycles, {} overruns\ncommands: {:?}\nwatchdog trips: {} (last silence {:?})\nlimit-switch trips: {}\nsend errors: {}, foreign frames: {}\n",
        r.cycles, r.overruns, r.commands, r.watchdog_trips, r.watchdog_silence, r.limit_trips, r.send_errors, r.foreign
    );
    if let Some(rt) = &r.realtime {
        s.push_str(&format!("real-time: {rt}\n"));
    }
    s
}

/// Everything `fjr run` decided before the first cycle.
struct Plan {
    calibration: RigCalibration<2>,
    loop_config: LoopConfig,
    log: PathBuf,
}

/// Runs `fjr run`.
pub fn run(args: &RunArgs) -> Result<()> {
    args.backend.check_for(&args.daq)?;
    let calibration = calibration(args.rig.as_deref())?;
    if !matches!(args.daq, DaqUrl::Sim) {
        require_bring_up(args, &calibration)?;
    }
    let (config, nominal) = crate::experiment::rig_setup(args.config.as_deref())?;
    let env = Env::from_config(&config, nominal, robot::trajectory::<Quanser2dof, 2, 5>(), SensingMode::Rig, DerivativePolicy::Paper)?;
    let duration = match args.duration.or(config.duration) {
        Some(d) if d.is_finite() && d > 0.0 => Some(Duration::from_secs_f64(d)),
        Some(d) => bail!("--duration must be finite and positive, got {d}"),
        None => None,
    };
    let period = Duration::from_secs_f64(env.simulator.period);
    let plan = Plan {
        calibration,
        loop_config: LoopConfig { period, duration, realtime: true, ..LoopConfig::default() },
        log: args.log.clone(),
    };
    match args.controller {
        ControllerName::Mb => with_kind::<MbKind>(args, &config, &env, &plan),
        ControllerName::Dcbd => with_kind::<DcbdKind>(args, &config, &env, &plan),
        ControllerName::Ajtf => with_kind::<AjtfKind>(args, &config, &env, &plan),
        ControllerName::Ann => with_kind::<AnnKind>(args, &config, &env, &plan),
        ControllerName::Nac => with_kind::<NacKind<13>>(args, &config, &env, &plan),
    }
}

/// Builds kind `K` as `fjr experiment` does on the rig (configured gains; the configured
/// derivative source, else the paper's) and runs it on the chosen backend.
fn with_kind<K: Kind<Quanser2dof, 2, 5, 7>>(args: &RunArgs, config: &Config, env: &Env<2, 5>, plan: &Plan) -> Result<()> {
    // `None`: the controller needs no derivatives (DC-BD).
    let chosen = derivatives_for::<K, Quanser2dof, 2, 5, 7>(config, env);
    let derivatives = chosen.unwrap_or_default();
    let setup = Setup { parameters: env.nominal.parameters, period: env.simulator.period, derivatives, filter: env.filter };
    let controller = K::build(&K::gains(config, &env.nominal)?, setup)?;
    let mut adapter = RigController::new(controller, env.trajectory, env.simulator.period)?;
    let source = chosen.map_or_else(|| "no".to_string(), |d| format!("{d:?}").to_lowercase());
    if !matches!(args.daq, DaqUrl::Sim) {
        check_in_simulation::<K>(args, config, env, plan)?;
    }
    println!("{} ({source} derivatives) on {}", K::NAME, args.daq);
    with_daq(&args.daq, &plan.calibration, plan.loop_config.period, &args.backend, |daq| drive(daq, &mut adapter, plan))
}

/// Before settings reach a rig: kind `K` with them on the simulated plant (as `fjr
/// experiment` runs it, for the run's duration, else the configuration's), and if
/// that diverges the nearest converging settings (`runner::run_searched`). Diverging
/// settings are refused unless `--deploy-diverging`; then they run with a warning.
fn check_in_simulation<K: Kind<Quanser2dof, 2, 5, 7>>(args: &RunArgs, config: &Config, env: &Env<2, 5>, plan: &Plan) -> Result<()> {
    let mut sim_env = env.clone();
    if let Some(d) = plan.loop_config.duration {
        sim_env.duration = d.as_secs_f64();
    }
    let searched = run_searched::<K, Quanser2dof, 2, 5, 7>(config, &sim_env, &ProgressBar::hidden())?;
    if searched.configured.converged() {
        println!("in simulation ({} s): {} converged with these settings", sim_env.duration, K::NAME);
        return Ok(());
    }
    let nearest = match &searched.nearest {
        Some(n) => format!("the nearest converging settings: {}", n.change.as_deref().unwrap_or("(unchanged)")),
        None => format!("no converging settings found (tried: {})", searched.tried.join("; ")),
    };
    let warning = format!(
        "{} with these settings {} in simulation ({} s); {nearest}",
        K::NAME,
        searched.configured.status(),
        sim_env.duration
    );
    if !args.deploy_diverging {
        bail!("{warning}. Not running them on {}: fix the settings, or pass --deploy-diverging to run them anyway", args.daq);
    }
    eprintln!("WARNING: {warning}; running them on {} because of --deploy-diverging", args.daq);
    Ok(())
}

/// The loop on `daq`, the log, the shutdown and the report; an error if the loop failed.
fn drive<C: Controller<2>>(mut daq: &mut dyn Daq<2>, controller: &mut RigController<C>, plan: &Plan) -> Result<()> {
    let mut log = CsvLog::<2>::create(&plan.log).with_context(|| format!("creating {}", plan.log.display()))?;
    install_ctrlc_handler(&STOP).context("installing the Ctrl-C handler")?;
    let safety = SafetyConfig::for_rig(&plan.calibration);
    let outcome = run_loop(&mut daq, controller, &plan.calibration, safety, &plan.loop_config, &mut log, &STOP);
    // The backend's words for the failure (e.g. the Quanser board's watchdog), before
    // shutting down can replace them.
    let detail = daq.fault_detail().map(|d| d.to_string());
    let summary = log.finish();
    if let Err(e) = daq.shutdown() {
        eprintln!("warning: shutting the backend down: {e}");
    }
    let report = match &outcome {
        Ok(report) => report,
        Err(e) => &*e.report,
    };
    print!("{report}");
    let [e1, e2] = controller.max_tracking_error();
    println!("max |q̃l|: [{e1:.3e}, {e2:.3e}] rad");
    if let Some((fault, t)) = controller.fault() {
        println!("controller fault {fault:?} latched at t = {t:.3} s; zero torque commanded from then on");
    }
    let summary = summary.with_context(|| format!("writing {}", plan.log.display()))?;
    println!("{summary} to {}", plan.log.display());
    outcome.map(drop).map_err(|e| match detail {
        Some(detail) => anyhow!("{e}: {detail}"),
        None => anyhow!("{e}"),
    })
}

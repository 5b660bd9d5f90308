//! `fjr simulate`: one closed-loop run of one controller on any generated robot.
//!
//! The robot's flexible-joint data come from its description (only the rig's has them;
//! the generated module carries them, no file is read at run time) or the
//! configuration's `[flexible]`; the reference is the
//! paper's (76)–(77) on the rig; on other robots the same form with b_i = m_i + 0.2 h_i,
//! c_i = 0.08 h_i for a joint with limits m_i ± h_i (±π without limits) and w
//! alternating 1.5, 2 rad/s (gentler than the rig's b = 0.4 h, c = 0.22 h, with which
//! the default NAC gains diverge on the SCARA). Sensing is exact and the
//! derivatives analytic unless the configuration says otherwise.

use std::path::PathBuf;

use anyhow::{anyhow, bail, Context, Result};
use clap::Args;
use fjr_controller::{paper_rig, DesignModel, FlexibleParameters, PaperTrajectory};
use fjr_plant::{PlantParameters, SimulatorConfig};
use fjr_robots::generated::{visit_robot, ENABLED};
use fjr_robots::{RigidDynamics, RobotVisitor, ScaledRegressor};
use nalgebra::SVector;

use crate::controllers::{AjtfKind, AnnKind, DcbdKind, MbKind, NacKind, RobotContext};
use crate::experiment::progress_bar;
use crate::runner::{run_configured, samples_per_run, DerivativePolicy, Env, SensingMode};
use crate::settings::{self, Config};
use crate::{plots, report};

/// Arguments of `fjr simulate`.
#[derive(Args)]
pub struct SimulateArgs {
    /// A generated robot (`quanser_2dof`, `scara_rrpr`, …).
    #[arg(long)]
    robot: String,
    /// MB, NAC, DC-BD, AJTF or ANN (case-insensitive).
    #[arg(long)]
    controller: String,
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

/// The controllers by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Name {
    Mb,
    Nac,
    Dcbd,
    Ajtf,
    Ann,
}

impl Name {
    /// The controller named `s` (case-insensitive, `-` and `_` ignored).
    pub(crate) fn parse(s: &str) -> Result<Self> {
        Ok(match s.to_ascii_lowercase().replace(['-', '_'], "").as_str() {
            "mb" => Self::Mb,
            "nac" => Self::Nac,
            "dcbd" => Self::Dcbd,
            "ajtf" => Self::Ajtf,
            "ann" => Self::Ann,
            _ => bail!("unknown controller \"{s}\": expected one of MB, NAC, DC-BD, AJTF, ANN"),
        })
    }
}

/// Runs `fjr simulate`.
pub fn run(args: &SimulateArgs) -> Result<()> {
    let mut config = match &args.config {
        Some(path) => settings::load(path)?,
        None => Config::default(),
    };
    if let Some(d) = args.duration {
        config.duration = Some(d);
    }
    let name = Name::parse(&args.controller)?;
    let mut run = Simulate { args, config: &config, name };
    visit_robot(&args.robot, &mut run).unwrap_or_else(|| Err(unknown_robot(&args.robot)))
}

/// The error for a robot name no enabled robot has.
pub(crate) fn unknown_robot(name: &str) -> anyhow::Error {
    anyhow!("unknown robot \"{name}\": the generated robots are {}", ENABLED.join(", "))
}

/// `fjr simulate` for the robot it visits.
struct Simulate<'a> {
    args: &'a SimulateArgs,
    config: &'a Config,
    name: Name,
}

impl RobotVisitor for Simulate<'_> {
    type Output = Result<()>;

    fn visit<R, const N: usize, const P: usize, const S: usize, const X: usize>(&mut self) -> Result<()>
    where
        R: ScaledRegressor<N, P, S>,
    {
        simulate::<R, N, P, S, X>(self.args, self.config, self.name)
    }
}

/// Whether `R` is the paper's rig, whose defaults are the paper's (gains, reference).
pub(crate) fn is_paper_rig<R: RigidDynamics<N, P>, const N: usize, const P: usize>() -> bool {
    R::NAME == "quanser_2dof"
}

/// K, J, Fvm: from the configuration, else from the description (as generated).
fn flexible<R: RigidDynamics<N, P>, const N: usize, const P: usize>(config: &Config) -> Result<FlexibleParameters<N>> {
    match &config.flexible {
        Some(f) => Ok(FlexibleParameters {
            k: f.stiffness.resolve::<N>("flexible.stiffness")?,
            j: f.rotor_inertia.resolve::<N>("flexible.rotor_inertia")?,
            fvm: f.rotor_friction.resolve::<N>("flexible.rotor_friction")?,
        }),
        None => PlantParameters::<N, P>::described::<R>().map(|p| p.flexible).map_err(|e| {
            anyhow!("{e}; give its flexible-joint data in the configuration: [flexible] stiffness, rotor_inertia, rotor_friction")
        }),
    }
}

/// What `R`'s controllers default from: its nominal β, K, J, Fvm (configuration, else
/// description) and, off the rig, the model the default gains are designed from (with
/// the configured sensing's velocity delay).
pub(crate) fn context<R: ScaledRegressor<N, P, S>, const N: usize, const P: usize, const S: usize>(
    config: &Config,
) -> Result<RobotContext<N, P>> {
    let rig = is_paper_rig::<R, N, P>();
    let flexible = flexible::<R, N, P>(config)?;
    let beta = R::nominal_base_parameters();
    let design = if rig {
        None
    } else {
        let reference = settings::configured_trajectory(config, trajectory::<R, N, P>())?;
        let duration = config.duration.unwrap_or(settings::DEFAULT_DURATION);
        let velocity_delay = config.effects.as_ref().map_or(0.0, |e| e.sensing.velocity_delay(SimulatorConfig::default().period));
        Some(DesignModel::of::<R, P>(&beta, flexible, &joint_ranges::<R, N, P>(), &reference, duration).with_velocity_delay(velocity_delay))
    };
    Ok(RobotContext { rig, beta, flexible, design })
}

/// Each coordinate's range: its limits, or ±π for a joint without limits.
pub(crate) fn joint_ranges<R: RigidDynamics<N, P>, const N: usize, const P: usize>() -> [(f64, f64); N] {
    R::JOINTS.map(|j| j.limits.map_or((-std::f64::consts::PI, std::f64::consts::PI), |l| (l.lower, l.upper)))
}

/// The default reference: the paper's on the rig, its form scaled to the joint limits
/// elsewhere.
pub(crate) fn trajectory<R: RigidDynamics<N, P>, const N: usize, const P: usize>() -> PaperTrajectory<N> {
    if is_paper_rig::<R, N, P>() && N == 2 {
        let p = paper_rig();
        let v = |x: SVector<f64, 2>| SVector::from_column_slice(x.as_slice());
        return PaperTrajectory::new(v(p.b), v(p.c), v(p.w));
    }
    let (mut b, mut c) = (SVector::zeros(), SVector::zeros());
    for (i, (lo, hi)) in joint_ranges::<R, N, P>().into_iter().enumerate() {
        let (m, h) = ((lo + hi) / 2.0, (hi - lo) / 2.0);
        b[i] = m + 0.2 * h;
        c[i] = 0.08 * h;
    }
    let w = SVector::from_fn(|i, _| if i % 2 == 0 { 1.5 } else { 2.0 });
    PaperTrajectory::new(b, c, w)
}

/// One run of controller `name` on robot `R`.
fn simulate<R, const N: usize, const P: usize, const S: usize, const X: usize>(
    args: &SimulateArgs,
    config: &Config,
    name: Name,
) -> Result<()>
where
    R: ScaledRegressor<N, P, S>,
{
    let nominal = context::<R, N, P, S>(config)?;
    let env = Env::from_config(config, nominal, trajectory::<R, N, P>(), SensingMode::Ideal, DerivativePolicy::Configured)?;
    let progress = progress_bar(samples_per_run(&env));
    let outcome = match name {
        Name::Mb => run_configured::<MbKind, R, N, P, S>(config, &env, &progress),
        Name::Nac => run_configured::<NacKind<X>, R, N, P, S>(config, &env, &progress),
        Name::Dcbd => run_configured::<DcbdKind, R, N, P, S>(config, &env, &progress),
        Name::Ajtf => run_configured::<AjtfKind, R, N, P, S>(config, &env, &progress),
        Name::Ann => run_configured::<AnnKind, R, N, P, S>(config, &env, &progress),
    }
    .with_context(|| format!("{} on {}", args.controller, R::NAME))?;
    progress.finish_and_clear();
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
    for line in report::effects_lines::<R, N, P>(&env)? {
        println!("  - {line}");
    }
    println!("wrote {}", dir.display());
    Ok(())
}

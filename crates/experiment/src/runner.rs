//! One closed-loop run of any controller [`Kind`] on the simulated robot, and the
//! bounded search for the nearest converging settings when it diverges (docs/equations.md §3,
//! "Gains").
//!
//! The search, in this fixed order, stopping at the first run that does not diverge:
//!
//! 1. if the controller used filtered derivatives: the same filters with a 3 × wider
//!    bandwidth λ ([`FILTER_WIDENING`]; still filtered, as on the rig), then the
//!    analytic derivatives, same gains;
//! 2. then, keeping the analytic derivative source, the gains [`Kind::ADJUSTED`] names
//!    scaled by [`Kind::FACTORS`] (0.5, 0.25, 0.125: the fastest loop of each
//!    controller; for DC-BD 2, 4, 8 on the rotor damping Kdζ, where the evidence is
//!    that less gain diverges sooner).
//!
//! At most five extra runs per controller; a run is "converging" when it completes
//! its duration without a detected divergence.

use anyhow::{bail, Result};
use fjr_controller::{Controller, DerivativeSource, Fault, FilterSettings, Jet, Measurement, PaperTrajectory, Setup};
use fjr_plant::{
    run_closed_loop, DivergenceCause, EncoderConfig, FlexibleJointModel, PlantEffects, RobotParameters,
    JointState, RunConfig, RunLog, Sensing, Simulator, SimulatorConfig,
};
use fjr_robots::RigidDynamics;
use indicatif::ProgressBar;
use nalgebra::SVector;

use crate::controllers::{Kind, RobotContext};
use crate::linearized::{rest_mode, RestMode};
use crate::settings::{self, Config};

/// The first candidate of the search for a run with filtered derivatives: λ × 3
/// (30 rad/s for the rig's 10). Why 3: the NAC's divergence with the rig's filters is
/// a ≈ 4 Hz mode that λ = 10 passes ≈ 66° late; λ = 30 converges
/// (configs/nac-diagnosis/README.md).
pub const FILTER_WIDENING: f64 = 3.0;

/// Internal signals are logged every this many samples (10 ms at T = 1 ms).
const PROBE_EVERY: usize = 10;

/// How a controller's derivative source is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DerivativePolicy {
    /// Analytic for every controller, whatever the configuration (`--ideal`).
    Analytic,
    /// The configured source, else the one the paper used on the rig.
    Paper,
    /// The configured source, else analytic.
    Configured,
}

/// Everything a run needs besides the controller.
#[derive(Debug, Clone)]
pub struct Env<const N: usize, const P: usize> {
    /// The controllers' nominal model (and whether the robot is the rig).
    pub nominal: RobotContext<N, P>,
    /// The plant's true parameters.
    pub plant: RobotParameters<N, P>,
    /// Period, integrator and effects of the simulated plant.
    pub simulator: SimulatorConfig,
    /// The reference.
    pub trajectory: PaperTrajectory<N>,
    /// Run length \[s\].
    pub duration: f64,
    /// RMS window and divergence bound.
    pub run: RunConfig,
    /// How derivative sources are chosen.
    pub derivatives: DerivativePolicy,
    /// The controllers' derivative filters (74)–(75), when they filter.
    pub filter: FilterSettings,
}

/// A finished run and the settings it ran with.
#[derive(Debug, Clone)]
pub struct Outcome<const N: usize> {
    /// The paper's label of the controller.
    pub controller: &'static str,
    /// File-name stem of its outputs.
    pub slug: String,
    /// The log.
    pub log: RunLog<N>,
    /// Its derivative source (`None`: it needs none).
    pub derivatives: Option<DerivativeSource>,
    /// Every gain, named.
    pub gains: Vec<(&'static str, String)>,
    /// Whether the gains are the defaults (the paper's on the rig).
    pub default_gains: bool,
    /// What the search changed from the configured settings (`None`: nothing).
    pub change: Option<String>,
    /// Names of the logged internal signals.
    pub probe_names: Vec<String>,
    /// (t, internal signals) every `PROBE_EVERY` samples.
    pub probe: Vec<(f64, Vec<f64>)>,
}

/// A run with the configured settings and, if it diverged, the search's result.
#[derive(Debug, Clone)]
pub struct Searched<const N: usize> {
    /// The configured (by default the paper's) settings.
    pub configured: Outcome<N>,
    /// The first converging settings the search found.
    pub nearest: Option<Outcome<N>>,
    /// Every search step tried, with its result.
    pub tried: Vec<String>,
}

/// The largest RMS of q̃l over the window (rad or m, any joint) a bounded run may keep
/// and still count as converged: farther than this from its reference it is not
/// tracking it, though nothing grew past the divergence bound.
pub const TRACKING_TOLERANCE: f64 = 0.5;

impl<const N: usize> Outcome<N> {
    /// Whether the run completed without divergence and, where the run covers the RMS
    /// window, tracks within [`TRACKING_TOLERANCE`].
    pub fn converged(&self) -> bool {
        self.log.divergence.is_none() && self.worst_rms().is_none_or(|r| r <= TRACKING_TOLERANCE)
    }

    /// The largest per-joint RMS of q̃l over the window, if the run covers it.
    fn worst_rms(&self) -> Option<f64> {
        self.log.rms.map(|r| r.amax())
    }

    /// "diverged at t = … s (cause)", "bounded but not tracking (…)" or "converged".
    pub fn status(&self) -> String {
        match (&self.log.divergence, self.worst_rms()) {
            (Some(d), _) => format!("diverged at t = {:.3} s ({})", d.t, cause_text(&d.cause)),
            (None, Some(r)) if r > TRACKING_TOLERANCE => {
                format!("bounded but not tracking (RMS of q̃l up to {r:.3} over the window, above {TRACKING_TOLERANCE})")
            }
            (None, _) => "converged".into(),
        }
    }
}

/// A divergence cause in words.
pub fn cause_text(cause: &DivergenceCause) -> String {
    match cause {
        DivergenceCause::ControllerFault(Fault::NonFiniteState) => "controller state or torque non-finite".into(),
        DivergenceCause::ControllerFault(f) => format!("controller fault {f:?}"),
        DivergenceCause::PositionBound { joint, value } => {
            format!("joint {} position {value:.3e} beyond the bound", joint + 1)
        }
        DivergenceCause::Plant(e) => format!("plant: {e}"),
    }
}

/// Which effects the simulated plant has by default.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensingMode {
    /// As on the rig (docs/equations.md §4): encoder quantization (4096 × 4 counts/rev, links 6.4:1,
    /// motors 100:1 and 50:1) and velocities by the average filter (71)–(73), p = 4.
    Rig,
    /// Exact positions and velocities.
    Ideal,
}

impl<const N: usize, const P: usize> Env<N, P> {
    /// The environment from the configuration: `nominal` is the controllers' model
    /// (the plant's true parameters are the same unless `parameter_error` is set),
    /// `trajectory` the default reference. With [`SensingMode::Ideal`] and
    /// [`DerivativePolicy::Analytic`] the configured `[effects]` are ignored.
    pub fn from_config(
        config: &Config,
        nominal: RobotContext<N, P>,
        trajectory: PaperTrajectory<N>,
        mode: SensingMode,
        derivatives: DerivativePolicy,
    ) -> Result<Self> {
        let ideal = derivatives == DerivativePolicy::Analytic && mode == SensingMode::Ideal;
        let effects = match (&config.effects, mode) {
            (Some(e), _) if !ideal => e.clone(),
            (_, SensingMode::Ideal) => PlantEffects::default(),
            (_, SensingMode::Rig) => PlantEffects {
                quantization: Some(EncoderConfig::default()),
                sensing: Sensing::Rig,
                ..PlantEffects::default()
            },
        };
        nominal.parameters.validate()?;
        let mut plant = nominal.parameters;
        if let Some(p) = config.parameter_error {
            plant = p.apply(&plant)?;
        }
        let simulator = SimulatorConfig { effects, integrator: config.integrator.unwrap_or_default(), ..SimulatorConfig::default() };
        let duration = config.duration.unwrap_or(settings::DEFAULT_DURATION);
        if !(duration.is_finite() && duration > 0.0) {
            bail!("duration must be finite and positive, got {duration}");
        }
        let run = RunConfig { rms_window: config.rms_window.unwrap_or(RunConfig::default().rms_window), ..RunConfig::default() };
        let trajectory = settings::configured_trajectory(config, trajectory)?;
        let filter = config.filter.unwrap_or_default();
        Ok(Self { nominal, plant, simulator, trajectory, duration, run, derivatives, filter })
    }
}

/// The number of samples of one run (for the progress bar).
pub fn samples_per_run<const N: usize, const P: usize>(env: &Env<N, P>) -> u64 {
    (env.duration / env.simulator.period).round() as u64 + 1
}

/// The derivative source kind `K` runs with under `env`'s policy (`None`: it needs none).
pub fn derivatives_for<K, R, const N: usize, const P: usize, const S: usize>(config: &Config, env: &Env<N, P>) -> Option<DerivativeSource>
where
    K: Kind<R, N, P, S>,
{
    let uses = K::PAPER_DERIVATIVES.is_some();
    let chosen = match env.derivatives {
        DerivativePolicy::Analytic => DerivativeSource::Analytic,
        DerivativePolicy::Paper => K::configured_derivatives(config).or(K::PAPER_DERIVATIVES)?,
        DerivativePolicy::Configured => K::configured_derivatives(config).unwrap_or(DerivativeSource::Analytic),
    };
    uses.then_some(chosen)
}

/// Runs kind `K` once with the configured gains and derivative source.
pub fn run_configured<K, R, const N: usize, const P: usize, const S: usize>(
    config: &Config,
    env: &Env<N, P>,
    progress: &ProgressBar,
) -> Result<Outcome<N>>
where
    K: Kind<R, N, P, S>,
    R: RigidDynamics<N, P>,
{
    let gains = K::gains(config, &env.nominal)?;
    let derivatives = derivatives_for::<K, R, N, P, S>(config, env);
    let mut outcome = run_once::<K, R, N, P, S>(&gains, derivatives, env.filter, None, env, progress)?;
    outcome.default_gains = K::gains(&env.nominal.defaults, &env.nominal).is_ok_and(|d| d == gains);
    Ok(outcome)
}

/// Runs kind `K` with the configured gains and, if that diverges, the search.
pub fn run_searched<K, R, const N: usize, const P: usize, const S: usize>(
    config: &Config,
    env: &Env<N, P>,
    progress: &ProgressBar,
) -> Result<Searched<N>>
where
    K: Kind<R, N, P, S>,
    R: RigidDynamics<N, P>,
{
    let configured = run_configured::<K, R, N, P, S>(config, env, progress)?;
    let (gains, derivatives) = (K::gains(config, &env.nominal)?, configured.derivatives);
    let mut searched = Searched { configured, nearest: None, tried: Vec::new() };
    if searched.configured.converged() {
        return Ok(searched);
    }
    // (gains, derivative source, filters, what changed)
    let mut candidates = Vec::new();
    let mut source = derivatives;
    let mut prefix = String::new();
    if derivatives == Some(DerivativeSource::Filtered) {
        let wide = FilterSettings { lambda: env.filter.lambda * FILTER_WIDENING, ..env.filter };
        let what = format!("derivative filters' λ × {FILTER_WIDENING} ({} rad/s)", wide.lambda);
        candidates.push((gains, source, wide, what));
        source = Some(DerivativeSource::Analytic);
        prefix = "analytic derivatives instead of filtered".into();
        candidates.push((gains, source, env.filter, prefix.clone()));
    }
    for f in K::FACTORS {
        let what = format!("{} × {f}", K::ADJUSTED);
        let change = if prefix.is_empty() { what } else { format!("{prefix}; {what}") };
        candidates.push((K::adjust(&gains, f), source, env.filter, change));
    }
    let per_run = samples_per_run(env);
    for (g, source, filter, change) in candidates {
        progress.inc_length(per_run);
        let mut outcome = run_once::<K, R, N, P, S>(&g, source, filter, Some(change.clone()), env, progress)?;
        searched.tried.push(format!("{change}: {}", outcome.status()));
        if outcome.converged() {
            outcome.slug = format!("{}_nearest", K::SLUG);
            searched.nearest = Some(outcome);
            break;
        }
    }
    Ok(searched)
}

/// Checks, without running it, that kind `K` can run with `config` under `env`: its
/// gains, its controller and the simulated plant are accepted (what
/// [`run_configured`] would otherwise reject mid-way through a sweep).
pub fn check_configured<K, R, const N: usize, const P: usize, const S: usize>(config: &Config, env: &Env<N, P>) -> Result<()>
where
    K: Kind<R, N, P, S>,
    R: RigidDynamics<N, P>,
{
    let gains = K::gains(config, &env.nominal)?;
    controller::<K, R, N, P, S>(&gains, derivatives_for::<K, R, N, P, S>(config, env), env.filter, env)?;
    plant::<R, N, P>(env)?;
    Ok(())
}

/// The largest eigenvalue of the sampled loop of kind `K` (its configured gains and
/// derivative source) linearized at rest at each of `configurations`
/// ([`crate::linearized::rest_mode`]), on `env`'s plant with its sensing.
pub fn rest_modes<K, R, const N: usize, const P: usize, const S: usize>(
    config: &Config,
    env: &Env<N, P>,
    configurations: &[SVector<f64, N>],
) -> Result<Vec<RestMode<N>>>
where
    K: Kind<R, N, P, S>,
    R: RigidDynamics<N, P>,
{
    let gains = K::smooth(&K::gains(config, &env.nominal)?);
    let derivatives = derivatives_for::<K, R, N, P, S>(config, env);
    let controller = controller::<K, R, N, P, S>(&gains, derivatives, env.filter, env)?;
    let sensing = env.simulator.effects.sensing;
    configurations.iter().map(|q| rest_mode::<R, _, N, P>(&env.plant, &controller, q, sensing, env.simulator.period)).collect()
}

/// The controller of kind `K` with `gains`, `derivatives` and `filter`, for `env`'s model.
fn controller<K, R, const N: usize, const P: usize, const S: usize>(
    gains: &K::Gains,
    derivatives: Option<DerivativeSource>,
    filter: FilterSettings,
    env: &Env<N, P>,
) -> Result<K::Ctl>
where
    K: Kind<R, N, P, S>,
    R: RigidDynamics<N, P>,
{
    // A controller that needs no derivatives (`None`) is built with the default.
    let source = derivatives.unwrap_or_default();
    let setup = Setup {
        parameters: env.nominal.parameters,
        period: env.simulator.period,
        derivatives: source,
        filter,
    };
    K::build(gains, setup)
}

/// The simulated plant of `env`, at rest at q = 0.
fn plant<R: RigidDynamics<N, P>, const N: usize, const P: usize>(env: &Env<N, P>) -> Result<Simulator<R, N, P>> {
    let model = FlexibleJointModel::<R, N, P>::new(env.plant);
    Ok(Simulator::new(model, JointState::at_rest(SVector::zeros()), &env.simulator)?)
}

/// One run of kind `K` with `gains` and `derivatives`.
fn run_once<K, R, const N: usize, const P: usize, const S: usize>(
    gains: &K::Gains,
    derivatives: Option<DerivativeSource>,
    filter: FilterSettings,
    change: Option<String>,
    env: &Env<N, P>,
    progress: &ProgressBar,
) -> Result<Outcome<N>>
where
    K: Kind<R, N, P, S>,
    R: RigidDynamics<N, P>,
{
    let controller = controller::<K, R, N, P, S>(gains, derivatives, filter, env)?;
    let mut recorder = Recorder::<K::Ctl, N> {
        inner: controller,
        probe: K::probe,
        has_probe: !K::probe_names().is_empty(),
        count: 0,
        out: Vec::new(),
        progress,
    };
    let mut plant = plant::<R, N, P>(env)?;
    let log = run_closed_loop(&mut plant, &mut recorder, &env.trajectory, env.duration, &env.run)?;
    // Settle the bar for this run's full length, also when it stopped early.
    progress.inc(samples_per_run(env).saturating_sub((recorder.count / 100 * 100) as u64));
    Ok(Outcome {
        controller: K::NAME,
        slug: K::SLUG.to_string(),
        log,
        derivatives,
        gains: K::describe(gains),
        default_gains: false,
        change,
        probe_names: K::probe_names(),
        probe: recorder.out,
    })
}

/// A controller wrapper that logs the internal signals and advances the progress bar.
struct Recorder<'a, C, const N: usize> {
    inner: C,
    probe: fn(&C, &mut Vec<f64>),
    has_probe: bool,
    count: usize,
    out: Vec<(f64, Vec<f64>)>,
    progress: &'a ProgressBar,
}

impl<C: Controller<N>, const N: usize> Controller<N> for Recorder<'_, C, N> {
    fn name(&self) -> &'static str {
        self.inner.name()
    }

    fn step(&mut self, measurement: &Measurement<N>, reference: &Jet<SVector<f64, N>, 5>) -> SVector<f64, N> {
        let tau = self.inner.step(measurement, reference);
        if self.has_probe && self.count.is_multiple_of(PROBE_EVERY) && self.inner.fault().is_none() {
            let mut v = Vec::new();
            (self.probe)(&self.inner, &mut v);
            self.out.push((measurement.t, v));
        }
        self.count += 1;
        if self.count.is_multiple_of(100) {
            self.progress.inc(100);
        }
        tau
    }

    fn fault(&self) -> Option<Fault> {
        self.inner.fault()
    }

    fn reset(&mut self) {
        self.inner.reset();
        self.count = 0;
        self.out.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::{Outcome, TRACKING_TOLERANCE};
    use fjr_plant::{Divergence, DivergenceCause, RunLog};
    use nalgebra::SVector;

    fn outcome(rms: Option<[f64; 2]>, diverged: bool) -> Outcome<2> {
        let divergence = diverged.then(|| Divergence { t: 6.5, cause: DivergenceCause::PositionBound { joint: 0, value: -1e3 } });
        let log = RunLog {
            controller: "DC-BD",
            period: 1e-3,
            samples: Vec::new(),
            divergence,
            rms_window: [20.0, 50.0],
            rms: rms.map(SVector::from),
        };
        Outcome {
            controller: "DC-BD",
            slug: "dcbd".into(),
            log,
            derivatives: None,
            gains: Vec::new(),
            default_gains: true,
            change: None,
            probe_names: Vec::new(),
            probe: Vec::new(),
        }
    }

    #[test]
    fn a_bounded_run_far_from_its_reference_has_not_converged() {
        // Measured on the rig: DC-BD with Kdζ × 2 stays inside the divergence bound but
        // ends 1.04 / 15.7 rad (RMS) from the reference.
        let wandering = outcome(Some([1.0448, 15.7044]), false);
        assert!(!wandering.converged());
        assert!(wandering.status().starts_with("bounded but not tracking"), "{}", wandering.status());
        assert!(wandering.status().contains("15.704"), "{}", wandering.status());
        let tracking = outcome(Some([0.1247, 0.0240]), false);
        assert!(tracking.converged() && tracking.status() == "converged");
        let at_the_tolerance = outcome(Some([TRACKING_TOLERANCE, 0.0]), false);
        assert!(at_the_tolerance.converged());
        // A run shorter than the window is judged by divergence alone.
        assert!(outcome(None, false).converged());
        assert!(!outcome(None, true).converged() && outcome(None, true).status().starts_with("diverged at t = 6.500 s"));
    }
}

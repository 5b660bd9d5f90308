//! The five controllers of the paper's comparison behind one interface, [`Kind`]:
//! their gains from the configuration, how to build them, which gains the divergence
//! search adjusts, and what internal signals are logged (θ̂ and Ŵ of the NAC, Figs.
//! 7–8).
//!
//! A gain the configuration (layered over the robot's default configuration: the
//! paper's Sec. 5.1 values on the rig) leaves out is designed from the robot's model
//! ([`fjr_controller::design`], `docs/gains.md`). A configured gain always wins.

use std::cell::LazyCell;
use std::sync::OnceLock;

use anyhow::{anyhow, Result};
use fjr_controller::{
    Ajtf, AjtfGains, Ann, AnnGains, Controller, Dcbd, DcbdGains, DerivativeSource, DesignModel, FlexibleParameters, Mb, MbGains, Nac,
    NacGains, OutputGains, PaperTrajectory, RandomWeights, Setup, WeightDistribution,
    design::DesignError,
};
use fjr_plant::PerJoint;
use fjr_robots::{RigidDynamics, ScaledRegressor};
use nalgebra::{SMatrix, SVector};

use crate::settings::{Config, Distribution, OutputGainsConfig};

/// Neurons of the NAC's network and of each ANN network (L = L_y = 10, Sec. 5.1).
pub const NEURONS: usize = 10;

/// What a controller's defaults depend on: the nominal model the controllers are
/// given, what the gains a configuration leaves out are designed from, and the robot's
/// default configuration ([`crate::robot::context`] builds it).
#[derive(Debug, Clone)]
pub struct RobotContext<const N: usize, const P: usize> {
    /// The nominal β.
    pub beta: SVector<f64, P>,
    /// The nominal flexible-joint parameters K, J, Fvm.
    pub flexible: FlexibleParameters<N>,
    /// The robot's default configuration alone (no run's own settings): the gains it
    /// gives are the robot's default gains.
    pub defaults: Config,
    design: Design<N, P>,
}

/// [`DesignModel::of`] for one robot.
type DesignOf<const N: usize, const P: usize> =
    fn(&SVector<f64, P>, FlexibleParameters<N>, &[(f64, f64); N], &PaperTrajectory<N>, f64) -> DesignModel<N>;

/// The design's inputs, and the model, sampled on first use: sampling M and Y takes
/// about a millisecond, which planning a sweep would otherwise pay at every point even
/// where the configuration gives every gain (as the rig's defaults do).
#[derive(Debug, Clone)]
struct Design<const N: usize, const P: usize> {
    of: DesignOf<N, P>,
    ranges: [(f64, f64); N],
    reference: PaperTrajectory<N>,
    duration: f64,
    velocity_delay: f64,
    model: OnceLock<DesignModel<N>>,
}

impl<const N: usize, const P: usize> RobotContext<N, P> {
    /// The context of robot `R`: the nominal model, the default configuration, and
    /// what its gains are designed from — `ranges` of the joints, the `reference` over
    /// `duration`, and the measured velocity's lag `velocity_delay`
    /// ([`DesignModel::with_velocity_delay`]).
    pub fn new<R: RigidDynamics<N, P>>(
        (beta, flexible): (SVector<f64, P>, FlexibleParameters<N>),
        defaults: Config,
        (ranges, reference, duration, velocity_delay): ([(f64, f64); N], PaperTrajectory<N>, f64, f64),
    ) -> Self {
        let of: DesignOf<N, P> = DesignModel::of::<R, P>;
        Self { beta, flexible, defaults, design: Design { of, ranges, reference, duration, velocity_delay, model: OnceLock::new() } }
    }

    /// What the model-derived default gains are designed from (sampled on first use).
    pub fn design(&self) -> &DesignModel<N> {
        let d = &self.design;
        d.model.get_or_init(|| (d.of)(&self.beta, self.flexible, &d.ranges, &d.reference, d.duration).with_velocity_delay(d.velocity_delay))
    }
}

/// One controller of the comparison, for robot `R` (N joints, P base parameters,
/// S columns of Φ).
pub trait Kind<R, const N: usize, const P: usize, const S: usize> {
    /// Its gains.
    type Gains: Copy + PartialEq;
    /// The controller.
    type Ctl: Controller<N>;
    /// The paper's label, e.g. `DC-BD`.
    const NAME: &'static str;
    /// The file-name stem of its outputs, e.g. `dcbd`.
    const SLUG: &'static str;
    /// The derivative source the paper used on the rig; `None`: it needs none.
    const PAPER_DERIVATIVES: Option<DerivativeSource>;
    /// The gains the divergence search scales, as written in the report.
    const ADJUSTED: &'static str;
    /// The factors the search scales [`Kind::ADJUSTED`] by, in order: down by default
    /// (a slower loop), up where the evidence asks for more damping.
    const FACTORS: [f64; 3] = [0.5, 0.25, 0.125];

    /// The configured derivative source, if any.
    fn configured_derivatives(config: &Config) -> Option<DerivativeSource>;
    /// The gains from the configuration and the defaults.
    fn gains(config: &Config, ctx: &RobotContext<N, P>) -> Result<Self::Gains>;
    /// The gains with [`Kind::ADJUSTED`] scaled by `factor`.
    fn adjust(gains: &Self::Gains, factor: f64) -> Self::Gains;
    /// Name and value of every gain, for the report.
    fn describe(gains: &Self::Gains) -> Vec<(&'static str, String)>;
    /// Every gain under its configuration key (e.g. `nac.output.kp`) as the
    /// configuration gives it (a matrix gain's diagonal, a full matrix row by row):
    /// written back into a configuration, [`Kind::gains`] returns the same gains.
    fn settings(gains: &Self::Gains) -> Vec<(&'static str, toml::Value)>;
    /// The controller from validated gains.
    fn build(gains: &Self::Gains, setup: Setup<N, P>) -> Result<Self::Ctl>;
    /// Names of the internal signals [`Kind::probe`] logs (none by default).
    fn probe_names() -> Vec<String> {
        Vec::new()
    }
    /// Appends the internal signals to log after a step.
    fn probe(_ctl: &Self::Ctl, _out: &mut Vec<f64>) {}
}

/// The design's refusal `check` (MB's friction pole, AJTF's and ANN's velocity lag),
/// unless the configuration gives every gain the design would default (`complete`):
/// a configured gain always wins over its default, and the design is then not sampled.
fn refuse_unless_complete(check: impl FnOnce() -> Result<(), DesignError>, complete: bool) -> Result<()> {
    if complete {
        return Ok(());
    }
    check().map_err(|e| anyhow!("{e}"))
}

/// A vector of D entries: configured, or the default (evaluated only when needed).
fn vector<const D: usize>(key: &'static str, given: &Option<PerJoint>, default: impl FnOnce() -> SVector<f64, D>) -> Result<SVector<f64, D>> {
    given.as_ref().map_or_else(|| Ok(default()), |v| Ok(v.resolve::<D>(key)?))
}

/// A diagonal matrix gain: its configured diagonal, or the default's.
fn diag<const N: usize>(key: &'static str, given: &Option<PerJoint>, default: impl FnOnce() -> SMatrix<f64, N, N>) -> Result<SMatrix<f64, N, N>> {
    Ok(SMatrix::from_diagonal(&vector(key, given, || default().diagonal())?))
}

/// A full N × N gain, row by row in the file (n² numbers) or one number for all.
fn matrix<const N: usize>(key: &'static str, given: &Option<PerJoint>, default: impl FnOnce() -> SMatrix<f64, N, N>) -> Result<SMatrix<f64, N, N>> {
    match given {
        Some(PerJoint::All(x)) => Ok(SMatrix::repeat(*x)),
        Some(PerJoint::Each(v)) if v.len() == N * N => Ok(SMatrix::from_row_slice(v)),
        Some(PerJoint::Each(v)) => Err(anyhow!("{key}: {} values given, expected {} (n × n, row by row)", v.len(), N * N)),
        None => Ok(default()),
    }
}

/// The diagonal of a matrix gain, as a list.
fn diagonal<const N: usize>(m: &SMatrix<f64, N, N>) -> Vec<f64> {
    m.diagonal().iter().copied().collect()
}

/// A list of numbers, short.
fn list(v: impl IntoIterator<Item = f64>) -> String {
    let items: Vec<String> = v.into_iter().map(|x| format!("{x}")).collect();
    format!("[{}]", items.join(", "))
}

/// The configuration keys of the seven output gains Kp0, Kp, Kd, α1, α2, β1, β2 of
/// MB (`[mb.output]`) and of the NAC (`[nac.output]`), in that order.
const MB_OUTPUT_KEYS: [&str; 7] =
    ["mb.output.kp0", "mb.output.kp", "mb.output.kd", "mb.output.alpha1", "mb.output.alpha2", "mb.output.beta1", "mb.output.beta2"];
/// See [`MB_OUTPUT_KEYS`].
const NAC_OUTPUT_KEYS: [&str; 7] =
    ["nac.output.kp0", "nac.output.kp", "nac.output.kd", "nac.output.alpha1", "nac.output.alpha2", "nac.output.beta1", "nac.output.beta2"];

/// The seven output gains in the order of [`MB_OUTPUT_KEYS`].
fn output_matrices<const N: usize>(g: &OutputGains<N>) -> [&SMatrix<f64, N, N>; 7] {
    [&g.kp0, &g.kp, &g.kd, &g.alpha1, &g.alpha2, &g.beta1, &g.beta2]
}

/// A number as a configuration value.
fn number(x: f64) -> toml::Value {
    toml::Value::Float(x)
}

/// A list of numbers as a configuration value.
fn numbers(v: impl IntoIterator<Item = f64>) -> toml::Value {
    toml::Value::Array(v.into_iter().map(number).collect())
}

/// The output gains under their configuration keys (`keys`: [`MB_OUTPUT_KEYS`] or
/// [`NAC_OUTPUT_KEYS`]).
fn output_settings<const N: usize>(keys: &[&'static str; 7], g: &OutputGains<N>) -> Vec<(&'static str, toml::Value)> {
    keys.iter().zip(output_matrices(g)).map(|(&key, m)| (key, numbers(diagonal(m)))).collect()
}

/// The output gains under `keys` ([`MB_OUTPUT_KEYS`] or [`NAC_OUTPUT_KEYS`]):
/// configured, or the designed ones.
fn output_gains<const N: usize, const P: usize>(
    keys: &[&'static str; 7],
    c: &OutputGainsConfig,
    ctx: &RobotContext<N, P>,
) -> Result<OutputGains<N>> {
    let designed = LazyCell::new(|| ctx.design().output());
    let given = [&c.kp0, &c.kp, &c.kd, &c.alpha1, &c.alpha2, &c.beta1, &c.beta2];
    let mut gains = [SMatrix::zeros(); 7];
    for (i, (gain, key)) in gains.iter_mut().zip(keys).enumerate() {
        *gain = diag(key, given[i], || *output_matrices(&designed)[i])?;
    }
    let [kp0, kp, kd, alpha1, alpha2, beta1, beta2] = gains;
    Ok(OutputGains { kp0, kp, kd, alpha1, alpha2, beta1, beta2 })
}

/// The output gains by the report's names.
fn describe_output<const N: usize>(g: &OutputGains<N>) -> Vec<(&'static str, String)> {
    let names = ["Kp0", "Kp", "Kd", "alpha1", "alpha2", "beta1", "beta2"];
    names.into_iter().zip(output_matrices(g)).map(|(name, m)| (name, list(diagonal(m)))).collect()
}

/// The gain error of a controller constructor, as an error naming the controller.
fn built<T>(name: &str, r: Result<T, fjr_controller::GainError>) -> Result<T> {
    r.map_err(|e| anyhow!("{name}: {e}"))
}

/// MB (20), (31), (35)–(36).
pub struct MbKind;

impl<R: RigidDynamics<N, P>, const N: usize, const P: usize, const S: usize> Kind<R, N, P, S> for MbKind {
    type Gains = MbGains<N>;
    type Ctl = Mb<R, N, P>;
    const NAME: &'static str = "MB";
    const SLUG: &'static str = "mb";
    const PAPER_DERIVATIVES: Option<DerivativeSource> = Some(DerivativeSource::Analytic);
    const ADJUSTED: &'static str = "Kp0";

    fn configured_derivatives(config: &Config) -> Option<DerivativeSource> {
        config.mb.derivatives
    }
    fn gains(config: &Config, ctx: &RobotContext<N, P>) -> Result<Self::Gains> {
        refuse_unless_complete(|| ctx.design().mb().map(|_| ()), config.mb.output.complete())?;
        output_gains(&MB_OUTPUT_KEYS, &config.mb.output, ctx)
    }
    fn adjust(g: &Self::Gains, factor: f64) -> Self::Gains {
        MbGains { kp0: g.kp0 * factor, ..*g }
    }
    fn describe(g: &Self::Gains) -> Vec<(&'static str, String)> {
        describe_output(g)
    }
    fn settings(g: &Self::Gains) -> Vec<(&'static str, toml::Value)> {
        output_settings(&MB_OUTPUT_KEYS, g)
    }
    fn build(g: &Self::Gains, setup: Setup<N, P>) -> Result<Self::Ctl> {
        built("MB", Mb::new(*g, setup))
    }
}

/// NAC (38), (39), (43), (44); X = 6N + 1 network inputs.
pub struct NacKind<const X: usize>;

impl<R, const N: usize, const P: usize, const S: usize, const X: usize> Kind<R, N, P, S> for NacKind<X>
where
    R: ScaledRegressor<N, P, S>,
{
    type Gains = NacGains<N, S, NEURONS>;
    type Ctl = Nac<R, N, P, S, NEURONS, X>;
    const NAME: &'static str = "NAC";
    const SLUG: &'static str = "nac";
    const PAPER_DERIVATIVES: Option<DerivativeSource> = Some(DerivativeSource::Filtered);
    const ADJUSTED: &'static str = "Kp0 and α";

    fn configured_derivatives(config: &Config) -> Option<DerivativeSource> {
        config.nac.derivatives
    }
    fn gains(config: &Config, ctx: &RobotContext<N, P>) -> Result<Self::Gains> {
        let c = &config.nac;
        let distribution = match c.v_distribution.unwrap_or(Distribution::Uniform) {
            Distribution::Uniform => WeightDistribution::Uniform,
            Distribution::Normal => WeightDistribution::Normal,
        };
        let designed: LazyCell<NacGains<N, S, NEURONS>, _> = LazyCell::new(|| ctx.design().nac(&R::THETA_LAYOUT));
        Ok(NacGains {
            output: output_gains(&NAC_OUTPUT_KEYS, &c.output, ctx)?,
            alpha: diag("nac.alpha", &c.alpha, || designed.alpha)?,
            delta: diag("nac.delta", &c.delta, || designed.delta)?,
            kappa: c.kappa.unwrap_or_else(|| designed.kappa),
            n: vector("nac.n", &c.n, || designed.n)?,
            gamma_theta: vector("nac.gamma_theta", &c.gamma_theta, || designed.gamma_theta)?,
            gamma: c.gamma.unwrap_or_else(|| designed.gamma),
            k_theta: diag("nac.k_theta", &c.k_theta, || SMatrix::from_diagonal(&ctx.flexible.k))?,
            weights: RandomWeights {
                seed: config.seed.unwrap_or(1),
                distribution,
                scale: c.v_scale.unwrap_or_else(|| designed.weights.scale),
            },
        })
    }
    fn adjust(g: &Self::Gains, factor: f64) -> Self::Gains {
        NacGains { output: OutputGains { kp0: g.output.kp0 * factor, ..g.output }, alpha: g.alpha * factor, ..*g }
    }
    fn describe(g: &Self::Gains) -> Vec<(&'static str, String)> {
        let mut v = describe_output(&g.output);
        v.extend([
            ("alpha", list(diagonal(&g.alpha))),
            ("Delta", list(diagonal(&g.delta))),
            ("kappa", format!("{}", g.kappa)),
            ("N", list(g.n.iter().copied())),
            ("Gamma", list(g.gamma_theta.iter().copied())),
            ("gamma", format!("{}", g.gamma)),
            ("K (44)", list(diagonal(&g.k_theta))),
            ("V", format!("{:?} scale {}, seed {}", g.weights.distribution, g.weights.scale, g.weights.seed)),
        ]);
        v
    }
    fn settings(g: &Self::Gains) -> Vec<(&'static str, toml::Value)> {
        let distribution = match g.weights.distribution {
            WeightDistribution::Uniform => "uniform",
            WeightDistribution::Normal => "normal",
        };
        let mut v = output_settings(&NAC_OUTPUT_KEYS, &g.output);
        v.extend([
            ("nac.alpha", numbers(diagonal(&g.alpha))),
            ("nac.delta", numbers(diagonal(&g.delta))),
            ("nac.kappa", number(g.kappa)),
            ("nac.n", numbers(g.n.iter().copied())),
            ("nac.gamma_theta", numbers(g.gamma_theta.iter().copied())),
            ("nac.gamma", number(g.gamma)),
            ("nac.k_theta", numbers(diagonal(&g.k_theta))),
            ("nac.v_scale", number(g.weights.scale)),
            ("nac.v_distribution", toml::Value::String(distribution.into())),
            ("seed", toml::Value::Integer(i64::try_from(g.weights.seed).unwrap_or(i64::MAX))),
        ]);
        v
    }
    fn build(g: &Self::Gains, setup: Setup<N, P>) -> Result<Self::Ctl> {
        built("NAC", Nac::new(*g, setup))
    }
    fn probe_names() -> Vec<String> {
        let theta = (1..=S).map(|s| format!("theta_{s}"));
        let w = (1..=N).flat_map(|i| (1..=NEURONS).map(move |j| format!("w{i}_{j}")));
        theta.chain(w).collect()
    }
    fn probe(ctl: &Self::Ctl, out: &mut Vec<f64>) {
        out.extend(ctl.theta().iter());
        let w = ctl.weights();
        out.extend((0..N).flat_map(|i| (0..NEURONS).map(move |j| w[(j, i)])));
    }
}

/// DC-BD (78)–(79).
pub struct DcbdKind;

impl<R: RigidDynamics<N, P>, const N: usize, const P: usize, const S: usize> Kind<R, N, P, S> for DcbdKind {
    type Gains = DcbdGains<N>;
    type Ctl = Dcbd<R, N, P>;
    const NAME: &'static str = "DC-BD";
    const SLUG: &'static str = "dcbd";
    const PAPER_DERIVATIVES: Option<DerivativeSource> = None;
    // Evidence (rig, paper gains): scaling Kpζ, Kdζ down diverges sooner (5.7 s at
    // × 0.5, 3.1 s at × 0.25); twice the rotor damping Kdζ converges.
    const ADJUSTED: &'static str = "Kdζ (rotor damping)";
    const FACTORS: [f64; 3] = [2.0, 4.0, 8.0];

    fn configured_derivatives(_config: &Config) -> Option<DerivativeSource> {
        None
    }
    fn gains(config: &Config, ctx: &RobotContext<N, P>) -> Result<Self::Gains> {
        let (c, designed) = (&config.dcbd, LazyCell::new(|| ctx.design().dcbd()));
        Ok(DcbdGains {
            lambda: diag("dcbd.lambda", &c.lambda, || designed.lambda)?,
            kp_zeta: diag("dcbd.kp_zeta", &c.kp_zeta, || designed.kp_zeta)?,
            kd_zeta: diag("dcbd.kd_zeta", &c.kd_zeta, || designed.kd_zeta)?,
            ks: diag("dcbd.ks", &c.ks, || designed.ks)?,
        })
    }
    fn adjust(g: &Self::Gains, factor: f64) -> Self::Gains {
        DcbdGains { kd_zeta: g.kd_zeta * factor, ..*g }
    }
    fn describe(g: &Self::Gains) -> Vec<(&'static str, String)> {
        vec![
            ("Lambda", list(diagonal(&g.lambda))),
            ("Kp_zeta", list(diagonal(&g.kp_zeta))),
            ("Kd_zeta", list(diagonal(&g.kd_zeta))),
            ("Ks", list(diagonal(&g.ks))),
        ]
    }
    fn settings(g: &Self::Gains) -> Vec<(&'static str, toml::Value)> {
        vec![
            ("dcbd.lambda", numbers(diagonal(&g.lambda))),
            ("dcbd.kp_zeta", numbers(diagonal(&g.kp_zeta))),
            ("dcbd.kd_zeta", numbers(diagonal(&g.kd_zeta))),
            ("dcbd.ks", numbers(diagonal(&g.ks))),
        ]
    }
    fn build(g: &Self::Gains, setup: Setup<N, P>) -> Result<Self::Ctl> {
        built("DC-BD", Dcbd::new(*g, setup))
    }
}

/// AJTF (80)–(83).
pub struct AjtfKind;

impl<R: RigidDynamics<N, P>, const N: usize, const P: usize, const S: usize> Kind<R, N, P, S> for AjtfKind {
    type Gains = AjtfGains<N, P>;
    type Ctl = Ajtf<R, N, P>;
    const NAME: &'static str = "AJTF";
    const SLUG: &'static str = "ajtf";
    const PAPER_DERIVATIVES: Option<DerivativeSource> = Some(DerivativeSource::Filtered);
    const ADJUSTED: &'static str = "KτD and Λτ";

    fn configured_derivatives(config: &Config) -> Option<DerivativeSource> {
        config.ajtf.derivatives
    }
    fn gains(config: &Config, ctx: &RobotContext<N, P>) -> Result<Self::Gains> {
        let c = &config.ajtf;
        refuse_unless_complete(|| ctx.design().velocity_lag("AJTF"), c.complete())?;
        let designed = LazyCell::new(|| ctx.design().ajtf(&ctx.beta));
        Ok(AjtfGains {
            k_ld: diag("ajtf.k_ld", &c.k_ld, || designed.k_ld)?,
            k_tau_d: diag("ajtf.k_tau_d", &c.k_tau_d, || designed.k_tau_d)?,
            lambda: diag("ajtf.lambda", &c.lambda, || designed.lambda)?,
            lambda_tau: diag("ajtf.lambda_tau", &c.lambda_tau, || designed.lambda_tau)?,
            gamma2: vector("ajtf.gamma2", &c.gamma2, || designed.gamma2)?,
            lower: vector("ajtf.lower", &c.lower, || designed.lower)?,
            upper: vector("ajtf.upper", &c.upper, || designed.upper)?,
            rho: c.rho.unwrap_or_else(|| designed.rho),
            eps2: c.eps2.unwrap_or_else(|| designed.eps2),
        })
    }
    fn adjust(g: &Self::Gains, factor: f64) -> Self::Gains {
        AjtfGains { k_tau_d: g.k_tau_d * factor, lambda_tau: g.lambda_tau * factor, ..*g }
    }
    fn describe(g: &Self::Gains) -> Vec<(&'static str, String)> {
        vec![
            ("K_LD", list(diagonal(&g.k_ld))),
            ("K_tauD", list(diagonal(&g.k_tau_d))),
            ("Lambda", list(diagonal(&g.lambda))),
            ("Lambda_tau", list(diagonal(&g.lambda_tau))),
            ("Gamma2", list(g.gamma2.iter().copied())),
            ("l", list(g.lower.iter().copied())),
            ("b", list(g.upper.iter().copied())),
            ("rho", format!("{}", g.rho)),
            ("eps2", format!("{}", g.eps2)),
        ]
    }
    fn settings(g: &Self::Gains) -> Vec<(&'static str, toml::Value)> {
        vec![
            ("ajtf.k_ld", numbers(diagonal(&g.k_ld))),
            ("ajtf.k_tau_d", numbers(diagonal(&g.k_tau_d))),
            ("ajtf.lambda", numbers(diagonal(&g.lambda))),
            ("ajtf.lambda_tau", numbers(diagonal(&g.lambda_tau))),
            ("ajtf.gamma2", numbers(g.gamma2.iter().copied())),
            ("ajtf.lower", numbers(g.lower.iter().copied())),
            ("ajtf.upper", numbers(g.upper.iter().copied())),
            ("ajtf.rho", number(g.rho)),
            ("ajtf.eps2", number(g.eps2)),
        ]
    }
    fn build(g: &Self::Gains, setup: Setup<N, P>) -> Result<Self::Ctl> {
        built("AJTF", Ajtf::new(*g, setup))
    }
}

/// ANN (84)–(88).
pub struct AnnKind;

impl<R: RigidDynamics<N, P>, const N: usize, const P: usize, const S: usize> Kind<R, N, P, S> for AnnKind {
    type Gains = AnnGains<N, NEURONS>;
    type Ctl = Ann<R, N, P, NEURONS>;
    const NAME: &'static str = "ANN";
    const SLUG: &'static str = "ann";
    const PAPER_DERIVATIVES: Option<DerivativeSource> = Some(DerivativeSource::Filtered);
    const ADJUSTED: &'static str = "the poles of A_T (K1·s⁴, K2·s³, K3·s², K4·s)";

    fn configured_derivatives(config: &Config) -> Option<DerivativeSource> {
        config.ann.derivatives
    }
    fn gains(config: &Config, ctx: &RobotContext<N, P>) -> Result<Self::Gains> {
        let c = &config.ann;
        refuse_unless_complete(|| ctx.design().velocity_lag("ANN"), c.complete())?;
        let designed: LazyCell<AnnGains<N, NEURONS>, _> = LazyCell::new(|| ctx.design().ann());
        let [q0, q1, q2, q3] = [0, 1, 2, 3].map(|o| vector("ann.q", &c.q.as_ref().map(|q| q[o].clone()), || designed.q[o]));
        Ok(AnnGains {
            k: [
                diag("ann.k1", &c.k1, || designed.k[0])?,
                diag("ann.k2", &c.k2, || designed.k[1])?,
                diag("ann.k3", &c.k3, || designed.k[2])?,
                diag("ann.k4", &c.k4, || designed.k[3])?,
            ],
            q: [q0?, q1?, q2?, q3?],
            gamma_phi: vector("ann.gamma_phi", &c.gamma_phi, || designed.gamma_phi)?,
            gamma_psi: matrix("ann.gamma_psi", &c.gamma_psi, || designed.gamma_psi)?,
            centres: vector("ann.centres", &c.centres, || designed.centres)?,
            width2: c.width2.unwrap_or_else(|| designed.width2),
            delta: c.delta.unwrap_or_else(|| designed.delta),
        })
    }
    fn adjust(g: &Self::Gains, factor: f64) -> Self::Gains {
        let mut s = *g;
        for (o, k) in s.k.iter_mut().enumerate() {
            *k *= factor.powi(4 - o as i32);
        }
        s
    }
    fn describe(g: &Self::Gains) -> Vec<(&'static str, String)> {
        vec![
            ("K1", list(diagonal(&g.k[0]))),
            ("K2", list(diagonal(&g.k[1]))),
            ("K3", list(diagonal(&g.k[2]))),
            ("K4", list(diagonal(&g.k[3]))),
            ("Q", list(g.q.iter().flat_map(|q| q.iter().copied()))),
            ("gamma_i0", list(g.gamma_phi.iter().copied())),
            ("gamma_ik", list(g.gamma_psi.transpose().iter().copied())),
            ("mu", list(g.centres.iter().copied())),
            ("sigma^2", format!("{}", g.width2)),
            ("delta", format!("{}", g.delta)),
        ]
    }
    fn settings(g: &Self::Gains) -> Vec<(&'static str, toml::Value)> {
        vec![
            ("ann.k1", numbers(diagonal(&g.k[0]))),
            ("ann.k2", numbers(diagonal(&g.k[1]))),
            ("ann.k3", numbers(diagonal(&g.k[2]))),
            ("ann.k4", numbers(diagonal(&g.k[3]))),
            ("ann.q", toml::Value::Array(g.q.iter().map(|q| numbers(q.iter().copied())).collect())),
            ("ann.gamma_phi", numbers(g.gamma_phi.iter().copied())),
            ("ann.gamma_psi", numbers(g.gamma_psi.transpose().iter().copied())),
            ("ann.centres", numbers(g.centres.iter().copied())),
            ("ann.width2", number(g.width2)),
            ("ann.delta", number(g.delta)),
        ]
    }
    fn build(g: &Self::Gains, setup: Setup<N, P>) -> Result<Self::Ctl> {
        built("ANN", Ann::new(*g, setup))
    }
}

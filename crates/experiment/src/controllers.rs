//! The five controllers of the paper's comparison behind one interface, [`Kind`]:
//! their gains from the configuration, how to build them, which gains the divergence
//! search adjusts, and what internal signals are logged (θ̂ and Ŵ of the NAC, Figs.
//! 7–8).
//!
//! A controller's gains are its table of the configuration (layered over the robot's
//! default configuration: the paper's Sec. 5.1 values on the rig) read into its gain
//! type; a gain the configuration leaves out is designed from the robot's model
//! ([`fjr_controller::design`], `docs/gains.md`). A configured gain always wins.

use std::sync::OnceLock;

use anyhow::{anyhow, bail, Result};
use fjr_controller::{
    design::DesignError, filters::RIG_PERIOD, Ajtf, AjtfGains, Ann, AnnGains, Controller, Dcbd, DcbdGains, DerivativeSource, DesignModel,
    FilterSettings, FlexibleParameters, Mb, MbGains, Nac, NacGains, OutputGains, PaperTrajectory, RobotParameters, Setup,
};
use fjr_plant::Sensing;
use fjr_robots::{RigidDynamics, ScaledRegressor};
use nalgebra::{SMatrix, SVector};
use serde::{de::DeserializeOwned, Serialize};
use toml::{Table, Value};

use crate::linearized;
use crate::settings::{nested, overlay, Config, ControllerTable};

/// Neurons of the NAC's network and of each ANN network (L = L_y = 10, Sec. 5.1).
pub const NEURONS: usize = 10;

/// What a controller's defaults depend on: the nominal model the controllers are
/// given, what the gains a configuration leaves out are designed from, and the robot's
/// default configuration ([`crate::robot::context`] builds it).
#[derive(Debug, Clone)]
pub struct RobotContext<const N: usize, const P: usize> {
    /// The nominal β and K, J, Fvm.
    pub parameters: RobotParameters<N, P>,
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
    sensing: Sensing,
    model: OnceLock<DesignModel<N>>,
}

impl<const N: usize, const P: usize> RobotContext<N, P> {
    /// The context of robot `R`: the nominal model, the default configuration, and
    /// what its gains are designed from and checked on — `ranges` of the joints, the
    /// `reference` over `duration`, and the `sensing` (its velocity lag:
    /// [`DesignModel::with_velocity_delay`]).
    pub fn new<R: RigidDynamics<N, P>>(
        parameters: RobotParameters<N, P>,
        defaults: Config,
        (ranges, reference, duration, sensing): ([(f64, f64); N], PaperTrajectory<N>, f64, Sensing),
    ) -> Self {
        let of: DesignOf<N, P> = DesignModel::of::<R, P>;
        Self { parameters, defaults, design: Design { of, ranges, reference, duration, sensing, model: OnceLock::new() } }
    }

    /// What the model-derived default gains are designed from (sampled on first use).
    pub fn design(&self) -> &DesignModel<N> {
        let d = &self.design;
        let lag = d.sensing.velocity_delay(RIG_PERIOD);
        d.model.get_or_init(|| (d.of)(&self.parameters.beta, self.parameters.flexible, &d.ranges, &d.reference, d.duration).with_velocity_delay(lag))
    }

    /// [`DesignError::SampledLoopGrows`] unless kind `K`'s `gains` hold the nominal
    /// model at rest at [`linearized::configurations`] along the reference, with
    /// analytic derivatives and the context's sensing ([`linearized::rest_mode`]).
    fn check_sampled_loop<K: Kind<R, N, P, S>, R: RigidDynamics<N, P>, const S: usize>(&self, gains: &K::Gains) -> Result<()> {
        let setup = Setup { parameters: self.parameters, period: RIG_PERIOD, derivatives: DerivativeSource::Analytic, filter: FilterSettings::default() };
        let controller = K::build(&K::smooth(gains), setup)?;
        let d = &self.design;
        for q in linearized::configurations(&d.reference, d.duration) {
            let mode = linearized::rest_mode::<R, _, N, P>(&self.parameters, &controller, &q, d.sensing, RIG_PERIOD)?;
            if !mode.is_stable() {
                let lag = d.sensing.velocity_delay(RIG_PERIOD);
                bail!("{}", DesignError::SampledLoopGrows { controller: K::NAME, frequency: mode.frequency, growth: mode.growth, lag });
            }
        }
        Ok(())
    }
}

/// One controller of the comparison, for robot `R` (N joints, P base parameters,
/// S columns of Φ).
///
/// Its gains are read from its table of the configuration into [`Kind::Gains`]
/// directly: the gains the configuration gives, over those the nominal model gives as
/// they are ([`Kind::nominal`]), over the designed ones ([`Kind::designed`]) where
/// those two leave a gain out.
pub trait Kind<R, const N: usize, const P: usize, const S: usize> {
    /// Its gains.
    type Gains: Copy + PartialEq + Default + Serialize + DeserializeOwned;
    /// The controller.
    type Ctl: Controller<N> + Clone;
    /// The paper's label, e.g. `DC-BD`.
    const NAME: &'static str;
    /// The file-name stem of its outputs and its table in a configuration, e.g. `dcbd`.
    const SLUG: &'static str;
    /// Where its gains are below its table: MB's in `[mb.output]`.
    const GAINS_AT: &'static [&'static str] = &[];
    /// The derivative source the paper used on the rig; `None`: it needs none.
    const PAPER_DERIVATIVES: Option<DerivativeSource>;
    /// The gains the divergence search scales, as written in the report.
    const ADJUSTED: &'static str;
    /// The factors the search scales [`Kind::ADJUSTED`] by, in order: down by default
    /// (a slower loop), up where the evidence asks for more damping.
    const FACTORS: [f64; 3] = [0.5, 0.25, 0.125];

    /// Its table of the configuration, `[SLUG]`.
    fn table(config: &Config) -> &ControllerTable;
    /// The gains designed from the model ([`fjr_controller::design`]), or why the design
    /// finds none.
    fn designed(ctx: &RobotContext<N, P>) -> Result<Self::Gains, DesignError>;
    /// Gains the nominal model gives as they are, without a design (the NAC's Kθ = K):
    /// a layer under the configuration's. None by default.
    fn nominal(_ctx: &RobotContext<N, P>) -> Table {
        Table::new()
    }
    /// The gains with the controller's discontinuous terms off, for the loop's
    /// linearization ([`crate::linearized`]: a relay has no slope, and its
    /// describing-function gain 4Δ/(πA) vanishes at the amplitudes a growing mode
    /// reaches). The gains themselves by default.
    fn smooth(gains: &Self::Gains) -> Self::Gains {
        *gains
    }
    /// Refuses designed `gains` that the design's own rules cannot vouch for (MB and
    /// NAC: a sampled loop that grows at rest, [`crate::linearized::rest_mode`]).
    /// Nothing by default.
    fn check_designed(_gains: &Self::Gains, _ctx: &RobotContext<N, P>) -> Result<()> {
        Ok(())
    }
    /// The gains with [`Kind::ADJUSTED`] scaled by `factor`.
    fn adjust(gains: &Self::Gains, factor: f64) -> Self::Gains;
    /// Name and value of every gain, for the report.
    fn describe(gains: &Self::Gains) -> Vec<(&'static str, String)>;
    /// The controller from validated gains.
    fn build(gains: &Self::Gains, setup: Setup<N, P>) -> Result<Self::Ctl>;
    /// Names of the internal signals [`Kind::probe`] logs (none by default).
    fn probe_names() -> Vec<String> {
        Vec::new()
    }
    /// Appends the internal signals to log after a step.
    fn probe(_ctl: &Self::Ctl, _out: &mut Vec<f64>) {}

    /// The configured derivative source, if any.
    fn configured_derivatives(config: &Config) -> Option<DerivativeSource> {
        Self::table(config).derivatives
    }

    /// The gains of `config`. A configured gain always wins; the model is designed
    /// from (and the design may refuse) only when the configuration and
    /// [`Kind::nominal`] leave a gain out.
    fn gains(config: &Config, ctx: &RobotContext<N, P>) -> Result<Self::Gains> {
        let mut given = Self::nominal(ctx);
        overlay(&mut given, &Self::given(config)?);
        if let Ok(gains) = read(&given, &Self::at()) {
            return Ok(gains);
        }
        Self::check(&given)?;
        let mut table = write(&Self::designed(ctx).map_err(|e| anyhow!("{e}"))?)?;
        overlay(&mut table, &given);
        let gains = read(&table, &Self::at())?;
        Self::check_designed(&gains, ctx)?;
        Ok(gains)
    }

    /// The gains as a configuration (`[SLUG]` with every gain): read back by
    /// [`Kind::gains`], the same gains.
    fn configuration(gains: &Self::Gains) -> Result<Table> {
        Ok(nested(&Self::path(), Value::Table(write(gains)?)))
    }

    /// The keys of its gains' table, e.g. `["mb", "output"]`.
    fn path() -> Vec<&'static str> {
        [Self::SLUG].into_iter().chain(Self::GAINS_AT.iter().copied()).collect()
    }

    /// The configuration key of its gains, e.g. `mb.output`.
    fn at() -> String {
        Self::path().join(".")
    }

    /// The gains `config` gives, as a table (an error names a key that is not in the
    /// place of the gains).
    fn given(config: &Config) -> Result<Table> {
        let table = Self::table(config);
        if Self::PAPER_DERIVATIVES.is_none() && table.derivatives.is_some() {
            bail!("{}.derivatives: {} differentiates no signal", Self::SLUG, Self::NAME);
        }
        let (mut gains, mut at) = (&table.gains, Self::SLUG.to_string());
        for &key in Self::GAINS_AT {
            if let Some(other) = gains.keys().find(|k| *k != key) {
                bail!("{at}.{other}: unknown key (the gains are in [{at}.{key}])");
            }
            let Some(below) = gains.get(key) else { return Ok(Table::new()) };
            at = format!("{at}.{key}");
            gains = below.as_table().ok_or_else(|| anyhow!("{at} must be a table"))?;
        }
        Ok(gains.clone())
    }

    /// Checks that every key of `given` is a gain and every value has the gain's size
    /// and type, whatever gains it leaves out.
    fn check(given: &Table) -> Result<()> {
        let mut shape = write(&Self::Gains::default())?;
        overlay(&mut shape, given);
        read::<Self::Gains>(&shape, &Self::at()).map(|_| ())
    }
}

/// Checks every controller's table of `config` (their keys and the sizes and types of
/// their values) for robot `R`, whichever controller runs.
pub fn check_tables<R: ScaledRegressor<N, P, S>, const N: usize, const P: usize, const S: usize>(config: &Config) -> Result<()> {
    fn check<K: Kind<R, N, P, S>, R, const N: usize, const P: usize, const S: usize>(config: &Config) -> Result<()> {
        K::check(&K::given(config)?)
    }
    check::<MbKind, R, N, P, S>(config)?;
    // X sizes the NAC's network input, not its gains.
    check::<NacKind<1>, R, N, P, S>(config)?;
    check::<DcbdKind, R, N, P, S>(config)?;
    check::<AjtfKind, R, N, P, S>(config)?;
    check::<AnnKind, R, N, P, S>(config)
}

/// Gains from a table; an error names the key at fault below `at`.
fn read<G: DeserializeOwned>(table: &Table, at: &str) -> Result<G> {
    serde_path_to_error::deserialize(Value::Table(table.clone())).map_err(|e| {
        let key = match e.path().to_string() {
            path if path == "." => at.to_string(),
            path => format!("{at}.{path}"),
        };
        anyhow!("{key}: {}", e.into_inner().to_string().trim_end())
    })
}

/// Gains as a table.
fn write<G: Serialize>(gains: &G) -> Result<Table> {
    match Value::try_from(gains)? {
        Value::Table(table) => Ok(table),
        other => bail!("gains written as {}, not a table", other.type_str()),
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

/// The output gains by the report's names.
fn describe_output<const N: usize>(g: &OutputGains<N>) -> Vec<(&'static str, String)> {
    let names = ["Kp0", "Kp", "Kd", "alpha1", "alpha2", "beta1", "beta2"];
    let matrices = [&g.kp0, &g.kp, &g.kd, &g.alpha1, &g.alpha2, &g.beta1, &g.beta2];
    names.into_iter().zip(matrices).map(|(name, m)| (name, list(diagonal(m)))).collect()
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
    const GAINS_AT: &'static [&'static str] = &["output"];

    fn table(config: &Config) -> &ControllerTable {
        &config.mb
    }
    fn designed(ctx: &RobotContext<N, P>) -> Result<Self::Gains, DesignError> {
        ctx.design().mb()
    }
    fn check_designed(g: &Self::Gains, ctx: &RobotContext<N, P>) -> Result<()> {
        ctx.check_sampled_loop::<Self, R, S>(g)
    }
    fn adjust(g: &Self::Gains, factor: f64) -> Self::Gains {
        MbGains { kp0: g.kp0 * factor, ..*g }
    }
    fn describe(g: &Self::Gains) -> Vec<(&'static str, String)> {
        describe_output(g)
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

    fn table(config: &Config) -> &ControllerTable {
        &config.nac
    }
    fn designed(ctx: &RobotContext<N, P>) -> Result<Self::Gains, DesignError> {
        Ok(ctx.design().nac(&R::THETA_LAYOUT))
    }
    fn nominal(ctx: &RobotContext<N, P>) -> Table {
        let k = ctx.parameters.flexible.k.iter().map(|&k| Value::Float(k)).collect();
        Table::from_iter([("k_theta".to_string(), Value::Array(k))])
    }
    /// Δ sign(y) of (38) off (Δ the smallest positive number: `validate` wants it positive).
    fn smooth(g: &Self::Gains) -> Self::Gains {
        NacGains { delta: SMatrix::from_diagonal_element(f64::MIN_POSITIVE), ..*g }
    }
    fn check_designed(g: &Self::Gains, ctx: &RobotContext<N, P>) -> Result<()> {
        ctx.check_sampled_loop::<Self, R, S>(g)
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

    fn table(config: &Config) -> &ControllerTable {
        &config.dcbd
    }
    fn designed(ctx: &RobotContext<N, P>) -> Result<Self::Gains, DesignError> {
        Ok(ctx.design().dcbd())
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

    fn table(config: &Config) -> &ControllerTable {
        &config.ajtf
    }
    fn designed(ctx: &RobotContext<N, P>) -> Result<Self::Gains, DesignError> {
        ctx.design().velocity_lag("AJTF")?;
        Ok(ctx.design().ajtf(&ctx.parameters.beta))
    }
    /// The robust term Φτ Δμ of (83) off (ρ the smallest positive number): inside its
    /// boundary layer ε2 it is a relay's steep slope, which a run's errors leave.
    fn smooth(g: &Self::Gains) -> Self::Gains {
        AjtfGains { rho: f64::MIN_POSITIVE, ..*g }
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

    fn table(config: &Config) -> &ControllerTable {
        &config.ann
    }
    fn designed(ctx: &RobotContext<N, P>) -> Result<Self::Gains, DesignError> {
        ctx.design().velocity_lag("ANN")?;
        Ok(ctx.design().ann())
    }
    /// The robust term δ s/‖s‖ off (δ the smallest positive number).
    fn smooth(g: &Self::Gains) -> Self::Gains {
        AnnGains { delta: f64::MIN_POSITIVE, ..*g }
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
    fn build(g: &Self::Gains, setup: Setup<N, P>) -> Result<Self::Ctl> {
        built("ANN", Ann::new(*g, setup))
    }
}

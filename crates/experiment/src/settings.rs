//! `--config FILE`: the TOML configuration of `fjr experiment` and `fjr simulate`.
//!
//! Every field is optional. A run's configuration is layered over the robot's default
//! configuration, the file its description names (on the rig `configs/paper_rig.toml`,
//! the paper's Sec. 5.1 gains and reference); a gain neither sets is designed from the
//! robot's model (`docs/gains.md`), anything else takes the documented default.
//! Unknown keys are errors that name the key.
//!
//! ```toml
//! seed = 1                    # the NAC's input weights V (noise and parameter error have their own)
//! duration = 50.0             # s
//! rms_window = [20.0, 50.0]   # s
//! parameter_error = { uniform = { fraction = 0.10, seed = 7 } }  # or { scale = { fraction = 0.1 } }
//! integrator = { rk4_auto = { h_lambda = 1.0 } }   # or { rk4 = { substeps = 10 } }, { dopri5 = { rtol, atol } }
//!
//! [effects]                   # replaces the sensing mode's effects (see `fjr_plant::PlantEffects`)
//! sensing = "rig"
//! [effects.quantization]
//! [effects.coulomb]
//! link = 0.01
//!
//! [flexible]                  # K, J, Fvm: a number (every joint) or one per joint
//! stiffness = 100.0
//! rotor_inertia = [0.1, 0.1, 0.1, 0.01]
//! rotor_friction = 0.1
//!
//! [trajectory]                # q_ld,i = (1 − e^{−2t³})(b_i + c_i sin(w_i t))
//! b = [0.6, 0.6]
//!
//! [filter]                    # the derivative filters (74)–(75) of "filtered" derivatives
//! lambda = 10.0               # rad/s (the rig's)
//! discretization = "zoh"      # or "tustin"
//!
//! [mb]                        # derivatives = "analytic" | "filtered"
//! [mb.output]                 # Kp0, Kp, Kd, α1, α2, β1, β2
//! kp0 = [1.1, 0.08]
//! [nac]                       # adaptation gains, V, and [nac.output] for its output gains
//! v_scale = 0.1
//! v_distribution = "uniform"  # or "normal"
//! [dcbd]
//! [ajtf]
//! [ann]
//! ```
//!
//! Matrix gains are diagonal: give the diagonal, one number for every joint or a list.

use std::path::Path;

use anyhow::{anyhow, Context, Result};
use fjr_controller::{DerivativeSource, PaperTrajectory};
use fjr_plant::{Integrator, PerJoint, Perturbation, PlantEffects};
use fjr_robots::RigidDynamics;
use serde::Deserialize;
use toml::{Table, Value};

/// The whole configuration file.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// Seed of the NAC's input weights V; default 1.
    pub seed: Option<u64>,
    /// Run length \[s\]; default 50 (docs/equations.md §5).
    pub duration: Option<f64>,
    /// The RMS window \[s\]; default [20, 50].
    pub rms_window: Option<[f64; 2]>,
    /// The plant and sensor effects; default: the mode's (rig sensing or ideal).
    pub effects: Option<PlantEffects>,
    /// A parameter error of the simulated plant against the controllers' nominal model.
    pub parameter_error: Option<Perturbation>,
    /// The plant's integrator; default RK4 with as many steps per period as the plant's fastest rate needs (`rk4_auto`).
    pub integrator: Option<Integrator>,
    /// K, J, Fvm of the robot; default: the robot description's.
    pub flexible: Option<FlexibleConfig>,
    /// The reference (76)–(77) per joint; default: the paper's on the rig, scaled to
    /// the joint limits elsewhere.
    pub trajectory: Option<TrajectoryConfig>,
    /// λ and discretization of the derivative filters (74)–(75) that every controller
    /// with filtered derivatives builds; default the rig's (λ = 10 rad/s, ZOH).
    pub filter: Option<fjr_controller::FilterSettings>,
    /// MB gains.
    #[serde(default)]
    pub mb: MbConfig,
    /// NAC gains.
    #[serde(default)]
    pub nac: NacConfig,
    /// DC-BD gains.
    #[serde(default)]
    pub dcbd: DcbdConfig,
    /// AJTF gains.
    #[serde(default)]
    pub ajtf: AjtfConfig,
    /// ANN gains.
    #[serde(default)]
    pub ann: AnnConfig,
}

/// The run length when the configuration gives none \[s\] (docs/equations.md §5).
pub const DEFAULT_DURATION: f64 = 50.0;

/// The reference: `default` with the configuration's `[trajectory]` b, c, w over it.
pub fn configured_trajectory<const N: usize>(config: &Config, default: PaperTrajectory<N>) -> Result<PaperTrajectory<N>> {
    let t = config.trajectory.clone().unwrap_or_default();
    Ok(PaperTrajectory::new(
        t.b.map_or(Ok(default.b), |v| v.resolve::<N>("trajectory.b"))?,
        t.c.map_or(Ok(default.c), |v| v.resolve::<N>("trajectory.c"))?,
        t.w.map_or(Ok(default.w), |v| v.resolve::<N>("trajectory.w"))?,
    ))
}

/// Parses configuration text.
pub fn parse(text: &str) -> Result<Config> {
    Ok(toml::from_str(text)?)
}

/// A run's own configuration as a table: the file's, checked as a whole
/// configuration first (errors name the file and the key), or empty without one.
pub fn load_table(path: Option<&Path>) -> Result<Table> {
    let Some(path) = path else { return Ok(Table::new()) };
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    checked_table(&text).with_context(|| format!("{}: invalid configuration", path.display()))
}

/// Configuration text as a table, once it has parsed as a whole configuration (so an
/// unknown key or a wrong type is an error naming the key, with its line).
fn checked_table(text: &str) -> Result<Table> {
    parse(text)?;
    Ok(text.parse()?)
}

/// A configuration from its table.
pub fn from_table(table: Table) -> Result<Config> {
    table.try_into::<Config>().map_err(|e| anyhow!("invalid configuration: {}", e.to_string().trim_end()))
}

/// Robot `R`'s default configuration as a table: the file its description names
/// ([`RigidDynamics::DEFAULT_CONFIGURATION`]; on the rig the paper's gains and
/// reference), empty when it names none.
pub fn robot_defaults<R: RigidDynamics<N, P>, const N: usize, const P: usize>() -> Result<Table> {
    let Some(text) = R::DEFAULT_CONFIGURATION else { return Ok(Table::new()) };
    checked_table(text).with_context(|| format!("robot {}'s default configuration", R::NAME))
}

/// The layers of robot `R`'s configuration as one table: its defaults with `own`
/// over them ([`overlay`]).
pub fn layered<R: RigidDynamics<N, P>, const N: usize, const P: usize>(own: &Table) -> Result<Table> {
    let mut table = robot_defaults::<R, N, P>()?;
    overlay(&mut table, own);
    Ok(table)
}

/// Robot `R`'s configuration: its defaults with `own` over them.
pub fn for_robot<R: RigidDynamics<N, P>, const N: usize, const P: usize>(own: &Table) -> Result<Config> {
    from_table(layered::<R, N, P>(own)?)
}

/// `top` over `base`: tables merge key by key, any other value replaces the one below.
pub fn overlay(base: &mut Table, top: &Table) {
    for (key, value) in top {
        match (base.get_mut(key), value) {
            (Some(Value::Table(below)), Value::Table(above)) => overlay(below, above),
            _ => {
                base.insert(key.clone(), value.clone());
            }
        }
    }
}

/// K, J, Fvm diagonals.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlexibleConfig {
    /// Joint stiffness K.
    pub stiffness: PerJoint,
    /// Rotor inertia J.
    pub rotor_inertia: PerJoint,
    /// Rotor viscous friction Fvm.
    pub rotor_friction: PerJoint,
}

/// Per-joint parameters of the paper's trajectory form (76)–(77).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectoryConfig {
    /// Offsets b_i.
    pub b: Option<PerJoint>,
    /// Amplitudes c_i.
    pub c: Option<PerJoint>,
    /// Frequencies w_i \[rad/s\].
    pub w: Option<PerJoint>,
}

/// The MB table: the derivative source and `[mb.output]`, the output gains.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MbConfig {
    /// Derivative source of q̇md, q̈md.
    pub derivatives: Option<DerivativeSource>,
    /// Kp0, Kp, Kd, α1, α2, β1, β2.
    #[serde(default)]
    pub output: OutputGainsConfig,
}

/// How the NAC's V is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Distribution {
    /// Uniform on [−scale, scale].
    Uniform,
    /// Normal, standard deviation `scale`.
    Normal,
}

/// The NAC's gains (38), (39), (43), (44).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NacConfig {
    /// Derivative source of q̇md, q̈md.
    pub derivatives: Option<DerivativeSource>,
    /// Its output gains (defaults: the paper's, the same as MB's).
    #[serde(default)]
    pub output: OutputGainsConfig,
    /// α of (39).
    pub alpha: Option<PerJoint>,
    /// Δ of (38).
    pub delta: Option<PerJoint>,
    /// κ of (39).
    pub kappa: Option<f64>,
    /// Diagonal of N (one entry per neuron, or one for all).
    pub n: Option<PerJoint>,
    /// Diagonal of Γ (one per column of Φ, or one for all).
    pub gamma_theta: Option<PerJoint>,
    /// γ of (44).
    pub gamma: Option<f64>,
    /// Kθ, the K of (44) (default: the nominal stiffness).
    pub k_theta: Option<PerJoint>,
    /// Scale of V (default 0.1: the paper gives none).
    pub v_scale: Option<f64>,
    /// Distribution of V (default uniform).
    pub v_distribution: Option<Distribution>,
}

/// The output gains of MB (20), (31) and NAC (38), (43): `[mb.output]`, `[nac.output]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputGainsConfig {
    /// Kp0.
    pub kp0: Option<PerJoint>,
    /// Kp.
    pub kp: Option<PerJoint>,
    /// Kd.
    pub kd: Option<PerJoint>,
    /// α1.
    pub alpha1: Option<PerJoint>,
    /// α2.
    pub alpha2: Option<PerJoint>,
    /// β1.
    pub beta1: Option<PerJoint>,
    /// β2.
    pub beta2: Option<PerJoint>,
}

impl OutputGainsConfig {
    /// Whether every gain is given (then no default is needed).
    pub fn complete(&self) -> bool {
        [&self.kp0, &self.kp, &self.kd, &self.alpha1, &self.alpha2, &self.beta1, &self.beta2].iter().all(|g| g.is_some())
    }
}

/// DC-BD gains (78)–(79).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DcbdConfig {
    /// Λ.
    pub lambda: Option<PerJoint>,
    /// Kpζ.
    pub kp_zeta: Option<PerJoint>,
    /// Kdζ.
    pub kd_zeta: Option<PerJoint>,
    /// Ks.
    pub ks: Option<PerJoint>,
}

/// AJTF gains (80)–(83).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AjtfConfig {
    /// Derivative source of q̈l, τ̇sd, v̇τ.
    pub derivatives: Option<DerivativeSource>,
    /// K_LD.
    pub k_ld: Option<PerJoint>,
    /// KτD.
    pub k_tau_d: Option<PerJoint>,
    /// Λ.
    pub lambda: Option<PerJoint>,
    /// Λτ.
    pub lambda_tau: Option<PerJoint>,
    /// Γ2 (one per base parameter).
    pub gamma2: Option<PerJoint>,
    /// Lower bounds l of (82) (one per base parameter).
    pub lower: Option<PerJoint>,
    /// Upper bounds b of (82).
    pub upper: Option<PerJoint>,
    /// ρ.
    pub rho: Option<f64>,
    /// ε2.
    pub eps2: Option<f64>,
}

impl AjtfConfig {
    /// Whether every gain the design would default is given (then no design is needed).
    pub fn complete(&self) -> bool {
        [&self.k_ld, &self.k_tau_d, &self.lambda, &self.lambda_tau, &self.gamma2, &self.lower, &self.upper].iter().all(|g| g.is_some())
            && self.rho.is_some()
            && self.eps2.is_some()
    }
}

/// ANN gains (84)–(88).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnnConfig {
    /// Derivative source of q̈l, q⃛l.
    pub derivatives: Option<DerivativeSource>,
    /// K1.
    pub k1: Option<PerJoint>,
    /// K2.
    pub k2: Option<PerJoint>,
    /// K3.
    pub k3: Option<PerJoint>,
    /// K4.
    pub k4: Option<PerJoint>,
    /// Diagonal of Q for e, ė, ë, e⃛: four per-joint entries.
    pub q: Option<[PerJoint; 4]>,
    /// γ_i0.
    pub gamma_phi: Option<PerJoint>,
    /// γ_ik, row by row (n × n numbers) or one for all.
    pub gamma_psi: Option<PerJoint>,
    /// RBF centres μ_j (one per neuron, or one for all).
    pub centres: Option<PerJoint>,
    /// σ².
    pub width2: Option<f64>,
    /// δ.
    pub delta: Option<f64>,
}

impl AnnConfig {
    /// Whether every gain the design would default is given (then no design is needed;
    /// μ, σ² and δ default to the rig's values, not the design's).
    pub fn complete(&self) -> bool {
        [&self.k1, &self.k2, &self.k3, &self.k4, &self.gamma_phi, &self.gamma_psi].iter().all(|g| g.is_some()) && self.q.is_some()
    }
}

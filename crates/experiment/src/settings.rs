//! `--config FILE`: the TOML configuration of `fjr experiment` and `fjr simulate`.
//!
//! Every field is optional. A run's configuration is layered over the robot's default
//! configuration, the file its description names (on the rig `configs/paper_rig.toml`,
//! the paper's Sec. 5.1 gains and reference); a gain neither sets is designed from the
//! robot's model (`docs/gains.md`), anything else takes the documented default.
//! Unknown keys are errors that name the key.
//!
//! ```toml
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
//! [mb.output]                 # Kp0, Kp, Kd, α1, α2, β1, β2: kp0, kp, kd, alpha1, …
//! kp0 = [1.1, 0.08]
//! [nac]                       # alpha, delta, kappa, n, gamma_theta, gamma, k_theta
//! [nac.output]                # its output gains, as [mb.output]
//! [nac.v]                     # its input weights V
//! seed = 1
//! distribution = "uniform"    # or "normal"
//! scale = 0.1
//! [dcbd]                      # lambda, kp_zeta, kd_zeta, ks
//! [ajtf]                      # k_ld, k_tau_d, lambda, lambda_tau, gamma2, lower, upper, rho, eps2
//! [ann]                       # k = [K1, K2, K3, K4], q = [Q for e, ė, ë, e⃛], gamma_phi,
//!                             # gamma_psi (row by row), centres, width2, delta
//! ```
//!
//! A controller's table holds its gain type's fields (`fjr_controller::NacGains`, …)
//! under their names: matrix gains are diagonal and given by the diagonal, a vector by
//! its entries, each a list or one number for all (`fjr_core::gain_format`).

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
    /// MB: `[mb]`.
    #[serde(default)]
    pub mb: ControllerTable,
    /// NAC: `[nac]`.
    #[serde(default)]
    pub nac: ControllerTable,
    /// DC-BD: `[dcbd]`.
    #[serde(default)]
    pub dcbd: ControllerTable,
    /// AJTF: `[ajtf]`.
    #[serde(default)]
    pub ajtf: ControllerTable,
    /// ANN: `[ann]`.
    #[serde(default)]
    pub ann: ControllerTable,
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

/// `value` under the nested keys `path` (`["nac", "v", "seed"]`), as a table to lay
/// over another ([`overlay`]); empty for an empty path.
pub fn nested(path: &[&str], value: Value) -> Table {
    let wrapped = path.iter().rev().fold(value, |inner, key| Value::Table(Table::from_iter([(key.to_string(), inner)])));
    match wrapped {
        Value::Table(table) if !path.is_empty() => table,
        _ => Table::new(),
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

/// A controller's table (`[mb]`, `[nac]`, `[dcbd]`, `[ajtf]`, `[ann]`): its derivative
/// source and, as given, its gains, which are read into the controller's gain types
/// once every layer is laid over the ones below ([`crate::controllers::Kind::gains`]).
#[derive(Debug, Clone, Default, Deserialize)]
pub struct ControllerTable {
    /// Derivative source of the signals the controller differentiates.
    pub derivatives: Option<DerivativeSource>,
    /// Every other key: the gains.
    #[serde(flatten)]
    pub gains: Table,
}

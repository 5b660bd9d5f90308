//! `fjr dynamics`: evaluate a robot's link-side rigid dynamics at a list of states.
//!
//! Input `{"states":[{"q":[..],"qd":[..],"qdd":[..]},..]}`; output per state M, C, g,
//! τ = M q̈ + C q̇ + g and the viscous friction torque Fvl q̇ reported apart, in the
//! robot's coordinates; joints that mimic a coordinate are listed under `couplings`.
//!
//! By default (`--engine symbolic`) the dynamics are derived symbolically
//! (`fjr-codegen`) and evaluated by its interpreter — the expressions the generated
//! code is emitted from, without compiling a robot module — which adds the base
//! parameters β and the base regressor Yb(q, q̇, q̇, q̈) with Yb β = τ + friction;
//! `--engine numeric` evaluates the independent numeric Featherstone recursions
//! (`fjr-numeric`) instead.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use fjr_codegen::derive::{self, Dynamics};
use fjr_codegen::numeric::NumericDynamics;
use fjr_description::RobotModel;
use serde::{Deserialize, Serialize};

/// Arguments of `fjr dynamics`.
#[derive(Args)]
pub struct DynamicsArgs {
    /// Robot description: `robots/<name>.toml` or a `.urdf`.
    #[arg(long)]
    robot: PathBuf,
    /// JSON file with the states to evaluate (`-` for standard input).
    #[arg(long)]
    states: PathBuf,
    /// Which implementation evaluates the dynamics.
    #[arg(long, value_enum, default_value_t = Engine::Symbolic)]
    engine: Engine,
    /// Joints to hold fixed, `name` (at 0) or `name=position`, comma-separated; added
    /// to the description's own `lock`.
    #[arg(long, value_delimiter = ',', value_parser = parse_lock)]
    lock: Vec<(String, f64)>,
    /// Keep only the chain from the root to this link (the description's `tip`).
    #[arg(long)]
    tip: Option<String>,
}

/// `name` or `name=position` of `--lock`.
fn parse_lock(text: &str) -> Result<(String, f64), String> {
    match text.split_once('=') {
        None if !text.is_empty() => Ok((text.to_owned(), 0.0)),
        None => Err("empty joint name".to_owned()),
        Some((name, value)) => {
            let value: f64 = value.trim().parse().map_err(|e| format!("position of {name:?}: {e}"))?;
            Ok((name.trim().to_owned(), value))
        }
    }
}

/// The implementations `fjr dynamics` can evaluate with.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Engine {
    /// The symbolically derived expressions, by the symbolic engine's interpreter.
    Symbolic,
    /// The numeric Featherstone recursions (no base parameters).
    Numeric,
}

/// One joint-space state as read from the input.
#[derive(Deserialize, Serialize, Clone)]
#[serde(deny_unknown_fields)]
struct StateIn {
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StatesFile {
    states: Vec<StateIn>,
}

/// The dynamics at one state.
#[derive(Serialize)]
struct StateOut {
    #[serde(flatten)]
    state: StateIn,
    #[serde(rename = "M")]
    mass: Vec<Vec<f64>>,
    #[serde(rename = "C")]
    coriolis: Vec<Vec<f64>>,
    g: Vec<f64>,
    tau: Vec<f64>,
    friction: Vec<f64>,
    #[serde(rename = "Yb", skip_serializing_if = "Option::is_none")]
    base_regressor: Option<Vec<Vec<f64>>>,
}

/// One base parameter: its name, nominal value and definition in the standard ones.
#[derive(Serialize)]
struct BaseParameter {
    name: String,
    value: f64,
    definition: String,
}

/// A joint that follows a coordinate (URDF `<mimic>`): q_joint = multiplier · q_follows + offset.
#[derive(Serialize)]
struct Coupling<'a> {
    joint: &'a str,
    follows: &'a str,
    multiplier: f64,
    offset: f64,
}

#[derive(Serialize)]
struct Report<'a> {
    robot: &'a str,
    n: usize,
    joint_names: Vec<&'a str>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    couplings: Vec<Coupling<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    base_parameters: Option<Vec<BaseParameter>>,
    states: Vec<StateOut>,
}

/// Runs `fjr dynamics`.
pub fn run(args: &DynamicsArgs) -> Result<()> {
    let reduction = fjr_description::Reduction { lock: args.lock.clone(), tip: args.tip.clone() };
    let model = fjr_description::load_reduced(&args.robot, &reduction)?;
    let text = if args.states.as_os_str() == "-" {
        std::io::read_to_string(std::io::stdin()).context("reading states from standard input")?
    } else {
        std::fs::read_to_string(&args.states)
            .with_context(|| format!("reading {}", args.states.display()))?
    };
    let input: StatesFile = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a valid states file", args.states.display()))?;
    for (i, state) in input.states.iter().enumerate() {
        check_state(&model, state).with_context(|| format!("state {i}"))?;
    }
    let (states, base_parameters) = match args.engine {
        Engine::Numeric => (input.states.into_iter().map(|s| numeric_state(&model, s)).collect(), None),
        Engine::Symbolic => {
            let dynamics = derive::derive(&model)?;
            let numeric = NumericDynamics::new(&dynamics);
            let states = input
                .states
                .into_iter()
                .map(|s| symbolic_state(&dynamics, &numeric, s))
                .collect();
            (states, Some(base_parameters(&model, &dynamics)))
        }
    };
    let report = Report {
        robot: &model.name,
        n: model.dof(),
        joint_names: model.joint_names(),
        couplings: model
            .joints
            .iter()
            .filter_map(|j| {
                let m = j.mimic?;
                let follows = &model.joints[m.master].name;
                Some(Coupling { joint: &j.name, follows, multiplier: m.multiplier, offset: m.offset })
            })
            .collect(),
        base_parameters,
        states,
    };
    println!("{}", serde_json::to_string_pretty(&report)?);
    Ok(())
}

/// Rejects a state of the wrong size or with non-finite numbers.
fn check_state(model: &RobotModel, state: &StateIn) -> Result<()> {
    let n = model.dof();
    for (name, v) in [("q", &state.q), ("qd", &state.qd), ("qdd", &state.qdd)] {
        if v.len() != n {
            bail!("{name} has {} entries, the robot has {n} joints", v.len());
        }
        if let Some(x) = v.iter().find(|x| !x.is_finite()) {
            bail!("{name} contains a non-finite value {x}");
        }
    }
    Ok(())
}

/// τ = M q̈ + C q̇ + g from the matrices, row by row.
fn torque(mass: &[Vec<f64>], coriolis: &[Vec<f64>], gravity: &[f64], state: &StateIn) -> Vec<f64> {
    let dot = |row: &[f64], x: &[f64]| row.iter().zip(x).map(|(a, b)| a * b).sum::<f64>();
    (0..gravity.len())
        .map(|i| dot(&mass[i], &state.qdd) + dot(&coriolis[i], &state.qd) + gravity[i])
        .collect()
}

fn numeric_state(model: &RobotModel, state: StateIn) -> StateOut {
    let (q, qd) = (&state.q[..], &state.qd[..]);
    let rows = |m: nalgebra::DMatrix<f64>| -> Vec<Vec<f64>> {
        m.row_iter().map(|r| r.iter().copied().collect()).collect()
    };
    let mass = rows(fjr_numeric::mass_matrix(model, q));
    let coriolis = rows(fjr_numeric::coriolis_matrix(model, q, qd));
    let g: Vec<f64> = fjr_numeric::gravity_torque(model, q).iter().copied().collect();
    let friction = fjr_numeric::friction_torque(model, qd).iter().copied().collect();
    StateOut {
        tau: torque(&mass, &coriolis, &g, &state),
        state,
        mass,
        coriolis,
        g,
        friction,
        base_regressor: None,
    }
}

fn symbolic_state(dynamics: &Dynamics, numeric: &NumericDynamics, state: StateIn) -> StateOut {
    let e = numeric.evaluate(&dynamics.nominal, &state.q, &state.qd, &state.qd, &state.qdd);
    StateOut {
        tau: torque(&e.mass, &e.coriolis, &e.gravity, &state),
        state,
        mass: e.mass,
        coriolis: e.coriolis,
        g: e.gravity,
        friction: e.friction,
        base_regressor: Some(e.regressor),
    }
}

fn base_parameters(model: &RobotModel, dynamics: &Dynamics) -> Vec<BaseParameter> {
    let names = derive::full_parameter_names(model);
    let base = &dynamics.base;
    (0..base.len())
        .map(|b| BaseParameter {
            name: base.names[b].clone(),
            value: dynamics.nominal[b],
            definition: base.definition_text(b, &names),
        })
        .collect()
}

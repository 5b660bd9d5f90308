//! Derivations: a robot description → the symbolic rigid link dynamics.
//!
//! Every output comes from a recursion over the links whose intermediates are graph
//! nodes built once; only small outputs (M, g) are put in polynomial normal form.
//!
//! 0. For per-link inertials the recursions run in frames slid along the joint axes
//!    (`frames.rs`), where the offsets between frames are sparsest.
//! 1. The Newton–Euler recursion in Slotine–Li form with the Christoffel-consistent
//!    Coriolis split (`newton_euler.rs`) and the 10 standard parameters per link as
//!    symbols gives τ = M(q) a + C(q, q̇) v + g(q); being linear in the parameters,
//!    its derivative in each is a column of the full regressor — computed both as
//!    that derivative and along the joints' spatial axes, and the one emitting fewer
//!    operations kept.
//! 2. Base parameters β come from numeric samples of it ([`crate::identify`]), or from
//!    the description's own named parametrization, checked to be a valid base; the
//!    base regressor is a linear combination of full columns. Viscous friction adds one
//!    base parameter per joint, after the inertial ones.
//! 3. With the standard parameters realizing β: M by the composite-rigid-body
//!    algorithm (`composite.rs`), C's columns ∂(C v)/∂v_j of the recursion, g, τ and
//!    C q̇ as passes of it, and the K⁻¹-scaled row-split Φ of the paper's eq (41) laid
//!    out from the rows each base parameter appears in.

mod composite;
mod coupling;
mod frames;
mod newton_euler;
mod vector;

use fjr_description::{InertialData, InertialParameter, RobotModel};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rustc_hash::FxHashMap;

use crate::expr::{Bindings, Evaluator, Expr, Family, Graph, Var};
use coupling::Coupling;
use crate::identify::{self, BaseParameters, IdentifyError};

/// Number of random states stacked per full-regressor column when identifying.
const SAMPLES_PER_COLUMN: usize = 3;
/// Seed of the identification samples (the derivation is deterministic).
const SAMPLE_SEED: u64 = 0x5eed_f1e7;

/// Why a robot's dynamics could not be derived.
#[derive(Debug, thiserror::Error)]
pub enum DeriveError {
    /// The description's named parameters are not a valid base.
    #[error("robot {robot:?}: its named parameters are rejected: {source}")]
    NamedParameters {
        /// Robot name.
        robot: String,
        /// Why.
        source: IdentifyError,
    },
    /// The description asks for a layout of Φ that does not fit its regressor.
    #[error("robot {robot:?}: scaled regressor layout: {reason}")]
    Layout {
        /// Robot name.
        robot: String,
        /// Why.
        reason: String,
    },
}

/// The rigid link dynamics of one robot, as expressions in one graph.
///
/// Signals: q (family Q, with q̇ as order 1), the Slotine–Li v (V) and a (A).
/// Parameters: `Param(b)` is base parameter β_b everywhere below.
pub struct Dynamics {
    /// The expression graph owning every expression below.
    pub graph: Graph,
    /// Number of joints n.
    pub dof: usize,
    /// The base parameters (inertial first, then one viscous friction per joint).
    pub base: BaseParameters,
    /// β for the description's nominal values.
    pub nominal: Vec<f64>,
    /// Y(q, q̇, v, a), n × P: Y β = M a + C v + Fvl v + g.
    pub regressor: Vec<Vec<Expr>>,
    /// M(β, q), n × n.
    pub mass: Vec<Vec<Expr>>,
    /// C(β, q, q̇), n × n (Christoffel symbols).
    pub coriolis: Vec<Vec<Expr>>,
    /// g(β, q).
    pub gravity: Vec<Expr>,
    /// τ = M(q) q̈ + C(q, q̇) q̇ + g(q) in β (no friction).
    pub inverse_dynamics: Vec<Expr>,
    /// C(q, q̇) q̇ in β.
    pub coriolis_torque: Vec<Expr>,
    /// Fvl q̇ in β.
    pub friction: Vec<Expr>,
    /// Φ's columns: (base parameter, row) — θ_s = β_b / k_row.
    pub scaled_layout: Vec<(usize, usize)>,
    /// Φ(q, q̇, a), n × S, with v = q̇.
    pub scaled: Vec<Vec<Expr>>,
}

/// Names of the 10n standard parameters (`link.m`, …) then the n friction coefficients (`fv.joint`).
pub fn full_parameter_names(model: &RobotModel) -> Vec<String> {
    let inertial = model.joints.iter().flat_map(|j| {
        InertialParameter::ALL
            .iter()
            .map(move |p| format!("{}.{}", j.link, p.name()))
    });
    inertial.chain(friction_names(model)).collect()
}

fn friction_names(model: &RobotModel) -> impl Iterator<Item = String> + '_ {
    model.coordinate_joints().map(|j| format!("fv.{}", j.name))
}

/// Random bindings of q, q̇, v, a for identification.
fn random_state(rng: &mut ChaCha8Rng, n: usize) -> Bindings {
    let mut b = Bindings::new();
    for (family, order) in [(Family::Q, 0), (Family::Q, 1), (Family::V, 0), (Family::A, 0)] {
        let values: Vec<f64> = (0..n).map(|_| rng.random_range(-3.0..3.0)).collect();
        b.set_signal(family, order, &values);
    }
    b
}

/// Stacked numeric samples of the inertial full regressor (rows: samples × n).
fn stacked_samples(graph: &Graph, full: &[Vec<Expr>], n: usize) -> faer::Mat<f64> {
    let columns = full[0].len();
    let samples = (SAMPLES_PER_COLUMN * columns).div_ceil(n).max(8);
    let flat: Vec<Expr> = full.iter().flatten().copied().collect();
    let evaluator = Evaluator::new(graph, &flat);
    let mut rng = ChaCha8Rng::seed_from_u64(SAMPLE_SEED);
    let mut stacked = faer::Mat::zeros(samples * n, columns);
    for s in 0..samples {
        let values = evaluator
            .eval(&random_state(&mut rng, n))
            .expect("every signal of the regressor is bound");
        for i in 0..n {
            for c in 0..columns {
                stacked[(s * n + i, c)] = values[i * columns + c];
            }
        }
    }
    stacked
}

/// Derives the rigid link dynamics of `description`.
pub fn derive(description: &RobotModel) -> Result<Dynamics, DeriveError> {
    // Per-link inertials can be restated about any point; lumped values are fixed to
    // the description's frames.
    let (slid, slides) = match description.inertial_data {
        InertialData::PerLink => frames::slide(description),
        InertialData::Lumped(_) => (description.clone(), frames::Slides::none(description)),
    };
    let model = &slid;
    let n = model.dof();
    let mut g = Graph::new();
    let coupling = Coupling::of(model, &mut g);

    // The full regressor of τ = M a + C v + g, ∂τ/∂π for the standard parameters π of
    // every link. Signals per joint (the recursions' inputs) from those per coordinate.
    let symbols = |g: &mut Graph, family: Family, order: u8| -> Vec<Expr> {
        let per_coordinate: Vec<Expr> = (0..n).map(|j| g.signal(family, order, j as u16)).collect();
        coupling.signals(g, &per_coordinate)
    };
    let qd = symbols(&mut g, Family::Q, 1);
    let v = symbols(&mut g, Family::V, 0);
    let a = symbols(&mut g, Family::A, 0);
    let general = newton_euler::Motion {
        velocity: Some(qd.clone()),
        reference_velocity: Some(v.clone()),
        acceleration: Some(a.clone()),
        gravity: true,
    };
    let zero = g.constant(0.0);
    let inertial_columns = 10 * model.joints.len();
    let by_axes = full_regressor_by_axes(&mut g, model, &coupling, &general);
    let by_transport = full_regressor_by_transport(&mut g, model, &coupling, &general);
    let full = &by_axes;

    // Base parameters of the inertial part.
    let stacked = stacked_samples(&g, full, n);
    let names = full_parameter_names(model);
    let inertial_base = match &model.inertial_data {
        InertialData::PerLink => {
            identify::base_parameters(&stacked, &names[..inertial_columns], &column_preference(model))
        }
        InertialData::Lumped(lumped) => {
            let lumped_names: Vec<String> = lumped.iter().map(|p| p.name.clone()).collect();
            let definitions: Vec<Vec<(usize, f64)>> = lumped
                .iter()
                .map(|p| p.combination.iter().map(|&(s, k)| (s.column(), k)).collect())
                .collect();
            identify::named_base_parameters(
                &stacked,
                &lumped_names,
                &definitions,
                &names[..inertial_columns],
            )
            .map_err(|source| DeriveError::NamedParameters {
                robot: model.name.clone(),
                source,
            })?
        }
    };
    let mut base = with_friction(inertial_base, model, inertial_columns);
    let nominal = match &model.inertial_data {
        // β defined in the slid frames' parameters, restated in the description's,
        // and its nominal values from the description's.
        InertialData::PerLink => {
            for definition in &mut base.definitions {
                *definition = slides.description_parameters(model, definition);
            }
            let full_nominal: Vec<f64> =
                description.standard_parameters().into_iter().chain(description.viscous_friction()).collect();
            base.values(&full_nominal)
        }
        // Named parameters keep their identified values exactly.
        InertialData::Lumped(lumped) => lumped
            .iter()
            .map(|p| p.value)
            .chain(model.viscous_friction())
            .collect(),
    };

    // The base regressor from whichever full regressor emits fewer operations.
    let regressor = {
        let axes = base_regressor(&mut g, &base, &by_axes);
        let transport = base_regressor(&mut g, &base, &by_transport);
        let cost = |g: &Graph, m: &[Vec<Expr>]| g.schedule(&m.concat()).operation_count().total();
        if cost(&g, &transport) < cost(&g, &axes) { transport } else { axes }
    };
    let p = base.len();
    let inertial_count = p - n;

    // M, C, g, τ, C q̇ by the recursions on the standard parameters π = G β that
    // realize β (Y_full G = Y_base), so that every intermediate stays a shared node.
    let beta: Vec<Expr> = (0..p).map(|b| g.param(b as u32)).collect();
    let realization: Vec<Vec<(usize, f64)>> = {
        let mut columns = vec![Vec::new(); inertial_columns];
        for (b, combination) in base.regressor_columns[..inertial_count].iter().enumerate() {
            for &(c, k) in combination {
                columns[c].push((b, k));
            }
        }
        columns
    };
    let realized = |g: &mut Graph, joint: usize, k: usize| {
        let terms: Vec<Expr> = realization[10 * joint + k]
            .iter()
            .map(|&(b, coefficient)| {
                let c = g.constant(coefficient);
                let beta = g.param(b as u32);
                g.mul(c, beta)
            })
            .collect();
        g.sum(terms)
    };
    let qdd = symbols(&mut g, Family::Q, 2);
    let pass = |g: &mut Graph, velocity: Option<&[Expr]>, reference: Option<&[Expr]>, acceleration: Option<&[Expr]>, gravity: bool| {
        let motion = newton_euler::Motion {
            velocity: velocity.map(<[Expr]>::to_vec),
            reference_velocity: reference.map(<[Expr]>::to_vec),
            acceleration: acceleration.map(<[Expr]>::to_vec),
            gravity,
        };
        let per_joint = newton_euler::torques(g, model, &motion, &realized);
        coupling.forces(g, &per_joint)
    };
    // M by composite rigid bodies; small enough for the polynomial normal form.
    let mass = composite::mass_matrix(&mut g, model, &realized);
    let mass = coupling.matrix(&mut g, &mass);
    let mass = simplify_matrix(&mut g, &mass);
    // C's columns ∂(C v)/∂v_j.
    let coriolis_times_v = pass(&mut g, Some(&qd), Some(&v), None, false);
    let coriolis_columns: Vec<Vec<Expr>> =
        (0..n).map(|j| g.diff_many(&coriolis_times_v, Var::signal(Family::V, 0, j as u16))).collect();
    let coriolis = transpose(&coriolis_columns);
    let inverse_dynamics = pass(&mut g, Some(&qd), Some(&qd), Some(&qdd), true);
    let coriolis_torque = pass(&mut g, Some(&qd), Some(&qd), None, false);
    let gravity = pass(&mut g, None, None, None, true);
    let gravity = g.simplify_many(&gravity);
    let friction: Vec<Expr> = (0..n)
        .map(|i| {
            let qd = g.qd(i as u16);
            g.mul(beta[inertial_count + i], qd)
        })
        .collect();

    // Φ: each row keeps the base parameters that appear in it (v = q̇).
    let v_is_qd: FxHashMap<Var, Expr> = (0..n)
        .map(|j| (Var::signal(Family::V, 0, j as u16), g.qd(j as u16)))
        .collect();
    let appears = |i: usize, b: usize| g.as_const(regressor[i][b]) != Some(0.0);
    let scaled_layout = match &model.scaled_regressor_rows {
        None => (0..n)
            .flat_map(|i| (0..p).filter(move |&b| appears(i, b)).map(move |b| (b, i)))
            .collect(),
        Some(rows) => described_layout(model, &base, rows, appears)?,
    };
    let scaled: Vec<Vec<Expr>> = (0..n)
        .map(|i| {
            scaled_layout
                .iter()
                .map(|&(b, row)| if row == i { g.substitute(regressor[i][b], &v_is_qd) } else { zero })
                .collect()
        })
        .collect();

    Ok(Dynamics {
        graph: g,
        dof: n,
        base,
        nominal,
        regressor,
        mass,
        coriolis,
        gravity,
        inverse_dynamics,
        coriolis_torque,
        friction,
        scaled_layout,
        scaled,
    })
}

/// The order in which identification prefers full columns as base columns: links by
/// depth in the tree (a base column of a shallow link is transported over fewer
/// joints), and within a link the rotational inertia first, then the first moment,
/// then the mass (a pure moment is the cheapest to transport).
fn column_preference(model: &RobotModel) -> Vec<usize> {
    let mut depth = vec![0usize; model.joints.len()];
    for (i, joint) in model.joints.iter().enumerate() {
        depth[i] = joint.parent.map_or(0, |p| depth[p] + 1);
    }
    let kind = |k: usize| match k {
        0 => 2,
        1..=3 => 1,
        _ => 0,
    };
    let mut columns: Vec<usize> = (0..10 * model.joints.len()).collect();
    columns.sort_by_key(|&c| (depth[c / 10], c / 10, kind(c % 10), c % 10));
    columns
}

/// Every entry of a matrix simplified together (polynomial normal form, never worse).
fn simplify_matrix(g: &mut Graph, m: &[Vec<Expr>]) -> Vec<Vec<Expr>> {
    let columns = m.first().map_or(0, Vec::len);
    let flat: Vec<Expr> = m.iter().flatten().copied().collect();
    let simplified = g.simplify_many(&flat);
    if columns == 0 {
        return m.to_vec();
    }
    simplified.chunks(columns).map(<[Expr]>::to_vec).collect()
}

/// Φ's columns as the description orders them: row i lists base parameters by name,
/// and must list exactly those that appear in row i of the regressor.
fn described_layout(
    model: &RobotModel,
    base: &BaseParameters,
    rows: &[Vec<String>],
    appears: impl Fn(usize, usize) -> bool,
) -> Result<Vec<(usize, usize)>, DeriveError> {
    let fail = |reason: String| DeriveError::Layout { robot: model.name.clone(), reason };
    if rows.len() != model.dof() {
        return Err(fail(format!("{} rows given for {} joints", rows.len(), model.dof())));
    }
    let mut layout = Vec::new();
    for (i, row) in rows.iter().enumerate() {
        let mut listed = Vec::new();
        for name in row {
            let b = base.names.iter().position(|n| n == name).ok_or_else(|| {
                fail(format!("row {i}: {name:?} is not a base parameter (they are {:?})", base.names))
            })?;
            if !appears(i, b) || listed.contains(&b) {
                return Err(fail(format!("row {i}: {name:?} is listed twice or does not appear in that row")));
            }
            listed.push(b);
            layout.push((b, i));
        }
        if let Some(b) = (0..base.len()).find(|&b| appears(i, b) && !listed.contains(&b)) {
            return Err(fail(format!("row {i}: base parameter {:?} appears in the row but is not listed", base.names[b])));
        }
    }
    Ok(layout)
}

/// The full regressor (coordinates × 10 links) along the joints' spatial axes
/// ([`newton_euler::regressor`]): one dot product per column and joint.
fn full_regressor_by_axes(g: &mut Graph, model: &RobotModel, coupling: &Coupling, motion: &newton_euler::Motion) -> Vec<Vec<Expr>> {
    let per_joint = newton_euler::regressor(g, model, motion);
    let columns: Vec<Vec<Expr>> = (0..10 * model.joints.len())
        .map(|c| {
            let joint_column: Vec<Expr> = per_joint.iter().map(|row| row[c]).collect();
            coupling.forces(g, &joint_column)
        })
        .collect();
    transpose(&columns)
}

/// The full regressor as the derivatives of the recursion [`newton_euler::torques`]
/// with symbolic standard parameters: each body-regressor column carried to the root
/// level by level. Cheaper than the spatial axes where the frames' offsets vanish
/// and few columns share a link (the iiwa's coincident frames).
fn full_regressor_by_transport(g: &mut Graph, model: &RobotModel, coupling: &Coupling, motion: &newton_euler::Motion) -> Vec<Vec<Expr>> {
    let joint_torque = newton_euler::torques(g, model, motion, newton_euler::standard_parameter);
    let torque = coupling.forces(g, &joint_torque);
    let columns: Vec<Vec<Expr>> = (0..10 * model.joints.len()).map(|c| g.diff_many(&torque, Var::Param(c as u32))).collect();
    transpose(&columns)
}

/// The rows of a matrix given by its columns.
fn transpose(columns: &[Vec<Expr>]) -> Vec<Vec<Expr>> {
    let rows = columns.first().map_or(0, Vec::len);
    (0..rows).map(|i| columns.iter().map(|c| c[i]).collect()).collect()
}

/// The base regressor, coordinates × P: the inertial base columns as combinations of
/// the full ones, then one viscous-friction column per coordinate (v on the diagonal).
fn base_regressor(g: &mut Graph, base: &BaseParameters, full: &[Vec<Expr>]) -> Vec<Vec<Expr>> {
    let n = full.len();
    let inertial_count = base.len() - n;
    let zero = g.constant(0.0);
    (0..n)
        .map(|i| {
            let mut row: Vec<Expr> = base.regressor_columns[..inertial_count]
                .iter()
                .map(|combination| {
                    let terms: Vec<Expr> = combination
                        .iter()
                        .map(|&(c, k)| {
                            let k = g.constant(k);
                            g.mul(k, full[i][c])
                        })
                        .collect();
                    g.sum(terms)
                })
                .collect();
            for j in 0..n {
                row.push(if i == j { g.signal(Family::V, 0, j as u16) } else { zero });
            }
            row
        })
        .collect()
}

/// Appends one viscous-friction base parameter per joint (full columns 10n + i).
fn with_friction(mut base: BaseParameters, model: &RobotModel, inertial_columns: usize) -> BaseParameters {
    for (i, name) in friction_names(model).enumerate() {
        base.names.push(name);
        base.definitions.push(vec![(inertial_columns + i, 1.0)]);
        base.regressor_columns.push(vec![(inertial_columns + i, 1.0)]);
    }
    base
}

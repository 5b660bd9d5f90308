//! Analytic configuration derivatives of the mass matrix and the Christoffel-symbol
//! Coriolis matrix built from them (docs/equations.md §1, Property 3: `Ṁ − 2C` skew-symmetric).
//!
//! Everything here is in base (world) coordinates, where the derivatives take a simple
//! form. With `S_i` the world motion subspace of joint `i` and `Iᶜ_i` the world
//! composite inertia of the subtree rooted at link `i`,
//!
//! * `M_ij = S_iᵀ Iᶜ_i S_j` when `j ⪯ i` (`j` is `i` or an ancestor), 0 off-branch;
//! * moving `q_k` moves every body of `k`'s subtree with spatial velocity `S_k`, so a
//!   motion vector `S_b` fixed in such a body changes as `∂S_b/∂q_k = S_k × S_b`
//!   (when `k ⪯ b`, else 0), and a body inertia as `∂I_b/∂q_k = S_k×* I_b − I_b S_k×`
//!   (the rate of change of a body-fixed inertia moving with velocity `v = S_k`,
//!   Featherstone ch. 2);
//! * hence `∂Iᶜ_i/∂q_k` is that expression applied to `Iᶜ_i` when `k ⪯ i` (the whole
//!   subtree of `i` moves), to `Iᶜ_k` when `i ≺ k` (only `k`'s subtree moves), else 0.
//!
//! `∂M_ij/∂q_k` is then the product rule on `S_iᵀ Iᶜ_i S_j`.

use fjr_description::RobotModel;
use nalgebra::{DMatrix, DVector};

use crate::coupling::Coupling;
use crate::kinematics::{check_len, is_ancestor_or_self, motion_subspace, world_poses};
use crate::spatial::{crf, crm, motion_transform, spatial_inertia, Inertia, Motion};

/// World-frame joint axes and composite inertias at one configuration.
struct WorldTerms {
    /// `S_i` in base coordinates.
    axes: Vec<Motion>,
    /// `Iᶜ_i`: the inertia of link `i` and all its descendants, in base coordinates.
    composite: Vec<Inertia>,
}

impl WorldTerms {
    fn new(model: &RobotModel, q: &[f64]) -> Self {
        let poses = world_poses(model, q);
        let axes = model
            .joints
            .iter()
            .zip(&poses)
            .map(|(joint, pose)| motion_transform(pose) * motion_subspace(joint))
            .collect();
        // I_world = ⁰X_i^* I ⁱX_0 = (ⁱX_0)ᵀ I ⁱX_0.
        let mut composite: Vec<Inertia> = model
            .joints
            .iter()
            .zip(&poses)
            .map(|(joint, pose)| {
                let x = motion_transform(&pose.inverse());
                x.transpose() * spatial_inertia(&joint.link_parameters) * x
            })
            .collect();
        for (i, joint) in model.joints.iter().enumerate().rev() {
            if let Some(p) = joint.parent {
                let child = composite[i];
                composite[p] += child;
            }
        }
        WorldTerms { axes, composite }
    }

    /// `∂S_b/∂q_k`.
    fn axis_partial(&self, model: &RobotModel, k: usize, b: usize) -> Motion {
        if is_ancestor_or_self(model, k, b) {
            crm(&self.axes[k]) * self.axes[b]
        } else {
            Motion::zeros()
        }
    }

    /// `∂Iᶜ_i/∂q_k`.
    fn composite_partial(&self, model: &RobotModel, k: usize, i: usize) -> Inertia {
        let moving = if is_ancestor_or_self(model, k, i) {
            &self.composite[i]
        } else if is_ancestor_or_self(model, i, k) {
            &self.composite[k]
        } else {
            return Inertia::zeros();
        };
        let s = &self.axes[k];
        crf(s) * moving - moving * crm(s)
    }
}

/// The analytic partial derivatives `∂M/∂q_k`, one `n × n` matrix per coordinate `k`;
/// with joints that follow others, `Σ_i J_ik Jᵀ (∂M_x/∂x_i) J` of the joints'.
///
/// Panics if `q` does not have one entry per coordinate.
pub fn mass_matrix_partials(model: &RobotModel, q: &[f64]) -> Vec<DMatrix<f64>> {
    check_len(model, "q", q);
    let coupling = Coupling::of(model);
    let joints = joint_partials(model, &coupling.positions(q));
    (0..model.dof())
        .map(|k| {
            let moved = joints.iter().enumerate().fold(
                DMatrix::zeros(joints.len(), joints.len()),
                |acc, (i, dm)| acc + dm * coupling.jacobian[(i, k)],
            );
            coupling.matrix(&moved)
        })
        .collect()
}

/// `∂M/∂x_k` at joint positions `q`, one joints × joints matrix per joint.
fn joint_partials(model: &RobotModel, q: &[f64]) -> Vec<DMatrix<f64>> {
    let n = model.joints.len();
    let w = WorldTerms::new(model, q);
    (0..n)
        .map(|k| {
            let mut dm = DMatrix::zeros(n, n);
            for i in 0..n {
                let ic = &w.composite[i];
                let mut j = Some(i);
                while let Some(jj) = j {
                    let value = w.axis_partial(model, k, i).dot(&(ic * w.axes[jj]))
                        + w.axes[i].dot(&(w.composite_partial(model, k, i) * w.axes[jj]))
                        + w.axes[i].dot(&(ic * w.axis_partial(model, k, jj)));
                    dm[(i, jj)] = value;
                    dm[(jj, i)] = value;
                    j = model.joints[jj].parent;
                }
            }
            dm
        })
        .collect()
}

/// The Christoffel symbols of the first kind,
/// `Γ_ijk = ½(∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i)`, from the analytic partials.
/// Element `i` of the result is the symmetric `n × n` matrix `(j, k) ↦ Γ_ijk`.
///
/// Panics if `q` does not have one entry per joint.
pub fn christoffel_symbols(model: &RobotModel, q: &[f64]) -> Vec<DMatrix<f64>> {
    let dm = mass_matrix_partials(model, q);
    let n = model.dof();
    (0..n)
        .map(|i| {
            DMatrix::from_fn(n, n, |j, k| {
                0.5 * (dm[k][(i, j)] + dm[j][(i, k)] - dm[i][(j, k)])
            })
        })
        .collect()
}

/// The Coriolis/centrifugal matrix `C_ij = Σ_k Γ_ijk q̇_k` (Christoffel form), so that
/// `C q̇` is the velocity part of the inverse dynamics and `Ṁ = C + Cᵀ`.
///
/// Panics if `q` or `qd` does not have one entry per joint.
pub fn coriolis_matrix(model: &RobotModel, q: &[f64], qd: &[f64]) -> DMatrix<f64> {
    check_len(model, "qd", qd);
    let qd = DVector::from_column_slice(qd);
    let n = model.dof();
    let mut c = DMatrix::zeros(n, n);
    // Row i is (Γ_i q̇)ᵀ, Γ_i being symmetric in (j, k).
    for (i, gamma_i) in christoffel_symbols(model, q).iter().enumerate() {
        c.set_row(i, &(gamma_i * &qd).transpose());
    }
    c
}

/// The time derivative of the mass matrix along a motion, `Ṁ = Σ_k ∂M/∂q_k q̇_k`.
///
/// Panics if `q` or `qd` does not have one entry per joint.
pub fn mass_matrix_derivative(model: &RobotModel, q: &[f64], qd: &[f64]) -> DMatrix<f64> {
    check_len(model, "qd", qd);
    let n = model.dof();
    mass_matrix_partials(model, q)
        .iter()
        .zip(qd)
        .fold(DMatrix::zeros(n, n), |acc, (dm, &qdk)| acc + dm * qdk)
}

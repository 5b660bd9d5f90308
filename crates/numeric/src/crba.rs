//! The joint-space mass matrix by the composite-rigid-body algorithm
//! (Featherstone Table 6.2), in link coordinates.

use fjr_description::RobotModel;
use nalgebra::DMatrix;

use crate::coupling::Coupling;
use crate::kinematics::{check_len, motion_subspace, parent_transforms};
use crate::spatial::{spatial_inertia, Inertia};

/// The mass matrix `M(q)` (symmetric positive definite for links with mass), by the
/// composite-rigid-body algorithm (Table 6.2): composite inertias `Iᶜ_i` accumulated
/// tip to root, then `M_ij = S_jᵀ ʲX_i^* Iᶜ_i S_i` for every ancestor `j` of `i`.
///
/// With joints that follow others, the joints' matrix carried to the coordinates
/// (`Jᵀ M J`, see `coupling.rs`).
///
/// Panics if `q` does not have one entry per coordinate.
pub fn mass_matrix(model: &RobotModel, q: &[f64]) -> DMatrix<f64> {
    check_len(model, "q", q);
    let coupling = Coupling::of(model);
    coupling.matrix(&joint_mass_matrix(model, &coupling.positions(q)))
}

/// The CRBA at joint positions: joints × joints.
fn joint_mass_matrix(model: &RobotModel, q: &[f64]) -> DMatrix<f64> {
    let n = model.joints.len();
    let transforms = parent_transforms(model, q);
    let mut composite: Vec<Inertia> = model
        .joints
        .iter()
        .map(|j| spatial_inertia(&j.link_parameters))
        .collect();
    let mut m = DMatrix::zeros(n, n);
    for (i, joint) in model.joints.iter().enumerate().rev() {
        if let Some(p) = joint.parent {
            let x = &transforms[i];
            let moved = x.transpose() * composite[i] * x;
            composite[p] += moved;
        }
        // F is the force that joint i's unit motion needs, carried towards the root.
        let mut force = composite[i] * motion_subspace(joint);
        m[(i, i)] = motion_subspace(joint).dot(&force);
        let mut j = i;
        while let Some(p) = model.joints[j].parent {
            force = transforms[j].transpose() * force;
            j = p;
            m[(i, j)] = motion_subspace(&model.joints[j]).dot(&force);
            m[(j, i)] = m[(i, j)];
        }
    }
    m
}

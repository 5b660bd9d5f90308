//! Inverse dynamics by the recursive Newton–Euler algorithm (Featherstone Table 5.1),
//! with gravity applied as a fictitious base acceleration `a_0 = −a_g` (§5.3).

use fjr_description::RobotModel;
use nalgebra::DVector;

use crate::coupling::Coupling;
use crate::kinematics::{check_len, motion_subspace, parent_transforms};
use crate::spatial::{crf, crm, spatial_inertia, Force, Motion, Transform};

/// Link velocities and accelerations of the RNEA forward pass, each in its own joint
/// frame, with the transforms `ⁱX_λ(i)` that produced them.
pub(crate) struct ForwardPass {
    /// `ⁱX_λ(i)` for every joint.
    pub transforms: Vec<Transform>,
    /// Spatial velocity `v_i` of every link.
    pub velocities: Vec<Motion>,
    /// Spatial acceleration `a_i` of every link, including the gravity offset.
    pub accelerations: Vec<Motion>,
}

/// The spatial acceleration given to the base so that gravity acts on every link:
/// `a_0 = [0; −g]` in base coordinates.
fn base_acceleration(model: &RobotModel) -> Motion {
    let [gx, gy, gz] = model.gravity;
    Motion::new(0.0, 0.0, 0.0, -gx, -gy, -gz)
}

/// The forward pass of Table 5.1 at joint positions, rates and accelerations:
/// `v_i = ⁱX_λ v_λ + S_i q̇_i`, `a_i = ⁱX_λ a_λ + S_i q̈_i + v_i × S_i q̇_i` (`S_i` is
/// constant in the joint frame, so there is no `c_J` term).
pub(crate) fn forward_pass(model: &RobotModel, q: &[f64], qd: &[f64], qdd: &[f64]) -> ForwardPass {
    let transforms = parent_transforms(model, q);
    let mut velocities: Vec<Motion> = Vec::with_capacity(model.joints.len());
    let mut accelerations: Vec<Motion> = Vec::with_capacity(model.joints.len());
    for (i, joint) in model.joints.iter().enumerate() {
        let (v_parent, a_parent) = match joint.parent {
            Some(p) => (velocities[p], accelerations[p]),
            None => (Motion::zeros(), base_acceleration(model)),
        };
        let s = motion_subspace(joint);
        let v = transforms[i] * v_parent + s * qd[i];
        let a = transforms[i] * a_parent + s * qdd[i] + crm(&v) * s * qd[i];
        velocities.push(v);
        accelerations.push(a);
    }
    ForwardPass {
        transforms,
        velocities,
        accelerations,
    }
}

/// Joint forces `τ = M(q) q̈ + C(q, q̇) q̇ + g(q)` of the rigid links (no friction), by
/// the recursive Newton–Euler algorithm (Table 5.1) on the joints, carried to the
/// coordinates (`Jᵀ τ`, see `coupling.rs`).
///
/// Panics if `q`, `qd` or `qdd` does not have one entry per coordinate.
pub fn inverse_dynamics(model: &RobotModel, q: &[f64], qd: &[f64], qdd: &[f64]) -> DVector<f64> {
    check_len(model, "q", q);
    check_len(model, "qd", qd);
    check_len(model, "qdd", qdd);
    let coupling = Coupling::of(model);
    let tau = joint_forces(
        model,
        &coupling.positions(q),
        &coupling.rates(qd),
        &coupling.rates(qdd),
    );
    coupling.forces(&tau)
}

/// RNEA at joint positions, rates and accelerations: one force per joint.
fn joint_forces(model: &RobotModel, q: &[f64], qd: &[f64], qdd: &[f64]) -> DVector<f64> {
    let pass = forward_pass(model, q, qd, qdd);
    // Link wrenches f_i = I_i a_i + v_i ×* I_i v_i, then the backward pass.
    let mut forces: Vec<Force> = model
        .joints
        .iter()
        .zip(pass.velocities.iter().zip(&pass.accelerations))
        .map(|(joint, (v, a))| {
            let inertia = spatial_inertia(&joint.link_parameters);
            inertia * a + crf(v) * inertia * v
        })
        .collect();
    let mut tau = DVector::zeros(model.joints.len());
    for (i, joint) in model.joints.iter().enumerate().rev() {
        tau[i] = motion_subspace(joint).dot(&forces[i]);
        if let Some(p) = joint.parent {
            let to_parent = pass.transforms[i].transpose() * forces[i];
            forces[p] += to_parent;
        }
    }
    tau
}

/// The gravity torque `g(q)`: inverse dynamics at rest, `RNEA(q, 0, 0)`.
///
/// Panics if `q` does not have one entry per coordinate.
pub fn gravity_torque(model: &RobotModel, q: &[f64]) -> DVector<f64> {
    let zeros = vec![0.0; q.len()];
    inverse_dynamics(model, q, &zeros, &zeros)
}

//! Joint geometry shared by every algorithm of the crate: the pose of each joint frame
//! in its parent's frame at a configuration q, the joint motion subspaces, world poses
//! and tree relations (Featherstone ch. 4: `X_J`, `X_T`, `S_i`, `λ(i)`).

use fjr_description::{Joint, JointKind, Pose, RobotModel};
use nalgebra::{IsometryMatrix3, Matrix3, Rotation3, Translation3, Unit, Vector3};

use crate::spatial::{motion_transform, Motion, Transform};

/// Asserts the documented precondition of every public function: one entry per
/// coordinate (joint that follows no other).
pub(crate) fn check_len(model: &RobotModel, name: &str, values: &[f64]) {
    assert_eq!(
        values.len(),
        model.dof(),
        "`{name}` must have one entry per joint: the model `{}` has {} joints",
        model.name,
        model.dof()
    );
}

/// A description pose as an isometry (`p_parent = R p_child + t`).
fn isometry(pose: &Pose) -> IsometryMatrix3<f64> {
    let r = Matrix3::from_fn(|row, col| pose.rotation[row][col]);
    IsometryMatrix3::from_parts(
        Translation3::from(Vector3::from(pose.translation)),
        Rotation3::from_matrix_unchecked(r),
    )
}

/// The joint axis, normalized (the model promises a unit axis; this makes the rotation
/// and the motion subspace agree even if it is slightly off).
fn unit_axis(joint: &Joint) -> Unit<Vector3<f64>> {
    Unit::new_normalize(Vector3::from(joint.axis))
}

/// Pose of joint `joint`'s frame in its parent's frame at joint position `q`: the fixed
/// `origin` (Featherstone's tree transform `X_T`) followed by the joint motion (`X_J`).
pub(crate) fn joint_pose(joint: &Joint, q: f64) -> IsometryMatrix3<f64> {
    let axis = unit_axis(joint);
    let motion = match joint.kind {
        JointKind::Revolute => IsometryMatrix3::from_parts(
            Translation3::identity(),
            Rotation3::from_axis_angle(&axis, q),
        ),
        JointKind::Prismatic => IsometryMatrix3::from_parts(
            Translation3::from(axis.into_inner() * q),
            Rotation3::identity(),
        ),
    };
    isometry(&joint.origin) * motion
}

/// The motion subspace `S_i` of a joint in its own frame (Table 4.1, joint models): `[a; 0]` for a
/// revolute joint, `[0; a]` for a prismatic one. It is constant in the joint frame
/// because the axis passes through the frame origin and the motion leaves it fixed.
pub(crate) fn motion_subspace(joint: &Joint) -> Motion {
    let a = unit_axis(joint);
    match joint.kind {
        JointKind::Revolute => Motion::new(a.x, a.y, a.z, 0.0, 0.0, 0.0),
        JointKind::Prismatic => Motion::new(0.0, 0.0, 0.0, a.x, a.y, a.z),
    }
}

/// The link-to-parent transforms `ⁱX_λ(i)` (motion vectors from the parent joint's
/// frame, or the base, into joint `i`'s frame) at joint positions `q`.
pub(crate) fn parent_transforms(model: &RobotModel, q: &[f64]) -> Vec<Transform> {
    model
        .joints
        .iter()
        .zip(q)
        .map(|(joint, &qi)| motion_transform(&joint_pose(joint, qi).inverse()))
        .collect()
}

/// Pose of every joint frame in the base frame at joint positions `q`.
pub(crate) fn world_poses(model: &RobotModel, q: &[f64]) -> Vec<IsometryMatrix3<f64>> {
    let mut poses: Vec<IsometryMatrix3<f64>> = Vec::with_capacity(model.joints.len());
    for (joint, &qi) in model.joints.iter().zip(q) {
        let local = joint_pose(joint, qi);
        let pose = match joint.parent {
            Some(p) => poses[p] * local,
            None => local,
        };
        poses.push(pose);
    }
    poses
}

/// Whether joint `k` is joint `i` or one of its ancestors (`k ⪯ i`), i.e. whether
/// moving `q_k` moves link `i`.
pub(crate) fn is_ancestor_or_self(model: &RobotModel, k: usize, i: usize) -> bool {
    let mut j = Some(i);
    while let Some(idx) = j {
        if idx == k {
            return true;
        }
        j = model.joints[idx].parent;
    }
    false
}

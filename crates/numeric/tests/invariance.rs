//! Frame invariance: the joint-space dynamics must not change when the same robot is
//! described in other frames — the whole robot and gravity rotated together, or one
//! joint frame rotated about its origin (axis, link parameters and children's origins
//! re-expressed accordingly). This checks that rotations, axes and inertias are read
//! with one consistent convention.

mod common;

use common::close;
use fjr_description::{Pose, RobotModel};
use fjr_numeric::testing::{model_and_state, rotation};
use fjr_numeric::{coriolis_matrix, inverse_dynamics, mass_matrix};
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;
use proptest::sample::Index;

fn matrix(r: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| r[i][j])
}

fn rows(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    [0, 1, 2].map(|r| [0, 1, 2].map(|c| m[(r, c)]))
}

/// `Q · pose` (a pose seen from a frame rotated by `Qᵀ`).
fn rotate_pose(q: &Matrix3<f64>, pose: &Pose) -> Pose {
    Pose {
        rotation: rows(&(q * matrix(&pose.rotation))),
        translation: (q * Vector3::from(pose.translation)).into(),
    }
}

/// The same robot with joint `i`'s frame replaced by `F_i Q`.
fn reexpress_joint(model: &RobotModel, i: usize, q: &Matrix3<f64>) -> RobotModel {
    let mut out = model.clone();
    let qt = q.transpose();
    let joint = &mut out.joints[i];
    joint.origin.rotation = rows(&(matrix(&joint.origin.rotation) * q));
    joint.axis = (qt * Vector3::from(joint.axis)).into();
    let p = joint.link_parameters;
    let h = qt * Vector3::new(p[1], p[2], p[3]);
    let i_o = qt * Matrix3::new(p[4], p[5], p[6], p[5], p[7], p[8], p[6], p[8], p[9]) * q;
    joint.link_parameters = [
        p[0],
        h.x,
        h.y,
        h.z,
        i_o[(0, 0)],
        i_o[(0, 1)],
        i_o[(0, 2)],
        i_o[(1, 1)],
        i_o[(1, 2)],
        i_o[(2, 2)],
    ];
    for child in out.joints.iter_mut().filter(|j| j.parent == Some(i)) {
        child.origin = rotate_pose(&qt, &child.origin);
    }
    out
}

/// The same robot and gravity rotated by `Q` in the base frame.
fn rotate_base(model: &RobotModel, q: &Matrix3<f64>) -> RobotModel {
    let mut out = model.clone();
    out.gravity = (q * Vector3::from(model.gravity)).into();
    for joint in out.joints.iter_mut().filter(|j| j.parent.is_none()) {
        joint.origin = rotate_pose(q, &joint.origin);
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Rotating the base frame (robot and gravity together) leaves τ, M and C unchanged.
    #[test]
    fn base_rotation_changes_nothing((model, s) in model_and_state(), r in rotation()) {
        let rotated = rotate_base(&model, &matrix(&r));
        compare(&model, &rotated, &s)?;
    }

    /// Rotating one joint frame about its origin leaves τ, M and C unchanged.
    #[test]
    fn joint_frame_choice_changes_nothing((model, s) in model_and_state(), r in rotation(), pick in any::<Index>()) {
        let i = pick.index(model.dof());
        let reexpressed = reexpress_joint(&model, i, &matrix(&r));
        compare(&model, &reexpressed, &s)?;
    }
}

fn compare(
    a: &RobotModel,
    b: &RobotModel,
    s: &fjr_numeric::testing::State,
) -> Result<(), TestCaseError> {
    let tau = inverse_dynamics(a, &s.q, &s.qd, &s.qdd);
    let m = mass_matrix(a, &s.q);
    let scale = tau.norm().max(m.norm());
    close(
        "τ",
        inverse_dynamics(b, &s.q, &s.qd, &s.qdd).as_slice(),
        tau.as_slice(),
        1e-10,
        scale,
    )?;
    close(
        "M",
        mass_matrix(b, &s.q).as_slice(),
        m.as_slice(),
        1e-10,
        scale,
    )?;
    let c = coriolis_matrix(a, &s.q, &s.qd);
    close(
        "C",
        coriolis_matrix(b, &s.q, &s.qd).as_slice(),
        c.as_slice(),
        1e-10,
        scale,
    )?;
    Ok(())
}

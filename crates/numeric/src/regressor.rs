//! The standard-parameter regressor `Y(q, q̇, q̈)` with `τ = Y π`, `π` the ten standard
//! parameters of every link (`RobotModel::standard_parameters`).
//!
//! Built from the classical body regressor of Atkeson, An and Hollerbach (1986): the
//! Newton–Euler wrench of one link about its frame origin is linear in its ten
//! parameters, `f_i = A(v_i, a_i) π_i`; joint `j` feels the wrenches of every link in
//! its subtree, so `Y[j, block i] = S_jᵀ ʲX_i^* A(v_i, a_i)` for `j ⪯ i`.

use fjr_description::RobotModel;
use nalgebra::{DMatrix, Matrix3, SMatrix, Vector3};

use crate::coupling::Coupling;
use crate::kinematics::{check_len, motion_subspace};
use crate::rnea::forward_pass;
use crate::spatial::{angular, linear, skew, Motion};

/// `L(ω)` such that `I_o ω = L(ω) [Ixx, Ixy, Ixz, Iyy, Iyz, Izz]ᵀ`.
fn inertia_map(w: &Vector3<f64>) -> SMatrix<f64, 3, 6> {
    SMatrix::<f64, 3, 6>::from_row_slice(&[
        w.x, w.y, w.z, 0.0, 0.0, 0.0, //
        0.0, w.x, 0.0, w.y, w.z, 0.0, //
        0.0, 0.0, w.x, 0.0, w.y, w.z, //
    ])
}

/// The body regressor `A(v, a)` (6 × 10): the wrench `[n_O; f]` about the link frame's
/// origin is `A π_link` for a link with spatial velocity `v = [ω; v_O]` and spatial
/// acceleration `a = [ω̇; a_O]`. With the classical acceleration of the origin
/// `α = a_O + ω × v_O`, the Newton–Euler equations about the origin read
///
/// * `f = m α + (ω̇× + ω×ω×) h`,
/// * `n = I_o ω̇ + ω × I_o ω + h × α = −α× h + (L(ω̇) + ω× L(ω)) I`.
fn body_regressor(v: &Motion, a: &Motion) -> SMatrix<f64, 6, 10> {
    let w = angular(v);
    let wd = angular(a);
    let alpha = linear(a) + w.cross(&linear(v));
    let mut y = SMatrix::<f64, 6, 10>::zeros();
    // Column m: only the force.
    y.fixed_view_mut::<3, 1>(3, 0).copy_from(&alpha);
    // Columns h = m c.
    y.fixed_view_mut::<3, 3>(0, 1).copy_from(&(-skew(&alpha)));
    let sw: Matrix3<f64> = skew(&w);
    y.fixed_view_mut::<3, 3>(3, 1)
        .copy_from(&(skew(&wd) + sw * sw));
    // Columns of the inertia about the origin: only the moment.
    y.fixed_view_mut::<3, 6>(0, 4)
        .copy_from(&(inertia_map(&wd) + sw * inertia_map(&w)));
    y
}

/// The standard regressor `Y(q, q̇, q̈)` (`n × 10·links`, link `i`'s parameters in
/// columns `10i..10i+10`), so that `Y π = inverse_dynamics(q, q̇, q̈)` (gravity
/// included, no friction); with joints that follow others, `Jᵀ Y` of the joints'.
///
/// Panics if `q`, `qd` or `qdd` does not have one entry per coordinate.
pub fn standard_regressor(model: &RobotModel, q: &[f64], qd: &[f64], qdd: &[f64]) -> DMatrix<f64> {
    check_len(model, "q", q);
    check_len(model, "qd", qd);
    check_len(model, "qdd", qdd);
    let coupling = Coupling::of(model);
    let (x, xd, xdd) = (
        coupling.positions(q),
        coupling.rates(qd),
        coupling.rates(qdd),
    );
    coupling.rows(&joint_regressor(model, &x, &xd, &xdd))
}

/// The regressor at joint positions, rates and accelerations: one row per joint.
fn joint_regressor(model: &RobotModel, q: &[f64], qd: &[f64], qdd: &[f64]) -> DMatrix<f64> {
    let pass = forward_pass(model, q, qd, qdd);
    let n = model.joints.len();
    let mut y = DMatrix::zeros(n, 10 * n);
    for i in 0..n {
        // The link-i wrench map, carried from frame i towards the root.
        let mut wrench = body_regressor(&pass.velocities[i], &pass.accelerations[i]);
        let mut j = Some(i);
        while let Some(jj) = j {
            let row = motion_subspace(&model.joints[jj]).transpose() * wrench;
            y.view_mut((jj, 10 * i), (1, 10)).copy_from(&row);
            wrench = pass.transforms[jj].transpose() * wrench;
            j = model.joints[jj].parent;
        }
    }
    y
}

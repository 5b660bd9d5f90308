//! Energy checks against an independent forward kinematics written here with plain
//! 3×3 rotations (Rodrigues' formula) rather than the crate's Plücker transforms:
//! g(q) = ∂V/∂q and ½ q̇ᵀ M q̇ = T, with V and T summed link by link from the centre of
//! mass and the inertia about it.

mod common;

use common::{close, shifted};
use fjr_description::{JointKind, RobotModel};
use fjr_numeric::testing::model_and_state;
use fjr_numeric::{gravity_torque, mass_matrix};
use nalgebra::{DVector, Matrix3, Vector3};
use proptest::prelude::*;

/// The world pose (rotation, origin) of every joint frame at coordinates `q` (a joint
/// that follows another is at the position its `<mimic>` coupling gives).
fn link_frames(model: &RobotModel, q: &[f64]) -> Vec<(Matrix3<f64>, Vector3<f64>)> {
    let mut frames: Vec<(Matrix3<f64>, Vector3<f64>)> = Vec::new();
    for (joint, &qi) in model.joints.iter().zip(&model.joint_positions(q)) {
        let r_origin = Matrix3::from_fn(|i, j| joint.origin.rotation[i][j]);
        let t_origin = Vector3::from(joint.origin.translation);
        let a = Vector3::from(joint.axis);
        let (r_motion, t_motion) = match joint.kind {
            JointKind::Revolute => {
                let k = a.cross_matrix();
                (
                    Matrix3::identity() + k * qi.sin() + k * k * (1.0 - qi.cos()),
                    Vector3::zeros(),
                )
            }
            JointKind::Prismatic => (Matrix3::identity(), a * qi),
        };
        let (r_local, t_local) = (r_origin * r_motion, t_origin + r_origin * t_motion);
        frames.push(match joint.parent {
            Some(p) => (frames[p].0 * r_local, frames[p].1 + frames[p].0 * t_local),
            None => (r_local, t_local),
        });
    }
    frames
}

/// Mass, centre of mass and inertia about the centre of mass, back from the ten
/// standard parameters.
fn link_inertia(p: &[f64; 10]) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let m = p[0];
    let c = Vector3::new(p[1], p[2], p[3]) / m;
    let i_o = Matrix3::new(p[4], p[5], p[6], p[5], p[7], p[8], p[6], p[8], p[9]);
    (
        m,
        c,
        i_o - (Matrix3::identity() * c.dot(&c) - c * c.transpose()) * m,
    )
}

/// Potential energy V(q) = −Σ m gᵀ p_com.
fn potential_energy(model: &RobotModel, q: &[f64]) -> f64 {
    let g = Vector3::from(model.gravity);
    link_frames(model, q)
        .iter()
        .zip(&model.joints)
        .map(|((r, p), joint)| {
            let (m, c, _) = link_inertia(&joint.link_parameters);
            -m * g.dot(&(p + r * c))
        })
        .sum()
}

/// Kinetic energy T = Σ ½ m |v_com|² + ½ ωᵀ I_c ω (body axes), the link velocities
/// taken by central differences of the poses along q̇ (step 1e-6).
fn kinetic_energy(model: &RobotModel, q: &[f64], qd: &[f64]) -> f64 {
    let h = 1e-6;
    let (ahead, behind) = (
        link_frames(model, &shifted(q, qd, h)),
        link_frames(model, &shifted(q, qd, -h)),
    );
    let now = link_frames(model, q);
    model
        .joints
        .iter()
        .enumerate()
        .map(|(i, joint)| {
            let (m, c, i_c) = link_inertia(&joint.link_parameters);
            let com = |(r, p): &(Matrix3<f64>, Vector3<f64>)| p + r * c;
            let v = (com(&ahead[i]) - com(&behind[i])) / (2.0 * h);
            let r_dot = (ahead[i].0 - behind[i].0) / (2.0 * h);
            let w_hat = now[i].0.transpose() * r_dot; // ω× in body axes
            let w = Vector3::new(w_hat[(2, 1)], w_hat[(0, 2)], w_hat[(1, 0)]);
            0.5 * m * v.dot(&v) + 0.5 * w.dot(&(i_c * w))
        })
        .sum()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The gravity torque is the gradient of the potential energy (central differences).
    #[test]
    fn gravity_is_gradient_of_potential((model, s) in model_and_state()) {
        let h = 1e-6;
        let n = model.dof();
        let gradient: Vec<f64> = (0..n)
            .map(|k| {
                let e = common::unit(n, k);
                (potential_energy(&model, &shifted(&s.q, &e, h)) - potential_energy(&model, &shifted(&s.q, &e, -h))) / (2.0 * h)
            })
            .collect();
        let g = gravity_torque(&model, &s.q);
        let scale = model.standard_parameters().iter().step_by(10).sum::<f64>() * Vector3::from(model.gravity).norm();
        close("g vs ∂V/∂q", g.as_slice(), &gradient, 1e-6, scale)?;
    }

    /// ½ q̇ᵀ M(q) q̇ is the links' kinetic energy.
    #[test]
    fn mass_matrix_gives_kinetic_energy((model, s) in model_and_state()) {
        let qd = DVector::from_column_slice(&s.qd);
        let from_m = 0.5 * qd.dot(&(mass_matrix(&model, &s.q) * &qd));
        let from_links = kinetic_energy(&model, &s.q, &s.qd);
        close("½ q̇ᵀ M q̇ vs T", &[from_m], &[from_links], 1e-6, 1e-9)?;
    }
}

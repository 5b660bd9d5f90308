//! Closed-form checks of the conventions: a planar 2R arm, a pendulum under gravity and a
//! prismatic joint along gravity, with textbook dynamics written out by hand.

mod common;

use common::close;
use fjr_description::{InertialData, Joint, JointKind, LinkInertia, Pose, RobotModel};
use fjr_numeric::testing::{link_inertia, rotation};
use fjr_numeric::*;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use proptest::prelude::*;

const G: f64 = 9.81;

fn joint(
    parent: Option<usize>,
    kind: JointKind,
    origin: Pose,
    axis: [f64; 3],
    link: &LinkInertia,
) -> Joint {
    Joint {
        name: format!("joint{}", parent.map_or(0, |p| p + 1)),
        link: "link".into(),
        parent,
        kind,
        origin,
        axis,
        limits: None,
        viscous_friction: 0.0,
        flexible: None,
        mimic: None,
        link_parameters: link.standard_parameters(),
    }
}

fn robot(joints: Vec<Joint>) -> RobotModel {
    RobotModel {
        name: "closed-form".into(),
        gravity: [0.0, 0.0, -G],
        joints,
        inertial_data: InertialData::PerLink,
        scaled_regressor_rows: None,
        default_configuration: None,
    }
}

fn matrix(r: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| r[i][j])
}

fn translation(t: [f64; 3]) -> Pose {
    Pose {
        rotation: Pose::IDENTITY.rotation,
        translation: t,
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// A planar 2R arm in the horizontal plane (both axes z, gravity −z): M, C, g in the
    /// θ1, θ2, θ3 form, with izz about the joint frames' origins and link 2's centre of
    /// mass on its x axis (my2 = 0).
    #[test]
    fn planar_two_link_arm(
        l1 in 0.1..2.0f64,
        link1 in link_inertia(),
        link2 in link_inertia().prop_map(|mut l| { l.com[1] = 0.0; l }),
        q in prop::array::uniform2(-3.0..3.0f64),
        qd in prop::array::uniform2(-2.0..2.0f64),
        qdd in prop::array::uniform2(-5.0..5.0f64),
    ) {
        let z = [0.0, 0.0, 1.0];
        let model = robot(vec![
            joint(None, JointKind::Revolute, Pose::IDENTITY, z, &link1),
            joint(Some(0), JointKind::Revolute, translation([l1, 0.0, 0.0]), z, &link2),
        ]);
        let (p1, p2) = (link1.standard_parameters(), link2.standard_parameters());
        let theta1 = p1[9] + p2[9] + l1 * l1 * p2[0];
        let theta2 = l1 * p2[1];
        let theta3 = p2[9];
        let (c2, s2) = (q[1].cos(), q[1].sin());
        let m = DMatrix::from_row_slice(2, 2, &[
            theta1 + 2.0 * theta2 * c2, theta3 + theta2 * c2,
            theta3 + theta2 * c2, theta3,
        ]);
        let c = DMatrix::from_row_slice(2, 2, &[
            -theta2 * s2 * qd[1], -theta2 * s2 * (qd[0] + qd[1]),
            theta2 * s2 * qd[0], 0.0,
        ]);
        let scale = m.norm();
        close("M", mass_matrix(&model, &q).as_slice(), m.as_slice(), 1e-12, scale)?;
        close("C", coriolis_matrix(&model, &q, &qd).as_slice(), c.as_slice(), 1e-12, scale)?;
        close("g", gravity_torque(&model, &q).as_slice(), &[0.0, 0.0], 1e-12, scale)?;
        let tau = &m * DVector::from_row_slice(&qdd) + &c * DVector::from_row_slice(&qd);
        close("τ", inverse_dynamics(&model, &q, &qd, &qdd).as_slice(), tau.as_slice(), 1e-12, scale)?;
    }

    /// A pendulum about the world y axis under gravity −z, its joint frame arbitrarily
    /// rotated (axis and centre of mass given in that frame): with the centre of mass at
    /// world (lc, ·, cz) at q = 0, the height is −lc sin q + cz cos q, so
    /// τ = I_yy q̈ − m g (lc cos q + cz sin q), I_yy about the axis through the origin.
    #[test]
    fn pendulum_under_gravity(
        frame in rotation(),
        offset in prop::array::uniform3(-1.0..1.0f64),
        mut link in link_inertia(),
        world_com in prop::array::uniform3(-0.5..0.5f64),
        q in -3.0..3.0f64,
        qd in -2.0..2.0f64,
        qdd in -5.0..5.0f64,
    ) {
        let r = matrix(&frame);
        let local = |world: Vector3<f64>| -> [f64; 3] { (r.transpose() * world).into() };
        link.com = local(Vector3::from(world_com));
        let axis = local(Vector3::y());
        let model = robot(vec![joint(None, JointKind::Revolute, Pose { rotation: frame, translation: offset }, axis, &link)]);
        let p = link.standard_parameters();
        let i_o = Matrix3::new(p[4], p[5], p[6], p[5], p[7], p[8], p[6], p[8], p[9]);
        let a = Vector3::from(axis);
        let i_yy = a.dot(&(i_o * a));
        let [lc, _, cz] = world_com;
        let tau = i_yy * qdd - link.mass * G * (lc * q.cos() + cz * q.sin());
        let scale = i_yy + link.mass * G;
        close("τ", inverse_dynamics(&model, &[q], &[qd], &[qdd]).as_slice(), &[tau], 1e-12, scale)?;
        close("M", mass_matrix(&model, &[q]).as_slice(), &[i_yy], 1e-12, scale)?;
    }

    /// A prismatic joint whose axis points up (world +z) in an arbitrarily rotated frame:
    /// τ = m (q̈ + g), whatever the velocity.
    #[test]
    fn prismatic_joint_along_gravity(
        frame in rotation(),
        offset in prop::array::uniform3(-1.0..1.0f64),
        link in link_inertia(),
        q in -3.0..3.0f64,
        qd in -2.0..2.0f64,
        qdd in -5.0..5.0f64,
    ) {
        let axis = (matrix(&frame).transpose() * Vector3::z()).into();
        let model = robot(vec![joint(None, JointKind::Prismatic, Pose { rotation: frame, translation: offset }, axis, &link)]);
        let tau = link.mass * (qdd + G);
        close("τ", inverse_dynamics(&model, &[q], &[qd], &[qdd]).as_slice(), &[tau], 1e-12, tau.abs())?;
        close("g", gravity_torque(&model, &[q]).as_slice(), &[link.mass * G], 1e-12, 1.0)?;
    }
}

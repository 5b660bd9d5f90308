//! Proptest strategies for random, physically valid robot models and joint states, for
//! property tests here and in crates that check themselves against this oracle
//! (enable the `testing` feature, e.g. as a dev-dependency).
//!
//! Models are arbitrary trees: every joint picks any earlier joint or the base as its
//! parent, is revolute or prismatic about a random unit axis, sits at a random origin
//! pose, and carries a random link with positive mass and a positive definite inertia
//! that satisfies the triangle inequality.

use std::f64::consts::PI;
use std::ops::RangeInclusive;

use fjr_description::{InertialData, Joint, JointKind, LinkInertia, Mimic, Pose, RobotModel};
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use proptest::prelude::*;

/// A joint configuration: positions, velocities and accelerations, one entry per joint.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Joint positions q (rad or m), in [−π, π].
    pub q: Vec<f64>,
    /// Joint velocities q̇, in [−2, 2].
    pub qd: Vec<f64>,
    /// Joint accelerations q̈, in [−5, 5].
    pub qdd: Vec<f64>,
}

/// A 3-vector with every component drawn from `range`.
fn vector3(range: std::ops::Range<f64>) -> impl Strategy<Value = [f64; 3]> {
    [range.clone(), range.clone(), range]
}

/// A unit vector, uniform on the sphere.
pub fn unit_vector() -> impl Strategy<Value = [f64; 3]> {
    (-1.0..=1.0f64, -PI..PI).prop_map(|(z, phi)| {
        let r = (1.0 - z * z).max(0.0).sqrt();
        [r * phi.cos(), r * phi.sin(), z]
    })
}

/// A rotation matrix (row-major): a random angle about a random axis.
pub fn rotation() -> impl Strategy<Value = [[f64; 3]; 3]> {
    (unit_vector(), -PI..PI).prop_map(|(axis, angle)| {
        let r = Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::from(axis)), angle);
        rows(r.matrix())
    })
}

fn rows(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    [0, 1, 2].map(|r| [0, 1, 2].map(|c| m[(r, c)]))
}

/// A rigid transform with a random rotation and a translation in [−1, 1]³ m.
pub fn pose() -> impl Strategy<Value = Pose> {
    (rotation(), vector3(-1.0..1.0)).prop_map(|(rotation, translation)| Pose {
        rotation,
        translation,
    })
}

/// A physically valid link: mass in [0.1, 5] kg, centre of mass in [−0.5, 0.5]³ m, and
/// inertia about the centre of mass `R diag(b + c, a + c, a + b) Rᵀ` with `a, b, c > 0`
/// (the second moments of some mass distribution, so the triangle inequality holds).
pub fn link_inertia() -> impl Strategy<Value = LinkInertia> {
    (
        0.1..5.0f64,
        vector3(-0.5..0.5),
        rotation(),
        vector3(0.002..0.2),
    )
        .prop_map(|(mass, com, rotation, [a, b, c])| {
            let r = Matrix3::from_fn(|i, j| rotation[i][j]);
            let principal = Matrix3::from_diagonal(&Vector3::new(b + c, a + c, a + b)) * mass;
            LinkInertia {
                mass,
                com,
                inertia_com: rows(&(r * principal * r.transpose())),
            }
        })
}

/// Joint number `index` of a random tree: any earlier joint or the base as parent,
/// revolute (70 %) or prismatic, random axis, origin, link and viscous friction; past
/// the first, one in five follows an earlier joint (URDF `<mimic>`, multiplier in
/// [−2, 2], offset in [−1, 1]).
fn joint(index: usize) -> impl Strategy<Value = Joint> {
    let mimic = (
        prop::bool::weighted(if index == 0 { 0.0 } else { 0.2 }),
        0..index.max(1),
        -2.0..2.0f64,
        -1.0..1.0f64,
    )
        .prop_map(|(follows, master, multiplier, offset)| {
            follows.then_some(Mimic {
                master,
                multiplier,
                offset,
            })
        });
    (
        0..=index,
        prop::bool::weighted(0.3),
        unit_vector(),
        pose(),
        link_inertia(),
        0.0..1.0f64,
        mimic,
    )
        .prop_map(
            move |(parent, prismatic, axis, origin, link, viscous_friction, mimic)| Joint {
                name: format!("joint{index}"),
                link: format!("link{index}"),
                parent: parent.checked_sub(1),
                kind: if prismatic {
                    JointKind::Prismatic
                } else {
                    JointKind::Revolute
                },
                origin,
                axis,
                limits: None,
                viscous_friction,
                flexible: None,
                mimic,
                link_parameters: link.standard_parameters(),
            },
        )
}

/// A random tree-structured robot with a joint count (mimic joints included) in `dofs` and gravity in
/// [−10, 10]³ m/s².
pub fn robot_model(dofs: RangeInclusive<usize>) -> impl Strategy<Value = RobotModel> {
    dofs.prop_flat_map(|n| ((0..n).map(joint).collect::<Vec<_>>(), vector3(-10.0..10.0)))
        .prop_map(|(mut joints, gravity)| {
            // A master that follows another joint is replaced by the one it follows.
            for i in 0..joints.len() {
                if let Some(mut m) = joints[i].mimic {
                    if let Some(outer) = joints[m.master].mimic {
                        m.master = outer.master;
                    }
                    joints[i].mimic = Some(m);
                }
            }
            RobotModel {
                name: format!("random{}", joints.len()),
                gravity,
                joints,
                inertial_data: InertialData::PerLink,
                scaled_regressor_rows: None,
                default_configuration: None,
            }
        })
}

/// A random state of an `n`-joint robot.
pub fn state(n: usize) -> impl Strategy<Value = State> {
    let values = |bound: f64| prop::collection::vec(-bound..bound, n);
    (values(PI), values(2.0), values(5.0)).prop_map(|(q, qd, qdd)| State { q, qd, qdd })
}

/// A random robot (1–7 joints) together with a random state of it.
pub fn model_and_state() -> impl Strategy<Value = (RobotModel, State)> {
    robot_model(1..=7).prop_flat_map(|model| {
        let n = model.dof();
        (Just(model), state(n))
    })
}

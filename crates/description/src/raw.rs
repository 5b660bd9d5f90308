//! The format-independent description both readers produce: links and joints by name,
//! in file order, values already checked one by one. [`crate::tree`] turns it into a
//! [`crate::RobotModel`].

use crate::model::{FlexibleJoint, JointKind, JointLimits, LinkInertia, Pose};
use crate::reduce::Reduction;

/// A joint as written: movable (revolute/prismatic) or fixed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum RawKind {
    Movable(JointKind),
    Fixed,
}

#[derive(Debug, Clone)]
pub(crate) struct RawJoint {
    pub name: String,
    pub kind: RawKind,
    pub parent: String,
    pub child: String,
    /// Pose of the joint (= child link) frame in the parent link's frame at q = 0.
    pub origin: Pose,
    /// Unit axis in the joint frame.
    pub axis: [f64; 3],
    pub limits: Option<JointLimits>,
    pub viscous_friction: f64,
    pub flexible: Option<FlexibleJoint>,
    /// URDF `<mimic joint="…" multiplier offset>`: the joint this one's position follows.
    pub mimic: Option<RawMimic>,
}

#[derive(Debug, Clone)]
pub(crate) struct RawMimic {
    pub master: String,
    pub multiplier: f64,
    pub offset: f64,
}

#[derive(Debug, Clone)]
pub(crate) struct RawLink {
    pub name: String,
    /// Inertial data in the link frame; `None` if the description gives none.
    pub inertia: Option<LinkInertia>,
}

/// A lumped parameter as written: `value = Σ coefficient · <link>.<parameter>`.
#[derive(Debug, Clone)]
pub(crate) struct RawParameter {
    pub name: String,
    pub value: f64,
    pub definition: Vec<(String, f64)>,
}

#[derive(Debug, Clone)]
pub(crate) struct RawRobot {
    pub name: String,
    pub gravity: [f64; 3],
    pub links: Vec<RawLink>,
    pub joints: Vec<RawJoint>,
    pub parameters: Vec<RawParameter>,
    pub scaled_regressor_rows: Option<Vec<Vec<String>>>,
    /// The text of the configuration the description names.
    pub default_configuration: Option<String>,
    /// The description's own `lock` and `tip`.
    pub reduction: Reduction,
}

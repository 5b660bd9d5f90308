//! The validated robot model: a kinematic tree of revolute/prismatic joints.
//!
//! Conventions (URDF-like): every movable joint `i` has a frame `F_i` fixed to its
//! child link. At q = 0, `F_i` is `origin` relative to the parent joint's frame (or
//! the base frame); the joint then moves `F_i` by a rotation of `q` about `axis`
//! (revolute) or a translation of `q` along `axis` (prismatic), both expressed in
//! `F_i`. The child link's inertial data are expressed in `F_i`.

/// A rigid transform: `p_parent = rotation * p_child + translation`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Rotation matrix, row-major (`rotation[r][c]`), orthonormal with det +1.
    pub rotation: [[f64; 3]; 3],
    /// Translation of the child frame's origin, in the parent frame (m).
    pub translation: [f64; 3],
}

impl Pose {
    /// The identity transform.
    pub const IDENTITY: Pose = Pose {
        rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        translation: [0.0; 3],
    };
}

/// How a joint moves its child link.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis (URDF `revolute` and `continuous`), q in rad.
    Revolute,
    /// Translation along the axis, q in m.
    Prismatic,
}

/// The joint data a description and the generated module share: one definition, in
/// the robots crate the generated code is compiled against.
pub use fjr_robots::{FlexibleJoint, JointLimits};

/// Inertial data of one link in its joint frame: mass, centre of mass and the inertia
/// tensor about the centre of mass. A massless link is all zeros.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkInertia {
    /// Mass (kg), ≥ 0.
    pub mass: f64,
    /// Centre of mass in the joint frame (m).
    pub com: [f64; 3],
    /// Inertia tensor about the centre of mass, axes of the joint frame (kg·m²),
    /// symmetric positive semi-definite and satisfying the triangle inequality.
    pub inertia_com: [[f64; 3]; 3],
}

impl LinkInertia {
    /// A link with no mass.
    pub const MASSLESS: LinkInertia = LinkInertia {
        mass: 0.0,
        com: [0.0; 3],
        inertia_com: [[0.0; 3]; 3],
    };
}

/// One of the 10 standard inertial parameters of a link (about the joint frame's
/// origin), in the order used by every regressor of the workspace.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum InertialParameter {
    /// m
    M,
    /// m·cx
    Mx,
    /// m·cy
    My,
    /// m·cz
    Mz,
    /// Ixx about the frame origin
    Ixx,
    /// Ixy about the frame origin
    Ixy,
    /// Ixz about the frame origin
    Ixz,
    /// Iyy about the frame origin
    Iyy,
    /// Iyz about the frame origin
    Iyz,
    /// Izz about the frame origin
    Izz,
}

impl InertialParameter {
    /// All ten, in regressor column order.
    pub const ALL: [InertialParameter; 10] = [
        Self::M,
        Self::Mx,
        Self::My,
        Self::Mz,
        Self::Ixx,
        Self::Ixy,
        Self::Ixz,
        Self::Iyy,
        Self::Iyz,
        Self::Izz,
    ];

    /// Short name used in descriptions and generated code (`m`, `mx`, …, `izz`).
    pub fn name(self) -> &'static str {
        match self {
            Self::M => "m",
            Self::Mx => "mx",
            Self::My => "my",
            Self::Mz => "mz",
            Self::Ixx => "ixx",
            Self::Ixy => "ixy",
            Self::Ixz => "ixz",
            Self::Iyy => "iyy",
            Self::Iyz => "iyz",
            Self::Izz => "izz",
        }
    }

    /// Position of this parameter within a link's block of 10.
    pub fn index(self) -> usize {
        self as usize
    }
}

/// A standard inertial parameter of a given joint's child link.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct StandardParameter {
    /// Index of the joint (tree order) whose child link the parameter belongs to.
    pub joint: usize,
    /// Which of the ten.
    pub parameter: InertialParameter,
}

impl StandardParameter {
    /// Column of this parameter in the standard regressor (10 per link).
    pub fn column(self) -> usize {
        10 * self.joint + self.parameter.index()
    }
}

/// An identified lumped parameter (e.g. Table 1's θ1 = m1·lc1² + m2(l1² + lc2²) + I1 + I2),
/// defined as a linear combination of standard parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct LumpedParameter {
    /// The description's own name (e.g. `theta1`).
    pub name: String,
    /// Identified value.
    pub value: f64,
    /// `value = Σ coefficient · parameter`.
    pub combination: Vec<(StandardParameter, f64)>,
}

/// Where a robot's inertial values come from.
#[derive(Debug, Clone, PartialEq)]
pub enum InertialData {
    /// Every link carries its own [`LinkInertia`], converted into [`Joint::link_parameters`].
    PerLink,
    /// Only lumped values are known. Standard parameters that no definition mentions are
    /// structurally zero; [`Joint::link_parameters`] holds the minimum-norm standard
    /// parameters that reproduce the lumped values.
    Lumped(Vec<LumpedParameter>),
}

/// A joint whose position follows another's (URDF `<mimic>`): q = multiplier · q_master
/// + offset. It adds no coordinate; its link's inertia moves with the master's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mimic {
    /// Index (tree order) of the joint it follows, which is never itself a mimic joint
    /// (a chain of mimics is composed into one coupling while loading).
    pub master: usize,
    /// multiplier (URDF default 1).
    pub multiplier: f64,
    /// offset, rad or m (URDF default 0).
    pub offset: f64,
}

/// One movable joint and its child link.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Joint name (URDF name or the description's).
    pub name: String,
    /// Name of the child link.
    pub link: String,
    /// Parent joint index in tree order (`None`: attached to the fixed base).
    pub parent: Option<usize>,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Pose of this joint's frame in the parent joint's frame at q = 0.
    pub origin: Pose,
    /// Unit joint axis in this joint's frame.
    pub axis: [f64; 3],
    /// Position limits, if any.
    pub limits: Option<JointLimits>,
    /// Link-side viscous friction coefficient (diagonal entry of Fvl), ≥ 0.
    pub viscous_friction: f64,
    /// Flexible-joint data, if the joint is flexible.
    pub flexible: Option<FlexibleJoint>,
    /// The coupling to another joint, if this joint follows one.
    pub mimic: Option<Mimic>,
    /// The child link's ten standard parameters in this joint's frame
    /// ([`InertialParameter::ALL`] order; fixed children merged in). For
    /// [`InertialData::Lumped`] robots, a realization of the lumped values.
    pub link_parameters: [f64; 10],
}

/// A validated robot: a tree of joints with `parent < index`, and its inertial data.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotModel {
    /// Robot name.
    pub name: String,
    /// Gravity acceleration in the base frame (m/s²), e.g. `[0, 0, -9.81]`.
    pub gravity: [f64; 3],
    /// Movable joints in tree order (every parent before its children).
    pub joints: Vec<Joint>,
    /// How the inertial values are known.
    pub inertial_data: InertialData,
    /// Optional column order of the K⁻¹-scaled regressor Φ: for each row (joint), the
    /// names of the base parameters it carries, in order (e.g. the paper's Sec. 5.1
    /// layout). Without it, each row lists its base parameters in base order.
    pub scaled_regressor_rows: Option<Vec<Vec<String>>>,
    /// The text of the configuration file the description names (`configuration`):
    /// the defaults of the robot's runs, under whatever a run's own configuration sets.
    pub default_configuration: Option<String>,
}

impl LinkInertia {
    /// The ten standard parameters of this link in [`InertialParameter::ALL`] order:
    /// m, m·c, and the inertia about the frame origin, I_o = I_c + m(‖c‖²E − c cᵀ).
    pub fn standard_parameters(&self) -> [f64; 10] {
        let m = self.mass;
        let c = self.com;
        let ic = self.inertia_com;
        let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
        let io = |r: usize, s: usize| {
            let delta = if r == s { 1.0 } else { 0.0 };
            ic[r][s] + m * (cc * delta - c[r] * c[s])
        };
        [
            m,
            m * c[0],
            m * c[1],
            m * c[2],
            io(0, 0),
            io(0, 1),
            io(0, 2),
            io(1, 1),
            io(1, 2),
            io(2, 2),
        ]
    }
}

/// How one joint's position follows the coordinates: q_joint = multiplier · q_coordinate
/// + offset (1 and 0 for the joint that is the coordinate).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointCoordinate {
    /// Index into the coordinates q (0..dof).
    pub coordinate: usize,
    /// Factor on the coordinate.
    pub multiplier: f64,
    /// Added to it.
    pub offset: f64,
}

impl RobotModel {
    /// Number of coordinates n: the movable joints that follow no other joint. Every
    /// joint-space vector (q, τ, M's rows, friction, flexible data) has n entries.
    pub fn dof(&self) -> usize {
        self.joints.iter().filter(|j| j.mimic.is_none()).count()
    }

    /// The joints that are coordinates, in tree order (coordinate i is the i-th).
    pub fn coordinate_joints(&self) -> impl Iterator<Item = &Joint> + '_ {
        self.joints.iter().filter(|j| j.mimic.is_none())
    }

    /// For each joint (tree order), how its position follows the coordinates.
    pub fn joint_coordinates(&self) -> Vec<JointCoordinate> {
        let mut coordinate_of = vec![0; self.joints.len()];
        let mut next = 0;
        for (i, joint) in self.joints.iter().enumerate() {
            if joint.mimic.is_none() {
                coordinate_of[i] = next;
                next += 1;
            }
        }
        self.joints
            .iter()
            .enumerate()
            .map(|(i, joint)| match joint.mimic {
                None => JointCoordinate { coordinate: coordinate_of[i], multiplier: 1.0, offset: 0.0 },
                Some(m) => JointCoordinate {
                    coordinate: coordinate_of[m.master],
                    multiplier: m.multiplier,
                    offset: m.offset,
                },
            })
            .collect()
    }

    /// Every joint's position (tree order) at coordinates `q`.
    ///
    /// # Panics
    /// If `q.len() != dof()`.
    pub fn joint_positions(&self, q: &[f64]) -> Vec<f64> {
        assert_eq!(q.len(), self.dof(), "one value per coordinate");
        self.joint_coordinates().iter().map(|c| c.multiplier * q[c.coordinate] + c.offset).collect()
    }

    /// Names of the coordinates' joints in tree order.
    pub fn joint_names(&self) -> Vec<&str> {
        self.coordinate_joints().map(|j| j.name.as_str()).collect()
    }

    /// The standard parameter vector π (10 per link, [`InertialParameter::ALL`] order),
    /// such that τ = Y(q, q̇, q̈) π. For [`InertialData::Lumped`] robots it is the
    /// realization of the lumped values stored in the links.
    pub fn standard_parameters(&self) -> Vec<f64> {
        self.joints.iter().flat_map(|j| j.link_parameters).collect()
    }

    /// Link-side viscous friction per coordinate (diagonal of Fvl): a damper d on a
    /// joint that follows a coordinate with multiplier k adds k²·d to it.
    pub fn viscous_friction(&self) -> Vec<f64> {
        let mut friction = vec![0.0; self.dof()];
        for (joint, c) in self.joints.iter().zip(self.joint_coordinates()) {
            friction[c.coordinate] += c.multiplier * c.multiplier * joint.viscous_friction;
        }
        friction
    }
}

//! Rigid-transform arithmetic on [`Pose`], and the motion of a joint.

use crate::model::{Joint, JointKind, LinkInertia, Pose, RobotModel};

type Mat3 = [[f64; 3]; 3];

pub(crate) fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut c = [[0.0; 3]; 3];
    for (r, row) in c.iter_mut().enumerate() {
        for (s, entry) in row.iter_mut().enumerate() {
            *entry = (0..3).map(|k| a[r][k] * b[k][s]).sum();
        }
    }
    c
}

pub(crate) fn transpose(a: &Mat3) -> Mat3 {
    let mut t = [[0.0; 3]; 3];
    for (r, row) in a.iter().enumerate() {
        for (s, &v) in row.iter().enumerate() {
            t[s][r] = v;
        }
    }
    t
}

fn mat_vec(a: &Mat3, v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|r| a[r][0] * v[0] + a[r][1] * v[1] + a[r][2] * v[2])
}

impl Pose {
    /// A pure translation.
    pub fn from_translation(translation: [f64; 3]) -> Pose {
        Pose {
            translation,
            ..Pose::IDENTITY
        }
    }

    /// A pure rotation of `angle` (rad) about the unit vector `axis` (Rodrigues).
    pub fn from_axis_angle(axis: [f64; 3], angle: f64) -> Pose {
        let (s, c) = angle.sin_cos();
        let v = 1.0 - c;
        let [x, y, z] = axis;
        Pose {
            rotation: [
                [c + x * x * v, x * y * v - z * s, x * z * v + y * s],
                [y * x * v + z * s, c + y * y * v, y * z * v - x * s],
                [z * x * v - y * s, z * y * v + x * s, c + z * z * v],
            ],
            translation: [0.0; 3],
        }
    }

    /// Rotation about x by `angle` (rad).
    pub fn rot_x(angle: f64) -> Pose {
        Pose::from_axis_angle([1.0, 0.0, 0.0], angle)
    }

    /// Rotation about z by `angle` (rad).
    pub fn rot_z(angle: f64) -> Pose {
        Pose::from_axis_angle([0.0, 0.0, 1.0], angle)
    }

    /// URDF `<origin xyz rpy>`: translation `xyz`, rotation Rz(yaw)·Ry(pitch)·Rx(roll).
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
        let [roll, pitch, yaw] = rpy;
        let r = Pose::rot_z(yaw)
            .compose(&Pose::from_axis_angle([0.0, 1.0, 0.0], pitch))
            .compose(&Pose::rot_x(roll));
        Pose {
            rotation: r.rotation,
            translation: xyz,
        }
    }

    /// `self · other`: the pose of `other`'s child frame in `self`'s parent frame.
    pub fn compose(&self, other: &Pose) -> Pose {
        let t = self.transform_point(other.translation);
        Pose {
            rotation: mat_mul(&self.rotation, &other.rotation),
            translation: t,
        }
    }

    /// Maps a point from the child frame into the parent frame.
    pub fn transform_point(&self, p: [f64; 3]) -> [f64; 3] {
        let r = mat_vec(&self.rotation, p);
        [0, 1, 2].map(|k| r[k] + self.translation[k])
    }

    /// Maps a direction from the child frame into the parent frame.
    pub fn rotate(&self, v: [f64; 3]) -> [f64; 3] {
        mat_vec(&self.rotation, v)
    }
}

impl LinkInertia {
    /// The same body expressed in the parent frame of `pose` (the body's frame is the
    /// child frame of `pose`): c' = R c + t, I' = R I Rᵀ.
    pub fn transformed(&self, pose: &Pose) -> LinkInertia {
        let r = &pose.rotation;
        LinkInertia {
            mass: self.mass,
            com: pose.transform_point(self.com),
            inertia_com: mat_mul(&mat_mul(r, &self.inertia_com), &transpose(r)),
        }
    }
}

impl Joint {
    /// The joint's motion at position `q`: rotation of `q` about `axis` (revolute) or
    /// translation of `q` along `axis` (prismatic), in the joint frame.
    pub fn motion(&self, q: f64) -> Pose {
        joint_motion(self.kind, self.axis, q)
    }
}

/// A joint's motion at position `q` about or along its unit `axis`.
pub(crate) fn joint_motion(kind: JointKind, axis: [f64; 3], q: f64) -> Pose {
    match kind {
        JointKind::Revolute => Pose::from_axis_angle(axis, q),
        JointKind::Prismatic => Pose::from_translation(axis.map(|a| a * q)),
    }
}

impl RobotModel {
    /// Pose of every joint frame in the base frame at coordinates `q` (tree order):
    /// `X_i = X_parent · origin_i · motion_i(q_i)`, q_i the joint's position
    /// ([`RobotModel::joint_positions`]). `None` if `q.len() != dof()`.
    pub fn frame_poses(&self, q: &[f64]) -> Option<Vec<Pose>> {
        if q.len() != self.dof() {
            return None;
        }
        let positions = self.joint_positions(q);
        let mut poses: Vec<Pose> = Vec::with_capacity(positions.len());
        for (joint, &qi) in self.joints.iter().zip(&positions) {
            let parent = match joint.parent {
                Some(p) => *poses.get(p)?,
                None => Pose::IDENTITY,
            };
            poses.push(parent.compose(&joint.origin).compose(&joint.motion(qi)));
        }
        Some(poses)
    }
}

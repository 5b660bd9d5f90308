//! The inertia matrix by the composite-rigid-body algorithm (Featherstone, ch. 6),
//! symbolically: each subtree's inertia is carried to its parent once, and joint j's
//! column is the composite body's wrench for a unit acceleration of j, carried up to
//! the root. Cheaper than differentiating the recursion in each a_j, which propagates
//! every unit acceleration down the whole subtree.
//!
//! Link quantities as in [`super::newton_euler`]: about the frame origin, in the
//! link's frame, (m, h = m·c, Ī).

use fjr_description::{JointKind, RobotModel};

use super::newton_euler::{joint_component, joint_pose, wrench_in_parent, Inertia};
use super::vector::{self, snap, Mat3, Vec3};
use crate::expr::{Expr, Graph};

/// Composite bodies: a subtree's inertia is the sum of its links' inertias, each seen
/// from the subtree root's frame.
impl Inertia {
    fn add(&self, g: &mut Graph, other: &Inertia) -> Inertia {
        Inertia {
            mass: g.add(self.mass, other.mass),
            first_moment: vector::add(g, &self.first_moment, &other.first_moment),
            rotational: std::array::from_fn(|r| vector::add(g, &self.rotational[r], &other.rotational[r])),
        }
    }

    /// The same body seen from the parent frame, whose origin is at `r` and in which
    /// this frame's axes are the columns of `rotation`: h' = R h + m r and
    /// Ī' = R Ī Rᵀ + m ((r·r) E − r rᵀ) + 2 (r·h̃) E − r h̃ᵀ − h̃ rᵀ with h̃ = R h.
    fn in_parent_frame(&self, g: &mut Graph, rotation: &Mat3, r: &Vec3) -> Inertia {
        let turned = vector::mat_vec(g, rotation, &self.first_moment);
        let offset = vector::scale(g, self.mass, r);
        let first_moment = vector::add(g, &turned, &offset);
        // R Ī Rᵀ, upper triangle (Ī Rᵀ's columns are Ī times R's rows).
        let spun: [Vec3; 3] = std::array::from_fn(|c| vector::mat_vec(g, &self.rotational, &rotation[c]));
        let r_r = vector::dot(g, r, r);
        let r_h = vector::dot(g, r, &turned);
        let two = g.constant(2.0);
        let diagonal_shift = {
            let m_rr = g.mul(self.mass, r_r);
            let twice = g.mul(two, r_h);
            g.add(m_rr, twice)
        };
        let mut rotational = [[g.constant(0.0); 3]; 3];
        for a in 0..3 {
            for b in a..3 {
                let base = vector::dot(g, &rotation[a], &spun[b]);
                let m_r = g.mul(self.mass, r[a]);
                let point = g.mul(m_r, r[b]);
                let x = g.mul(r[a], turned[b]);
                let y = g.mul(turned[a], r[b]);
                let cross = g.add(x, y);
                let both = g.add(point, cross);
                let mut value = g.sub(base, both);
                if a == b {
                    value = g.add(value, diagonal_shift);
                }
                rotational[a][b] = value;
                rotational[b][a] = value;
            }
        }
        Inertia { mass: self.mass, first_moment, rotational }
    }
}

/// M(q) of the joints (joints × joints: a joint that mimics another is a row and a
/// column of its own here), with standard parameter k (of 10) of link i given by
/// `parameter(g, i, k)`.
pub fn mass_matrix(
    g: &mut Graph,
    model: &RobotModel,
    mut parameter: impl FnMut(&mut Graph, usize, usize) -> Expr,
) -> Vec<Vec<Expr>> {
    let n = model.joints.len();
    let zero = g.constant(0.0);
    let poses: Vec<(Mat3, Vec3)> = (0..n).map(|i| joint_pose(g, model, i)).collect();
    let mut composite: Vec<Inertia> = (0..n).map(|i| Inertia::of_link(g, i, &mut parameter)).collect();
    for i in (0..n).rev() {
        if let Some(p) = model.joints[i].parent {
            let (rotation, origin) = &poses[i];
            let carried = composite[i].in_parent_frame(g, rotation, origin);
            composite[p] = composite[p].add(g, &carried);
        }
    }
    let axes: Vec<Vec3> = model.joints.iter().map(|j| vector::constant_vector(g, j.axis.map(snap))).collect();
    let project = |g: &mut Graph, i: usize, (moment, force): &(Vec3, Vec3)| {
        joint_component(g, model.joints[i].kind, &axes[i], moment, force)
    };
    let mut mass = vec![vec![zero; n]; n];
    for j in 0..n {
        let body = &composite[j];
        let k = &axes[j];
        // The composite body's wrench (n; f) for a unit acceleration of joint j.
        let mut wrench: (Vec3, Vec3) = match model.joints[j].kind {
            JointKind::Revolute => (vector::mat_vec(g, &body.rotational, k), vector::cross(g, k, &body.first_moment)),
            JointKind::Prismatic => (vector::cross(g, &body.first_moment, k), vector::scale(g, body.mass, k)),
        };
        mass[j][j] = project(g, j, &wrench);
        let mut i = j;
        while let Some(p) = model.joints[i].parent {
            wrench = wrench_in_parent(g, &poses[i], &wrench.0, &wrench.1);
            mass[p][j] = project(g, p, &wrench);
            mass[j][p] = mass[p][j];
            i = p;
        }
    }
    mass
}

//! The symbolic recursive Newton–Euler algorithm in its Slotine–Li form, the one
//! recursion the generator's τ, C q̇, g, C and regressor come from:
//! τ = M(q) a + C(q, q̇) v + g(q) with any of q̇, v, a and gravity switched off. Its
//! derivatives give the rest: in each standard parameter the regressor's columns, in
//! v_j those of C. The pieces M's composite-rigid-body algorithm shares with it (the
//! joint pose, a link's inertia, carrying a wrench to the parent, a joint's component
//! of a wrench) are here too.
//!
//! Link quantities are in the link's own frame (Luh–Walker–Paul / Craig, ch. 6), with
//! h = m·c and Ī about the frame origin.

use fjr_description::{JointKind, RobotModel};

use super::vector::{self, snap, Mat3, Vec3};
use crate::expr::{Expr, Graph, Var};

/// The symbol of standard parameter `k` (of 10) of link `joint`.
pub fn standard_parameter(g: &mut Graph, joint: usize, k: usize) -> Expr {
    g.param((10 * joint + k) as u32)
}

/// Pose of joint `i`'s frame in its parent's: rotation Rᵢ(θᵢ) (child → parent) and the
/// origin rᵢ(θᵢ), with sin/cos of joint angle i as atoms (θᵢ follows the coordinates
/// as the graph's [`crate::expr::JointAngle`] of i says).
pub(super) fn joint_pose(g: &mut Graph, model: &RobotModel, i: usize) -> (Mat3, Vec3) {
    let joint = &model.joints[i];
    let origin = joint.origin.rotation.map(|row| row.map(snap));
    let k = joint.axis.map(snap);
    let index = i as u16;
    let fixed: Mat3 = origin.map(|row| row.map(|x| g.constant(x)));
    let mut translation = vector::constant_vector(g, joint.origin.translation);
    let rotation = match joint.kind {
        JointKind::Revolute => {
            // Rodrigues: R(k, q) = cos q (E − k kᵀ) + sin q [k]× + k kᵀ.
            let (s, c) = (g.sin_q(index), g.cos_q(index));
            let skew = [[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]];
            let motion: Mat3 = std::array::from_fn(|r| {
                std::array::from_fn(|col| {
                    let kk = snap(k[r] * k[col]);
                    let delta = if r == col { 1.0 } else { 0.0 };
                    let cos_coefficient = g.constant(snap(delta - kk));
                    let sin_coefficient = g.constant(skew[r][col]);
                    let terms = [
                        g.mul(cos_coefficient, c),
                        g.mul(sin_coefficient, s),
                        g.constant(kk),
                    ];
                    g.sum(terms)
                })
            });
            std::array::from_fn(|r| {
                std::array::from_fn(|col| {
                    g.dot((0..3).map(|m| fixed[r][m]), (0..3).map(|m| motion[m][col]))
                })
            })
        }
        JointKind::Prismatic => {
            let angle = g.angle(index);
            let (multiplier, offset) = (g.constant(angle.multiplier), g.constant(angle.offset));
            let coordinate = g.q(angle.coordinate);
            let scaled = g.mul(multiplier, coordinate);
            let q = g.add(scaled, offset);
            let axis = vector::constant_vector(g, k);
            let along = vector::scale(g, q, &axis);
            let moved = vector::mat_vec(g, &fixed, &along);
            translation = vector::add(g, &translation, &moved);
            fixed
        }
    };
    (rotation, translation)
}

/// A link's inertia about its frame origin, in its frame: the 10 standard parameters
/// (m, h = m·c, Ī) as expressions.
#[derive(Copy, Clone)]
pub(super) struct Inertia {
    /// m.
    pub(super) mass: Expr,
    /// h = m·c.
    pub(super) first_moment: Vec3,
    /// Ī about the origin (symmetric).
    pub(super) rotational: Mat3,
}

impl Inertia {
    /// Link `i`'s inertia with standard parameter k (of 10) given by `parameter(g, i, k)`.
    pub(super) fn of_link(g: &mut Graph, i: usize, parameter: &mut impl FnMut(&mut Graph, usize, usize) -> Expr) -> Self {
        let p: [Expr; 10] = std::array::from_fn(|k| parameter(g, i, k));
        Inertia {
            mass: p[0],
            first_moment: [p[1], p[2], p[3]],
            rotational: [[p[4], p[5], p[6]], [p[5], p[7], p[8]], [p[6], p[8], p[9]]],
        }
    }
}

/// A wrench (moment, force) about a joint frame's origin carried to its parent frame's:
/// (R n + r × R f, R f).
pub(super) fn wrench_in_parent(g: &mut Graph, pose: &(Mat3, Vec3), moment: &Vec3, force: &Vec3) -> (Vec3, Vec3) {
    let (rotation, origin) = pose;
    let f = vector::mat_vec(g, rotation, force);
    let nm = vector::mat_vec(g, rotation, moment);
    let lever = vector::cross(g, origin, &f);
    (vector::add(g, &nm, &lever), f)
}

/// The component of a wrench joint `i` transmits: k · n (revolute) or k · f
/// (prismatic), with `axis` its constant axis k.
pub(super) fn joint_component(g: &mut Graph, kind: JointKind, axis: &Vec3, moment: &Vec3, force: &Vec3) -> Expr {
    match kind {
        JointKind::Revolute => vector::dot(g, axis, moment),
        JointKind::Prismatic => vector::dot(g, axis, force),
    }
}

/// The joint motion a pass runs with, one entry per joint (not per coordinate: see
/// [`super::Coupling`]); `None` is an identically zero signal.
pub struct Motion {
    /// The link velocities' joint rates q̇.
    pub velocity: Option<Vec<Expr>>,
    /// The Slotine–Li velocity argument v (pass the same expressions as `velocity`
    /// for the ordinary Newton–Euler recursion).
    pub reference_velocity: Option<Vec<Expr>>,
    /// The acceleration argument a.
    pub acceleration: Option<Vec<Expr>>,
    /// Whether gravity acts (as an upward acceleration of the base).
    pub gravity: bool,
}

/// P = ½ (\[ω\]× Ī − Ī \[ω\]× − \[Ī ω\]×), so that P w = ½ (ω × Ī w + w × Ī ω − Ī (ω × w)),
/// computed as P = \[ω\]× S with S = Ī − ½ tr(Ī) E: for a symmetric Ī,
/// \[Ī ω\]× = tr(Ī) \[ω\]× − Ī \[ω\]× − \[ω\]× Ī, which turns the first form into the
/// second. Each entry of P is then one 2-term product.
fn gyroscopic_matrix(g: &mut Graph, inertia: &Mat3, omega: &Vec3) -> Mat3 {
    let half = g.constant(0.5);
    let trace = g.sum([inertia[0][0], inertia[1][1], inertia[2][2]]);
    let half_trace = g.mul(half, trace);
    let shifted: Mat3 = std::array::from_fn(|r| {
        std::array::from_fn(|c| if r == c { g.sub(inertia[r][r], half_trace) } else { inertia[r][c] })
    });
    let omega_skew = vector::skew(g, omega);
    std::array::from_fn(|r| {
        std::array::from_fn(|c| g.dot((0..3).map(|m| omega_skew[r][m]), (0..3).map(|m| shifted[m][c])))
    })
}

/// One force per joint, τ = M(q) a + C(q, q̇) v + g(q) for the given motion, with C the Christoffel matrix
/// (Ṁ − 2C skew-symmetric, C(q, x) y = C(q, y) x), and standard parameter k (of 10) of
/// link i given by `parameter(g, i, k)` — symbols for the regressor, or a
/// realization of the base parameters for emission.
///
/// This is the Slotine–Li recursion with the Christoffel-consistent split of each
/// body's Coriolis wrench (Echeandia & Wensing 2021), written with classical
/// accelerations so that no linear velocity is ever needed. Outward (frame i, parent
/// p, E = Rᵢᵀ, joint axis k, ω from q̇, w from v):
///
/// - revolute: ωᵢ = E ω_p + k q̇ᵢ, wᵢ = E w_p + k vᵢ, αᵢ = E α_p + k aᵢ + (E ω_p) × k vᵢ;
/// - prismatic: ωᵢ = E ω_p, wᵢ = E w_p, αᵢ = E α_p, and zᵢ gains
///   k aᵢ + ωᵢ × k vᵢ + wᵢ × k q̇ᵢ;
/// - zᵢ = E (z_p + α_p × rᵢ + w_p × (ω_p × rᵢ)), z₀ = −gravity (with v = q̇, z is the
///   classical acceleration of the frame origin).
///
/// Body wrench about the origin: fᵢ = m z + α × h + w × (ω × h),
/// nᵢ = Ī α + ½ (ω × Ī w + w × Ī ω − Ī (ω × w)) + h × z. With v = q̇ these are the
/// classical Newton–Euler f = m a + α × h + ω × (ω × h), n = Ī α + ω × Ī ω + h × a.
/// Inward: F_p += Rᵢ Fᵢ, N_p += Rᵢ Nᵢ + rᵢ × Rᵢ Fᵢ; τᵢ = k · Nᵢ (revolute) or k · Fᵢ.
///
/// Every intermediate is a graph node built once, and rotations are applied as
/// nested matrix–vector products, never multiplied together, so no product of
/// sines and cosines of different joints is ever expanded.
pub fn torques(
    g: &mut Graph,
    model: &RobotModel,
    motion: &Motion,
    mut parameter: impl FnMut(&mut Graph, usize, usize) -> Expr,
) -> Vec<Expr> {
    let n = model.joints.len();
    let kinematics = Kinematics::of(g, model, motion);
    let (mut moment, mut force): (Vec<Vec3>, Vec<Vec3>) = (0..n)
        .map(|i| {
            let inertia = Inertia::of_link(g, i, &mut parameter);
            kinematics.body_wrench(g, i, &inertia)
        })
        .unzip();

    // Inward: accumulate children (children always come after their parent).
    for i in (0..n).rev() {
        if let Some(p) = model.joints[i].parent {
            let (nm, f) = wrench_in_parent(g, &kinematics.poses[i], &moment[i], &force[i]);
            force[p] = vector::add(g, &force[p], &f);
            moment[p] = vector::add(g, &moment[p], &nm);
        }
    }

    (0..n)
        .map(|i| joint_component(g, model.joints[i].kind, &kinematics.axes[i], &moment[i], &force[i]))
        .collect()
}

/// The outward pass of [`torques`]: each frame's pose in its parent's, its joint axis,
/// and ω, w, α, z in its own coordinates.
pub(super) struct Kinematics {
    /// Joint i's pose (Rᵢ, rᵢ) in its parent's frame.
    pub(super) poses: Vec<(Mat3, Vec3)>,
    /// Joint i's constant axis kᵢ.
    pub(super) axes: Vec<Vec3>,
    omega: Vec<Vec3>,
    reference: Vec<Vec3>,
    alpha: Vec<Vec3>,
    acc: Vec<Vec3>,
    /// Whether the velocity argument v is q̇ itself (the ordinary recursion).
    same_velocities: bool,
}

impl Kinematics {
    /// The outward recursion for `motion` (see [`torques`]).
    pub(super) fn of(g: &mut Graph, model: &RobotModel, motion: &Motion) -> Self {
        let n = model.joints.len();
        let zero = g.constant(0.0);
        let poses: Vec<(Mat3, Vec3)> = (0..n).map(|i| joint_pose(g, model, i)).collect();
        let axes: Vec<Vec3> = model
            .joints
            .iter()
            .map(|j| vector::constant_vector(g, j.axis.map(snap)))
            .collect();
        let base_acceleration = if motion.gravity {
            vector::constant_vector(g, model.gravity.map(|x| -x))
        } else {
            [zero; 3]
        };
        let rate = |g: &mut Graph, signal: &Option<Vec<Expr>>, i: usize| -> Option<Vec3> {
            signal.as_ref().map(|s| vector::scale(g, s[i], &axes[i]))
        };
        let mut omega: Vec<Vec3> = Vec::with_capacity(n);
        let mut reference: Vec<Vec3> = Vec::with_capacity(n);
        let mut alpha: Vec<Vec3> = Vec::with_capacity(n);
        let mut acc: Vec<Vec3> = Vec::with_capacity(n);
        for (i, joint) in model.joints.iter().enumerate() {
            let (rotation, origin) = &poses[i];
            let (omega_p, w_p, alpha_p, acc_p) = match joint.parent {
                Some(p) => (omega[p], reference[p], alpha[p], acc[p]),
                None => ([zero; 3], [zero; 3], [zero; 3], base_acceleration),
            };
            let lever = vector::cross(g, &alpha_p, origin);
            let w_r = vector::cross(g, &omega_p, origin);
            let centripetal = vector::cross(g, &w_p, &w_r);
            let at_origin = vector::add(g, &acc_p, &lever);
            let at_origin = vector::add(g, &at_origin, &centripetal);
            let mut omega_i = vector::mat_t_vec(g, rotation, &omega_p);
            let mut w_i = vector::mat_t_vec(g, rotation, &w_p);
            let mut alpha_i = vector::mat_t_vec(g, rotation, &alpha_p);
            let mut acc_i = vector::mat_t_vec(g, rotation, &at_origin);
            let joint_velocity = rate(g, &motion.velocity, i);
            let joint_reference = rate(g, &motion.reference_velocity, i);
            let joint_acceleration = rate(g, &motion.acceleration, i);
            let add = |g: &mut Graph, x: &mut Vec3, y: Option<Vec3>| {
                if let Some(y) = y {
                    *x = vector::add(g, x, &y);
                }
            };
            match joint.kind {
                JointKind::Revolute => {
                    add(g, &mut alpha_i, joint_acceleration);
                    let coupling = joint_reference.map(|kv| vector::cross(g, &omega_i, &kv));
                    add(g, &mut alpha_i, coupling);
                    add(g, &mut omega_i, joint_velocity);
                    add(g, &mut w_i, joint_reference);
                }
                JointKind::Prismatic => {
                    add(g, &mut acc_i, joint_acceleration);
                    let coupling = joint_reference.map(|kv| vector::cross(g, &omega_i, &kv));
                    add(g, &mut acc_i, coupling);
                    let transport = joint_velocity.map(|kq| vector::cross(g, &w_i, &kq));
                    add(g, &mut acc_i, transport);
                }
            }
            omega.push(omega_i);
            reference.push(w_i);
            alpha.push(alpha_i);
            acc.push(acc_i);
        }
        let same_velocities = motion.velocity == motion.reference_velocity;
        Kinematics { poses, axes, omega, reference, alpha, acc, same_velocities }
    }

    /// Link `i`'s wrench (moment, force) about its frame origin for `inertia`:
    /// f = m z + α × h + w × (ω × h), n = Ī α + P w + h × z (with v = q̇,
    /// P w = ω × Ī ω).
    pub(super) fn body_wrench(&self, g: &mut Graph, i: usize, inertia: &Inertia) -> (Vec3, Vec3) {
        let Inertia { mass: m, first_moment: h, rotational } = inertia;
        let (w, v) = (&self.omega[i], &self.reference[i]);
        let linear = vector::scale(g, *m, &self.acc[i]);
        let transport = vector::cross(g, &self.alpha[i], h);
        let w_h = vector::cross(g, w, h);
        let centrifugal = vector::cross(g, v, &w_h);
        let f = vector::add(g, &linear, &transport);
        let force = vector::add(g, &f, &centrifugal);
        let angular = vector::mat_vec(g, rotational, &self.alpha[i]);
        let offset = vector::cross(g, h, &self.acc[i]);
        let gyroscopic = if self.same_velocities {
            // v = q̇: ½ (ω × Ī ω + ω × Ī ω − Ī (ω × ω)) = ω × Ī ω.
            let i_w = vector::mat_vec(g, rotational, w);
            vector::cross(g, w, &i_w)
        } else {
            // ½ (ω × Ī w + w × Ī ω − Ī (ω × w)) = P w with the matrix, linear in
            // w and built once per link, P = ½ ([ω]× Ī − Ī [ω]× − [Ī ω]×): a
            // derivative in v (C's columns) then costs one matrix–vector product
            // per link and column instead of three.
            let gyroscope = gyroscopic_matrix(g, rotational, w);
            vector::mat_vec(g, &gyroscope, v)
        };
        let nm = vector::add(g, &angular, &offset);
        (vector::add(g, &nm, &gyroscopic), force)
    }
}

/// The full regressor, joints × 10 links: column 10 k + j is ∂τ/∂π of standard
/// parameter j of link k, τ = M(q) a + C(q, q̇) v + g(q) of [`torques`].
///
/// Link k's parameters act only through its body wrench, linear in them: column j of
/// it, (nⱼ, fⱼ) about frame k's origin in frame k, is what parameter j contributes, and
/// joint i (k or an ancestor) transmits its component along i's spatial axis seen
/// in frame k, (uᵢ, vᵢ) (the angular and the frame origin's linear velocity per unit
/// rate of joint i): Y_i,10k+j = uᵢ · nⱼ + vᵢ · fⱼ. The axes go outward once per pair,
/// uᵢ ← Rₖᵀ uᵢ, vᵢ ← Rₖᵀ (vᵢ + uᵢ × rₖ), starting from (kᵢ, 0) for a revolute joint
/// and (0, kᵢ) for a prismatic one, so a column costs one dot product per joint
/// instead of a transport per level; parallel axes keep constant u (the UR5's
/// joints 2–4 share theirs).
pub fn regressor(g: &mut Graph, model: &RobotModel, motion: &Motion) -> Vec<Vec<Expr>> {
    let n = model.joints.len();
    let zero = g.constant(0.0);
    let kinematics = Kinematics::of(g, model, motion);
    // spatial[k]: (i, uᵢ, vᵢ) in frame k for every joint i on the path from the root to k.
    let mut spatial: Vec<Vec<(usize, Vec3, Vec3)>> = Vec::with_capacity(n);
    for (k, joint) in model.joints.iter().enumerate() {
        let (rotation, origin) = &kinematics.poses[k];
        let mut along: Vec<(usize, Vec3, Vec3)> = match joint.parent {
            Some(p) => spatial[p]
                .iter()
                .map(|(i, u, v)| {
                    let lever = vector::cross(g, u, origin);
                    let moved = vector::add(g, v, &lever);
                    (*i, vector::mat_t_vec(g, rotation, u), vector::mat_t_vec(g, rotation, &moved))
                })
                .collect(),
            None => Vec::new(),
        };
        let axis = kinematics.axes[k];
        along.push(match joint.kind {
            JointKind::Revolute => (k, axis, [zero; 3]),
            JointKind::Prismatic => (k, [zero; 3], axis),
        });
        spatial.push(along);
    }
    let mut columns = vec![vec![zero; 10 * n]; n];
    for (k, along) in spatial.iter().enumerate() {
        let inertia = Inertia::of_link(g, k, &mut standard_parameter);
        let (moment, force) = kinematics.body_wrench(g, k, &inertia);
        for j in 0..10 {
            let parameter = Var::Param((10 * k + j) as u32);
            let (nj, fj) = (g.diff_many(&moment, parameter), g.diff_many(&force, parameter));
            for (i, u, v) in along {
                let angular = vector::dot(g, u, &[nj[0], nj[1], nj[2]]);
                let linear = vector::dot(g, v, &[fj[0], fj[1], fj[2]]);
                columns[*i][10 * k + j] = g.add(angular, linear);
            }
        }
    }
    columns
}

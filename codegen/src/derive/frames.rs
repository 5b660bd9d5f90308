//! The link frames the recursions run in: each revolute joint's frame slid along its
//! own axis so that the offsets between consecutive frames have as few nonzero
//! components as the geometry allows (the freedom Denavit–Hartenberg frames use).
//!
//! A frame slid along its joint axis k by d stays a valid joint frame: R(k, q) k = k,
//! so the origin of joint i's frame in its parent's, r'ᵢ = rᵢ + dᵢ Fᵢ kᵢ − d_p k_p (Fᵢ
//! the joint's fixed rotation), is still constant. The slides are chosen together (a
//! small dynamic programme over the tree, [`Placement`]) to leave the fewest nonzero
//! offset components, those near the root counting for every link beyond them: where
//! consecutive axes intersect (the iiwa's shoulder, elbow and wrist) the frames then
//! coincide, and where they are parallel (the UR5's joints 2–4) the offsets lose their
//! component along the axes. Every product with an offset — the transport of each regressor column
//! and of each Coriolis column to the root, the lever terms of the accelerations —
//! gets cheaper; M, C, g and τ are the same matrices, and the standard parameters of
//! a link are the same body about another point ([`shift_parameters`]), so base
//! parameters defined in the slid frames are restated in the description's
//! ([`Slides::description_parameters`]).

use fjr_description::{JointKind, RobotModel};

use super::vector::snap;

/// How far each joint's frame is slid along its axis (0 for prismatic joints).
pub(super) struct Slides(Vec<f64>);

/// `model` with its revolute joints' frames slid along their axes, and the slides.
pub(super) fn slide(model: &RobotModel) -> (RobotModel, Slides) {
    let slides = Slides(Placement::of(model).best());
    let mut slid = model.clone();
    for (i, joint) in slid.joints.iter_mut().enumerate() {
        let parent = joint.parent.map_or(0.0, |p| slides.0[p]);
        joint.origin.translation = offset(model, i, slides.0[i], parent);
        joint.link_parameters = shift_parameters(&joint.link_parameters, slides.origin(model, i));
    }
    (slid, slides)
}

/// Joint `i`'s origin in its parent's frame with its frame slid by `d` and its
/// parent's by `parent`: rᵢ + d Fᵢ kᵢ − parent · k_p.
fn offset(model: &RobotModel, i: usize, d: f64, parent: f64) -> [f64; 3] {
    let joint = &model.joints[i];
    let turned = axis_in_parent(joint);
    let parent_axis = joint.parent.map_or([0.0; 3], |p| model.joints[p].axis);
    std::array::from_fn(|r| snap(joint.origin.translation[r] + d * turned[r] - parent * parent_axis[r]))
}

/// A joint's axis in its parent's frame, Fᵢ kᵢ (the direction its frame slides in).
fn axis_in_parent(joint: &fjr_description::Joint) -> [f64; 3] {
    let f = joint.origin.rotation;
    std::array::from_fn(|r| (0..3).map(|c| f[r][c] * joint.axis[c]).sum())
}

/// The choice of slides: the candidates for each joint (0 and the slides that zero a
/// component of an offset given a neighbour's candidate), and a dynamic programme over
/// the tree minimising the offsets' nonzero components, each weighted by the links
/// beyond it (every regressor and Coriolis column of those links is carried through
/// it; the offset of a root joint costs nothing, the base does not move).
struct Placement<'a> {
    model: &'a RobotModel,
    candidates: Vec<Vec<f64>>,
    beyond: Vec<usize>,
}

/// The longest joint offset of `model`: no slide goes further (a slide that zeroes a
/// component through a nearly perpendicular axis would be long, and restating the
/// inertias about a far point costs their precision).
fn reach(model: &RobotModel) -> f64 {
    model.joints.iter().map(|j| j.origin.translation.iter().map(|x| x * x).sum::<f64>().sqrt()).fold(0.0, f64::max)
}

impl<'a> Placement<'a> {
    /// Rounds of candidate generation: a slide zeroing an offset can enable one that
    /// zeroes the next, so the values travel this many joints along the chain.
    const ROUNDS: usize = 6;
    /// The most candidates a joint keeps (the earliest found): without coincidences
    /// in the geometry each round multiplies them.
    const MOST: usize = 12;

    fn of(model: &'a RobotModel) -> Self {
        let n = model.joints.len();
        let mut beyond = vec![1usize; n];
        for i in (0..n).rev() {
            if let Some(p) = model.joints[i].parent {
                beyond[p] += beyond[i];
            }
        }
        let mut candidates = vec![vec![0.0]; n];
        let reach = reach(model);
        let push_new = |values: &mut Vec<f64>, x: f64| {
            if values.len() < Self::MOST && x.abs() <= reach && !values.iter().any(|v| (v - x).abs() < 1e-12) {
                values.push(x);
            }
        };
        for _ in 0..Self::ROUNDS {
            let mut next = candidates.clone();
            for (i, joint) in model.joints.iter().enumerate() {
                if joint.kind != JointKind::Revolute {
                    continue;
                }
                // Zero a component of the incoming offset, given the parent's slide.
                let turned = axis_in_parent(joint);
                let parents = joint.parent.map_or(vec![0.0], |p| candidates[p].clone());
                for parent in parents {
                    for r in (0..3).filter(|&r| turned[r] != 0.0) {
                        let zero_at = offset(model, i, 0.0, parent)[r];
                        push_new(&mut next[i], snap(-zero_at / turned[r]));
                    }
                }
                // Zero a component of an outgoing offset, given the child's slide.
                for c in (i + 1..n).filter(|&c| model.joints[c].parent == Some(i)) {
                    for &dc in &candidates[c] {
                        for r in (0..3).filter(|&r| joint.axis[r] != 0.0) {
                            let zero_at = offset(model, c, dc, 0.0)[r];
                            push_new(&mut next[i], snap(zero_at / joint.axis[r]));
                        }
                    }
                }
            }
            candidates = next;
        }
        for c in &mut candidates {
            c.sort_by(|a, b| a.abs().total_cmp(&b.abs()));
        }
        Placement { model, candidates, beyond }
    }

    /// The weighted count of nonzero components of joint `c`'s offset.
    fn cost(&self, c: usize, d: f64, parent: f64) -> usize {
        if self.model.joints[c].parent.is_none() {
            return 0;
        }
        offset(self.model, c, d, parent).iter().filter(|&&x| x != 0.0).count() * self.beyond[c]
    }

    /// The slides a joint may take (0 only, for a prismatic one).
    fn options(&self, c: usize) -> &[f64] {
        if self.model.joints[c].kind == JointKind::Revolute { &self.candidates[c] } else { &[0.0] }
    }

    /// The slide of every joint: `below[i][k]`, the least cost of `i`'s subtree with
    /// `i` at its option k, from the tips up, then each joint's best option under its
    /// parent's from the roots down (ties to the smaller slide).
    fn best(&self) -> Vec<f64> {
        let n = self.model.joints.len();
        let children = |i: usize| (i + 1..n).filter(move |&c| self.model.joints[c].parent == Some(i));
        let choose = |below: &[Vec<usize>], c: usize, parent: f64| -> usize {
            let total = |k: usize| below[c][k] + self.cost(c, self.options(c)[k], parent);
            (0..self.options(c).len()).min_by_key(|&k| (total(k), k)).expect("every joint has the option 0")
        };
        let mut below: Vec<Vec<usize>> = vec![Vec::new(); n];
        for i in (0..n).rev() {
            below[i] = self
                .options(i)
                .iter()
                .map(|&d| {
                    children(i)
                        .map(|c| {
                            let k = choose(&below, c, d);
                            below[c][k] + self.cost(c, self.options(c)[k], d)
                        })
                        .sum()
                })
                .collect();
        }
        let mut d = vec![0.0; n];
        for i in 0..n {
            let parent = self.model.joints[i].parent.map_or(0.0, |p| d[p]);
            d[i] = self.options(i)[choose(&below, i, parent)];
        }
        d
    }
}

/// A link's ten standard parameters (m, h = m·c, Ī about the origin) about the point
/// `delta` of its frame instead: h' = h − m δ and
/// Ī' = Ī − 2 (h·δ) E + h δᵀ + δ hᵀ + m ((δ·δ) E − δ δᵀ). Linear in the parameters.
pub(super) fn shift_parameters(p: &[f64; 10], delta: [f64; 3]) -> [f64; 10] {
    let m = p[0];
    let h = [p[1], p[2], p[3]];
    let inertia = [[p[4], p[5], p[6]], [p[5], p[7], p[8]], [p[6], p[8], p[9]]];
    let h_delta: f64 = (0..3).map(|r| h[r] * delta[r]).sum();
    let delta_delta: f64 = (0..3).map(|r| delta[r] * delta[r]).sum();
    let shifted = |r: usize, c: usize| {
        let e = if r == c { 1.0 } else { 0.0 };
        inertia[r][c] - 2.0 * h_delta * e + h[r] * delta[c] + delta[r] * h[c] + m * (delta_delta * e - delta[r] * delta[c])
    };
    [
        m,
        h[0] - m * delta[0],
        h[1] - m * delta[1],
        h[2] - m * delta[2],
        shifted(0, 0),
        shifted(0, 1),
        shifted(0, 2),
        shifted(1, 1),
        shifted(1, 2),
        shifted(2, 2),
    ]
}

impl Slides {
    /// No frame of `model` moved.
    pub(super) fn none(model: &RobotModel) -> Self {
        Slides(vec![0.0; model.joints.len()])
    }

    /// Joint `i`'s new origin in its old frame: dᵢ kᵢ.
    fn origin(&self, model: &RobotModel, i: usize) -> [f64; 3] {
        model.joints[i].axis.map(|x| self.0[i] * x)
    }

    /// A combination Σ k·π'_c of the slid frames' standard parameters (columns
    /// 10·link + k; friction columns beyond) as the same combination of the
    /// description's: π' = S π link by link, with S's columns the shifts of unit vectors.
    pub(super) fn description_parameters(&self, model: &RobotModel, combination: &[(usize, f64)]) -> Vec<(usize, f64)> {
        let inertial = 10 * self.0.len();
        let mut weights: Vec<f64> = vec![0.0; inertial];
        let mut friction = Vec::new();
        for &(c, k) in combination {
            if c >= inertial {
                friction.push((c, k));
                continue;
            }
            let link = c / 10;
            let delta = self.origin(model, link);
            for e in 0..10 {
                let mut unit = [0.0; 10];
                unit[e] = 1.0;
                weights[10 * link + e] += k * shift_parameters(&unit, delta)[c % 10];
            }
        }
        weights
            .into_iter()
            .enumerate()
            .filter(|&(_, w)| w.abs() > COEFFICIENT_EPSILON)
            .chain(friction)
            .collect()
    }
}

/// Coefficients smaller than this after restating are round-off of exact zeros.
const COEFFICIENT_EPSILON: f64 = 1e-12;

#[cfg(test)]
mod tests {
    //! The slides on two shipped arms: the offsets they leave, against what the
    //! geometry allows (values from the URDFs, `robots/*.urdf`).
    use super::*;
    use std::path::Path;

    fn shipped(name: &str) -> RobotModel {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots").join(format!("{name}.toml"));
        fjr_description::load(&path).expect("a shipped description loads")
    }

    fn offsets(model: &RobotModel) -> Vec<[f64; 3]> {
        slide(model).0.joints.iter().map(|j| j.origin.translation).collect()
    }

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12)
    }

    #[test]
    fn intersecting_axes_get_coincident_frames() {
        // The iiwa's axes meet in threes and twos: 1–2–3 at the shoulder, 4–5 at the
        // elbow, 5–6–7 at the wrist. Slid, the frames of 1, 2, 3 coincide, so do 4 and
        // 5, and 6 and 7 (the flange offset goes too): of the URDF's six offsets (each
        // one component) two remain, the upper arm (0.42 m) and the forearm (0.4 m).
        let slid = offsets(&shipped("iiwa14"));
        for joint in [1, 2, 4, 6] {
            assert!(close(slid[joint], [0.0; 3]), "joint {}: {:?}", joint + 1, slid[joint]);
        }
        assert!(close(slid[3], [0.0, 0.0, 0.42]) && close(slid[5], [0.0, 0.0, 0.4]), "{slid:?}");
    }

    #[test]
    fn parallel_axes_lose_their_offsets_along_the_axes() {
        // The UR5's joints 2–4 are parallel (y): the shoulder offset along them goes,
        // the upper arm and forearm keep only their lengths, and the last two frames
        // coincide. Before: r₂ = (0, 0.13585, 0), r₃ = (0, −0.1197, 0.425), r₆ = (0, 0, 0.09465).
        let ur5 = shipped("ur5");
        let slid = offsets(&ur5);
        assert!(close(slid[1], [0.0; 3]), "{:?}", slid[1]);
        assert!(close(slid[2], [0.0, 0.0, 0.425]) && close(slid[3], [0.0, 0.0, 0.39225]), "{slid:?}");
        let nonzero = |r: &[f64; 3]| r.iter().filter(|&&x| x != 0.0).count();
        let before: usize = ur5.joints[1..].iter().map(|j| nonzero(&j.origin.translation)).sum();
        let after: usize = slid[1..].iter().map(nonzero).sum();
        assert!(after < before, "{before} → {after} nonzero offset components");
    }

    #[test]
    fn a_shifted_body_is_the_same_body_about_another_point() {
        // A point mass m at c: h = m c, Ī = m(|c|² E − c cᵀ); about δ it is at c − δ.
        let (m, c, delta) = (2.0, [0.1, -0.2, 0.3], [0.05, 0.4, -0.1]);
        let point = |c: [f64; 3]| {
            let cc: f64 = c.iter().map(|x| x * x).sum();
            let i = |r: usize, s: usize| m * (if r == s { cc } else { 0.0 } - c[r] * c[s]);
            [m, m * c[0], m * c[1], m * c[2], i(0, 0), i(0, 1), i(0, 2), i(1, 1), i(1, 2), i(2, 2)]
        };
        let moved = point([c[0] - delta[0], c[1] - delta[1], c[2] - delta[2]]);
        let shifted = shift_parameters(&point(c), delta);
        assert!(moved.iter().zip(shifted).all(|(a, b)| (a - b).abs() < 1e-12), "{moved:?} vs {shifted:?}");
    }
}

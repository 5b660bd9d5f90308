//! Cutting a description down before its tree is built: joints held fixed at a
//! position (`lock`) and the chain ended at a link (`tip`), as Pinocchio's
//! `buildReducedModel` does. Both act on the description as written, so a locked
//! joint's links are merged into its parent exactly as a fixed joint's are, and a cut
//! removes joints before anything else sees them. Locking a joint that mimic joints
//! follow locks them too, where the coupling puts them.

use std::collections::{HashMap, HashSet};

use crate::error::{DescriptionError, Reason};
use crate::pose::joint_motion;
use crate::raw::{RawKind, RawRobot};
use crate::validate::Checker;

/// How to reduce a description: from its TOML (`lock`, `tip`) or a command line.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Reduction {
    /// Joints held fixed, each at the given position (rad or m; 0 unless given).
    pub lock: Vec<(String, f64)>,
    /// Keep only the joints on the path from the root link to this link.
    pub tip: Option<String>,
}

impl Reduction {
    /// `self` with `other`'s locks added and its tip, if any. A joint locked by both
    /// at different positions, or two different tips, is an error naming both.
    pub fn merged(mut self, other: &Reduction) -> Result<Reduction, Reason> {
        for (name, value) in &other.lock {
            match self.lock.iter().find(|(n, _)| n == name) {
                Some((_, v)) if v != value => {
                    return Err(Reason::Conflict(format!(
                        "joint \"{name}\" is locked at {v} and at {value}"
                    )))
                }
                Some(_) => {}
                None => self.lock.push((name.clone(), *value)),
            }
        }
        match (&self.tip, &other.tip) {
            (Some(a), Some(b)) if a != b => {
                return Err(Reason::Conflict(format!("two tips: \"{a}\" and \"{b}\"")))
            }
            (None, Some(b)) => self.tip = Some(b.clone()),
            _ => {}
        }
        Ok(self)
    }
}

/// Applies `reduction` to `raw`: the tip first (a lock on a joint it removes is an
/// error), then the locks.
pub(crate) fn apply(raw: &mut RawRobot, reduction: &Reduction, check: &Checker) -> Result<(), DescriptionError> {
    if let Some(tip) = &reduction.tip {
        cut_at(raw, tip, check)?;
    }
    for (name, value) in with_followers(raw, &reduction.lock, check)? {
        lock(raw, &name, value, check)?;
    }
    Ok(())
}

/// Keeps the joints on the path from the root to link `tip` and the links they join.
fn cut_at(raw: &mut RawRobot, tip: &str, check: &Checker) -> Result<(), DescriptionError> {
    let element = format!("tip \"{tip}\"");
    if raw.links.iter().all(|l| l.name != tip) {
        return Err(check.invalid(&element, Reason::Conflict(format!("no link is named \"{tip}\""))));
    }
    let parent_joint: HashMap<&str, usize> =
        raw.joints.iter().enumerate().map(|(i, j)| (j.child.as_str(), i)).collect();
    let mut path = HashSet::new();
    let mut links = HashSet::from([tip.to_owned()]);
    let mut link = tip;
    while let Some(&joint) = parent_joint.get(link) {
        if !path.insert(joint) {
            return Err(check.invalid(&format!("joint \"{}\"", raw.joints[joint].name), Reason::Cycle));
        }
        link = raw.joints[joint].parent.as_str();
        links.insert(link.to_owned());
    }
    let mut index = 0;
    raw.joints.retain(|_| {
        index += 1;
        path.contains(&(index - 1))
    });
    raw.links.retain(|l| links.contains(&l.name));
    Ok(())
}

/// Makes movable joint `name` fixed at position `value`.
fn lock(raw: &mut RawRobot, name: &str, value: f64, check: &Checker) -> Result<(), DescriptionError> {
    let element = format!("lock \"{name}\"");
    let value = check.finite(&element, "position", value)?;
    let joint = raw
        .joints
        .iter_mut()
        .find(|j| j.name == name)
        .ok_or_else(|| check.invalid(&element, Reason::UnknownJoint(name.to_owned())))?;
    let RawKind::Movable(kind) = joint.kind else {
        return Err(check.invalid(&element, Reason::Conflict("the joint is fixed already".into())));
    };
    if let Some(l) = joint.limits {
        if !(l.lower..=l.upper).contains(&value) {
            let reason = format!("position {value} is outside the joint's limits [{}, {}]", l.lower, l.upper);
            return Err(check.invalid(&element, Reason::Conflict(reason)));
        }
    }
    joint.origin = joint.origin.compose(&joint_motion(kind, joint.axis, value));
    joint.kind = RawKind::Fixed;
    joint.limits = None;
    joint.viscous_friction = 0.0;
    joint.flexible = None;
    joint.mimic = None;
    Ok(())
}

/// The locks with every joint that follows a locked one (URDF `<mimic>`) added where
/// the coupling puts it; a follower also locked by hand must agree.
fn with_followers(raw: &RawRobot, locks: &[(String, f64)], check: &Checker) -> Result<Vec<(String, f64)>, DescriptionError> {
    let mut all: Vec<(String, f64)> = locks.to_vec();
    let mut next = 0;
    while next < all.len() {
        let (master, value) = all[next].clone();
        next += 1;
        for joint in &raw.joints {
            let Some(m) = joint.mimic.as_ref().filter(|m| m.master == master) else { continue };
            let position = m.multiplier * value + m.offset;
            match all.iter().find(|(n, _)| *n == joint.name) {
                Some((_, given)) if (given - position).abs() > 1e-12 => {
                    let reason = format!(
                        "it follows \"{master}\", which is locked at {value}, so it must be at {position}, not {given}"
                    );
                    return Err(check.invalid(&format!("lock \"{}\"", joint.name), Reason::Conflict(reason)));
                }
                Some(_) => {}
                None => all.push((joint.name.clone(), position)),
            }
        }
    }
    Ok(all)
}

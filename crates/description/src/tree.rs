//! From named links and joints to the model's tree: checks the graph (unique names,
//! existing parents, one parent per link, one root, no cycle), orders the joints
//! depth-first from the root (children in file order) and merges every fixed joint's
//! child link into its parent body, re-parenting its children with composed origins.

use std::collections::{HashMap, HashSet};

use crate::error::{DescriptionError, Reason};
use crate::model::{Joint, JointKind, Mimic, Pose};
use crate::raw::{RawJoint, RawKind, RawMimic, RawRobot};
use crate::validate::Checker;

/// The moving body a link belongs to after merging: the fixed base or a movable joint.
#[derive(Clone, Copy)]
struct Body {
    joint: Option<usize>,
    /// Pose of the link's frame in the body's frame.
    pose: Pose,
}

/// Builds the joints of the model (tree order, fixed joints merged, per-link inertial
/// data in `link_parameters`).
pub(crate) fn build(raw: &RawRobot, check: &Checker) -> Result<Vec<Joint>, DescriptionError> {
    if raw.joints.is_empty() {
        return Err(check.invalid("robot", Reason::NoMovableJoint));
    }
    let links = link_index(raw, check)?;
    let (children, child_link) = children_of(raw, &links, check)?;
    let root = root(raw, check)?;

    let mut joints: Vec<Joint> = Vec::new();
    let mut mimics: Vec<Option<RawMimic>> = Vec::new();
    let mut visited = vec![false; raw.joints.len()];
    let base = Body {
        joint: None,
        pose: Pose::IDENTITY,
    };
    let mut stack: Vec<(usize, Body)> = children[root].iter().rev().map(|&ji| (ji, base)).collect();
    while let Some((ji, parent)) = stack.pop() {
        visited[ji] = true;
        let rj = &raw.joints[ji];
        let origin = parent.pose.compose(&rj.origin);
        let body = match rj.kind {
            RawKind::Fixed => Body {
                joint: parent.joint,
                pose: origin,
            },
            RawKind::Movable(kind) => {
                joints.push(movable(rj, kind, parent.joint, origin));
                mimics.push(rj.mimic.clone());
                Body {
                    joint: Some(joints.len() - 1),
                    pose: Pose::IDENTITY,
                }
            }
        };
        let child = child_link[ji];
        if let (Some(inertia), Some(j)) = (raw.links[child].inertia, body.joint) {
            let params = inertia.transformed(&body.pose).standard_parameters();
            for (p, add) in joints[j].link_parameters.iter_mut().zip(params) {
                *p += add;
            }
        }
        stack.extend(children[child].iter().rev().map(|&cj| (cj, body)));
    }

    if let Some(ji) = visited.iter().position(|v| !v) {
        return Err(check.invalid(&format!("joint \"{}\"", raw.joints[ji].name), Reason::Cycle));
    }
    couple(&mut joints, &mimics, check)?;
    if joints.iter().all(|j| j.mimic.is_some()) {
        return Err(check.invalid("robot", Reason::NoMovableJoint));
    }
    Ok(joints)
}

/// Resolves each mimic joint's master by name; a master that is itself a mimic joint
/// is followed to the joint at the end of the chain, composing the couplings.
fn couple(joints: &mut [Joint], mimics: &[Option<RawMimic>], check: &Checker) -> Result<(), DescriptionError> {
    let index: HashMap<&str, usize> = joints.iter().enumerate().map(|(i, j)| (j.name.as_str(), i)).collect();
    let mut resolved: Vec<Option<Mimic>> = vec![None; joints.len()];
    for (i, raw) in mimics.iter().enumerate() {
        let Some(first) = raw else { continue };
        let element = format!("joint \"{}\" mimic", joints[i].name);
        let (mut multiplier, mut offset) = (first.multiplier, first.offset);
        let mut link = first;
        let mut seen = HashSet::from([i]);
        loop {
            let master = *index.get(link.master.as_str()).ok_or_else(|| {
                let reason = Reason::Conflict(format!(
                    "follows \"{}\", which is not a movable joint of this robot",
                    link.master
                ));
                check.invalid(&element, reason)
            })?;
            if !seen.insert(master) {
                return Err(check.invalid(&element, Reason::Conflict("mimic joints follow each other in a cycle".into())));
            }
            match &mimics[master] {
                None => {
                    resolved[i] = Some(Mimic { master, multiplier, offset });
                    break;
                }
                Some(next) => {
                    // q = k1 (k2 q_m + o2) + o1.
                    offset += multiplier * next.offset;
                    multiplier *= next.multiplier;
                    link = next;
                }
            }
        }
    }
    for (joint, mimic) in joints.iter_mut().zip(resolved) {
        joint.mimic = mimic;
    }
    Ok(())
}

fn movable(rj: &RawJoint, kind: JointKind, parent: Option<usize>, origin: Pose) -> Joint {
    Joint {
        name: rj.name.clone(),
        link: rj.child.clone(),
        parent,
        kind,
        origin,
        axis: rj.axis,
        limits: rj.limits,
        viscous_friction: rj.viscous_friction,
        flexible: rj.flexible,
        mimic: None,
        link_parameters: [0.0; 10],
    }
}

/// Link name → index; rejects duplicate link and joint names.
fn link_index<'r>(
    raw: &'r RawRobot,
    check: &Checker,
) -> Result<HashMap<&'r str, usize>, DescriptionError> {
    let mut links = HashMap::new();
    for (i, link) in raw.links.iter().enumerate() {
        if links.insert(link.name.as_str(), i).is_some() {
            return Err(check.invalid(&format!("link \"{}\"", link.name), Reason::DuplicateName));
        }
    }
    let mut names = HashSet::new();
    for joint in &raw.joints {
        if !names.insert(joint.name.as_str()) {
            return Err(check.invalid(&format!("joint \"{}\"", joint.name), Reason::DuplicateName));
        }
    }
    Ok(links)
}

/// For each link, the joints (file order) of which it is the parent; for each joint, the
/// index of its child link.
fn children_of(
    raw: &RawRobot,
    links: &HashMap<&str, usize>,
    check: &Checker,
) -> Result<(Vec<Vec<usize>>, Vec<usize>), DescriptionError> {
    let mut children = vec![Vec::new(); raw.links.len()];
    let mut child_link = Vec::with_capacity(raw.joints.len());
    let mut parent_joint: HashMap<&str, &str> = HashMap::new();
    for (ji, joint) in raw.joints.iter().enumerate() {
        let element = format!("joint \"{}\"", joint.name);
        let Some(&parent) = links.get(joint.parent.as_str()) else {
            return Err(check.invalid(&element, Reason::MissingParent(joint.parent.clone())));
        };
        let Some(&child) = links.get(joint.child.as_str()) else {
            let reason = Reason::Conflict(format!("child link \"{}\" does not exist", joint.child));
            return Err(check.invalid(&element, reason));
        };
        if let Some(other) = parent_joint.insert(joint.child.as_str(), joint.name.as_str()) {
            let reason = Reason::TwoParents {
                link: joint.child.clone(),
                other: other.to_owned(),
            };
            return Err(check.invalid(&element, reason));
        }
        children[parent].push(ji);
        child_link.push(child);
    }
    Ok((children, child_link))
}

/// The one link that is no joint's child. With none, every joint lies on a cycle.
fn root(raw: &RawRobot, check: &Checker) -> Result<usize, DescriptionError> {
    let child_links: HashSet<&str> = raw.joints.iter().map(|j| j.child.as_str()).collect();
    let roots: Vec<usize> = (0..raw.links.len())
        .filter(|&i| !child_links.contains(raw.links[i].name.as_str()))
        .collect();
    match roots.as_slice() {
        [root] => Ok(*root),
        [] => {
            let name = raw.joints.first().map_or("", |j| j.name.as_str());
            Err(check.invalid(&format!("joint \"{name}\""), Reason::Cycle))
        }
        _ => {
            let names = roots.iter().map(|&i| raw.links[i].name.clone()).collect();
            Err(check.invalid("robot", Reason::Roots(names)))
        }
    }
}

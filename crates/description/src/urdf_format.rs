//! Plain URDF (via `urdf-rs`) into a [`RawRobot`]: links with their `<inertial>`, joints
//! with `<origin>`, `<axis>`, `<limit>` and `<dynamics damping>` (link-side viscous
//! friction; Coulomb `friction` is not modelled and ignored).

use std::path::Path;

use crate::error::{DescriptionError, Reason};
use crate::model::{JointKind, JointLimits};
use crate::raw::{RawJoint, RawKind, RawLink, RawMimic, RawRobot};
use crate::reduce::Reduction;
use crate::toml_format::DEFAULT_GRAVITY;
use crate::validate::Checker;

/// Reads and parses a URDF file.
pub(crate) fn read(path: &Path) -> Result<RawRobot, DescriptionError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| DescriptionError::Io {
        file: file.clone(),
        reason: e.to_string(),
    })?;
    parse(&text, &file)
}

/// Parses URDF text; `file` names it in messages. Gravity is [`DEFAULT_GRAVITY`].
pub(crate) fn parse(text: &str, file: &str) -> Result<RawRobot, DescriptionError> {
    let check = Checker::new(file);
    let robot = urdf_rs::read_from_string(text).map_err(|e| DescriptionError::Syntax {
        file: file.to_owned(),
        element: "robot".to_owned(),
        reason: e.to_string(),
    })?;
    let links = robot
        .links
        .iter()
        .enumerate()
        .map(|(i, link)| convert_link(link, i, &check))
        .collect::<Result<Vec<_>, _>>()?;
    let joints = robot
        .joints
        .iter()
        .enumerate()
        .map(|(i, joint)| convert_joint(joint, i, &check))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(RawRobot {
        name: robot.name,
        gravity: DEFAULT_GRAVITY,
        links,
        joints,
        parameters: Vec::new(),
        scaled_regressor_rows: None,
        default_configuration: None,
        reduction: Reduction::default(),
    })
}

/// A link; an `<inertial>` of zero mass and zero inertia (also urdf-rs's value for an
/// absent element) counts as absent.
fn convert_link(
    link: &urdf_rs::Link,
    index: usize,
    check: &Checker,
) -> Result<RawLink, DescriptionError> {
    check.name(&format!("link #{}", index + 1), &link.name)?;
    let element = format!("link \"{}\" inertial", link.name);
    let inertial = &link.inertial;
    let i = &inertial.inertia;
    let tensor = [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz];
    let inertia = if inertial.mass.value == 0.0 && tensor.iter().all(|&v| v == 0.0) {
        None
    } else {
        let frame = check.pose(&element, *inertial.origin.xyz, *inertial.origin.rpy)?;
        let body = check.inertia(&element, inertial.mass.value, [0.0; 3], tensor)?;
        Some(body.transformed(&frame))
    };
    Ok(RawLink {
        name: link.name.clone(),
        inertia,
    })
}

fn convert_joint(
    joint: &urdf_rs::Joint,
    index: usize,
    check: &Checker,
) -> Result<RawJoint, DescriptionError> {
    use urdf_rs::JointType;
    check.name(&format!("joint #{}", index + 1), &joint.name)?;
    let element = format!("joint \"{}\"", joint.name);
    let (kind, limited) = match joint.joint_type {
        JointType::Revolute => (RawKind::Movable(JointKind::Revolute), true),
        JointType::Continuous => (RawKind::Movable(JointKind::Revolute), false),
        JointType::Prismatic => (RawKind::Movable(JointKind::Prismatic), true),
        JointType::Fixed => (RawKind::Fixed, false),
        JointType::Floating | JointType::Planar | JointType::Spherical => {
            let reason = format!(
                "{:?} joints (only revolute, continuous, prismatic, fixed)",
                joint.joint_type
            );
            return Err(check.invalid(&element, Reason::Unsupported(reason.to_lowercase())));
        }
    };
    let origin = check.pose(
        &format!("{element} origin"),
        *joint.origin.xyz,
        *joint.origin.rpy,
    )?;
    let axis = match kind {
        RawKind::Movable(_) => check.axis(&element, *joint.axis.xyz)?,
        RawKind::Fixed => [0.0, 0.0, 1.0],
    };
    let limits = if limited {
        limits(&joint.limit, &format!("{element} limit"), check)?
    } else {
        None
    };
    let damping = joint.dynamics.as_ref().map_or(0.0, |d| d.damping);
    let viscous_friction =
        check.non_negative(&format!("{element} dynamics"), "damping", damping)?;
    Ok(RawJoint {
        name: joint.name.clone(),
        kind,
        parent: joint.parent.link.clone(),
        child: joint.child.link.clone(),
        origin,
        axis,
        limits,
        viscous_friction,
        flexible: None,
        mimic: joint
            .mimic
            .as_ref()
            .map(|m| mimic(m, &element, check))
            .transpose()?,
    })
}

/// `<mimic joint multiplier? offset?>` (defaults 1 and 0, as in URDF).
fn mimic(m: &urdf_rs::Mimic, element: &str, check: &Checker) -> Result<RawMimic, DescriptionError> {
    let element = format!("{element} mimic");
    check.name(&element, &m.joint)?;
    Ok(RawMimic {
        master: m.joint.clone(),
        multiplier: check.finite(&element, "multiplier", m.multiplier.unwrap_or(1.0))?,
        offset: check.finite(&element, "offset", m.offset.unwrap_or(0.0))?,
    })
}

/// `<limit>`: absent (urdf-rs gives all zeros) or unbounded (URDF ≥ 1.2: ±∞) → `None`;
/// a velocity or effort of 0 or ∞ means "not given".
fn limits(
    l: &urdf_rs::JointLimit,
    element: &str,
    check: &Checker,
) -> Result<Option<JointLimits>, DescriptionError> {
    let absent = [l.lower, l.upper, l.velocity, l.effort]
        .iter()
        .all(|&v| v == 0.0);
    let unbounded = l.lower == f64::NEG_INFINITY && l.upper == f64::INFINITY;
    if absent || unbounded {
        return Ok(None);
    }
    let given = |v: f64| (v != 0.0 && v != f64::INFINITY).then_some(v);
    check
        .limits(
            element,
            l.lower,
            l.upper,
            given(l.velocity),
            given(l.effort),
        )
        .map(Some)
}

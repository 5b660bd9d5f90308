//! The `robots/<name>.toml` format (schema in the crate docs): serde types with
//! `deny_unknown_fields`, and their conversion into a [`RawRobot`].

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use serde::Deserialize;

use crate::dh::Dh;
use crate::error::{DescriptionError, Reason};
use crate::model::{FlexibleJoint, JointKind, JointLimits, LinkInertia, Pose};
use crate::raw::{RawJoint, RawKind, RawLink, RawParameter, RawRobot};
use crate::reduce::Reduction;
use crate::urdf_format;
use crate::validate::Checker;

/// Name of the fixed base link of an inline chain.
const BASE: &str = "base";

/// Gravity when the description gives none (m/s², base frame).
pub(crate) const DEFAULT_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    name: Option<String>,
    gravity: Option<[f64; 3]>,
    urdf: Option<String>,
    #[serde(default)]
    joint: Vec<JointEntry>,
    #[serde(default)]
    overrides: BTreeMap<String, JointData>,
    #[serde(default)]
    parameter: Vec<ParameterEntry>,
    scaled_regressor_rows: Option<Vec<Vec<String>>>,
    /// A configuration file (relative to this one) the robot's runs default to.
    configuration: Option<String>,
    lock: Option<Lock>,
    tip: Option<String>,
    /// Flexible-joint data for every joint that is a coordinate; a joint's own
    /// `flexible` table overrides it key by key.
    flexible: Option<Flexible>,
}

/// `lock = ["j1", …]` (each at 0) or `lock = { j1 = 0.3, … }`.
#[derive(Deserialize)]
#[serde(untagged)]
enum Lock {
    AtZero(Vec<String>),
    At(BTreeMap<String, f64>),
}

impl Lock {
    fn positions(self) -> Vec<(String, f64)> {
        match self {
            Lock::AtZero(names) => names.into_iter().map(|n| (n, 0.0)).collect(),
            Lock::At(positions) => positions.into_iter().collect(),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct JointEntry {
    name: String,
    #[serde(rename = "type")]
    kind: String,
    parent: Option<String>,
    link: String,
    dh: Option<DhEntry>,
    origin: Option<Origin>,
    axis: Option<[f64; 3]>,
    limits: Option<Limits>,
    friction: Option<Friction>,
    flexible: Option<Flexible>,
    inertial: Option<Inertial>,
}

/// The body of `[overrides.<joint>]`: per-joint data a URDF cannot express.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct JointData {
    limits: Option<Limits>,
    friction: Option<Friction>,
    flexible: Option<Flexible>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DhEntry {
    a: f64,
    alpha: f64,
    d: f64,
    theta: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Origin {
    #[serde(default)]
    xyz: [f64; 3],
    #[serde(default)]
    rpy: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Limits {
    lower: f64,
    upper: f64,
    velocity: Option<f64>,
    effort: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Friction {
    viscous: f64,
}

/// Flexible-joint data as written: any subset of the keys, completed from the
/// top-level `[flexible]`; the rotor-side inertia and friction either given or derived
/// from the motor's as J = Jm·G², Fvm = Bm·G² (G = `gear_ratio`).
#[derive(Deserialize, Clone, Default)]
#[serde(deny_unknown_fields)]
struct Flexible {
    stiffness: Option<f64>,
    rotor_inertia: Option<f64>,
    motor_inertia: Option<f64>,
    rotor_friction: Option<f64>,
    motor_friction: Option<f64>,
    gear_ratio: Option<f64>,
    link_encoder_ratio: Option<f64>,
    encoder_counts_per_rev: Option<u32>,
}

impl Flexible {
    /// These keys, with `base`'s where these have none. A rotor value given here hides
    /// a motor value given there, and the other way round.
    fn over(&self, base: &Flexible) -> Flexible {
        let rotor_or_motor = |rotor: Option<f64>, motor: Option<f64>, base_rotor: Option<f64>, base_motor: Option<f64>| {
            if rotor.is_some() || motor.is_some() {
                (rotor, motor)
            } else {
                (base_rotor, base_motor)
            }
        };
        let (rotor_inertia, motor_inertia) =
            rotor_or_motor(self.rotor_inertia, self.motor_inertia, base.rotor_inertia, base.motor_inertia);
        let (rotor_friction, motor_friction) =
            rotor_or_motor(self.rotor_friction, self.motor_friction, base.rotor_friction, base.motor_friction);
        Flexible {
            stiffness: self.stiffness.or(base.stiffness),
            rotor_inertia,
            motor_inertia,
            rotor_friction,
            motor_friction,
            gear_ratio: self.gear_ratio.or(base.gear_ratio),
            link_encoder_ratio: self.link_encoder_ratio.or(base.link_encoder_ratio),
            encoder_counts_per_rev: self.encoder_counts_per_rev.or(base.encoder_counts_per_rev),
        }
    }

    /// The complete, checked data; a missing key is an error naming it.
    fn resolve(&self, element: &str, check: &Checker) -> Result<FlexibleJoint, DescriptionError> {
        let missing = |key: &str| {
            let reason = format!("missing `{key}` (give it in the joint's `flexible` or in the top-level `[flexible]`)");
            check.invalid(element, Reason::Conflict(reason))
        };
        let gear_ratio = self.gear_ratio.ok_or_else(|| missing("gear_ratio"))?;
        let reflected = |rotor: Option<f64>, motor: Option<f64>, name: &str| match (rotor, motor) {
            (Some(_), Some(_)) => {
                let reason = format!("give `rotor_{name}` or `motor_{name}` (reflected as ·gear_ratio²), not both");
                Err(check.invalid(element, Reason::Conflict(reason)))
            }
            (Some(rotor), None) => Ok(rotor),
            (None, Some(motor)) => Ok(check.positive(element, &format!("motor_{name}"), motor)? * gear_ratio * gear_ratio),
            (None, None) => Err(missing(&format!("rotor_{name}` or `motor_{name}"))),
        };
        let flexible = FlexibleJoint {
            stiffness: self.stiffness.ok_or_else(|| missing("stiffness"))?,
            rotor_inertia: reflected(self.rotor_inertia, self.motor_inertia, "inertia")?,
            rotor_friction: reflected(self.rotor_friction, self.motor_friction, "friction")?,
            gear_ratio,
            link_encoder_ratio: self.link_encoder_ratio.ok_or_else(|| missing("link_encoder_ratio"))?,
            encoder_counts_per_rev: self.encoder_counts_per_rev.ok_or_else(|| missing("encoder_counts_per_rev"))?,
        };
        check.flexible(element, flexible)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Inertial {
    mass: f64,
    #[serde(default)]
    com: [f64; 3],
    inertia: Option<Inertia>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Inertia {
    ixx: f64,
    #[serde(default)]
    ixy: f64,
    #[serde(default)]
    ixz: f64,
    iyy: f64,
    #[serde(default)]
    iyz: f64,
    izz: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ParameterEntry {
    name: String,
    value: f64,
    definition: BTreeMap<String, f64>,
}

/// The text of the configuration file `configuration` names (relative to the
/// description at `path`); it must be a TOML table.
fn read_configuration(path: &Path, configuration: &str, check: &Checker) -> Result<String, DescriptionError> {
    let file = path.parent().unwrap_or(Path::new("")).join(configuration);
    let text = std::fs::read_to_string(&file)
        .map_err(|e| DescriptionError::Io { file: file.display().to_string(), reason: e.to_string() })?;
    match text.parse::<toml::Table>() {
        Ok(_) => Ok(text),
        Err(e) => {
            let reason = format!("`configuration` = {configuration:?} is not a TOML table: {}", e.message());
            Err(check.invalid("robot", Reason::Conflict(reason)))
        }
    }
}

/// Parses a TOML description; `path` names the file in messages and anchors `urdf`
/// and `configuration`.
pub(crate) fn parse(text: &str, path: &Path) -> Result<RawRobot, DescriptionError> {
    let file_name = path.display().to_string();
    let check = Checker::new(&file_name);
    let file: File = toml::from_str(text).map_err(|e| syntax(&file_name, text, &e))?;

    let mut raw = match &file.urdf {
        Some(urdf) => {
            if !file.joint.is_empty() {
                let reason =
                    "`[[joint]]` cannot be combined with `urdf`; use `[overrides.<joint>]`";
                return Err(check.invalid("robot", Reason::Conflict(reason.into())));
            }
            let dir = path.parent().unwrap_or(Path::new(""));
            let mut raw = urdf_format::read(&dir.join(urdf))?;
            apply_overrides(&mut raw, &file.overrides, &check)?;
            raw
        }
        None => {
            if !file.overrides.is_empty() {
                let reason =
                    "`overrides` apply to the joints of a `urdf`; give the data in `[[joint]]`";
                return Err(check.invalid("robot", Reason::Conflict(reason.into())));
            }
            let (links, joints) = inline_chain(&file.joint, &check)?;
            RawRobot {
                name: String::new(),
                gravity: DEFAULT_GRAVITY,
                links,
                joints,
                parameters: Vec::new(),
                scaled_regressor_rows: None,
                default_configuration: None,
                reduction: Reduction::default(),
            }
        }
    };
    match file.name {
        Some(name) => raw.name = name,
        None if file.urdf.is_none() => {
            let reason = "missing key `name` (required without `urdf`)";
            return Err(check.invalid("robot", Reason::Conflict(reason.into())));
        }
        None => {}
    }
    if let Some(gravity) = file.gravity {
        raw.gravity = gravity;
    }
    let own: BTreeMap<&str, &Flexible> = file
        .joint
        .iter()
        .filter_map(|j| j.flexible.as_ref().map(|f| (j.name.as_str(), f)))
        .chain(file.overrides.iter().filter_map(|(name, d)| d.flexible.as_ref().map(|f| (name.as_str(), f))))
        .collect();
    resolve_flexible(&mut raw, &own, file.flexible.as_ref(), &check)?;
    raw.scaled_regressor_rows = file.scaled_regressor_rows;
    if let Some(configuration) = &file.configuration {
        raw.default_configuration = Some(read_configuration(path, configuration, &check)?);
    }
    raw.reduction = Reduction {
        lock: file.lock.map(Lock::positions).unwrap_or_default(),
        tip: file.tip,
    };
    raw.parameters = file
        .parameter
        .into_iter()
        .map(|p| RawParameter {
            name: p.name,
            value: p.value,
            definition: p.definition.into_iter().collect(),
        })
        .collect();
    Ok(raw)
}

/// A serde/TOML error located by line: `line N `<text of the line>``.
fn syntax(file: &str, text: &str, err: &toml::de::Error) -> DescriptionError {
    let element = match err.span() {
        Some(span) => {
            let line = text.get(..span.start).unwrap_or("").matches('\n').count();
            let line_text = text.lines().nth(line).unwrap_or("").trim();
            format!("line {} `{line_text}`", line + 1)
        }
        None => "document".to_owned(),
    };
    DescriptionError::Syntax {
        file: file.to_owned(),
        element,
        reason: err.message().trim().to_owned(),
    }
}

fn apply_overrides(
    raw: &mut RawRobot,
    overrides: &BTreeMap<String, JointData>,
    check: &Checker,
) -> Result<(), DescriptionError> {
    for (name, data) in overrides {
        let element = format!("overrides.\"{name}\"");
        let joint = raw
            .joints
            .iter_mut()
            .find(|j| &j.name == name && j.kind != RawKind::Fixed)
            .ok_or_else(|| check.invalid(&element, Reason::UnknownJoint(name.clone())))?;
        let data = joint_data(&data.limits, &data.friction, true, &element, check)?;
        joint.limits = data.limits.or(joint.limits);
        joint.viscous_friction = data.friction.unwrap_or(joint.viscous_friction);
    }
    Ok(())
}

/// Every joint that is a coordinate gets its own `flexible` keys over the top-level
/// `[flexible]`'s; a joint with neither stays rigid. A mimic joint takes none.
fn resolve_flexible(
    raw: &mut RawRobot,
    own: &BTreeMap<&str, &Flexible>,
    all: Option<&Flexible>,
    check: &Checker,
) -> Result<(), DescriptionError> {
    for joint in &mut raw.joints {
        if joint.kind == RawKind::Fixed {
            continue;
        }
        let element = format!("joint \"{}\" flexible", joint.name);
        let given = own.get(joint.name.as_str()).copied();
        if joint.mimic.is_some() {
            if given.is_some() {
                let reason = "a mimic joint has no motor of its own: give `flexible` to the joint it follows";
                return Err(check.invalid(&element, Reason::Conflict(reason.into())));
            }
            continue;
        }
        let merged = match (given, all) {
            (None, None) => continue,
            (Some(f), None) | (None, Some(f)) => f.clone(),
            (Some(f), Some(base)) => f.over(base),
        };
        joint.flexible = Some(merged.resolve(&element, check)?);
    }
    Ok(())
}

/// Checked limits and viscous friction, each `None` when absent (flexible data are
/// resolved once the whole file is read, see [`resolve_flexible`]).
struct Checked {
    limits: Option<JointLimits>,
    friction: Option<f64>,
}

fn joint_data(
    limits: &Option<Limits>,
    friction: &Option<Friction>,
    limits_allowed: bool,
    element: &str,
    check: &Checker,
) -> Result<Checked, DescriptionError> {
    let limits = match limits {
        Some(_) if !limits_allowed => {
            let reason = "only revolute and prismatic joints take `limits`";
            return Err(check.invalid(element, Reason::Conflict(reason.into())));
        }
        Some(l) => Some(check.limits(
            &format!("{element} limits"),
            l.lower,
            l.upper,
            l.velocity,
            l.effort,
        )?),
        None => None,
    };
    let friction = friction
        .as_ref()
        .map(|f| check.non_negative(&format!("{element} friction"), "viscous", f.viscous))
        .transpose()?;
    Ok(Checked { limits, friction })
}

/// One `[[joint]]` entry before its origin is anchored to the parent link's DH frame.
struct Entry {
    /// `origin` still relative to the parent's DH frame (the parent link frame for
    /// non-DH parents).
    joint: RawJoint,
    /// The link's DH frame in its joint frame (identity for non-DH joints).
    tail: Pose,
    link: RawLink,
}

fn inline_chain(
    entries: &[JointEntry],
    check: &Checker,
) -> Result<(Vec<RawLink>, Vec<RawJoint>), DescriptionError> {
    let mut converted: Vec<Entry> = Vec::with_capacity(entries.len());
    for (i, entry) in entries.iter().enumerate() {
        let previous = converted.last().map_or(BASE, |e| e.joint.child.as_str());
        let e = convert_entry(entry, i, previous, check)?;
        converted.push(e);
    }
    let tails: HashMap<&str, Pose> = converted
        .iter()
        .map(|e| (e.joint.child.as_str(), e.tail))
        .collect();
    let mut links = vec![RawLink {
        name: BASE.to_owned(),
        inertia: None,
    }];
    let mut joints = Vec::with_capacity(converted.len());
    for e in &converted {
        let mut joint = e.joint.clone();
        let parent_tail = tails
            .get(joint.parent.as_str())
            .copied()
            .unwrap_or(Pose::IDENTITY);
        joint.origin = parent_tail.compose(&joint.origin);
        joints.push(joint);
    }
    // A link named by two entries is one link with two parents (reported by the tree).
    for e in converted {
        if links.iter().all(|l| l.name != e.link.name) {
            links.push(e.link);
        }
    }
    Ok((links, joints))
}

fn convert_entry(
    entry: &JointEntry,
    index: usize,
    previous: &str,
    check: &Checker,
) -> Result<Entry, DescriptionError> {
    check.name(&format!("joint #{}", index + 1), &entry.name)?;
    let element = format!("joint \"{}\"", entry.name);
    check.name(&format!("{element} link"), &entry.link)?;
    if entry.link == BASE {
        let reason = format!("link name \"{BASE}\" is reserved for the fixed base");
        return Err(check.invalid(&element, Reason::Conflict(reason)));
    }
    let (kind, limits_allowed) = match entry.kind.as_str() {
        "revolute" => (RawKind::Movable(JointKind::Revolute), true),
        "continuous" => (RawKind::Movable(JointKind::Revolute), false),
        "prismatic" => (RawKind::Movable(JointKind::Prismatic), true),
        "fixed" => (RawKind::Fixed, false),
        other => return Err(check.invalid(&element, Reason::UnknownJointType(other.to_owned()))),
    };
    let (head, tail, axis, default_parent) = match (&entry.dh, &entry.origin, &entry.axis) {
        (Some(dh), None, None) => {
            let dh = Dh {
                a: check.finite(&element, "dh.a", dh.a)?,
                alpha: check.finite(&element, "dh.alpha", dh.alpha)?,
                d: check.finite(&element, "dh.d", dh.d)?,
                theta: check.finite(&element, "dh.theta", dh.theta)?,
            };
            let split = dh.split(kind == RawKind::Movable(JointKind::Prismatic));
            (split.head, split.tail, [0.0, 0.0, 1.0], previous)
        }
        (Some(_), _, _) => {
            let reason = "give either `dh` or `origin` + `axis`, not both";
            return Err(check.invalid(&element, Reason::Conflict(reason.into())));
        }
        (None, origin, axis) => {
            let origin = match origin {
                Some(o) => check.pose(&format!("{element} origin"), o.xyz, o.rpy)?,
                None => Pose::IDENTITY,
            };
            let axis = match (axis, kind) {
                (Some(axis), _) => check.axis(&element, *axis)?,
                (None, RawKind::Fixed) => [0.0, 0.0, 1.0],
                (None, RawKind::Movable(_)) => {
                    let reason = "a movable joint needs `dh` or `axis`";
                    return Err(check.invalid(&element, Reason::Conflict(reason.into())));
                }
            };
            (origin, Pose::IDENTITY, axis, BASE)
        }
    };
    if kind == RawKind::Fixed && (entry.friction.is_some() || entry.flexible.is_some()) {
        let reason = "a fixed joint takes no `friction` or `flexible` data";
        return Err(check.invalid(&element, Reason::Conflict(reason.into())));
    }
    let data = joint_data(&entry.limits, &entry.friction, limits_allowed, &element, check)?;
    let inertia = entry
        .inertial
        .as_ref()
        .map(|i| inertial(i, &entry.link, check).map(|body| body.transformed(&tail)))
        .transpose()?;
    let parent = entry.parent.as_deref().unwrap_or(default_parent);
    check.name(&format!("{element} parent"), parent)?;
    Ok(Entry {
        joint: RawJoint {
            name: entry.name.clone(),
            kind,
            parent: parent.to_owned(),
            child: entry.link.clone(),
            origin: head,
            axis,
            limits: data.limits,
            viscous_friction: data.friction.unwrap_or(0.0),
            flexible: None,
            mimic: None,
        },
        tail,
        link: RawLink {
            name: entry.link.clone(),
            inertia,
        },
    })
}

fn inertial(i: &Inertial, link: &str, check: &Checker) -> Result<LinkInertia, DescriptionError> {
    let tensor = i
        .inertia
        .as_ref()
        .map_or([0.0; 6], |t| [t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz]);
    check.inertia(&format!("link \"{link}\" inertial"), i.mass, i.com, tensor)
}

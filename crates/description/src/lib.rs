//! Robot descriptions: `robots/<name>.toml` (inline chain, DH, or a pointer to a URDF)
//! or a plain `.urdf`, parsed and validated into a [`RobotModel`].
//!
//! The model is the one input shared by the symbolic generator (`fjr-codegen`) and the
//! numeric reference dynamics (`fjr-numeric`): a kinematic tree of 1-DOF joints in
//! tree order, each with the inertial data of its child link expressed in the joint
//! frame. Fixed joints are merged into their parent link while loading.
//!
//! Entry points: [`load`] (by extension), [`parse_toml_str`], [`parse_urdf_str`]. Every
//! failure is a [`DescriptionError`] whose message names the file, the element and the
//! reason; no input makes the loader panic.
//!
//! # The TOML format
//!
//! Top level (unknown keys are errors everywhere):
//!
//! | key | meaning |
//! |---|---|
//! | `name` | robot name (required unless `urdf` is given, which supplies a default) |
//! | `gravity` | `[x, y, z]` in the base frame, m/s²; default `[0, 0, -9.81]` |
//! | `urdf` | a URDF file, relative to the TOML file; excludes `[[joint]]` |
//! | `[overrides.<joint>]` | with `urdf`: `limits`, `friction`, `flexible` for a URDF joint |
//! | `[[joint]]` | without `urdf`: the inline tree, one entry per joint, parents first or not |
//! | `[[parameter]]` | lumped (identified) parameters, see below |
//! | `[flexible]` | flexible-joint data for every joint that is a coordinate; a joint's own `flexible` overrides it key by key |
//! | `lock` | `["j1", …]` (each at 0) or `{ j1 = 0.3, … }`: joints held fixed at a position, merged into their parent like fixed joints |
//! | `tip` | a link: keep only the joints on the path from the root to it (everything else, with the links it carries, is dropped) |
//! | `configuration` | a configuration file (relative to the description; `fjr simulate`'s format) that the robot's runs take as their defaults, e.g. the paper's gains for its rig |
//!
//! [`load_reduced`] adds a caller's [`Reduction`] (a command line's `--lock`/`--tip`)
//! to the description's own; locking a joint locks the joints that mimic it where the
//! coupling puts them.
//!
//! URDF `<mimic joint multiplier offset>` joints are coupled to the joint they follow
//! (chains of mimics composed): q = multiplier · q_master + offset. They stay joints of
//! the tree, with their links, but add no coordinate: [`RobotModel::dof`] counts the
//! coordinates, [`RobotModel::joint_coordinates`] gives each joint's coupling, and every
//! joint-space quantity (q, τ, M, friction, flexible data) is per coordinate. A mimic
//! joint takes no `flexible` data (its motor is the master's).
//!
//! A `[[joint]]` entry:
//!
//! | key | meaning |
//! |---|---|
//! | `name`, `link` | joint name; name of its child link (`"base"` is reserved) |
//! | `type` | `"revolute"`, `"continuous"`, `"prismatic"` or `"fixed"` |
//! | `parent` | parent link name or `"base"`; default: the previous entry's link for `dh` joints, `"base"` otherwise |
//! | `dh = { a, alpha, d, theta }` | standard DH; the variable adds to `theta` (revolute) or `d` (prismatic) |
//! | `origin = { xyz, rpy }`, `axis` | instead of `dh`: the joint frame in the parent link frame (URDF convention; parent DH frame if the parent is a DH link) and the axis (normalized) |
//! | `limits = { lower, upper, velocity?, effort? }` | position limits (not for continuous/fixed) |
//! | `friction = { viscous }` | link-side viscous friction (diagonal of Fvl), ≥ 0 |
//! | `flexible = { stiffness, rotor_inertia \| motor_inertia, rotor_friction \| motor_friction, gear_ratio, link_encoder_ratio, encoder_counts_per_rev }` | flexible-joint data, all > 0, any subset over the top-level `[flexible]`; the rotor side is given or derived from the motor's as J = Jm·G², Fvm = Bm·G² (G = `gear_ratio`); a missing key is an error naming it |
//! | `inertial = { mass, com?, inertia? = { ixx, ixy?, ixz?, iyy, iyz?, izz } }` | the child link about its COM: in the joint frame, or for `dh` joints in DH frame i (the frame at the end of DH transform i, as in Corke's toolbox); absent = massless |
//!
//! A `[[parameter]]` entry `{ name, value, definition = { "<link>.<p>" = coefficient, … } }`
//! with `p` one of `m mx my mz ixx ixy ixz iyy iyz izz` (standard parameters about the
//! link's joint-frame origin, see [`InertialParameter`]). With lumped parameters no link
//! may carry inertial data; the model gets [`InertialData::Lumped`] and the minimum-norm
//! realization of the values in [`Joint::link_parameters`].
//!
//! ```toml
//! name = "two_link"
//! gravity = [0.0, 0.0, -9.81]
//!
//! [[joint]]
//! name = "shoulder"
//! type = "revolute"
//! link = "link1"
//! origin = { xyz = [0.0, 0.0, 0.0] }
//! axis = [0.0, 0.0, 1.0]
//! limits = { lower = -1.5708, upper = 1.5708 }
//! friction = { viscous = 0.01 }
//! inertial = { mass = 1.0, com = [0.2, 0.0, 0.0], inertia = { ixx = 1e-4, iyy = 0.01, izz = 0.01 } }
//!
//! [[joint]]
//! name = "elbow"
//! type = "revolute"
//! parent = "link1"
//! link = "link2"
//! dh = { a = 0.3, alpha = 0.0, d = 0.0, theta = 0.0 }
//! ```

mod dh;
pub mod error;
mod lumped;
pub mod model;
mod pose;
mod raw;
mod reduce;
mod toml_format;
mod tree;
mod urdf_format;
mod validate;

use std::path::Path;

pub use error::{DescriptionError, Reason};
pub use model::*;
pub use reduce::Reduction;

use raw::RawRobot;
use validate::Checker;

/// Loads a description, by extension: `.toml` (this crate's format) or `.urdf`.
pub fn load(path: &Path) -> Result<RobotModel, DescriptionError> {
    load_reduced(path, &Reduction::default())
}

/// Loads a description reduced by `extra` (e.g. `--lock`/`--tip` from a command
/// line) on top of the description's own `lock` and `tip`.
pub fn load_reduced(path: &Path, extra: &Reduction) -> Result<RobotModel, DescriptionError> {
    let file = path.display().to_string();
    let raw = match path.extension().and_then(|e| e.to_str()) {
        Some("toml") => {
            let text = std::fs::read_to_string(path).map_err(|e| DescriptionError::Io {
                file: file.clone(),
                reason: e.to_string(),
            })?;
            toml_format::parse(&text, path)?
        }
        Some("urdf") => urdf_format::read(path)?,
        _ => return Err(DescriptionError::UnsupportedFormat { file }),
    };
    assemble(raw, &file, extra)
}

/// Parses TOML text; `path` names the file in messages and anchors a relative `urdf`.
pub fn parse_toml_str(text: &str, path: &Path) -> Result<RobotModel, DescriptionError> {
    let raw = toml_format::parse(text, path)?;
    assemble(raw, &path.display().to_string(), &Reduction::default())
}

/// Parses URDF text; `path` names the file in messages. Gravity is `[0, 0, -9.81]`.
pub fn parse_urdf_str(text: &str, path: &Path) -> Result<RobotModel, DescriptionError> {
    let file = path.display().to_string();
    assemble(urdf_format::parse(text, &file)?, &file, &Reduction::default())
}

/// Reduces the robot, checks it as a whole and builds the model.
fn assemble(mut raw: RawRobot, file: &str, extra: &Reduction) -> Result<RobotModel, DescriptionError> {
    let check = Checker::new(file);
    let reduction = std::mem::take(&mut raw.reduction)
        .merged(extra)
        .map_err(|reason| check.invalid("lock/tip", reason))?;
    reduce::apply(&mut raw, &reduction, &check)?;
    check.name("robot name", &raw.name)?;
    let gravity = check.finite3("robot", "gravity", raw.gravity)?;
    if !raw.parameters.is_empty() {
        if let Some(link) = raw.links.iter().find(|l| l.inertia.is_some()) {
            let element = format!("link \"{}\" inertial", link.name);
            return Err(check.invalid(&element, Reason::InertialWithLumped));
        }
    }
    let mut joints = tree::build(&raw, &check)?;
    let inertial_data = if raw.parameters.is_empty() {
        InertialData::PerLink
    } else {
        InertialData::Lumped(lumped::realize(&raw.parameters, &mut joints, &check)?)
    };
    Ok(RobotModel {
        name: raw.name,
        gravity,
        joints,
        inertial_data,
        scaled_regressor_rows: raw.scaled_regressor_rows,
        default_configuration: raw.default_configuration,
    })
}

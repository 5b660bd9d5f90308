//! Flexible-joint data once for all joints (`[flexible]`), per joint over it key by
//! key, and the rotor side derived from the motor's (J = Jm·G², Fvm = Bm·G²).

use std::path::Path;

use fjr_description::{parse_toml_str, FlexibleJoint, RobotModel};

/// Two revolute joints and a fixed one; `top` goes before the joints, `shoulder` into
/// the first joint's entry.
fn arm(top: &str, shoulder: &str) -> String {
    format!(
        r#"
name = "arm"
{top}
[[joint]]
name = "shoulder"
type = "revolute"
link = "link1"
axis = [0, 0, 1]
inertial = {{ mass = 1.0, com = [0.2, 0, 0] }}
{shoulder}

[[joint]]
name = "elbow"
type = "revolute"
parent = "link1"
link = "link2"
origin = {{ xyz = [0.3, 0, 0] }}
axis = [0, 0, 1]
inertial = {{ mass = 1.0, com = [0.1, 0, 0] }}

[[joint]]
name = "flange"
type = "fixed"
parent = "link2"
link = "tool"
origin = {{ xyz = [0.2, 0, 0] }}
"#
    )
}

fn load(text: &str) -> Result<RobotModel, String> {
    parse_toml_str(text, Path::new("arm.toml")).map_err(|e| e.to_string())
}

fn flexible(model: &RobotModel) -> Vec<FlexibleJoint> {
    model.joints.iter().map(|j| j.flexible.expect("every joint is flexible")).collect()
}

const ALL: &str = "[flexible]\nstiffness = 300.0\nmotor_inertia = 2e-5\nmotor_friction = 1e-4\ngear_ratio = 50.0\nlink_encoder_ratio = 1.0\nencoder_counts_per_rev = 2048";

#[test]
fn one_block_for_all_joints_with_the_rotor_side_derived_from_the_motor() {
    let model = load(&arm(ALL, "")).unwrap();
    for f in flexible(&model) {
        assert_eq!(f.stiffness, 300.0);
        assert!((f.rotor_inertia - 2e-5 * 2500.0).abs() < 1e-15, "J = Jm G²: {}", f.rotor_inertia);
        assert!((f.rotor_friction - 1e-4 * 2500.0).abs() < 1e-15, "Fvm = Bm G²: {}", f.rotor_friction);
        assert_eq!((f.gear_ratio, f.link_encoder_ratio, f.encoder_counts_per_rev), (50.0, 1.0, 2048));
    }
}

#[test]
fn a_joint_overrides_the_block_key_by_key() {
    // The shoulder's own gear ratio changes its reflected inertia; its own rotor inertia
    // (rotor side, not motor side) hides the block's motor inertia.
    let model = load(&arm(ALL, "flexible = { gear_ratio = 100.0, stiffness = 800.0 }")).unwrap();
    let [shoulder, elbow] = flexible(&model)[..] else { panic!("two joints") };
    assert_eq!((shoulder.stiffness, shoulder.gear_ratio), (800.0, 100.0));
    assert!((shoulder.rotor_inertia - 2e-5 * 1e4).abs() < 1e-15, "{}", shoulder.rotor_inertia);
    assert_eq!((elbow.stiffness, elbow.gear_ratio), (300.0, 50.0));
    let own = load(&arm(ALL, "flexible = { rotor_inertia = 0.3 }")).unwrap();
    assert_eq!(flexible(&own)[0].rotor_inertia, 0.3);
    assert!((flexible(&own)[1].rotor_inertia - 0.05).abs() < 1e-15);
}

#[test]
fn without_any_block_a_joint_stays_rigid_and_partial_data_name_what_is_missing() {
    let rigid = load(&arm("", "")).unwrap();
    assert!(rigid.joints.iter().all(|j| j.flexible.is_none()));
    let partial = load(&arm("[flexible]\nstiffness = 1.0\ngear_ratio = 10.0", "")).unwrap_err();
    for part in ["arm.toml", "joint \"shoulder\" flexible", "missing `rotor_inertia` or `motor_inertia`"] {
        assert!(partial.contains(part), "{partial:?} lacks {part:?}");
    }
    let both = load(&arm(ALL, "flexible = { rotor_inertia = 0.3, motor_inertia = 1e-5 }")).unwrap_err();
    assert!(both.contains("give `rotor_inertia` or `motor_inertia`") && both.contains("not both"), "{both}");
    let negative = load(&arm(&ALL.replace("motor_inertia = 2e-5", "motor_inertia = -2e-5"), "")).unwrap_err();
    assert!(negative.contains("`motor_inertia`") && negative.contains("must be positive"), "{negative}");
    let unknown = load(&arm("[flexible]\nstifness = 1.0", "")).unwrap_err();
    assert!(unknown.contains("stifness"), "{unknown}");
}

//! `lock` and `tip`: a locked joint is the fixed joint it stands for, a tip keeps the
//! path to it; mimic joints follow their masters (and are locked with them).

use std::path::Path;

use fjr_description::{load_reduced, parse_toml_str, parse_urdf_str, DescriptionError, Mimic, Reduction, RobotModel};

/// A three-joint arm with a two-finger gripper whose second finger mimics the first.
/// `extra` is appended inside `<robot>`.
fn gripper_arm() -> String {
    let link = |name: &str, mass: f64, x: f64| {
        format!(
            r#"<link name="{name}"><inertial><origin xyz="{x} 0.01 0.02"/><mass value="{mass}"/>
               <inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.02" iyz="0" izz="0.015"/></inertial></link>"#
        )
    };
    let joint = |name: &str, kind: &str, parent: &str, child: &str, xyz: &str, axis: &str, extra: &str| {
        format!(
            r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>
               <origin xyz="{xyz}" rpy="0 0 0"/><axis xyz="{axis}"/>
               <limit lower="-2" upper="2" effort="10" velocity="1"/>{extra}</joint>"#
        )
    };
    [
        r#"<robot name="gripper_arm"><link name="base"/>"#.to_owned(),
        link("l1", 2.0, 0.1),
        link("l2", 1.5, 0.2),
        link("l3", 1.0, 0.05),
        link("finger_a", 0.1, 0.02),
        link("finger_b", 0.1, -0.02),
        joint("j1", "revolute", "base", "l1", "0 0 0.1", "0 0 1", ""),
        joint("j2", "revolute", "l1", "l2", "0 0.1 0.3", "0 1 0", ""),
        joint("j3", "revolute", "l2", "l3", "0.4 0 0", "0 1 0", ""),
        joint("finger_a_joint", "prismatic", "l3", "finger_a", "0.1 0.02 0", "0 1 0", ""),
        joint(
            "finger_b_joint",
            "prismatic",
            "l3",
            "finger_b",
            "0.1 -0.02 0",
            "0 -1 0",
            r#"<mimic joint="finger_a_joint" multiplier="1" offset="0"/>"#,
        ),
        "</robot>".to_owned(),
    ]
    .concat()
}

fn write_urdf(dir: &Path) -> std::path::PathBuf {
    let path = dir.join("gripper_arm.urdf");
    std::fs::write(&path, gripper_arm()).unwrap();
    path
}

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("fjr-reduce-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn lock(names: &[(&str, f64)]) -> Reduction {
    Reduction { lock: names.iter().map(|&(n, v)| (n.to_owned(), v)).collect(), tip: None }
}

fn assert_same_model(a: &RobotModel, b: &RobotModel) {
    assert_eq!(a.joint_names(), b.joint_names());
    for (ja, jb) in a.joints.iter().zip(&b.joints) {
        assert_eq!(ja.parent, jb.parent, "{}", ja.name);
        for (x, y) in ja.link_parameters.iter().zip(&jb.link_parameters) {
            assert!((x - y).abs() < 1e-12, "{}: {:?} vs {:?}", ja.name, ja.link_parameters, jb.link_parameters);
        }
        for (ra, rb) in ja.origin.rotation.iter().flatten().zip(jb.origin.rotation.iter().flatten()) {
            assert!((ra - rb).abs() < 1e-12, "{} rotation", ja.name);
        }
        for (x, y) in ja.origin.translation.iter().zip(&jb.origin.translation) {
            assert!((x - y).abs() < 1e-12, "{} translation", ja.name);
        }
    }
}

#[test]
fn a_mimic_joint_follows_its_master_and_adds_no_coordinate() {
    let model = parse_urdf_str(&gripper_arm(), Path::new("gripper_arm.urdf")).unwrap();
    assert_eq!(model.joints.len(), 5);
    assert_eq!(model.dof(), 4);
    assert_eq!(model.joint_names(), ["j1", "j2", "j3", "finger_a_joint"]);
    let finger_b = &model.joints[4];
    assert_eq!(finger_b.mimic, Some(Mimic { master: 3, multiplier: 1.0, offset: 0.0 }));
    assert_eq!(model.joint_positions(&[0.1, 0.2, 0.3, 0.01]), [0.1, 0.2, 0.3, 0.01, 0.01]);
}

#[test]
fn chained_mimics_compose_and_bad_couplings_are_refused() {
    // finger_c follows finger_b (k = 2, o = 0.1), which follows finger_a (k = 1):
    // q_c = 2 q_a + 0.1.
    let chained = gripper_arm().replace(
        "</robot>",
        r#"<link name="finger_c"/><joint name="finger_c_joint" type="prismatic"><parent link="l3"/><child link="finger_c"/>
           <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
           <mimic joint="finger_b_joint" multiplier="2" offset="0.1"/></joint></robot>"#,
    );
    let model = parse_urdf_str(&chained, Path::new("chained.urdf")).unwrap();
    assert_eq!(model.dof(), 4);
    let positions = model.joint_positions(&[0.0, 0.0, 0.0, 0.01]);
    assert!((positions[5] - 0.12).abs() < 1e-15, "{positions:?}");

    let refused = |text: String, parts: &[&str]| {
        let message = parse_urdf_str(&text, Path::new("bad.urdf")).unwrap_err().to_string();
        for part in parts {
            assert!(message.contains(part), "{message:?} lacks {part:?}");
        }
    };
    refused(
        gripper_arm().replace(r#"mimic joint="finger_a_joint""#, r#"mimic joint="thumb""#),
        &["bad.urdf", "joint \"finger_b_joint\" mimic", "\"thumb\"", "not a movable joint"],
    );
    refused(
        gripper_arm()
            .replace(r#"<mimic joint="finger_a_joint" multiplier="1" offset="0"/>"#, r#"<mimic joint="finger_a_joint"/>"#)
            .replace(
                r#"<axis xyz="0 1 0"/>
               <limit lower="-2" upper="2" effort="10" velocity="1"/></joint><joint name="finger_b_joint""#,
                r#"<axis xyz="0 1 0"/>
               <limit lower="-2" upper="2" effort="10" velocity="1"/><mimic joint="finger_b_joint"/></joint><joint name="finger_b_joint""#,
            ),
        &["mimic", "cycle"],
    );
    refused(
        gripper_arm().replace(r#"multiplier="1""#, r#"multiplier="nan""#),
        &["joint \"finger_b_joint\" mimic", "`multiplier`", "not a finite number"],
    );
}

#[test]
fn a_mimic_joint_takes_no_flexible_data() {
    let dir = scratch("mimic-flexible");
    write_urdf(&dir);
    let path = dir.join("arm.toml");
    let flexible = "{ stiffness = 1, rotor_inertia = 1, rotor_friction = 1, gear_ratio = 1, link_encoder_ratio = 1, encoder_counts_per_rev = 1 }";
    std::fs::write(&path, format!("urdf = \"gripper_arm.urdf\"\n[overrides.finger_b_joint]\nflexible = {flexible}\n")).unwrap();
    let message = fjr_description::load(&path).unwrap_err().to_string();
    assert!(message.contains("finger_b_joint") && message.contains("no motor of its own"), "{message}");
}

#[test]
fn locking_a_master_locks_its_followers_where_the_coupling_puts_them() {
    let dir = scratch("lock-master");
    let path = write_urdf(&dir);
    let held = load_reduced(&path, &lock(&[("finger_a_joint", 0.01)])).unwrap();
    let both = load_reduced(&path, &lock(&[("finger_a_joint", 0.01), ("finger_b_joint", 0.01)])).unwrap();
    assert_eq!(held.joint_names(), ["j1", "j2", "j3"]);
    assert_same_model(&held, &both);
    let message = load_reduced(&path, &lock(&[("finger_a_joint", 0.01), ("finger_b_joint", 0.0)]))
        .unwrap_err()
        .to_string();
    assert!(message.contains("lock \"finger_b_joint\"") && message.contains("must be at 0.01"), "{message}");
}

#[test]
fn a_locked_revolute_joint_is_the_fixed_joint_it_stands_for() {
    // j2 locked at 0.4 rad ≡ j2 written as a fixed joint rotated by 0.4 about its axis y.
    let dir = scratch("lock");
    let path = write_urdf(&dir);
    let locked = load_reduced(&path, &lock(&[("j2", 0.4), ("finger_a_joint", 0.01), ("finger_b_joint", 0.01)])).unwrap();
    let by_hand = gripper_arm()
        .replace(
            r#"<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
               <origin xyz="0 0.1 0.3" rpy="0 0 0"/>"#,
            r#"<joint name="j2" type="fixed"><parent link="l1"/><child link="l2"/>
               <origin xyz="0 0.1 0.3" rpy="0 0.4 0"/>"#,
        )
        .replace(r#"type="prismatic""#, r#"type="fixed""#)
        .replace(r#"<origin xyz="0.1 0.02 0" rpy="0 0 0"/>"#, r#"<origin xyz="0.1 0.03 0" rpy="0 0 0"/>"#)
        .replace(r#"<origin xyz="0.1 -0.02 0" rpy="0 0 0"/>"#, r#"<origin xyz="0.1 -0.03 0" rpy="0 0 0"/>"#)
        .replace(r#"<mimic joint="finger_a_joint" multiplier="1" offset="0"/>"#, "");
    assert_ne!(by_hand, gripper_arm(), "the replacements apply");
    let expected = parse_urdf_str(&by_hand, Path::new("by_hand.urdf")).unwrap();
    assert_eq!(locked.joint_names(), ["j1", "j3"]);
    assert_same_model(&locked, &expected);
    // The gripper's and l2's masses went to the bodies that carry them.
    let mass: f64 = locked.joints.iter().map(|j| j.link_parameters[0]).sum();
    assert!((mass - 4.7).abs() < 1e-12, "all mass kept: {mass}");
}

#[test]
fn a_tip_keeps_the_path_to_it_and_drops_the_rest() {
    let dir = scratch("tip");
    let path = write_urdf(&dir);
    let toml = dir.join("arm.toml");
    std::fs::write(&toml, "urdf = \"gripper_arm.urdf\"\ntip = \"l3\"\n").unwrap();
    let cut = fjr_description::load(&toml).unwrap();
    assert_eq!(cut.joint_names(), ["j1", "j2", "j3"]);
    let gripperless = gripper_arm()
        .split("<joint name=\"finger_a_joint\"")
        .next()
        .unwrap()
        .to_owned()
        + "</robot>";
    let gripperless = gripperless
        .replace(r#"<link name="finger_a">"#, r#"<link name="unused_a">"#)
        .replace(r#"<link name="finger_b">"#, r#"<link name="unused_b">"#);
    // The finger links would be extra roots: drop them from the hand-cut text.
    let gripperless = drop_links(&gripperless, &["unused_a", "unused_b"]);
    let expected = parse_urdf_str(&gripperless, Path::new("cut.urdf")).unwrap();
    assert_same_model(&cut, &expected);
    // The same through the command-line path, and a tip on a finger keeps its joint.
    let finger = load_reduced(&path, &Reduction { lock: vec![], tip: Some("finger_a".into()) }).unwrap();
    assert_eq!(finger.joint_names(), ["j1", "j2", "j3", "finger_a_joint"]);
}

fn drop_links(text: &str, names: &[&str]) -> String {
    let mut out = text.to_owned();
    for name in names {
        let start = out.find(&format!("<link name=\"{name}\">")).unwrap();
        let end = start + out[start..].find("</link>").unwrap() + "</link>".len();
        out.replace_range(start..end, "");
    }
    out
}

#[test]
fn toml_lock_lists_lock_at_zero_and_tables_at_a_position() {
    let dir = scratch("toml-lock");
    write_urdf(&dir);
    let load = |body: &str| {
        let path = dir.join("arm.toml");
        std::fs::write(&path, format!("urdf = \"gripper_arm.urdf\"\n{body}\n")).unwrap();
        fjr_description::load(&path)
    };
    let at_zero = load("lock = [\"finger_a_joint\", \"finger_b_joint\"]").unwrap();
    let at_table = load("lock = { finger_a_joint = 0.0, finger_b_joint = 0.0 }").unwrap();
    assert_eq!(at_zero.joint_names(), ["j1", "j2", "j3"]);
    assert_same_model(&at_zero, &at_table);
    let moved = load("lock = { finger_a_joint = 0.02 }").unwrap();
    assert_ne!(moved.joints[2].link_parameters, at_zero.joints[2].link_parameters, "the position is used");
}

fn reduce_error(reduction: Reduction) -> DescriptionError {
    let dir = scratch("errors");
    let path = write_urdf(&dir);
    load_reduced(&path, &reduction).unwrap_err()
}

#[test]
fn bad_locks_and_tips_name_the_element_and_the_reason() {
    let cases = [
        (lock(&[("nope", 0.0)]), "lock \"nope\"", "unknown joint"),
        (lock(&[("j2", 2.5)]), "lock \"j2\"", "outside the joint's limits"),
        (lock(&[("j2", f64::NAN)]), "lock \"j2\"", "not a finite number"),
        (Reduction { lock: vec![], tip: Some("nowhere".into()) }, "tip \"nowhere\"", "no link is named"),
        (
            Reduction { lock: lock(&[("j3", 0.0)]).lock, tip: Some("l2".into()) },
            "lock \"j3\"",
            "unknown joint",
        ),
        (Reduction { lock: vec![], tip: Some("base".into()) }, "robot", "no movable joint"),
    ];
    for (reduction, element, reason) in cases {
        let message = reduce_error(reduction.clone()).to_string();
        assert!(message.contains("gripper_arm.urdf"), "{message}");
        assert!(message.contains(element), "{reduction:?}: {message:?} lacks {element:?}");
        assert!(message.contains(reason), "{reduction:?}: {message:?} lacks {reason:?}");
    }
}

#[test]
fn a_command_line_reduction_conflicting_with_the_file_is_an_error() {
    let dir = scratch("conflict");
    write_urdf(&dir);
    let path = dir.join("arm.toml");
    std::fs::write(&path, "urdf = \"gripper_arm.urdf\"\ntip = \"l3\"\nlock = { j2 = 0.1 }\n").unwrap();
    let tips = load_reduced(&path, &Reduction { lock: vec![], tip: Some("l2".into()) }).unwrap_err().to_string();
    assert!(tips.contains("two tips") && tips.contains("\"l3\"") && tips.contains("\"l2\""), "{tips}");
    let locks = load_reduced(&path, &lock(&[("j2", 0.2)])).unwrap_err().to_string();
    assert!(locks.contains("locked at 0.1 and at 0.2"), "{locks}");
    // Agreeing additions are fine.
    let same = load_reduced(&path, &lock(&[("j2", 0.1), ("j1", 0.0)])).unwrap();
    assert_eq!(same.joint_names(), ["j3"]);
}

#[test]
fn inline_toml_takes_lock_and_tip_too() {
    let text = r#"
name = "chain"
tip = "link2"
lock = ["shoulder"]
[[joint]]
name = "shoulder"
type = "revolute"
link = "link1"
axis = [0, 0, 1]
inertial = { mass = 1.0, com = [0.2, 0, 0] }
[[joint]]
name = "elbow"
type = "revolute"
parent = "link1"
link = "link2"
origin = { xyz = [0.3, 0, 0] }
axis = [0, 0, 1]
inertial = { mass = 1.0, com = [0.1, 0, 0] }
[[joint]]
name = "wrist"
type = "revolute"
parent = "link2"
link = "link3"
origin = { xyz = [0.3, 0, 0] }
axis = [0, 0, 1]
inertial = { mass = 5.0 }
"#;
    let model = parse_toml_str(text, Path::new("chain.toml")).unwrap();
    assert_eq!(model.joint_names(), ["elbow"]);
    assert!((model.joints[0].link_parameters[0] - 1.0).abs() < 1e-15, "wrist's 5 kg cut away");
}

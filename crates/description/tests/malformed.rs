//! Malformed descriptions: each gives the expected error kind, and the message names the
//! file, the element and the reason.

use std::path::{Path, PathBuf};

use fjr_description::{load, parse_toml_str, parse_urdf_str, DescriptionError, Reason};

const FILE: &str = "bad.toml";

fn toml_error(text: &str) -> DescriptionError {
    match parse_toml_str(text, Path::new(FILE)) {
        Ok(model) => panic!("accepted: {model:?}"),
        Err(e) => e,
    }
}

fn urdf_error(text: &str) -> DescriptionError {
    match parse_urdf_str(text, Path::new("bad.urdf")) {
        Ok(model) => panic!("accepted: {model:?}"),
        Err(e) => e,
    }
}

/// The message contains every one of `parts` (file, element, reason).
fn assert_names(e: &DescriptionError, parts: &[&str]) {
    let message = e.to_string();
    for part in parts {
        assert!(
            message.contains(part),
            "{message:?} does not mention {part:?}"
        );
    }
}

fn reason(e: &DescriptionError) -> &Reason {
    match e {
        DescriptionError::Invalid { reason, .. } => reason,
        other => panic!("not an Invalid error: {other}"),
    }
}

/// A valid two-joint chain with `extra` appended to the first joint's entry.
fn chain(first_joint_extra: &str) -> String {
    format!(
        r#"
name = "test"
[[joint]]
name = "shoulder"
type = "revolute"
link = "link1"
axis = [0, 0, 1]
{first_joint_extra}

[[joint]]
name = "elbow"
type = "revolute"
parent = "link1"
link = "link2"
origin = {{ xyz = [0.3, 0, 0] }}
axis = [0, 0, 1]
"#
    )
}

fn with_inertial(inertial: &str) -> DescriptionError {
    toml_error(&chain(&format!("inertial = {inertial}")))
}

const ELEMENT1: &str = "link \"link1\" inertial";

#[test]
fn valid_chain_loads() {
    let model = parse_toml_str(&chain(""), Path::new(FILE)).expect("valid");
    assert_eq!(model.dof(), 2);
}

#[test]
fn negative_mass() {
    let e = with_inertial("{ mass = -1.0 }");
    assert!(matches!(reason(&e), Reason::NegativeMass(m) if *m == -1.0));
    assert_names(&e, &[FILE, ELEMENT1, "negative"]);
}

#[test]
fn inertia_with_zero_mass() {
    let e = with_inertial("{ mass = 0.0, inertia = { ixx = 1, iyy = 1, izz = 1 } }");
    assert_eq!(reason(&e), &Reason::InertiaWithoutMass);
    assert_names(&e, &[FILE, ELEMENT1, "mass is zero"]);
}

#[test]
fn inertia_not_positive_semidefinite() {
    let e = with_inertial("{ mass = 1.0, inertia = { ixx = 1, iyy = 1, izz = 1, ixy = 2 } }");
    assert!(matches!(reason(&e), Reason::InertiaNotPositive(_)));
    assert_names(&e, &[FILE, ELEMENT1, "not positive semi-definite"]);
}

#[test]
fn inertia_violates_triangle_inequality() {
    let e = with_inertial("{ mass = 1.0, inertia = { ixx = 1, iyy = 1, izz = 3 } }");
    assert!(matches!(reason(&e), Reason::TriangleInequality(_)));
    assert_names(&e, &[FILE, ELEMENT1, "triangle inequality"]);
}

#[test]
fn non_finite_numbers_anywhere() {
    let cases = [
        (chain("inertial = { mass = nan }"), ELEMENT1, "`mass`"),
        (
            chain("inertial = { mass = 1.0, com = [0, inf, 0] }"),
            ELEMENT1,
            "`com[1]`",
        ),
        (
            chain("inertial = { mass = 1.0, inertia = { ixx = 1, iyy = 1, izz = 1, iyz = -inf } }"),
            ELEMENT1,
            "`inertia.iyz`",
        ),
        (
            chain("origin = { xyz = [nan, 0, 0] }"),
            "joint \"shoulder\" origin",
            "`xyz[0]`",
        ),
        (
            chain("friction = { viscous = inf }"),
            "joint \"shoulder\" friction",
            "`viscous`",
        ),
        (
            chain("limits = { lower = -inf, upper = 1 }"),
            "joint \"shoulder\" limits",
            "`lower`",
        ),
        (
            format!("gravity = [0, 0, nan]\n{}", chain("")),
            "robot",
            "`gravity[2]`",
        ),
        (
            chain("").replace("axis = [0, 0, 1]\n\n", "axis = [0, nan, 1]\n\n"),
            "joint \"shoulder\"",
            "`axis[1]`",
        ),
    ];
    for (text, element, field) in cases {
        let e = toml_error(&text);
        assert!(matches!(reason(&e), Reason::NonFinite { .. }), "{e}");
        assert_names(&e, &[FILE, element, field, "not a finite number"]);
    }
    let dh = "name = \"t\"\n[[joint]]\nname = \"j\"\ntype = \"revolute\"\nlink = \"l\"\ndh = { a = 0, alpha = nan, d = 0, theta = 0 }";
    assert_names(
        &toml_error(dh),
        &[FILE, "joint \"j\"", "`dh.alpha`", "not a finite number"],
    );
    let urdf = single_joint_urdf("revolute", "<origin xyz=\"0 NaN 0\"/><axis xyz=\"0 0 1\"/>");
    let e = urdf_error(&urdf);
    assert!(matches!(reason(&e), Reason::NonFinite { .. }));
    assert_names(
        &e,
        &[
            "bad.urdf",
            "joint \"j\" origin",
            "`xyz[1]`",
            "not a finite number",
        ],
    );
}

#[test]
fn zero_axis_rejected_and_other_axes_normalized() {
    let e = toml_error(&chain("").replace("axis = [0, 0, 1]\n\n", "axis = [0, 0, 0]\n\n"));
    assert_eq!(reason(&e), &Reason::ZeroAxis);
    assert_names(&e, &[FILE, "joint \"shoulder\"", "zero length"]);
    let text = chain("").replace("axis = [0, 0, 1]\n\n", "axis = [0, 3, 4]\n\n");
    let model = parse_toml_str(&text, Path::new(FILE)).expect("valid");
    assert_eq!(model.joints[0].axis, [0.0, 0.6, 0.8]);
}

#[test]
fn unknown_joint_type() {
    let e = toml_error(&chain("").replacen("type = \"revolute\"", "type = \"ball\"", 1));
    assert_eq!(reason(&e), &Reason::UnknownJointType("ball".into()));
    assert_names(
        &e,
        &[FILE, "joint \"shoulder\"", "unknown joint type \"ball\""],
    );
}

#[test]
fn missing_and_empty_names() {
    let e = toml_error(&chain("").replacen("name = \"shoulder\"\n", "", 1));
    assert!(matches!(e, DescriptionError::Syntax { .. }));
    assert_names(&e, &[FILE, "line 3 `[[joint]]`", "missing field `name`"]);
    let e = toml_error(&chain("").replacen("name = \"shoulder\"", "name = \"  \"", 1));
    assert_eq!(reason(&e), &Reason::EmptyName);
    assert_names(&e, &[FILE, "joint #1", "name is empty"]);
    let e = toml_error(&chain("").replacen("link = \"link2\"", "link = \"\"", 1));
    assert_names(&e, &[FILE, "joint \"elbow\" link", "name is empty"]);
    let e = toml_error(&chain("").replacen("name = \"test\"", "", 1));
    assert_names(&e, &[FILE, "robot", "missing key `name`"]);
}

#[test]
fn duplicate_joint_and_link_names() {
    let e = toml_error(&chain("").replacen("name = \"elbow\"", "name = \"shoulder\"", 1));
    assert_eq!(reason(&e), &Reason::DuplicateName);
    assert_names(&e, &[FILE, "joint \"shoulder\"", "duplicate name"]);
    let urdf = r#"<robot name="r"><link name="a"/><link name="b"/><link name="b"/>
        <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;
    let e = urdf_error(urdf);
    assert_eq!(reason(&e), &Reason::DuplicateName);
    assert_names(&e, &["bad.urdf", "link \"b\"", "duplicate name"]);
}

#[test]
fn link_with_two_parents() {
    let text = chain("").replacen("link = \"link2\"", "link = \"link1\"", 1);
    let e = toml_error(&text.replacen("parent = \"link1\"", "parent = \"base\"", 1));
    assert!(matches!(reason(&e), Reason::TwoParents { .. }));
    assert_names(
        &e,
        &[
            FILE,
            "joint \"elbow\"",
            "link \"link1\" is already the child of joint \"shoulder\"",
        ],
    );
}

#[test]
fn cycle() {
    // c → d is a valid tree; a → b → a is a cycle hanging off nothing.
    let urdf = r#"<robot name="r"><link name="c"/><link name="d"/><link name="a"/><link name="b"/>
        <joint name="cd" type="continuous"><parent link="c"/><child link="d"/></joint>
        <joint name="ab" type="continuous"><parent link="a"/><child link="b"/></joint>
        <joint name="ba" type="continuous"><parent link="b"/><child link="a"/></joint></robot>"#;
    let e = urdf_error(urdf);
    assert_eq!(reason(&e), &Reason::Cycle);
    assert_names(&e, &["bad.urdf", "joint \"ab\"", "cycle"]);
    let text = chain("").replacen("parent = \"link1\"", "parent = \"link2\"", 1);
    let text = text.replacen(
        "axis = [0, 0, 1]\n\n",
        "axis = [0, 0, 1]\nparent = \"link2\"\n\n",
        1,
    );
    let e = toml_error(&text);
    assert_eq!(reason(&e), &Reason::Cycle);
    assert_names(&e, &[FILE, "joint \"shoulder\"", "cycle"]);
}

#[test]
fn missing_parent_link() {
    let e = toml_error(&chain("").replacen("parent = \"link1\"", "parent = \"nowhere\"", 1));
    assert_eq!(reason(&e), &Reason::MissingParent("nowhere".into()));
    assert_names(
        &e,
        &[
            FILE,
            "joint \"elbow\"",
            "parent link \"nowhere\" does not exist",
        ],
    );
}

#[test]
fn flexible_missing_field_or_not_positive() {
    let full = "stiffness = 1, rotor_inertia = 1, rotor_friction = 1, gear_ratio = 100, link_encoder_ratio = 6.4, encoder_counts_per_rev = 4096";
    let e = toml_error(&chain(&format!(
        "flexible = {{ {} }}",
        full.replace("gear_ratio = 100, ", "")
    )));
    assert!(matches!(reason(&e), Reason::Conflict(_)), "{e}");
    assert_names(&e, &[FILE, "joint \"shoulder\" flexible", "missing `gear_ratio`", "top-level `[flexible]`"]);
    for (field, bad) in [
        ("stiffness = 1", "stiffness = 0"),
        ("rotor_inertia = 1", "rotor_inertia = -2"),
        (
            "encoder_counts_per_rev = 4096",
            "encoder_counts_per_rev = 0",
        ),
    ] {
        let e = toml_error(&chain(&format!(
            "flexible = {{ {} }}",
            full.replace(field, bad)
        )));
        assert!(matches!(reason(&e), Reason::NonPositive { .. }), "{e}");
        let key = bad.split(' ').next().unwrap_or_default();
        assert_names(
            &e,
            &[
                FILE,
                "joint \"shoulder\" flexible",
                &format!("`{key}`"),
                "must be positive",
            ],
        );
    }
}

#[test]
fn unknown_keys() {
    for (extra, key) in [
        ("colour = \"red\"", "colour"),
        ("limits = { lower = 0, upper = 1, speed = 2 }", "speed"),
    ] {
        let e = toml_error(&chain(extra));
        assert!(matches!(e, DescriptionError::Syntax { .. }));
        assert_names(&e, &[FILE, "line 8", &format!("unknown field `{key}`")]);
    }
    let e = toml_error(&format!("wheels = 4\n{}", chain("")));
    assert_names(&e, &[FILE, "line 1 `wheels = 4`", "unknown field `wheels`"]);
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fjr-description-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

#[test]
fn urdf_missing_or_unparseable() {
    let dir = temp_dir("urdf-missing");
    let toml = dir.join("robot.toml");
    std::fs::write(&toml, "urdf = \"nothere.urdf\"\n").expect("write");
    let e = load(&toml).expect_err("missing urdf");
    assert!(matches!(e, DescriptionError::Io { .. }));
    assert_names(&e, &["nothere.urdf", "cannot read file"]);

    let e = load(&dir.join("absent.urdf")).expect_err("missing file");
    assert!(matches!(e, DescriptionError::Io { .. }));
    assert_names(&e, &["absent.urdf", "cannot read file"]);

    let broken = dir.join("broken.urdf");
    std::fs::write(&broken, "<robot name=\"r\"><link name=\"a\"></robot>").expect("write");
    let e = load(&broken).expect_err("broken urdf");
    assert!(matches!(e, DescriptionError::Syntax { .. }));
    assert_names(&e, &["broken.urdf", "robot: "]);

    let e = load(&dir.join("robot.yaml")).expect_err("extension");
    assert!(matches!(e, DescriptionError::UnsupportedFormat { .. }));
    assert_names(&e, &["robot.yaml", "unsupported file extension"]);
    let _ = std::fs::remove_dir_all(dir);
}

fn single_joint_urdf(kind: &str, body: &str) -> String {
    format!(
        r#"<robot name="r"><link name="a"/><link name="b"/>
        <joint name="j" type="{kind}"><parent link="a"/><child link="b"/>{body}</joint></robot>"#
    )
}

#[test]
fn floating_and_planar_joints_unsupported() {
    for kind in ["floating", "planar"] {
        let e = urdf_error(&single_joint_urdf(kind, ""));
        assert!(matches!(reason(&e), Reason::Unsupported(_)));
        assert_names(
            &e,
            &[
                "bad.urdf",
                "joint \"j\"",
                &format!("unsupported: {kind} joints"),
            ],
        );
    }
}

#[test]
fn no_movable_joint() {
    let e = urdf_error(&single_joint_urdf("fixed", ""));
    assert_eq!(reason(&e), &Reason::NoMovableJoint);
    assert_names(&e, &["bad.urdf", "robot", "no movable joint"]);
    let e = toml_error("name = \"t\"\n[[joint]]\nname = \"f\"\ntype = \"fixed\"\nlink = \"l\"\n");
    assert_eq!(reason(&e), &Reason::NoMovableJoint);
    assert_names(&e, &[FILE, "robot", "no movable joint"]);
    let e = urdf_error("<robot name=\"empty\"><link name=\"a\"/></robot>");
    assert_eq!(reason(&e), &Reason::NoMovableJoint);
    assert_names(&e, &["bad.urdf", "robot", "no movable joint"]);
}

#[test]
fn several_root_links() {
    let urdf = r#"<robot name="r"><link name="a"/><link name="b"/><link name="stray"/>
        <joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint></robot>"#;
    let e = urdf_error(urdf);
    assert!(matches!(reason(&e), Reason::Roots(roots) if roots.len() == 2));
    assert_names(&e, &["bad.urdf", "robot", "exactly one root link", "stray"]);
}

const LUMPED: &str = r#"
[[parameter]]
name = "theta1"
value = 0.2
definition = { "link1.izz" = 1.0, "link2.izz" = 1.0 }

[[parameter]]
name = "theta2"
value = 0.1
definition = DEFINITION
"#;

fn lumped_error(definition: &str) -> DescriptionError {
    toml_error(&format!(
        "{}{}",
        chain(""),
        LUMPED.replace("DEFINITION", definition)
    ))
}

#[test]
fn lumped_unknown_link_or_parameter() {
    let e = lumped_error("{ \"link9.izz\" = 1.0 }");
    assert_eq!(reason(&e), &Reason::UnknownLink("link9".into()));
    assert_names(
        &e,
        &[FILE, "parameter \"theta2\"", "unknown link \"link9\""],
    );
    let e = lumped_error("{ \"link2.jzz\" = 1.0 }");
    assert_eq!(reason(&e), &Reason::UnknownParameter("link2.jzz".into()));
    assert_names(
        &e,
        &[
            FILE,
            "parameter \"theta2\"",
            "unknown parameter \"link2.jzz\"",
        ],
    );
    let e = lumped_error("{ \"base.m\" = 1.0 }");
    assert_names(&e, &[FILE, "parameter \"theta2\"", "unknown link \"base\""]);
}

#[test]
fn lumped_rank_deficient() {
    let e = lumped_error("{ \"link1.izz\" = 2.0, \"link2.izz\" = 2.0 }");
    assert_eq!(reason(&e), &Reason::RankDeficient { rank: 1, rows: 2 });
    assert_names(&e, &[FILE, "parameter \"theta2\"", "linearly dependent"]);
}

#[test]
fn lumped_with_inertial_data() {
    let text = format!(
        "{}{}",
        chain("inertial = { mass = 1.0 }"),
        LUMPED.replace("DEFINITION", "{ \"link2.mx\" = 1.0 }")
    );
    let e = toml_error(&text);
    assert_eq!(reason(&e), &Reason::InertialWithLumped);
    assert_names(
        &e,
        &[
            FILE,
            ELEMENT1,
            "not allowed when lumped parameters are given",
        ],
    );
}

#[test]
fn dh_and_origin_both_given() {
    let e = toml_error(&chain("dh = { a = 0, alpha = 0, d = 0, theta = 0 }"));
    assert!(matches!(reason(&e), Reason::Conflict(_)));
    assert_names(&e, &[FILE, "joint \"shoulder\"", "either `dh` or `origin`"]);
}

#[test]
fn limits_reversed() {
    let e = toml_error(&chain("limits = { lower = 1.0, upper = -1.0 }"));
    assert_eq!(
        reason(&e),
        &Reason::LimitsReversed {
            lower: 1.0,
            upper: -1.0
        }
    );
    assert_names(
        &e,
        &[
            FILE,
            "joint \"shoulder\" limits",
            "lower limit 1 exceeds upper limit -1",
        ],
    );
    let e = urdf_error(&single_joint_urdf(
        "revolute",
        r#"<axis xyz="0 0 1"/><limit lower="2" upper="1" effort="1" velocity="1"/>"#,
    ));
    assert!(matches!(reason(&e), Reason::LimitsReversed { .. }));
    assert_names(
        &e,
        &["bad.urdf", "joint \"j\" limit", "exceeds upper limit"],
    );
}

#[test]
fn negative_friction() {
    let e = toml_error(&chain("friction = { viscous = -0.1 }"));
    assert!(matches!(reason(&e), Reason::Negative { .. }));
    assert_names(
        &e,
        &[
            FILE,
            "joint \"shoulder\" friction",
            "`viscous` = -0.1 must not be negative",
        ],
    );
    let e = urdf_error(&single_joint_urdf(
        "continuous",
        r#"<axis xyz="0 0 1"/><dynamics damping="-1"/>"#,
    ));
    assert_names(
        &e,
        &[
            "bad.urdf",
            "joint \"j\" dynamics",
            "`damping` = -1 must not be negative",
        ],
    );
}

#[test]
fn urdf_mode_conflicts() {
    let dir = temp_dir("overrides");
    std::fs::write(
        dir.join("r.urdf"),
        single_joint_urdf("continuous", r#"<axis xyz="0 0 1"/>"#),
    )
    .expect("write");
    let toml = dir.join("r.toml");
    std::fs::write(
        &toml,
        "urdf = \"r.urdf\"\n[overrides.missing]\nfriction = { viscous = 1.0 }\n",
    )
    .expect("write");
    let e = load(&toml).expect_err("unknown joint");
    assert_eq!(reason(&e), &Reason::UnknownJoint("missing".into()));
    assert_names(&e, &["r.toml", "overrides.\"missing\"", "unknown joint"]);
    std::fs::write(
        &toml,
        format!(
            "urdf = \"r.urdf\"\n{}",
            chain("").replacen("name = \"test\"", "", 1)
        ),
    )
    .expect("write");
    let e = load(&toml).expect_err("joint with urdf");
    assert_names(&e, &["r.toml", "robot", "cannot be combined with `urdf`"]);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn continuous_joint_takes_no_limits() {
    let e = toml_error(&chain("limits = { lower = 0, upper = 1 }").replacen(
        "\"revolute\"",
        "\"continuous\"",
        1,
    ));
    assert_names(
        &e,
        &[
            FILE,
            "joint \"shoulder\"",
            "only revolute and prismatic joints take `limits`",
        ],
    );
}

/// A one-joint robot whose description names `configuration`.
fn with_configuration(configuration: &str) -> String {
    format!(
        "name = \"r\"\nconfiguration = {configuration:?}\n[[joint]]\nname = \"j\"\ntype = \"revolute\"\nlink = \"l\"\naxis = [0, 0, 1]\n\
         inertial = {{ mass = 1.0, inertia = {{ ixx = 1.0, iyy = 1.0, izz = 1.0 }} }}\n"
    )
}

#[test]
fn a_named_configuration_is_read_and_a_missing_or_malformed_one_is_named() {
    let dir = std::env::temp_dir().join(format!("fjr-configuration-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("defaults.toml"), "duration = 5.0\n[mb.output]\nkp = 1.0\n").unwrap();
    std::fs::write(dir.join("broken.toml"), "duration = \n").unwrap();
    let description = dir.join("robot.toml");
    let model = parse_toml_str(&with_configuration("defaults.toml"), &description).unwrap();
    assert_eq!(model.default_configuration.as_deref(), Some("duration = 5.0\n[mb.output]\nkp = 1.0\n"));
    let e = parse_toml_str(&with_configuration("absent.toml"), &description).unwrap_err();
    assert!(matches!(e, DescriptionError::Io { .. }), "{e}");
    assert_names(&e, &["absent.toml", "cannot read"]);
    let e = parse_toml_str(&with_configuration("broken.toml"), &description).unwrap_err();
    assert_names(&e, &["robot.toml", "robot", "`configuration` = \"broken.toml\" is not a TOML table"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

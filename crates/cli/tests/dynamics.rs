//! `fjr dynamics` end to end: both engines agree, the JSON has the documented shape,
//! and bad input is a clear error with a non-zero exit.

use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

use serde_json::Value;

fn robot(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots").join(name)
}

fn run(robot: &PathBuf, states: &str, extra: &[&str]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_fjr"))
        .arg("dynamics")
        .arg("--robot")
        .arg(robot)
        .args(["--states", "-"])
        .args(extra)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("fjr runs");
    // fjr may reject its arguments and exit before reading its input.
    if let Err(e) = child.stdin.take().expect("stdin").write_all(states.as_bytes()) {
        assert_eq!(e.kind(), std::io::ErrorKind::BrokenPipe, "writing the states: {e}");
    }
    child.wait_with_output().expect("fjr finishes")
}

fn json(output: &Output) -> Value {
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    serde_json::from_slice(&output.stdout).expect("valid JSON")
}

fn numbers(v: &Value) -> Vec<f64> {
    match v {
        Value::Array(items) => items.iter().flat_map(numbers).collect(),
        Value::Number(x) => vec![x.as_f64().expect("finite")],
        _ => Vec::new(),
    }
}

#[test]
fn engines_agree_and_the_output_has_the_documented_shape() {
    let states = r#"{"states":[{"q":[0.3,-0.5,0.2,1.0,-0.7,0.1],"qd":[0.2,0.1,-0.3,0.4,0.5,-0.6],"qdd":[1.0,-0.5,0.3,0.2,-0.1,0.7]}]}"#;
    let symbolic = json(&run(&robot("ur5.toml"), states, &[]));
    let numeric = json(&run(&robot("ur5.toml"), states, &["--engine", "numeric"]));
    assert_eq!(symbolic["robot"], "ur5");
    assert_eq!(symbolic["n"], 6);
    assert_eq!(symbolic["joint_names"].as_array().map(Vec::len), Some(6));
    let state = &symbolic["states"][0];
    for key in ["q", "qd", "qdd", "M", "C", "g", "tau", "friction", "Yb"] {
        assert!(!state[key].is_null(), "missing {key}");
    }
    for key in ["M", "C", "g", "tau", "friction"] {
        let (a, b) = (numbers(&state[key]), numbers(&numeric["states"][0][key]));
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() <= 1e-9 * y.abs().max(1.0), "{key}: {x} vs {y}");
        }
    }
    // Yb β = τ + friction.
    let beta: Vec<f64> = symbolic["base_parameters"]
        .as_array()
        .expect("base parameters")
        .iter()
        .map(|p| p["value"].as_f64().expect("value"))
        .collect();
    let tau = numbers(&state["tau"]);
    let friction = numbers(&state["friction"]);
    for (i, row) in state["Yb"].as_array().expect("Yb rows").iter().enumerate() {
        let y_beta: f64 = numbers(row).iter().zip(&beta).map(|(y, b)| y * b).sum();
        assert!((y_beta - tau[i] - friction[i]).abs() < 1e-9, "row {i}");
    }
    assert!(numeric.get("base_parameters").is_none());
}

#[test]
fn bad_input_is_a_clear_error() {
    let cases = [
        (r#"{"states":[{"q":[0.3],"qd":[0.2,0.1],"qdd":[1.0,-0.5]}]}"#, "q has 1 entries"),
        (r#"{"states":[{"q":[0.3, 0.1],"qd":[0.2,0.1]}]}"#, "not a valid states file"),
        (r#"{"states":[{"q":[0.3, 1e999],"qd":[0.2,0.1],"qdd":[1.0,-0.5]}]}"#, "not a valid states file"),
    ];
    for (states, expected) in cases {
        let output = run(&robot("quanser_2dof.toml"), states, &[]);
        assert!(!output.status.success());
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(stderr.contains(expected), "{stderr}");
    }
    let missing = run(&robot("missing.toml"), "{}", &[]);
    assert!(!missing.status.success());
    assert!(String::from_utf8_lossy(&missing.stderr).contains("missing.toml"));
}

/// A two-joint arm with a mimic-jointed finger pair on its last link.
const GRIPPER_URDF: &str = r#"<robot name="pincer"><link name="base"/>
<link name="l1"><inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
<link name="l2"><inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
<link name="fa"><inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
<link name="fb"><inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.3 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
<joint name="fa_joint" type="prismatic"><parent link="l2"/><child link="fa"/><origin xyz="0.2 0.01 0"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="1" velocity="1"/></joint>
<joint name="fb_joint" type="prismatic"><parent link="l2"/><child link="fb"/><origin xyz="0.2 -0.01 0"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.04" effort="1" velocity="1"/><mimic joint="fa_joint"/></joint>
</robot>"#;

#[test]
fn a_gripper_arm_is_coupled_and_lock_and_tip_on_the_command_line_reduce_it() {
    let dir = std::env::temp_dir().join(format!("fjr-cli-lock-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = dir.join("pincer.urdf");
    std::fs::write(&urdf, GRIPPER_URDF).unwrap();
    let states = r#"{"states":[{"q":[0.3,-0.5],"qd":[0.2,0.1],"qdd":[1.0,-0.5]}]}"#;

    // As written, the right finger follows the left: 3 coordinates, the coupling stated.
    let coupled = json(&run(&urdf, r#"{"states":[{"q":[0.3,-0.5,0.01],"qd":[0.2,0.1,0.0],"qdd":[1.0,-0.5,0.0]}]}"#, &[]));
    assert_eq!(coupled["joint_names"], serde_json::json!(["j1", "j2", "fa_joint"]));
    assert_eq!(
        coupled["couplings"],
        serde_json::json!([{"joint": "fb_joint", "follows": "fa_joint", "multiplier": 1.0, "offset": 0.0}])
    );

    let locked = json(&run(&urdf, states, &["--lock", "fa_joint=0.02"]));
    let cut = json(&run(&urdf, states, &["--tip", "l2"]));
    assert_eq!(locked["joint_names"], serde_json::json!(["j1", "j2"]));
    assert_eq!(cut["joint_names"], serde_json::json!(["j1", "j2"]));
    // Locking keeps the fingers' mass on l2, cutting drops it: gravity differs.
    let g = |v: &Value| numbers(&v["states"][0]["g"]);
    let (gl, gc) = (g(&locked), g(&cut));
    assert!((gl[1] - gc[1]).abs() > 0.1, "finger mass: {gl:?} vs {gc:?}");

    let bad = run(&urdf, states, &["--lock", "fa_joint=wide"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("position of \"fa_joint\""));
}

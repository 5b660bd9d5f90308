//! End to end, as a new user adds an arm: a 7-DOF arm from a URDF with a
//! mimic-jointed gripper, a locked joint and a tip (`fixtures/arm7_gripper.*`: the
//! iiwa 14 with a two-finger gripper, iiwa_joint_7 locked, the tree cut at the left
//! fingertip).
//!
//! * Default (seconds): the description reduces to the 7 coordinates it should, with
//!   the distal phalanx coupled to `finger_joint`; the generator derives its dynamics
//!   (the interpreter over the derivation agrees with the numeric reference on M and
//!   on Y β = τ) and emits a 7-joint module.
//! * `#[ignore]`d, the whole path (it compiles the new robot and the CLI: minutes on
//!   2 cores, so `.ci/run` runs it as a step of its own after `cargo test
//!   --workspace`): in a copy of the workspace, the description is added to
//!   `robots/`, `cargo xtask codegen` registers it, `cargo build -p fjr` builds it in,
//!   `fjr simulate` converges with each of the five controllers and their
//!   model-derived gains, and `fjr conditions` prints its constants. Run it with
//!   `cargo test -p fjr-e2e -- --ignored`; it prints each step's wall time (with its
//!   own, cold target directory on 2 cores: codegen with building xtask 257 s,
//!   `cargo build -p fjr` 225 s, each 10 s simulation 0.5–0.8 s; 486 s in all).
//!
//! Why the robot is compiled rather than interpreted: `fjr simulate` dispatches over
//! the robots compiled into `fjr-robots` only, and the controllers are generic over
//! a `RigidDynamics<N, P>`/`ScaledRegressor<N, P, S>` with compile-time sizes whose
//! jets (Ṁ, M̈, Ẏ, Ÿ) come from the generated code; the interpreter
//! (`fjr_codegen::numeric`) evaluates M, C, g, Y, Φ but no jets, so it cannot stand
//! in for a robot in a controller. The default part checks everything up to the
//! emitted module; only compiling it is left to the ignored part.

use std::process::Command;

use fjr_codegen::numeric::NumericDynamics;
use fjr_e2e::{copy_tracked_files, fixture, timed, workspace_root};

/// The coordinates the reduction leaves, in tree order.
const COORDINATES: [&str; 7] =
    ["iiwa_joint_1", "iiwa_joint_2", "iiwa_joint_3", "iiwa_joint_4", "iiwa_joint_5", "iiwa_joint_6", "finger_joint"];

fn model() -> fjr_description::RobotModel {
    fjr_description::load(&fixture("arm7_gripper.toml")).expect("the fixture loads")
}

#[test]
fn the_arm_reduces_to_seven_coordinates_with_the_gripper_coupled() {
    let m = model();
    assert_eq!(m.dof(), 7);
    assert_eq!(m.joint_names(), COORDINATES);
    let names: Vec<&str> = m.joints.iter().map(|j| j.name.as_str()).collect();
    // The locked joint is fixed (merged away), the tip drops the right finger.
    assert!(!names.contains(&"iiwa_joint_7") && !names.contains(&"right_finger_joint"), "{names:?}");
    // The distal phalanx follows finger_joint: q = −q_finger.
    let distal = names.iter().position(|n| *n == "left_distal_joint").expect("the mimic joint is kept");
    let c = m.joint_coordinates()[distal];
    assert_eq!((c.coordinate, c.multiplier, c.offset), (6, -1.0, 0.0));
    // Every coordinate carries the flexible-joint data of the description.
    assert!(m.coordinate_joints().all(|j| j.flexible.is_some()));
}

#[test]
fn the_generator_derives_the_arms_dynamics_and_emits_its_module() {
    let m = model();
    let dynamics = fjr_codegen::derive::derive(&m).expect("the derivation succeeds");
    let numeric = NumericDynamics::new(&dynamics);
    let n = m.dof();
    for s in 0..3 {
        let x = |k: usize| 0.3 * ((s * 7 + k) as f64).sin();
        let q: Vec<f64> = (0..n).map(|k| x(k) + if k == 6 { 0.4 } else { 0.0 }).collect();
        let qd: Vec<f64> = (0..n).map(|k| x(k + 3)).collect();
        let qdd: Vec<f64> = (0..n).map(|k| x(k + 5)).collect();
        let e = numeric.evaluate(&dynamics.nominal, &q, &qd, &qd, &qdd);
        let mass = fjr_numeric::mass_matrix(&m, &q);
        let tau = fjr_numeric::inverse_dynamics(&m, &q, &qd, &qdd);
        let scale = mass.amax();
        for i in 0..n {
            for j in 0..n {
                assert!((e.mass[i][j] - mass[(i, j)]).abs() < 1e-9 * scale, "M[{i}][{j}] at sample {s}");
            }
            let y_beta: f64 = e.regressor[i].iter().zip(&dynamics.nominal).map(|(y, b)| y * b).sum::<f64>() - e.friction[i];
            assert!((y_beta - tau[i]).abs() < 1e-8 * (1.0 + tau.amax()), "Yβ − friction vs RNEA, row {i} at sample {s}: {y_beta} vs {}", tau[i]);
        }
    }
    let module = fjr_codegen::project::generate_file(&workspace_root(), &fixture("arm7_gripper.toml")).expect("the module is emitted");
    assert_eq!((module.module.as_str(), module.dof), ("arm7_gripper", 7));
    assert!(module.source.contains("impl RigidDynamics<7,"), "a 7-joint robot module");
}

/// `fjr simulate` with each controller and `fjr conditions` on a freshly added robot.
#[test]
#[ignore = "compiles the new robot and the CLI in a copy of the workspace: minutes"]
fn a_new_arm_from_its_urdf_to_all_five_controllers() {
    let root = workspace_root();
    let work = tempfile::tempdir().unwrap();
    let ws = work.path();
    copy_tracked_files(&root, ws).unwrap();
    for file in ["arm7_gripper.toml", "arm7_gripper.urdf"] {
        std::fs::copy(fixture(file), ws.join("robots").join(file)).unwrap();
    }
    // Its own target directory: the running `cargo test` holds this workspace's.
    let target = root.join("target/e2e");
    let cargo = |args: &[&str]| {
        let mut c = Command::new(env!("CARGO"));
        c.args(args).current_dir(ws).env("CARGO_TARGET_DIR", &target);
        c
    };
    let (_, add) = timed(&mut cargo(&["xtask", "codegen"])).unwrap();
    // The dev profile, as `cargo xtask` builds: the two share every dependency.
    let (_, build) = timed(&mut cargo(&["build", "-p", "fjr"])).unwrap();
    println!("add the robot (cargo xtask codegen): {:.1} s; build fjr: {:.1} s", add.as_secs_f64(), build.as_secs_f64());
    let fjr = target.join("debug/fjr");
    let config = ws.join("arm7.toml");
    std::fs::write(&config, "duration = 10.0\nrms_window = [5.0, 10.0]\n").unwrap();
    for controller in ["MB", "NAC", "DC-BD", "AJTF", "ANN"] {
        let mut c = Command::new(&fjr);
        c.args(["simulate", "--robot", "arm7_gripper", "--controller", controller, "--config"]).arg(&config).arg("--out").arg(ws.join("out")).current_dir(ws);
        let (out, took) = timed(&mut c).unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        println!("{controller}: {:.1} s: {}", took.as_secs_f64(), stdout.lines().take(2).collect::<Vec<_>>().join(" | "));
        assert!(stdout.contains(": converged after"), "{controller} on the new arm: {stdout}");
    }
    let mut c = Command::new(&fjr);
    c.args(["conditions", "--robot", "arm7_gripper"]).current_dir(ws);
    let (out, _) = timed(&mut c).unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}");
    assert!(stdout.contains("Constants of arm7_gripper") && stdout.contains("λmin{M}") && stdout.contains("kC1"), "{stdout}");
}

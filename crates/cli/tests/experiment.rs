//! End-to-end tests of `fjr experiment` and `fjr simulate`, run through the binary with
//! short durations so that each takes seconds.

use std::path::Path;
use std::process::{Command, Output};

fn fjr(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fjr")).args(args).output().expect("the fjr binary runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// A 3 s experiment with an RMS window inside it.
const SHORT: &str = "duration = 3.0\nrms_window = [2.0, 3.0]\n";

fn write(dir: &Path, name: &str, body: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, body).unwrap();
    path.to_str().unwrap().to_string()
}

fn experiment(dir: &Path, config: &str, extra: &[&str]) -> Output {
    let cfg = write(dir, "short.toml", config);
    let out = dir.join("out");
    let mut args = vec!["experiment", "--config", &cfg, "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    fjr(&args)
}

#[test]
fn experiment_writes_report_csvs_and_figures_and_prints_the_table() {
    let dir = tempfile::tempdir().unwrap();
    let o = experiment(dir.path(), SHORT, &[]);
    let stdout = text(&o.stdout);
    assert!(o.status.success(), "{stdout}\n{}", text(&o.stderr));
    for name in ["MB", "DC-BD", "AJTF", "ANN", "NAC"] {
        assert!(stdout.lines().any(|l| l.starts_with(name)), "no row for {name}:\n{stdout}");
    }
    for paper in ["0.0176", "0.1022", "0.0359", "0.0252", "0.0198", "0.0141", "0.0300", "0.0169", "0.0142", "0.0134"] {
        assert!(stdout.contains(paper), "paper value {paper} missing:\n{stdout}");
    }
    assert!(stdout.contains("encoder quantization: ON"), "{stdout}");
    assert!(stdout.contains("average velocity filter"), "{stdout}");
    // The paper's ANN with filtered derivatives diverges (≈ 0.5 s): reported with a time.
    assert!(stdout.contains("diverged at t = "), "{stdout}");
    let exp = dir.path().join("out/experiment");
    let report = std::fs::read_to_string(exp.join("report.md")).unwrap();
    assert!(report.contains("| NAC |") && report.contains("0.0134"), "{report}");
    for f in ["mb.csv", "dcbd.csv", "ajtf.csv", "ann.csv", "nac.csv", "nac_adaptive.csv"] {
        let csv = std::fs::read_to_string(exp.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(csv.starts_with("t,"), "{f}");
    }
    for f in ["fig4_link_positions.png", "fig5_rotor_positions.png", "fig6_torques.png"] {
        let png = std::fs::read(exp.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(png.starts_with(b"\x89PNG"), "{f}");
        assert!(report.contains(f), "report does not link {f}");
    }
}

#[test]
fn experiment_is_deterministic_for_a_seed() {
    let config = format!("{SHORT}[nac.v]\nseed = 5\n[effects]\nsensing = \"rig\"\n[effects.quantization]\n[effects.noise]\nseed = 3\nposition = 1e-5\n");
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    for d in [&a, &b] {
        let o = experiment(d.path(), &config, &[]);
        assert!(o.status.success(), "{}", text(&o.stderr));
    }
    for f in ["mb.csv", "nac.csv", "nac_adaptive.csv", "dcbd.csv"] {
        let x = std::fs::read(a.path().join("out/experiment").join(f)).unwrap();
        let y = std::fs::read(b.path().join("out/experiment").join(f)).unwrap();
        assert!(x == y, "{f} differs between two runs with the same seed");
    }
}

#[test]
fn ideal_experiment_uses_exact_sensing() {
    let dir = tempfile::tempdir().unwrap();
    let o = experiment(dir.path(), SHORT, &["--ideal"]);
    let stdout = text(&o.stdout);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(stdout.contains("encoder quantization: off") && stdout.contains("velocities: exact"), "{stdout}");
    assert!(!stdout.contains("filtered derivatives"), "{stdout}");
}

#[test]
fn malformed_config_is_a_clear_error_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let o = experiment(dir.path(), "[nac]\nv_scal = 0.1\n", &[]);
    let stderr = text(&o.stderr);
    assert!(!o.status.success());
    assert!(stderr.starts_with("error: ") && stderr.contains("v_scal"), "{stderr}");
    let o = experiment(dir.path(), "[mb.output]\nkp0 = [1.0, 2.0, 3.0]\n", &[]);
    let stderr = text(&o.stderr);
    assert!(!o.status.success() && stderr.contains("mb.output.kp0"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn simulate_scara_with_flexible_data_from_the_config_converges() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = write(dir.path(), "scara.toml", "rms_window = [1.0, 2.0]\n[flexible]\nstiffness = [100.0, 100.0, 100.0, 1.0]\nrotor_inertia = [0.1, 0.1, 0.1, 0.01]\nrotor_friction = [0.1, 0.1, 0.1, 0.01]\n");
    let out = dir.path().join("out");
    // Every controller with the gains designed from the SCARA's model (the paper's
    // gains are the rig's only).
    for controller in ["MB", "NAC", "DC-BD", "AJTF", "ANN"] {
        let o = fjr(&["simulate", "--robot", "scara_rrpr", "--controller", controller, "--config", &cfg, "--duration", "2", "--out", out.to_str().unwrap()]);
        let stdout = text(&o.stdout);
        assert!(o.status.success(), "{stdout}\n{}", text(&o.stderr));
        assert!(stdout.contains("converged") && stdout.contains("joint 4"), "{stdout}");
    }
    assert!(out.join("simulate/scara_rrpr_nac/nac.csv").is_file());
}

#[test]
fn simulate_without_flexible_data_names_the_robot() {
    let o = fjr(&["simulate", "--robot", "scara_rrpr", "--controller", "MB", "--duration", "0.1", "--out", "/nonexistent/never"]);
    let stderr = text(&o.stderr);
    assert!(!o.status.success() && stderr.contains("scara_rrpr") && stderr.contains("[flexible]"), "{stderr}");
}

#[test]
fn simulate_unknown_robot_or_controller_is_a_clear_error() {
    let o = fjr(&["simulate", "--robot", "nope", "--controller", "MB"]);
    let stderr = text(&o.stderr);
    assert!(!o.status.success() && stderr.contains("unknown robot \"nope\"") && stderr.contains("quanser_2dof"), "{stderr}");
    let o = fjr(&["simulate", "--robot", "quanser_2dof", "--controller", "PID"]);
    let stderr = text(&o.stderr);
    assert!(!o.status.success() && stderr.contains("invalid value 'PID' for '--controller") && stderr.contains("mb, nac, dc-bd, ajtf, ann"), "{stderr}");
    // Any case, and DC-BD with or without its hyphen.
    let d = tempfile::tempdir().unwrap();
    for name in ["dcbd", "DC-BD", "Dc-Bd"] {
        let o = fjr(&["simulate", "--robot", "quanser_2dof", "--controller", name, "--duration", "0.01", "--out", d.path().to_str().unwrap()]);
        assert!(o.status.success() && text(&o.stdout).contains("DC-BD on quanser_2dof"), "{name}: {}", text(&o.stderr));
    }
}

/// The full default experiment (50 s, the rig's sensing) completes, reports the
/// sensing, and names every controller; for each one the nearest-converging search
/// finds some settings (this checks that a search succeeded, not how well any run
/// tracks).
#[test]
fn experiment_finds_converging_settings_for_every_controller() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("out");
    let o = fjr(&["experiment", "--out", out.to_str().unwrap()]);
    let stdout = text(&o.stdout);
    assert!(o.status.success(), "{}{}", stdout, text(&o.stderr));
    assert!(stdout.contains("average velocity filter") && stdout.contains("encoder quantization: ON"), "{stdout}");
    assert!(!stdout.contains("no converging settings"), "a controller has no converging run:\n{stdout}");
    for name in ["MB", "DC-BD", "AJTF", "ANN", "NAC"] {
        assert!(stdout.contains(name), "missing {name}:\n{stdout}");
    }
}

/// `--log-every K` thins the CSV rows only: the RMS is that of every sample.
#[test]
fn log_every_decimates_the_csv_rows_not_the_simulation() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = write(dir.path(), "short.toml", "rms_window = [0.1, 0.3]\n");
    let run = |every: &str| {
        let out = dir.path().join(format!("out{every}"));
        let mut args = vec!["simulate", "--robot", "quanser_2dof", "--controller", "NAC", "--config", &cfg, "--duration", "0.3"];
        if !every.is_empty() {
            args.extend(["--log-every", every]);
        }
        let o = fjr(&[&args[..], &["--out", out.to_str().unwrap()]].concat());
        assert!(o.status.success(), "{}", text(&o.stderr));
        let run_dir = out.join("simulate/quanser_2dof_nac");
        let rows = |f: &str| std::fs::read_to_string(run_dir.join(f)).unwrap().lines().skip(1).map(str::to_string).collect::<Vec<_>>();
        let rms = text(&o.stdout).lines().find(|l| l.starts_with("RMS")).unwrap().to_string();
        (rms, rows("nac.csv"), rows("nac_adaptive.csv"))
    };
    let (rms1, all, adaptive1) = run("1");
    let (rms7, some, adaptive7) = run("7");
    assert_eq!(rms1, rms7, "the RMS must not depend on --log-every");
    // Samples 0..=300: rows at 0, 7, …, 294 and the last, 300.
    assert_eq!(all.len(), 301);
    assert_eq!(some.len(), 44);
    let t = |row: &String| row.split(',').next().unwrap().parse::<f64>().unwrap();
    assert_eq!(some[1], all[7]);
    assert_eq!(some.last(), all.last());
    assert!((t(&some[43]) - 0.3).abs() < 1e-9);
    // The adaptive log (a row per 10 samples) is already sparser than 7 samples.
    assert_eq!(adaptive1, adaptive7);
    // By default a row per 10 samples: 0, 10, …, 300.
    let (rms_default, default, _) = run("");
    assert_eq!(rms_default, rms1);
    assert_eq!(default.len(), 31);
    assert_eq!(default[1], all[10]);
}

#[test]
fn log_every_zero_is_rejected() {
    for cmd in [&["experiment", "--log-every", "0"][..], &["simulate", "--robot", "quanser_2dof", "--controller", "MB", "--log-every", "0"]] {
        let o = fjr(cmd);
        let stderr = text(&o.stderr);
        assert!(!o.status.success() && stderr.contains("--log-every") && stderr.contains("at least 1"), "{stderr}");
    }
}

/// `[filter]` sets the λ of every filtered derivative: the NAC with the rig's sensing
/// and filtered derivatives diverges with the rig's λ = 10 rad/s and converges with
/// λ = 30 (configs/nac-diagnosis/README.md); bad values are errors naming the key.
#[test]
fn filter_bandwidth_from_the_config_reaches_the_controller() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let base = "rms_window = [7.0, 8.0]\n[nac]\nderivatives = \"filtered\"\n[effects]\nsensing = \"rig\"\n[effects.quantization]\n";
    let nac = |name: &str, filter: &str| {
        let cfg = write(dir.path(), name, &format!("{base}{filter}"));
        fjr(&["simulate", "--robot", "quanser_2dof", "--controller", "NAC", "--config", &cfg, "--duration", "8", "--out", out.to_str().unwrap()])
    };
    let rig = nac("rig.toml", "");
    assert!(rig.status.success() && text(&rig.stdout).contains("diverged"), "{}", text(&rig.stdout));
    let wide = nac("wide.toml", "[filter]\nlambda = 30.0\n");
    assert!(wide.status.success() && text(&wide.stdout).contains("converged"), "{}", text(&wide.stdout));
    let bad = nac("bad.toml", "[filter]\nlambda = -1.0\n");
    assert!(!bad.status.success() && text(&bad.stderr).contains("lambda"), "{}", text(&bad.stderr));
    let unknown = nac("unknown.toml", "[filter]\ndiscretization = \"euler\"\n");
    assert!(!unknown.status.success() && text(&unknown.stderr).contains("euler"), "{}", text(&unknown.stderr));
}

/// The five controllers, as `--controller` names them.
const CONTROLLERS: [&str; 5] = ["MB", "NAC", "DC-BD", "AJTF", "ANN"];

/// `configs/arms/ROBOT.toml` (the arm's illustrative flexible-joint data) with its
/// run length and RMS window replaced by `duration` and [duration/2, duration].
fn arm_config(dir: &Path, robot: &str, duration: f64) -> String {
    let arms = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/arms").join(format!("{robot}.toml"));
    let body: String = std::fs::read_to_string(&arms)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with("duration") && !l.starts_with("rms_window"))
        .map(|l| format!("{l}\n"))
        .collect();
    write(dir, &format!("{robot}.toml"), &format!("duration = {duration}\nrms_window = [{}, {duration}]\n{body}", duration / 2.0))
}

/// The largest per-joint RMS `fjr simulate` printed, or `None` if it printed none
/// (a diverged run prints "n/a").
fn largest_rms(stdout: &str) -> Option<f64> {
    let line = stdout.lines().find(|l| l.starts_with("RMS of"))?;
    let values: Vec<f64> = line.split("joint ").skip(1).filter_map(|j| j.split(": ").nth(1)?.trim_end_matches([',', ' ']).parse().ok()).collect();
    (!values.is_empty()).then(|| values.into_iter().fold(0.0, f64::max))
}

/// Runs `controller` on `robot` with no gains configured: `Ok(largest RMS)` when the
/// run converged, `Err(what it printed)` when it failed or diverged.
fn simulate_arm(dir: &Path, robot: &str, controller: &str, duration: f64) -> Result<f64, String> {
    simulate_arm_with(dir, robot, controller, duration, "")
}

/// The rig's sensing on an arm: the average velocity filter (71)–(73) and the rig's
/// encoders (4096 lines ×4, links 6.4:1), every motor at 100:1 — the arms' descriptions
/// have no encoder data, so the configuration gives them.
const RIG_SENSING: &str =
    "[effects]\nsensing = \"rig\"\n[effects.quantization]\ncounts_per_rev = 4096\nlink_ratio = 6.4\nmotor_ratio = 100.0\n";

/// [`simulate_arm`] with `extra` appended to the arm's configuration.
fn simulate_arm_with(dir: &Path, robot: &str, controller: &str, duration: f64, extra: &str) -> Result<f64, String> {
    let cfg = arm_config(dir, robot, duration);
    std::fs::write(&cfg, format!("{}{extra}", std::fs::read_to_string(&cfg).unwrap())).unwrap();
    let out = dir.join("out");
    let o = fjr(&["simulate", "--robot", robot, "--controller", controller, "--config", &cfg, "--log-every", "1000", "--out", out.to_str().unwrap()]);
    let (stdout, stderr) = (text(&o.stdout), text(&o.stderr));
    match largest_rms(&stdout) {
        Some(rms) if o.status.success() && stdout.contains(": converged after") => Ok(rms),
        _ => Err(format!("{stdout}{stderr}")),
    }
}

/// Every controller with its model-derived default gains on the four arms it has a
/// design for, 1 s runs (the former generic MB/NAC gains and AJTF's rig ρ diverged
/// within 3–12 ms on the stiff arms). At 1 s the NAC's adaptation is still in its
/// transient (up to 0.29 rad on the SCARA), the others below 0.1 rad (DC-BD's SCARA
/// wrist 0.08). The PUMA 560 runs slowly (its light wrist needs many plant substeps):
/// its four runs are in the ignored full table below; here only MB's refusal.
#[test]
fn every_controller_converges_on_the_arms_with_its_designed_gains() {
    let dir = tempfile::tempdir().unwrap();
    for robot in ["scara_rrpr", "gripper_arm", "ur5", "iiwa14"] {
        for controller in CONTROLLERS {
            let rms = simulate_arm(dir.path(), robot, controller, 1.0).unwrap_or_else(|e| panic!("{controller} on {robot}:\n{e}"));
            let bound = if controller == "NAC" { 0.5 } else { 0.1 };
            assert!(rms < bound, "{controller} on {robot}: RMS {rms} rad over 0.5–1 s");
        }
    }
}

#[test]
fn mb_without_a_design_names_the_joint_and_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let e = simulate_arm(dir.path(), "puma560", "MB", 1.0).unwrap_err();
    assert!(e.contains("puma560") && e.contains("no MB gains can be designed") && e.contains("joint 6") && e.contains("over the loop's 1.0 ms delay"), "{e}");
    // Given every output gain, MB runs without the design.
    let cfg = arm_config(dir.path(), "puma560", 0.01);
    let gains = "[mb.output]\nkp0 = 1.0\nkp = 1.0\nkd = 0.1\nalpha1 = 1.0\nalpha2 = 10.0\nbeta1 = 1.0\nbeta2 = 1.0\n";
    std::fs::write(&cfg, format!("{}{gains}", std::fs::read_to_string(&cfg).unwrap())).unwrap();
    let o = fjr(&["simulate", "--robot", "puma560", "--controller", "MB", "--config", &cfg, "--out", dir.path().join("out").to_str().unwrap()]);
    assert!(o.status.success() && text(&o.stdout).contains("MB on puma560"), "{}{}", text(&o.stdout), text(&o.stderr));
}

/// With the rig's sensing the design slows the loops for the average filter's 4.5 ms
/// lag: before, AJTF and ANN diverged on the UR5 within 0.2 s and MB within 0.1 s.
/// Where the lag outruns a wrist's link friction (the iiwa 14's joint 7) AJTF and ANN
/// are refused with the joint and the reason; with exact velocities the same arm runs.
#[test]
fn the_design_leaves_room_for_the_rigs_velocity_filter() {
    let dir = tempfile::tempdir().unwrap();
    for controller in ["MB", "AJTF", "ANN", "DC-BD"] {
        let rms = simulate_arm_with(dir.path(), "ur5", controller, 1.0, RIG_SENSING).unwrap_or_else(|e| panic!("{controller} on ur5 with the rig's sensing:\n{e}"));
        assert!(rms < 0.1, "{controller} on ur5 with the rig's sensing: RMS {rms} rad over 0.5–1 s");
    }
    for controller in ["AJTF", "ANN"] {
        let e = simulate_arm_with(dir.path(), "iiwa14", controller, 0.01, RIG_SENSING).unwrap_err();
        assert!(e.contains(&format!("no {controller} gains can be designed with this velocity signal")) && e.contains("joint 7") && e.contains("4.5 ms lag"), "{e}");
        assert!(simulate_arm_with(dir.path(), "iiwa14", controller, 0.01, "").is_ok(), "{controller} on iiwa14 with exact velocities");
    }
    // Given every gain the design would default, the refusal does not stand (as MB's).
    let ajtf = "[ajtf]\nk_ld = 1.0\nk_tau_d = 0.001\nlambda = 1.0\nlambda_tau = 10.0\ngamma2 = 0.01\nlower = -1e3\nupper = 1e3\nrho = 0.001\neps2 = 0.001\n";
    let ann = "[ann]\nk = [1e4, 4e3, 600.0, 40.0]\nq = [1000.0, 10.0, 10.0, 10.0]\ngamma_phi = 5.0\ngamma_psi = 0.01\ncentres = 0.0\nwidth2 = 10.0\ndelta = 0.01\n";
    for (controller, gains) in [("AJTF", ajtf), ("ANN", ann)] {
        let run = simulate_arm_with(dir.path(), "iiwa14", controller, 0.01, &format!("{RIG_SENSING}{gains}"));
        // It runs (a run that ends in divergence prints its result line; an error, "error: …").
        assert!(run.is_ok() || run.as_ref().is_err_and(|e| e.starts_with(&format!("{controller} on iiwa14: "))), "{controller}: {run:?}");
    }
}

/// With the rig's velocity filter the designed NAC pumps the UR5's coupled spring mode
/// (the run diverged at 0.48 s): the design is refused with the growing mode, the same
/// design with exact velocities runs, and `fjr simulate` prints the loop's largest
/// eigenvalue at rest.
#[test]
fn the_nac_is_refused_where_its_sampled_loop_grows() {
    let dir = tempfile::tempdir().unwrap();
    let e = simulate_arm_with(dir.path(), "ur5", "NAC", 0.01, RIG_SENSING).unwrap_err();
    assert!(e.contains("no NAC gains can be designed with this velocity signal") && e.contains("the sampled loop linearized at rest") && e.contains("rad/s growing"), "{e}");
    let cfg = arm_config(dir.path(), "ur5", 0.01);
    let o = fjr(&["simulate", "--robot", "ur5", "--controller", "NAC", "--config", &cfg, "--out", dir.path().join("out").to_str().unwrap()]);
    let stdout = text(&o.stdout);
    assert!(o.status.success(), "{stdout}{}", text(&o.stderr));
    let line = stdout.lines().find(|l| l.starts_with("sampled loop linearized at rest (4 configurations along the reference): largest |λ| = ")).unwrap_or_else(|| panic!("{stdout}"));
    assert!(line.contains("no mode grows") || line.contains("every mode decays"), "{line}");
}

/// The table of docs/gains.md: 20 s, RMS over 10–20 s, every arm × controller.
/// About a minute on a free core (the PUMA 560's four runs are most of it; 60 s
/// measured): `cargo test -p fjr --test experiment -- --ignored`.
#[test]
#[ignore = "the full 20 s table: about a minute"]
fn designed_gains_table_on_every_arm() {
    let dir = tempfile::tempdir().unwrap();
    let mut failed = Vec::new();
    for robot in ["scara_rrpr", "gripper_arm", "ur5", "iiwa14", "puma560"] {
        for controller in CONTROLLERS {
            let result = simulate_arm(dir.path(), robot, controller, 20.0);
            println!("{robot} {controller}: {}", result.as_ref().map_or_else(|e| e.lines().next().unwrap_or("").to_string(), |r| format!("{r:.2e}")));
            // MB has no design on the PUMA 560 (mb_without_a_design_names_the_joint_and_the_reason).
            if result.is_err() != (robot == "puma560" && controller == "MB") {
                failed.push(format!("{controller} on {robot}"));
            }
        }
    }
    assert!(failed.is_empty(), "unexpected results: {failed:?}");
}

/// The rig-sensing table of docs/gains.md: every run converges or is refused with a
/// reason, except the one the design does not yet hold (the NAC on the gripper arm,
/// listed there), and the three the sampled-loop check refuses are refused.
#[test]
#[ignore = "the full 20 s table with the rig's sensing: about a minute"]
fn designed_gains_table_on_every_arm_with_the_rigs_sensing() {
    const OPEN: [(&str, &str); 1] = [("gripper_arm", "NAC")];
    const GROWING: [(&str, &str); 3] = [("gripper_arm", "MB"), ("ur5", "NAC"), ("iiwa14", "NAC")];
    let dir = tempfile::tempdir().unwrap();
    let mut failed = Vec::new();
    for robot in ["scara_rrpr", "gripper_arm", "ur5", "iiwa14", "puma560"] {
        for controller in CONTROLLERS {
            let result = simulate_arm_with(dir.path(), robot, controller, 20.0, RIG_SENSING);
            println!("{robot} {controller}: {}", result.as_ref().map_or_else(|e| e.lines().next().unwrap_or("").to_string(), |r| format!("{r:.2e}")));
            let refused = result.as_ref().is_err_and(|e| e.contains("gains can be designed"));
            if result.is_err() && !refused && !OPEN.contains(&(robot, controller)) {
                failed.push(format!("{controller} on {robot}"));
            }
            let grows = result.as_ref().is_err_and(|e| e.contains("the sampled loop linearized at rest") && e.contains("rad/s growing"));
            if grows != GROWING.contains(&(robot, controller)) {
                failed.push(format!("{controller} on {robot}: sampled-loop check {}", if grows { "refused" } else { "did not refuse" }));
            }
        }
    }
    assert!(failed.is_empty(), "unexpected results: {failed:?}");
}

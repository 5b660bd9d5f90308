//! Tests of the readings of the comparison controllers and of the rig's data that
//! `MISPRINTS.md` lists (those on the controllers' steps are in
//! `crates/controller/tests/equations.rs`), and the check that every entry of
//! `MISPRINTS.md` names tests that exist and run.

use fjr_controller::{lyapunov_companion, AjtfGains, AnnGains, Measurement, RobotModel};
use fjr_plant::sensing::DEFAULT_QUADRATURE;
use fjr_plant::{Encoder, FlexibleJointModel, RobotParameters, JointState};
use fjr_robots::{Jet, JointVector, RigidDynamics};
use fjr_verification::rig::{beta, flexible, Rig};
use fjr_verification::rounds_to;
use nalgebra::{SMatrix, SVector, Vector4};
use std::path::Path;

type V2d = SVector<f64, 2>;

/// The `## ` entries of `MISPRINTS.md`: heading and the `path::name` of each `Test:` line.
fn entries(text: &str) -> Vec<(String, Vec<String>)> {
    let mut out: Vec<(String, Vec<String>)> = Vec::new();
    for line in text.lines() {
        if let Some(heading) = line.strip_prefix("## ") {
            out.push((heading.to_string(), Vec::new()));
        } else if let Some(test) = line.strip_prefix("Test: `").and_then(|t| t.strip_suffix('`')) {
            out.last_mut().unwrap_or_else(|| panic!("{line} before any entry")).1.push(test.to_string());
        } else {
            assert!(!line.starts_with("Test:"), "malformed {line}");
        }
    }
    out
}

/// The attributes directly above `fn name(` in `source` (doc comments skipped), or
/// `None` if there is no such function or more than one.
fn attributes_of(source: &str, name: &str) -> Option<Vec<String>> {
    let lines: Vec<&str> = source.lines().collect();
    let header = format!("fn {name}(");
    let mut at = lines.iter().enumerate().filter(|(_, l)| l.trim_start().starts_with(&header)).map(|(i, _)| i);
    let i = at.next()?;
    if at.next().is_some() {
        return None;
    }
    let above = lines[..i].iter().rev().map(|l| l.trim()).take_while(|l| l.starts_with("#[") || l.starts_with("//"));
    Some(above.filter(|l| l.starts_with("#[")).map(str::to_string).collect())
}

/// Whether `file` (relative to the workspace root) is compiled as a test: directly
/// in a `tests/` directory, or a module `mod x;` of a `tests/<dir>/main.rs`.
fn is_test_target(root: &Path, file: &str) -> bool {
    let path = Path::new(file);
    let parent = path.parent().expect("a file in a directory");
    if parent.file_name().is_some_and(|d| d == "tests") {
        return true;
    }
    let main = root.join(parent).join("main.rs");
    let module = path.file_stem().and_then(|m| m.to_str()).expect("a file name");
    parent.parent().and_then(Path::file_name).is_some_and(|d| d == "tests")
        && std::fs::read_to_string(main).is_ok_and(|m| m.lines().any(|l| l.trim() == format!("mod {module};")))
}

/// Whether `cargo xtask verify --full` runs fjr-verification's ignored tests.
fn xtask_runs_ignored(root: &Path) -> bool {
    let xtask = std::fs::read_to_string(root.join("xtask/src/verify.rs")).expect("xtask/src/verify.rs");
    xtask.contains("\"fjr-verification\"") && xtask.contains("\"--include-ignored\"")
}

/// Every entry of `MISPRINTS.md` names at least one test; each named test exists once
/// in its file, is a `#[test]` in a test target, and is not `#[ignore]`d — except in
/// `verification/`, whose ignored tests `cargo xtask verify --full` runs
/// (`--include-ignored`).
#[test]
fn misprints_entries_name_existing_tests() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let text = std::fs::read_to_string(root.join("verification/MISPRINTS.md")).expect("MISPRINTS.md exists");
    let entries = entries(&text);
    assert!(entries.len() >= 20, "{} entries", entries.len());
    for (heading, tests) in &entries {
        assert!(!tests.is_empty(), "entry \"{heading}\" names no test");
        for test in tests {
            let (file, name) = test.split_once("::").unwrap_or_else(|| panic!("malformed Test: {test}"));
            let source = std::fs::read_to_string(root.join(file)).unwrap_or_else(|_| panic!("{file} missing"));
            assert!(is_test_target(&root, file), "{file} is not compiled as a test");
            let attributes = attributes_of(&source, name).unwrap_or_else(|| panic!("{file}: no single fn {name}"));
            assert!(attributes.iter().any(|a| a == "#[test]"), "{file}::{name} is not a #[test]: {attributes:?}");
            let ignored = attributes.iter().any(|a| a.starts_with("#[ignore"));
            assert!(!ignored || (file.starts_with("verification/") && xtask_runs_ignored(&root)), "{file}::{name} is ignored and no `cargo xtask verify` runs it");
        }
    }
}

/// The meta-test's parsing: a test that is not a `#[test]`, an ignored one and a
/// missing one are told apart.
#[test]
fn attributes_are_read_from_the_lines_above_the_function() {
    let source = "/// doc\n#[test]\nfn a() {}\n\n#[test]\n#[ignore = \"long\"]\n/// doc\nfn b() {}\nfn c() {}\n";
    assert_eq!(attributes_of(source, "a"), Some(vec!["#[test]".to_string()]));
    assert_eq!(attributes_of(source, "b").map(|a| a.len()), Some(2));
    assert_eq!(attributes_of(source, "c"), Some(vec![]));
    assert_eq!(attributes_of(source, "d"), None);
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    assert!(is_test_target(&root, "crates/controller/tests/runner/mb.rs"));
    assert!(!is_test_target(&root, "crates/controller/tests/runner/nonexistent.rs"));
    assert!(!is_test_target(&root, "verification/src/summary.rs"));
    assert!(is_test_target(&root, "verification/tests/misprints.rs"));
    assert!(xtask_runs_ignored(&root));
}

#[test]
fn ajtf_printed_bounds_exclude_table1_and_nominal_bounds_contain_it() {
    // (82): l = −h, b = h with h1 = 0.05 cannot contain θ1 = 0.207; β0 ± h does.
    let b = beta();
    assert!(rounds_to(b[0], "0.207"), "θ1 = {}", b[0]);
    let h = SVector::<f64, 5>::from([0.05, 0.005, 0.005, 0.02, 0.001]);
    assert!((0..5).any(|i| b[i].abs() >= h[i]), "printed [−h, h] contains β");
    let g = AjtfGains::paper_rig(&b);
    assert!((0..5).all(|i| g.lower[i] < b[i] && b[i] < g.upper[i]));
}

/// For one joint of the paper's ANN, V = x̃ᵀPx̃ + φ̃ᵀφ̃/γ (P the implementation's
/// solution of A_TᵀP + PA_T = −Q, φ̃ = φ* − φ̂), ẋ̃ = A_T x̃ − B(φ̃ᵀη + m_y u_rb), with
/// the adaptation sign `law` (φ̂̇ = law·γηs) and robust sign `rb` (u_rb = rb·δ s/|s|):
/// (V̇ + x̃ᵀQx̃, sφ̃ᵀη, m_yδ|s|) at a fixed state.
fn ann_lyapunov_rate(law: f64, rb: f64) -> (f64, f64, f64) {
    let g = AnnGains::paper_rig();
    let k = [0, 1, 2, 3].map(|i| g.k[i][(0, 0)]);
    let q = [0, 1, 2, 3].map(|i| g.q[i][0]);
    let p = lyapunov_companion(k, q).expect("Hurwitz");
    let mut a = SMatrix::<f64, 4, 4>::zeros();
    for i in 0..3 {
        a[(i, i + 1)] = 1.0;
    }
    for j in 0..4 {
        a[(3, j)] = -k[j];
    }
    let (gamma, delta, m_y) = (g.gamma_phi[0], g.delta, 2.0);
    let x = Vector4::new(1e-3, -2e-3, 0.01, -0.02);
    let (phi_t, eta) = (SVector::<f64, 3>::from([0.5, -0.2, 0.1]), SVector::<f64, 3>::from([0.3, 0.9, -0.4]));
    let s = (p * x)[3];
    let u_rb = rb * delta * s.signum();
    let xd = a * x - Vector4::new(0.0, 0.0, 0.0, phi_t.dot(&eta) + m_y * u_rb);
    let phi_t_d = -(eta * (law * gamma * s));
    let x_q_x = x.dot(&(SMatrix::<f64, 4, 4>::from_diagonal(&Vector4::from(q)) * x));
    let rate = 2.0 * x.dot(&(p * xd)) + 2.0 * phi_t.dot(&phi_t_d) / gamma;
    (rate + x_q_x, s * phi_t.dot(&eta), m_y * delta * s.abs())
}

/// (87), (88), u_rb: with x̃ = y_d − y the read signs (φ̂̇ = −γηs, u_rb = +δs/|s|)
/// leave V̇ + x̃ᵀQx̃ = −2m_yδ|s| ≤ 0 (the φ̃ terms cancel); the printed ones leave
/// −4sφ̃ᵀη + 2m_yδ|s| (to 1e-9 relative; > 0 at the state used).
#[test]
fn ann_printed_adaptation_and_robust_signs_break_the_lyapunov_cancellation() {
    let (read, s_phi_eta, robust) = ann_lyapunov_rate(-1.0, 1.0);
    let (printed, _, _) = ann_lyapunov_rate(1.0, -1.0);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (s_phi_eta.abs() + robust);
    assert!(close(read, -2.0 * robust) && read < 0.0, "read: {read} vs {}", -2.0 * robust);
    assert!(close(printed, -4.0 * s_phi_eta + 2.0 * robust), "printed: {printed} vs {}", -4.0 * s_phi_eta + 2.0 * robust);
    assert!(printed > 0.0, "{printed}");
}

#[test]
fn ajtf_torque_regressor_needs_link_accelerations() {
    // Φτ's first columns multiply J and Fvm: J K⁻¹τ̈s + Fvm K⁻¹τ̇s + τs + J q̈l + Fvm q̇l = τm
    // holds on the plant with q̈l (printed column: q̇l).
    let f = flexible();
    let plant = FlexibleJointModel::<Rig, 2, 5>::new(RobotParameters::new(beta(), f).unwrap());
    let x = JointState { ql: V2d::from([0.3, -0.2]), qld: V2d::from([0.5, 1.0]), qm: V2d::from([0.31, -0.18]), qmd: V2d::from([0.4, 1.2]) };
    let tau = V2d::from([0.2, -0.1]);
    let acc = plant.accelerations(&x, &tau, &V2d::zeros()).unwrap();
    let (tau_s, tau_s_d) = (f.k.component_mul(&(x.qm - x.ql)), f.k.component_mul(&(x.qmd - x.qld)));
    let tau_s_dd = f.k.component_mul(&(acc.qmdd - acc.qldd));
    let base = f.j.component_mul(&tau_s_dd.component_div(&f.k)) + f.fvm.component_mul(&tau_s_d.component_div(&f.k)) + tau_s + f.fvm.component_mul(&x.qld);
    let read = base + f.j.component_mul(&acc.qldd);
    let printed = base + f.j.component_mul(&x.qld);
    assert!((read - tau).amax() < 1e-12, "{read} vs {tau}");
    assert!((printed - tau).amax() > 1e-2);
}

#[test]
fn sample_period_is_one_millisecond() {
    // "T = 0.001 [ms]": at 1 µs one link-encoder count per averaging window (p + 1 = 5
    // samples) reads as ~12 rad/s, above sup‖q̇ld‖ = 2.13 rad/s; at 1 ms it is 0.012 rad/s.
    let link = Rig::JOINTS[0].flexible.expect("the rig's description has its encoders");
    let res = Encoder::new(link.encoder_counts_per_rev, DEFAULT_QUADRATURE, link.link_encoder_ratio).unwrap().resolution();
    let quantum = |t: f64| res / (5.0 * t);
    assert!(rounds_to(quantum(1e-6), "12") && rounds_to(quantum(1e-3), "0.012"), "{} {}", quantum(1e-6), quantum(1e-3));
    assert!(quantum(1e-6) > 2.13);
    assert!(quantum(fjr_controller::filters::RIG_PERIOD) < 2.13 && fjr_controller::filters::RIG_PERIOD == 1e-3);
}

#[test]
fn fourth_order_link_dynamics_match_finite_differences() {
    // (86) is garbled; the re-derived y⁽⁴⁾ = f_y + M_y τm matches finite differences of
    // the model's q⃛l along the plant under a constant τm.
    let f = flexible();
    let model = RobotModel::<Rig, 2, 5>::new(RobotParameters { beta: beta(), flexible: f }).unwrap();
    let plant = FlexibleJointModel::<Rig, 2, 5>::new(RobotParameters::new(beta(), f).unwrap());
    let tau = V2d::from([0.3, -0.2]);
    let x0 = JointState { ql: V2d::from([0.3, -0.2]), qld: V2d::from([0.5, 1.0]), qm: V2d::from([0.32, -0.17]), qmd: V2d::from([0.4, 1.2]) };
    let flow = |x: &SMatrix<f64, 2, 4>| {
        let s = JointState::from_columns(x);
        let a = plant.accelerations(&s, &tau, &V2d::zeros()).unwrap();
        SMatrix::<f64, 2, 4>::from_columns(&[s.qld, a.qldd, s.qmd, a.qmdd])
    };
    let jerk = |x: &SMatrix<f64, 2, 4>| {
        let m = Measurement { t: 0.0, state: JointState::from_columns(x) };
        (model.link_jet(&m).unwrap(), m)
    };
    let x = SMatrix::<f64, 2, 4>::from_columns(&[x0.ql, x0.qld, x0.qm, x0.qmd]);
    let h = 1e-5;
    let step = |s: f64| fjr_plant::integrate_fixed(|_, x: &SMatrix<f64, 2, 4>| flow(x), 0.0, x, s, 4);
    let numeric = (jerk(&step(h)).0[3] - jerk(&step(-h)).0[3]) / (2.0 * h);
    let (lj, m): (Jet<JointVector<2>, 4>, Measurement<2>) = jerk(&x);
    let fourth = model.fourth_order(&lj, &m).unwrap();
    let analytic = fourth.f + fourth.m * tau;
    assert!((analytic - numeric).amax() < 1e-5 * (1.0 + analytic.amax()), "{analytic} vs {numeric}");
}

/// `rounds_to` accepts half a unit in the last stated digit and no more.
#[test]
fn rounds_to_is_half_a_unit_in_the_last_digit() {
    assert!(rounds_to(0.12049, "0.120") && !rounds_to(0.12051, "0.120"));
    assert!(rounds_to(5.74e-7, "5.7e-7") && !rounds_to(5.76e-7, "5.7e-7"));
    assert!(rounds_to(39.4, "39") && !rounds_to(39.6, "39"));
    assert!(rounds_to(-0.03585, "-0.0359") && !rounds_to(-0.03584, "-0.0359"));
}

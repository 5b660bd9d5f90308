//! `fjr conditions` prints the gain conditions for the paper's gains, with both sets
//! of constants, and rejects a malformed configuration.

use std::process::Command;

#[test]
fn paper_gains_table() {
    let output = Command::new(env!("CARGO_BIN_EXE_fjr")).arg("conditions").output().expect("fjr runs");
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(text.contains("Constants printed in Sec. 5.1"), "{text}");
    assert!(text.contains("Constants recomputed for the rig"), "{text}");
    // (68) holds by a small margin with the printed constants, r of (67) is tiny.
    let row68 = text.lines().find(|l| l.contains("(68)")).expect("a (68) row");
    assert!(row68.contains("0.244823") && row68.contains("0.240000") && row68.ends_with("yes |"), "{row68}");
    let row67 = text.lines().find(|l| l.contains("(67)")).expect("a (67) row");
    assert!(row67.contains("0.011586"), "{row67}");
    for name in ["(52)", "(53)", "(54)", "(61)", "(69)"] {
        assert!(text.contains(name), "missing {name}");
    }
}

#[test]
fn a_failing_condition_says_no() {
    let dir = std::env::temp_dir().join(format!("fjr-conditions-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let config = dir.join("gamma.toml");
    // γ far above the bound of (68).
    std::fs::write(&config, "[nac]\ngamma = 5.0\n").expect("write config");
    let output = Command::new(env!("CARGO_BIN_EXE_fjr")).args(["conditions", "--config"]).arg(&config).output().expect("fjr runs");
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let text = String::from_utf8_lossy(&output.stdout);
    let row68 = text.lines().find(|l| l.contains("(68)")).expect("a (68) row");
    assert!(row68.ends_with("NO |"), "{row68}");
    std::fs::write(&config, "[nac]\ngama = 5.0\n").expect("write config");
    let output = Command::new(env!("CARGO_BIN_EXE_fjr")).args(["conditions", "--config"]).arg(&config).output().expect("fjr runs");
    assert!(!output.status.success());
    assert!(String::from_utf8_lossy(&output.stderr).contains("gama"));
}

/// `--robot`: any generated robot's constants, sampled over its joint ranges, and its
/// conditions for its NAC gains; the rig is the same as without `--robot`.
#[test]
fn any_robot_gets_its_sampled_constants_and_conditions() {
    let arms = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/arms");
    let run = |args: &[&str]| Command::new(env!("CARGO_BIN_EXE_fjr")).arg("conditions").args(args).output().expect("fjr runs");
    let scara = run(&["--robot", "scara_rrpr", "--config", arms.join("scara_rrpr.toml").to_str().unwrap()]);
    assert!(scara.status.success(), "{}", String::from_utf8_lossy(&scara.stderr));
    let text = String::from_utf8_lossy(&scara.stdout);
    assert!(text.contains("Constants of scara_rrpr (sampled at 512 configurations"), "{text}");
    let number_after = |key: &str| -> f64 {
        let rest = &text[text.find(key).unwrap_or_else(|| panic!("{key} in {text}")) + key.len()..];
        rest.split(|c: char| !(c.is_ascii_digit() || c == '.')).find(|s| !s.is_empty()).unwrap().parse().unwrap()
    };
    let (min, max) = (number_after("λmin{M} = "), number_after("λmax{M} = "));
    assert!(0.0 < min && min < max, "{min} {max}");
    // The sampled kC1 never exceeds the Frobenius bound at the same samples.
    assert!(number_after("kC1 = ") <= number_after("at the same samples ≤ "), "{text}");
    assert_eq!(text.lines().filter(|l| l.starts_with("| (")).count(), 11, "{text}");

    let rig = run(&["--robot", "quanser_2dof"]);
    assert_eq!(rig.stdout, run(&[]).stdout, "the rig by name is the default");
    let unknown = run(&["--robot", "nope"]);
    assert!(!unknown.status.success() && String::from_utf8_lossy(&unknown.stderr).contains("unknown robot \"nope\""));
    let rigid = run(&["--robot", "ur5"]);
    let message = String::from_utf8_lossy(&rigid.stderr);
    assert!(!rigid.status.success() && message.contains("ur5") && message.contains("[flexible]"), "{message}");
}

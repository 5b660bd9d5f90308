//! End-to-end tests of `fjr sweep`, through the binary, with short runs.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Output, Stdio};

fn fjr(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fjr")).args(args).output().expect("the fjr binary runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn write(dir: &Path, name: &str, body: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, body).unwrap();
    path.to_str().unwrap().to_string()
}

/// `fjr sweep` of the NAC on the rig with configuration `body` written to `name`.
fn sweep(dir: &Path, name: &str, body: &str, extra: &[&str]) -> Output {
    let cfg = write(dir, name, body);
    let out = dir.join("out");
    let mut args = vec!["sweep", "--robot", "quanser_2dof", "--controller", "nac", "--config", &cfg, "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    fjr(&args)
}

/// The rig's sensing and the NAC's filtered derivatives, 8 s with the RMS over 4–8 s:
/// with λ = 10 rad/s the paper's NAC diverges at 6.534 s (configs/nac-diagnosis).
const RIG_FILTERED: &str = "duration = 8.0\nrms_window = [4.0, 8.0]\n[effects]\nsensing = \"rig\"\n[effects.quantization]\n[nac]\nderivatives = \"filtered\"\n";

/// The data rows of a CSV, split into fields.
fn rows(csv: &str) -> Vec<Vec<String>> {
    csv.lines().skip(1).map(|l| l.split(',').map(String::from).collect()).collect()
}

#[test]
fn each_point_runs_as_fjr_simulate_runs_its_configuration() {
    let dir = tempfile::tempdir().unwrap();
    let body = format!("{RIG_FILTERED}\n[[sweep.axis]]\nkey = \"filter.lambda\"\nvalues = [10.0, 30.0]\n");
    let o = sweep(dir.path(), "lambda.toml", &body, &[]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let sweep_dir = dir.path().join("out/sweep/lambda");
    let csv = std::fs::read_to_string(sweep_dir.join("runs.csv")).unwrap();
    assert!(csv.starts_with("run,filter.lambda,status,divergence_t,rms_1,rms_2,peak_tau_1,peak_tau_2\n"), "{csv}");
    let r = rows(&csv);
    assert_eq!(r.len(), 2, "{csv}");
    assert_eq!((r[0][1].as_str(), r[0][2].as_str(), r[0][3].as_str()), ("10", "diverged", "6.534"), "{csv}");
    assert_eq!((r[1][1].as_str(), r[1][2].as_str()), ("30", "converged"), "{csv}");
    // λ = 30 through `fjr simulate`: the same RMS.
    let cfg = write(dir.path(), "lambda30.toml", &format!("{RIG_FILTERED}[filter]\nlambda = 30.0\n"));
    let s = fjr(&["simulate", "--robot", "quanser_2dof", "--controller", "nac", "--config", &cfg, "--out", dir.path().join("sim").to_str().unwrap()]);
    let stdout = text(&s.stdout);
    assert!(s.status.success(), "{}", text(&s.stderr));
    for (j, cell) in r[1][4..6].iter().enumerate() {
        let x: f64 = cell.parse().unwrap();
        assert!(stdout.contains(&format!("joint {}: {x:.4e}", j + 1)), "sweep RMS {x:.4e} not in simulate's output:\n{stdout}");
    }
    let summary = std::fs::read_to_string(sweep_dir.join("summary.md")).unwrap();
    assert!(summary.contains("converged 1, bounded but not tracking 0, diverged 1 (of 2)"), "{summary}");
    assert!(summary.contains("at the configuration's own setting (`filter.lambda` = 10): div 6.534 s"), "{summary}");
    assert!(std::fs::read(sweep_dir.join("map.png")).unwrap().starts_with(b"\x89PNG"));
}

#[test]
fn a_sweep_gives_the_same_csv_on_one_thread_and_on_two() {
    let body = format!(
        "{RIG_FILTERED}\n[[sweep.axis]]\nkey = \"filter.lambda\"\nfrom = 10.0\nto = 40.0\nsteps = 3\nscale = \"log\"\n\
         [[sweep.axis]]\nkey = \"nac.output.kp0[0]\"\nmode = \"scale\"\nfrom = 0.5\nto = 2.0\nsteps = 3\n\
         [sweep.monte_carlo]\ndraws = 2\nv = true\n"
    );
    let csv: Vec<String> = ["1", "2"]
        .iter()
        .map(|threads| {
            let dir = tempfile::tempdir().unwrap();
            let o = sweep(dir.path(), "grid.toml", &body, &["--threads", threads]);
            assert!(o.status.success(), "{}", text(&o.stderr));
            let summary = std::fs::read_to_string(dir.path().join("out/sweep/grid/summary.md")).unwrap();
            assert!(summary.contains(&format!("on {threads} threads")), "{summary}");
            std::fs::read_to_string(dir.path().join("out/sweep/grid/runs.csv")).unwrap()
        })
        .collect();
    assert_eq!(rows(&csv[0]).len(), 18);
    assert!(csv[0] == csv[1], "1 thread:\n{}\n2 threads:\n{}", csv[0], csv[1]);
    // Both verdicts occur: the comparison covers diverged and converged rows.
    assert!(csv[0].contains(",diverged,") && csv[0].contains(",converged,"), "{}", csv[0]);
}

#[test]
fn monte_carlo_draws_give_each_run_its_own_v_and_the_summary_a_probability() {
    let dir = tempfile::tempdir().unwrap();
    // Analytic derivatives, ideal sensing: converging, with an RMS that depends on V.
    let body = "duration = 3.0\nrms_window = [2.0, 3.0]\n[[sweep.axis]]\nkey = \"nac.v.scale\"\nvalues = [0.05, 0.1]\n\
                [sweep.monte_carlo]\ndraws = 3\nseed = 9\nv = true\nparameter_error = 0.1\n";
    let o = sweep(dir.path(), "mc.toml", body, &[]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let csv = std::fs::read_to_string(dir.path().join("out/sweep/mc/runs.csv")).unwrap();
    assert!(csv.starts_with("run,nac.v.scale,draw,parameter_error_seed,v_seed,status,"), "{csv}");
    let r = rows(&csv);
    assert_eq!(r.len(), 6);
    let seeds: std::collections::BTreeSet<(&str, &str)> = r.iter().map(|x| (x[3].as_str(), x[4].as_str())).collect();
    assert_eq!(seeds.len(), 3, "three draws, each with its own seeds: {csv}");
    // The same draws at both points of the axis.
    assert_eq!((&r[0][3], &r[0][4]), (&r[3][3], &r[3][4]));
    let rms: std::collections::BTreeSet<&str> = r[..3].iter().map(|x| x[7].as_str()).collect();
    assert_eq!(rms.len(), 3, "the draws change the runs: {csv}");
    let summary = std::fs::read_to_string(dir.path().join("out/sweep/mc/summary.md")).unwrap();
    assert!(summary.contains("Monte Carlo: 3 draws per point") && summary.contains("convergence probability per point"), "{summary}");
    assert!(summary.contains("| 0.05 | 3/3 |"), "{summary}");
}

#[test]
fn bad_specifications_are_refused_before_any_run_naming_the_key() {
    let axis = |rest: &str| format!("duration = 1.0\n[[sweep.axis]]\n{rest}\n");
    let cases = [
        (axis("key = \"nac.output.kpp\"\nvalues = [1.0]"), "`nac.output.kpp`", "unknown field `kpp`"),
        (axis("key = \"filter.lambda\"\nfrom = 10.0\nto = 30.0\nsteps = 0"), "`filter.lambda`", "empty"),
        (axis("key = \"filter.lambda\"\nvalues = []"), "`filter.lambda`", "empty"),
        (axis("key = \"nac.output.kp[5]\"\nmode = \"scale\"\nfrom = 0.5\nto = 2.0\nsteps = 3"), "`nac.output.kp[5]`", "index 5 is out of range"),
        (axis("key = \"dcbd.kp_zeta\"\nvalues = [1.0]"), "`dcbd.kp_zeta`", "not read by NAC"),
        (axis("key = \"effects.coulomb.link\"\nmode = \"scale\"\nvalues = [0.5, 2.0]"), "`effects.coulomb.link`", "no number"),
        (axis("key = \"filter.lambda\"\nvalues = [10.0, -1.0]"), "`filter.lambda` = -1", "lambda"),
        (axis("key = \"nac.output.kp0\"\nvalues = [-1.0]"), "`nac.output.kp0` = -1", "Kp0"),
        ("duration = 1.0\n[sweep]\n".to_string(), "[sweep]", "one or two"),
        (axis("key = \"nac.v.seed\"\nvalues = [1]\nstep = 3"), "[sweep]", "unknown field `step`"),
    ];
    for (i, (body, key, why)) in cases.iter().enumerate() {
        let dir = tempfile::tempdir().unwrap();
        let o = sweep(dir.path(), &format!("bad{i}.toml"), body, &[]);
        let stderr = text(&o.stderr);
        assert!(!o.status.success(), "case {i} ran:\n{body}");
        assert!(stderr.contains(key) && stderr.contains(why), "case {i}: expected {key} and {why} in:\n{stderr}");
        assert!(!stderr.contains("sweep: ") && !dir.path().join("out").exists(), "case {i} started running:\n{stderr}");
    }
}

#[cfg(unix)]
#[test]
fn ctrl_c_keeps_the_runs_that_finished() {
    let dir = tempfile::tempdir().unwrap();
    // 4 000 runs of 20 s: tens of seconds of work on two cores (a 50 s run takes
    // ~20 ms), far longer than the wait below, while one run is short beside it.
    let body = "duration = 20.0\nrms_window = [10.0, 20.0]\n[[sweep.axis]]\nkey = \"filter.lambda\"\nfrom = 10.0\nto = 100.0\nsteps = 4000\n";
    let cfg = write(dir.path(), "long.toml", body);
    let out = dir.path().join("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_fjr"))
        .args(["sweep", "--robot", "quanser_2dof", "--controller", "nac", "--config", &cfg, "--out", out.to_str().unwrap()])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let mut first = String::new();
    stderr.read_line(&mut first).unwrap();
    assert!(first.starts_with("sweep: 4000 runs"), "{first}");
    std::thread::sleep(std::time::Duration::from_secs(1));
    let kill = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(kill.success());
    let status = child.wait().unwrap();
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut stderr, &mut rest).unwrap();
    assert!(!status.success() && rest.contains("interrupted:"), "{status:?}: {rest}");
    let csv = std::fs::read_to_string(out.join("sweep/long/runs.csv")).unwrap();
    let finished = rows(&csv).len();
    assert!(finished > 0 && finished < 4000, "{finished} rows");
    let summary = std::fs::read_to_string(out.join("sweep/long/summary.md")).unwrap();
    assert!(summary.contains(&format!("Interrupted (Ctrl-C): {finished} of 4000 runs finished")), "{summary}");
}

/// Every sweep configuration the repository ships (`configs/nac-diagnosis/`,
/// `configs/sweeps/`) plans and checks with `--check`, as the command in its header
/// comment runs it: a renamed setting, a key of another controller or a comment naming
/// the wrong controller turns this red.
#[test]
fn every_shipped_sweep_configuration_checks_as_its_header_runs_it() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut checked = 0;
    for dir in ["configs/nac-diagnosis", "configs/sweeps"] {
        for entry in std::fs::read_dir(root.join(dir)).unwrap() {
            let path = entry.unwrap().path();
            let body = std::fs::read_to_string(&path).unwrap_or_default();
            if path.extension().is_none_or(|e| e != "toml") || !body.contains("[[sweep.axis]]") && !body.contains("[sweep") {
                continue;
            }
            let command = body
                .lines()
                .find_map(|l| l.strip_prefix("# fjr sweep "))
                .unwrap_or_else(|| panic!("{}: no `# fjr sweep …` command in its header", path.display()));
            let words: Vec<&str> = command.split_whitespace().collect();
            let after = |flag: &str| words.iter().position(|w| *w == flag).map(|i| words[i + 1]).unwrap_or_else(|| panic!("{}: no {flag}", path.display()));
            assert_eq!(root.join(after("--config")).canonicalize().unwrap(), path.canonicalize().unwrap(), "{}: its command names another file", path.display());
            let out = fjr(&["sweep", "--robot", after("--robot"), "--controller", after("--controller"), "--config", path.to_str().unwrap(), "--check"]);
            assert!(out.status.success(), "{}: {}", path.display(), text(&out.stderr));
            assert!(text(&out.stdout).contains("every point checked"), "{}", text(&out.stdout));
            checked += 1;
        }
    }
    assert_eq!(checked, 7, "the shipped sweep configurations");
}

/// An axis value with commas and quotes (a whole `[effects]` table) is one quoted CSV
/// field, its quotes doubled.
#[test]
fn a_table_valued_axis_is_one_quoted_csv_field() {
    let dir = tempfile::tempdir().unwrap();
    let body = "duration = 0.05\nrms_window = [0.0, 0.05]\n[[sweep.axis]]\nkey = \"effects\"\nvalues = [{ sensing = \"ideal\" }, { sensing = \"rig\", quantization = {} }]\n";
    let o = sweep(dir.path(), "tables.toml", body, &[]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let csv = std::fs::read_to_string(dir.path().join("out/sweep/tables/runs.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert!(lines[1].starts_with("0,\"{ sensing = \"\"ideal\"\" }\",converged,"), "{csv}");
    assert!(lines[2].starts_with("1,\"{ quantization = {}, sensing = \"\"rig\"\" }\",converged,"), "{csv}");
}

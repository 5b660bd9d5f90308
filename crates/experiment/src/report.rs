//! The experiment's text outputs: the RMS table beside the paper's Table 2 (stdout and
//! Markdown), the list of simulated effects, per-run settings and divergence notes,
//! and the per-run CSV logs.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use fjr_controller::DerivativeSource;
use fjr_plant::{PerJoint, Sensing};
use fjr_robots::RigidDynamics;

use crate::divergence::{self, Anatomy, ENVELOPE_WINDOW_S, GROWTH_FACTOR, PHASE_SPAN, SMOOTHING_S};
use crate::plots::Figure;
use crate::runner::{Env, Outcome, Searched};

/// The paper's hardware result, Table 2: RMS of q̃l over 20–50 s per joint.
pub const PAPER_TABLE2: [(&str, [f64; 2]); 5] = [
    ("MB", [0.0176, 0.1022]),
    ("DC-BD", [0.0359, 0.0252]),
    ("AJTF", [0.0198, 0.0141]),
    ("ANN", [0.0300, 0.0169]),
    ("NAC", [0.0142, 0.0134]),
];

fn per_joint(v: &PerJoint) -> String {
    match v {
        PerJoint::All(x) => format!("{x}"),
        PerJoint::Each(v) => format!("{v:?}"),
    }
}

/// One line per effect of the simulated plant on robot `R`, on or off.
pub fn effects_lines<R: RigidDynamics<N, P>, const N: usize, const P: usize>(env: &Env<N, P>) -> Result<Vec<String>> {
    let e = &env.simulator.effects;
    let mut lines = Vec::new();
    lines.push(match &e.quantization {
        Some(q) => {
            let q = q.resolve::<R, N, P>()?;
            let counts = if q.counts_per_rev.iter().all(|&c| c == q.counts_per_rev[0]) {
                q.counts_per_rev[0].to_string()
            } else {
                format!("{:?}", q.counts_per_rev)
            };
            let ratios = |r: &nalgebra::SVector<f64, N>| per_joint(&PerJoint::Each(r.iter().copied().collect()));
            format!(
                "encoder quantization: ON ({counts} counts/rev × {}, link encoders {}:1, motor encoders {}:1)",
                q.quadrature,
                ratios(&q.link_ratio),
                ratios(&q.motor_ratio)
            )
        }
        None => "encoder quantization: off (exact positions)".into(),
    });
    lines.push(match e.sensing {
        Sensing::Rig => "velocities: average velocity filter (71)–(73), p = 4, T = 1 ms".into(),
        Sensing::Ideal => "velocities: exact".into(),
    });
    lines.push(match &e.noise {
        Some(n) => format!("measurement noise: ON (σ position {}, σ velocity {}, seed {})", n.position, n.velocity, n.seed),
        None => "measurement noise: off".into(),
    });
    lines.push(match &e.coulomb {
        Some(c) => format!(
            "Coulomb friction (not in the controllers' model): ON (link {}, rotor {}, tanh scale {})",
            per_joint(&c.link),
            per_joint(&c.rotor),
            c.velocity_scale
        ),
        None => "Coulomb friction: off".into(),
    });
    lines.push(match &e.saturation {
        Some(s) => format!("torque saturation: ON (±{})", per_joint(s)),
        None => "torque saturation: off".into(),
    });
    lines.push(match &e.joint_limits {
        Some(_) => "joint limits: ON (hard stops with limit switches)".into(),
        None => "joint limits: off".into(),
    });
    lines.push(match env.plant == env.nominal.parameters {
        true => "parameter error: none (plant = the controllers' nominal model)".into(),
        false => {
            let rel = relative_error(env);
            format!("parameter error: ON (largest relative error of the plant's β, K, J, Fvm: {:.1} %)", rel * 100.0)
        }
    });
    lines.push(format!(
        "plant integration: {:?} per T = {} s; run {} s; RMS window {:?} s",
        env.simulator.integrator, env.simulator.period, env.duration, env.run.rms_window
    ));
    Ok(lines)
}

/// Largest |true/nominal − 1| over the parameters.
fn relative_error<const N: usize, const P: usize>(env: &Env<N, P>) -> f64 {
    let pairs = env
        .plant
        .beta
        .iter()
        .zip(env.nominal.parameters.beta.iter())
        .chain(env.plant.flexible.k.iter().zip(env.nominal.parameters.flexible.k.iter()))
        .chain(env.plant.flexible.j.iter().zip(env.nominal.parameters.flexible.j.iter()))
        .chain(env.plant.flexible.fvm.iter().zip(env.nominal.parameters.flexible.fvm.iter()));
    pairs.filter(|(_, n)| **n != 0.0).map(|(t, n)| (t / n - 1.0).abs()).fold(0.0, f64::max)
}

/// The settings column: derivative source and what the search changed.
fn settings_text<const N: usize>(o: &Outcome<N>) -> String {
    let source = match o.derivatives {
        Some(DerivativeSource::Analytic) => "analytic derivatives",
        Some(DerivativeSource::Filtered) => "filtered derivatives (74)–(75)",
        None => "no derivative signal",
    };
    match &o.change {
        None if o.default_gains => format!("paper gains, {source}"),
        None => format!("configured gains, {source}"),
        Some(c) => format!("nearest converging: {c}"),
    }
}

/// The per-joint RMS cells of a run.
fn rms_cells<const N: usize>(o: &Outcome<N>) -> Vec<String> {
    match (&o.log.divergence, &o.log.rms) {
        (Some(d), _) => {
            let mut v = vec![format!("diverged at t = {:.3} s", d.t)];
            v.resize(N, String::new());
            v
        }
        (None, Some(r)) => r.iter().map(|&x| if x < 1e-3 { format!("{x:.2e}") } else { format!("{x:.4}") }).collect(),
        (None, None) => vec!["n/a (run shorter than the window)".to_string(); N],
    }
}

/// The rows of the table: one per run (configured, then nearest).
fn rows<const N: usize>(runs: &[Searched<N>]) -> Vec<(&Outcome<N>, Option<[f64; 2]>)> {
    runs.iter()
        .flat_map(|s| {
            let paper = PAPER_TABLE2.iter().find(|(n, _)| *n == s.configured.controller).map(|(_, v)| *v);
            std::iter::once((&s.configured, paper)).chain(s.nearest.as_ref().map(|n| (n, None)))
        })
        .collect()
}

/// The table as printed: simulation beside the paper, then effects and notes.
pub fn table_text<const N: usize, const P: usize>(runs: &[Searched<N>], env: &Env<N, P>, effects: &[String]) -> String {
    let [w0, w1] = env.run.rms_window;
    let mut s = String::new();
    let _ = writeln!(s, "RMS of the link tracking error q̃l over {w0}–{w1} s [rad]: simulation beside the paper's hardware (Table 2)");
    let _ = writeln!(s);
    let mut header = format!("{:<6}  {:<58}", "", "settings");
    for i in 1..=N {
        header += &format!("  {:>12}", format!("sim joint {i}"));
    }
    header += &format!("  {:>13}  {:>13}", "paper joint 1", "paper joint 2");
    let _ = writeln!(s, "{header}");
    for (o, paper) in rows(runs) {
        let mut line = format!("{:<6}  {:<58}", o.controller, settings_text(o));
        let cells = rms_cells(o);
        if o.log.divergence.is_some() {
            line += &format!("  {:<width$}", cells[0], width = 14 * N - 2);
        } else {
            for c in &cells {
                line += &format!("  {c:>12}");
            }
        }
        if let Some([p1, p2]) = paper {
            line += &format!("  {p1:>13.4}  {p2:>13.4}");
        }
        let _ = writeln!(s, "{}", line.trim_end());
    }
    let _ = writeln!(s);
    let _ = writeln!(s, "simulated effects:");
    for e in effects {
        let _ = writeln!(s, "  - {e}");
    }
    let notes = divergence_notes(runs);
    if !notes.is_empty() {
        let _ = writeln!(s, "divergence:");
        for n in notes {
            let _ = writeln!(s, "  - {n}");
        }
    }
    s
}

/// The anatomy's verdict in one line: the signal that grew first, or that none did.
fn anatomy_summary(a: &Anatomy) -> String {
    let [b0, b1] = a.baseline_window;
    let Some(g) = a.first() else {
        return format!("no logged signal stayed above {GROWTH_FACTOR} × its {b0:.2}–{b1:.2} s level before the divergence");
    };
    let onset = g.onset.unwrap_or(f64::NAN);
    let mut text = format!(
        "first to grow: joint {} {}, above {GROWTH_FACTOR} × its {b0:.2}–{b1:.2} s level from {onset:.2} s",
        g.joint + 1,
        g.signal.label(),
    );
    if let Some(r) = g.rate {
        text += &format!(", growing at {r:.2} /s (doubling every {:.2} s)", std::f64::consts::LN_2 / r);
    }
    if let Some(f) = g.frequency {
        text += &format!(", oscillating at {f:.2} Hz");
    }
    if let Some([p0, p1]) = g.phase {
        text += &format!(" (growth phase {p0:.2}–{p1:.2} s)");
    }
    if let Some((next, t)) = a.rows.get(1).and_then(|n| Some((n, n.onset?))) {
        // Onsets closer than one envelope window are not ordered: each is smeared
        // over its window, and a mode shared by the joints shows on all of them.
        let order = if t - onset < ENVELOPE_WINDOW_S { "within one envelope window (not ordered)" } else { "next" };
        text += &format!("; {order}: joint {} {} from {t:.2} s", next.joint + 1, next.signal.label());
    }
    text
}

/// The anatomy as a Markdown paragraph and table, every signal of every joint.
fn anatomy_markdown(a: &Anatomy) -> String {
    let [b0, b1] = a.baseline_window;
    let opt = |v: Option<f64>, digits: usize| v.map_or("—".to_string(), |x| format!("{x:.digits$}"));
    let mut s = format!(
        "Anatomy of the divergence — {}. Envelope: half range (max − min)/2 over a trailing {ENVELOPE_WINDOW_S} s; \
         baseline: its median over {b0:.2}–{b1:.2} s; onset: from when it stays above {GROWTH_FACTOR} × baseline to the \
         divergence; growth rate (log-slope of the envelope) and frequency (zero crossings about the signal's \
         least-squares line, smoothed over {SMOOTHING_S} s) over the growth phase, from the last envelope at most \
         {GROWTH_FACTOR}/{PHASE_SPAN} × baseline before the onset to the first at least {GROWTH_FACTOR}·{PHASE_SPAN} × \
         baseline after it.\n\n| joint | signal | baseline | onset [s] | growth phase [s] | growth rate [1/s] | frequency [Hz] | peak \
         envelope |\n|---:|---|---:|---:|---:|---:|---:|---:|\n",
        anatomy_summary(a)
    );
    for g in &a.rows {
        let _ = writeln!(
            s,
            "| {} | {} | {:.3e} | {} | {} | {} | {} | {:.3e} |",
            g.joint + 1,
            g.signal.label(),
            g.baseline,
            opt(g.onset, 3),
            g.phase.map_or("—".to_string(), |[p0, p1]| format!("{p0:.2}–{p1:.2}")),
            opt(g.rate, 2),
            opt(g.frequency, 2),
            g.peak
        );
    }
    s
}

/// One note per diverging controller: when, why, what grew first, and what the search
/// tried.
fn divergence_notes<const N: usize>(runs: &[Searched<N>]) -> Vec<String> {
    runs.iter()
        .filter(|s| !s.configured.converged())
        .map(|s| {
            let found = match &s.nearest {
                Some(n) => format!("nearest converging: {}", n.change.as_deref().unwrap_or("")),
                None => "no converging settings within the bounded search".into(),
            };
            let grew = divergence::anatomy(&s.configured.log).map_or(String::new(), |a| format!("; {}", anatomy_summary(&a)));
            format!(
                "{} ({}) {}{grew}; search tried: {}; {found}",
                s.configured.controller,
                settings_text(&s.configured),
                s.configured.status(),
                s.tried.join("; ")
            )
        })
        .collect()
}

/// What is known of a divergence beyond its time: one paragraph per diverging run
/// that the diagnosis in `configs/nac-diagnosis/` covers (the NAC with the paper's
/// gains and filtered derivatives).
fn diagnosis_notes<const N: usize>(runs: &[Searched<N>]) -> Vec<String> {
    runs.iter()
        .map(|s| &s.configured)
        .filter(|o| o.controller == "NAC" && !o.converged() && o.default_gains && o.derivatives == Some(DerivativeSource::Filtered))
        .map(|_| {
            "Where the NAC's divergence comes from (measured with the paper's gains; runs, numbers and commands in \
             `configs/nac-diagnosis/README.md`): not from the rig's sensing — with exact positions and velocities the \
             filtered NAC diverges too (6.94 s), quantization alone changes nothing, the average velocity filter brings \
             the divergence 0.4 s earlier — and not from the discretization (Tustin instead of ZOH: 6.75 s). The cause is \
             the filtered q̇md (74), λ = 10 rad/s, in the output y = α1 q̃l + α2 q̃m + β1 q̃̇l + β2 (q̇md − q̇m), in a loop \
             with the network's adaptation (39): filtered q̇md in y with analytic network inputs diverges (2.5–3.3 s), analytic \
             q̇md in y with filtered network inputs converges, and without the network (V = 0) the filtered run converges \
             (joint 2 tracking ≈ 4 × worse). It grows as a ≈ 4 Hz oscillation of joint 1 near its rotor-loop corner \
             α2/β2 ≈ 27 rad/s, where the λ = 10 rad/s filter passes ≈ 40 % of q̇md, ≈ 66° late; with λ = 30 rad/s the \
             filtered run converges (`[filter] lambda = 30.0`, `configs/nac-diagnosis/rig-filtered-lambda30.toml`)."
                .to_string()
        })
        .collect()
}

/// The Markdown report.
pub fn markdown<const N: usize, const P: usize>(
    runs: &[Searched<N>],
    env: &Env<N, P>,
    effects: &[String],
    figures: &[Figure],
    ideal: bool,
    log_every: usize,
) -> String {
    let [w0, w1] = env.run.rms_window;
    let mut s = String::new();
    let _ = writeln!(s, "# fjr experiment: the paper's comparison on the simulated rig\n");
    let mode = if ideal { "ideal (exact sensing, analytic derivatives; `--ideal`)" } else { "as on the rig (paper Sec. 5.1)" };
    let _ = writeln!(s, "Sensing: {mode}. A simulation does not reproduce hardware numbers; the paper's Table 2 is shown beside for reference.\n");
    if log_every > 1 {
        let _ = writeln!(s, "CSV logs: one row per {log_every} samples (`--log-every {log_every}`) and the last; the RMS and the figures use every sample.\n");
    }
    let _ = writeln!(s, "## RMS of q̃l over {w0}–{w1} s [rad]\n");
    let mut head = "| controller | settings |".to_string();
    let mut rule = "|---|---|".to_string();
    for i in 1..=N {
        head += &format!(" sim joint {i} |");
        rule += "---:|";
    }
    let _ = writeln!(s, "{head} paper joint 1 | paper joint 2 |\n{rule}---:|---:|");
    for (o, paper) in rows(runs) {
        let cells = rms_cells(o).join(" | ");
        let p = paper.map_or(" | ".to_string(), |[a, b]| format!("{a:.4} | {b:.4}"));
        let _ = writeln!(s, "| {} | {} | {cells} | {p} |", o.controller, settings_text(o));
    }
    let _ = writeln!(s, "\n## Simulated effects\n");
    for e in effects {
        let _ = writeln!(s, "- {e}");
    }
    let notes = divergence_notes(runs);
    if !notes.is_empty() {
        let _ = writeln!(s, "\n## Divergence\n");
        let _ = writeln!(s, "A run diverges when the controller's state or torque becomes non-finite, the plant cannot advance, or a position leaves ±{} rad. The search for the nearest converging settings tries, in order, if the run used filtered derivatives: the same filters with λ × 3, then the analytic derivative source; then the controller's fastest-loop gains scaled by 0.5, 0.25, 0.125 (DC-BD: its rotor damping Kdζ by 2, 4, 8), and stops at the first run that completes.\n", env.run.position_bound);
        for n in notes {
            let _ = writeln!(s, "- {n}");
        }
        for d in diagnosis_notes(runs) {
            let _ = writeln!(s, "\n{d}");
        }
    }
    let _ = writeln!(s, "\n## Settings of each run\n");
    for (o, _) in rows(runs) {
        let _ = writeln!(s, "### {} — {}\n", o.controller, settings_text(o));
        let _ = writeln!(s, "Result: {}. Log: [`{}.csv`]({}.csv).\n", o.status(), o.slug, o.slug);
        if let Some(a) = divergence::anatomy(&o.log) {
            let _ = writeln!(s, "{}", anatomy_markdown(&a));
        }
        for (name, value) in &o.gains {
            let _ = writeln!(s, "- {name} = {value}");
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(s, "## Figures\n");
    for f in figures {
        let _ = writeln!(s, "### {}\n\n![{}]({})\n", f.title, f.title, f.file);
    }
    s
}

/// `--log-every`'s default: one CSV row per 10 samples (10 ms at 1 kHz): the whole
/// experiment writes 12 MB of CSV instead of 90 MB.
pub const DEFAULT_LOG_EVERY: usize = 10;

/// `--log-every K`: writes one CSV row per K samples (K ≥ 1; the clap value parser).
pub fn parse_log_every(text: &str) -> std::result::Result<usize, String> {
    match text.parse::<usize>() {
        Ok(0) => Err("K must be at least 1 (1 writes every sample)".into()),
        Ok(k) => Ok(k),
        Err(e) => Err(format!("K must be a whole number ≥ 1: {e}")),
    }
}

/// The indices `decimate` keeps of rows taken at sample numbers `samples` (ascending):
/// the first row in each block of `every` samples (every row for `every` = 1, the
/// rows at t = 0, KT, 2KT, … when there is a row per sample), and the last row, so
/// that a diverging run's final sample stays in the log.
fn kept_rows(samples: impl Iterator<Item = usize>, every: usize) -> Vec<usize> {
    let every = every.max(1);
    let mut kept = Vec::new();
    let mut last_block = None;
    let mut count = 0;
    for (row, sample) in samples.enumerate() {
        count = row + 1;
        let block = sample / every;
        if last_block != Some(block) {
            kept.push(row);
            last_block = Some(block);
        }
    }
    if count > 0 && kept.last() != Some(&(count - 1)) {
        kept.push(count - 1);
    }
    kept
}

/// Writes a run's CSV log (and, for the NAC, its θ̂ and Ŵ) into `dir`, one row per
/// `every` samples (`--log-every`); the RMS and the figures use every sample.
pub fn write_run_csv<const N: usize>(dir: &Path, o: &Outcome<N>, every: usize) -> Result<()> {
    let path = dir.join(format!("{}.csv", o.slug));
    let period = o.log.period;
    let result = if every <= 1 {
        o.log.write_csv(&path)
    } else {
        let mut log = o.log.clone();
        log.samples = kept_rows(0..o.log.samples.len(), every).into_iter().map(|i| o.log.samples[i]).collect();
        log.write_csv(&path)
    };
    result.with_context(|| format!("writing {}", path.display()))?;
    if !o.probe_names.is_empty() {
        let path = dir.join(format!("{}_adaptive.csv", o.slug));
        let write = || -> Result<(), csv::Error> {
            let mut out = csv::Writer::from_path(&path)?;
            out.write_record(std::iter::once("t").chain(o.probe_names.iter().map(String::as_str)))?;
            for i in kept_rows(o.probe.iter().map(|(t, _)| (t / period).round() as usize), every) {
                let (t, v) = &o.probe[i];
                out.write_record(std::iter::once(t).chain(v).map(f64::to_string))?;
            }
            Ok(out.flush()?)
        };
        write().with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{anatomy_summary, diagnosis_notes, kept_rows, parse_log_every};
    use crate::divergence::{Anatomy, Growth, Signal};
    use crate::runner::{Outcome, Searched};
    use fjr_controller::DerivativeSource;
    use fjr_plant::{Divergence, DivergenceCause, RunLog};

    fn searched(controller: &'static str, diverged: bool, default_gains: bool, derivatives: DerivativeSource) -> Searched<2> {
        let divergence = diverged.then(|| Divergence { t: 6.5, cause: DivergenceCause::PositionBound { joint: 0, value: -1e3 } });
        let log = RunLog { controller, period: 1e-3, samples: Vec::new(), divergence, rms_window: [20.0, 50.0], rms: None };
        let configured = Outcome {
            controller,
            slug: controller.to_lowercase(),
            log,
            derivatives: Some(derivatives),
            gains: Vec::new(),
            default_gains,
            change: None,
            probe_names: Vec::new(),
            probe: Vec::new(),
        };
        Searched { configured, nearest: None, tried: Vec::new() }
    }

    #[test]
    fn the_diagnosis_is_given_only_for_the_case_it_measured() {
        let f = DerivativeSource::Filtered;
        assert_eq!(diagnosis_notes(&[searched("NAC", true, true, f)]).len(), 1);
        assert!(diagnosis_notes(&[searched("NAC", true, true, f)])[0].contains("configs/nac-diagnosis/README.md"));
        assert!(diagnosis_notes(&[searched("NAC", false, true, f)]).is_empty());
        assert!(diagnosis_notes(&[searched("NAC", true, false, f)]).is_empty());
        assert!(diagnosis_notes(&[searched("NAC", true, true, DerivativeSource::Analytic)]).is_empty());
        assert!(diagnosis_notes(&[searched("AJTF", true, true, f)]).is_empty());
    }

    fn growth(signal: Signal, joint: usize, onset: Option<f64>) -> Growth {
        Growth { signal, joint, baseline: 0.01, onset, phase: onset.map(|t| [t - 0.5, t + 0.5]), rate: Some(1.5), frequency: Some(4.0), peak: 1.0 }
    }

    #[test]
    fn the_anatomy_names_the_first_signal_and_whether_the_next_is_ordered() {
        let rows = |next| vec![growth(Signal::Deflection, 0, Some(4.0)), growth(Signal::Torque, 1, Some(next)), growth(Signal::RotorVelocity, 1, None)];
        let close = anatomy_summary(&Anatomy { baseline_window: [1.0, 2.0], rows: rows(4.1) });
        assert!(close.starts_with("first to grow: joint 1 deflection q_m − q_l, above 10 × its 1.00–2.00 s level from 4.00 s"), "{close}");
        assert!(close.contains("4.00 Hz") && close.contains("doubling every 0.46 s"), "{close}");
        assert!(close.contains("within one envelope window (not ordered): joint 2 torque"), "{close}");
        let apart = anatomy_summary(&Anatomy { baseline_window: [1.0, 2.0], rows: rows(5.0) });
        assert!(apart.contains("; next: joint 2 torque τm (commanded) from 5.00 s"), "{apart}");
        let none = anatomy_summary(&Anatomy { baseline_window: [1.0, 2.0], rows: vec![growth(Signal::Torque, 0, None)] });
        assert!(none.starts_with("no logged signal stayed above 10 ×"), "{none}");
    }

    #[test]
    fn every_sample_is_kept_for_one() {
        assert_eq!(kept_rows(0..5, 1), vec![0, 1, 2, 3, 4]);
    }

    #[test]
    fn one_row_per_block_and_the_last() {
        assert_eq!(kept_rows(0..11, 5), vec![0, 5, 10]);
        assert_eq!(kept_rows(0..12, 5), vec![0, 5, 10, 11]);
        assert_eq!(kept_rows(0..3, 10), vec![0, 2]);
        assert_eq!(kept_rows(0..1, 10), vec![0]);
        assert!(kept_rows(0..0, 10).is_empty());
    }

    #[test]
    fn rows_at_sparser_samples_keep_the_first_of_each_block() {
        // The NAC's adaptive log has a row every 10 samples.
        let rows = |every| kept_rows((0..=10).map(|j| 10 * j), every);
        assert_eq!(rows(1), (0..=10).collect::<Vec<_>>());
        assert_eq!(rows(10), (0..=10).collect::<Vec<_>>());
        assert_eq!(rows(25), vec![0, 3, 5, 8, 10]);
        assert_eq!(rows(50), vec![0, 5, 10]);
    }

    #[test]
    fn log_every_must_be_a_positive_whole_number() {
        assert_eq!(parse_log_every("1"), Ok(1));
        assert_eq!(parse_log_every("20"), Ok(20));
        for bad in ["0", "-1", "1.5", "x", ""] {
            assert!(parse_log_every(bad).is_err(), "{bad}");
        }
    }
}

//! A sweep's text outputs: the CSV (one row per finished run) and the Markdown
//! summary (counts, the configuration's own setting, the best point, the grid of
//! results), and what both and the maps read: the results gathered per point of the
//! axes ([`CellStats`]).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};

use super::run::{Plan, RunResult, Verdict};
use super::spec::{Axis, Spacing};
use crate::runner::TRACKING_TOLERANCE;

/// The finished runs of one point of the axes (every Monte Carlo draw).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CellStats {
    /// Runs that finished.
    pub finished: usize,
    /// Of those, converged.
    pub converged: usize,
    /// Diverged.
    pub diverged: usize,
    /// Bounded but not tracking.
    pub bounded: usize,
    /// Per joint, the RMS of every finished run that covers the window.
    pub rms: Vec<Vec<f64>>,
    /// The earliest divergence time \[s\].
    pub earliest_divergence: Option<f64>,
}

impl CellStats {
    /// The fraction of finished runs that converged.
    pub fn probability(&self) -> Option<f64> {
        (self.finished > 0).then(|| self.converged as f64 / self.finished as f64)
    }

    /// The `q` quantile (0–1, nearest rank) of joint `j`'s RMS over the runs.
    pub fn quantile(&self, j: usize, q: f64) -> Option<f64> {
        let mut v = self.rms.get(j)?.clone();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        Some(v[((v.len() - 1) as f64 * q).round() as usize])
    }

    /// The verdict of a point with a single run.
    pub fn verdict(&self) -> Option<Verdict> {
        match (self.finished, self.converged, self.diverged) {
            (0, ..) => None,
            (_, c, _) if c == self.finished => Some(Verdict::Converged),
            (_, _, d) if d > 0 => Some(Verdict::Diverged),
            _ => Some(Verdict::Bounded),
        }
    }
}

/// The results gathered per point of the axes (index: [`Plan::cell_index`]).
pub fn cells<const N: usize, const P: usize>(plan: &Plan<N, P>, results: &[Option<RunResult>]) -> Vec<CellStats> {
    let mut cells = vec![CellStats { rms: vec![Vec::new(); N], ..CellStats::default() }; plan.cells()];
    for (run, result) in plan.runs.iter().zip(results) {
        let Some(r) = result else { continue };
        let c = &mut cells[plan.cell_index(&run.cell)];
        c.finished += 1;
        match r.verdict {
            Verdict::Converged => c.converged += 1,
            Verdict::Diverged => c.diverged += 1,
            Verdict::Bounded => c.bounded += 1,
        }
        if let Some(rms) = &r.rms {
            rms.iter().enumerate().for_each(|(j, &x)| c.rms[j].push(x));
        }
        if let Some(t) = r.divergence_t {
            c.earliest_divergence = Some(c.earliest_divergence.map_or(t, |e: f64| e.min(t)));
        }
    }
    cells
}

/// An optional number as a CSV field (empty when absent).
fn opt(x: Option<f64>) -> String {
    x.map_or(String::new(), |x| format!("{x}"))
}

/// The CSV: one row per finished run, in plan order: its axis values, its draw and
/// seeds, its verdict, divergence time, RMS of q̃l per joint and peak |τm| per joint.
pub fn csv<const N: usize, const P: usize>(plan: &Plan<N, P>, results: &[Option<RunResult>]) -> Result<String> {
    let mut head: Vec<String> = vec!["run".into()];
    head.extend(plan.axes.iter().map(Axis::title));
    let mc = !plan.draws.is_empty();
    if mc {
        head.extend(["draw", "parameter_error_seed", "v_seed"].map(String::from));
    }
    head.extend(["status", "divergence_t"].map(String::from));
    head.extend((1..=N).map(|j| format!("rms_{j}")));
    head.extend((1..=N).map(|j| format!("peak_tau_{j}")));
    let mut out = csv::Writer::from_writer(Vec::new());
    out.write_record(head)?;
    for (k, (run, result)) in plan.runs.iter().zip(results).enumerate() {
        let Some(r) = result else { continue };
        let mut row = vec![k.to_string()];
        row.extend(plan.axes.iter().zip(&run.cell).map(|(a, &i)| a.values[i].label.clone()));
        if let (true, Some(d)) = (mc, run.draw) {
            let draw = &plan.draws[d];
            let seed = |s: Option<u64>| s.map_or(String::new(), |s| s.to_string());
            row.extend([d.to_string(), seed(draw.parameter_error_seed), seed(draw.v_seed)]);
        }
        row.extend([r.verdict.label().to_string(), opt(r.divergence_t)]);
        row.extend((0..N).map(|j| opt(r.rms.as_ref().map(|v| v[j]))));
        row.extend(r.peak_torque.iter().map(|x| format!("{x}")));
        out.write_record(row)?;
    }
    let bytes = out.into_inner().map_err(|e| anyhow::anyhow!("the sweep's CSV: {}", e.error()))?;
    Ok(String::from_utf8(bytes)?)
}

/// What the summary says about the sweep besides its results.
#[derive(Debug, Clone)]
pub struct About<'a> {
    /// Controller label, e.g. `NAC`.
    pub controller: &'a str,
    /// Robot name.
    pub robot: &'a str,
    /// The configuration file.
    pub config: &'a Path,
    /// Threads used.
    pub threads: usize,
    /// Wall time \[s\].
    pub wall_s: f64,
    /// Whether Ctrl-C stopped it.
    pub interrupted: bool,
    /// Run length and RMS window of the configuration without the sweep.
    pub duration: f64,
    /// The RMS window \[s\].
    pub window: [f64; 2],
    /// The maps written (file names).
    pub figures: &'a [String],
}

/// A short number: 3 significant digits, or scientific below 1e-3.
pub fn short(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if (1e-3..1e4).contains(&x.abs()) {
        let digits = (2 - x.abs().log10().floor() as i32).clamp(0, 6) as usize;
        let s = format!("{x:.digits$}");
        if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
    } else {
        format!("{x:.2e}")
    }
}

/// One point's result in a grid cell: the worst joint's RMS, "div t", "bounded"; with
/// Monte Carlo draws the share that converged.
fn cell_text(c: &CellStats, mc: bool) -> String {
    if c.finished == 0 {
        return "—".into();
    }
    if mc {
        return format!("{}/{}", c.converged, c.finished);
    }
    match c.verdict() {
        Some(Verdict::Diverged) => format!("div {:.3} s", c.earliest_divergence.unwrap_or(f64::NAN)),
        Some(Verdict::Bounded) => "bounded".into(),
        _ => (0..c.rms.len()).filter_map(|j| c.quantile(j, 0.5)).map(short).collect::<Vec<_>>().join(" / "),
    }
}

/// The point nearest the configuration's own setting, if it lies on every axis.
pub fn base_cell(axes: &[Axis]) -> Option<Vec<usize>> {
    axes.iter().map(|a| a.base_position().map(|p| p.round() as usize)).collect()
}

/// The Markdown summary.
pub fn summary<const N: usize, const P: usize>(plan: &Plan<N, P>, results: &[Option<RunResult>], about: &About) -> String {
    let stats = cells(plan, results);
    let mc = !plan.draws.is_empty();
    let finished = results.iter().filter(|r| r.is_some()).count();
    let count = |v: Verdict| results.iter().flatten().filter(|r| r.verdict == v).count();
    let mut s = String::new();
    let _ = writeln!(s, "# fjr sweep: {} on {}\n", about.controller, about.robot);
    let [w0, w1] = about.window;
    let _ = writeln!(
        s,
        "Configuration `{}`. Each run is the configuration's `fjr simulate` run with the sweep's settings: {} s, RMS of \
         q̃l over {w0}–{w1} s; *converged*: no divergence and RMS ≤ {TRACKING_TOLERANCE} on every joint, *bounded*: \
         no divergence but farther than that from the reference, *diverged*: the run's divergence time.\n",
        about.config.display(),
        about.duration
    );
    if about.interrupted {
        let _ = writeln!(s, "**Interrupted (Ctrl-C): {finished} of {} runs finished**; the CSV and the maps hold those.\n", plan.runs.len());
    } else {
        let _ = writeln!(s, "{finished} runs on {} threads in {:.1} s.\n", about.threads, about.wall_s);
    }
    let _ = writeln!(s, "## Axes\n");
    for a in &plan.axes {
        let first = &a.values[0].label;
        let last = &a.values[a.values.len() - 1].label;
        let own = match (a.base_position(), &a.base) {
            (Some(p), _) => format!("the configuration's own setting at position {} of the axis", short(p + 1.0)),
            (None, Some(b)) => format!("the configuration's own setting ({b}) is not on the axis"),
            (None, None) => "the configuration does not set it".into(),
        };
        let spacing = match (a.listed, a.spacing) {
            (true, _) => "listed",
            (_, Spacing::Linear) => "linear",
            (_, Spacing::Log) => "log",
        };
        let _ = writeln!(s, "- `{}`: {} values, {first} … {last} ({spacing}); {own}", a.title(), a.values.len());
    }
    if mc {
        let _ = writeln!(s, "- Monte Carlo: {} draws per point (seeds in the CSV)", plan.draws.len());
    }
    let _ = writeln!(s, "\n## Results\n");
    let _ = writeln!(
        s,
        "- converged {}, bounded but not tracking {}, diverged {} (of {finished})",
        count(Verdict::Converged),
        count(Verdict::Bounded),
        count(Verdict::Diverged)
    );
    if let Some(cell) = base_cell(&plan.axes) {
        let c = &stats[plan.cell_index(&cell)];
        let _ = writeln!(s, "- at the configuration's own setting ({}): {}", point(&plan.axes, &cell), cell_text(c, mc));
    }
    let best = (0..stats.len())
        .filter(|&i| stats[i].converged == stats[i].finished && stats[i].finished > 0)
        .filter_map(|i| Some((i, (0..N).filter_map(|j| stats[i].quantile(j, 0.5)).fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))))?)))
        .min_by(|a, b| a.1.total_cmp(&b.1));
    if let Some((i, _)) = best {
        let cell = unflatten(&plan.axes, i);
        let _ = writeln!(s, "- lowest RMS (worst joint) among converging points: {} — {}", point(&plan.axes, &cell), cell_text(&stats[i], false));
    }
    if mc {
        let p: Vec<f64> = stats.iter().filter_map(CellStats::probability).collect();
        if !p.is_empty() {
            let mean = p.iter().sum::<f64>() / p.len() as f64;
            let _ = writeln!(s, "- convergence probability per point: {} … {} (mean {})", short(p.iter().copied().fold(1.0, f64::min)), short(p.iter().copied().fold(0.0, f64::max)), short(mean));
        }
    }
    let _ = writeln!(s, "\n{}", grid(plan, &stats, mc));
    if !about.figures.is_empty() {
        let _ = writeln!(s, "## Maps\n");
        for f in about.figures {
            let _ = writeln!(s, "![{f}]({f})\n");
        }
    }
    s
}

/// `key = value, …` of a point.
fn point(axes: &[Axis], cell: &[usize]) -> String {
    axes.iter().zip(cell).map(|(a, &i)| format!("`{}` = {}", a.title(), a.values[i].label)).collect::<Vec<_>>().join(", ")
}

/// The axis indices of linear cell index `i`.
fn unflatten(axes: &[Axis], mut i: usize) -> Vec<usize> {
    let mut cell = vec![0; axes.len()];
    for (k, a) in axes.iter().enumerate().rev() {
        cell[k] = i % a.values.len();
        i /= a.values.len();
    }
    cell
}

/// The results as a Markdown table: the first axis down, the second across.
fn grid<const N: usize, const P: usize>(plan: &Plan<N, P>, stats: &[CellStats], mc: bool) -> String {
    let what = if mc { "converged draws / finished draws" } else { "RMS of q̃l per joint [rad], or the divergence time" };
    let mut s = format!("Per point: {what}.\n\n");
    match &plan.axes[..] {
        [] => {
            let _ = writeln!(s, "| all draws |\n|---|\n| {} |", cell_text(&stats[0], mc));
        }
        [a] => {
            let _ = writeln!(s, "| `{}` | result |\n|---:|---|", a.title());
            for (i, v) in a.values.iter().enumerate() {
                let _ = writeln!(s, "| {} | {} |", v.label, cell_text(&stats[i], mc));
            }
        }
        [a, b, ..] => {
            let labels: Vec<String> = b.values.iter().map(|v| v.number.map_or(v.label.clone(), short)).collect();
            let _ = writeln!(s, "| `{}` ↓ `{}` → | {} |", a.title(), b.title(), labels.join(" | "));
            let _ = writeln!(s, "|---:|{}", "---|".repeat(b.values.len()));
            for (i, v) in a.values.iter().enumerate() {
                let row: Vec<String> = (0..b.values.len()).map(|k| cell_text(&stats[plan.cell_index(&[i, k])], mc)).collect();
                let _ = writeln!(s, "| {} | {} |", v.number.map_or(v.label.clone(), short), row.join(" | "));
            }
        }
    }
    s
}

/// Writes `text` to `path`, naming the file on failure.
pub fn write(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::{short, CellStats};
    use crate::sweep::run::Verdict;

    #[test]
    fn short_numbers_keep_three_significant_digits() {
        assert_eq!(short(10.0), "10");
        assert_eq!(short(0.004612), "0.00461");
        assert_eq!(short(23.456), "23.5");
        assert_eq!(short(1.5e-5), "1.50e-5");
        assert_eq!(short(0.0), "0");
    }

    #[test]
    fn a_point_is_converged_only_when_every_draw_converged() {
        let c = |converged, diverged, bounded| CellStats { finished: converged + diverged + bounded, converged, diverged, bounded, ..CellStats::default() };
        assert_eq!(c(3, 0, 0).verdict(), Some(Verdict::Converged));
        assert_eq!(c(2, 1, 0).verdict(), Some(Verdict::Diverged));
        assert_eq!(c(2, 0, 1).verdict(), Some(Verdict::Bounded));
        assert_eq!(c(0, 0, 0).verdict(), None);
        assert_eq!(c(1, 2, 1).probability(), Some(0.25));
    }
}

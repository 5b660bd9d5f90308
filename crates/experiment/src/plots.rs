//! PNG figures like the paper's Figs. 4–8, drawn with `plotters`' bitmap backend and
//! text from the DejaVu Sans font embedded by the `dejavu` crate (no system fonts).
//!
//! Each controller is drawn with the run that converged: its configured settings, or
//! the nearest converging ones (labelled so); a controller with neither is left out.

use std::path::Path;
use std::sync::Once;

use anyhow::{anyhow, Result};
use fjr_plant::Sample;
use nalgebra::SVector;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

use crate::runner::{Outcome, Searched};

/// Plot every this many samples (20 ms at T = 1 ms).
const DECIMATE: usize = 20;

/// A written figure: its title and file name (relative to the output directory).
#[derive(Debug, Clone)]
pub struct Figure {
    /// Title, e.g. "Fig. 4: link positions".
    pub title: String,
    /// File name.
    pub file: String,
}

/// Registers the embedded font as plotters' "sans-serif" (once per process).
pub(crate) fn fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded font is a valid TTF; a failure would only lose the text.
        let _ = register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    });
}

/// A plotters error as an anyhow error.
pub(crate) fn plot_error<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("drawing a figure: {e}")
}

/// The run to draw per controller, with its legend label.
fn drawn<const N: usize>(runs: &[Searched<N>]) -> Vec<(String, &Outcome<N>)> {
    runs.iter()
        .filter_map(|s| {
            if s.configured.converged() {
                Some((s.configured.controller.to_string(), &s.configured))
            } else {
                s.nearest.as_ref().map(|n| (format!("{} (nearest converging)", n.controller), n))
            }
        })
        .collect()
}

/// Figs. 4–8 for the experiment's runs, written into `dir`.
pub fn experiment_figures<const N: usize>(dir: &Path, runs: &[Searched<N>]) -> Result<Vec<Figure>> {
    let lines = drawn(runs);
    let mut figures = Vec::new();
    let mut add = |title: &str, file: &str| figures.push(Figure { title: title.into(), file: file.into() });
    joint_figure(&dir.join("fig4_link_positions.png"), "link position q_l [rad]", &lines, |s| s.ql, true)?;
    add("Fig. 4: link positions q_l(t) against the reference q_ld(t)", "fig4_link_positions.png");
    joint_figure(&dir.join("fig5_rotor_positions.png"), "rotor position q_m [rad]", &lines, |s| s.qm, false)?;
    add("Fig. 5: rotor positions q_m(t)", "fig5_rotor_positions.png");
    joint_figure(&dir.join("fig6_torques.png"), "motor torque τ_m [N·m]", &lines, |s| s.tau, false)?;
    add("Fig. 6: motor torques τ_m(t)", "fig6_torques.png");
    if let Some((label, nac)) = lines.iter().find(|(_, o)| o.controller == "NAC") {
        let theta: Vec<usize> = (0..nac.probe_names.len()).filter(|&i| nac.probe_names[i].starts_with("theta")).collect();
        probe_figure(&dir.join("fig7_nac_theta.png"), &format!("{label}: estimated parameters θ̂"), nac, &[theta])?;
        add("Fig. 7: NAC estimated parameters θ̂(t)", "fig7_nac_theta.png");
        let w: Vec<Vec<usize>> = (1..=N)
            .map(|j| (0..nac.probe_names.len()).filter(|&i| nac.probe_names[i].starts_with(&format!("w{j}_"))).collect())
            .collect();
        probe_figure(&dir.join("fig8_nac_weights.png"), &format!("{label}: output weights Ŵ"), nac, &w)?;
        add("Fig. 8: NAC output weights Ŵ(t) (one panel per column ŵ_i)", "fig8_nac_weights.png");
    }
    Ok(figures)
}

/// The [min, max] of some values, widened a little (and made non-empty).
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.filter(|x| x.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-9);
    (lo - pad, hi + pad)
}

/// One panel per joint of `value(sample)` for every run, with the reference if asked.
pub fn joint_figure<const N: usize>(
    path: &Path,
    ylabel: &str,
    runs: &[(String, &Outcome<N>)],
    value: fn(&Sample<N>) -> SVector<f64, N>,
    reference: bool,
) -> Result<()> {
    fonts();
    let root = BitMapBackend::new(path, (1200, 360 * N as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error)?;
    let t_end = runs.iter().filter_map(|(_, o)| o.log.samples.last()).map(|s| s.t).fold(1e-3, f64::max);
    for (i, area) in root.split_evenly((N, 1)).iter().enumerate() {
        let all = runs.iter().flat_map(|(_, o)| o.log.samples.iter().map(move |s| value(s)[i]));
        let refs = runs.iter().flat_map(|(_, o)| o.log.samples.iter().map(move |s| s.reference[i])).filter(|_| reference);
        let (lo, hi) = range(all.chain(refs));
        let mut chart = ChartBuilder::on(area)
            .caption(format!("joint {}", i + 1), ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..t_end, lo..hi)
            .map_err(plot_error)?;
        chart.configure_mesh().x_desc("t [s]").y_desc(ylabel).label_style(("sans-serif", 14)).draw().map_err(plot_error)?;
        if reference {
            if let Some((_, o)) = runs.first() {
                let pts = o.log.samples.iter().step_by(DECIMATE).map(|s| (s.t, s.reference[i]));
                chart
                    .draw_series(LineSeries::new(pts, BLACK.stroke_width(2)))
                    .map_err(plot_error)?
                    .label("reference q_ld")
                    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
            }
        }
        for (k, (label, o)) in runs.iter().enumerate() {
            let color = Palette99::pick(k).to_rgba();
            let pts = o.log.samples.iter().step_by(DECIMATE).map(|s| (s.t, value(s)[i]));
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(1)))
                .map_err(plot_error)?
                .label(label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(plot_error)?;
    }
    root.present().map_err(plot_error)
}

/// One panel per group of logged internal signals of `run` (indices into its probe).
pub fn probe_figure<const N: usize>(path: &Path, title: &str, run: &Outcome<N>, panels: &[Vec<usize>]) -> Result<()> {
    fonts();
    let root = BitMapBackend::new(path, (1200, 360 * panels.len().max(1) as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error)?;
    let t_end = run.probe.last().map_or(1e-3, |(t, _)| t.max(1e-3));
    for (area, indices) in root.split_evenly((panels.len().max(1), 1)).iter().zip(panels) {
        let (lo, hi) = range(run.probe.iter().flat_map(|(_, v)| indices.iter().map(move |&i| v[i])));
        let mut chart = ChartBuilder::on(area)
            .caption(title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..t_end, lo..hi)
            .map_err(plot_error)?;
        chart.configure_mesh().x_desc("t [s]").label_style(("sans-serif", 14)).draw().map_err(plot_error)?;
        for (k, &i) in indices.iter().enumerate() {
            let color = Palette99::pick(k).to_rgba();
            let pts = run.probe.iter().map(|(t, v)| (*t, v[i]));
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(1)))
                .map_err(plot_error)?
                .label(run.probe_names[i].as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 12))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(plot_error)?;
    }
    root.present().map_err(plot_error)
}

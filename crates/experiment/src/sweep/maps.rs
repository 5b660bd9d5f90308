//! A sweep's PNG maps (plotters, the fonts of [`crate::plots`]): over two axes a heat
//! map of the RMS of q̃l per joint, diverged points grey with their divergence time,
//! bounded-but-not-tracking points ringed, the configuration's own setting marked;
//! with Monte Carlo draws the convergence probability instead. Over one axis, the RMS
//! per joint as a line (with draws: the median and a 10–90 % band) and, with draws,
//! the convergence probability.
//!
//! Points are drawn at equal spacing in the axis's own scale (log or linear), value
//! labels under them.

use std::path::Path;

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::output::{short, CellStats};
use super::run::Verdict;
use super::spec::Axis;
use crate::plots::{fonts, plot_error};

/// Five stops of the viridis colour map (dark blue-violet to yellow).
const VIRIDIS: [(f64, f64, f64); 5] = [(68.0, 1.0, 84.0), (59.0, 82.0, 139.0), (33.0, 145.0, 140.0), (94.0, 201.0, 98.0), (253.0, 231.0, 37.0)];

/// The colour of `x` in [lo, hi], low dark, high bright.
fn color(x: f64, lo: f64, hi: f64) -> RGBColor {
    let f = if hi > lo { ((x - lo) / (hi - lo)).clamp(0.0, 1.0) } else { 0.5 };
    let s = f * (VIRIDIS.len() - 1) as f64;
    let k = (s.floor() as usize).min(VIRIDIS.len() - 2);
    let (a, b, t) = (VIRIDIS[k], VIRIDIS[k + 1], s - k as f64);
    let mix = |p: f64, q: f64| (p + (q - p) * t).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The value labels of an axis.
fn labels(a: &Axis) -> Vec<String> {
    a.values.iter().map(|v| v.number.map_or(v.label.clone(), short)).collect()
}

/// The label at index-space coordinate `x` (a value's index), or none between values.
fn label_at(labels: &[String], x: f64) -> String {
    let i = x.round();
    if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < labels.len() {
        labels[i as usize].clone()
    } else {
        String::new()
    }
}

/// The heat map over axes `x`, `y` of the points `cells` (x outermost).
pub fn heat_map(path: &Path, x: &Axis, y: &Axis, cells: &[CellStats], joints: usize, mc: bool) -> Result<()> {
    fonts();
    let panels = if mc { 1 } else { joints };
    let root = BitMapBackend::new(path, (620 * panels as u32 + 140, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error)?;
    let (maps, bar) = root.split_horizontally(620 * panels as u32);
    // log10 RMS over every point that covers the window, or the probability.
    let value = |c: &CellStats, j: usize| -> Option<f64> {
        if mc {
            c.probability()
        } else {
            c.quantile(j, 0.5).filter(|r| *r > 0.0).map(f64::log10)
        }
    };
    let all: Vec<f64> = cells.iter().flat_map(|c| (0..joints).filter_map(move |j| value(c, j))).collect();
    let (lo, hi) = if mc { (0.0, 1.0) } else { all.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v))) };
    let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (-3.0, 0.0) };
    let (xl, yl) = (labels(x), labels(y));
    let (nx, ny) = (x.values.len(), y.values.len());
    for (j, area) in maps.split_evenly((1, panels)).iter().enumerate() {
        let caption = if mc { "convergence probability".to_string() } else { format!("RMS of q̃l, joint {} [rad]", j + 1) };
        let mut chart = ChartBuilder::on(area)
            .caption(caption, ("sans-serif", 20))
            .margin(10)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(-0.5..nx as f64 - 0.5, -0.5..ny as f64 - 0.5)
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(x.title())
            .y_desc(y.title())
            .x_labels(nx.min(12))
            .y_labels(ny.min(12))
            .x_label_formatter(&|v| label_at(&xl, *v))
            .y_label_formatter(&|v| label_at(&yl, *v))
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(plot_error)?;
        for ix in 0..nx {
            for iy in 0..ny {
                let c = &cells[ix * ny + iy];
                let (x0, y0) = (ix as f64 - 0.5, iy as f64 - 0.5);
                let fill = match (c.verdict(), value(c, j)) {
                    (None, _) => WHITE,
                    (Some(Verdict::Diverged), _) if !mc => RGBColor(170, 170, 170),
                    (_, Some(v)) => color(v, lo, hi),
                    (_, None) => RGBColor(170, 170, 170),
                };
                chart.draw_series(std::iter::once(Rectangle::new([(x0, y0), (x0 + 1.0, y0 + 1.0)], fill.filled()))).map_err(plot_error)?;
                if mc {
                    continue;
                }
                let centre = (ix as f64, iy as f64);
                match c.verdict() {
                    Some(Verdict::Diverged) => {
                        let t = c.earliest_divergence.map_or(String::new(), |t| format!("{t:.1}"));
                        let style = TextStyle::from(("sans-serif", 11)).color(&BLACK).pos(plotters::style::text_anchor::Pos::new(
                            plotters::style::text_anchor::HPos::Center,
                            plotters::style::text_anchor::VPos::Center,
                        ));
                        chart.draw_series(std::iter::once(Text::new(format!("×{t}"), centre, style))).map_err(plot_error)?;
                    }
                    Some(Verdict::Bounded) => {
                        chart.draw_series(std::iter::once(Circle::new(centre, 6, BLACK.stroke_width(2)))).map_err(plot_error)?;
                    }
                    _ => {}
                }
            }
        }
        if let (Some(bx), Some(by)) = (x.base_position(), y.base_position()) {
            chart.draw_series([Circle::new((bx, by), 16, RED.stroke_width(3))]).map_err(plot_error)?;
        }
    }
    let title = if mc { "P(converged)" } else { "log10 RMS" };
    color_bar(&bar, title, lo, hi)?;
    root.present().map_err(plot_error)
}

/// A vertical colour bar from `lo` to `hi`.
fn color_bar(area: &DrawingArea<BitMapBackend, Shift>, title: &str, lo: f64, hi: f64) -> Result<()> {
    let hi = if hi > lo { hi } else { lo + 1.0 };
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 14))
        .margin_top(40)
        .margin_bottom(60)
        .margin_right(20)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(plot_error)?;
    chart.configure_mesh().disable_mesh().disable_x_axis().y_labels(6).label_style(("sans-serif", 12)).draw().map_err(plot_error)?;
    let steps = 100;
    chart
        .draw_series((0..steps).map(|k| {
            let (a, b) = (lo + (hi - lo) * k as f64 / steps as f64, lo + (hi - lo) * (k + 1) as f64 / steps as f64);
            Rectangle::new([(0.0, a), (1.0, b)], color(0.5 * (a + b), lo, hi).filled())
        }))
        .map_err(plot_error)?;
    Ok(())
}

/// The line plot over one axis: RMS per joint (median and 10–90 % band with draws)
/// and, with draws, the convergence probability.
pub fn line_plot(path: &Path, x: &Axis, cells: &[CellStats], joints: usize, mc: bool) -> Result<()> {
    fonts();
    let panels = if mc { 2 } else { 1 };
    let root = BitMapBackend::new(path, (1000, 420 * panels)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error)?;
    let areas = root.split_evenly((panels as usize, 1));
    let xl = labels(x);
    let n = x.values.len();
    let xr = -0.5..n as f64 - 0.5;
    let rms: Vec<f64> = cells.iter().flat_map(|c| c.rms.iter().flatten().copied()).filter(|r| *r > 0.0).collect();
    let (lo, hi) = rms.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    let (lo, hi) = if lo.is_finite() { (lo / 2.0, hi * 2.0) } else { (1e-3, 1.0) };
    let mut chart = ChartBuilder::on(&areas[0])
        .caption("RMS of q̃l over the window [rad]", ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(xr.clone(), (lo..hi).log_scale())
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .x_desc(x.title())
        .x_labels(n.min(12))
        .x_label_formatter(&|v| label_at(&xl, *v))
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(plot_error)?;
    for j in 0..joints {
        let c = Palette99::pick(j).to_rgba();
        let at = |q: f64| -> Vec<(f64, f64)> { (0..n).filter_map(|i| Some((i as f64, cells[i].quantile(j, q)?))).collect() };
        if mc {
            let mut band = at(0.1);
            band.extend(at(0.9).into_iter().rev());
            chart.draw_series(std::iter::once(Polygon::new(band, c.mix(0.25).filled()))).map_err(plot_error)?;
        }
        chart
            .draw_series(LineSeries::new(at(0.5), c.stroke_width(2)).point_size(3))
            .map_err(plot_error)?
            .label(if mc { format!("joint {} (median, 10–90 % band)", j + 1) } else { format!("joint {}", j + 1) })
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    if !mc {
        let diverged: Vec<(f64, f64)> = (0..n).filter(|&i| cells[i].diverged > 0).map(|i| (i as f64, lo * 1.3)).collect();
        chart
            .draw_series(diverged.iter().map(|&p| Cross::new(p, 6, BLACK.stroke_width(2))))
            .map_err(plot_error)?
            .label("diverged")
            .legend(|(x, y)| Cross::new((x + 10, y), 5, BLACK.stroke_width(2)));
    }
    if let Some(b) = x.base_position() {
        chart
            .draw_series(std::iter::once(PathElement::new(vec![(b, lo), (b, hi)], RED.stroke_width(2))))
            .map_err(plot_error)?
            .label("the configuration's setting")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
    }
    chart.configure_series_labels().label_font(("sans-serif", 13)).background_style(WHITE.mix(0.85)).border_style(BLACK).draw().map_err(plot_error)?;
    if mc {
        let mut p = ChartBuilder::on(&areas[1])
            .caption("convergence probability", ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(xr, 0.0..1.05)
            .map_err(plot_error)?;
        p.configure_mesh()
            .x_desc(x.title())
            .x_labels(n.min(12))
            .x_label_formatter(&|v| label_at(&xl, *v))
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(plot_error)?;
        let pts: Vec<(f64, f64)> = (0..n).filter_map(|i| Some((i as f64, cells[i].probability()?))).collect();
        p.draw_series(LineSeries::new(pts, BLUE.stroke_width(2)).point_size(3)).map_err(plot_error)?;
        if let Some(b) = x.base_position() {
            p.draw_series(std::iter::once(PathElement::new(vec![(b, 0.0), (b, 1.05)], RED.stroke_width(2)))).map_err(plot_error)?;
        }
    }
    root.present().map_err(plot_error)
}

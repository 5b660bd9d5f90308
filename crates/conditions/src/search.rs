//! Extremization of a smooth function of one variable on an interval: a dense grid,
//! then golden-section refinement on the two grid cells around the best grid point.
//! Used for the workspace sweeps of Properties 1–2 and for sup ‖q̇ld(t)‖.

/// Where a maximum (or minimum) was found and its value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extremum {
    /// The argument.
    pub at: f64,
    /// The function's value there.
    pub value: f64,
}

/// The maximum of `f` on `[lo, hi]` from `points` ≥ 2 grid points plus 60
/// golden-section iterations on the bracket around the best grid point (exact for the
/// grid, and locally exact when the maximum is interior to that bracket).
pub fn maximize(f: impl Fn(f64) -> f64, lo: f64, hi: f64, points: usize) -> Extremum {
    let points = points.max(2);
    let step = (hi - lo) / (points - 1) as f64;
    let at = |i: usize| lo + i as f64 * step;
    let best = (0..points)
        .map(|i| (i, f(at(i))))
        .fold((0, f64::NEG_INFINITY), |b, c| if c.1 > b.1 { c } else { b });
    let (mut a, mut b) = (at(best.0.saturating_sub(1)), at((best.0 + 1).min(points - 1)));
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    let mut found = Extremum { at: at(best.0), value: best.1 };
    for _ in 0..60 {
        let (c, d) = (b - ratio * (b - a), a + ratio * (b - a));
        let (fc, fd) = (f(c), f(d));
        for (x, v) in [(c, fc), (d, fd)] {
            if v > found.value {
                found = Extremum { at: x, value: v };
            }
        }
        if fc > fd {
            b = d;
        } else {
            a = c;
        }
    }
    found
}

/// The minimum of `f` on `[lo, hi]`, as [`maximize`] of −f.
pub fn minimize(f: impl Fn(f64) -> f64, lo: f64, hi: f64, points: usize) -> Extremum {
    let m = maximize(|x| -f(x), lo, hi, points);
    Extremum { at: m.at, value: -m.value }
}

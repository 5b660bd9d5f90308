//! The anatomy of a diverged run: which logged signal grew first, on which joint, how
//! fast and at what frequency (docs/equations.md §3, "Gains": show "which loop, which signal grows
//! first").
//!
//! For each joint and each [`Signal`] the envelope at a sample is the half range
//! (max − min)/2 of the signal over the trailing [`ENVELOPE_WINDOW_S`]; its baseline is
//! the median of the envelope over [`BASELINE_S`] (for a run ending before 4 s, twice
//! that window's end, over [t_end/4, t_end/2]); the onset is the time from which the envelope stays
//! above [`GROWTH_FACTOR`] × baseline up to the divergence. The growth phase spans a
//! factor [`PHASE_SPAN`] on either side of that threshold: from the last envelope
//! at most baseline × [`GROWTH_FACTOR`] / [`PHASE_SPAN`] before the onset to the first
//! at least baseline × [`GROWTH_FACTOR`] × [`PHASE_SPAN`] after it (or the end of the
//! run). Over it the growth rate is the least-squares slope of ln(envelope), and the
//! frequency is counted from the zero crossings of the signal minus its least-squares
//! line, smoothed over [`SMOOTHING_S`].

use fjr_plant::{RunLog, Sample};

/// Length of the trailing window of the envelope \[s\]: one period of a 4 Hz
/// oscillation (the NAC's, `configs/nac-diagnosis/README.md`), so that the half range
/// of an oscillation at 4 Hz or faster is its amplitude, without ripple.
pub const ENVELOPE_WINDOW_S: f64 = 0.25;

/// Where the baseline is taken \[s\]: after most of the trajectory's rise (76)–(77)
/// (1 − e^{−2t³} > 0.86 from 1 s). Runs ending before 4 s (the default experiment's
/// AJTF and ANN) take it from [t_end/4, t_end/2] instead, during the rise.
pub const BASELINE_S: [f64; 2] = [1.0, 2.0];

/// An envelope this many times its baseline, for good, is growth: well above the
/// variation of a converging run's envelopes (the default experiment's five converging
/// runs stay within 2.8 × their baselines from 2 s to 50 s).
pub const GROWTH_FACTOR: f64 = 10.0;

/// The growth phase spans this factor of the envelope below and above the onset's
/// threshold: the rate is then the rate at the onset, not an average with the slow
/// drift that precedes it (the NAC's envelopes double between 1 s and 3 s, then grow
/// faster and faster), and the phase holds several periods of an oscillation.
pub const PHASE_SPAN: f64 = 3.0;

/// Width of the moving average before zero crossings are counted \[s\]: sample-to-
/// sample chatter (quantized positions in a backward difference, DC-BD's ζ̇) would
/// count as crossings; an oscillation at 4 Hz loses 1 % of its amplitude.
pub const SMOOTHING_S: f64 = 0.02;

/// Zero crossings needed for a frequency: three, one full period.
pub const MIN_CROSSINGS: usize = 3;

/// A candidate signal of one joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Signal {
    /// Link tracking error q̃l = q_ld − q_l (the link loop).
    TrackingError,
    /// Spring deflection q_m − q_l (the elastic coupling).
    Deflection,
    /// Rotor velocity q̇_m (the rotor loop).
    RotorVelocity,
    /// The controller's command τm (before saturation).
    Torque,
}

impl Signal {
    /// Every candidate, in table order.
    pub const ALL: [Signal; 4] = [Signal::TrackingError, Signal::Deflection, Signal::RotorVelocity, Signal::Torque];

    /// Its name in the report.
    pub fn label(self) -> &'static str {
        match self {
            Signal::TrackingError => "tracking error q̃l = q_ld − q_l",
            Signal::Deflection => "deflection q_m − q_l",
            Signal::RotorVelocity => "rotor velocity q̇_m",
            Signal::Torque => "torque τm (commanded)",
        }
    }

    fn value<const N: usize>(self, s: &Sample<N>, joint: usize) -> f64 {
        match self {
            Signal::TrackingError => s.reference[joint] - s.ql[joint],
            Signal::Deflection => s.qm[joint] - s.ql[joint],
            Signal::RotorVelocity => s.qmd[joint],
            Signal::Torque => s.tau_commanded[joint],
        }
    }
}

/// How one signal of one joint grew before the divergence.
#[derive(Clone, Debug, PartialEq)]
pub struct Growth {
    /// The signal.
    pub signal: Signal,
    /// The joint (0-based).
    pub joint: usize,
    /// Median envelope over the baseline window.
    pub baseline: f64,
    /// Time from which the envelope stays above [`GROWTH_FACTOR`] × baseline \[s\].
    pub onset: Option<f64>,
    /// The growth phase [start, end] around the onset \[s\].
    pub phase: Option<[f64; 2]>,
    /// Log-slope of the envelope over the growth phase \[1/s\].
    pub rate: Option<f64>,
    /// Dominant frequency over the growth phase \[Hz\].
    pub frequency: Option<f64>,
    /// Largest envelope of the run.
    pub peak: f64,
}

/// The anatomy of a diverged run: every signal of every joint, by onset (earliest
/// first, then those that never grew).
#[derive(Clone, Debug, PartialEq)]
pub struct Anatomy {
    /// The baseline window used \[s\].
    pub baseline_window: [f64; 2],
    /// One row per joint and signal.
    pub rows: Vec<Growth>,
}

impl Anatomy {
    /// The signal that grew first, if any did.
    pub fn first(&self) -> Option<&Growth> {
        self.rows.first().filter(|g| g.onset.is_some())
    }
}

/// The anatomy of `log`'s divergence; `None` for a run that did not diverge.
pub fn anatomy<const N: usize>(log: &RunLog<N>) -> Option<Anatomy> {
    log.divergence.as_ref()?;
    let t: Vec<f64> = log.samples.iter().map(|s| s.t).collect();
    let end = t.last().copied().unwrap_or(0.0);
    let baseline_window = if end >= 2.0 * BASELINE_S[1] { BASELINE_S } else { [end / 4.0, end / 2.0] };
    let mut rows: Vec<Growth> = (0..N)
        .flat_map(|joint| Signal::ALL.map(|signal| (joint, signal)))
        .map(|(joint, signal)| {
            let x: Vec<f64> = log.samples.iter().map(|s| signal.value(s, joint)).collect();
            growth(signal, joint, &t, &x, baseline_window)
        })
        .collect();
    rows.sort_by(|a, b| a.onset.unwrap_or(f64::INFINITY).total_cmp(&b.onset.unwrap_or(f64::INFINITY)));
    Some(Anatomy { baseline_window, rows })
}

/// The growth of one signal `x` sampled at times `t`.
fn growth(signal: Signal, joint: usize, t: &[f64], x: &[f64], [b0, b1]: [f64; 2]) -> Growth {
    let env = envelope(t, x);
    let mut base: Vec<f64> = (0..t.len()).filter(|&k| t[k] >= b0 && t[k] <= b1).map(|k| env[k]).collect();
    base.sort_by(f64::total_cmp);
    let baseline = base.get(base.len() / 2).copied().unwrap_or(f64::NAN);
    let peak = env.iter().copied().fold(0.0, f64::max);
    let mut g = Growth { signal, joint, baseline, onset: None, phase: None, rate: None, frequency: None, peak };
    if baseline.is_nan() || baseline <= 0.0 {
        return g;
    }
    // The onset: after the last sample (from the baseline window on) at or below the
    // threshold, if the run ends above it.
    let first = t.partition_point(|&tk| tk < b0);
    let above = |k: usize, factor: f64| env[k] > factor * baseline;
    let Some(onset) = (first..t.len()).rev().take_while(|&k| above(k, GROWTH_FACTOR)).last() else {
        return g;
    };
    let start = (first..onset).rev().find(|&k| !above(k, GROWTH_FACTOR / PHASE_SPAN)).unwrap_or(first);
    let stop = (onset..t.len()).find(|&k| above(k, GROWTH_FACTOR * PHASE_SPAN)).unwrap_or(t.len() - 1);
    g.onset = Some(t[onset]);
    g.phase = Some([t[start], t[stop]]);
    let phase = start..=stop;
    let (tl, ln): (Vec<f64>, Vec<f64>) =
        phase.clone().filter(|&k| env[k] > 0.0).map(|k| (t[k], env[k].ln())).unzip();
    g.rate = line_fit(&tl, &ln).map(|(slope, _)| slope);
    g.frequency = frequency(&t[phase.clone()], &x[phase]);
    g
}

/// The half range (max − min)/2 of `x` over the trailing [`ENVELOPE_WINDOW_S`] at
/// each sample (non-finite values are ignored).
fn envelope(t: &[f64], x: &[f64]) -> Vec<f64> {
    trailing(t, x, ENVELOPE_WINDOW_S, |w| {
        let (lo, hi) = w.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
        0.5 * (hi - lo)
    })
}

/// `f` of the samples of `x` in the trailing window (t_k − `width`, t_k], at each k.
fn trailing(t: &[f64], x: &[f64], width: f64, f: impl Fn(&[f64]) -> f64) -> Vec<f64> {
    let mut from = 0;
    (0..t.len())
        .map(|k| {
            while t[k] - t[from] >= width {
                from += 1;
            }
            f(&x[from..=k])
        })
        .collect()
}

/// The least-squares line y ≈ slope·t + intercept (`None` for fewer than two
/// distinct times).
fn line_fit(t: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    let n = t.len() as f64;
    let (tm, ym) = (t.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let stt: f64 = t.iter().map(|ti| (ti - tm).powi(2)).sum();
    let sty: f64 = t.iter().zip(y).map(|(ti, yi)| (ti - tm) * (yi - ym)).sum();
    (t.len() >= 2 && stt > 0.0).then(|| (sty / stt, ym - sty / stt * tm))
}

/// The dominant frequency of `x` at times `t`: zero crossings of `x` minus its
/// least-squares line, averaged over [`SMOOTHING_S`]; (crossings − 1) half periods
/// between the first and the last (`None` for fewer than [`MIN_CROSSINGS`]).
fn frequency(t: &[f64], x: &[f64]) -> Option<f64> {
    let (slope, intercept) = line_fit(t, x)?;
    let detrended: Vec<f64> = t.iter().zip(x).map(|(ti, xi)| xi - (slope * ti + intercept)).collect();
    let d = trailing(t, &detrended, SMOOTHING_S, |w| w.iter().sum::<f64>() / w.len() as f64);
    let crossings: Vec<f64> = (1..d.len())
        .filter(|&k| (d[k - 1] < 0.0) != (d[k] < 0.0))
        .map(|k| t[k - 1] + (t[k] - t[k - 1]) * d[k - 1] / (d[k - 1] - d[k]))
        .collect();
    let (&c0, &c1) = (crossings.first()?, crossings.last()?);
    (crossings.len() >= MIN_CROSSINGS).then(|| (crossings.len() - 1) as f64 / (2.0 * (c1 - c0)))
}

#[cfg(test)]
mod tests {
    use std::f64::consts::TAU;

    use fjr_plant::{Divergence, DivergenceCause, RunLog, Sample};
    use nalgebra::Vector2;

    use super::{anatomy, Signal};

    const T: f64 = 1e-3;

    /// A 2-joint log over [0, `end`] tracking a slow sinusoid, with `extra(t)` added
    /// to joint `joint`'s `signal`; diverged at `end` when `diverged`.
    fn log(end: f64, diverged: bool, joint: usize, signal: Signal, extra: impl Fn(f64) -> f64) -> RunLog<2> {
        let samples = (0..=(end / T).round() as usize)
            .map(|k| {
                let t = k as f64 * T;
                let slow = |a: f64, w: f64| Vector2::new(a * (w * t).sin(), a * (1.3 * w * t).cos());
                let reference = slow(0.4, 1.5);
                let mut err = slow(1e-3, 3.0);
                let mut deflection = slow(0.01, 1.5);
                let mut qmd = slow(0.6, 1.5);
                let mut tau = slow(2.0, 1.5);
                let v = match signal {
                    Signal::TrackingError => &mut err,
                    Signal::Deflection => &mut deflection,
                    Signal::RotorVelocity => &mut qmd,
                    Signal::Torque => &mut tau,
                };
                v[joint] += extra(t);
                let ql = reference - err;
                Sample {
                    t,
                    ql,
                    qld: Vector2::zeros(),
                    qm: ql + deflection,
                    qmd,
                    tau_commanded: tau,
                    tau,
                    reference,
                    reference_velocity: Vector2::zeros(),
                    limit_switches: [false; 2],
                }
            })
            .collect();
        let divergence = diverged.then_some(Divergence { t: end, cause: DivergenceCause::PositionBound { joint, value: 1e3 } });
        RunLog { controller: "test", period: T, samples, divergence, rms_window: [20.0, 50.0], rms: None }
    }

    #[test]
    fn a_growing_oscillation_in_joint_1s_deflection_is_found_first_with_its_rate_and_frequency() {
        // 1e-3·e^{1.5 t} sin(2π·4 t) on the slow deflection (half range ≈ 1e-3 over
        // 0.25 s): baseline ≈ 1e-3·e^{1.5·1.5} + 1e-3, 10× it at ≈ 1.5 + ln 11 / 1.5 s.
        let (rate, hz) = (1.5, 4.0);
        let a = anatomy(&log(8.0, true, 0, Signal::Deflection, |t| 1e-3 * (rate * t).exp() * (TAU * hz * t).sin())).unwrap();
        let first = a.first().unwrap();
        assert_eq!((first.signal, first.joint), (Signal::Deflection, 0));
        let onset = first.onset.unwrap();
        assert!((2.8..3.4).contains(&onset), "onset {onset}");
        assert!((first.rate.unwrap() - rate).abs() < 0.1, "rate {:?}", first.rate);
        assert!((first.frequency.unwrap() - hz).abs() < 0.1, "frequency {:?}", first.frequency);
        assert!(a.rows[1..].iter().all(|g| g.onset.is_none()), "{:?}", a.rows);
        assert_eq!(a.rows.len(), 8);
    }

    #[test]
    fn a_fast_torque_blow_up_on_joint_2_is_found_first() {
        let a = anatomy(&log(5.0, true, 1, Signal::Torque, |t| if t > 4.0 { 1e-2 * (20.0 * (t - 4.0)).exp() } else { 0.0 })).unwrap();
        let first = a.first().unwrap();
        assert_eq!((first.signal, first.joint), (Signal::Torque, 1));
        assert!((4.0..4.5).contains(&first.onset.unwrap()), "{first:?}");
    }

    #[test]
    fn a_short_run_takes_its_baseline_from_its_first_half() {
        let a = anatomy(&log(2.0, true, 0, Signal::RotorVelocity, |t| 1e-3 * (4.0 * t).exp() * (TAU * 6.0 * t).sin())).unwrap();
        assert_eq!(a.baseline_window, [0.5, 1.0]);
        let first = a.first().unwrap();
        assert_eq!((first.signal, first.joint), (Signal::RotorVelocity, 0));
        assert!((first.frequency.unwrap() - 6.0).abs() < 0.2, "{first:?}");
    }

    #[test]
    fn a_diverged_run_without_growth_has_no_first_signal() {
        let a = anatomy(&log(6.0, true, 0, Signal::Deflection, |_| 0.0)).unwrap();
        assert!(a.first().is_none());
        assert!(a.rows.iter().all(|g| g.onset.is_none() && g.baseline > 0.0));
    }

    #[test]
    fn a_converged_run_has_no_anatomy() {
        assert_eq!(anatomy(&log(6.0, false, 0, Signal::Deflection, |t| 1e-5 * (1.5 * t).exp())), None);
    }
}

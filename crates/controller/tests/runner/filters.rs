//! Tests of the derivative filters (71)–(75).

use fjr_controller::filters::{
    AverageVelocityFilter, DerivativeFilter, Discretization, FilterError, RigVelocityFilter,
    RIG_AVERAGE_ORDER, RIG_LAMBDA, RIG_PERIOD,
};
use nalgebra::SVector;

const T: f64 = RIG_PERIOD;
const LAMBDA: f64 = RIG_LAMBDA;
const P: usize = RIG_AVERAGE_ORDER;

// ---------------------------------------------------------------- (71)–(73)

#[test]
fn average_filter_is_exact_for_ramps_after_warm_up() {
    let slope = SVector::from([0.7, -1.3]);
    let q0 = SVector::from([0.2, 1.0]);
    let mut f = RigVelocityFilter::<2>::new(P, T).unwrap();
    for k in 0..200u32 {
        let v = f.update(q0 + slope * (f64::from(k) * T));
        if k == 0 {
            assert_eq!(v, SVector::<f64, 2>::zeros(), "no startup spike");
        }
        // All 2p + 2 taps see real samples from k = 2p + 1 on.
        if k as usize > 2 * P {
            assert!((v - slope).amax() < 1e-9, "k = {k}: {v:?}");
        } else {
            assert!((v - slope).amax() > 1e-3, "k = {k}: still warming up");
        }
    }
}

#[test]
fn average_filter_group_delay_is_p_plus_half_samples() {
    // For q = α t²/2 the antisymmetric FIR returns the exact velocity at its centre,
    // (p + ½) samples back: v(k) = α (k − p − ½) T.
    let alpha = 3.0;
    for p in [1usize, 2, 4, 7] {
        let mut f = AverageVelocityFilter::<1, 8>::new(p, T).unwrap();
        assert!((f.group_delay() - (p as f64 + 0.5) * T).abs() < 1e-18);
        for k in 0..100u32 {
            let t = f64::from(k) * T;
            let v = f.update(SVector::from([0.5 * alpha * t * t]))[0];
            if k as usize > 2 * p {
                let expect = alpha * (t - f.group_delay());
                assert!((v - expect).abs() < 1e-9, "p = {p}, k = {k}: {v} vs {expect}");
            }
        }
    }
    println!("rig velocity filter group delay: {} ms", RigVelocityFilter::<1>::new(P, T).unwrap().group_delay() * 1e3);
}

#[test]
fn average_filter_attenuates_quantization_jitter() {
    // A ramp read by the rig's link encoder: Δ = 2π / (4096·4·6.4).
    let delta = 2.0 * std::f64::consts::PI / (4096.0 * 4.0 * 6.4);
    let quantize = |x: f64| (x / delta).round() * delta;
    let slope = 0.3137;
    let mut f = RigVelocityFilter::<1>::new(P, T).unwrap();
    let mut prev = quantize(0.0);
    let (mut raw_max, mut raw_ss, mut filt_max, mut filt_ss, mut n) = (0.0f64, 0.0, 0.0f64, 0.0, 0.0);
    for k in 0..5000u32 {
        let q = quantize(slope * f64::from(k) * T);
        let v = f.update(SVector::from([q]))[0];
        let raw = (q - prev) / T;
        prev = q;
        if k as usize > 2 * P + 1 {
            raw_max = raw_max.max((raw - slope).abs());
            filt_max = filt_max.max((v - slope).abs());
            raw_ss += (raw - slope).powi(2);
            filt_ss += (v - slope).powi(2);
            n += 1.0;
        }
    }
    let (raw_rms, filt_rms) = ((raw_ss / n).sqrt(), (filt_ss / n).sqrt());
    println!(
        "quantized ramp: backward difference error max {raw_max:.4e} rms {raw_rms:.4e}; \
         average filter max {filt_max:.4e} rms {filt_rms:.4e} rad/s"
    );
    // Rounding error |e| ≤ Δ/2 and Σ|h_j| = 2/((p+1)T) bound the filter's error by
    // Δ/((p+1)T), a factor p + 1 below the backward difference's Δ/T.
    let bound = delta / ((P as f64 + 1.0) * T);
    assert!(filt_max <= bound * (1.0 + 1e-9), "{filt_max} > {bound}");
    assert!(raw_max > 0.5 * delta / T);
    // For white rounding noise the rms gain ratio is (p + 1)^(−3/2) ≈ 0.089.
    assert!(filt_rms < 0.2 * raw_rms);
}

#[test]
fn average_filter_rejects_bad_configuration() {
    assert_eq!(AverageVelocityFilter::<1, 5>::new(5, T).err(), Some(FilterError::WindowExceedsCapacity));
    assert_eq!(AverageVelocityFilter::<1, 5>::new(4, 0.0).err(), Some(FilterError::InvalidPeriod));
    assert_eq!(AverageVelocityFilter::<1, 5>::new(4, f64::NAN).err(), Some(FilterError::InvalidPeriod));
    assert_eq!(DerivativeFilter::<1, 1>::new(-1.0, T, Discretization::Zoh).err(), Some(FilterError::InvalidBandwidth));
    assert_eq!(DerivativeFilter::<1, 2>::new(LAMBDA, -T, Discretization::Tustin).err(), Some(FilterError::InvalidPeriod));
}

/// A filter error passed on as a controller's error keeps what went wrong: the
/// window, not a period that was fine.
#[test]
fn a_filter_error_keeps_its_reason_through_the_controllers_error() {
    use std::error::Error;
    let e = fjr_controller::GainError::from(FilterError::WindowExceedsCapacity);
    assert_eq!(e, fjr_controller::GainError::Filter(FilterError::WindowExceedsCapacity));
    assert!(e.to_string().contains("averaging window p + 1 exceeds"), "{e}");
    let source = e.source().expect("the filter error is the source");
    assert_eq!(source.to_string(), FilterError::WindowExceedsCapacity.to_string());
    assert!(FilterError::InvalidBandwidth.to_string().contains("lambda"));
}

#[test]
fn average_filter_reset_restarts_from_rest() {
    let mut f = RigVelocityFilter::<1>::new(P, T).unwrap();
    for k in 0..50u32 {
        f.update(SVector::from([f64::from(k)]));
    }
    f.reset(SVector::from([2.0]));
    assert_eq!(f.update(SVector::from([2.0]))[0], 0.0);
}

// ---------------------------------------------------------------- (74)–(75)

const METHODS: [Discretization; 2] = [Discretization::Zoh, Discretization::Tustin];

/// Runs a fresh filter G1^S from rest at 0 on u(kT), two channels (u and −3u),
/// returns the worst |y_k − y_c(kT)| over k < steps and the last y_k − y_c(kT),
/// checking the channels agree.
fn worst_error<const S: usize>(
    method: Discretization,
    steps: u32,
    u: impl Fn(f64) -> f64,
    y_c: impl Fn(f64) -> f64,
) -> (f64, f64) {
    let mut f = DerivativeFilter::<2, S>::new(LAMBDA, T, method).unwrap();
    f.reset(SVector::zeros());
    let (mut worst, mut last) = (0.0f64, 0.0);
    for k in 0..steps {
        let t = f64::from(k) * T;
        let y = f.update(SVector::from([u(t), -3.0 * u(t)]));
        assert!((y[1] + 3.0 * y[0]).abs() <= 1e-9 * (1.0 + y[0].abs()), "channels are independent");
        last = y[0] - y_c(t);
        worst = worst.max(last.abs());
    }
    (worst, last)
}

#[test]
fn step_response() {
    let l = LAMBDA;
    let g1 = |t: f64| l * (-l * t).exp();
    let g2 = |t: f64| l * l * (1.0 - l * t) * (-l * t).exp();
    for m in METHODS {
        let (e1, _) = worst_error::<1>(m, 1000, |_| 1.0, g1);
        let (e2, _) = worst_error::<2>(m, 1000, |_| 1.0, g2);
        println!("step, {m:?}: max error G1 {e1:.3e} (peak {l}), G1² {e2:.3e} (peak {})", l * l);
        match m {
            // A step is piecewise constant: ZOH is exact at the samples.
            Discretization::Zoh => assert!(e1 < 1e-10 && e2 < 1e-8),
            // Tustin averages the jump over the first period: y(0) = λ/(1 + λT/2),
            // G1 error ≈ λ·λT/2; G1² error ≈ λ²·λT at k = 0.
            Discretization::Tustin => {
                assert!(e1 < 1.05 * l * l * T / 2.0);
                assert!(e2 < 1.05 * l * l * l * T);
            }
        }
    }
}

#[test]
fn ramp_response() {
    let l = LAMBDA;
    let g1 = |t: f64| 1.0 - (-l * t).exp();
    let g2 = |t: f64| l * l * t * (-l * t).exp();
    for m in METHODS {
        let (e1, last1) = worst_error::<1>(m, 3000, |t| t, g1);
        let (e2, last2) = worst_error::<2>(m, 3000, |t| t, g2);
        println!("unit ramp, {m:?}: max error G1 {e1:.3e} (final {last1:.3e}), G1² {e2:.3e} (final {last2:.3e})");
        match m {
            // The staircase of a ramp carries a sawtooth of amplitude T/2 that the
            // high-frequency gains λ (G1) and λ² (G1²) pass. Final-value theorem on
            // H(z)·Tz/(z−1)²: G1 settles at λT/(1 − Φ) ≈ 1 + λT/2, G1² at
            // λ²T(1 − Φ(1 + λT))/(1 − Φ)² ≈ λ²T/2 instead of 1 and 0 — matched to
            // round-off; on the transient the extra relative error λT of G1² adds.
            Discretization::Zoh => {
                let phi = (-l * T).exp();
                assert!((last1 - (l * T / (1.0 - phi) - 1.0)).abs() < 1e-9);
                assert!((last2 - l * l * T * (1.0 - phi * (1.0 + l * T)) / (1.0 - phi).powi(2)).abs() < 1e-9);
                assert!(e1 < 1.05 * l * T / 2.0);
                assert!(e2 < 1.05 * (l * l * T / 2.0 + l * T * l / std::f64::consts::E));
            }
            // The trapezoidal rule is exact for the ramp's final value (double zero at
            // z = 1 is kept) and second order on the transient: errors O((λT)²).
            Discretization::Tustin => {
                assert!(last1.abs() < 1e-9 && last2.abs() < 1e-9);
                assert!(e1 < (l * T).powi(2) && e2 < l * (l * T).powi(2));
            }
        }
    }
}

/// Least-squares amplitude and phase of y ≈ A sin(ωt) + B cos(ωt) over samples.
fn fit(samples: &[(f64, f64)], w: f64) -> (f64, f64) {
    let (mut ss, mut sc, mut cc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(t, y) in samples {
        let (s, c) = (w * t).sin_cos();
        ss += s * s;
        sc += s * c;
        cc += c * c;
        ys += y * s;
        yc += y * c;
    }
    let det = ss * cc - sc * sc;
    let a = (ys * cc - yc * sc) / det;
    let b = (yc * ss - ys * sc) / det;
    (a.hypot(b), b.atan2(a))
}

/// The continuous G1(jω)^S: (gain, phase).
fn g1_pow(w: f64, s: i32) -> (f64, f64) {
    let gain = LAMBDA * w / w.hypot(LAMBDA);
    let phase = std::f64::consts::FRAC_PI_2 - (w / LAMBDA).atan();
    (gain.powi(s), phase * f64::from(s))
}

fn sine_check<const S: usize>() {
    for w in [0.5, 1.0, 10.0, 50.0] {
        let (g, ph) = g1_pow(w, S as i32);
        for m in METHODS {
            let mut f = DerivativeFilter::<1, S>::new(LAMBDA, T, m).unwrap();
            f.reset(SVector::zeros());
            let start = 4.0; // transients ∝ t^{S−1} e^{−λt} are < 1e-15 by then
            let steps = ((start + 2.0 * std::f64::consts::TAU / w) / T) as u32;
            let mut samples = Vec::new();
            for k in 0..steps {
                let t = f64::from(k) * T;
                let y = f.update(SVector::from([(w * t).sin()]))[0];
                if t >= start {
                    samples.push((t, y));
                }
            }
            let (gd, phd) = fit(&samples, w);
            // Complex relative error |H/G − 1| from gain and phase.
            let rel = ((gd / g) * (phd - ph).cos() - 1.0).hypot((gd / g) * (phd - ph).sin());
            // ZOH, to first order in T (expand z = e^{jωT}, Φ = e^{−λT} in the step-invariant
            // H(z)): G1: H = λ(z−1)/(z−Φ) ≈ G1 (1 + λT/2);
            // G1²: H = λ²(z−1)(z−Φ−λTΦ)/(z−Φ)² ≈ G1² (1 + λT + λ²T/(2jω)).
            // Tolerance: 1.1 × that first-order error. Tustin: the warping
            // ω → (2/T)tan(ωT/2) ≈ ω(1 + (ωT)²/12) gives ≈ S (ωT)²/12; tolerance 2×.
            let tol = match (m, S) {
                (Discretization::Zoh, 1) => 1.1 * LAMBDA * T / 2.0,
                (Discretization::Zoh, _) => 1.1 * LAMBDA * T * (1.0 + (LAMBDA / (2.0 * w)).powi(2)).sqrt(),
                (Discretization::Tustin, _) => 2.0 * S as f64 * (w * T).powi(2) / 12.0 + 1e-9,
            };
            println!(
                "G1^{S} sine ω = {w:>4}: {m:?} gain {gd:.6} (|G| = {g:.6}), phase {phd:.6} (∠G = {ph:.6}), \
                 |H/G − 1| = {rel:.2e} ≤ {tol:.2e}"
            );
            assert!(rel < tol);
        }
    }
}

#[test]
fn sine_response_first_derivative() {
    sine_check::<1>();
}

#[test]
fn sine_response_second_derivative() {
    sine_check::<2>();
}

#[test]
fn second_derivative_of_sin_converges_to_g1_squared() {
    // q = sin t: y(t) → |G1(j)|² sin(t + 2∠G1(j)) — a lagged, slightly shrunk −sin t.
    let (g, ph) = g1_pow(1.0, 2);
    println!("G1(j)² = {g:.6} ∠ {ph:.6} rad (exact second derivative: 1 ∠ π)");
    for m in METHODS {
        let mut f = DerivativeFilter::<1, 2>::new(LAMBDA, T, m).unwrap();
        let mut worst = 0.0f64;
        for k in 0..15_000u32 {
            let t = f64::from(k) * T;
            let y = f.update(SVector::from([t.sin()]))[0];
            if t >= 5.0 {
                worst = worst.max((y - g * (t + ph).sin()).abs());
            }
        }
        // ZOH bias ≈ (λ²T/2)·|q̇| = 0.05; Tustin O(T²).
        let tol = match m {
            Discretization::Zoh => 1.1 * LAMBDA * LAMBDA * T / 2.0,
            Discretization::Tustin => 1e-5,
        };
        println!("  {m:?}: max |y − G1(j)² sin| over t ∈ [5, 15] = {worst:.3e} (tolerance {tol:.1e})");
        assert!(worst < tol);
    }
}

#[test]
fn rig_filter_is_zoh_and_primes_from_first_sample() {
    let mut rig = DerivativeFilter::<2, 1>::rig();
    let mut zoh = DerivativeFilter::<2, 1>::new(LAMBDA, T, Discretization::default()).unwrap();
    assert_eq!(Discretization::default(), Discretization::Zoh);
    let u0 = SVector::from([0.6, -0.2]);
    assert!(rig.update(u0).amax() < 1e-12, "no startup spike");
    zoh.update(u0);
    for k in 1..100u32 {
        let u = u0 * (1.0 + f64::from(k) * 1e-2);
        assert_eq!(rig.update(u), zoh.update(u));
    }
}

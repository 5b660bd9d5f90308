//! Tests of the reference trajectory (76)–(77) and its analytic jet.

use fjr_controller::trajectory::{paper_rig, PaperTrajectory, ReferenceTrajectory};
use fjr_controller::Jet;
use nalgebra::SVector;

/// Derivative `n` (0 = position) of a jet as a vector.
fn deriv<const N: usize>(j: &Jet<SVector<f64, N>, 5>, n: usize) -> SVector<f64, N> {
    [j[0], j[1], j[2], j[3], j[4]][n]
}

/// Sixth-order central difference of derivative `n` at `t` with step `h`.
fn fd6<const N: usize>(tr: &impl ReferenceTrajectory<N>, n: usize, t: f64, h: f64) -> SVector<f64, N> {
    let f = |k: f64| deriv(&tr.jet(t + k * h), n);
    (f(3.0) - f(2.0) * 9.0 + f(1.0) * 45.0 - f(-1.0) * 45.0 + f(-2.0) * 9.0 - f(-3.0)) / (60.0 * h)
}

/// Sample times: dense in the transient [0, 2] (from 0.01 so the stencil stays at
/// t > 0), then sparser up to 50 s.
fn sample_times() -> impl Iterator<Item = f64> {
    let transient = (1..=200).map(|i| 0.01 * f64::from(i));
    let rest = (0..=480).map(|i| 2.0 + 0.1 * f64::from(i) + 0.0137);
    transient.chain(rest).filter(|&t| t <= 50.0)
}

fn check_derivatives<const N: usize>(tr: &impl ReferenceTrajectory<N>) {
    // h = 1e-3: truncation h⁶ f⁽⁷⁾/140 is < 1e-13 here; round-off ≈ 2 eps |f| / h ≈ 4e-13 |f|.
    let h = 1e-3;
    let mut worst = [0.0f64; 4];
    for t in sample_times() {
        let j = tr.jet(t);
        for (n, worst_n) in worst.iter_mut().enumerate() {
            let analytic = deriv(&j, n + 1);
            let numeric = fd6(tr, n, t, h);
            let scale = 1.0 + deriv(&j, n).amax() + analytic.amax();
            let err = (analytic - numeric).amax() / scale;
            *worst_n = worst_n.max(err);
            assert!(err < 1e-8, "derivative {} at t = {t}: analytic {analytic:?}, fd {numeric:?}", n + 1);
        }
    }
    println!("worst scaled FD mismatch of derivatives 1..=4: {:.2e} {:.2e} {:.2e} {:.2e}", worst[0], worst[1], worst[2], worst[3]);
}

#[test]
fn rig_derivatives_match_finite_differences() {
    check_derivatives(&paper_rig());
}

#[test]
fn general_n_derivatives_match_finite_differences() {
    let tr = PaperTrajectory::<3>::new(
        SVector::from([0.3, -0.5, 1.0]),
        SVector::from([0.2, 0.7, -0.4]),
        SVector::from([0.5, 3.0, 1.1]),
    );
    check_derivatives(&tr);
}

#[test]
fn starts_at_rest_and_matches_closed_form() {
    let tr = paper_rig();
    let j0 = tr.jet(0.0);
    assert_eq!(j0, Jet::at_rest(SVector::<f64, 2>::zeros()));
    assert_eq!(tr.jet(-3.0), j0);
    assert_eq!(tr.jet(f64::NAN), j0);
    // Just after 0: q, q̇, q̈ → 0, q⃛ → 12 b (the envelope's s''' (0) = 12).
    let j = tr.jet(1e-9);
    assert!(j[0].amax() < 1e-20 && j[1].amax() < 1e-12 && j[2].amax() < 1e-6);
    assert!((j[3] - tr.b * 12.0).amax() < 1e-6);
    // Direct evaluation of (76)–(77).
    for t in [0.3f64, 1.0, 7.5, 49.0] {
        let s = 1.0 - (-2.0f64 * t * t * t).exp();
        let q = tr.jet(t)[0];
        for i in 0..2 {
            let expect = tr.b[i] * s + tr.c[i] * s * (tr.w[i] * t).sin();
            assert!((q[i] - expect).abs() < 1e-15);
        }
    }
    // Steady state: s ≡ 1, so q = b + c sin(wt) and q⁽⁴⁾ = c w⁴ sin(wt).
    let t = 40.0;
    let j = tr.jet(t);
    for i in 0..2 {
        let w = tr.w[i];
        assert!((j[4][i] - tr.c[i] * w.powi(4) * (w * t).sin()).abs() < 1e-12);
    }
}

#[test]
fn rig_velocity_bound_matches_paper() {
    let tr = paper_rig();
    let dt = 1e-4;
    let (mut best, mut t_best) = (0.0f64, 0.0);
    for k in 0..=500_000u32 {
        let t = f64::from(k) * dt;
        let v = tr.jet(t)[1].norm();
        if v > best {
            best = v;
            t_best = t;
        }
    }
    println!("max ‖q̇_ld‖ on [0, 50] s = {best:.6} at t = {t_best:.4} s (paper: 2.1259)");
    assert!((best - 2.1259).abs() / 2.1259 < 0.01, "max ‖q̇_ld‖ = {best}");
}

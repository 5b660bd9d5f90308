//! Tests of the encoder model and the seeded noise (docs/equations.md §4).

use fjr_plant::sensing::{Encoder, GaussianNoise, SensorError};
use std::f64::consts::TAU;

/// The rig's link encoder: 4096 lines ×4, 6.4:1.
fn rig_link() -> Encoder {
    Encoder::new(4096, 4, 6.4).unwrap()
}

/// The rig's motor encoder of joint `joint`: on the motor shaft, 100:1 (shoulder) or 50:1 (elbow).
fn rig_motor(joint: usize) -> Encoder {
    Encoder::new(4096, 4, [100.0, 50.0][joint]).unwrap()
}

#[test]
fn resolution_applies_the_ratio_on_the_encoder_side() {
    let (link, shoulder, elbow) = (rig_link(), rig_motor(0), rig_motor(1));
    assert_eq!((link.counts_per_rev(), link.quadrature(), link.ratio()), (4096, 4, 6.4));
    assert!((link.resolution() - TAU / (4096.0 * 4.0 * 6.4)).abs() < 1e-20);
    assert_eq!((shoulder.ratio(), elbow.ratio()), (100.0, 50.0));
    assert!((shoulder.resolution() - TAU / (16384.0 * 100.0)).abs() < 1e-22);
    assert!((elbow.resolution() - TAU / (16384.0 * 50.0)).abs() < 1e-22);
    println!(
        "resolution at the quantity: link {:.4e} rad, shoulder motor {:.4e} rad, elbow motor {:.4e} rad",
        link.resolution(),
        shoulder.resolution(),
        elbow.resolution()
    );
    // One turn of the link is 6.4 encoder turns = 104857.6 counts.
    assert_eq!(link.to_counts(TAU), 104_858);
    // A configurable encoder: 1000 lines ×2, 3:1.
    let e = Encoder::new(1000, 2, 3.0).unwrap();
    assert!((e.resolution() - TAU / 6000.0).abs() < 1e-18);
}

#[test]
fn quantization_error_is_within_half_a_count() {
    let e = rig_link();
    let r = e.resolution();
    for i in -5000..5000 {
        let a = f64::from(i) * 1.234_567e-4 + 1e-7;
        let q = e.quantize(a);
        assert!((q - a).abs() <= 0.5 * r * (1.0 + 1e-9), "{a}: {q}");
        assert_eq!(e.quantize(q), q, "quantize is idempotent");
    }
}

#[test]
fn counts_round_trip() {
    for e in [
        rig_link(),
        rig_motor(0),
        rig_motor(1),
    ] {
        for c in [
            -1_000_000_000_000i64,
            -104_858,
            -1,
            0,
            1,
            7,
            104_858,
            1_000_000_000_000,
        ] {
            assert_eq!(e.to_counts(e.from_counts(c)), c);
        }
    }
    let e = rig_link();
    assert_eq!(e.to_counts(f64::NAN), 0);
    assert_eq!(e.to_counts(f64::INFINITY), i64::MAX);
    assert_eq!(e.to_counts(f64::NEG_INFINITY), i64::MIN);
}

#[test]
fn rejects_bad_configuration() {
    assert_eq!(Encoder::new(0, 4, 1.0).err(), Some(SensorError::ZeroCounts));
    assert_eq!(
        Encoder::new(4096, 0, 1.0).err(),
        Some(SensorError::ZeroCounts)
    );
    assert_eq!(
        Encoder::new(4096, 4, 0.0).err(),
        Some(SensorError::InvalidRatio)
    );
    assert_eq!(
        Encoder::new(4096, 4, f64::NAN).err(),
        Some(SensorError::InvalidRatio)
    );
    assert_eq!(
        GaussianNoise::new(1, -1.0).err(),
        Some(SensorError::InvalidSigma)
    );
    assert_eq!(
        GaussianNoise::new(1, f64::INFINITY).err(),
        Some(SensorError::InvalidSigma)
    );
}

#[test]
fn noise_is_deterministic_per_seed_and_gaussian() {
    let sigma = 2e-4;
    let draw = |seed| {
        let mut n = GaussianNoise::new(seed, sigma).unwrap();
        (0..20_000).map(|_| n.sample()).collect::<Vec<f64>>()
    };
    let a = draw(42);
    assert_eq!(a, draw(42));
    assert_ne!(a, draw(43));
    let m = a.iter().sum::<f64>() / a.len() as f64;
    let sd = (a.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (a.len() as f64 - 1.0)).sqrt();
    println!("noise σ = {sigma:e}: sample mean {m:.3e}, sample σ {sd:.4e}");
    // Mean within 4 standard errors; σ within 4 standard errors σ/√(2n) ≈ 0.5 %.
    assert!(m.abs() < 4.0 * sigma / (a.len() as f64).sqrt());
    assert!((sd / sigma - 1.0).abs() < 4.0 / (2.0 * a.len() as f64).sqrt());
    let mut n = GaussianNoise::new(7, sigma).unwrap();
    assert_eq!(n.sigma(), sigma);
    let mut again = GaussianNoise::new(7, sigma).unwrap();
    assert_eq!(n.corrupt(1.0), 1.0 + again.sample());
    let mut zero = GaussianNoise::new(7, 0.0).unwrap();
    assert!((0..100).all(|_| zero.sample() == 0.0));
}

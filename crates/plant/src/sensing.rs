//! The rig's sensors (docs/equations.md §4, paper Sec. 5.1): quadrature encoders and noise.
//!
//! Each joint has a link and a motor encoder, with the lines per revolution and the
//! gearing its description gives (`fjr_robots::FlexibleJoint`), read in quadrature.
//! The rig's four optical encoders have 4096 lines read ×4; each sits on a shaft geared
//! to the quantity it measures: the link encoders turn 6.4 times per link revolution,
//! the motor encoders sit on the motor shafts, which turn 100 (shoulder) and 50
//! (elbow) times per revolution of the gear output q_m.
//!
//! Direction of the ratio: a rotation θ of the measured quantity turns the encoder
//! shaft by ratio·θ, so the resolution at the quantity is 2π / (counts·quadrature·ratio):
//! 5.99e-5 rad at the links, 3.83e-6 rad (shoulder) and 7.67e-6 rad (elbow) at q_m.
//!
//! Quantization rounds to the nearest count (an encoder whose edges sit half a count
//! either side of the zero); the error is within ±resolution/2 and unbiased.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::Normal;

/// The quadrature decoding of the encoder inputs when the configuration gives none:
/// ×4 (both edges of both channels, as the rig's Q8-USB decodes). Descriptions give
/// an encoder's lines per revolution before decoding.
pub const DEFAULT_QUADRATURE: u32 = 4;

/// Why a sensor model (encoder or noise) could not be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SensorError {
    /// Counts per revolution or the quadrature factor is zero.
    #[error("encoder counts per revolution and quadrature must be positive")]
    ZeroCounts,
    /// The gear ratio is not finite and positive.
    #[error("encoder gear ratio must be finite and positive")]
    InvalidRatio,
    /// The noise standard deviation is not finite and non-negative.
    #[error("noise standard deviation must be finite and non-negative")]
    InvalidSigma,
}

/// An incremental encoder geared to the angle it measures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Encoder {
    counts_per_rev: u32,
    quadrature: u32,
    ratio: f64,
    resolution: f64,
}

impl Encoder {
    /// An encoder of `counts_per_rev` lines read ×`quadrature`, turning `ratio` times
    /// per turn of the measured angle.
    pub fn new(counts_per_rev: u32, quadrature: u32, ratio: f64) -> Result<Self, SensorError> {
        if counts_per_rev == 0 || quadrature == 0 {
            return Err(SensorError::ZeroCounts);
        }
        if !(ratio.is_finite() && ratio > 0.0) {
            return Err(SensorError::InvalidRatio);
        }
        Ok(Self::build(counts_per_rev, quadrature, ratio))
    }

    /// The encoder from already validated parameters.
    fn build(counts_per_rev: u32, quadrature: u32, ratio: f64) -> Self {
        let per_rev = f64::from(counts_per_rev) * f64::from(quadrature) * ratio;
        Self {
            counts_per_rev,
            quadrature,
            ratio,
            resolution: std::f64::consts::TAU / per_rev,
        }
    }

    /// Lines per encoder revolution.
    pub fn counts_per_rev(&self) -> u32 {
        self.counts_per_rev
    }

    /// Quadrature factor.
    pub fn quadrature(&self) -> u32 {
        self.quadrature
    }

    /// Encoder turns per turn of the measured angle.
    pub fn ratio(&self) -> f64 {
        self.ratio
    }

    /// One count, as an angle of the measured quantity: 2π/(counts·quadrature·ratio) \[rad\].
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// The nearest count of `angle` \[rad\]; saturates at the i64 range, NaN gives 0.
    pub fn to_counts(&self, angle: f64) -> i64 {
        // `as` saturates and maps NaN to 0: no panic on any input.
        (angle / self.resolution).round() as i64
    }

    /// The angle \[rad\] of a count.
    pub fn from_counts(&self, counts: i64) -> f64 {
        counts as f64 * self.resolution
    }

    /// The angle as the encoder reports it: `from_counts(to_counts(angle))`.
    pub fn quantize(&self, angle: f64) -> f64 {
        self.from_counts(self.to_counts(angle))
    }
}

/// Zero-mean Gaussian measurement noise of standard deviation σ, reproducible
/// from a seed (ChaCha8): the same seed gives the same sequence on every platform.
#[derive(Clone, Debug)]
pub struct GaussianNoise {
    rng: ChaCha8Rng,
    dist: Normal<f64>,
}

impl GaussianNoise {
    /// Noise of standard deviation `sigma` ≥ 0 (0 gives exact zeros) from `seed`.
    pub fn new(seed: u64, sigma: f64) -> Result<Self, SensorError> {
        if !(sigma.is_finite() && sigma >= 0.0) {
            return Err(SensorError::InvalidSigma);
        }
        let dist = Normal::new(0.0, sigma).map_err(|_| SensorError::InvalidSigma)?;
        Ok(Self {
            rng: ChaCha8Rng::seed_from_u64(seed),
            dist,
        })
    }

    /// The standard deviation σ.
    pub fn sigma(&self) -> f64 {
        self.dist.std_dev()
    }

    /// The next noise sample.
    pub fn sample(&mut self) -> f64 {
        self.rng.sample(self.dist)
    }

    /// `value` plus the next noise sample.
    pub fn corrupt(&mut self, value: f64) -> f64 {
        value + self.sample()
    }
}

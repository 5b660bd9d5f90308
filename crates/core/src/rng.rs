//! A tiny deterministic PRNG for the NAC's constant input weights V (eq (38)): the
//! paper gives neither V's distribution nor its scale, so both are configuration
//! and V is reproducible from a seed.

use nalgebra::SMatrix;

/// SplitMix64 (Steele, Lea & Flood 2014): a 64-bit state, full period 2⁶⁴, passes
/// BigCrush; ample for drawing a few hundred constant weights.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// The generator seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform sample in \[0, 1) with 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal sample (Box–Muller; u1 ∈ (0, 1] so ln u1 is finite).
    pub fn next_normal(&mut self) -> f64 {
        let u1 = 1.0 - self.next_f64();
        let u2 = self.next_f64();
        libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(2.0 * core::f64::consts::PI * u2)
    }
}

/// How the NAC's constant input weights V are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "snake_case"))]
pub enum WeightDistribution {
    /// Uniform on \[−scale, scale\].
    #[default]
    Uniform,
    /// Normal with mean 0 and standard deviation `scale`.
    Normal,
}

/// The input-weight configuration of the NAC's network: seed, distribution, scale.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct RandomWeights {
    /// PRNG seed.
    pub seed: u64,
    /// Distribution of each entry.
    pub distribution: WeightDistribution,
    /// Scale (half-width of the uniform, standard deviation of the normal).
    pub scale: f64,
}

impl RandomWeights {
    /// An R × C matrix drawn column by column from this configuration.
    pub fn draw<const R: usize, const C: usize>(&self) -> SMatrix<f64, R, C> {
        let mut rng = SplitMix64::new(self.seed);
        SMatrix::from_fn(|_, _| match self.distribution {
            WeightDistribution::Uniform => self.scale * (2.0 * rng.next_f64() - 1.0),
            WeightDistribution::Normal => self.scale * rng.next_normal(),
        })
    }
}

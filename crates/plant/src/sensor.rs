//! The sensor model: from the plant state to the controller's [`Measurement`] and
//! the limit switches, once per control period (docs/equations.md §4, paper Sec. 5.1).
//!
//! Positions: the true q_l, q_m, plus Gaussian noise when enabled, then quantized by
//! the encoders when enabled. Velocities: exact ([`Sensing::Ideal`]) or the average
//! velocity filter (71)–(73) of the measured positions ([`Sensing::Rig`]), plus noise
//! when enabled. Noise is drawn per reading in the order q_l, q_m, q̇_l, q̇_m (joint
//! by joint), only for signals whose σ is non-zero.

use fjr_core::filters::{RigVelocityFilter, RIG_AVERAGE_ORDER};
use fjr_core::Measurement;
use fjr_robots::RigidDynamics;
use nalgebra::SVector;

use crate::effects::{EncoderConfig, NoiseConfig, Sensing};
use crate::error::PlantError;
use fjr_core::JointState;
use crate::sensing::{Encoder, GaussianNoise, SensorError};

/// What the simulated rig reports at one sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorReading<const N: usize> {
    /// Positions and velocities as the controller sees them.
    pub measurement: Measurement<N>,
    /// Limit switches, one per joint: on while the link is at or beyond its limit
    /// (always off without [`crate::PlantEffects::joint_limits`]).
    pub limit_switches: [bool; N],
}

/// Link and motor encoders of every joint.
#[derive(Clone, Copy, Debug)]
struct Encoders<const N: usize> {
    link: [Encoder; N],
    motor: [Encoder; N],
}

impl<const N: usize> Encoders<N> {
    /// The configured encoders, what the configuration leaves out from `R`'s description.
    fn new<R: RigidDynamics<N, P>, const P: usize>(config: &EncoderConfig) -> Result<Self, PlantError> {
        let data = config.resolve::<R, N, P>()?;
        let build = |ratio: &SVector<f64, N>| -> Result<[Encoder; N], SensorError> {
            let encoders: Vec<Encoder> =
                (0..N).map(|i| Encoder::new(data.counts_per_rev[i], data.quadrature, ratio[i])).collect::<Result<_, _>>()?;
            Ok(core::array::from_fn(|i| encoders[i]))
        };
        Ok(Self { link: build(&data.link_ratio)?, motor: build(&data.motor_ratio)? })
    }

    fn quantize(encoders: &[Encoder; N], q: &SVector<f64, N>) -> SVector<f64, N> {
        SVector::from_fn(|i, _| encoders[i].quantize(q[i]))
    }
}

/// Seeded noise of two standard deviations, one stream.
#[derive(Clone, Debug)]
struct Noise {
    unit: GaussianNoise,
    position: f64,
    velocity: f64,
}

impl Noise {
    fn add<const N: usize>(&mut self, sigma: f64, v: &mut SVector<f64, N>) {
        if sigma > 0.0 {
            v.iter_mut().for_each(|x| *x += sigma * self.unit.sample());
        }
    }
}

/// The configured sensors of one simulator.
#[derive(Clone, Debug)]
pub(crate) struct Sensors<const N: usize> {
    encoders: Option<Encoders<N>>,
    noise: Option<Noise>,
    /// (link, rotor) velocity filters under [`Sensing::Rig`].
    filters: Option<(RigVelocityFilter<N>, RigVelocityFilter<N>)>,
}

impl<const N: usize> Sensors<N> {
    /// Sensors sampled every `period` seconds.
    pub(crate) fn new<R: RigidDynamics<N, P>, const P: usize>(
        quantization: Option<&EncoderConfig>,
        noise: Option<&NoiseConfig>,
        sensing: Sensing,
        period: f64,
    ) -> Result<Self, PlantError> {
        let encoders = quantization.map(Encoders::new::<R, P>).transpose()?;
        let noise = match noise {
            Some(c) => {
                c.validate()?;
                Some(Noise { unit: GaussianNoise::new(c.seed, 1.0)?, position: c.position, velocity: c.velocity })
            }
            None => None,
        };
        let filters = match sensing {
            Sensing::Ideal => None,
            Sensing::Rig => {
                let f = RigVelocityFilter::new(RIG_AVERAGE_ORDER, period)?;
                Some((f, f))
            }
        };
        Ok(Self { encoders, noise, filters })
    }

    /// The reading at time `t` of state `x`; advances the velocity filters one sample.
    pub(crate) fn read(&mut self, t: f64, x: &JointState<N>, limit_switches: [bool; N]) -> SensorReading<N> {
        let (mut ql, mut qm) = (x.ql, x.qm);
        if let Some(n) = &mut self.noise {
            let sigma = n.position;
            n.add(sigma, &mut ql);
            n.add(sigma, &mut qm);
        }
        if let Some(e) = &self.encoders {
            ql = Encoders::quantize(&e.link, &ql);
            qm = Encoders::quantize(&e.motor, &qm);
        }
        let (mut qld, mut qmd) = match &mut self.filters {
            Some((fl, fm)) => (fl.update(ql), fm.update(qm)),
            None => (x.qld, x.qmd),
        };
        if let Some(n) = &mut self.noise {
            let sigma = n.velocity;
            n.add(sigma, &mut qld);
            n.add(sigma, &mut qmd);
        }
        SensorReading { measurement: Measurement { t, state: JointState { ql, qld, qm, qmd } }, limit_switches }
    }
}

//! What the experiments know of a generated robot beyond its dynamics: the
//! controllers' nominal model and default reference, from the configuration and the
//! description's data the generated module carries; and the controllers by name.
//!
//! The default reference has the paper's form (76)–(77) with b_i = m_i + 0.2 h_i,
//! c_i = 0.08 h_i for a joint with limits m_i ± h_i (±π without limits) and w
//! alternating 1.5, 2 rad/s (gentler than the rig's b = 0.4 h, c = 0.22 h, with which
//! the default NAC gains diverge on the SCARA); the rig's default configuration gives
//! the paper's.

use anyhow::{anyhow, Result};
use fjr_controller::{FlexibleParameters, PaperTrajectory, RobotParameters};
use fjr_plant::{PlantError, Sensing};
use fjr_robots::generated::ENABLED;
use fjr_robots::{RigidDynamics, ScaledRegressor};
use nalgebra::SVector;

use crate::controllers::{check_tables, RobotContext};
use crate::settings::{self, Config};

/// The five controllers of the comparison by name, as every command line option
/// that takes one parses it (case-insensitive: `MB`, `NAC`, `DC-BD` or `dcbd`, `AJTF`,
/// `ANN`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ControllerName {
    /// The model-based controller (20), (31).
    Mb,
    /// The paper's adaptive neural network and regressor controller (38)–(44).
    Nac,
    /// DC-BD (78)–(79).
    #[value(name = "dc-bd", alias = "dcbd")]
    Dcbd,
    /// AJTF (80)–(83).
    Ajtf,
    /// ANN (84)–(88).
    Ann,
}

impl core::fmt::Display for ControllerName {
    /// The paper's label: MB, NAC, DC-BD, AJTF, ANN.
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::Mb => "MB",
            Self::Nac => "NAC",
            Self::Dcbd => "DC-BD",
            Self::Ajtf => "AJTF",
            Self::Ann => "ANN",
        })
    }
}

/// The error for a robot name no enabled robot has.
pub fn unknown_robot(name: &str) -> anyhow::Error {
    anyhow!("unknown robot \"{name}\": the generated robots are {}", ENABLED.join(", "))
}

/// K, J, Fvm: from the configuration, else from the description (as generated).
fn flexible<R: RigidDynamics<N, P>, const N: usize, const P: usize>(config: &Config) -> Result<FlexibleParameters<N>> {
    match &config.flexible {
        Some(f) => Ok(FlexibleParameters {
            k: f.stiffness.resolve::<N>("flexible.stiffness")?,
            j: f.rotor_inertia.resolve::<N>("flexible.rotor_inertia")?,
            fvm: f.rotor_friction.resolve::<N>("flexible.rotor_friction")?,
        }),
        None => FlexibleParameters::described::<R, P>().map_err(|joint| {
            let e = PlantError::NotFlexible { robot: R::NAME, joint };
            anyhow!("{e}; give its flexible-joint data in the configuration: [flexible] stiffness, rotor_inertia, rotor_friction")
        }),
    }
}

/// What `R`'s controllers default from: its nominal β, K, J, Fvm (configuration, else
/// description), its default configuration, and the model the gains it leaves out are
/// designed from (with the configured sensing's velocity delay). `config` is the run's
/// configuration, layered over the defaults ([`settings::for_robot`]).
pub fn context<R: ScaledRegressor<N, P, S>, const N: usize, const P: usize, const S: usize>(
    config: &Config,
) -> Result<RobotContext<N, P>> {
    check_tables::<R, N, P, S>(config)?;
    let flexible = flexible::<R, N, P>(config)?;
    let beta = R::nominal_base_parameters();
    let reference = settings::configured_trajectory(config, trajectory::<R, N, P>())?;
    let duration = config.duration.unwrap_or(settings::DEFAULT_DURATION);
    let sensing = config.effects.as_ref().map_or(Sensing::Ideal, |e| e.sensing);
    let defaults = settings::for_robot::<R, N, P>(&Default::default())?;
    Ok(RobotContext::new::<R>(RobotParameters { beta, flexible }, defaults, (joint_ranges::<R, N, P>(), reference, duration, sensing)))
}

/// Each coordinate's range: its limits, or ±π for a joint without limits.
pub fn joint_ranges<R: RigidDynamics<N, P>, const N: usize, const P: usize>() -> [(f64, f64); N] {
    R::JOINTS.map(|j| j.limits.map_or((-std::f64::consts::PI, std::f64::consts::PI), |l| (l.lower, l.upper)))
}

/// The default reference of the paper's form (76)–(77) scaled to the joint limits (a
/// robot's default configuration may set its own, as the rig's does).
pub fn trajectory<R: RigidDynamics<N, P>, const N: usize, const P: usize>() -> PaperTrajectory<N> {
    let (mut b, mut c) = (SVector::zeros(), SVector::zeros());
    for (i, (lo, hi)) in joint_ranges::<R, N, P>().into_iter().enumerate() {
        let (m, h) = ((lo + hi) / 2.0, (hi - lo) / 2.0);
        b[i] = m + 0.2 * h;
        c[i] = 0.08 * h;
    }
    let w = SVector::from_fn(|i, _| if i % 2 == 0 { 1.5 } else { 2.0 });
    PaperTrajectory::new(b, c, w)
}

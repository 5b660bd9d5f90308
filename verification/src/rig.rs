//! The paper's rig (Sec. 5.1): the generated `quanser_2dof` robot with Table 1's
//! parameters, its workspace (links limited to ±90°), and the constants the paper
//! prints after the gains of Sec. 5.1 (the claims, to compare computed values with).

use fjr_conditions::conditions::{Config, Constants};
use fjr_conditions::constants::two_joint_constants;
use fjr_controller::{FlexibleParameters, NacGains, PaperTrajectory};
use fjr_robots::generated::Quanser2dof;
use fjr_robots::RigidDynamics;
use nalgebra::SVector;

/// The generated rig robot.
pub type Rig = Quanser2dof;
/// Number of base parameters β of the rig.
pub const P: usize = 5;
/// Number of columns of the rig's Φ.
pub const S: usize = 7;
/// Joint limit of the workspace, ±90° (Sec. 5.1).
pub const JOINT_LIMIT: f64 = core::f64::consts::FRAC_PI_2;
/// End of the 50 s experiment (Sec. 5.1).
pub const RUN_END: f64 = 50.0;

/// Table 1's β = (θ1, θ2, θ3, θ6, θ7).
pub fn beta() -> SVector<f64, P> {
    Rig::nominal_base_parameters()
}

/// Table 1's K = diag(θ10, θ11), J = diag(θ4, θ5), Fvm = diag(θ8, θ9).
pub fn flexible() -> FlexibleParameters<2> {
    FlexibleParameters::described::<Quanser2dof, 5>().expect("the rig's description has its flexible data")
}

/// The rig's configuration with elbow angle `q2` (q1 does not enter M or C).
pub fn configuration(q2: f64) -> SVector<f64, 2> {
    SVector::from([0.0, q2])
}

/// The reference (76)–(77).
pub fn trajectory() -> PaperTrajectory<2> {
    fjr_controller::paper_rig()
}

/// The paper's conditions setting: its gains and printed constants, Table 1's K
/// ([`Config::favourable`]: ε̄ = ‖W‖_F = 0).
pub fn paper_conditions() -> Config {
    Config::favourable(NacGains::paper_rig(), flexible(), Constants::printed())
}

/// The constants of Sec. 5.1 recomputed for the rig: the workspace's λ's, the tight
/// kC1 and sup ‖q̇ld‖ on [0, 50] s ([`fjr_conditions::constants::two_joint_constants`]).
pub fn rig_constants() -> Constants {
    two_joint_constants::<Rig, P>(&beta(), (-JOINT_LIMIT, JOINT_LIMIT), &trajectory(), RUN_END)
}

/// The printed bound λmin{Kd} > 0.0355 (Sec. 5.1, the right side of (69)).
pub const PRINTED_KD_MIN: f64 = 0.0355;

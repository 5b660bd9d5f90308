//! Shared fixtures: the rig (Table 1 via its description) and a made-up flexible SCARA.

use fjr_plant::{FlexibleJointModel, RobotParameters, JointState, Simulator, SimulatorConfig};
use fjr_robots::generated::{Quanser2dof, ScaraRrpr};
use fjr_controller::FlexibleParameters;
use nalgebra::SVector;

/// The rig's plant type.
pub type Rig = FlexibleJointModel<Quanser2dof, 2, 5>;
/// The SCARA's plant type.
pub type Scara = FlexibleJointModel<ScaraRrpr, 4, 12>;

/// The rig's true parameters: Table 1, from `robots/quanser_2dof.toml` as generated.
pub fn rig_parameters() -> RobotParameters<2, 5> {
    RobotParameters::described::<Quanser2dof>().expect("rig is flexible")
}

/// The rig's model.
pub fn rig() -> Rig {
    FlexibleJointModel::new(rig_parameters())
}

/// The rig without any friction (β's Fvl entries and Fvm zeroed).
pub fn frictionless_rig() -> Rig {
    let mut p = rig_parameters();
    p.beta[3] = 0.0;
    p.beta[4] = 0.0;
    p.flexible.fvm = SVector::zeros();
    FlexibleJointModel::new(p)
}

/// The SCARA with made-up flexible data k = 100, J = 0.1, Fvm = 0.1 (its description has none).
pub fn scara() -> Scara {
    let p = RobotParameters::nominal::<ScaraRrpr>(FlexibleParameters::uniform(100.0, 0.1, 0.1)).expect("valid made-up data");
    FlexibleJointModel::new(p)
}

/// A simulator of `model` from `x0` with `config`.
pub fn simulator<R, const N: usize, const P: usize>(
    model: FlexibleJointModel<R, N, P>,
    x0: JointState<N>,
    config: &SimulatorConfig,
) -> Simulator<R, N, P>
where
    R: fjr_robots::RigidDynamics<N, P>,
{
    Simulator::new(model, x0, config).expect("valid simulator")
}

/// The rig at rest, springs deflected by `deflection` (links at 0, rotors at `deflection`).
pub fn deflected(deflection: [f64; 2]) -> JointState<2> {
    let mut x = JointState::at_rest(SVector::zeros());
    x.qm = SVector::from(deflection);
    x
}

//! The seams between the project's models and the DAQ layer (`fjr-hw`):
//!
//! - [`PlantRig`]: the simulated plant of a two-joint robot with its described
//!   flexible-joint data (the rig's: Table 1) as an [`fjr_hw::SimulatedRig`], in raw
//!   units through the rig's
//!   [`RigCalibration`] — volts in, encoder counts and limit switches out. It backs
//!   both `fjr run --daq sim` and `fjr rig-emulator`.
//! - [`RigController`]: a [`Controller`] as the control loop's [`CycleController`]:
//!   the rig's average velocity filter (71)–(73) on the measured angles, the reference
//!   jet at the loop's time, and zero torque once the controller has latched a fault.

use anyhow::{Context, Result};
use fjr_controller::filters::RIG_AVERAGE_ORDER;
use fjr_controller::{Controller, Measurement, PaperTrajectory, ReferenceTrajectory, RigVelocityFilter};
use fjr_hw::control_loop::CycleController;
use fjr_hw::{LimitSwitches, RawCommand, RawSample, RigCalibration, SimulatedRig};
use fjr_plant::{FlexibleJointModel, JointLimitsConfig, PlantEffects, PlantError, JointState, RobotParameters, Simulator, SimulatorConfig};
use fjr_robots::RigidDynamics;
use nalgebra::SVector;

/// The simulated Quanser 2-DOF rig in raw units.
///
/// The plant has the nominal (Table 1) parameters, the ±90° hard stops with their limit
/// switches, and exact sensing: the encoders' quantization is the calibration's
/// (`link_counts`, `motor_counts`). Deterministic: the same commands give the same
/// samples.
#[derive(Clone, Debug)]
pub struct PlantRig<R, const P: usize> {
    calibration: RigCalibration<2>,
    initial: Simulator<R, 2, P>,
    plant: Simulator<R, 2, P>,
}

impl<R: RigidDynamics<2, P> + Clone, const P: usize> PlantRig<R, P> {
    /// Robot `R` at rest at q = 0 with its nominal β and described K, J, Fvm,
    /// integrated at `period_s` (the driver's period).
    pub fn new(calibration: RigCalibration<2>, period_s: f64) -> Result<Self> {
        let params = RobotParameters::<2, P>::described::<R>()
            .map_err(|joint| PlantError::NotFlexible { robot: R::NAME, joint })
            .context("the rig's plant parameters")?;
        let config = SimulatorConfig {
            period: period_s,
            effects: PlantEffects { joint_limits: Some(JointLimitsConfig::default()), ..PlantEffects::default() },
            ..SimulatorConfig::default()
        };
        let plant = Simulator::new(FlexibleJointModel::new(params), JointState::at_rest(SVector::zeros()), &config)
            .context("the rig's simulated plant")?;
        Ok(Self { calibration, initial: plant.clone(), plant })
    }
}

impl<R: RigidDynamics<2, P> + Clone, const P: usize> SimulatedRig<2> for PlantRig<R, P> {
    fn reset(&mut self) {
        self.plant = self.initial.clone();
    }

    /// Converts the volts to link-side torque and advances the plant by whole plant
    /// periods (at least one) with it held. Non-finite volts act as zero. If the plant's
    /// integration fails, its state is left as it was (the plant reports no error
    /// through this seam; the loop's safety layer sees the frozen encoders).
    fn step(&mut self, command: &RawCommand<2>, period_s: f64) {
        let torque = self.calibration.volts_to_torque(&command.volts).map(|t| if t.is_finite() { t } else { 0.0 });
        let periods = (period_s / self.plant.period()).round().clamp(1.0, 1e6) as u32;
        for _ in 0..periods {
            if self.plant.step(&SVector::from(torque)).is_err() {
                break;
            }
        }
    }

    fn sample(&self) -> RawSample<2> {
        let x = self.plant.state();
        let switches = self.plant.reading().limit_switches;
        RawSample {
            link_counts: self.calibration.link_counts(&x.ql.into()),
            motor_counts: self.calibration.motor_counts(&x.qm.into()),
            limits: core::array::from_fn(|j| match (switches[j], x.ql[j] >= 0.0) {
                (false, _) => LimitSwitches::NONE,
                (true, true) => LimitSwitches::POSITIVE,
                (true, false) => LimitSwitches::NEGATIVE,
            }),
            timestamp_us: 0,
        }
    }
}

/// A project [`Controller`] driven by the control loop, sensed as on the rig.
#[derive(Debug)]
pub struct RigController<C> {
    controller: C,
    trajectory: PaperTrajectory<2>,
    link_velocity: RigVelocityFilter<2>,
    motor_velocity: RigVelocityFilter<2>,
    fault_at: Option<f64>,
    max_error: [f64; 2],
}

impl<C: Controller<2>> RigController<C> {
    /// `controller` tracking `trajectory`, with velocity filters at period `period_s`.
    pub fn new(controller: C, trajectory: PaperTrajectory<2>, period_s: f64) -> Result<Self> {
        let filter = || RigVelocityFilter::new(RIG_AVERAGE_ORDER, period_s).map_err(|e| anyhow::anyhow!("velocity filter: {e}"));
        Ok(Self {
            controller,
            trajectory,
            link_velocity: filter()?,
            motor_velocity: filter()?,
            fault_at: None,
            max_error: [0.0; 2],
        })
    }

    /// The controller's latched fault and the loop time it was first seen at.
    pub fn fault(&self) -> Option<(fjr_controller::Fault, f64)> {
        self.controller.fault().zip(self.fault_at)
    }

    /// The largest |q̃l| = |q_l − q_ld| seen, per joint (rad).
    pub const fn max_tracking_error(&self) -> [f64; 2] {
        self.max_error
    }
}

impl<C: Controller<2>> CycleController<2> for RigController<C> {
    fn step(&mut self, t: f64, link_angle: &[f64; 2], motor_angle: &[f64; 2]) -> [f64; 2] {
        let (ql, qm) = (SVector::from(*link_angle), SVector::from(*motor_angle));
        let measurement = Measurement { t, state: JointState { ql, qld: self.link_velocity.update(ql), qm, qmd: self.motor_velocity.update(qm) } };
        let reference = self.trajectory.jet(t);
        for (max, e) in self.max_error.iter_mut().zip((ql - reference[0]).iter()) {
            *max = max.max(e.abs());
        }
        let torque = self.controller.step(&measurement, &reference);
        if self.controller.fault().is_some() {
            self.fault_at.get_or_insert(t);
            return [0.0; 2];
        }
        torque.into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fjr_robots::generated::Quanser2dof;

    type PlantRig = super::PlantRig<Quanser2dof, 5>;

    fn rig() -> PlantRig {
        let calibration = RigCalibration::from_toml_str(include_str!("../../../hw/rigs/quanser_2dof.toml")).unwrap();
        PlantRig::new(calibration, 1e-3).unwrap()
    }

    fn drive(rig: &mut PlantRig, volts: [f32; 2], cycles: usize) -> RawSample<2> {
        for _ in 0..cycles {
            rig.step(&RawCommand { volts }, 1e-3);
        }
        rig.sample()
    }

    #[test]
    fn at_rest_reads_zero_and_no_switches() {
        let s = rig().sample();
        assert_eq!((s.link_counts, s.motor_counts), ([0; 2], [0; 2]));
        assert!(s.limits.iter().all(|l| !l.any()));
    }

    #[test]
    fn positive_volts_turn_the_joints_positive_deterministically_and_reset_restores() {
        let mut a = rig();
        let mut b = rig();
        let sa = drive(&mut a, [1.0, 1.0], 200);
        assert_eq!(sa, drive(&mut b, [1.0, 1.0], 200));
        assert!(sa.motor_counts.iter().all(|&c| c > 0), "{sa:?}");
        a.reset();
        assert_eq!(a.sample(), rig().sample());
    }

    #[test]
    fn a_held_push_ends_on_the_positive_limit_switch() {
        let mut r = rig();
        let s = drive(&mut r, [2.0, 2.0], 3000);
        assert!(s.limits.iter().any(|l| l.positive()), "{s:?}");
    }
}

//! `Safe<D>`: any [`Daq`] with the [`SafetyLayer`] on its every read and write.
//!
//! The loop owns a `Safe<D>` and never the bare backend, so no command can bypass the
//! checks. Reads pass the sample through unchanged (the loop still logs it) after
//! checking it; a new trip immediately commands zero. Writes, in volts or in torque, are
//! converted to link-side torque, checked and clipped, converted back with the rig's
//! calibration, and written; while tripped zero is written and the call returns
//! [`DaqError::SafetyTrip`].

use crate::calibration::RigCalibration;
use crate::daq::{Daq, DaqError, RawCommand, RawSample};
use crate::lifecycle::LifecycleState;
use crate::safety::{SafetyConfig, SafetyLayer, TripReason};

/// A backend `D` wrapped in the safety layer; itself a [`Daq`].
#[derive(Debug)]
pub struct Safe<D, const N: usize> {
    inner: D,
    calibration: RigCalibration<N>,
    layer: SafetyLayer<N>,
}

impl<D: Daq<N>, const N: usize> Safe<D, N> {
    /// Wraps `inner`, converting with `calibration` and checking against `config`.
    pub const fn new(inner: D, calibration: RigCalibration<N>, config: SafetyConfig<N>) -> Self {
        Self {
            inner,
            calibration,
            layer: SafetyLayer::new(config),
        }
    }

    /// The wrapped backend, read-only (writing to it would bypass the checks).
    pub const fn inner(&self) -> &D {
        &self.inner
    }

    /// The safety layer: trip state, saturation counters, configuration.
    pub const fn layer(&self) -> &SafetyLayer<N> {
        &self.layer
    }

    /// The latched trip, if any.
    pub const fn trip(&self) -> Option<TripReason> {
        self.layer.trip()
    }

    /// The loop's heartbeat; see [`SafetyLayer::feed`].
    pub fn feed(&mut self) {
        self.layer.feed();
    }

    /// Clears the trip if its cause is gone; see [`SafetyLayer::reset`].
    pub fn reset(&mut self) -> Result<(), TripReason> {
        self.layer.reset()
    }

    /// Commands link-side torques (N·m): checked, clipped, converted to volts, written.
    pub fn write_torque(&mut self, torque: &[f64; N]) -> Result<(), DaqError> {
        let torque = self.layer.limit_torque(torque);
        let volts = self.calibration.torque_to_volts(&torque);
        self.inner.write(&RawCommand { volts })?;
        match self.layer.trip() {
            Some(_) => Err(DaqError::SafetyTrip),
            None => Ok(()),
        }
    }

    /// Writes zero, unless the backend is not accepting commands anyway.
    fn hold_zero(&mut self) -> Result<(), DaqError> {
        match self.inner.write(&RawCommand::ZERO) {
            Ok(()) | Err(DaqError::NotActive { .. }) => Ok(()),
            Err(e) => Err(e),
        }
    }
}

impl<D: Daq<N>, const N: usize> Daq<N> for Safe<D, N> {
    fn state(&self) -> LifecycleState {
        self.inner.state()
    }

    fn configure(&mut self) -> Result<(), DaqError> {
        self.inner.configure()
    }

    /// Refused with [`DaqError::SafetyTrip`] while tripped.
    fn activate(&mut self) -> Result<(), DaqError> {
        match self.layer.trip() {
            Some(_) => Err(DaqError::SafetyTrip),
            None => self.inner.activate(),
        }
    }

    fn deactivate(&mut self) -> Result<(), DaqError> {
        self.inner.deactivate()
    }

    fn shutdown(&mut self) -> Result<(), DaqError> {
        self.inner.shutdown()
    }

    fn read(&mut self) -> Result<RawSample<N>, DaqError> {
        let sample = self.inner.read()?;
        let angle = self.calibration.link_angle(&sample.link_counts);
        let was_tripped = self.layer.trip().is_some();
        let tripped = self
            .layer
            .observe(&angle, &sample.limits, sample.timestamp_us)
            .is_err();
        if tripped && !was_tripped {
            self.hold_zero()?;
        }
        Ok(sample)
    }

    fn write(&mut self, command: &RawCommand<N>) -> Result<(), DaqError> {
        let torque = self.calibration.volts_to_torque(&command.volts);
        self.write_torque(&torque)
    }

    fn paces_loop(&self) -> bool {
        self.inner.paces_loop()
    }

    fn reads_limit_switches(&self) -> bool {
        self.inner.reads_limit_switches()
    }

    fn fault_detail(&self) -> Option<&dyn core::fmt::Display> {
        self.inner.fault_detail()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibration::tests::cal;
    use crate::daq::LimitSwitches;
    use crate::lifecycle::{Lifecycle, Transition};
    use std::vec::Vec;

    /// A scripted backend, embedding `Lifecycle` the way real backends do.
    #[derive(Default)]
    struct Mock {
        lifecycle: Lifecycle,
        sample: RawSample<2>,
        written: Vec<[f32; 2]>,
    }

    impl Daq<2> for Mock {
        fn state(&self) -> LifecycleState {
            self.lifecycle.state()
        }
        fn configure(&mut self) -> Result<(), DaqError> {
            self.lifecycle.run(Transition::Configure, || Ok(()))
        }
        fn activate(&mut self) -> Result<(), DaqError> {
            self.lifecycle.run(Transition::Activate, || Ok(()))
        }
        fn deactivate(&mut self) -> Result<(), DaqError> {
            self.lifecycle.run(Transition::Deactivate, || Ok(()))
        }
        fn shutdown(&mut self) -> Result<(), DaqError> {
            self.lifecycle.run(Transition::Shutdown, || Ok(()))
        }
        fn read(&mut self) -> Result<RawSample<2>, DaqError> {
            self.lifecycle.require_readable()?;
            self.sample.timestamp_us += 1000;
            Ok(self.sample)
        }
        fn write(&mut self, command: &RawCommand<2>) -> Result<(), DaqError> {
            self.lifecycle.require_active()?;
            self.written.push(command.volts);
            Ok(())
        }
    }

    fn active() -> Safe<Mock, 2> {
        let c = cal();
        let mut safe = Safe::new(Mock::default(), c, SafetyConfig::for_rig(&c));
        safe.configure().unwrap();
        safe.activate().unwrap();
        safe
    }

    #[test]
    fn lifecycle_rules_pass_through() {
        let c = cal();
        let mut safe = Safe::new(Mock::default(), c, SafetyConfig::for_rig(&c));
        assert_eq!(
            safe.read(),
            Err(DaqError::NotConfigured {
                state: LifecycleState::Unconfigured
            })
        );
        safe.configure().unwrap();
        assert_eq!(
            safe.write(&RawCommand::ZERO),
            Err(DaqError::NotActive {
                state: LifecycleState::Inactive
            })
        );
        safe.activate().unwrap();
        assert_eq!(safe.state(), LifecycleState::Active);
        safe.deactivate().unwrap();
        safe.shutdown().unwrap();
        assert_eq!(safe.state(), LifecycleState::Finalized);
    }

    #[test]
    fn healthy_cycle_writes_the_command_and_clips_volts_at_the_torque_limit() {
        let mut safe = active();
        safe.read().unwrap();
        safe.feed();
        safe.write(&RawCommand { volts: [1.0, 9.0] }).unwrap();
        let [shoulder, elbow] = safe.inner().written[0];
        assert!((shoulder - 1.0).abs() < 1e-6);
        // Elbow: 1.5 N·m limit / (0.5 · 0.0235 · 50) N·m/V.
        assert!((f64::from(elbow) - 1.5 / 0.5875).abs() < 1e-5);
        assert_eq!(safe.layer().saturations(), [0, 1]);
        safe.write_torque(&[2.0, 0.0]).unwrap();
        assert_eq!(safe.trip(), None);
    }

    #[test]
    fn limit_switch_on_read_zeroes_output_at_once_and_latches() {
        let mut safe = active();
        safe.inner.sample.limits[0] = LimitSwitches::POSITIVE;
        let sample = safe.read().unwrap();
        assert_eq!(
            sample.limits[0],
            LimitSwitches::POSITIVE,
            "the sample still reaches the loop"
        );
        assert_eq!(safe.inner().written, [[0.0, 0.0]]);
        assert_eq!(
            safe.write(&RawCommand { volts: [1.0, 1.0] }),
            Err(DaqError::SafetyTrip)
        );
        assert_eq!(safe.inner().written[1], [0.0, 0.0]);
        safe.read().unwrap();
        assert_eq!(safe.inner().written.len(), 2, "zero is sent once on the trip, then by writes");
        assert_eq!(safe.deactivate(), Ok(()));
        assert_eq!(safe.activate(), Err(DaqError::SafetyTrip));
        assert!(safe.reset().is_err());
        safe.inner.sample.limits[0] = LimitSwitches::NONE;
        safe.read().unwrap();
        safe.feed();
        safe.reset().unwrap();
        safe.activate().unwrap();
    }

    #[test]
    fn software_joint_limit_trips_from_encoder_counts() {
        let mut safe = active();
        let c = cal();
        safe.inner.sample.link_counts = c.link_counts(&[0.0, -1.58]);
        safe.read().unwrap();
        assert!(matches!(
            safe.trip(),
            Some(TripReason::JointLimit { joint: 1, .. })
        ));
    }

    #[test]
    fn nan_volts_trip() {
        let mut safe = active();
        safe.read().unwrap();
        assert_eq!(
            safe.write(&RawCommand {
                volts: [f32::NAN, 0.0]
            }),
            Err(DaqError::SafetyTrip)
        );
        assert_eq!(safe.inner().written, [[0.0, 0.0]]);
    }

    #[test]
    fn missing_feed_trips_the_watchdog_after_five_cycles() {
        let mut safe = active();
        for _ in 0..5 {
            safe.read().unwrap();
            safe.write_torque(&[0.0, 0.0]).unwrap();
        }
        safe.read().unwrap();
        assert!(matches!(
            safe.trip(),
            Some(TripReason::Watchdog { cycles: 6, .. })
        ));
    }
}

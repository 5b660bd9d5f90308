//! The `sim` backend under the loop: determinism, lifecycle, a limit switch.

use std::sync::atomic::AtomicBool;
use std::time::Duration;

use fjr_hw::control_loop::{run_loop, LoopConfig, LoopFailure};
use fjr_hw::log::{LogFlags, LogRecord};
use fjr_hw::sim::SimDaq;
use fjr_hw::{Daq, DaqError, LifecycleState, RawCommand, SafetyConfig, TripReason};

use super::support::{calibration, rig, Pd};

fn config(ms: u64) -> LoopConfig {
    LoopConfig {
        duration: Some(Duration::from_millis(ms)),
        ..LoopConfig::default()
    }
}

/// Runs the PD on a fresh `sim` rig for `ms` cycles and returns the log.
pub fn sim_trajectory(amplitude: [f64; 2], ms: u64) -> Vec<LogRecord<2>> {
    let mut daq = SimDaq::new(rig(), 1000).unwrap();
    let mut log = Vec::with_capacity(ms as usize);
    let cal = calibration();
    let report = run_loop(
        &mut daq,
        &mut Pd::new(amplitude),
        &cal,
        SafetyConfig::for_rig(&cal),
        &config(ms),
        &mut log,
        &AtomicBool::new(false),
    )
    .unwrap();
    assert_eq!(report.cycles, ms);
    assert_eq!(daq.state(), LifecycleState::Inactive, "the loop deactivates");
    log
}

/// The trajectory without the per-cycle timing flags (deadline misses depend on the
/// machine, not on the rig).
pub fn untimed(log: &[LogRecord<2>]) -> Vec<LogRecord<2>> {
    log.iter()
        .map(|r| LogRecord {
            flags: LogFlags::empty(),
            ..*r
        })
        .collect()
}

#[test]
fn same_inputs_give_the_identical_trajectory() {
    let a = sim_trajectory([0.3, 0.2], 300);
    let b = sim_trajectory([0.3, 0.2], 300);
    assert!(untimed(&a) == untimed(&b), "two runs differ");
    assert_eq!(a.len(), 300);
    assert_eq!(a[0].t, 0.0);
    assert!((a[299].t - 0.299).abs() < 1e-12, "board time, 1 ms per cycle");
    let peak = a.iter().map(|r| r.link_angle[0].abs()).fold(0.0, f64::max);
    assert!(peak > 0.05, "the rig moved: peak {peak}");
}

#[test]
fn lifecycle_and_bad_input() {
    assert!(SimDaq::new(rig(), 0).is_none(), "zero period refused");
    let mut daq = SimDaq::new(rig(), 1000).unwrap();
    assert!(matches!(daq.read(), Err(DaqError::NotConfigured { .. })));
    daq.configure().unwrap();
    assert_eq!(daq.read().unwrap().timestamp_us, 0);
    assert_eq!(daq.read().unwrap().timestamp_us, 1000);
    assert!(matches!(daq.write(&RawCommand::ZERO), Err(DaqError::NotActive { .. })));
    daq.activate().unwrap();
    assert_eq!(daq.write(&RawCommand { volts: [f32::NAN, 0.0] }), Err(DaqError::CorruptFrame));
    assert!(!daq.paces_loop());
    daq.shutdown().unwrap();
}

#[test]
fn limit_switch_trips_and_zeroes() {
    // A reference far beyond the switch (1.2 rad) but inside the ±90° software limit
    // would need more torque than the elbow has; drive the shoulder instead.
    let mut daq = SimDaq::new(rig(), 1000).unwrap();
    let cal = calibration();
    let mut pd = Pd::new([1.5, 0.0]);
    pd.frequency = 0.2;
    pd.kp = 20.0;
    let mut log = Vec::with_capacity(3000);
    let err = run_loop(
        &mut daq,
        &mut pd,
        &cal,
        SafetyConfig::for_rig(&cal),
        &config(3000),
        &mut log,
        &AtomicBool::new(false),
    )
    .unwrap_err();
    assert!(
        matches!(err.failure, LoopFailure::SafetyTrip(TripReason::LimitSwitch { joint: 0, .. })),
        "{err}"
    );
    assert!(log.last().unwrap().flags.contains(LogFlags::TRIPPED));
    assert_eq!(daq.state(), LifecycleState::Inactive);
}

/// The in-process rig with joint 1's motor encoder wired backwards.
struct Miswired(SimDaq<fjr_hw::testing::TwoMassRig<2>, 2>);

impl Daq<2> for Miswired {
    fn state(&self) -> LifecycleState {
        self.0.state()
    }
    fn configure(&mut self) -> Result<(), DaqError> {
        self.0.configure()
    }
    fn activate(&mut self) -> Result<(), DaqError> {
        self.0.activate()
    }
    fn deactivate(&mut self) -> Result<(), DaqError> {
        self.0.deactivate()
    }
    fn shutdown(&mut self) -> Result<(), DaqError> {
        self.0.shutdown()
    }
    fn read(&mut self) -> Result<fjr_hw::RawSample<2>, DaqError> {
        let mut s = self.0.read()?;
        s.motor_counts[1] = -s.motor_counts[1];
        Ok(s)
    }
    fn write(&mut self, command: &RawCommand<2>) -> Result<(), DaqError> {
        self.0.write(command)
    }
}

#[test]
fn bring_up_finds_a_reversed_encoder_a_wrong_scale_and_a_missing_watchdog() {
    use fjr_hw::bring_up::{bring_up, BringUpConfig};
    use fjr_hw::RigCalibration;
    let config = BringUpConfig::default();
    let report = bring_up(&mut Miswired(SimDaq::new(rig(), 1000).unwrap()), &calibration(), &config);
    eprintln!("{report}");
    assert!(!report.passed());
    assert!(report.check("at rest").unwrap().passed);
    assert!(report.check("pulse joint 0").unwrap().passed, "{report}");
    let reversed = report.check("pulse joint 1").unwrap();
    assert!(!reversed.passed && reversed.detail.contains("SIGN"), "{report}");
    assert!(report.check("limit switches at rest").unwrap().passed);
    assert!(!report.check("limit switches").unwrap().passed, "not driven after a failed pulse: {report}");
    let watchdog = report.check("watchdog").unwrap();
    assert!(!watchdog.passed && watchdog.detail.contains("no watchdog"), "the sim backend has none: {report}");

    // A calibration whose motor gear ratio is twice the rig's: the motor reads half.
    let mut params = *calibration().params();
    params.motor_gear_ratio[0] *= 2.0;
    params.torque_constant[0] /= 2.0; // the same torque per volt
    let wrong = RigCalibration::new(params).unwrap();
    let report = bring_up(&mut SimDaq::new(rig(), 1000).unwrap(), &wrong, &config);
    let scale = report.check("pulse joint 0").unwrap();
    assert!(!scale.passed && scale.detail.contains("SCALE"), "{report}");
}

/// Bring-up on the in-process two-mass rig (board time, no waiting) with `rig`.
fn bring_up_on<R: fjr_hw::SimulatedRig<2>>(rig: R) -> fjr_hw::bring_up::BringUpReport {
    use fjr_hw::bring_up::{bring_up, BringUpConfig};
    let config = BringUpConfig {
        limits: super::support::quick_limits(),
        stall: Duration::from_millis(1),
        ..BringUpConfig::default()
    };
    let report = bring_up(&mut SimDaq::new(rig, 1000).unwrap(), &calibration(), &config);
    eprintln!("{report}");
    report
}

#[test]
fn bring_up_drives_each_joint_onto_both_switches_backs_off_and_returns() {
    let report = bring_up_on(rig());
    for joint in [1, 0] {
        for (side, angle) in [("positive", 1.2), ("negative", -1.2)] {
            let check = report.check(&format!("limit switch joint {joint} {side}")).unwrap();
            assert!(check.passed, "{report}");
            assert!(check.detail.contains(&format!("tripped at link {angle:.3}")) || check.detail.contains(&format!("tripped at link {:.3}", angle + 0.001 * f64::signum(angle))), "{check:?}");
            assert!(check.detail.contains("safety layer trips on it"), "{check:?}");
        }
    }
    let watchdog = report.check("watchdog").unwrap();
    assert!(!watchdog.passed, "the sim backend has no watchdog: {report}");
    assert_eq!(report.failed().count(), 1, "{report}");
}

#[test]
fn a_switch_that_never_trips_fails_bring_up_naming_the_joint_and_stops_it() {
    use super::support::{SwitchFault, Wiring};
    let report = bring_up_on(SwitchFault { rig: rig(), joint: 0, wiring: Wiring::DeadPositive });
    assert!(report.check("limit switch joint 1 negative").unwrap().passed, "joint 1 first: {report}");
    let dead = report.check("limit switch joint 0 positive").unwrap();
    assert!(!dead.passed, "{report}");
    assert!(dead.detail.contains("NO TRIP: joint 0's positive limit switch never tripped"), "{dead:?}");
    assert!(dead.detail.contains("moved 2.50"), "stopped at the travel bound: {dead:?}");
    assert_eq!(report.checks.last().unwrap().name, "limit switch joint 0 positive", "nothing after it: {report}");
    assert!(!report.passed());
}

#[test]
fn switches_wired_to_the_wrong_end_fail_bring_up_naming_the_joint() {
    use super::support::{SwitchFault, Wiring};
    let report = bring_up_on(SwitchFault { rig: rig(), joint: 1, wiring: Wiring::SwappedEnds });
    let swapped = report.check("limit switch joint 1 positive").unwrap();
    assert!(!swapped.passed, "{report}");
    assert!(swapped.detail.contains("WIRING: driving joint 1 positive pressed joint 1 negative"), "{swapped:?}");
    assert!(report.check("limit switch joint 0 positive").is_none(), "bring-up stopped: {report}");
}

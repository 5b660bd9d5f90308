//! The `udp` backend against the rig emulator on loopback: the same trajectory as
//! `sim`, the emulator's watchdog, a limit switch (and its directional hold), a dead
//! emulator, bad peers, bring-up.

use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use fjr_hw::control_loop::{run_loop, LoopConfig, LoopFailure};
use fjr_hw::emulator::EmulatorConfig;
use fjr_hw::log::LogRecord;
use fjr_hw::protocol::RigFaults;
use fjr_hw::udp::{UdpConfig, UdpDaq};
use fjr_hw::{Daq, DaqError, LifecycleState, SafetyConfig, TripReason};

use super::sim::{sim_trajectory, untimed};
use super::support::{calibration, quick_limits, relaxed_client, relaxed_emulator, Pd, Running};

fn run_udp(daq: &mut UdpDaq<2>, pd: &mut Pd, ms: u64) -> (Result<u64, LoopFailure>, Vec<LogRecord<2>>) {
    let cal = calibration();
    let mut log = Vec::with_capacity(ms as usize);
    let config = LoopConfig {
        duration: Some(Duration::from_millis(ms)),
        ..LoopConfig::default()
    };
    let out = run_loop(daq, pd, &cal, SafetyConfig::for_rig(&cal), &config, &mut log, &AtomicBool::new(false));
    (out.map(|r| r.cycles).map_err(|e| e.failure), log)
}

#[test]
fn same_trajectory_as_sim_within_timing_tolerance() {
    let emulator = Running::start(relaxed_emulator());
    let mut daq = UdpDaq::<2>::new(emulator.addr, relaxed_client());
    let (cycles, udp) = run_udp(&mut daq, &mut Pd::new([0.3, 0.2]), 300);
    assert_eq!(cycles, Ok(300));
    let stale = daq.stale_acks();
    let stats = daq.stats();
    daq.shutdown().unwrap();
    emulator.stop();
    let sim = sim_trajectory([0.3, 0.2], 300);
    let worst = sim
        .iter()
        .zip(&udp)
        .map(|(a, b)| (a.link_angle[0] - b.link_angle[0]).abs().max((a.link_angle[1] - b.link_angle[1]).abs()))
        .fold(0.0, f64::max);
    let same_times = sim.iter().zip(&udp).all(|(a, b)| a.t == b.t);
    eprintln!("udp vs sim: worst link-angle difference {worst:e} rad, {stale} stale acks, {stats:?}");
    if stale == 0 && stats.lost == 0 && same_times {
        // Every command reached the emulator within its period: the same arithmetic.
        assert!(untimed(&sim) == untimed(&udp), "same inputs, different trajectory");
    } else {
        // A command that misses its period is applied one period late: a torque error
        // of at most 1.5 N·m on ≥ 0.15 kg·m² for one period P = 1 ms changes the
        // velocity by ≤ τ/J·P = 0.01 rad/s, which over the rest of the 0.3 s run moves
        // the angle by ≤ 3e-3 rad. Allow that per late or lost command (and one more
        // for a shifted start), far below what a wrong command (O(0.1) rad) would do.
        let late = (stale + stats.lost) as f64 + 1.0;
        assert!(worst < 3e-3 * late, "worst {worst} with {late} late commands");
    }
}

#[test]
fn emulator_watchdog_zeroes_and_latches_when_the_loop_dies() {
    let emulator = Running::start(EmulatorConfig::default()); // the 5 ms watchdog
    let mut daq = UdpDaq::<2>::new(emulator.addr, relaxed_client());
    daq.configure().unwrap();
    daq.activate().unwrap();
    for _ in 0..50 {
        daq.read().unwrap();
        daq.write(&fjr_hw::RawCommand { volts: [0.5, 0.5] }).unwrap();
    }
    // The loop "dies": no more commands. Keep reading what the rig reports.
    let died = Instant::now();
    let tripped = loop {
        daq.read().unwrap();
        if daq.rig_faults().contains(RigFaults::WATCHDOG) {
            break died.elapsed();
        }
        assert!(died.elapsed() < Duration::from_secs(1), "watchdog never tripped");
    };
    assert_eq!(daq.rig_state(), LifecycleState::Inactive);
    // Latched: a command is refused and activating again is refused.
    assert_eq!(daq.write(&fjr_hw::RawCommand { volts: [0.5, 0.5] }), Err(DaqError::HardwareFault { code: 1 }));
    let report = {
        std::thread::sleep(Duration::from_millis(20));
        let applied = emulator.applied.lock().unwrap().clone();
        let r = emulator.stop();
        let tail = &applied[applied.len() - 15..];
        assert!(tail.iter().all(|v| *v == [0.0, 0.0]), "zero after the trip: {tail:?}");
        assert!(applied.contains(&[0.5, 0.5]), "the command was applied before");
        r
    };
    assert_eq!(report.watchdog_trips, 1);
    let silence = report.watchdog_silence.unwrap();
    eprintln!("watchdog: tripped {silence:?} after the last command (seen by the client after {tripped:?})");
    assert!(silence > Duration::from_millis(5));
    assert!(silence < Duration::from_millis(5 + 25), "5 ms timeout + 1 period + CI margin: {silence:?}");
}

#[test]
fn dead_emulator_is_detected_and_the_loop_exits_with_an_error() {
    let emulator = Running::start(relaxed_emulator());
    let addr = emulator.addr;
    let killer = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(300));
        let at = Instant::now();
        emulator.stop();
        at
    });
    // The default client: link lost after 8 ms of silence.
    let mut daq = UdpDaq::<2>::new(addr, UdpConfig::default());
    let cal = calibration();
    let config = LoopConfig {
        duration: Some(Duration::from_secs(5)),
        ..LoopConfig::default()
    };
    let err = run_loop(&mut daq, &mut Pd::new([0.1, 0.1]), &cal, SafetyConfig::for_rig(&cal), &config, &mut Vec::with_capacity(5000), &AtomicBool::new(false))
        .unwrap_err();
    let returned = Instant::now();
    let killed = killer.join().unwrap();
    assert_eq!(err.failure, LoopFailure::Daq(DaqError::LinkLost), "{err}");
    let silence = err.report.last_sample_to_exit.unwrap();
    eprintln!("dead link: zero commanded {silence:?} after the last sample; loop returned {:?} after the kill", returned - killed);
    assert!(silence <= Duration::from_millis(10 + 40), "10 ms + CI margin: {silence:?}");
    assert!(returned - killed < Duration::from_secs(1));
    assert!(err.to_string().contains("link to the board lost"), "{err}");
    assert_eq!(daq.state(), LifecycleState::Inactive);
}

#[test]
fn limit_switch_through_the_emulator_trips_both_sides() {
    let emulator = Running::start(relaxed_emulator());
    let mut daq = UdpDaq::<2>::new(emulator.addr, relaxed_client());
    let mut pd = Pd::new([1.5, 0.0]);
    pd.frequency = 0.2;
    pd.kp = 20.0;
    let (out, _) = run_udp(&mut daq, &mut pd, 3000);
    assert!(
        matches!(out, Err(LoopFailure::SafetyTrip(TripReason::LimitSwitch { joint: 0, .. }))),
        "{out:?}"
    );
    assert!(daq.rig_faults().contains(RigFaults::LIMIT_SWITCH));
    std::thread::sleep(Duration::from_millis(10));
    let last = *emulator.applied.lock().unwrap().last().unwrap();
    let report = emulator.stop();
    assert_eq!(report.limit_trips, 1);
    assert_eq!(last, [0.0, 0.0]);
}

#[test]
fn a_pressed_switch_holds_the_output_towards_it_at_zero_and_activation_clears_its_latch() {
    use super::support::{SwitchFault, Wiring};
    let stuck = SwitchFault { rig: super::support::rig(), joint: 1, wiring: Wiring::StuckPositive };
    let emulator = Running::serving(stuck, relaxed_emulator());
    let mut daq = UdpDaq::<2>::new(emulator.addr, relaxed_client());
    daq.configure().unwrap();
    assert!(daq.read().unwrap().limits[1].positive());
    assert!(daq.rig_faults().contains(RigFaults::LIMIT_SWITCH), "latched as it closed");
    // A limit latch alone clears on activation (so the joint can be backed off) ...
    daq.activate().unwrap();
    // ... and joint 1 can only be driven off its positive switch.
    for volts in [[0.5, 1.0], [0.5, -1.0]] {
        for _ in 0..20 {
            daq.read().unwrap();
            daq.write(&fjr_hw::RawCommand { volts }).unwrap();
        }
    }
    daq.read().unwrap();
    daq.deactivate().unwrap();
    daq.shutdown().unwrap();
    std::thread::sleep(Duration::from_millis(10));
    let applied = emulator.applied.lock().unwrap().clone();
    let report = emulator.stop();
    assert!(applied.contains(&[0.5, 0.0]), "towards the switch: held at 0 V");
    assert!(applied.iter().all(|v| v[1] <= 0.0), "never driven further onto it: {applied:?}");
    assert!(applied.contains(&[0.5, -1.0]), "away from it: applied");
    assert_eq!(report.limit_trips, 1, "the switch closed once");
}

#[test]
fn no_rig_is_a_timeout_not_a_hang() {
    // A bound socket that never answers.
    let silent = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let config = UdpConfig {
        reply_timeout: Duration::from_millis(100),
        ..UdpConfig::default()
    };
    let mut daq = UdpDaq::<2>::new(silent.local_addr().unwrap(), config);
    let started = Instant::now();
    assert_eq!(daq.configure(), Err(DaqError::Timeout));
    assert!(started.elapsed() < Duration::from_secs(1));
    assert_eq!(daq.state(), LifecycleState::Unconfigured);
    assert!(matches!(daq.read(), Err(DaqError::NotConfigured { .. })));
}

#[test]
fn silent_link_is_detected_within_the_link_timeout() {
    use fjr_hw::testing::{FaultProxy, FaultSchedule};
    let emulator = Running::start(relaxed_emulator());
    let proxy = FaultProxy::start(emulator.addr, FaultSchedule::default(), FaultSchedule::default()).unwrap();
    let mut daq = UdpDaq::<2>::new(proxy.addr(), UdpConfig::default());
    let cal = calibration();
    let config = LoopConfig {
        duration: Some(Duration::from_secs(5)),
        ..LoopConfig::default()
    };
    let err = std::thread::scope(|s| {
        s.spawn(|| {
            std::thread::sleep(Duration::from_millis(300));
            proxy.cut();
        });
        run_loop(&mut daq, &mut Pd::new([0.1, 0.1]), &cal, SafetyConfig::for_rig(&cal), &config, &mut Vec::with_capacity(5000), &AtomicBool::new(false))
            .unwrap_err()
    });
    proxy.finish();
    emulator.stop();
    assert_eq!(err.failure, LoopFailure::Daq(DaqError::LinkLost), "{err}");
    let silence = err.report.last_sample_to_exit.unwrap();
    eprintln!("silent link: zero commanded {silence:?} after the last sample ({} cycles run)", err.report.cycles);
    assert!(silence >= UdpConfig::default().link_timeout, "not before the timeout: {silence:?}");
    assert!(silence <= Duration::from_millis(10 + 40), "10 ms + CI margin: {silence:?}");
    assert_eq!(daq.state(), LifecycleState::Inactive);
}

/// Bring-up through an emulator serving `rig`: the report, and the emulator's.
fn bring_up_through<R: fjr_hw::SimulatedRig<2> + Send + 'static>(rig: R) -> (fjr_hw::bring_up::BringUpReport, fjr_hw::emulator::EmulatorReport) {
    use fjr_hw::bring_up::{bring_up, BringUpConfig};
    // The limit check runs a 1 kHz loop for some 20 s while the other tests load the
    // cores: an emulator watchdog of 100 ms (a 25 ms one tripped on the simulated
    // Q8-USB under that load), and a stall of 250 ms above it.
    let emulator = Running::serving(
        rig,
        EmulatorConfig {
            timeout: Duration::from_millis(100),
            ..EmulatorConfig::default()
        },
    );
    let mut daq = UdpDaq::<2>::new(emulator.addr, relaxed_client());
    let config = BringUpConfig {
        limits: quick_limits(),
        stall: Duration::from_millis(250),
        ..BringUpConfig::default()
    };
    let report = bring_up(&mut daq, &calibration(), &config);
    eprintln!("{report}");
    let _ = daq.shutdown();
    (report, emulator.stop())
}

#[test]
fn bring_up_passes_through_the_emulator_its_limit_latch_and_watchdog_cut_the_outputs() {
    let (report, emulator) = bring_up_through(super::support::rig());
    assert!(report.passed(), "{report}");
    for joint in [0, 1] {
        for side in ["positive", "negative"] {
            let check = report.check(&format!("limit switch joint {joint} {side}")).unwrap();
            assert!(check.detail.contains("the rig refused it: hardware fault, code 0x2 (its limit-switch latch)"), "{check:?}");
        }
    }
    assert_eq!(emulator.limit_trips, 4, "each switch latched once, and cleared by the re-activation to back off");
    assert_eq!(emulator.watchdog_trips, 1);
}

#[test]
fn a_dead_switch_through_the_emulator_fails_bring_up_naming_the_joint() {
    use super::support::{SwitchFault, Wiring};
    let (report, emulator) = bring_up_through(SwitchFault { rig: super::support::rig(), joint: 1, wiring: Wiring::DeadPositive });
    let dead = report.check("limit switch joint 1 positive").unwrap();
    assert!(!dead.passed && dead.detail.contains("joint 1's positive limit switch never tripped"), "{report}");
    assert!(!report.passed());
    assert_eq!((emulator.limit_trips, emulator.watchdog_trips), (0, 0), "stopped there: {report}");
}

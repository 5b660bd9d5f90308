//! Shared fixtures: the paper rig's calibration, the two-mass test rig, a PD controller.

use std::f64::consts::TAU;

use fjr_hw::control_loop::CycleController;
use fjr_hw::testing::{TwoMassParams, TwoMassRig};
use fjr_hw::RigCalibration;

/// The paper's two-joint rig (as `rigs/quanser_2dof.toml`).
pub fn calibration() -> RigCalibration<2> {
    RigCalibration::quanser_2dof().expect("valid rig")
}

/// The deterministic two-mass rig, at rest at zero.
pub fn rig() -> TwoMassRig<2> {
    TwoMassRig::new(calibration(), TwoMassParams::default())
}

/// PD on the link angle towards `amplitude · sin(2π f t)`, with the motor velocity by
/// finite differences. Deterministic given the samples.
pub struct Pd {
    pub amplitude: [f64; 2],
    pub frequency: f64,
    pub kp: f64,
    pub kd: f64,
    previous: Option<(f64, [f64; 2])>,
}

impl Pd {
    pub fn new(amplitude: [f64; 2]) -> Self {
        Self {
            amplitude,
            frequency: 2.0,
            kp: 4.0,
            kd: 0.2,
            previous: None,
        }
    }
}

impl CycleController<2> for Pd {
    fn step(&mut self, t: f64, link: &[f64; 2], motor: &[f64; 2]) -> [f64; 2] {
        let velocity = match self.previous {
            Some((t0, m0)) if t > t0 => [(motor[0] - m0[0]) / (t - t0), (motor[1] - m0[1]) / (t - t0)],
            _ => [0.0; 2],
        };
        self.previous = Some((t, *motor));
        let r = (TAU * self.frequency * t).sin();
        core::array::from_fn(|j| self.kp * (self.amplitude[j] * r - link[j]) - self.kd * velocity[j])
    }
}

use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::{self, JoinHandle};
use std::time::Duration;

use fjr_hw::emulator::{Emulator, EmulatorConfig, EmulatorReport};
use fjr_hw::udp::UdpConfig;
use fjr_hw::{RawCommand, RawSample, SimulatedRig};

/// A rig that records every command it is stepped with (the emulator's output).
pub struct Recording<R = TwoMassRig<2>> {
    pub rig: R,
    pub applied: Arc<Mutex<Vec<[f32; 2]>>>,
}

impl<R: SimulatedRig<2>> SimulatedRig<2> for Recording<R> {
    fn reset(&mut self) {
        self.rig.reset();
    }
    fn step(&mut self, command: &RawCommand<2>, period_s: f64) {
        self.applied.lock().unwrap().push(command.volts);
        self.rig.step(command, period_s);
    }
    fn sample(&self) -> RawSample<2> {
        self.rig.sample()
    }
}

/// An emulator on a free loopback port, in its own thread.
pub struct Running {
    pub addr: SocketAddr,
    pub applied: Arc<Mutex<Vec<[f32; 2]>>>,
    stop: Arc<AtomicBool>,
    thread: JoinHandle<std::io::Result<EmulatorReport>>,
}

impl Running {
    pub fn start(config: EmulatorConfig) -> Self {
        Self::serving(rig(), config)
    }

    /// An emulator serving `rig`.
    pub fn serving<R: SimulatedRig<2> + Send + 'static>(rig: R, config: EmulatorConfig) -> Self {
        let applied = Arc::new(Mutex::new(Vec::new()));
        let rig = Recording {
            rig,
            applied: applied.clone(),
        };
        let emulator = Emulator::bind("127.0.0.1:0", rig, config).unwrap();
        let addr = emulator.local_addr().unwrap();
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let thread = thread::spawn(move || emulator.run(&flag));
        Self {
            addr,
            applied,
            stop,
            thread,
        }
    }

    /// Stops the emulator ("kills" it: it stops sending and its socket closes).
    pub fn stop(self) -> EmulatorReport {
        self.stop.store(true, Ordering::Relaxed);
        self.thread.join().unwrap().unwrap()
    }
}

/// An emulator watchdog generous enough for a loaded CI machine, where the test is
/// not about the watchdog.
pub fn relaxed_emulator() -> EmulatorConfig {
    EmulatorConfig {
        timeout: Duration::from_millis(200),
        ..EmulatorConfig::default()
    }
}

/// Client timeouts generous for the same reason.
pub fn relaxed_client() -> UdpConfig {
    UdpConfig {
        link_timeout: Duration::from_millis(300),
        ..UdpConfig::default()
    }
}

/// What is wrong with a joint's limit switches in [`SwitchFault`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wiring {
    /// Never reports its positive switch (broken, or not connected).
    DeadPositive,
    /// Reports each end as the other.
    SwappedEnds,
    /// Reports its positive switch pressed always (stuck, or the joint parked on it).
    StuckPositive,
}

/// A rig whose `joint`'s limit switches are miswired as `wiring` says.
pub struct SwitchFault<R> {
    pub rig: R,
    pub joint: usize,
    pub wiring: Wiring,
}

impl<R: SimulatedRig<2>> SimulatedRig<2> for SwitchFault<R> {
    fn reset(&mut self) {
        self.rig.reset();
    }
    fn step(&mut self, command: &RawCommand<2>, period_s: f64) {
        self.rig.step(command, period_s);
    }
    fn sample(&self) -> RawSample<2> {
        use fjr_hw::LimitSwitches;
        let mut s = self.rig.sample();
        let l = s.limits[self.joint];
        s.limits[self.joint] = match self.wiring {
            Wiring::DeadPositive if l.positive() => LimitSwitches::NONE,
            Wiring::SwappedEnds if l.positive() => LimitSwitches::NEGATIVE,
            Wiring::SwappedEnds if l.negative() => LimitSwitches::POSITIVE,
            Wiring::StuckPositive => LimitSwitches::POSITIVE,
            _ => l,
        };
        s
    }
}

/// Bring-up bounds for tests, faster than a real rig's defaults: the limit check at
/// its top speed, 1 rad/s, with a quarter of the torque limit (the two-mass rig's
/// damping holds the elbow near 0.6 rad/s with it), 2.5 rad of travel (the switches
/// at ±1.2 rad are 2.4 rad apart), 0.4 rad of coasting once cut (≈ 0.25 rad at 1 rad/s).
pub fn quick_limits() -> fjr_hw::bring_up::LimitCheck {
    fjr_hw::bring_up::LimitCheck {
        speed: 1.0,
        torque_fraction: 0.25,
        max_travel: 2.5,
        max_overtravel: 0.4,
        ..fjr_hw::bring_up::LimitCheck::default()
    }
}

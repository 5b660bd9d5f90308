//! Bring-up's limit-switch check (check 4 of [`super`]): each joint driven slowly onto
//! each of its switches under [`LimitCheck`]'s bounds, the trip and the stop checked,
//! then backed off and returned.

use std::collections::VecDeque;
use std::string::{String, ToString};
use std::time::Duration;
use std::vec::Vec;

use super::{during, elapsed, End, Run, Step, WINDOW};
use crate::daq::{Daq, DaqError, LimitSwitches, RawCommand, RawSample};
use crate::safety::{SafetyConfig, SafetyLayer, TripReason};

/// How the limit-switch check drives a joint onto its switches. Every bound holds per
/// approach (towards one switch) and per back-off.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LimitCheck {
    /// The speed the joint is driven at, towards a switch and back, rad/s (link side).
    pub speed: f64,
    /// The torque bound while driving, as a fraction of each joint's torque limit;
    /// the other joints are held with the same bound.
    pub torque_fraction: f64,
    /// The most a joint travels towards a switch before the check gives up, rad.
    pub max_travel: f64,
    /// Moving less than a tenth of what `speed` gives over this long is a stall.
    pub stall: Duration,
    /// How long the output is held at 0 after the trip before backing off.
    pub stop_within: Duration,
    /// How far past the trip point the joint may coast once cut, rad.
    pub max_overtravel: f64,
    /// How far to move on once the switch has released, rad.
    pub back_off: f64,
}

impl LimitCheck {
    /// The fastest `speed` bring-up accepts, rad/s.
    pub const MAX_SPEED: f64 = 1.0;
    /// The largest `torque_fraction` bring-up accepts.
    pub const MAX_TORQUE_FRACTION: f64 = 0.25;

    /// The time limit of one approach: `max_travel` at a quarter of `speed` (the
    /// torque bound may not reach the speed; slower than a tenth of it is a stall),
    /// + 2 s.
    pub fn approach_timeout(&self) -> Duration {
        Duration::try_from_secs_f64(4.0 * self.max_travel / self.speed + 2.0).unwrap_or(Duration::MAX)
    }

    /// The time limit of one back-off: 1 rad at a quarter of `speed`, + 2 s (a return
    /// is at most `max_travel`: its limit is the approach's).
    pub fn back_off_timeout(&self) -> Duration {
        Duration::try_from_secs_f64(4.0 / self.speed + 2.0).unwrap_or(Duration::MAX)
    }

    /// Why these bounds are refused: speed and torque fraction positive and at most
    /// [`MAX_SPEED`](Self::MAX_SPEED), [`MAX_TORQUE_FRACTION`](Self::MAX_TORQUE_FRACTION);
    /// travel, overtravel and back-off positive and finite; durations positive.
    pub fn validate(&self) -> Result<(), String> {
        let within = |x: f64, max: f64| x.is_finite() && x > 0.0 && x <= max;
        if !within(self.speed, Self::MAX_SPEED) {
            return Err(std::format!("limit-check speed {} rad/s: must be in (0, {}]", self.speed, Self::MAX_SPEED));
        }
        if !within(self.torque_fraction, Self::MAX_TORQUE_FRACTION) {
            return Err(std::format!(
                "limit-check torque fraction {}: must be in (0, {}]",
                self.torque_fraction,
                Self::MAX_TORQUE_FRACTION
            ));
        }
        for (what, x) in [("max travel", self.max_travel), ("max overtravel", self.max_overtravel), ("back-off", self.back_off)] {
            if !within(x, f64::MAX) {
                return Err(std::format!("limit-check {what} {x} rad: must be positive"));
            }
        }
        if self.stall.is_zero() || self.stop_within.is_zero() {
            return Err("limit-check stall and stop times must be positive".into());
        }
        Ok(())
    }
}

impl Default for LimitCheck {
    /// 0.25 rad/s, 10 % of the torque limit, 3.5 rad of travel (the Quanser rig's
    /// ±90° range and a margin), a stall over 1 s, 0.5 s at 0 V after the trip, 0.2 rad
    /// of overtravel, 0.05 rad of back-off.
    fn default() -> Self {
        Self {
            speed: 0.25,
            torque_fraction: 0.1,
            max_travel: 3.5,
            stall: Duration::from_secs(1),
            stop_within: Duration::from_millis(500),
            max_overtravel: 0.2,
            back_off: 0.05,
        }
    }
}


/// The window of the limit check's velocity loop: short, so the loop's delay is.
const LOOP_WINDOW: Duration = Duration::from_millis(10);
/// The motor error at which a held joint gets its whole torque bound, rad.
const HOLD_BAND: f64 = 0.05;
/// The velocity loop's integral rate: its integral over the proportional gain, 1/s.
const INTEGRAL_RATE: f64 = 5.0;

/// Which switch of a joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Side {
    Positive,
    Negative,
}

impl Side {
    const fn sign(self) -> f64 {
        match self {
            Self::Positive => 1.0,
            Self::Negative => -1.0,
        }
    }

    const fn name(self) -> &'static str {
        match self {
            Self::Positive => "positive",
            Self::Negative => "negative",
        }
    }

    const fn pressed(self, switches: LimitSwitches) -> bool {
        match self {
            Self::Positive => switches.positive(),
            Self::Negative => switches.negative(),
        }
    }
}

/// The last samples and the integral of the velocity loop.
struct Recent<const N: usize> {
    samples: VecDeque<RawSample<N>>,
    /// The velocity loop's integral term, N·m (reset for each move).
    integral: f64,
    /// Board time of the last integration step, µs.
    integrated_at: Option<u64>,
}

impl<const N: usize> Recent<N> {
    /// A new move: the integral restarts.
    fn restart(&mut self) {
        self.integral = 0.0;
        self.integrated_at = None;
    }
}

impl<D: Daq<N> + ?Sized, const N: usize> Run<'_, D, N> {
    /// The torque bound of the limit check, per joint, N·m.
    fn limit_torque(&self) -> [f64; N] {
        self.calibration.torque_limit().map(|t| t * self.config.limits.torque_fraction)
    }

    /// The limit check's command: joint `joint` at link speed `velocity` (a PI
    /// velocity loop on its motor: a speed error of `speed` gets the whole torque
    /// bound, the integral — bounded by it too — takes up friction); the others held
    /// at the motor angles `hold` (PD, the bound at [`HOLD_BAND`]).
    fn drive_command(&self, joint: usize, velocity: f64, hold: &[f64; N], recent: &mut Recent<N>) -> RawCommand<N> {
        let bound = self.limit_torque();
        let speed = self.config.limits.speed;
        let [_, v] = self.velocity_over(recent.samples.iter(), LOOP_WINDOW);
        let (motor, now) = recent.samples.back().map_or(([0.0; N], 0), |s| (self.angles(s)[1], s.timestamp_us));
        let dt = recent.integrated_at.map_or(0.0, |at| now.saturating_sub(at) as f64 * 1e-6);
        recent.integrated_at = Some(now);
        let gain = bound[joint] / speed;
        recent.integral = (recent.integral + INTEGRAL_RATE * gain * (velocity - v[joint]) * dt).clamp(-bound[joint], bound[joint]);
        let torque: [f64; N] = core::array::from_fn(|k| {
            let t = if k == joint {
                gain * (velocity - v[k]) + recent.integral
            } else {
                bound[k] / HOLD_BAND * (hold[k] - motor[k]) - bound[k] / speed * v[k]
            };
            t.clamp(-bound[k], bound[k])
        });
        RawCommand {
            volts: self.calibration.torque_to_volts(&torque),
        }
    }

    /// Reads one sample into `recent`, which keeps the last [`WINDOW`] of them.
    fn sample(&mut self, recent: &mut Recent<N>, name: &str) -> Step<RawSample<N>> {
        let s = self.daq.read().map_err(during(name))?;
        recent.samples.push_back(s);
        while recent.samples.front().is_some_and(|f| elapsed(f, &s) > WINDOW) {
            recent.samples.pop_front();
        }
        Ok(s)
    }

    /// A failed limit check, named, and the end of bring-up.
    fn limit_failed<T>(&mut self, name: &str, detail: String) -> Step<T> {
        self.report.push(name, false, detail);
        Err(End::Stopped)
    }

    /// Switches pressed in `s` other than `allowed` (joint, side): `joint k side`, …
    fn other_switches(s: &RawSample<N>, allowed: Option<(usize, Side)>) -> Vec<String> {
        let mut pressed = Vec::new();
        for (k, l) in s.limits.iter().enumerate() {
            for side in [Side::Positive, Side::Negative] {
                if side.pressed(*l) && allowed != Some((k, side)) {
                    pressed.push(std::format!("joint {k} {}", side.name()));
                }
            }
        }
        pressed
    }

    /// Both switches of `joint`, then back to where it started.
    pub(super) fn limit_switch(&mut self, joint: usize) -> Step<()> {
        let sides = [Side::Positive, Side::Negative];
        if !self.daq.reads_limit_switches() {
            for side in sides {
                let name = std::format!("limit switch joint {joint} {}", side.name());
                self.report.push(
                    name,
                    false,
                    "the backend reads no limit switches, so the joint was not driven towards them (for the quanser \
                     backend: name the switches' digital inputs)"
                        .into(),
                );
            }
            return Ok(());
        }
        let mut recent = Recent { samples: VecDeque::new(), integral: 0.0, integrated_at: None };
        let first = self.sample(&mut recent, "limit switches")?;
        let [start_link, hold] = self.angles(&first);
        for side in sides {
            self.approach(joint, side, &hold, &mut recent)?;
        }
        let name = std::format!("return joint {joint}");
        self.go_to(joint, start_link[joint], &hold, &mut recent, &name)
    }

    /// Drives `joint` towards its `side` switch, checks the trip and the stop, backs off.
    fn approach(&mut self, joint: usize, side: Side, hold: &[f64; N], recent: &mut Recent<N>) -> Step<()> {
        let name = std::format!("limit switch joint {joint} {}", side.name());
        let limits = self.config.limits;
        let dir = side.sign();
        let Some(&start) = recent.samples.back() else { return Ok(()) };
        let from = self.angles(&start)[0][joint];
        let timeout = limits.approach_timeout();
        let mut progress: VecDeque<(u64, f64)> = VecDeque::new();
        recent.restart();
        let tripped = loop {
            let s = self.sample(recent, &name)?;
            let q = self.angles(&s)[0][joint];
            if side.pressed(s.limits[joint]) {
                break s;
            }
            let others = Self::other_switches(&s, None);
            if !others.is_empty() {
                self.zero(&name)?;
                return self.limit_failed(
                    &name,
                    std::format!(
                        "WIRING: driving joint {joint} {} pressed {} at link {q:.3} rad instead (a switch wired to the wrong \
                         joint or end)",
                        side.name(),
                        others.join(", ")
                    ),
                );
            }
            let travel = dir * (q - from);
            let t = elapsed(&start, &s);
            progress.push_back((s.timestamp_us, q));
            while progress.front().is_some_and(|&(at, _)| s.timestamp_us.saturating_sub(at) > limits.stall.as_micros() as u64) {
                progress.pop_front();
            }
            let stalled = t > limits.stall && progress.front().is_some_and(|&(_, q0)| dir * (q - q0) < 0.1 * limits.speed * limits.stall.as_secs_f64());
            let gave_up = if travel > limits.max_travel {
                Some(std::format!("moved {travel:.3} rad (the most allowed, {} rad)", limits.max_travel))
            } else if t > timeout {
                Some(std::format!("drove for {t:.1?} (the time limit) and moved {travel:.3} rad"))
            } else if stalled {
                Some(std::format!(
                    "stalled at link {q:.3} rad after moving {travel:.3} rad (less than {:.3} rad over {:?} at the torque bound: a \
                     hard stop before the switch, or a switch that does not trip)",
                    0.1 * limits.speed * limits.stall.as_secs_f64(),
                    limits.stall
                ))
            } else {
                None
            };
            if let Some(why) = gave_up {
                self.zero(&name)?;
                return self.limit_failed(
                    &name,
                    std::format!(
                        "NO TRIP: joint {joint}'s {} limit switch never tripped: driven at {} rad/s with at most {:.3} N·m from \
                         link {from:.3} rad, it {why}; check the switch and its wiring",
                        side.name(),
                        limits.speed,
                        self.limit_torque()[joint]
                    ),
                );
            }
            let command = self.drive_command(joint, dir * limits.speed, hold, recent);
            self.daq.write(&command).map_err(during(&name))?;
        };
        // Tripped: cut the output now, as the safety layer of `fjr run` does.
        let trip_q = self.angles(&tripped)[0][joint];
        let [trip_v, _] = self.velocity_over(recent.samples.iter(), WINDOW);
        let answer = match self.daq.write(&RawCommand::ZERO) {
            Ok(()) => "the backend accepted it (no limit latch of its own)".to_string(),
            Err(e @ DaqError::HardwareFault { .. }) => std::format!("the rig refused it: {e} (its limit-switch latch)"),
            Err(e) => return Err(during(&name)(e)),
        };
        let mut safety = SafetyLayer::new(SafetyConfig::for_rig(self.calibration));
        let stops = matches!(
            safety.observe(&self.calibration.link_angle(&tripped.link_counts), &tripped.limits, tripped.timestamp_us),
            Err(TripReason::LimitSwitch { joint: j, .. }) if j == joint
        );
        let wrong = Self::other_switches(&tripped, Some((joint, side)));
        let mut overtravel: f64 = 0.0;
        let mut last = tripped;
        while elapsed(&tripped, &last) < limits.stop_within {
            last = self.sample(recent, &name)?;
            overtravel = overtravel.max(dir * (self.angles(&last)[0][joint] - trip_q));
            match self.daq.write(&RawCommand::ZERO) {
                Ok(()) | Err(DaqError::HardwareFault { .. }) => {}
                Err(e) => return Err(during(&name)(e)),
            }
        }
        let stopped = overtravel <= limits.max_overtravel;
        let mut verdict = Vec::new();
        if !wrong.is_empty() {
            verdict.push(std::format!("WIRING: {} pressed as well", wrong.join(", ")));
        }
        if !stops {
            verdict.push("SAFETY: the safety layer did not trip on this joint's switch".into());
        }
        if !stopped {
            verdict.push(std::format!("NOT STOPPED: coasted {overtravel:.3} rad past the trip point (at most {})", limits.max_overtravel));
        }
        let trip = std::format!(
            "tripped at link {trip_q:.3} rad ({:.1}°), {:.3} rad from the start, at {:.3} rad/s; 0 V commanded: {answer}; \
             fjr run's safety layer {}; {:.3} rad past the trip point within {:?}",
            trip_q.to_degrees(),
            dir * (trip_q - from),
            trip_v[joint],
            if stops { "trips on it" } else { "does NOT trip on it" },
            overtravel.max(0.0),
            limits.stop_within,
        );
        if !verdict.is_empty() {
            return self.limit_failed(&name, std::format!("{trip}; {}", verdict.join("; ")));
        }
        // Back off: re-armed (a UDP rig clears its limit latch on activation) and
        // driven away until the switch has released, and `back_off` beyond.
        self.daq.deactivate().map_err(during(&name))?;
        self.daq.activate().map_err(during(&name))?;
        let began = last;
        let mut released: Option<f64> = None;
        recent.restart();
        loop {
            let s = self.sample(recent, &name)?;
            let q = self.angles(&s)[0][joint];
            let others = Self::other_switches(&s, Some((joint, side)));
            if !others.is_empty() {
                self.zero(&name)?;
                return self.limit_failed(&name, std::format!("{trip}; WIRING: backing off pressed {}", others.join(", ")));
            }
            if side.pressed(s.limits[joint]) {
                released = None;
            } else if released.is_none() {
                released = Some(q);
            }
            if released.is_some_and(|r| dir * (r - q) >= limits.back_off) {
                break;
            }
            if elapsed(&began, &s) > limits.back_off_timeout() {
                self.zero(&name)?;
                return self.limit_failed(
                    &name,
                    std::format!(
                        "{trip}; STUCK: backing off for {:?} did not release the switch (link at {q:.3} rad)",
                        limits.back_off_timeout()
                    ),
                );
            }
            let command = self.drive_command(joint, -dir * limits.speed, hold, recent);
            self.daq.write(&command).map_err(during(&name))?;
        }
        self.zero(&name)?;
        let release = released.unwrap_or(trip_q);
        self.report.push(name, true, std::format!("{trip}; released at link {release:.3} rad backing off"));
        Ok(())
    }

    /// Drives `joint` to link angle `target` under the limit check's bounds, then 0 V.
    fn go_to(&mut self, joint: usize, target: f64, hold: &[f64; N], recent: &mut Recent<N>, name: &str) -> Step<()> {
        let limits = self.config.limits;
        let Some(&began) = recent.samples.back() else { return Ok(()) };
        let from = self.angles(&began)[0][joint];
        let dir = if target >= from { 1.0 } else { -1.0 };
        recent.restart();
        loop {
            let s = self.sample(recent, name)?;
            let q = self.angles(&s)[0][joint];
            if dir * (target - q) <= 0.0 {
                break;
            }
            if elapsed(&began, &s) > limits.approach_timeout() || !Self::other_switches(&s, None).is_empty() {
                self.zero(name)?;
                return self.limit_failed(
                    name,
                    std::format!("joint {joint} did not get back from {from:.3} to {target:.3} rad (at {q:.3} rad, switches {:?})", s.limits),
                );
            }
            let command = self.drive_command(joint, dir * limits.speed, hold, recent);
            self.daq.write(&command).map_err(during(name))?;
        }
        self.zero(name)?;
        self.hold([0.0; N], WINDOW, name).map(drop)
    }

    /// 0 V out.
    fn zero(&mut self, name: &str) -> Step<()> {
        self.daq.write(&RawCommand::ZERO).map_err(during(name))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limit_check_bounds_are_validated() {
        assert_eq!(LimitCheck::default().validate(), Ok(()));
        for bad in [
            LimitCheck { speed: 2.0, ..LimitCheck::default() },
            LimitCheck { speed: 0.0, ..LimitCheck::default() },
            LimitCheck { torque_fraction: 0.5, ..LimitCheck::default() },
            LimitCheck { max_travel: f64::NAN, ..LimitCheck::default() },
            LimitCheck { stall: Duration::ZERO, ..LimitCheck::default() },
        ] {
            assert!(bad.validate().is_err(), "{bad:?}");
        }
        assert_eq!(LimitCheck::default().approach_timeout(), Duration::from_secs(58));
    }
}

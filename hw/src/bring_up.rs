//! Bring-up: what a careful engineer checks on a new rig, by hand, before the first
//! trajectory — run on any [`Daq`] and written down as a pass/fail [`BringUpReport`];
//! [`ReportFile`] is that report on disk, naming the rig it was made for, which `fjr
//! run` requires before it drives a rig.
//!
//! In order (each check's detail says what was measured):
//!
//! 1. **At rest**: 0 V for [`BringUpConfig::settle`]; every encoder still (spread at
//!    most [`BringUpConfig::still_counts`]).
//! 2. **Per joint, a torque pulse**, the last joint first: +[`BringUpConfig::torque_fraction`] of the
//!    joint's torque limit for [`BringUpConfig::pulse`], then 0 for `settle` (long
//!    for the joint to slow down before the next one's pulse; the joints are left where
//!    the pulses moved them, a few degrees). Against the drift before the pulse (the
//!    joints of a serial arm are coupled): the pulsed joint's motor and link must speed
//!    up positively and move positive by at least [`BringUpConfig::min_motion`]
//!    (sign), by amounts whose ratio is within [`BringUpConfig::link_to_motor`] — once
//!    settled the spring carries the link with the motor, so a ratio far from 1 is an
//!    encoder scale (counts, quadrature, ratios) that disagrees with the calibration —
//!    and no other motor's speed may change by more than 30 % of the pulsed one's
//!    (wiring).
//! 3. **Limit switches at rest**: none pressed, and never both ends of one joint, in
//!    every sample so far.
//! 4. **Per joint and end, the limit switch** ([`LimitCheck`]), the last joint first,
//!    the positive end first: the joint is driven slowly towards the switch — a
//!    velocity loop on its motor at [`LimitCheck::speed`], its torque bounded by
//!    [`LimitCheck::torque_fraction`] of the joint's limit, the other joints held where
//!    they are by the same bound — until that switch trips. It fails, naming the joint
//!    and the end, and bring-up stops there, if the switch has not tripped after
//!    [`LimitCheck::max_travel`] or the time that takes at the speed (plus margin), if
//!    the joint stalls ([`LimitCheck::stall`]: a hard stop before the switch, or a
//!    switch that never trips), or if another switch trips (the wrong joint's or end's:
//!    wiring). Once tripped the output is cut (0 V, as `fjr run`'s safety layer does on
//!    that sample — checked), the joint must stop within [`LimitCheck::max_overtravel`]
//!    past the trip point while [`LimitCheck::stop_within`] passes, and the rig's own
//!    answer to the next command is recorded (the rig emulator latches `LIMIT_SWITCH`
//!    and refuses it). Then the backend is deactivated and re-activated (a UDP rig's
//!    limit latch clears on activation; it still cuts torque towards a pressed switch)
//!    and the joint backs off, under the same bounds, until the switch releases and
//!    [`LimitCheck::back_off`] beyond. After both ends the joint returns to where it
//!    started. Nothing is driven if an earlier check failed (a wrong sign, scale or
//!    wiring would turn the velocity loop around), nor on a backend that reads no
//!    switches ([`Daq::reads_limit_switches`]): these checks then fail.
//! 5. **Watchdog**: a small command, then no call for [`BringUpConfig::stall`]
//!    (longer than any backend's watchdog, shorter than the quanser task's buffer):
//!    the next read or write must fail with a hardware fault — the board's (or the rig
//!    emulator's) watchdog tripped and cut the outputs. Last, since a tripped watchdog
//!    may stay latched.
//!
//! It does not check the torque's magnitude against a model (the rig's inertia is not
//! in the calibration).
//!
//! # On a real rig
//!
//! Only the limit-switch check moves a joint far: at most [`LimitCheck::max_travel`]
//! per approach, at [`LimitCheck::speed`] (0.25 rad/s by default), with at most
//! [`LimitCheck::torque_fraction`] (10 %) of the joint's torque limit, each approach
//! time-limited; a stall against a hard stop ends it within [`LimitCheck::stall`]. Keep
//! the workspace clear over the joints' whole range and a hand on the emergency stop.

mod limit_switches;
mod report_file;

use core::fmt;
use std::string::{String, ToString};
use std::thread::sleep;
use std::time::Duration;
use std::vec::Vec;

use serde::{Deserialize, Serialize};

pub use self::limit_switches::LimitCheck;
pub use self::report_file::{Refusal, ReportFile, RigIdentity};
use crate::calibration::RigCalibration;
use crate::daq::{Daq, DaqError, RawCommand, RawSample};
use crate::lifecycle::LifecycleState;

/// How hard and how long bring-up pushes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BringUpConfig {
    /// The pulse, as a fraction of each joint's torque limit.
    pub torque_fraction: f64,
    /// How long a pulse lasts (board time).
    pub pulse: Duration,
    /// How long to wait at 0 V, at rest and after each pulse (board time).
    pub settle: Duration,
    /// Largest spread of an encoder at rest, counts.
    pub still_counts: i32,
    /// Smallest motion of a pulsed joint, and largest of the others, rad.
    pub min_motion: f64,
    /// The range the link's motion over the motor's (both at the link side) must fall in.
    pub link_to_motor: (f64, f64),
    /// The limit-switch check.
    pub limits: LimitCheck,
    /// How long the watchdog check stops calling the backend (wall time).
    pub stall: Duration,
}

impl Default for BringUpConfig {
    /// 10 % of the torque limit for 100 ms, 1 s settling, 2 counts still, 5 mrad of
    /// motion, link/motor within 0.7–1.4, [`LimitCheck::default`], a 50 ms stall.
    fn default() -> Self {
        Self {
            torque_fraction: 0.1,
            pulse: Duration::from_millis(100),
            settle: Duration::from_secs(1),
            still_counts: 2,
            min_motion: 5e-3,
            link_to_motor: (0.7, 1.4),
            limits: LimitCheck::default(),
            stall: Duration::from_millis(50),
        }
    }
}

/// One check's outcome.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckResult {
    /// What was checked, e.g. `pulse joint 1`.
    pub name: String,
    /// Whether it passed.
    pub passed: bool,
    /// What was measured.
    pub detail: String,
}

/// Every check's outcome, in order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BringUpReport {
    /// The checks run.
    pub checks: Vec<CheckResult>,
}

impl BringUpReport {
    /// Whether every check ran and passed.
    pub fn passed(&self) -> bool {
        !self.checks.is_empty() && self.checks.iter().all(|c| c.passed)
    }

    /// The check named `name`, if it ran.
    pub fn check(&self, name: &str) -> Option<&CheckResult> {
        self.checks.iter().find(|c| c.name == name)
    }

    /// The checks that failed.
    pub fn failed(&self) -> impl Iterator<Item = &CheckResult> {
        self.checks.iter().filter(|c| !c.passed)
    }

    fn push(&mut self, name: impl Into<String>, passed: bool, detail: String) {
        self.checks.push(CheckResult {
            name: name.into(),
            passed,
            detail,
        });
    }
}

impl fmt::Display for BringUpReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for c in &self.checks {
            writeln!(f, "{} {}: {}", if c.passed { "PASS" } else { "FAIL" }, c.name, c.detail)?;
        }
        write!(f, "bring-up {}", if self.passed() { "PASSED" } else { "FAILED" })
    }
}

/// Runs bring-up on `daq` (configured and activated here, left inactive); a backend
/// error ends it with a failed check saying where, with the backend's own words.
/// Invalid [`LimitCheck`] bounds fail before anything moves.
pub fn bring_up<D: Daq<N> + ?Sized, const N: usize>(daq: &mut D, calibration: &RigCalibration<N>, config: &BringUpConfig) -> BringUpReport {
    let mut run = Run {
        daq,
        calibration,
        config,
        samples: Vec::new(),
        report: BringUpReport::default(),
    };
    if let Err(why) = config.limits.validate() {
        run.report.push("configuration", false, why);
        return run.report;
    }
    // `End::Stopped`: the failed check is in the report already.
    if let Err(End::Fault(during, e)) = run.checks() {
        let detail = run.daq.fault_detail().map(|d| d.to_string());
        run.report.push(during, false, std::format!("{e}{}", detail.map(|d| std::format!(": {d}")).unwrap_or_default()));
    }
    if run.daq.state() == LifecycleState::Active {
        let _ = run.daq.write(&RawCommand { volts: [0.0; N] });
        let _ = run.daq.deactivate();
    }
    run.report
}

struct Run<'a, D: ?Sized, const N: usize> {
    daq: &'a mut D,
    calibration: &'a RigCalibration<N>,
    config: &'a BringUpConfig,
    samples: Vec<RawSample<N>>,
    report: BringUpReport,
}

/// Why the checks ended early.
enum End {
    /// A backend call failed during the named check.
    Fault(String, DaqError),
    /// A check failed (and is in the report) in a way that makes going on unsafe.
    Stopped,
}

type Step<T> = Result<T, End>;

/// The window velocities are measured over.
const WINDOW: Duration = Duration::from_millis(20);
/// Another motor's velocity change, as a fraction of the pulsed one's, above which the
/// pulse is taken to have reached the wrong joint.
const CROSS: f64 = 0.3;

fn during(name: &str) -> impl Fn(DaqError) -> End + '_ {
    move |e| End::Fault(name.to_string(), e)
}

impl<D: Daq<N> + ?Sized, const N: usize> Run<'_, D, N> {
    /// Holds `volts` for `duration` of board time, one read and one write a cycle;
    /// the samples, the first included.
    fn hold(&mut self, volts: [f32; N], duration: Duration, name: &str) -> Step<Vec<RawSample<N>>> {
        let first = self.daq.read().map_err(during(name))?;
        let mut held = std::vec![first];
        loop {
            self.daq.write(&RawCommand { volts }).map_err(during(name))?;
            let sample = self.daq.read().map_err(during(name))?;
            held.push(sample);
            if elapsed(&first, &sample) >= duration {
                break;
            }
        }
        self.samples.extend_from_slice(&held);
        Ok(held)
    }

    fn checks(&mut self) -> Step<()> {
        if self.daq.state() == LifecycleState::Unconfigured {
            self.daq.configure().map_err(during("configure"))?;
        }
        self.daq.activate().map_err(during("activate"))?;
        self.at_rest()?;
        // Distal joints first: a pulse on a proximal joint (more inertia behind it, a
        // larger torque) leaves the arm swinging longest, so it comes last.
        for joint in (0..N).rev() {
            self.pulse(joint)?;
        }
        self.limit_switches_at_rest();
        let failed: Vec<String> = self.report.failed().map(|c| c.name.clone()).collect();
        if failed.is_empty() {
            for joint in (0..N).rev() {
                self.limit_switch(joint)?;
            }
        } else {
            // A wrong sign, scale or wiring would turn the velocity loop around.
            self.report.push(
                "limit switches",
                false,
                std::format!("no joint driven towards its switches: the checks before failed ({})", failed.join(", ")),
            );
        }
        self.watchdog()
    }

    fn at_rest(&mut self) -> Step<()> {
        let held = self.hold([0.0; N], self.config.settle, "at rest")?;
        let spread = |counts: fn(&RawSample<N>) -> [i32; N]| -> [i32; N] {
            core::array::from_fn(|j| {
                let values = held.iter().map(|s| counts(s)[j]);
                values.clone().max().unwrap_or(0) - values.min().unwrap_or(0)
            })
        };
        let (link, motor) = (spread(|s| s.link_counts), spread(|s| s.motor_counts));
        let still = link.iter().chain(&motor).all(|&d| d <= self.config.still_counts);
        self.report.push(
            "at rest",
            still,
            std::format!("encoder spread over {} samples: link {link:?}, motor {motor:?} counts (≤ {})", held.len(), self.config.still_counts),
        );
        Ok(())
    }

    /// Link and motor angles of `s`, rad.
    fn angles(&self, s: &RawSample<N>) -> [[f64; N]; 2] {
        [self.calibration.link_angle(&s.link_counts), self.calibration.motor_angle(&s.motor_counts)]
    }

    /// Mean link and motor velocities over the samples of the last `window`, rad/s.
    fn velocity_over<'s>(&self, samples: impl DoubleEndedIterator<Item = &'s RawSample<N>> + Clone, window: Duration) -> [[f64; N]; 2] {
        let Some(last) = samples.clone().next_back() else {
            return [[0.0; N]; 2];
        };
        let mut from = last;
        for s in samples.rev() {
            if elapsed(s, last) > window {
                break;
            }
            from = s;
        }
        let dt = elapsed(from, last).as_secs_f64();
        let (a, b) = (self.angles(last), self.angles(from));
        core::array::from_fn(|k| core::array::from_fn(|j| if dt > 0.0 { (a[k][j] - b[k][j]) / dt } else { 0.0 }))
    }

    /// Mean link and motor velocities over the samples of the last [`WINDOW`], rad/s.
    fn velocity(&self, samples: &[RawSample<N>]) -> [[f64; N]; 2] {
        self.velocity_over(samples.iter(), WINDOW)
    }

    /// The pulse on `joint`. Measured against the joints' drift before it (a serial
    /// arm's joints are coupled, and a lightly damped one still coasts from the last
    /// pulse): each joint's velocity change over the pulse, and its displacement once
    /// settled less what its drift alone would have moved it.
    fn pulse(&mut self, joint: usize) -> Step<()> {
        let name = std::format!("pulse joint {joint}");
        let torque = self.config.torque_fraction * self.calibration.torque_limit()[joint];
        let t: [f64; N] = core::array::from_fn(|j| if j == joint { torque } else { 0.0 });
        let push = self.calibration.torque_to_volts(&t);
        let quiet = self.hold([0.0; N], WINDOW, &name)?;
        let pushed = self.hold(push, self.config.pulse, &name)?;
        let settled = self.hold([0.0; N], self.config.settle, &name)?;
        let (Some(start), Some(end)) = (quiet.last(), settled.last()) else {
            return Ok(());
        };
        let (v0, v1) = (self.velocity(&quiet), self.velocity(&pushed));
        let (p0, p1) = (self.angles(start), self.angles(end));
        let elapsed = elapsed(start, end).as_secs_f64();
        let dv: [[f64; N]; 2] = core::array::from_fn(|k| core::array::from_fn(|j| v1[k][j] - v0[k][j]));
        let moved: [[f64; N]; 2] = core::array::from_fn(|k| core::array::from_fn(|j| p1[k][j] - p0[k][j] - v0[k][j] * elapsed));
        let ([dv_link, dv_motor], [link, motor]) = (dv, moved);
        let min = self.config.min_motion;
        let signs = dv_link[joint] > 0.0 && dv_motor[joint] > 0.0 && link[joint] >= min && motor[joint] >= min;
        let ratio = link[joint] / motor[joint];
        let (lo, hi) = self.config.link_to_motor;
        let scale = ratio.is_finite() && (lo..=hi).contains(&ratio);
        let others = (0..N).filter(|&j| j != joint).all(|j| dv_motor[j].abs() <= CROSS * dv_motor[joint].abs());
        let mut verdict = Vec::new();
        if !signs {
            verdict.push("SIGN: a positive torque must speed motor and link up positively and move both by the minimum");
        }
        if signs && !scale {
            verdict.push("SCALE: link and motor encoders disagree with the calibration");
        }
        if !others {
            verdict.push("WIRING: another motor's speed changed as much as the pulsed one's");
        }
        self.report.push(
            name,
            signs && scale && others,
            std::format!(
                "{torque:.3} N·m for {:?}: velocity change link {dv_link:.3?}, motor {dv_motor:.3?} rad/s; moved (less \
                 drift) link {link:.4?}, motor {motor:.4?} rad (link/motor {ratio:.3}, allowed {lo}–{hi}; at least {min} \
                 rad){}{}",
                self.config.pulse,
                if verdict.is_empty() { "" } else { "; " },
                verdict.join("; ")
            ),
        );
        Ok(())
    }

    fn limit_switches_at_rest(&mut self) {
        let pressed = (0..N).filter(|&j| self.samples.iter().any(|s| s.limits[j].any())).collect::<Vec<_>>();
        let both = (0..N).filter(|&j| self.samples.iter().any(|s| s.limits[j].negative() && s.limits[j].positive())).collect::<Vec<_>>();
        self.report.push(
            "limit switches at rest",
            pressed.is_empty() && both.is_empty(),
            std::format!(
                "over {} samples: pressed on joints {pressed:?}, both ends (a wiring fault) on {both:?}",
                self.samples.len()
            ),
        );
    }

    fn watchdog(&mut self) -> Step<()> {
        let t: [f64; N] = core::array::from_fn(|j| 0.5 * self.config.torque_fraction * self.calibration.torque_limit()[j]);
        let volts = self.calibration.torque_to_volts(&t);
        self.hold(volts, Duration::ZERO, "watchdog")?;
        self.daq.write(&RawCommand { volts }).map_err(during("watchdog"))?;
        sleep(self.config.stall);
        let tripped = match self.daq.read().and_then(|_| self.daq.write(&RawCommand { volts: [0.0; N] })) {
            Err(e @ DaqError::HardwareFault { .. }) => {
                let words = self.daq.fault_detail().map(|d| d.to_string()).unwrap_or_default();
                Ok(std::format!("after {:?} without a call: {e}{}{words}", self.config.stall, if words.is_empty() { "" } else { ": " }))
            }
            Err(e) => Err(std::format!("after {:?} without a call: {e}, not a watchdog fault", self.config.stall)),
            Ok(()) => Err(std::format!("after {:?} without a call the backend still accepted a command: no watchdog", self.config.stall)),
        };
        let (passed, detail) = match tripped {
            Ok(d) => (true, d),
            Err(d) => (false, d),
        };
        self.report.push("watchdog", passed, detail);
        Ok(())
    }
}

/// Board time from `a` to `b`.
fn elapsed<const N: usize>(a: &RawSample<N>, b: &RawSample<N>) -> Duration {
    Duration::from_micros(b.timestamp_us.saturating_sub(a.timestamp_us))
}

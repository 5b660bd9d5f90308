//! The rig emulator: the server side of the `udp` backend (`fjr rig-emulator --listen
//! ADDR`). It runs a [`SimulatedRig`] in real time on absolute deadlines and speaks the
//! frame [`protocol`](crate::protocol).
//!
//! Each cycle (1 ms by default): take every queued datagram (requests are answered at
//! once; the freshest valid command from the session's client is kept); check the
//! watchdog; step the rig one period under the held command; sample it; send the sensor
//! frame to the client. Socket I/O is non-blocking, so a cycle never waits on the
//! network. See `hw/PROTOCOL.md`, "Rig emulator", for the session rules:
//!
//! - `Configure` (from any address) starts a session with the sender: the rig is reset,
//!   the board clock restarts at 0, faults are cleared, the state is `inactive`, and
//!   sensor frames stream to that client every cycle. `Activate` is refused while a
//!   fault is latched. `Shutdown` ends the stream.
//! - **Watchdog.** While `active`, if no valid command has arrived for
//!   [`EmulatorConfig::timeout`], the output is zeroed, `WATCHDOG` is latched and the
//!   state drops to `inactive`.
//! - **Limit switches** are reported in every sensor frame. A switch closing zeroes
//!   the output, latches `LIMIT_SWITCH` and, if active, drops to `inactive`. While a
//!   switch is pressed, the output of its joint towards it is held at 0 V whatever the
//!   command (a directional limit, as a drive's limit inputs give), so the joint can
//!   only be driven off the switch.
//!
//! Latched faults clear with a new `Configure`; a `LIMIT_SWITCH` latch alone also
//! clears with `Activate` (so a controller can back a joint off its switch: bring-up
//! does), which any other latched fault refuses.

use core::sync::atomic::{AtomicBool, Ordering};
use std::io;
use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};
use std::time::{Duration, Instant};

use crate::daq::{LimitSwitches, RawCommand, RawSample};
use crate::lifecycle::{LifecycleState, Transition};
use crate::pacer::Pacer;
use crate::protocol::{decode, encode, Frame, Message, Reply, RigFaults, SensorFrame};
use crate::realtime::{make_realtime, RealtimeStatus};
use crate::rig::SimulatedRig;
use crate::sequence::{SequenceStats, SequenceTracker};
use crate::udp::MAX_DATAGRAM;

/// How the emulator runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EmulatorConfig {
    /// The rig's period (1 ms: 1 kHz).
    pub period: Duration,
    /// The watchdog: zero and latch after this long without a valid command while active.
    pub timeout: Duration,
    /// Ask for `SCHED_FIFO`, locked memory and a dedicated CPU (warnings if refused).
    pub realtime: bool,
    /// The CPU to pin to when `realtime`; `None`: the last one the thread may use.
    pub cpu: Option<usize>,
}

impl Default for EmulatorConfig {
    /// 1 kHz, 5 ms watchdog, no real-time setup.
    fn default() -> Self {
        Self {
            period: Duration::from_millis(1),
            timeout: Duration::from_millis(5),
            realtime: false,
            cpu: None,
        }
    }
}

/// What the emulator counted, returned when it stops.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct EmulatorReport {
    /// Cycles run.
    pub cycles: u64,
    /// Deadlines overslept and skipped.
    pub overruns: u64,
    /// The controller → rig stream of the last session (commands and requests):
    /// accepted, lost, duplicate, reordered; `corrupt` counts every undecodable datagram.
    pub commands: SequenceStats,
    /// Times the watchdog zeroed the output.
    pub watchdog_trips: u64,
    /// At the last watchdog trip: how long since the last valid command.
    pub watchdog_silence: Option<Duration>,
    /// Times a limit switch zeroed the output.
    pub limit_trips: u64,
    /// Sensor frames or replies the socket refused to send.
    pub send_errors: u64,
    /// Frames from an address that is not the session's client, ignored.
    pub foreign: u64,
    /// What real-time setup achieved, if asked for.
    pub realtime: Option<RealtimeStatus>,
}

/// The emulator's session with one client.
#[derive(Clone, Copy, Debug)]
struct Session<const N: usize> {
    client: SocketAddr,
    state: LifecycleState,
    faults: RigFaults,
    board_us: u64,
    started: bool,
    output: RawCommand<N>,
    ack_seq: u32,
    last_command_at: Instant,
    /// The switches in the last sample: a switch latches when it closes.
    pressed: [LimitSwitches; N],
}

/// A bound emulator, ready to [`run`](Emulator::run).
#[derive(Debug)]
pub struct Emulator<R, const N: usize> {
    socket: UdpSocket,
    rig: R,
    config: EmulatorConfig,
    session: Option<Session<N>>,
    tracker: SequenceTracker,
    tx_seq: u32,
    report: EmulatorReport,
    buf: [u8; MAX_DATAGRAM],
}

/// `output` with each joint's volts towards a pressed switch held at 0 (positive
/// volts drive a joint positive: the calibration's torque per volt is positive).
fn directional<const N: usize>(output: &RawCommand<N>, pressed: &[LimitSwitches; N]) -> RawCommand<N> {
    RawCommand {
        volts: core::array::from_fn(|j| {
            let v = output.volts[j];
            if (pressed[j].positive() && v > 0.0) || (pressed[j].negative() && v < 0.0) {
                0.0
            } else {
                v
            }
        }),
    }
}

/// Binds `addr` and serves `rig` until `stop` is set; see [`Emulator`].
pub fn run<R: SimulatedRig<N>, const N: usize>(
    addr: impl ToSocketAddrs,
    rig: R,
    config: EmulatorConfig,
    stop: &AtomicBool,
) -> io::Result<EmulatorReport> {
    Emulator::bind(addr, rig, config)?.run(stop)
}

impl<R: SimulatedRig<N>, const N: usize> Emulator<R, N> {
    /// Binds a non-blocking UDP socket at `addr` (port 0: any free port).
    pub fn bind(addr: impl ToSocketAddrs, rig: R, config: EmulatorConfig) -> io::Result<Self> {
        if config.period.is_zero() || config.timeout.is_zero() {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                "emulator period and watchdog timeout must be positive",
            ));
        }
        let socket = UdpSocket::bind(addr)?;
        socket.set_nonblocking(true)?;
        Ok(Self {
            socket,
            rig,
            config,
            session: None,
            tracker: SequenceTracker::new(),
            tx_seq: 0,
            report: EmulatorReport::default(),
            buf: [0; MAX_DATAGRAM],
        })
    }

    /// The address it listens on.
    pub fn local_addr(&self) -> io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    /// Serves until `stop` is set, then returns the counters.
    pub fn run(mut self, stop: &AtomicBool) -> io::Result<EmulatorReport> {
        if self.config.realtime {
            let status = make_realtime(self.config.cpu);
            for warning in status.warnings() {
                std::eprintln!("{warning}");
            }
            self.report.realtime = Some(status);
        }
        let mut pacer = Pacer::new(Instant::now(), self.config.period);
        while !stop.load(Ordering::Relaxed) {
            let tick = pacer.wait();
            self.report.overruns = self.report.overruns.saturating_add(tick.skipped);
            self.cycle(tick.woke)?;
            self.report.cycles += 1;
        }
        self.report.commands = self.tracker.stats();
        Ok(self.report)
    }

    fn cycle(&mut self, now: Instant) -> io::Result<()> {
        self.drain(now)?;
        let period_us = u64::try_from(self.config.period.as_micros()).unwrap_or(u64::MAX);
        let Some(mut s) = self.session.filter(|s| s.state != LifecycleState::Finalized) else {
            return Ok(());
        };
        let silence = now.saturating_duration_since(s.last_command_at);
        if s.state == LifecycleState::Active && silence > self.config.timeout {
            s.faults = s.faults.union(RigFaults::WATCHDOG);
            s.output = RawCommand::ZERO;
            s.state = LifecycleState::Inactive;
            self.report.watchdog_trips += 1;
            self.report.watchdog_silence = Some(silence);
        }
        if s.started {
            self.rig.step(&directional(&s.output, &s.pressed), self.config.period.as_secs_f64());
            s.board_us = s.board_us.saturating_add(period_us);
        }
        s.started = true;
        let sample = self.rig.sample();
        let closed = sample.limits.iter().zip(&s.pressed).any(|(now, before)| now.bits() & !before.bits() != 0);
        s.pressed = sample.limits;
        if closed {
            if !s.faults.contains(RigFaults::LIMIT_SWITCH) {
                self.report.limit_trips += 1;
            }
            s.faults = s.faults.union(RigFaults::LIMIT_SWITCH);
            s.output = RawCommand::ZERO;
            if s.state == LifecycleState::Active {
                s.state = LifecycleState::Inactive;
            }
        }
        self.session = Some(s);
        self.send_sensor(&s, &sample);
        Ok(())
    }

    /// Handles every queued datagram.
    fn drain(&mut self, now: Instant) -> io::Result<()> {
        loop {
            let (len, from) = match self.socket.recv_from(&mut self.buf) {
                Ok(got) => got,
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => return Ok(()),
                // An ICMP error for an earlier send (the client went away): keep serving.
                Err(e) if e.kind() == io::ErrorKind::ConnectionRefused => continue,
                Err(e) if e.kind() == io::ErrorKind::ConnectionReset => continue,
                Err(e) => return Err(e),
            };
            let frame = match self.buf.get(..len).map(decode::<N>) {
                Some(Ok(frame)) => frame,
                _ => {
                    self.tracker.record_corrupt();
                    continue;
                }
            };
            self.handle(frame, from, now);
        }
    }

    fn handle(&mut self, frame: Frame<N>, from: SocketAddr, now: Instant) {
        let ours = self.session.is_some_and(|s| s.client == from);
        match frame.message {
            Message::Request(Transition::Configure) if !ours => {
                self.tracker = SequenceTracker::new();
                self.tracker.classify(frame.seq);
                self.configure(from, now);
                self.reply(frame.seq, Transition::Configure, true);
            }
            _ if !ours => self.report.foreign += 1,
            Message::Request(t) => {
                let accepted = self.tracker.classify(frame.seq).is_fresh() && self.transition(t, from, now);
                self.reply(frame.seq, t, accepted);
            }
            Message::Command(c) => {
                if !self.tracker.classify(frame.seq).is_fresh() {
                    return;
                }
                if let Some(s) = self.session.as_mut() {
                    s.last_command_at = now;
                    s.ack_seq = frame.seq;
                    let live = s.state == LifecycleState::Active && c.enable;
                    s.output = if live {
                        RawCommand { volts: c.volts }
                    } else {
                        RawCommand::ZERO
                    };
                }
            }
            // Rig → controller messages never come from a controller.
            Message::Sensor(_) | Message::Reply(_) => self.tracker.record_corrupt(),
        }
    }

    fn configure(&mut self, client: SocketAddr, now: Instant) {
        self.rig.reset();
        self.session = Some(Session {
            client,
            state: LifecycleState::Inactive,
            faults: RigFaults::NONE,
            board_us: 0,
            started: false,
            output: RawCommand::ZERO,
            ack_seq: 0,
            last_command_at: now,
            pressed: [LimitSwitches::NONE; N],
        });
    }

    /// Performs `t` for the session's client; whether it was accepted.
    fn transition(&mut self, t: Transition, client: SocketAddr, now: Instant) -> bool {
        if t == Transition::Configure {
            self.configure(client, now);
            return true;
        }
        let Some(s) = self.session.as_mut() else {
            return false;
        };
        let Some(to) = s.state.after(t) else {
            return false;
        };
        if t == Transition::Activate {
            // A limit-switch latch alone clears here: the directional limit keeps the
            // joint from being driven further onto a switch still pressed.
            if s.faults.difference(RigFaults::LIMIT_SWITCH) != RigFaults::NONE {
                return false;
            }
            s.faults = RigFaults::NONE;
        }
        s.state = to;
        s.output = RawCommand::ZERO;
        s.last_command_at = now;
        true
    }

    fn reply(&mut self, request_seq: u32, transition: Transition, accepted: bool) {
        let Some(s) = self.session else { return };
        let message = Message::Reply(Reply {
            request_seq,
            transition,
            state: s.state,
            accepted,
        });
        self.send(s.client, s.board_us, message);
    }

    fn send_sensor(&mut self, s: &Session<N>, sample: &RawSample<N>) {
        let message = Message::Sensor(SensorFrame {
            ack_seq: s.ack_seq,
            link_counts: sample.link_counts,
            motor_counts: sample.motor_counts,
            limits: sample.limits,
            state: s.state,
            faults: s.faults,
        });
        self.send(s.client, s.board_us, message);
    }

    fn send(&mut self, to: SocketAddr, timestamp_us: u64, message: Message<N>) {
        let frame = Frame {
            seq: self.tx_seq,
            timestamp_us,
            message,
        };
        self.tx_seq = self.tx_seq.wrapping_add(1);
        let sent = encode(&frame, &mut self.buf)
            .ok()
            .and_then(|len| self.socket.send_to(&self.buf[..len], to).ok());
        if sent.is_none() {
            self.report.send_errors += 1;
        }
    }
}

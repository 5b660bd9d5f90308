//! The versioned binary frame protocol of the `udp` backend (rig ↔ controller).
//!
//! One frame per UDP datagram. Frames have a fixed size per message type and joint count
//! `N`, are little-endian, and end in a CRC-32 (CRC-32/ISO-HDLC, the zlib/Ethernet CRC)
//! over every byte before it. The same text is in `hw/PROTOCOL.md`.
//!
//! # Header (20 bytes, every frame)
//!
//! | offset | size | field                                                     |
//! |-------:|-----:|-----------------------------------------------------------|
//! | 0      | 2    | magic `"FJ"` (`0x46 0x4A`)                                |
//! | 2      | 1    | protocol version, [`VERSION`] = 1                         |
//! | 3      | 1    | message type: 1 sensor, 2 command, 3 request, 4 reply     |
//! | 4      | 1    | joint count `N`                                           |
//! | 5      | 3    | reserved, zero                                            |
//! | 8      | 4    | sequence number, `u32`, per sender, +1 per frame, wraps   |
//! | 12     | 8    | sender timestamp, µs, `u64` (sensor: board clock at latch) |
//!
//! # Sensor frame, type 1, rig → controller, `30 + 9N` bytes
//!
//! | offset   | size | field                                                         |
//! |---------:|-----:|---------------------------------------------------------------|
//! | 20       | 4    | `ack_seq`: sequence number of the last command frame applied  |
//! | 24       | 4N   | link encoder counts, `i32` per joint                          |
//! | 24 + 4N  | 4N   | motor encoder counts, `i32` per joint                         |
//! | 24 + 8N  | N    | limit switches per joint: bit 0 negative end, bit 1 positive  |
//! | 24 + 9N  | 1    | rig lifecycle state: 0 unconfigured, 1 inactive, 2 active, 3 finalized |
//! | 25 + 9N  | 1    | latched rig faults: bit 0 watchdog, bit 1 limit switch, bit 2 amplifier |
//! | 26 + 9N  | 4    | CRC-32                                                        |
//!
//! # Command frame, type 2, controller → rig, `28 + 4N` bytes
//!
//! | offset   | size | field                                                     |
//! |---------:|-----:|-----------------------------------------------------------|
//! | 20       | 1    | enable: 1 drive the outputs, 0 hold them at zero          |
//! | 21       | 3    | reserved, zero                                            |
//! | 24       | 4N   | output volts, `f32` per joint, finite                     |
//! | 24 + 4N  | 4    | CRC-32                                                    |
//!
//! # Request frame, type 3, controller → rig, 28 bytes
//!
//! | offset | size | field                                                         |
//! |-------:|-----:|---------------------------------------------------------------|
//! | 20     | 1    | transition: 0 configure, 1 activate, 2 deactivate, 3 shutdown |
//! | 21     | 3    | reserved, zero                                                |
//! | 24     | 4    | CRC-32                                                        |
//!
//! # Reply frame, type 4, rig → controller, 32 bytes
//!
//! | offset | size | field                                                  |
//! |-------:|-----:|--------------------------------------------------------|
//! | 20     | 4    | sequence number of the request answered                |
//! | 24     | 1    | transition requested (codes as in the request)         |
//! | 25     | 1    | rig lifecycle state after it (codes as in the sensor frame) |
//! | 26     | 1    | accepted: 1 performed, 0 refused                       |
//! | 27     | 1    | reserved, zero                                         |
//! | 28     | 4    | CRC-32                                                 |
//!
//! # Validation
//!
//! [`decode`] checks, in order: length at least 24, magic, version, type, joint count,
//! exact length for the type, CRC, then every field (reserved bytes zero, codes and bit
//! sets known, booleans 0 or 1, floats finite). A single flipped bit anywhere, any
//! truncation and any extension are rejected.

use core::fmt;

use crc::{Crc, CRC_32_ISO_HDLC};

use crate::daq::{DaqError, LimitSwitches, RawSample};
use crate::lifecycle::{LifecycleState, Transition};

/// The frame magic, `"FJ"`.
pub const MAGIC: [u8; 2] = *b"FJ";
/// The protocol version this codec speaks.
pub const VERSION: u8 = 1;
/// Header size in bytes.
pub const HEADER_LEN: usize = 20;
/// CRC trailer size in bytes.
pub const CRC_LEN: usize = 4;

const CRC32: Crc<u32> = Crc::<u32>::new(&CRC_32_ISO_HDLC);

/// The four message types.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MessageType {
    /// Rig → controller: one sample and the rig's status.
    Sensor = 1,
    /// Controller → rig: output volts.
    Command = 2,
    /// Controller → rig: a lifecycle transition request.
    Request = 3,
    /// Rig → controller: the outcome of a request.
    Reply = 4,
}

impl MessageType {
    const ALL: [Self; 4] = [Self::Sensor, Self::Command, Self::Request, Self::Reply];

    /// The type with wire code `code`.
    pub fn from_code(code: u8) -> Option<Self> {
        Self::ALL.into_iter().find(|t| *t as u8 == code)
    }

    /// The size in bytes of a frame of this type for `n` joints.
    pub const fn frame_len(self, n: usize) -> usize {
        HEADER_LEN
            + CRC_LEN
            + match self {
                Self::Sensor => 4 + 9 * n + 2,
                Self::Command => 4 + 4 * n,
                Self::Request => 4,
                Self::Reply => 8,
            }
    }
}

/// The largest frame for `n` joints: a buffer this long fits every message type.
pub const fn max_frame_len(n: usize) -> usize {
    let sensor = MessageType::Sensor.frame_len(n);
    let reply = MessageType::Reply.frame_len(n);
    if sensor > reply {
        sensor
    } else {
        reply
    }
}

bitflags::bitflags! {
    /// Latched rig-side faults carried in sensor frames, as a bit set: `bits()` as
    /// carried on the wire, `from_bits` refuses an unknown bit.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
    pub struct RigFaults: u8 {
        /// The rig's own watchdog expired (command frames stopped arriving).
        const WATCHDOG = 1 << 0;
        /// A limit switch cut the outputs.
        const LIMIT_SWITCH = 1 << 1;
        /// The amplifier reported a fault.
        const AMPLIFIER = 1 << 2;
    }
}

impl RigFaults {
    /// No fault.
    pub const NONE: Self = Self::empty();
}

impl fmt::Display for RigFaults {
    /// The faults by name, e.g. `watchdog, limit switch`; `none` if empty.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names = [
            (Self::WATCHDOG, "watchdog"),
            (Self::LIMIT_SWITCH, "limit switch"),
            (Self::AMPLIFIER, "amplifier"),
        ];
        let mut first = true;
        for (_, name) in names.iter().filter(|(flag, _)| self.contains(*flag)) {
            f.write_str(if first { "" } else { ", " })?;
            f.write_str(name)?;
            first = false;
        }
        if first {
            f.write_str("none")?;
        }
        Ok(())
    }
}

/// Payload of a sensor frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SensorFrame<const N: usize> {
    /// Sequence number of the last command frame the rig applied.
    pub ack_seq: u32,
    /// Link encoder counts.
    pub link_counts: [i32; N],
    /// Motor encoder counts.
    pub motor_counts: [i32; N],
    /// Limit switches.
    pub limits: [LimitSwitches; N],
    /// The rig's lifecycle state.
    pub state: LifecycleState,
    /// Latched rig-side faults.
    pub faults: RigFaults,
}

/// Payload of a command frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CommandFrame<const N: usize> {
    /// Drive the outputs (`true`) or hold them at zero (`false`).
    pub enable: bool,
    /// Output volts per joint; must be finite.
    pub volts: [f32; N],
}

/// Payload of a reply frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Reply {
    /// Sequence number of the request answered.
    pub request_seq: u32,
    /// The transition requested.
    pub transition: Transition,
    /// The rig's state after handling it.
    pub state: LifecycleState,
    /// Whether the transition was performed.
    pub accepted: bool,
}

/// A message body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Message<const N: usize> {
    /// Rig → controller sample.
    Sensor(SensorFrame<N>),
    /// Controller → rig command.
    Command(CommandFrame<N>),
    /// Controller → rig transition request.
    Request(Transition),
    /// Rig → controller transition outcome.
    Reply(Reply),
}

impl<const N: usize> Message<N> {
    /// This message's type.
    pub const fn message_type(&self) -> MessageType {
        match self {
            Self::Sensor(_) => MessageType::Sensor,
            Self::Command(_) => MessageType::Command,
            Self::Request(_) => MessageType::Request,
            Self::Reply(_) => MessageType::Reply,
        }
    }
}

/// One frame: header fields and a message.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame<const N: usize> {
    /// The sender's sequence number.
    pub seq: u32,
    /// The sender's clock, µs; for sensor frames the board time the sample was latched.
    pub timestamp_us: u64,
    /// The body.
    pub message: Message<N>,
}

impl<const N: usize> Frame<N> {
    /// The raw sample a sensor frame carries, or `None` for other types.
    pub const fn sample(&self) -> Option<RawSample<N>> {
        match &self.message {
            Message::Sensor(s) => Some(RawSample {
                link_counts: s.link_counts,
                motor_counts: s.motor_counts,
                limits: s.limits,
                timestamp_us: self.timestamp_us,
            }),
            _ => None,
        }
    }

    /// Size of this frame on the wire.
    pub const fn encoded_len(&self) -> usize {
        self.message.message_type().frame_len(N)
    }
}

/// Why a frame could not be encoded or decoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FrameError {
    /// Encoding: the output buffer is shorter than the frame.
    BufferTooSmall {
        /// Frame size.
        needed: usize,
        /// Buffer size.
        available: usize,
    },
    /// The datagram's length is not the frame size for its type (or shorter than a header).
    WrongLength {
        /// The length required.
        expected: usize,
        /// The length received.
        found: usize,
    },
    /// The first two bytes are not [`MAGIC`].
    BadMagic,
    /// A protocol version this codec does not speak.
    UnsupportedVersion(u8),
    /// An unknown message-type code.
    UnknownType(u8),
    /// The frame is for a rig with a different joint count.
    JointCount {
        /// This side's `N`.
        expected: usize,
        /// The frame's joint count.
        found: u8,
    },
    /// The CRC does not match the contents.
    BadCrc {
        /// CRC computed over the received bytes.
        computed: u32,
        /// CRC carried in the frame.
        received: u32,
    },
    /// A float is NaN or infinite.
    NonFinite {
        /// The joint.
        joint: usize,
    },
    /// A field holds a value outside its definition (reserved byte not zero, unknown code
    /// or bit, boolean not 0/1).
    InvalidField {
        /// Byte offset of the field.
        offset: usize,
    },
}

impl fmt::Display for FrameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::BufferTooSmall { needed, available } => {
                write!(
                    f,
                    "buffer of {available} bytes cannot hold a {needed}-byte frame"
                )
            }
            Self::WrongLength { expected, found } => {
                write!(f, "frame is {found} bytes, expected {expected}")
            }
            Self::BadMagic => f.write_str("bad magic bytes"),
            Self::UnsupportedVersion(v) => write!(
                f,
                "unsupported protocol version {v} (this side speaks {VERSION})"
            ),
            Self::UnknownType(t) => write!(f, "unknown message type {t}"),
            Self::JointCount { expected, found } => {
                write!(f, "frame is for {found} joints, this rig has {expected}")
            }
            Self::BadCrc { computed, received } => {
                write!(
                    f,
                    "CRC mismatch: computed {computed:#010x}, frame carries {received:#010x}"
                )
            }
            Self::NonFinite { joint } => write!(f, "joint {joint}: non-finite value"),
            Self::InvalidField { offset } => write!(f, "invalid field value at byte {offset}"),
        }
    }
}

impl core::error::Error for FrameError {}

impl From<FrameError> for DaqError {
    fn from(_: FrameError) -> Self {
        DaqError::CorruptFrame
    }
}

/// `N` as the header's joint-count byte; a compile error for rigs of more than 255 joints.
struct JointCount<const N: usize>;

impl<const N: usize> JointCount<N> {
    const BYTE: u8 = {
        assert!(
            N <= u8::MAX as usize,
            "the protocol carries at most 255 joints"
        );
        N as u8
    };
}

/// Encodes `frame` into the start of `out`; returns the number of bytes written.
/// Refuses non-finite volts and a buffer shorter than [`Frame::encoded_len`].
pub fn encode<const N: usize>(frame: &Frame<N>, out: &mut [u8]) -> Result<usize, FrameError> {
    let len = frame.encoded_len();
    let available = out.len();
    let buf = out.get_mut(..len).ok_or(FrameError::BufferTooSmall {
        needed: len,
        available,
    })?;
    if let Message::Command(c) = &frame.message {
        if let Some(joint) = c.volts.iter().position(|v| !v.is_finite()) {
            return Err(FrameError::NonFinite { joint });
        }
    }
    let (body, crc) = buf
        .split_last_chunk_mut::<CRC_LEN>()
        .ok_or(FrameError::BufferTooSmall {
            needed: len,
            available,
        })?;
    let mut w = Writer { buf: body, pos: 0 };
    w.put(&MAGIC);
    w.put(&[
        VERSION,
        frame.message.message_type() as u8,
        JointCount::<N>::BYTE,
        0,
        0,
        0,
    ]);
    w.put(&frame.seq.to_le_bytes());
    w.put(&frame.timestamp_us.to_le_bytes());
    match &frame.message {
        Message::Sensor(s) => {
            w.put(&s.ack_seq.to_le_bytes());
            s.link_counts.iter().for_each(|c| w.put(&c.to_le_bytes()));
            s.motor_counts.iter().for_each(|c| w.put(&c.to_le_bytes()));
            s.limits.iter().for_each(|l| w.put(&[l.bits()]));
            w.put(&[state_code(s.state), s.faults.bits()]);
        }
        Message::Command(c) => {
            w.put(&[u8::from(c.enable), 0, 0, 0]);
            c.volts.iter().for_each(|v| w.put(&v.to_le_bytes()));
        }
        Message::Request(t) => w.put(&[transition_code(*t), 0, 0, 0]),
        Message::Reply(r) => {
            w.put(&r.request_seq.to_le_bytes());
            w.put(&[
                transition_code(r.transition),
                state_code(r.state),
                u8::from(r.accepted),
                0,
            ]);
        }
    }
    *crc = CRC32.checksum(w.buf).to_le_bytes();
    Ok(len)
}

/// Decodes one frame for an `N`-joint rig, validating everything (see the module docs).
pub fn decode<const N: usize>(bytes: &[u8]) -> Result<Frame<N>, FrameError> {
    let found = bytes.len();
    if found < HEADER_LEN + CRC_LEN {
        return Err(FrameError::WrongLength {
            expected: HEADER_LEN + CRC_LEN,
            found,
        });
    }
    let mut r = Reader { buf: bytes, pos: 0 };
    if r.take::<2>() != MAGIC {
        return Err(FrameError::BadMagic);
    }
    let [version, code, joints] = r.take::<3>();
    if version != VERSION {
        return Err(FrameError::UnsupportedVersion(version));
    }
    let kind = MessageType::from_code(code).ok_or(FrameError::UnknownType(code))?;
    if usize::from(joints) != N {
        return Err(FrameError::JointCount {
            expected: N,
            found: joints,
        });
    }
    let expected = kind.frame_len(N);
    let (body, crc) = bytes
        .split_last_chunk::<CRC_LEN>()
        .filter(|_| found == expected)
        .ok_or(FrameError::WrongLength { expected, found })?;
    let (computed, received) = (CRC32.checksum(body), u32::from_le_bytes(*crc));
    if computed != received {
        return Err(FrameError::BadCrc { computed, received });
    }
    r.reserved::<3>()?;
    let seq = u32::from_le_bytes(r.take());
    let timestamp_us = u64::from_le_bytes(r.take());
    let message = match kind {
        MessageType::Sensor => {
            let ack_seq = u32::from_le_bytes(r.take());
            let link_counts = [(); N].map(|()| i32::from_le_bytes(r.take()));
            let motor_counts = [(); N].map(|()| i32::from_le_bytes(r.take()));
            let mut limits = [LimitSwitches::NONE; N];
            for l in &mut limits {
                *l = r.field(LimitSwitches::from_bits)?;
            }
            let state = r.field(state_from_code)?;
            let faults = r.field(RigFaults::from_bits)?;
            Message::Sensor(SensorFrame {
                ack_seq,
                link_counts,
                motor_counts,
                limits,
                state,
                faults,
            })
        }
        MessageType::Command => {
            let enable = r.field(bool_from_code)?;
            r.reserved::<3>()?;
            let volts = [(); N].map(|()| f32::from_le_bytes(r.take()));
            if let Some(joint) = volts.iter().position(|v| !v.is_finite()) {
                return Err(FrameError::NonFinite { joint });
            }
            Message::Command(CommandFrame { enable, volts })
        }
        MessageType::Request => {
            let transition = r.field(transition_from_code)?;
            r.reserved::<3>()?;
            Message::Request(transition)
        }
        MessageType::Reply => {
            let request_seq = u32::from_le_bytes(r.take());
            let transition = r.field(transition_from_code)?;
            let state = r.field(state_from_code)?;
            let accepted = r.field(bool_from_code)?;
            r.reserved::<1>()?;
            Message::Reply(Reply {
                request_seq,
                transition,
                state,
                accepted,
            })
        }
    };
    Ok(Frame {
        seq,
        timestamp_us,
        message,
    })
}

/// The wire code of `value`: its index in `all`, the type's `ALL` list in code order.
fn code_of<T: PartialEq>(all: &[T], value: &T) -> u8 {
    all.iter().position(|v| v == value).map_or(0, |i| i as u8)
}

/// The value with wire code `code` in `all`, if any.
fn from_code<T: Copy>(all: &[T], code: u8) -> Option<T> {
    all.get(usize::from(code)).copied()
}

fn state_code(state: LifecycleState) -> u8 {
    code_of(&LifecycleState::ALL, &state)
}

fn state_from_code(code: u8) -> Option<LifecycleState> {
    from_code(&LifecycleState::ALL, code)
}

fn transition_code(transition: Transition) -> u8 {
    code_of(&Transition::ALL, &transition)
}

fn transition_from_code(code: u8) -> Option<Transition> {
    from_code(&Transition::ALL, code)
}

fn bool_from_code(code: u8) -> Option<bool> {
    match code {
        0 => Some(false),
        1 => Some(true),
        _ => None,
    }
}

/// Sequential little-endian writer; lengths are fixed by the frame layout, so it never
/// runs out of room (and would drop bytes rather than panic if it did).
struct Writer<'a> {
    buf: &'a mut [u8],
    pos: usize,
}

impl Writer<'_> {
    fn put(&mut self, bytes: &[u8]) {
        self.buf
            .iter_mut()
            .skip(self.pos)
            .zip(bytes)
            .for_each(|(d, s)| *d = *s);
        self.pos += bytes.len();
    }
}

/// Sequential reader over a frame whose length has been checked; reading past the end
/// yields zeros rather than panicking.
struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl Reader<'_> {
    fn take<const K: usize>(&mut self) -> [u8; K] {
        let mut out = [0; K];
        out.iter_mut()
            .zip(self.buf.iter().skip(self.pos))
            .for_each(|(d, s)| *d = *s);
        self.pos += K;
        out
    }

    /// One byte parsed by `parse`, or `InvalidField` at its offset.
    fn field<T>(&mut self, parse: impl FnOnce(u8) -> Option<T>) -> Result<T, FrameError> {
        let offset = self.pos;
        let [byte] = self.take::<1>();
        parse(byte).ok_or(FrameError::InvalidField { offset })
    }

    /// `K` reserved bytes, which must be zero.
    fn reserved<const K: usize>(&mut self) -> Result<(), FrameError> {
        let offset = self.pos;
        match self.take::<K>().iter().position(|b| *b != 0) {
            Some(i) => Err(FrameError::InvalidField { offset: offset + i }),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests;

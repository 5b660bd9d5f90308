//! The loop's sample log: one record per cycle, handed off without blocking and written
//! as CSV by a thread of its own.
//!
//! The control thread only does a `try_send` into a bounded channel whose buffer is
//! allocated up front; if the writer falls behind and the buffer is full, the record
//! is dropped and *counted*, and the count is reported by [`CsvLog::finish`] (never
//! silently). The writer flushes when the log is finished.
//!
//! CSV columns, one row per cycle: `t` (s, board time since the loop's first sample),
//! `q_l_0…` (link angles, rad), `q_m_0…` (motor angles at the link side, rad),
//! `tau_0…` (the controller's torque, N·m, before the safety layer clips it), `flags`
//! (bits of [`LogFlags`]). Floats are printed in Rust's shortest round-trip form.

use std::fmt;
use std::fs::File;
use std::format;
use std::io::{self, Write};
use std::string::ToString;
use std::path::Path;
use std::sync::mpsc::{sync_channel, Receiver, SyncSender, TrySendError};
use std::thread::{self, JoinHandle};
use std::vec::Vec;

bitflags::bitflags! {
    /// Per-cycle flags, as a bit set (the CSV's `flags` column holds its bits).
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
    pub struct LogFlags: u8 {
        /// The cycle started after its deadline had been missed.
        const DEADLINE_MISSED = 1 << 0;
        /// The safety layer clipped the torque at its limit.
        const CLIPPED = 1 << 1;
        /// The safety layer is tripped: zero was commanded.
        const TRIPPED = 1 << 2;
    }
}

/// One cycle of the loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogRecord<const N: usize> {
    /// Board time since the loop's first sample, s.
    pub t: f64,
    /// Link angles, rad.
    pub link_angle: [f64; N],
    /// Motor angles at the link side, rad.
    pub motor_angle: [f64; N],
    /// The controller's torque, N·m (before clipping).
    pub torque: [f64; N],
    /// What happened in the cycle.
    pub flags: LogFlags,
}

/// Where the loop sends each cycle's record. Called on the control thread: `log` must
/// neither block nor allocate in steady state.
pub trait LogSink<const N: usize> {
    /// Takes one record (or counts it as dropped).
    fn log(&mut self, record: &LogRecord<N>);

    /// Records dropped so far.
    fn dropped(&self) -> u64 {
        0
    }
}

/// In-memory capture, for tests and tools. Allocates only when the vector grows beyond
/// its capacity, so reserve the run's length up front.
impl<const N: usize> LogSink<N> for Vec<LogRecord<N>> {
    fn log(&mut self, record: &LogRecord<N>) {
        self.push(*record);
    }
}

/// What a finished log holds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LogSummary {
    /// Records written to the file.
    pub written: u64,
    /// Records dropped because the writer had fallen behind (or had failed).
    pub dropped: u64,
}

impl fmt::Display for LogSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} samples logged", self.written)?;
        if self.dropped > 0 {
            write!(f, ", {} DROPPED (the log writer fell behind)", self.dropped)?;
        }
        Ok(())
    }
}

/// A CSV log written by a background thread.
#[derive(Debug)]
pub struct CsvLog<const N: usize> {
    tx: SyncSender<LogRecord<N>>,
    writer: JoinHandle<io::Result<u64>>,
    dropped: u64,
}

impl<const N: usize> CsvLog<N> {
    /// Records buffered between the control thread and the writer by default (4 s at 1 kHz).
    pub const DEFAULT_CAPACITY: usize = 4096;

    /// Creates (truncates) `path` and starts the writer.
    pub fn create(path: &Path) -> io::Result<Self> {
        Self::new(File::create(path)?, Self::DEFAULT_CAPACITY)
    }

    /// Writes the header to `out` and starts the writer thread, with room for
    /// `capacity` records in flight (at least 1).
    pub fn new(out: impl Write + Send + 'static, capacity: usize) -> io::Result<Self> {
        let out = csv_with_header::<N, _>(out)?;
        let (tx, rx) = sync_channel(capacity.max(1));
        let writer = thread::Builder::new()
            .name("fjr-log".into())
            .spawn(move || write_all(out, rx))?;
        Ok(Self {
            tx,
            writer,
            dropped: 0,
        })
    }

    /// Closes the channel, lets the writer drain it and flush, and reports the counts.
    /// If writing failed, the error says so and how many records were dropped.
    pub fn finish(self) -> io::Result<LogSummary> {
        let Self {
            tx,
            writer,
            dropped,
        } = self;
        drop(tx);
        match writer.join() {
            Ok(Ok(written)) => Ok(LogSummary { written, dropped }),
            Ok(Err(e)) => Err(io::Error::new(
                e.kind(),
                std::format!("log writer failed ({e}); {dropped} records dropped"),
            )),
            Err(_) => Err(io::Error::other("log writer thread panicked")),
        }
    }
}

impl<const N: usize> LogSink<N> for CsvLog<N> {
    fn log(&mut self, record: &LogRecord<N>) {
        match self.tx.try_send(*record) {
            Ok(()) => {}
            Err(TrySendError::Full(_) | TrySendError::Disconnected(_)) => {
                self.dropped = self.dropped.saturating_add(1);
            }
        }
    }

    fn dropped(&self) -> u64 {
        self.dropped
    }
}

/// The log's CSV writer on `out`, its header written: `t`, then `q_l_j`, `q_m_j`,
/// `tau_j` for each joint j, then `flags`.
fn csv_with_header<const N: usize, W: Write>(out: W) -> io::Result<csv::Writer<W>> {
    let mut csv = csv::WriterBuilder::new().buffer_capacity(1 << 16).from_writer(out);
    let columns = ["q_l", "q_m", "tau"].into_iter().flat_map(|name| (0..N).map(move |j| format!("{name}_{j}")));
    csv.write_record(core::iter::once("t".to_string()).chain(columns).chain(core::iter::once("flags".to_string())))?;
    Ok(csv)
}

/// Writes every record received until the channel closes, then flushes; returns how
/// many were written.
fn write_all<const N: usize, W: Write>(mut out: csv::Writer<W>, rx: Receiver<LogRecord<N>>) -> io::Result<u64> {
    let mut written = 0u64;
    for r in rx {
        let values = r.link_angle.iter().chain(&r.motor_angle).chain(&r.torque).map(f64::to_string);
        out.write_record(core::iter::once(r.t.to_string()).chain(values).chain(core::iter::once(r.flags.bits().to_string())))?;
        written += 1;
    }
    out.flush()?;
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::string::{String, ToString};
    use std::sync::{Arc, Mutex};

    /// A `Write` into a shared buffer, to read back what the writer thread wrote.
    #[derive(Clone, Default)]
    struct Shared(Arc<Mutex<Vec<u8>>>);

    impl Write for Shared {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            self.0.lock().map_err(|_| io::Error::other("poisoned"))?.extend_from_slice(buf);
            Ok(buf.len())
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn writes_header_and_rows_and_counts() {
        let out = Shared::default();
        let mut log = CsvLog::<2>::new(out.clone(), 16).unwrap();
        for k in 0..3 {
            log.log(&LogRecord {
                t: f64::from(k) * 1e-3,
                link_angle: [0.5, -0.25],
                motor_angle: [1.0, 2.0],
                torque: [0.1, 0.0],
                flags: LogFlags::CLIPPED,
            });
        }
        let summary = log.finish().unwrap();
        assert_eq!(summary, LogSummary { written: 3, dropped: 0 });
        let text = String::from_utf8(out.0.lock().unwrap().clone()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "t,q_l_0,q_l_1,q_m_0,q_m_1,tau_0,tau_1,flags");
        assert_eq!(lines[2], "0.001,0.5,-0.25,1,2,0.1,0,2");
        assert_eq!(lines.len(), 4);
    }

    /// A writer that blocks until released, so the channel fills.
    struct Gate(Arc<Mutex<()>>);

    impl Write for Gate {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            drop(self.0.lock());
            Ok(buf.len())
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn a_full_channel_drops_and_counts_never_blocks() {
        let gate = Arc::new(Mutex::new(()));
        let held = gate.lock().unwrap();
        // The writer blocks at its first write to `Gate` (once its 64 KiB buffer is
        // full), so the two-record channel fills and the rest must be dropped.
        let mut log = CsvLog::<1>::new(Gate(gate.clone()), 2).unwrap();
        let r = LogRecord {
            t: 0.0,
            link_angle: [0.0],
            motor_angle: [0.0],
            torque: [0.0],
            flags: LogFlags::empty(),
        };
        for _ in 0..20_000 {
            log.log(&r);
        }
        assert!(log.dropped() > 0);
        drop(held);
        let summary = log.finish().unwrap();
        assert_eq!(summary.written + summary.dropped, 20_000);
        assert!(summary.to_string().contains("DROPPED"));
    }
}

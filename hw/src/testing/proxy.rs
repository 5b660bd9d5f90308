//! `FaultProxy`: a UDP forwarder between one client and one server that drops, delays,
//! duplicates, reorders and corrupts datagrams on a seeded schedule — a **test
//! fixture** for the `udp` backend and the emulator.
//!
//! Each direction has its own [`FaultSchedule`] and thread. Per datagram, one draw of a
//! seeded generator picks at most one fault: drop it; send it twice; hold it back until
//! after the next one (reorder); hold it for `delay_by` (delay); flip one random bit
//! (corrupt); or forward it untouched.

use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::{self, JoinHandle};
use std::time::{Duration, Instant};
use std::boxed::Box;
use std::vec::Vec;
use std::{io, vec};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Fault probabilities for one direction (each in `[0, 1]`, summing to at most 1).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FaultSchedule {
    /// Seed of the fault generator.
    pub seed: u64,
    /// Probability of dropping a datagram.
    pub drop: f64,
    /// Probability of sending it twice.
    pub duplicate: f64,
    /// Probability of sending it after the next one.
    pub reorder: f64,
    /// Probability of holding it for `delay_by`.
    pub delay: f64,
    /// How long a delayed datagram is held.
    pub delay_by: Duration,
    /// Probability of flipping one bit.
    pub corrupt: f64,
}

/// What one direction did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FaultCounts {
    /// Datagrams received from the sender.
    pub received: u64,
    /// Dropped.
    pub dropped: u64,
    /// Sent twice.
    pub duplicated: u64,
    /// Sent after their successor.
    pub reordered: u64,
    /// Held for the delay.
    pub delayed: u64,
    /// Sent with one bit flipped.
    pub corrupted: u64,
}

/// Both directions' counts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ProxyCounts {
    /// Client → server.
    pub to_server: FaultCounts,
    /// Server → client.
    pub to_client: FaultCounts,
}

/// A running proxy; [`finish`](FaultProxy::finish) stops it.
#[derive(Debug)]
pub struct FaultProxy {
    addr: SocketAddr,
    stop: Arc<AtomicBool>,
    cut: Arc<AtomicBool>,
    to_server: JoinHandle<FaultCounts>,
    to_client: JoinHandle<FaultCounts>,
}

impl FaultProxy {
    /// Listens on a free loopback port and forwards to `server`.
    pub fn start(server: SocketAddr, to_server: FaultSchedule, to_client: FaultSchedule) -> io::Result<Self> {
        let front = UdpSocket::bind("127.0.0.1:0")?;
        let back = UdpSocket::bind("127.0.0.1:0")?;
        back.connect(server)?;
        for s in [&front, &back] {
            s.set_read_timeout(Some(Duration::from_millis(1)))?;
        }
        let addr = front.local_addr()?;
        let client: Arc<Mutex<Option<SocketAddr>>> = Arc::default();
        let stop = Arc::new(AtomicBool::new(false));
        let cut = Arc::new(AtomicBool::new(false));
        let (front2, back2) = (front.try_clone()?, back.try_clone()?);
        let (client2, stop2) = (client.clone(), stop.clone());
        let upstream = Direction {
            schedule: to_server,
            cut: cut.clone(),
            recv: Box::new(move |buf: &mut [u8]| {
                let (len, from) = front.recv_from(buf)?;
                if let Ok(mut c) = client.lock() {
                    *c = Some(from);
                }
                Ok(len)
            }),
            send: Box::new(move |data: &[u8]| back.send(data).map(drop)),
        };
        let downstream = Direction {
            schedule: to_client,
            cut: cut.clone(),
            recv: Box::new(move |buf: &mut [u8]| back2.recv(buf)),
            send: Box::new(move |data: &[u8]| {
                let to = client2.lock().ok().and_then(|c| *c);
                match to {
                    Some(to) => front2.send_to(data, to).map(drop),
                    None => Ok(()),
                }
            }),
        };
        let stop1 = stop.clone();
        Ok(Self {
            addr,
            stop,
            cut,
            to_server: thread::spawn(move || upstream.run(&stop1)),
            to_client: thread::spawn(move || downstream.run(&stop2)),
        })
    }

    /// The address clients should send to.
    pub const fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// Pulls the cable: from now on every datagram in both directions is dropped (and
    /// counted), while the sockets stay open, so neither side gets an error from the
    /// network — only silence.
    pub fn cut(&self) {
        self.cut.store(true, Ordering::Relaxed);
    }

    /// Stops forwarding and returns what each direction did.
    pub fn finish(self) -> ProxyCounts {
        self.stop.store(true, Ordering::Relaxed);
        ProxyCounts {
            to_server: self.to_server.join().unwrap_or_default(),
            to_client: self.to_client.join().unwrap_or_default(),
        }
    }
}

type Recv = Box<dyn FnMut(&mut [u8]) -> io::Result<usize> + Send>;
type Sender = Box<dyn FnMut(&[u8]) -> io::Result<()> + Send>;

/// One direction: where datagrams come from, where they go, and how they are mangled.
struct Direction {
    schedule: FaultSchedule,
    cut: Arc<AtomicBool>,
    recv: Recv,
    send: Sender,
}

impl Direction {
    fn run(mut self, stop: &AtomicBool) -> FaultCounts {
        let mut rng = ChaCha8Rng::seed_from_u64(self.schedule.seed);
        let mut counts = FaultCounts::default();
        let mut delayed: Vec<(Instant, Vec<u8>)> = Vec::new();
        let mut held: Option<Vec<u8>> = None;
        let mut buf = vec![0u8; 65536];
        let s = self.schedule;
        while !stop.load(Ordering::Relaxed) {
            let now = Instant::now();
            delayed.retain(|(at, data)| {
                let due = *at <= now;
                if due {
                    let _ = (self.send)(data);
                }
                !due
            });
            let Ok(len) = (self.recv)(&mut buf) else { continue };
            let mut data = buf[..len].to_vec();
            counts.received += 1;
            let r: f64 = rng.random();
            let mut edge = 0.0;
            let mut pick = |p: f64| {
                edge += p;
                r < edge
            };
            if pick(s.drop) || self.cut.load(Ordering::Relaxed) {
                counts.dropped += 1;
                continue;
            }
            if pick(s.duplicate) {
                counts.duplicated += 1;
                let _ = (self.send)(&data);
            } else if pick(s.reorder) && held.is_none() {
                counts.reordered += 1;
                held = Some(data);
                continue;
            } else if pick(s.delay) {
                counts.delayed += 1;
                delayed.push((now + s.delay_by, data));
                continue;
            } else if pick(s.corrupt) && !data.is_empty() {
                counts.corrupted += 1;
                let bit = rng.random_range(0..data.len() * 8);
                data[bit / 8] ^= 1 << (bit % 8);
            }
            let _ = (self.send)(&data);
            if let Some(late) = held.take() {
                let _ = (self.send)(&late);
            }
        }
        counts
    }
}


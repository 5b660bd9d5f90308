//! Loop timing: the control loop against the rig emulator on loopback (or, with
//! `--hil LIBRARY`, the `quanser` backend against a HIL library, e.g. the simulated
//! one) for a given duration, printing latency, jitter and deadline misses. Not a
//! test: timings are measured and reported, never asserted.
//!
//! ```sh
//! cargo run --release -p fjr-hw --example jitter -- 60          # plain scheduling
//! cargo run --release -p fjr-hw --example jitter -- 60 --rt     # SCHED_FIFO, mlockall, pinned
//! cargo build --release -p fjr-sim-hil && cargo run --release -p fjr-hw --features quanser \
//!     --example jitter -- 60 --rt --hil target/release/libfjr_sim_hil.so
//! ```
//! With `--rt` the loop is pinned to the last CPU and the emulator to the first;
//! `--watchdog-ms MS` sets the board's watchdog with `--hil` (default 10 ms).

use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::thread;
use std::time::Duration;

use fjr_hw::control_loop::{run_loop, CycleController, LoopConfig};
use fjr_hw::emulator::{Emulator, EmulatorConfig};
use fjr_hw::log::CsvLog;
use fjr_hw::testing::{TwoMassParams, TwoMassRig};
use fjr_hw::udp::{UdpConfig, UdpDaq};
use fjr_hw::{Daq, RigCalibration, SafetyConfig};

/// Holds both joints near zero.
struct Hold;

impl CycleController<2> for Hold {
    fn step(&mut self, _t: f64, link: &[f64; 2], _motor: &[f64; 2]) -> [f64; 2] {
        [-2.0 * link[0], -2.0 * link[1]]
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let seconds: u64 = args.first().map_or(Ok(10), |s| s.parse())?;
    let realtime = args.iter().any(|a| a == "--rt");
    let cal = RigCalibration::quanser_2dof()?;
    let config = LoopConfig {
        duration: Some(Duration::from_secs(seconds)),
        realtime,
        ..LoopConfig::default()
    };
    if let Some(i) = args.iter().position(|a| a == "--hil") {
        let library = args.get(i + 1).ok_or("--hil needs the library's path")?;
        let watchdog_ms = match args.iter().position(|a| a == "--watchdog-ms") {
            Some(j) => args.get(j + 1).ok_or("--watchdog-ms needs a number")?.parse()?,
            None => 10,
        };
        return hil(library, Duration::from_millis(watchdog_ms), &cal, &config, seconds);
    }
    let rig = TwoMassRig::new(cal, TwoMassParams::default());
    let emulator_config = EmulatorConfig {
        realtime,
        cpu: Some(0),
        ..EmulatorConfig::default()
    };
    let emulator = Emulator::bind("127.0.0.1:0", rig, emulator_config)?;
    let addr = emulator.local_addr()?;
    let stop = Arc::new(AtomicBool::new(false));
    let emulator_stop = stop.clone();
    let server = thread::spawn(move || emulator.run(&emulator_stop));

    let mut daq = UdpDaq::<2>::new(addr, UdpConfig::default());
    let mut log = CsvLog::<2>::new(std::io::sink(), CsvLog::<2>::DEFAULT_CAPACITY)?;
    let result = run_loop(
        &mut daq,
        &mut Hold,
        &cal,
        SafetyConfig::for_rig(&cal),
        &config,
        &mut log,
        &AtomicBool::new(false),
    );
    let _ = daq.shutdown();
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let emulator_report = server.join().map_err(|_| "emulator panicked")??;
    let summary = log.finish()?;
    println!("{seconds} s over loopback UDP, real-time {}", if config.realtime { "requested" } else { "off" });
    match &result {
        Ok(report) => print!("{report}"),
        Err(e) => print!("FAILED: {e}\n{}", e.report),
    }
    println!("link: {:?}, stale acks {}", daq.stats(), daq.stale_acks());
    println!(
        "emulator: {} cycles, {} overruns, watchdog trips {}",
        emulator_report.cycles, emulator_report.overruns, emulator_report.watchdog_trips
    );
    println!("log: {summary}");
    Ok(())
}

/// The `quanser` backend on board `q8_usb/0` of the HIL library at `library`.
#[cfg(feature = "quanser")]
fn hil(library: &str, watchdog: Duration, cal: &RigCalibration<2>, config: &LoopConfig, seconds: u64) -> Result<(), Box<dyn std::error::Error>> {
    use fjr_hw::quanser::{QuanserConfig, QuanserDaq};
    let mut daq = QuanserDaq::new(QuanserConfig {
        library: Some(library.into()),
        watchdog_timeout: watchdog,
        ..QuanserConfig::new("q8_usb", "0")
    });
    let mut log = CsvLog::<2>::new(std::io::sink(), CsvLog::<2>::DEFAULT_CAPACITY)?;
    let result = run_loop(&mut daq, &mut Hold, cal, SafetyConfig::for_rig(cal), config, &mut log, &AtomicBool::new(false));
    let detail = daq.fault_detail().map(|d| d.to_string());
    let _ = daq.shutdown();
    let summary = log.finish()?;
    println!(
        "{seconds} s on the HIL library {library}, watchdog {watchdog:?}, real-time {}",
        if config.realtime { "requested" } else { "off" }
    );
    match &result {
        Ok(report) => print!("{report}"),
        Err(e) => print!("FAILED: {e}: {}\n{}", detail.unwrap_or_default(), e.report),
    }
    println!("log: {summary}");
    Ok(())
}

/// Without the `quanser` feature there is no HIL backend to time.
#[cfg(not(feature = "quanser"))]
fn hil(_: &str, _: Duration, _: &RigCalibration<2>, _: &LoopConfig, _: u64) -> Result<(), Box<dyn std::error::Error>> {
    Err("--hil needs the quanser feature: cargo run -p fjr-hw --features quanser --example jitter -- …".into())
}

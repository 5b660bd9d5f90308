//! The `quanser` backend: without Quanser's library (a clear error naming the files
//! looked for), and against the simulated HIL library (`sim`).
#![cfg(feature = "quanser")]

mod sim;
#[allow(dead_code)] // the emulator helpers are for the runner's UDP tests
#[path = "../runner/support.rs"]
mod support;

use std::path::PathBuf;

use fjr_hw::quanser::{QuanserConfig, QuanserDaq, QuanserError, CODE_LIBRARY_MISSING, DEFAULT_LIBRARY, LIBRARY_ENV};
use fjr_hw::{Daq, DaqError, LifecycleState};

#[test]
fn missing_library_is_a_clear_error_naming_the_file() {
    let mut config = QuanserConfig::<2>::new("q8_usb", "0");
    config.library = Some(PathBuf::from("/nonexistent/fjr/libhil.so"));
    let mut daq = QuanserDaq::new(config);
    assert_eq!(daq.configure(), Err(DaqError::HardwareFault { code: CODE_LIBRARY_MISSING }));
    assert_eq!(daq.state(), LifecycleState::Unconfigured);
    let error = daq.last_error().unwrap();
    assert!(matches!(error, QuanserError::LibraryMissing { .. }));
    let message = error.to_string();
    assert!(message.contains("/nonexistent/fjr/libhil.so"), "{message}");
    assert!(message.contains(LIBRARY_ENV), "{message}");
    assert!(matches!(daq.read(), Err(DaqError::NotConfigured { .. })));
    daq.shutdown().unwrap();
}

#[test]
fn default_library_name_is_looked_for_when_not_overridden() {
    if std::env::var_os(LIBRARY_ENV).is_some() {
        return; // a developer with the SDK pointed at it; nothing to assert here
    }
    let mut daq = QuanserDaq::<2>::new(QuanserConfig::new("q8_usb", "0"));
    match daq.configure() {
        Err(DaqError::HardwareFault { code: CODE_LIBRARY_MISSING }) => {
            let message = daq.last_error().unwrap().to_string();
            assert!(message.contains(DEFAULT_LIBRARY), "{message}");
            #[cfg(target_os = "linux")]
            assert!(message.contains("/opt/quanser/hil_sdk/lib/libhil.so"), "the install directories too: {message}");
        }
        // Quanser's SDK is installed: the library loaded, and there is no board here.
        other => assert!(other.is_err()),
    }
}

#[test]
fn too_many_joints_for_one_reader_task() {
    let mut config = QuanserConfig::<5>::new("q8_usb", "0");
    config.library = Some(PathBuf::from("/nonexistent"));
    let mut daq = QuanserDaq::new(config);
    assert!(daq.configure().is_err());
    assert!(matches!(daq.last_error(), Some(QuanserError::BadConfig(_))));
    assert!(daq.paces_loop());
}

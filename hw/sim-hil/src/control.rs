//! A safe handle on a loaded simulated HIL library's control functions
//! (`fjr_sim_hil_*`), for tests: the library a test loads through the `quanser`
//! backend is the same one (the same file, so the same loaded copy and the same
//! boards) this handle talks to.
#![allow(unsafe_code)]

use std::ffi::{c_char, CString};
use std::path::{Path, PathBuf};

use libloading::Library;

use crate::SimStatus;

type StatusFn = unsafe extern "C" fn(*const c_char, *const c_char, *mut SimStatus) -> i32;
type BoardFn = unsafe extern "C" fn(*const c_char, *const c_char) -> i32;
type StrictFn = unsafe extern "C" fn(*const c_char, *const c_char, i32) -> i32;
type CutFn = unsafe extern "C" fn(*const c_char, *const c_char, u32, i32) -> i32;

/// The file name of this library's `cdylib` on this OS (`libfjr_sim_hil.so`, …).
pub fn file_name() -> String {
    library_file("fjr_sim_hil")
}

/// The file name of library `name`'s `cdylib` on this OS (`lib<name>.so`, …).
pub fn library_file(name: &str) -> String {
    format!("{}{name}{}", std::env::consts::DLL_PREFIX, std::env::consts::DLL_SUFFIX)
}

/// The `cdylib` Cargo built next to the running executable: a test binary lives in
/// `target/<profile>/deps/`, where Cargo also puts the `cdylib` of a dependency it
/// built for it; a binary in `target/<profile>/` finds the one `cargo build -p
/// fjr-sim-hil` put there. An error says where it looked.
pub fn built_library() -> Result<PathBuf, String> {
    built("fjr_sim_hil")
}

/// As [`built_library`], for the `cdylib` of library `name` (`fjr_sim_hil_split`,
/// `quanser_runtime`).
pub fn built(name: &str) -> Result<PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| format!("cannot locate the running executable: {e}"))?;
    let dir = exe.parent().unwrap_or(Path::new("."));
    let candidates = [dir.to_path_buf(), dir.join("deps"), dir.join("..")];
    let file = library_file(name);
    candidates
        .iter()
        .map(|d| d.join(&file))
        .find(|p| p.is_file())
        .ok_or_else(|| format!("no {file} in {candidates:?}: build it with `cargo build -p fjr-sim-hil`"))
}

/// The loaded library's control functions.
#[derive(Debug)]
pub struct SimHil {
    status: StatusFn,
    set_strict: StrictFn,
    stop_tasks: BoardFn,
    crash: BoardFn,
    cut_input: CutFn,
    path: PathBuf,
    _library: Library,
}

/// A C string for a card type or id (an interior NUL becomes an empty string, which
/// the library refuses).
fn c(s: &str) -> CString {
    CString::new(s).unwrap_or_default()
}

impl SimHil {
    /// Loads the library at `path` and binds its control functions.
    pub fn load(path: &Path) -> Result<Self, String> {
        // SAFETY: this library's initialisers are Rust statics only.
        let library = unsafe { Library::new(path) }.map_err(|e| format!("loading {}: {e}", path.display()))?;
        macro_rules! bind {
            ($name:literal) => {
                // SAFETY: the exported function has this signature (`exports`); the
                // pointer is kept next to the library, which outlives it.
                *unsafe { library.get(concat!($name, "\0").as_bytes()) }.map_err(|e| format!("{}: {e}", $name))?
            };
        }
        Ok(Self {
            status: bind!("fjr_sim_hil_status"),
            set_strict: bind!("fjr_sim_hil_set_strict"),
            stop_tasks: bind!("fjr_sim_hil_stop_tasks"),
            crash: bind!("fjr_sim_hil_crash"),
            cut_input: bind!("fjr_sim_hil_cut_input"),
            path: path.to_path_buf(),
            _library: library,
        })
    }

    /// The library's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The state of board `card_type`/`card_id` (created if new), or the HIL error.
    pub fn status(&self, card_type: &str, card_id: &str) -> Result<SimStatus, i32> {
        let mut status = SimStatus::default();
        // SAFETY: live NUL-terminated strings and a valid out-pointer.
        let code = unsafe { (self.status)(c(card_type).as_ptr(), c(card_id).as_ptr(), &mut status) };
        if code < 0 {
            Err(code)
        } else {
            Ok(status)
        }
    }

    /// Strict mode on or off for the board.
    pub fn set_strict(&self, card_type: &str, card_id: &str, strict: bool) -> Result<(), i32> {
        // SAFETY: live NUL-terminated strings.
        Self::check(unsafe { (self.set_strict)(c(card_type).as_ptr(), c(card_id).as_ptr(), i32::from(strict)) })
    }

    /// Stops the board's tasks, as another thread's `hil_task_stop` would.
    pub fn stop_tasks(&self, card_type: &str, card_id: &str) -> Result<(), i32> {
        // SAFETY: live NUL-terminated strings.
        Self::check(unsafe { (self.stop_tasks)(c(card_type).as_ptr(), c(card_id).as_ptr()) })
    }

    /// The process holding the board dies: its handles are gone, the board (and its
    /// running watchdog) carries on.
    pub fn crash(&self, card_type: &str, card_id: &str) -> Result<(), i32> {
        // SAFETY: live NUL-terminated strings.
        Self::check(unsafe { (self.crash)(c(card_type).as_ptr(), c(card_id).as_ptr()) })
    }

    /// Cuts digital input `line`'s wire (`cut`), or reconnects it: it reads 0 while
    /// cut, as a broken or unconnected limit switch.
    pub fn cut_input(&self, card_type: &str, card_id: &str, line: u32, cut: bool) -> Result<(), i32> {
        // SAFETY: live NUL-terminated strings.
        Self::check(unsafe { (self.cut_input)(c(card_type).as_ptr(), c(card_id).as_ptr(), line, i32::from(cut)) })
    }

    fn check(code: i32) -> Result<(), i32> {
        if code < 0 {
            Err(code)
        } else {
            Ok(())
        }
    }
}

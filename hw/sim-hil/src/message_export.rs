//! `msg_get_error_messageA`, the one function of Quanser's `quanser_runtime` the
//! backend uses. Shared (by `#[path]`) between this library, which exports it as a
//! HIL library may (through its dependencies), and `fjr-sim-quanser-runtime`, a
//! `libquanser_runtime` of its own, as Quanser ships it.
#![allow(unsafe_code)]

use std::ffi::c_char;
use std::panic::catch_unwind;

use fjr_hw::quanser::errors::{QERR_BUFFER_IS_NULL, QERR_ERROR_MESSAGE_NOT_FOUND, QERR_INVALID_STATE, QERR_STRING_TOO_SMALL};

use crate::messages::message;

/// `msg_get_error_messageA(const char *locale, t_error code, char *buffer, size_t length)`:
/// this library's text for `code` (negative or positive), NUL-terminated; 0, or a
/// negative error.
///
/// # Safety
/// `buffer` holds `length` bytes.
#[no_mangle]
pub unsafe extern "C" fn msg_get_error_messageA(_locale: *const c_char, code: i32, buffer: *mut c_char, length: usize) -> i32 {
    let copy = || -> Result<(), i32> {
        let text = message(code.checked_abs().ok_or(QERR_ERROR_MESSAGE_NOT_FOUND)?).ok_or(QERR_ERROR_MESSAGE_NOT_FOUND)?;
        if buffer.is_null() {
            return Err(QERR_BUFFER_IS_NULL);
        }
        if text.len() >= length {
            return Err(QERR_STRING_TOO_SMALL);
        }
        // SAFETY: `length` bytes at `buffer`; `text.len() + 1 <= length`.
        unsafe {
            std::ptr::copy_nonoverlapping(text.as_ptr(), buffer.cast::<u8>(), text.len());
            *buffer.add(text.len()) = 0;
        }
        Ok(())
    };
    match catch_unwind(copy) {
        Ok(Ok(())) => 0,
        Ok(Err(code)) => -code,
        Err(_) => -QERR_INVALID_STATE,
    }
}

//! The panic boundary and the failure type of every `extern "C"` function (`tr_*`, `umat_`,
//! `vumat_`): a [`Fail`] carries the ABI status and a message naming the argument and value,
//! [`guarded`] runs the Rust core inside `catch_unwind`, and [`write_msg`] copies a message
//! into a caller's buffer.

use std::ffi::{c_char, c_int};
use std::panic::{catch_unwind, AssertUnwindSafe};

use super::capi::TrStatus::{self, TR_ERR_PANIC};
use super::status::code_of;
use crate::material::UpdateError;

/// An ABI-level failure: the status code and a message naming the argument and value.
pub(crate) struct Fail {
    pub(crate) code: TrStatus,
    pub(crate) message: String,
}

/// A [`Fail`] with this code and message.
pub(crate) fn fail(code: TrStatus, message: impl Into<String>) -> Fail {
    Fail {
        code,
        message: message.into(),
    }
}

impl From<UpdateError> for Fail {
    fn from(e: UpdateError) -> Fail {
        fail(code_of(e.kind), e.message)
    }
}

/// Runs `body` inside `catch_unwind` (the `tr_*` functions); returns its result or a
/// `TR_ERR_PANIC` failure.
pub(crate) fn guarded<T>(body: impl FnOnce() -> Result<T, Fail>) -> Result<T, Fail> {
    guarded_with("internal panic caught at the C ABI: ", body)
}

/// [`guarded`] with the message of a caught panic starting with `context` (the Abaqus
/// entry points say `internal panic: `) followed by the panic's payload.
pub(crate) fn guarded_with<T>(
    context: &str,
    body: impl FnOnce() -> Result<T, Fail>,
) -> Result<T, Fail> {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(r) => r,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .copied()
                .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
                .unwrap_or("unknown payload");
            Err(fail(TR_ERR_PANIC, format!("{context}{what}")))
        }
    }
}

/// The status an `int` function of the ABI returns for an outcome without a result.
pub(crate) fn status_code(r: Result<(), Fail>) -> c_int {
    r.map_or_else(|f| f.code as c_int, |()| TrStatus::TR_OK as c_int)
}

/// Copies `s` into `buf`, truncated at a UTF-8 boundary, always NUL-terminated.
pub(crate) fn copy_message(buf: &mut [c_char], s: &str) {
    let Some(room) = buf.len().checked_sub(1) else {
        return;
    };
    let mut n = s.len().min(room);
    while !s.is_char_boundary(n) {
        n -= 1;
    }
    for (d, &b) in buf.iter_mut().zip(&s.as_bytes()[..n]) {
        *d = b as c_char;
    }
    buf[n] = 0;
}

/// Writes `s` into the caller's message buffer (nothing when `msg` is NULL or `msg_len` 0).
///
/// # Safety
/// `msg` must be NULL or valid for `msg_len` bytes of writes.
pub(crate) unsafe fn write_msg(msg: *mut c_char, msg_len: usize, s: &str) {
    if msg.is_null() || msg_len == 0 {
        return;
    }
    // SAFETY: the caller guarantees `msg` is valid for `msg_len` bytes; `c_char` has
    // alignment 1.
    let buf = unsafe { std::slice::from_raw_parts_mut(msg, msg_len) };
    copy_message(buf, s);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_truncate_at_char_boundaries_and_terminate() {
        let mut buf = [1 as c_char; 5];
        copy_message(&mut buf, "abcdef");
        let want = [b'a', b'b', b'c', b'd', 0].map(|b| b as c_char);
        assert_eq!(&buf, &want);
        let mut buf = [1 as c_char; 4];
        copy_message(&mut buf, "aé€"); // 1 + 2 + 3 bytes: only "aé" fits in 3
        assert_eq!(buf[3], 0);
        let mut buf = [1 as c_char; 3];
        copy_message(&mut buf, "a€");
        assert_eq!(&buf[..2], &[b'a' as c_char, 0]);
        let mut empty: [c_char; 0] = [];
        copy_message(&mut empty, "x");
    }

    #[test]
    fn a_panic_becomes_a_panic_status_with_its_payload() {
        let r: Result<(), Fail> = guarded_with("ctx: ", || panic!("boom"));
        let f = r.err().unwrap();
        assert_eq!(f.code, TR_ERR_PANIC);
        assert_eq!(f.message, "ctx: boom");
    }
}

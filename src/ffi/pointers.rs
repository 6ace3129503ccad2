//! Pointer and length checks shared by every `extern "C"` function: arrays of doubles
//! (non-NULL, aligned, addressable), scalars passed by reference (Fortran), C strings, and
//! the strided arrays of the batch ([`StridedView`], its stride and length check written
//! once). Only checked pointers become slices, and only here.

use std::ffi::{c_char, c_int, CStr};

use super::boundary::{fail, Fail};
use super::capi::TrStatus::{TR_ERR_INVALID_ARGUMENT, TR_ERR_NULL_POINTER, TR_ERR_WRONG_SIZE};
use crate::batch::Strides;

/// Checks a pointer to `len` doubles: non-NULL (unless `len` is 0 and `empty_ok`), aligned,
/// and `len` addressable.
pub(crate) fn check_ptr(p: *const f64, len: usize, what: &str, empty_ok: bool) -> Result<(), Fail> {
    if p.is_null() {
        if empty_ok && len == 0 {
            return Ok(());
        }
        return Err(fail(TR_ERR_NULL_POINTER, format!("{what} is NULL")));
    }
    if !p.is_aligned() {
        return Err(fail(
            TR_ERR_INVALID_ARGUMENT,
            format!(
                "{what} = {p:p} is not aligned to {} bytes",
                align_of::<f64>()
            ),
        ));
    }
    if len
        .checked_mul(size_of::<f64>())
        .map_or(true, |b| b > isize::MAX as usize)
    {
        return Err(fail(
            TR_ERR_WRONG_SIZE,
            format!("{what}: length {len} is too large"),
        ));
    }
    Ok(())
}

/// A shared slice over a checked pointer (empty for `len` 0, whatever the pointer).
///
/// # Safety
/// `p` must have passed [`check_ptr`] and be valid for `len` reads for `'a`, with no
/// concurrent writes.
pub(crate) unsafe fn slice<'a>(p: *const f64, len: usize) -> &'a [f64] {
    if len == 0 {
        return &[];
    }
    // SAFETY: non-NULL, aligned and valid for `len` reads (caller's contract).
    unsafe { std::slice::from_raw_parts(p, len) }
}

/// A mutable slice over a checked pointer (empty for `len` 0, whatever the pointer).
///
/// # Safety
/// As [`slice`], for writes, and no other live reference may overlap it.
pub(crate) unsafe fn slice_mut<'a>(p: *mut f64, len: usize) -> &'a mut [f64] {
    if len == 0 {
        return &mut [];
    }
    // SAFETY: non-NULL, aligned, valid for `len` writes and not aliased (caller's contract).
    unsafe { std::slice::from_raw_parts_mut(p, len) }
}

/// Checks an array of `len` doubles that must exist unless it is empty (any pointer is
/// accepted for `len` 0).
fn check_array(p: *const f64, len: usize, what: &str) -> Result<(), Fail> {
    match len {
        0 => Ok(()),
        _ => check_ptr(p, len, what, false),
    }
}

/// A checked shared slice over an array of `len` doubles (empty for `len` 0).
///
/// # Safety
/// `p` must be NULL or valid for `len` reads for `'a`, with no concurrent writes.
pub(crate) unsafe fn array<'a>(p: *const f64, len: usize, what: &str) -> Result<&'a [f64], Fail> {
    check_array(p, len, what)?;
    // SAFETY: checked above; valid for `len` reads (caller's contract).
    Ok(unsafe { slice(p, len) })
}

/// A checked mutable slice over an array of `len` doubles (empty for `len` 0).
///
/// # Safety
/// As [`array`], for writes, and not aliased by any other live reference.
pub(crate) unsafe fn array_mut<'a>(
    p: *mut f64,
    len: usize,
    what: &str,
) -> Result<&'a mut [f64], Fail> {
    check_array(p, len, what)?;
    // SAFETY: checked above; valid for `len` writes, not aliased (caller's contract).
    Ok(unsafe { slice_mut(p, len) })
}

/// True when the byte ranges of two arrays of doubles intersect.
pub(crate) fn overlaps(a: *const f64, a_len: usize, b: *const f64, b_len: usize) -> bool {
    if a_len == 0 || b_len == 0 {
        return false;
    }
    let (a0, b0) = (a as usize, b as usize);
    let end = |p: usize, n: usize| p.saturating_add(n.saturating_mul(size_of::<f64>()));
    let (a1, b1) = (end(a0, a_len), end(b0, b_len));
    a0 < b1 && b0 < a1
}

/// Reads a NUL-terminated string argument.
///
/// # Safety
/// `s` must be NULL or point to a NUL-terminated string.
pub(crate) unsafe fn c_str<'a>(s: *const c_char, what: &str) -> Result<&'a str, Fail> {
    if s.is_null() {
        return Err(fail(TR_ERR_NULL_POINTER, format!("{what} is NULL")));
    }
    // SAFETY: non-NULL and NUL-terminated (caller's contract).
    let c = unsafe { CStr::from_ptr(s) };
    c.to_str().map_err(|_| {
        fail(
            TR_ERR_INVALID_ARGUMENT,
            format!("{what} is not valid UTF-8"),
        )
    })
}

/// Reads a scalar argument passed by reference; `None` for NULL.
///
/// # Safety
/// `p` must be NULL or valid for one read.
pub(crate) unsafe fn opt<T: Copy>(p: *const T) -> Option<T> {
    // SAFETY: non-NULL pointers are valid for one read (caller's contract); Fortran may not
    // align scalars, so read unaligned.
    (!p.is_null()).then(|| unsafe { p.read_unaligned() })
}

/// Reads a required scalar argument passed by reference.
///
/// # Safety
/// As [`opt`].
pub(crate) unsafe fn req<T: Copy>(p: *const T, what: &str) -> Result<T, Fail> {
    // SAFETY: forwarded contract.
    unsafe { opt(p) }.ok_or_else(|| fail(TR_ERR_NULL_POINTER, format!("{what} is NULL")))
}

/// Writes `v` through `p` unless it is NULL.
///
/// # Safety
/// `p` must be NULL or valid for one (possibly unaligned) write.
pub(crate) unsafe fn write_opt<T>(p: *mut T, v: T) {
    if !p.is_null() {
        // SAFETY: non-NULL pointers are valid for one write (caller's contract).
        unsafe { p.write_unaligned(v) };
    }
}

/// A Fortran count (`int`) as a length: it must not be negative.
pub(crate) fn count(v: c_int, what: &str) -> Result<usize, Fail> {
    usize::try_from(v).map_err(|_| {
        fail(
            TR_ERR_INVALID_ARGUMENT,
            format!("{what} must be >= 0, got {v}"),
        )
    })
}

/// One strided array of a batch (`TrStrided` or `TrStridedMut`) after its checks: the
/// pointer is non-NULL (or nothing is addressed) and aligned, and the strides of `n` points
/// x `ncomp` components fit in its `len`.
#[derive(Clone, Copy)]
pub(crate) struct StridedView {
    what: &'static str,
    data: *mut f64,
    len: usize,
    strides: Strides,
}

impl StridedView {
    /// Checks the array `(data, len, strides)` of `n` points x `ncomp` components (from
    /// `TrStrided::parts` or `TrStridedMut::parts`).
    pub(crate) fn new(
        what: &'static str,
        (data, len, strides): (*mut f64, usize, Strides),
        n: usize,
        ncomp: usize,
    ) -> Result<StridedView, Fail> {
        check_ptr(data, len, what, n == 0 || ncomp == 0)?;
        if !strides.fits(n, ncomp, len) {
            return Err(fail(
                TR_ERR_WRONG_SIZE,
                format!(
                    "{what}: {n} points x {ncomp} components with strides ({}, {}) do not fit in len = {len}",
                    strides.point, strides.component
                ),
            ));
        }
        Ok(StridedView {
            what,
            data,
            len,
            strides,
        })
    }

    /// The strides.
    pub(crate) fn strides(&self) -> Strides {
        self.strides
    }

    /// Refuses a layout in which two (point, component) pairs of `n` points x `ncomp`
    /// components share an element (for the writable arrays).
    pub(crate) fn check_distinct(&self, n: usize, ncomp: usize) -> Result<(), Fail> {
        let s = self.strides;
        if s.distinct(n, ncomp) {
            return Ok(());
        }
        Err(fail(
            TR_ERR_INVALID_ARGUMENT,
            format!(
                "{}: strides ({}, {}) make {n} points x {ncomp} components share memory",
                self.what, s.point, s.component
            ),
        ))
    }

    /// Refuses a view whose memory intersects `other`'s.
    pub(crate) fn check_disjoint(&self, other: &StridedView) -> Result<(), Fail> {
        if self.overlaps(other.data, other.len) {
            return Err(fail(
                TR_ERR_INVALID_ARGUMENT,
                format!("{} overlaps {}", self.what, other.what),
            ));
        }
        Ok(())
    }

    /// True when the view's memory intersects `len` doubles at `p`.
    pub(crate) fn overlaps(&self, p: *const f64, len: usize) -> bool {
        overlaps(self.data, self.len, p, len)
    }

    /// The name of the argument.
    pub(crate) fn what(&self) -> &'static str {
        self.what
    }

    /// The checked memory as a shared slice.
    ///
    /// # Safety
    /// The caller's pointer must be valid for `len` reads for `'a`, with no concurrent
    /// writes and no live mutable reference to it.
    pub(crate) unsafe fn slice<'a>(&self) -> &'a [f64] {
        // SAFETY: checked by `new`; forwarded contract.
        unsafe { slice(self.data, self.len) }
    }

    /// The checked memory as a mutable slice (only for a view of a `TrStridedMut`).
    ///
    /// # Safety
    /// The caller's pointer must be valid for `len` reads and writes for `'a`, and no other
    /// live reference may overlap it.
    pub(crate) unsafe fn slice_mut<'a>(&self) -> &'a mut [f64] {
        // SAFETY: checked by `new`; forwarded contract.
        unsafe { slice_mut(self.data, self.len) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overlap_detection() {
        let v = [0.0f64; 10];
        let p = v.as_ptr();
        assert!(overlaps(p, 5, p.wrapping_add(4), 2));
        assert!(!overlaps(p, 5, p.wrapping_add(5), 2));
        assert!(!overlaps(p, 0, p, 2));
    }
}

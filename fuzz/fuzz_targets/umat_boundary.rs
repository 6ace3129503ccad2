//! Fuzzes the Abaqus boundary: arbitrary bytes become argument patterns for `umat_` and
//! `vumat_`, called the way a Fortran or C host calls them.
//!
//! Patterns: NULL in any pointer argument; misaligned arrays; NTENS 3/4/6 (and others) with
//! NDI/NSHR consistent or not, or NULL; NSTATV and NPROPS too short, too long, zero,
//! negative; garbage CMNAME (NULL, not NUL-terminated) with a right, zero or garbage hidden
//! length; non-finite or extreme values in every input (PROPS, STATEV, DFGRD0/1, STRAN,
//! DSTRAN, DTIME, TEMP, PNEWDT, the VUMAT's old arrays); a preset or fuzzed property array
//! (every integer or flag property of the table, new ones included, drawn in and out of
//! its range; `abort_on_error` forced to 0 when the table has it, or an error would exit the
//! process); up to three increments in a row.
//!
//! Every array passed is allocated to the extent its count arguments claim (so counts stay
//! below a few thousand), keeping the documented contract: pointers valid for the stated
//! extent, or NULL.
//!
//! Invariants checked on every call:
//! - no panic (libfuzzer-sys aborts on any panic, even one the boundary would catch);
//! - `umat_`: DDSDDE is written whole or not at all. Not at all is an error: STRESS, STATEV
//!   and every other output are bit-for-bit untouched and a given PNEWDT ends below 1.
//!   Whole is a success: STRESS, STATEV, DDSDDE, SSE (and TEMP, SPD, RPL, DDSDDT, DRPLDE,
//!   DRPLDT when given, SPD when it came in finite) are finite, and PNEWDT is untouched or
//!   lowered into (0, 1);
//! - `vumat_`: the "New" arrays are untouched (an argument error), or every point is either
//!   updated (finite stress, state and energies) or kept (its old stress and state, the
//!   initial state for an all-zero or annealed one, zero stress when annealed).
//!
//! Run (stderr of the library closed, libFuzzer's own output kept):
//! `cargo fuzz run umat_boundary --sanitizer none -- -close_fd_mask=2 -timeout=10`.
#![no_main]

use std::ffi::{c_char, c_int};
use std::ptr;

use libfuzzer_sys::fuzz_target;

#[path = "bytes.rs"]
#[allow(dead_code)]
mod bytes;
use bytes::Bytes;
use tonge_ramesh::params::{idx, property_index, PropKind};
use tonge_ramesh::umat::{cached_material, umat_, vumat_};
use tonge_ramesh::{Params, PROPERTIES};

/// Fills every output array before a call: a quiet NaN with a payload no computation makes.
const SENTINEL: u64 = 0x7ff8_dead_beef_0001;

/// A double array passed to the boundary: NULL, or `len` values at an 8-byte-aligned or
/// deliberately misaligned address.
struct Buf {
    words: Vec<u64>,
    offset: usize,
    len: usize,
    null: bool,
}

impl Buf {
    /// `len` values, NULL when `null`, at a byte offset of `misalign` (0 = aligned).
    fn new(values: &[f64], null: bool, misalign: usize) -> Buf {
        let len = values.len();
        let mut b = Buf {
            words: vec![0; len + 1],
            offset: misalign % 8,
            len,
            null,
        };
        for (i, v) in values.iter().enumerate() {
            b.set(i, *v);
        }
        b
    }

    /// `len` copies of the sentinel.
    fn sentinel(len: usize, null: bool, misalign: usize) -> Buf {
        Buf::new(&vec![f64::from_bits(SENTINEL); len], null, misalign)
    }

    fn base(&self) -> *const u8 {
        // SAFETY: offset < 8 and the storage has one spare word.
        unsafe { (self.words.as_ptr() as *const u8).add(self.offset) }
    }

    fn ptr(&mut self) -> *mut f64 {
        if self.null {
            return ptr::null_mut();
        }
        // SAFETY: as base().
        unsafe { (self.words.as_mut_ptr() as *mut u8).add(self.offset) as *mut f64 }
    }

    fn get(&self, i: usize) -> f64 {
        assert!(i < self.len);
        // SAFETY: i < len, inside the storage.
        unsafe { (self.base() as *const f64).add(i).read_unaligned() }
    }

    fn set(&mut self, i: usize, v: f64) {
        assert!(i < self.len);
        let p = (self.words.as_mut_ptr() as *mut u8).wrapping_add(self.offset) as *mut f64;
        // SAFETY: i < len, inside the storage.
        unsafe { p.add(i).write_unaligned(v) }
    }

    fn values(&self) -> Vec<f64> {
        (0..self.len).map(|i| self.get(i)).collect()
    }

    fn bits(&self) -> Vec<u64> {
        self.values().iter().map(|v| v.to_bits()).collect()
    }
}

/// Which pointer arguments are NULL and which arrays are misaligned, one bit per argument.
struct Shape {
    nulls: u64,
    misaligned: u64,
}

impl Shape {
    fn draw(input: &mut Bytes) -> Shape {
        let mut bits = |one_in: u8| -> u64 {
            if input.bool(one_in) {
                // Mostly one argument, sometimes several.
                let mut m = 1u64 << (input.u8() % 40);
                if input.bool(4) {
                    m |= (input.u8() as u64) << (input.u8() % 32);
                }
                m
            } else {
                0
            }
        };
        let nulls = bits(3);
        let misaligned = bits(12);
        Shape { nulls, misaligned }
    }

    fn null(&self, arg: u32) -> bool {
        self.nulls >> arg & 1 == 1
    }

    fn misalign(&self, arg: u32) -> usize {
        if self.misaligned >> arg & 1 == 1 {
            1 + (arg as usize % 7)
        } else {
            0
        }
    }

    fn buf(&self, arg: u32, values: &[f64]) -> Buf {
        Buf::new(values, self.null(arg), self.misalign(arg))
    }

    fn out(&self, arg: u32, len: usize) -> Buf {
        Buf::sentinel(len, self.null(arg), self.misalign(arg))
    }

    /// An integer argument by reference, or NULL.
    fn int(&self, arg: u32, v: &c_int) -> *const c_int {
        if self.null(arg) {
            ptr::null()
        } else {
            v
        }
    }
}

/// The array extent of a count argument: what it claims, 0 for a negative one (`cap` only
/// guards against a count the draws above cannot make).
fn extent(n: i64, cap: i64) -> usize {
    n.clamp(0, cap) as usize
}

/// A property array: a preset with a few overrides (integer and flag properties drawn in
/// and out of their range), or arbitrary values; `abort_on_error` off when it exists.
fn draw_props(input: &mut Bytes) -> Vec<f64> {
    let mode = input.u8();
    let preset = if mode & 1 == 0 { "basalt" } else { "pyrex" };
    let mut props = Params::preset(preset).unwrap().to_props().to_vec();
    if mode & 6 == 6 {
        for p in props.iter_mut() {
            if input.bool(4) {
                *p = input.value(*p);
            }
        }
    } else if mode & 6 != 0 {
        for _ in 0..(1 + input.u8() % 4) {
            let i = (input.u8() as usize) % props.len();
            let d = &PROPERTIES[i];
            props[i] = match d.kind {
                PropKind::Integer | PropKind::Flag if !input.bool(8) => {
                    let span = (d.max.min(70.0) - d.min + 1.0).max(1.0) as u8;
                    d.min + (input.u8() % span.max(1)) as f64
                }
                _ => input.value(props[i]),
            };
        }
    }
    // One call stays short: the cap and the bin count are admissible up to 1e9 and 4096
    // (the integration budget is material_update's business; this target is the boundary's).
    props[idx::MAX_EVALUATIONS] = props[idx::MAX_EVALUATIONS].min(200.0);
    props[idx::NUM_BINS] = props[idx::NUM_BINS].min(24.0);
    if let Some(i) = property_index("abort_on_error") {
        props[i] = 0.0;
    }
    props
}

/// The state length the material of `props` has, when they are valid.
fn state_len(props: &[f64]) -> Option<usize> {
    cached_material(props).ok().map(|m| m.state_len())
}

/// A STATEV of `n` values: zeros (as Abaqus starts it), the initial state, or either with
/// a few slots overwritten.
fn draw_state(input: &mut Bytes, props: &[f64], n: usize) -> Vec<f64> {
    let mut x = vec![0.0; n];
    if input.bool(2) {
        if let Ok(m) = cached_material(props) {
            let k = m.state_len().min(n);
            let mut x0 = vec![0.0; m.state_len()];
            m.init_state(&mut x0).unwrap();
            x[..k].copy_from_slice(&x0[..k]);
        }
    }
    if n > 0 {
        for _ in 0..(input.u8() % 4) {
            let i = input.u8() as usize % n;
            x[i] = input.value(x[i].max(1e-6));
        }
    }
    x
}

/// A CHARACTER argument: NULL or bytes (not NUL-terminated), with a hidden length that is
/// right, zero or garbage (a C caller that passes none).
fn draw_cmname(input: &mut Bytes) -> (Option<Vec<u8>>, usize) {
    let name: Vec<u8> = (0..input.u8() % 96).map(|_| input.u8()).collect();
    let len = match input.u8() % 4 {
        0 => 0,
        1 => input.raw_usize(),
        _ => name.len(),
    };
    (if input.bool(8) { None } else { Some(name) }, len)
}

fuzz_target!(|data: &[u8]| {
    let mut input = Bytes::new(data);
    if input.u8().is_multiple_of(6) {
        fuzz_vumat(&mut input);
    } else {
        fuzz_umat(&mut input);
    }
});

/// Bits of `p`'s values, or of nothing for NULL.
/// PROPS as passed: at least the true properties, padded with a drawn value to as many as
/// `nprops` claims (up to 1004), so that the array is never shorter than its count.
fn props_as_long_as_claimed(input: &mut Bytes, props: &[f64], nprops: i32) -> Vec<f64> {
    let mut buf = props.to_vec();
    buf.resize(
        extent(nprops as i64, 1004).max(props.len()),
        input.value(1.0),
    );
    buf
}

fn snapshot(b: &Buf) -> Vec<u64> {
    if b.null {
        Vec::new()
    } else {
        b.bits()
    }
}

fn finite(b: &Buf) -> bool {
    b.null || b.values().iter().all(|v| v.is_finite())
}

fn fuzz_umat(input: &mut Bytes) {
    let props = draw_props(input);
    let ns = state_len(&props).unwrap_or(25) as i32;
    // Element: 3-D, plane strain/axisymmetric, plane stress, or arbitrary.
    let (ndi0, nshr0) = match input.u8() % 8 {
        0..=2 => (3, 3),
        3 | 4 => (3, 1),
        5 => (2, 1),
        6 => (1, 0),
        _ => ((input.u8() % 5) as i32 - 1, (input.u8() % 5) as i32 - 1),
    };
    let ndi = if input.bool(16) { input.dim(3) } else { ndi0 };
    let nshr = if input.bool(16) { input.dim(1) } else { nshr0 };
    let good = (ndi.max(0) + nshr.max(0)).min(12);
    let ntens = if input.bool(16) {
        input.dim(good)
    } else {
        good
    };
    // NSTATV: the material's state length, or that plus one (room for a UMAT status slot),
    // or wrong.
    let room = (input.u8() % 2) as i32;
    let nstatv = input.count(ns + room);
    let nprops = input.count(props.len() as i32);
    let nt = extent(ntens as i64, 16);
    let nsv = extent(nstatv as i64, 1004);
    let props_buf = props_as_long_as_claimed(input, &props, nprops);
    let shape = Shape::draw(input);
    let (cmname, cmname_len) = draw_cmname(input);
    let ints = [ndi, nshr, ntens, nstatv, nprops];
    let (noel, npt, layer, kspt, kinc) = (1, 1, 1, 1, 1);
    let jstep: [c_int; 4] = [1, 1, 1, 0];
    let coords = shape.buf(25, &[0.0, 0.0, 0.0]);
    let drot = shape.buf(26, &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
    let props_b = shape.buf(23, &props_buf);
    let mut statev_vals = draw_state(input, &props, nsv);
    let mut f0 = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    let mut stran_vals = vec![0.0; nt];
    let mut time = [0.0, 0.0];
    let mut temp0 = input.value(295.0);
    for _ in 0..1 + input.u8() % 3 {
        let f1 = input.deformation(0.01, 1.0);
        let dstran_vals: Vec<f64> = (0..nt).map(|_| input.value(1e-4)).collect();
        let dt = if input.bool(8) {
            input.value(1e-7)
        } else {
            1e-7
        };
        let pnewdt0 = match input.u8() % 6 {
            0 | 1 => 1e36,
            2 => -1.0,
            3 => 1.0,
            _ => input.value(1.0),
        };
        let spd0 = if input.bool(8) { input.value(1.0) } else { 0.0 };
        let mut stress = shape.out(0, nt);
        let mut statev = shape.buf(1, &statev_vals);
        let mut ddsdde = shape.out(2, nt * nt);
        let mut sse = shape.out(3, 1);
        let mut spd = shape.buf(4, &[spd0]);
        let mut scd = shape.out(5, 1);
        let mut rpl = shape.out(6, 1);
        let mut ddsddt = shape.out(7, nt);
        let mut drplde = shape.out(8, nt);
        let mut drpldt = shape.out(9, 1);
        let stran = shape.buf(10, &stran_vals);
        let dstran = shape.buf(11, &dstran_vals);
        let time_b = shape.buf(12, &time);
        let dtime = shape.buf(13, &[dt]);
        let mut temp = shape.buf(14, &[temp0]);
        let dtemp = shape.buf(15, &[0.0]);
        let predef = shape.buf(16, &[0.0]);
        let dpred = shape.buf(17, &[0.0]);
        let mut pnewdt = shape.buf(27, &[pnewdt0]);
        let celent = shape.buf(28, &[0.01]);
        let dfgrd0 = shape.buf(29, &f0);
        let dfgrd1 = shape.buf(30, &f1);
        let before_stress = snapshot(&stress);
        let before_statev = snapshot(&statev);
        let others_before: Vec<Vec<u64>> =
            [&sse, &spd, &scd, &rpl, &ddsddt, &drplde, &drpldt, &temp]
                .iter()
                .map(|b| snapshot(b))
                .collect();
        let cm_ptr = match &cmname {
            Some(v) if !shape.null(18) => v.as_ptr() as *const c_char,
            _ => ptr::null(),
        };
        // SAFETY: every pointer is NULL or valid for the extent its count arguments claim;
        // CMNAME is not read (its hidden length may be garbage, as from a C caller).
        unsafe {
            umat_(
                stress.ptr(),
                statev.ptr(),
                ddsdde.ptr(),
                sse.ptr(),
                spd.ptr(),
                scd.ptr(),
                rpl.ptr(),
                ddsddt.ptr(),
                drplde.ptr(),
                drpldt.ptr(),
                stran.ptr_const(),
                dstran.ptr_const(),
                time_b.ptr_const(),
                dtime.ptr_const(),
                temp.ptr(),
                dtemp.ptr_const(),
                predef.ptr_const(),
                dpred.ptr_const(),
                cm_ptr,
                shape.int(19, &ints[0]),
                shape.int(20, &ints[1]),
                shape.int(21, &ints[2]),
                shape.int(22, &ints[3]),
                props_b.ptr_const(),
                shape.int(24, &ints[4]),
                coords.ptr_const(),
                drot.ptr_const(),
                pnewdt.ptr(),
                celent.ptr_const(),
                dfgrd0.ptr_const(),
                dfgrd1.ptr_const(),
                shape.int(31, &noel),
                shape.int(32, &npt),
                shape.int(33, &layer),
                shape.int(34, &kspt),
                if shape.null(35) {
                    ptr::null()
                } else {
                    jstep.as_ptr()
                },
                shape.int(36, &kinc),
                cmname_len,
            );
        }
        let written = if ddsdde.null {
            0
        } else {
            ddsdde.bits().iter().filter(|&&b| b != SENTINEL).count()
        };
        let whole = ddsdde.len;
        assert!(
            written == 0 || written == whole,
            "DDSDDE partly written ({written} of {whole})"
        );
        let ok = written == whole && whole > 0;
        let pn = pnewdt.values().first().copied();
        if !ok {
            assert_eq!(snapshot(&stress), before_stress, "STRESS written on error");
            let (mut after, mut before) = (snapshot(&statev), before_statev.clone());
            if nstatv == ns + 1 && after.len() == nsv && nsv > 0 {
                // the status slot (the last) reports the error: a negative TrStatus code, or
                // untouched when the call could not locate it
                let code = f64::from_bits(after[nsv - 1]);
                assert!(
                    after[nsv - 1] == before[nsv - 1] || (code < 0.0 && code.fract() == 0.0),
                    "status slot {code:e} after an error"
                );
                after.pop();
                before.pop();
            }
            assert_eq!(after, before, "STATEV written on error");
            let others: Vec<Vec<u64>> = [&sse, &spd, &scd, &rpl, &ddsddt, &drplde, &drpldt, &temp]
                .iter()
                .map(|b| snapshot(b))
                .collect();
            assert_eq!(others, others_before, "an output written on error");
            if let (false, Some(p)) = (pnewdt.null, pn) {
                assert!(p < 1.0, "PNEWDT {p:e} (came in {pnewdt0:e}) after an error");
            }
            return;
        }
        assert!(finite(&stress), "STRESS {:?}", stress.values());
        assert!(finite(&statev), "STATEV {:?}", statev.values());
        if let Some(&code) = statev.values().last() {
            assert!(
                code == 0.0 || code == 1.0,
                "status slot {code:e} after a success"
            );
        }
        assert!(finite(&ddsdde), "DDSDDE {:?}", ddsdde.values());
        for (b, what) in [
            (&sse, "SSE"),
            (&rpl, "RPL"),
            (&ddsddt, "DDSDDT"),
            (&drplde, "DRPLDE"),
            (&drpldt, "DRPLDT"),
        ] {
            assert!(finite(b), "{what} {:?}", b.values());
        }
        // TEMP: the material's temperature with heating on, else as it came in.
        assert!(
            finite(&temp) || snapshot(&temp) == others_before[7],
            "TEMP {:?}",
            temp.values()
        );
        if spd0.is_finite() {
            assert!(finite(&spd), "SPD {:?} from {spd0:e}", spd.values());
        }
        if let (false, Some(p)) = (pnewdt.null, pn) {
            assert!(
                p.to_bits() == pnewdt0.to_bits() || (p > 0.0 && p < 1.0),
                "PNEWDT {p:e} (came in {pnewdt0:e}) after a success"
            );
        }
        // The next increment starts where this one ended.
        statev_vals = statev.values();
        stran_vals = stran_vals
            .iter()
            .zip(&dstran_vals)
            .map(|(a, b)| a + b)
            .collect();
        f0 = f1;
        time[0] += dt;
        time[1] += dt;
        if let Some(t) = temp.values().first() {
            temp0 = *t;
        }
    }
}

impl Buf {
    fn ptr_const(&self) -> *const f64 {
        if self.null {
            ptr::null()
        } else {
            self.base() as *const f64
        }
    }
}

fn fuzz_vumat(input: &mut Bytes) {
    let props = draw_props(input);
    let ns = state_len(&props).unwrap_or(25) as i32;
    // Mostly one or a few points; past the 64-point chunk of vumat_ now and then.
    let nblock = match input.u8() % 32 {
        0..=13 => 1,
        14..=21 => 2 + (input.u8() % 4) as i32,
        22 => 65,
        _ => input.dim(3),
    };
    let (ndir0, nshr0) = match input.u8() % 4 {
        0 | 1 => (3, 3),
        2 => (3, 1),
        _ => ((input.u8() % 5) as i32 - 1, (input.u8() % 5) as i32 - 1),
    };
    let ndir = if input.bool(16) { input.dim(3) } else { ndir0 };
    let nshr = if input.bool(16) { input.dim(3) } else { nshr0 };
    // nstatev: the UMAT layout (the material's state and the status slot), or wrong
    let nstatev = input.count(ns + 1);
    let nprops = input.count(props.len() as i32);
    let lanneal: c_int = if input.bool(8) {
        (input.u8() % 3) as c_int
    } else {
        0
    };
    let nfieldv: c_int = 0;
    let nb = extent(nblock as i64, 65);
    let ncomp = extent(ndir.max(0) as i64 + nshr.max(0) as i64, 32);
    let nf = extent(ndir.max(0) as i64 + 2 * nshr.max(0) as i64, 48);
    let nsv = extent(nstatev as i64, 1004);
    let props_buf = props_as_long_as_claimed(input, &props, nprops);
    let shape = Shape::draw(input);
    let (cmname, cmname_len) = draw_cmname(input);
    let dt = if input.bool(8) {
        input.value(1e-7)
    } else {
        1e-7
    };
    // Component-major arrays: component c of point k at [k + nb c].
    let mut fo = vec![0.0; nb * nf];
    let mut fnew = vec![0.0; nb * nf];
    // VUMAT's component order F11 F22 F33 F12 F23 F31 F21 F32 F13, as row-major indices
    const FMAP: [usize; 9] = [0, 4, 8, 1, 5, 6, 3, 7, 2];
    for k in 0..nb {
        let a = if input.bool(4) {
            input.deformation(0.01, 1.0)
        } else {
            [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
        };
        let b = input.deformation(0.01, 1.0);
        for c in 0..nf.min(9) {
            fo[k + nb * c] = a[FMAP[c]];
            fnew[k + nb * c] = b[FMAP[c]];
        }
    }
    let mut so = vec![0.0; nb * ncomp];
    if input.bool(4) {
        for v in so.iter_mut() {
            *v = input.value(1e6);
        }
    }
    let mut xo = vec![0.0; nb * nsv];
    for k in 0..nb {
        let x = draw_state(input, &props, nsv);
        for (c, v) in x.iter().enumerate() {
            xo[k + nb * c] = *v;
        }
    }
    let eio: Vec<f64> = (0..nb)
        .map(|_| if input.bool(8) { input.value(1.0) } else { 0.0 })
        .collect();
    let eeo: Vec<f64> = (0..nb)
        .map(|_| if input.bool(8) { input.value(1.0) } else { 0.0 })
        .collect();

    let step_time = shape.buf(7, &[0.0]);
    let total_time = shape.buf(8, &[0.0]);
    let dt_b = shape.buf(9, &[dt]);
    let coord = shape.buf(11, &vec![0.0; nb * 3]);
    let char_length = shape.buf(12, &vec![0.01; nb]);
    let props_b = shape.buf(13, &props_buf);
    let density = shape.buf(14, &vec![2000.0; nb]);
    let strain_inc = shape.buf(15, &vec![0.0; nb * ncomp]);
    let rel_spin = shape.buf(16, &vec![0.0; nb * nshr.clamp(0, 16) as usize]);
    let temp_old = shape.buf(17, &vec![295.0; nb]);
    let stretch_old = shape.buf(18, &vec![1.0; nb * ncomp]);
    let defgrad_old = shape.buf(19, &fo);
    let field_old = shape.buf(20, &[0.0]);
    let stress_old = shape.buf(21, &so);
    let state_old = shape.buf(22, &xo);
    let ener_intern_old = shape.buf(23, &eio);
    let ener_inelas_old = shape.buf(24, &eeo);
    let temp_new = shape.buf(25, &vec![295.0; nb]);
    let stretch_new = shape.buf(26, &vec![1.0; nb * ncomp]);
    let defgrad_new = shape.buf(27, &fnew);
    let field_new = shape.buf(28, &[0.0]);
    let mut stress_new = shape.out(29, nb * ncomp);
    let mut state_new = shape.out(30, nb * nsv);
    let mut ener_intern_new = shape.out(31, nb);
    let mut ener_inelas_new = shape.out(32, nb);
    let cm_ptr = match &cmname {
        Some(v) if !shape.null(10) => v.as_ptr() as *const c_char,
        _ => ptr::null(),
    };
    if std::env::var_os("FUZZ_TRACE").is_some() {
        eprintln!(
            "vumat_: nblock {nblock} ndir {ndir} nshr {nshr} nstatev {nstatev} nprops {nprops} \
             lanneal {lanneal} dt {dt:e} nulls {:#x} misaligned {:#x}\nprops {props:?}",
            shape.nulls, shape.misaligned
        );
    }
    // SAFETY: as in fuzz_umat: every pointer NULL or valid for its claimed extent.
    unsafe {
        vumat_(
            shape.int(0, &nblock),
            shape.int(1, &ndir),
            shape.int(2, &nshr),
            shape.int(3, &nstatev),
            shape.int(4, &nfieldv),
            shape.int(5, &nprops),
            shape.int(6, &lanneal),
            step_time.ptr_const(),
            total_time.ptr_const(),
            dt_b.ptr_const(),
            cm_ptr,
            coord.ptr_const(),
            char_length.ptr_const(),
            props_b.ptr_const(),
            density.ptr_const(),
            strain_inc.ptr_const(),
            rel_spin.ptr_const(),
            temp_old.ptr_const(),
            stretch_old.ptr_const(),
            defgrad_old.ptr_const(),
            field_old.ptr_const(),
            stress_old.ptr_const(),
            state_old.ptr_const(),
            ener_intern_old.ptr_const(),
            ener_inelas_old.ptr_const(),
            temp_new.ptr_const(),
            stretch_new.ptr_const(),
            defgrad_new.ptr_const(),
            field_new.ptr_const(),
            stress_new.ptr(),
            state_new.ptr(),
            ener_intern_new.ptr(),
            ener_inelas_new.ptr(),
            cmname_len,
        );
    }
    let untouched = |b: &Buf| b.null || b.bits().iter().all(|&x| x == SENTINEL);
    let news = [&stress_new, &state_new, &ener_intern_new, &ener_inelas_new];
    if untouched(&stress_new) && untouched(&state_new) {
        assert!(
            news.iter().all(|b| untouched(b)),
            "vumat_: energies written without stress and state"
        );
        return;
    }
    // Written: nothing may still hold the sentinel.
    for (b, what) in news
        .iter()
        .zip(["stressNew", "stateNew", "enerInternNew", "enerInelasNew"])
    {
        assert!(
            b.null || b.bits().iter().all(|&x| x != SENTINEL),
            "vumat_: {what} partly written"
        );
    }
    let anneal = lanneal == 1 && !shape.null(6);
    let x0 = cached_material(&props).ok().map(|m| {
        let mut x = vec![0.0; m.state_len()];
        m.init_state(&mut x).unwrap();
        x
    });
    for k in 0..nb {
        let col = |b: &Buf, n: usize| -> Vec<f64> { (0..n).map(|c| b.get(k + nb * c)).collect() };
        let s_new = col(&stress_new, ncomp);
        let x_new = col(&state_new, nsv);
        let s_old: Vec<f64> = (0..ncomp).map(|c| so[k + nb * c]).collect();
        let x_old: Vec<f64> = (0..nsv).map(|c| xo[k + nb * c]).collect();
        let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(p, q)| p.to_bits() == q.to_bits());
        let init = |x: &[f64]| x0.as_deref().is_some_and(|x0| same(x, x0));
        let all_finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if anneal {
            assert!(s_new.iter().all(|&v| v == 0.0), "annealed stress {s_new:?}");
            assert!(init(&x_new), "annealed state {x_new:?}");
            continue;
        }
        let updated = all_finite(&s_new) && all_finite(&x_new);
        // with the right layout the last slot is the status of the point's increment: a
        // TrStatus code; the rest is the material's state
        let lib = if nsv == ns as usize + 1 {
            let code = x_new[ns as usize];
            assert!(
                code == 0.0 || code == 1.0 || (code < 0.0 && code.fract() == 0.0),
                "vumat_ point {k}: status slot {code:e}"
            );
            ns as usize
        } else {
            nsv
        };
        // an all-zero material state is initialised first (the status slot is not state)
        let zero_old = x_old[..lib].iter().all(|&v| v == 0.0);
        let kept = same(&s_new, &s_old)
            && (same(&x_new[..lib], &x_old[..lib]) || (zero_old && init(&x_new)));
        assert!(
            updated || kept,
            "vumat_ point {k}: neither updated nor kept: stress {s_new:?} (old {s_old:?}), state {x_new:?} (old {x_old:?})"
        );
        if updated && !kept {
            for (b, old, what) in [
                (&ener_intern_new, &eio, "enerInternNew"),
                (&ener_inelas_new, &eeo, "enerInelasNew"),
            ] {
                // A finite old energy near f64::MAX plus a finite increment may overflow:
                // IEEE arithmetic, not a defect (the first such input was 1.8e308 + 8e302).
                if !b.null && (ener_inelas_old.null || eeo[k].abs() <= 1e300) {
                    assert!(
                        b.get(k).is_finite(),
                        "{what}[{k}] = {:e} (old {:e}); stress {s_new:?} (old {s_old:?}), state {x_new:?} (old {x_old:?})",
                        b.get(k),
                        old[k]
                    );
                }
            }
        }
    }
}

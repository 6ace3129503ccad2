//! Regression tests of what `fuzz/fuzz_targets/umat_boundary.rs` found at the Abaqus
//! boundary (docs/hard-cases.md, "Fuzzing"): each test replays the argument pattern of one
//! finding through `umat_`/`vumat_` and checks the invariant it broke.

mod common;

use std::ptr;

use tonge_ramesh::{Material, Params};

/// Bits of a quiet NaN no computation makes: fills the outputs before a call.
const SENTINEL: u64 = 0x7ff8_dead_beef_0001;

/// `n` doubles at a byte offset `misalign` (0..8) from 8-byte alignment, filled with `v`.
struct Unaligned {
    words: Vec<u64>,
    offset: usize,
    len: usize,
}

impl Unaligned {
    fn new(n: usize, misalign: usize, v: f64) -> Unaligned {
        let mut u = Unaligned {
            words: vec![0; n + 1],
            offset: misalign,
            len: n,
        };
        for i in 0..n {
            // SAFETY: inside the storage (one spare word covers the offset).
            unsafe { u.ptr().add(i).write_unaligned(v) };
        }
        u
    }

    fn ptr(&mut self) -> *mut f64 {
        (self.words.as_mut_ptr() as *mut u8).wrapping_add(self.offset) as *mut f64
    }

    fn bits(&mut self) -> Vec<u64> {
        let p = self.ptr();
        // SAFETY: i < len, inside the storage.
        (0..self.len)
            .map(|i| unsafe { p.add(i).read_unaligned() }.to_bits())
            .collect()
    }
}

/// The basalt arrays of one 3-D `umat_` increment: 0.1 % uniaxial compression in 1e-7 s.
struct Call {
    props: Vec<f64>,
    statev: Vec<f64>,
    stress: Vec<f64>,
    ddsdde: Vec<f64>,
    dfgrd0: [f64; 9],
    dfgrd1: [f64; 9],
    pnewdt: f64,
}

impl Call {
    fn basalt() -> Call {
        let p = Params::preset("basalt").unwrap();
        let m = Material::new(p.clone()).unwrap();
        let mut f1 = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        f1[0] = 0.999;
        Call {
            props: p.to_props().to_vec(),
            // the material's state and the status slot (`tr_umat_nstatv`)
            statev: vec![0.0; m.state_len() + 1],
            stress: vec![f64::from_bits(SENTINEL); 6],
            ddsdde: vec![f64::from_bits(SENTINEL); 36],
            dfgrd0: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            dfgrd1: f1,
            pnewdt: 1e36,
        }
    }

    /// Calls `umat_` with these arrays and the given DDSDDT (every other optional pointer
    /// NULL).
    fn run(&mut self, ddsddt: *mut f64) {
        // SAFETY: every pointer is NULL or valid for its documented extent.
        unsafe {
            common::call_umat(&common::UmatArgs {
                stress: self.stress.as_mut_ptr(),
                statev: self.statev.as_mut_ptr(),
                ddsdde: self.ddsdde.as_mut_ptr(),
                ddsddt,
                dtime: 1e-7,
                ntens: 6,
                nstatv: self.statev.len() as i32,
                props: &self.props,
                pnewdt: &mut self.pnewdt,
                dfgrd0: self.dfgrd0.as_ptr(),
                dfgrd1: self.dfgrd1.as_ptr(),
                ..Default::default()
            });
        }
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Finding 1: a misaligned DDSDDT was checked only after STRESS, STATEV and DDSDDE had been
/// written, so the call reported an error (stderr, PNEWDT 0.5) with its outputs written.
/// Every array is now checked before the commit; only the status slot reports the error.
#[test]
fn regression_misaligned_ddsddt_left_outputs_written_under_an_error() {
    let mut c = Call::basalt();
    let mut ddsddt = Unaligned::new(6, 1, f64::from_bits(SENTINEL));
    let (stress0, statev0, ddsdde0) = (bits(&c.stress), bits(&c.statev), bits(&c.ddsdde));
    c.run(ddsddt.ptr());
    assert_eq!(bits(&c.stress), stress0, "STRESS written on error");
    // the material's state untouched; the status slot (the last) holds the error code
    let n = c.statev.len() - 1;
    assert_eq!(
        bits(&c.statev[..n]),
        statev0[..n],
        "STATEV written on error"
    );
    assert_eq!(
        c.statev[n],
        tonge_ramesh::capi::TrStatus::TR_ERR_INVALID_ARGUMENT as i32 as f64,
        "status slot"
    );
    assert_eq!(bits(&c.ddsdde), ddsdde0, "DDSDDE written on error");
    assert_eq!(ddsddt.bits(), vec![SENTINEL; 6], "DDSDDT written on error");
    assert!(c.pnewdt < 1.0, "PNEWDT {}", c.pnewdt);

    // The same call with an aligned DDSDDT succeeds and zeroes it.
    let mut c = Call::basalt();
    let mut ddsddt = Unaligned::new(6, 0, f64::from_bits(SENTINEL));
    c.run(ddsddt.ptr());
    assert!(c.stress.iter().all(|v| v.is_finite()) && c.stress[0] < 0.0);
    assert!(c.ddsdde.iter().all(|v| v.is_finite()));
    assert_eq!(ddsddt.bits(), vec![0.0f64.to_bits(); 6]);
    assert_eq!(c.pnewdt, 1e36);
}

/// Finding 2: `vumat_` over more than 64 points (its chunk) of a material with an empty state
/// (damage and heating off) sliced the state array past its end at the second chunk: a
/// panic, caught at the boundary, that left points 65 on with their old stress. Every point
/// is now updated.
#[test]
fn regression_vumat_empty_state_past_the_first_chunk_panicked() {
    let mut p = Params::preset("basalt").unwrap();
    p.set("damage_model", 0.0).unwrap();
    p.set("heating", 0.0).unwrap();
    let props = p.to_props();
    assert_eq!(Material::new(p).unwrap().state_len(), 0);
    let nb = 65usize;
    let dt = 1e-7;
    // F11 = 0.999 at every point, component-major (nblock, 9); the old F is the identity.
    let mut fold = vec![0.0; nb * 9];
    let mut fnew = vec![0.0; nb * 9];
    for k in 0..nb {
        for c in 0..3 {
            fold[k + nb * c] = 1.0;
            fnew[k + nb * c] = if c == 0 { 0.999 } else { 1.0 };
        }
    }
    let stress_old = vec![0.0; nb * 6];
    let mut stress_new = vec![f64::from_bits(SENTINEL); nb * 6];
    // the material's state is empty: the state holds the status slot alone (nstatev = 1)
    let state_old = vec![0.0; nb];
    let mut state_new = vec![f64::from_bits(SENTINEL); nb];
    // SAFETY: every pointer is NULL or valid for its documented extent.
    unsafe {
        common::call_vumat(&common::VumatArgs {
            nblock: nb as i32,
            nshr: 3,
            nstatev: 1,
            props: &props,
            dt,
            defgrad_old: fold.as_ptr(),
            defgrad_new: fnew.as_ptr(),
            stress_old: stress_old.as_ptr(),
            state_old: state_old.as_ptr(),
            ener_intern_old: ptr::null(),
            ener_inelas_old: ptr::null(),
            stress_new: stress_new.as_mut_ptr(),
            state_new: state_new.as_mut_ptr(),
            ener_intern_new: ptr::null_mut(),
            ener_inelas_new: ptr::null_mut(),
        });
    }
    let s11 = |k: usize| stress_new[k];
    assert!(s11(0) < 0.0 && s11(0).is_finite(), "point 1: {:e}", s11(0));
    for k in 0..nb {
        assert_eq!(
            s11(k).to_bits(),
            s11(0).to_bits(),
            "point {} not updated",
            k + 1
        );
    }
    assert!(
        state_new.iter().all(|&x| x == 0.0),
        "status slots {state_new:?}"
    );
}

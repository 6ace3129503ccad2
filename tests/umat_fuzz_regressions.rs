//! Regression tests of what `fuzz/fuzz_targets/umat_boundary.rs` found at the Abaqus
//! boundary (docs/hard-cases.md, "Fuzzing"): each test replays the argument pattern of one
//! finding through `umat_`/`vumat_` and checks the invariant it broke.

use std::ptr;

use tonge_ramesh::umat::umat_;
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
            statev: vec![0.0; m.state_len()],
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
        let (ntens, ndi, nshr) = (6, 3, 3);
        let nstatv = self.statev.len() as i32;
        let nprops = self.props.len() as i32;
        let dtime = 1e-7;
        // SAFETY: every pointer is NULL or valid for its documented extent.
        unsafe {
            umat_(
                self.stress.as_mut_ptr(),
                self.statev.as_mut_ptr(),
                self.ddsdde.as_mut_ptr(),
                ptr::null_mut(),
                ptr::null_mut(),
                ptr::null_mut(),
                ptr::null_mut(),
                ddsddt,
                ptr::null_mut(),
                ptr::null_mut(),
                ptr::null(),
                ptr::null(),
                ptr::null(),
                &dtime,
                ptr::null_mut(),
                ptr::null(),
                ptr::null(),
                ptr::null(),
                ptr::null(),
                &ndi,
                &nshr,
                &ntens,
                &nstatv,
                self.props.as_ptr(),
                &nprops,
                ptr::null(),
                ptr::null(),
                &mut self.pnewdt,
                ptr::null(),
                self.dfgrd0.as_ptr(),
                self.dfgrd1.as_ptr(),
                ptr::null(),
                ptr::null(),
                ptr::null(),
                ptr::null(),
                ptr::null(),
                ptr::null(),
                0,
            );
        }
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Finding 1: a misaligned DDSDDT was checked only after STRESS, STATEV and DDSDDE had been
/// written, so the call reported an error (stderr, PNEWDT 0.5) with its outputs written.
/// Every array is now checked before the commit.
#[test]
fn regression_misaligned_ddsddt_left_outputs_written_under_an_error() {
    let mut c = Call::basalt();
    let mut ddsddt = Unaligned::new(6, 1, f64::from_bits(SENTINEL));
    let (stress0, statev0, ddsdde0) = (bits(&c.stress), bits(&c.statev), bits(&c.ddsdde));
    c.run(ddsddt.ptr());
    assert_eq!(bits(&c.stress), stress0, "STRESS written on error");
    assert_eq!(bits(&c.statev), statev0, "STATEV written on error");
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

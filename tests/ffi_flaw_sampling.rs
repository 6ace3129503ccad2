//! Flaw sampling through the C ABI (`tr_material_state_init_sampled`, `tr_point_seed`);
//! `umat_`'s sampling (volume CELENT³) is tested in tests/umat_vumat.rs.

use std::os::raw::c_int;
use std::ptr::{null, null_mut};

use tonge_ramesh::capi::{
    tr_material_free, tr_material_new, tr_material_state_init_sampled, tr_point_seed, TrStatus,
};
use tonge_ramesh::sampling::point_seed;
use tonge_ramesh::{Material, Params};

/// The C function writes exactly what `Material::init_state_sampled` writes; bad volumes and
/// sizes are refused with the documented codes and leave the state untouched.
#[test]
fn c_init_sampled_is_the_library_realisation() {
    let mut p = Params::preset("basalt").unwrap();
    p.set("flaw_sampling", 1.0).unwrap();
    let props = p.to_props();
    let m = Material::new(p).unwrap();
    let ns = m.state_len();
    let mut h = null_mut();
    // SAFETY: props valid for its length; h receives the handle; no message buffer.
    let rc = unsafe { tr_material_new(props.as_ptr(), props.len(), &mut h, null_mut(), 0) };
    assert_eq!(rc, TrStatus::TR_OK as c_int);
    let mut want = vec![0.0; ns];
    m.init_state_sampled(&mut want, 1e-9, 99).unwrap();
    let mut got = vec![0.0; ns];
    // SAFETY: live handle, state valid for ns writes.
    let rc = unsafe { tr_material_state_init_sampled(h, got.as_mut_ptr(), ns, 1e-9, 99) };
    assert_eq!(rc, TrStatus::TR_OK as c_int);
    assert_eq!(got, want);
    let mut s = vec![3.0; ns];
    for v in [0.0, -1e-9, f64::NAN] {
        // SAFETY: as above.
        let rc = unsafe { tr_material_state_init_sampled(h, s.as_mut_ptr(), ns, v, 1) };
        assert_eq!(rc, TrStatus::TR_ERR_INVALID_ARGUMENT as c_int);
    }
    // SAFETY: as above, with a length one short.
    let rc = unsafe { tr_material_state_init_sampled(h, s.as_mut_ptr(), ns - 1, 1e-9, 1) };
    assert_eq!(rc, TrStatus::TR_ERR_WRONG_SIZE as c_int);
    assert!(s.iter().all(|&x| x == 3.0));
    // SAFETY: NULL handle is refused, not dereferenced.
    let rc = unsafe { tr_material_state_init_sampled(null(), s.as_mut_ptr(), ns, 1e-9, 1) };
    assert_eq!(rc, TrStatus::TR_ERR_NULL_POINTER as c_int);
    // SAFETY: the live handle, freed once.
    unsafe { tr_material_free(h) };
    assert_eq!(tr_point_seed(3, 4), point_seed(3, 4));
}

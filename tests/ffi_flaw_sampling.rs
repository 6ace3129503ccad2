//! Flaw sampling through the C ABI (`tr_material_state_init_sampled`, `tr_point_seed`) and
//! through `umat_` (volume CELENT³, sampled on the first increment).

use std::os::raw::c_int;
use std::ptr::{null, null_mut};

use tonge_ramesh::capi::{
    tr_material_free, tr_material_new, tr_material_state_init_sampled, tr_point_seed, TrStatus,
};
use tonge_ramesh::sampling::point_seed;
use tonge_ramesh::umat::umat_;
use tonge_ramesh::{Material, Params};

fn params() -> Params {
    let mut p = Params::preset("basalt").unwrap();
    p.set("flaw_sampling", 1.0).unwrap();
    p
}

/// The C function writes exactly what `Material::init_state_sampled` writes; bad volumes and
/// sizes are refused with the documented codes and leave the state untouched.
#[test]
fn c_init_sampled_is_the_library_realisation() {
    let p = params();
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

/// `umat_` with flaw sampling: the first increment samples the point with V = CELENT³ and
/// seed point_seed(0, NOEL·64 + NPT); the next increment keeps the realisation; without
/// CELENT the call fails and leaves STATEV as it was.
#[test]
fn umat_samples_with_celent_cubed() {
    let p = params();
    let props = p.to_props();
    let m = Material::new(p).unwrap();
    let ns = m.state_len();
    let nstatv = tonge_ramesh::umat::umat_nstatv(&m) as c_int;
    let (ndi, nshr, ntens, nprops) = (3 as c_int, 3 as c_int, 6 as c_int, props.len() as c_int);
    let (noel, npt) = (12 as c_int, 3 as c_int);
    let celent = 2e-3;
    let dt = 1e-7;
    let mut statev = vec![0.0; nstatv as usize];
    let call = |statev: &mut [f64], f1: [f64; 9], celent: *const f64| {
        let (mut stress, mut ddsdde) = ([0.0; 6], [0.0; 36]);
        let (mut sse, mut spd, mut pnewdt) = (0.0, 0.0, 1e30);
        let f0 = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        // SAFETY: every array has its documented extent or is NULL where it may be.
        unsafe {
            umat_(
                stress.as_mut_ptr(),
                statev.as_mut_ptr(),
                ddsdde.as_mut_ptr(),
                &mut sse,
                &mut spd,
                null_mut(),
                null_mut(),
                null_mut(),
                null_mut(),
                null_mut(),
                null(),
                null(),
                null(),
                &dt,
                null_mut(),
                null(),
                null(),
                null(),
                null(),
                &ndi,
                &nshr,
                &ntens,
                &nstatv,
                props.as_ptr(),
                &nprops,
                null(),
                null(),
                &mut pnewdt,
                celent,
                f0.as_ptr(),
                f1.as_ptr(),
                &noel,
                &npt,
                null(),
                null(),
                null(),
                null(),
                0,
            );
        }
        pnewdt
    };
    let f1 = [0.9999, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    // Without CELENT: an error (PNEWDT lowered), the library's part of STATEV still zero.
    assert!(call(&mut statev, f1, null()) <= 0.5);
    assert!(statev[..ns].iter().all(|&x| x == 0.0));
    call(&mut statev, f1, &celent);
    let mut want = vec![0.0; ns];
    m.init_state_sampled(
        &mut want,
        celent * celent * celent,
        point_seed(0, 12 * 64 + 3),
    )
    .unwrap();
    let lay = m.layout();
    let (iv, iw, nb) = (
        lay.flaw_volume.unwrap(),
        lay.flaw_densities.unwrap(),
        lay.num_bins,
    );
    assert_eq!(statev[iv], celent * celent * celent);
    assert_eq!(statev[iw..iw + 2 * nb], want[iw..iw + 2 * nb]);
    let kept = statev[iv..ns].to_vec();
    let f2 = [0.9998, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    call(&mut statev, f2, &celent);
    assert_eq!(statev[iv..ns], kept[..]);
}

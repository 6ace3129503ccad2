//! The C ABI (`tr_*`): thin adapters over the Rust core, declared in `include/tonge_ramesh.h`
//! (generated from this file by cbindgen) and described in `docs/c-api.md`.
//!
//! Every entry point checks its pointers, sizes, alignment and finiteness, calls the core
//! inside `catch_unwind`, and returns a [`TrStatus`] code as `int`. No panic crosses the ABI,
//! there is no global mutable state, and on any error the caller's stress and state are left
//! untouched. Strings returned by the library are static or owned by the material handle;
//! messages are copied into caller buffers, truncated and always NUL-terminated.
//!
//! Conventions: SI units; deformation gradients row-major (`f[3*i+j]` = F_ij); Cauchy stress,
//! tension positive, Voigt order 11, 22, 33, 12, 13, 23; the flat property array is
//! [`PROPERTIES`](crate::PROPERTIES) in order.

use std::ffi::{c_char, c_int, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use super::boundary::{fail, guarded, status_code, write_msg, Fail};
use super::pointers::{c_str, check_ptr, overlaps, slice, slice_mut, StridedView};
use super::prop_strings::{property_str, Field};
use super::status::{code_of, error_info, fail_pnewdt, status_of, step_info};
use crate::batch::{update_batch, BatchArrays, BatchReport, Strided, StridedMut, Strides};
use crate::material::{Material, StepInfo, StrainMeasure, UpdateError, UpdateErrorKind};
use crate::numfmt::plain;
use crate::params::{idx, property_index, ParamError, Params};

/// Version of this ABI; bumped on any incompatible change of a signature, struct or code.
pub const TR_ABI_VERSION: u32 = 2;

/// Size of `TrStepInfo.message` in bytes, NUL included.
pub const TR_MESSAGE_LEN: usize = 256;

/// Status codes returned by every `int` function of the ABI. Non-negative: the call did its
/// work; negative: nothing was written to the caller's stress or state.
#[repr(C)]
#[allow(non_camel_case_types)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrStatus {
    /// Success; the increment met its accuracy targets.
    TR_OK = 0,
    /// Success, but the evaluation cap was hit: the result is usable; retry with a step
    /// scaled by `pnewdt` for accuracy.
    TR_UNRELIABLE = 1,
    /// A required pointer was NULL.
    TR_ERR_NULL_POINTER = -1,
    /// An array length does not match what the material needs (props, state, strides).
    TR_ERR_WRONG_SIZE = -2,
    /// A property value is out of range, or an unknown preset name.
    TR_ERR_INVALID_PARAMETER = -3,
    /// A NaN or infinity in the input (F, state, dt, props).
    TR_ERR_NON_FINITE = -4,
    /// Non-physical input: det F <= 0, compression beyond the EOS cap, negative temperature
    /// or wing length.
    TR_ERR_NON_PHYSICAL = -5,
    /// The increment could not be integrated (e.g. the self-consistent solve broke down):
    /// retry with a step scaled by `pnewdt`.
    TR_ERR_INTEGRATION = -6,
    /// An internal panic was caught (a bug: please report it with the inputs).
    TR_ERR_PANIC = -7,
    /// Another malformed argument: dt < 0, misaligned or overlapping arrays, unknown name.
    TR_ERR_INVALID_ARGUMENT = -8,
}

use TrStatus::*;

/// Report of one material-point increment.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct TrStepInfo {
    /// `TR_OK`, `TR_UNRELIABLE`, or the negative error code of this point.
    pub status: c_int,
    /// 1 when the point failed during this increment, else 0.
    pub failed_now: c_int,
    /// Accepted damage sub-steps.
    pub substeps: u32,
    /// Growth-rate evaluations.
    pub evaluations: u32,
    /// Suggested ratio new/old time step (Abaqus PNEWDT): 1, or < 1 to request a cut-back
    /// (also set on errors: 0.5, or 1 where a smaller step cannot help).
    pub pnewdt: f64,
    /// Longitudinal wave speed at the end of the increment [m/s] (for the host's CFL).
    pub wave_speed: f64,
    /// Energy dissipated by damage in this increment, per reference volume [J/m^3].
    pub dissipated_energy: f64,
    /// Specific stored energy W/rho0 at the end of the increment [J/kg].
    pub stored_energy: f64,
    /// Undamaged pressure P0 at the end of the increment (Pa).
    pub pressure0: f64,
    /// Empty on success; on error a NUL-terminated message naming the quantity and value.
    pub message: [c_char; TR_MESSAGE_LEN],
}

/// An immutable material: validated parameters, flaw bins, derived constants and the names
/// of its state slots. Create with `tr_material_new`, release with `tr_material_free`; any
/// number of threads may use one handle at once.
pub struct TrMaterial {
    material: Material,
    state_names: Vec<CString>,
    state_units: Vec<CString>,
    state_descriptions: Vec<CString>,
    unused: Vec<usize>,
}

/// A read-only strided array of doubles: component `c` of point `p` is
/// `data[p * point_stride + c * component_stride]`; `len` is the number of doubles that may
/// be read from `data`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct TrStrided {
    /// First element.
    pub data: *const f64,
    /// Number of doubles readable from `data`.
    pub len: usize,
    /// Distance between consecutive points, in doubles.
    pub point_stride: usize,
    /// Distance between consecutive components of one point, in doubles.
    pub component_stride: usize,
}

/// A writable strided array of doubles: the fields mean what they mean in `TrStrided`, and
/// every double addressed may be written.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct TrStridedMut {
    /// First element.
    pub data: *mut f64,
    /// Doubles addressable from `data`, each read and written.
    pub len: usize,
    /// As in `TrStrided`.
    pub point_stride: usize,
    /// As in `TrStrided`.
    pub component_stride: usize,
}

impl TrStrided {
    /// Pointer, length and strides (the pointer is only ever read through).
    fn parts(&self) -> (*mut f64, usize, Strides) {
        let s = Strides::new(self.point_stride, self.component_stride);
        (self.data.cast_mut(), self.len, s)
    }
}

impl TrStridedMut {
    /// Pointer, length and strides.
    fn parts(&self) -> (*mut f64, usize, Strides) {
        (
            self.data,
            self.len,
            Strides::new(self.point_stride, self.component_stride),
        )
    }
}

/// Outcome of `tr_material_update_batch`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct TrBatchReport {
    /// Worst status: the first failing point's error code if any point failed, else
    /// `TR_UNRELIABLE` if any point was unreliable, else `TR_OK` (same as the return value).
    pub status: c_int,
    /// Points updated (reliable or unreliable).
    pub updated: usize,
    /// Points updated but unreliable.
    pub unreliable: usize,
    /// Points that could not be updated (their stress and state are untouched).
    pub failed: usize,
    /// Index of the first point that could not be updated, or `SIZE_MAX` when none.
    pub first_failed: usize,
    /// Smallest step-cut factor over all points (1 when every point was reliable).
    pub min_pnewdt: f64,
    /// Largest longitudinal wave speed over the updated points [m/s].
    pub max_wave_speed: f64,
}

// ---------------------------------------------------------------------------------------
// Boundary helpers of the tr_* functions (the shared ones are in `boundary` and `pointers`).

/// The failure of a parameter error: `TR_ERR_NON_FINITE` for a non-finite property value,
/// else `TR_ERR_INVALID_PARAMETER`.
fn param_fail(e: ParamError) -> Fail {
    let code = if property_index(&e.field).is_some() && !e.value.is_finite() {
        TR_ERR_NON_FINITE
    } else {
        TR_ERR_INVALID_PARAMETER
    };
    fail(code, e.message)
}

/// Refuses an array argument `what` of `len` values (passed as `len_name`) where the call
/// needs `want`.
fn check_len(what: &str, want: usize, len_name: &str, len: usize) -> Result<(), Fail> {
    if len == want {
        return Ok(());
    }
    Err(fail(
        TR_ERR_WRONG_SIZE,
        format!("{what} must hold {want} values, got {len_name} = {len}"),
    ))
}

/// Borrows the material behind a handle.
///
/// # Safety
/// `m` must be NULL or a live handle from `tr_material_new`.
unsafe fn material<'a>(m: *const TrMaterial) -> Result<&'a TrMaterial, Fail> {
    // SAFETY: a non-NULL `m` is a live, immutable handle (caller's contract).
    unsafe { m.as_ref() }.ok_or_else(|| fail(TR_ERR_NULL_POINTER, "material handle is NULL"))
}

// ---------------------------------------------------------------------------------------
// Library and property table.

/// The ABI version of the loaded library (compare with `TR_ABI_VERSION` of the header).
#[no_mangle]
pub extern "C" fn tr_abi_version() -> u32 {
    TR_ABI_VERSION
}

/// A static, NUL-terminated description of a status code ("unknown status code" for a value
/// that is not a `TrStatus`); never NULL.
#[no_mangle]
pub extern "C" fn tr_status_str(code: c_int) -> *const c_char {
    let s: &'static CStr = match code {
        0 => c"ok",
        1 => c"unreliable: accuracy cap hit, result usable, retry with a step scaled by pnewdt",
        -1 => c"NULL pointer argument",
        -2 => c"wrong array size",
        -3 => c"invalid parameter",
        -4 => c"non-finite input (NaN or infinity)",
        -5 => c"non-physical input (det F <= 0, compression beyond the EOS cap, ...)",
        -6 => c"increment could not be integrated: retry with a step scaled by pnewdt",
        -7 => c"internal panic (a bug in the library)",
        -8 => c"invalid argument",
        _ => c"unknown status code",
    };
    s.as_ptr()
}

/// Number of properties in the flat property array (`props`).
#[no_mangle]
pub extern "C" fn tr_props_len() -> usize {
    idx::COUNT
}

/// Static NUL-terminated snake_case name of property `i`, or NULL when `i >= tr_props_len()`.
#[no_mangle]
pub extern "C" fn tr_prop_name(i: usize) -> *const c_char {
    property_str(Field::Name, i)
}

/// Static NUL-terminated SI unit of property `i` ("-" for dimensionless), or NULL past the
/// end.
#[no_mangle]
pub extern "C" fn tr_prop_unit(i: usize) -> *const c_char {
    property_str(Field::Unit, i)
}

/// Static NUL-terminated description of property `i` (with its symbol in the paper), or NULL
/// past the end.
#[no_mangle]
pub extern "C" fn tr_prop_description(i: usize) -> *const c_char {
    property_str(Field::Description, i)
}

/// Finds a property by name and writes its index to `*index`.
/// Returns `TR_OK`, `TR_ERR_NULL_POINTER` or `TR_ERR_INVALID_ARGUMENT` (unknown name).
///
/// # Safety
/// `name` must be NULL or NUL-terminated; `index` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn tr_prop_index(name: *const c_char, index: *mut usize) -> c_int {
    let r = guarded(|| {
        // SAFETY: `name` is NULL or NUL-terminated (contract above).
        let name = unsafe { c_str(name, "name") }?;
        if index.is_null() {
            return Err(fail(TR_ERR_NULL_POINTER, "index is NULL"));
        }
        let i = property_index(name).ok_or_else(|| {
            fail(
                TR_ERR_INVALID_ARGUMENT,
                format!("unknown property `{name}`"),
            )
        })?;
        // SAFETY: non-NULL and writable (contract above).
        unsafe { index.write_unaligned(i) };
        Ok(())
    });
    status_code(r)
}

/// Fills `props[0..len]` with the preset `name` (`"basalt"` or `"pyrex"`, case-insensitive).
/// `len` must equal `tr_props_len()`. Returns `TR_OK`, `TR_ERR_NULL_POINTER`,
/// `TR_ERR_WRONG_SIZE` or `TR_ERR_INVALID_PARAMETER` (unknown preset); `props` is written
/// only on success.
///
/// # Safety
/// `name` must be NULL or NUL-terminated; `props` NULL or valid for `len` writes.
#[no_mangle]
pub unsafe extern "C" fn tr_props_preset(
    name: *const c_char,
    props: *mut f64,
    len: usize,
) -> c_int {
    let r = guarded(|| {
        // SAFETY: `name` is NULL or NUL-terminated (contract above).
        let name = unsafe { c_str(name, "name") }?;
        check_ptr(props, len, "props", false)?;
        check_len("props", idx::COUNT, "len", len)?;
        let p = Params::preset(name).ok_or_else(|| {
            fail(
                TR_ERR_INVALID_PARAMETER,
                format!("unknown preset `{name}` (known: basalt, pyrex)"),
            )
        })?;
        // SAFETY: checked non-NULL and aligned; valid for `len` writes (contract above).
        unsafe { slice_mut(props, len) }.copy_from_slice(&p.to_props());
        Ok(())
    });
    status_code(r)
}

// ---------------------------------------------------------------------------------------
// Materials.

/// Validates `props[0..len]` (`len` = `tr_props_len()`), builds the flaw bins and constants,
/// and writes a new handle to `*out`. On error `*out` is left unchanged and `msg` (when not
/// NULL and `msg_len > 0`) receives a message naming the field and value; on success `msg`
/// receives an empty string.
/// Returns `TR_OK`, `TR_ERR_NULL_POINTER`, `TR_ERR_WRONG_SIZE`, `TR_ERR_NON_FINITE`,
/// `TR_ERR_INVALID_PARAMETER`, `TR_ERR_INVALID_ARGUMENT` or `TR_ERR_PANIC`.
///
/// # Safety
/// `props` must be NULL or valid for `len` reads; `out` NULL or writable; `msg` NULL or valid
/// for `msg_len` bytes.
#[no_mangle]
pub unsafe extern "C" fn tr_material_new(
    props: *const f64,
    len: usize,
    out: *mut *mut TrMaterial,
    msg: *mut c_char,
    msg_len: usize,
) -> c_int {
    let r = guarded(|| {
        check_ptr(props, len, "props", false)?;
        if out.is_null() {
            return Err(fail(TR_ERR_NULL_POINTER, "out is NULL"));
        }
        check_len("props", idx::COUNT, "len", len)?;
        // SAFETY: checked non-NULL and aligned; valid for `len` reads (contract above).
        let props = unsafe { slice(props, len) };
        let params = Params::from_props(props).map_err(param_fail)?;
        let material = Material::new(params).map_err(param_fail)?;
        let handle = Box::new(TrMaterial::new(material)?);
        // SAFETY: `out` is non-NULL and writable (contract above).
        unsafe { out.write_unaligned(Box::into_raw(handle)) };
        Ok(())
    });
    let (code, text) = match r {
        Ok(()) => (TR_OK, String::new()),
        Err(f) => (f.code, f.message),
    };
    // SAFETY: `msg` is NULL or valid for `msg_len` bytes (contract above).
    unsafe { write_msg(msg, msg_len, &text) };
    code as c_int
}

impl TrMaterial {
    fn new(material: Material) -> Result<TrMaterial, Fail> {
        let cstring =
            |s: &str| CString::new(s).map_err(|_| fail(TR_ERR_PANIC, format!("NUL inside `{s}`")));
        let slots = &material.layout().slots;
        let unused = material
            .params()
            .unused_properties()
            .iter()
            .filter_map(|n| property_index(n))
            .collect();
        Ok(TrMaterial {
            state_names: slots
                .iter()
                .map(|s| cstring(&s.name))
                .collect::<Result<_, _>>()?,
            state_units: slots
                .iter()
                .map(|s| cstring(s.unit))
                .collect::<Result<_, _>>()?,
            state_descriptions: slots
                .iter()
                .map(|s| cstring(s.description))
                .collect::<Result<_, _>>()?,
            unused,
            material,
        })
    }

    /// The Rust material behind the handle.
    pub fn material(&self) -> &Material {
        &self.material
    }
}

/// Releases a handle; `tr_material_free(NULL)` does nothing.
///
/// # Safety
/// `m` must be NULL or a handle from `tr_material_new` not yet freed and no longer in use by
/// any thread.
#[no_mangle]
pub unsafe extern "C" fn tr_material_free(m: *mut TrMaterial) {
    if m.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `m` came from `Box::into_raw` in `tr_material_new` and is freed once
        // (contract above).
        drop(unsafe { Box::from_raw(m) });
    }));
}

/// Number of doubles in one point's state (0 for a NULL handle).
///
/// # Safety
/// `m` must be NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn tr_material_state_len(m: *const TrMaterial) -> usize {
    // SAFETY: NULL or a live handle (contract above).
    let r = guarded(|| unsafe { material(m) }.map(|m| m.material.state_len()));
    r.unwrap_or(0)
}

fn state_str(m: *const TrMaterial, i: usize, pick: fn(&TrMaterial) -> &[CString]) -> *const c_char {
    // SAFETY: the callers pass NULL or a live handle (their contract).
    let r = guarded(|| unsafe { material(m) }.map(|m| pick(m).get(i).map(|s| s.as_ptr())));
    r.ok().flatten().unwrap_or(std::ptr::null())
}

/// NUL-terminated name of state slot `i` (e.g. `temperature`, `damage`, `wing_length_3`),
/// owned by the handle (valid until `tr_material_free`); NULL past the end or for a NULL
/// handle.
///
/// # Safety
/// `m` must be NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn tr_material_state_name(m: *const TrMaterial, i: usize) -> *const c_char {
    state_str(m, i, |m| &m.state_names)
}

/// NUL-terminated SI unit of state slot `i`, owned by the handle; NULL past the end.
///
/// # Safety
/// `m` must be NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn tr_material_state_unit(m: *const TrMaterial, i: usize) -> *const c_char {
    state_str(m, i, |m| &m.state_units)
}

/// NUL-terminated description of state slot `i`, owned by the handle; NULL past the end.
///
/// # Safety
/// `m` must be NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn tr_material_state_description(
    m: *const TrMaterial,
    i: usize,
) -> *const c_char {
    state_str(m, i, |m| &m.state_descriptions)
}

/// Finds a state slot by name and writes its offset to `*index`.
/// Returns `TR_OK`, `TR_ERR_NULL_POINTER` or `TR_ERR_INVALID_ARGUMENT` (no such slot with
/// these physics switches).
///
/// # Safety
/// `m` must be NULL or a live handle; `name` NULL or NUL-terminated; `index` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn tr_material_state_index(
    m: *const TrMaterial,
    name: *const c_char,
    index: *mut usize,
) -> c_int {
    let r = guarded(|| {
        // SAFETY: NULL or a live handle (contract above).
        let m = unsafe { material(m) }?;
        // SAFETY: NULL or NUL-terminated (contract above).
        let name = unsafe { c_str(name, "name") }?;
        if index.is_null() {
            return Err(fail(TR_ERR_NULL_POINTER, "index is NULL"));
        }
        let i = m
            .material
            .layout()
            .offset(name)
            .ok_or_else(|| fail(TR_ERR_INVALID_ARGUMENT, format!("no state slot `{name}`")))?;
        // SAFETY: non-NULL and writable (contract above).
        unsafe { index.write_unaligned(i) };
        Ok(())
    });
    status_code(r)
}

/// Static name of the `i`-th property that this material's physics switches make irrelevant
/// (changing it changes nothing), or NULL past the end or for a NULL handle.
///
/// # Safety
/// `m` must be NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn tr_material_unused_prop(m: *const TrMaterial, i: usize) -> *const c_char {
    // SAFETY: NULL or a live handle (contract above).
    let r = guarded(|| unsafe { material(m) }.map(|m| m.unused.get(i).copied()));
    match r {
        Ok(Some(k)) => tr_prop_name(k),
        _ => std::ptr::null(),
    }
}

/// Writes the initial state (temperature = `initial_temperature`, damage, flags and wing
/// lengths 0) into `state[0..len]`; `len` must equal `tr_material_state_len(m)` (`state` may
/// be NULL when both are 0). Returns `TR_OK`, `TR_ERR_NULL_POINTER`, `TR_ERR_WRONG_SIZE` or
/// `TR_ERR_INVALID_ARGUMENT`.
///
/// # Safety
/// `m` must be NULL or a live handle; `state` NULL or valid for `len` writes.
#[no_mangle]
pub unsafe extern "C" fn tr_material_state_init(
    m: *const TrMaterial,
    state: *mut f64,
    len: usize,
) -> c_int {
    // SAFETY: forwarded contract (above).
    unsafe { init_with(m, state, len, |m, s| m.init_state(s)) }
}

/// The checks of `tr_material_state_init` (handle, pointer, length), then `init` on the
/// state; the status code of the outcome.
///
/// # Safety
/// As `tr_material_state_init`.
unsafe fn init_with(
    m: *const TrMaterial,
    state: *mut f64,
    len: usize,
    init: impl FnOnce(&Material, &mut [f64]) -> Result<(), UpdateError>,
) -> c_int {
    let r = guarded(|| {
        // SAFETY: NULL or a live handle (caller's contract).
        let m = unsafe { material(m) }?;
        check_ptr(state, len, "state", true)?;
        let ns = m.material.state_len();
        check_len("state", ns, "len", len)?;
        // SAFETY: checked; valid for `len` writes and not aliased (caller's contract).
        let state = unsafe { slice_mut(state, len) };
        init(&m.material, state).map_err(Fail::from)
    });
    status_code(r)
}

/// Writes the initial state of a point of volume `volume` (m^3) with its own flaw
/// realisation drawn from `seed` (`flaw_sampling` = 1, EXTENSIONS_SPEC E2.3): as
/// `tr_material_state_init`, and per flaw bin k (largest flaws first) a count
/// n_k ~ Poisson(w_k volume) from the SplitMix64 stream of `seed`, stored as the density
/// n_k/volume (`flaw_density_k`) with its wing-length cap (`wing_cap_k`) and the volume
/// (`flaw_volume`). The same seed and volume give the same state, bit for bit, on every
/// platform; derive per-point seeds with `tr_point_seed`. A state of a sampling material
/// that was initialised by `tr_material_state_init` has flaw_volume = 0 and its update
/// fails with `TR_ERR_INVALID_ARGUMENT` until it is sampled. Returns `TR_OK`,
/// `TR_ERR_NULL_POINTER`, `TR_ERR_WRONG_SIZE` or `TR_ERR_INVALID_ARGUMENT` (volume not
/// finite and > 0, or `flaw_sampling` = 0 or damage off); on error `state` is untouched.
///
/// # Safety
/// `m` must be NULL or a live handle; `state` NULL or valid for `len` writes.
#[no_mangle]
pub unsafe extern "C" fn tr_material_state_init_sampled(
    m: *const TrMaterial,
    state: *mut f64,
    len: usize,
    volume: f64,
    seed: u64,
) -> c_int {
    // SAFETY: forwarded contract (above).
    unsafe { init_with(m, state, len, |m, s| m.init_state_sampled(s, volume, seed)) }
}

/// The seed of one point for `tr_material_state_init_sampled` from a global seed and a
/// persistent point id (a particle index, or element x 64 + integration point): the same
/// pair always gives the same seed, independent of order and threading. Never fails.
#[no_mangle]
pub extern "C" fn tr_point_seed(global: u64, id: u64) -> u64 {
    crate::sampling::point_seed(global, id)
}

/// Advances one material point over an increment of `dt` seconds from the deformation
/// gradient `f0` to `f1` (9 doubles each, row-major). On success writes the Cauchy stress
/// (`stress`, 6 doubles, Voigt 11, 22, 33, 12, 13, 23, Pa, tension positive) and the state
/// (`state[0..state_len]`, updated in place) and returns `TR_OK` or `TR_UNRELIABLE`. On
/// error neither is written. `info`, when not NULL, always receives the report (status,
/// step-cut factor, message). `state` and `stress` must not overlap.
///
/// # Safety
/// `m` must be NULL or a live handle; `f0`, `f1` NULL or valid for 9 reads; `stress` NULL or
/// valid for 6 writes; `state` NULL or valid for `state_len` reads and writes and not written
/// by another thread during the call; `info` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn tr_material_update(
    m: *const TrMaterial,
    dt: f64,
    f0: *const f64,
    f1: *const f64,
    stress: *mut f64,
    state: *mut f64,
    state_len: usize,
    info: *mut TrStepInfo,
) -> c_int {
    // SAFETY: forwarded contract, no tangent.
    unsafe { update_one(m, dt, [f0, f1], stress, state, state_len, None, info) }
}

/// `tr_material_update` that also writes the algorithmic tangent of the increment, for
/// hosts that solve equilibrium by Newton's method: `tangent` (36 doubles, row-major)
/// receives `tangent[6*i + j]` = d sigma_i / d eps_j in Pa, Voigt 11, 22, 33, 12, 13, 23,
/// with engineering shear strains, where the strain perturbation d eps (symmetric) enters the
/// end-of-increment deformation gradient as `(I + d eps) f1` (a strain increment of the
/// current configuration, Abaqus's DDSDDE convention). It is the derivative of the whole
/// update, damage growth included, with the start-of-increment state held fixed: central
/// differences in the six strain directions (step 1e-8), so the call costs about 13 updates.
/// The matrix is not symmetrised (damage growth makes it unsymmetric). Written only on
/// success, with the stress and state; `tangent` must not overlap them.
///
/// # Safety
/// As `tr_material_update`; `tangent` NULL or valid for 36 writes.
#[no_mangle]
pub unsafe extern "C" fn tr_material_update_tangent(
    m: *const TrMaterial,
    dt: f64,
    f0: *const f64,
    f1: *const f64,
    stress: *mut f64,
    state: *mut f64,
    state_len: usize,
    tangent: *mut f64,
    info: *mut TrStepInfo,
) -> c_int {
    // SAFETY: forwarded contract.
    unsafe {
        update_one(
            m,
            dt,
            [f0, f1],
            stress,
            state,
            state_len,
            Some(tangent),
            info,
        )
    }
}

/// The body of `tr_material_update` and, with a tangent, `tr_material_update_tangent`.
///
/// # Safety
/// As `tr_material_update_tangent`.
#[allow(clippy::too_many_arguments)]
unsafe fn update_one(
    m: *const TrMaterial,
    dt: f64,
    [f0, f1]: [*const f64; 2],
    stress: *mut f64,
    state: *mut f64,
    state_len: usize,
    tangent: Option<*mut f64>,
    info: *mut TrStepInfo,
) -> c_int {
    let r = guarded(|| {
        // SAFETY: NULL or a live handle (contract above).
        let m = unsafe { material(m) }?;
        check_ptr(f0, 9, "f0", false)?;
        check_ptr(f1, 9, "f1", false)?;
        check_ptr(stress, 6, "stress", false)?;
        check_ptr(state, state_len, "state", true)?;
        if let Some(t) = tangent {
            check_ptr(t, 36, "tangent", false)?;
        }
        let ns = m.material.state_len();
        check_len("state", ns, "state_len", state_len)?;
        if !dt.is_finite() {
            return Err(fail(
                TR_ERR_NON_FINITE,
                format!("dt must be finite, got {}", plain(dt)),
            ));
        }
        if overlaps(stress, 6, state, state_len) {
            return Err(fail(TR_ERR_INVALID_ARGUMENT, "stress and state overlap"));
        }
        if let Some(t) = tangent {
            if overlaps(t, 36, stress, 6) || overlaps(t, 36, state, state_len) {
                return Err(fail(
                    TR_ERR_INVALID_ARGUMENT,
                    "tangent overlaps stress or state",
                ));
            }
        }
        let mut a = [0.0; 9];
        let mut b = [0.0; 9];
        // SAFETY: checked non-NULL and aligned, valid for 9 reads; copied before any mutable
        // borrow of the caller's memory is created.
        unsafe {
            a.copy_from_slice(slice(f0, 9));
            b.copy_from_slice(slice(f1, 9));
        }
        // SAFETY: checked; valid for `state_len` reads and writes, disjoint from `stress`.
        let state = unsafe { slice_mut(state, state_len) };
        let mut sig = [0.0; 6];
        let mut d = [0.0; 36];
        let res = match tangent {
            None => m.material.update(dt, &a, &b, &mut sig, state),
            Some(_) => m.material.update_with_tangent(
                dt,
                &a,
                &b,
                &mut sig,
                state,
                StrainMeasure::Spatial,
                &mut d,
            ),
        };
        if res.is_ok() {
            // SAFETY: checked non-NULL and aligned, valid for 6 writes, disjoint from `state`.
            unsafe { slice_mut(stress, 6) }.copy_from_slice(&sig);
            if let Some(t) = tangent {
                // SAFETY: checked non-NULL and aligned, valid for 36 writes, disjoint from
                // `stress` and `state`.
                unsafe { slice_mut(t, 36) }.copy_from_slice(&d);
            }
        }
        Ok(res)
    });
    let (code, report) = match r {
        Ok(Ok(si)) => (status_of(&si), step_info(&si)),
        Ok(Err(e)) => {
            let code = code_of(e.kind);
            (code, error_info(code, e.pnewdt, &e.message))
        }
        Err(f) => (f.code, error_info(f.code, fail_pnewdt(f.code), &f.message)),
    };
    if !info.is_null() {
        // SAFETY: `info` is non-NULL and writable (contract above).
        unsafe { info.write_unaligned(report) };
    }
    code as c_int
}

/// Points per call of the core's batch when per-point reports are requested (their buffer
/// lives on the stack).
const INFO_CHUNK: usize = 32;

/// Merges the report of one chunk of points starting at `start` into the running report.
fn merge(total: &mut TrBatchReport, r: &BatchReport, start: usize, n: usize) {
    total.updated += r.updated;
    total.unreliable += r.unreliable;
    total.failed += n - r.updated;
    total.min_pnewdt = total.min_pnewdt.min(r.min_pnewdt);
    total.max_wave_speed = total.max_wave_speed.max(r.max_wave_speed);
    if let Some((k, e)) = &r.first_error {
        if total.first_failed == usize::MAX {
            total.first_failed = start + k;
            total.status = code_of(e.kind) as c_int;
        }
    } else if r.unreliable > 0 && total.status == TR_OK as c_int {
        total.status = TR_UNRELIABLE as c_int;
    }
}

/// Advances `n` points over one increment `dt` (a thin adapter over the core's strided
/// batch, the same function the bundled host calls). `f0`, `f1`: 9 row-major components per
/// point; `stress`: 6 (Voigt 11, 22, 33, 12, 13, 23); `state`: `tr_material_state_len(m)`.
/// Each array has its own strides, so point-major and component-major layouts both work
/// (strided arrays pass through point-major scratch 32 points at a time); the writable
/// arrays must not overlap each other or `f0`/`f1`.
///
/// Writable arrays must give every point and component its own element (points as blocks of
/// components, or components as blocks of points); read-only arrays may share (a point
/// stride of 0 gives every point the same F).
///
/// Every point that can be updated is updated; a point that cannot is left untouched (stress
/// and state) and the others go on. `infos` (NULL or `n` entries) receives each point's
/// report, errors included. `report` (may be NULL) receives the worst status, counts, the
/// smallest step-cut factor and the first failing index; `msg` the first failure's message
/// (empty when none). Returns the worst status: the first failing point's code, else
/// `TR_UNRELIABLE` or `TR_OK`. Argument errors (NULL, sizes that do not fit the strides,
/// overlaps) return before any point is touched.
///
/// # Safety
/// `m` must be NULL or a live handle; every `data` pointer NULL or valid for `len` doubles
/// (reads for `f0`, `f1`; reads and writes for `stress`, `state`) and not written by another
/// thread during the call; `infos` NULL or valid for `n` writes; `report` NULL or writable;
/// `msg` NULL or valid for `msg_len` bytes.
#[no_mangle]
pub unsafe extern "C" fn tr_material_update_batch(
    m: *const TrMaterial,
    dt: f64,
    n: usize,
    f0: TrStrided,
    f1: TrStrided,
    stress: TrStridedMut,
    state: TrStridedMut,
    infos: *mut TrStepInfo,
    report: *mut TrBatchReport,
    msg: *mut c_char,
    msg_len: usize,
) -> c_int {
    let mut total = TrBatchReport {
        status: TR_OK as c_int,
        updated: 0,
        unreliable: 0,
        failed: 0,
        first_failed: usize::MAX,
        min_pnewdt: 1.0,
        max_wave_speed: 0.0,
    };
    let r = guarded(|| {
        // SAFETY: NULL or a live handle (contract above).
        let m = unsafe { material(m) }?;
        let ns = m.material.state_len();
        let [f0, f1, stress, state] = check_batch(ns, dt, n, [&f0, &f1], [&stress, &state], infos)?;
        if n == 0 {
            return Ok(None);
        }
        // With an empty state every point's state is the empty slice at 0.
        let x_st = if ns == 0 {
            Strides::new(0, 0)
        } else {
            state.strides()
        };
        // SAFETY: every pointer was checked non-NULL (or empty) and aligned and is valid for
        // its `len` (contract above); the writable ranges are disjoint from each other and
        // from the read-only ones.
        let mut arrays = unsafe {
            BatchArrays {
                f0: Strided::new(f0.slice(), f0.strides()),
                f1: Strided::new(f1.slice(), f1.strides()),
                stress: StridedMut::new(stress.slice_mut(), stress.strides()),
                state: StridedMut::new(state.slice_mut(), x_st),
            }
        };
        if infos.is_null() {
            let r = update_batch(&m.material, dt, n, arrays, None)
                .map_err(|e| fail(TR_ERR_WRONG_SIZE, e.message))?;
            merge(&mut total, &r, 0, n);
            return Ok(r.first_error.map(|(_, e)| e.message));
        }
        // SAFETY: `infos` is non-NULL, aligned and valid for `n` writes (contract above).
        let infos = unsafe { std::slice::from_raw_parts_mut(infos, n) };
        let mut first_message = None;
        let mut start = 0;
        while start < n {
            let k = INFO_CHUNK.min(n - start);
            // Points whose report keeps the NaN step-cut factor were not updated.
            let mut buf = [StepInfo::empty(f64::NAN); INFO_CHUNK];
            let r = update_batch(
                &m.material,
                dt,
                k,
                arrays.from_point(start),
                Some(&mut buf[..k]),
            )
            .map_err(|e| fail(TR_ERR_WRONG_SIZE, e.message))?;
            for (j, (out, si)) in infos[start..start + k].iter_mut().zip(&buf).enumerate() {
                *out = if !si.pnewdt.is_nan() {
                    step_info(si)
                } else {
                    let e = replay(&m.material, dt, start + j, &arrays);
                    let code = code_of(e.kind);
                    error_info(code, e.pnewdt, &e.message)
                };
            }
            if first_message.is_none() {
                first_message = r.first_error.as_ref().map(|(_, e)| e.message.clone());
            }
            merge(&mut total, &r, start, k);
            start += k;
        }
        Ok(first_message)
    });
    let text = match r {
        Ok(first) => first.unwrap_or_default(),
        Err(f) => {
            total.status = f.code as c_int;
            total.min_pnewdt = fail_pnewdt(f.code);
            f.message
        }
    };
    if !report.is_null() {
        // SAFETY: `report` is non-NULL and writable (contract above).
        unsafe { report.write_unaligned(total) };
    }
    // SAFETY: `msg` is NULL or valid for `msg_len` bytes (contract above).
    unsafe { write_msg(msg, msg_len, &text) };
    total.status
}

/// The argument checks of `tr_material_update_batch`, in the documented order: each array's
/// pointer and strides, distinct elements of the writable ones, the alignment of `infos`,
/// a finite `dt`, and no overlap of a writable array with any other array or with `infos`.
/// Returns the views of f0, f1, stress and state.
fn check_batch(
    ns: usize,
    dt: f64,
    n: usize,
    [f0, f1]: [&TrStrided; 2],
    [stress, state]: [&TrStridedMut; 2],
    infos: *mut TrStepInfo,
) -> Result<[StridedView; 4], Fail> {
    let f0 = StridedView::new("f0", f0.parts(), n, 9)?;
    let f1 = StridedView::new("f1", f1.parts(), n, 9)?;
    let stress = StridedView::new("stress", stress.parts(), n, 6)?;
    let state = StridedView::new("state", state.parts(), n, ns)?;
    stress.check_distinct(n, 6)?;
    state.check_distinct(n, ns)?;
    if !infos.is_null() && !infos.is_aligned() {
        return Err(fail(
            TR_ERR_INVALID_ARGUMENT,
            format!(
                "infos = {infos:p} is not aligned to {} bytes",
                align_of::<TrStepInfo>()
            ),
        ));
    }
    if !dt.is_finite() {
        return Err(fail(
            TR_ERR_NON_FINITE,
            format!("dt must be finite, got {}", plain(dt)),
        ));
    }
    for out in [&stress, &state] {
        out.check_disjoint(&f0)?;
        out.check_disjoint(&f1)?;
    }
    stress.check_disjoint(&state)?;
    if !infos.is_null() {
        // In doubles, rounded up: the reports must not share memory with any array.
        let words = n
            .saturating_mul(size_of::<TrStepInfo>())
            .div_ceil(size_of::<f64>());
        if let Some(a) = [&f0, &f1, &stress, &state]
            .into_iter()
            .find(|a| a.overlaps(infos.cast::<f64>(), words))
        {
            return Err(fail(
                TR_ERR_INVALID_ARGUMENT,
                format!("infos overlaps {}", a.what()),
            ));
        }
    }
    Ok([f0, f1, stress, state])
}

/// Recovers the error of a point that the batch could not update by rerunning it on copies
/// (its state is untouched, and the update is deterministic). Only on the failure path.
fn replay(m: &Material, dt: f64, p: usize, arrays: &BatchArrays) -> UpdateError {
    let ns = m.state_len();
    let (f0, f1, sx) = (&arrays.f0, &arrays.f1, arrays.state.strides);
    let mut x: Vec<f64> = (0..ns)
        .map(|c| arrays.state.data[p * sx.point + c * sx.component])
        .collect();
    let mut sig = [0.0; 6];
    let one = BatchArrays {
        f0: Strided::new(&f0.data[p * f0.strides.point..], f0.strides),
        f1: Strided::new(&f1.data[p * f1.strides.point..], f1.strides),
        stress: StridedMut::point_major(&mut sig, 6),
        state: StridedMut::point_major(&mut x, ns),
    };
    match update_batch(m, dt, 1, one, None) {
        Ok(BatchReport {
            first_error: Some((_, e)),
            ..
        })
        | Err(e) => e,
        Ok(_) => UpdateError {
            kind: UpdateErrorKind::Integration,
            message: format!("point {p} could not be updated, but succeeded on replay"),
            pnewdt: 0.5,
        },
    }
}

/// Diagnostics: panics inside the ABI's guard and returns `TR_ERR_PANIC`, proving that no
/// panic crosses the boundary (used by the C test harness). Writes the panic message to
/// `msg`.
///
/// # Safety
/// `msg` must be NULL or valid for `msg_len` bytes.
#[no_mangle]
pub unsafe extern "C" fn tr_debug_panic(msg: *mut c_char, msg_len: usize) -> c_int {
    let r: Result<(), Fail> = guarded(|| panic!("tr_debug_panic was called"));
    let f = r.err().unwrap_or_else(|| fail(TR_OK, ""));
    // SAFETY: `msg` is NULL or valid for `msg_len` bytes (contract above).
    unsafe { write_msg(msg, msg_len, &f.message) };
    f.code as c_int
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::PROPERTIES;

    fn name(i: usize) -> Option<String> {
        let p = tr_prop_name(i);
        // SAFETY: non-NULL results are static NUL-terminated strings.
        (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_str().unwrap().to_owned())
    }

    #[test]
    fn property_strings_match_the_table() {
        for (i, def) in PROPERTIES.iter().enumerate() {
            assert_eq!(name(i).as_deref(), Some(def.name));
            // SAFETY: static NUL-terminated strings.
            let unit = unsafe { CStr::from_ptr(tr_prop_unit(i)) }.to_str().unwrap();
            // SAFETY: as above.
            let desc = unsafe { CStr::from_ptr(tr_prop_description(i)) }
                .to_str()
                .unwrap();
            assert_eq!(unit, def.unit);
            assert_eq!(desc, def.description);
        }
        assert!(name(idx::COUNT).is_none());
        assert!(tr_prop_unit(usize::MAX).is_null());
    }
}

//! Abaqus-compatible entry points: `umat_` (Abaqus/Standard) and `vumat_` (Abaqus/Explicit),
//! thin adapters over [`Material::update`] and [`update_batch`] with the Fortran calling
//! convention (every argument by reference, column-major arrays, a hidden CHARACTER length
//! after the last argument, never read, so a caller that passes no length is fine).
//!
//! Conventions shared by both (see `docs/c-api.md`):
//! - `PROPS` is the native property array ([`crate::PROPERTIES`] in order), `NPROPS` checked.
//!   Three properties are read only here, at the boundary: `voigt_order`, `abort_on_error`
//!   and `tangent` (`umat_` only).
//! - `STATEV` is the library's state followed by one slot, `umat_status`, so `NSTATV` =
//!   `tr_material_state_len + 1` = [`tr_umat_nstatv`]. The status slot is appended here
//!   rather than made part of the library state: it describes the call, not the material
//!   point (the `tr_*` functions return the same code), and hosts of the batch keep a state
//!   without it. After every call whose `PROPS`, `NSTATV` and `STATEV` are right it holds the
//!   `TrStatus` code of that increment as a double: 0 (`TR_OK`), 1 (`TR_UNRELIABLE`: usable,
//!   retry with a smaller step) or the negative error code; a caller that reads neither
//!   PNEWDT nor stderr still sees an error there. A state whose library part is all zeros is
//!   taken as "not yet initialised" and replaced by the initial state first (unambiguous: an
//!   initialised state has a positive temperature when heating is on, and is all zeros
//!   anyway when it is off), so hosts that start STATEV at 0 need no SDVINI.
//! - `umat_` takes the kinematics from DFGRD0 and DFGRD1 when both are given, else from STRAN
//!   and DSTRAN (small-strain kinematics, see [`umat_`]); the stress is Cauchy, in the frame
//!   of the deformation gradients given.
//! - On any error the stress and the library's part of STATEV are left as they came in, the
//!   status slot receives the error code, a message naming element, point and cause goes to
//!   stderr (at most [`TR_UMAT_MAX_MESSAGES`] per process, then one line saying that further
//!   messages are suppressed), and (for `umat_`) PNEWDT is lowered to at most 0.5 so the
//!   host never accepts the increment. With `abort_on_error = 1` the message is printed and
//!   the process stops with exit status 1 (the Abaqus XIT convention), for hosts that check
//!   neither PNEWDT nor the state.
//! - The material built from `PROPS` is cached per thread (a few entries keyed by the exact
//!   bits of `PROPS`): building one computes the flaw bins and the EOS energy table, which
//!   costs far more than an update. The cache only saves work: a [`Material`] is immutable
//!   and deterministic, so results are identical with or without it.

use std::cell::RefCell;
use std::ffi::{c_char, c_int};
use std::io::Write;
use std::rc::Rc;
use std::sync::atomic::{AtomicUsize, Ordering};

use super::boundary::{fail, guarded_with, Fail};
use super::capi::TrMaterial;
use super::capi::TrStatus::{self, TR_ERR_INVALID_ARGUMENT, TR_ERR_INVALID_PARAMETER, TR_OK};
use super::pointers::{array as arr, array_mut as arr_mut, count, opt, req, write_opt};
use super::status::{code_of, status_of};
use crate::batch::{update_batch, BatchArrays, Strided, StridedMut, Strides};
use crate::material::{isotropic_stiffness, Material, StepInfo, StrainMeasure, UpdateError};
use crate::params::{idx, ParamError, Params};
use crate::tensor::{Mat3, Voigt};

/// Materials kept per thread by the `PROPS` cache.
const CACHE_ENTRIES: usize = 8;

thread_local! {
    /// Most recently used first: (bits of PROPS, material).
    static CACHE: RefCell<Vec<(Vec<u64>, Rc<Material>)>> = const { RefCell::new(Vec::new()) };
}

/// The material for `props`, from this thread's cache or built (and cached).
pub fn cached_material(props: &[f64]) -> Result<Rc<Material>, ParamError> {
    let same =
        |k: &[u64]| k.len() == props.len() && k.iter().zip(props).all(|(a, b)| *a == b.to_bits());
    let hit = CACHE.with(|c| {
        let mut c = c.try_borrow_mut().ok()?;
        let pos = c.iter().position(|(k, _)| same(k))?;
        let entry = c.remove(pos);
        let m = Rc::clone(&entry.1);
        c.insert(0, entry);
        Some(m)
    });
    if let Some(m) = hit {
        return Ok(m);
    }
    let m = Rc::new(Material::new(Params::from_props(props)?)?);
    CACHE.with(|c| {
        if let Ok(mut c) = c.try_borrow_mut() {
            c.insert(
                0,
                (props.iter().map(|v| v.to_bits()).collect(), Rc::clone(&m)),
            );
            c.truncate(CACHE_ENTRIES);
        }
    });
    Ok(m)
}

/// Slots `STATEV` holds after the library's state: the status slot `umat_status`.
const STATUS_SLOTS: usize = 1;

/// Name, unit and description of the status slot, the last slot of the UMAT/VUMAT state.
pub const STATUS_SLOT: (&str, &str, &str) = (
    "umat_status",
    "-",
    "TrStatus code of the last increment (0 ok, 1 unreliable, < 0 the error)",
);

/// `NSTATV` of `umat_` and `nstatev` of `vumat_` for `m`: its state length plus the status
/// slot ([`tr_umat_nstatv`] for C callers).
pub fn umat_nstatv(m: &Material) -> usize {
    m.state_len() + STATUS_SLOTS
}

/// `NSTATV` of `umat_` and `nstatev` of `vumat_` for a material: its state length plus the
/// status slot `umat_status`, which is the last slot (`STATEV(NSTATV)` in Fortran) and holds
/// the `TrStatus` code of the last increment as a double (0 `TR_OK`, 1 `TR_UNRELIABLE`, < 0
/// the error). Returns 0 for a NULL handle.
///
/// # Safety
/// `m` must be NULL or a live handle from `tr_material_new`.
#[no_mangle]
pub unsafe extern "C" fn tr_umat_nstatv(m: *const TrMaterial) -> usize {
    // SAFETY: NULL or a live handle (contract above).
    match unsafe { m.as_ref() } {
        Some(m) => umat_nstatv(m.material()),
        None => 0,
    }
}

/// The failure of invalid `PROPS`.
fn invalid_props(e: ParamError) -> Fail {
    fail(
        TR_ERR_INVALID_PARAMETER,
        format!("invalid PROPS: {}", e.message),
    )
}

/// An unsupported element or a state length that does not match `PROPS`.
fn unsupported(message: String) -> Fail {
    fail(TR_ERR_INVALID_ARGUMENT, message)
}

/// Runs an Abaqus entry point's body inside the panic boundary.
fn guarded<T>(body: impl FnOnce() -> Result<T, Fail>) -> Result<T, Fail> {
    guarded_with("internal panic: ", body)
}

/// The material of the `nprops` values at `props` (from this thread's cache) and its state
/// length `ns`; the state-length argument `nstatv` must equal `ns + 1` (the status slot);
/// `names` spells the three arguments as the entry point does.
///
/// # Safety
/// `nprops`, `nstatv` NULL or valid for one read; `props` NULL or valid for `*nprops` reads.
unsafe fn material_of(
    names: [&str; 3],
    nprops: *const c_int,
    props: *const f64,
    nstatv: *const c_int,
) -> Result<(Rc<Material>, usize), Fail> {
    let [n_props, props_name, n_state] = names;
    // SAFETY: forwarded contract.
    let nprops = count(unsafe { req(nprops, n_props) }?, n_props)?;
    // SAFETY: forwarded contract.
    let m = cached_material(unsafe { arr(props, nprops, props_name) }?).map_err(invalid_props)?;
    let ns = m.state_len();
    // SAFETY: forwarded contract.
    let nstatv = count(unsafe { req(nstatv, n_state) }?, n_state)?;
    if nstatv != ns + STATUS_SLOTS {
        return Err(unsupported(format!(
            "{n_state} must be {} for these {props_name} (the library's state length {ns} + \
             the umat_status slot), got {nstatv}",
            ns + STATUS_SLOTS
        )));
    }
    Ok((m, ns))
}

/// Whether `PROPS` asks to stop the process on an error (`abort_on_error = 1`), read from
/// the raw array so that it holds even when other properties are invalid.
///
/// # Safety
/// `nprops` NULL or valid for one read; `props` NULL or valid for `*nprops` reads.
unsafe fn abort_requested(nprops: *const c_int, props: *const f64) -> bool {
    // SAFETY: forwarded contract.
    let n = unsafe { opt(nprops) }.and_then(|n| usize::try_from(n).ok());
    match n {
        // SAFETY: forwarded contract: valid for n > ABORT_ON_ERROR reads.
        Some(n) if n > idx::ABORT_ON_ERROR && !props.is_null() && props.is_aligned() => unsafe {
            props.add(idx::ABORT_ON_ERROR).read() == 1.0
        },
        _ => false,
    }
}

/// Fortran column-major 3x3 (`a(i,j)` at `i + 3j`) to row-major (`f[3i+j]`).
fn row_major(col: &[f64]) -> Mat3 {
    let mut f = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            f[3 * i + j] = col[i + 3 * j];
        }
    }
    f
}

/// Library Voigt index (11, 22, 33, 12, 13, 23) of the caller's component `c` for
/// `voigt_order` 0 (11, 22, 33, 12, 13, 23) and 1 (11, 22, 33, 12, 23, 13).
const CALLER_ORDER: [[usize; 6]; 2] = [[0, 1, 2, 3, 4, 5], [0, 1, 2, 3, 5, 4]];

/// The caller's `ntens` strain components (order `perm`, engineering shears) in library
/// Voigt order, the components an element does not carry zero.
fn library_voigt(caller: &[f64], perm: &[usize; 6]) -> Voigt {
    let mut v = [0.0; 6];
    for (c, &x) in caller.iter().enumerate() {
        v[perm[c]] = x;
    }
    v
}

/// Small-strain kinematics for a caller without deformation gradients: F = I + ε, with ε
/// the strain of library Voigt order `e` (engineering shears, so ε_ij = γ_ij / 2 off the
/// diagonal) and no rotation. F is then the symmetric stretch U = I + ε: ε is read as the
/// Biot strain, exact for any path whose principal axes do not rotate (uniaxial, biaxial,
/// hydrostatic); for a small-strain code the neglected rotation and the difference between
/// its linear strain and the Biot strain are of second order in the displacement gradient.
fn small_strain_f(e: &Voigt) -> Mat3 {
    let (g12, g13, g23) = (0.5 * e[3], 0.5 * e[4], 0.5 * e[5]);
    [
        1.0 + e[0],
        g12,
        g13,
        g12,
        1.0 + e[1],
        g23,
        g13,
        g23,
        1.0 + e[2],
    ]
}

/// Writes the initial state into `x` when it is all zeros ("not yet initialised").
fn init_if_zero(m: &Material, x: &mut [f64]) -> Result<(), Fail> {
    if x.iter().all(|&v| v == 0.0) {
        m.init_state(x)?;
    }
    Ok(())
}

/// With `flaw_sampling` = 1: samples the point's flaws (volume CELENT^3, seed
/// `point_seed(0, NOEL x 64 + NPT)`) when its `flaw_volume` slot is 0 (not yet sampled),
/// writing only the realisation's slots.
fn sample_if_unsampled(m: &Material, x: &mut [f64], sample: (f64, u64)) -> Result<(), Fail> {
    let lay = m.layout();
    let (Some(i_v), Some(i_w), Some(i_c)) = (lay.flaw_volume, lay.flaw_densities, lay.wing_caps)
    else {
        return Ok(());
    };
    if x[i_v] != 0.0 {
        return Ok(());
    }
    let (celent, seed) = sample;
    let mut fresh = vec![0.0; x.len()];
    m.init_state_sampled(&mut fresh, celent * celent * celent, seed)
        .map_err(|e| {
            Fail::from(crate::material::UpdateError {
                message: format!(
                    "flaw sampling with CELENT = {}: {}",
                    crate::numfmt::plain(celent),
                    e.message
                ),
                ..e
            })
        })?;
    let nb = lay.num_bins;
    x[i_v] = fresh[i_v];
    x[i_w..i_w + nb].copy_from_slice(&fresh[i_w..i_w + nb]);
    x[i_c..i_c + nb].copy_from_slice(&fresh[i_c..i_c + nb]);
    Ok(())
}

/// Messages `umat_` and `vumat_` write to stderr per process; after them one line says that
/// further messages are suppressed (the status slot and PNEWDT still report every error).
pub const TR_UMAT_MAX_MESSAGES: usize = 100;

/// A per-process budget of messages: the only mutable global of the boundary.
struct MessageBudget {
    written: AtomicUsize,
    max: usize,
}

/// What to do with one message under the budget.
#[derive(Debug, PartialEq, Eq)]
enum Admit {
    Write,
    /// The first message over the budget: write the suppression notice instead.
    Notice,
    Drop,
}

impl MessageBudget {
    const fn new(max: usize) -> MessageBudget {
        MessageBudget {
            written: AtomicUsize::new(0),
            max,
        }
    }

    /// Takes one message from the budget (saturating: the counter never wraps).
    fn admit(&self) -> Admit {
        let max = self.max;
        match self
            .written
            .fetch_update(Ordering::Relaxed, Ordering::Relaxed, |n| {
                (n <= max).then_some(n + 1)
            }) {
            Ok(n) if n < max => Admit::Write,
            Ok(_) => Admit::Notice,
            Err(_) => Admit::Drop,
        }
    }
}

static MESSAGES: MessageBudget = MessageBudget::new(TR_UMAT_MAX_MESSAGES);

/// The stderr line of an error of `entry` at element `noel`, point `npt` (when known).
fn message_line(entry: &str, noel: Option<c_int>, npt: Option<c_int>, message: &str) -> String {
    let at = match (noel, npt) {
        (Some(e), Some(p)) => format!(" (element {e}, point {p})"),
        _ => String::new(),
    };
    format!("tonge_ramesh {entry}{at}: {message}")
}

/// Reports an error on stderr within the message budget; with `abort` (`abort_on_error =
/// 1`) prints it whatever the budget and stops the process (exit status 1, the XIT
/// convention).
fn report(entry: &str, noel: Option<c_int>, npt: Option<c_int>, message: &str, abort: bool) {
    let line = message_line(entry, noel, npt, message);
    let mut err = std::io::stderr().lock();
    if abort {
        let _ = writeln!(
            err,
            "{line}\ntonge_ramesh {entry}: abort_on_error = 1: stopping"
        );
        let _ = err.flush();
        drop(err);
        std::process::exit(1);
    }
    let _ = match MESSAGES.admit() {
        Admit::Write => writeln!(err, "{line}"),
        Admit::Notice => writeln!(
            err,
            "tonge_ramesh: {TR_UMAT_MAX_MESSAGES} messages written; further messages are suppressed \
             (the umat_status slot and PNEWDT still report every error)"
        ),
        Admit::Drop => Ok(()),
    };
}

/// Relative size of the finite-difference perturbations of the frozen-state tangent.
const FD_STRAIN: f64 = 1e-6;

/// Floor of the tangent moduli, as a fraction of the undamaged ones, so that a failed point
/// never makes the host's stiffness matrix singular.
const MODULUS_FLOOR: f64 = 1e-6;

/// Bulk and shear tangent moduli (K, G) at `f1` with the state `x` frozen: central finite
/// differences through [`Material::update`] with `dt = 0` (no damage growth), a hydrostatic
/// perturbation for K and the three shear perturbations for G. Falls back to the undamaged
/// moduli when a perturbed evaluation is not admissible.
fn tangent_moduli(m: &Material, f1: &Mat3, x: &[f64]) -> (f64, f64) {
    let k0 = m.params().bulk_modulus();
    let g0 = m.params().shear_modulus();
    let mut scratch = x.to_vec();
    let mut eval = |f: &Mat3| -> Option<Voigt> {
        scratch.copy_from_slice(x);
        let mut s = [0.0; 6];
        m.update(0.0, f1, f, &mut s, &mut scratch).ok().map(|_| s)
    };
    let e = FD_STRAIN;
    let scaled = |a: f64| f1.map(|v| v * a);
    let mean = |s: &Voigt| (s[0] + s[1] + s[2]) / 3.0;
    let bulk = match (eval(&scaled(1.0 + e)), eval(&scaled(1.0 - e))) {
        (Some(p), Some(q)) => (mean(&p) - mean(&q)) / (3.0 * ((1.0 + e).ln() - (1.0 - e).ln())),
        _ => k0,
    };
    // (I ± e (e_i ⊗ e_j + e_j ⊗ e_i)) F1: engineering shear strain ± 2e in the ij plane.
    let mut shear = 0.0;
    for (i, j, v) in [(0, 1, 3), (0, 2, 4), (1, 2, 5)] {
        let pert = |sign: f64| {
            let mut f = *f1;
            for c in 0..3 {
                f[3 * i + c] += sign * e * f1[3 * j + c];
                f[3 * j + c] += sign * e * f1[3 * i + c];
            }
            f
        };
        shear += match (eval(&pert(1.0)), eval(&pert(-1.0))) {
            (Some(p), Some(q)) => (p[v] - q[v]) / (4.0 * e),
            _ => g0,
        } / 3.0;
    }
    (bulk.max(MODULUS_FLOOR * k0), shear.max(MODULUS_FLOOR * g0))
}

/// One checked `umat_` increment: the element, the material, and the caller's arrays as
/// slices (nothing written yet).
struct UmatCall<'a> {
    ntens: usize,
    perm: &'a [usize; 6],
    m: Rc<Material>,
    dt: f64,
    /// F_n, F_{n+1} (row-major) and how a strain perturbation enters F_{n+1}.
    f0: Mat3,
    f1: Mat3,
    measure: StrainMeasure,
    /// The library's state, then the status slot.
    statev: &'a mut [f64],
    stress: &'a mut [f64],
    ddsdde: &'a mut [f64],
    /// CELENT and the point's seed, for flaw sampling on the first increment.
    sample: (f64, u64),
}

impl UmatCall<'_> {
    /// The increment: the update (with the algorithmic tangent when `tangent = 1`, else the
    /// frozen-state elastic one), committed to the caller's stress, state and DDSDDE only
    /// when it succeeded.
    fn run(&mut self) -> Result<StepInfo, Fail> {
        let (m, ns, ntens) = (&*self.m, self.m.state_len(), self.ntens);
        let mut x = self.statev[..ns].to_vec();
        init_if_zero(m, &mut x)?;
        sample_if_unsampled(m, &mut x, self.sample)?;
        let mut sig = [0.0; 6];
        let (info, d) = if m.params().tangent() == 1 {
            let mut d = [0.0; 36];
            let info = m.update_with_tangent(
                self.dt,
                &self.f0,
                &self.f1,
                &mut sig,
                &mut x,
                self.measure,
                &mut d,
            )?;
            // The floor of the elastic tangent's moduli, added: a failed point (a pressure
            // only, paper eq. 9) has a rank-one tangent that must not make the host's matrix
            // singular; 1e-6 of the undamaged stiffness changes nothing else.
            let (k0, g0) = (m.params().bulk_modulus(), m.params().shear_modulus());
            let floor = isotropic_stiffness(MODULUS_FLOOR * k0, MODULUS_FLOOR * g0);
            for (v, f) in d.iter_mut().zip(floor) {
                *v += f;
            }
            (info, d)
        } else {
            let info = m.update(self.dt, &self.f0, &self.f1, &mut sig, &mut x)?;
            let (k, g) = tangent_moduli(m, &self.f1, &x);
            (info, isotropic_stiffness(k, g))
        };
        // Commit: nothing above wrote the caller's arrays. DDSDDE is column-major in the
        // caller's order: DDSDDE(a, b) = dσ_a/dε_b at [a + ntens b].
        let p = self.perm;
        for a in 0..ntens {
            self.stress[a] = sig[p[a]];
            for b in 0..ntens {
                self.ddsdde[a + ntens * b] = d[6 * p[a] + p[b]];
            }
        }
        self.statev[..ns].copy_from_slice(&x);
        Ok(info)
    }

    /// Writes the status of this increment into the status slot.
    fn set_status(&mut self, code: TrStatus) {
        let ns = self.m.state_len();
        self.statev[ns] = f64::from(code as c_int);
    }
}

/// Abaqus/Standard UMAT (Fortran name `UMAT`): advances one integration point.
///
/// Supported elements: `NDI` = 3 with `NSHR` = 3 (3-D, `NTENS` = 6) or `NSHR` = 1 (plane strain
/// and axisymmetric, `NTENS` = 4). Component order of STRESS, STRAN, DSTRAN and DDSDDE: 11,
/// 22, 33, 12, 13, 23 with the property `voigt_order` = 0 (Abaqus), 11, 22, 33, 12, 23, 13
/// with `voigt_order` = 1 (11, 22, 33, 12 with one shear); strains with engineering shears.
/// Required: STRESS, STATEV, DDSDDE, DTIME, NTENS, NSTATV, PROPS, NPROPS, and either DFGRD0
/// and DFGRD1 or STRAN and DSTRAN; every other pointer may be NULL (NDI defaults to 3, NSHR to
/// NTENS - NDI). `NSTATV` = `tr_umat_nstatv` = the library's state length + 1: the last slot,
/// `umat_status`, receives the `TrStatus` code of the increment (0, 1, or < 0 on an error).
///
/// Kinematics: from DFGRD0 and DFGRD1 when both are given. When either is NULL (small-strain
/// codes), F_n = I + ε(STRAN) and F_{n+1} = I + ε(STRAN + DSTRAN), with the tensor shears
/// ε_ij = γ_ij / 2 and no rotation: the strain is taken as the Biot strain U - I, exact for
/// paths whose principal axes do not rotate, and for a small-strain code with rotations
/// correct to first order in the displacement gradient (use it while strains and rotations
/// are small, |ε| ≪ 1; the model's brittle peak lies below 1 % strain).
///
/// Outputs on success: STRESS (Cauchy, Pa); STATEV (the library's state and the status);
/// DDSDDE (dΔσ/dΔε, engineering shear strains, column-major NTENS x NTENS in the caller's
/// order): with `tangent` = 0 the isotropic elastic tangent of the current state (bulk
/// modulus = the current tangent, shear modulus = the current damaged one, both by finite
/// differences with the state frozen); with `tangent` = 1 the algorithmic tangent of the
/// whole increment, by central differences of the update from the start-of-increment state
/// in the six strain directions (perturbing STRAN + DSTRAN on the small-strain path, (I +
/// δε) DFGRD1 otherwise; unsymmetric once damage grows; about 13 updates per call); SSE =
/// stored energy W/rho0 [J/kg]; SPD accumulates the dissipated energy / rho0; RPL, DDSDDT,
/// DRPLDE, DRPLDT = 0; TEMP = the material's temperature at the end of the increment when
/// heating is on and TEMP is given (the temperature lives in STATEV; TEMP and DTEMP are not
/// read, a NULL TEMP is fine); PNEWDT lowered to the step-cut factor when the increment asks
/// for a cut (an incoming PNEWDT that is not positive, as CalculiX's -1, counts as unset).
/// TIME, PREDEF, DPRED, CMNAME (and its hidden length), COORDS, DROT, CELENT, LAYER, KSPT,
/// JSTEP, KINC and SCD are not used.
///
/// On an error: STRESS, DDSDDE and the library's part of STATEV are untouched, the status
/// slot holds the error code (when PROPS, NSTATV and STATEV are right), PNEWDT (when given)
/// is lowered to at most 0.5, and the message goes to stderr (rate-limited); with
/// `abort_on_error` = 1 the process stops with exit status 1 after printing it.
///
/// # Safety
/// Every non-NULL pointer must be valid for the Abaqus-documented extent (arrays sized by
/// NTENS, NSTATV, NPROPS; DFGRD0/DFGRD1 3x3) and not written by another thread during the
/// call.
#[allow(clippy::too_many_arguments)]
#[no_mangle]
pub unsafe extern "C" fn umat_(
    stress: *mut f64,
    statev: *mut f64,
    ddsdde: *mut f64,
    sse: *mut f64,
    spd: *mut f64,
    scd: *mut f64,
    rpl: *mut f64,
    ddsddt: *mut f64,
    drplde: *mut f64,
    drpldt: *mut f64,
    stran: *const f64,
    dstran: *const f64,
    time: *const f64,
    dtime: *const f64,
    temp: *mut f64,
    dtemp: *const f64,
    predef: *const f64,
    dpred: *const f64,
    cmname: *const c_char,
    ndi: *const c_int,
    nshr: *const c_int,
    ntens: *const c_int,
    nstatv: *const c_int,
    props: *const f64,
    nprops: *const c_int,
    coords: *const f64,
    drot: *const f64,
    pnewdt: *mut f64,
    celent: *const f64,
    dfgrd0: *const f64,
    dfgrd1: *const f64,
    noel: *const c_int,
    npt: *const c_int,
    layer: *const c_int,
    kspt: *const c_int,
    jstep: *const c_int,
    kinc: *const c_int,
    cmname_len: usize,
) {
    let _ = (scd, time, dtemp, predef, dpred, cmname, coords, drot);
    let _ = (layer, kspt, jstep, kinc, cmname_len);
    let r = guarded(|| {
        // SAFETY: every pointer is NULL or valid for its documented extent (contract above).
        unsafe {
            let ntens = count(req(ntens, "NTENS")?, "NTENS")?;
            let ndi = count(opt(ndi).unwrap_or(3), "NDI")?;
            let nshr = match opt(nshr) {
                Some(v) => count(v, "NSHR")?,
                None => ntens.saturating_sub(ndi),
            };
            if ndi != 3 || !(nshr == 1 || nshr == 3) || ntens != ndi + nshr {
                return Err(unsupported(format!(
                    "only NDI = 3 with NSHR = 3 (3-D) or 1 (plane strain, axisymmetric) is \
                     supported, got NDI = {ndi}, NSHR = {nshr}, NTENS = {ntens}"
                )));
            }
            let (m, ns) = material_of(["NPROPS", "PROPS", "NSTATV"], nprops, props, nstatv)?;
            let statev = arr_mut(statev, ns + STATUS_SLOTS, "STATEV")?;
            let perm = &CALLER_ORDER[m.params().voigt_order() as usize];
            // From here on every failure is also written into the status slot.
            let mut call = UmatCall {
                ntens,
                perm,
                m: Rc::clone(&m),
                dt: 0.0,
                f0: [0.0; 9],
                f1: [0.0; 9],
                measure: StrainMeasure::Spatial,
                statev,
                stress: &mut [],
                ddsdde: &mut [],
                sample: (0.0, 0),
            };
            // The optional outputs are checked before anything is written (a misaligned one
            // found after the commit left STRESS and STATEV written under an error).
            let mut zeroed = Vec::new();
            let prepared = (|| -> Result<(), Fail> {
                call.dt = req(dtime, "DTIME")?;
                if m.effects().flaw_sampling {
                    // E2.1: V = CELENT^3; the point's key NOEL x 64 + NPT (E2.3 step 7).
                    let id = |p: *const c_int| opt(p).map_or(0, |v| v.max(0) as u64);
                    call.sample = (
                        req(celent, "CELENT (flaw_sampling = 1)")?,
                        crate::sampling::point_seed(0, id(noel) * 64 + id(npt)),
                    );
                }
                if dfgrd0.is_null() || dfgrd1.is_null() {
                    let e0 = library_voigt(arr(stran, ntens, "STRAN (no DFGRD0/DFGRD1)")?, perm);
                    let de = library_voigt(arr(dstran, ntens, "DSTRAN (no DFGRD0/DFGRD1)")?, perm);
                    let e1: Voigt = std::array::from_fn(|k| e0[k] + de[k]);
                    (call.f0, call.f1) = (small_strain_f(&e0), small_strain_f(&e1));
                    call.measure = StrainMeasure::Additive;
                } else {
                    call.f0 = row_major(arr(dfgrd0, 9, "DFGRD0")?);
                    call.f1 = row_major(arr(dfgrd1, 9, "DFGRD1")?);
                }
                call.stress = arr_mut(stress, ntens, "STRESS")?;
                call.ddsdde = arr_mut(ddsdde, ntens * ntens, "DDSDDE")?;
                for (p, n, what) in [
                    (ddsddt, ntens, "DDSDDT"),
                    (drplde, ntens, "DRPLDE"),
                    (drpldt, 1, "DRPLDT"),
                ] {
                    if !p.is_null() {
                        zeroed.push(arr_mut(p, n, what)?);
                    }
                }
                Ok(())
            })();
            let outcome = prepared.and_then(|()| call.run());
            call.set_status(match &outcome {
                Ok(info) => status_of(info),
                Err(f) => f.code,
            });
            let info = outcome?;
            let rho0 = m.params().density();
            write_opt(sse, info.stored_energy);
            if let Some(v) = opt(spd) {
                spd.write_unaligned(v + info.dissipated_energy / rho0);
            }
            write_opt(rpl, 0.0);
            for a in zeroed {
                a.fill(0.0);
            }
            if let (Some(i), false) = (m.layout().temperature, temp.is_null()) {
                temp.write_unaligned(call.statev[i]);
            }
            Ok(info)
        }
    });
    // SAFETY: NULL or valid for one read each (contract above).
    let (noel, npt) = unsafe { (opt(noel), opt(npt)) };
    let cut = match &r {
        Ok(info) if info.pnewdt < 1.0 => Some(info.pnewdt),
        Ok(_) => None,
        Err(f) => {
            // SAFETY: as `material_of` (contract above).
            let abort = unsafe { abort_requested(nprops, props) };
            report("umat_", noel, npt, &f.message, abort);
            Some(0.5)
        }
    };
    if let (Some(c), false) = (cut, pnewdt.is_null()) {
        // SAFETY: non-NULL PNEWDT is valid for a read and a write (contract above).
        unsafe {
            // Abaqus passes a large value, CalculiX -1 ("not set"): lower a positive one,
            // replace anything else.
            let current = pnewdt.read_unaligned();
            let new = if current > 0.0 { current.min(c) } else { c };
            pnewdt.write_unaligned(new);
        }
    }
}

/// Points per call of the core's batch inside `vumat_` (their buffers live on the stack).
const VUMAT_CHUNK: usize = 64;

/// Position (row, column) of VUMAT's deformation-gradient component `c` (F11, F22, F33, F12,
/// F23, F31, F21, F32, F13 in 3-D; F11, F22, F33, F12, F21 with one shear component).
fn defgrad_component(c: usize, nshr: usize) -> (usize, usize) {
    const THREE_D: [(usize, usize); 9] = [
        (0, 0),
        (1, 1),
        (2, 2),
        (0, 1),
        (1, 2),
        (2, 0),
        (1, 0),
        (2, 1),
        (0, 2),
    ];
    const PLANE: [(usize, usize); 5] = [(0, 0), (1, 1), (2, 2), (0, 1), (1, 0)];
    if nshr == 3 {
        THREE_D[c]
    } else {
        PLANE[c]
    }
}

/// Library Voigt index (11, 22, 33, 12, 13, 23) of VUMAT stress component `c` (11, 22, 33,
/// 12, 23, 31).
const VUMAT_STRESS: [usize; 6] = [0, 1, 2, 3, 5, 4];

/// One `vumat_` block as checked slices: `nb` points, Fortran `(nblock, ncomp)` arrays
/// (component `c` of point `k` at `[k + nb * c]`).
struct Block<'a> {
    nb: usize,
    nshr: usize,
    /// defgradOld, defgradNew.
    fo: &'a [f64],
    fnew: &'a [f64],
    /// stressNew, stateNew.
    sn: &'a mut [f64],
    xn: &'a mut [f64],
    /// enerInelasOld, enerInternNew, enerInelasNew, when given.
    eeo: Option<&'a [f64]>,
    ein: Option<&'a mut [f64]>,
    een: Option<&'a mut [f64]>,
}

impl Block<'_> {
    /// The "New" arrays start as the old values (a point that cannot be updated keeps them),
    /// with the initial state for an all-zero (not yet initialised) or annealed point, and
    /// energies reset to 0 on annealing.
    fn start_from_old(
        &mut self,
        m: &Material,
        anneal: bool,
        so: &[f64],
        xo: &[f64],
        eio: Option<&[f64]>,
    ) -> Result<(), Fail> {
        let (nb, ns) = (self.nb, m.state_len());
        let xn = &mut *self.xn;
        self.sn.copy_from_slice(so);
        xn.copy_from_slice(xo);
        let mut x0 = vec![0.0; ns];
        m.init_state(&mut x0)?;
        for k in 0..nb {
            let zero = (0..ns).all(|c| xn[k + nb * c] == 0.0);
            if zero || anneal {
                for (c, v) in x0.iter().enumerate() {
                    xn[k + nb * c] = *v;
                }
            }
            if anneal {
                xn[k + nb * ns] = f64::from(TR_OK as c_int);
            }
        }
        for k in 0..nb {
            let eo = self.eeo.map_or(0.0, |e| e[k]);
            if let Some(e) = self.een.as_deref_mut() {
                e[k] = if anneal { 0.0 } else { eo };
            }
            if let Some(e) = self.ein.as_deref_mut() {
                e[k] = if anneal {
                    0.0
                } else {
                    eio.map_or(0.0, |v| v[k])
                };
            }
        }
        Ok(())
    }

    /// Row-major F0 and F1 of points `start..start + n` into `a` and `b` (identity for the
    /// components a plane element does not carry).
    fn defgrads(&self, start: usize, n: usize, a: &mut [f64], b: &mut [f64]) {
        let (nb, nf) = (self.nb, 3 + 2 * self.nshr);
        for p in 0..n {
            for d in 0..3 {
                a[9 * p + 4 * d] = 1.0;
                b[9 * p + 4 * d] = 1.0;
            }
            for c in 0..nf {
                let (i, j) = defgrad_component(c, self.nshr);
                a[9 * p + 3 * i + j] = self.fo[start + p + nb * c];
                b[9 * p + 3 * i + j] = self.fnew[start + p + nb * c];
            }
        }
    }

    /// Updates every point through the core's batch, `VUMAT_CHUNK` points at a time; writes
    /// the stress and energies of the updated points and every point's status slot (a
    /// point that was not updated is replayed on copies for its error code). Returns the
    /// number of points not updated and the first failure.
    fn update(
        mut self,
        m: &Material,
        dt: f64,
    ) -> Result<(usize, Option<(usize, UpdateError)>), Fail> {
        let (nb, ncomp) = (self.nb, 3 + self.nshr);
        let rho0 = m.params().density();
        let mut failed = 0;
        let mut first: Option<(usize, UpdateError)> = None;
        let mut start = 0;
        while start < nb {
            let n = VUMAT_CHUNK.min(nb - start);
            let mut a = [0.0; 9 * VUMAT_CHUNK];
            let mut b = [0.0; 9 * VUMAT_CHUNK];
            self.defgrads(start, n, &mut a, &mut b);
            let mut sig = [0.0; 6 * VUMAT_CHUNK];
            let mut infos = [StepInfo::empty(f64::NAN); VUMAT_CHUNK];
            // An empty state (no damage, no heating) has no element `start`.
            let from = start.min(self.xn.len());
            let arrays = BatchArrays {
                f0: Strided::point_major(&a[..9 * n], 9),
                f1: Strided::point_major(&b[..9 * n], 9),
                stress: StridedMut::point_major(&mut sig[..6 * n], 6),
                state: StridedMut::new(&mut self.xn[from..], Strides::component_major(nb)),
            };
            let r = update_batch(m, dt, n, arrays, Some(&mut infos[..n]))?;
            let ns = m.state_len();
            for (p, info) in infos[..n].iter().enumerate() {
                let k = start + p;
                if info.pnewdt.is_nan() {
                    failed += 1;
                    let mut x: Vec<f64> = (0..ns).map(|c| self.xn[k + nb * c]).collect();
                    let (f0, f1) = (&a[9 * p..9 * p + 9], &b[9 * p..9 * p + 9]);
                    let (f0, f1): (Mat3, Mat3) = (
                        f0.try_into().unwrap_or([0.0; 9]),
                        f1.try_into().unwrap_or([0.0; 9]),
                    );
                    let code = match m.update(dt, &f0, &f1, &mut [0.0; 6], &mut x) {
                        Err(e) => code_of(e.kind),
                        Ok(_) => TrStatus::TR_ERR_INTEGRATION,
                    };
                    self.xn[k + nb * ns] = f64::from(code as c_int);
                    continue;
                }
                self.xn[k + nb * ns] = f64::from(status_of(info) as c_int);
                for (c, &v) in VUMAT_STRESS[..ncomp].iter().enumerate() {
                    self.sn[k + nb * c] = sig[6 * p + v];
                }
                let inelastic = self.eeo.map_or(0.0, |e| e[k]) + info.dissipated_energy / rho0;
                if let Some(e) = self.een.as_deref_mut() {
                    e[k] = inelastic;
                }
                if let Some(e) = self.ein.as_deref_mut() {
                    e[k] = info.stored_energy + inelastic;
                }
            }
            if first.is_none() {
                first = r.first_error.map(|(p, e)| (start + p, e));
            }
            start += n;
        }
        Ok((failed, first))
    }
}

/// Abaqus/Explicit VUMAT (Fortran name `VUMAT`, classic argument list with `lanneal` and a
/// scalar `dt`) over `nblock` points. Arrays are Fortran `(nblock, ncomp)`, i.e.
/// component-major: component `c` of point `k` at `[k + nblock * c]`.
///
/// Supported: `ndir` = 3 with `nshr` = 3 or 1. Stress order 11, 22, 33, 12, 23, 31 (tensor
/// shear); `defgrad` F11, F22, F33, F12, F23, F31, F21, F32, F13 (3-D) or F11, F22, F33, F12,
/// F21. Convention: `defgradOld`/`defgradNew` are taken as the total deformation gradient in
/// the frame in which the stress is returned, and `stressNew` is the Cauchy stress in that
/// frame. The model is isotropic, so when Abaqus passes the stretch-like deformation gradient
/// of its corotational frame the result is exactly the corotational Cauchy stress it expects.
///
/// Required: nblock, ndir, nshr, nstatev, nprops, dt, props, defgradOld, defgradNew,
/// stressOld, stateOld, stressNew, stateNew; everything else may be NULL. `stateNew` receives
/// the library's state (an all-zero `stateOld` point is initialised first) followed by the
/// status slot `umat_status` (`nstatev` = `tr_umat_nstatv`; component `nstatev - 1` of each
/// point receives its `TrStatus` code); with `lanneal` = 1 every point is reset to zero
/// stress and the initial state. `enerInternNew` = stored + dissipated energy per unit mass
/// and `enerInelasNew` = `enerInelasOld` + dissipated energy per unit mass, when given. A
/// point that cannot be updated keeps its old stress, state and energies (its status slot
/// receives the error code), and the block's first error goes to stderr (rate-limited; with
/// `abort_on_error` = 1 the process stops after printing it). `voigt_order` and `tangent`
/// are not read: VUMAT's order is fixed and it returns no tangent.
///
/// # Safety
/// Every non-NULL pointer must be valid for the Abaqus-documented extent (`nblock` points of
/// the stated number of components, `props` of `nprops`) and not written by another thread
/// during the call; the "New" arrays must not overlap the "Old" ones.
#[allow(clippy::too_many_arguments)]
#[no_mangle]
pub unsafe extern "C" fn vumat_(
    nblock: *const c_int,
    ndir: *const c_int,
    nshr: *const c_int,
    nstatev: *const c_int,
    nfieldv: *const c_int,
    nprops: *const c_int,
    lanneal: *const c_int,
    step_time: *const f64,
    total_time: *const f64,
    dt: *const f64,
    cmname: *const c_char,
    coord_mp: *const f64,
    char_length: *const f64,
    props: *const f64,
    density: *const f64,
    strain_inc: *const f64,
    rel_spin_inc: *const f64,
    temp_old: *const f64,
    stretch_old: *const f64,
    defgrad_old: *const f64,
    field_old: *const f64,
    stress_old: *const f64,
    state_old: *const f64,
    ener_intern_old: *const f64,
    ener_inelas_old: *const f64,
    temp_new: *const f64,
    stretch_new: *const f64,
    defgrad_new: *const f64,
    field_new: *const f64,
    stress_new: *mut f64,
    state_new: *mut f64,
    ener_intern_new: *mut f64,
    ener_inelas_new: *mut f64,
    cmname_len: usize,
) {
    let _ = (
        nfieldv,
        step_time,
        total_time,
        cmname,
        coord_mp,
        char_length,
        density,
    );
    let _ = (
        strain_inc,
        rel_spin_inc,
        temp_old,
        stretch_old,
        field_old,
        temp_new,
    );
    let _ = (stretch_new, field_new, cmname_len);
    let r = guarded(|| {
        // SAFETY: every pointer is NULL or valid for its documented extent (contract above).
        unsafe {
            let nb = count(req(nblock, "nblock")?, "nblock")?;
            let ndir = count(req(ndir, "ndir")?, "ndir")?;
            let nshr = count(req(nshr, "nshr")?, "nshr")?;
            if ndir != 3 || !(nshr == 1 || nshr == 3) {
                return Err(unsupported(format!(
                    "only ndir = 3 with nshr = 3 or 1 is supported, got ndir = {ndir}, nshr = {nshr}"
                )));
            }
            let (ncomp, nf) = (ndir + nshr, ndir + 2 * nshr);
            let (m, ns) = material_of(["nprops", "props", "nstatev"], nprops, props, nstatev)?;
            let dt = req(dt, "dt")?;
            let anneal = opt(lanneal) == Some(1);
            let fo = arr(defgrad_old, nb * nf, "defgradOld")?;
            let fnew = arr(defgrad_new, nb * nf, "defgradNew")?;
            let so = arr(stress_old, nb * ncomp, "stressOld")?;
            let xo = arr(state_old, nb * (ns + STATUS_SLOTS), "stateOld")?;
            let sn = arr_mut(stress_new, nb * ncomp, "stressNew")?;
            let xn = arr_mut(state_new, nb * (ns + STATUS_SLOTS), "stateNew")?;
            let energies = |p: *const f64| -> Result<Option<&[f64]>, Fail> {
                if p.is_null() {
                    Ok(None)
                } else {
                    arr(p, nb, "energy").map(Some)
                }
            };
            let (eio, eeo) = (energies(ener_intern_old)?, energies(ener_inelas_old)?);
            let ein = if ener_intern_new.is_null() {
                None
            } else {
                Some(arr_mut(ener_intern_new, nb, "enerInternNew")?)
            };
            let een = if ener_inelas_new.is_null() {
                None
            } else {
                Some(arr_mut(ener_inelas_new, nb, "enerInelasNew")?)
            };
            let mut block = Block {
                nb,
                nshr,
                fo,
                fnew,
                sn,
                xn,
                eeo,
                ein,
                een,
            };
            block.start_from_old(&m, anneal, so, xo, eio)?;
            if anneal {
                block.sn.fill(0.0);
                return Ok((0, None));
            }
            block.update(&m, dt)
        }
    });
    // SAFETY: as `material_of` (contract above).
    let abort = unsafe { abort_requested(nprops, props) };
    match r {
        Ok((_, None)) => {}
        Ok((failed, Some((k, e)))) => report(
            "vumat_",
            None,
            None,
            &format!(
                "{failed} point(s) of the block kept their old stress and state; first: point {} of {}: {}",
                k + 1,
                // SAFETY: nblock was read successfully above, so it is valid for a read.
                unsafe { opt(nblock) }.unwrap_or(0),
                e.message
            ),
            abort,
        ),
        Err(f) => report("vumat_", None, None, &f.message, abort),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tensor::IDENTITY;

    #[test]
    fn column_major_to_row_major() {
        // Fortran a(i,j) = 10 i + j at i + 3 j.
        let col: Vec<f64> = (0..9).map(|k| (10 * (k % 3) + k / 3) as f64).collect();
        let f = row_major(&col);
        for i in 0..3 {
            for j in 0..3 {
                assert_eq!(f[3 * i + j], (10 * i + j) as f64);
            }
        }
    }

    #[test]
    fn undamaged_tangent_at_rest_is_k0_and_g0() {
        // With heating on the update follows the isentrope, whose modulus at rest is
        // K0 = rho0 C0^2 (spec 23.1); G is G0 with no damage.
        let mut p = Params::preset("basalt").unwrap();
        p.set("damage_model", 0.0).unwrap();
        let m = Material::new(p.clone()).unwrap();
        let mut x = vec![0.0; m.state_len()];
        m.init_state(&mut x).unwrap();
        let (k, g) = tangent_moduli(&m, &IDENTITY, &x);
        assert!((k / p.bulk_modulus() - 1.0).abs() < 1e-4, "K = {k:e}");
        assert!((g / p.shear_modulus() - 1.0).abs() < 1e-4, "G = {g:e}");
    }

    #[test]
    fn the_message_budget_writes_max_then_one_notice_then_nothing() {
        let b = MessageBudget::new(3);
        let got: Vec<Admit> = (0..6).map(|_| b.admit()).collect();
        use Admit::*;
        assert_eq!(got, [Write, Write, Write, Notice, Drop, Drop]);
    }

    #[test]
    fn small_strain_kinematics_is_i_plus_the_tensor_strain() {
        // Engineering shear gamma_12 = 2e-3 is the tensor strain 1e-3 on both sides.
        let f = small_strain_f(&[1e-3, -2e-3, 3e-3, 2e-3, 4e-3, 6e-3]);
        assert_eq!(f, [1.001, 1e-3, 2e-3, 1e-3, 0.998, 3e-3, 2e-3, 3e-3, 1.003]);
        // Caller order 1 (12, 23, 13) to the library's (12, 13, 23).
        let v = library_voigt(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0], &CALLER_ORDER[1]);
        assert_eq!(v, [1.0, 2.0, 3.0, 4.0, 6.0, 5.0]);
        let v = library_voigt(&[1.0, 2.0, 3.0, 4.0], &CALLER_ORDER[1]);
        assert_eq!(v, [1.0, 2.0, 3.0, 4.0, 0.0, 0.0]);
    }

    #[test]
    fn cache_returns_the_same_material_for_the_same_bits() {
        let props = Params::preset("pyrex").unwrap().to_props();
        let a = cached_material(&props).unwrap();
        let b = cached_material(&props).unwrap();
        assert!(Rc::ptr_eq(&a, &b));
        let mut other = props;
        other[0] *= 1.0 + f64::EPSILON;
        let c = cached_material(&other).unwrap();
        assert!(!Rc::ptr_eq(&a, &c));
    }
}

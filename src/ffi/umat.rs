//! Abaqus-compatible entry points: `umat_` (Abaqus/Standard) and `vumat_` (Abaqus/Explicit),
//! thin adapters over [`Material::update`] and [`update_batch`] with the Fortran calling
//! convention (every argument by reference, column-major arrays, a hidden CHARACTER length
//! after the last argument, never read).
//!
//! Conventions shared by both (see `docs/c-api.md`):
//! - `PROPS` is the native property array ([`crate::PROPERTIES`] in order), `NPROPS` checked.
//! - `STATEV` holds exactly the library's state (`NSTATV` = `tr_material_state_len`). A state
//!   that is all zeros is taken as "not yet initialised" and replaced by the initial state
//!   first (unambiguous: an initialised state has a positive temperature when heating is on,
//!   and is all zeros anyway when it is off), so hosts that start STATEV at 0 need no SDVINI.
//! - The kinematics come from the deformation gradients only; the stress is Cauchy, in the
//!   frame of the deformation gradients given.
//! - On any error the stress and state are left as they came in, a message naming element,
//!   point and cause goes to stderr, and (for `umat_`) PNEWDT is lowered to at most 0.5 so the
//!   host never accepts the increment.
//! - The material built from `PROPS` is cached per thread (a few entries keyed by the exact
//!   bits of `PROPS`): building one computes the flaw bins and the EOS energy table, which
//!   costs far more than an update. The cache only saves work: a [`Material`] is immutable
//!   and deterministic, so results are identical with or without it.

use std::cell::RefCell;
use std::ffi::{c_char, c_int};
use std::io::Write;
use std::rc::Rc;

use super::boundary::{fail, guarded_with, Fail};
use super::capi::TrStatus::{TR_ERR_INVALID_ARGUMENT, TR_ERR_INVALID_PARAMETER};
use super::pointers::{array as arr, array_mut as arr_mut, count, opt, req, write_opt};
use crate::batch::{update_batch, BatchArrays, Strided, StridedMut, Strides};
use crate::material::{Material, StepInfo, UpdateError};
use crate::params::{ParamError, Params};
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
/// length, which the state-length argument `nstatv` must equal; `names` spells the three
/// arguments as the entry point does.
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
    if nstatv != ns {
        return Err(unsupported(format!(
            "{n_state} must be {ns} for these {props_name} (the library's state length), got {nstatv}"
        )));
    }
    Ok((m, ns))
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

/// Writes the initial state into `x` when it is all zeros ("not yet initialised").
fn init_if_zero(m: &Material, x: &mut [f64]) -> Result<(), Fail> {
    if x.iter().all(|&v| v == 0.0) {
        m.init_state(x)?;
    }
    Ok(())
}

fn report(entry: &str, noel: Option<c_int>, npt: Option<c_int>, message: &str) {
    let at = match (noel, npt) {
        (Some(e), Some(p)) => format!(" (element {e}, point {p})"),
        _ => String::new(),
    };
    let _ = writeln!(std::io::stderr(), "tonge_ramesh {entry}{at}: {message}");
}

/// Relative size of the finite-difference perturbations of the tangent.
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

/// Isotropic stiffness with bulk modulus `k` and shear modulus `g`, column-major
/// `ntens x ntens` (engineering shear strains), written into `ddsdde`.
fn isotropic_stiffness(ddsdde: &mut [f64], ntens: usize, ndi: usize, k: f64, g: f64) {
    let lambda = k - 2.0 * g / 3.0;
    for j in 0..ntens {
        for i in 0..ntens {
            ddsdde[i + ntens * j] = match (i < ndi, j < ndi) {
                (true, true) if i == j => lambda + 2.0 * g,
                (true, true) => lambda,
                (false, false) if i == j => g,
                _ => 0.0,
            };
        }
    }
}

/// Abaqus/Standard UMAT (Fortran name `UMAT`): advances one integration point.
///
/// Supported elements: `NDI` = 3 with `NSHR` = 3 (3-D, `NTENS` = 6) or `NSHR` = 1 (plane strain
/// and axisymmetric, `NTENS` = 4); stress and strain order 11, 22, 33, 12(, 13, 23). Required:
/// STRESS, STATEV, DDSDDE, DTIME, NTENS, NSTATV, PROPS, NPROPS, DFGRD0, DFGRD1; every other
/// pointer may be NULL (NDI defaults to 3, NSHR to NTENS - NDI).
///
/// Outputs on success: STRESS (Cauchy, Pa); STATEV (the library's state); DDSDDE (isotropic,
/// bulk modulus = the current tangent, shear modulus = the current damaged one, both by finite
/// differences with the state frozen); SSE = stored energy W/rho0 [J/kg]; SPD accumulates the
/// dissipated energy / rho0; RPL, DDSDDT, DRPLDE, DRPLDT = 0; TEMP = the material's temperature
/// at the end of the increment when heating is on (the temperature lives in STATEV; TEMP and
/// DTEMP are not read); PNEWDT lowered to the step-cut factor when the increment asks for a
/// cut (an incoming PNEWDT that is not positive, as CalculiX's -1, counts as unset). STRAN, DSTRAN, TIME, PREDEF, DPRED, CMNAME, COORDS, DROT, CELENT, LAYER, KSPT, JSTEP,
/// KINC and SCD are not used.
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
    let _ = (
        scd, stran, dstran, time, dtemp, predef, dpred, cmname, coords, drot, celent,
    );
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
            let dt = req(dtime, "DTIME")?;
            let f0 = row_major(arr(dfgrd0, 9, "DFGRD0")?);
            let f1 = row_major(arr(dfgrd1, 9, "DFGRD1")?);
            let statev = arr_mut(statev, ns, "STATEV")?;
            let stress = arr_mut(stress, ntens, "STRESS")?;
            let ddsdde = arr_mut(ddsdde, ntens * ntens, "DDSDDE")?;
            // The optional outputs are checked before anything is written (a misaligned one
            // found after the commit left STRESS and STATEV written under an error).
            let mut zeroed = Vec::new();
            for (p, n, what) in [
                (ddsddt, ntens, "DDSDDT"),
                (drplde, ntens, "DRPLDE"),
                (drpldt, 1, "DRPLDT"),
            ] {
                if !p.is_null() {
                    zeroed.push(arr_mut(p, n, what)?);
                }
            }
            let mut x = statev.to_vec();
            init_if_zero(&m, &mut x)?;
            let mut sig = [0.0; 6];
            let info = m.update(dt, &f0, &f1, &mut sig, &mut x)?;
            let (k, g) = tangent_moduli(&m, &f1, &x);
            // Commit: nothing above wrote the caller's arrays.
            stress.copy_from_slice(&sig[..ntens]);
            statev.copy_from_slice(&x);
            isotropic_stiffness(ddsdde, ntens, ndi, k, g);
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
                temp.write_unaligned(x[i]);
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
            report("umat_", noel, npt, &f.message);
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
    /// the stress and energies of the updated points. Returns the number of points not
    /// updated and the first failure.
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
            for (p, info) in infos[..n].iter().enumerate() {
                let k = start + p;
                if info.pnewdt.is_nan() {
                    failed += 1;
                    continue;
                }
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
/// the library's state (`nstatev` = `tr_material_state_len`; an all-zero `stateOld` point is
/// initialised first); with `lanneal` = 1 every point is reset to zero stress and the initial
/// state. `enerInternNew` = stored + dissipated energy per unit mass and `enerInelasNew` =
/// `enerInelasOld` + dissipated energy per unit mass, when given. A point that cannot be
/// updated keeps its old stress, state and energies, and the block's first error goes to
/// stderr.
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
            let xo = arr(state_old, nb * ns, "stateOld")?;
            let sn = arr_mut(stress_new, nb * ncomp, "stressNew")?;
            let xn = arr_mut(state_new, nb * ns, "stateNew")?;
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
        ),
        Err(f) => report("vumat_", None, None, &f.message),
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

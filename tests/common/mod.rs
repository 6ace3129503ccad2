//! Helpers shared by the integration tests (each test file uses only some of them).
#![allow(dead_code)]

use std::ffi::c_int;
use std::ptr::{null, null_mut};

use tonge_ramesh::params::property_index;
pub use tonge_ramesh::tensor::diag;
use tonge_ramesh::tensor::Mat3;
use tonge_ramesh::{Material, Params};

/// A preset with some properties changed (validated once, after every change).
pub fn params(name: &str, sets: &[(&str, f64)]) -> Params {
    let mut p = Params::preset(name).unwrap();
    for &(k, v) in sets {
        p.set_unchecked(property_index(k).unwrap(), v);
    }
    p.validate().unwrap_or_else(|e| panic!("{e}"));
    p
}

/// The material of [`params`].
pub fn material(name: &str, sets: &[(&str, f64)]) -> Material {
    Material::new(params(name, sets)).unwrap()
}

/// A freshly initialised state of `m`.
pub fn fresh(m: &Material) -> Vec<f64> {
    let mut s = vec![0.0; m.state_len()];
    m.init_state(&mut s).unwrap();
    s
}

/// An axisymmetric stretch F = diag(e^axial, e^lateral, e^lateral) (logarithmic strains).
pub fn stretch(axial: f64, lateral: f64) -> Mat3 {
    diag(axial.exp(), lateral.exp(), lateral.exp())
}

/// The undamaged response at a deformation gradient F reached from (F = I, θ = θ_init = θ0)
/// along the isentrope, computed here from the properties alone (MODEL_SPEC §22.3 a, c, g,
/// §23.1, §23.7), independently of the library's EOS table.
#[derive(Clone, Copy, Debug)]
pub struct Undamaged {
    /// Cauchy stress, Voigt 11, 22, 33, 12, 13, 23 \[Pa\].
    pub stress: [f64; 6],
    /// θ = θ_init e^{Γ0 η} \[K\] (§23.1).
    pub temperature: f64,
    /// Specific stored energy W/ρ0 = E + ½ G0 (tr b̄ − 3)/ρ0 \[J/kg\] (§22.3 g, SSE).
    pub stored_energy: f64,
    /// K_t = dP0/dη along the isentrope \[Pa\] (§3.4).
    pub tangent_bulk: f64,
    /// Wave-speed hint c_L of §23.7 \[m/s\].
    pub wave_speed: f64,
    /// The moduli of the frozen-state elastic tangent: K = J K_t (d mean σ / d ln J) and
    /// G = G0 (tr b̄/3)/J (dσ_ij/dγ_ij averaged over the three planes) \[Pa\].
    pub tangent_moduli: (f64, f64),
}

/// P0(η, E) = p_H(η)(1 − Γ0η/2) + Γ0ρ0E and p_H, dp_H/dη (§22.3 a, §3.4).
fn mie_gruneisen(p: &Params, eta: f64, e: f64) -> (f64, f64, f64) {
    let (k0, s, g) = (p.bulk_modulus(), p.hugoniot_slope(), p.gruneisen_gamma());
    let (ph, dph) = if eta > 0.0 {
        let den = 1.0 - s * eta;
        (
            k0 * eta / (den * den),
            k0 * (1.0 + s * eta) / (den * den * den),
        )
    } else {
        (k0 * eta, k0)
    };
    (ph * (1.0 - 0.5 * g * eta) + g * p.density() * e, ph, dph)
}

/// The specific energy E(η) on the isentrope through (η = 0, E = 0): dE/dη = P0(η, E)/ρ0
/// (de = −P dv with v = (1 − η)/ρ0), integrated by classical RK4 with 4000 steps (error far
/// below 1e-12 relative for |η| ≤ 0.1).
pub fn isentrope_energy(p: &Params, eta: f64) -> f64 {
    let rho0 = p.density();
    let n = 4000;
    let h = eta / n as f64;
    let rate = |x: f64, e: f64| mie_gruneisen(p, x, e).0 / rho0;
    let mut e = 0.0;
    for k in 0..n {
        let x = k as f64 * h;
        let k1 = rate(x, e);
        let k2 = rate(x + 0.5 * h, e + 0.5 * h * k1);
        let k3 = rate(x + 0.5 * h, e + 0.5 * h * k2);
        let k4 = rate(x + h, e + h * k3);
        e += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    e
}

/// [`Undamaged`] at a row-major F (det F > 0, heating on, Mie–Grüneisen EOS).
pub fn undamaged(p: &Params, f: &Mat3) -> Undamaged {
    let j = tonge_ramesh::tensor::det(f);
    let eta = 1.0 - j;
    let (g0, rho0, gam) = (p.shear_modulus(), p.density(), p.gruneisen_gamma());
    let e = isentrope_energy(p, eta);
    let (p0, ph, dph) = mie_gruneisen(p, eta, e);
    // dP0/dη = p_H'(1 − Γ0η/2) − Γ0 p_H/2 + Γ0 ρ0 dE/dη, dE/dη = P0/ρ0
    let kt = if eta > 0.0 {
        dph * (1.0 - 0.5 * gam * eta) - 0.5 * gam * ph + gam * p0
    } else {
        p.bulk_modulus()
    };
    let b = tonge_ramesh::tensor::mul(f, &tonge_ramesh::tensor::transpose(f));
    let scale = j.powf(-2.0 / 3.0);
    let tr = scale * (b[0] + b[4] + b[8]);
    let dev = |i: usize, k: usize| scale * b[3 * i + k] - if i == k { tr / 3.0 } else { 0.0 };
    let sig = |i: usize, k: usize| -if i == k { p0 } else { 0.0 } + g0 * dev(i, k) / j;
    let rho = rho0 / j;
    Undamaged {
        stress: [
            sig(0, 0),
            sig(1, 1),
            sig(2, 2),
            sig(0, 1),
            sig(0, 2),
            sig(1, 2),
        ],
        temperature: p.initial_temperature() * (gam * eta).exp(),
        stored_energy: e + 0.5 * g0 * (tr - 3.0) / rho0,
        tangent_bulk: kt,
        wave_speed: ((j * kt + 4.0 / 3.0 * g0 * (tr / 3.0) / j) / rho).sqrt(),
        tangent_moduli: (j * kt, g0 * (tr / 3.0) / j),
    }
}

/// Whether `value` agrees with a number printed as `text` (e.g. "2920.29", "5.069736e10") to
/// the printed digits: within half a unit of the last printed digit (plus 1e-12 relative
/// for round-off). The tolerance of a comparison with a quoted value is what its quote
/// carries, no more and no less.
pub fn printed(value: f64, text: &str) -> bool {
    let (mantissa, exp) = match text.split_once(['e', 'E']) {
        Some((m, e)) => (m, e.parse::<i32>().unwrap()),
        None => (text, 0),
    };
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len() as i32);
    let quoted: f64 = text.parse().unwrap();
    let half_unit = 0.5 * 10f64.powi(exp - decimals);
    (value - quoted).abs() <= half_unit + 1e-12 * quoted.abs()
}

/// Asserts [`printed`], naming the quantity.
#[track_caller]
pub fn assert_printed(what: &str, value: f64, text: &str) {
    assert!(
        printed(value, text),
        "{what}: {value:.12e} is not {text} to its printed digits"
    );
}

/// The arguments of one `umat_` call that the tests give: every other pointer is NULL, the
/// hidden CHARACTER length 0, and NDI = 3, NSHR = NTENS − 3. Each pointer must be NULL or
/// valid for the extent `umat_` documents.
#[derive(Clone, Copy)]
pub struct UmatArgs<'a> {
    pub stress: *mut f64,
    pub statev: *mut f64,
    pub ddsdde: *mut f64,
    pub sse: *mut f64,
    pub spd: *mut f64,
    pub ddsddt: *mut f64,
    pub stran: *const f64,
    pub dstran: *const f64,
    pub dtime: f64,
    pub temp: *mut f64,
    pub ntens: c_int,
    pub nstatv: c_int,
    pub props: &'a [f64],
    pub pnewdt: *mut f64,
    pub celent: *const f64,
    pub dfgrd0: *const f64,
    pub dfgrd1: *const f64,
    pub noel: *const c_int,
    pub npt: *const c_int,
}

impl Default for UmatArgs<'_> {
    fn default() -> Self {
        UmatArgs {
            stress: null_mut(),
            statev: null_mut(),
            ddsdde: null_mut(),
            sse: null_mut(),
            spd: null_mut(),
            ddsddt: null_mut(),
            stran: null(),
            dstran: null(),
            dtime: 0.0,
            temp: null_mut(),
            ntens: 6,
            nstatv: 0,
            props: &[],
            pnewdt: null_mut(),
            celent: null(),
            dfgrd0: null(),
            dfgrd1: null(),
            noel: null(),
            npt: null(),
        }
    }
}

/// Calls `umat_` with `a`.
///
/// # Safety
/// Every pointer of `a` is NULL or valid for the extent `umat_` documents.
pub unsafe fn call_umat(a: &UmatArgs<'_>) {
    let (ndi, nshr) = (3 as c_int, a.ntens - 3);
    let nprops = a.props.len() as c_int;
    let (none, int_none) = (null::<f64>(), null::<c_int>());
    // SAFETY: the caller's pointers are NULL or valid (above); the rest are NULL, which
    // umat_ accepts for every argument it does not need.
    unsafe {
        tonge_ramesh::umat::umat_(
            a.stress,
            a.statev,
            a.ddsdde,
            a.sse,
            a.spd,
            null_mut(),
            null_mut(),
            a.ddsddt,
            null_mut(),
            null_mut(),
            a.stran,
            a.dstran,
            none,
            &a.dtime,
            a.temp,
            none,
            none,
            none,
            null(),
            &ndi,
            &nshr,
            &a.ntens,
            &a.nstatv,
            a.props.as_ptr(),
            &nprops,
            none,
            none,
            a.pnewdt,
            a.celent,
            a.dfgrd0,
            a.dfgrd1,
            a.noel,
            a.npt,
            int_none,
            int_none,
            int_none,
            int_none,
            0,
        );
    }
}

/// The arrays of one `vumat_` call, each (nblock, ncomp) column-major; the optional ones
/// (the energies) may be NULL, every argument `vumat_` does not read is NULL.
#[derive(Clone, Copy)]
pub struct VumatArgs<'a> {
    pub nblock: c_int,
    pub nshr: c_int,
    pub nstatev: c_int,
    pub props: &'a [f64],
    pub dt: f64,
    pub defgrad_old: *const f64,
    pub defgrad_new: *const f64,
    pub stress_old: *const f64,
    pub state_old: *const f64,
    pub ener_intern_old: *const f64,
    pub ener_inelas_old: *const f64,
    pub stress_new: *mut f64,
    pub state_new: *mut f64,
    pub ener_intern_new: *mut f64,
    pub ener_inelas_new: *mut f64,
}

/// Calls `vumat_` with `a` (NDIR = 3, no field variables, no annealing).
///
/// # Safety
/// Every pointer of `a` is NULL or valid for the extent `vumat_` documents.
pub unsafe fn call_vumat(a: &VumatArgs) {
    let (ndir, nfieldv, lanneal) = (3 as c_int, 0 as c_int, 0 as c_int);
    let nprops = a.props.len() as c_int;
    let none = null::<f64>();
    // SAFETY: the caller's pointers are NULL or valid (above); the rest are NULL, which
    // vumat_ accepts for every argument it does not read.
    unsafe {
        tonge_ramesh::umat::vumat_(
            &a.nblock,
            &ndir,
            &a.nshr,
            &a.nstatev,
            &nfieldv,
            &nprops,
            &lanneal,
            none,
            none,
            &a.dt,
            null(),
            none,
            none,
            a.props.as_ptr(),
            none,
            none,
            none,
            none,
            none,
            a.defgrad_old,
            none,
            a.stress_old,
            a.state_old,
            a.ener_intern_old,
            a.ener_inelas_old,
            none,
            none,
            a.defgrad_new,
            none,
            a.stress_new,
            a.state_new,
            a.ener_intern_new,
            a.ener_inelas_new,
            0,
        );
    }
}

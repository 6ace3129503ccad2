//! The two Abaqus entry points against each other and against the spec: `vumat_` and `umat_`
//! on the same multi-increment, damaging, rotated plane path (one shear component, a block
//! larger than `vumat_`'s internal chunk); SPD on damaging increments; NULL DFGRD0 as well as
//! NULL DFGRD1; MODEL_SPEC §23.3's uniaxial-strain stress through every `umat_` kinematics.

mod common;

use std::ffi::c_int;
use std::ptr::null;

use tonge_ramesh::capi::TrStatus;
use tonge_ramesh::tensor::{diag, mul, Mat3};
use tonge_ramesh::{Material, Params};

/// Points per `vumat_` block: more than the 64 points `vumat_` updates per internal chunk
/// (`VUMAT_CHUNK` in src/ffi/umat.rs), so the block spans a full and a partial chunk.
const NBLOCK: usize = 100;

/// What one `umat_` call needs besides the kinematics.
struct Umat {
    props: Vec<f64>,
    nstatv: c_int,
    /// CELENT, NOEL and NPT, when given (else NULL).
    site: Option<(f64, c_int, c_int)>,
}

/// What one `umat_` call returned.
#[derive(Clone, Debug)]
struct UmatOut {
    stress: Vec<f64>,
    statev: Vec<f64>,
    ddsdde: Vec<f64>,
    sse: f64,
    spd: f64,
    temp: f64,
    pnewdt: f64,
}

/// How `umat_` receives the kinematics: deformation gradients (row-major here, passed
/// column-major; either may be withheld) and/or the strains STRAN, DSTRAN.
struct Kinematics<'a> {
    dfgrd0: Option<&'a Mat3>,
    dfgrd1: Option<&'a Mat3>,
    stran: Option<&'a [f64]>,
    dstran: Option<&'a [f64]>,
}

fn column_major(f: &Mat3) -> [f64; 9] {
    std::array::from_fn(|k| f[3 * (k % 3) + k / 3])
}

impl Umat {
    fn new(preset: &str) -> Umat {
        Umat::of(Params::preset(preset).unwrap())
    }

    fn of(p: Params) -> Umat {
        let m = Material::new(p.clone()).unwrap();
        Umat {
            props: p.to_props().to_vec(),
            nstatv: tonge_ramesh::umat::umat_nstatv(&m) as c_int,
            site: None,
        }
    }

    /// One call with NDI = 3 and NSHR = ntens − 3, starting from `start`.
    fn call(&self, start: &UmatOut, ntens: usize, dt: f64, k: &Kinematics) -> UmatOut {
        let mut out = start.clone();
        let (f0, f1) = (k.dfgrd0.map(column_major), k.dfgrd1.map(column_major));
        let ptr = |o: Option<&[f64]>| o.map_or(null(), |v| v.as_ptr());
        let site = self.site.as_ref();
        let (celent, noel, npt) = (
            site.map_or(null(), |s| &s.0 as *const f64),
            site.map_or(null(), |s| &s.1 as *const c_int),
            site.map_or(null(), |s| &s.2 as *const c_int),
        );
        // SAFETY: every array has the extent umat_ documents (STRESS and STRAN NTENS, DDSDDE
        // NTENS², STATEV NSTATV, PROPS NPROPS, DFGRD 9) or is NULL where it may be.
        unsafe {
            common::call_umat(&common::UmatArgs {
                stress: out.stress.as_mut_ptr(),
                statev: out.statev.as_mut_ptr(),
                ddsdde: out.ddsdde.as_mut_ptr(),
                sse: &mut out.sse,
                spd: &mut out.spd,
                stran: ptr(k.stran),
                dstran: ptr(k.dstran),
                dtime: dt,
                temp: &mut out.temp,
                ntens: ntens as c_int,
                nstatv: self.nstatv,
                props: &self.props,
                pnewdt: &mut out.pnewdt,
                dfgrd0: f0.as_ref().map_or(null(), |f| f.as_ptr()),
                dfgrd1: f1.as_ref().map_or(null(), |f| f.as_ptr()),
                celent,
                noel,
                npt,
                ..Default::default()
            });
        }
        out
    }

    /// A zero STATEV (umat_ initialises it) and zero stress, SSE, SPD.
    fn start(&self, ntens: usize) -> UmatOut {
        UmatOut {
            stress: vec![0.0; ntens],
            statev: vec![0.0; self.nstatv as usize],
            ddsdde: vec![0.0; ntens * ntens],
            sse: 0.0,
            spd: 0.0,
            temp: 0.0,
            pnewdt: 1e30,
        }
    }
}

/// Point k's deformation gradient after `n` increments: uniaxial compression with lateral
/// expansion, U = diag(e^a, e^{−0.26 a}, e^{−0.26 a}) with a = −4e-5 n (1 + k/200), turned by
/// an in-plane rotation about the 3-axis that grows with n, F = R U (the rotation enters
/// through F only; F13 = F31 = F23 = F32 = 0, as an element with one shear component has).
fn path_f(k: usize, n: usize) -> Mat3 {
    let a = -4e-5 * n as f64 * (1.0 + k as f64 / 200.0);
    let u = diag(a.exp(), (-0.26 * a).exp(), (-0.26 * a).exp());
    let angle = 0.4 + 0.002 * n as f64 + 0.03 * k as f64;
    let (s, c) = angle.sin_cos();
    let r = [c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0];
    mul(&r, &u)
}

/// `vumat_` with nshr = 1 and `umat_` with NTENS = 4 on the same 150 increments of 1e-8 s
/// (4000 1/s) for each of 100 points: every increment's stress, state, energies and status
/// slot agree bit for bit (the same `Material::update` on the same F; the boundaries only
/// reorder components: VUMAT's F11 F22 F33 F12 F21 and stress 11 22 33 12, UMAT's
/// column-major DFGRD and stress 11 22 33 12), and vumat_'s enerInelas equals umat_'s SPD
/// exactly (both accumulate dissipation/ρ0 from the same start). SPD grows on every
/// damaging increment by the increment's dissipation: ΔW_d/ρ0 of the state's
/// dissipated-energy slot to 1e-12 relative (the state adds W_d, SPD its ρ0-th part: two
/// roundings), and stays exactly unchanged on an increment without growth.
#[test]
fn vumat_equals_umat_on_a_damaging_rotated_plane_path() {
    let u = Umat::new("basalt");
    let m = Material::new(Params::preset("basalt").unwrap()).unwrap();
    let lay = m.layout().clone();
    let (id, iw) = (lay.damage.unwrap(), lay.dissipated_energy.unwrap());
    let rho0 = m.params().density();
    let (nb, nsv) = (NBLOCK, u.nstatv as usize);
    let mut umats: Vec<UmatOut> = (0..nb).map(|_| u.start(4)).collect();
    // VUMAT arrays, (nblock, ncomp) column-major: component c of point k at [k + nb c].
    let mut stress_old = vec![0.0; nb * 4];
    let mut state_old = vec![0.0; nb * nsv];
    let mut intern_old = vec![0.0; nb];
    let mut inelas_old = vec![0.0; nb];
    // VUMAT's defgrad order with one shear: F11 F22 F33 F12 F21 (row-major indices).
    const FMAP: [usize; 5] = [0, 4, 8, 1, 3];
    let dt = 1e-8;
    let (mut damaging, mut quiet) = (0usize, 0usize);
    for n in 1..=150 {
        let mut fo = vec![0.0; nb * 5];
        let mut fnew = vec![0.0; nb * 5];
        for k in 0..nb {
            let (a, b) = (path_f(k, n - 1), path_f(k, n));
            for (c, &i) in FMAP.iter().enumerate() {
                fo[k + nb * c] = a[i];
                fnew[k + nb * c] = b[i];
            }
        }
        let mut stress_new = vec![f64::NAN; nb * 4];
        let mut state_new = vec![f64::NAN; nb * nsv];
        let mut intern_new = vec![f64::NAN; nb];
        let mut inelas_new = vec![f64::NAN; nb];
        // SAFETY: every array has the (nblock, ncomp) extent vumat_ documents.
        unsafe {
            common::call_vumat(&common::VumatArgs {
                nblock: nb as c_int,
                nshr: 1,
                nstatev: u.nstatv,
                props: &u.props,
                dt,
                defgrad_old: fo.as_ptr(),
                defgrad_new: fnew.as_ptr(),
                stress_old: stress_old.as_ptr(),
                state_old: state_old.as_ptr(),
                ener_intern_old: intern_old.as_ptr(),
                ener_inelas_old: inelas_old.as_ptr(),
                stress_new: stress_new.as_mut_ptr(),
                state_new: state_new.as_mut_ptr(),
                ener_intern_new: intern_new.as_mut_ptr(),
                ener_inelas_new: inelas_new.as_mut_ptr(),
            });
        }
        for (k, before) in umats.iter_mut().enumerate() {
            let (f0, f1) = (path_f(k, n - 1), path_f(k, n));
            let kin = Kinematics {
                dfgrd0: Some(&f0),
                dfgrd1: Some(&f1),
                stran: None,
                dstran: None,
            };
            let after = u.call(before, 4, dt, &kin);
            assert_eq!(
                after.statev[nsv - 1],
                0.0,
                "increment {n}, point {k}: umat_ status"
            );
            for c in 0..4 {
                assert_eq!(
                    stress_new[k + nb * c].to_bits(),
                    after.stress[c].to_bits(),
                    "increment {n}, point {k}, stress component {c}: vumat_ {:e}, umat_ {:e}",
                    stress_new[k + nb * c],
                    after.stress[c]
                );
            }
            for c in 0..nsv {
                assert_eq!(
                    state_new[k + nb * c].to_bits(),
                    after.statev[c].to_bits(),
                    "increment {n}, point {k}, state slot {c}"
                );
            }
            assert_eq!(
                inelas_new[k].to_bits(),
                after.spd.to_bits(),
                "enerInelas = SPD"
            );
            assert_eq!(
                intern_new[k].to_bits(),
                (after.sse + after.spd).to_bits(),
                "enerIntern = SSE + SPD"
            );
            // SPD on damaging increments
            let grew = after.statev[id] > before.statev[id] && before.statev[id] > 0.0;
            let d_spd = after.spd - before.spd;
            let d_w = (after.statev[iw] - before.statev[iw]) / rho0;
            if grew {
                damaging += 1;
                assert!(
                    d_spd > 0.0,
                    "increment {n}, point {k}: damage grew, SPD did not"
                );
                assert!(
                    (d_spd - d_w).abs() <= 1e-12 * after.spd,
                    "increment {n}, point {k}: SPD grew {d_spd:e}, the state's W_d/rho0 {d_w:e}"
                );
            } else if after.statev[id] == before.statev[id] {
                quiet += 1;
                assert_eq!(
                    d_spd, 0.0,
                    "increment {n}, point {k}: no growth, yet SPD moved"
                );
            }
            *before = after;
        }
        stress_old = stress_new;
        state_old = state_new;
        intern_old = intern_new;
        inelas_old = inelas_new;
    }
    let d_min = umats
        .iter()
        .map(|o| o.statev[id])
        .fold(f64::INFINITY, f64::min);
    println!("damaging increments {damaging}, increments without growth {quiet}, least final D {d_min:e}");
    assert!(
        d_min > 1e-4,
        "every point must be damaged at the end (least D {d_min:e})"
    );
    assert!(
        damaging > 10 * NBLOCK && quiet > NBLOCK,
        "the path must have both damaging increments ({damaging}) and quiet ones ({quiet})"
    );
}

/// `umat_` takes the kinematics from DFGRD0 and DFGRD1 only when both are given: with either
/// one NULL it uses STRAN and DSTRAN (bit for bit the strain-only call), and with either one
/// NULL and no strains it is a NULL-pointer error that writes nothing but the status slot and
/// lowers PNEWDT.
#[test]
fn null_dfgrd0_or_dfgrd1_falls_back_to_the_strains() {
    let u = Umat::new("basalt");
    let nsv = u.nstatv as usize;
    let f1 = diag(0.999, 1.0002, 1.0001);
    let stran = [0.0; 6];
    let dstran = [-1e-3, 2e-4, 1e-4, 0.0, 0.0, 0.0];
    // one increment from rest with the strains and the given deformation gradients
    let with_strains = |dfgrd0, dfgrd1| {
        let k = Kinematics {
            dfgrd0,
            dfgrd1,
            stran: Some(&stran),
            dstran: Some(&dstran),
        };
        u.call(&u.start(6), 6, 1e-6, &k)
    };
    let strains_only = with_strains(None, None);
    assert_eq!(strains_only.statev[nsv - 1], 0.0);
    let bits = |o: &UmatOut| -> Vec<u64> {
        o.stress
            .iter()
            .chain(&o.statev)
            .chain(&o.ddsdde)
            .map(|v| v.to_bits())
            .collect()
    };
    let identity = tonge_ramesh::tensor::IDENTITY;
    for (name, f0, f1) in [
        ("NULL DFGRD0", None, Some(&f1)),
        ("NULL DFGRD1", Some(&identity), None),
    ] {
        assert_eq!(
            bits(&with_strains(f0, f1)),
            bits(&strains_only),
            "{name}: the increment is the strain-only one"
        );
        let mut start = u.start(6);
        start.stress = vec![7.0; 6];
        let failed = u.call(
            &start,
            6,
            1e-6,
            &Kinematics {
                dfgrd0: f0,
                dfgrd1: f1,
                stran: None,
                dstran: None,
            },
        );
        assert_eq!(
            failed.statev[nsv - 1],
            TrStatus::TR_ERR_NULL_POINTER as c_int as f64,
            "{name} without strains: the status slot"
        );
        assert_eq!(failed.stress, vec![7.0; 6], "{name}: STRESS untouched");
        assert!(
            failed.statev[..nsv - 1].iter().all(|&v| v == 0.0),
            "{name}: STATEV untouched"
        );
        assert!(failed.pnewdt <= 0.5, "{name}: PNEWDT {}", failed.pnewdt);
    }
}

/// MODEL_SPEC §23.3's uniaxial strain F = diag(0.999, 1, 1) of basalt through every `umat_`
/// kinematics: DFGRD0/DFGRD1, and STRAN/DSTRAN (F = I + ε, the same F here), with NTENS = 6
/// and 4. σ11 = −8.9481254e7 and σ22 = σ33 = −3.1413506e7 Pa to 1e-7 (the spec's 8 digits;
/// stated at θ0 = θ_init = 298 K, and with θ_init = θ0 the pressure depends on η alone, §23.1,
/// so also at the preset's 295 K); TEMP = θ_init e^{Γ0 η} to 1e-13 (an exact exponential);
/// SSE = W/ρ0 of `common::undamaged` to 1e-8 (the EOS table's accuracy in E); SPD = 0 (no
/// growth: §23.3).
#[test]
fn umat_uniaxial_strain_matches_spec() {
    let u = Umat::new("basalt");
    let p = Params::preset("basalt").unwrap();
    let f1 = diag(0.999, 1.0, 1.0);
    let x = common::undamaged(&p, &f1);
    let identity = tonge_ramesh::tensor::IDENTITY;
    let zero = [0.0; 6];
    let de = [-1e-3, 0.0, 0.0, 0.0, 0.0, 0.0];
    for ntens in [6, 4] {
        for by_f in [true, false] {
            let kin = if by_f {
                Kinematics {
                    dfgrd0: Some(&identity),
                    dfgrd1: Some(&f1),
                    stran: None,
                    dstran: None,
                }
            } else {
                Kinematics {
                    dfgrd0: None,
                    dfgrd1: None,
                    stran: Some(&zero[..ntens]),
                    dstran: Some(&de[..ntens]),
                }
            };
            let o = u.call(&u.start(ntens), ntens, 1e-7, &kin);
            let what = format!("NTENS = {ntens}, {}", if by_f { "DFGRD" } else { "STRAN" });
            let close = |q: &str, got: f64, want: f64, tol: f64| {
                assert!(
                    (got / want - 1.0).abs() <= tol,
                    "{what}: {q} = {got:.10e}, expected {want:.10e}"
                );
            };
            close("sigma11", o.stress[0], -8.9481254e7, 1e-7);
            close("sigma22", o.stress[1], -3.1413506e7, 1e-7);
            close("sigma33", o.stress[2], -3.1413506e7, 1e-7);
            close("TEMP", o.temp, x.temperature, 1e-13);
            close("SSE", o.sse, x.stored_energy, 1e-8);
            assert_eq!(o.spd, 0.0, "{what}: SPD");
            assert!(o.stress[3..].iter().all(|&s| s == 0.0), "{what}: shear");
        }
    }
}

/// `umat_` carries granular flow with no change of signature: NSTATV grows by the eight
/// granular slots (queried as ever through `umat_nstatv`), an all-zero STATEV is initialised
/// to b̄_e = I, J_GP = 1, and every increment of a compression through failure and 30
/// increments beyond equals `Material::update` on the same F bit for bit; the failed point
/// still carries a deviator (eq. 9 would leave none) and has dilated (J_GP > 1).
#[test]
fn umat_carries_granular_flow() {
    let mut p = Params::preset("basalt").unwrap();
    p.set("granular_flow", 1.0).unwrap();
    let m = Material::new(p.clone()).unwrap();
    let off = Material::preset("basalt").unwrap();
    let u = Umat::of(p.clone());
    assert_eq!(u.nstatv as usize, tonge_ramesh::umat::umat_nstatv(&off) + 8);
    let lay = m.layout().clone();
    let (i_fail, i_jgp) = (
        lay.failed.unwrap(),
        lay.offset("granular_volume_ratio").unwrap(),
    );
    let f = |n: usize| {
        let a = -4e-4 * n as f64;
        diag(a.exp(), (-0.26 * a).exp(), (-0.26 * a).exp())
    };
    let dt = 1e-7;
    let mut out = u.start(6);
    let mut state = vec![0.0; m.state_len()];
    m.init_state(&mut state).unwrap();
    let mut sig = [0.0; 6];
    let mut after_failure = 0;
    for n in 1..400 {
        let (f0, f1) = (f(n - 1), f(n));
        let kin = Kinematics {
            dfgrd0: Some(&f0),
            dfgrd1: Some(&f1),
            stran: None,
            dstran: None,
        };
        out = u.call(&out, 6, dt, &kin);
        m.update(dt, &f0, &f1, &mut sig, &mut state).unwrap();
        assert_eq!(
            out.statev[u.nstatv as usize - 1],
            0.0,
            "increment {n}: status"
        );
        assert_eq!(
            out.statev[..state.len()]
                .iter()
                .map(|v| v.to_bits())
                .collect::<Vec<_>>(),
            state.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            "increment {n}: state"
        );
        assert_eq!(
            out.stress.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            sig.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            "increment {n}: stress"
        );
        if state[i_fail] != 0.0 {
            after_failure += 1;
            if after_failure == 30 {
                break;
            }
        }
    }
    assert_eq!(after_failure, 30, "the path must reach failure");
    assert!(
        sig[0] - sig[1] < -1e7,
        "failed point keeps a deviator: {sig:?}"
    );
    assert!(state[i_jgp] > 1.0, "J_GP = {}", state[i_jgp]);
}

/// `umat_` with flaw sampling: the first increment samples the point with V = CELENT³ and
/// seed point_seed(0, NOEL·64 + NPT); the next increment keeps the realisation; without
/// CELENT the call fails and leaves the library's part of STATEV as it was.
#[test]
fn umat_samples_flaws_with_celent_cubed() {
    let mut p = Params::preset("basalt").unwrap();
    p.set("flaw_sampling", 1.0).unwrap();
    let m = Material::new(p.clone()).unwrap();
    let (ns, lay) = (m.state_len(), m.layout());
    let mut u = Umat::of(p);
    let step = |u: &Umat, start: &UmatOut, a: f64| {
        let (f0, f1) = (diag(1.0, 1.0, 1.0), diag(1.0 - a, 1.0, 1.0));
        let k = Kinematics {
            dfgrd0: Some(&f0),
            dfgrd1: Some(&f1),
            stran: None,
            dstran: None,
        };
        u.call(start, 6, 1e-7, &k)
    };
    let refused = step(&u, &u.start(6), 1e-4);
    assert!(refused.pnewdt <= 0.5);
    assert!(refused.statev[..ns].iter().all(|&x| x == 0.0));
    let celent = 2e-3;
    u.site = Some((celent, 12, 3));
    let first = step(&u, &u.start(6), 1e-4);
    let mut want = vec![0.0; ns];
    let seed = tonge_ramesh::sampling::point_seed(0, 12 * 64 + 3);
    m.init_state_sampled(&mut want, celent * celent * celent, seed)
        .unwrap();
    let iv = lay.flaw_volume.unwrap();
    assert_eq!(first.statev[iv], celent * celent * celent);
    assert_eq!(first.statev[iv..ns], want[iv..ns]);
    let second = step(&u, &first, 2e-4);
    assert_eq!(second.statev[iv..ns], want[iv..ns]);
}

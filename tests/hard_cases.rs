//! Hard cases (`docs/hard-cases.md`): extreme and malformed inputs stay finite, keep
//! the state valid, and fail with a message naming the quantity and its value (MODEL_SPEC
//! §16 hazards, §22.5–22.6). Each test names the hazard or spec section it covers and states
//! its tolerance. Numbers asserted come from the spec or from closed forms written here.

mod common;

use std::f64::consts::{FRAC_PI_2, PI};

use common::{diag, fresh, material, stretch};

use tonge_ramesh::interaction::ellipse_stress;
use tonge_ramesh::numfmt::{plain, plain_sig};
use tonge_ramesh::params::{property_index, PropKind};
use tonge_ramesh::tensor::{
    det, lerp, mat_to_voigt, mul, rotation, transpose, voigt_to_mat, Mat3, Voigt, IDENTITY,
};
use tonge_ramesh::{
    Material, Params, Reliability, StepInfo, UpdateError, UpdateErrorKind, PROPERTIES,
};

// ---------------------------------------------------------------------------------------
// Helpers.

/// Basalt with one flaw bin of representative size `s` (bin width 2e-9 relative), flaw
/// density 1e9 1/m^3 (w s^3 << 1) and the given damage model.
fn single_bin(s: f64, damage_model: f64) -> Material {
    material(
        "basalt",
        &[
            ("num_bins", 1.0),
            ("min_flaw_size", s * (1.0 - 1e-9)),
            ("max_flaw_size", s * (1.0 + 1e-9)),
            ("flaw_density", 1e9),
            ("damage_model", damage_model),
        ],
    )
}

/// Isotropic F with det F = j.
fn iso(j: f64) -> Mat3 {
    let c = j.cbrt();
    diag(c, c, c)
}

fn rotate(q: &Mat3, s: &Voigt) -> Voigt {
    mat_to_voigt(&mul(&mul(q, &voigt_to_mat(s)), &transpose(q)))
}

fn scale(s: &Voigt) -> f64 {
    s.iter().fold(0.0f64, |a, v| a.max(v.abs()))
}

fn slot(m: &Material, name: &str) -> usize {
    m.layout().offset(name).unwrap()
}

fn wing(m: &Material, k: usize) -> usize {
    m.layout().wing_lengths.unwrap() + k
}

/// Wing length of bin k alone giving damage d (D = w_k l³, paper eq. 3).
fn length_for(m: &Material, k: usize, d: f64) -> f64 {
    let l = (d / m.bins()[k].density).cbrt();
    assert!(
        l <= m.bins()[k].max_wing_length,
        "bin {k} cannot hold D = {d}"
    );
    l
}

fn damage(m: &Material, state: &[f64]) -> f64 {
    state[m.layout().damage.unwrap()]
}

fn step(m: &Material, dt: f64, f0: &Mat3, f1: &Mat3, state: &mut [f64]) -> (Voigt, StepInfo) {
    let mut sig = [f64::NAN; 6];
    let info = m
        .update(dt, f0, f1, &mut sig, state)
        .unwrap_or_else(|e| panic!("update failed: {e}"));
    assert_finite(&sig, state);
    (sig, info)
}

fn assert_finite(sig: &Voigt, state: &[f64]) {
    assert!(sig.iter().all(|v| v.is_finite()), "stress {sig:?}");
    assert!(state.iter().all(|v| v.is_finite()), "state {state:?}");
}

/// Runs an update that must fail and checks §22.6: stress and state untouched.
fn expect_error(m: &Material, dt: f64, f0: &Mat3, f1: &Mat3, state: &mut [f64]) -> UpdateError {
    let before = state.to_vec();
    let mut sig = [7.0; 6];
    let e = match m.update(dt, f0, f1, &mut sig, state) {
        Ok(info) => panic!("expected an error, got {info:?} and stress {sig:?}"),
        Err(e) => e,
    };
    assert_eq!(sig, [7.0; 6], "stress written on error: {}", e.message);
    assert_eq!(
        state.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        before.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        "state written on error: {}",
        e.message
    );
    assert!(!e.message.is_empty());
    e
}

/// Cauchy stress of a fresh point at F (dt = 0: no damage growth, §22.5 step 4).
fn stress_at(m: &Material, f: &Mat3) -> Voigt {
    let mut st = fresh(m);
    step(m, 0.0, &IDENTITY, f, &mut st).0
}

/// F = diag(a, b, b) whose undamaged stress is diag(t1, t2, t2), by Newton on the log
/// stretches with a finite-difference Jacobian; converged to 1e-10 of the largest target.
fn fit_axisymmetric(m: &Material, t1: f64, t2: f64) -> Mat3 {
    let k = m.eos().k0();
    let g = m.params().shear_modulus();
    // Linear-elastic start: σ1 = (K + 4G/3) e1 + 2(K − 2G/3) e2, σ2 = (K − 2G/3) e1 + 2(K + G/3) e2.
    let (a11, a12, a21, a22) = (
        k + 4.0 * g / 3.0,
        2.0 * (k - 2.0 * g / 3.0),
        k - 2.0 * g / 3.0,
        2.0 * (k + g / 3.0),
    );
    let dd = a11 * a22 - a12 * a21;
    let mut e = [(t1 * a22 - a12 * t2) / dd, (a11 * t2 - a21 * t1) / dd];
    let f_of = |e: &[f64; 2]| diag(e[0].exp(), e[1].exp(), e[1].exp());
    let tol = 1e-10 * t1.abs().max(t2.abs());
    for _ in 0..50 {
        let s = stress_at(m, &f_of(&e));
        let r = [s[0] - t1, s[1] - t2];
        if r[0].abs() <= tol && r[1].abs() <= tol {
            return f_of(&e);
        }
        let h = 1e-7;
        let mut jac = [[0.0; 2]; 2];
        for c in 0..2 {
            let mut ep = e;
            ep[c] += h;
            let sp = stress_at(m, &f_of(&ep));
            jac[0][c] = (sp[0] - s[0]) / h;
            jac[1][c] = (sp[1] - s[1]) / h;
        }
        let dj = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
        e[0] -= (r[0] * jac[1][1] - jac[0][1] * r[1]) / dj;
        e[1] -= (jac[0][0] * r[1] - jac[1][0] * r[0]) / dj;
    }
    panic!("fit_axisymmetric did not converge for ({t1:e}, {t2:e})");
}

/// A uniaxial-stress-like compression F = diag(e^-e, e^{0.26 e}, e^{0.26 e}).
fn compress(e: f64) -> Mat3 {
    stretch(-e, 0.26 * e)
}

// ---------------------------------------------------------------------------------------
// EOS: pole, extreme compression, tension branch (H-1, §23.4).

/// H-1, §23.4: Pyrex's Hugoniot pole is at J = 1 − 1/S = 0.422; η_cap = 0.95/S = 0.549133.
/// At and beyond the pole, and anywhere past the cap, the update is an error naming the
/// compression and eta_cap (pnewdt 0.5, §22.6), never NaN.
#[test]
fn pyrex_eos_pole_is_an_error_naming_compression_and_cap() {
    let m = material("pyrex", &[]);
    let cap = 0.95 / 1.73;
    assert!((m.eos().eta_cap() - cap).abs() < 1e-15);
    for j in [
        1.0 - cap - 1e-9,
        0.45,
        0.422,
        1.0 - 1.0 / 1.73,
        0.40,
        0.3,
        0.1,
        1e-6,
    ] {
        let mut st = fresh(&m);
        let e = expect_error(&m, 1e-7, &IDENTITY, &iso(j), &mut st);
        assert_eq!(e.kind, UpdateErrorKind::NonPhysical);
        assert_eq!(e.pnewdt, 0.5);
        assert!(
            e.message.contains("compression 1 - det F at F1")
                && e.message
                    .contains(&format!("eta_cap = {}", plain_sig(cap, 6)))
                && e.message
                    .contains(&format!("got {}", plain_sig(1.0 - j, 6))),
            "{}",
            e.message
        );
        // The same at the start of the increment.
        let e = expect_error(&m, 1e-7, &iso(j), &IDENTITY, &mut st);
        assert!(e.message.contains("at F0"), "{}", e.message);
    }
    // Just inside the cap: finite, compressive, stiffening (dP/dη = K_t > K0 > 0).
    let j = 1.0 - cap * (1.0 - 1e-6);
    let mut st = fresh(&m);
    let (sig, info) = step(&m, 1e-7, &IDENTITY, &iso(j), &mut st);
    assert!(sig[0] < 0.0 && info.pressure0 > 0.0);
    let kt = m.eos().evaluate(j, 295.0).tangent_modulus;
    assert!(kt.is_finite() && kt > m.eos().k0());
}

/// H-1: below the cap the undamaged pressure is finite and strictly increasing in η on the
/// whole admissible range (no non-monotone branch past a pole), for both presets.
#[test]
fn eos_monotone_up_to_the_cap() {
    for name in ["basalt", "pyrex"] {
        let m = material(name, &[]);
        let cap = m.eos().eta_cap();
        let th0 = m.params().reference_temperature();
        let g = m.params().gruneisen_gamma();
        let mut prev = f64::NEG_INFINITY;
        for i in 0..=2000 {
            let eta = -0.5 + (cap * (1.0 - 1e-9) + 0.5) * i as f64 / 2000.0;
            let pt = m.eos().evaluate(1.0 - eta, th0 * (g * eta).exp());
            assert!(
                pt.pressure.is_finite() && pt.tangent_modulus > 0.0,
                "{name} η = {eta}"
            );
            assert!(pt.pressure > prev, "{name}: P not increasing at η = {eta}");
            prev = pt.pressure;
        }
    }
}

/// Extreme compression J = 0.3 (basalt; its pole at η = 1.41 is unreachable, η_cap = 0.9):
/// finite, hydrostatic, stiffer than J = 0.4, no damage growth under hydrostatic load, and
/// θ = θ0 e^{Γ0 η} exactly (§23.1; 1e-12 relative).
#[test]
fn basalt_extreme_compression_j_0_3() {
    let m = material("basalt", &[]);
    let mut st = fresh(&m);
    let (s04, _) = step(&m, 1e-6, &IDENTITY, &iso(0.4), &mut st);
    let mut st = fresh(&m);
    let (sig, info) = step(&m, 1e-6, &IDENTITY, &iso(0.3), &mut st);
    assert!(sig[0] < s04[0] && info.pressure0 > 0.0);
    assert!(sig[3..].iter().all(|v| v.abs() <= 1e-9 * sig[0].abs()));
    assert_eq!(damage(&m, &st), 0.0);
    let th = st[slot(&m, "temperature")];
    let expect = 295.0 * (0.42f64 * 0.7).exp();
    assert!((th - expect).abs() <= 1e-12 * expect, "{th} vs {expect}");
    // Pyrex at J = 0.3 is beyond its cap: an error (covered above).
}

/// Tension branch J = 1.5 (§22.3 a, §17.4): with the isentropic temperature the energy is
/// ½C0²η², so P0 = K0 η exactly and σ = K0·0.5·I at dt = 0 (1e-12 relative). With dt > 0
/// hydrostatic tension of that size grows damage; the result stays finite, and a failed
/// point in tension carries no stress (eq. 9).
#[test]
fn basalt_tension_branch_j_1_5() {
    let m = material("basalt", &[]);
    let k0 = m.eos().k0();
    let sig = stress_at(&m, &iso(1.5));
    for v in &sig[..3] {
        assert!((v - 0.5 * k0).abs() <= 1e-12 * k0, "{v:e}");
    }
    let mut st = fresh(&m);
    let (sig, info) = step(&m, 1e-6, &IDENTITY, &iso(1.5), &mut st);
    assert!(damage(&m, &st) > 0.0);
    if st[slot(&m, "failed")] != 0.0 {
        assert_eq!(sig, [0.0; 6]);
        assert!(info.failed_now);
    }
}

// ---------------------------------------------------------------------------------------
// Kinematics: det F <= 0, near-singular F, huge rotations (H-6).

/// H-6: det F ≤ 0 at F0 or F1 is an error naming det F, where, and the value.
#[test]
fn nonpositive_det_f_is_an_error() {
    let m = material("basalt", &[]);
    let reflect = diag(-1.0, 1.0, 1.0);
    let flat = diag(1.0, 1.0, 0.0);
    let tiny_neg = diag(1.0, 1.0, -1e-300);
    let shear_flat = [1.0, 2.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0, 1.0]; // det 0
    for f in [reflect, flat, tiny_neg, shear_flat] {
        let mut st = fresh(&m);
        let e = expect_error(&m, 1e-7, &IDENTITY, &f, &mut st);
        assert_eq!(e.kind, UpdateErrorKind::NonPhysical);
        assert!(
            e.message.starts_with("det F must be > 0 at F1, got ")
                && e.message.ends_with(&plain(det(&f))),
            "{}",
            e.message
        );
        let e = expect_error(&m, 1e-7, &f, &IDENTITY, &mut st);
        assert!(
            e.message.starts_with("det F must be > 0 at F0"),
            "{}",
            e.message
        );
    }
}

/// Nearly singular F: a tiny positive det is a compression beyond the cap (error); a
/// volume-preserving but extremely distorted F gives a finite stress or a clean error,
/// never a non-finite stress or state. Regression (fixed): diag(1e200, 1e-200, 1) overflowed
/// F Fᵀ and the update returned Ok with an infinite stress (H-22).
#[test]
fn regression_infinite_stress_from_extreme_distortion() {
    let m = material("basalt", &[]);
    for j in [1e-300, 1e-12, 0.05] {
        let mut st = fresh(&m);
        let e = expect_error(&m, 1e-7, &IDENTITY, &diag(1.0, 1.0, j), &mut st);
        assert!(e.message.contains("eta_cap"), "{}", e.message);
    }
    for stretch in [1e2, 1e5, 1e50, 1e100, 1e154, 1e160, 1e200, 1e300] {
        for f in [
            diag(stretch, 1.0 / stretch, 1.0),
            [1.0, stretch, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        ] {
            for dt in [0.0, 1e-8] {
                let mut st = fresh(&m);
                let before = st.clone();
                let mut sig = [7.0; 6];
                match m.update(dt, &IDENTITY, &f, &mut sig, &mut st) {
                    Ok(_) => assert_finite(&sig, &st),
                    Err(e) => {
                        assert_eq!(st, before);
                        assert_eq!(sig, [7.0; 6]);
                        assert!(e.message.contains("finite") || e.message.contains("det F"));
                    }
                }
            }
        }
    }
}

/// A huge superposed rotation (1e6 rad about a skew axis) rotates the stress (1e-6 of the
/// stress scale) and leaves the state unchanged (1e-6 relative: the smallest of the
/// repeated-root eigenvalues carries a rotation round-off of order √ε, §16 H-9), growing
/// damage.
#[test]
fn huge_rotation_is_objective() {
    let m = single_bin(100e-6, 2.0);
    let q = rotation([0.3, -1.0, 0.7], 1e6);
    let f = fit_axisymmetric(&m, -1e9, -50e6);
    let mut sa = fresh(&m);
    let mut sb = fresh(&m);
    let (a, _) = step(&m, 1e-8, &IDENTITY, &f, &mut sa);
    let (b, _) = step(&m, 1e-8, &q, &mul(&q, &f), &mut sb);
    assert!(damage(&m, &sa) > 0.0);
    let r = rotate(&q, &a);
    for k in 0..6 {
        assert!((r[k] - b[k]).abs() <= 1e-6 * scale(&a), "component {k}");
    }
    for (x, y) in sa.iter().zip(&sb) {
        assert!((x - y).abs() <= 1e-6 * x.abs(), "{x:e} vs {y:e}");
    }
}

/// A half-turn inside one increment: the interpolated F of the damage sub-steps (§22.5 step
/// 5.3) passes through det F ≈ 0. Without growth only F1 is evaluated (objective result);
/// with growth the update either succeeds with a finite state or is an error naming det F or
/// the compression at a damage sub-step, with stress and state untouched (§22.6).
#[test]
fn half_turn_in_one_increment() {
    let m = single_bin(100e-6, 2.0);
    let q = rotation([0.0, 0.0, 1.0], PI);
    // Elastic: hydrostatic compression grows nothing.
    let f = iso(0.98);
    let mut st = fresh(&m);
    let (sig, _) = step(&m, 1e-6, &IDENTITY, &mul(&q, &f), &mut st);
    let reference = stress_at(&m, &f);
    let r = rotate(&q, &reference);
    for k in 0..6 {
        assert!((r[k] - sig[k]).abs() <= 1e-9 * scale(&reference));
    }
    // Damaging.
    let f = fit_axisymmetric(&m, -1e9, 0.0);
    let mut st = fresh(&m);
    let before = st.clone();
    let mut sig = [7.0; 6];
    match m.update(1e-5, &IDENTITY, &mul(&q, &f), &mut sig, &mut st) {
        Ok(_) => assert_finite(&sig, &st),
        Err(e) => {
            assert_eq!(st, before);
            assert_eq!(sig, [7.0; 6]);
            assert!(
                e.message.contains("at a damage sub-step")
                    && (e.message.contains("det F") || e.message.contains("eta_cap")),
                "{}",
                e.message
            );
        }
    }
}

// ---------------------------------------------------------------------------------------
// Non-finite input (H-22, H-23), output-only stress.

/// H-22/H-23: NaN or ±Inf in any component of F0 or F1, in any state slot, or in dt is an
/// error naming the array, the index or slot, and the value; nothing is written.
#[test]
fn non_finite_inputs_are_named() {
    let m = material("basalt", &[]);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for k in 0..9 {
            let mut f = IDENTITY;
            f[k] = bad;
            let mut st = fresh(&m);
            let e = expect_error(&m, 1e-7, &IDENTITY, &f, &mut st);
            assert_eq!(e.kind, UpdateErrorKind::NonFinite);
            assert_eq!(e.message, format!("F1[{k}] must be finite, got {bad:e}"));
            let e = expect_error(&m, 1e-7, &f, &IDENTITY, &mut st);
            assert_eq!(e.message, format!("F0[{k}] must be finite, got {bad:e}"));
        }
        for i in 0..m.state_len() {
            let mut st = fresh(&m);
            st[i] = bad;
            let e = expect_error(&m, 1e-7, &IDENTITY, &IDENTITY, &mut st);
            assert_eq!(e.kind, UpdateErrorKind::NonFinite);
            let name = &m.layout().slots[i].name;
            assert_eq!(
                e.message,
                format!("state slot `{name}` must be finite, got {bad:e}")
            );
        }
        let mut st = fresh(&m);
        let e = expect_error(&m, bad, &IDENTITY, &IDENTITY, &mut st);
        assert_eq!(e.kind, UpdateErrorKind::InvalidArgument);
        assert_eq!(e.pnewdt, 1.0);
        assert!(e.message.contains("dt must be finite"), "{}", e.message);
    }
}

/// Non-physical state: temperature ≤ 0 and negative wing lengths are named errors (§22.5
/// step 1); a stored damage that disagrees with the lengths is recomputed (§22.5 step 4).
#[test]
fn non_physical_state() {
    let m = material("basalt", &[]);
    for th in [0.0, -1.0, -1e300] {
        let mut st = fresh(&m);
        st[slot(&m, "temperature")] = th;
        let e = expect_error(&m, 1e-7, &IDENTITY, &IDENTITY, &mut st);
        assert_eq!(
            e.message,
            format!("temperature must be > 0 K, got {}", plain(th))
        );
    }
    let mut st = fresh(&m);
    st[wing(&m, 4)] = -1e-9;
    let e = expect_error(&m, 1e-7, &IDENTITY, &IDENTITY, &mut st);
    assert_eq!(e.message, "wing_length_4 must be >= 0, got -1e-9");
    // A garbage stored damage is not trusted.
    let mut st = fresh(&m);
    st[m.layout().damage.unwrap()] = 5.0;
    step(&m, 1e-7, &IDENTITY, &compress(1e-4), &mut st);
    assert_eq!(damage(&m, &st), 0.0);
}

/// The stress argument is output only: NaN or garbage on entry does not matter.
#[test]
fn stress_argument_is_output_only() {
    let m = material("basalt", &[]);
    let f = compress(1e-3);
    let mut a = [f64::NAN; 6];
    let mut b = [1e300, -1e300, f64::INFINITY, 0.0, 3.0, f64::NAN];
    let (mut sa, mut sb) = (fresh(&m), fresh(&m));
    m.update(1e-7, &IDENTITY, &f, &mut a, &mut sa).unwrap();
    m.update(1e-7, &IDENTITY, &f, &mut b, &mut sb).unwrap();
    assert_eq!(a, b);
    assert_finite(&a, &sa);
}

// ---------------------------------------------------------------------------------------
// Time steps: dt = 0, tiny, huge (H-12, §22.5 steps 4–5, §23.5).

/// H-12: dt = 0 is a pure elastic update at F1: no growth, no evaluations, the stress of the
/// current damage, and the exact isentropic temperature.
#[test]
fn zero_dt_is_elastic() {
    let m = single_bin(100e-6, 2.0);
    let f = fit_axisymmetric(&m, -1e9, 0.0);
    let mut st = fresh(&m);
    st[wing(&m, 0)] = 5e-6;
    let d0 = m.bins()[0].density * 5e-6f64.powi(3);
    let (sig, info) = step(&m, 0.0, &IDENTITY, &f, &mut st);
    assert_eq!(st[wing(&m, 0)], 5e-6);
    assert_eq!(info.evaluations, 0);
    assert_eq!(info.dissipated_energy, 0.0);
    assert!((damage(&m, &st) - d0).abs() <= 1e-15 * d0);
    assert!(sig[0] < 0.0);
    // The same F with dt > 0 grows the wing.
    let (_, info) = step(&m, 1e-8, &IDENTITY, &f, &mut st);
    assert!(st[wing(&m, 0)] > 5e-6 && info.evaluations > 0);
}

/// dt = 1e-15 s and the smallest subnormal dt: finite, reliable, and no wing grows faster
/// than the limiting speed C_R/α_c (paper eq. 8: l̇ < C_R/α_c).
#[test]
fn tiny_dt() {
    let m = material("basalt", &[]);
    let v = m.limiting_crack_speed();
    for dt in [1e-15, 5e-324] {
        let mut st = fresh(&m);
        let (_, info) = step(&m, dt, &IDENTITY, &compress(0.02), &mut st);
        assert_eq!(info.reliability, Reliability::Reliable);
        for k in 0..m.bins().len() {
            assert!(st[wing(&m, k)] <= v * dt * (1.0 + 1e-12));
        }
    }
}

/// §23.5: a 10 % strain in one step at 1e4 1/s (dt = 1e-5 s) against 1000 steps along the
/// same (linearly interpolated) F path. The one step either agrees (damage within 0.02 + 10
/// %, stress within 5 % of the stress scale) or reports Unreliable with pnewdt < 1. Both are
/// finite; the many-step run is reliable.
#[test]
fn huge_step_against_many_small() {
    for name in ["basalt", "pyrex"] {
        for model in [1.0, 2.0] {
            let m = material(name, &[("damage_model", model)]);
            let f1 = compress(0.1);
            let dt = 0.1 / 1e4;
            let mut big = fresh(&m);
            let (s_big, info) = step(&m, dt, &IDENTITY, &f1, &mut big);
            let n = 1000;
            let mut small = fresh(&m);
            let mut f0 = IDENTITY;
            let mut s_small = [0.0; 6];
            for i in 1..=n {
                let f = lerp(&IDENTITY, &f1, i as f64 / n as f64);
                let (s, _) = step(&m, dt / n as f64, &f0, &f, &mut small);
                s_small = s;
                f0 = f;
            }
            let (db, ds) = (damage(&m, &big), damage(&m, &small));
            let agree = (db - ds).abs() <= 0.02 + 0.1 * ds
                && (0..6).all(|k| (s_big[k] - s_small[k]).abs() <= 0.05 * scale(&s_small));
            assert!(
                agree || (info.reliability == Reliability::Unreliable && info.pnewdt < 1.0),
                "{name} model {model}: one step D = {db}, many steps D = {ds}, {info:?}"
            );
            if info.reliability == Reliability::Unreliable {
                assert!(info.pnewdt >= 0.1 && info.pnewdt < 1.0);
            }
        }
    }
}

/// dt = 1 s, 1e300 s and f64::MAX: the growth integration (or the exact critical regime)
/// still terminates with a finite state and non-negative dissipation.
#[test]
fn absurd_dt_terminates_finite() {
    let m = material("basalt", &[]);
    for dt in [1.0, 1e300, f64::MAX] {
        let mut st = fresh(&m);
        let (_, info) = step(&m, dt, &IDENTITY, &compress(0.02), &mut st);
        assert!(info.dissipated_energy >= 0.0, "dt = {dt:e}: {info:?}");
    }
}

/// Regression (fixed): an unreliable sub-step that overshot D_fail (§22.5 step 5.7) made
/// the failure energy W(F, D) − W_failed(F) negative (κ_G < 0 past D_fail), so the increment
/// reported negative dissipation and the accumulated dissipated_energy slot decreased. §23.2
/// releases W(F, D_fail) − W_failed(F) ≥ 0. Increments accepted without the tolerance test
/// are now also scaled back to end exactly at D_fail (no overshoot, host report D = 8.6).
#[test]
fn regression_negative_dissipation_after_failure_overshoot() {
    for (n_max, dt) in [(1.0, 1e-5), (1000.0, 1e300)] {
        let m = material("basalt", &[("max_evaluations", n_max)]);
        let mut st = fresh(&m);
        let (_, info) = step(&m, dt, &IDENTITY, &compress(0.02), &mut st);
        assert!(info.failed_now);
        let d = damage(&m, &st);
        assert!(
            (d - m.failure_damage()).abs() <= 1e-9 * m.failure_damage(),
            "the failing increment must stop at D_fail, got D = {d}"
        );
        assert!(info.dissipated_energy >= 0.0, "{info:?}");
        assert!(st[slot(&m, "dissipated_energy")] >= 0.0);
    }
}

// ---------------------------------------------------------------------------------------
// Crack growth: threshold, repeated principal stresses, hydrostatic loads (§17.7, H-9).

/// §17.7: uniaxial compression of a single 100 µm flaw (no interaction) starts growing at
/// σ_c = K_IC √(0.27πs) / (2s(½ sin 2φ − μ cos²φ)) = 253.61 MPa. Through the full update: at
/// σ_c(1 − δ) nothing grows; at σ_c(1 + δ), for δ = 1e-3 and δ = 1e-6 (growth > 0):
/// - explicit Euler (integrator 0, §22.5): the wing grows at (C_R/α_c) δ/(½ + δ) (eq. 8 with
///   K_I ∝ σ; 1e-4 relative on the speed at δ = 1e-3);
/// - equilibrium-limited (integrator 1, the default): with σ^e_22 = 0, K_I = F_w/√(π(l +
///   0.27s)) falls with l, so in a step far longer than the time to get there the wing stops
///   where K_I = K_IC: l = 0.27 s ((1 + δ)² − 1) (1e-8 relative at δ = 1e-3).
#[test]
fn k_i_just_above_and_below_k_ic() {
    for integrator in [0.0, 1.0] {
        k_i_near_k_ic(integrator);
    }
}

fn k_i_near_k_ic(integrator: f64) {
    let m = material(
        "basalt",
        &[
            ("num_bins", 1.0),
            ("min_flaw_size", 100e-6 * (1.0 - 1e-9)),
            ("max_flaw_size", 100e-6 * (1.0 + 1e-9)),
            ("flaw_density", 1e9),
            ("damage_model", 1.0),
            ("integrator", integrator),
        ],
    );
    let p = m.params();
    let s = m.bins()[0].size;
    assert!((s - 100e-6).abs() < 1e-15);
    let phi = p.flaw_angle();
    let lever = 0.5 * (2.0 * phi).sin() - p.flaw_friction() * phi.cos().powi(2);
    let sigma_c = p.fracture_toughness() * (0.27 * PI * s).sqrt() / (2.0 * s * lever);
    assert!((sigma_c - 253.61e6).abs() < 1e-4 * 253.61e6);
    let v = m.limiting_crack_speed();
    let dt = 1e-6;
    for delta in [1e-3, 1e-6] {
        let below = fit_axisymmetric(&m, -sigma_c * (1.0 - delta), 0.0);
        let mut st = fresh(&m);
        step(&m, dt, &IDENTITY, &below, &mut st);
        assert_eq!(st[wing(&m, 0)], 0.0, "δ = {delta}: grew below K_IC");
        let above = fit_axisymmetric(&m, -sigma_c * (1.0 + delta), 0.0);
        let mut st = fresh(&m);
        step(&m, dt, &IDENTITY, &above, &mut st);
        let l = st[wing(&m, 0)];
        assert!(l > 0.0, "δ = {delta}: no growth above K_IC");
        if delta == 1e-3 && integrator == 0.0 {
            let expect = v * delta / (0.5 + delta);
            assert!(
                (l / dt - expect).abs() < 1e-4 * expect,
                "{} vs {expect}",
                l / dt
            );
        }
        if delta == 1e-3 && integrator == 1.0 {
            let expect = 0.27 * s * ((1.0 + delta).powi(2) - 1.0);
            assert!(
                expect < v * dt,
                "the step must be long enough to reach equilibrium"
            );
            assert!((l - expect).abs() < 1e-8 * expect, "{l:e} vs {expect:e}");
        }
    }
}

/// H-9: σ = diag(−1 GPa, −50 MPa, −50 MPa) on a 100 µm basalt flaw without interaction grows
/// at 459.47 m/s (§16; an eigen-solver that drops the equal lateral stresses gives 499.24).
/// Through the full update, in the principal frame and rotated (2e-5 relative, the spec's
/// five digits); one Euler step of dt = 1e-9 s gives l = l̇ dt.
#[test]
fn repeated_principal_stresses_full_update() {
    let m = single_bin(100e-6, 1.0);
    let f = fit_axisymmetric(&m, -1e9, -50e6);
    let dt = 1e-9;
    let q = rotation([1.0, 2.0, -0.5], 0.7);
    for (f0, f1) in [(IDENTITY, f), (q, mul(&q, &f))] {
        let mut st = fresh(&m);
        let (_, info) = step(&m, dt, &f0, &f1, &mut st);
        assert_eq!(info.evaluations, 1);
        let speed = st[wing(&m, 0)] / dt;
        assert!((speed - 459.47).abs() < 2e-5 * 459.47, "{speed}");
        assert!((speed - 499.24).abs() > 30.0);
    }
}

/// Hydrostatic compression never grows damage (F_w = 0 and K_I < 0, §17.7), up to the
/// EOS cap, for both presets and both damage models, including a pre-damaged point below D_c.
#[test]
fn hydrostatic_compression_grows_nothing() {
    for name in ["basalt", "pyrex"] {
        for model in [1.0, 2.0] {
            let m = material(name, &[("damage_model", model)]);
            let cap = m.eos().eta_cap();
            for eta in [1e-4, 0.01, 0.1, 0.5 * cap, 0.99 * cap] {
                let mut st = fresh(&m);
                st[wing(&m, 0)] = length_for(&m, 0, 0.05);
                let before = st.clone();
                step(&m, 1e-5, &IDENTITY, &iso(1.0 - eta), &mut st);
                for k in 0..m.bins().len() {
                    assert_eq!(st[wing(&m, k)], before[wing(&m, k)], "{name} η = {eta}");
                }
            }
        }
    }
}

/// §17.7: hydrostatic tension 100 MPa on a 100 µm flaw: F_w = 0 (closed-face friction) and
/// the plate-in-tension K_I = σ √(π s sin φ) = 1.648118e6 Pa m^½ drives l̇ = 33.1368 m/s
/// (through the full update; 1e-5 relative, the spec's digits).
#[test]
fn hydrostatic_tension_grows_at_plate_in_tension_rate() {
    let m = single_bin(100e-6, 1.0);
    let (k, v) = m.wing_crack((1e8, 1e8, 0.0), 100e-6, 0.0);
    assert!((k - 1.648118e6).abs() < 1e-6 * k);
    assert!((v - 33.1368).abs() < 1e-5 * v);
    let f = fit_axisymmetric(&m, 1e8, 1e8);
    let dt = 1e-9;
    let mut st = fresh(&m);
    step(&m, dt, &IDENTITY, &f, &mut st);
    let speed = st[wing(&m, 0)] / dt;
    assert!((speed - 33.1368).abs() < 1e-5 * 33.1368, "{speed}");
}

// ---------------------------------------------------------------------------------------
// Self-consistent interaction (H-10, H-11).

/// H-10: the 2x2 far-field system is singular where the discriminant changes sign (basalt,
/// plane strain, K_t = K0: D ≈ 0.1001). A scan in steps of 1e-8 across it, and coarser scans
/// at compressed K_t (the switch moves to D = 0.096 … 0.031, §23.3), give finite stresses
/// that move by at most 1e-6 of the load per step of 1e-8 in D (continuity).
/// The ellipse stress `solve(d)` over increasing damages is finite and moves by at most
/// `jump` (σ^e_11 and σ^e_22) from one damage to the next.
fn assert_continuous(
    damages: impl Iterator<Item = f64>,
    jump: f64,
    what: &str,
    solve: impl Fn(f64) -> (f64, f64, f64),
) {
    let mut prev: Option<(f64, f64, f64)> = None;
    for d in damages {
        let r = solve(d);
        assert!(r.0.is_finite() && r.1.is_finite() && r.2.is_finite());
        if let Some(p) = prev {
            assert!(
                (r.0 - p.0).abs() <= jump && (r.1 - p.1).abs() <= jump,
                "{what}jump at D = {d}: {p:?} -> {r:?}"
            );
        }
        prev = Some(r);
    }
}

#[test]
fn self_consistent_branch_change_is_continuous() {
    let m = material("basalt", &[]);
    let g0 = m.params().shear_modulus();
    let k0 = m.eos().k0();
    for (sig_min, sig_max) in [(-1e9, 0.0), (-1e9, -1e9), (-1e9, 2e8)] {
        for plane_strain in [true, false] {
            let damages = (0..=20_000).map(|i| 0.1000 + i as f64 * 1e-8);
            assert_continuous(damages, 1e3, "", |d| {
                ellipse_stress(d, sig_min, sig_max, k0, g0, plane_strain).unwrap()
            });
        }
    }
    for eta in [0.01, 0.05, 0.1, 0.2, 0.5, 0.85] {
        let kt = m.eos().evaluate(1.0 - eta, 295.0).tangent_modulus;
        let damages = (1..=30_000).map(|i| i as f64 * 1e-5);
        assert_continuous(damages, 1e6, &format!("η = {eta}: "), |d| {
            ellipse_stress(d, -1e9, 0.0, kt, g0, true).unwrap()
        });
    }
}

/// H-11: very large or degenerate D gives a clean error or a finite answer, never NaN.
#[test]
fn self_consistent_large_damage_is_error_or_finite() {
    let m = material("basalt", &[]);
    let g0 = m.params().shear_modulus();
    let k0 = m.eos().k0();
    let mut errors = 0;
    for d in [
        0.3,
        0.7,
        1.0,
        10.0,
        20.0,
        50.0,
        100.0,
        1e3,
        1e6,
        1e12,
        1e100,
        1e300,
        f64::MAX,
        f64::INFINITY,
        f64::NAN,
        5e-324,
        1e-300,
    ] {
        for plane_strain in [true, false] {
            for (a, b) in [(-1e9, 0.0), (-1e9, -1e9), (0.0, 1e8), (-1e9, 2e8)] {
                match ellipse_stress(d, a, b, k0, g0, plane_strain) {
                    Ok(r) => assert!(
                        r.0.is_finite() && r.1.is_finite() && r.2.is_finite(),
                        "D = {d}: {r:?}"
                    ),
                    Err(_) => errors += 1,
                }
            }
        }
    }
    // The spec reports the real branch failing by D = 50 (plane strain): errors do occur.
    assert!(errors > 0);
}

// ---------------------------------------------------------------------------------------
// Damage at and beyond failure, the critical regime, saturated bins, the evaluation cap.

/// Rule (9.1), §22.5 step 6: above D_c every bin with l > 0.001 s grows at exactly
/// C_R/α_c (1e-12 relative), bins at or below 0.001 s stay put, and no wing passes its cap.
#[test]
fn critical_regime_grows_at_limiting_speed() {
    let m = material("basalt", &[]);
    let v = m.limiting_crack_speed();
    let bins = m.bins();
    let mut st = fresh(&m);
    // Bin 0 alone at D = 0.15 (between D_c and D_fail); bin 5 just below the 0.001 s
    // threshold, bin 6 just above it.
    st[wing(&m, 0)] = length_for(&m, 0, 0.15);
    st[wing(&m, 5)] = 0.999e-3 * bins[5].size;
    st[wing(&m, 6)] = 1.001e-3 * bins[6].size;
    let d: f64 = (0..bins.len())
        .map(|k| bins[k].density * st[wing(&m, k)].powi(3))
        .sum();
    assert!(d > m.params().critical_damage() && d < m.failure_damage());
    let before = st.clone();
    let dt = 1e-9;
    let (_, info) = step(&m, dt, &IDENTITY, &compress(1e-3), &mut st);
    assert!(!info.failed_now);
    for k in 0..bins.len() {
        let (l0, l1) = (before[wing(&m, k)], st[wing(&m, k)]);
        if l0 > 1e-3 * bins[k].size {
            let expect = (l0 + v * dt).min(bins[k].max_wing_length);
            assert!((l1 - expect).abs() <= 1e-12 * expect, "bin {k}");
        } else {
            assert_eq!(l1, l0, "bin {k}");
        }
    }
    assert_eq!(st[slot(&m, "localized")], 1.0);
}

/// §22.5 step 6: when the critical regime reaches D_fail inside the increment, D is D_fail
/// (1e-12 relative), the point is failed, the stress is eq. (9) and the dissipation is
/// non-negative. Later increments grow nothing and keep eq. (9): −κ1 P0 I in compression,
/// zero in tension; the temperature still follows the isentrope.
#[test]
fn failure_inside_critical_regime_and_after() {
    let m = material("basalt", &[]);
    let mut st = fresh(&m);
    st[wing(&m, 0)] = length_for(&m, 0, 0.15);
    st[wing(&m, 1)] = length_for(&m, 1, 0.05);
    let f = compress(2e-3);
    let (sig, info) = step(&m, 1e-3, &IDENTITY, &f, &mut st);
    assert!(info.failed_now && st[slot(&m, "failed")] == 1.0);
    let d_fail = m.failure_damage();
    assert!((damage(&m, &st) - d_fail).abs() <= 1e-12 * d_fail);
    assert!(info.dissipated_energy >= 0.0);
    assert_eq!(&sig[3..], &[0.0; 3]);
    assert!((-sig[0] - 0.5 * info.pressure0).abs() <= 1e-12 * info.pressure0);
    // Beyond failure.
    let lengths: Vec<f64> = (0..m.bins().len()).map(|k| st[wing(&m, k)]).collect();
    let th0 = st[slot(&m, "temperature")];
    let f2 = iso(1.02);
    let (sig, info) = step(&m, 1e-3, &f, &f2, &mut st);
    assert_eq!(sig, [0.0; 6]);
    assert!(!info.failed_now && info.dissipated_energy == 0.0);
    for (k, l) in lengths.iter().enumerate() {
        assert_eq!(st[wing(&m, k)], *l);
    }
    let th = st[slot(&m, "temperature")];
    let expect = th0 * (-0.42 * (1.02 - det(&f))).exp();
    assert!((th - expect).abs() <= 1e-12 * expect);
}

/// A start-of-increment state already at or beyond D_fail but not flagged (e.g. written by a
/// host): the increment fails the point at once without moving any wing (τ_f = 0), keeps D
/// = D(l), and gives eq. (9).
#[test]
fn state_beyond_failure_fails_at_once() {
    let m = material("basalt", &[]);
    let mut st = fresh(&m);
    let cap0 = m.bins()[0].max_wing_length;
    st[wing(&m, 0)] = cap0;
    let d = m.bins()[0].density * cap0.powi(3);
    assert!(d > m.failure_damage());
    let (sig, info) = step(&m, 1e-6, &IDENTITY, &compress(1e-3), &mut st);
    assert!(info.failed_now && st[slot(&m, "failed")] == 1.0);
    assert_eq!(st[wing(&m, 0)], cap0);
    assert!((damage(&m, &st) - d).abs() <= 1e-12 * d);
    assert!(sig[0] == sig[1] && sig[1] == sig[2] && sig[0] < 0.0);
}

/// H-16: bins with w s³ ≥ 1 have a zero cap and never grow; a density so large that every
/// bin is saturated grows no damage under any load. Finite throughout.
#[test]
fn saturated_bins_never_grow() {
    for eta in [1e22, 1e30, 1e300] {
        let m = material("basalt", &[("flaw_density", eta)]);
        let saturated: Vec<usize> = (0..m.bins().len())
            .filter(|&k| m.bins()[k].density * m.bins()[k].size.powi(3) >= 1.0)
            .collect();
        assert!(!saturated.is_empty(), "η = {eta}");
        for &k in &saturated {
            assert_eq!(m.bins()[k].max_wing_length, 0.0);
        }
        let mut st = fresh(&m);
        let mut f0 = IDENTITY;
        for i in 1..=20 {
            let f = compress(2e-3 * i as f64);
            step(&m, 1e-6, &f0, &f, &mut st);
            f0 = f;
        }
        for &k in &saturated {
            assert_eq!(st[wing(&m, k)], 0.0);
        }
        if saturated.len() == m.bins().len() {
            assert_eq!(damage(&m, &st), 0.0);
        }
    }
}

/// §22.5 steps 5.5/5.8: with max_evaluations = 1, 2 or 3 a strongly damaging increment hits
/// the cap: Unreliable, 0.1 ≤ pnewdt < 1, a finite state and non-negative dissipation. With
/// N_max = 1 the one evaluation is the first trial (h = Δt), accepted by the budget rule.
/// (Trials that meet the tolerance are accepted even past N_max, per §22.5 step 5.5, so the
/// count is not bounded by N_max + 1 in general.)
#[test]
fn evaluation_cap_is_unreliable_with_cut_factor() {
    for n_max in [1.0, 2.0, 3.0] {
        for model in [1.0, 2.0] {
            let m = material(
                "basalt",
                &[("max_evaluations", n_max), ("damage_model", model)],
            );
            let mut st = fresh(&m);
            let (_, info) = step(&m, 1e-5, &IDENTITY, &compress(0.02), &mut st);
            assert_eq!(info.reliability, Reliability::Unreliable, "N_max = {n_max}");
            assert!(info.pnewdt >= 0.1 && info.pnewdt < 1.0);
            if n_max == 1.0 {
                assert_eq!(info.evaluations, 1);
            }
            assert!(damage(&m, &st) > 0.0);
            assert!(info.dissipated_energy >= 0.0, "{info:?}");
        }
    }
}

// ---------------------------------------------------------------------------------------
// Parameters at and beyond the edge of validity (H-14, H-24, §23.8).

/// (6.4) written out here: M_n(a, b) for α ≠ n and α = n.
fn pareto_moment(alpha: f64, n: f64, a: f64, b: f64) -> f64 {
    if alpha == n {
        n * a.powf(n) * (b / a).ln() / (1.0 - (a / b).powf(n))
    } else {
        a.powf(alpha) / (1.0 - (a / b).powf(alpha)) * alpha / (alpha - n)
            * (a.powf(n - alpha) - b.powf(n - alpha))
    }
}

/// H-24: α = 1, 2, 3, 6 exactly (the special cases of (6.4)): exact-mass bins hold Σw = η
/// (1e-12) and Σ w s³ = η M_3(s_min, s_max) (1e-7: the largest bins' densities are CDF
/// differences near 1, with a relative round-off of about 1e-16/(1 − F)), for both exact
/// rules; the midpoint rule gives finite bins; every material updates to a finite state.
#[test]
fn pareto_exponent_at_moment_special_cases() {
    for alpha in [1.0, 2.0, 3.0, 6.0] {
        for rule in [0.0, 1.0, 2.0] {
            let m = material("basalt", &[("pareto_exponent", alpha), ("bin_rule", rule)]);
            let bins = m.bins();
            assert!(bins.iter().all(|b| b.density.is_finite()
                && b.density >= 0.0
                && b.size.is_finite()
                && b.max_wing_length >= 0.0));
            if rule < 2.0 {
                let sw: f64 = bins.iter().map(|b| b.density).sum();
                assert!((sw - 3e17).abs() <= 1e-12 * 3e17, "α = {alpha}");
                let sws3: f64 = bins.iter().map(|b| b.density * b.size.powi(3)).sum();
                let expect = 3e17 * pareto_moment(alpha, 3.0, 1e-6, 1e-3);
                assert!(
                    (sws3 - expect).abs() <= 1e-7 * expect,
                    "α = {alpha}: {sws3} vs {expect}"
                );
            }
            let mut st = fresh(&m);
            step(&m, 1e-6, &IDENTITY, &compress(0.01), &mut st);
        }
    }
}

/// H-24: s_min a relative 1e-12 below s_max, and one ulp below it: finite bins of size in
/// [s_min, s_max] holding the whole density (exact rules, 1e-9), finite updates.
#[test]
fn flaw_sizes_nearly_equal() {
    let s_max: f64 = 1e-4;
    for s_min in [s_max * (1.0 - 1e-12), f64::from_bits(s_max.to_bits() - 1)] {
        for rule in [0.0, 1.0, 2.0] {
            for nb in [1.0, 40.0] {
                let m = material(
                    "basalt",
                    &[
                        ("min_flaw_size", s_min),
                        ("max_flaw_size", s_max),
                        ("flaw_density", 1e9),
                        ("bin_rule", rule),
                        ("num_bins", nb),
                    ],
                );
                for b in m.bins() {
                    assert!(b.density.is_finite() && b.density >= 0.0, "{b:?}");
                    assert!(b.size >= s_min * (1.0 - 1e-15) && b.size <= s_max * (1.0 + 1e-15));
                }
                if rule < 2.0 {
                    let sw: f64 = m.bins().iter().map(|b| b.density).sum();
                    assert!((sw - 1e9).abs() <= 1e-9 * 1e9, "rule {rule}: Σw = {sw}");
                }
                let mut st = fresh(&m);
                step(&m, 1e-6, &IDENTITY, &compress(0.01), &mut st);
            }
        }
    }
}

/// H-24: extreme Pareto exponents (1e-20 … 1e3) give finite, non-negative bins for every
/// rule and a finite update. Regression (fixed): the midpoint rule's pdf was 0·∞ = NaN for
/// α = 1e3 and had a zero normalisation for α = 1e-20 (infinite densities, NaN damage).
#[test]
fn regression_nan_bins_from_extreme_pareto_exponent() {
    for alpha in [1e-20, 1e-6, 50.0, 1e3] {
        for rule in [0.0, 1.0, 2.0] {
            let m = material("pyrex", &[("pareto_exponent", alpha), ("bin_rule", rule)]);
            for b in m.bins() {
                assert!(
                    b.density.is_finite() && b.density >= 0.0 && b.size.is_finite(),
                    "α = {alpha}, rule {rule}: {b:?}"
                );
            }
            let mut st = fresh(&m);
            step(&m, 1e-6, &IDENTITY, &compress(0.01), &mut st);
        }
    }
}

/// H-14: γ_c near 0 turns the growth law into a near-jump to C_R/α_c at K_IC: just above
/// K_IC the speed is (δ/(½+δ))^γ v_max, below v_max, and the update stays finite.
#[test]
fn growth_exponent_near_zero() {
    let m = material("basalt", &[("growth_exponent", 1e-6)]);
    let v = m.limiting_crack_speed();
    let s = 100e-6;
    let k_ic = 1.6e6;
    let phi = m.params().flaw_angle();
    let lever = 0.5 * (2.0 * phi).sin() - 0.57 * phi.cos().powi(2);
    let sigma_c = k_ic * (0.27 * PI * s).sqrt() / (2.0 * s * lever);
    let (k, speed) = m.wing_crack((-sigma_c * 1.001, 0.0, 0.0), s, 0.0);
    let delta = k / k_ic - 1.0;
    let expect = v * (delta / (0.5 + delta)).powf(1e-6);
    assert!((speed - expect).abs() <= 1e-12 * v && speed < v);
    let (_, below) = m.wing_crack((-sigma_c * 0.999, 0.0, 0.0), s, 0.0);
    assert_eq!(below, 0.0);
    let mut st = fresh(&m);
    step(&m, 1e-6, &IDENTITY, &compress(0.01), &mut st);
}

/// κ2 tiny (1e-300): D_fail = (1 − κ2)/max(a_p, a_G) is the κ* = 0 damage; a point driven to
/// failure ends at D_fail with a finite stress.
#[test]
fn kappa2_tiny() {
    let m = material("basalt", &[("kappa2", 1e-300)]);
    let (a_p, a_g) = m.params().degradation_slopes();
    assert_eq!(m.failure_damage(), 1.0 / a_p.max(a_g));
    let mut st = fresh(&m);
    st[wing(&m, 0)] = length_for(&m, 0, 0.2);
    let (_, info) = step(&m, 1e-3, &IDENTITY, &compress(2e-3), &mut st);
    assert!(info.failed_now);
    let d = damage(&m, &st);
    assert!((d - m.failure_damage()).abs() <= 1e-12 * d);
}

/// §23.8: every property rejects NaN and ±Inf, values outside its range and (for integers
/// and flags) fractions, with a message naming the property and the value; a rejected set
/// leaves the parameters unchanged.
#[test]
fn out_of_range_parameters_are_named() {
    let base = Params::preset("basalt").unwrap();
    for (i, def) in PROPERTIES.iter().enumerate() {
        let mut bad = vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        bad.push(if def.min_inclusive {
            def.min - def.min.abs().max(1.0)
        } else {
            def.min
        });
        if def.max.is_finite() {
            bad.push(def.max + def.max.abs().max(1.0));
        }
        if def.kind != PropKind::Real {
            bad.push(def.min + 0.5);
        }
        for v in bad {
            let mut p = base.clone();
            let e = p.set(def.name, v).unwrap_err();
            assert_eq!(e.field, def.name);
            assert!(e.value.to_bits() == v.to_bits());
            assert!(
                e.message.starts_with(&format!("{} must be", def.name))
                    && e.message.ends_with(&format!("got {}", plain(v))),
                "{}",
                e.message
            );
            assert_eq!(p, base);
            let mut props = base.to_props();
            props[i] = v;
            assert_eq!(Params::from_props(&props).unwrap_err().message, e.message);
        }
    }
    // Exact texts of the spec's named rules (§23.8).
    let msg = |k: &str, v: f64| base.clone().set(k, v).unwrap_err().message;
    assert_eq!(msg("kappa2", 0.0), "kappa2 must be > 0 and <= 1, got 0");
    assert_eq!(msg("kappa2", 0.5), "kappa2 must be < kappa1 = 0.5, got 0.5");
    assert_eq!(
        msg("growth_exponent", 0.0),
        "growth_exponent must be > 0, got 0"
    );
    assert_eq!(
        msg("fracture_toughness", 0.0),
        "fracture_toughness must be > 0, got 0"
    );
    assert_eq!(
        msg("pareto_exponent", 0.0),
        "pareto_exponent must be > 0, got 0"
    );
    assert_eq!(
        msg("num_bins", 0.0),
        "num_bins must be >= 1 and <= 4096, got 0"
    );
    assert_eq!(
        msg("max_evaluations", 0.0),
        "max_evaluations must be >= 1 and <= 1e9, got 0"
    );
    assert_eq!(
        msg("min_flaw_size", 1e-3),
        "min_flaw_size must be < max_flaw_size = 0.001, got 0.001"
    );
    assert!(msg("critical_damage", 0.3).starts_with(
        "critical_damage must be < the failure damage (1 - kappa2)/max(a_p, a_G) = 0.289"
    ));
    let n = PROPERTIES.len();
    let e = Params::from_props(&vec![1.0; n - 1]).unwrap_err();
    assert_eq!(
        e.message,
        format!("props must hold {n} values, got {}", n - 1)
    );
}

/// §23.8: 0 < φ < π/2. Regression (fixed): the table's inclusive maximum accepted φ = π/2.
#[test]
fn regression_right_angle_flaw_accepted() {
    let e = Params::preset("basalt")
        .unwrap()
        .set("flaw_angle", FRAC_PI_2)
        .unwrap_err();
    assert_eq!(
        e.message,
        "flaw_angle must be < pi/2 = 1.5707963267948966, got 1.5707963267948966"
    );
}

/// Regression (fixed): parameters whose derived constants overflow (K0 = ρ0 C0² = inf, ν0
/// NaN, or ν0 rounding to 0.5 so that a_p = ∞) were accepted and every stress was NaN; they
/// are rejected by name.
#[test]
fn regression_overflowing_derived_constants_accepted() {
    for (sets, named) in [
        (
            [("density", 1e300), ("bulk_sound_speed", 1e10)],
            "bulk_sound_speed",
        ),
        (
            [("density", 1e300), ("shear_modulus", 1e308)],
            "shear_modulus",
        ),
        (
            [("bulk_sound_speed", 1e154), ("shear_modulus", 1e-300)],
            "bulk_sound_speed",
        ),
        (
            [("density", 1e-300), ("bulk_sound_speed", 1e155)],
            "bulk_sound_speed",
        ),
        (
            [("shear_modulus", 1e-10), ("density", 2874.0)],
            "shear_modulus",
        ),
    ] {
        for model in [0.0, 2.0] {
            let mut p = Params::preset("basalt").unwrap();
            for (k, v) in sets {
                p.set_unchecked(property_index(k).unwrap(), v);
            }
            p.set_unchecked(property_index("damage_model").unwrap(), model);
            let e = Material::new(p).unwrap_err();
            assert_eq!(e.field, named, "{}", e.message);
            assert!(e.message.starts_with(&format!("{named} ")) || e.message.contains(named));
        }
    }
}

/// Regression (fuzz finding, fixed): a subnormal density (1.36e-320 > 0) was accepted and
/// every update reported an infinite wave speed to the host's CFL; it is rejected by name.
#[test]
fn regression_subnormal_density_gave_infinite_wave_speed() {
    let mut p = Params::preset("basalt").unwrap();
    let e = p.set("density", 1.3597e-320).unwrap_err();
    assert_eq!(e.field, "density");
    assert!(
        e.message
            .starts_with("density = 1.3597e-320 gives a non-finite wave speed"),
        "{}",
        e.message
    );
    // A tiny but representable density is still a valid (if odd) material with finite speeds.
    p.set("density", 1e-290).unwrap();
    let m = Material::new(p).unwrap();
    let mut st = fresh(&m);
    let (_, info) = step(&m, 1e-7, &IDENTITY, &IDENTITY, &mut st);
    assert!(info.wave_speed.is_finite());
}

/// Regression (fuzz finding, fixed): with a subnormal dt the sub-step cut of §22.5 step 5.5
/// underflowed to h = 0, which was then accepted with q = 0 and repeated for ever (a hang;
/// reproduced here with the admissible length_tolerance = 5e-324). A cut that cannot advance
/// t now counts as an exhausted budget: the increment ends, unreliable, with a finite state.
/// The fuzzed input had growth_alpha = 5e-324 (C_R/α_c = ∞), which is now rejected.
#[test]
fn regression_subnormal_dt_hung_the_sub_step_loop() {
    let m = material("basalt", &[("length_tolerance", 5e-324), ("num_bins", 3.0)]);
    let f1 = [
        1.0, 0.0640625, -0.0515625, 0.1796875, 0.921875, 0.0, 0.0, 0.0, 1.0,
    ];
    for dt in [5.83e-322, 5e-324, 1e-310] {
        let mut st = fresh(&m);
        let (_, info) = step(&m, dt, &IDENTITY, &f1, &mut st);
        assert!(info.pnewdt > 0.0 && info.pnewdt <= 1.0, "{info:?}");
    }
    let e = Params::preset("basalt")
        .unwrap()
        .set("growth_alpha", 5e-324)
        .unwrap_err();
    assert!(
        e.message
            .starts_with("growth_alpha = 5e-324 gives a non-finite limiting crack speed"),
        "{}",
        e.message
    );
}

/// Regression (fuzz finding, fixed): with the linear EOS (no compression cap, no tension
/// limit) an absurd expansion (one F entry 3.6e151) gave a finite stress but an infinite
/// wave speed in the report, which would stall a host's CFL. The report's wave speed and
/// stored energy are now part of the finiteness check: a named error, nothing written.
#[test]
fn regression_infinite_wave_speed_from_absurd_expansion() {
    for model in [0.0, 2.0] {
        let m = material("pyrex", &[("eos_model", 0.0), ("damage_model", model)]);
        let f1 = [
            FRAC_PI_2,
            FRAC_PI_2,
            0.934,
            FRAC_PI_2,
            -7.432250757642487e-8,
            FRAC_PI_2,
            3.592676507865972e151,
            0.9576032806985737,
            2.2250738585072014e-308,
        ];
        let mut st = fresh(&m);
        let before = st.clone();
        let mut sig = [7.0; 6];
        match m.update(0.0, &IDENTITY, &f1, &mut sig, &mut st) {
            Ok(info) => {
                assert_finite(&sig, &st);
                assert!(info.wave_speed.is_finite() && info.stored_energy.is_finite());
            }
            Err(e) => {
                assert_eq!(st, before);
                assert_eq!(sig, [7.0; 6]);
                assert!(e.message.contains("not finite"), "{}", e.message);
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Granular flow (`granular_flow = 1`, EXTENSIONS_SPEC E1.12): apex, tension, large dilation,
// dt = 0, compaction, a corrupt volume ratio.

/// Basalt with granular flow on and `sets`, and a state that has failed (or, with failure
/// off, is past D_c) with every wing at its cap, b̄_e = I and J_GP = `jgp` at F = I.
fn granular_point(sets: &[(&str, f64)], jgp: f64) -> (Material, Vec<f64>) {
    let mut all = vec![("granular_flow", 1.0)];
    all.extend_from_slice(sets);
    let m = material("basalt", &all);
    let mut st = fresh(&m);
    if m.params().get_by_name("failure") == Some(1.0) {
        st[slot(&m, "failed")] = 1.0;
    }
    st[slot(&m, "localized")] = 1.0;
    for (k, b) in m.bins().iter().enumerate() {
        st[wing(&m, k)] = b.max_wing_length;
    }
    st[slot(&m, "granular_volume_ratio")] = jgp;
    (m, st)
}

fn shear(gamma: f64) -> Mat3 {
    let mut f = IDENTITY;
    f[1] = gamma;
    f
}

/// Von Mises q and pressure P̄ = −tr σ/3.
fn q_and_p(s: &Voigt) -> (f64, f64) {
    let m = (s[0] + s[1] + s[2]) / 3.0;
    let d = [s[0] - m, s[1] - m, s[2] - m];
    let q = (1.5 * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        + 3.0 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5]))
        .sqrt();
    (q, -m)
}

/// Apex: a failed point sheared at J = 1 has p_K = 0 (eq. 9 carries no tension), so any
/// shear lies outside the cone r + A z ≤ 0 (B = 0) and returns to the apex: σ = 0 exactly,
/// J_GP unchanged (no pressure drop to dilate against).
#[test]
fn granular_apex_failed_point_in_pure_shear() {
    let (m, mut st) = granular_point(&[], 1.0);
    let (sig, _) = step(&m, 1e-6, &IDENTITY, &shear(0.05), &mut st);
    assert_eq!(sig, [0.0; 6]);
    assert_eq!(st[slot(&m, "granular_volume_ratio")], 1.0);
    assert!(st[slot(&m, "granular_shear_strain")] > 0.0);
}

/// Tension and large dilation: a point past D_c that cannot fail (failure = 0) stretched to
/// J = 1.5 and J = 10 returns to the apex p_K = B/√3 = 0 by dilating, J_GP → J (to the
/// thermal pressure's share), σ ≈ 0, dissipation ≥ 0.
#[test]
fn granular_tension_dilates_to_the_apex() {
    for j in [1.5, 10.0] {
        let (m, mut st) = granular_point(&[("failure", 0.0)], 1.0);
        let w0 = st[slot(&m, "dissipated_energy")];
        let (sig, _) = step(&m, 1e-6, &IDENTITY, &iso(j), &mut st);
        let jgp = st[slot(&m, "granular_volume_ratio")];
        // J_el ends where the (cooled) thermal tension is balanced: 1 − J_el < 1e-2
        assert!((jgp / j - 1.0).abs() <= 1e-2, "J = {j}: J_GP = {jgp}");
        assert!(scale(&sig) <= 1e-6 * m.eos().k0(), "J = {j}: {sig:?}");
        assert!(st[slot(&m, "dissipated_energy")] >= w0);
    }
}

/// Compressed shear returns onto the cone: with ζ = 0.4 the dilatancy stays below the crush
/// curve and q = (3/√2) A P̄ to round-off (t_c = 0, B = 0; EXTENSIONS_SPEC E1.2 in Cauchy
/// measures); the associative ζ = 1 (plastic work second order, G-8) dilates past the crush
/// curve, compacts back onto it (J_GP = α_c(P̄) to 1e-9) and ends outside the cone by the
/// pressure compaction released (E1.12 runs compaction after the return). Both dissipate ≥ 0.
#[test]
fn granular_compressed_shear_returns_onto_the_cone() {
    for zeta in [0.4, 1.0] {
        let (m, mut st) = granular_point(&[("granular_dilatancy", zeta)], 1.0);
        let w0 = st[slot(&m, "dissipated_energy")];
        let f1 = mul(&iso(0.97), &shear(0.2));
        let (sig, _) = step(&m, 1e-6, &IDENTITY, &f1, &mut st);
        let (q, p) = q_and_p(&sig);
        let big_m = 3.0 * m.params().granular_slope() / 2f64.sqrt();
        let jgp = st[slot(&m, "granular_volume_ratio")];
        let alpha_c = crush_curve(&m, p);
        assert!(jgp > 1.0);
        if zeta < 1.0 {
            assert!(jgp < alpha_c, "J_GP {jgp}, alpha_c {alpha_c}");
            assert!(
                (q - big_m * p).abs() <= 1e-9 * q,
                "q {q} vs M P {}",
                big_m * p
            );
        } else {
            assert!(
                (jgp - alpha_c).abs() <= 1e-9,
                "J_GP {jgp} vs alpha_c {alpha_c}"
            );
            assert!(q > big_m * p, "q {q} vs M P {}", big_m * p);
        }
        assert!(st[slot(&m, "dissipated_energy")] >= w0, "zeta {zeta}");
    }
}

/// The crush curve α_c(P̄) of EXTENSIONS_SPEC E1.8, written from P_e, P_c, α_e.
fn crush_curve(m: &Material, p: f64) -> f64 {
    let pr = m.params();
    let (pe, pc, ae) = (
        pr.compaction_start_pressure(),
        pr.compaction_full_pressure(),
        pr.compaction_distension(),
    );
    if p >= pc {
        1.0
    } else if p >= pe {
        1.0 + (ae - 1.0) * ((pc - p) / (pc - pe)).powi(2)
    } else {
        ae - (p / pe).ln() * 2.0 * pe * (ae - 1.0) / (pc - pe)
    }
}

/// J_GP, γ_GP and the dissipated energy of `st` are bit-for-bit those of `st0`.
fn assert_flow_slots_unchanged(m: &Material, st: &[f64], st0: &[f64]) {
    for name in [
        "granular_volume_ratio",
        "granular_shear_strain",
        "dissipated_energy",
    ] {
        let i = slot(m, name);
        assert_eq!(st[i].to_bits(), st0[i].to_bits(), "{name}");
    }
}

/// dt = 0: with t_c > 0 nothing flows (θ_v = 0): the stress is the elastic trial and
/// J_GP, γ_GP and the dissipated energy are bit-for-bit unchanged; with t_c = 0 the return
/// does not depend on Δt: dt = 0 and dt = 1e-6 give the same bits.
#[test]
fn granular_dt_zero() {
    let f1 = mul(&iso(0.97), &shear(0.2));
    let (m, st0) = granular_point(&[("granular_relaxation_time", 1e-6)], 1.0);
    let mut st = st0.clone();
    let (sig, _) = step(&m, 0.0, &IDENTITY, &f1, &mut st);
    assert_flow_slots_unchanged(&m, &st, &st0);
    let (q, p) = q_and_p(&sig);
    let big_m = 3.0 * m.params().granular_slope() / 2f64.sqrt();
    assert!(
        q > 1.5 * big_m * p,
        "the trial is outside the cone: q {q}, P {p}"
    );

    let (m, st0) = granular_point(&[], 1.0);
    let (mut a, mut b) = (st0.clone(), st0);
    let (sa, _) = step(&m, 0.0, &IDENTITY, &f1, &mut a);
    let (sb, _) = step(&m, 1e-6, &IDENTITY, &f1, &mut b);
    assert_eq!(sa.map(f64::to_bits), sb.map(f64::to_bits));
    assert_eq!(
        a.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        b.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
}

/// A trial inside the cone (hydrostatic compression, r = 0, z < 0) leaves J_GP, γ_GP and
/// the dissipated energy bit-for-bit unchanged (EXTENSIONS_SPEC E3.1).
#[test]
fn granular_inside_the_cone_changes_nothing() {
    let (m, st0) = granular_point(&[], 1.0);
    let mut st = st0.clone();
    step(&m, 1e-6, &IDENTITY, &iso(0.99), &mut st);
    assert_flow_slots_unchanged(&m, &st, &st0);
}

/// Pore compaction: a failed point with J_GP = 1.3 held at J = 0.95 compacts onto the crush
/// curve, J_GP = α_c(P̄) (E1.8, written here from P_e, P_c, α_e) to 1e-9, with J_GP in
/// [1, 1.3) and non-negative compaction work.
#[test]
fn granular_compaction_lands_on_the_crush_curve() {
    let (m, mut st) = granular_point(&[], 1.3);
    let w0 = st[slot(&m, "dissipated_energy")];
    let (sig, _) = step(&m, 1e-6, &iso(0.95), &iso(0.95), &mut st);
    let jgp = st[slot(&m, "granular_volume_ratio")];
    let p = q_and_p(&sig).1;
    let alpha_c = crush_curve(&m, p);
    assert!((1.0..1.3).contains(&jgp), "J_GP {jgp}");
    assert!(
        (jgp - alpha_c).abs() <= 1e-9,
        "J_GP {jgp} vs alpha_c({p}) = {alpha_c}"
    );
    assert!(st[slot(&m, "dissipated_energy")] >= w0);
}

/// A corrupt volume ratio (J_GP < 1, or one that puts J/J_GP beyond η_cap) is an error naming
/// the slot or the compression, and writes nothing.
#[test]
fn granular_bad_volume_ratio_is_an_error() {
    let (m, mut st) = granular_point(&[], 0.5);
    let e = expect_error(&m, 1e-6, &IDENTITY, &iso(0.99), &mut st);
    assert_eq!(
        e.message,
        "state slot `granular_volume_ratio` must be >= 1, got 0.5"
    );
    let (m, mut st) = granular_point(&[], 1e3);
    let e = expect_error(&m, 1e-6, &IDENTITY, &iso(0.99), &mut st);
    assert!(
        e.message
            .starts_with("elastic compression 1 - J/J_GP must be < eta_cap"),
        "{}",
        e.message
    );
}

/// With granular flow off the state has no granular slot and a failed point keeps eq. 9:
/// no deviator under the same compressed shear.
#[test]
fn granular_off_keeps_eq_9() {
    let m = material("basalt", &[]);
    assert!(m.layout().granular.is_none());
    assert!(m.layout().offset("granular_volume_ratio").is_none());
    let on = material("basalt", &[("granular_flow", 1.0)]);
    assert_eq!(on.state_len(), m.state_len() + 8);
    let mut st = fresh(&m);
    st[slot(&m, "failed")] = 1.0;
    let (sig, _) = step(&m, 1e-6, &IDENTITY, &mul(&iso(0.97), &shear(0.2)), &mut st);
    assert_eq!(&sig[3..], &[0.0; 3]);
    assert_eq!(sig[0], sig[1]);
    assert_eq!(sig[1], sig[2]);
}

/// EXTENSIONS_SPEC E1.10: P_c > P_e, checked only when granular flow is on.
#[test]
fn granular_compaction_pressures_are_ordered() {
    let mut p = Params::preset("basalt").unwrap();
    p.set("compaction_full_pressure", 1e8).unwrap();
    let e = p.set("granular_flow", 1.0).unwrap_err();
    assert_eq!(e.field, "compaction_full_pressure");
    assert_eq!(
        e.message,
        "compaction_full_pressure must be > compaction_start_pressure = 3e8, got 1e8"
    );
}

//! Verification of the default formulation against values derived by hand or quoted by the
//! paper and MODEL_SPEC §17 / §23.3 (each test names its source and tolerance).

mod common;

use approx::assert_relative_eq;
use common::{material, stretch};
use tonge_ramesh::driver::{run_point, DriverOptions, Path};
use tonge_ramesh::tensor::{mat_to_voigt, mul, rotation, transpose, voigt_to_mat, IDENTITY};
use tonge_ramesh::{Material, Params};

/// §17.1: elastic constants and wave speeds; the paper's Rayleigh speed 2,920 m/s for basalt.
#[test]
fn elastic_constants_and_wave_speeds() {
    let b = Params::preset("basalt").unwrap();
    assert_relative_eq!(b.bulk_modulus(), 5.069736e10, max_relative = 1e-6);
    assert_relative_eq!(b.poisson_ratio(), 0.259791, max_relative = 2e-6);
    let p = Params::preset("pyrex").unwrap();
    assert_relative_eq!(p.bulk_modulus(), 4.645111e10, max_relative = 1e-6);
    assert_relative_eq!(p.poisson_ratio(), 0.256542, max_relative = 2e-6);
    let mb = Material::new(b).unwrap();
    let mp = Material::new(p).unwrap();
    assert_relative_eq!(mb.rayleigh_speed(), 2920.29, max_relative = 2e-6);
    assert!(
        (mb.rayleigh_speed() - 2920.0).abs() < 1.0,
        "paper quotes 2,920 m/s"
    );
    assert_relative_eq!(mp.rayleigh_speed(), 3196.91, max_relative = 2e-6);
    assert_relative_eq!(mb.limiting_crack_speed(), 584.058, max_relative = 2e-6);
    assert_relative_eq!(mb.reference_wave_speed(), 5576.20, max_relative = 2e-6);
    assert_relative_eq!(mp.reference_wave_speed(), 6080.59, max_relative = 2e-6);
}

/// §17.2 and paper section 3.2: κ* reaches κ1 = 0.5 at D = 0.145 (basalt) and 0.147 (Pyrex);
/// κ* = 0 between 0.28 and 0.30.
#[test]
fn damage_thresholds_match_paper() {
    for (name, d_half, d_zero, d_fail) in [
        ("basalt", 0.14490, 0.28979, 0.289504),
        ("pyrex", 0.14659, 0.29319, 0.292892),
    ] {
        let p = Params::preset(name).unwrap();
        let (a_p, a_g) = p.degradation_slopes();
        assert_relative_eq!((1.0 - 0.5) / a_p, d_half, max_relative = 1e-4);
        assert_relative_eq!(1.0 / a_p, d_zero, max_relative = 1e-4);
        assert!((0.28..=0.30).contains(&(1.0 / a_p)));
        assert_relative_eq!(p.failure_damage(), d_fail, max_relative = 1e-5);
        assert!(a_g < a_p, "kappa* degrades faster than kappa_G (§23.5)");
    }
    let p = Params::preset("basalt").unwrap();
    assert!(((1.0 - 0.5) / p.degradation_slopes().0 - 0.145).abs() < 5e-4);
    let p = Params::preset("pyrex").unwrap();
    assert!(((1.0 - 0.5) / p.degradation_slopes().0 - 0.147).abs() < 5e-4);
}

/// §17.7: onset stresses of uniaxial compression for single flaws (no interaction, l = 0),
/// and the crack speeds of the default (closed-face friction) formulation.
#[test]
fn crack_growth_onset_and_rates() {
    let b = material("basalt", &[]);
    let p = material("pyrex", &[]);
    // Onset: K_I = K_IC exactly at σ_c; just above grows, just below does not.
    #[rustfmt::skip]
    let onsets = [
        (&b, 1.6e6, [(1e-3, 80.20e6), (100e-6, 253.61e6), (10e-6, 802.0e6), (1e-6, 2536.1e6)]),
        (&p, 0.78e6, [(100e-6, 106.11e6), (75e-6, 122.52e6), (10e-6, 335.54e6), (1e-6, 1061.06e6)]),
    ];
    for (m, k_ic, cases) in onsets {
        for (s, sc) in cases {
            let (k, _) = m.wing_crack((-sc, 0.0, 0.0), s, 0.0);
            assert_relative_eq!(k, k_ic, max_relative = 2e-4);
            let (_, v_above) = m.wing_crack((-sc * 1.001, 0.0, 0.0), s, 0.0);
            let (_, v_below) = m.wing_crack((-sc * 0.999, 0.0, 0.0), s, 0.0);
            assert!(v_above > 0.0 && v_below == 0.0);
        }
    }
    let s = 100e-6;
    let (k, v) = b.wing_crack((-300e6, 0.0, 0.0), s, 0.0);
    assert_relative_eq!(k, 1.892660e6, max_relative = 1e-6);
    assert_relative_eq!(v, 156.435, max_relative = 1e-5);
    let (k, v) = b.wing_crack((-1e9, 0.0, 0.0), s, 0.0);
    assert_relative_eq!(k, 6.308868e6, max_relative = 1e-6);
    assert_relative_eq!(v, 499.2412, max_relative = 1e-6);
    // Uniaxial tension 100 MPa: principal plane (σ_min, σ_max) = (0, 100 MPa).
    let (k, v) = b.wing_crack((0.0, 100e6, 0.0), s, 0.0);
    assert_relative_eq!(k, 2.591457e6, max_relative = 1e-6);
    assert_relative_eq!(v, 323.2390, max_relative = 1e-6);
    // Hydrostatic tension: F_w = 0, plate-in-tension K_I.
    let (k, v) = b.wing_crack((100e6, 100e6, 0.0), s, 0.0);
    assert_relative_eq!(k, 1.648118e6, max_relative = 1e-6);
    assert_relative_eq!(v, 33.1368, max_relative = 1e-5);
    // Triaxial with equal lateral stresses (hazard H-9): 349.505 and 459.47 m/s.
    let (_, v) = b.wing_crack((-1e9, -100e6, 0.0), s, 0.0);
    assert_relative_eq!(v, 349.505, max_relative = 1e-5);
    let (_, v) = b.wing_crack((-1e9, -50e6, 0.0), s, 0.0);
    assert_relative_eq!(v, 459.47, max_relative = 2e-5);
    // Hydrostatic compression: no growth.
    let (k, v) = b.wing_crack((-1e9, -1e9, 0.0), s, 0.0);
    assert!(k < 0.0 && v == 0.0);
}

/// The update finds the equal lateral stresses (a solver exact for repeated roots): the
/// macroscopic stress diag(−1 GPa, −50 MPa, −50 MPa) reaches the crack-rate function with
/// σ_max = −50 MPa, not 0 (hazard H-9).
#[test]
fn repeated_principal_stresses() {
    let (lo, hi) = tonge_ramesh::tensor::extreme_eigenvalues(&[-1e9, -50e6, -50e6, 0.0, 0.0, 0.0]);
    assert_eq!((lo, hi), (-1e9, -50e6));
}

/// §23.3: uniaxial strain F = diag(0.999, 1, 1), basalt, θ_init = θ0 = 298 K.
#[test]
fn small_uniaxial_strain_matches_spec() {
    let m = material(
        "basalt",
        &[
            ("reference_temperature", 298.0),
            ("initial_temperature", 298.0),
        ],
    );
    for (f11, s11, s22, th) in [
        (0.999, -8.9481254e7, -3.1413506e7, 298.125186),
        ((-0.001f64).exp(), -8.9436470e7, -3.1397780e7, 298.125124),
    ] {
        let mut state = vec![0.0; m.state_len()];
        m.init_state(&mut state).unwrap();
        let mut f1 = IDENTITY;
        f1[0] = f11;
        let mut sig = [0.0; 6];
        m.update(1e-6, &IDENTITY, &f1, &mut sig, &mut state)
            .unwrap();
        assert_relative_eq!(sig[0], s11, max_relative = 1e-7);
        assert_relative_eq!(sig[1], s22, max_relative = 1e-7);
        assert_relative_eq!(sig[2], s22, max_relative = 1e-7);
        assert_relative_eq!(
            state[m.layout().temperature.unwrap()],
            th,
            max_relative = 1e-8
        );
        assert_eq!(state[m.layout().damage.unwrap()], 0.0);
    }
    // §17.9: small-strain moduli K0 + 4G0/3 and K0 − 2G0/3.
    let mut state = vec![0.0; m.state_len()];
    m.init_state(&mut state).unwrap();
    let eps = 1e-6;
    let mut f1 = IDENTITY;
    f1[0] = 1.0 - eps;
    let mut sig = [0.0; 6];
    m.update(1e-9, &IDENTITY, &f1, &mut sig, &mut state)
        .unwrap();
    assert_relative_eq!(-sig[0] / eps, 8.9364e10, max_relative = 1e-4);
    assert_relative_eq!(-sig[1] / eps, 3.1364e10, max_relative = 1e-4);
}

/// §23.1: hydrostatic J = e^{−0.06} gives P = 3.211451 GPa and θ = 305.3786 K (θ0 = 298 K),
/// and a compression–release cycle returns θ to θ0 (isentropic heating is reversible).
#[test]
fn isentropic_heating_and_pressure() {
    let m = material(
        "basalt",
        &[
            ("reference_temperature", 298.0),
            ("initial_temperature", 298.0),
        ],
    );
    let mut state = vec![0.0; m.state_len()];
    m.init_state(&mut state).unwrap();
    let c = (-0.02f64).exp();
    let f1 = [c, 0.0, 0.0, 0.0, c, 0.0, 0.0, 0.0, c];
    let mut sig = [0.0; 6];
    m.update(1e-6, &IDENTITY, &f1, &mut sig, &mut state)
        .unwrap();
    let p = -(sig[0] + sig[1] + sig[2]) / 3.0;
    assert_relative_eq!(p, 3.211451e9, max_relative = 1e-6);
    let it = m.layout().temperature.unwrap();
    assert_relative_eq!(state[it], 305.3786, max_relative = 1e-7);
    assert_eq!(
        state[m.layout().damage.unwrap()],
        0.0,
        "hydrostatic compression grows no damage"
    );
    m.update(1e-6, &f1, &IDENTITY, &mut sig, &mut state)
        .unwrap();
    assert_relative_eq!(state[it], 298.0, max_relative = 1e-13);
    assert!(sig.iter().all(|s| s.abs() < 1.0));
}

/// Objectivity: a superposed rotation Q (F → Q F) rotates the stress (σ → Q σ Qᵀ) and leaves
/// every scalar state slot unchanged. Checked increment by increment along a damaging path:
/// both updates start from the same state, so the comparison is of one increment. Tolerances:
/// state 1e-4 relative plus 1e-12 absolute, stress 1e-6 of its magnitude, because at the growth
/// onset K_I − K_IC is itself round-off sized: the rotated and unrotated σ^e differ by about
/// 1e-16 relative, and l̇ ∝ (K_I − K_IC)/(K_I − K_IC/2) turns that into relative differences of
/// the new wing lengths up to about 1e-16 K_IC/(K_I − K_IC) (3e-5 seen here), which the
/// adaptive sub-steps can amplify further; a non-objective formula would differ at order one.
#[test]
fn superposed_rotation_is_objective() {
    let m = material("basalt", &[]);
    let q = rotation([0.3, -1.0, 0.7], 1.234);
    let mut s_a = vec![0.0; m.state_len()];
    m.init_state(&mut s_a).unwrap();
    let mut fa0 = IDENTITY;
    let mut grew = 0;
    for step in 1..=700 {
        let e = -2.5e-5 * step as f64;
        let fa1 = stretch(e, -0.26 * e);
        let (fb0, fb1) = (mul(&q, &fa0), mul(&q, &fa1));
        let mut s_b = s_a.clone();
        let d_before = s_a[m.layout().damage.unwrap()];
        let (mut sa, mut sb) = ([0.0; 6], [0.0; 6]);
        m.update(1e-8, &fa0, &fa1, &mut sa, &mut s_a).unwrap();
        m.update(1e-8, &fb0, &fb1, &mut sb, &mut s_b).unwrap();
        let rotated = mat_to_voigt(&mul(&mul(&q, &voigt_to_mat(&sa)), &transpose(&q)));
        let scale = sa.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        for k in 0..6 {
            assert!(
                (rotated[k] - sb[k]).abs() <= 1e-6 * scale,
                "step {step} comp {k}"
            );
        }
        for (k, (a, b)) in s_a.iter().zip(&s_b).enumerate() {
            assert!(
                (a - b).abs() <= 1e-4 * a.abs() + 1e-12,
                "state slot {k} differs at step {step}: {a:e} vs {b:e}"
            );
        }
        if s_a[m.layout().damage.unwrap()] > d_before {
            grew += 1;
        }
        if s_a[m.layout().failed.unwrap()] != 0.0 {
            break;
        }
        fa0 = fa1;
    }
    assert!(
        grew > 20,
        "the path must grow damage in many increments ({grew})"
    );
}

/// §23.3: basalt in uniaxial strain grows no damage at any rate: its lateral-to-axial stress
/// ratio 0.351 exceeds the 0.3376 below which the wedging force is positive.
#[test]
fn basalt_uniaxial_strain_grows_no_damage() {
    for rate in [1.0, 1e4] {
        let opts = DriverOptions {
            rate,
            max_strain: 0.02,
            ..Default::default()
        };
        let b = run_point(&material("basalt", &[]), &Path::UniaxialStrain, &opts).unwrap();
        assert_eq!(b.final_damage, 0.0);
        let last = b.curve.last().unwrap();
        assert!(
            -last.stress[0] > 1.5e9,
            "the path reached {:e} Pa",
            last.stress[0]
        );
    }
}

/// Uniaxial compression: damage never decreases (paper eq. 10), dissipation is non-negative,
/// and the failed point carries the stress of eq. (9).
#[test]
fn damage_monotone_and_failed_stress() {
    let m = material("basalt", &[]);
    let lay = m.layout().clone();
    let mut state = vec![0.0; m.state_len()];
    m.init_state(&mut state).unwrap();
    let mut f0 = IDENTITY;
    let mut d_prev = 0.0;
    let mut w_prev = 0.0;
    let mut failed_at = None;
    for step in 1..=4000 {
        let e = -1e-5 * step as f64;
        let f1 = stretch(e, -0.25 * e);
        let mut sig = [0.0; 6];
        let info = m.update(1e-9, &f0, &f1, &mut sig, &mut state).unwrap();
        let d = state[lay.damage.unwrap()];
        assert!(d >= d_prev, "damage decreased at step {step}");
        assert!(info.dissipated_energy >= 0.0);
        assert!(state[lay.dissipated_energy.unwrap()] >= w_prev);
        d_prev = d;
        w_prev = state[lay.dissipated_energy.unwrap()];
        f0 = f1;
        if state[lay.failed.unwrap()] != 0.0 {
            failed_at = Some(step);
            // Eq. (9): hydrostatic −κ1 P0 under compression.
            assert!(sig[3] == 0.0 && sig[4] == 0.0 && sig[5] == 0.0);
            assert!(sig[0] == sig[1] && sig[1] == sig[2]);
            assert_relative_eq!(-sig[0], 0.5 * info.pressure0, max_relative = 1e-12);
            assert_relative_eq!(d, m.failure_damage(), max_relative = 1e-9);
            break;
        }
    }
    assert!(failed_at.is_some(), "the path must reach failure");
    // Failed and in tension: no stress (eq. 9).
    let mut sig = [1.0; 6];
    let f1 = [1.01, 0.0, 0.0, 0.0, 1.01, 0.0, 0.0, 0.0, 1.01];
    m.update(1e-9, &f0, &f1, &mut sig, &mut state).unwrap();
    assert_eq!(sig, [0.0; 6]);
}

/// Rate sensitivity (paper section 3.2): basalt is much more rate sensitive than Pyrex
/// between 1 and 1e4 1/s.
#[test]
fn basalt_more_rate_sensitive_than_pyrex() {
    let ratio = |name: &str| {
        let m = material(name, &[]);
        let s = |rate| {
            run_point(
                &m,
                &Path::UniaxialStress,
                &DriverOptions {
                    rate,
                    ..Default::default()
                },
            )
            .unwrap()
            .peak_stress_pa
        };
        s(1e4) / s(1.0)
    };
    let (rb, rp) = (ratio("basalt"), ratio("pyrex"));
    assert!(rb > 1.5 && rb > rp, "basalt x{rb:.2}, pyrex x{rp:.2}");
}

/// Errors leave the state and stress exactly as they were and name the quantity (§22.6).
#[test]
fn errors_leave_state_untouched() {
    let m = material("basalt", &[]);
    let mut state = vec![0.0; m.state_len()];
    m.init_state(&mut state).unwrap();
    state[m.layout().wing_lengths.unwrap() + 3] = 1e-6;
    let before = state.clone();
    let mut sig = [7.0; 6];
    let bad_f = [-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    let e = m
        .update(1e-6, &IDENTITY, &bad_f, &mut sig, &mut state)
        .unwrap_err();
    assert!(e.message.contains("det F"), "{}", e.message);
    let mut nan_f = IDENTITY;
    nan_f[5] = f64::NAN;
    let e = m
        .update(1e-6, &IDENTITY, &nan_f, &mut sig, &mut state)
        .unwrap_err();
    assert!(e.message.contains("F1[5]"), "{}", e.message);
    let e = m
        .update(-1.0, &IDENTITY, &IDENTITY, &mut sig, &mut state)
        .unwrap_err();
    assert!(e.message.contains("dt"), "{}", e.message);
    let e = m
        .update(1e-6, &IDENTITY, &IDENTITY, &mut sig, &mut state[..3])
        .unwrap_err();
    assert!(e.message.contains("state must hold"), "{}", e.message);
    assert_eq!(state, before);
    assert_eq!(sig, [7.0; 6]);
}

/// Parameter validation names the field and value.
#[test]
fn invalid_parameters_are_named() {
    let mut p = Params::preset("basalt").unwrap();
    let e = p.set("fracture_toughness", -1.6e6).unwrap_err();
    assert_eq!(e.message, "fracture_toughness must be > 0, got -1.6e6");
    let e = p.set("min_flaw_size", 2e-3).unwrap_err();
    assert!(e.message.contains("min_flaw_size") && e.message.contains("got 0.002"));
    let e = p.set("num_bins", 2.5).unwrap_err();
    assert!(e.message.contains("num_bins must be a whole number"));
    let e = p.set("kappa2", 0.6).unwrap_err();
    assert!(e.message.contains("kappa2"));
    assert!(p.set("no_such_property", 1.0).is_err());
    assert_eq!(
        p,
        Params::preset("basalt").unwrap(),
        "failed sets change nothing"
    );
}

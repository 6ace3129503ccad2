//! Verification of the default formulation against values derived by hand or quoted by the
//! paper and MODEL_SPEC §17 / §23.3 (each test names its source and tolerance).

mod common;

use std::f64::consts::PI;

use approx::assert_relative_eq;
use common::{assert_printed, material, stretch, undamaged};
use tonge_ramesh::driver::{run_point, DriverOptions, Path};
use tonge_ramesh::tensor::{mat_to_voigt, mul, rotation, transpose, voigt_to_mat, IDENTITY};
use tonge_ramesh::{Material, Params};

/// §17.1: elastic constants and wave speeds; the paper's Rayleigh speed 2,920 m/s for basalt.
/// Each value to the digits the spec prints (`common::printed`: half a unit of the last
/// digit), K0 = ρ0C0² exactly (a product of Table 1 numbers).
#[test]
fn elastic_constants_and_wave_speeds() {
    let b = Params::preset("basalt").unwrap();
    assert_eq!(b.bulk_modulus(), 2874.0 * 4200.0 * 4200.0);
    assert_printed("basalt K0", b.bulk_modulus(), "5.069736e10");
    assert_printed("basalt nu0", b.poisson_ratio(), "0.259791");
    let p = Params::preset("pyrex").unwrap();
    assert_eq!(p.bulk_modulus(), 2230.0 * 4564.0 * 4564.0);
    assert_printed("pyrex K0", p.bulk_modulus(), "4.645111e10");
    assert_printed("pyrex nu0", p.poisson_ratio(), "0.256542");
    let mb = Material::new(b).unwrap();
    let mp = Material::new(p).unwrap();
    assert_printed("basalt C_R", mb.rayleigh_speed(), "2920.29");
    assert_printed("basalt C_R, the paper's", mb.rayleigh_speed(), "2920");
    assert_printed("pyrex C_R", mp.rayleigh_speed(), "3196.91");
    assert_printed("basalt v_max", mb.limiting_crack_speed(), "584.058");
    assert_printed("pyrex v_max", mp.limiting_crack_speed(), "3196.91");
    assert_printed("basalt c_l", mb.reference_wave_speed(), "5576.20");
    assert_printed("pyrex c_l", mp.reference_wave_speed(), "6080.59");
}

/// §17.2 and paper section 3.2: κ* reaches κ1 = 0.5 at D = 0.145 (basalt) and 0.147 (Pyrex);
/// κ* = 0 between 0.28 and 0.30. To the digits printed by the spec and by the paper.
#[test]
fn damage_thresholds_match_paper() {
    for (name, d_half, d_zero, d_fail, paper_half) in [
        ("basalt", "0.14490", "0.28979", "0.289504", "0.145"),
        ("pyrex", "0.14659", "0.29319", "0.292892", "0.147"),
    ] {
        let p = Params::preset(name).unwrap();
        let (a_p, a_g) = p.degradation_slopes();
        assert_printed(name, (1.0 - 0.5) / a_p, d_half);
        assert_printed(name, (1.0 - 0.5) / a_p, paper_half);
        assert_printed(name, 1.0 / a_p, d_zero);
        assert!((0.28..=0.30).contains(&(1.0 / a_p)));
        assert_printed(name, p.failure_damage(), d_fail);
        assert!(a_g < a_p, "kappa* degrades faster than kappa_G (§23.5)");
    }
}

/// §17.7: onset stresses of uniaxial compression for single flaws (no interaction, l = 0),
/// and the crack speeds of the default (closed-face friction) formulation, each to the
/// digits the spec prints.
#[test]
fn crack_growth_onset_and_rates() {
    let b = material("basalt", &[]);
    let p = material("pyrex", &[]);
    // Onset: K_I ∝ σ at l = 0, so σ_c = K_IC/(K_I/σ); just above grows, just below does not.
    #[rustfmt::skip]
    let onsets = [
        (&b, 1.6e6, [(1e-3, "80.20e6"), (100e-6, "253.61e6"), (10e-6, "802.0e6"), (1e-6, "2536.1e6")]),
        (&p, 0.78e6, [(100e-6, "106.11e6"), (75e-6, "122.52e6"), (10e-6, "335.54e6"), (1e-6, "1061.06e6")]),
    ];
    for (m, k_ic, cases) in onsets {
        for (s, text) in cases {
            let (k_unit, _) = m.wing_crack((-1e8, 0.0, 0.0), s, 0.0);
            let sc = k_ic / (k_unit / 1e8);
            assert_printed(&format!("sigma_c at s = {s:e}"), sc, text);
            let (_, v_above) = m.wing_crack((-sc * (1.0 + 1e-9), 0.0, 0.0), s, 0.0);
            let (_, v_below) = m.wing_crack((-sc * (1.0 - 1e-9), 0.0, 0.0), s, 0.0);
            assert!(v_above > 0.0 && v_below == 0.0);
        }
    }
    let s = 100e-6;
    let (k, v) = b.wing_crack((-300e6, 0.0, 0.0), s, 0.0);
    assert_printed("K_I at -300 MPa", k, "1.892660e6");
    assert_printed("speed at -300 MPa", v, "156.435");
    let (k, v) = b.wing_crack((-1e9, 0.0, 0.0), s, 0.0);
    assert_printed("K_I at -1 GPa", k, "6.308868e6");
    assert_printed("speed at -1 GPa", v, "499.2412");
    // Uniaxial tension 100 MPa: principal plane (σ_min, σ_max) = (0, 100 MPa).
    let (k, v) = b.wing_crack((0.0, 100e6, 0.0), s, 0.0);
    assert_printed("K_I in tension", k, "2.591457e6");
    assert_printed("speed in tension", v, "323.2390");
    // Hydrostatic tension: F_w = 0, plate-in-tension K_I.
    let (k, v) = b.wing_crack((100e6, 100e6, 0.0), s, 0.0);
    assert_printed("K_I in hydrostatic tension", k, "1.648118e6");
    assert_printed("speed in hydrostatic tension", v, "33.1368");
    // Triaxial with equal lateral stresses (hazard H-9): 349.505 and 459.47 m/s.
    let (_, v) = b.wing_crack((-1e9, -100e6, 0.0), s, 0.0);
    assert_printed("speed at (-1 GPa, -100 MPa)", v, "349.505");
    let (_, v) = b.wing_crack((-1e9, -50e6, 0.0), s, 0.0);
    assert_printed("speed at (-1 GPa, -50 MPa)", v, "459.47");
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

/// §23.3: uniaxial strain F = diag(0.999, 1, 1), basalt, θ_init = θ0 = 298 K. The spec's
/// stresses are printed to 8 digits: 1e-7 relative (half a unit of the 8th digit is up to
/// 5.6e-8). The same point computed here from the properties alone (`common::undamaged`:
/// closed-form stress, the isentrope integrated by RK4): stress 1e-10 (the library's EOS
/// table is accurate to better than 1e-8 in E, which enters σ at the 1e-10 level at this
/// strain), temperature 1e-13 (exact exponential, round-off), stored energy and wave speed
/// 1e-8 (the table's accuracy in E).
#[test]
fn small_uniaxial_strain_matches_spec() {
    let sets = [
        ("reference_temperature", 298.0),
        ("initial_temperature", 298.0),
    ];
    let m = material("basalt", &sets);
    for (f11, s11, s22, th) in [
        (0.999, -8.9481254e7, -3.1413506e7, 298.125186),
        ((-0.001f64).exp(), -8.9436470e7, -3.1397780e7, 298.125124),
    ] {
        let mut state = vec![0.0; m.state_len()];
        m.init_state(&mut state).unwrap();
        let mut f1 = IDENTITY;
        f1[0] = f11;
        let mut sig = [0.0; 6];
        let info = m
            .update(1e-6, &IDENTITY, &f1, &mut sig, &mut state)
            .unwrap();
        let theta = state[m.layout().temperature.unwrap()];
        assert_relative_eq!(sig[0], s11, max_relative = 1e-7);
        assert_relative_eq!(sig[1], s22, max_relative = 1e-7);
        assert_relative_eq!(sig[2], s22, max_relative = 1e-7);
        // θ printed to 9 digits: 2e-9 relative
        assert_relative_eq!(theta, th, max_relative = 2e-9);
        assert_eq!(state[m.layout().damage.unwrap()], 0.0);
        let x = undamaged(m.params(), &f1);
        for (got, want) in sig.iter().zip(&x.stress).take(3) {
            assert_relative_eq!(*got, *want, max_relative = 1e-10);
        }
        assert_eq!(&sig[3..], &[0.0; 3], "no shear stress in uniaxial strain");
        assert_relative_eq!(theta, x.temperature, max_relative = 1e-13);
        assert_relative_eq!(info.stored_energy, x.stored_energy, max_relative = 1e-8);
        assert_relative_eq!(info.wave_speed, x.wave_speed, max_relative = 1e-8);
        assert_eq!(info.dissipated_energy, 0.0);
    }
    // §17.9: small-strain moduli K0 + 4G0/3 and K0 − 2G0/3 (printed to 5 digits there),
    // computed from Table 1 here. At ε = 1e-6 the secant differs from the modulus by the
    // quadratic terms of the response, O(ε) relative: allowed 10 ε.
    let mut state = vec![0.0; m.state_len()];
    m.init_state(&mut state).unwrap();
    let eps = 1e-6;
    let mut f1 = IDENTITY;
    f1[0] = 1.0 - eps;
    let mut sig = [0.0; 6];
    m.update(1e-9, &IDENTITY, &f1, &mut sig, &mut state)
        .unwrap();
    let (k0, g0) = (m.params().bulk_modulus(), m.params().shear_modulus());
    assert_printed("K0 + 4G0/3", k0 + 4.0 * g0 / 3.0, "8.9364e10");
    assert_printed("K0 - 2G0/3", k0 - 2.0 * g0 / 3.0, "3.1364e10");
    assert_relative_eq!(
        -sig[0] / eps,
        k0 + 4.0 * g0 / 3.0,
        max_relative = 10.0 * eps
    );
    assert_relative_eq!(
        -sig[1] / eps,
        k0 - 2.0 * g0 / 3.0,
        max_relative = 10.0 * eps
    );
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
    // to the spec's printed digits
    assert_printed("pressure", p, "3.211451e9");
    let it = m.layout().temperature.unwrap();
    assert_printed("temperature", state[it], "305.3786");
    // θ = θ0 e^{Γ0 (1 − J)} exactly (§23.1): round-off
    assert_relative_eq!(
        state[it],
        298.0 * (m.params().gruneisen_gamma() * (1.0 - c * c * c)).exp(),
        max_relative = 1e-14
    );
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

/// §23.3 (corrected): neither preset grows damage in uniaxial strain from an undamaged state,
/// at any rate. The reasons are checked along each curve from its own stresses, with the
/// flaw tractions of (8.1)–(8.2) on the flaw at angle φ to the most compressive direction
/// (σ1 = σ11 < 0, σ3 = σ22 = r σ1; D = 0 so σ^e = (σ1, σ3)):
/// F_w/(2 s |σ1|) = d(r) = (1 − r) ½ sin 2φ − μ (cos²φ + r sin²φ), positive only below
/// r* = (½ sin 2φ − μ cos²φ)/(½ sin 2φ + μ sin²φ), and at l = 0 (8.4) gives
/// K_I/(|σ1| √s) = 2 max(d, 0)/√(0.27π) − r √(π sin φ).
/// - basalt: r ≥ 0.351 > r* = 0.3376, so F_w = 0 (K_I < 0, pure confinement);
/// - Pyrex: r ≈ 0.345 < r* = 0.4584, so F_w > 0, but the confinement term wins:
///   0.182 − 0.557 < 0, for every flaw size (K_I/√s does not depend on s at l = 0).
///
/// Positive control on the same code path (`run_point`, same rate, same strain range):
/// uniaxial stress grows damage for both presets, so the "no damage" results cannot come
/// from damage being switched off or from a path that never loads the flaws.
#[test]
fn uniaxial_strain_grows_no_damage_with_a_positive_control() {
    for (name, r_star_spec, kind_of_reason) in
        [("basalt", 0.3376, "F_w = 0"), ("pyrex", 0.4584, "K_I < 0")]
    {
        let m = material(name, &[]);
        let p = m.params();
        let (phi, mu) = (p.flaw_angle(), p.flaw_friction());
        let half_sin = 0.5 * (2.0 * phi).sin();
        let (c2, s2) = (phi.cos().powi(2), phi.sin().powi(2));
        let r_star = (half_sin - mu * c2) / (half_sin + mu * s2);
        // the spec prints r* to 4 digits
        assert!((r_star - r_star_spec).abs() < 5e-4, "{name}: r* = {r_star}");
        let d = |r: f64| (1.0 - r) * half_sin - mu * (c2 + r * s2);
        let k_over =
            |r: f64| 2.0 * d(r).max(0.0) / (0.27 * PI).sqrt() - r * (PI * phi.sin()).sqrt();
        for rate in [1.0, 1e4] {
            let opts = DriverOptions {
                rate,
                max_strain: 0.02,
                ..Default::default()
            };
            let strain = run_point(&m, &Path::UniaxialStrain, &opts).unwrap();
            assert_eq!(
                strain.final_damage, 0.0,
                "{name} at {rate} 1/s: uniaxial strain"
            );
            let mut r_min = f64::INFINITY;
            for pt in strain.curve.iter().filter(|c| c.stress[0] < -1e6) {
                let r = pt.stress[1] / pt.stress[0];
                r_min = r_min.min(r);
                assert!(k_over(r) < 0.0, "{name}: K_I > 0 at r = {r}");
                if name == "basalt" {
                    assert!(r > r_star, "{name}: r = {r} below r* = {r_star}: F_w > 0");
                } else {
                    assert!(
                        d(r) > 0.0,
                        "{name}: r = {r}: the wedging force is positive here"
                    );
                }
            }
            let last = strain.curve.last().unwrap();
            // The path loads far beyond the uniaxial-stress strength (below).
            assert!(
                -last.stress[0] > 1.5e9,
                "{name}: the path reached {:e} Pa",
                last.stress[0]
            );
            let stress = run_point(&m, &Path::UniaxialStress, &opts).unwrap();
            assert!(
                stress.damage_at_peak > 0.01 && stress.peak_stress_pa < 0.8 * -last.stress[0],
                "{name} at {rate} 1/s: the positive control must damage (D = {:e} at the peak {:e} Pa)",
                stress.damage_at_peak,
                stress.peak_stress_pa
            );
            println!(
                "{name} {rate:e} 1/s: uniaxial strain to {:.3e} Pa with D = 0 ({kind_of_reason}, \
                 lateral ratio >= {r_min:.4}, r* = {r_star:.4}); uniaxial stress peaks at {:.4e} Pa with D = {:.3}",
                -last.stress[0],
                stress.peak_stress_pa,
                stress.damage_at_peak
            );
        }
    }
}

/// The paper's strengths (section 3.2) in uniaxial stress at 1 1/s with the driver's
/// defaults: basalt with Table 1 is within 3 % of the paper's 450 MPa; the densities that
/// docs/calibration.md publishes as calibrated (`brittle calibrate`, printed to 4 digits)
/// hit both targets (450 MPa basalt, 1000 MPa Pyrex) within 0.5 % (the calibration stops at
/// 0.1 %, the 4-digit rounding of the density moves the strength by about 2e-4); and
/// Pyrex's Table 1 gap is a documented, expected difference, not a tolerance: its Table 1
/// strength is 842 MPa (−15.8 % from 1000 MPa, docs/calibration.md and docs/model.md),
/// pinned within ±2 % of that documented value.
#[test]
fn paper_strengths_at_one_per_second() {
    let opts = DriverOptions::default();
    let strength = |name: &str, sets: &[(&str, f64)]| {
        run_point(&material(name, sets), &Path::UniaxialStress, &opts)
            .unwrap()
            .peak_stress_pa
    };
    let basalt = strength("basalt", &[]);
    assert!(
        (basalt / 450e6 - 1.0).abs() < 0.03,
        "basalt, Table 1: {basalt:e} Pa"
    );
    let pyrex = strength("pyrex", &[]);
    assert!(
        (pyrex / 842e6 - 1.0).abs() < 0.02,
        "Pyrex, Table 1: {pyrex:e} Pa, documented 842 MPa"
    );
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/calibration.md"))
        .unwrap();
    for (name, target) in [("basalt", 450e6), ("pyrex", 1000e6)] {
        // | preset | target | Table 1 density | strength | calibrated density | ...
        let row = doc
            .lines()
            .find(|l| l.starts_with(&format!("| {name} |")))
            .unwrap_or_else(|| panic!("no calibration row for {name} in docs/calibration.md"));
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        let density: f64 = cells[5].split_whitespace().next().unwrap().parse().unwrap();
        let s = strength(name, &[("flaw_density", density)]);
        assert!(
            (s / target - 1.0).abs() < 5e-3,
            "{name}: calibrated density {density:e} gives {s:e} Pa, target {target:e}"
        );
        println!(
            "{name}: calibrated density {density:e} 1/m^3 gives {s:.6e} Pa (target {target:e})"
        );
    }
    println!("Table 1: basalt {basalt:.6e} Pa, Pyrex {pyrex:.6e} Pa");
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

//! The point driver's outputs: one sign convention (tension positive), `peaked` only for a
//! real maximum, and a calibration that refuses targets the flaw density cannot reach.

use tonge_ramesh::driver::{
    calibrate, run_point, DriverError, DriverOptions, Path, CALIBRATION_TOLERANCE,
};
use tonge_ramesh::{Material, Params};

fn basalt(sets: &[(&str, f64)]) -> Material {
    let mut p = Params::preset("basalt").unwrap();
    for &(k, v) in sets {
        p.set(k, v).unwrap();
    }
    Material::new(p).unwrap()
}

fn opts(max_strain: f64) -> DriverOptions {
    DriverOptions {
        max_strain,
        ..Default::default()
    }
}

#[test]
fn compressive_paths_give_negative_strain_and_stress() {
    for path in [
        Path::UniaxialStress,
        Path::UniaxialStrain,
        Path::Hydrostatic,
    ] {
        let r = run_point(&basalt(&[]), &path, &opts(0.002)).unwrap();
        for p in &r.curve {
            assert!(p.strain <= 0.0 && p.stress[0] <= 0.0, "{path:?}: {p:?}");
        }
        // the last point is at the end of the path, −max_strain to two increments (the
        // driver's step count rounds max_strain / strain_increment up and adds one)
        let last = r.curve.last().unwrap();
        assert!(
            (last.strain + 0.002).abs() <= 2.0 * 2e-6 + 1e-12,
            "{path:?}: {last:?}"
        );
        // the peak is the compressive stress magnitude, its signed stress negative
        assert!(r.strain_at_peak < 0.0);
        assert_eq!(r.stress_at_peak[0], -r.peak_stress_pa, "{path:?}");
    }
    // simple shear: γ = rate t is positive, so is σ12 at the peak (basalt fails soon after
    // it and carries no shear stress then)
    let r = run_point(&basalt(&[]), &Path::SimpleShear, &opts(0.001)).unwrap();
    assert!(r.curve.iter().all(|p| p.strain > 0.0));
    assert!(r.strain_at_peak > 0.0);
    assert_eq!(r.stress_at_peak[3], r.peak_stress_pa);
}

#[test]
fn peaked_only_when_the_stress_falls_after_its_maximum() {
    // no damage growth (damage off, or hydrostatic compression, MODEL_SPEC 17.10): the
    // stress rises to the end of the path, which is no peak
    let elastic = run_point(
        &basalt(&[("damage_model", 0.0)]),
        &Path::UniaxialStress,
        &opts(0.005),
    )
    .unwrap();
    assert!(!elastic.peaked);
    assert_eq!(elastic.final_damage, 0.0);
    let hydro = run_point(&basalt(&[]), &Path::Hydrostatic, &opts(0.005)).unwrap();
    assert!(!hydro.peaked);
    assert_eq!(hydro.final_damage, 0.0);
    // basalt in uniaxial compression at 1/s: damage grows, the stress peaks and falls
    let r = run_point(&basalt(&[]), &Path::UniaxialStress, &opts(0.05)).unwrap();
    assert!(r.peaked);
    let last = r.curve.last().unwrap();
    assert!(-last.stress[0] < r.peak_stress_pa);
    assert!(
        r.strain_at_peak > last.strain,
        "the peak comes before the end"
    );
}

#[test]
fn calibration_refuses_targets_outside_the_reachable_range() {
    let p = Params::preset("basalt").unwrap();
    let o = DriverOptions::default();
    let range = |target: f64| match calibrate(&p, target, &o) {
        Err(DriverError::OutOfRange {
            target_pa,
            weakest,
            strongest,
            ..
        }) => {
            assert_eq!(target_pa, target);
            (weakest, strongest)
        }
        other => panic!("target {target} Pa: {other:?}"),
    };
    let (weak, strong) = range(1.0);
    // strength falls with flaw density inside the range; the paper's 450 MPa lies inside
    assert!(
        weak.0 > strong.0 && weak.1 < strong.1,
        "{weak:?} {strong:?}"
    );
    assert!(weak.1 < 450e6 && 450e6 < strong.1);
    // the same range is reported from above
    assert_eq!(range(1e12), (weak, strong));
    // a target inside is met to the tolerance
    let c = calibrate(&p, 450e6, &o).unwrap();
    assert!((c.strength_pa / 450e6 - 1.0).abs() <= CALIBRATION_TOLERANCE);
    assert!(weak.0 > c.flaw_density && c.flaw_density > strong.0);
}

/// Triaxial compression of basalt at 200 and 400 MPa to past failure. With granular flow the
/// failed point sits on the cone r + A z = 0 (B = 0, t_c = 0; EXTENSIONS_SPEC E1.2), i.e.
/// q = (3/sqrt2) A P in von Mises and pressure, whatever the Kirchhoff/Cauchy factor J; with
/// the lateral stresses at -P this is q = M P_c/(1 - M/3), M = 3A/sqrt2, growing with P.
/// Without granular flow the failed point carries eq. 9's hydrostatic stress: q = 0.
#[test]
fn triaxial_residual_strength_grows_with_confinement_only_with_granular_flow() {
    let o = DriverOptions {
        max_strain: 0.12,
        strain_increment: 1e-5,
        ..Default::default()
    };
    let mut residual = Vec::new();
    for p_c in [200e6, 400e6] {
        let path = Path::Triaxial { confinement: p_c };
        let off = run_point(&basalt(&[]), &path, &o).unwrap();
        assert!(off.failed, "{p_c}: basalt fails within 12 % strain");
        assert!(
            off.final_deviatoric_stress_pa() <= 1e-9 * off.final_pressure_pa(),
            "{p_c}: eq. 9 carries no deviator, got {}",
            off.final_deviatoric_stress_pa()
        );
        let m = basalt(&[("granular_flow", 1.0)]);
        let on = run_point(&m, &path, &o).unwrap();
        assert!(on.failed && on.peaked, "{p_c}: failed after a peak");
        let s = on.final_stress;
        // the lateral controls still hold after failure
        for k in [1, 2] {
            assert!((s[k] + p_c).abs() <= 1e-4 * p_c, "{p_c}: lateral {}", s[k]);
        }
        let a = m.params().granular_slope();
        let big_m = 3.0 * a / 2f64.sqrt();
        let (q, p) = (on.final_deviatoric_stress_pa(), on.final_pressure_pa());
        assert!(
            (q / p - big_m).abs() <= 1e-6 * big_m,
            "{p_c}: q/P = {} vs {big_m}",
            q / p
        );
        let want = big_m * p_c / (1.0 - big_m / 3.0);
        assert!((q - want).abs() <= 1e-3 * want, "{p_c}: q = {q} vs {want}");
        residual.push(q);
    }
    assert!(residual[1] > 1.9 * residual[0], "{residual:?}");
}

#[test]
fn triaxial_confinement_is_validated() {
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        let e = run_point(
            &basalt(&[]),
            &Path::Triaxial { confinement: bad },
            &opts(0.001),
        )
        .unwrap_err();
        assert!(
            matches!(&e, DriverError::Options(s) if s.starts_with("confinement must be finite and >= 0")),
            "{e}"
        );
    }
    // P = 0: no ramp, the lateral stresses held at 0 as in uniaxial stress
    let r = run_point(
        &basalt(&[]),
        &Path::Triaxial { confinement: 0.0 },
        &opts(0.001),
    )
    .unwrap();
    assert!(r.final_stress[1].abs() <= 1e-7 * r.final_stress[0].abs().max(1e6));
    assert!(
        (r.final_pressure_pa() + (r.final_stress[0] / 3.0)).abs() <= 1e-6 * r.final_pressure_pa()
    );
}

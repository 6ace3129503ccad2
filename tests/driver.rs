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

//! Issue 16: a finite-element code's Newton iteration on `umat_`'s DDSDDE converges
//! through the peak with the algorithmic tangent (`tangent = 1`). Basalt in uniaxial stress
//! at 1/s in axial increments of 2e-5, driven through `umat_`'s small-strain path (STRAN,
//! DSTRAN; no DFGRD), the five other stress components to 1e-6 of |sigma_11| by Newton on
//! DDSDDE, every iteration from the start-of-increment STATEV (the driver of
//! `examples/umat_newton`).

#[path = "../examples/umat_newton/driver.rs"]
mod driver;

use driver::{run, NewtonOptions};
use tonge_ramesh::{Material, Params};

fn basalt() -> (Vec<f64>, usize, Params) {
    let p = Params::preset("basalt").unwrap();
    let m = Material::new(p.clone()).unwrap();
    (p.to_props().to_vec(), m.state_len() + 1, p)
}

#[test]
fn newton_on_the_algorithmic_tangent_converges_through_the_peak() {
    let (props, nstatv, p) = basalt();
    let r = run(&props, nstatv, &NewtonOptions::default());
    let incs = &r.increments;
    let peak = &incs[r.peak];
    // A peak inside the path, after which the stress falls (the run stops below 0.8 of it).
    assert!(r.peak + 1 < incs.len(), "no increment after the peak");
    assert!(incs.last().unwrap().stress < 0.8 * peak.stress);
    // Brittle compressive strength of the order of the paper's basalt (hundreds of MPa),
    // reached after the elastic range: sigma = E eps at the first increment (no damage).
    let (k0, g0) = (p.bulk_modulus(), p.shear_modulus());
    let young = 9.0 * k0 * g0 / (3.0 * k0 + g0);
    let first = &incs[0];
    assert!(
        (first.stress / (young * first.strain) - 1.0).abs() < 1e-3,
        "first increment: {:e} Pa at {:e}",
        first.stress,
        first.strain
    );
    assert!(
        peak.stress > 1e8 && peak.stress < 2e9,
        "peak {:e} Pa",
        peak.stress
    );
    assert_eq!(r.stran[0], -incs.last().unwrap().strain);
    for (k, inc) in incs.iter().enumerate() {
        assert!(inc.status >= 0.0, "increment {k}: status {}", inc.status);
        assert!(
            inc.converged && inc.iterations <= 8,
            "increment {k} (strain {:e}): {} iterations, converged {}, residual {:e}",
            inc.strain,
            inc.iterations,
            inc.converged,
            inc.residual
        );
    }
}

#[test]
fn newton_on_the_frozen_elastic_tangent_stalls_before_the_peak() {
    // The behaviour of the frozen tangent (tangent = 0): the elastic tangent of the current state
    // overestimates the lateral stiffness once damage grows, and near the peak Newton no
    // longer converges within 50 iterations.
    let (props, nstatv, _) = basalt();
    let o = NewtonOptions {
        tangent: 0.0,
        ..NewtonOptions::default()
    };
    let r = run(&props, nstatv, &o);
    assert!(
        r.increments.iter().any(|i| !i.converged),
        "every increment converged with the elastic tangent"
    );
}

#[test]
fn both_voigt_orders_give_the_same_path() {
    // Uniaxial stress has no shear: the order of the shears changes nothing, and the run
    // with voigt_order = 1 is the run with 0 (to the same iterations and bits).
    let (props, nstatv, _) = basalt();
    let o = NewtonOptions {
        max_strain: 4e-3,
        ..NewtonOptions::default()
    };
    let a = run(&props, nstatv, &o);
    let b = run(
        &props,
        nstatv,
        &NewtonOptions {
            voigt_order: 1.0,
            ..o
        },
    );
    assert_eq!(a.stress, b.stress);
    assert_eq!(a.statev, b.statev);
}

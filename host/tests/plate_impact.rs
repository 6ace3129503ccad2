//! Symmetric plate impact in uniaxial strain: a Pyrex flyer at V = 1000 m/s hits a Pyrex
//! target at rest (Mie–Grüneisen EOS, heating on, damage off, shear modulus made negligible
//! so that the normal stress is the pressure of the hydrodynamic Hugoniot). By symmetry the
//! particle velocity behind the shock is u_p = V/2. The host's artificial viscosity supplies
//! the shock entropy. Checked against the Rankine–Hugoniot jump conditions:
//! U_s = C0 + S u_p and P = rho0 U_s u_p, each within 3 %.
//!
//! Flyer and target share one velocity field (the classic Riemann problem of a velocity
//! discontinuity in one continuum); contact between fields is exercised by the collision
//! test.
//!
//! Measurements: the shock position is where the target's velocity first exceeds u_p/2
//! (scanning from the free far end), at two times; U_s is its speed. u_p and P are means over
//! the target particles between 1 mm behind the impact face and 1.5 mm behind the shock.
#![allow(clippy::needless_range_loop)]

mod common;

use brittle_core::input::Simulation;

const H: f64 = 0.25e-3;
const V: f64 = 1000.0;
const FLYER: f64 = 0.010;
const TARGET: f64 = 0.040;

fn scene() -> String {
    let plates = common::field("plates");
    let flyer_extra = format!("{plates}\nvelocity = {:?}", [V, 0.0, 0.0]);
    format!(
        r#"{bar}[viscosity]
linear = 0.2
quadratic = 2.0
[materials.glass]
preset = "pyrex"
damage = "off"
eos = "mie-gruneisen"
heating = true
shear_modulus = 1.0e6
{flyer}{target}"#,
        bar = common::uniaxial_strain_bar(-FLYER - 4.0 * H, TARGET + 4.0 * H, H),
        flyer = common::cuboid(
            "flyer",
            "glass",
            [-FLYER, 0.0, 0.0],
            [0.0, H, H],
            &flyer_extra
        ),
        target = common::cuboid("target", "glass", [0.0; 3], [TARGET, H, H], &plates),
    )
}

fn is_target(sim: &Simulation, i: usize) -> bool {
    sim.scene.bodies[sim.particles.body[i] as usize].name == "target"
}

/// Shock position: largest x of a target particle moving faster than `threshold`.
fn shock_front(sim: &Simulation, threshold: f64) -> f64 {
    let p = &sim.particles;
    (0..p.len())
        .filter(|&i| is_target(sim, i) && p.v[i][0] > threshold)
        .map(|i| p.x[i][0])
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Mean particle velocity and mean pressure of the target between `a` and `b` (current x).
fn plateau(sim: &Simulation, a: f64, b: f64) -> (f64, f64) {
    let p = &sim.particles;
    let (mut n, mut u, mut pr) = (0.0, 0.0, 0.0);
    for i in 0..p.len() {
        let x = p.x[i][0];
        if is_target(sim, i) && x > a && x < b {
            let s = p.stress[i];
            n += 1.0;
            u += p.v[i][0];
            pr += -(s[0] + s[1] + s[2]) / 3.0;
        }
    }
    assert!(
        n > 20.0,
        "plateau region [{a}, {b}] holds too few particles"
    );
    (u / n, pr / n)
}

#[test]
fn rankine_hugoniot_jump_within_three_percent() {
    let mut sim = common::sim(&scene());
    let params = sim.materials[0].params().clone();
    let (rho0, c0, s) = (
        params.density(),
        params.bulk_sound_speed(),
        params.hugoniot_slope(),
    );
    let up_expected = V / 2.0;
    let (t1, t2) = (1.0e-6, 2.5e-6);
    common::advance(&mut sim, t1);
    let (ta, x1) = (sim.time, shock_front(&sim, up_expected / 2.0));
    common::advance(&mut sim, t2);
    let (tb, x2) = (sim.time, shock_front(&sim, up_expected / 2.0));
    let us = (x2 - x1) / (tb - ta);
    let (up, pressure) = plateau(&sim, 1.0e-3, x2 - 1.5e-3);
    let us_hugoniot = c0 + s * up;
    let p_jump = rho0 * us * up;
    eprintln!(
        "plate impact: u_p = {up:.2} m/s (V/2 = {up_expected}), U_s = {us:.1} m/s (C0 + S u_p = {us_hugoniot:.1}), P = {:.4e} Pa (rho0 Us up = {p_jump:.4e}, Hugoniot rho0 (C0 + S up) up = {:.4e})",
        pressure,
        rho0 * us_hugoniot * up
    );
    assert!(
        (up - up_expected).abs() / up_expected < 0.03,
        "u_p = {up} vs V/2 = {up_expected}"
    );
    assert!(
        (us - us_hugoniot).abs() / us_hugoniot < 0.03,
        "U_s = {us} vs C0 + S u_p = {us_hugoniot}"
    );
    assert!(
        (pressure - p_jump).abs() / p_jump < 0.03,
        "P = {pressure} vs rho0 U_s u_p = {p_jump}"
    );
    let p_h = rho0 * us_hugoniot * up;
    assert!(
        (pressure - p_h).abs() / p_h < 0.03,
        "P = {pressure} vs Hugoniot {p_h}"
    );
}

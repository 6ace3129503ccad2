//! An elastic pulse crossing a bonded Pyrex/basalt interface (uniaxial strain, linear EOS,
//! damage off, no heating, no viscosity; both halves share one velocity field). With
//! Z = rho0 c_L, c_L = sqrt((K0 + 4/3 G0)/rho0), the transmitted and reflected stress
//! amplitudes are T = 2 Z2/(Z1 + Z2) and R = (Z2 − Z1)/(Z1 + Z2) times the incident one, and
//! the momentum of the pulse splits the same way (p_T/p_I = T, p_R/p_I = −R: the transmitted
//! and reflected pulses last as long as the incident one, p = Z v τ). Each ratio within 5 %.
//!
//! The incident pulse is a right-going simple wave in the Pyrex: axial strain
//! ε(x) = −ε0 (1 + cos(π(x − x0)/w))/2 for |x − x0| < w, velocity v = −c1 ε, set through F
//! and v and made consistent by a dt = 0 update.
#![allow(clippy::needless_range_loop)]

mod common;

use std::f64::consts::PI;

use brittle_core::input::Simulation;

const H: f64 = 0.5e-3;
const SPLIT: f64 = 0.060;
const END: f64 = 0.120;
const X0: f64 = 0.030;
const W: f64 = 0.008;
const EPS0: f64 = 1.0e-4;

fn scene() -> String {
    let bar = common::field("bar");
    format!(
        "{grid}{no_viscosity}{glass}{rock}{glass_half}{rock_half}",
        grid = common::uniaxial_strain_bar(-3.0 * H, END + 3.0 * H, H),
        no_viscosity = common::NO_VISCOSITY,
        glass = common::elastic("glass", "pyrex"),
        rock = common::elastic("rock", "basalt"),
        glass_half = common::cuboid("glass", "glass", [0.0; 3], [SPLIT, H, H], &bar),
        rock_half = common::cuboid("rock", "rock", [SPLIT, 0.0, 0.0], [END, H, H], &bar),
    )
}

fn impedance(sim: &Simulation, m: usize) -> (f64, f64) {
    let p = sim.materials[m].params();
    let c = common::c_l(p.density(), p.bulk_sound_speed(), p.shear_modulus());
    (p.density() * c, c)
}

/// Most compressive axial stress among particles whose reference position is in [a, b).
fn peak_compression(sim: &Simulation, x_ref: &[f64], a: f64, b: f64) -> f64 {
    (0..sim.particles.len())
        .filter(|&i| x_ref[i] >= a && x_ref[i] < b)
        .map(|i| sim.particles.stress[i][0])
        .fold(0.0, f64::min)
}

#[test]
fn transmission_and_reflection_follow_impedance_ratios() {
    let mut sim = common::sim(&scene());
    let (z1, c1) = impedance(&sim, 0);
    let (z2, c2) = impedance(&sim, 1);
    let x_ref: Vec<f64> = sim.particles.x.iter().map(|x| x[0]).collect();
    for i in 0..sim.particles.len() {
        let x = x_ref[i];
        if (x - X0).abs() < W {
            let eps = -EPS0 * 0.5 * (1.0 + (PI * (x - X0) / W).cos());
            sim.particles.f[i][0] = 1.0 + eps;
            sim.particles.v[i] = [-c1 * eps, 0.0, 0.0];
        }
    }
    sim.refresh().unwrap();
    let p_incident = common::momentum(&sim, |_| true)[0];
    let s_incident = peak_compression(&sim, &x_ref, 0.0, SPLIT);
    // The pulse has wholly crossed the interface once its tail has: (SPLIT − (X0 − W))/c1.
    // Stop a little later, before the reflected pulse meets the free end at x = 0 and before
    // the transmitted one reaches x = END.
    let t_end = (SPLIT - (X0 - W)) / c1 + 2.0e-6;
    assert!(
        t_end < (SPLIT - W - 1e-3) / c1 + (SPLIT - 0.0) / c1,
        "reflected pulse still in the glass"
    );
    assert!(
        (SPLIT - (X0 + W)) / c1 + (END - SPLIT) / c2 > t_end,
        "transmitted pulse still in the rock"
    );
    common::advance(&mut sim, t_end);
    let p_t = common::momentum(&sim, |i| x_ref[i] >= SPLIT)[0];
    let p_r = common::momentum(&sim, |i| x_ref[i] < SPLIT)[0];
    let s_t = peak_compression(&sim, &x_ref, SPLIT, END);
    let s_r = peak_compression(&sim, &x_ref, 0.0, SPLIT - 1e-3);
    let t = 2.0 * z2 / (z1 + z2);
    let r = (z2 - z1) / (z1 + z2);
    eprintln!(
        "interface: Z1 = {z1:.4e}, Z2 = {z2:.4e}; T = {t:.5}, R = {r:.5}; momentum p_T/p_I = {:.5}, p_R/p_I = {:.5}; stress s_T/s_I = {:.5}, s_R/s_I = {:.5}",
        p_t / p_incident,
        p_r / p_incident,
        s_t / s_incident,
        s_r / s_incident
    );
    let close = |got: f64, want: f64, what: &str| {
        assert!(
            (got - want).abs() < 0.05 * want.abs(),
            "{what}: {got:.5} vs {want:.5} (5 %)"
        );
    };
    close(p_t / p_incident, t, "transmitted momentum ratio");
    close(-p_r / p_incident, r, "reflected momentum ratio");
    close(s_t / s_incident, t, "transmitted stress ratio");
    close(s_r / s_incident, r, "reflected stress ratio");
}

//! Helpers shared by the host's verification tests.
#![allow(dead_code)]

use std::path::Path;

use brittle::scene::{load, Scene};
use brittle::sim::Simulation;

/// Builds a simulation from TOML text.
pub fn sim(toml: &str) -> Simulation {
    let scene: Scene = load(toml, "test scene", Path::new("."), &[]).expect("valid scene");
    Simulation::new(scene).expect("simulation builds")
}

/// Steps until the simulated time reaches `t` (or the scene ends).
pub fn advance(sim: &mut Simulation, t: f64) {
    while sim.time < t && !sim.done() {
        sim.step().expect("step");
    }
}

/// Longitudinal wave speed c_L = sqrt((K0 + 4/3 G0)/rho0) of a material.
pub fn c_l(rho0: f64, c0: f64, g0: f64) -> f64 {
    ((rho0 * c0 * c0 + 4.0 / 3.0 * g0) / rho0).sqrt()
}

/// Sum of m v over the particles selected by `pick(index)`.
pub fn momentum(sim: &Simulation, pick: impl Fn(usize) -> bool) -> [f64; 3] {
    let p = &sim.particles;
    let mut out = [0.0; 3];
    for i in 0..p.len() {
        if p.status[i] == brittle::particles::Status::Active && pick(i) {
            for (o, v) in out.iter_mut().zip(p.v[i]) {
                *o += p.mass[i] * v;
            }
        }
    }
    out
}

//! Helpers shared by the host's verification tests.
#![allow(dead_code)]

use std::path::Path;

use brittle_core::input::scene::{load, Scene};
use brittle_core::input::Simulation;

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
        if p.status[i] == brittle_core::solver::particles::Status::Active && pick(i) {
            for (o, v) in out.iter_mut().zip(p.v[i]) {
                *o += p.mass[i] * v;
            }
        }
    }
    out
}

/// The grid, boundary and time tables of a one-cell-thick bar in uniaxial strain along x:
/// cells of size `h` from `xmin` to `xmax`, symmetric (roller) faces on y and z, CFL 0.3,
/// and an end time far beyond what the tests advance to.
pub fn uniaxial_strain_bar(xmin: f64, xmax: f64, h: f64) -> String {
    format!(
        r#"
[grid]
min = [{xmin}, 0.0, 0.0]
max = [{xmax}, {h}, {h}]
cell_size = {h}
ppc = 8
[boundary]
y_min = "symmetric"
y_max = "symmetric"
z_min = "symmetric"
z_max = "symmetric"
[time]
end = 1.0
cfl = 0.3
"#
    )
}

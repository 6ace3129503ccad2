//! Regression: with one particle per cell every particle sits exactly half-way between two
//! nodes, and the chunk's node range (computed with x/h) and the particle's stencil (computed
//! with x·(1/h)) rounded to different nodes: P2G indexed below its buffer and panicked.

use brittle_core::input::scene::load_default;
use brittle_core::input::Simulation;

#[test]
fn regression_p2g_range_with_one_particle_per_cell() {
    let sets: Vec<String> = ["grid.cell_size=0.003", "grid.ppc=1", "output.vtu=false"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut sim = Simulation::new(load_default(&sets).unwrap()).unwrap();
    for _ in 0..20 {
        sim.step().unwrap();
    }
    assert!(sim
        .particles
        .x
        .iter()
        .all(|x| x.iter().all(|v| v.is_finite())));
}

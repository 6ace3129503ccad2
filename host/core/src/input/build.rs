//! A [`Simulation`] built from a [`Scene`]: the library materials, the seeded particles and
//! the solver's configuration; the scene rides along for the outputs and measurements.

use std::time::Instant;

use tonge_ramesh::Material;

use crate::input::scene::Scene;
use crate::solver::sim;

/// A simulation built from a scene (the scene kept as its description).
pub type Simulation = sim::Simulation<Scene>;

impl sim::Simulation<Scene> {
    /// Builds materials, grid and particles and performs the initial (dt = 0) update.
    pub fn new(scene: Scene) -> Result<Simulation, sim::SimError> {
        let t0 = Instant::now();
        let mut materials = Vec::new();
        for m in &scene.materials {
            materials.push(
                Material::new(m.spec.params.clone())
                    .map_err(|e| format!("materials.{}.{}: {}", m.name, e.field, e.message))?,
            );
        }
        let (particles, mut warnings) = crate::input::seed::seed(&scene, &materials)?;
        warnings.splice(0..0, scene.warnings.iter().cloned());
        let config = scene.solver_config();
        let mut sim = sim::Simulation::from_parts(config, materials, particles, warnings, scene)?;
        sim.timings.setup = t0.elapsed().as_secs_f64();
        Ok(sim)
    }
}

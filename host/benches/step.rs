//! Host step cost per particle (criterion): the default impact scene (60 mm cube, MUSL, pair
//! contact) refined to 1.5 mm cells (about 256,000 particles), advanced to 1.5 µs (the
//! projectile has been in contact for about 1 µs: shock, damage and failure under way). Every timed iteration runs the same
//! `STEPS` steps from a copy of that snapshot (the copy is not timed), so that the 1- and
//! 2-thread runs do the same work; elastic (damage off in both materials), the full model
//! with the library's default damage integration (equilibrium-limited, tol_D = 1e-3), and
//! the full model with the settings of MODEL_SPEC §22.7 (explicit Euler, tol_D = 1e-4).
//! Throughput is in particle steps, so criterion prints particle-steps per second.
//!
//! `cargo bench -p brittle --bench step`

use brittle_core::input::scene::load_default;
use brittle_core::input::Simulation;
use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};

/// Steps per timed iteration.
const STEPS: usize = 4;

/// The scene's materials as the benchmark runs them.
#[derive(Clone, Copy)]
enum Model {
    /// Damage off in both materials.
    Elastic,
    /// The full model with the library defaults (the scene's own settings).
    Full,
    /// The full model with MODEL_SPEC §22.7's explicit Euler at tol_D = 1e-4.
    FullSpec22,
}

fn simulation(model: Model) -> Simulation {
    let mut sets = vec![
        "grid.cell_size=0.0015".to_string(),
        "time.end=1e-3".to_string(),
    ];
    for m in ["glass", "rock"] {
        match model {
            Model::Elastic => sets.push(format!("materials.{m}.damage=off")),
            Model::Full => {}
            Model::FullSpec22 => {
                sets.push(format!("materials.{m}.damage_tolerance=1e-4"));
                sets.push(format!("materials.{m}.integrator=0"));
            }
        }
    }
    let scene = load_default(&sets).expect("default scene with overrides");
    let mut sim = Simulation::new(scene).expect("simulation");
    while sim.time < 1.5e-6 {
        sim.step().expect("step");
    }
    sim
}

fn bench_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("host_step");
    g.sample_size(10);
    for (label, model) in [
        ("elastic", Model::Elastic),
        ("full_model", Model::Full),
        ("full_model_spec22", Model::FullSpec22),
    ] {
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("thread pool");
            let snapshot = pool.install(|| simulation(model));
            let mut probe = snapshot.clone();
            let before = probe.particle_steps;
            for _ in 0..STEPS {
                probe.step().expect("step");
            }
            g.throughput(Throughput::Elements(probe.particle_steps - before));
            g.bench_function(format!("{label}_{threads}_threads"), |b| {
                b.iter_batched(
                    || snapshot.clone(),
                    |mut sim| {
                        pool.install(|| {
                            for _ in 0..STEPS {
                                sim.step().expect("step");
                            }
                        });
                        sim
                    },
                    BatchSize::LargeInput,
                )
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench_step);
criterion_main!(benches);

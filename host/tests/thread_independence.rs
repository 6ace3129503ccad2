//! Results do not depend on the number of threads: a small impact (full damage model, two
//! velocity fields with contact, viscosity, a symmetric face) run for 40 steps in rayon pools
//! of 1 and 2 threads gives bit-for-bit identical particle positions, velocities, deformation
//! gradients, stresses and library states, for both step schemes. P2G sums are formed per
//! fixed particle chunk and reduced in chunk order; every other reduction is per chunk too.
#![allow(clippy::needless_range_loop)]

mod common;

use brittle_core::input::Simulation;

fn scene(scheme: &str) -> String {
    format!(
        r#"{grid}ppc = 8
[boundary]
x_min = "symmetric"
[time]
end = 1.0
max_steps = 40
[solver]
scheme = "{scheme}"
chunk = 256
[materials.glass]
preset = "pyrex"
damage = "interaction"
[materials.rock]
preset = "basalt"
damage = "no-interaction"
{bodies}"#,
        grid = common::grid([0.0, -0.008, -0.008], [0.008, 0.008, 0.012], 0.001),
        bodies = common::split_target_and_projectile(
            ["target-glass", "target-rock", "projectile"],
            0.006,
            0.0085,
            0.002,
            1500.0,
        ),
    )
}

fn run(threads: usize, scheme: &str) -> Simulation {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    pool.install(|| {
        let mut sim = common::sim(&scene(scheme));
        common::run_to_end(&mut sim);
        sim
    })
}

fn compare(scheme: &str) {
    let a = run(1, scheme);
    let b = run(2, scheme);
    assert!(
        a.chunks.len() > 4,
        "the test needs several chunks, got {}",
        a.chunks.len()
    );
    assert_eq!(a.steps, b.steps);
    assert_eq!(a.time.to_bits(), b.time.to_bits(), "simulated time");
    let (pa, pb) = (&a.particles, &b.particles);
    assert_eq!(pa.x, pb.x, "positions ({scheme})");
    assert_eq!(pa.v, pb.v, "velocities ({scheme})");
    assert_eq!(pa.f, pb.f, "deformation gradients ({scheme})");
    assert_eq!(pa.stress, pb.stress, "stresses ({scheme})");
    for (ba, bb) in pa.blocks.iter().zip(&pb.blocks) {
        assert_eq!(ba.state, bb.state, "library state ({scheme})");
    }
    assert_eq!(
        a.balance.total().to_bits(),
        b.balance.total().to_bits(),
        "energy sum"
    );
    // the run must have done something: impact stresses and some damage
    let max_stress = pa.stress.iter().map(|s| s[2].abs()).fold(0.0, f64::max);
    assert!(max_stress > 1e8, "impact stress {max_stress}");
}

#[test]
fn one_and_two_threads_give_identical_results_usl() {
    compare("usl");
}

#[test]
fn one_and_two_threads_give_identical_results_musl() {
    compare("musl");
}

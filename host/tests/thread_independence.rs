//! Results do not depend on the number of threads: a small impact (full damage model, two
//! velocity fields with contact, viscosity, a symmetric face; the ball 50 µm above the target
//! so that damage grows within the run) run for 40 steps in rayon pools
//! of 1, 2 and 3 threads gives bit-for-bit identical particle positions, velocities,
//! deformation gradients, stresses and library states, every energy book and the impact
//! measurements (crater, failed zone and damage fronts at every record), for both step
//! schemes. P2G sums are formed per fixed particle chunk and reduced in chunk order; every
//! other reduction is per chunk too, so no tolerance is needed: the bits must agree.
#![allow(clippy::needless_range_loop)]

mod common;

use brittle_core::impact::ImpactTracker;
use brittle_core::input::Simulation;
use brittle_core::output::EnergySummary;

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
[impact]
projectile = "projectile"
basalt = "rock"
glass = "glass"
every = 0.02e-6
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
            0.00805,
            0.002,
            1500.0,
        ),
    )
}

fn run(threads: usize, scheme: &str) -> (Simulation, ImpactTracker) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    pool.install(|| {
        let mut sim = common::sim(&scene(scheme));
        let mut tracker = ImpactTracker::new(&sim).expect("an [impact] table");
        tracker.observe(&sim);
        while !sim.done() {
            sim.step().expect("step");
            tracker.observe(&sim);
        }
        tracker.measure(&sim);
        (sim, tracker)
    })
}

/// Every energy book of a balance (the summary's `energy_j`, the contact work and the
/// momentum), as bits.
fn books(s: &Simulation) -> Vec<(String, u64)> {
    let b = &s.balance;
    let energy_j = serde_json::to_value(EnergySummary::of(b)).expect("serialises");
    let named = |k: &str, v: f64| (k.to_string(), v);
    energy_j
        .as_object()
        .expect("an object")
        .iter()
        .map(|(k, v)| named(k, v.as_f64().expect("a number")))
        .chain([
            named("contact_work", b.contact_work),
            named("momentum_x", b.momentum[0]),
            named("momentum_y", b.momentum[1]),
            named("momentum_z", b.momentum[2]),
        ])
        .map(|(k, v)| (k, v.to_bits()))
        .collect()
}

fn compare(scheme: &str) {
    let (a, ta) = run(1, scheme);
    for threads in [2, 3] {
        let (b, tb) = run(threads, scheme);
        compare_runs(scheme, threads, &a, &ta, &b, &tb);
    }
    // the run must have done something: some damage and a front to compare
    let last = ta.records.last().expect("records");
    assert!(
        last.front_basalt > 0.0 || last.front_glass > 0.0,
        "no damage front after 40 steps: {last:?}"
    );
}

fn compare_runs(
    scheme: &str,
    threads: usize,
    a: &Simulation,
    ta: &ImpactTracker,
    b: &Simulation,
    tb: &ImpactTracker,
) {
    assert!(
        a.chunks.len() > 4,
        "the test needs several chunks, got {}",
        a.chunks.len()
    );
    assert_eq!(a.steps, b.steps, "{threads} threads");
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
        books(a),
        books(b),
        "energy books ({scheme}, {threads} threads)"
    );
    assert_eq!(ta.records.len(), tb.records.len(), "records ({scheme})");
    assert!(ta.records.len() > 5, "{} impact records", ta.records.len());
    for (ra, rb) in ta.records.iter().zip(&tb.records) {
        assert_eq!(ra.time.to_bits(), rb.time.to_bits());
        let bits = |r: &brittle_core::impact::ImpactRecord| r.lengths().map(f64::to_bits);
        assert_eq!(
            bits(ra),
            bits(rb),
            "crater, failed zone and fronts at t = {:e} s ({scheme}, {threads} threads)",
            ra.time
        );
        assert_eq!(
            (ra.damaged_basalt, ra.damaged_glass, ra.failed_target),
            (rb.damaged_basalt, rb.damaged_glass, rb.failed_target)
        );
    }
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

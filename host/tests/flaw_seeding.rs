//! Per-particle flaw realisations in the host (`flaw_sampling = 1`, `solver.seed`): each
//! particle's state is the library's realisation for its volume and the seed
//! point_seed(scene seed, particle index), independent of the thread count; and
//! `brittle point --volume V --seed S` drives one sampled point.

mod common;

use brittle_core::input::Simulation;
use common::brittle;
use tonge_ramesh::sampling::point_seed;

/// The small ball-on-block impact with flaw sampling in both materials, `steps` steps.
fn scene(seed: u64, steps: u32) -> String {
    common::ball_on_block(
        1.0,
        800.0,
        "flaw_sampling = 1",
        "flaw_sampling = 1",
        &format!("max_steps = {steps}\n[solver]\nseed = {seed}\nchunk = 16\n"),
    )
}

fn run(threads: usize, seed: u64, steps: u32) -> Simulation {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    pool.install(|| {
        let mut sim = common::sim(&scene(seed, steps));
        while !sim.done() {
            sim.step().expect("step");
        }
        sim
    })
}

/// The seeded state of every particle is `init_state_sampled(its volume, point_seed(seed,
/// its index))`; another scene seed gives other realisations.
#[test]
fn particles_carry_the_library_realisation() {
    let sim = common::sim(&scene(7, 1));
    let p = &sim.particles;
    let mut checked = 0;
    for b in &p.blocks {
        let m = &sim.materials[b.material];
        assert!(m.effects().flaw_sampling);
        let mut want = vec![0.0; b.state_len];
        for (j, s) in (b.start..b.end).zip(b.state.chunks(b.state_len)) {
            m.init_state_sampled(&mut want, p.vol0[j], point_seed(7, j as u64))
                .unwrap();
            assert_eq!(s, &want[..], "particle {j}");
            checked += 1;
        }
    }
    assert!(checked > 10);
    let other = common::sim(&scene(8, 1));
    assert_ne!(other.particles.blocks[0].state, p.blocks[0].state);
}

/// 1 and 2 threads: bit-identical library states after 6 steps of the sampled impact.
#[test]
fn sampled_states_are_thread_independent() {
    let (a, b) = (run(1, 7, 6), run(2, 7, 6));
    for (ba, bb) in a.particles.blocks.iter().zip(&b.particles.blocks) {
        assert_eq!(ba.state, bb.state);
    }
}

fn point(args: &[&str]) -> (bool, String, Option<serde_json::Value>) {
    let dir = common::TempDir::new("flaw-point");
    let json = dir.join("p.json");
    let json_arg = json.to_str().unwrap();
    let base = ["point", "--material", "basalt", "--json", json_arg];
    let o = brittle().args(base.iter().chain(args)).output().unwrap();
    let v = std::fs::read_to_string(&json)
        .ok()
        .map(|t| serde_json::from_str(&t).unwrap());
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        v,
    )
}

/// `--volume` drives a sampled point (flaw_sampling implied): the same seed gives the same
/// strength, another seed another, and the JSON names volume and seed; `--seed` without
/// `--volume`, `flaw_sampling = 1` without `--volume` and `--volume` with sampling turned
/// off are refused naming the flag.
#[test]
fn point_volume_and_seed() {
    let peak = |seed: &str| {
        let (ok, err, v) = point(&["--volume", "1e-12", "--seed", seed]);
        assert!(ok, "{err}");
        let v = v.unwrap();
        assert_eq!(v["volume_m3"].as_f64(), Some(1e-12));
        assert_eq!(v["seed"].as_u64(), Some(seed.parse().unwrap()));
        v["peak_stress_pa"].as_f64().unwrap()
    };
    let (a, b, c) = (peak("3"), peak("3"), peak("4"));
    assert_eq!(a, b);
    assert_ne!(a, c);
    for (args, needle) in [
        (&["--seed", "3"][..], "--seed needs --volume"),
        (&["--set", "flaw_sampling=1"][..], "needs --volume"),
        (
            &["--volume", "1e-9", "--set", "flaw_sampling=0"][..],
            "--volume needs flaw_sampling = 1",
        ),
        (&["--volume", "0"][..], "--volume must be finite and > 0"),
    ] {
        let (ok, err, _) = point(args);
        assert!(!ok && err.contains(needle), "{args:?}: {err}");
    }
}

/// `brittle run --explain` names the switch and lists the realisation's slots, one line per
/// per-bin run.
#[test]
fn explain_names_flaw_sampling() {
    let dir = common::TempDir::new("flaw-explain");
    let path = dir.join("scene.toml");
    std::fs::write(&path, scene(7, 1)).unwrap();
    let o = brittle()
        .args(["run", path.to_str().unwrap(), "--explain"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    common::assert_has_all(
        &text,
        [
            "flaw_sampling = 1",
            "flaw_volume [m^3]",
            "flaw_density_0 .. flaw_density_19 [1/m^3]",
            "wing_cap_0 .. wing_cap_19 [m]",
        ],
        "--explain",
    );
    assert!(!text.contains("flaw_density_1 "), "{text}");
}

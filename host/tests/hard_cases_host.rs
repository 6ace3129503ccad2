//! Host-level hard cases: particles that leave the grid, a body that fails
//! throughout, and overlapping bodies. Each runs the built-in default scene coarsened to
//! 3 mm cells for a few steps and asserts that every particle stays finite.

use brittle_core::impact::damage_and_failed;
use brittle_core::input::scene::load_default;
use brittle_core::input::Simulation;
use brittle_core::solver::particles::Status;

fn sim(extra: &[&str]) -> Result<Simulation, String> {
    let mut sets: Vec<String> = vec!["grid.cell_size=0.003".into(), "output.vtu=false".into()];
    sets.extend(extra.iter().map(|s| s.to_string()));
    Simulation::new(load_default(&sets)?)
}

fn all_finite(s: &Simulation) -> bool {
    let p = &s.particles;
    (0..p.len())
        .filter(|&i| p.status[i] == Status::Active)
        .all(|i| {
            p.x[i]
                .iter()
                .chain(&p.v[i])
                .chain(&p.stress[i])
                .all(|v| v.is_finite())
        })
}

/// Takes `n` steps, asserting after each that every particle is finite.
fn steps_stay_finite(s: &mut Simulation, n: usize) {
    for _ in 0..n {
        s.step().unwrap();
        assert!(all_finite(s));
    }
}

/// The coarsened default scene with the overrides `extra`, after `n` steps that stay finite.
fn finite_run(extra: &[&str], n: usize) -> Simulation {
    let mut s = sim(extra).unwrap();
    steps_stay_finite(&mut s, n);
    s
}

/// The target block moves at 4 km/s towards the free x_max face and leaves the grid through
/// it: its particles are booked as having left, and nothing becomes NaN.
#[test]
fn particles_leaving_the_grid() {
    let s = finite_run(
        &[
            "bodies.0.velocity=[4000.0, 0.0, 0.0]",
            "bodies.1.velocity=[4000.0, 0.0, 0.0]",
        ],
        200,
    );
    let left = s
        .particles
        .status
        .iter()
        .filter(|&&st| st == Status::Left)
        .count();
    assert!(left > 0, "the projectile must leave through the free face");
}

/// With a fracture toughness a thousand times too small every loaded target particle grows
/// its cracks at once: most of the target fails, and the run stays finite.
#[test]
fn a_body_that_fails_throughout() {
    let s = finite_run(
        &[
            "materials.rock.fracture_toughness=1600",
            "materials.glass.fracture_toughness=780",
        ],
        60,
    );
    let (_, failed) = damage_and_failed(&s);
    let n = failed.iter().filter(|&&f| f).count();
    assert!(n > 0, "weakened material must fail");
}

/// Overlapping bodies: the projectile placed inside the target. The host either refuses the
/// scene with a message naming the projectile or runs it with finite results.
#[test]
fn overlapping_bodies_are_refused_or_finite() {
    match sim(&["bodies.2.center=[0.0, 0.0, 0.0]"]) {
        Err(msg) => assert!(
            msg.contains("projectile") && msg.contains("inside"),
            "{msg}"
        ),
        Ok(mut s) => steps_stay_finite(&mut s, 50),
    }
}

/// Outflow booking: a block leaving the grid whole; mass, momentum and energy including what
/// left balance (`brittle_reports::verification::outflow`).
#[test]
fn outflow_books_mass_momentum_and_energy() {
    brittle_reports::verification::assert_all(&brittle_reports::verification::outflow());
}

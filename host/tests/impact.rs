//! The paper's 2.2 km/s impact (`scenes/impact-2.2kms.toml`, Tonge & Ramesh §3–4) on a coarse
//! grid: 5 mm cells, 8 particles per cell (about 32,000 particles), the full 77 µs. Only what
//! must hold at any resolution is asserted:
//! - no NaN or infinity in any particle array, library state or measurement;
//! - damage appears first near the impact site: when the first target particle reaches
//!   D ≥ D_c, every damaged particle lies within R_p + 2h of the impact point (R_p the
//!   projectile radius: the contact patch; 2h: the GIMP stencil of the contact nodes and of
//!   the particles next to them);
//! - the damage fronts never run ahead of the P-wave: front(t) ≤ c_L (t − t0) + R_p + h, with
//!   c_L the faster undamaged longitudinal speed of the two materials (a wave through the glass
//!   reaches basalt near the interface first), t0 the first contact (the earlier of the
//!   geometric contact and the first step in which a target particle moves), R_p for the
//!   contact patch the waves leave from and one cell h of slack for the stencil;
//! - the fronts never recede (damage is irreversible, paper eq. (10): Ḋ ≥ 0, and the fronts are
//!   measured on initial positions);
//! - the energy balance, with every sink booked, ends within ±3 % (the target for the paper's
//!   scenes at every resolution) and stays within ±6 % over the run: at 5 mm cells the
//!   projectile is about three particles across, so during the first 2 µs the pair contact
//!   holds most of E0 as potential in a handful of particle pairs, and the contact's
//!   first-order loss (host/README.md, measured: −2.7 % at the default ω_max Δt = 0.08) and
//!   the lag of the springs swing the balance while they are loaded (measured: between −4.2 %
//!   and +1.6 %);
//! - the artificial viscosity dissipates: at every step its net cumulative work (the
//!   dissipating part plus the lagged part, which gives energy back where a point starts to
//!   expand) is ≥ 0 (to round-off, 1e-12 E0) and the dissipating part never decreases;
//! - momentum is conserved to 1e-12 of the initial momentum (the transfers and the pair
//!   forces conserve it exactly; some 10^3 steps of round-off, 1e-16 each, stay below 1e-12;
//!   was 1e-8).

use std::path::PathBuf;

use brittle_core::impact::ImpactTracker;
use brittle_core::input::scene::load_file;
use brittle_core::input::Simulation;

const CELL: f64 = 0.005;

/// Bounds on |energy_error| over the run and at its end (see the module docs).
const ENERGY_TOLERANCE: f64 = 0.06;
const FINAL_ENERGY_TOLERANCE: f64 = 0.03;

fn scene_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes/impact-2.2kms.toml")
}

fn all_finite(sim: &Simulation) -> Result<(), String> {
    let p = &sim.particles;
    for i in 0..p.len() {
        let ok = p.x[i].iter().all(|v| v.is_finite())
            && p.v[i].iter().all(|v| v.is_finite())
            && p.f[i].iter().all(|v| v.is_finite())
            && p.stress[i].iter().all(|v| v.is_finite())
            && p.q[i].is_finite();
        if !ok {
            return Err(format!(
                "particle {i} has a non-finite value at t = {:e} s",
                sim.time
            ));
        }
    }
    for b in &p.blocks {
        if let Some(k) = b.state.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "state value {k} of material block {} is not finite at t = {:e} s",
                b.material, sim.time
            ));
        }
    }
    Ok(())
}

#[test]
fn coarse_2_2_kms_impact_holds_the_invariants() {
    let sets = vec![
        format!("grid.cell_size={CELL}"),
        "grid.ppc=8".to_string(),
        "output.vtu=false".to_string(),
    ];
    let scene = load_file(&scene_path(), &sets).expect("scene loads");
    let mut sim = Simulation::new(scene).expect("simulation builds");
    let mut tracker = ImpactTracker::new(&sim).expect("the scene has an [impact] table");
    tracker.observe(&sim);
    let mut max_energy_error = f64::NEG_INFINITY;
    let mut min_energy_error = f64::INFINITY;
    let mut max_momentum_error = 0.0f64;
    let mut viscous_before = 0.0;
    while !sim.done() {
        sim.step().expect("step");
        tracker.observe(&sim);
        let b = &sim.balance;
        let f = &b.flows;
        // round-off: before contact q and tr d are ~1e-30 J and their lagged part may be
        // the larger there, so "never negative" is asserted to 1e-12 of E0
        assert!(
            f.viscous + f.viscous_lag >= -1e-12 * b.initial_total.abs()
                && f.viscous >= viscous_before,
            "viscous work at step {}: dissipated {:e} J (before {viscous_before:e} J), lag {:e} J",
            sim.steps,
            f.viscous,
            f.viscous_lag
        );
        viscous_before = f.viscous;
        assert!(
            b.total().is_finite(),
            "energy not finite at step {}",
            sim.steps
        );
        max_energy_error = max_energy_error.max(b.energy_error());
        min_energy_error = min_energy_error.min(b.energy_error());
        max_momentum_error = max_momentum_error.max(b.momentum_error());
        if sim.steps.is_multiple_of(50) {
            all_finite(&sim).unwrap();
        }
    }
    tracker.measure(&sim);
    all_finite(&sim).unwrap();

    let g = &tracker.spec.geometry;
    let h = sim.scene.solver.cell_size;
    let r_p = g.projectile_radius;
    let recs = &tracker.records;
    assert!(recs.len() > 10, "{} measurements", recs.len());
    for r in recs {
        let v = r.lengths();
        assert!(
            v.iter().all(|x| x.is_finite()),
            "non-finite measurement {r:?}"
        );
    }

    // both materials are damaged by the end (the paper's 2.2 km/s result)
    let last = recs.last().unwrap();
    assert!(
        last.front_basalt > 0.0 && last.front_glass > 0.0,
        "{last:?}"
    );

    // damage appears first near the impact site
    let first = recs
        .iter()
        .find(|r| r.damaged_basalt + r.damaged_glass > 0)
        .expect("damage appears");
    let reach = first.front_basalt.max(first.front_glass);
    assert!(
        reach <= r_p + 2.0 * h,
        "first damage at t = {:e} s reaches {reach:e} m > R_p + 2h = {:e} m",
        first.time,
        r_p + 2.0 * h
    );

    // never ahead of the P-wave, never receding
    let c_l = tracker.waves.iter().map(|w| w.p).fold(0.0, f64::max);
    let t0 = tracker.t_contact.unwrap_or(g.t_impact).min(g.t_impact);
    for w in recs.windows(2) {
        for (a, b, m) in [
            (w[0].front_basalt, w[1].front_basalt, "basalt"),
            (w[0].front_glass, w[1].front_glass, "glass"),
        ] {
            assert!(
                b >= a,
                "{m} front recedes from {a:e} to {b:e} m at t = {:e} s",
                w[1].time
            );
        }
    }
    for r in recs {
        let bound = c_l * (r.time - t0).max(0.0) + r_p + h;
        for (f, m) in [(r.front_basalt, "basalt"), (r.front_glass, "glass")] {
            assert!(
                f <= bound,
                "{m} damage front {f:e} m at t = {:e} s is ahead of the P-wave bound {bound:e} m",
                r.time
            );
        }
    }

    eprintln!(
        "coarse 2.2 km/s impact: energy error between {min_energy_error:.4} and {max_energy_error:.4}, final {:.4}, momentum error {max_momentum_error:.2e}, guard firings {}",
        sim.balance.energy_error(),
        sim.guard_firings
    );
    assert!(
        max_energy_error <= ENERGY_TOLERANCE && min_energy_error >= -ENERGY_TOLERANCE,
        "energy error between {min_energy_error:e} and {max_energy_error:e}"
    );
    let final_error = sim.balance.energy_error();
    assert!(
        final_error.abs() <= FINAL_ENERGY_TOLERANCE,
        "final energy error {final_error:e}"
    );
    assert!(
        max_momentum_error <= 1e-12,
        "momentum error {max_momentum_error:e}"
    );
}

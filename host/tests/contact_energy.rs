//! Pair contact between elastic bodies: an elastic Pyrex sphere (radius 3.25 mm, the paper's
//! projectile) at 100 m/s on a Pyrex block (half model about the symmetric plane x = 0; damage
//! off, linear EOS, no heating, no viscosity: nothing in it may dissipate), MUSL, 1 mm cells,
//! 8 particles per cell, over impact and rebound (20 µs; the Hertz contact time
//! t_c ≈ 2.87 (m*²/(R* E*² v))^{1/5} is about 9 µs here, and contact starts at 3.5 µs).
//!
//! - Frictionless: the total energy with every sink booked stays within 2 % of E0 at the end
//!   (the single-field MUSL run of the same bodies stays within about 1 %); the contact's own
//!   books (friction, guard and its numerical loss, the work of its forces minus the
//!   potential) stay within 2 % of E0 (there is no friction, and the deep-penetration guard
//!   never fires at 100 m/s: the overlap stays near v/(2 β c_L) ≈ 1 % of the particle size);
//!   what the bodies hold at the end, kinetic plus elastic energy, is within 2 % of E0 (the
//!   physical statement: nothing in this scene may dissipate); the sphere rebounds, and
//!   linear momentum along the free axes y and z is conserved to 1e-10 (the pair forces are
//!   equal and opposite, P2G keeps their sum).
//! - With Coulomb friction μ = 0.3 in an oblique impact: friction work is booked (> 0) and the
//!   balance still closes to 2 %; the tangential momentum the sphere loses is at most μ times
//!   the normal momentum it gains (the Coulomb bound of every pair impulse), and momentum is
//!   conserved to 1e-10.

mod common;

use brittle_core::input::Simulation;

fn scene(velocity: [f64; 3], friction: f64) -> String {
    format!(
        r#"{grid}ppc = 8
[boundary]
x_min = "symmetric"
[time]
end = 20e-6
{no_viscosity}[solver]
scheme = "musl"
[contact]
kind = "friction"
friction = {friction}
{glass}{block}{sphere}"#,
        grid = common::grid([0.0, -0.013, -0.013], [0.013, 0.013, 0.008], 0.001),
        no_viscosity = common::NO_VISCOSITY,
        glass = common::elastic("glass", "pyrex"),
        block = common::cuboid("block", "glass", [0.0, -0.01, -0.01], [0.01, 0.01, 0.0], ""),
        sphere = common::sphere("sphere", "glass", [0.0, 0.0, 0.0035], 0.00325, velocity),
    )
}

struct Outcome {
    sim: Simulation,
    worst_momentum: f64,
    p0_sphere: [f64; 3],
}

impl Outcome {
    /// The energy balance closes to 2 % of E0 and the momentum to 1e-10 throughout.
    fn assert_balanced(&self) {
        let err = self.sim.balance.energy_error();
        assert!(err.abs() <= 0.02, "energy error {err}");
        assert!(
            self.worst_momentum <= 1e-10,
            "momentum error {}",
            self.worst_momentum
        );
    }
}

fn run(velocity: [f64; 3], friction: f64) -> Outcome {
    let mut sim = common::sim(&scene(velocity, friction));
    let total0 = common::momentum(&sim, |_| true);
    let scale = (total0[1].powi(2) + total0[2].powi(2)).sqrt();
    let p0_sphere = common::momentum(&sim, |i| sim.particles.body[i] == 1);
    let mut worst: f64 = 0.0;
    while !sim.done() {
        sim.step().expect("step");
        let p = common::momentum(&sim, |_| true);
        // x is normal to the symmetric face: its reaction is external
        let err = ((p[1] - total0[1]).powi(2) + (p[2] - total0[2]).powi(2)).sqrt() / scale;
        worst = worst.max(err);
    }
    Outcome {
        sim,
        worst_momentum: worst,
        p0_sphere,
    }
}

#[test]
fn frictionless_elastic_sphere_rebounds_keeping_its_energy() {
    let o = run([0.0, 0.0, -100.0], 0.0);
    let sim = &o.sim;
    let b = &sim.balance;
    let e0 = b.initial_total;
    let err = b.energy_error();
    let lost = b.contact_dissipated() / e0;
    let held = (b.kinetic + b.internal) / e0;
    let vz = common::momentum(sim, |i| sim.particles.body[i] == 1)[2];
    eprintln!(
        "elastic sphere: energy error {err:.4}, contact loss {lost:.2e} E0, bodies hold {held:.4} E0, guard firings {}, max overlap {:.3}, momentum error {:.2e}, sphere p_z {vz:.3e}",
        sim.guard_firings, sim.max_contact_overlap, o.worst_momentum
    );
    assert!(vz > 0.0, "the sphere did not rebound: p_z = {vz}");
    assert_eq!(sim.contact_sums.pairs, 0, "still in contact at the end");
    assert!(lost.abs() <= 0.02, "contact loss {lost} E0");
    assert!(
        (held - 1.0).abs() <= 0.02,
        "the bodies hold {held} E0 at the end"
    );
    assert_eq!(sim.guard_firings, 0, "the guard fired at 100 m/s");
    o.assert_balanced();
}

#[test]
fn coulomb_friction_is_booked_and_bounded_by_mu() {
    let mu = 0.3;
    let o = run([0.0, 40.0, -100.0], mu);
    let sim = &o.sim;
    let b = &sim.balance;
    let err = b.energy_error();
    let p1 = common::momentum(sim, |i| sim.particles.body[i] == 1);
    let dp_t = o.p0_sphere[1] - p1[1];
    let dp_n = p1[2] - o.p0_sphere[2];
    eprintln!(
        "oblique sphere: energy error {err:.4}, friction {:.3e} E0, dp_t/dp_n = {:.3} (mu = {mu}), momentum error {:.2e}",
        b.friction / b.initial_total,
        dp_t / dp_n,
        o.worst_momentum
    );
    assert!(b.friction > 0.0, "no friction work booked");
    assert!(dp_n > 0.0 && dp_t > 0.0, "dp_t = {dp_t}, dp_n = {dp_n}");
    assert!(
        dp_t <= mu * dp_n * (1.0 + 1e-9),
        "dp_t/dp_n = {}",
        dp_t / dp_n
    );
    o.assert_balanced();
}

/// A pair never closes unseen: at 1000 m/s from a quarter-cell gap (the CFL step would carry
/// the sphere about 45 µm, a tenth of a particle's contact radius, into the block in one
/// step), the step in which the first pairs close already runs under the contact's limit
/// ω_max Δt ≤ `max_omega_dt`, because a pair within a cell of touching and closing in engages
/// the limit one pass before it touches. The potential then found is at most what the closing
/// speed can build in one such step, ½ k (v Δt)² per pair.
#[test]
fn the_contact_time_step_limit_engages_before_the_first_pair_closes() {
    let mut sim = common::sim(&scene([0.0, 0.0, -1000.0], 0.0));
    let limit = brittle_core::solver::contact::ContactLaw::default().max_omega_dt;
    let omega = sim.contact.as_ref().expect("two fields").omega_max;
    while sim.contact_sums.pairs == 0 {
        assert!(sim.steps < 10_000, "no contact after {} steps", sim.steps);
        sim.step().expect("step");
    }
    assert!(
        sim.last_dt * omega <= limit * (1.0 + 1e-9),
        "first contact in a step with omega dt = {:.3} > {limit}",
        sim.last_dt * omega
    );
    // k = (r_p + r_q) M with r = 0.25 mm (1 mm cells, 8 per cell), M = rho c_L^2 of Pyrex
    let m = &sim.materials[0];
    let k = 0.5e-3 * m.params().density() * m.reference_wave_speed().powi(2);
    let reach = 1000.0 * sim.last_dt;
    let bound = sim.contact_sums.pairs as f64 * 0.5 * k * reach * reach;
    assert!(
        sim.contact_sums.potential <= bound,
        "potential {:.3e} J at first contact > {bound:.3e} J",
        sim.contact_sums.potential
    );
}

/// A block sliding onto a plate with Coulomb friction: the tangential impulse is μ times the
/// normal one and the booked friction work is μ J_n times the slip speed, within the bounds
/// `brittle_reports::verification::friction_slide` derives.
#[test]
fn sliding_block_friction_work_matches_coulomb() {
    brittle_reports::verification::assert_all(&brittle_reports::verification::friction_slide());
}

//! The body force (`loads.gravity`): a free body under uniform gravity moves rigidly, and the
//! balance books the force's work and impulse.

mod common;

use common::{cuboid, elastic, grid, momentum, sim, NO_VISCOSITY};

/// A free elastic basalt block (4 mm, 1 mm cells, free faces) thrown sideways at
/// v0 = (0, 5, 0) m/s under g = (3e5, 0, −1e6) m/s² for 10 µs (large g, so that it moves
/// measurably in a few hundred steps).
///
/// Exact: a uniform acceleration of every particle is rigid motion (the GIMP weights sum to
/// one on every node a particle touches, so each node accelerates by g and no strain arises):
/// v(t) = v0 + g t, no stress, and the work of gravity is the kinetic-energy change. Each step
/// books g's impulse Σ m g dt and work Σ m g·(v + v*)/2 dt on the grid, so momentum and energy
/// close to round-off. The centre of mass moves by v0 t + ½ g t² up to the symplectic-Euler
/// offset of the positions (they take the end-of-step velocity), ½ |g| dt t at most.
#[test]
fn a_free_body_falls_rigidly_and_the_books_close() {
    let g = [3e5, 0.0, -1e6];
    let v0 = [0.0, 5.0, 0.0];
    let text = format!(
        "{grid}[time]\nend = 10e-6\n[output]\nvtu = false\n{NO_VISCOSITY}[loads]\ngravity = {g:?}\n{rock}{body}",
        grid = grid([0.0; 3], [0.008; 3], 0.001),
        rock = elastic("rock", "basalt"),
        body = cuboid("block", "rock", [0.002; 3], [0.006; 3], &format!("velocity = {v0:?}")),
    );
    let mut s = sim(&text);
    let mass: f64 = s.particles.mass.iter().sum();
    let com = |s: &brittle_core::input::Simulation| -> [f64; 3] {
        let p = &s.particles;
        let mut c = [0.0; 3];
        for i in 0..p.len() {
            for (d, cd) in c.iter_mut().enumerate() {
                *cd += p.mass[i] * p.x[i][d] / mass;
            }
        }
        c
    };
    let x0 = com(&s);
    let mut max_dt: f64 = 0.0;
    while !s.done() {
        s.step().expect("step");
        max_dt = max_dt.max(s.last_dt);
    }
    let t = s.time;
    let p = momentum(&s, |_| true);
    let x = com(&s);
    for d in 0..3 {
        let v_exact = v0[d] + g[d] * t;
        let v = p[d] / mass;
        assert!(
            (v - v_exact).abs() <= 1e-9 * (1.0 + v_exact.abs()),
            "axis {d}: v = {v}, exact v0 + g t = {v_exact}"
        );
        let dx_exact = v0[d] * t + 0.5 * g[d] * t * t;
        let offset = 0.5 * g[d].abs() * max_dt * t;
        assert!(
            ((x[d] - x0[d]) - dx_exact).abs() <= offset + 1e-15,
            "axis {d}: displacement {} against {dx_exact} (allowed offset {offset})",
            x[d] - x0[d]
        );
    }
    let b = &s.balance;
    // rigid: nothing is stored
    assert!(
        b.internal.abs() < 1e-12 * b.kinetic,
        "internal energy {}",
        b.internal
    );
    // the work booked is the kinetic-energy change: ½ m (|v|² − |v0|²)
    let v2 = |v: [f64; 3]| v.iter().map(|x| x * x).sum::<f64>();
    let dk = 0.5 * mass * (v2([v0[0] + g[0] * t, v0[1], v0[2] + g[2] * t]) - v2(v0));
    assert!(
        (b.body_force_work / dk - 1.0).abs() < 1e-9,
        "body-force work {} J against the kinetic-energy change {dk} J",
        b.body_force_work
    );
    assert!(
        b.energy_error().abs() < 1e-12,
        "energy error {}",
        b.energy_error()
    );
    assert!(
        b.momentum_error() < 1e-12,
        "momentum error {}",
        b.momentum_error()
    );
}

/// Without `loads`, no body force acts and nothing is booked (the default is zero).
#[test]
fn no_gravity_by_default() {
    let text = format!(
        "{grid}[time]\nend = 1e-6\n[output]\nvtu = false\n{NO_VISCOSITY}{rock}{body}",
        grid = grid([0.0; 3], [0.008; 3], 0.001),
        rock = elastic("rock", "basalt"),
        body = cuboid("block", "rock", [0.002; 3], [0.006; 3], ""),
    );
    let mut s = sim(&text);
    assert_eq!(s.config.gravity, [0.0; 3]);
    while !s.done() {
        s.step().expect("step");
    }
    assert_eq!(s.balance.body_force_work, 0.0);
    assert_eq!(momentum(&s, |_| true), [0.0; 3]);
}

/// A block resting on a fixed floor in a one-cell-thick grid between symmetric faces, under
/// gravity raised over `loads.gravity_ramp`: the booked impulse is the particles' mass times
/// ∫ g dt = g T²/(2 ramp) (T within the ramp; each step takes g at its midpoint, exact for a
/// linear rise), to round-off. The faces' ghost layers hold images of the nodes inside and
/// take no part in the book (counting them doubled the impulse and work of this scene).
#[test]
fn the_ramped_body_force_impulse_is_the_mass_times_the_integral_of_g() {
    let (g, ramp, end) = ([0.0, 2e5, -4e5], 4e-6, 3e-6);
    let text = format!(
        "{grid}ppc = 8\n[boundary]\nx_min = \"symmetric\"\nx_max = \"symmetric\"\nz_min = \"fixed\"\n[time]\nend = {end:?}\n[output]\nvtu = false\n{NO_VISCOSITY}[loads]\ngravity = {g:?}\ngravity_ramp = {ramp:?}\n{rock}{body}",
        grid = grid([0.0, 0.0, 0.0], [0.001, 0.006, 0.006], 0.001),
        rock = elastic("rock", "basalt"),
        body = cuboid("block", "rock", [0.0, 0.001, 0.0], [0.001, 0.005, 0.003], ""),
    );
    let mut s = sim(&text);
    let mass: f64 = s.particles.mass.iter().sum();
    assert_eq!(s.gravity_at(0.5 * ramp), [0.0, 1e5, -2e5]);
    assert_eq!(s.gravity_at(2.0 * ramp), g);
    while !s.done() {
        s.step().expect("step");
    }
    let integral = end * end / (2.0 * ramp);
    for (d, gd) in g.iter().enumerate() {
        let exact = mass * gd * integral;
        let j = s.balance.body_force_impulse[d];
        assert!(
            (j - exact).abs() <= 1e-12 * mass * 4e5 * integral,
            "axis {d}: impulse {j} against m ∫g dt = {exact}"
        );
    }
}

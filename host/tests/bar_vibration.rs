//! A free–free bar in uniaxial strain (one cell thick, symmetric faces on y and z) started in
//! its first mode, v(x, 0) = v0 cos(πx/L), vibrates with the analytic period T = 2L/c_L,
//! c_L = sqrt((K0 + 4/3 G0)/rho0) (elastic basalt: damage off, linear EOS, no heating).
//! Tolerance: 1 % (the requirement; GIMP dispersion at 50 cells per bar is ~1e-4).
#![allow(clippy::needless_range_loop)]

mod common;

use std::f64::consts::PI;

const L: f64 = 0.1;
const H: f64 = L / 50.0;

fn scene() -> String {
    scene_with("")
}

fn scene_with(solver: &str) -> String {
    format!(
        "{solver}\n{bar}{no_viscosity}{rock}{body}",
        bar = common::uniaxial_strain_bar(-3.0 * H, L + 3.0 * H, H),
        no_viscosity = common::NO_VISCOSITY,
        rock = common::elastic("rock", "basalt"),
        body = common::cuboid("bar", "rock", [0.0; 3], [L, H, H], ""),
    )
}

fn started(text: &str) -> brittle_core::input::Simulation {
    let mut sim = common::sim(text);
    let v0 = 0.5; // m/s: strain amplitude v0/c ~ 1e-4
    for i in 0..sim.particles.len() {
        let x = sim.particles.x[i][0];
        sim.particles.v[i] = [v0 * (PI * x / L).cos(), 0.0, 0.0];
    }
    sim.refresh().unwrap();
    sim
}

/// Over one period with the whole velocity update taken from the grid (β = 1): the energy the
/// particles lost (kinetic + stored) and what the balance's velocity-filter book holds, both
/// relative to the initial total, and the balance's energy error.
fn loss_over_one_period(xpic: bool) -> (f64, f64, f64) {
    let solver = format!("[solver]\npic_fraction = 1.0\nxpic = {xpic}\n");
    let mut sim = started(&scene_with(&solver));
    let p = sim.materials[0].params().clone();
    let period = 2.0 * L / common::c_l(p.density(), p.bulk_sound_speed(), p.shear_modulus());
    let e0 = sim.balance.total();
    common::advance(&mut sim, period);
    let b = &sim.balance;
    let filter = b.flows.velocity_filter;
    (
        (e0 - (b.total() - filter)) / e0,
        filter / e0,
        b.energy_error(),
    )
}

/// PIC (β = 1) damps the resolved first mode through its grid projection; XPIC(2) removes
/// the damping of resolved modes to second order (Hammerquist & Nairn 2017): it must lose
/// less than a fifth of PIC's energy over a period, and PIC must visibly damp (> 0.1 %).
/// The velocity-filter book holds what the filter took: with it the balance closes to a
/// twentieth of PIC's loss.
#[test]
fn xpic_damps_the_resolved_mode_much_less_than_pic() {
    let (pic, pic_book, pic_error) = loss_over_one_period(false);
    let (xpic, xpic_book, xpic_error) = loss_over_one_period(true);
    eprintln!(
        "bar energy loss over one period: PIC {:.4} % (booked {:.4} %, error {:+.2e}), \
         XPIC(2) {:.4} % (booked {:.4} %, error {:+.2e})",
        100.0 * pic,
        100.0 * pic_book,
        pic_error,
        100.0 * xpic,
        100.0 * xpic_book,
        xpic_error
    );
    assert!(pic > 1e-3, "PIC loss {pic}");
    assert!(xpic.abs() < 0.2 * pic, "XPIC loss {xpic} vs PIC {pic}");
    for (error, loss) in [(pic_error, pic), (xpic_error, xpic)] {
        assert!(
            error.abs() < 0.05 * pic,
            "with the filter booked the balance closes: error {error:e}, loss {loss:e}"
        );
    }
}

#[test]
fn first_mode_period_within_one_percent() {
    let mut sim = started(&scene());
    let p = sim.materials[0].params().clone();
    let c = common::c_l(p.density(), p.bulk_sound_speed(), p.shear_modulus());
    let period = 2.0 * L / c;
    // Momentum of the left half ∝ cos(2πt/T): find its sign changes.
    let left = |sim: &brittle_core::input::Simulation| {
        common::momentum(sim, |i| sim.particles.x[i][0] < L / 2.0)[0]
    };
    let mut crossings = Vec::new();
    let (mut t_prev, mut p_prev) = (sim.time, left(&sim));
    while sim.time < 1.6 * period {
        sim.step().unwrap();
        let pl = left(&sim);
        if pl.signum() != p_prev.signum() {
            crossings.push(t_prev + (sim.time - t_prev) * p_prev / (p_prev - pl));
        }
        (t_prev, p_prev) = (sim.time, pl);
    }
    assert!(
        crossings.len() >= 3,
        "expected 3 zero crossings, got {crossings:?}"
    );
    // Crossings at T/4, 3T/4, 5T/4.
    let measured = crossings[2] - crossings[0];
    let err = (measured - period).abs() / period;
    eprintln!(
        "bar period: measured {measured:.6e} s, analytic {period:.6e} s, error {:.4} %",
        100.0 * err
    );
    assert!(
        err < 0.01,
        "period {measured:.6e} s vs analytic 2L/c_L = {period:.6e} s (error {:.3} %)",
        100.0 * err
    );
    let quarter = (crossings[0] - period / 4.0).abs() / period;
    assert!(
        quarter < 0.01,
        "first crossing at {:.6e}, expected T/4 = {:.6e}",
        crossings[0],
        period / 4.0
    );
}

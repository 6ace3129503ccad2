//! Two identical soft elastic disks (plane strain: a one-cell slab between symmetric faces;
//! c_L ≈ 280 m/s so that the contact flattening spans several cells, as in the classic disk
//! test of Sulsky et al. 1995) collide head-on through frictionless pair contact, disk A at
//! v = 20 m/s onto disk B at rest, all in-plane faces free.
//!
//! - Mass is conserved exactly (no particle leaves) and in-plane linear momentum to round-off
//!   (relative 1e-10 over the ~500 steps), with both step schemes: P2G, the grid update
//!   (Σ ∇S = 0) and the equal and opposite pair forces all conserve it.
//! - Equal masses exchange momentum: an elastic collision leaves A at rest and B at V. The pair
//!   contact stores the approach as a potential and returns it, so with MUSL the struck disk
//!   carries more than 90 % of the momentum after separation (restitution above 0.8; what is
//!   missing stays as vibration of the disks).
//! - The total energy (kinetic + stored + contact potential) stays within 1 % with MUSL. The
//!   update-stress-last run (to 150 µs) is more dissipative (its velocity gradient comes from
//!   v*, not from the re-mapped momenta): within −5 % and +1 %.
#![allow(clippy::needless_range_loop)]

mod common;

use brittle_core::input::Simulation;

const H: f64 = 0.5e-3;
const R: f64 = 5.0e-3;
const V: f64 = 20.0;
const T_END: f64 = 300e-6;

fn scene(scheme: &str) -> String {
    let centre = |x: f64| [x, 0.0, 0.0];
    format!(
        r#"{grid}ppc = 8
[boundary]
z_min = "symmetric"
z_max = "symmetric"
[time]
end = 1.0
cfl = 0.3
{no_viscosity}[solver]
scheme = "{scheme}"
[contact]
kind = "friction"
friction = 0.0
[materials.glass]
preset = "pyrex"
damage = "off"
eos = "linear"
heating = false
bulk_sound_speed = 200.0
shear_modulus = 5.0e7
{a}{b}"#,
        grid = common::grid([-0.020, -0.008, 0.0], [0.020, 0.008, H], H),
        no_viscosity = common::NO_VISCOSITY,
        a = common::sphere("A", "glass", centre(-R - 1.5 * H), R, [V, 0.0, 0.0]),
        b = common::sphere("B", "glass", centre(R + 1.5 * H), R, [0.0; 3]),
    )
}

fn cm_velocity(sim: &Simulation, body: u16) -> [f64; 3] {
    let p = &sim.particles;
    let (mut m, mut mv) = (0.0, [0.0; 3]);
    for i in 0..p.len() {
        if p.body[i] == body {
            m += p.mass[i];
            for d in 0..3 {
                mv[d] += p.mass[i] * p.v[i][d];
            }
        }
    }
    [mv[0] / m, mv[1] / m, mv[2] / m]
}

struct Outcome {
    va: f64,
    vb: f64,
    drift: f64,
    separated: bool,
}

fn collide(scheme: &str, t_end: f64) -> Outcome {
    let mut sim = common::sim(&scene(scheme));
    let n0 = sim.particles.len();
    let mass0: f64 = sim.particles.mass.iter().sum();
    let p0 = common::momentum(&sim, |_| true);
    let e0 = sim.balance.total();
    let mut worst_p: f64 = 0.0;
    let mut separated_at = None;
    while sim.time < t_end {
        sim.step().unwrap();
        let p = common::momentum(&sim, |_| true);
        let err = ((p[0] - p0[0]).powi(2) + (p[1] - p0[1]).powi(2)).sqrt() / p0[0].abs();
        worst_p = worst_p.max(err);
        let (va, vb) = (cm_velocity(&sim, 0)[0], cm_velocity(&sim, 1)[0]);
        if separated_at.is_none() && vb > va + 0.3 * V {
            separated_at = Some(sim.time);
        }
    }
    assert_eq!(sim.active, n0, "no particle may leave the grid");
    let mass: f64 = (0..sim.particles.len())
        .map(|i| sim.particles.mass[i])
        .sum();
    assert_eq!(mass, mass0, "mass");
    assert!(worst_p < 1e-10, "momentum error {worst_p:e}");
    let (va, vb) = (cm_velocity(&sim, 0)[0], cm_velocity(&sim, 1)[0]);
    let drift = (sim.balance.total() - e0) / e0;
    eprintln!(
        "collision ({scheme}): separated by t = {separated_at:?}, v_A = {va:.4} m/s, v_B = {vb:.4} m/s, momentum error {worst_p:.2e}, energy drift {:.3} %",
        100.0 * drift
    );
    Outcome {
        va,
        vb,
        drift,
        separated: separated_at.is_some(),
    }
}

#[test]
fn disks_exchange_momentum_conserving_mass_and_momentum() {
    let o = collide("musl", T_END);
    assert!(o.separated, "the disks did not separate");
    assert!(
        o.vb > o.va,
        "struck disk slower than the striker: {} vs {}",
        o.vb,
        o.va
    );
    assert!(
        o.vb / V > 0.9,
        "struck disk carries {:.3} of the momentum",
        o.vb / V
    );
    assert!((o.vb - o.va) / V > 0.8, "restitution {}", (o.vb - o.va) / V);
    assert!(o.drift.abs() < 0.01, "energy drift {}", o.drift);
}

#[test]
fn update_stress_last_conserves_mass_and_momentum() {
    // mass and momentum are asserted inside `collide`
    let o = collide("usl", 150e-6);
    assert!(
        o.drift < 0.01 && o.drift > -0.05,
        "energy drift {}",
        o.drift
    );
}

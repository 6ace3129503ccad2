//! The host's verification cases, written once: the integration tests under `host/tests`
//! assert every [`Check`] a case returns, and `brittle report verification` runs the same
//! cases and writes them as one table (`verification.md`): the case, its exact or published
//! answer, the measured value, the tolerance and why.
//!
//! Every expected value is derived from the scene's parameters and the library's material
//! parameters (c_L = sqrt((K0 + 4/3 G0)/ρ0), the Hugoniot U_s = C0 + S u_p, impedances
//! Z = ρ0 c_L, …), never copied from the program's own output.
//!
//! Run: `brittle report verification [--out docs]`.

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use brittle_core::input::scene::load;
use brittle_core::input::Simulation;
use brittle_core::measure::ZeroCrossings;
use brittle_core::solver::particles::Status;

use crate::markdown;

/// Scene pieces shared with the host's integration tests.
#[path = "../../tests/common/scene_text.rs"]
mod scene_text;

use scene_text::{cuboid, elastic, field, grid, sphere, NO_VISCOSITY};

/// How a measured value is compared with its expected one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bound {
    /// |measured − expected| ≤ tol |expected|.
    Relative(f64),
    /// |measured − expected| ≤ tol.
    Absolute(f64),
    /// lo ≤ measured ≤ hi (the expected value is shown as the range's reference).
    Range(f64, f64),
}

/// One verified quantity of a case.
#[derive(Clone, Debug)]
pub struct Check {
    /// The case (scene) it belongs to.
    pub case: &'static str,
    /// What is measured.
    pub quantity: String,
    /// The exact or published answer.
    pub expected: f64,
    /// What the host gives.
    pub measured: f64,
    /// The tolerance.
    pub bound: Bound,
    /// Why the tolerance is what it is, and where the expected value comes from.
    pub why: String,
    /// False for a known defect the case reveals: shown in the report, and asserted to fail
    /// still (a fix makes the test say so, so that the row becomes a check).
    pub asserted: bool,
}

impl Check {
    fn new(
        case: &'static str,
        quantity: impl Into<String>,
        expected: f64,
        measured: f64,
        bound: Bound,
        why: impl Into<String>,
    ) -> Check {
        Check {
            case,
            quantity: quantity.into(),
            expected,
            measured,
            bound,
            why: why.into(),
            asserted: true,
        }
    }

    /// A known defect: the physics' answer, which the host does not give yet.
    pub fn finding(mut self) -> Check {
        self.asserted = false;
        self
    }

    /// Whether the measured value lies within the bound (a NaN never does).
    pub fn passes(&self) -> bool {
        let (m, e) = (self.measured, self.expected);
        match self.bound {
            Bound::Relative(t) => (m - e).abs() <= t * e.abs(),
            Bound::Absolute(t) => (m - e).abs() <= t,
            Bound::Range(lo, hi) => m >= lo && m <= hi,
        }
    }

    /// The tolerance as text.
    pub fn tolerance(&self) -> String {
        match self.bound {
            Bound::Relative(t) => format!("±{} (relative)", short(t)),
            Bound::Absolute(t) => format!("±{} (absolute)", short(t)),
            Bound::Range(lo, hi) => format!("[{}, {}]", short(lo), short(hi)),
        }
    }
}

impl std::fmt::Display for Check {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: {} = {} (expected {}, tolerance {}; {}){}",
            self.case,
            self.quantity,
            sig(self.measured),
            sig(self.expected),
            self.tolerance(),
            self.why,
            match (self.asserted, self.passes()) {
                (true, true) => "",
                (true, false) => " FAILS",
                (false, _) => " (known defect)",
            }
        )
    }
}

/// Asserts every check, naming all that fail.
pub fn assert_all(checks: &[Check]) {
    for c in checks {
        eprintln!("{c}");
    }
    let bad: Vec<String> = checks
        .iter()
        .filter(|c| c.asserted != c.passes())
        .map(|c| {
            if c.asserted {
                c.to_string()
            } else {
                format!("{c}: a known defect now passes; make it a check")
            }
        })
        .collect();
    assert!(bad.is_empty(), "failed checks:\n{}", bad.join("\n"));
}

/// A tolerance: as written when it is short (0.001, 1e-10), else with four digits.
fn short(x: f64) -> String {
    let plain = format!("{x}");
    if plain.len() <= 8 {
        plain
    } else {
        format!("{x:.4e}")
    }
}

/// A number with five significant digits.
fn sig(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if (1e-3..1e5).contains(&a) {
        let digits = (4 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.4e}")
    }
}

/// Builds a simulation from scene text.
pub fn sim(toml: &str) -> Simulation {
    let scene = load(toml, "verification scene", Path::new("."), &[]).expect("valid scene");
    Simulation::new(scene).expect("simulation builds")
}

/// Steps until the simulated time reaches `t` (or the scene ends).
pub fn advance(sim: &mut Simulation, t: f64) {
    while sim.time < t && !sim.done() {
        sim.step().expect("step");
    }
}

/// Longitudinal wave speed c_L = sqrt((K0 + 4/3 G0)/ρ0) with K0 = ρ0 C0² (MODEL_SPEC §3).
pub fn c_l(rho0: f64, c0: f64, g0: f64) -> f64 {
    ((rho0 * c0 * c0 + 4.0 / 3.0 * g0) / rho0).sqrt()
}

pub use brittle_core::measure::momentum;

/// The grid, boundary and time tables of a one-cell-thick bar in uniaxial strain along x.
pub fn uniaxial_strain_bar(xmin: f64, xmax: f64, h: f64) -> String {
    format!(
        "{}ppc = 8\n[boundary]\ny_min = \"symmetric\"\ny_max = \"symmetric\"\nz_min = \"symmetric\"\nz_max = \"symmetric\"\n[time]\nend = 1.0\ncfl = 0.3\n",
        grid([xmin, 0.0, 0.0], [xmax, h, h], h)
    )
}

/// The cumulative net viscous work (dissipating part plus the lagged part) and the
/// dissipating part's increment of one step; both must be ≥ 0.
fn viscous_books(sim: &Simulation) -> (f64, f64) {
    let f = &sim.balance.flows;
    (f.viscous + f.viscous_lag, f.viscous)
}

// ------------------------------------------------------------------------------------------
// Free bar: period and energy.

const BAR_L: f64 = 0.1;
const BAR_H: f64 = BAR_L / 50.0;

fn bar_scene(solver: &str) -> String {
    format!(
        "{solver}\n{bar}{NO_VISCOSITY}{rock}{body}",
        bar = uniaxial_strain_bar(-3.0 * BAR_H, BAR_L + 3.0 * BAR_H, BAR_H),
        rock = elastic("rock", "basalt"),
        body = cuboid("bar", "rock", [0.0; 3], [BAR_L, BAR_H, BAR_H], ""),
    )
}

/// The bar of `bar_scene(solver)` started in its first mode v = v0 cos(πx/L).
pub fn bar_started(solver: &str) -> Simulation {
    let mut sim = sim(&bar_scene(solver));
    let v0 = 0.5; // m/s: strain amplitude v0/c ~ 1e-4, linear
    for i in 0..sim.particles.len() {
        let x = sim.particles.x[i][0];
        sim.particles.v[i] = [v0 * (PI * x / BAR_L).cos(), 0.0, 0.0];
    }
    sim.refresh().unwrap();
    sim
}

/// The bar's analytic first-mode period 2L/c_L \[s\].
pub fn bar_period(sim: &Simulation) -> f64 {
    let p = sim.materials[0].params();
    2.0 * BAR_L / c_l(p.density(), p.bulk_sound_speed(), p.shear_modulus())
}

/// A free–free elastic basalt bar in uniaxial strain (50 cells) started in its first mode
/// under the default solver: the period from the zero crossings of the left half's
/// momentum (∝ cos 2πt/T), its phase, and the energy balance over 1.6 periods.
pub fn free_bar() -> Vec<Check> {
    let case = "free bar, first mode (uniaxial strain, basalt, 50 cells)";
    let mut sim = bar_started("");
    let period = bar_period(&sim);
    let left = |sim: &Simulation| momentum(sim, |i| sim.particles.x[i][0] < BAR_L / 2.0)[0];
    let mut crossings = ZeroCrossings::default();
    crossings.sample(sim.time, left(&sim));
    let (mut worst_hi, mut worst_lo) = (0.0f64, 0.0f64);
    let mut at_phase = (f64::INFINITY, f64::NAN);
    while sim.time < 1.6 * period {
        sim.step().unwrap();
        crossings.sample(sim.time, left(&sim));
        let e = sim.balance.energy_error();
        worst_hi = worst_hi.max(e);
        worst_lo = worst_lo.min(e);
        if (sim.time - 1.5 * period).abs() < at_phase.0 {
            at_phase = ((sim.time - 1.5 * period).abs(), e);
        }
    }
    let crossings = crossings.times;
    assert!(crossings.len() >= 3, "zero crossings {crossings:?}");
    // crossings at T/4, 3T/4, 5T/4
    let measured = crossings[2] - crossings[0];
    let dt_t = sim.last_dt / period;
    // the measured total mixes the staggered kinetic and stored energies: for a mode of
    // frequency ω it oscillates by ±ωΔt/2 about the true value (leapfrog's shadow energy)
    let stagger = PI * dt_t;
    vec![
        Check::new(
            case,
            "period T [s]",
            period,
            measured,
            Bound::Relative(1e-3),
            "T = 2L/c_L; the lumped-mass dispersion of the interior, (kh)²/24 = 1.6e-4 at kh = π/50, the leapfrog's (ωΔt)²/24 = 1.5e-5, and the free ends, whose particles have truncated GIMP support (a length error of a few hundredths of a cell at each end, ~5e-4 of T): 1e-3; the zero crossings are interpolated within a step (≪ 1e-4)",
        ),
        Check::new(
            case,
            "first crossing / T",
            0.25,
            crossings[0] / period,
            Bound::Absolute(dt_t),
            "the left half's momentum is ∝ cos(2πt/T) → first zero at T/4; the velocities are staggered half a step from the positions (Δt/T = 0.003), the dispersion adds ~1e-4",
        ),
        Check::new(
            case,
            "largest |energy error| over 1.6 T",
            stagger,
            worst_hi.max(-worst_lo),
            Bound::Range(0.0, 1.05 * stagger),
            "elastic, no viscosity, the default solver: the kinetic energy is taken from velocities half a step from the stored energy's, so the sum oscillates by ±ωΔt/2 = πΔt/T (the expected value) about the conserved one; a loss or gain beyond 5 % of that is the scheme's",
        ),
        Check::new(
            case,
            "energy error at 1.5 T (all kinetic)",
            0.0,
            at_phase.1,
            Bound::Absolute(1e-3),
            "at a phase where the mode is all kinetic the stagger vanishes: what is left is the secular drift of 1.5 periods (O((ωΔt)²) per period ~ 4e-4)",
        ),
    ]
}

// ------------------------------------------------------------------------------------------
// Interface transmission and reflection.

const IF_H: f64 = 0.5e-3;
const IF_SPLIT: f64 = 0.060;
const IF_END: f64 = 0.120;
const IF_X0: f64 = 0.030;
const IF_W: f64 = 0.008;
const IF_EPS0: f64 = 1.0e-4;

/// An elastic pulse crossing a bonded Pyrex/basalt interface in uniaxial strain (one velocity
/// field): with Z = ρ0 c_L the transmitted and reflected amplitudes are T = 2Z2/(Z1 + Z2) and
/// R = (Z2 − Z1)/(Z1 + Z2), for stress and (with equal durations, p = Z v τ) momentum, and
/// the momenta of the two pulses sum to the incident one.
pub fn interface_waves() -> Vec<Check> {
    let case = "elastic pulse through a Pyrex/basalt interface";
    let bar = field("bar");
    let text = format!(
        "{grid}{NO_VISCOSITY}{glass}{rock}{glass_half}{rock_half}",
        grid = uniaxial_strain_bar(-3.0 * IF_H, IF_END + 3.0 * IF_H, IF_H),
        glass = elastic("glass", "pyrex"),
        rock = elastic("rock", "basalt"),
        glass_half = cuboid("glass", "glass", [0.0; 3], [IF_SPLIT, IF_H, IF_H], &bar),
        rock_half = cuboid(
            "rock",
            "rock",
            [IF_SPLIT, 0.0, 0.0],
            [IF_END, IF_H, IF_H],
            &bar
        ),
    );
    let mut sim = sim(&text);
    let imp = |m: usize| {
        let p = sim.materials[m].params();
        let c = c_l(p.density(), p.bulk_sound_speed(), p.shear_modulus());
        (p.density() * c, c)
    };
    let ((z1, c1), (z2, c2)) = (imp(0), imp(1));
    let x_ref: Vec<f64> = sim.particles.x.iter().map(|x| x[0]).collect();
    for i in 0..sim.particles.len() {
        let x = x_ref[i];
        if (x - IF_X0).abs() < IF_W {
            // a right-going simple wave: ε = −ε0 (1 + cos(π(x − x0)/w))/2, v = −c1 ε
            let eps = -IF_EPS0 * 0.5 * (1.0 + (PI * (x - IF_X0) / IF_W).cos());
            sim.particles.f[i][0] = 1.0 + eps;
            sim.particles.v[i] = [-c1 * eps, 0.0, 0.0];
        }
    }
    sim.refresh().unwrap();
    let peak = |sim: &Simulation, a: f64, b: f64| {
        (0..sim.particles.len())
            .filter(|&i| x_ref[i] >= a && x_ref[i] < b)
            .map(|i| sim.particles.stress[i][0])
            .fold(0.0, f64::min)
    };
    let p_i = momentum(&sim, |_| true)[0];
    let s_i = peak(&sim, 0.0, IF_SPLIT);
    // the tail has crossed at (SPLIT − (X0 − W))/c1; stop 2 µs later, before either pulse
    // meets a free end
    let t_end = (IF_SPLIT - (IF_X0 - IF_W)) / c1 + 2.0e-6;
    assert!((IF_SPLIT - (IF_X0 + IF_W)) / c1 + (IF_END - IF_SPLIT) / c2 > t_end);
    advance(&mut sim, t_end);
    let p_t = momentum(&sim, |i| x_ref[i] >= IF_SPLIT)[0];
    let p_r = momentum(&sim, |i| x_ref[i] < IF_SPLIT)[0];
    let s_t = peak(&sim, IF_SPLIT, IF_END);
    let s_r = peak(&sim, 0.0, IF_SPLIT - 1e-3);
    let t = 2.0 * z2 / (z1 + z2);
    let r = (z2 - z1) / (z1 + z2);
    // the bar speed C0 in place of c_L gives T = 1.08509, R = 0.08509 against 1.08336 and
    // 0.08336: a difference of 0.0017 that the momentum ratios must resolve
    let why_p = "T = 2Z2/(Z1+Z2), R = (Z2−Z1)/(Z1+Z2) with Z = ρ0 c_L (1D acoustics); the momentum of each pulse is exact whatever its shape, so only the split matters: 5e-4 absolute, a third of the 0.0017 by which Z = ρ0 C0 would move T and R";
    let why_s = "same T and R for the stress amplitudes; the peak is the largest of the particles' stresses, sampled every half cell on a 16-cell pulse whose crest the dispersion rounds ((kh)²/24 ~ 2e-3 over the path): 0.005 absolute (the momentum ratios make the c_L-versus-C0 distinction)";
    vec![
        Check::new(case, "p_T/p_I", t, p_t / p_i, Bound::Absolute(5e-4), why_p),
        Check::new(case, "−p_R/p_I", r, -p_r / p_i, Bound::Absolute(5e-4), why_p),
        Check::new(case, "σ_T/σ_I", t, s_t / s_i, Bound::Absolute(0.005), why_s),
        Check::new(case, "σ_R/σ_I", r, s_r / s_i, Bound::Absolute(0.005), why_s),
        Check::new(
            case,
            "(p_T + p_R)/p_I",
            1.0,
            (p_t + p_r) / p_i,
            Bound::Absolute(1e-12),
            "one velocity field with free ends: P2G, the grid update (Σ∇S = 0) and G2P conserve momentum to round-off",
        ),
    ]
}

// ------------------------------------------------------------------------------------------
// Plate impact: the Hugoniot.

const PL_H: f64 = 0.25e-3;
const PL_FLYER: f64 = 0.010;
const PL_TARGET: f64 = 0.040;

fn plate_scene(v: f64) -> String {
    let plates = field("plates");
    let flyer_extra = format!("{plates}\nvelocity = {:?}", [v, 0.0, 0.0]);
    format!(
        "{bar}[viscosity]\nlinear = 0.2\nquadratic = 2.0\n[materials.glass]\npreset = \"pyrex\"\ndamage = \"off\"\neos = \"mie-gruneisen\"\nheating = true\nshear_modulus = 1.0e6\n{flyer}{target}",
        bar = uniaxial_strain_bar(-PL_FLYER - 4.0 * PL_H, PL_TARGET + 4.0 * PL_H, PL_H),
        flyer = cuboid("flyer", "glass", [-PL_FLYER, 0.0, 0.0], [0.0, PL_H, PL_H], &flyer_extra),
        target = cuboid("target", "glass", [0.0; 3], [PL_TARGET, PL_H, PL_H], &plates),
    )
}

/// What one plate impact measures.
#[derive(Clone, Debug)]
pub struct PlateShot {
    /// Flyer speed \[m/s\].
    pub v: f64,
    /// Least-squares shock speed \[m/s\].
    pub us: f64,
    /// Largest distance of a snapshot's front from the fitted line \[m\].
    pub residual: f64,
    /// Mean particle velocity behind the shock \[m/s\].
    pub up: f64,
    /// Particle velocity from the target's momentum: P_target/(ρ0 A X_s), X_s the front \[m/s\].
    pub up_momentum: f64,
    /// Mean pressure behind the shock \[Pa\].
    pub pressure: f64,
    /// Mean compression η = 1 − J behind the shock.
    pub eta: f64,
    /// Mean temperature behind the shock \[K\].
    pub theta: f64,
    /// Smallest net viscous work and smallest dissipating-part increment over the steps \[J\].
    pub viscous_min: (f64, f64),
}

/// Per column of target particles (by reference x): mean current x and mean x velocity,
/// in order of x.
fn columns(sim: &Simulation, target: &[bool], x_ref: &[f64]) -> Vec<(f64, f64)> {
    let dx = PL_H / 2.0;
    let n = (PL_TARGET / dx).round() as usize;
    let mut acc = vec![(0.0, 0.0, 0.0); n];
    for i in 0..sim.particles.len() {
        if target[i] {
            let k = ((x_ref[i] / dx).floor() as usize).min(n - 1);
            acc[k].0 += 1.0;
            acc[k].1 += sim.particles.x[i][0];
            acc[k].2 += sim.particles.v[i][0];
        }
    }
    acc.iter()
        .filter(|a| a.0 > 0.0)
        .map(|a| (a.1 / a.0, a.2 / a.0))
        .collect()
}

/// The shock front: where the column velocity, scanned from the free far end, first rises
/// through `half`, interpolated linearly between the two columns that bracket it.
fn front(cols: &[(f64, f64)], half: f64) -> f64 {
    for k in (1..cols.len()).rev() {
        let (a, b) = (cols[k - 1], cols[k]);
        if a.1 >= half && b.1 < half {
            return a.0 + (b.0 - a.0) * (a.1 - half) / (a.1 - b.1);
        }
    }
    f64::NAN
}

/// A symmetric Pyrex plate impact at flyer speed `v`: the shock front (where the particle
/// velocity crosses u_p/2 = v/4, interpolated) at nine snapshots from 0.8 to 2.4 µs, fitted
/// by least squares, and the state behind it.
pub fn plate_shot(v: f64) -> PlateShot {
    let mut sim = sim(&plate_scene(v));
    let target: Vec<bool> = (0..sim.particles.len())
        .map(|i| sim.scene.bodies[sim.particles.body[i] as usize].name == "target")
        .collect();
    let x_ref: Vec<f64> = sim.particles.x.iter().map(|x| x[0]).collect();
    let mut samples = Vec::new();
    let mut vmin = (f64::INFINITY, f64::INFINITY);
    let mut last_viscous = 0.0;
    let snapshots: Vec<f64> = (0..9).map(|k| 0.8e-6 + 0.2e-6 * k as f64).collect();
    for &t in &snapshots {
        while sim.time < t {
            sim.step().expect("step");
            let (net, pos) = viscous_books(&sim);
            vmin.0 = vmin.0.min(net);
            vmin.1 = vmin.1.min(pos - last_viscous);
            last_viscous = pos;
        }
        samples.push((sim.time, front(&columns(&sim, &target, &x_ref), v / 4.0)));
    }
    // least squares x = a + U_s t
    let n = samples.len() as f64;
    let (st, sx) = samples
        .iter()
        .fold((0.0, 0.0), |(a, b), s| (a + s.0, b + s.1));
    let (mt, mx) = (st / n, sx / n);
    let (mut stt, mut stx) = (0.0, 0.0);
    for s in &samples {
        stt += (s.0 - mt).powi(2);
        stx += (s.0 - mt) * (s.1 - mx);
    }
    let us = stx / stt;
    let residual = samples
        .iter()
        .map(|s| (s.1 - (mx + us * (s.0 - mt))).abs())
        .fold(0.0, f64::max);
    // the plateau: from 1 mm ahead of the impact face (which moves at V/2; its wall heating
    // and the flyer/target mixing of the shared grid cells) to 1.5 mm behind the front
    let x2 = samples.last().unwrap().1;
    let (a, b) = (0.5 * v * sim.time + 1.0e-3, x2 - 1.5e-3);
    let p = &sim.particles;
    let (mut k, mut u, mut pr, mut eta, mut theta) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for i in 0..p.len() {
        let x = p.x[i][0];
        if target[i] && x > a && x < b {
            let s = p.stress[i];
            let f = p.f[i];
            let j = f[0] * (f[4] * f[8] - f[5] * f[7]) - f[1] * (f[3] * f[8] - f[5] * f[6])
                + f[2] * (f[3] * f[7] - f[4] * f[6]);
            let (blk, off) = p.block_of(i);
            let bl = &p.blocks[blk];
            let slot = sim.materials[bl.material]
                .layout()
                .temperature
                .expect("heating on: a temperature slot");
            k += 1.0;
            u += p.v[i][0];
            pr += -(s[0] + s[1] + s[2]) / 3.0;
            eta += 1.0 - j;
            theta += bl.state[off * bl.state_len + slot];
        }
    }
    assert!(k > 20.0, "plateau [{a}, {b}] holds {k} particles");
    // momentum conservation across the shock: the target's momentum is that of the mass the
    // shock has swept (reference length X_s ≈ its current front position) moving at u_p
    let (mut mt, mut pt) = (0.0, 0.0);
    for i in 0..p.len() {
        if target[i] {
            mt += p.mass[i];
            pt += p.mass[i] * p.v[i][0];
        }
    }
    let up_momentum = pt / (mt / PL_TARGET * x2);
    if std::env::var("VERIFY_DIAG").is_ok() {
        for c in columns(&sim, &target, &x_ref).iter().step_by(4) {
            eprintln!("x {:.5} v {:.2}", c.0, c.1);
        }
    }
    PlateShot {
        v,
        us,
        residual,
        up: u / k,
        up_momentum,
        pressure: pr / k,
        eta: eta / k,
        theta: theta / k,
        viscous_min: vmin,
    }
}

/// Specific cold energy e_c(η) of the Mie–Grüneisen EOS with a linear Hugoniot
/// (MODEL_SPEC (3.6)–(3.7), m = 1): e^{Γ0η} ∫0^η e^{−Γ0x} (p_H/ρ0)(1 − Γ0x/2) dx
/// + c_v θ0 (1 − e^{Γ0η}), p_H = ρ0 C0² x/(1 − Sx)², by Simpson's rule on 2000 intervals.
pub fn cold_energy(c0: f64, s: f64, gamma0: f64, cv: f64, theta0: f64, eta: f64) -> f64 {
    let f = |x: f64| {
        (-gamma0 * x).exp() * c0 * c0 * x / (1.0 - s * x).powi(2) * (1.0 - 0.5 * gamma0 * x)
    };
    let n = 2000;
    let h = eta / n as f64;
    let mut sum = f(0.0) + f(eta);
    for k in 1..n {
        sum += if k % 2 == 1 { 4.0 } else { 2.0 } * f(k as f64 * h);
    }
    (gamma0 * eta).exp() * sum * h / 3.0 + cv * theta0 * (1.0 - (gamma0 * eta).exp())
}

/// Symmetric Pyrex plate impacts at 1000 and 2000 m/s against the Rankine–Hugoniot jump and
/// the model's Hugoniot.
pub fn plate_impact() -> Vec<Check> {
    let case = "symmetric Pyrex plate impact (uniaxial strain, Mie–Grüneisen, viscosity)";
    let params = {
        let s = sim(&plate_scene(1000.0));
        s.materials[0].params().clone()
    };
    let (rho0, c0, s) = (
        params.density(),
        params.bulk_sound_speed(),
        params.hugoniot_slope(),
    );
    let (gamma0, cv, theta0) = (
        params.gruneisen_gamma(),
        params.specific_heat(),
        params.reference_temperature(),
    );
    let shots = [plate_shot(1000.0), plate_shot(2000.0)];
    let mut out = Vec::new();
    for sh in &shots {
        let q = |name: &str| format!("{name} at V = {} m/s", sh.v);
        let up = sh.v / 2.0;
        let us_h = c0 + s * up;
        let p_h = rho0 * us_h * up;
        let eta_h = up / us_h;
        // energy jump: E_H = ½ u_p² (Rankine–Hugoniot), E = c_v(θ − θ0) + e_c(η) (MODEL_SPEC §23.1, option A)
        let theta_h = theta0 + (0.5 * up * up - cold_energy(c0, s, gamma0, cv, theta0, eta_h)) / cv;
        out.extend(vec![
            Check::new(case, q("u_p from the target's momentum [m/s]"), up, sh.up_momentum, Bound::Relative(0.01), "u_p = V/2 by symmetry; momentum conservation gives u_p = P_target/(ρ0 A X_s); X_s is the front's current position, off the reference one by half the ramp's displacement (~0.3 %)"),
            Check::new(case, q("u_p, plateau mean [m/s]"), up, sh.up, Bound::Relative(0.03), "the particle velocities behind the front ring by ±15 % (the unfiltered FLIP update: a known limitation), and the ringing's overshoot just behind the front holds momentum the plateau (1 mm ahead of the impact face to 1.5 mm behind the front) leaves out: its means of u_p, P and η sit 1–2 % low"),
            Check::new(case, q("U_s [m/s]"), us_h, sh.us, Bound::Relative(0.01), "U_s = C0 + S u_p (the EOS's Hugoniot); the front is interpolated to ~0.05 h and fitted over 1.6 µs (~7 mm of travel), so the fit is good to ~1e-3; the viscous shock's width is steady"),
            Check::new(case, q("front residual from the fit [m]"), 0.0, sh.residual, Bound::Absolute(0.25 * PL_H), "a steady shock moves at constant speed: every snapshot's front within a quarter cell of the line"),
            Check::new(case, q("P [Pa]"), p_h, sh.pressure, Bound::Relative(0.03), "P = ρ0 U_s u_p on the Hugoniot U_s = C0 + S u_p, from the EOS's C0 and S (not from measured values); the plateau mean's ringing bias as for u_p"),
            Check::new(case, q("η = 1 − J"), eta_h, sh.eta, Bound::Relative(0.03), "mass conservation across the shock: η = u_p/U_s with the Hugoniot's U_s; the plateau mean's ringing bias as for u_p"),
            Check::new(case, q("θ − θ0 behind the shock [K]"), theta_h - theta0, sh.theta - theta0, Bound::Relative(0.1), "Hugoniot temperature θ_H = θ0 + (½u_p² − e_c(η_H))/c_v (E_H = ½u_p², E = c_v(θ − θ0) + e_c(η), MODEL_SPEC §23.1): the isentrope's heating plus the entropy the viscosity adds; θ − θ0 is the difference of two close energies: dθ/dη = (P/ρ0)/c_v, so the plateau's 1–2 % in η moves it by 5–10 %"),
            Check::new(case, q("smallest net viscous work [J]"), 0.0, sh.viscous_min.0, Bound::Range(0.0, f64::INFINITY), "the artificial viscosity dissipates: its cumulative net work (with the lagged part) is ≥ 0 at every step"),
            Check::new(case, q("smallest step increment of the viscous dissipation [J]"), 0.0, sh.viscous_min.1, Bound::Range(0.0, f64::INFINITY), "the dissipating part's book only grows"),
        ]);
    }
    let slope = (shots[1].us - shots[0].us) / (shots[1].up - shots[0].up);
    out.push(Check::new(
        case,
        "dU_s/du_p between the two speeds",
        s,
        slope,
        Bound::Relative(0.05),
        "the Hugoniot slope S; the 1 % error of each U_s divided by Δu_p = 500 m/s is up to 2 · 0.01 · U_s/Δu_p ≈ 0.2, so 5 % (0.09) is what two fits good to ~2e-3 allow",
    ));
    out
}

// ------------------------------------------------------------------------------------------
// Disks in contact.

const DK_H: f64 = 0.5e-3;
const DK_R: f64 = 5.0e-3;
const DK_V: f64 = 20.0;

fn disks_scene(scheme: &str, centres: &[f64], xmax: f64) -> String {
    let mut bodies = String::new();
    for (k, &c) in centres.iter().enumerate() {
        let v = if k == 0 { DK_V } else { 0.0 };
        let name = ["A", "B", "C", "D"][k];
        bodies += &sphere(name, "glass", [c, 0.0, 0.0], DK_R, [v, 0.0, 0.0]);
    }
    format!(
        "{grid}ppc = 8\n[boundary]\nz_min = \"symmetric\"\nz_max = \"symmetric\"\n[time]\nend = 1.0\ncfl = 0.3\n{NO_VISCOSITY}[solver]\nscheme = \"{scheme}\"\n[contact]\nkind = \"friction\"\nfriction = 0.0\n[materials.glass]\npreset = \"pyrex\"\ndamage = \"off\"\neos = \"linear\"\nheating = false\nbulk_sound_speed = 200.0\nshear_modulus = 5.0e7\n{bodies}",
        grid = grid([-0.020, -0.008, 0.0], [xmax, 0.008, DK_H], DK_H),
    )
}

fn cm_velocity(sim: &Simulation, body: u16) -> f64 {
    let p = &sim.particles;
    let (mut m, mut mv) = (0.0, 0.0);
    for i in 0..p.len() {
        if p.body[i] == body {
            m += p.mass[i];
            mv += p.mass[i] * p.v[i][0];
        }
    }
    mv / m
}

/// What a disk collision measures.
struct DiskRun {
    v: Vec<f64>,
    worst_p: f64,
    e_lo: f64,
    e_hi: f64,
    mass_error: f64,
}

fn run_disks(scheme: &str, centres: &[f64], xmax: f64, t_end: f64) -> DiskRun {
    let mut sim = sim(&disks_scene(scheme, centres, xmax));
    let mass0: f64 = sim.particles.mass.iter().sum();
    let p0 = momentum(&sim, |_| true);
    let (mut worst_p, mut e_lo, mut e_hi) = (0.0f64, 0.0f64, 0.0f64);
    while sim.time < t_end {
        sim.step().unwrap();
        let p = momentum(&sim, |_| true);
        worst_p = worst_p.max(((p[0] - p0[0]).powi(2) + (p[1] - p0[1]).powi(2)).sqrt() / p0[0]);
        let e = sim.balance.energy_error();
        e_lo = e_lo.min(e);
        e_hi = e_hi.max(e);
    }
    let active: f64 = (0..sim.particles.len())
        .filter(|&i| sim.particles.status[i] == Status::Active)
        .map(|i| sim.particles.mass[i])
        .sum();
    DiskRun {
        v: (0..centres.len())
            .map(|b| cm_velocity(&sim, b as u16))
            .collect(),
        worst_p,
        e_lo,
        e_hi,
        mass_error: (active - mass0) / mass0,
    }
}

/// Two identical soft elastic disks (plane strain, Sulsky et al. 1995) collide head-on through
/// frictionless pair contact, A at 20 m/s onto B at rest from a gap of half a cell, with MUSL
/// (to 160 µs, after separation) and USL (to 100 µs).
pub fn disk_collision_musl() -> Vec<Check> {
    disk_collision("musl")
}

/// [`disk_collision_musl`] with the update-stress-last scheme.
pub fn disk_collision_usl() -> Vec<Check> {
    disk_collision("usl")
}

fn disk_collision(scheme: &str) -> Vec<Check> {
    let (t_end, case, e_tol) = if scheme == "musl" {
        (
            160e-6,
            "two elastic disks, head-on (MUSL)",
            (0.01, "MUSL with the contact's first-order integration error booked: what remains is the explicit scheme's error over ~300 steps with a contact stiffness at ω_max Δt ≤ 0.08 (host/README.md: the contact alone loses ~1 %)"),
        )
    } else {
        (
            100e-6,
            "two elastic disks, head-on (USL)",
            (0.02, "USL takes L from v*, not the re-mapped momenta: its dissipation of the disks' vibration is first order in Δt, about twice MUSL's"),
        )
    };
    let x = DK_R + 0.25 * DK_H;
    let r = run_disks(scheme, &[-x, x], 0.020, t_end);
    let mut out = vec![
        Check::new(case, "momentum error", 0.0, r.worst_p, Bound::Absolute(1e-10), "P2G, the grid update and the equal and opposite pair forces conserve momentum: round-off over ~300 steps"),
        Check::new(case, "mass error", 0.0, r.mass_error, Bound::Absolute(1e-14), "no particle may leave the grid: the active mass is the initial one"),
        Check::new(case, "energy error, most negative", 0.0, r.e_lo, Bound::Range(-e_tol.0, 0.0), e_tol.1),
        Check::new(case, "energy error, most positive", 0.0, r.e_hi, Bound::Range(0.0, 0.2 * e_tol.0), "nothing in the scene creates energy: a gain beyond the scheme's oscillation is a bug"),
    ];
    if scheme == "musl" {
        out.push(Check::new(case, "v_B/V after separation", 1.0, r.v[1] / DK_V, Bound::Range(0.9, 1.0), "an elastic collision of equal masses hands the whole velocity over (v_B = V); the pair contact returns what it stored, and what is missing stays as the disks' vibration (≤ 10 %, restitution > 0.8)"));
        out.push(Check::new(case, "v_A/V after separation", 0.0, r.v[0] / DK_V, Bound::Range(0.0, 0.1), "the striker stops (v_A = 0 for a perfectly elastic exchange); it keeps at most what B lacks"));
    }
    out
}

/// Three identical disks in a row, A at 20 m/s onto B touching C (a Newton's cradle with a
/// gap of half a cell between A and B): momentum to round-off, the energy within the
/// two-disk bound, and the velocity handed down the row (C leaves fastest, A slowest).
pub fn three_disks() -> Vec<Check> {
    let case = "three elastic disks in a row (MUSL)";
    // B and C touch (their particle balls meet), A approaches from half a cell away
    let centres = [-2.0 * DK_R - 0.5 * DK_H, 0.0, 2.0 * DK_R + 0.5 * DK_H];
    let r = run_disks("musl", &centres, 0.030, 220e-6);
    vec![
        Check::new(case, "momentum error", 0.0, r.worst_p, Bound::Absolute(1e-10), "pair forces are equal and opposite between every pair of fields: round-off"),
        Check::new(case, "mass error", 0.0, r.mass_error, Bound::Absolute(1e-14), "no particle leaves"),
        Check::new(case, "energy error, most negative", 0.0, r.e_lo, Bound::Range(-0.02, 0.0), "two contacts in sequence, each within the two-disk bound (1 %)"),
        Check::new(case, "energy error, most positive", 0.0, r.e_hi, Bound::Range(0.0, 0.002), "nothing creates energy"),
        Check::new(case, "v_C/V (last disk)", 1.0, r.v[2] / DK_V, Bound::Range(0.5, 1.0), "the row hands the momentum down: the last disk leaves fastest (a rigid cradle: v_C = V; elastic disks keep part as vibration and a share stays in B)"),
        Check::new(case, "(v_C − v_B)/V", 0.0, (r.v[2] - r.v[1]) / DK_V, Bound::Range(0.0, 1.0), "C separates from B: it moves faster"),
        Check::new(case, "(v_B − v_A)/V", 0.0, (r.v[1] - r.v[0]) / DK_V, Bound::Range(-1e-3, 1.0), "A does not pass through B"),
    ]
}

// ------------------------------------------------------------------------------------------
// Coulomb friction.

const FR_H: f64 = 0.5e-3;
const FR_MU: f64 = 0.3;
const FR_VT: f64 = 100.0;
const FR_VN: f64 = 5.0;

/// What a sliding block measures.
pub struct Slide {
    /// The simulation at the end.
    pub sim: Simulation,
    /// Block mass \[kg\].
    pub m: f64,
    /// Normal impulse on the block (+z) \[N s\].
    pub jn: f64,
    /// Tangential impulse against the sliding (−y) \[N s\].
    pub jt: f64,
}

/// The sliding block of [`friction_slide`] with friction `mu`, tangential speed `vt`, normal
/// approach speed `vn`, run to `end`.
pub fn slide(mu: f64, vt: f64, vn: f64, end: f64, bottom: &str) -> Slide {
    let text = format!(
        "{grid}ppc = 8\n[boundary]\nx_min = \"symmetric\"\nx_max = \"symmetric\"\nz_min = \"{bottom}\"\n[time]\nend = {end:?}\n{NO_VISCOSITY}[contact]\nkind = \"friction\"\nfriction = {mu:?}\n{glass}{plate}{block}",
        grid = grid([0.0, -0.020, -0.005], [FR_H, 0.020, 0.004], FR_H),
        glass = elastic("glass", "pyrex"),
        plate = cuboid("plate", "glass", [0.0, -0.020, -0.005], [FR_H, 0.020, 0.0], ""),
        block = cuboid("block", "glass", [0.0, -0.008, 0.0], [FR_H, 0.002, 0.0025], &format!("velocity = {:?}", [0.0, vt, -vn])),
    );
    let mut sim = sim(&text);
    let is_block = |sim: &Simulation, i: usize| sim.particles.body[i] == 1;
    let m: f64 = (0..sim.particles.len())
        .filter(|&i| is_block(&sim, i))
        .map(|i| sim.particles.mass[i])
        .sum();
    let p0 = momentum(&sim, |i| is_block(&sim, i));
    while !sim.done() {
        sim.step().expect("step");
    }
    let p1 = momentum(&sim, |i| is_block(&sim, i));
    Slide {
        m,
        jn: p1[2] - p0[2],
        jt: p0[1] - p1[1],
        sim,
    }
}

/// A Pyrex block (10 × 2.5 mm, plane strain) sliding at v_t = 100 m/s onto a Pyrex plate
/// (40 × 5 mm on a symmetric face) with a normal approach speed v_n = 5 m/s, Coulomb friction
/// μ = 0.3, and its frictionless twin. The block slides throughout (stopping the slip takes
/// a tangential impulse m v_t, far above μ J_n ≈ μ 3 m v_n), so the friction work is
/// ∫ μ f_n v_slip dt with v_slip between v_t and v_t − (J_t/m + 2μσ_n/(ρ c_s)): the block's
/// tangential slowdown plus the shear-wave velocities of both faces (σ_n = ρ c_L v_n/2 at
/// equal impedances). The friction book must hold exactly the energy friction removes: the
/// two runs' energy errors differ by almost nothing against W_f.
pub fn friction_slide() -> Vec<Check> {
    let case = "Coulomb friction: block sliding onto a plate (μ = 0.3)";
    let end = 4.0e-6;
    let sl = slide(FR_MU, FR_VT, FR_VN, end, "symmetric");
    let free = slide(0.0, FR_VT, FR_VN, end, "symmetric");
    let (sim, m, jn, jt) = (&sl.sim, sl.m, sl.jn, sl.jt);
    let pm = sim.materials[0].params();
    let (rho, g) = (pm.density(), pm.shear_modulus());
    let cl = c_l(rho, pm.bulk_sound_speed(), g);
    let cs = (g / rho).sqrt();
    let sigma_n = 0.5 * rho * cl * FR_VN;
    let drop = jt / m + 2.0 * FR_MU * sigma_n / (rho * cs);
    let wf = sim.balance.friction;
    let e0 = sim.balance.initial_total;
    let booked = (sim.balance.energy_error() - free.sim.balance.energy_error()) * e0 / wf;
    vec![
        Check::new(case, "friction work W_f/(μ J_n v_t)", 1.0, wf / (FR_MU * jn * FR_VT), Bound::Range(1.0 - drop / FR_VT, 1.0 + 1e-3), "W_f = ∫ μ f_n v_slip dt = μ J_n v̄_slip, the mean slip between v_t and v_t − (J_t/m + 2μσ_n/(ρ c_s)); J_n and J_t from the block's momentum"),
        Check::new(case, "(error − frictionless twin's error) E0/W_f", 0.0, booked, Bound::Absolute(0.03), "the friction book holds what friction takes: the unbooked rest (the twin's 1.1 % of E0, 13 % of W_f) changes only with the normal impulse history, which friction alters by 5 %"),
        Check::new(case, "J_t/(μ J_n)", 1.0, jt / (FR_MU * jn), Bound::Absolute(0.02), "Coulomb sliding: every pair's friction is μ f_n along its slip, so J_t = μ J_n; 2 % for the block's leading and trailing corners, whose pairs with the plate are partly balls pushing along the line of centres (contact.rs, pair_geometry). The centre-to-centre ball contact gave 1.59: its particle balls of two lattices make a corrugated interface (valleys h/15 deep, slopes up to 30°)"),
        Check::new(case, "frictionless twin: J_t/J_n", 0.0, free.jt / free.jn, Bound::Absolute(0.005), "without friction a flat interface transmits no tangential force (the ball contact's corrugation gave 0.15)"),
    ]
}

// ------------------------------------------------------------------------------------------
// Block on an incline.

/// Cell size of the incline scene \[m\].
const IN_H: f64 = 0.5e-3;
/// Incline angle θ \[°\]: gravity tilted by θ from −z towards +y.
const IN_THETA_DEG: f64 = 30.0;
/// Gravity magnitude \[m/s²\].
const IN_G: f64 = 2.0e5;
/// Time over which gravity rises to its full value \[s\].
const IN_RAMP: f64 = 20e-6;
/// Length of the measured window after the ramp \[s\].
const IN_WINDOW: f64 = 30e-6;
/// Shear modulus of the softened Pyrex \[Pa\].
const IN_SHEAR: f64 = 1.5e9;

/// What a block on the incline measures over the window after the ramp.
pub struct InclineRun {
    /// Block mass \[kg\].
    pub m: f64,
    /// Least-squares slope of the block's mean velocity along the incline (+y) \[m/s²\].
    pub a: f64,
    /// Distance slid by the block's centre of mass in the window \[m\].
    pub slid: f64,
    /// Friction work booked in the window \[J\].
    pub friction: f64,
    /// Tangential over normal impulse the block received from the plate over the run.
    pub jt_over_jn: f64,
    /// Body-force work booked over the run \[J\].
    pub body_work: f64,
    /// Total energy minus its initial value at the end \[J\].
    pub energy_change: f64,
    /// Largest |mean normal velocity| of the block in the window \[m/s\].
    pub vz: f64,
}

/// The scene of [`incline_run`] with Coulomb friction `mu`.
pub fn incline_scene(mu: f64) -> String {
    let th = IN_THETA_DEG.to_radians();
    let gravity = [0.0, IN_G * th.sin(), -IN_G * th.cos()];
    format!(
        "{grid}ppc = 8\n[boundary]\nx_min = \"symmetric\"\nx_max = \"symmetric\"\nz_min = \"fixed\"\n[time]\nend = {end:?}\n{NO_VISCOSITY}[contact]\nkind = \"friction\"\nfriction = {mu:?}\n[loads]\ngravity = {gravity:?}\ngravity_ramp = {IN_RAMP:?}\n[materials.glass]\npreset = \"pyrex\"\ndamage = \"off\"\neos = \"linear\"\nheating = false\nbulk_sound_speed = 1000.0\nshear_modulus = {IN_SHEAR:?}\n{plate}{block}",
        grid = grid([0.0, -0.003, -0.0015], [IN_H, 0.012, 0.003], IN_H),
        end = IN_RAMP + IN_WINDOW,
        plate = cuboid("plate", "glass", [0.0, -0.003, -0.0015], [IN_H, 0.012, 0.0], ""),
        block = cuboid("block", "glass", [0.0, 0.0, 0.0], [IN_H, 0.005, 0.0025], ""),
    )
}

/// A 5 × 2.5 mm block (plane strain: one cell thick between symmetric faces, 0.5 mm cells,
/// 8 particles per cell) resting on a 1.5 mm plate fixed on z_min, both a softened elastic
/// Pyrex (C0 = 1000 m/s, G = 1.5 GPa: the same strain in fewer steps), Coulomb friction
/// `mu`, and gravity g = 2e5 m/s² tilted 30° from −z towards +y (an incline realised by
/// tilting gravity on a grid-aligned plate), raised linearly over 20 µs (about three of the
/// block's vertical periods 4H/c_L ≈ 7 µs, so that it settles instead of ringing), then held
/// for a 30 µs window.
pub fn incline_run(mu: f64) -> InclineRun {
    let mut sim = sim(&incline_scene(mu));
    let block: Vec<usize> = (0..sim.particles.len())
        .filter(|&i| sim.particles.body[i] == 1)
        .collect();
    let m: f64 = block.iter().map(|&i| sim.particles.mass[i]).sum();
    let mean = |sim: &Simulation, f: &dyn Fn(usize) -> f64| {
        block
            .iter()
            .map(|&i| sim.particles.mass[i] * f(i))
            .sum::<f64>()
            / m
    };
    advance(&mut sim, IN_RAMP);
    let y0 = mean(&sim, &|i| sim.particles.x[i][1]);
    let f0 = sim.balance.friction;
    // least-squares line through the samples (t, v_y) of the window
    let (mut n, mut st, mut sv, mut stt, mut stv) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let mut vz = 0.0f64;
    while !sim.done() {
        sim.step().expect("step");
        let (t, v) = (sim.time, mean(&sim, &|i| sim.particles.v[i][1]));
        vz = vz.max(mean(&sim, &|i| sim.particles.v[i][2]).abs());
        n += 1.0;
        st += t;
        sv += v;
        stt += t * t;
        stv += t * v;
    }
    // the block's impulses from the plate: its momentum less gravity's, whose time integral
    // under the ramp is g (t − ramp/2)
    let th = IN_THETA_DEG.to_radians();
    let gt = IN_G * (sim.time - 0.5 * IN_RAMP);
    let jt = m * gt * th.sin() - m * mean(&sim, &|i| sim.particles.v[i][1]);
    let jn = m * gt * th.cos() + m * mean(&sim, &|i| sim.particles.v[i][2]);
    InclineRun {
        m,
        a: (n * stv - st * sv) / (n * stt - st * st),
        slid: mean(&sim, &|i| sim.particles.x[i][1]) - y0,
        friction: sim.balance.friction - f0,
        jt_over_jn: jt / jn,
        body_work: sim.balance.body_force_work,
        energy_change: sim.balance.total() - sim.balance.initial_total,
        vz,
    }
}

/// The block on the incline (θ = 30°, tan θ = 0.577) without friction, with μ = 0.3
/// (sliding: a = g (sin θ − μ cos θ)) and with μ = 0.8 (sticking). Exact, for a rigid block
/// on a rigid incline: a = g sin θ, g (sin θ − μ cos θ) for μ < tan θ, 0 for μ ≥ tan θ; the
/// friction work is μ m g cos θ times the distance slid; J_t/J_n = μ when sliding and tan θ
/// when sticking (the plate holds the block's weight).
pub fn incline() -> Vec<Check> {
    let th = IN_THETA_DEG.to_radians();
    let free = incline_run(0.0);
    let case = "block on a 30° incline, frictionless";
    let energy_why = "every sink booked: kinetic + elastic + contact potential + its numerical loss + friction − the body force's work; what remains is the explicit scheme's error over ~5000 steps";
    let mut out = vec![
        Check::new(case, "a/(g sin θ)", 1.0, free.a / (IN_G * th.sin()), Bound::Absolute(0.01), "a frictionless incline: a = g sin θ. The block is elastic and rang a little after the ramp (|v_z| below 0.1 m/s against v ≈ 4 m/s along the slope): its centre of mass still accelerates as a rigid body (the plate pushes normal to its face only); 1 % leaves room for the fit over the window's residual vibration"),
        Check::new(case, "J_t/J_n", 0.0, free.jt_over_jn, Bound::Absolute(0.005), "a flat frictionless face transmits no tangential force (the ball contact between two particle lattices gave 0.15: its corrugation)"),
        Check::new(case, "energy error / body-force work", 0.0, free.energy_change / free.body_work, Bound::Absolute(0.005), energy_why),
    ];
    let mu = 0.3;
    let s = incline_run(mu);
    let case = "block on a 30° incline, μ = 0.3 (slides)";
    let a_exact = IN_G * (th.sin() - mu * th.cos());
    out.extend([
        Check::new(case, "a/(g (sin θ − μ cos θ))", 1.0, s.a / a_exact, Bound::Absolute(0.02), "Coulomb sliding: a = g (sin θ − μ cos θ); 2 %, twice the frictionless allowance: friction acts on the block's base while gravity acts on all of it, so the block shears and its vibration after the ramp is larger"),
        Check::new(case, "J_t/(μ J_n)", 1.0, s.jt_over_jn / mu, Bound::Absolute(0.02), "every sliding pair's friction is μ times its normal force, so the impulses are in the ratio μ; the pair normal is the bodies' surface normal (from the grid's mass gradient), so no geometric resistance adds to it; 2 % for the block's leading and trailing bottom particles (2 of the 10 along its base), whose pairs with the plate are partly balls pushing along the line of centres (contact.rs, pair_geometry)"),
        Check::new(case, "W_f/(μ m g cos θ s)", 1.0, s.friction / (mu * s.m * IN_G * th.cos() * s.slid), Bound::Absolute(0.01), "friction work booked in the window (−Σ F_f · Δx on the particles' displacements) against μ m g cos θ times the distance s the block's centre of mass slid; the plate's surface barely moves (its shear under the block's weight is static after the ramp)"),
        Check::new(case, "energy error / body-force work", 0.0, s.energy_change / s.body_work, Bound::Absolute(0.005), energy_why),
    ]);
    let mu = 0.8;
    let k = incline_run(mu);
    let case = "block on a 30° incline, μ = 0.8 > tan θ (sticks)";
    let pm = tonge_ramesh::Params::preset("pyrex").expect("preset");
    let (h_p, h_b) = (0.0015, 0.0025);
    let u_el =
        pm.density() * IN_G * th.sin() * (h_b * h_p + 0.5 * h_p * h_p + h_b * h_b / 3.0) / IN_SHEAR;
    out.extend([
        Check::new(case, "a/(g sin θ)", 0.0, k.a / (IN_G * th.sin()), Bound::Absolute(0.02), "μ > tan θ: the block stays put (a = 0); the negative control of the sliding case, with the same allowance"),
        Check::new(case, "slid / u_el", 0.0, k.slid / u_el, Bound::Absolute(1.0), "a held block moves only with the elastic shear of the plate and of itself under the tangential load: u_el = ρ g sin θ (H_b H_p + H_p²/2 + H_b²/3)/G for the centre of mass (1D columns, fixed base) is the static deflection, which the window sees at most the rest of and the ringing about; the frictionless block slides ~70 u_el in the same window"),
        Check::new(case, "J_t/(J_n tan θ)", 1.0, k.jt_over_jn / th.tan(), Bound::Absolute(0.02), "a sticking block is held: the plate's force balances its weight, J_t/J_n = tan θ (below μ); 2 % for the block's shear vibration"),
    ]);
    out
}

// ------------------------------------------------------------------------------------------
// Outflow.

/// An elastic basalt block moving at 500 m/s out of the grid through the free x_max face
/// (one cell thick in y and z with symmetric faces): mass, momentum and energy including what
/// left balance, and the particles that left are booked.
pub fn outflow() -> Vec<Check> {
    let case = "block leaving the grid through a free face";
    let h = 1.0e-3;
    let v = 500.0;
    let text = format!(
        "{grid}ppc = 8\n[boundary]\ny_min = \"symmetric\"\ny_max = \"symmetric\"\nz_min = \"symmetric\"\nz_max = \"symmetric\"\n[time]\nend = 24e-6\n{NO_VISCOSITY}{rock}{block}",
        grid = grid([0.0, 0.0, 0.0], [0.010, h, h], h),
        rock = elastic("rock", "basalt"),
        block = cuboid("block", "rock", [0.002, 0.0, 0.0], [0.007, h, h], &format!("velocity = {:?}", [v, 0.0, 0.0])),
    );
    let mut sim = sim(&text);
    let n0 = sim.particles.len();
    let m0: f64 = sim.particles.mass.iter().sum();
    let p0 = sim.balance.total_momentum()[0];
    let e0 = sim.balance.initial_total;
    let mut worst_e = 0.0f64;
    let mut worst_p = 0.0f64;
    while !sim.done() {
        sim.step().expect("step");
        worst_e = worst_e.max(sim.balance.energy_error().abs());
        worst_p = worst_p.max((sim.balance.total_momentum()[0] - p0).abs() / p0);
    }
    let p = &sim.particles;
    let left = (0..n0).filter(|&i| p.status[i] == Status::Left).count();
    let active: f64 = (0..n0)
        .filter(|&i| p.status[i] == Status::Active)
        .map(|i| p.mass[i])
        .sum();
    let f = &sim.balance.flows;
    vec![
        Check::new(case, "particles left / particles", 1.0, left as f64 / n0 as f64, Bound::Absolute(0.0), "at 500 m/s for 24 µs the block moves 12 mm: every particle crosses the face at x = 10 mm"),
        Check::new(case, "booked left − counted left", 0.0, f.left as f64 - left as f64, Bound::Absolute(0.0), "every particle that left is booked once"),
        Check::new(case, "(active + outflow mass − m0)/m0", 0.0, (active + f.outflow_mass - m0) / m0, Bound::Absolute(1e-14), "mass is carried, not made: round-off"),
        Check::new(case, "momentum error with outflow", 0.0, worst_p, Bound::Absolute(1e-10), "a free face exerts nothing: the momentum of the active particles plus what left is the initial one to round-off"),
        Check::new(case, "outflow energy / E0", 1.0, f.outflow_energy / e0, Bound::Absolute(1e-3), "the block moves rigidly (no stress): all of E0 = ½ m v² leaves with it; the truncated shape functions at the edge could put some of it into stress waves, which would stay behind"),
        Check::new(case, "largest |energy error|", 0.0, worst_e, Bound::Absolute(1e-3), "every joule is in the particles or in the outflow book"),
    ]
}

// ------------------------------------------------------------------------------------------
// Library cases.

/// Elastic Pyrex (damage off, linear EOS, no heating) in uniaxial strain F = diag(λ, 1, 1),
/// λ = 0.99, against the closed form of MODEL_SPEC §22.3 (c): σ11 = −K0 (1 − J) + G0 J^{−5/3}
/// (2/3)(λ² − 1) with J = λ (linear EOS: P0 = K0 η), σ22 = σ33 = −K0 (1 − J) − G0 J^{−5/3}
/// (1/3)(λ² − 1); and the basalt preset's uniaxial-stress strength at 1 1/s against the
/// paper's quasi-static 450 MPa.
pub fn library_cases() -> Vec<Check> {
    use tonge_ramesh::driver::{run_point, DriverOptions, Path as DrivePath};
    use tonge_ramesh::{Material, Params};
    let case = "library: elastic uniaxial strain (Pyrex, λ = 0.99)";
    let mut p = Params::preset("pyrex").unwrap();
    for (k, v) in [("damage_model", 0.0), ("eos_model", 0.0), ("heating", 0.0)] {
        p.set(k, v).unwrap();
    }
    let (k0, g0) = (
        p.density() * p.bulk_sound_speed().powi(2),
        p.shear_modulus(),
    );
    let m = Material::new(p).unwrap();
    let mut state = vec![0.0; m.state_len()];
    m.init_state(&mut state).unwrap();
    let lam: f64 = 0.99;
    let f0 = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    let mut f1 = f0;
    f1[0] = lam;
    let mut stress = [0.0; 6];
    m.update(1e-6, &f0, &f1, &mut stress, &mut state).unwrap();
    let shear = g0 * lam.powf(-5.0 / 3.0) * (lam * lam - 1.0);
    let s11 = -k0 * (1.0 - lam) + shear * 2.0 / 3.0;
    let s22 = -k0 * (1.0 - lam) - shear / 3.0;
    let why = "closed form, exact up to the round-off of the library's arithmetic: 1e-12 K0";
    let mut out = vec![
        Check::new(
            case,
            "σ11 [Pa]",
            s11,
            stress[0],
            Bound::Absolute(1e-12 * k0),
            why,
        ),
        Check::new(
            case,
            "σ22 [Pa]",
            s22,
            stress[1],
            Bound::Absolute(1e-12 * k0),
            why,
        ),
        Check::new(
            case,
            "σ33 [Pa]",
            s22,
            stress[2],
            Bound::Absolute(1e-12 * k0),
            why,
        ),
    ];
    let basalt = Material::new(Params::preset("basalt").unwrap()).unwrap();
    let r = run_point(
        &basalt,
        &DrivePath::UniaxialStress,
        &DriverOptions {
            rate: 1.0,
            ..Default::default()
        },
    )
    .expect("driver");
    out.push(Check::new(
        "library: basalt uniaxial-stress strength at 1 1/s (Table 1)",
        "peak −σ11 [MPa]",
        450.0,
        r.peak_stress_pa / 1e6,
        Bound::Relative(0.03),
        "the paper's quasi-static strength, about 450 MPa (Tonge & Ramesh §3.2), reached with the authors' own discretisation, which is not fully known (MODEL_SPEC, calibration targets); 3 %, as the library's test of the paper's strengths (tests/physics.rs) pins it",
    ));
    out
}

// ------------------------------------------------------------------------------------------
// Report.

/// A verification case: runs its scene and returns its checks.
pub type Case = fn() -> Vec<Check>;

/// Every case of the report with the test that asserts it: the host's (each seconds in
/// release) and the library's.
pub fn cases() -> Vec<(&'static str, Case)> {
    vec![
        ("host/tests/bar_vibration.rs", free_bar as Case),
        ("host/tests/interface_waves.rs", interface_waves),
        ("host/tests/plate_impact.rs", plate_impact),
        ("host/tests/collision.rs", disk_collision_musl),
        ("host/tests/collision.rs", disk_collision_usl),
        ("host/tests/collision.rs", three_disks),
        ("host/tests/contact_energy.rs", friction_slide),
        ("host/tests/incline.rs", incline),
        ("host/tests/hard_cases_host.rs", outflow),
        ("host/tests/verification_library.rs", library_cases),
    ]
}

/// Writes `verification.md` into `out`; returns its path and whether every check passed
/// (known defects still failing count as passing).
pub fn write(out: &Path) -> Result<(PathBuf, bool), String> {
    let mut md = String::new();
    writeln!(md, "# Verification\n").unwrap();
    writeln!(md, "Generated by `brittle report verification --out docs`; do not edit by hand. Each case runs the scene of the test named under its heading, with the same code (`host/reports/src/verification.rs`); that test asserts every row. Expected values are exact or published answers derived from the scene's and the library's parameters. A row marked *known defect* is the physics' answer the host does not give yet; its test asserts that it still fails, so that a fix turns it into a check.\n").unwrap();
    writeln!(md, "Longer checks run as tests and are not repeated here: the coarse 2.2 km/s impact (`host/tests/impact.rs`: energy balance with every sink booked within ±6 % over the run and ±3 % at the end, momentum to 1e-12, viscous work ≥ 0 at every step, damage fronts behind the P-wave), the elastic sphere's rebound and oblique Coulomb bound (`host/tests/contact_energy.rs`), and thread independence for 1, 2 and 3 threads of every particle array, every energy book and the impact measurements (`host/tests/thread_independence.rs`, bit for bit).\n").unwrap();
    let mut all = true;
    let mut heading = "";
    for (test, case) in cases() {
        for c in case() {
            if c.case != heading {
                heading = c.case;
                writeln!(md, "\n## {heading}\n\nTest: `{test}`.\n").unwrap();
                markdown::table_head(
                    &mut md,
                    &[
                        "quantity",
                        "expected",
                        "measured",
                        "tolerance",
                        "pass",
                        "why",
                    ],
                    "lrrlcl",
                );
            }
            all &= c.passes() == c.asserted;
            writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} |",
                c.quantity,
                sig(c.expected),
                sig(c.measured),
                c.tolerance(),
                match (c.asserted, c.passes()) {
                    (true, true) => "yes",
                    (true, false) => "**no**",
                    (false, false) => "no (known defect)",
                    (false, true) => "**yes (known defect fixed?)**",
                },
                c.why
            )
            .unwrap();
        }
    }
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let path = out.join("verification.md");
    std::fs::write(&path, md).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok((path, all))
}

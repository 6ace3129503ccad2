//! The quick examples of `brittle run --example NAME` (`--list-examples`): small scenes in
//! `scenes/examples/NAME.toml`, embedded in the binary, each of which runs in seconds and ends
//! by comparing what it measured with the exact answer of the physics it shows. The
//! comparison is a [`RunObserver`] ([`Demo`]); its checks go into `summary.json` under
//! `example` and are printed at the end of the run.

use std::path::Path;

use serde::Serialize;

use crate::impact::ImpactTracker;
use crate::input::scene::{self, Geometry, Scene};
use crate::input::Simulation;
use crate::measure::{momentum_and_mass, ZeroCrossings};
use crate::run::RunObserver;

/// What an example demonstrates (which measurement its [`Demo`] makes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shows {
    /// Rankine–Hugoniot jump of a symmetric plate impact.
    Hugoniot,
    /// Period 2L/c_L of a free–free bar.
    BarPeriod,
    /// Energy, momentum and restitution of an elastic collision.
    Bounce,
    /// Crater, failed zone and damage front of an impact.
    Crater,
}

/// A built-in example scene.
#[derive(Clone, Copy, Debug)]
pub struct Example {
    /// Name of `--example NAME` (and of the file `scenes/examples/NAME.toml`).
    pub name: &'static str,
    /// One line: what it shows.
    pub description: &'static str,
    /// The scene (TOML).
    pub scene: &'static str,
    /// What its [`Demo`] measures.
    pub shows: Shows,
}

/// The examples, in the order `--list-examples` prints them.
pub const EXAMPLES: [Example; 4] = [
    Example {
        name: "plate-impact",
        description: "Pyrex plates at 1 km/s in uniaxial strain: shock speed, particle velocity and pressure against the Hugoniot jump",
        scene: include_str!("../../../scenes/examples/plate-impact.toml"),
        shows: Shows::Hugoniot,
    },
    Example {
        name: "free-bar",
        description: "a free-free elastic basalt bar: its vibration period against 2L/c_L",
        scene: include_str!("../../../scenes/examples/free-bar.toml"),
        shows: Shows::BarPeriod,
    },
    Example {
        name: "sphere-bounce",
        description: "an elastic Pyrex sphere hits an equal one at rest: energy, momentum and restitution before and after",
        scene: include_str!("../../../scenes/examples/sphere-bounce.toml"),
        shows: Shows::Bounce,
    },
    Example {
        name: "small-crater",
        description: "a Pyrex sphere (radius 1.25 mm) at 2 km/s on a Pyrex block, full model: crater, failed zone and damage front",
        scene: include_str!("../../../scenes/examples/small-crater.toml"),
        shows: Shows::Crater,
    },
];

/// The names of the examples, comma-separated.
pub fn names() -> String {
    EXAMPLES.map(|e| e.name).join(", ")
}

/// The example `name`; the error lists the valid names.
pub fn find(name: &str) -> Result<&'static Example, String> {
    EXAMPLES.iter().find(|e| e.name == name).ok_or_else(|| {
        format!(
            "--example {name}: no such example; expected one of {}",
            names()
        )
    })
}

/// The `--list-examples` text: one line per example, its name and what it shows.
pub fn listing() -> String {
    let width = EXAMPLES.iter().map(|e| e.name.len()).max().unwrap_or(0);
    EXAMPLES
        .iter()
        .map(|e| format!("{:width$}  {}\n", e.name, e.description))
        .collect()
}

impl Example {
    /// The example's scene with the `--set` overrides applied.
    pub fn load(&self, sets: &[String]) -> Result<Scene, String> {
        scene::load(
            self.scene,
            &format!("example {}", self.name),
            Path::new("."),
            sets,
        )
    }
}

/// One comparison of an example: a measured value and, where the physics gives one, the
/// exact value it should have.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Check {
    /// What is measured, e.g. `particle velocity u_p`.
    pub quantity: String,
    /// Unit (SI; `-` for none).
    pub unit: String,
    /// Measured value (null in JSON when it could not be measured).
    pub measured: Option<f64>,
    /// The exact value (null when the physics gives none).
    pub exact: Option<f64>,
    /// Where the exact value comes from, e.g. `V/2`.
    pub formula: String,
    /// (measured − exact)/exact (null without both).
    pub relative_error: Option<f64>,
}

impl Check {
    fn new(
        quantity: &str,
        unit: &str,
        measured: Option<f64>,
        exact: Option<f64>,
        formula: &str,
    ) -> Check {
        let relative_error = match (measured, exact) {
            (Some(m), Some(e)) if e != 0.0 => Some((m - e) / e),
            _ => None,
        };
        Check {
            quantity: quantity.into(),
            unit: unit.into(),
            measured,
            exact,
            formula: formula.into(),
            relative_error,
        }
    }

    /// One line of the end-of-run text.
    pub fn line(&self) -> String {
        // a number without a unit is printed bare
        let unit = match self.unit.as_str() {
            "-" | "" => String::new(),
            u => format!(" {u}"),
        };
        let m = self
            .measured
            .map_or("not measured".to_string(), |m| format!("{m:.5e}"));
        match (self.exact, self.relative_error) {
            (Some(e), Some(r)) => format!(
                "{}: measured {m}{}, exact {e:.5e} ({}), error {:+.2} %",
                self.quantity,
                unit,
                self.formula,
                100.0 * r
            ),
            (Some(e), None) => format!(
                "{}: measured {m}{}, exact {e:.5e} ({})",
                self.quantity, unit, self.formula
            ),
            _ => format!(
                "{}: {m}{}{}",
                self.quantity,
                unit,
                if self.formula.is_empty() {
                    String::new()
                } else {
                    format!(" ({})", self.formula)
                }
            ),
        }
    }
}

/// The index of the body named `name`.
fn body(scene: &Scene, name: &str) -> Result<usize, String> {
    scene
        .bodies
        .iter()
        .position(|b| b.name == name)
        .ok_or_else(|| format!("this example needs a body named `{name}`"))
}

/// Momentum and mass of the active particles of body `b`.
fn body_momentum(sim: &Simulation, b: usize) -> ([f64; 3], f64) {
    momentum_and_mass(sim, |i| sim.particles.body[i] as usize == b)
}

/// Plate impact (flyer and target of one material, flyer moving along +x): the target, the
/// data of the exact jump and the shock position at the first measuring time.
#[derive(Debug)]
struct Plates {
    target: usize,
    /// Flyer speed V \[m/s\].
    speed: f64,
    /// rho0 \[kg/m^3\], C0 \[m/s\], S [-] of the target.
    hugoniot: (f64, f64, f64),
    /// Impact face (the target's lower x) \[m\].
    face: f64,
    /// First measuring time \[s\] and the shock position then.
    first: (f64, Option<(f64, f64)>),
}

impl Plates {
    /// The shock position: the largest x of a target particle faster than u_p/2 = V/4.
    fn front(&self, sim: &Simulation) -> f64 {
        let p = &sim.particles;
        (0..p.len())
            .filter(|&i| p.body[i] as usize == self.target && p.v[i][0] > self.speed / 4.0)
            .map(|i| p.x[i][0])
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Mean x-velocity and mean pressure of the target particles with a < x < b.
    fn plateau(&self, sim: &Simulation, a: f64, b: f64) -> Option<(f64, f64)> {
        let p = &sim.particles;
        let (mut n, mut u, mut pr) = (0usize, 0.0, 0.0);
        for i in 0..p.len() {
            let x = p.x[i][0];
            if p.body[i] as usize == self.target && x > a && x < b {
                let s = p.stress[i];
                n += 1;
                u += p.v[i][0];
                pr += -(s[0] + s[1] + s[2]) / 3.0;
            }
        }
        (n > 0).then(|| (u / n as f64, pr / n as f64))
    }

    fn checks(&self, sim: &Simulation) -> Vec<Check> {
        let (rho0, c0, s) = self.hugoniot;
        // Symmetric impact: u_p = V/2. The linear Hugoniot U_s = C0 + S u_p (MODEL_SPEC §3.1)
        // and p_H = rho0 U_s^2 eta (MODEL_SPEC (3.3)) with the jump's eta = u_p/U_s:
        // P = rho0 U_s u_p.
        let up = self.speed / 2.0;
        let us = c0 + s * up;
        let p_h = rho0 * us * up;
        let h = sim.scene.solver.cell_size;
        let x2 = self.front(sim);
        let speed = self
            .first
            .1
            .map(|(t1, x1)| (x2 - x1) / (sim.time - t1))
            .filter(|v| v.is_finite() && *v > 0.0);
        // the shocked plateau: 4 cells behind the impact face to 6 cells behind the shock
        let plateau = self.plateau(sim, self.face + 4.0 * h, x2 - 6.0 * h);
        vec![
            Check::new(
                "particle velocity u_p",
                "m/s",
                plateau.map(|p| p.0),
                Some(up),
                "V/2",
            ),
            Check::new("shock speed U_s", "m/s", speed, Some(us), "C0 + S V/2"),
            Check::new(
                "pressure P",
                "Pa",
                plateau.map(|p| p.1),
                Some(p_h),
                "rho0 (C0 + S V/2) V/2",
            ),
        ]
    }
}

/// Free bar: the left half's body, the period and the zero crossings of its momentum.
#[derive(Debug)]
struct Bar {
    left: usize,
    /// Analytic period 2L/c_L \[s\].
    period: f64,
    crossings: ZeroCrossings,
}

impl Bar {
    fn observe(&mut self, sim: &Simulation) {
        self.crossings
            .sample(sim.time, body_momentum(sim, self.left).0[0]);
    }

    fn checks(&self) -> Vec<Check> {
        let t = self.period;
        let crossings = &self.crossings.times;
        let measured = (crossings.len() >= 3).then(|| crossings[2] - crossings[0]);
        vec![
            // d'Alembert: the left half's momentum crosses zero at T/4, 3T/4, 5T/4.
            Check::new(
                "period (5T/4 - T/4 crossings)",
                "s",
                measured,
                Some(t),
                "2L/c_L",
            ),
            Check::new(
                "first zero crossing",
                "s",
                crossings.first().copied(),
                Some(t / 4.0),
                "T/4",
            ),
        ]
    }
}

/// Two-body collision: the bodies, their initial centre-of-mass velocities and momentum, and
/// the axis of approach.
#[derive(Debug)]
struct Bounce {
    bodies: [usize; 2],
    /// Velocity of each body's centre of mass at the start [m/s].
    v0: [[f64; 3]; 2],
    /// Momentum of both at the start [kg m/s].
    p0: [f64; 3],
    /// Axis of the approach.
    axis: usize,
}

impl Bounce {
    fn velocities(&self, sim: &Simulation) -> ([[f64; 3]; 2], [f64; 3]) {
        let mut v = [[0.0; 3]; 2];
        let mut total = [0.0; 3];
        for (k, &b) in self.bodies.iter().enumerate() {
            let (p, m) = body_momentum(sim, b);
            for d in 0..3 {
                v[k][d] = p[d] / m;
                total[d] += p[d];
            }
        }
        (v, total)
    }

    fn checks(&self, sim: &Simulation) -> Vec<Check> {
        let a = self.axis;
        let (v, p) = self.velocities(sim);
        let masses = self.bodies.map(|b| body_momentum(sim, b).1);
        let b = &sim.balance;
        let e0 = b.initial_total;
        let held = b.kinetic + b.internal;
        // Energy of the bodies' centre-of-mass motion; the rest of what they hold rings in them.
        let translation: f64 = (0..2)
            .map(|k| 0.5 * masses[k] * v[k].iter().map(|x| x * x).sum::<f64>())
            .sum();
        let vibration = held - translation;
        let approach = self.v0[0][a] - self.v0[1][a];
        let separation = v[1][a] - v[0][a];
        // Relative kinetic energy mu v^2/2 of the approach (mu the reduced mass): with energy
        // and momentum conserved, e^2 = 1 - E_vib/(mu v^2/2).
        let mu = masses[0] * masses[1] / (masses[0] + masses[1]);
        let relative = 0.5 * mu * approach * approach;
        let separated = sim.contact_sums.pairs == 0;
        vec![
            Check::new(
                "energy the bodies hold, (kinetic + internal)/E0",
                "-",
                Some(held / e0),
                Some(1.0),
                "elastic: nothing dissipates",
            ),
            Check::new(
                "momentum along the line of centres, after/before",
                "-",
                Some(p[a] / self.p0[a]),
                Some(1.0),
                "equal and opposite pair forces",
            ),
            Check::new(
                "vibration energy left in the spheres, E_vib/E0",
                "-",
                Some(vibration / e0),
                None,
                "0 for a quasi-static collision",
            ),
            Check::new(
                "coefficient of restitution e",
                "-",
                separated.then_some(separation / approach),
                Some((1.0 - vibration / relative).max(0.0).sqrt()),
                "sqrt(1 - E_vib/(mu v^2/2)); 1 without vibration",
            ),
            Check::new(
                "energy error of the balance",
                "-",
                Some(b.energy_error()),
                None,
                "every sink booked",
            ),
        ]
    }
}

/// The measurement an example makes.
#[derive(Debug)]
enum State {
    Plates(Plates),
    Bar(Bar),
    Bounce(Bounce),
    /// Its own impact tracker, measured once at the end.
    Crater(Option<Box<ImpactTracker>>),
}

/// The observer of an example run: measures what the example shows and compares it with the
/// exact answer at the end ([`Demo::checks`]).
#[derive(Debug)]
pub struct Demo {
    name: &'static str,
    state: State,
    checks: Vec<Check>,
}

impl Demo {
    /// The demo of `example` on `sim` (built from its scene, possibly with overrides).
    pub fn new(example: &Example, sim: &Simulation) -> Result<Demo, String> {
        let scene = &sim.scene;
        let material = |b: usize| sim.materials[scene.bodies[b].material].params().clone();
        let state = match example.shows {
            Shows::Hugoniot => {
                let (flyer, target) = (body(scene, "flyer")?, body(scene, "target")?);
                let p = material(target);
                let face = scene.bodies[target].geometry.bounds().0[0];
                State::Plates(Plates {
                    target,
                    speed: scene.bodies[flyer].velocity[0],
                    hugoniot: (p.density(), p.bulk_sound_speed(), p.hugoniot_slope()),
                    face,
                    first: (0.4 * scene.solver.end_time, None),
                })
            }
            Shows::BarPeriod => {
                let (left, right) = (body(scene, "left")?, body(scene, "right")?);
                let (lo, _) = scene.bodies[left].geometry.bounds();
                let (_, hi) = scene.bodies[right].geometry.bounds();
                // c_L = sqrt((K0 + 4/3 G0)/rho0), K0 = rho0 C0^2 (MODEL_SPEC §0.3)
                let c = sim.materials[scene.bodies[left].material].reference_wave_speed();
                State::Bar(Bar {
                    left,
                    period: 2.0 * (hi[0] - lo[0]) / c,
                    crossings: ZeroCrossings::default(),
                })
            }
            Shows::Bounce => {
                let bodies = [body(scene, "lower")?, body(scene, "upper")?];
                let centre = |b: usize| match scene.bodies[b].geometry {
                    Geometry::Sphere { center, .. } => center,
                    Geometry::Box { min, max } => std::array::from_fn(|d| 0.5 * (min[d] + max[d])),
                };
                let (c0, c1) = (centre(bodies[0]), centre(bodies[1]));
                let axis = (0..3)
                    .max_by(|&i, &j| (c1[i] - c0[i]).abs().total_cmp(&(c1[j] - c0[j]).abs()))
                    .unwrap_or(2);
                let mut demo = Bounce {
                    bodies,
                    v0: [[0.0; 3]; 2],
                    p0: [0.0; 3],
                    axis,
                };
                (demo.v0, demo.p0) = demo.velocities(sim);
                State::Bounce(demo)
            }
            Shows::Crater => State::Crater(None),
        };
        Ok(Demo {
            name: example.name,
            state,
            checks: Vec::new(),
        })
    }

    /// The comparisons made at the end of the run (empty before it).
    pub fn checks(&self) -> &[Check] {
        &self.checks
    }

    /// The end-of-run text: one line per check.
    pub fn report(&self) -> String {
        let mut s = format!("example {}:\n", self.name);
        for c in &self.checks {
            s.push_str("  ");
            s.push_str(&c.line());
            s.push('\n');
        }
        s
    }
}

impl RunObserver for Demo {
    fn on_start(&mut self, sim: &Simulation) {
        match &mut self.state {
            State::Crater(t) => *t = ImpactTracker::new(sim).map(Box::new),
            State::Bar(b) => b.observe(sim),
            _ => {}
        }
    }

    fn on_step(&mut self, sim: &Simulation) {
        match &mut self.state {
            State::Plates(p) if p.first.1.is_none() && sim.time >= p.first.0 => {
                p.first.1 = Some((sim.time, p.front(sim)));
            }
            State::Bar(b) => b.observe(sim),
            _ => {}
        }
    }

    fn finish(&mut self, sim: &Simulation) -> Vec<String> {
        self.checks = match &mut self.state {
            State::Plates(p) => p.checks(sim),
            State::Bar(b) => b.checks(),
            State::Bounce(b) => b.checks(sim),
            State::Crater(t) => crater_checks(t.as_deref_mut(), sim),
        };
        Vec::new()
    }

    fn write(&mut self, _sim: &Simulation, _dir: &Path) -> Result<serde_json::Value, String> {
        Ok(serde_json::json!({
            "example": { "name": self.name, "checks": self.checks }
        }))
    }
}

/// The crater, failed zone and damage front at the end, measured by `tracker`.
fn crater_checks(tracker: Option<&mut ImpactTracker>, sim: &Simulation) -> Vec<Check> {
    let Some(t) = tracker else {
        return vec![Check::new(
            "crater",
            "m",
            None,
            None,
            "the scene has no [impact] table",
        )];
    };
    t.measure(sim);
    let Some(r) = t.last() else { return Vec::new() };
    let radius = t.spec.geometry.projectile_radius;
    // the reported target material: glass when the scene names one, else basalt
    let glass = t.spec.glass.is_some();
    let (zone_depth, zone_radius, front) = if glass {
        (r.zone.depth_glass, r.zone.radius_glass, r.front_glass)
    } else {
        (r.zone.depth_basalt, r.zone.radius_basalt, r.front_basalt)
    };
    vec![
        Check::new("projectile radius", "m", Some(radius), None, "for scale"),
        Check::new(
            "crater depth",
            "m",
            Some(r.crater.depth),
            None,
            "open hole on the axis",
        ),
        Check::new(
            "crater opening diameter",
            "m",
            Some(r.crater.diameter),
            None,
            "at the original top face",
        ),
        Check::new(
            "failed zone depth",
            "m",
            Some(zone_depth),
            None,
            "failed points connected to the impact site",
        ),
        Check::new(
            "failed zone radius",
            "m",
            Some(zone_radius),
            None,
            "from the impact point",
        ),
        Check::new(
            "damage front",
            "m",
            Some(front),
            None,
            "farthest point with D >= the damage threshold",
        ),
        Check::new(
            "failed target particles",
            "-",
            Some(r.zone.particles as f64),
            None,
            "",
        ),
    ]
}

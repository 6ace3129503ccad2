//! The simulation: state of a run and the explicit update-stress-last step.
//!
//! ```text
//! step(dt):  P2G (mass, momentum, internal force, contact forces)  ->  grid update (v, v*,
//!            faces)  ->  G2P (velocity, position, L, F, viscosity)  ->  material update
//!            (library batch)  ->  sums, balances, next dt  ->  pair contact at the new
//!            positions (forces for the next step, contact potential for the balance)
//! MUSL:      G2P splits into velocity pass -> momentum re-map (P2G) -> grid velocities ->
//!            deformation pass (L, F, viscosity, positions)
//! ```

use std::time::Instant;

use tonge_ramesh::numfmt::plain_sig;
use tonge_ramesh::Material;

use crate::solver::config::{Scheme, SolverConfig};

use crate::solver::balance::{Balance, Partial};
use crate::solver::constitutive::{update_materials, MatCtx};
use crate::solver::contact::{ContactSums, PairContact};
use crate::solver::g2p::{grid_to_particles, project_velocity, xpic_velocity, G2pConfig, Pass};
use crate::solver::grid::{Face, Grid, Nodes};
use crate::solver::grid_update::{grid_update, next_dt};
use crate::solver::p2g::{particles_to_grid, scatter_point_forces};
use crate::solver::particles::Particles;
use crate::solver::scratch::{default_chunk_size, make_chunks, Chunk};
use crate::solver::shape::ShapeKind;
use crate::solver::timing::process_cpu_seconds;
pub use crate::solver::timing::Timings;

/// A running simulation. `S` is the caller's description of the run (the scene layer keeps
/// the scene it was built from there); the solver never reads it.
#[derive(Clone)]
pub struct Simulation<S = ()> {
    /// The caller's description of the run, opaque to the solver.
    pub scene: S,
    /// What the solver needs to know about the run.
    pub config: SolverConfig,
    /// Grid geometry.
    pub grid: Grid,
    /// Nodal arrays.
    pub nodes: Nodes,
    /// XPIC nodal arrays (with `solver.xpic` and a PIC fraction > 0).
    pub xnodes: Option<Nodes>,
    /// Particles.
    pub particles: Particles,
    /// Library materials, in scene order.
    pub materials: Vec<Material>,
    /// Their retry twins (a larger evaluation budget; materials with damage only).
    retry_materials: Vec<Option<Material>>,
    /// P2G / update chunks.
    pub chunks: Vec<Chunk>,
    bounds: Vec<(usize, usize, usize)>,
    /// Simulated time \[s\].
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Time step of the next step \[s\].
    pub dt: f64,
    /// Time step of the last step \[s\].
    pub last_dt: f64,
    /// Energy and momentum balances.
    pub balance: Balance,
    /// Sums of the last step.
    pub last: Partial,
    /// Wall time per phase.
    pub timings: Timings,
    /// Particle updates performed (active particles summed over steps).
    pub particle_steps: u64,
    /// Pair contact between velocity fields (None with one field).
    pub contact: Option<PairContact>,
    /// What the last contact pass found.
    pub contact_sums: ContactSums,
    /// Pairs stopped by the contact's deep-penetration guard, cumulative.
    pub guard_firings: u64,
    /// Largest overlap −g/(r_p + r_q) of a contact pair seen.
    pub max_contact_overlap: f64,
    /// Active particles.
    pub active: usize,
    mass_eps: f64,
    g2p: G2pConfig,
    max_reference_speed: f64,
    /// Warnings met while building (unused properties, empty bodies) and running (the
    /// first erosions).
    pub warnings: Vec<String>,
    erosion_notes: usize,
    /// The library's exact shortcuts are in use (the default; see [`Self::set_exact_shortcuts`]).
    pub exact_shortcuts: bool,
}

/// Erosions reported individually (the summary counts all).
const MAX_EROSION_NOTES: usize = 10;

/// Error of a run: a message naming what went wrong and where.
pub type SimError = String;

impl<S> Simulation<S> {
    /// Builds the grid from `config`, takes the seeded `particles` and the library
    /// `materials` (in material order) and performs the initial (dt = 0) update. `warnings`
    /// are the ones met while building (unused properties, empty bodies).
    pub fn from_parts(
        config: SolverConfig,
        materials: Vec<Material>,
        particles: Particles,
        warnings: Vec<String>,
        scene: S,
    ) -> Result<Self, SimError> {
        let t0 = Instant::now();
        let grid = Grid::new(config.origin, config.cell_size, config.ncell, config.faces);
        let chunk = config
            .chunk
            .unwrap_or_else(|| default_chunk_size(particles.len()));
        let chunks = make_chunks(&particles, chunk);
        let bounds = chunks.iter().map(|c| (c.start, c.end, c.block)).collect();
        let nodes = Nodes::new(grid.num_nodes(), config.fields);
        let xnodes = (config.xpic && config.pic_fraction > 0.0)
            .then(|| Nodes::new(grid.num_nodes(), config.fields));
        let min_mass = particles.mass.iter().cloned().fold(f64::INFINITY, f64::min);
        let any_fixed = config.faces.iter().flatten().any(|f| *f == Face::Fixed);
        let free_axes =
            [0, 1, 2].map(|d| !any_fixed && config.faces[d].iter().all(|f| *f == Face::Free));
        let max_reference_speed = materials
            .iter()
            .map(|m| m.reference_wave_speed())
            .fold(0.0, f64::max);
        let g2p = G2pConfig {
            pic_fraction: config.pic_fraction,
            viscosity: config.viscosity,
            cpgimp_l0: (config.shape == ShapeKind::Cpgimp).then(|| 0.5 / config.per_axis as f64),
        };
        let retry_materials = materials
            .iter()
            .map(crate::solver::constitutive::retry_material)
            .collect();
        // reference P-wave modulus M = ρ0 c_L² = K0 + 4/3 G0 of each material (contact stiffness)
        let moduli = materials
            .iter()
            .map(|m| m.params().density() * m.reference_wave_speed().powi(2))
            .collect();
        let contact = PairContact::new(config.contact, &grid, &particles, config.fields, moduli);
        let mut sim = Simulation {
            grid,
            nodes,
            xnodes,
            particles,
            materials,
            retry_materials,
            chunks,
            bounds,
            time: 0.0,
            steps: 0,
            dt: 0.0,
            last_dt: 0.0,
            balance: Balance::new(&Partial::default(), 0.0, 0.0, free_axes),
            last: Partial::default(),
            timings: Timings::default(),
            particle_steps: 0,
            contact,
            contact_sums: ContactSums::default(),
            guard_firings: 0,
            max_contact_overlap: 0.0,
            active: 0,
            // nodes lighter than this get no velocity (see `grid_update`)
            mass_eps: 1e-24 * min_mass,
            g2p,
            max_reference_speed,
            warnings,
            erosion_notes: 0,
            exact_shortcuts: true,
            config,
            scene,
        };
        sim.refresh()?;
        sim.timings.setup = t0.elapsed().as_secs_f64();
        Ok(sim)
    }

    /// Recomputes stresses and step reports from the current F and state with a dt = 0
    /// update, restarts the balances and the time step. Use after editing particles.
    pub fn refresh(&mut self) -> Result<(), SimError> {
        self.particles.f_prev.copy_from_slice(&self.particles.f);
        self.active = self.particles.active();
        self.particles.q_work.iter_mut().for_each(|w| *w = 0.0);
        for c in &mut self.chunks {
            c.partial = Partial::default();
        }
        self.material_update(0.0)?;
        let p = self.sum_partials();
        let total_mass: f64 = self.particles.mass.iter().sum();
        let vmax = self
            .particles
            .v
            .iter()
            .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
            .fold(0.0, f64::max);
        self.balance = Balance::new(&p, total_mass, vmax, self.balance.free_axes);
        self.last = p;
        self.dt = self.compute_dt(&p, 0.0);
        self.contact_pass();
        self.balance.restart_total();
        Ok(())
    }

    /// Switches the library's exact shortcuts on or off for every material. They change no
    /// result (`tests/shortcut.rs` of the library); off is a measurement switch, to time what
    /// they save (`brittle run --no-shortcuts`).
    pub fn set_exact_shortcuts(&mut self, on: bool) {
        self.exact_shortcuts = on;
        for m in &mut self.materials {
            *m = m.clone().with_shortcuts(on);
        }
        for m in self.retry_materials.iter_mut().flatten() {
            *m = m.clone().with_shortcuts(on);
        }
    }

    /// True when the end time or the step limit is reached.
    pub fn done(&self) -> bool {
        self.time >= self.config.end_time * (1.0 - 1e-12)
            || self.config.max_steps.is_some_and(|n| self.steps >= n)
    }

    /// One explicit step of length `self.dt`: P2G, grid update (with the contact forces and
    /// the faces), G2P, material update; then the sums, the next dt and the pair contact at
    /// the new positions (forces for the next step).
    pub fn step(&mut self) -> Result<(), SimError> {
        let dt = self.dt;
        self.particle_steps += self.active as u64;
        self.timed(|t| &mut t.p2g, |s| s.p2g::<true>());
        self.timed(|t| &mut t.contact, |s| s.scatter_contact_forces());
        self.timed(|t| &mut t.grid, |s| s.grid_update(dt));
        self.timed(|t| &mut t.xpic, |s| s.xpic());
        match self.config.scheme {
            Scheme::Usl => self.timed(|t| &mut t.g2p, |s| s.g2p(dt, Pass::Full)),
            Scheme::Musl => {
                self.timed(|t| &mut t.g2p, |s| s.g2p(dt, Pass::Velocity));
                self.timed(|t| &mut t.p2g, |s| s.p2g::<false>());
                self.timed(|t| &mut t.grid, |s| s.grid_update(0.0));
                self.timed(|t| &mut t.g2p, |s| s.g2p(dt, Pass::Deformation));
            }
        }
        let cpu = process_cpu_seconds();
        self.timed(|t| &mut t.material, |s| s.material_update(dt))?;
        self.timings.material_cpu += process_cpu_seconds() - cpu;
        self.finish_step(dt);
        self.timed(|t| &mut t.contact, |s| s.contact_pass());
        Ok(())
    }

    /// Runs one phase and adds its wall time to the slot `slot` of [`Self::timings`].
    fn timed<R>(
        &mut self,
        slot: fn(&mut Timings) -> &mut f64,
        phase: impl FnOnce(&mut Self) -> R,
    ) -> R {
        let t = Instant::now();
        let r = phase(self);
        *slot(&mut self.timings) += t.elapsed().as_secs_f64();
        r
    }

    /// Mass, momentum and (with `FORCES`) internal force of the particles on the grid:
    /// the step's P2G, or without forces the MUSL re-map of the updated particle momenta.
    fn p2g<const FORCES: bool>(&mut self) {
        let p = &self.particles;
        particles_to_grid::<FORCES>(&self.grid, p, &p.v, &mut self.chunks, &mut self.nodes);
    }

    /// The pair-contact forces of the last contact pass onto the grid.
    fn scatter_contact_forces(&mut self) {
        if let Some(c) = &self.contact {
            scatter_point_forces(&self.grid, &self.particles, &c.forces, &mut self.nodes);
        }
    }

    fn grid_update(&mut self, dt: f64) {
        let g = self.gravity_at(self.time + 0.5 * dt);
        let book = grid_update(&self.grid, &mut self.nodes, dt, self.mass_eps, g);
        self.balance.book_body_force(&book);
    }

    /// The body force at time `t` (`loads.gravity`, raised linearly over `loads.gravity_ramp`).
    pub fn gravity_at(&self, t: f64) -> [f64; 3] {
        let ramp = self.config.gravity_ramp;
        let s = if ramp > 0.0 { (t / ramp).min(1.0) } else { 1.0 };
        self.config.gravity.map(|g| g * s)
    }

    fn g2p(&mut self, dt: f64, pass: Pass) {
        let views = self.particles.views(&self.bounds);
        let xpic = self.xnodes.as_ref();
        grid_to_particles(
            &self.grid,
            &self.nodes,
            views,
            &mut self.chunks,
            &self.g2p,
            dt,
            pass,
            xpic,
        );
    }

    /// XPIC(2) smoothing of the start-of-step grid velocities (only with `solver.xpic`).
    fn xpic(&mut self) {
        let Some(mut xn) = self.xnodes.take() else {
            return;
        };
        let views = self.particles.views(&self.bounds);
        project_velocity(&self.grid, &self.nodes, views, &self.chunks);
        let p = &self.particles;
        particles_to_grid::<false>(&self.grid, p, &p.u, &mut self.chunks, &mut xn);
        grid_update(&self.grid, &mut xn, 0.0, self.mass_eps, [0.0; 3]);
        xpic_velocity(&self.nodes, &mut xn);
        self.xnodes = Some(xn);
    }

    fn material_update(&mut self, dt: f64) -> Result<(), SimError> {
        let ctx: Vec<MatCtx<'_>> = self
            .particles
            .blocks
            .iter()
            .map(|b| {
                MatCtx::new(
                    &self.materials[b.material],
                    self.retry_materials[b.material].as_ref(),
                )
            })
            .collect();
        let views = self.particles.views(&self.bounds);
        let policy = self.config.on_material_error;
        let r = update_materials(views, &mut self.chunks, &ctx, policy, dt);
        for c in &self.chunks {
            if let Some((p, msg)) = &c.eroded_note {
                if self.erosion_notes < MAX_EROSION_NOTES {
                    let body = &self.config.body_names[self.particles.body[*p] as usize];
                    let x = self.particles.x[*p];
                    self.warnings.push(format!(
                        "warning: eroded particle {p} (body {body}) at x = [{}, {}, {}] m, t = {} s: {msg}",
                        plain_sig(x[0], 5),
                        plain_sig(x[1], 5),
                        plain_sig(x[2], 5),
                        plain_sig(self.time, 5)
                    ));
                    eprintln!("{}", self.warnings.last().expect("just pushed"));
                }
                self.erosion_notes += 1;
            }
        }
        r.map_err(|f| {
            let p = f.particle;
            let body = &self.config.body_names[self.particles.body[p] as usize];
            let mat = &self.config.material_names[self.particles.material[p] as usize];
            let x = self.particles.x[p];
            format!(
                "material update failed at particle {p} (body {}, material {mat}) at x = [{}, {}, {}] m, t = {} s, dt = {} s, after sub-stepping: {} (set solver.on_material_error = \"erode\" to remove such particles instead)",
                body,
                plain_sig(x[0], 7),
                plain_sig(x[1], 7),
                plain_sig(x[2], 7),
                plain_sig(self.time, 7),
                plain_sig(dt, 4),
                f.error
            )
        })
    }

    fn sum_partials(&self) -> Partial {
        let mut p = Partial::default();
        for c in &self.chunks {
            p.add(&c.partial);
        }
        p
    }

    /// The next step: the free step, capped by the contact's limit while it is engaged.
    fn compute_dt(&self, p: &Partial, dt_last: f64) -> f64 {
        let contact_dt = self.contact.as_ref().map_or(f64::INFINITY, |c| c.max_dt());
        self.free_dt(p, dt_last).min(contact_dt)
    }

    /// The step without the contact's limit: CFL, step-cut requests, time left.
    fn free_dt(&self, p: &Partial, dt_last: f64) -> f64 {
        let speed = if p.max_speed > 0.0 {
            p.max_speed
        } else {
            self.max_reference_speed
        };
        next_dt(
            self.config.cfl,
            self.grid.h,
            speed,
            p.min_pnewdt,
            dt_last,
            self.config.end_time - self.time,
        )
    }

    /// Pair contact at the current positions: forces for the next step (of length `self.dt`),
    /// the contact potential and the guard's loss in the balance.
    fn contact_pass(&mut self) {
        let free_dt = self.free_dt(&self.last, self.last_dt);
        let Some(c) = &mut self.contact else { return };
        let sums = c.update(
            &self.grid,
            &self.nodes,
            &mut self.particles,
            self.dt,
            free_dt,
        );
        // a pair that came within a cell of touching in this step: the limit from now on (the
        // friction impulses found for the longer step only shrink with the step)
        self.dt = self.dt.min(c.max_dt());
        self.balance.book_contact(&sums);
        self.guard_firings += sums.guard_firings as u64;
        self.max_contact_overlap = self.max_contact_overlap.max(sums.max_overlap);
        self.contact_sums = sums;
    }

    fn finish_step(&mut self, dt: f64) {
        let p = self.sum_partials();
        self.balance.step(&p);
        self.active -= p.flows.left + p.flows.eroded;
        self.last = p;
        self.time += dt;
        self.steps += 1;
        self.last_dt = dt;
        self.dt = self.compute_dt(&p, dt);
    }
}

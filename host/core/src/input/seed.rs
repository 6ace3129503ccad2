//! Particle seeding: each cell holds n³ particles at the centres of its n³ sub-cells; a lattice
//! point belongs to the first body (in scene order) whose geometry contains it. Particles are
//! then grouped by velocity field and, inside a field, by material (see `particles`).

use tonge_ramesh::Material;

use crate::input::scene::{Body, Scene};
use crate::solver::particles::{MaterialBlock, Needs, Particles, Status};

const IDENTITY: [f64; 9] = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];

/// Seeds the particles of `scene` for the built `materials` (same order as the scene's).
/// The optional arrays are allocated only when the scene needs them ([`Needs::of`]).
/// Returns the particles and warnings (bodies with no particles).
pub fn seed(scene: &Scene, materials: &[Material]) -> Result<(Particles, Vec<String>), String> {
    let lattice = Lattice::of(scene);
    let (lists, warnings) = claim_points(scene, &lattice);
    check_particle_count(scene, &lists)?;
    let p = fill_particles(scene, materials, &lattice, &lists)?;
    Ok((p, warnings))
}

/// The lattice of particle positions: n³ sub-cell centres per grid cell.
struct Lattice {
    /// Sub-cells per cell axis.
    n: usize,
    /// Sub-cell size \[m\].
    hp: f64,
    /// Lower corner of the grid \[m\].
    origin: [f64; 3],
    /// Lattice points per axis.
    dims: [usize; 3],
}

impl Lattice {
    /// The lattice of `scene`'s grid.
    fn of(scene: &Scene) -> Lattice {
        let n = scene.solver.per_axis;
        Lattice {
            n,
            hp: scene.solver.cell_size / n as f64,
            origin: scene.solver.origin,
            dims: [
                scene.solver.ncell[0] * n,
                scene.solver.ncell[1] * n,
                scene.solver.ncell[2] * n,
            ],
        }
    }

    /// Number of lattice points.
    fn total(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    /// Index ranges per axis of the lattice points inside the bounding box `lo`..`hi`.
    fn range(&self, lo: [f64; 3], hi: [f64; 3]) -> [(usize, usize); 3] {
        let mut range = [(0usize, 0usize); 3];
        for d in 0..3 {
            let a = ((lo[d] - self.origin[d]) / self.hp - 0.5).floor().max(0.0);
            let b = ((hi[d] - self.origin[d]) / self.hp + 0.5)
                .ceil()
                .min(self.dims[d] as f64);
            range[d] = (a as usize, (b.max(a)) as usize);
        }
        range
    }

    /// Position of lattice point (gx, gy, gz) \[m\].
    fn point(&self, gx: usize, gy: usize, gz: usize) -> [f64; 3] {
        [
            self.origin[0] + self.hp * (gx as f64 + 0.5),
            self.origin[1] + self.hp * (gy as f64 + 0.5),
            self.origin[2] + self.hp * (gz as f64 + 0.5),
        ]
    }
}

/// Each body's lattice points (a point goes to the first body containing it), and a
/// warning for each body that gets none.
fn claim_points(scene: &Scene, lattice: &Lattice) -> (Vec<Vec<[f64; 3]>>, Vec<String>) {
    let mut claimed = vec![0u64; lattice.total().div_ceil(64)];
    let mut lists: Vec<Vec<[f64; 3]>> = Vec::with_capacity(scene.bodies.len());
    let mut warnings = Vec::new();
    for (bi, body) in scene.bodies.iter().enumerate() {
        let list = claim_body_points(lattice, body, &mut claimed);
        if list.is_empty() {
            warnings.push(format!(
                "warning: bodies[{bi}] ({}) has no particles inside the grid",
                body.name
            ));
        }
        lists.push(list);
    }
    (lists, warnings)
}

/// The lattice points inside `body` not yet `claimed` by an earlier body, claimed now.
fn claim_body_points(lattice: &Lattice, body: &Body, claimed: &mut [u64]) -> Vec<[f64; 3]> {
    let (lo, hi) = body.geometry.bounds();
    let range = lattice.range(lo, hi);
    let dims = lattice.dims;
    let mut list = Vec::new();
    for gz in range[2].0..range[2].1 {
        for gy in range[1].0..range[1].1 {
            for gx in range[0].0..range[0].1 {
                let p = lattice.point(gx, gy, gz);
                if !body.geometry.contains(p) {
                    continue;
                }
                let lin = gx + dims[0] * (gy + dims[1] * gz);
                let (w, bit) = (lin / 64, 1u64 << (lin % 64));
                if claimed[w] & bit != 0 {
                    continue;
                }
                claimed[w] |= bit;
                list.push(p);
            }
        }
    }
    list
}

/// Checks that the bodies have some particles, and not more than a `u32` counts.
fn check_particle_count(scene: &Scene, lists: &[Vec<[f64; 3]>]) -> Result<(), String> {
    let total_particles: usize = lists.iter().map(Vec::len).sum();
    if total_particles == 0 {
        return Err(format!(
            "{}: no body has particles inside the grid",
            scene.source
        ));
    }
    if total_particles > u32::MAX as usize {
        return Err(format!(
            "{}: too many particles ({total_particles})",
            scene.source
        ));
    }
    Ok(())
}

/// The particles of the bodies' points `lists`, grouped by field, then by material.
fn fill_particles(
    scene: &Scene,
    materials: &[Material],
    lattice: &Lattice,
    lists: &[Vec<[f64; 3]>],
) -> Result<Particles, String> {
    let mut p = Particles {
        needs: Needs::of(&scene.solver),
        ..Particles::default()
    };
    let hp = lattice.hp;
    let cell = Cell {
        vol: hp * hp * hp,
        l0: 0.5 / lattice.n as f64,
    };
    for field in 0..scene.fields.len() {
        for mi in field_materials(scene, field) {
            push_block(&mut p, scene, &materials[mi], mi, field, lists, &cell)?;
        }
    }
    Ok(p)
}

/// Initial volume and half-size of a particle.
struct Cell {
    /// Volume \[m³\].
    vol: f64,
    /// Half-size in units of the cell size [-].
    l0: f64,
}

/// The materials of the bodies of velocity field `field`, in body order, each once.
fn field_materials(scene: &Scene, field: usize) -> Vec<usize> {
    let mut mats: Vec<usize> = Vec::new();
    for b in scene.bodies.iter().filter(|b| b.field == field) {
        if !mats.contains(&b.material) {
            mats.push(b.material);
        }
    }
    mats
}

/// Appends the particles of `field` made of material `mi` and their material block.
fn push_block(
    p: &mut Particles,
    scene: &Scene,
    m: &Material,
    mi: usize,
    field: usize,
    lists: &[Vec<[f64; 3]>],
    cell: &Cell,
) -> Result<(), String> {
    let ns = m.state_len();
    let start = p.x.len();
    for (bi, body) in scene.bodies.iter().enumerate() {
        if body.field != field || body.material != mi {
            continue;
        }
        for x in &lists[bi] {
            push_particle(p, *x, body, bi, m, mi, cell);
        }
    }
    let end = p.x.len();
    if end == start {
        return Ok(());
    }
    let mut state = vec![0.0; (end - start) * ns];
    if ns > 0 {
        let sampled = m.effects().flaw_sampling;
        for (j, s) in (start..end).zip(state.chunks_mut(ns)) {
            if sampled {
                // EXTENSIONS_SPEC §E2.3 steps 2 and 7: the particle's volume and a seed keyed
                // by the scene's seed and the particle's index (order- and thread-independent).
                let seed = tonge_ramesh::sampling::point_seed(scene.seed, j as u64);
                m.init_state_sampled(s, p.vol0[j], seed)
            } else {
                m.init_state(s)
            }
            .map_err(|e| format!("initial state: {e}"))?;
        }
    }
    p.blocks.push(MaterialBlock {
        start,
        end,
        field,
        state,
        state_len: ns,
        material: mi,
    });
    Ok(())
}

/// Appends one particle of body `bi` at `x`: its body's velocity, undeformed, unstressed.
fn push_particle(
    p: &mut Particles,
    x: [f64; 3],
    body: &Body,
    bi: usize,
    m: &Material,
    mi: usize,
    cell: &Cell,
) {
    let needs = p.needs;
    p.x.push(x);
    p.v.push(body.velocity);
    p.f.push(IDENTITY);
    p.f_prev.push(IDENTITY);
    p.stress.push([0.0; 6]);
    if needs.viscosity {
        p.q.push(0.0);
        p.q_work.push(0.0);
    }
    if needs.step_displacement {
        p.dx.push([0.0; 3]);
    }
    if needs.xpic {
        p.u.push([0.0; 3]);
    }
    p.mass.push(m.params().density() * cell.vol);
    p.vol0.push(cell.vol);
    p.lp.push([cell.l0; 3]);
    p.body.push(bi as u16);
    p.material.push(mi as u16);
    p.status.push(Status::Active);
    p.info.push(tonge_ramesh::StepInfo::empty(1.0));
}

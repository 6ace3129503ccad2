//! Particle seeding: each cell holds n³ particles at the centres of its n³ sub-cells; a lattice
//! point belongs to the first body (in scene order) whose geometry contains it. Particles are
//! then grouped by velocity field and, inside a field, by material (see `particles`).

use tonge_ramesh::Material;

use crate::input::scene::Scene;
use crate::solver::particles::{MaterialBlock, Needs, Particles, Status};

const IDENTITY: [f64; 9] = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];

/// Seeds the particles of `scene` for the built `materials` (same order as the scene's).
/// The optional arrays are allocated only when the scene needs them ([`Needs::of`]).
/// Returns the particles and warnings (bodies with no particles).
pub fn seed(scene: &Scene, materials: &[Material]) -> Result<(Particles, Vec<String>), String> {
    let n = scene.solver.per_axis;
    let hp = scene.solver.cell_size / n as f64;
    let dims = [
        scene.solver.ncell[0] * n,
        scene.solver.ncell[1] * n,
        scene.solver.ncell[2] * n,
    ];
    let total = dims[0] * dims[1] * dims[2];
    let mut claimed = vec![0u64; total.div_ceil(64)];
    let mut lists: Vec<Vec<[f64; 3]>> = Vec::with_capacity(scene.bodies.len());
    let mut warnings = Vec::new();
    for (bi, body) in scene.bodies.iter().enumerate() {
        let (lo, hi) = body.geometry.bounds();
        let mut range = [(0usize, 0usize); 3];
        for d in 0..3 {
            let a = ((lo[d] - scene.solver.origin[d]) / hp - 0.5)
                .floor()
                .max(0.0);
            let b = ((hi[d] - scene.solver.origin[d]) / hp + 0.5)
                .ceil()
                .min(dims[d] as f64);
            range[d] = (a as usize, (b.max(a)) as usize);
        }
        let mut list = Vec::new();
        for gz in range[2].0..range[2].1 {
            for gy in range[1].0..range[1].1 {
                for gx in range[0].0..range[0].1 {
                    let p = [
                        scene.solver.origin[0] + hp * (gx as f64 + 0.5),
                        scene.solver.origin[1] + hp * (gy as f64 + 0.5),
                        scene.solver.origin[2] + hp * (gz as f64 + 0.5),
                    ];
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
        if list.is_empty() {
            warnings.push(format!(
                "warning: bodies[{bi}] ({}) has no particles inside the grid",
                body.name
            ));
        }
        lists.push(list);
    }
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
    let needs = Needs::of(&scene.solver);
    let mut p = Particles {
        needs,
        ..Particles::default()
    };
    let vol = hp * hp * hp;
    let l0 = 0.5 / n as f64;
    for field in 0..scene.fields.len() {
        let mut mats: Vec<usize> = Vec::new();
        for b in scene.bodies.iter().filter(|b| b.field == field) {
            if !mats.contains(&b.material) {
                mats.push(b.material);
            }
        }
        for mi in mats {
            let m = &materials[mi];
            let ns = m.state_len();
            let start = p.x.len();
            for (bi, body) in scene.bodies.iter().enumerate() {
                if body.field != field || body.material != mi {
                    continue;
                }
                for x in &lists[bi] {
                    p.x.push(*x);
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
                    p.mass.push(m.params().density() * vol);
                    p.vol0.push(vol);
                    p.lp.push([l0; 3]);
                    p.body.push(bi as u16);
                    p.material.push(mi as u16);
                    p.status.push(Status::Active);
                    p.info.push(tonge_ramesh::StepInfo::empty(1.0));
                }
            }
            let end = p.x.len();
            if end == start {
                continue;
            }
            let mut state = vec![0.0; (end - start) * ns];
            if ns > 0 {
                for s in state.chunks_mut(ns) {
                    m.init_state(s).map_err(|e| format!("initial state: {e}"))?;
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
        }
    }
    Ok((p, warnings))
}

//! Material update phase: every chunk's active particles go through the library's flat-state
//! batch entry point `tonge_ramesh::batch::update_batch` (the function the C ABI wraps), with
//! F at the start and end of the step, the Cauchy stress and the flat state of the chunk's
//! material. Then the artificial-viscosity heating and the chunk's sums.
//!
//! A point the library cannot update keeps its old stress and state; the host retries it
//! with 2, 4, 8 and 16 sub-increments of linearly interpolated F (asking for a shorter next
//! step), and when that fails too applies the scene's policy: abort with a message naming
//! the particle, or erode it (booked as outflow).
//!
//! Shock heating: the viscous work w = −q D dt per unit current volume raises the temperature
//! slot by Δθ = w J/(ρ0 c_v) (heat per unit mass w/ρ, ρ = ρ0/J).

use rayon::prelude::*;
use tonge_ramesh::batch::{update_batch, Strides};
use tonge_ramesh::tensor::lerp;
use tonge_ramesh::{Material, StepInfo, UpdateError};

use crate::g2p::book_outflow;
use crate::measure::Partial;
use crate::p2g::Chunk;
use crate::particles::{det3, Status, View};
use crate::scene::ErrorPolicy;

/// What the material phase needs to know about one material.
pub struct MatCtx<'a> {
    /// The library material.
    pub material: &'a Material,
    /// Temperature slot offset.
    pub temperature: Option<usize>,
    /// Damage slot offset.
    pub damage: Option<usize>,
    /// Failed-flag slot offset.
    pub failed: Option<usize>,
    /// ρ0 [kg/m^3].
    pub rho0: f64,
    /// c_v [J/(kg K)].
    pub cv: f64,
}

impl<'a> MatCtx<'a> {
    /// Context of a material.
    pub fn new(m: &'a Material) -> MatCtx<'a> {
        let lay = m.layout();
        MatCtx {
            material: m,
            temperature: lay.temperature,
            damage: lay.damage,
            failed: lay.failed,
            rho0: m.params().density(),
            cv: m.params().specific_heat(),
        }
    }
}

/// A particle the library could not update (abort policy).
#[derive(Clone, Debug)]
pub struct Failure {
    /// Particle index.
    pub particle: usize,
    /// The library's error.
    pub error: UpdateError,
}

/// Updates every chunk in parallel; `block_ctx[b]` is the context of block b's material.
/// Fills each chunk's `partial` (added to what G2P booked). Returns the first failure in
/// particle order under the abort policy.
pub fn update_materials(
    views: Vec<View<'_>>,
    chunks: &mut [Chunk],
    block_ctx: &[MatCtx<'_>],
    policy: ErrorPolicy,
    dt: f64,
) -> Result<(), Failure> {
    let results: Vec<Result<(), Failure>> = views
        .into_par_iter()
        .zip(chunks.par_iter_mut())
        .map(|(mut v, c)| update_chunk(&mut v, &block_ctx[c.block], policy, dt, &mut c.partial))
        .collect();
    results.into_iter().collect()
}

fn pm(n: usize) -> Strides {
    Strides::point_major(n)
}

fn update_chunk(
    v: &mut View<'_>,
    ctx: &MatCtx<'_>,
    policy: ErrorPolicy,
    dt: f64,
    out: &mut Partial,
) -> Result<(), Failure> {
    let m = ctx.material;
    let ns = m.state_len();
    let n = v.x.len();
    let mut i = 0;
    while i < n {
        if v.status[i] != Status::Active {
            i += 1;
            continue;
        }
        let mut j = i;
        while j < n && v.status[j] == Status::Active {
            j += 1;
        }
        for inf in &mut v.info[i..j] {
            inf.pnewdt = -1.0; // sentinel: left unchanged for a point that fails
        }
        let report = update_batch(
            m,
            dt,
            j - i,
            v.f_prev[i..j].as_flattened(),
            pm(9),
            v.f[i..j].as_flattened(),
            pm(9),
            v.stress[i..j].as_flattened_mut(),
            pm(6),
            &mut v.state[i * ns..j * ns],
            pm(ns),
            Some(&mut v.info[i..j]),
        )
        .map_err(|error| Failure {
            particle: v.start + i,
            error,
        })?;
        if report.updated < j - i {
            for k in i..j {
                if v.info[k].pnewdt != -1.0 {
                    continue;
                }
                out.retried += 1;
                let state = &mut v.state[k * ns..(k + 1) * ns];
                match retry(m, dt, &v.f_prev[k], &v.f[k], &mut v.stress[k], state) {
                    Ok(info) => v.info[k] = info,
                    Err(error) => match policy {
                        ErrorPolicy::Abort => {
                            return Err(Failure {
                                particle: v.start + k,
                                error,
                            })
                        }
                        ErrorPolicy::Erode => {
                            v.info[k].pnewdt = 1.0;
                            book_outflow(out, v.mass[k], &v.v[k], v.info[k].stored_energy);
                            v.status[k] = Status::Eroded;
                            v.stress[k] = [0.0; 6];
                            v.q[k] = 0.0;
                            out.eroded += 1;
                        }
                    },
                }
            }
        }
        i = j;
    }
    sums(v, ctx, out);
    Ok(())
}

/// Re-runs one point's increment in 2, 4, 8, 16 sub-increments; commits on success.
fn retry(
    m: &Material,
    dt: f64,
    f0: &[f64; 9],
    f1: &[f64; 9],
    stress: &mut [f64; 6],
    state: &mut [f64],
) -> Result<StepInfo, UpdateError> {
    let mut last = None;
    let mut work = state.to_vec(); // rare path: one small allocation per retried point
    let ns = work.len();
    for k in [2usize, 4, 8, 16] {
        work.copy_from_slice(state);
        let mut sig = *stress;
        let mut info = crate::particles::blank_info();
        let mut dissipated = 0.0;
        let mut ok = true;
        for s in 0..k {
            let fa = lerp(f0, f1, s as f64 / k as f64);
            let fb = if s + 1 == k { *f1 } else { lerp(f0, f1, (s + 1) as f64 / k as f64) };
            let mut inf = [crate::particles::blank_info()];
            let rep = update_batch(
                m,
                dt / k as f64,
                1,
                &fa,
                pm(9),
                &fb,
                pm(9),
                &mut sig,
                pm(6),
                &mut work,
                pm(ns),
                Some(&mut inf),
            )?;
            if let Some((_, e)) = rep.first_error {
                last = Some(e);
                ok = false;
                break;
            }
            dissipated += inf[0].dissipated_energy;
            info = inf[0];
        }
        if ok {
            state.copy_from_slice(&work);
            *stress = sig;
            info.dissipated_energy = dissipated;
            info.pnewdt = info.pnewdt.min(1.0 / k as f64);
            return Ok(info);
        }
    }
    Err(last.expect("at least one attempt failed"))
}

/// Heating from the viscous work and the chunk's sums.
fn sums(v: &mut View<'_>, ctx: &MatCtx<'_>, out: &mut Partial) {
    let ns = ctx.material.state_len();
    for k in 0..v.x.len() {
        if v.status[k] != Status::Active {
            continue;
        }
        let info = &v.info[k];
        let m = v.mass[k];
        let jac = det3(&v.f[k]);
        let w = v.q_work[k];
        let mut heat = 0.0;
        if w != 0.0 {
            out.viscous += w * v.vol0[k] * jac;
            if let Some(ti) = ctx.temperature {
                let th = &mut v.state[k * ns + ti];
                let new = (*th + w * jac / (ctx.rho0 * ctx.cv)).max(1.0);
                heat = m * ctx.cv * (new - *th);
                *th = new;
            }
        }
        out.heat += heat;
        let vel = v.v[k];
        let v2 = vel[0] * vel[0] + vel[1] * vel[1] + vel[2] * vel[2];
        out.kinetic += 0.5 * m * v2;
        out.internal += m * info.stored_energy + heat;
        out.dissipated += v.vol0[k] * info.dissipated_energy;
        for d in 0..3 {
            out.momentum[d] += m * vel[d];
        }
        out.max_speed = out.max_speed.max(info.wave_speed + v2.sqrt());
        out.min_pnewdt = out.min_pnewdt.min(info.pnewdt);
        if info.reliability == tonge_ramesh::Reliability::Unreliable {
            out.unreliable += 1;
        }
        if let Some(di) = ctx.damage {
            out.max_damage = out.max_damage.max(v.state[k * ns + di]);
        }
        if let Some(fi) = ctx.failed {
            if v.state[k * ns + fi] != 0.0 {
                out.failed += 1;
            }
        }
    }
}

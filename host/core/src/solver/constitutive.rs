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
use tonge_ramesh::batch::{update_batch, BatchArrays};
use tonge_ramesh::tensor::lerp;
use tonge_ramesh::{Material, Reliability, StepInfo, UpdateError};

use crate::solver::balance::Partial;
use crate::solver::config::ErrorPolicy;
use crate::solver::g2p::book_outflow;
use crate::solver::particles::{det3, Status, View};
use crate::solver::scratch::Chunk;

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
    /// ρ0 \[kg/m^3\].
    pub rho0: f64,
    /// c_v [J/(kg K)].
    pub cv: f64,
    /// Floor κ1 of the bulk degradation in compression (paper eq. 6).
    pub kappa1: f64,
    /// Reference temperature θ0 \[K\] (the temperature of a material without a slot).
    pub theta0: f64,
    /// The same material with [`RETRY_BUDGET`] times the evaluation budget, for redoing an
    /// unreliable update in one call (materials with damage).
    pub retry_material: Option<&'a Material>,
}

/// Evaluation budget of a retried update, in multiples of the material's own: as much as the
/// largest sub-division `MAX_SUBSTEPS` of the step would allow.
pub const RETRY_BUDGET: u32 = MAX_SUBSTEPS as u32;

/// The retry twin of a material with damage: `max_evaluations` raised by [`RETRY_BUDGET`]
/// (capped at the property's upper bound, 1e9); `None` without damage (nothing to retry).
pub fn retry_material(m: &Material) -> Option<Material> {
    m.layout().damage?;
    let mut p = m.params().clone();
    let budget = (f64::from(p.max_evaluations()) * f64::from(RETRY_BUDGET)).min(1e9);
    p.set("max_evaluations", budget).ok()?;
    Material::new(p).ok()
}

/// Bytes per particle of the material phase's start-of-step copy (state and stress), kept
/// for the retries of materials with damage only.
pub fn retry_copy_bytes_per_particle(m: &Material) -> usize {
    if m.layout().damage.is_some() {
        8 * m.state_len() + std::mem::size_of::<[f64; 6]>()
    } else {
        0
    }
}

impl<'a> MatCtx<'a> {
    /// Context of a material and its retry twin.
    pub fn new(m: &'a Material, retry: Option<&'a Material>) -> MatCtx<'a> {
        let lay = m.layout();
        MatCtx {
            retry_material: retry,
            material: m,
            temperature: lay.temperature,
            damage: lay.damage,
            failed: lay.failed,
            rho0: m.params().density(),
            cv: m.params().specific_heat(),
            kappa1: m.params().kappa1(),
            theta0: m.params().reference_temperature(),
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
        .map(|(v, c)| update_chunk(v, &block_ctx[c.block], policy, dt, c))
        .collect();
    results.into_iter().collect()
}

/// Lowest temperature the host lets a state hold \[K\].
pub const TEMPERATURE_FLOOR: f64 = 1.0;

/// Largest number of sub-increments of a retried point.
const MAX_SUBSTEPS: usize = 64;

/// Particles per parallel work unit of the material phase: damage makes the cost of a point
/// vary by orders of magnitude, so chunks are split finer than for the transfers. The sums
/// of the units are added in order (deterministic).
const SUB_BLOCK: usize = 128;

fn update_chunk(
    mut v: View<'_>,
    ctx: &MatCtx<'_>,
    policy: ErrorPolicy,
    dt: f64,
    c: &mut Chunk,
) -> Result<(), Failure> {
    let ns = ctx.material.state_len();
    // Unreliable updates are redone from the start-of-step values: keep a copy.
    let keep = ctx.damage.is_some();
    if keep {
        c.scratch_state.clear();
        c.scratch_state.extend_from_slice(v.state);
        c.scratch_stress.clear();
        c.scratch_stress.extend_from_slice(v.stress);
    }
    c.eroded_note = None;
    if v.x.len() <= SUB_BLOCK {
        let scratch = keep.then_some((&c.scratch_state[..], &c.scratch_stress[..]));
        return update_sub(
            &mut v,
            ctx,
            policy,
            dt,
            scratch,
            &mut c.partial,
            &mut c.eroded_note,
        );
    }
    let (sst, sss) = (&c.scratch_state, &c.scratch_stress);
    let results: Vec<_> = v
        .split(SUB_BLOCK, ns)
        .into_par_iter()
        .enumerate()
        .map(|(k, mut sv)| {
            let scratch = keep.then(|| (&sst[k * SUB_BLOCK * ns..], &sss[k * SUB_BLOCK..]));
            let mut part = Partial::default();
            let mut note = None;
            update_sub(&mut sv, ctx, policy, dt, scratch, &mut part, &mut note)
                .map(|_| (part, note))
        })
        .collect();
    for r in results {
        let (part, note) = r?;
        c.partial.add(&part);
        if c.eroded_note.is_none() {
            c.eroded_note = note;
        }
    }
    Ok(())
}

/// Updates the active particles of one work unit. `scratch` holds the start-of-step state and
/// stresses of these particles (materials with damage).
fn update_sub(
    v: &mut View<'_>,
    ctx: &MatCtx<'_>,
    policy: ErrorPolicy,
    dt: f64,
    scratch: Option<(&[f64], &[[f64; 6]])>,
    out: &mut Partial,
    note: &mut Option<(usize, String)>,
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
        // start-of-step P0 of the points (j − i ≤ SUB_BLOCK)
        let mut before = [0.0f64; SUB_BLOCK];
        for (b, inf) in before.iter_mut().zip(&mut v.info[i..j]) {
            *b = inf.pressure0;
            inf.pnewdt = -1.0; // sentinel: left unchanged for a point that fails
        }
        let arrays = BatchArrays::point_major(
            v.f_prev[i..j].as_flattened(),
            v.f[i..j].as_flattened(),
            v.stress[i..j].as_flattened_mut(),
            &mut v.state[i * ns..j * ns],
            ns,
        );
        let report =
            update_batch(m, dt, j - i, arrays, Some(&mut v.info[i..j])).map_err(|error| {
                Failure {
                    particle: v.start + i,
                    error,
                }
            })?;
        if report.updated < j - i || report.unreliable > 0 {
            for k in i..j {
                let failed = v.info[k].pnewdt == -1.0;
                let unreliable = !failed && v.info[k].reliability == Reliability::Unreliable;
                if !failed && !unreliable {
                    continue;
                }
                out.flows.retried += 1;
                let t0 = std::time::Instant::now();
                let state = &mut v.state[k * ns..(k + 1) * ns];
                if unreliable {
                    // only damage produces unreliable steps, and then the copy exists
                    let (sst, sss) = scratch.expect("start-of-step copy with damage on");
                    state.copy_from_slice(&sst[k * ns..(k + 1) * ns]);
                    v.stress[k] = sss[k];
                }
                let first = if unreliable {
                    ((1.0 / v.info[k].pnewdt.max(1.0 / MAX_SUBSTEPS as f64)).ceil() as usize).max(2)
                } else {
                    2
                };
                // An unreliable point only ran out of evaluations: redo it in one call with
                // the larger budget; sub-divide the step only if that is not enough.
                let once = match (unreliable, ctx.retry_material) {
                    (true, Some(rm)) => {
                        // rare path: one small allocation per retried point
                        let mut sig = v.stress[k];
                        let mut w = state.to_vec();
                        match rm.update(dt, &v.f_prev[k], &v.f[k], &mut sig, &mut w) {
                            Ok(info) if info.reliability == Reliability::Reliable => {
                                state.copy_from_slice(&w);
                                v.stress[k] = sig;
                                Some(info)
                            }
                            _ => None,
                        }
                    }
                    _ => None,
                };
                let result = match once {
                    Some(info) => Ok(info),
                    None => retry(m, dt, &v.f_prev[k], &v.f[k], &mut v.stress[k], state, first),
                };
                out.flows.retry_s += t0.elapsed().as_secs_f64();
                match result {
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
                            if let Some(q) = v.q.get_mut(k) {
                                *q = 0.0;
                            }
                            out.flows.eroded += 1;
                            if note.is_none() {
                                *note = Some((v.start + k, error.message));
                            }
                        }
                    },
                }
            }
        }
        book_degradation_switch(v, ctx, i, &before[..j - i], out);
        i = j;
    }
    sums(v, ctx, out);
    Ok(())
}

/// Books the jump of the stored energy at a change of sign of P0 (paper eqs. 6 and 9) of the
/// points `i..` (`before` holds their start-of-step P0): the bulk factor of W = κ_p ρ0 E + ...
/// jumps where P0 changes sign, the stress (κ_p P0 → 0) does not, so the jump is no work of
/// the stress. The library gives it with its own stored energy
/// ([`Material::pressure_switch_energy`]: E at the elastic volume of a point in granular flow);
/// a point that failed in this step is left to the failure's own book (its dissipation).
fn book_degradation_switch(
    v: &View<'_>,
    ctx: &MatCtx<'_>,
    i: usize,
    before: &[f64],
    out: &mut Partial,
) {
    if ctx.damage.is_none() {
        return;
    }
    let ns = ctx.material.state_len();
    for (k, &p0) in (i..).zip(before) {
        let info = &v.info[k];
        if v.status[k] != Status::Active || info.failed_now || (p0 > 0.0) == (info.pressure0 > 0.0)
        {
            continue;
        }
        let st = &v.state[k * ns..(k + 1) * ns];
        let e = ctx
            .material
            .pressure_switch_energy(&v.f[k], st, p0, info.pressure0);
        out.flows.degradation_switch -= v.mass[k] * e;
    }
}

/// Re-runs one point's increment in `first`, 2 `first`, ... ≤ 64 sub-increments of linearly
/// interpolated F, from the start-of-step `stress` and `state`. Commits the first reliable
/// result, else the last successful (unreliable) one; errors when every attempt failed.
fn retry(
    m: &Material,
    dt: f64,
    f0: &[f64; 9],
    f1: &[f64; 9],
    stress: &mut [f64; 6],
    state: &mut [f64],
    first: usize,
) -> Result<StepInfo, UpdateError> {
    let ns = state.len();
    // rare path: small allocations per retried point
    let start = state.to_vec();
    let mut work = state.to_vec();
    let mut best: Option<(StepInfo, Vec<f64>, [f64; 6])> = None;
    let mut last_err = None;
    let mut k = first.min(MAX_SUBSTEPS);
    loop {
        work.copy_from_slice(&start);
        let mut sig = *stress;
        let mut info = StepInfo::empty(1.0);
        let mut dissipated = 0.0;
        let mut reliable = true;
        let mut ok = true;
        for s in 0..k {
            let fa = lerp(f0, f1, s as f64 / k as f64);
            let fb = if s + 1 == k {
                *f1
            } else {
                lerp(f0, f1, (s + 1) as f64 / k as f64)
            };
            let mut inf = [StepInfo::empty(1.0)];
            let arrays = BatchArrays::point_major(&fa, &fb, &mut sig, &mut work, ns);
            let rep = update_batch(m, dt / k as f64, 1, arrays, Some(&mut inf))?;
            if let Some((_, e)) = rep.first_error {
                last_err = Some(e);
                ok = false;
                break;
            }
            dissipated += inf[0].dissipated_energy;
            reliable &= inf[0].reliability == Reliability::Reliable;
            let failed_now = info.failed_now || inf[0].failed_now;
            info = inf[0];
            info.failed_now = failed_now;
        }
        if ok {
            info.dissipated_energy = dissipated;
            info.pnewdt = info.pnewdt.min(1.0 / k as f64);
            info.reliability = if reliable {
                Reliability::Reliable
            } else {
                Reliability::Unreliable
            };
            best = Some((info, work.clone(), sig));
            if reliable {
                break;
            }
        }
        if k >= MAX_SUBSTEPS {
            break;
        }
        k = (2 * k).min(MAX_SUBSTEPS);
    }
    match best {
        Some((info, st, sig)) => {
            state.copy_from_slice(&st);
            *stress = sig;
            Ok(info)
        }
        None => Err(last_err.expect("at least one attempt failed")),
    }
}

/// Bulk degradation factor κ_p of a point (paper eqs. 4, 6; κ1 or 0 when failed, eq. 9),
/// used only to book how much of the added heat the library's stored energy reflects.
fn bulk_factor(ctx: &MatCtx<'_>, state: &[f64], p0: f64) -> f64 {
    let (Some(di), Some(fi)) = (ctx.damage, ctx.failed) else {
        return 1.0;
    };
    if state[fi] != 0.0 {
        return if p0 > 0.0 { ctx.kappa1 } else { 0.0 };
    }
    // the library's κ_p (eq. 6, with its κ2 floor when failure is off)
    ctx.material.pressure_degradation(state[di], p0)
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
        // viscous work (no array, and no heating from it, when the viscosity is off)
        let w = v.q_work.get(k).copied().unwrap_or(0.0);
        if let Some(ti) = ctx.temperature {
            // Workaround: the isentrope θ_n exp(−Γ0 ΔJ) underflows to 0 K for failed points
            // that expand without bound (J ≫ 1), which the next update rejects.
            let th = &mut v.state[k * ns + ti];
            if *th < TEMPERATURE_FLOOR {
                *th = TEMPERATURE_FLOOR;
            }
        }
        let mut heat = 0.0;
        if w < 0.0 {
            // the lagged q of an expanding point: energy back to the motion, not heat
            out.flows.viscous_lag += w * v.vol0[k] * jac;
        } else if w > 0.0 {
            out.flows.viscous += w * v.vol0[k] * jac;
            if let Some(ti) = ctx.temperature {
                let st = &mut v.state[k * ns..(k + 1) * ns];
                let new = (st[ti] + w * jac / (ctx.rho0 * ctx.cv)).max(TEMPERATURE_FLOOR);
                // The stored energy W = κ_p ρ0 E + ... holds the heat with the bulk factor
                // κ_p of the point (paper eqs. 4, 6, 9): book that share as internal energy.
                heat = bulk_factor(ctx, st, info.pressure0) * m * ctx.cv * (new - st[ti]);
                st[ti] = new;
            }
        }
        out.flows.heat += heat;
        let vel = v.v[k];
        let v2 = vel[0] * vel[0] + vel[1] * vel[1] + vel[2] * vel[2];
        out.kinetic += 0.5 * m * v2;
        out.internal += m * info.stored_energy + heat;
        out.flows.dissipated += v.vol0[k] * info.dissipated_energy;
        for d in 0..3 {
            out.momentum[d] += m * vel[d];
        }
        out.max_speed = out.max_speed.max(info.wave_speed + v2.sqrt());
        out.min_pnewdt = out.min_pnewdt.min(info.pnewdt);
        out.flows.evaluations += u64::from(info.evaluations);
        if info.reliability == Reliability::Unreliable {
            out.flows.unreliable += 1;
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

//! Grid-to-particle transfer: velocity (FLIP with an optional PIC blend), position, velocity
//! gradient L = Σ v*_i ⊗ ∇S_ip, deformation gradient F ← (I + L dt) F, the artificial bulk
//! viscosity and its work, cpGIMP half-widths, and the out-of-grid check.
//!
//! Velocity: v_p ← (1 − β)(v_p + Σ S_ip (v*_i − v_i)) + β Σ S_ip v*_i (β = PIC fraction);
//! position: x_p ← x_p + dt Σ S_ip v*_i.
//!
//! With XPIC(2) (Hammerquist & Nairn 2017) the β part uses Σ S_ip (v^x_i + v*_i − v_i) with
//! v^x = 2 v − S S+ v, which damps the grid null-space noise without PIC's dissipation.
//!
//! With the MUSL scheme (Sulsky et al. 1995; Bardenhagen 2002) the velocity pass runs first,
//! the updated particle momenta are re-mapped to the grid, and L is taken from the re-mapped
//! velocities; USL takes L from v* in the same pass.
//!
//! Artificial viscosity (Uintah; MODEL_SPEC §12.3 and §23.1): with D = tr d = tr L,
//! q = ρ (A1 |c D h| + A2 (D h)²) when D < 0, else 0, where ρ = m/(V0 J), c the particle's
//! longitudinal wave speed from its last material update and h the cell size. q is added to
//! the pressure in the next step's internal force; its work over this step,
//! w = −q_old D dt per unit current volume, is booked as viscous energy and, for materials
//! with a temperature slot, turned into heat (see `constitutive`).

use rayon::prelude::*;

use crate::solver::balance::Partial;
use crate::solver::grid::{Grid, Nodes, F, P};
use crate::solver::p2g::{in_grid, stencil};
use crate::solver::particles::{det3, Status, View};
use crate::solver::scratch::Chunk;
use crate::solver::shape::cpgimp_half_width;

/// Settings of the G2P phase.
#[derive(Clone, Copy, Debug)]
pub struct G2pConfig {
    /// PIC fraction β.
    pub pic_fraction: f64,
    /// Viscosity coefficients (A1, A2).
    pub viscosity: Option<(f64, f64)>,
    /// cpGIMP initial half-width (cell units), None for uGIMP.
    pub cpgimp_l0: Option<f64>,
}

/// Which part of G2P a pass performs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pass {
    /// Update-stress-last: velocity, position, L from v*, F, viscosity, all in one pass.
    Full,
    /// MUSL first pass: velocity and the step's displacement (positions stay for the re-map).
    Velocity,
    /// MUSL second pass: L from the re-mapped velocities, F, viscosity, then positions.
    Deformation,
}

const FULL: u8 = 0;
const VELOCITY: u8 = 1;
const DEFORMATION: u8 = 2;

/// Runs a G2P pass on every chunk in parallel. The pass that moves particles (Full or
/// Deformation) resets each chunk's `partial` and books there the particles leaving the grid.
#[allow(clippy::too_many_arguments)]
pub fn grid_to_particles(
    grid: &Grid,
    nodes: &Nodes,
    views: Vec<View<'_>>,
    chunks: &mut [Chunk],
    cfg: &G2pConfig,
    dt: f64,
    pass: Pass,
    xpic: Option<&Nodes>,
) {
    views
        .into_par_iter()
        .zip(chunks.par_iter_mut())
        .for_each(|(mut v, c)| {
            // the step's sums start with its first G2P pass (USL's only one, MUSL's velocity
            // pass); MUSL's deformation pass adds to what its velocity pass booked
            if pass != Pass::Deformation {
                c.partial = Partial::default();
            }
            let out = &mut c.partial;
            let (n, x, f) = (nodes, xpic, c.field);
            match pass {
                Pass::Full => g2p_chunk::<FULL>(grid, n, x, &mut v, f, cfg, dt, out),
                Pass::Velocity => g2p_chunk::<VELOCITY>(grid, n, x, &mut v, f, cfg, dt, out),
                Pass::Deformation => g2p_chunk::<DEFORMATION>(grid, n, x, &mut v, f, cfg, dt, out),
            }
        });
}

/// XPIC(2) (Hammerquist & Nairn 2017): projects the grid velocities v^n to the particles,
/// u_p = Σ S_ip v_i, the first half of the extra S S+ smoothing.
pub fn project_velocity(grid: &Grid, nodes: &Nodes, views: Vec<View<'_>>, chunks: &[Chunk]) {
    let st = grid.strides();
    let nf = nodes.nfields;
    views
        .into_par_iter()
        .zip(chunks.par_iter())
        .for_each(|(p, c)| {
            for i in 0..p.x.len() {
                if p.status[i] != Status::Active {
                    continue;
                }
                let Some(s) = stencil(grid, &p.x[i], &p.lp[i]) else {
                    continue;
                };
                let base = grid.index([s.ax[0].base, s.ax[1].base, s.ax[2].base]);
                let mut u = [0.0; 3];
                for (node, w, _) in s.nodes(st, base) {
                    let r = &nodes.rec[node * nf + c.field];
                    for d in 0..3 {
                        u[d] += w * r[P + d];
                    }
                }
                p.u[i] = u;
            }
        });
}

/// XPIC(2) node velocities v^x = 2 v − S S+ v, written into `xnodes`' v* slot; `xnodes`
/// holds S S+ v (from the projected momenta) in its v slot.
pub fn xpic_velocity(nodes: &Nodes, xnodes: &mut Nodes) {
    xnodes
        .rec
        .par_iter_mut()
        .zip(nodes.rec.par_iter())
        .for_each(|(x, r)| {
            for d in 0..3 {
                x[F + d] = 2.0 * r[P + d] - x[P + d];
            }
        });
}

#[allow(clippy::too_many_arguments)]
fn g2p_chunk<const MODE: u8>(
    grid: &Grid,
    nodes: &Nodes,
    xpic: Option<&Nodes>,
    p: &mut View<'_>,
    field: usize,
    cfg: &G2pConfig,
    dt: f64,
    out: &mut Partial,
) {
    let st = grid.strides();
    let nf = nodes.nfields;
    let beta = cfg.pic_fraction;
    let h = grid.h;
    for i in 0..p.x.len() {
        if p.status[i] != Status::Active {
            continue;
        }
        let Some(s) = stencil(grid, &p.x[i], &p.lp[i]) else {
            p.status[i] = Status::Left;
            book_outflow(out, p.mass[i], &p.v[i], p.info[i].stored_energy);
            out.flows.left += 1;
            continue;
        };
        let base = grid.index([s.ax[0].base, s.ax[1].base, s.ax[2].base]);
        let mut vpic = [0.0; 3];
        let mut dv = [0.0; 3];
        let mut l = [0.0; 9];
        for (node, w, g) in s.nodes(st, base) {
            let r = &nodes.rec[node * nf + field];
            let vs = [r[F], r[F + 1], r[F + 2]];
            for d in 0..3 {
                if MODE != DEFORMATION {
                    vpic[d] += w * vs[d];
                    dv[d] += w * (vs[d] - r[P + d]);
                }
                if MODE != VELOCITY {
                    l[3 * d] += vs[d] * g[0];
                    l[3 * d + 1] += vs[d] * g[1];
                    l[3 * d + 2] += vs[d] * g[2];
                }
            }
        }
        if MODE != DEFORMATION {
            // PIC part: Σ S v* (PIC) or Σ S (v^x + v* − v) (XPIC)
            let mut pic = vpic;
            if let Some(xn) = xpic {
                pic = dv;
                for (node, w, _) in s.nodes(st, base) {
                    let r = &xn.rec[node * nf + field];
                    for d in 0..3 {
                        pic[d] += w * r[F + d];
                    }
                }
            }
            let vel = &mut p.v[i];
            let flip = [0, 1, 2].map(|d| vel[d] + dv[d]);
            for d in 0..3 {
                vel[d] = (1.0 - beta) * flip[d] + beta * pic[d];
            }
            if beta > 0.0 {
                // the kinetic energy the PIC/XPIC part takes from this particle
                let k = |u: &[f64; 3]| u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
                out.flows.velocity_filter += 0.5 * p.mass[i] * (k(&flip) - k(vel));
            }
            if MODE == VELOCITY {
                // MUSL keeps the displacement for its deformation pass
                p.dx[i] = vpic.map(|x| dt * x);
                continue;
            }
        }
        // the displacement of this step: from this pass (USL) or the velocity pass (MUSL)
        let step = if MODE == FULL {
            vpic.map(|x| dt * x)
        } else {
            p.dx[i]
        };
        for d in 0..3 {
            p.x[i][d] += step[d];
        }
        // F <- (I + L dt) F
        let f0 = p.f[i];
        p.f_prev[i] = f0;
        let f1 = &mut p.f[i];
        for r in 0..3 {
            for c in 0..3 {
                f1[3 * r + c] = f0[3 * r + c]
                    + dt * (l[3 * r] * f0[c] + l[3 * r + 1] * f0[3 + c] + l[3 * r + 2] * f0[6 + c]);
            }
        }
        // artificial viscosity: q and q_work are allocated only when it is on
        if let Some((a1, a2)) = cfg.viscosity {
            let tr_d = l[0] + l[4] + l[8];
            p.q_work[i] = -p.q[i] * tr_d * dt;
            p.q[i] = if tr_d < 0.0 {
                let j = det3(f1);
                if j > 0.0 {
                    let rho = p.mass[i] / (p.vol0[i] * j);
                    let c = p.info[i].wave_speed;
                    let dh = tr_d * h;
                    rho * (a1 * (c * dh).abs() + a2 * dh * dh)
                } else {
                    0.0
                }
            } else {
                0.0
            };
        }
        if let Some(l0) = cfg.cpgimp_l0 {
            p.lp[i] = cpgimp_half_width(l0, f1);
        }
        if !in_grid(grid, &p.x[i]) {
            p.status[i] = Status::Left;
            book_outflow(out, p.mass[i], &p.v[i], p.info[i].stored_energy);
            out.flows.left += 1;
        }
    }
}

/// Books a particle that leaves the computation: its mass, momentum and energy.
pub fn book_outflow(out: &mut Partial, m: f64, v: &[f64; 3], stored: f64) {
    out.flows.outflow_mass += m;
    let v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    out.flows.outflow_energy += 0.5 * m * v2 + m * stored;
    for d in 0..3 {
        out.flows.outflow_momentum[d] += m * v[d];
    }
}

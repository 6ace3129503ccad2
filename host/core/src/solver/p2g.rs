//! Particle-to-grid transfer: mass, momentum and internal force, and the external contact
//! forces of the particles in contact.
//!
//! Determinism: particles are cut into fixed chunks (contiguous particle ranges whose size
//! depends on the particle count, never on the thread count). Each chunk scatters serially
//! into its own buffer spanning the linear node range its stencils touch; the buffers are
//! then added into the grid node by node in chunk order. Every nodal sum is therefore formed
//! in the same order whatever the number of threads, and the results are bit-for-bit equal.
//!
//! Nodal internal force (update-stress-last): f_i = −Σ_p V_p (σ_p − q_p I) ∇S_ip, with the
//! current volume V_p = V0_p det F_p.

use rayon::prelude::*;

use crate::solver::grid::{Grid, NodeRec, Nodes, F, M, P};
use crate::solver::particles::{det3, Particles, Status};
use crate::solver::scratch::Chunk;
use crate::solver::shape::{nearest_node, Axis, Stencil};

/// Nodes per reduction segment.
const SEGMENT: usize = 2048;

/// Whether a particle at `x` has its whole stencil inside the grid.
#[inline(always)]
pub fn in_grid(grid: &Grid, x: &[f64; 3]) -> bool {
    (0..3).all(|d| nearest_node((x[d] - grid.origin[d]) / grid.h, grid.dims[d] - 1).is_some())
}

/// The stencil of a particle at `x` with half-widths `lp` (cell units); None outside the grid.
#[inline(always)]
pub fn stencil(grid: &Grid, x: &[f64; 3], lp: &[f64; 3]) -> Option<Stencil> {
    let inv_h = 1.0 / grid.h;
    let mut st = Stencil::default();
    for d in 0..3 {
        let xi = (x[d] - grid.origin[d]) * inv_h;
        st.ax[d] = Axis::new(xi, lp[d], inv_h, grid.dims[d] - 1)?;
    }
    Some(st)
}

/// Scatters every chunk into its buffer (parallel over chunks) and adds the buffers into
/// `nodes` in chunk order (parallel over node segments): mass and the momentum of the
/// velocities `vel`, and with `FORCES` the internal force. The step's P2G is `particles.v`
/// with forces; the MUSL re-map of the updated momenta (on the shape functions of the start
/// of the step: positions are moved after it) is `particles.v` without; XPIC's projected
/// velocities u_p = S+ v are `particles.u` without.
pub fn particles_to_grid<const FORCES: bool>(
    grid: &Grid,
    particles: &Particles,
    vel: &[[f64; 3]],
    chunks: &mut [Chunk],
    nodes: &mut Nodes,
) {
    chunks
        .par_iter_mut()
        .for_each(|c| scatter_chunk::<FORCES>(grid, particles, vel, c));
    reduce(chunks, nodes);
}

/// Adds external particle forces (particle, force \[N\]) to their particles' own velocity
/// fields through the shape functions: f_i += S_ip f_p (Σ_i S_ip = 1, so the grid receives
/// their sum). Serial over the list, in its order (deterministic).
pub fn scatter_point_forces(
    grid: &Grid,
    particles: &Particles,
    forces: &[(u32, [f64; 3])],
    nodes: &mut Nodes,
) {
    let st = grid.strides();
    let nf = nodes.nfields;
    let blocks = &particles.blocks;
    let mut b = 0;
    for &(p, f) in forces {
        let p = p as usize;
        if p < blocks[b].start || p >= blocks[b].end {
            b = blocks.partition_point(|blk| blk.end <= p);
        }
        let field = blocks[b].field;
        let Some(s) = stencil(grid, &particles.x[p], &particles.lp[p]) else {
            continue; // cannot happen: active particles are inside the grid
        };
        let base = grid.index([s.ax[0].base, s.ax[1].base, s.ax[2].base]);
        for (node, w, _) in s.nodes(st, base) {
            let r = &mut nodes.rec[node * nf + field];
            for d in 0..3 {
                r[F + d] += w * f[d];
            }
        }
    }
}

fn scatter_chunk<const FORCES: bool>(grid: &Grid, p: &Particles, vel: &[[f64; 3]], c: &mut Chunk) {
    let st = grid.strides();
    let reach = st[0] + st[1] + st[2];
    // Node range of the chunk's stencils.
    let (mut lo, mut hi) = (usize::MAX, 0usize);
    // The same arithmetic as `stencil` (multiplication by 1/h, not division by h): a particle
    // exactly half-way between nodes (one particle per cell) must round to the same node in
    // both, or its stencil falls outside the chunk's range.
    let inv_h = 1.0 / grid.h;
    for i in c.start..c.end {
        if p.status[i] != Status::Active {
            continue;
        }
        let mut centre = 0;
        for d in 0..3 {
            let xi = (p.x[i][d] - grid.origin[d]) * inv_h;
            // active particles are inside the grid (G2P deactivates the others)
            let n = nearest_node(xi, grid.dims[d] - 1).unwrap_or(0);
            centre += (n + 1) * st[d];
        }
        lo = lo.min(centre - reach);
        hi = hi.max(centre + reach + 1);
    }
    if lo >= hi {
        c.lo = 0;
        c.hi = 0;
        return;
    }
    c.lo = lo;
    c.hi = hi;
    let len = hi - lo;
    c.acc.clear();
    c.acc.resize(len, [0.0; 8]);
    for i in c.start..c.end {
        if p.status[i] != Status::Active {
            continue;
        }
        let Some(s) = stencil(grid, &p.x[i], &p.lp[i]) else {
            continue; // cannot happen: G2P deactivates particles that leave the grid
        };
        let mp = p.mass[i];
        let vol = p.vol0[i] * det3(&p.f[i]);
        let sig = p.stress[i];
        let q = p.viscosity(i);
        // −V (σ − q I): the force on node i is this tensor times ∇S.
        let a = [
            -vol * (sig[0] - q),
            -vol * (sig[1] - q),
            -vol * (sig[2] - q),
            -vol * sig[3],
            -vol * sig[4],
            -vol * sig[5],
        ];
        let mv = [mp * vel[i][0], mp * vel[i][1], mp * vel[i][2]];
        let base = grid.index([s.ax[0].base, s.ax[1].base, s.ax[2].base]) - lo;
        for (node, w, g) in s.nodes(st, base) {
            let r = &mut c.acc[node];
            r[M] += w * mp;
            r[P] += w * mv[0];
            r[P + 1] += w * mv[1];
            r[P + 2] += w * mv[2];
            if FORCES {
                r[F] += a[0] * g[0] + a[3] * g[1] + a[4] * g[2];
                r[F + 1] += a[3] * g[0] + a[1] * g[1] + a[5] * g[2];
                r[F + 2] += a[4] * g[0] + a[5] * g[1] + a[2] * g[2];
            }
        }
    }
}

/// Adds the chunk buffers into the nodes, segment by segment, chunks in order.
fn reduce(chunks: &[Chunk], nodes: &mut Nodes) {
    let nf = nodes.nfields;
    nodes
        .rec
        .par_chunks_mut(SEGMENT * nf)
        .enumerate()
        .for_each(|(s, rec)| reduce_segment(chunks, s * SEGMENT, nf, rec));
}

fn reduce_segment(chunks: &[Chunk], seg_lo: usize, nf: usize, rec: &mut [NodeRec]) {
    rec.fill([0.0; 8]);
    let seg_hi = seg_lo + rec.len() / nf;
    for c in chunks {
        let (lo, hi) = (c.lo.max(seg_lo), c.hi.min(seg_hi));
        if lo >= hi {
            continue;
        }
        for node in lo..hi {
            let src = &c.acc[node - c.lo];
            let dst = &mut rec[(node - seg_lo) * nf + c.field];
            for k in 0..7 {
                dst[k] += src[k];
            }
        }
    }
}

//! Grid update and time step: nodal velocities v = p/m and v* = v + (f/m + g) dt on every field
//! (the fields never meet on the grid: bodies in different fields interact through the pair
//! contact of [`crate::solver::contact`]), then the boundary faces; the CFL time step.

use rayon::prelude::*;

use crate::solver::grid::{apply_faces, fold_symmetric, Grid, Nodes, F, M, P};

/// Nodes per parallel task.
const SEGMENT: usize = 4096;

/// What the body force did on the grid in one update: its work Σ m g·(v + v*)/2 dt over
/// the real nodes (exact for the nodal momentum's linear change, after the faces: a fixed
/// node takes none; the ghost layers, images of the nodes inside, are not counted) \[J\] and its impulse Σ m g dt [kg m/s].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BodyForceBook {
    /// Work of the body force \[J\].
    pub work: f64,
    /// Impulse of the body force [kg m/s].
    pub impulse: [f64; 3],
}

/// Grid update of one step (explicit Euler on the nodal momentum) under the body-force
/// acceleration `gravity` \[m/s²\]: v* = v + (f/m + g) dt. Nodes with mass at or below
/// `mass_eps` get zero velocity: what they hold is dropped, so the cutoff must sit far below
/// any weight a particle really gives a node (the simulation uses 1e-24 of the smallest
/// particle mass; 1e-12 leaked 1e-10 of an impact's momentum over 2000 steps, through the
/// contact forces and momenta of stencil-edge nodes). Returns the body force's book (zero
/// without gravity: the sums are skipped).
pub fn grid_update(
    grid: &Grid,
    nodes: &mut Nodes,
    dt: f64,
    mass_eps: f64,
    gravity: [f64; 3],
) -> BodyForceBook {
    fold_symmetric(grid, nodes);
    let g = gravity;
    nodes.rec.par_chunks_mut(SEGMENT).for_each(|recs| {
        for r in recs {
            if r[M] > mass_eps {
                let inv = 1.0 / r[M];
                for d in 0..3 {
                    let v = r[P + d] * inv;
                    r[F + d] = v + (r[F + d] * inv + g[d]) * dt;
                    r[P + d] = v;
                }
            } else {
                for d in 0..3 {
                    r[P + d] = 0.0;
                    r[F + d] = 0.0;
                }
            }
        }
    });
    apply_faces(grid, nodes);
    if g == [0.0; 3] || dt == 0.0 {
        return BodyForceBook::default();
    }
    // the ghost layers hold images of the nodes inside (`apply_faces`): book the real nodes
    // only, storage indices 1..=ncell + 1 on every axis
    let nf = nodes.nfields;
    let [nx, ny, nz] = grid.dims;
    nodes
        .rec
        .par_chunks(nx * ny * nf)
        .enumerate()
        .filter(|(k, _)| *k > 0 && *k < nz - 1)
        .map(|(_, layer)| {
            let mut b = BodyForceBook::default();
            for (j, row) in layer.chunks(nx * nf).enumerate() {
                if j == 0 || j == ny - 1 {
                    continue;
                }
                for r in row[nf..(nx - 1) * nf].iter().filter(|r| r[M] > mass_eps) {
                    for d in 0..3 {
                        // P holds v, F holds v* here
                        b.work += r[M] * g[d] * 0.5 * (r[P + d] + r[F + d]) * dt;
                        b.impulse[d] += r[M] * g[d] * dt;
                    }
                }
            }
            b
        })
        .reduce(BodyForceBook::default, |mut a, b| {
            a.work += b.work;
            for d in 0..3 {
                a.impulse[d] += b.impulse[d];
            }
            a
        })
}

/// CFL time step: dt = cfl h / max over particles of (c_p + |v_p|), reduced by the largest
/// step-cut request of the last update (dt_next ≤ pnewdt dt_last), capped by the time left.
pub fn next_dt(
    cfl: f64,
    h: f64,
    max_speed: f64,
    min_pnewdt: f64,
    dt_last: f64,
    time_left: f64,
) -> f64 {
    let mut dt = cfl * h / max_speed;
    if min_pnewdt < 1.0 && dt_last > 0.0 {
        dt = dt.min(min_pnewdt.max(0.01) * dt_last);
    }
    dt.min(time_left)
}

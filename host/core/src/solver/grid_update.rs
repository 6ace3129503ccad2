//! Grid update and time step: nodal velocities v = p/m and v* = v + (f/m) dt on every field
//! (the fields never meet on the grid: bodies in different fields interact through the pair
//! contact of [`crate::solver::contact`]), then the boundary faces; the CFL time step.

use rayon::prelude::*;

use crate::solver::grid::{apply_faces, fold_symmetric, Grid, Nodes, F, M, P};

/// Nodes per parallel task.
const SEGMENT: usize = 4096;

/// Grid update of one step (explicit Euler on the nodal momentum). Nodes with mass at or
/// below `mass_eps` get zero velocity: what they hold is dropped, so the cutoff must sit far
/// below any weight a particle really gives a node (the simulation uses 1e-24 of the smallest
/// particle mass; 1e-12 leaked 1e-10 of an impact's momentum over 2000 steps, through the
/// contact forces and momenta of stencil-edge nodes).
pub fn grid_update(grid: &Grid, nodes: &mut Nodes, dt: f64, mass_eps: f64) {
    fold_symmetric(grid, nodes);
    nodes.rec.par_chunks_mut(SEGMENT).for_each(|recs| {
        for r in recs {
            if r[M] > mass_eps {
                let inv = 1.0 / r[M];
                for d in 0..3 {
                    let v = r[P + d] * inv;
                    r[F + d] = v + r[F + d] * inv * dt;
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

//! The background grid: geometry (origin, cell size, node counts with one ghost layer on every
//! side), the node-major nodal arrays of every velocity field, and the boundary faces.
//!
//! Grid node (i, j, k) sits at `origin + h (i, j, k)` for i in 0..=ncell; storage adds one
//! ghost node on each side, so storage index s = i + 1 runs over 0..ncell + 3.

/// What a grid face does to the velocity of its nodes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Face {
    /// No constraint: material may leave the grid through it.
    Free,
    /// Symmetry plane (roller): the grid is mirrored about the face; normal velocity zero on
    /// the face, tangential free.
    Symmetric,
    /// Fixed wall (no slip): zero velocity on the face; the grid is mirrored antisymmetrically.
    Fixed,
}

/// Per-node accumulator of one velocity field: mass, momentum (then velocity), internal force
/// (then updated velocity v*). Index constants below.
pub type NodeRec = [f64; 8];

/// Mass \[kg\].
pub const M: usize = 0;
/// Momentum p [kg m/s], replaced by the velocity v^n after the grid update.
pub const P: usize = 1;
/// Force f \[N\], replaced by the updated velocity v* after the grid update.
pub const F: usize = 4;

/// Geometry of the grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// Position of grid node (0, 0, 0) \[m\].
    pub origin: [f64; 3],
    /// Cell size h \[m\].
    pub h: f64,
    /// Cells per axis.
    pub ncell: [usize; 3],
    /// Storage nodes per axis (ncell + 3).
    pub dims: [usize; 3],
    /// Boundary faces: [axis][0 = min, 1 = max].
    pub faces: [[Face; 2]; 3],
}

impl Grid {
    /// A grid of `ncell` cells of size `h` starting at `origin`.
    pub fn new(origin: [f64; 3], h: f64, ncell: [usize; 3], faces: [[Face; 2]; 3]) -> Grid {
        Grid {
            origin,
            h,
            ncell,
            dims: [ncell[0] + 3, ncell[1] + 3, ncell[2] + 3],
            faces,
        }
    }

    /// Number of storage nodes.
    pub fn num_nodes(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    /// Linear storage index.
    #[inline(always)]
    pub fn index(&self, s: [usize; 3]) -> usize {
        s[0] + self.dims[0] * (s[1] + self.dims[1] * s[2])
    }

    /// Strides of the linear storage index along x, y, z.
    #[inline(always)]
    pub fn strides(&self) -> [usize; 3] {
        [1, self.dims[0], self.dims[0] * self.dims[1]]
    }

    /// Upper end of the grid \[m\].
    pub fn max_corner(&self) -> [f64; 3] {
        [
            self.origin[0] + self.h * self.ncell[0] as f64,
            self.origin[1] + self.h * self.ncell[1] as f64,
            self.origin[2] + self.h * self.ncell[2] as f64,
        ]
    }
}

/// Nodal arrays of all velocity fields, node-major: record `node * nfields + field`.
#[derive(Clone, Debug, Default)]
pub struct Nodes {
    /// Number of velocity fields.
    pub nfields: usize,
    /// Mass, momentum/velocity, force/updated velocity.
    pub rec: Vec<NodeRec>,
}

impl Nodes {
    /// Storage for `n` nodes and `nfields` fields.
    pub fn new(n: usize, nfields: usize) -> Nodes {
        Nodes {
            nfields,
            rec: vec![[0.0; 8]; n * nfields],
        }
    }
}

/// Folds the ghost layer of every symmetric or fixed face into the interior (before the grid
/// update): the contribution at ghost node −1 is added to node +1 reflected — the normal
/// component flipped for a symmetric face (mirror image), every component flipped for a fixed
/// face (antisymmetric image, a no-slip wall). A half model then behaves as the full model
/// mirrored about the face.
pub fn fold_symmetric(grid: &Grid, nodes: &mut Nodes) {
    let nf = nodes.nfields;
    for_each_face_pair(grid, |axis, ghost, mirror, face| {
        let kind = grid.faces[axis][face];
        if kind == Face::Free {
            return;
        }
        for f in 0..nf {
            let g = nodes.rec[ghost * nf + f];
            let r = &mut nodes.rec[mirror * nf + f];
            r[M] += g[M];
            for d in 0..3 {
                let sgn = if d == axis || kind == Face::Fixed {
                    -1.0
                } else {
                    1.0
                };
                r[P + d] += sgn * g[P + d];
                r[F + d] += sgn * g[F + d];
            }
        }
    });
}

/// Applies the face conditions to the nodal velocities v (slot P) and v* (slot F) after the
/// grid update: symmetric faces zero the normal component on the face node and mirror the
/// ghost node from node +1; fixed faces zero the velocity on the face node and make the ghost
/// node the antisymmetric image of node +1. (These are the exact values of the mirrored full
/// problem, for v as well as v*.)
pub fn apply_faces(grid: &Grid, nodes: &mut Nodes) {
    let nf = nodes.nfields;
    let st = grid.strides();
    for axis in 0..3 {
        for face in 0..2 {
            let kind = grid.faces[axis][face];
            if kind == Face::Free {
                continue;
            }
            let n = grid.dims[axis];
            // storage layers: ghost, face, mirror (+1 inside)
            let (ghost, on, mirror) = if face == 0 {
                (0, 1, 2)
            } else {
                (n - 1, n - 2, n - 3)
            };
            for_each_in_layer(grid, axis, |base| {
                let (g, o, m) = (
                    base + ghost * st[axis],
                    base + on * st[axis],
                    base + mirror * st[axis],
                );
                for f in 0..nf {
                    match kind {
                        Face::Symmetric => {
                            let src = nodes.rec[m * nf + f];
                            let rec_on = &mut nodes.rec[o * nf + f];
                            rec_on[P + axis] = 0.0;
                            rec_on[F + axis] = 0.0;
                            let rg = &mut nodes.rec[g * nf + f];
                            *rg = src;
                            rg[P + axis] = -src[P + axis];
                            rg[F + axis] = -src[F + axis];
                        }
                        Face::Fixed => {
                            let src = nodes.rec[m * nf + f];
                            let rec_on = &mut nodes.rec[o * nf + f];
                            for d in 0..3 {
                                rec_on[P + d] = 0.0;
                                rec_on[F + d] = 0.0;
                            }
                            let rg = &mut nodes.rec[g * nf + f];
                            *rg = src;
                            for d in 0..3 {
                                rg[P + d] = -src[P + d];
                                rg[F + d] = -src[F + d];
                            }
                        }
                        Face::Free => {}
                    }
                }
            });
        }
    }
}

/// Calls `f(axis, ghost_index, mirror_index, face)` for every node pair of every face layer.
fn for_each_face_pair(grid: &Grid, mut f: impl FnMut(usize, usize, usize, usize)) {
    let st = grid.strides();
    for axis in 0..3 {
        let n = grid.dims[axis];
        for face in 0..2 {
            let (ghost, mirror) = if face == 0 { (0, 2) } else { (n - 1, n - 3) };
            for_each_in_layer(grid, axis, |base| {
                f(
                    axis,
                    base + ghost * st[axis],
                    base + mirror * st[axis],
                    face,
                )
            });
        }
    }
}

/// Calls `f(base)` with the linear index of every node whose `axis` coordinate is 0.
fn for_each_in_layer(grid: &Grid, axis: usize, mut f: impl FnMut(usize)) {
    let st = grid.strides();
    let (a1, a2) = match axis {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    };
    for j in 0..grid.dims[a2] {
        for i in 0..grid.dims[a1] {
            f(i * st[a1] + j * st[a2]);
        }
    }
}

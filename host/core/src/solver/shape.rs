//! GIMP shape functions (Bardenhagen & Kober 2004, "The generalized interpolation material
//! point method", eqs. 28–29 for the 1-D particle-averaged weight) on a regular grid, as a
//! tensor product of three 1-D factors over the 27-node stencil.
//!
//! In units of the cell size h, with r = (x_p − x_i)/h and particle half-width l = l_p/h ≤ ½:
//!
//! | range              | S(r)                          | dS/dr                    |
//! |--------------------|-------------------------------|--------------------------|
//! | \|r\| < l          | 1 − (r² + l²)/(2l)            | −r/l                     |
//! | l ≤ \|r\| < 1 − l  | 1 − \|r\|                     | −sign(r)                 |
//! | 1 − l ≤ \|r\| < 1 + l | (1 + l − \|r\|)²/(4l)      | −sign(r)(1 + l − \|r\|)/(2l) |
//! | otherwise          | 0                             | 0                        |
//!
//! With l ≤ ½ a particle whose nearest node is n touches only nodes n − 1, n, n + 1 on each
//! axis, and the three weights sum to one exactly and reproduce linear functions.

/// Which particle domain the GIMP weights average over.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShapeKind {
    /// Uniform GIMP: the half-width stays h/(2 ppc^(1/3)).
    Ugimp,
    /// Contiguous-particle GIMP: the half-width follows the particle's stretch along each
    /// axis (row norm of F), clamped to h/2.
    Cpgimp,
}

/// One-dimensional GIMP weight and derivative (per unit r) for r in cell units and half-width
/// `l` (cell units, 0 < l ≤ ½). Bardenhagen & Kober (2004) eqs. 28–29.
#[inline(always)]
pub fn gimp_1d(r: f64, l: f64) -> (f64, f64) {
    let a = r.abs();
    let s = if r < 0.0 { -1.0 } else { 1.0 };
    if a < l {
        (1.0 - (r * r + l * l) / (2.0 * l), -r / l)
    } else if a < 1.0 - l {
        (1.0 - a, -s)
    } else if a < 1.0 + l {
        let t = 1.0 + l - a;
        (t * t / (4.0 * l), -s * t / (2.0 * l))
    } else {
        (0.0, 0.0)
    }
}

/// Weights and physical-unit gradients of the three nodes `base`, `base + 1`, `base + 2`
/// (storage indices) along one axis.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Axis {
    /// Storage index of the first of the three nodes.
    pub base: usize,
    /// Weights S.
    pub w: [f64; 3],
    /// Gradients dS/dx \[1/m\].
    pub dw: [f64; 3],
}

impl Axis {
    /// Weights for a particle at `xi` = (x_p − x_0)/h (cell units from node 0) with half-width
    /// `l` (cell units), on a grid whose storage index of node 0 is 1 (one ghost layer).
    /// Returns `None` when the stencil would leave the nodes `0..=max_node` (storage).
    #[inline(always)]
    pub fn new(xi: f64, l: f64, inv_h: f64, max_node: usize) -> Option<Axis> {
        let n = nearest_node(xi, max_node)?;
        let nf = n as f64;
        let mut ax = Axis {
            base: n, // storage index of grid node n - 1
            w: [0.0; 3],
            dw: [0.0; 3],
        };
        for k in 0..3 {
            let r = xi - (nf - 1.0 + k as f64);
            let (w, d) = gimp_1d(r, l);
            ax.w[k] = w;
            ax.dw[k] = d * inv_h;
        }
        Some(ax)
    }
}

/// Nearest grid node n = round(xi) when its stencil n − 1 ..= n + 1 lies inside the storage
/// nodes 0..=max_node (storage index n + 1 ± 1), else None (also for NaN). Truncation after
/// the range check instead of `f64::round`, which is a library call on baseline x86-64.
#[inline(always)]
pub fn nearest_node(xi: f64, max_node: usize) -> Option<usize> {
    let u = xi + 0.5;
    if u >= 0.0 && u < (max_node as f64) - 1.0 {
        Some(u as usize)
    } else {
        None
    }
}

/// The 27-node stencil of one particle: three axes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stencil {
    /// x, y, z factors.
    pub ax: [Axis; 3],
}

impl Stencil {
    /// Weight and gradient of stencil node (a, b, c), each in 0..3.
    #[inline(always)]
    pub fn node(&self, a: usize, b: usize, c: usize) -> (f64, [f64; 3]) {
        let [x, y, z] = &self.ax;
        let wyz = y.w[b] * z.w[c];
        (
            x.w[a] * wyz,
            [
                x.dw[a] * wyz,
                x.w[a] * y.dw[b] * z.w[c],
                x.w[a] * y.w[b] * z.dw[c],
            ],
        )
    }
}

impl Stencil {
    /// The 27 nodes of the stencil, z slowest and x fastest, as (linear node index, weight
    /// S, gradient ∇S \[1/m\]); `strides` are the grid's linear strides and `first` the
    /// linear index of node (0, 0, 0) of the stencil. No allocation: the iterator carries the
    /// y–z factors of the current row of three x nodes.
    #[inline(always)]
    pub fn nodes(&self, strides: [usize; 3], first: usize) -> StencilNodes<'_> {
        let mut it = StencilNodes {
            s: self,
            strides,
            first,
            cx: 0,
            cy: 0,
            cz: 0,
            row: 0,
            wyz: 0.0,
            gy: 0.0,
            gz: 0.0,
        };
        it.load_row();
        it
    }
}

/// Iterator over the nodes of a [`Stencil`] (see [`Stencil::nodes`]).
#[derive(Clone, Debug)]
pub struct StencilNodes<'a> {
    s: &'a Stencil,
    strides: [usize; 3],
    first: usize,
    cx: usize,
    cy: usize,
    cz: usize,
    row: usize,
    wyz: f64,
    gy: f64,
    gz: f64,
}

impl StencilNodes<'_> {
    /// The y–z factors of row (cy, cz): S_y S_z, dS_y S_z, S_y dS_z.
    #[inline(always)]
    fn load_row(&mut self) {
        let [_, ay, az] = &self.s.ax;
        let (cy, cz) = (self.cy, self.cz);
        self.row = self.first + cz * self.strides[2] + cy * self.strides[1];
        self.wyz = ay.w[cy] * az.w[cz];
        self.gy = ay.dw[cy] * az.w[cz];
        self.gz = ay.w[cy] * az.dw[cz];
    }
}

impl Iterator for StencilNodes<'_> {
    type Item = (usize, f64, [f64; 3]);

    #[inline(always)]
    fn next(&mut self) -> Option<Self::Item> {
        if self.cx == 3 {
            if self.cz == 3 {
                return None;
            }
            self.cx = 0;
            self.cy += 1;
            if self.cy == 3 {
                self.cy = 0;
                self.cz += 1;
                if self.cz == 3 {
                    self.cx = 3;
                    return None;
                }
            }
            self.load_row();
        }
        let cx = self.cx;
        self.cx += 1;
        let ax = &self.s.ax[0];
        let w = ax.w[cx] * self.wyz;
        Some((
            self.row + cx,
            w,
            [ax.dw[cx] * self.wyz, ax.w[cx] * self.gy, ax.w[cx] * self.gz],
        ))
    }
}

/// Half-width in cell units of a uGIMP particle with `ppc` particles per cell (ppc = n³):
/// l = 1/(2n).
pub fn ugimp_half_width(per_axis: usize) -> f64 {
    0.5 / per_axis as f64
}

/// cpGIMP half-width along each axis (cell units): l0 times the norm of row d of F (the
/// axis-d extent of the deformed particle for an axis-aligned stretch, rotation-invariant
/// for a rigid rotation), clamped to [1e-3, ½].
#[inline(always)]
pub fn cpgimp_half_width(l0: f64, f: &[f64; 9]) -> [f64; 3] {
    let mut l = [0.0; 3];
    for (d, ld) in l.iter_mut().enumerate() {
        let row = (f[3 * d] * f[3 * d] + f[3 * d + 1] * f[3 * d + 1] + f[3 * d + 2] * f[3 * d + 2])
            .sqrt();
        *ld = (l0 * row).clamp(1e-3, 0.5);
    }
    l
}

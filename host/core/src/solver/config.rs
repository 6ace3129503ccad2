//! What the solver needs to know about a run: plain values, filled in by the scene layer
//! (the scene input above it), so that the solver never reads the scene format.

use crate::solver::contact::ContactLaw;
use crate::solver::grid::Face;
use crate::solver::shape::ShapeKind;

/// Explicit step variant.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scheme {
    /// Update stress last: L from the updated grid velocities v* (the default).
    Usl,
    /// Modified USL (Sulsky et al. 1995): the updated particle momenta are re-mapped to the
    /// grid and L is taken from those velocities; much less numerical dissipation in impacts
    /// of elastic bodies (Bardenhagen 2002), one extra transfer per step.
    Musl,
}

/// What the host does with a particle whose material update fails even after sub-stepping.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorPolicy {
    /// Stop the run with a message naming the particle.
    Abort,
    /// Remove the particle (booked as outflow) and go on; counted in the summary.
    Erode,
}

/// The solver's configuration of a run.
#[derive(Clone, Debug)]
pub struct SolverConfig {
    /// Grid origin \[m\].
    pub origin: [f64; 3],
    /// Cells per axis.
    pub ncell: [usize; 3],
    /// Cell size \[m\].
    pub cell_size: f64,
    /// Particles per axis per cell (ppc = n³).
    pub per_axis: usize,
    /// uGIMP or cpGIMP.
    pub shape: ShapeKind,
    /// Boundary faces [axis][min, max].
    pub faces: [[Face; 2]; 3],
    /// End time \[s\].
    pub end_time: f64,
    /// CFL number.
    pub cfl: f64,
    /// Step limit.
    pub max_steps: Option<u64>,
    /// Artificial viscosity (A1, A2), None when off.
    pub viscosity: Option<(f64, f64)>,
    /// Pair contact between velocity fields.
    pub contact: ContactLaw,
    /// Step variant.
    pub scheme: Scheme,
    /// PIC fraction β of the velocity update (0 = FLIP).
    pub pic_fraction: f64,
    /// Use XPIC(2) instead of PIC for the β part (needs pic_fraction > 0).
    pub xpic: bool,
    /// Failed-update policy.
    pub on_material_error: ErrorPolicy,
    /// Body-force acceleration g \[m/s²\] (zero: none).
    pub gravity: [f64; 3],
    /// Time over which the body force rises linearly from zero to `gravity` \[s\] (0: at once).
    pub gravity_ramp: f64,
    /// Particles per P2G chunk (None: automatic).
    pub chunk: Option<usize>,
    /// Number of velocity fields.
    pub fields: usize,
    /// Body names, by body index (for messages).
    pub body_names: Vec<String>,
    /// Material names, by material index (for messages).
    pub material_names: Vec<String>,
}

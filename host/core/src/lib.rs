//! `brittle-core`: the bundled explicit 3-D GIMP host of the Tonge–Ramesh library, in layers
//! (each imports only the ones below it):
//!
//! 1. [`solver`]: particles, grid, shape functions and stencil, P2G / G2P, grid update,
//!    pair contact, material phase, balances, and the [`solver::sim::Simulation`] with its
//!    step. Depends on the library only.
//! 2. [`input`] (TOML scenes, material tables, seeding) and the run outputs ([`output`]:
//!    VTU/PVD, CSV, JSON; [`run`]: the time loop with its [`run::RunObserver`] hooks;
//!    [`measure`]: momenta and zero crossings that examples and verification cases measure).
//! 3. [`impact`]: crater, failed zone, damage fronts, the [`impact::ImpactTracker`] observer
//!    and its per-run figures.
//! 4. [`examples`]: the quick example scenes of `brittle run --example NAME`, each with the
//!    observer that compares what it measures with the exact answer.
//!
//! The host drives the library through its flat-state batch interface
//! (`tonge_ramesh::batch::update_batch`, the function the C ABI wraps).
#![warn(missing_docs)]
// Index loops over the fixed 3-, 6- and 9-component arrays read as the formulas they implement.
#![allow(clippy::needless_range_loop)]
// `!(x > 0.0)` is used on purpose: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod examples;
pub mod impact;
pub mod input;
pub mod measure;
pub mod output;
pub mod run;
pub mod solver;

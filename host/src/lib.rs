//! `brittle`: the bundled explicit 3-D GIMP host of the Tonge–Ramesh library.
//!
//! The host drives the library through its flat-state batch interface
//! (`tonge_ramesh::batch::update_batch`, the function the C ABI wraps). One step
//! ([`sim::Simulation::step`]) reads as the algorithm, one phase per module:
//! [`p2g`] → [`solver`] (grid update, [`contact`], faces of [`grid`]) → [`g2p`] →
//! [`constitutive`] (library update, shock heating), with [`measure`] keeping the balances.
//! Scenes are TOML ([`scene`]); outputs are VTU/PVD, CSV and JSON ([`output`]).
#![warn(missing_docs)]
// Index loops over the fixed 3-, 6- and 9-component arrays read as the formulas they implement.
#![allow(clippy::needless_range_loop)]
// `!(x > 0.0)` is used on purpose: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod batch_timing;
pub mod cli;
pub mod constitutive;
pub mod contact;
pub mod effects;
pub mod figures;
pub mod g2p;
pub mod grid;
pub mod impact;
pub mod matspec;
pub mod measure;
pub mod output;
pub mod p2g;
pub mod particles;
pub mod report;
pub mod run;
pub mod scene;
pub mod seed;
pub mod shape;
pub mod sim;
pub mod solver;
pub mod study;

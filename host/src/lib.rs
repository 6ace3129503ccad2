//! `brittle`: the command line of the bundled explicit 3-D GIMP host of the Tonge–Ramesh
//! library ([`cli`]), with the material cards of `brittle props` ([`props`]). The solver,
//! scene input, run outputs and impact measurements are in `brittle-core`; the report
//! generators in `brittle-reports`.
#![warn(missing_docs)]

pub mod cli;
pub mod props;

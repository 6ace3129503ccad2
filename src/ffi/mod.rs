//! The foreign-function boundary: every `extern "C"` function and all of the library's
//! unsafe code. The core modules carry `#![forbid(unsafe_code)]`.
//!
//! - [`capi`]: the `tr_*` functions and their `#[repr(C)]` types (the header is generated
//!   from it and [`umat`]).
//! - [`umat`]: the Abaqus entry points `umat_` and `vumat_`.
//! - `boundary`: the panic guard, the failure type and message buffers, shared by both.
//! - `pointers`: pointer, length and stride checks, and the slices made from checked
//!   pointers.
//! - `status`: core outcomes to ABI status codes and C step reports.
//! - `prop_strings`: the static C strings of the property table.

mod boundary;
pub mod capi;
mod pointers;
mod prop_strings;
mod status;
pub mod umat;

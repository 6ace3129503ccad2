//! The solver: particles, grid, GIMP shape functions and their stencil, the transfers (P2G,
//! G2P), the grid update, pair contact, the material phase and the balances, and the
//! [`sim::Simulation`] with its step. It depends on the library only: no scene format, no
//! files, no measurements, no plots (`tests/layering.rs` checks the imports).

pub mod balance;
pub mod config;
pub mod constitutive;
pub mod contact;
pub mod g2p;
pub mod grid;
pub mod grid_update;
pub mod p2g;
pub mod particles;
pub mod scratch;
pub mod shape;
pub mod sim;
pub mod timing;

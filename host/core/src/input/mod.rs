//! Scene input: the TOML scene format ([`scene`]), material tables ([`matspec`]), the
//! `[impact]` table ([`impact_spec`]), particle seeding ([`seed`]) and the building of a
//! [`Simulation`] from a scene ([`build`]).

pub mod build;
pub mod impact_spec;
pub mod matspec;
pub mod scene;
pub mod seed;

pub use build::Simulation;

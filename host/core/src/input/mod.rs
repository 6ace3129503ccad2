//! Scene input: the TOML scene format ([`scene`]), material tables ([`matspec`]), the
//! `[impact]` table ([`impact_spec`]), the key schema of all three ([`schema`], behind
//! `docs/scene.md`), particle seeding ([`seed`]) and the building of a
//! [`Simulation`] from a scene ([`build`]).

pub mod build;
pub mod impact_spec;
pub mod matspec;
pub mod scene;
pub mod schema;
pub mod seed;

pub use build::Simulation;

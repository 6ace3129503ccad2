//! # tonge_ramesh
//!
//! The Tonge–Ramesh micromechanics model for high-rate brittle failure (Tonge, Kimberley and
//! Ramesh, "A Consistent Scaling Framework for Simulating High Rate Brittle Failure
//! Problems"), with the default formulation of `MODEL_SPEC.md` §21–23: finite-deformation
//! elasticity, a Mie–Grüneisen equation of state, isentropic heating, wing-crack damage over a
//! binned bounded-Pareto flaw distribution with self-consistent crack interaction,
//! damage-degraded moduli and failure.
//!
//! One picture: **properties → [`Material`] → per-point state → [`Material::update`]**, used in
//! the same way by the Rust host, by C and Fortran codes through the C ABI, and by the tests.
//!
//! ```
//! use tonge_ramesh::{Material, Params};
//! let m = Material::new(Params::preset("basalt").unwrap()).unwrap();
//! let mut state = vec![0.0; m.state_len()];
//! m.init_state(&mut state).unwrap();
//! let f0 = tonge_ramesh::tensor::IDENTITY;
//! let mut f1 = f0;
//! f1[0] = 0.999; // 0.1 % uniaxial compression
//! let mut stress = [0.0; 6];
//! let info = m.update(1e-7, &f0, &f1, &mut stress, &mut state).unwrap();
//! assert!(stress[0] < 0.0 && info.wave_speed > 5000.0);
//! ```
#![warn(missing_docs)]

pub mod batch;
pub mod driver;
pub mod eos;
pub mod ffi;
pub mod flaws;
pub mod interaction;
pub mod layout;
pub mod material;
pub mod numfmt;
pub mod params;
pub mod sampling;
pub mod tensor;

pub use ffi::{capi, umat};

pub use layout::StateLayout;
pub use material::{Degradation, Material, Reliability, StepInfo, UpdateError, UpdateErrorKind};
pub use params::{BinRule, DamageModel, Effects, EosModel, ParamError, Params, PROPERTIES};

//! Helpers shared by the integration tests (each test file uses only some of them).
#![allow(dead_code)]

use tonge_ramesh::params::property_index;
pub use tonge_ramesh::tensor::diag;
use tonge_ramesh::tensor::Mat3;
use tonge_ramesh::{Material, Params};

/// A preset with some properties changed (validated once, after every change).
pub fn params(name: &str, sets: &[(&str, f64)]) -> Params {
    let mut p = Params::preset(name).unwrap();
    for &(k, v) in sets {
        p.set_unchecked(property_index(k).unwrap(), v);
    }
    p.validate().unwrap_or_else(|e| panic!("{e}"));
    p
}

/// The material of [`params`].
pub fn material(name: &str, sets: &[(&str, f64)]) -> Material {
    Material::new(params(name, sets)).unwrap()
}

/// A freshly initialised state of `m`.
pub fn fresh(m: &Material) -> Vec<f64> {
    let mut s = vec![0.0; m.state_len()];
    m.init_state(&mut s).unwrap();
    s
}

/// An axisymmetric stretch F = diag(e^axial, e^lateral, e^lateral) (logarithmic strains).
pub fn stretch(axial: f64, lateral: f64) -> Mat3 {
    diag(axial.exp(), lateral.exp(), lateral.exp())
}

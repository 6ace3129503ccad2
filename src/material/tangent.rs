//! The algorithmic tangent of one increment, for hosts that solve their equilibrium by
//! Newton's method (`umat_` with `tangent = 1`, `tr_material_update_tangent`): the
//! derivative of the end-of-increment Cauchy stress with respect to the end-of-increment
//! strain, the state at the start of the increment held fixed, by central differences of the
//! whole update ([`Material::update`]) in the six strain directions.
//!
//! Central, not forward, differences, at twice the cost (12 extra updates, about 13
//! updates per call): with the default integrator (1, wings stopped at their K_I = K_IC
//! equilibrium inside a sub-step) the update is not differentiable along a loading path,
//! its one-sided slopes in the damage-driving directions differing by up to a third near
//! the peak (basalt in uniaxial stress at 0.63 % strain: d sigma_11 / d eps_22 = 4.6e10 Pa
//! forward and 3.5e10 Pa backward, unchanged from h = 1e-11 to 1e-8). A forward difference
//! picks one side, and a Newton iteration on it converges linearly (residual ratio 0.27,
//! 6-7 iterations per increment near the peak); the central difference averages the two
//! slopes, and the same iteration converges in 3 (`cargo run --release --example
//! umat_newton`), fewer updates per increment in all. The truncation error of the central
//! difference, of order h^2 / (strain scale of the response)^2 ~ (1e-8 / 1e-3)^2, is
//! negligible; the step [`TANGENT_STEP`] = 1e-8 is about sqrt(machine epsilon) times the
//! size of F's components (order 1), so the round-off of the stress difference stays near
//! 1e-8 of the stress over the strain. The matrix is not symmetrised: damage growth is not
//! associated with the elastic potential, so the tangent of the increment is unsymmetric
//! once wings grow, and its symmetric part would slow Newton there (hosts that solve with a
//! symmetric matrix, as Abaqus without UNSYMM, take the symmetric part themselves).
#![forbid(unsafe_code)]

use super::report::{StepInfo, UpdateError};
use super::Material;
use crate::tensor::{mul, Mat3, Voigt};

/// Central-difference step in strain (engineering shear for the shear directions): about
/// sqrt(machine epsilon) times F's components, see the module docs.
pub const TANGENT_STEP: f64 = 1e-8;

/// How a strain perturbation δε (symmetric) enters the end-of-increment deformation
/// gradient F1, i.e. which strain the tangent differentiates by.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StrainMeasure {
    /// F1 + δε F1 = (I + δε) F1: δε is a strain increment of the current configuration (the
    /// rate of deformation times the step), Abaqus's convention for DDSDDE with finite
    /// strain.
    Spatial,
    /// F1 + δε: small-strain kinematics, F = I + ε, so δε perturbs ε itself.
    Additive,
}

/// Tensor indices (i, j) of the Voigt components 11, 22, 33, 12, 13, 23.
const VOIGT_PAIRS: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];

impl StrainMeasure {
    /// F1 perturbed by `h` in Voigt strain direction `j` (11, 22, 33, 12, 13, 23; the shears
    /// engineering: δε_ij = δε_ji = h/2).
    fn perturb(self, f1: &Mat3, j: usize, h: f64) -> Mat3 {
        let (a, b) = VOIGT_PAIRS[j];
        let mut de = [0.0; 9];
        if a == b {
            de[3 * a + a] = h;
        } else {
            de[3 * a + b] = 0.5 * h;
            de[3 * b + a] = 0.5 * h;
        }
        // additive: F1 + δε; spatial: F1 + δε F1
        let d = match self {
            StrainMeasure::Additive => de,
            StrainMeasure::Spatial => mul(&de, f1),
        };
        std::array::from_fn(|k| f1[k] + d[k])
    }
}

impl Material {
    /// [`Material::update`] that also returns the algorithmic tangent of the increment:
    /// `tangent[6 * i + j]` = ∂σ_i/∂ε_j (Pa; Voigt 11, 22, 33, 12, 13, 23, engineering shear
    /// strains), the strain entering F1 as `measure` says, by central differences of the
    /// whole update from the start-of-increment state (module docs). `state` is read as the
    /// start-of-increment state and, on success, holds the end of the increment; on error
    /// nothing is written. A direction with one perturbed update not admissible (F1 at the
    /// edge of the EOS range) is differenced one-sided; with neither, its column is the
    /// undamaged isotropic one.
    #[allow(clippy::too_many_arguments)]
    pub fn update_with_tangent(
        &self,
        dt: f64,
        f0: &Mat3,
        f1: &Mat3,
        stress: &mut Voigt,
        state: &mut [f64],
        measure: StrainMeasure,
        tangent: &mut [f64; 36],
    ) -> Result<StepInfo, UpdateError> {
        self.check_call(dt, state.len())?;
        // `state` stays the start of the increment until the end; the end and the trials
        // are updated from copies of it
        let start: &[f64] = state;
        let mut end = start.to_vec();
        let mut sig = [0.0; 6];
        let info = self.update_checked(dt, [f0, f1], &mut sig, &mut end)?;
        let mut trial = start.to_vec();
        let undamaged =
            isotropic_stiffness(self.params.bulk_modulus(), self.params.shear_modulus());
        let mut eval = |f: &Mat3| -> Option<Voigt> {
            trial.copy_from_slice(start);
            let mut s = [0.0; 6];
            self.update_checked(dt, [f0, f], &mut s, &mut trial)
                .ok()
                .map(|_| s)
        };
        let h = TANGENT_STEP;
        let mut t = [0.0; 36];
        for j in 0..6 {
            let plus = eval(&measure.perturb(f1, j, h));
            let minus = eval(&measure.perturb(f1, j, -h));
            // Central where both sides are admissible, else one-sided.
            let column = match (plus, minus) {
                (Some(p), Some(q)) => Some((p, q, 2.0 * h)),
                (Some(p), None) => Some((p, sig, h)),
                (None, Some(q)) => Some((sig, q, h)),
                (None, None) => None,
            };
            for i in 0..6 {
                t[6 * i + j] = match column {
                    Some((p, q, step)) => (p[i] - q[i]) / step,
                    None => undamaged[6 * i + j],
                };
            }
        }
        *tangent = t;
        state.copy_from_slice(&end);
        *stress = sig;
        Ok(info)
    }
}

/// Isotropic stiffness with bulk modulus `k` and shear modulus `g`, row-major 6x6 in library
/// Voigt order (engineering shear strains): λ + 2G on the normal diagonal, λ = K − 2G/3 off
/// it, G on the shear diagonal.
pub fn isotropic_stiffness(k: f64, g: f64) -> [f64; 36] {
    let lambda = k - 2.0 * g / 3.0;
    std::array::from_fn(|n| match (n / 6, n % 6) {
        (i, j) if i < 3 && j < 3 => lambda + if i == j { 2.0 * g } else { 0.0 },
        (i, j) if i >= 3 && i == j => g,
        _ => 0.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;
    use crate::tensor::IDENTITY;

    /// Damage off, linear EOS, no heating: the tangent at rest is the isotropic stiffness
    /// of K0 = rho0 C0^2 and G0 (spec 22.1), in both measures.
    #[test]
    fn elastic_tangent_at_rest_is_the_isotropic_stiffness() {
        let mut p = Params::preset("basalt").unwrap();
        for (k, v) in [("damage_model", 0.0), ("eos_model", 0.0), ("heating", 0.0)] {
            p.set(k, v).unwrap();
        }
        let m = Material::new(p.clone()).unwrap();
        let (k0, g0) = (p.bulk_modulus(), p.shear_modulus());
        for measure in [StrainMeasure::Spatial, StrainMeasure::Additive] {
            let mut x = vec![0.0; m.state_len()];
            m.init_state(&mut x).unwrap();
            let (mut s, mut t) = ([0.0; 6], [0.0; 36]);
            m.update_with_tangent(0.0, &IDENTITY, &IDENTITY, &mut s, &mut x, measure, &mut t)
                .unwrap();
            for i in 0..6 {
                for j in 0..6 {
                    let want = match (i < 3, j < 3) {
                        (true, true) if i == j => k0 + 4.0 * g0 / 3.0,
                        (true, true) => k0 - 2.0 * g0 / 3.0,
                        (false, false) if i == j => g0,
                        _ => 0.0,
                    };
                    assert!(
                        (t[6 * i + j] - want).abs() < 1e-5 * k0,
                        "{measure:?} ({i}, {j}): {:e} vs {want:e}",
                        t[6 * i + j]
                    );
                }
            }
        }
    }

    #[test]
    fn the_update_is_the_plain_update_and_the_start_state_is_reused() {
        let m = Material::new(Params::preset("basalt").unwrap()).unwrap();
        let mut x0 = vec![0.0; m.state_len()];
        m.init_state(&mut x0).unwrap();
        let mut f1 = IDENTITY;
        (f1[0], f1[4], f1[8], f1[1]) = (0.995, 1.0012, 1.0012, 1e-4);
        let (mut a, mut b) = (x0.clone(), x0.clone());
        let (mut sa, mut sb, mut t) = ([0.0; 6], [0.0; 6], [0.0; 36]);
        let ia = m.update(1e-6, &IDENTITY, &f1, &mut sa, &mut a).unwrap();
        let ib = m
            .update_with_tangent(
                1e-6,
                &IDENTITY,
                &f1,
                &mut sb,
                &mut b,
                StrainMeasure::Spatial,
                &mut t,
            )
            .unwrap();
        assert_eq!((sa, &a, ia), (sb, &b, ib));
        assert!(t.iter().all(|v| v.is_finite()));
    }
}

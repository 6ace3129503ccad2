//! The elastic response at fixed damage: kinematics, the macroscopic Cauchy stress, the
//! stored energy and the wave speed (MODEL_SPEC §22.3 a, c, g; §23.7).
#![forbid(unsafe_code)]

use super::report::{err, StepInfo, UpdateError, UpdateErrorKind};
use super::Material;
use crate::eos::EosPoint;
use crate::numfmt::{plain, plain_sig};
use crate::tensor::{det, left_cauchy_green, Mat3, Voigt};

/// The damage-independent part of the stress at one F and θ (§22.3 a, c).
#[derive(Clone, Copy, Debug)]
pub(super) struct Kinematics {
    pub(super) j: f64,
    pub(super) bbar: Voigt,
    pub(super) tr_bbar: f64,
    pub(super) eos: EosPoint,
}

impl Material {
    /// Checks an evaluation point's kinematics (§22.5 step 1, §22.3 e item 1).
    pub(super) fn check_kinematics(&self, f: &Mat3, what: &str) -> Result<f64, UpdateError> {
        let j = det(f);
        if j.is_nan() || j <= 0.0 {
            return Err(err(
                UpdateErrorKind::NonPhysical,
                format!("det F must be > 0 at {what}, got {}", plain(j)),
            ));
        }
        if 1.0 - j >= self.eos.eta_cap() {
            return Err(err(
                UpdateErrorKind::NonPhysical,
                format!(
                    "compression 1 - det F at {what} must be < eta_cap = {}, got {} (J = {})",
                    plain_sig(self.eos.eta_cap(), 6),
                    plain_sig(1.0 - j, 6),
                    plain(j)
                ),
            ));
        }
        Ok(j)
    }

    /// Macroscopic Cauchy stress (§22.3 c); returns (σ, EOS point, tr b̄).
    #[inline]
    pub(super) fn stress(
        &self,
        f: &Mat3,
        theta: f64,
        d: f64,
        failed: bool,
    ) -> (Voigt, EosPoint, f64) {
        let k = self.kinematics(f, theta);
        (self.stress_at(&k, d, failed), k.eos, k.tr_bbar)
    }

    /// What the stress needs from F and θ, independent of damage: J, b̄ = J^{−2/3} F Fᵀ,
    /// tr b̄ and the undamaged EOS point (§22.3 a, c).
    #[inline]
    pub(super) fn kinematics(&self, f: &Mat3, theta: f64) -> Kinematics {
        self.kinematics_with_det(f, det(f), theta)
    }

    /// [`Material::kinematics`] with J = det F already known.
    #[inline]
    pub(super) fn kinematics_with_det(&self, f: &Mat3, j: f64, theta: f64) -> Kinematics {
        let eos = self.eos.evaluate(j, theta);
        let b = left_cauchy_green(f);
        let cj = j.cbrt();
        let s = 1.0 / (cj * cj);
        let bbar = [b[0] * s, b[1] * s, b[2] * s, b[3] * s, b[4] * s, b[5] * s];
        Kinematics {
            j,
            bbar,
            tr_bbar: bbar[0] + bbar[1] + bbar[2],
            eos,
        }
    }

    /// σ = −κ_p P0 I + κ_G G0 dev(b̄)/J at damage `d`, or the failed stress (9) (§22.3 c).
    #[inline]
    pub(super) fn stress_at(&self, k: &Kinematics, d: f64, failed: bool) -> Voigt {
        let p0 = k.eos.pressure;
        if failed {
            // Paper eq. (9).
            let p = if p0 > 0.0 {
                self.degradation.kappa1 * p0
            } else {
                0.0
            };
            return [-p, -p, -p, 0.0, 0.0, 0.0];
        }
        let bb = &k.bbar;
        let kp = self.degradation.pressure_factor(d, p0);
        let kg = self.degradation.shear_factor(d);
        let mu = kg * self.g0 / k.j;
        let m = k.tr_bbar / 3.0;
        let p = kp * p0;
        [
            -p + mu * (bb[0] - m),
            -p + mu * (bb[1] - m),
            -p + mu * (bb[2] - m),
            mu * bb[3],
            mu * bb[4],
            mu * bb[5],
        ]
    }

    /// Stored energy per reference volume W (§22.3 g).
    #[inline]
    pub(super) fn stored_energy(&self, eos: &EosPoint, tr_bbar: f64, d: f64, failed: bool) -> f64 {
        let p0 = eos.pressure;
        if failed {
            if p0 > 0.0 {
                self.degradation.kappa1 * self.rho0 * eos.energy
            } else {
                0.0
            }
        } else {
            self.degradation.pressure_factor(d, p0) * self.rho0 * eos.energy
                + 0.5 * self.degradation.shear_factor(d) * self.g0 * (tr_bbar - 3.0)
        }
    }

    /// Fills the report's wave speed and stored energy (§22.5 step 9, §23.7).
    pub(super) fn finish(
        &self,
        info: &mut StepInfo,
        j: f64,
        eos: &EosPoint,
        tr: f64,
        d: f64,
        failed: bool,
    ) {
        let rho = self.rho0 / j;
        let kt = eos.tangent_modulus;
        let c2 = if failed {
            if eos.pressure > 0.0 {
                j * self.degradation.kappa1 * kt / rho
            } else {
                0.0
            }
        } else {
            let kp = self.degradation.pressure_factor(d, eos.pressure);
            let kg = self.degradation.shear_factor(d);
            (j * kp * kt + 4.0 / 3.0 * kg * self.g0 * (tr / 3.0) / j) / rho
        };
        info.wave_speed = c2.max(0.0).sqrt();
        info.stored_energy = self.stored_energy(eos, tr, d, failed) / self.rho0;
        info.pressure0 = eos.pressure;
    }
}

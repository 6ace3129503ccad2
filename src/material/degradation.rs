//! Degradation of the moduli by damage (paper eqs. 4–6, with the κ2 floor of hazard H-21
//! when failure is off), the failed point's bulk factor (paper eq. 9), and the drops of the
//! factors over a damage increment, which give its dissipation (MODEL_SPEC §22.5 step 5.6,
//! §23.2).
#![forbid(unsafe_code)]

use super::Material;
use crate::params::Params;

/// The degradation constants of one material and the factors they give at a damage D: what
/// multiplies G0 (κ_G) and the undamaged pressure P0 (κ_p) in the stress.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Degradation {
    /// Slope a_p of κ* = 1 − a_p D (paper eq. 5).
    pub a_p: f64,
    /// Slope a_G of κ_G = 1 − a_G D (paper eq. 4).
    pub a_g: f64,
    /// κ1: floor of κ_p in compression (paper eq. 6) and the failed bulk factor (eq. 9).
    pub kappa1: f64,
    /// κ2: failure threshold on min(κ*, κ_G) (spec 9.2), and the floor of κ* and κ_G when
    /// failure is off.
    pub kappa2: f64,
    /// Failure switched on (`failure = 1`); when off, κ* and κ_G are floored at κ2.
    pub failure: bool,
    /// The damages where the floors take over: κ* = κ1 (compression, eq. 6), and κ* = κ2,
    /// κ_G = κ2 when failure is off (∞ when it is on), for [`Degradation::factor_drops`].
    floors: [f64; 3],
}

impl Degradation {
    /// The constants of validated parameters: (a_p, a_G) from ν0 (paper eqs. 4–5), κ1, κ2 and
    /// the failure switch.
    pub fn new(params: &Params) -> Degradation {
        let (a_p, a_g) = params.degradation_slopes();
        let (kappa1, kappa2) = (params.kappa1(), params.kappa2());
        let failure = params.effects().failure;
        let no_fail_floor = |slope: f64| {
            if failure {
                f64::INFINITY
            } else {
                (1.0 - kappa2) / slope
            }
        };
        Degradation {
            a_p,
            a_g,
            kappa1,
            kappa2,
            failure,
            floors: [(1.0 - kappa1) / a_p, no_fail_floor(a_p), no_fail_floor(a_g)],
        }
    }

    /// 1 − `slope` D, floored at κ2 when failure is switched off, so that a point that
    /// cannot fail keeps a residual stiffness instead of a negative one (H-21).
    #[inline]
    fn degraded(&self, slope: f64, d: f64) -> f64 {
        let k = 1.0 - slope * d;
        if self.failure {
            k
        } else {
            k.max(self.kappa2)
        }
    }

    /// κ* = 1 − a_p D (paper eq. 5), floored at κ2 when failure is off (H-21).
    #[inline]
    pub fn bulk_factor(&self, d: f64) -> f64 {
        self.degraded(self.a_p, d)
    }

    /// κ_G = 1 − a_G D (paper eq. 4), floored at κ2 when failure is off (H-21): the factor
    /// of G0 in the stress of an unfailed point.
    #[inline]
    pub fn shear_factor(&self, d: f64) -> f64 {
        self.degraded(self.a_g, d)
    }

    /// κ_p = max(κ*, κ1) in compression (P0 > 0), else κ* (paper eq. 6): the factor of the
    /// undamaged pressure `p0` in the stress of an unfailed point at damage `d`.
    #[inline]
    pub fn pressure_factor(&self, d: f64, p0: f64) -> f64 {
        let ks = self.bulk_factor(d);
        if p0 > 0.0 {
            ks.max(self.kappa1)
        } else {
            ks
        }
    }

    /// The factor of the undamaged pressure `p0` in the stress of a failed point: κ1 in
    /// compression, 0 in tension (paper eq. 9).
    #[inline]
    pub fn failed_pressure_factor(&self, p0: f64) -> f64 {
        if p0 > 0.0 {
            self.kappa1
        } else {
            0.0
        }
    }

    /// The factor of `p0` at a point with damage `d`, failed or not (paper eqs. 6, 9).
    #[inline]
    pub fn point_pressure_factor(&self, d: f64, p0: f64, failed: bool) -> f64 {
        if failed {
            self.failed_pressure_factor(p0)
        } else {
            self.pressure_factor(d, p0)
        }
    }

    /// The drops (κ_p(d0) − κ_p(d1), κ_G(d0) − κ_G(d1)) of the pressure and shear factors
    /// of an unfailed point at undamaged pressure `p0` over d0 ≤ d1 (paper eqs. 4–6 with
    /// their floors), each as slope × the part of [d0, d1] below the D where the factor's
    /// floor takes over: the same numbers as the difference of the factors, without its
    /// cancellation when d1 − d0 is round-off small.
    #[inline]
    pub fn factor_drops(&self, d0: f64, d1: f64, p0: f64) -> (f64, f64) {
        let drop = |slope: f64, d_floor: f64| slope * (d1.min(d_floor) - d0.min(d_floor)).max(0.0);
        // κ1 > κ2: in compression the κ1 floor is the one that takes over
        let [bulk_compression, bulk_tension, shear] = self.floors;
        let bulk = if p0 > 0.0 {
            bulk_compression
        } else {
            bulk_tension
        };
        (drop(self.a_p, bulk), drop(self.a_g, shear))
    }

    /// True when a point at damage `d` fails: failure on and min(κ*, κ_G) < κ2 (spec 9.2,
    /// §22.5 step 5.7).
    #[inline]
    pub fn fails_at(&self, d: f64) -> bool {
        self.failure && self.bulk_factor(d).min(self.shear_factor(d)) < self.kappa2
    }
}

impl Material {
    /// The degradation constants and factors (paper eqs. 4–6, 9).
    pub fn degradation(&self) -> &Degradation {
        &self.degradation
    }

    /// Degradation factor κ_p of the pressure at damage `d` and undamaged pressure `p0`
    /// (paper eq. 6): what multiplies P0 in the stress of an unfailed point.
    pub fn pressure_degradation(&self, d: f64, p0: f64) -> f64 {
        self.degradation.pressure_factor(d, p0)
    }

    /// The jump of the specific stored energy W/ρ0 \[J/kg\] of a point (deformation gradient
    /// `f`, its `state` after an update) when its undamaged pressure P0 changed sign from
    /// `p0_before` to `p0_after`: in W = κ_p ρ0 E + ... the bulk factor κ_p jumps where P0
    /// changes sign (paper eqs. 6, 9) while the stress κ_p P0 does not, so the jump
    /// (κ_p,after − κ_p,before) E is no work of the stress. E is the stored energy's own:
    /// at the elastic volume ratio J_el = J/J_GP of a point in granular flow (EXTENSIONS_SPEC
    /// E1.1) and at J otherwise, at the state's temperature (θ0 without heating), with the
    /// state's damage (at most D_fail) and failed flag. 0 without damage. The caller
    /// guarantees a state the update accepted at `f`.
    pub fn pressure_switch_energy(
        &self,
        f: &crate::tensor::Mat3,
        state: &[f64],
        p0_before: f64,
        p0_after: f64,
    ) -> f64 {
        let lay = &self.layout;
        let (Some(i_d), Some(i_f), Some(i_l)) = (lay.damage, lay.failed, lay.localized) else {
            return 0.0;
        };
        let failed = state[i_f] != 0.0;
        let d = state[i_d].min(self.d_fail);
        let kappa = |p0| self.degradation.point_pressure_factor(d, p0, failed);
        let dk = kappa(p0_after) - kappa(p0_before);
        if dk == 0.0 {
            return 0.0;
        }
        let j_gp = match lay.granular {
            Some(i_g) if failed || state[i_l] != 0.0 => state[i_g + 6],
            _ => 1.0,
        };
        let theta = lay.temperature.map_or(self.theta0, |i| state[i]);
        dk * self
            .eos
            .evaluate(crate::tensor::det(f) / j_gp, theta)
            .energy
    }
}

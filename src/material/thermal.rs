//! Temperature: the exact isentrope of MODEL_SPEC §22.3 d and §23.1 (paper eq. 2).
#![forbid(unsafe_code)]

use super::Material;

/// Lowest temperature the isentropic update writes \[K\] (reached only by expansions J ≫ 1).
pub const THETA_FLOOR: f64 = 1.0;

/// e^x, by its Taylor polynomial to x⁴/24 when |x| < 1e-3 (the truncation error, below
/// x⁵/120 < 1e-17, is under half an ulp of e^x) and by `f64::exp` otherwise. The isentropic
/// factor of §22.3 d has x = −Γ0 ΔJ, almost always tiny inside one increment.
#[inline]
fn exp_small(x: f64) -> f64 {
    if x.abs() < 1e-3 {
        1.0 + x * (1.0 + x * (0.5 + x * (1.0 / 6.0 + x * (1.0 / 24.0))))
    } else {
        x.exp()
    }
}

impl Material {
    /// Temperature at J inside an increment that started at (J_n, θ_n) (§22.3 d).
    #[inline]
    pub(super) fn theta_at(&self, j: f64, j_n: f64, theta_n: f64) -> f64 {
        if self.effects.heating {
            theta_n * exp_small(-self.gamma0 * (j - j_n))
        } else {
            self.theta0
        }
    }
}

//! Wing-crack drive and growth: the flaw-plane tractions, the mode-I stress intensity
//! (paper eq. 7), Freund's growth law (paper eq. 8) and the growth rates of every bin
//! (MODEL_SPEC §22.3 e), with their exact shortcuts.
#![forbid(unsafe_code)]

use std::f64::consts::PI;

use super::elastic::Kinematics;
use super::report::{err, UpdateError, UpdateErrorKind};
use super::Material;
use crate::interaction::ellipse_stress;
use crate::numfmt::plain;
use crate::params::DamageModel;
use crate::tensor::{extreme_eigenvalues, Mat3, Voigt};

/// Paper eq. (7): K_I = F_w/√(π(l + 0.27s)) + σ^e_22 √(π(l + s sin φ)), with
/// F_w = max(0, `wedge`).
#[inline]
fn stress_intensity(wedge: f64, se22: f64, l: f64, s027: f64, s_sin_phi: f64) -> f64 {
    let pi = std::f64::consts::PI;
    wedge.max(0.0) / (pi * (l + s027)).sqrt() + se22 * (pi * (l + s_sin_phi)).sqrt()
}

/// Paper eq. (7) in the form of the column loops: K_I = w s/√(π 0.27 s + π l) +
/// σ^e_22 √(π s sin φ + π l), with `wedge` = w = max(0, 2 drive), `pi_s027` = π 0.27 s and
/// `pi_s_sin_phi` = π s sin φ (the same value as [`stress_intensity`], without branches).
#[inline(always)]
pub(super) fn stress_intensity_pi(
    wedge: f64,
    se22: f64,
    s: f64,
    pi_s027: f64,
    pi_s_sin_phi: f64,
    l: f64,
) -> f64 {
    wedge * s / (pi_s027 + PI * l).sqrt() + se22 * (pi_s_sin_phi + PI * l).sqrt()
}

/// Per-bin constants hoisted out of the hot loop.
#[derive(Clone, Copy, Debug)]
pub(super) struct BinConst {
    pub(super) w: f64,
    /// 2 s_k (wedging force lever, (8.3)).
    pub(super) two_s: f64,
    /// 0.27 s_k ((8.4) first term).
    pub(super) s027: f64,
    /// s_k sin φ ((8.4) second term).
    pub(super) s_sin_phi: f64,
    /// l_max,k (8.7).
    pub(super) l_max: f64,
    /// 0.001 s_k: threshold of the critical-damage regime (9.1).
    pub(super) l_active: f64,
    /// s_k, π 0.27 s_k and π s_k sin φ: (8.4) as π(l + 0.27 s) and π(l + s sin φ).
    pub(super) s: f64,
    pub(super) pi_s027: f64,
    pub(super) pi_s_sin_phi: f64,
    /// 1/√(π 0.27 s_k) and √(π s_k sin φ): (8.4) at l = 0.
    pub(super) inv_root_s027: f64,
    pub(super) root_s_sin_phi: f64,
    /// w_k > 0 and s_k > 0: the bin can grow (§22.1 item 6).
    pub(super) active: bool,
}

/// The per-bin constants of the hot loops as columns (one slice per quantity), so that the
/// compiler can vectorize the square roots and divisions across bins.
#[derive(Clone, Debug, Default)]
pub(super) struct BinColumns {
    /// s_k.
    pub(super) s: Vec<f64>,
    /// π 0.27 s_k and π s_k sin φ: (8.4) as π 0.27 s + π l and π s sin φ + π l.
    pub(super) pi_s027: Vec<f64>,
    pub(super) pi_s_sin_phi: Vec<f64>,
    /// l_max,k for an active bin, −∞ for an inactive one (it never grows: l < cap is false).
    pub(super) l_cap: Vec<f64>,
    /// l_max,k (8.7).
    pub(super) l_max: Vec<f64>,
    /// w_k (5.1).
    pub(super) w: Vec<f64>,
    /// 0.27 s_k: the length scale of the tol_l test (§22.5 step 5.4).
    pub(super) s027: Vec<f64>,
}

impl BinColumns {
    pub(super) fn new(bins: &[BinConst]) -> BinColumns {
        let col = |f: fn(&BinConst) -> f64| bins.iter().map(f).collect();
        BinColumns {
            s: col(|b| b.s),
            pi_s027: col(|b| b.pi_s027),
            pi_s_sin_phi: col(|b| b.pi_s_sin_phi),
            l_cap: col(|b| if b.active { b.l_max } else { f64::NEG_INFINITY }),
            l_max: col(|b| b.l_max),
            w: col(|b| b.w),
            s027: col(|b| b.s027),
        }
    }
}

/// The bin quantities that flaw sampling makes per point (EXTENSIONS_SPEC §E2.3 step 9):
/// w_k, l_max,k and the growth cap (l_max,k for an active bin, −∞ for an inactive one, as
/// [`BinColumns::l_cap`]). The material's columns with sampling off, the point's sampled
/// values with it on.
#[derive(Clone, Copy, Debug)]
pub(super) struct PointBins<'a> {
    pub(super) w: &'a [f64],
    pub(super) l_max: &'a [f64],
    pub(super) l_cap: &'a [f64],
}

/// What one rate evaluation saw (its state gives the dissipation of §22.5 step 5.6).
#[derive(Clone, Copy, Debug)]
pub(super) struct Eval {
    pub(super) kin: Kinematics,
    /// The stress at the evaluation's F, θ and start-of-sub-step damage `d`.
    pub(super) sig: Voigt,
    pub(super) d: f64,
    /// Wedging drive τ + μ min(σ_n, 0) and σ^e_22 of the evaluation.
    pub(super) drive: f64,
    pub(super) se22: f64,
    /// Whether any bin has l̇ > 0 (when false, `ldot` is all zero).
    pub(super) grows: bool,
}

impl Material {
    /// The material's own bins as [`PointBins`] (flaw sampling off).
    #[inline(always)]
    pub(super) fn material_bins(&self) -> PointBins<'_> {
        PointBins {
            w: &self.columns.w,
            l_max: &self.columns.l_max,
            l_cap: &self.columns.l_cap,
        }
    }

    /// D(l) = Σ w_k l_k³ (paper eq. 3), with the point's densities.
    #[inline]
    pub(super) fn damage_of(&self, pb: PointBins<'_>, l: &[f64]) -> f64 {
        pb.w.iter().zip(l).map(|(&w, &lk)| w * lk * lk * lk).sum()
    }

    /// Wedging drive τ + μ min(σ_n, 0) on the flaw plane, from the tractions (8.1)–(8.2)
    /// with closed-face friction (§21); F_w = max(0, 2 s · drive) (8.3).
    #[inline]
    pub(super) fn wedging_drive(&self, se11: f64, se22: f64, se12: f64) -> f64 {
        let sn = se11 * self.cos2_phi + se22 * self.sin2_phi + se12 * self.sin_2phi;
        let tau = -0.5 * (se11 - se22) * self.sin_2phi + se12 * self.cos_2phi;
        tau + self.mu * sn.min(0.0)
    }

    /// Freund growth law (paper eq. 8): 0 below K_IC, else (C_R/α_c)[(K−K_IC)/(K−K_IC/2)]^γ.
    #[inline]
    pub(super) fn growth_speed(&self, k_i: f64) -> f64 {
        if k_i >= self.k_ic {
            let ratio = (k_i - self.k_ic) / (k_i - 0.5 * self.k_ic);
            if self.gamma_c == 1.0 {
                self.v_max * ratio
            } else {
                self.v_max * ratio.powf(self.gamma_c)
            }
        } else {
            0.0
        }
    }

    /// Mode-I stress intensity and growth speed of one flaw of size `s` with wings of length
    /// `l` under the in-plane ellipse stress σ^e = (σ11, σ22, σ12) in the (σ_min, σ_max) frame
    /// (paper eqs. 7–8, spec 8.1–8.5). A diagnostic for tests and users; the update uses the
    /// same functions with per-bin constants.
    pub fn wing_crack(&self, sigma_e: (f64, f64, f64), s: f64, l: f64) -> (f64, f64) {
        let drive = self.wedging_drive(sigma_e.0, sigma_e.1, sigma_e.2);
        let phi = self.params.flaw_angle();
        let k_i = stress_intensity(2.0 * s * drive, sigma_e.1, l, 0.27 * s, s * phi.sin());
        (k_i, self.growth_speed(k_i))
    }

    /// Growth rates R(F, D, l) (§22.3 e): writes l̇ and returns what the evaluation saw.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn growth_rates(
        &self,
        f: &Mat3,
        j_n: f64,
        theta_n: f64,
        d: f64,
        l: &[f64],
        ldot: &mut [f64],
        pb: PointBins<'_>,
    ) -> Result<Eval, UpdateError> {
        let j = self.check_kinematics(f, "a damage sub-step")?;
        let theta = self.theta_at(j, j_n, theta_n);
        let kin = self.kinematics_with_det(f, j, theta);
        let sig = self.stress_at(&kin, d, false);
        let eos = kin.eos;
        if self.growth_shortcut && d == 0.0 && self.below_onset_by_invariants(&sig) {
            ldot.fill(0.0);
            return Ok(Eval {
                kin,
                sig,
                d,
                drive: 0.0,
                se22: 0.0,
                grows: false,
            });
        }
        let (s_min, s_max) = extreme_eigenvalues(&sig);
        // (7.2) or §7.4
        let (se11, se22, se12) = if self.effects.damage == DamageModel::Interaction && d > 0.0 {
            ellipse_stress(
                d,
                s_min,
                s_max,
                eos.tangent_modulus,
                self.g0,
                self.plane_strain,
            )
            .map_err(|e| {
                err(
                    UpdateErrorKind::Integration,
                    format!(
                        "self-consistent interaction failed at D = {}: {e:?}",
                        plain(d)
                    ),
                )
            })?
        } else {
            (s_min, s_max, 0.0)
        };
        let drive = self.wedging_drive(se11, se22, se12);
        // Exact shortcut (no change to results): with every wing at l = 0 (D = 0),
        // (7) reads K_I,k = √s_k [2 drive⁺/√(0.27π) + σ^e_22 √(π sin φ)], largest for the
        // largest flaw; below K_IC (with a round-off margin) no bin can grow.
        let no_growth_at_onset = self.growth_shortcut
            && d == 0.0
            && self.sqrt_largest_flaw
                * ((2.0 * drive).max(0.0) * self.inv_root_027pi + se22 * self.root_pi_sin_phi)
                < self.k_ic * (1.0 - 1e-9);
        let mut grows = false;
        if (drive <= 0.0 && se22 <= 0.0) || no_growth_at_onset {
            // K_I < K_IC for every bin: nothing grows.
            ldot.fill(0.0);
        } else if self.gamma_c == 1.0 {
            // The common case γ_c = 1, written without branches so that the compiler can
            // vectorize the square roots and divisions across bins: (7), then (8) with
            // l̇ = 0 below K_IC, for inactive bins and at l_max (22.3 e item 6).
            let wedge = (2.0 * drive).max(0.0);
            let (k_ic, half_k_ic, v_max) = (self.k_ic, 0.5 * self.k_ic, self.v_max);
            let n = l.len();
            let c = &self.columns;
            let (s, a, b, cap) = (
                &c.s[..n],
                &c.pi_s027[..n],
                &c.pi_s_sin_phi[..n],
                &pb.l_cap[..n],
            );
            let ldot = &mut ldot[..n];
            for k in 0..n {
                let lk = l[k];
                let k_i = stress_intensity_pi(wedge, se22, s[k], a[k], b[k], lk);
                let v = v_max * (k_i - k_ic) / (k_i - half_k_ic);
                // `&`, not `&&`: no branch, so the loop vectorizes.
                let grows_here = (lk < cap[k]) & (k_i >= k_ic);
                ldot[k] = if grows_here { v } else { 0.0 };
            }
            grows = ldot.iter().any(|&v| v > 0.0);
        } else {
            for (((b, &lk), ld), &cap) in self
                .bin_const
                .iter()
                .zip(l)
                .zip(ldot.iter_mut())
                .zip(pb.l_cap)
            {
                *ld = 0.0;
                // Inactive (cap −∞) or at its cap l_max.
                if lk >= cap {
                    continue;
                }
                let k_i = if lk == 0.0 {
                    // (7) at l = 0 with the square roots precomputed.
                    (b.two_s * drive).max(0.0) * b.inv_root_s027 + se22 * b.root_s_sin_phi
                } else {
                    stress_intensity(b.two_s * drive, se22, lk, b.s027, b.s_sin_phi)
                };
                *ld = self.growth_speed(k_i);
                grows |= *ld > 0.0;
            }
        }
        Ok(Eval {
            kin,
            sig,
            d,
            drive,
            se22,
            grows,
        })
    }

    /// Exact shortcut (no change to results) for D = 0, before the eigenvalues: bounds the
    /// onset test of [`Material::growth_rates`] by invariants. With q = tr σ/3 and
    /// S = |dev σ|², σ_max − σ_min ≤ √(2S) and σ_max ≤ q + √(2S/3); with D = 0, σ^e = (σ_min,
    /// σ_max, 0), so the drive τ + μ min(σ_n, 0) ≤ τ = ½(σ_max − σ_min) sin 2φ (8.1)–(8.2),
    /// and K_I,k at l = 0 (7) is at most √s_max [√(2S) sin 2φ/√(0.27π) + (q + √(2S/3))
    /// √(π sin φ)]. Below K_IC (with the round-off margin of the exact onset test) no bin
    /// can grow, and the eigenvalues are not needed.
    #[inline]
    pub(super) fn below_onset_by_invariants(&self, sig: &Voigt) -> bool {
        let q = (sig[0] + sig[1] + sig[2]) / 3.0;
        let (a, b, c) = (sig[0] - q, sig[1] - q, sig[2] - q);
        let s2 =
            a * a + b * b + c * c + 2.0 * (sig[3] * sig[3] + sig[4] * sig[4] + sig[5] * sig[5]);
        let spread = (2.0 * s2).sqrt();
        let max_bound = q + (s2 * (2.0 / 3.0)).sqrt();
        let k_bound = self.sqrt_largest_flaw
            * (spread * self.sin_2phi.abs() * self.inv_root_027pi
                + max_bound * self.root_pi_sin_phi);
        k_bound < self.k_ic * (1.0 - 1e-9)
    }

    /// The wing length in [l0, l1] where K_I = K_IC under the evaluation's σ^e, when K_I(l1)
    /// has fallen below K_IC (K_I(l0) ≥ K_IC because the wing grows); else l1. Newton on
    /// K_I(l) − K_IC with the derivative of (7), kept inside the shrinking bracket (a step
    /// that leaves it bisects instead), to 1e-10 relative length.
    pub(super) fn limit_to_equilibrium(&self, b: &BinConst, l0: f64, l1: f64, ev: &Eval) -> f64 {
        let w = (b.two_s * ev.drive).max(0.0);
        let se22 = ev.se22;
        // (7) and its derivative in l.
        let k = |l: f64| -> (f64, f64) {
            let (ua, ub) = (PI * (l + b.s027), PI * (l + b.s_sin_phi));
            let (ra, rb) = (ua.sqrt(), ub.sqrt());
            let f = w / ra + se22 * rb - self.k_ic;
            let df = 0.5 * PI * (se22 / rb - w / (ua * ra));
            (f, df)
        };
        let (f0, df0) = k(l0);
        let (f1, _) = k(l1);
        if f1 >= 0.0 || f0 < 0.0 {
            return l1;
        }
        // From l0: the explicit step usually overshoots far past a root close to l0, and
        // where K_I is convex in l, Newton from the K_I ≥ K_IC side stays on it.
        let (mut lo, mut hi) = (l0, l1);
        let (mut x, mut fx, mut dfx) = (l0, f0, df0);
        let tol = 1e-10 * l1.max(b.s027);
        for _ in 0..100 {
            let newton = x - fx / dfx;
            let next = if newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            let (fn_, dfn) = k(next);
            if fn_ >= 0.0 {
                lo = next;
            } else {
                hi = next;
            }
            let step = (next - x).abs();
            (x, fx, dfx) = (next, fn_, dfn);
            if fn_ == 0.0 || hi - lo <= tol || step <= tol {
                break;
            }
        }
        // Converged on the K_I ≥ K_IC side, or within `tol` of the root from above.
        if fx >= 0.0 || hi - lo > tol {
            x
        } else {
            lo
        }
    }
}

//! Granular flow of damaged and failed material (property `granular_flow = 1`): the
//! two-surface granular model of EXTENSIONS_SPEC E1 in its recommended clean form (E1.12),
//! coupled to the seed model as decided in docs/model.md (E1.13).
//!
//! Once a point is past D_c (or failed) its deviator is the elastic part of a multiplicative
//! split, τ_dev = G dev(b̄_e), limited by a pressure-dependent cone in the Rendulic plane
//! (E1.2) with a non-associative flow direction (dilatancy factor ζ), a Duvaut–Lions viscous
//! blend (E1.5), the inelastic volume ratio J_GP (dilatancy, E1.6) and a p–α crush curve
//! (pore compaction, E1.8). Everything here runs only when the switch is on.
#![forbid(unsafe_code)]

use super::report::{err, UpdateError, UpdateErrorKind};
use super::thermal::THETA_FLOOR;
use super::Material;
use crate::eos::EosPoint;
use crate::numfmt::{plain, plain_sig};
use crate::params::Params;
use crate::tensor::{det, left_cauchy_green, mul, transpose, Mat3, Voigt};

/// Number of state slots the granular flow adds: b̄_e (6), J_GP, γ_GP.
pub const GRANULAR_SLOTS: usize = 8;

const SQRT3: f64 = 1.732_050_807_568_877_2;

/// The granular constants of one material (precomputed once, E1.10, E1.11 (E1.11)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct GranularConst {
    /// Cone slope A [-] (E1.2).
    pub(super) slope: f64,
    /// Hydrostatic intercept B \[Pa\] in z = √3 p_K (E1.2).
    pub(super) cohesion: f64,
    /// Dilatancy factor ζ ∈ [0, 1] (E1.12 step 2).
    pub(super) dilatancy: f64,
    /// Relaxation time t_c \[s\]; 0 = rate independent (E1.5).
    pub(super) time_constant: f64,
    /// Crush curve: P_e, P_c \[Pa\], α_e [-] and κ_α (E1.11).
    pub(super) crush: Crush,
}

/// The p–α crush curve α_c(P̄) of E1.8 (the classic quadratic curve on [P_e, P_c], C¹
/// exponential tail below P_e).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Crush {
    pub(super) p_e: f64,
    pub(super) p_c: f64,
    pub(super) alpha_e: f64,
    /// κ_α = (P_c − P_e)/(2 P_e (α_e − 1)) (E1.11), which makes α_c C¹ at P_e.
    pub(super) kappa: f64,
}

impl Crush {
    pub(super) fn new(p_e: f64, p_c: f64, alpha_e: f64) -> Crush {
        Crush {
            p_e,
            p_c,
            alpha_e,
            kappa: (p_c - p_e) / (2.0 * p_e * (alpha_e - 1.0)),
        }
    }

    /// Largest admissible distension at Cauchy pressure `p` (compression positive): ∞ for
    /// P̄ ≤ 0, α_e − ln(P̄/P_e)/κ_α below P_e, 1 + (α_e − 1)((P_c − P̄)/(P_c − P_e))² on
    /// [P_e, P_c], 1 above (E1.12–E1.14 as a crush curve, E1.8).
    pub(super) fn distension(&self, p: f64) -> f64 {
        if p <= 0.0 {
            f64::INFINITY
        } else if p < self.p_e {
            self.alpha_e - (p / self.p_e).ln() / self.kappa
        } else if p < self.p_c {
            let x = (self.p_c - p) / (self.p_c - self.p_e);
            1.0 + (self.alpha_e - 1.0) * x * x
        } else {
            1.0
        }
    }
}

impl GranularConst {
    /// The constants of validated parameters with `granular_flow = 1`.
    pub(super) fn new(p: &Params) -> GranularConst {
        GranularConst {
            slope: p.granular_slope(),
            cohesion: p.granular_cohesion(),
            dilatancy: p.granular_dilatancy(),
            time_constant: p.granular_relaxation_time(),
            crush: Crush::new(
                p.compaction_start_pressure(),
                p.compaction_full_pressure(),
                p.compaction_distension(),
            ),
        }
    }

    /// Relaxation factor θ_v = Δt/t_c, ∞ when rate independent (E1.12 step 2).
    fn relaxation(&self, dt: f64) -> f64 {
        if self.time_constant > 0.0 {
            dt / self.time_constant
        } else {
            f64::INFINITY
        }
    }

    /// The blend x_tr + (x̄ − x_tr) θ_v/(1 + θ_v) of E1.5 (x̄ when θ_v = ∞).
    fn blend(theta_v: f64, trial: f64, target: f64) -> f64 {
        if theta_v.is_infinite() {
            target
        } else {
            (trial + theta_v * target) / (1.0 + theta_v)
        }
    }
}

/// The rate-independent return of a trial (r, z) onto the cone g = r + A(z − B) (E1.16),
/// with elastic moduli G (shear) and K (bulk, on z/√3): (r̄, z̄, Δλ). Call only with
/// g(r_tr, z_tr) > 0; r̄ < 0 becomes the apex (0, B).
pub(super) fn cone_return(
    c: &GranularConst,
    g: f64,
    k: f64,
    r_tr: f64,
    z_tr: f64,
) -> (f64, f64, f64) {
    let (a, b, zeta) = (c.slope, c.cohesion, c.dilatancy);
    let g_tr = r_tr + a * (z_tr - b);
    // (E1.16): the direction (2G, 3KζA) is the stiffness on m = n̂ + ζAÎ; G > 0.
    let dl = g_tr / (2.0 * g + 3.0 * k * zeta * a * a);
    let r = r_tr - 2.0 * g * dl;
    if r < 0.0 {
        (0.0, b, dl)
    } else {
        (r, z_tr - 3.0 * k * zeta * a * dl, dl)
    }
}

/// What the granular step gives the update.
pub(super) struct GranularOut {
    /// Cauchy stress (Voigt, Pa).
    pub(super) sig: Voigt,
    /// New b̄_e, J_GP and γ_GP (the granular slots in order).
    pub(super) slots: [f64; GRANULAR_SLOTS],
    /// Dissipation of the return at fixed F \[J/m^3 reference\]: the stored energy of the
    /// trial minus that of the returned state (E1.18 in exact form, docs/model.md), ≥ 0.
    pub(super) dissipated: f64,
    /// Energy the damage increment D_n → D (and a failure in this increment) releases from
    /// the trial state at fixed F \[J/m^3 reference\] (§23.2 for the granular stored energy).
    pub(super) released: f64,
    /// Temperature at the final elastic volume ratio \[K\] (the isentrope of J_el).
    pub(super) theta: f64,
    /// Stored energy per reference volume \[J/m^3\].
    pub(super) stored: f64,
    /// Longitudinal wave speed \[m/s\].
    pub(super) wave_speed: f64,
    /// EOS point at the final elastic volume ratio.
    pub(super) eos: EosPoint,
}

/// What the granular step needs to know about the point and the increment.
pub(super) struct GranularIn<'a> {
    pub(super) dt: f64,
    pub(super) f0: &'a Mat3,
    pub(super) f1: &'a Mat3,
    pub(super) j_n: f64,
    pub(super) j_1: f64,
    /// Temperature at t_n.
    pub(super) theta_n: f64,
    /// Damage at t_n and of the moduli at t_{n+1}: min(D, D_fail) (E1.13).
    pub(super) d_n: f64,
    pub(super) d: f64,
    /// Whether the point had failed at t_n.
    pub(super) failed_n: bool,
    pub(super) failed: bool,
    /// Whether the flow was active at t_n (else b̄_e,n = b̄(F_n), J_GP,n = 1).
    pub(super) active_n: bool,
    /// The granular slots at t_n.
    pub(super) slots: &'a [f64],
}

/// Symmetric Voigt (tensor shears) helpers.
fn dev(s: &Voigt) -> (Voigt, f64) {
    let m = (s[0] + s[1] + s[2]) / 3.0;
    ([s[0] - m, s[1] - m, s[2] - m, s[3], s[4], s[5]], m)
}

fn norm(s: &Voigt) -> f64 {
    (s[0] * s[0] + s[1] * s[1] + s[2] * s[2] + 2.0 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5]))
        .sqrt()
}

fn det_voigt(s: &Voigt) -> f64 {
    s[0] * s[1] * s[2] + 2.0 * s[3] * s[4] * s[5]
        - s[0] * s[5] * s[5]
        - s[1] * s[4] * s[4]
        - s[2] * s[3] * s[3]
}

/// I_el with det(s + I_el I) = 1 for a deviator s: the root ≥ (J₂/3)^{1/2} of
/// I³ − J₂ I + J₃ − 1 = 0 (G-14), by Newton from the right (monotone: the cubic is convex
/// and increasing there).
pub(super) fn isochoric_trace(s: &Voigt) -> f64 {
    let j2 = 0.5 * norm(s).powi(2);
    let j3 = det_voigt(s);
    let f = |x: f64| x * x * x - j2 * x + j3 - 1.0;
    let mut x = 1.0f64.max((j2 / 3.0).sqrt());
    while f(x) < 0.0 {
        x *= 2.0;
    }
    for _ in 0..100 {
        let d = 3.0 * x * x - j2;
        if d <= 0.0 {
            break;
        }
        let step = f(x) / d;
        let next = x - step;
        if next >= x || next.is_nan() || step.abs() <= 1e-16 * x {
            break;
        }
        x = next;
    }
    x
}

/// Gauss–Legendre nodes and weights on [0, 1], 4 points.
const GAUSS4: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_93),
    (0.330_009_478_207_571_87, 0.326_072_577_431_273_07),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_93),
];

/// The deviatoric dissipation of a radial return from the trial deviator s* = dev b̄* to
/// λ_f s* (λ_f = r/r_tr ∈ [0, 1]) at shear modulus G: the work of the final deviator
/// τ = λ_f G s* on the plastic strain, whose increments along the return are dW/|τ| with
/// W(λ) = (3G/2)(I(λ) − 1) the neo-Hookean energy at b̄ = λ s* + I(λ) 1, det b̄ = 1 (G-14):
/// D = ∫_{λ_f}^1 (λ_f/λ) dW = (3G/2) λ_f ∫_{λ_f}^1 I′(λ)/λ dλ, with
/// I′/λ = (2 J₂ I − 3 λ J₃)/(3 I² − λ² J₂) from I³ − λ² J₂ I + λ³ J₃ = 1 (4-point
/// Gauss–Legendre). 0 ≤ D ≤ W(1) − W(λ_f); for small strains (I ≈ 1 + λ² J₂/3) it is
/// E1.18's τ:(τ^tr − τ)/(2G) = r (r_tr − r)/(2G).
pub(super) fn radial_return_work(g: f64, s_tr: &Voigt, lambda_f: f64) -> f64 {
    if lambda_f >= 1.0 || lambda_f <= 0.0 {
        return 0.0;
    }
    let j2 = 0.5 * norm(s_tr).powi(2);
    let j3 = det_voigt(s_tr);
    let span = 1.0 - lambda_f;
    let integral: f64 = GAUSS4
        .iter()
        .map(|&(x, w)| {
            let l = lambda_f + span * x;
            let i = isochoric_trace(&s_tr.map(|v| l * v));
            w * (2.0 * j2 * i - 3.0 * l * j3) / (3.0 * i * i - l * l * j2)
        })
        .sum();
    1.5 * g * lambda_f * span * integral
}

/// F⁻¹ of an invertible F (cofactors).
fn inverse(f: &Mat3) -> Mat3 {
    let d = det(f);
    let c = |i: usize, j: usize, k: usize, l: usize| f[i] * f[j] - f[k] * f[l];
    [
        c(4, 8, 5, 7) / d,
        -c(1, 8, 2, 7) / d,
        c(1, 5, 2, 4) / d,
        -c(3, 8, 5, 6) / d,
        c(0, 8, 2, 6) / d,
        -c(0, 5, 2, 3) / d,
        c(3, 7, 4, 6) / d,
        -c(0, 7, 1, 6) / d,
        c(0, 4, 1, 3) / d,
    ]
}

/// f̄ b f̄ᵀ with f̄ = ΔF/det(ΔF)^{1/3}, ΔF = F1 F0⁻¹ (MODEL_SPEC §2.5, E1.13).
fn push_forward(f0: &Mat3, f1: &Mat3, b: &Voigt) -> Voigt {
    let df = mul(f1, &inverse(f0));
    let s = 1.0 / det(&df).cbrt().powi(2);
    let bm = [b[0], b[3], b[4], b[3], b[1], b[5], b[4], b[5], b[2]];
    let m = mul(&mul(&df, &bm), &transpose(&df));
    [
        m[0] * s,
        m[4] * s,
        m[8] * s,
        0.5 * (m[1] + m[3]) * s,
        0.5 * (m[2] + m[6]) * s,
        0.5 * (m[5] + m[7]) * s,
    ]
}

/// The start of the elastic-volume isentrope of a step: (J_el,n, θ_n).
#[derive(Clone, Copy)]
struct Isentrope(f64, f64);

impl Material {
    /// θ on the isentrope of the elastic volume through (J_el,n, θ_n) (§23.1 with J_el,
    /// floored as the update's θ).
    fn granular_theta(&self, j_el: f64, Isentrope(j_el_n, theta_n): Isentrope) -> f64 {
        self.theta_at(j_el, j_el_n, theta_n).max(THETA_FLOOR)
    }

    /// Kirchhoff mean stress p_K = −J_el κ P0(J_el, θ) (tension positive) at elastic volume
    /// ratio `j_el` of a point at damage `d` (E1.1 with the factors of paper eqs. 6, 9),
    /// with the EOS point. θ follows the isentrope of the elastic volume from (J_el,n, θ_n)
    /// (E1.6: heating with tr d_el; §23.1), so that κ ρ0 E(J_el, θ) is the work potential
    /// of p_K in ln J_el.
    fn granular_pressure(&self, j_el: f64, th: Isentrope, d: f64, failed: bool) -> (f64, EosPoint) {
        let eos = self.eos.evaluate(j_el, self.granular_theta(j_el, th));
        let kappa = self
            .degradation
            .point_pressure_factor(d, eos.pressure, failed);
        (-j_el * kappa * eos.pressure, eos)
    }

    /// The elastic volume ratio J_el ∈ [lo, hi] with p_K(J_el) = `target` (E1.12 step 6):
    /// p_K rises with J_el on the EOS domain, p_K(hi) ≥ target; safeguarded Newton with
    /// bisection. Error if the target lies beyond the EOS domain.
    fn solve_elastic_volume(
        &self,
        target: f64,
        hi: f64,
        theta: Isentrope,
        d: f64,
        failed: bool,
        scale: f64,
    ) -> Result<f64, UpdateError> {
        let cap = self.eos.eta_cap();
        // Lowest admissible J_el: just inside the cap (Mie–Grüneisen), or where −J(1 − J)
        // stops falling (linear EOS).
        let lo_bound = if cap.is_finite() {
            1.0 - cap * (1.0 - 1e-9)
        } else {
            0.5
        };
        let (mut lo, mut hi) = (lo_bound.min(hi), hi);
        let p_lo = self.granular_pressure(lo, theta, d, failed).0;
        if p_lo > target {
            return Err(err(
                UpdateErrorKind::NonPhysical,
                format!(
                    "granular dilatancy: the target pressure p_K = {} Pa needs an elastic compression beyond eta_cap = {} (EXTENSIONS_SPEC E1.12 step 6)",
                    plain_sig(target, 6),
                    plain_sig(cap, 6)
                ),
            ));
        }
        let tol = 1e-12 * scale;
        let mut x = hi;
        for _ in 0..200 {
            let (p, eos) = self.granular_pressure(x, theta, d, failed);
            let res = p - target;
            if res.abs() <= tol || hi - lo <= 1e-15 * hi {
                return Ok(x);
            }
            if res > 0.0 {
                hi = x;
            } else {
                lo = x;
            }
            let kappa = self
                .degradation
                .point_pressure_factor(d, eos.pressure, failed);
            // dp_K/dJ_el = κ (J_el K_t − P0)
            let slope = kappa * (x * eos.tangent_modulus - eos.pressure);
            let newton = x - res / slope;
            x = if slope > 0.0 && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
        }
        Ok(x)
    }

    /// One granular increment (E1.12 steps 1–10) for a point past D_c or failed.
    pub(super) fn granular_step(
        &self,
        c: &GranularConst,
        inp: &GranularIn,
    ) -> Result<GranularOut, UpdateError> {
        let (d, failed, j1) = (inp.d, inp.failed, inp.j_1);
        // Step 1: trial b̄* and J_GP,n; before activation b̄_e,n = b̄(F_n), so b̄* = b̄(F_{n+1}).
        let (bbar_tr, jgp_n, gamma_n) = if inp.active_n {
            let s = inp.slots;
            let b = [s[0], s[1], s[2], s[3], s[4], s[5]];
            (push_forward(inp.f0, inp.f1, &b), s[6], s[7])
        } else {
            let b = left_cauchy_green(inp.f1);
            let s = 1.0 / j1.cbrt().powi(2);
            (
                [b[0] * s, b[1] * s, b[2] * s, b[3] * s, b[4] * s, b[5] * s],
                1.0,
                0.0,
            )
        };
        if jgp_n.is_nan() || jgp_n < 1.0 {
            return Err(err(
                UpdateErrorKind::NonPhysical,
                format!(
                    "state slot `granular_volume_ratio` must be >= 1, got {}",
                    plain(jgp_n)
                ),
            ));
        }
        let j_el_tr = j1 / jgp_n;
        let theta = Isentrope(inp.j_n / jgp_n, inp.theta_n);
        if 1.0 - j_el_tr >= self.eos.eta_cap() {
            return Err(err(
                UpdateErrorKind::NonPhysical,
                format!(
                    "elastic compression 1 - J/J_GP must be < eta_cap = {}, got {} (J = {}, J_GP = {})",
                    plain_sig(self.eos.eta_cap(), 6),
                    plain_sig(1.0 - j_el_tr, 6),
                    plain(j1),
                    plain(jgp_n)
                ),
            ));
        }
        // Moduli frozen for the step (E1.1, E1.13): G = κ_G(D) G0, K = dp_K/d ln J_el.
        let g = self.degradation.shear_factor(d) * self.g0;
        let (s_tr, _) = dev(&bbar_tr);
        // tr b̄* of the trial with det b̄* = 1 exactly (G-14), for the damage release.
        let tr_tr = 3.0 * isochoric_trace(&s_tr);
        let tau_tr = s_tr.map(|x| g * x);
        let r_tr = norm(&tau_tr);
        let (p_tr, eos_tr) = self.granular_pressure(j_el_tr, theta, d, failed);
        let kappa_tr = self
            .degradation
            .point_pressure_factor(d, eos_tr.pressure, failed);
        let k =
            (kappa_tr * j_el_tr * (j_el_tr * eos_tr.tangent_modulus - eos_tr.pressure)).max(0.0);
        let z_tr = SQRT3 * p_tr;
        let theta_v = c.relaxation(inp.dt);
        // Step 1–2: flow only outside the cone and with θ_v > 0.
        let g_tr = r_tr + c.slope * (z_tr - c.cohesion);
        let (r, z) = if g_tr > 0.0 && theta_v > 0.0 {
            let (rb, zb, _) = cone_return(c, g, k, r_tr, z_tr);
            (
                GranularConst::blend(theta_v, r_tr, rb),
                GranularConst::blend(theta_v, z_tr, zb),
            )
        } else {
            (r_tr, z_tr)
        };
        // τ_dev = r n̂ (n̂ = τ^tr/r_tr; at r_tr = 0 the deviator is 0 and stays 0).
        let shrink = if r_tr > 0.0 { r / r_tr } else { 0.0 };
        let tau = tau_tr.map(|x| shrink * x);
        let p_tgt = z / SQRT3;
        let scale = g + k + self.eos.k0();
        // Step 6: dilatancy, J_GP ≥ J_GP,n.
        let j_el_flow = if p_tgt < p_tr {
            self.solve_elastic_volume(p_tgt, j_el_tr, theta, d, failed, scale)?
        } else {
            j_el_tr
        };
        let jgp_flow = j1 / j_el_flow;
        // Step 7: pore compaction toward the crush curve, with the real EOS.
        let pbar = |alpha: f64| -self.granular_pressure(j1 / alpha, theta, d, failed).0 / j1;
        let h = |alpha: f64| alpha - c.crush.distension(pbar(alpha));
        let jgp = if jgp_flow > 1.0 && theta_v > 0.0 && h(jgp_flow) > 0.0 {
            // h rises with α and h(1) ≤ 0: bisection on [1, α_tr] to 1e-14.
            let (mut lo, mut hi) = (1.0, jgp_flow);
            while hi - lo > 1e-14 * hi {
                let mid = 0.5 * (lo + hi);
                if h(mid) > 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            GranularConst::blend(theta_v, jgp_flow, lo)
        } else {
            jgp_flow
        };
        // Step 8: b̄_e with det b̄_e = 1 (G-14), the final stress.
        let s_e = tau.map(|x| x / g);
        let i_el = isochoric_trace(&s_e);
        let bbar_e = [
            s_e[0] + i_el,
            s_e[1] + i_el,
            s_e[2] + i_el,
            s_e[3],
            s_e[4],
            s_e[5],
        ];
        let j_el = j1 / jgp;
        let (p_k, eos) = self.granular_pressure(j_el, theta, d, failed);
        let inv_j = 1.0 / j1;
        let sig = [
            (p_k + tau[0]) * inv_j,
            (p_k + tau[1]) * inv_j,
            (p_k + tau[2]) * inv_j,
            tau[3] * inv_j,
            tau[4] * inv_j,
            tau[5] * inv_j,
        ];
        // Step 9: dissipation. Backward Euler first (E1.18, the final stress on the plastic
        // increments): deviatoric, the work of τ = r n̂ on the return's plastic strain measured
        // by the neo-Hookean energy along the radial return (E1.18's τ:(τ^tr − τ)/(2G) is its
        // quadratic-energy limit); dilatancy p_tgt Δln J_GP; compaction p_K Δln α.
        let w_dev = radial_return_work(g, &s_tr, shrink);
        let w_vol = p_tgt * (jgp_flow / jgp_n).ln();
        let w_pore = p_k * (jgp / jgp_flow).ln();
        let mut backward_euler = w_dev + w_vol + w_pore;
        let size = w_dev.abs() + w_vol.abs() + w_pore.abs();
        if backward_euler < 0.0 {
            if -backward_euler <= 1e-9 * size + 1e-300 {
                backward_euler = 0.0;
            } else {
                return Err(err(
                    UpdateErrorKind::NonPhysical,
                    format!(
                        "granular flow dissipation must be >= 0, got {} J/m^3 (deviatoric {}, dilatancy {}, compaction {}; EXTENSIONS_SPEC E1.12 step 9)",
                        plain_sig(backward_euler, 6),
                        plain_sig(w_dev, 6),
                        plain_sig(w_vol, 6),
                        plain_sig(w_pore, 6)
                    ),
                ));
            }
        }
        // The return runs at fixed F: it lowers the stored energy W = κ ρ0 E(J_el) +
        // ½ G (tr b̄_e − 3) from the trial's by `drop` (final κ in both: a change of sign of
        // P0 is the host's degradation switch). Of that drop, the share ½ (τ^tr − τ):Δε
        // (Δε the increment's strain, sym ΔF − I and Δln J) is work the end-of-increment
        // stress does not do under the trapezoidal rule; the rest is dissipated. This is the
        // whole drop for a return at fixed F (the jump at entry into flow or at failure), and
        // backward Euler in steady flow; it is never below backward Euler (docs/model.md).
        let kappa = self
            .degradation
            .point_pressure_factor(d, eos.pressure, failed);
        let tr_e = 3.0 * i_el;
        let drop = kappa * self.rho0 * (eos_tr.energy - eos.energy) + 0.5 * g * (tr_tr - tr_e);
        let df = mul(inp.f1, &inverse(inp.f0));
        let de = [
            df[0] - 1.0,
            df[4] - 1.0,
            df[8] - 1.0,
            df[1] + df[3],
            df[2] + df[6],
            df[5] + df[7],
        ];
        let s_de: f64 = (0..6).map(|i| s_tr[i] * de[i]).sum();
        let dln_j = (j1 / inp.j_n).ln();
        let shared = 0.5 * ((1.0 - shrink) * g * s_de + (p_tr - p_k) * dln_j);
        let dissipated = (drop - shared).max(backward_euler);
        // Step 10: γ_GP.
        let gamma = gamma_n + (r_tr - r) / (2.0 * g);
        let stored = kappa * self.rho0 * eos.energy + 0.5 * g * (tr_e - 3.0);
        // What the damage increment D_n → D and a failure now release from the trial at fixed
        // F (§23.2 for this stored energy, with the final κ's sign of P0 as above): the
        // drops of κ_p and κ_G below their floors, and at failure κ_p(D) − κ_failed: the whole
        // drop, as the default formulation books damage and failure (§23.2, §22.5 step 5.6).
        let released = if inp.failed_n {
            0.0
        } else {
            let p0 = eos.pressure;
            let (dk, dg) = self.degradation.factor_drops(inp.d_n.min(d), d, p0);
            let at_failure = if failed {
                self.degradation.pressure_factor(d, p0)
                    - self.degradation.failed_pressure_factor(p0)
            } else {
                0.0
            };
            (dk + at_failure) * self.rho0 * eos_tr.energy + 0.5 * dg * self.g0 * (tr_tr - 3.0)
        };
        let rho = self.rho0 / j1;
        let c2 = (j1 * kappa * eos.tangent_modulus + 4.0 / 3.0 * g * i_el / j1) / rho;
        Ok(GranularOut {
            sig,
            slots: [
                bbar_e[0], bbar_e[1], bbar_e[2], bbar_e[3], bbar_e[4], bbar_e[5], jgp, gamma,
            ],
            dissipated,
            released,
            theta: self.granular_theta(j_el, theta),
            stored,
            wave_speed: c2.max(0.0).sqrt(),
            eos,
        })
    }
}

#[cfg(test)]
mod tests {
    //! EXTENSIONS_SPEC E3.1 and E3.2: the hand-checkable values, in GPa as there.
    use super::*;

    const G: f64 = 10.0;
    const K: f64 = 30.0;

    fn cone(a: f64, b: f64, zeta: f64) -> GranularConst {
        GranularConst {
            slope: a,
            cohesion: b,
            dilatancy: zeta,
            time_constant: 0.0,
            crush: Crush::new(0.5, 5.0, 1.2),
        }
    }

    fn close(x: f64, want: f64, tol: f64) {
        assert!((x - want).abs() <= tol, "{x} vs {want} (tol {tol})");
    }

    #[test]
    fn e3_1_associative_cone_return() {
        let c = cone(0.6, 0.0, 1.0);
        let z_tr = -SQRT3 * 0.5;
        let g_tr = 1.0 + 0.6 * z_tr;
        close(g_tr, 0.480385, 1e-6);
        let (r, z, dl) = cone_return(&c, G, K, 1.0, z_tr);
        close(dl, 9.167648e-3, 1e-9);
        close(r, 0.816647, 1e-6);
        close(z, -1.361078, 1e-6);
        close(z / SQRT3, -0.785819, 1e-6);
        // On the surface to round-off; plastic work τ:Δε_p = Δλ (r + ζ A z) = 0 (G-8).
        close(r + 0.6 * z, 0.0, 1e-15);
        close(dl * (r + 0.6 * z), 0.0, 1e-15);
        close(0.5 * dl * g_tr, 2.20200e-3, 1e-8);
        close(SQRT3 * 0.6 * dl, 9.52730e-3, 1e-8);
    }

    #[test]
    fn e3_1_non_associative_cone_return() {
        let c = cone(0.6, 0.0, 0.5);
        let (r, z, dl) = cone_return(&c, G, K, 1.0, -SQRT3 * 0.5);
        close(dl, 1.3270297e-2, 5e-10);
        close(r, 0.734594, 1e-6);
        close(z, -1.224323, 1e-6);
        close(r + 0.6 * z, 0.0, 1e-15);
        close(dl * (r + 0.5 * 0.6 * z), 4.87414e-3, 1e-8);
        // Δ ln J_GP = ΔP/K = (z_tr − z)/(√3 K) for the frozen modulus.
        close((-SQRT3 * 0.5 - z) / (SQRT3 * K), 6.89545e-3, 1e-8);
    }

    #[test]
    fn e3_1_apex() {
        let c = cone(0.6, 0.2 * SQRT3, 1.0);
        let g_tr = 0.1 + 0.6 * (1.0 - 0.2 * SQRT3);
        close(g_tr, 0.492154, 1e-6);
        let (r, z, dl) = cone_return(&c, G, K, 0.1, 1.0);
        close(dl, 9.39225e-3, 1e-8);
        close(0.1 - 2.0 * G * dl, -0.087845, 1e-6);
        assert_eq!(r, 0.0);
        assert_eq!(z, 0.2 * SQRT3);
        close(z / SQRT3, 0.2, 1e-15);
    }

    #[test]
    fn e3_1_viscous_blend() {
        // Δt/t_c = 1: the midpoint; Δt = 0 with t_c > 0: the trial; t_c = 0: the target.
        assert_eq!(GranularConst::blend(1.0, 1.0, 0.5), 0.75);
        assert_eq!(GranularConst::blend(0.0, 1.0, 0.5), 1.0);
        assert_eq!(GranularConst::blend(f64::INFINITY, 1.0, 0.5), 0.5);
        let mut c = cone(0.6, 0.0, 1.0);
        assert!(c.relaxation(0.3).is_infinite());
        c.time_constant = 2.0;
        assert_eq!(c.relaxation(0.0), 0.0);
        assert_eq!(c.relaxation(2.0), 1.0);
    }

    #[test]
    fn e3_2_crush_curve() {
        let c = Crush::new(0.5, 5.0, 1.2);
        close(c.kappa, 22.5, 1e-13);
        close(c.distension(0.25), 1.230807, 1e-6);
        close(c.distension(0.5), 1.2, 1e-15);
        close(c.distension(1.0), 1.158025, 1e-6);
        close(c.distension(3.0), 1.039506, 1e-6);
        assert_eq!(c.distension(5.0), 1.0);
        assert_eq!(c.distension(7.0), 1.0);
        assert!(c.distension(0.0).is_infinite());
        // dα/dP = −0.088889 1/GPa on both sides of P_e (C¹).
        let h = 1e-7;
        close(
            (c.distension(0.5) - c.distension(0.5 - h)) / h,
            -0.088889,
            1e-5,
        );
        close(
            (c.distension(0.5 + h) - c.distension(0.5)) / h,
            -0.088889,
            1e-5,
        );
        // At J_GP = 1 no pressure asks for compaction: α_c ≥ 1 everywhere.
        for p in [-1.0, 0.0, 0.1, 0.5, 2.0, 5.0, 50.0] {
            assert!(c.distension(p) >= 1.0);
        }
    }

    #[test]
    fn radial_return_work_is_the_backward_euler_plastic_work() {
        // Small strains: E1.18's r (r_tr − r)/(2G) (I ≈ 1 + λ² J₂/3, relative error O(|s|)).
        let s = [2e-5, -1.5e-5, -0.5e-5, 1e-5, 0.0, 0.7e-5];
        let r_tr = G * norm(&s);
        for lf in [0.2, 0.5, 0.9] {
            let r = lf * r_tr;
            close(
                radial_return_work(G, &s, lf),
                r * (r_tr - r) / (2.0 * G),
                1e-4 * r * (r_tr - r) / (2.0 * G),
            );
        }
        // No flow and the apex dissipate nothing; otherwise 0 < D < W(1) − W(λ_f).
        let s = [0.3, -0.1, -0.2, 0.15, -0.05, 0.1];
        assert_eq!(radial_return_work(G, &s, 1.0), 0.0);
        assert_eq!(radial_return_work(G, &s, 0.0), 0.0);
        let w = |l: f64| 1.5 * G * (isochoric_trace(&s.map(|v| l * v)) - 1.0);
        for lf in [0.1, 0.5, 0.95] {
            let d = radial_return_work(G, &s, lf);
            assert!(d > 0.0 && d < w(1.0) - w(lf), "λ_f {lf}: D = {d}");
        }
    }

    #[test]
    fn isochoric_trace_gives_unit_determinant() {
        for s in [
            [0.0; 6],
            [0.2, -0.1, -0.1, 0.05, 0.0, 0.03],
            [1.5, -0.5, -1.0, 0.7, -0.2, 0.4],
        ] {
            let i = isochoric_trace(&s);
            let b = [s[0] + i, s[1] + i, s[2] + i, s[3], s[4], s[5]];
            close(det_voigt(&b), 1.0, 1e-13);
        }
        assert_eq!(isochoric_trace(&[0.0; 6]), 1.0);
    }
}

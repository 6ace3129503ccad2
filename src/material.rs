//! The immutable material and its material-point update (MODEL_SPEC §22, normative).
//!
//! `Material::new` validates the parameters and precomputes every constant (§22.1);
//! `Material::update` advances one point over one increment (§22.5), writing the Cauchy
//! stress and the flat state, or leaving both untouched and returning an error (§22.6).
//!
//! Two numerical defaults differ from §22.5–22.7, chosen by the accuracy study
//! (docs/accuracy.md, `brittle study`): `damage_tolerance` is 1e-3, and `integrator` is 1,
//! which stops a wing at its K_I = K_IC equilibrium inside a sub-step instead of letting the
//! Euler step carry it past (the exact solution at frozen load never crosses it). With
//! `integrator = 0` and `damage_tolerance = 1e-4` the update is §22 as printed.

use std::f64::consts::PI;
use std::fmt;

use crate::eos::{Eos, EosPoint};
use crate::flaws::{build_bins, FlawBin};
use crate::interaction::ellipse_stress;
use crate::layout::StateLayout;
use crate::params::{DamageModel, Effects, ParamError, Params};
use crate::tensor::{det, extreme_eigenvalues, left_cauchy_green, lerp, Mat3, Voigt};

/// Largest number of bins whose work arrays live on the stack (beyond it, one allocation
/// per update).
const STACK_BINS: usize = 64;

/// Lowest temperature the isentropic update writes \[K\] (reached only by expansions J ≫ 1).
pub const THETA_FLOOR: f64 = 1.0;

/// Whether a successful increment met its accuracy targets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reliability {
    /// Integrated within the tolerances.
    Reliable,
    /// Usable, but the evaluation cap was hit: retry with a step scaled by `pnewdt`.
    Unreliable,
}

/// Report of one increment (§22.4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepInfo {
    /// Reliable, or unreliable after the evaluation cap (§22.5 step 5.8).
    pub reliability: Reliability,
    /// Suggested ratio new/old time step (Abaqus PNEWDT): 1, or < 1 on a cut-back request.
    pub pnewdt: f64,
    /// Longitudinal wave speed c_L at the end of the increment \[m/s\] (§23.7).
    pub wave_speed: f64,
    /// Energy dissipated by damage in this increment, per reference volume \[J/m^3\].
    pub dissipated_energy: f64,
    /// Specific stored energy W/ρ0 at the end of the increment \[J/kg\] (§22.3 g).
    pub stored_energy: f64,
    /// Accepted damage sub-steps.
    pub substeps: u32,
    /// Growth-rate evaluations.
    pub evaluations: u32,
    /// True when the point failed during this increment.
    pub failed_now: bool,
    /// Undamaged pressure P0 at the end of the increment \[Pa\].
    pub pressure0: f64,
}

/// Category of an update error (mapped to the C ABI's status codes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UpdateErrorKind {
    /// Malformed arguments: wrong state length, negative or non-finite dt.
    InvalidArgument,
    /// A non-finite number in F or the state.
    NonFinite,
    /// Non-physical input: det F ≤ 0, compression beyond the EOS cap, negative lengths.
    NonPhysical,
    /// The step could not be integrated (e.g. the self-consistent solve broke down).
    Integration,
}

/// An increment that could not be performed; state and stress were not written (§22.6).
#[derive(Clone, Debug, PartialEq)]
pub struct UpdateError {
    /// Category.
    pub kind: UpdateErrorKind,
    /// Message naming the quantity and value.
    pub message: String,
    /// Suggested time-step ratio: 0.5, or 1 for malformed arguments.
    pub pnewdt: f64,
}

impl fmt::Display for UpdateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for UpdateError {}

fn err(kind: UpdateErrorKind, message: String) -> UpdateError {
    let pnewdt = if kind == UpdateErrorKind::InvalidArgument {
        1.0
    } else {
        0.5
    };
    UpdateError {
        kind,
        message,
        pnewdt,
    }
}

/// Index of the first value for which `bad` holds: a branch-free pass over all values first
/// (the common case, nothing bad, then costs no early-exit branch per value), the search
/// only when something is.
#[inline]
fn first_where(v: &[f64], bad: impl Fn(f64) -> bool) -> Option<usize> {
    if v.iter().fold(false, |any, &x| any | bad(x)) {
        v.iter().position(|&x| bad(x))
    } else {
        None
    }
}

/// Hazard H-22: the end-of-increment results (and the report's wave speed and stored energy)
/// must be finite before anything is written. Finite but extreme input (e.g. a
/// volume-preserving F whose F Fᵀ exceeds the f64 range, or J ~ 1e151 with the linear EOS)
/// can overflow; that is an error naming the quantity and value, never a NaN in the state.
fn check_finite_output(sig: &Voigt, named: &[(&str, f64)]) -> Result<(), UpdateError> {
    if let Some(k) = sig.iter().position(|v| !v.is_finite()) {
        return Err(err(
            UpdateErrorKind::NonPhysical,
            format!(
                "stress component {k} is not finite ({:e}): the deformation is beyond the range the model can represent",
                sig[k]
            ),
        ));
    }
    if let Some((name, v)) = named.iter().find(|(_, v)| !v.is_finite()) {
        return Err(err(
            UpdateErrorKind::NonPhysical,
            format!("end-of-increment {name} is not finite ({v:e})"),
        ));
    }
    Ok(())
}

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
fn stress_intensity_pi(
    wedge: f64,
    se22: f64,
    s: f64,
    pi_s027: f64,
    pi_s_sin_phi: f64,
    l: f64,
) -> f64 {
    wedge * s / (pi_s027 + PI * l).sqrt() + se22 * (pi_s_sin_phi + PI * l).sqrt()
}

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

thread_local! {
    /// Scratch for materials with more than STACK_BINS bins (a reusable buffer, not state).
    static SCRATCH: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Runs `f` on a zeroed work array of 3·nb values without allocating per call. The stack
/// array is sized to the next of 16, 32 or 64 bins, so that a 20-bin material zeroes 0.75 KiB
/// per update rather than the 1.5 KiB of the largest size.
#[inline]
fn with_work<R>(nb: usize, f: impl FnOnce(&mut [f64]) -> R) -> R {
    #[inline(always)]
    fn on_stack<const N: usize, R>(nb: usize, f: impl FnOnce(&mut [f64]) -> R) -> R {
        let mut stack = [0.0f64; N];
        f(&mut stack[..3 * nb])
    }
    if nb <= 16 {
        on_stack::<48, R>(nb, f)
    } else if nb <= 32 {
        on_stack::<96, R>(nb, f)
    } else if nb <= STACK_BINS {
        on_stack::<{ 3 * STACK_BINS }, R>(nb, f)
    } else {
        SCRATCH.with(|c| match c.try_borrow_mut() {
            Ok(mut v) => {
                v.clear();
                v.resize(3 * nb, 0.0);
                f(&mut v)
            }
            // Re-entered (cannot happen through the public API): fall back to a fresh buffer.
            Err(_) => f(&mut vec![0.0; 3 * nb]),
        })
    }
}

/// Per-bin constants hoisted out of the hot loop.
#[derive(Clone, Copy, Debug)]
struct BinConst {
    w: f64,
    /// 2 s_k (wedging force lever, (8.3)).
    two_s: f64,
    /// 0.27 s_k ((8.4) first term).
    s027: f64,
    /// s_k sin φ ((8.4) second term).
    s_sin_phi: f64,
    /// l_max,k (8.7).
    l_max: f64,
    /// 0.001 s_k: threshold of the critical-damage regime (9.1).
    l_active: f64,
    /// s_k, π 0.27 s_k and π s_k sin φ: (8.4) as π(l + 0.27 s) and π(l + s sin φ).
    s: f64,
    pi_s027: f64,
    pi_s_sin_phi: f64,
    /// 1/√(π 0.27 s_k) and √(π s_k sin φ): (8.4) at l = 0.
    inv_root_s027: f64,
    root_s_sin_phi: f64,
    /// w_k > 0 and s_k > 0: the bin can grow (§22.1 item 6).
    active: bool,
}

/// The per-bin constants of the hot loops as columns (one slice per quantity), so that the
/// compiler can vectorize the square roots and divisions across bins.
#[derive(Clone, Debug, Default)]
struct BinColumns {
    /// s_k.
    s: Vec<f64>,
    /// π 0.27 s_k and π s_k sin φ: (8.4) as π 0.27 s + π l and π s sin φ + π l.
    pi_s027: Vec<f64>,
    pi_s_sin_phi: Vec<f64>,
    /// l_max,k for an active bin, −∞ for an inactive one (it never grows: l < cap is false).
    l_cap: Vec<f64>,
    /// l_max,k (8.7).
    l_max: Vec<f64>,
    /// w_k (5.1).
    w: Vec<f64>,
    /// 0.27 s_k: the length scale of the tol_l test (§22.5 step 5.4).
    s027: Vec<f64>,
}

impl BinColumns {
    fn new(bins: &[BinConst]) -> BinColumns {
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

/// The damage-independent part of the stress at one F and θ (§22.3 a, c).
#[derive(Clone, Copy, Debug)]
struct Kinematics {
    j: f64,
    bbar: Voigt,
    tr_bbar: f64,
    eos: EosPoint,
}

/// What one rate evaluation saw (used for the dissipation bracket of §22.5 step 5.6).
#[derive(Clone, Copy, Debug)]
struct Eval {
    kin: Kinematics,
    /// The stress at the evaluation's F, θ and start-of-sub-step damage `d`.
    sig: Voigt,
    d: f64,
    /// Wedging drive τ + μ min(σ_n, 0) and σ^e_22 of the evaluation.
    drive: f64,
    se22: f64,
    /// Whether any bin has l̇ > 0 (when false, `ldot` is all zero).
    grows: bool,
}

/// What the damage integration of one increment produced (§22.5 steps 4–7).
struct Integration {
    /// Damage after the last accepted sub-step.
    d: f64,
    /// The failed flag.
    failed: bool,
    /// Energy dissipated by damage growth in the increment \[J/m^3\].
    dissipated: f64,
    /// Damage at the instant of failure, when D_fail was reached (step 7).
    d_at_fail: Option<f64>,
    /// The last evaluation, when it was at F_{n+1}: step 8 reuses its kinematics and EOS
    /// (same F and θ), and its stress too when D did not change.
    end_eval: Option<Eval>,
}

impl Integration {
    /// Nothing integrated: damage `d`, the given failed flag.
    fn unchanged(d: f64, failed: bool) -> Integration {
        Integration {
            d,
            failed,
            dissipated: 0.0,
            d_at_fail: None,
            end_eval: None,
        }
    }
}

/// An immutable Tonge–Ramesh material: parameters, switches, bins and derived constants.
/// `Send + Sync`: share one across threads.
#[derive(Clone, Debug)]
pub struct Material {
    params: Params,
    effects: Effects,
    layout: StateLayout,
    eos: Eos,
    bins: Vec<FlawBin>,
    bin_const: Vec<BinConst>,
    columns: BinColumns,
    g0: f64,
    rho0: f64,
    gamma0: f64,
    theta0: f64,
    theta_init: f64,
    a_p: f64,
    a_g: f64,
    kappa1: f64,
    kappa2: f64,
    d_c: f64,
    d_fail: f64,
    rayleigh_speed: f64,
    v_max: f64,
    k_ic: f64,
    gamma_c: f64,
    mu: f64,
    cos2_phi: f64,
    sin2_phi: f64,
    sin_2phi: f64,
    cos_2phi: f64,
    tol_d: f64,
    tol_l: f64,
    n_max: u32,
    plane_strain: bool,
    /// √s of the largest active flaw, 1/√(0.27π), √(π sin φ): the onset shortcut's bound.
    sqrt_largest_flaw: f64,
    inv_root_027pi: f64,
    root_pi_sin_phi: f64,
    /// Use the exact shortcuts (on by default; off only to prove they change nothing).
    growth_shortcut: bool,
    /// Integrator 1: wings stop at their K_I = K_IC equilibrium inside a sub-step.
    equilibrium_limited: bool,
}

impl Material {
    /// Validates the parameters and precomputes constants and flaw bins (§22.1).
    pub fn new(params: Params) -> Result<Material, ParamError> {
        params.validate()?;
        let effects = params.effects();
        let damaged = effects.damage != DamageModel::Off;
        let bins = if damaged {
            build_bins(&params)
        } else {
            Vec::new()
        };
        let layout = StateLayout::new(&effects, bins.len());
        let sqrt_largest_flaw = bins
            .iter()
            .filter(|b| b.density > 0.0 && b.size > 0.0)
            .map(|b| b.size.sqrt())
            .fold(0.0, f64::max);
        let nu0 = params.poisson_ratio();
        let (a_p, a_g) = params.degradation_slopes();
        let g0 = params.shear_modulus();
        let rho0 = params.density();
        // (8.5) with ν0: Viktorov's approximation of the Rayleigh speed (§21, §23.3).
        let c_s = (g0 / rho0).sqrt();
        let rayleigh_speed = c_s * (0.862 + 1.14 * nu0) / (1.0 + nu0);
        let v_max = rayleigh_speed / params.growth_alpha();
        let phi = params.flaw_angle();
        let bin_const = bins
            .iter()
            .map(|b| BinConst {
                w: b.density,
                two_s: 2.0 * b.size,
                s027: 0.27 * b.size,
                s_sin_phi: b.size * phi.sin(),
                l_max: b.max_wing_length,
                l_active: 0.001 * b.size,
                s: b.size,
                pi_s027: PI * 0.27 * b.size,
                pi_s_sin_phi: PI * b.size * phi.sin(),
                inv_root_s027: 1.0 / (PI * 0.27 * b.size).sqrt(),
                root_s_sin_phi: (std::f64::consts::PI * b.size * phi.sin()).sqrt(),
                active: b.density > 0.0 && b.size > 0.0,
            })
            .collect::<Vec<_>>();
        Ok(Material {
            eos: Eos::new(&params),
            effects,
            layout,
            bins,
            columns: BinColumns::new(&bin_const),
            bin_const,
            g0,
            rho0,
            gamma0: params.gruneisen_gamma(),
            theta0: params.reference_temperature(),
            theta_init: params.initial_temperature(),
            a_p,
            a_g,
            kappa1: params.kappa1(),
            kappa2: params.kappa2(),
            d_c: params.critical_damage(),
            d_fail: params.failure_damage(),
            rayleigh_speed,
            v_max,
            k_ic: params.fracture_toughness(),
            gamma_c: params.growth_exponent(),
            mu: params.flaw_friction(),
            cos2_phi: phi.cos().powi(2),
            sin2_phi: phi.sin().powi(2),
            sin_2phi: (2.0 * phi).sin(),
            cos_2phi: (2.0 * phi).cos(),
            tol_d: params.damage_tolerance(),
            tol_l: params.length_tolerance(),
            n_max: params.max_evaluations(),
            plane_strain: params.plane_strain(),
            sqrt_largest_flaw,
            inv_root_027pi: 1.0 / (0.27 * std::f64::consts::PI).sqrt(),
            root_pi_sin_phi: (std::f64::consts::PI * phi.sin()).sqrt(),
            growth_shortcut: true,
            equilibrium_limited: params.integrator() == 1,
            params,
        })
    }

    /// The same material with the exact shortcuts switched on or off. They never change a
    /// result (tested); switching them off exists to prove that and to measure what they save.
    pub fn with_shortcuts(mut self, on: bool) -> Material {
        self.growth_shortcut = on;
        self
    }

    /// A preset material (`basalt` or `pyrex`).
    pub fn preset(name: &str) -> Option<Material> {
        Params::preset(name).and_then(|p| Material::new(p).ok())
    }

    /// The parameters it was built from.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The physics switches in force.
    pub fn effects(&self) -> Effects {
        self.effects
    }

    /// The state layout.
    pub fn layout(&self) -> &StateLayout {
        &self.layout
    }

    /// Number of f64 per point.
    pub fn state_len(&self) -> usize {
        self.layout.len()
    }

    /// The flaw bins (empty with damage off).
    pub fn bins(&self) -> &[FlawBin] {
        &self.bins
    }

    /// Rayleigh wave speed C_R \[m/s\] (8.5).
    pub fn rayleigh_speed(&self) -> f64 {
        self.rayleigh_speed
    }

    /// Limiting crack speed C_R/α_c \[m/s\].
    pub fn limiting_crack_speed(&self) -> f64 {
        self.v_max
    }

    /// Damage at failure D_fail [-] (§22.1 item 4).
    pub fn failure_damage(&self) -> f64 {
        self.d_fail
    }

    /// The equation of state.
    pub fn eos(&self) -> &Eos {
        &self.eos
    }

    /// Longitudinal wave speed of the undamaged material at rest \[m/s\].
    pub fn reference_wave_speed(&self) -> f64 {
        ((self.eos.k0() + 4.0 / 3.0 * self.g0) / self.rho0).sqrt()
    }

    /// Writes the initial state (§22.2): θ = θ_init, D = 0, flags 0, all l_k = 0.
    pub fn init_state(&self, state: &mut [f64]) -> Result<(), UpdateError> {
        if state.len() != self.layout.len() {
            return Err(err(
                UpdateErrorKind::InvalidArgument,
                format!(
                    "state must hold {} values, got {}",
                    self.layout.len(),
                    state.len()
                ),
            ));
        }
        state.fill(0.0);
        if let Some(i) = self.layout.temperature {
            state[i] = self.theta_init;
        }
        Ok(())
    }

    /// Degradation factors κ*, κ_G (paper eqs. 4–5).
    #[inline]
    fn kappas(&self, d: f64) -> (f64, f64) {
        (self.kappa_star(d), self.kappa_g(d))
    }

    /// κ* = 1 − a_p D (paper eq. 5); floored at κ2 when failure is switched off, so that a
    /// point that cannot fail keeps a residual stiffness instead of a negative one (H-21).
    #[inline]
    fn kappa_star(&self, d: f64) -> f64 {
        let k = 1.0 - self.a_p * d;
        if self.effects.failure {
            k
        } else {
            k.max(self.kappa2)
        }
    }

    /// κ_G = 1 − a_G D (paper eq. 4), floored like [`Material::kappa_star`].
    #[inline]
    fn kappa_g(&self, d: f64) -> f64 {
        let k = 1.0 - self.a_g * d;
        if self.effects.failure {
            k
        } else {
            k.max(self.kappa2)
        }
    }

    /// Degradation factor κ_p of the pressure at damage `d` and undamaged pressure `p0`
    /// (paper eq. 6): what multiplies P0 in the stress of an unfailed point.
    pub fn pressure_degradation(&self, d: f64, p0: f64) -> f64 {
        self.kappa_p(d, p0)
    }

    /// κ_p (paper eq. 6).
    #[inline]
    fn kappa_p(&self, d: f64, p0: f64) -> f64 {
        let ks = self.kappa_star(d);
        if p0 > 0.0 {
            ks.max(self.kappa1)
        } else {
            ks
        }
    }

    /// Temperature at J inside an increment that started at (J_n, θ_n) (§22.3 d).
    #[inline]
    fn theta_at(&self, j: f64, j_n: f64, theta_n: f64) -> f64 {
        if self.effects.heating {
            theta_n * exp_small(-self.gamma0 * (j - j_n))
        } else {
            self.theta0
        }
    }

    /// Macroscopic Cauchy stress (§22.3 c); returns (σ, EOS point, tr b̄).
    #[inline]
    fn stress(&self, f: &Mat3, theta: f64, d: f64, failed: bool) -> (Voigt, EosPoint, f64) {
        let k = self.kinematics(f, theta);
        (self.stress_at(&k, d, failed), k.eos, k.tr_bbar)
    }

    /// What the stress needs from F and θ, independent of damage: J, b̄ = J^{−2/3} F Fᵀ,
    /// tr b̄ and the undamaged EOS point (§22.3 a, c).
    #[inline]
    fn kinematics(&self, f: &Mat3, theta: f64) -> Kinematics {
        self.kinematics_with_det(f, det(f), theta)
    }

    /// [`Material::kinematics`] with J = det F already known.
    #[inline]
    fn kinematics_with_det(&self, f: &Mat3, j: f64, theta: f64) -> Kinematics {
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
    fn stress_at(&self, k: &Kinematics, d: f64, failed: bool) -> Voigt {
        let p0 = k.eos.pressure;
        if failed {
            // Paper eq. (9).
            let p = if p0 > 0.0 { self.kappa1 * p0 } else { 0.0 };
            return [-p, -p, -p, 0.0, 0.0, 0.0];
        }
        let bb = &k.bbar;
        let kp = self.kappa_p(d, p0);
        let kg = self.kappa_g(d);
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
    fn stored_energy(&self, eos: &EosPoint, tr_bbar: f64, d: f64, failed: bool) -> f64 {
        let p0 = eos.pressure;
        if failed {
            if p0 > 0.0 {
                self.kappa1 * self.rho0 * eos.energy
            } else {
                0.0
            }
        } else {
            self.kappa_p(d, p0) * self.rho0 * eos.energy
                + 0.5 * self.kappa_g(d) * self.g0 * (tr_bbar - 3.0)
        }
    }

    /// Dissipation per unit damage increment (§22.5 step 5.6, §23.2).
    #[inline]
    fn dissipation_rate(&self, eos: &EosPoint, tr_bbar: f64, d: f64) -> f64 {
        let chi = if eos.pressure > 0.0 && self.kappa_star(d) < self.kappa1 {
            0.0
        } else {
            1.0
        };
        self.a_p * chi * self.rho0 * eos.energy + 0.5 * self.a_g * self.g0 * (tr_bbar - 3.0)
    }

    /// D(l) = Σ w_k l_k³ (paper eq. 3).
    #[inline]
    fn damage_of(&self, l: &[f64]) -> f64 {
        self.columns
            .w
            .iter()
            .zip(l)
            .map(|(&w, &lk)| w * lk * lk * lk)
            .sum()
    }

    /// Checks an evaluation point's kinematics (§22.5 step 1, §22.3 e item 1).
    fn check_kinematics(&self, f: &Mat3, what: &str) -> Result<f64, UpdateError> {
        let j = det(f);
        if j.is_nan() || j <= 0.0 {
            return Err(err(
                UpdateErrorKind::NonPhysical,
                format!("det F must be > 0 at {what}, got {j:e}"),
            ));
        }
        if 1.0 - j >= self.eos.eta_cap() {
            return Err(err(
                UpdateErrorKind::NonPhysical,
                format!(
                    "compression 1 - det F at {what} must be < eta_cap = {:.6}, got {:.6} (J = {j:e})",
                    self.eos.eta_cap(),
                    1.0 - j
                ),
            ));
        }
        Ok(j)
    }

    /// Wedging drive τ + μ min(σ_n, 0) on the flaw plane, from the tractions (8.1)–(8.2)
    /// with closed-face friction (§21); F_w = max(0, 2 s · drive) (8.3).
    #[inline]
    fn wedging_drive(&self, se11: f64, se22: f64, se12: f64) -> f64 {
        let sn = se11 * self.cos2_phi + se22 * self.sin2_phi + se12 * self.sin_2phi;
        let tau = -0.5 * (se11 - se22) * self.sin_2phi + se12 * self.cos_2phi;
        tau + self.mu * sn.min(0.0)
    }

    /// Freund growth law (paper eq. 8): 0 below K_IC, else (C_R/α_c)[(K−K_IC)/(K−K_IC/2)]^γ.
    #[inline]
    fn growth_speed(&self, k_i: f64) -> f64 {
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
    fn growth_rates(
        &self,
        f: &Mat3,
        j_n: f64,
        theta_n: f64,
        d: f64,
        l: &[f64],
        ldot: &mut [f64],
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
                    format!("self-consistent interaction failed at D = {d:e}: {e:?}"),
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
                &c.l_cap[..n],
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
            for ((b, &lk), ld) in self.bin_const.iter().zip(l).zip(ldot.iter_mut()) {
                *ld = 0.0;
                if !b.active || lk >= b.l_max {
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
    fn below_onset_by_invariants(&self, sig: &Voigt) -> bool {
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

    /// Step 5.4 of §22.5: turns the rates in `lt` into the sub-step's trial lengths l′ (in
    /// place) and returns the trial damage D(l′) and the length measure
    /// max (l′ − l)/(tol_l (l + 0.27 s)). Explicit Euler l′ = min(l + h l̇, l_max); with the
    /// equilibrium-limited integrator a wing whose explicit step would carry K_I below K_IC
    /// stops where K_I = K_IC under the sub-step's σ^e (it cannot overshoot its equilibrium).
    /// `k_end` is work space (it marks the wings to limit).
    fn trial_increments(
        &self,
        h: f64,
        l: &[f64],
        lt: &mut [f64],
        k_end: &mut [f64],
        ev: &Eval,
    ) -> (f64, f64) {
        let n = l.len();
        let c = &self.columns;
        let lt = &mut lt[..n];
        let l_max = &c.l_max[..n];
        for k in 0..n {
            let rate = lt[k];
            let stepped = (l[k] + h * rate).min(l_max[k]);
            lt[k] = if rate > 0.0 { stepped } else { l[k] };
        }
        if self.equilibrium_limited {
            // K_I at the explicit end point, for every bin at once (7); only the wings that
            // would end below K_IC are limited.
            let (s, a, b) = (&c.s[..n], &c.pi_s027[..n], &c.pi_s_sin_phi[..n]);
            let limit = &mut k_end[..n];
            let (wedge, se22, k_ic) = ((2.0 * ev.drive).max(0.0), ev.se22, self.k_ic);
            let mut count = 0u32;
            for k in 0..n {
                let y = lt[k];
                let k_end = stress_intensity_pi(wedge, se22, s[k], a[k], b[k], y);
                let below = (y > l[k]) & (k_end < k_ic);
                limit[k] = if below { 1.0 } else { 0.0 };
                count += u32::from(below);
            }
            if count > 0 {
                for (k, bin) in self.bin_const.iter().enumerate() {
                    if limit[k] != 0.0 {
                        lt[k] = self.limit_to_equilibrium(bin, l[k], lt[k], ev);
                    }
                }
            }
        }
        // D(l′) in the order of `damage_of`, so that an accepted trial's D is exactly D(l′).
        let (w, s027) = (&c.w[..n], &c.s027[..n]);
        let mut d_trial = 0.0;
        let mut q = 0.0;
        for k in 0..n {
            let y = lt[k];
            d_trial += w[k] * y * y * y;
            // 0/0 for an inactive bin of size 0 is NaN and never selected.
            let r = (y - l[k]) / (l[k] + s027[k]);
            q = if r > q { r } else { q };
        }
        (d_trial, q / self.tol_l)
    }

    /// Moves `l` to the trial lengths `lt` of [`Material::trial_increments`], whose damage
    /// is `d_trial`, and returns the new damage. A trial accepted without the tolerance test
    /// (the evaluation cap, §22.5 steps 5.5 and 5.8) can jump past D_fail; the step is then
    /// scaled by the s in [0, 1] with D(l + s (l′ − l)) = D_fail (D is increasing in s;
    /// bisection to 1e-12), and the second value is true.
    fn apply_increments(&self, l: &mut [f64], lt: &[f64], d_trial: f64, d0: f64) -> (f64, bool) {
        if d_trial <= self.d_fail || d0 >= self.d_fail {
            l.copy_from_slice(lt);
            return (d_trial, d_trial > self.d_fail);
        }
        let d_at = |s: f64, l: &[f64]| -> f64 {
            self.bin_const
                .iter()
                .zip(l)
                .zip(lt)
                .map(|((b, &lk), &y1)| {
                    let y = lk + s * (y1 - lk);
                    b.w * y * y * y
                })
                .sum()
        };
        let (mut lo, mut hi) = (0.0, 1.0);
        while hi - lo > 1e-12 {
            let mid = 0.5 * (lo + hi);
            if d_at(mid, l) < self.d_fail {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        for (lk, &y1) in l.iter_mut().zip(lt) {
            *lk += hi * (y1 - *lk);
        }
        (self.damage_of(l), true)
    }

    /// The wing length in [l0, l1] where K_I = K_IC under the evaluation's σ^e, when K_I(l1)
    /// has fallen below K_IC (K_I(l0) ≥ K_IC because the wing grows); else l1. Newton on
    /// K_I(l) − K_IC with the derivative of (7), kept inside the shrinking bracket (a step
    /// that leaves it bisects instead), to 1e-10 relative length.
    fn limit_to_equilibrium(&self, b: &BinConst, l0: f64, l1: f64, ev: &Eval) -> f64 {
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

    /// One increment (§22.5). `f0`, `f1`: deformation gradients at the start and end,
    /// row-major; `stress`: Cauchy stress out (Pa, Voigt 11, 22, 33, 12, 13, 23);
    /// `state`: the flat state of [`Material::layout`], updated in place. On error neither
    /// is written.
    ///
    /// Never inlined, and neither is the batch's `Material::update_checked`: inlined into
    /// the batch loop the update ran 10–15 % slower per point than the same calls made one
    /// by one (criterion, `batch_100k`).
    #[inline(never)]
    pub fn update(
        &self,
        dt: f64,
        f0: &Mat3,
        f1: &Mat3,
        stress: &mut Voigt,
        state: &mut [f64],
    ) -> Result<StepInfo, UpdateError> {
        self.check_call(dt, state.len())?;
        self.update_point(dt, f0, f1, stress, state)
    }

    /// [`Material::update`] for a caller that has already passed `dt` and the state length
    /// through [`Material::check_call`]: the batch checks them once for all its points.
    #[inline(never)]
    pub(crate) fn update_checked(
        &self,
        dt: f64,
        f0: &Mat3,
        f1: &Mat3,
        stress: &mut Voigt,
        state: &mut [f64],
    ) -> Result<StepInfo, UpdateError> {
        debug_assert!(self.check_call(dt, state.len()).is_ok());
        self.update_point(dt, f0, f1, stress, state)
    }

    /// Step 1, the call's arguments: the state length and dt.
    pub(crate) fn check_call(&self, dt: f64, state_len: usize) -> Result<(), UpdateError> {
        if state_len != self.layout.len() {
            return Err(err(
                UpdateErrorKind::InvalidArgument,
                format!(
                    "state must hold {} values, got {}",
                    self.layout.len(),
                    state_len
                ),
            ));
        }
        if !dt.is_finite() || dt < 0.0 {
            return Err(err(
                UpdateErrorKind::InvalidArgument,
                format!("dt must be finite and >= 0, got {dt:e}"),
            ));
        }
        Ok(())
    }

    /// Steps 1 (the point's values) to 8 of §22.5, after [`Material::check_call`].
    #[inline(always)]
    fn update_point(
        &self,
        dt: f64,
        f0: &Mat3,
        f1: &Mat3,
        stress: &mut Voigt,
        state: &mut [f64],
    ) -> Result<StepInfo, UpdateError> {
        // Step 1: check the point's inputs.
        for (name, f) in [("F0", f0), ("F1", f1)] {
            if let Some(k) = f.iter().position(|v| !v.is_finite()) {
                return Err(err(
                    UpdateErrorKind::NonFinite,
                    format!("{name}[{k}] must be finite, got {:e}", f[k]),
                ));
            }
        }
        if let Some(k) = first_where(state, |v| !v.is_finite()) {
            return Err(err(
                UpdateErrorKind::NonFinite,
                format!(
                    "state slot `{}` must be finite, got {:e}",
                    self.layout.slots[k].name, state[k]
                ),
            ));
        }
        let j_n = self.check_kinematics(f0, "F0")?;
        let j_1 = self.check_kinematics(f1, "F1")?;
        let theta_n = match self.layout.temperature {
            Some(i) => {
                let th = state[i];
                if th.is_nan() || th <= 0.0 {
                    return Err(err(
                        UpdateErrorKind::NonPhysical,
                        format!("temperature must be > 0 K, got {th:e}"),
                    ));
                }
                th
            }
            None => self.theta0,
        };
        // Step 2: temperature, exact isentrope (§23.1).
        // Floored at THETA_FLOOR so that debris expanding without bound (J ≫ 1 in a failed
        // point) never cools to 0 K, which the next increment would reject.
        let theta_1 = self.theta_at(j_1, j_n, theta_n).max(THETA_FLOOR);

        let mut info = StepInfo {
            reliability: Reliability::Reliable,
            pnewdt: 1.0,
            wave_speed: 0.0,
            dissipated_energy: 0.0,
            stored_energy: 0.0,
            substeps: 0,
            evaluations: 0,
            failed_now: false,
            pressure0: 0.0,
        };

        if self.effects.damage == DamageModel::Off {
            let (sig, eos, tr) = self.stress(f1, theta_1, 0.0, false);
            self.finish(&mut info, j_1, &eos, tr, 0.0, false);
            check_finite_output(
                &sig,
                &[
                    ("temperature", theta_1),
                    ("wave speed", info.wave_speed),
                    ("stored energy", info.stored_energy),
                ],
            )?;
            if let Some(i) = self.layout.temperature {
                state[i] = theta_1;
            }
            *stress = sig;
            return Ok(info);
        }

        let lay = &self.layout;
        let (i_d, i_fail, i_loc, i_w) = (
            lay.damage.unwrap(),
            lay.failed.unwrap(),
            lay.localized.unwrap(),
            lay.dissipated_energy.unwrap(),
        );
        let i_l = lay.wing_lengths.unwrap_or(0);
        let nb = lay.num_bins;
        let l_n = &state[i_l..i_l + nb];
        if let Some(k) = first_where(l_n, |v| v < 0.0) {
            return Err(err(
                UpdateErrorKind::NonPhysical,
                format!("wing_length_{k} must be >= 0, got {:e}", l_n[k]),
            ));
        }
        let was_failed = state[i_fail] != 0.0;

        // Work arrays: l (working copy) and l̇; on the stack up to STACK_BINS bins, else in
        // a per-thread scratch buffer reused across updates (no allocation per update).
        with_work(nb, |work| {
            let (l, rest) = work.split_at_mut(nb);
            let (ldot, k_end) = rest.split_at_mut(nb);
            l.copy_from_slice(&state[i_l..i_l + nb]);

            let Integration {
                d,
                failed,
                mut dissipated,
                d_at_fail,
                end_eval,
            } = if was_failed || dt == 0.0 {
                // Step 3 (failed points keep l and D) and step 4 with Δt = 0.
                Integration::unchanged(self.damage_of(l), was_failed)
            } else {
                self.integrate_damage(dt, f0, f1, j_n, theta_n, l, ldot, k_end, &mut info)?
            };

            // Step 7: end-of-increment damage.
            let d_end = d_at_fail.unwrap_or(d);
            // Step 8: stress.
            // The reused evaluation was at the unfloored θ(J_{n+1}): only when θ_{n+1} is it.
            let same_theta = theta_1 > THETA_FLOOR;
            let (sig, eos, tr) = match end_eval {
                Some(ev) if same_theta => {
                    let sig = if !failed && d_end == ev.d {
                        ev.sig
                    } else {
                        self.stress_at(&ev.kin, d_end, failed)
                    };
                    (sig, ev.kin.eos, ev.kin.tr_bbar)
                }
                _ => self.stress(f1, theta_1, d_end, failed),
            };
            if failed && !was_failed {
                info.failed_now = true;
                // §23.2: the energy released at failure is W(F, D_fail) − W_failed(F). An
                // unreliable sub-step (§22.5 step 5.7) can overshoot D_fail, where κ* and κ_G
                // are negative (H-21) and W(F, D) would make the dissipation negative.
                let d_w = d_end.min(self.d_fail);
                dissipated += self.stored_energy(&eos, tr, d_w, false)
                    - self.stored_energy(&eos, tr, d_w, true);
            }
            self.finish(&mut info, j_1, &eos, tr, d_end, failed);
            info.dissipated_energy = dissipated;

            let w_d = state[i_w] + dissipated;
            check_finite_output(
                &sig,
                &[
                    ("temperature", theta_1),
                    ("wave speed", info.wave_speed),
                    ("stored energy", info.stored_energy),
                    ("damage", d_end),
                    ("dissipated_energy", w_d),
                    (
                        "wing length",
                        first_where(l, |v| !v.is_finite()).map_or(0.0, |k| l[k]),
                    ),
                ],
            )?;

            // Commit (nothing above wrote the caller's buffers).
            if let Some(i) = self.layout.temperature {
                state[i] = theta_1;
            }
            state[i_d] = d_end;
            state[i_fail] = if failed { 1.0 } else { 0.0 };
            if d_end > self.d_c {
                state[i_loc] = 1.0;
            }
            state[i_w] = w_d;
            state[i_l..i_l + nb].copy_from_slice(l);
            *stress = sig;
            Ok(info)
        })
    }

    /// Steps 4–6 of §22.5 for a point that has not failed and Δt > 0: the damage sub-step
    /// loop over one increment, from the lengths `l` (advanced in place; `ldot` and `k_end`
    /// are work space). Fills the report's sub-step and evaluation counts and, after an exhausted
    /// budget (step 5.8), its reliability and step-cut factor.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn integrate_damage(
        &self,
        dt: f64,
        f0: &Mat3,
        f1: &Mat3,
        j_n: f64,
        theta_n: f64,
        l: &mut [f64],
        ldot: &mut [f64],
        k_end: &mut [f64],
        info: &mut StepInfo,
    ) -> Result<Integration, UpdateError> {
        let mut run = Integration::unchanged(self.damage_of(l), false);
        let mut t = 0.0;
        let mut h_p = dt;
        let mut m: u32 = 0;
        let mut budget_hit = false;
        let mut t_c = 0.0;
        let mut first = true;
        while t < dt {
            // Step 5.1: regime test (step 6 ends the increment).
            if run.d > self.d_c {
                self.critical_step(dt - t, f1, j_n, theta_n, l, &mut run);
                break;
            }
            // Step 5.2: trial size.
            let mut h = if first {
                dt - t
            } else {
                (dt - t).min(2.0 * h_p)
            };
            first = false;
            // Steps 5.3–5.5: evaluate, trial update, accept or shrink.
            let (ev, last, d_trial) = loop {
                let last = h >= dt - t;
                let xi = if last { 1.0 } else { (t + h) / dt };
                let f = lerp(f0, f1, xi);
                let ev = self.growth_rates(&f, j_n, theta_n, run.d, l, ldot)?;
                m += 1;
                // Step 5.4: trial update (ldot becomes the trial lengths l′) and q. Exact
                // shortcut: with no bin growing, l′ = l, ΔD = 0 and q = 0.
                let (d_trial, q_l) = if ev.grows || !self.growth_shortcut {
                    self.trial_increments(h, l, ldot, k_end, &ev)
                } else {
                    (run.d, 0.0)
                };
                let q = ((d_trial - run.d) / self.tol_d).max(q_l);
                if q > 1.0 && !budget_hit {
                    let h_cut = h * (0.9 / q).max(0.1);
                    // H-17: a cut that no longer advances t (h underflows, e.g. for a
                    // subnormal dt) would then be accepted with q = 0 for ever; treat it
                    // like an exhausted budget.
                    if m < self.n_max && t + h_cut > t {
                        h = h_cut;
                        continue;
                    }
                    budget_hit = true;
                    t_c = t;
                }
                break (ev, last, d_trial);
            };
            // Steps 5.6–5.7: accept (never past D_fail) and the failure test.
            if self.accept(&ev, last, l, ldot, d_trial, &mut run, info) {
                break;
            }
            t = if last { dt } else { t + h };
            h_p = h;
            // Step 5.8: budget exhausted: the rest of the increment in one step.
            if budget_hit && t < dt {
                if run.d > self.d_c {
                    self.critical_step(dt - t, f1, j_n, theta_n, l, &mut run);
                } else {
                    let ev = self.growth_rates(f1, j_n, theta_n, run.d, l, ldot)?;
                    m += 1;
                    let (d_trial, _) = self.trial_increments(dt - t, l, ldot, k_end, &ev);
                    self.accept(&ev, true, l, ldot, d_trial, &mut run, info);
                }
                t = dt;
            }
        }
        info.evaluations = m;
        if budget_hit {
            info.reliability = Reliability::Unreliable;
            info.pnewdt = (0.9 * t_c / dt).max(0.1);
        }
        Ok(run)
    }

    /// Steps 5.6–5.7 of §22.5: accepts the sub-step's trial lengths `lt` and damage
    /// `d_trial` (from [`Material::trial_increments`]) evaluated in `ev`, never past D_fail;
    /// `last` when the sub-step ends the increment. Returns true when the point failed (the
    /// loop stops).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn accept(
        &self,
        ev: &Eval,
        last: bool,
        l: &mut [f64],
        lt: &[f64],
        d_trial: f64,
        run: &mut Integration,
        info: &mut StepInfo,
    ) -> bool {
        let d = run.d;
        let grew = (ev.grows || !self.growth_shortcut) && lt.iter().zip(&*l).any(|(a, b)| a != b);
        let (d_acc, hit_fail) = if grew {
            self.apply_increments(l, lt, d_trial, d)
        } else {
            (d, false) // nothing grew: l and D stay exactly as they are
        };
        run.dissipated +=
            self.dissipation_rate(&ev.kin.eos, ev.kin.tr_bbar, d) * (d_acc - d).max(0.0);
        run.end_eval = if last && self.growth_shortcut {
            Some(*ev)
        } else {
            None
        };
        run.d = d_acc;
        info.substeps += 1;
        if hit_fail {
            run.d_at_fail = Some(self.d_fail);
            run.failed = self.effects.failure;
            return true;
        }
        // Step 5.7: failure test.
        let (ks, kg) = self.kappas(d_acc);
        if self.effects.failure && ks.min(kg) < self.kappa2 {
            run.failed = true;
            return true;
        }
        false
    }

    /// Step 6 of §22.5 over the remaining time `tau_r`: the critical regime and its
    /// dissipation, and failure when D_fail is reached.
    fn critical_step(
        &self,
        tau_r: f64,
        f1: &Mat3,
        j_n: f64,
        theta_n: f64,
        l: &mut [f64],
        run: &mut Integration,
    ) {
        let (dd, fail_d) = self.critical_regime(tau_r, l, run.d);
        run.dissipated += self.critical_dissipation(f1, j_n, theta_n, run.d, dd);
        run.d = dd;
        if let Some(df) = fail_d {
            run.d_at_fail = Some(df);
            run.failed = self.effects.failure;
        }
    }

    /// Critical-damage regime (rule 9.1), integrated exactly over τ_r (§22.5 step 6).
    /// Advances `l`; returns the new D and, when D_fail is reached, the damage at failure.
    fn critical_regime(&self, tau_r: f64, l: &mut [f64], d0: f64) -> (f64, Option<f64>) {
        let v = self.v_max;
        let d_of = |tau: f64, l: &[f64]| -> f64 {
            self.bin_const
                .iter()
                .zip(l)
                .map(|(b, &lk)| {
                    let x = if b.active && lk > b.l_active {
                        (lk + v * tau).min(b.l_max.max(lk))
                    } else {
                        lk
                    };
                    b.w * x * x * x
                })
                .sum()
        };
        let advance = |tau: f64, l: &mut [f64]| {
            for (b, lk) in self.bin_const.iter().zip(l.iter_mut()) {
                if b.active && *lk > b.l_active {
                    *lk = (*lk + v * tau).min(b.l_max.max(*lk));
                }
            }
        };
        if d0 >= self.d_fail {
            return (d0, Some(d0));
        }
        let d_end = d_of(tau_r, l);
        if d_end < self.d_fail {
            advance(tau_r, l);
            return (self.damage_of(l), None);
        }
        // Bisection for D(l(τ_f)) = D_fail to 1e-12 relative.
        let (mut lo, mut hi) = (0.0, tau_r);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if d_of(mid, l) < self.d_fail {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo <= 1e-12 * hi {
                break;
            }
        }
        advance(hi, l);
        (self.damage_of(l), Some(self.d_fail))
    }

    /// Dissipation of the critical regime: the bracket at F_{n+1} times ΔD (§22.5 step 6).
    fn critical_dissipation(&self, f1: &Mat3, j_n: f64, theta_n: f64, d0: f64, d1: f64) -> f64 {
        let j = det(f1);
        let theta = self.theta_at(j, j_n, theta_n);
        let (_, eos, tr_bbar) = self.stress(f1, theta, d0, false);
        self.dissipation_rate(&eos, tr_bbar, d0) * (d1 - d0).max(0.0)
    }

    /// Fills the report's wave speed and stored energy (§22.5 step 9, §23.7).
    fn finish(&self, info: &mut StepInfo, j: f64, eos: &EosPoint, tr: f64, d: f64, failed: bool) {
        let rho = self.rho0 / j;
        let kt = eos.tangent_modulus;
        let c2 = if failed {
            if eos.pressure > 0.0 {
                j * self.kappa1 * kt / rho
            } else {
                0.0
            }
        } else {
            let kp = self.kappa_p(d, eos.pressure);
            let kg = self.kappa_g(d);
            (j * kp * kt + 4.0 / 3.0 * kg * self.g0 * (tr / 3.0) / j) / rho
        };
        info.wave_speed = c2.max(0.0).sqrt();
        info.stored_energy = self.stored_energy(eos, tr, d, failed) / self.rho0;
        info.pressure0 = eos.pressure;
    }
}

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

#![forbid(unsafe_code)]

mod degradation;
mod elastic;
mod granular;
mod growth;
mod integration;
mod report;
mod sampled;
mod tangent;
mod thermal;
mod update;

use std::f64::consts::PI;

pub use degradation::Degradation;
use growth::{BinColumns, BinConst};
use report::err;
pub use report::{Reliability, StepInfo, UpdateError, UpdateErrorKind};
pub use tangent::{isotropic_stiffness, StrainMeasure, TANGENT_STEP};
pub use thermal::THETA_FLOOR;

use crate::eos::Eos;
use crate::flaws::{build_bins, FlawBin};
use crate::layout::StateLayout;
use crate::params::{DamageModel, Effects, ParamError, Params};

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
    degradation: Degradation,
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
    /// Granular-flow constants when `granular_flow = 1` with damage on (EXTENSIONS_SPEC E1).
    granular: Option<granular::GranularConst>,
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
        let granular = layout
            .granular
            .map(|_| granular::GranularConst::new(&params));
        let sqrt_largest_flaw = bins
            .iter()
            .filter(|b| b.density > 0.0 && b.size > 0.0)
            .map(|b| b.size.sqrt())
            .fold(0.0, f64::max);
        let nu0 = params.poisson_ratio();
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
            degradation: Degradation::new(&params),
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
            granular,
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
        if let Some(i) = self.layout.granular {
            // b̄_e = I, J_GP = 1 (EXTENSIONS_SPEC E1.13).
            state[i..i + 3].fill(1.0);
            state[i + 6] = 1.0;
        }
        Ok(())
    }
}

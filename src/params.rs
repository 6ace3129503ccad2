//! Material parameters: the one table that declares every property (name, unit, presets,
//! admissible range, description), the typed [`Params`] built from it, and validation that
//! names the bad field and value.
//!
//! The flat property array (`props`) used by the C ABI, the UMAT entry points, `--set` and
//! parameter files is exactly [`PROPERTIES`] in order; [`Params::from_props`] and
//! [`Params::to_props`] convert between the two.
#![forbid(unsafe_code)]

use crate::numfmt::{plain, plain_sig};

/// How a property's value is interpreted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PropKind {
    /// A real number in the stated unit.
    Real,
    /// A whole number (stored as f64, must be integral).
    Integer,
    /// A 0/1 switch.
    Flag,
}

/// One entry of the property table.
#[derive(Clone, Copy, Debug)]
pub struct PropertyDef {
    /// snake_case name used everywhere (`--set`, parameter files, `tr_prop_name`).
    pub name: &'static str,
    /// SI unit ("-" for dimensionless).
    pub unit: &'static str,
    /// What the property is, with its symbol in the paper or spec.
    pub description: &'static str,
    /// Value in the `basalt` preset (paper Table 1 where it gives one).
    pub basalt: f64,
    /// Value in the `pyrex` preset (paper Table 1 where it gives one).
    pub pyrex: f64,
    /// Smallest admissible value.
    pub min: f64,
    /// Largest admissible value.
    pub max: f64,
    /// Whether `min` itself is admissible.
    pub min_inclusive: bool,
    /// Interpretation of the stored value.
    pub kind: PropKind,
    /// The switches that make it matter ([`Params::unused_properties`]).
    pub needs: Needs,
}

const INF: f64 = f64::INFINITY;

/// Which physics switches make a property matter (the rest of the time it is unused: setting
/// it changes nothing).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Needs {
    /// Every material.
    Always,
    /// Damage on (`damage_model` 1 or 2).
    Damage,
    /// Damage with the self-consistent interaction (`damage_model` 2).
    Interaction,
    /// Damage and failure on.
    Failure,
    /// The Mie-Grueneisen EOS.
    MieGruneisen,
    /// The Mie-Grueneisen EOS or heating (the thermal part of the EOS energy).
    Thermal,
    /// Heating on.
    Heating,
    /// Damage and granular flow on (`granular_flow = 1`).
    Granular,
}

impl Needs {
    /// Whether the switches `e` make the property matter.
    pub fn holds(self, e: &Effects) -> bool {
        let damage = e.damage != DamageModel::Off;
        let mie = e.eos == EosModel::MieGruneisen;
        match self {
            Needs::Always => true,
            Needs::Damage => damage,
            Needs::Interaction => e.damage == DamageModel::Interaction,
            Needs::Failure => damage && e.failure,
            Needs::MieGruneisen => mie,
            Needs::Thermal => mie || e.heating,
            Needs::Heating => e.heating,
            Needs::Granular => damage && e.granular,
        }
    }
}

/// Declares the property table once: per row the index constant, the name (also the name
/// of its getter), unit, basalt and pyrex preset values, admissible range (min, whether min
/// is admissible, max), kind, the switches that make it matter, and the description. From
/// it come [`idx`], [`PROPERTIES`] and the `f64` getters of the real-valued properties.
macro_rules! properties {
    ($($idx:ident $name:ident: $unit:literal, $basalt:expr, $pyrex:expr, $min:expr, $incl:expr,
       $max:expr, $kind:ident, $needs:ident, $desc:literal;)*) => {
        /// Index of each property in the flat array (same order as [`PROPERTIES`]).
        #[allow(missing_docs)]
        pub mod idx {
            #[allow(non_camel_case_types, clippy::upper_case_acronyms)]
            enum Row { $($idx),* }
            $(pub const $idx: usize = Row::$idx as usize;)*
            pub const COUNT: usize = [$(Row::$idx),*].len();
        }

        /// The property table: every property once, in flat-array order.
        pub const PROPERTIES: [PropertyDef; idx::COUNT] = [$(PropertyDef {
            name: stringify!($name),
            unit: $unit,
            description: $desc,
            basalt: $basalt,
            pyrex: $pyrex,
            min: $min,
            max: $max,
            min_inclusive: $incl,
            kind: PropKind::$kind,
            needs: Needs::$needs,
        }),*];

        impl Params {
            $(getter!($kind, $name, $idx, $unit, $desc);)*
        }
    };
}

/// The `f64` getter of a real-valued property (the others have typed getters).
macro_rules! getter {
    (Real, $name:ident, $idx:ident, $unit:literal, $desc:literal) => {
        #[doc = concat!("`", stringify!($name), "` \\[", $unit, "\\]: ", $desc, ".")]
        pub fn $name(&self) -> f64 {
            self.values[idx::$idx]
        }
    };
    ($kind:ident, $name:ident, $idx:ident, $unit:literal, $desc:literal) => {};
}

#[rustfmt::skip]
properties! {
    DENSITY density: "kg/m^3", 2874.0, 2230.0, 0.0, false, INF, Real, Always,
        "reference mass density rho0 (paper Table 1)";
    BULK_SOUND_SPEED bulk_sound_speed: "m/s", 4200.0, 4564.0, 0.0, false, INF, Real, Always,
        "Hugoniot intercept C0 of Us = C0 + S up; K0 = rho0 C0^2 (paper eq. 1)";
    HUGONIOT_SLOPE hugoniot_slope: "-", 0.71, 1.73, 0.0, true, INF, Real, MieGruneisen,
        "Hugoniot slope S of Us = C0 + S up (paper eq. 1)";
    GRUNEISEN_GAMMA gruneisen_gamma: "-", 0.42, 0.53, 0.0, true, INF, Real, Thermal,
        "Grueneisen parameter Gamma0, Gamma rho = Gamma0 rho0 (paper eqs. 1-2)";
    SHEAR_MODULUS shear_modulus: "Pa", 29.0e9, 27.0e9, 0.0, false, INF, Real, Always,
        "undamaged shear modulus G0 (paper Table 1)";
    SPECIFIC_HEAT specific_heat: "J/(kg K)", 840.0, 750.0, 0.0, false, INF, Real, Thermal,
        "specific heat c_v (paper Table 1)";
    REFERENCE_TEMPERATURE reference_temperature: "K", 295.0, 295.0, 0.0, false, INF, Real, Thermal,
        "reference temperature theta0 of the EOS energy E = c_v (theta - theta0) + e_c (spec 3.2)";
    INITIAL_TEMPERATURE initial_temperature: "K", 295.0, 295.0, 0.0, false, INF, Real, Heating,
        "temperature written by state initialisation (spec 22.2)";
    FRACTURE_TOUGHNESS fracture_toughness: "Pa m^0.5", 1.6e6, 0.78e6, 0.0, false, INF, Real, Damage,
        "mode-I fracture toughness K_IC (paper eq. 8)";
    FLAW_FRICTION flaw_friction: "-", 0.57, 0.4, 0.0, false, INF, Real, Damage,
        "crack-face friction coefficient mu (spec 8.2)";
    FLAW_ANGLE flaw_angle: "rad", 1.0444, 0.9757, 0.0, false, std::f64::consts::FRAC_PI_2, Real, Damage,
        "angle phi between the flaw normal and the most compressive direction (paper eq. 7)";
    GROWTH_EXPONENT growth_exponent: "-", 1.0, 1.0, 0.0, false, INF, Real, Damage,
        "crack-growth exponent gamma_c (paper eq. 8)";
    GROWTH_ALPHA growth_alpha: "-", 5.0, 1.0, 0.0, false, INF, Real, Damage,
        "crack-growth constant alpha_c; limiting speed C_R/alpha_c (paper eq. 8)";
    MIN_FLAW_SIZE min_flaw_size: "m", 1.0e-6, 1.0e-6, 0.0, false, INF, Real, Damage,
        "smallest flaw size s_min of the bounded Pareto distribution (paper eq. 11)";
    MAX_FLAW_SIZE max_flaw_size: "m", 1.0e-3, 75.0e-6, 0.0, false, INF, Real, Damage,
        "largest flaw size s_max of the bounded Pareto distribution (paper eq. 11)";
    PARETO_EXPONENT pareto_exponent: "-", 4.5, 3.0, 0.0, false, INF, Real, Damage,
        "power-law exponent alpha of the bounded Pareto distribution (paper eq. 11)";
    FLAW_DENSITY flaw_density: "1/m^3", 3.0e17, 5.0e12, 0.0, false, INF, Real, Damage,
        "total number density of flaws eta (paper eq. 3)";
    CRITICAL_DAMAGE critical_damage: "-", 0.1, 0.1, 0.0, false, INF, Real, Damage,
        "critical damage D_c above which flaws grow at the limiting speed (spec 9.1)";
    KAPPA1 kappa1: "-", 0.5, 0.5, 0.0, false, 1.0, Real, Damage,
        "floor kappa_1 of the bulk degradation in compression (paper eq. 6)";
    KAPPA2 kappa2: "-", 0.001, 0.001, 0.0, false, 1.0, Real, Failure,
        "failure threshold kappa_2 on min(kappa*, kappa_G) (spec 9.2)";
    EOS_MODEL eos_model: "-", 1.0, 1.0, 0.0, true, 1.0, Integer, Always,
        "equation of state: 0 linear P = K0 eta, 1 Mie-Grueneisen (paper eq. 1, spec 3)";
    DAMAGE_MODEL damage_model: "-", 2.0, 2.0, 0.0, true, 2.0, Integer, Always,
        "damage: 0 off, 1 wing cracks without interaction, 2 with self-consistent interaction (spec 7.4)";
    HEATING heating: "-", 1.0, 1.0, 0.0, true, 1.0, Flag, Always,
        "1: track temperature by isentropic heating (paper eq. 2, spec 23.1); 0: isothermal at theta0";
    FAILURE failure: "-", 1.0, 1.0, 0.0, true, 1.0, Flag, Damage,
        "1: tag failure when min(kappa*, kappa_G) < kappa2 and use the failed stress (paper eq. 9)";
    BIN_RULE bin_rule: "-", 1.0, 1.0, 0.0, true, 2.0, Integer, Damage,
        "flaw bins: 0 exact-mass uniform edges, 1 exact-mass logarithmic edges, 2 paper/PTR midpoint rule (spec 6)";
    NUM_BINS num_bins: "-", 20.0, 20.0, 1.0, true, 4096.0, Integer, Damage,
        "number of flaw bins N_b (spec 22.7)";
    DAMAGE_TOLERANCE damage_tolerance: "-", 1.0e-3, 1.0e-3, 0.0, false, INF, Real, Damage,
        "largest damage increment of one sub-step tol_D (spec 22.5; the default 1e-3 is chosen by the accuracy study, docs/accuracy.md, where spec 22.7 has 1e-4)";
    LENGTH_TOLERANCE length_tolerance: "-", 0.1, 0.1, 0.0, false, INF, Real, Damage,
        "largest relative wing-length increment of one sub-step tol_l (spec 22.5)";
    MAX_EVALUATIONS max_evaluations: "-", 1000.0, 1000.0, 1.0, true, 1.0e9, Integer, Damage,
        "cap N_max on growth-rate evaluations per increment (spec 22.5)";
    PLANE_STRAIN plane_strain: "-", 1.0, 1.0, 0.0, true, 1.0, Flag, Interaction,
        "1: plane-strain compliance in the self-consistent solve, 0: plane stress (spec 7.4)";
    INTEGRATOR integrator: "-", 1.0, 1.0, 0.0, true, 1.0, Integer, Damage,
        "damage integration: 0 adaptive explicit Euler (spec 22.5 as printed), 1 (the default, chosen by the accuracy study) the same with each wing stopped at its K_I = K_IC equilibrium inside a sub-step";
    VOIGT_ORDER voigt_order: "-", 0.0, 0.0, 0.0, true, 1.0, Integer, Always,
        "UMAT boundary only: shear order of STRAN, DSTRAN, STRESS and DDSDDE in umat_, 0 = 11, 22, 33, 12, 13, 23 (Abaqus), 1 = 11, 22, 33, 12, 23, 13; the model itself is independent of it";
    ABORT_ON_ERROR abort_on_error: "-", 0.0, 0.0, 0.0, true, 1.0, Flag, Always,
        "UMAT boundary only: on an error umat_/vumat_ 0 = return (stress and state untouched, PNEWDT lowered, status slot set), 1 = print the message and stop the process (the Abaqus XIT convention)";
    TANGENT tangent: "-", 0.0, 0.0, 0.0, true, 1.0, Integer, Always,
        "UMAT boundary only: DDSDDE of umat_, 0 = isotropic elastic tangent of the current (frozen) state, 1 = algorithmic tangent of the whole increment (central differences of the update in the six strain directions from the start-of-increment state, about 13 updates)";
    GRANULAR_FLOW granular_flow: "-", 0.0, 0.0, 0.0, true, 1.0, Flag, Damage,
        "1: material past D_c and failed material flows on a pressure-dependent granular cone with dilatancy and pore compaction (EXTENSIONS_SPEC E1.12-E1.13, docs/model.md), 0: a failed point carries the stress of paper eq. 9 exactly";
    GRANULAR_SLOPE granular_slope: "-", 0.585, 0.496, 0.0, false, INF, Real, Granular,
        "slope A of the granular cone r + A (z - B) <= 0, r = |dev tau|, z = tr(tau)/sqrt(3) (EXTENSIONS_SPEC E1.2); A = (sqrt(2)/3) 6 sin(phi)/(3 - sin(phi)), phi = atan(mu): basalt mu = 0.6 (Byerlee 1978, rock friction 200 MPa-1.7 GPa), Pyrex mu = 0.5 (EXTENSIONS_SPEC E1.14, between the seed's crack-face 0.4 and Chocron et al. 2010)";
    GRANULAR_COHESION granular_cohesion: "Pa", 0.0, 0.0, 0.0, true, INF, Real, Granular,
        "intercept B of the granular cone on the z axis (apex at p = B/sqrt(3), in tension); 0: comminuted material carries no tension, as paper eq. 9 (EXTENSIONS_SPEC E1.13-E1.14)";
    GRANULAR_DILATANCY granular_dilatancy: "-", 0.4, 0.4, 0.0, true, 1.0, Real, Granular,
        "dilatancy factor zeta of the flow direction n + zeta A I/sqrt(3): 0 no dilatancy, 1 associative (EXTENSIONS_SPEC E1.12; 0.3-0.5 per E1.14: associative flow over-predicts dilatancy)";
    GRANULAR_RELAXATION_TIME granular_relaxation_time: "s", 0.0, 0.0, 0.0, true, INF, Real, Granular,
        "relaxation time t_c of the Duvaut-Lions viscous granular flow and compaction (EXTENSIONS_SPEC E1.5); 0: rate independent (E1.14)";
    COMPACTION_START_PRESSURE compaction_start_pressure: "Pa", 0.3e9, 0.3e9, 0.0, false, INF, Real, Granular,
        "pressure P_e at which the crush curve reaches the distension alpha_e (EXTENSIONS_SPEC E1.8; 0.3 GPa per E1.14, an order of magnitude)";
    COMPACTION_FULL_PRESSURE compaction_full_pressure: "Pa", 4.0e9, 4.0e9, 0.0, false, INF, Real, Granular,
        "pressure P_c of full compaction (J_GP = 1), > compaction_start_pressure (EXTENSIONS_SPEC E1.8; 3-5 GPa per E1.14)";
    COMPACTION_DISTENSION compaction_distension: "-", 1.2, 1.2, 1.0, false, INF, Real, Granular,
        "distension alpha_e = J_GP on the crush curve at P_e (EXTENSIONS_SPEC E1.8; 1.2 per E1.14, below the random-packing bound 1/0.64)";
    FLAW_SAMPLING flaw_sampling: "-", 0.0, 0.0, 0.0, true, 1.0, Flag, Damage,
        "flaw bins per point: 0 the material's deterministic densities w_k, 1 each point draws its count in bin k from Poisson(w_k V), V the point's volume, and holds w'_k = n_k/V in its state (EXTENSIONS_SPEC E2.3; sizes s_k stay the bin's)";
}

/// Which equation of state gives the undamaged pressure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EosModel {
    /// P0 = K0 (1 - J): no stiffening, no thermal pressure.
    Linear,
    /// Mie–Grüneisen referenced to the Hugoniot (paper eq. 1 as corrected in spec 3.1).
    MieGruneisen,
}

/// Which damage physics is switched on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DamageModel {
    /// No flaws, no damage: a thermo-elastic material.
    Off,
    /// Wing cracks driven by the macroscopic principal stresses (spec 7.3).
    NoInteraction,
    /// Wing cracks driven by the self-consistent ellipse stress (spec 7.4).
    Interaction,
}

/// How the bounded-Pareto distribution is cut into bins (spec 6).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinRule {
    /// Exact-mass bins on uniform edges, eq. (6.7).
    ExactUniform,
    /// Exact-mass bins on logarithmic edges (spec 22.1 item 6), the default.
    ExactLogarithmic,
    /// The paper/PTR midpoint rule, eqs. (6.5)–(6.6).
    Midpoint,
}

/// The physics switches of one material.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Effects {
    /// Equation of state.
    pub eos: EosModel,
    /// Damage model.
    pub damage: DamageModel,
    /// Isentropic heating tracked in the state.
    pub heating: bool,
    /// Failure tagging and the failed-point stress of eq. (9).
    pub failure: bool,
    /// Granular flow of material past D_c and failed material (EXTENSIONS_SPEC E1); it acts
    /// only with damage on.
    pub granular: bool,
    /// Per-point flaw realisations (EXTENSIONS_SPEC §E2.3): bin densities in the state.
    pub flaw_sampling: bool,
}

/// A parameter that failed validation: the field, its value and the rule it broke.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct ParamError {
    /// Property name (or names, for a cross-field rule).
    pub field: String,
    /// The offending value.
    pub value: f64,
    /// Human-readable message naming the field and value.
    pub message: String,
}

impl ParamError {
    fn new(field: &str, value: f64, message: String) -> Self {
        ParamError {
            field: field.to_string(),
            value,
            message,
        }
    }
}

/// Validated material parameters in SI units (one field per row of [`PROPERTIES`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    values: [f64; idx::COUNT],
}

/// Index of a property by name.
pub fn property_index(name: &str) -> Option<usize> {
    PROPERTIES.iter().position(|p| p.name == name)
}

impl Params {
    /// A preset by name: `basalt` or `pyrex` (paper Table 1, theta0 = 295 K).
    pub fn preset(name: &str) -> Option<Params> {
        let pick: fn(&PropertyDef) -> f64 = match name.trim().to_ascii_lowercase().as_str() {
            "basalt" => |p| p.basalt,
            "pyrex" => |p| p.pyrex,
            _ => return None,
        };
        let mut values = [0.0; idx::COUNT];
        for (v, p) in values.iter_mut().zip(PROPERTIES.iter()) {
            *v = pick(p);
        }
        Some(Params { values })
    }

    /// Names of the presets [`Params::preset`] knows.
    pub const PRESETS: [&'static str; 2] = ["basalt", "pyrex"];

    /// Builds and validates parameters from the flat property array.
    pub fn from_props(props: &[f64]) -> Result<Params, ParamError> {
        if props.len() != idx::COUNT {
            return Err(ParamError::new(
                "props",
                props.len() as f64,
                format!("props must hold {} values, got {}", idx::COUNT, props.len()),
            ));
        }
        let mut values = [0.0; idx::COUNT];
        values.copy_from_slice(props);
        let p = Params { values };
        p.validate()?;
        Ok(p)
    }

    /// The flat property array.
    pub fn to_props(&self) -> [f64; idx::COUNT] {
        self.values
    }

    /// Value of a property by index.
    pub fn get(&self, i: usize) -> f64 {
        self.values[i]
    }

    /// Value of a property by name.
    pub fn get_by_name(&self, name: &str) -> Option<f64> {
        property_index(name).map(|i| self.values[i])
    }

    /// Sets a property by name and re-validates; on error `self` is unchanged.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
        let i = property_index(name)
            .ok_or_else(|| ParamError::new(name, value, format!("unknown property `{name}`")))?;
        let mut trial = self.clone();
        trial.values[i] = value;
        trial.validate()?;
        *self = trial;
        Ok(())
    }

    /// Sets a property without validation (for building up several changes; call
    /// [`Params::validate`] afterwards).
    pub fn set_unchecked(&mut self, i: usize, value: f64) {
        self.values[i] = value;
    }

    /// Checks every range of [`PROPERTIES`] and the cross-field rules of spec 23.8.
    pub fn validate(&self) -> Result<(), ParamError> {
        for (def, &v) in PROPERTIES.iter().zip(self.values.iter()) {
            if !v.is_finite() {
                return Err(ParamError::new(
                    def.name,
                    v,
                    format!("{} must be finite, got {}", def.name, plain(v)),
                ));
            }
            let below = if def.min_inclusive {
                v < def.min
            } else {
                v <= def.min
            };
            if below || v > def.max {
                let lo = if def.min_inclusive { ">=" } else { ">" };
                let msg = if def.max.is_finite() {
                    format!(
                        "{} must be {lo} {} and <= {}, got {}",
                        def.name,
                        plain(def.min),
                        plain(def.max),
                        plain(v)
                    )
                } else {
                    format!(
                        "{} must be {lo} {}, got {}",
                        def.name,
                        plain(def.min),
                        plain(v)
                    )
                };
                return Err(ParamError::new(def.name, v, msg));
            }
            if def.kind != PropKind::Real && v.fract() != 0.0 {
                return Err(ParamError::new(
                    def.name,
                    v,
                    format!("{} must be a whole number, got {}", def.name, plain(v)),
                ));
            }
        }
        // Spec 23.8: 0 < φ < π/2; the table's maximum is inclusive, the right angle is not
        // admissible.
        let phi = self.flaw_angle();
        if phi >= std::f64::consts::FRAC_PI_2 {
            return Err(ParamError::new(
                "flaw_angle",
                phi,
                format!(
                    "flaw_angle must be < pi/2 = {}, got {}",
                    plain(std::f64::consts::FRAC_PI_2),
                    plain(phi)
                ),
            ));
        }
        // Spec 22.1 items 1-3: the derived constants K0, ν0, a_p and a_G must be finite, or
        // every stress is NaN (K0 = ρ0 C0² overflows; ν0 rounds to 0.5 when G0 << K0).
        let k0 = self.bulk_modulus();
        if !k0.is_finite() {
            return Err(ParamError::new(
                "bulk_sound_speed",
                self.bulk_sound_speed(),
                format!(
                    "bulk modulus density * bulk_sound_speed^2 must be finite, got {} (density = {}, bulk_sound_speed = {})",
                    plain(k0),
                    plain(self.density()),
                    plain(self.bulk_sound_speed())
                ),
            ));
        }
        // The reference longitudinal wave speed ((K0 + 4G0/3)/ρ0)^½ bounds the host's time
        // step and every speed derived from it (c_s, C_R): it must be finite (ρ0 subnormal).
        let c_l = ((k0 + 4.0 / 3.0 * self.shear_modulus()) / self.density()).sqrt();
        if !c_l.is_finite() {
            return Err(ParamError::new(
                "density",
                self.density(),
                format!(
                    "density = {} gives a non-finite wave speed ((K0 + 4 G0/3)/density)^0.5 = {}",
                    plain(self.density()),
                    plain(c_l)
                ),
            ));
        }
        // The limiting crack speed C_R/α_c (C_R < c_l) must be finite too, or wings jump to
        // their caps in no time.
        if self.damage_model() != DamageModel::Off && !(c_l / self.growth_alpha()).is_finite() {
            return Err(ParamError::new(
                "growth_alpha",
                self.growth_alpha(),
                format!(
                    "growth_alpha = {} gives a non-finite limiting crack speed (wave speed / growth_alpha = {})",
                    plain(self.growth_alpha()),
                    plain(c_l / self.growth_alpha())
                ),
            ));
        }
        let nu0 = self.poisson_ratio();
        let (a_p, a_g) = self.degradation_slopes();
        if !(nu0.is_finite() && a_p.is_finite() && a_g.is_finite()) {
            return Err(ParamError::new(
                "shear_modulus",
                self.shear_modulus(),
                format!(
                    "shear_modulus = {} with bulk modulus {} gives a non-finite Poisson ratio or degradation slope (nu0 = {}, a_p = {}, a_G = {})",
                    plain(self.shear_modulus()),
                    plain(k0),
                    plain(nu0),
                    plain(a_p),
                    plain(a_g)
                ),
            ));
        }
        // Spec 23.8 cross-field rules.
        let (k1, k2) = (self.kappa1(), self.kappa2());
        if k2 >= k1 {
            return Err(ParamError::new(
                "kappa2",
                k2,
                format!("kappa2 must be < kappa1 = {}, got {}", plain(k1), plain(k2)),
            ));
        }
        if self.min_flaw_size() >= self.max_flaw_size() {
            return Err(ParamError::new(
                "min_flaw_size",
                self.min_flaw_size(),
                format!(
                    "min_flaw_size must be < max_flaw_size = {}, got {}",
                    plain(self.max_flaw_size()),
                    plain(self.min_flaw_size())
                ),
            ));
        }
        if self.effects().granular
            && self.damage_model() != DamageModel::Off
            && self.compaction_full_pressure() <= self.compaction_start_pressure()
        {
            return Err(ParamError::new(
                "compaction_full_pressure",
                self.compaction_full_pressure(),
                format!(
                    "compaction_full_pressure must be > compaction_start_pressure = {}, got {}",
                    plain(self.compaction_start_pressure()),
                    plain(self.compaction_full_pressure())
                ),
            ));
        }
        let d_fail = self.failure_damage();
        if self.damage_model() != DamageModel::Off && self.critical_damage() >= d_fail {
            return Err(ParamError::new(
                "critical_damage",
                self.critical_damage(),
                format!(
                    "critical_damage must be < the failure damage (1 - kappa2)/max(a_p, a_G) = {}, got {}",
                    plain_sig(d_fail, 6),
                    plain(self.critical_damage())
                ),
            ));
        }
        Ok(())
    }

    /// The physics switches.
    pub fn effects(&self) -> Effects {
        Effects {
            eos: self.eos_model(),
            damage: self.damage_model(),
            heating: self.values[idx::HEATING] != 0.0,
            failure: self.values[idx::FAILURE] != 0.0,
            granular: self.values[idx::GRANULAR_FLOW] != 0.0,
            flaw_sampling: self.values[idx::FLAW_SAMPLING] != 0.0
                && self.damage_model() != DamageModel::Off,
        }
    }

    /// Poisson ratio nu0 = (3K0 - 2G0)/(6K0 + 2G0) (spec 22.1 item 2).
    pub fn poisson_ratio(&self) -> f64 {
        let k0 = self.bulk_modulus();
        let g0 = self.shear_modulus();
        (3.0 * k0 - 2.0 * g0) / (6.0 * k0 + 2.0 * g0)
    }

    /// K0 = rho0 C0^2 (spec 22.1 item 1).
    pub fn bulk_modulus(&self) -> f64 {
        self.density() * self.bulk_sound_speed().powi(2)
    }

    /// Slopes (a_p, a_G) of kappa* = 1 - a_p D and kappa_G = 1 - a_G D (paper eqs. 4-5).
    pub fn degradation_slopes(&self) -> (f64, f64) {
        let nu = self.poisson_ratio();
        let a_p = 16.0 / 9.0 * (1.0 - nu * nu) / (1.0 - 2.0 * nu);
        let a_g = 32.0 / 45.0 * (1.0 - nu) * (5.0 - nu) / (2.0 - nu);
        (a_p, a_g)
    }

    /// D_fail = (1 - kappa2)/max(a_p, a_G) (spec 22.1 item 4).
    pub fn failure_damage(&self) -> f64 {
        let (a_p, a_g) = self.degradation_slopes();
        (1.0 - self.kappa2()) / a_p.max(a_g)
    }
}

impl Params {
    /// EOS switch.
    pub fn eos_model(&self) -> EosModel {
        if self.values[idx::EOS_MODEL] == 0.0 {
            EosModel::Linear
        } else {
            EosModel::MieGruneisen
        }
    }
    /// Damage switch.
    pub fn damage_model(&self) -> DamageModel {
        match self.values[idx::DAMAGE_MODEL] as i64 {
            0 => DamageModel::Off,
            1 => DamageModel::NoInteraction,
            _ => DamageModel::Interaction,
        }
    }
    /// Binning rule.
    pub fn bin_rule(&self) -> BinRule {
        match self.values[idx::BIN_RULE] as i64 {
            0 => BinRule::ExactUniform,
            1 => BinRule::ExactLogarithmic,
            _ => BinRule::Midpoint,
        }
    }
    /// N_b.
    pub fn num_bins(&self) -> usize {
        self.values[idx::NUM_BINS] as usize
    }
    /// N_max.
    pub fn max_evaluations(&self) -> u32 {
        self.values[idx::MAX_EVALUATIONS] as u32
    }
    /// Damage integrator: 0 explicit Euler (§22.5 as printed), 1 equilibrium-limited (the
    /// default).
    pub fn integrator(&self) -> u32 {
        self.values[idx::INTEGRATOR] as u32
    }
    /// Plane strain (true) or plane stress in the self-consistent solve.
    pub fn plane_strain(&self) -> bool {
        self.values[idx::PLANE_STRAIN] != 0.0
    }
    /// UMAT boundary: shear order of `umat_`'s tensors, 0 = 12, 13, 23 (Abaqus), 1 = 12, 23,
    /// 13. Not read by the model.
    pub fn voigt_order(&self) -> u32 {
        self.values[idx::VOIGT_ORDER] as u32
    }
    /// UMAT boundary: stop the process on an error of `umat_`/`vumat_` (the Abaqus XIT
    /// convention) instead of returning. Not read by the model.
    pub fn abort_on_error(&self) -> bool {
        self.values[idx::ABORT_ON_ERROR] != 0.0
    }
    /// UMAT boundary: `umat_`'s DDSDDE, 0 = elastic tangent of the current state, 1 =
    /// algorithmic tangent of the increment. Not read by the model.
    pub fn tangent(&self) -> u32 {
        self.values[idx::TANGENT] as u32
    }

    /// Names of the properties that the chosen switches make irrelevant (setting them
    /// changes nothing), sorted: the rows of [`PROPERTIES`] whose [`Needs`] do not hold.
    pub fn unused_properties(&self) -> Vec<&'static str> {
        let e = self.effects();
        let mut out: Vec<&'static str> = PROPERTIES
            .iter()
            .filter(|p| !p.needs.holds(&e))
            .map(|p| p.name)
            .collect();
        out.sort_unstable();
        out
    }
}

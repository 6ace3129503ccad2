//! Single-material-point driver with mixed boundary conditions (uniaxial stress, uniaxial
//! strain, hydrostatic, simple shear, user tables) and the flaw-density calibration of the
//! paper's section 3.2.
//!
//! Kinematics: the point is driven by a symmetric Hencky (log) strain ε, F = exp(ε) (for
//! simple shear, F = I + γ e1⊗e2). Each Voigt component of ε is either strain-rate
//! controlled or stress controlled; stress-controlled components are found by Newton
//! iteration with the state frozen at t_n (MODEL_SPEC §23.5).

use std::fmt;

use crate::material::{Material, Reliability, UpdateError};
use crate::params::{idx, ParamError, Params};
use crate::tensor::{Mat3, IDENTITY};

/// What one Voigt component (11, 22, 33, 12, 13, 23) of the driver is held to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Control {
    /// Prescribed Hencky strain rate [1/s] (tensor shear components for 12, 13, 23).
    StrainRate(f64),
    /// Prescribed Cauchy stress [Pa].
    Stress(f64),
}

/// A loading path.
#[derive(Clone, Debug, PartialEq)]
pub enum Path {
    /// Axial compression at `rate` with both lateral stresses held at zero.
    UniaxialStress,
    /// Axial compression at `rate` with the lateral strains held at zero.
    UniaxialStrain,
    /// Equal compressive strain rate on all three axes.
    Hydrostatic,
    /// F = I + γ e1⊗e2 with γ̇ = `rate`.
    SimpleShear,
    /// Per-component controls (Voigt order); the rate option is ignored.
    Table([Control; 6]),
}

impl Path {
    /// Parses `uniaxial-stress`, `uniaxial-strain`, `hydrostatic`, `simple-shear`.
    pub fn parse(name: &str) -> Option<Path> {
        match name {
            "uniaxial-stress" => Some(Path::UniaxialStress),
            "uniaxial-strain" => Some(Path::UniaxialStrain),
            "hydrostatic" => Some(Path::Hydrostatic),
            "simple-shear" => Some(Path::SimpleShear),
            _ => None,
        }
    }
}

/// Driver settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriverOptions {
    /// Strain rate magnitude [1/s] (compression for the axial paths).
    pub rate: f64,
    /// Strain increment per step [-]; dt = increment / rate.
    pub strain_increment: f64,
    /// Stop when the driving strain reaches this magnitude [-].
    pub max_strain: f64,
    /// Stop once the axial stress magnitude has fallen below this fraction of its peak.
    pub stop_fraction: f64,
    /// Keep every n-th step in the curve (1 = all).
    pub record_every: usize,
}

impl Default for DriverOptions {
    fn default() -> Self {
        DriverOptions {
            rate: 1.0,
            strain_increment: 2e-5,
            max_strain: 0.05,
            stop_fraction: 0.5,
            record_every: 1,
        }
    }
}

/// One recorded step of a driver run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurvePoint {
    /// Time [s].
    pub time: f64,
    /// Magnitude of the driving strain (axial Hencky strain, or γ) [-].
    pub strain: f64,
    /// Cauchy stress, Voigt 11, 22, 33, 12, 13, 23 [Pa].
    pub stress: [f64; 6],
    /// Damage [-] (0 with damage off).
    pub damage: f64,
    /// Temperature [K] (θ0 with heating off).
    pub temperature: f64,
}

/// Result of [`run_point`].
#[derive(Clone, Debug, PartialEq)]
pub struct PointResult {
    /// Magnitude of the peak axial compressive stress (−σ11 max) [Pa]; for simple shear the
    /// peak |σ12|.
    pub peak_stress_pa: f64,
    /// Driving strain at the peak [-].
    pub strain_at_peak: f64,
    /// Damage at the peak [-].
    pub damage_at_peak: f64,
    /// Damage at the end [-].
    pub final_damage: f64,
    /// Whether the point failed.
    pub failed: bool,
    /// Number of material updates called (Newton iterations included).
    pub updates: u64,
    /// Steps reported unreliable.
    pub unreliable_steps: u64,
    /// Recorded curve.
    pub curve: Vec<CurvePoint>,
}

/// A driver run that could not be completed.
#[derive(Clone, Debug, PartialEq)]
pub enum DriverError {
    /// Invalid option (names the option and value).
    Options(String),
    /// The material update failed.
    Update(UpdateError),
    /// Newton on the stress-controlled components did not converge.
    NoConvergence(String),
    /// Bad parameters (calibration).
    Params(ParamError),
}

impl fmt::Display for DriverError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DriverError::Options(s) | DriverError::NoConvergence(s) => f.write_str(s),
            DriverError::Update(e) => write!(f, "material update failed: {e}"),
            DriverError::Params(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for DriverError {}

/// Result of [`calibrate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Calibration {
    /// Flaw density that gives the target strength [1/m^3].
    pub flaw_density: f64,
    /// Strength reached with it [Pa].
    pub strength_pa: f64,
    /// Driver runs used.
    pub iterations: u32,
}

/// Runs one point along `path` (see the module docs).
pub fn run_point(m: &Material, path: &Path, opts: &DriverOptions) -> Result<PointResult, DriverError> {
    let _ = (m, path, opts, IDENTITY, Reliability::Reliable);
    let _: Option<Mat3> = None;
    Err(DriverError::Options("driver not yet implemented".into()))
}

/// Finds the flaw density that gives `target_strength` (peak uniaxial-stress compressive
/// strength, Pa) at `opts.rate`, holding every other parameter fixed (paper section 3.2).
pub fn calibrate(
    params: &Params,
    target_strength: f64,
    opts: &DriverOptions,
) -> Result<Calibration, DriverError> {
    let _ = (params, target_strength, opts, idx::FLAW_DENSITY);
    Err(DriverError::Options("calibration not yet implemented".into()))
}

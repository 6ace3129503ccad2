//! Single-material-point driver with mixed boundary conditions (uniaxial stress, uniaxial
//! strain, hydrostatic, simple shear, user tables) and the flaw-density calibration of the
//! paper's section 3.2.
//!
//! Kinematics: the point is driven by a symmetric Hencky (log) strain ε, F = exp(ε) (for
//! simple shear, F = I + γ e1⊗e2). Each Voigt component of ε is either strain-rate
//! controlled or stress controlled; stress-controlled components are found by Newton
//! iteration with the state frozen at t_n (MODEL_SPEC §23.5).
//!
//! Signs: every stress and strain the driver returns is tension positive (the library's
//! convention), so the compressive paths give negative strains and stresses; only
//! [`PointResult::peak_stress_pa`] is a magnitude (a strength).
#![forbid(unsafe_code)]

use std::fmt;

use crate::material::{Material, Reliability, UpdateError};
use crate::numfmt::{plain, plain_sig};
use crate::params::{idx, ParamError, Params};
use crate::tensor::{Mat3, IDENTITY};

/// What one Voigt component (11, 22, 33, 12, 13, 23) of the driver is held to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Control {
    /// Prescribed Hencky strain rate \[1/s\] (tensor shear components for 12, 13, 23).
    StrainRate(f64),
    /// Prescribed Cauchy stress \[Pa\].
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
    /// Triaxial compression: a hydrostatic ramp at `rate` up to the confining pressure, then
    /// the axial strain driven at `rate` (compressive) with both lateral stresses held at
    /// −`confinement` \[Pa, compression positive\]. The run does not stop at a stress drop:
    /// it goes on to `max_strain` (or to failure, where failed points carry no deviator).
    Triaxial {
        /// Confining pressure P ≥ 0 \[Pa\].
        confinement: f64,
    },
}

impl Path {
    /// Parses `uniaxial-stress`, `uniaxial-strain`, `hydrostatic`, `simple-shear`,
    /// `triaxial` (confinement 0).
    pub fn parse(name: &str) -> Option<Path> {
        match name {
            "triaxial" => Some(Path::Triaxial { confinement: 0.0 }),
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
    /// Strain rate magnitude \[1/s\] (compression for the axial paths).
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
            // Uniaxial stress at 1e-2 to 1e3 1/s, 20 bins: within 0.9 % of the peak at 2.5e-7
            // steps (basalt 1e-2 1/s, the slowest to converge; 0.1–0.35 % elsewhere), where
            // 2e-5 is up to 2.7 % off. The stress controls are solved with the state frozen
            // at t_n (§23.5), and at quasi-static rates the lateral strains lag damage that
            // reaches its K_I = K_IC equilibrium within a small part of the step.
            strain_increment: 2e-6,
            max_strain: 0.05,
            stop_fraction: 0.5,
            record_every: 1,
        }
    }
}

/// One recorded step of a driver run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurvePoint {
    /// Time \[s\].
    pub time: f64,
    /// Driving strain, tension positive [-]: the axial Hencky strain ε11 for the axial and
    /// hydrostatic paths (negative in compression), γ for simple shear, the normal component
    /// of largest magnitude for a table path.
    pub strain: f64,
    /// Cauchy stress, Voigt 11, 22, 33, 12, 13, 23 \[Pa\].
    pub stress: [f64; 6],
    /// Damage [-] (0 with damage off).
    pub damage: f64,
    /// Temperature \[K\] (θ0 with heating off).
    pub temperature: f64,
}

/// Result of [`run_point`].
#[derive(Clone, Debug, PartialEq)]
pub struct PointResult {
    /// Magnitude of the peak axial compressive stress (−σ11 max) \[Pa\]; for simple shear the
    /// peak |σ12|, for triaxial compression the peak differential stress σ22 − σ11 (after the
    /// hydrostatic ramp). The largest value along the path: a strength only when [`Self::peaked`].
    pub peak_stress_pa: f64,
    /// Cauchy stress at the peak, Voigt order, tension positive \[Pa\].
    pub stress_at_peak: [f64; 6],
    /// Driving strain at the peak, tension positive (as [`CurvePoint::strain`]) [-].
    pub strain_at_peak: f64,
    /// Whether the stress magnitude reached an interior maximum and fell after it (by more
    /// than [`PEAK_DROP`] of the peak); false when it rose to the end of the path, so that
    /// `peak_stress_pa` is its last value, not a strength.
    pub peaked: bool,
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
    /// Steps whose stress controls were missed by more than 1e-4 of the largest stress
    /// (the response jumped across the controlled value, e.g. on entering the critical
    /// regime).
    pub control_misses: u64,
    /// Largest residual of a stress-controlled component over the run \[Pa\].
    pub max_control_residual_pa: f64,
    /// Cauchy stress at the end of the run, Voigt order, tension positive \[Pa\].
    pub final_stress: [f64; 6],
    /// Recorded curve.
    pub curve: Vec<CurvePoint>,
}

impl PointResult {
    /// Von Mises equivalent (3/2 s:s)^½ of the final stress \[Pa\].
    pub fn final_deviatoric_stress_pa(&self) -> f64 {
        von_mises(&self.final_stress)
    }

    /// Pressure −tr σ/3 of the final stress, compression positive \[Pa\].
    pub fn final_pressure_pa(&self) -> f64 {
        let s = &self.final_stress;
        -(s[0] + s[1] + s[2]) / 3.0
    }
}

/// Von Mises equivalent stress (3/2 s:s)^½ of a Cauchy stress (Voigt, tensor shears) \[Pa\].
pub fn von_mises(s: &[f64; 6]) -> f64 {
    let m = (s[0] + s[1] + s[2]) / 3.0;
    let (a, b, c) = (s[0] - m, s[1] - m, s[2] - m);
    (1.5 * (a * a + b * b + c * c + 2.0 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5]))).sqrt()
}

/// The fall after the largest stress magnitude, relative to it, that makes it a peak
/// ([`PointResult::peaked`]): well above the stress controls' tolerance (1e-7 of the largest
/// stress) and the round-off of a monotonic path.
pub const PEAK_DROP: f64 = 1e-3;

/// The relative strength error at which [`calibrate`] stops.
pub const CALIBRATION_TOLERANCE: f64 = 1e-3;

/// Decades of flaw density that [`calibrate`] searches on either side of the given one.
pub const CALIBRATION_DECADES: i32 = 12;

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
    /// The calibration target lies outside the strengths the flaw density can reach: the
    /// weakest and the strongest peaked responses found, as (flaw density \[1/m^3\],
    /// strength \[Pa\]).
    OutOfRange {
        /// The target strength \[Pa\].
        target_pa: f64,
        /// The strain rate \[1/s\].
        rate: f64,
        /// (flaw density, strength) at the dense end of the range.
        weakest: (f64, f64),
        /// (flaw density, strength) at the sparse end of the range.
        strongest: (f64, f64),
    },
}

impl fmt::Display for DriverError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DriverError::Options(s) | DriverError::NoConvergence(s) => f.write_str(s),
            DriverError::Update(e) => write!(f, "material update failed: {e}"),
            DriverError::Params(e) => write!(f, "{e}"),
            DriverError::OutOfRange {
                target_pa,
                rate,
                weakest,
                strongest,
            } => write!(
                f,
                "target strength {} Pa is outside what the flaw density can reach at {} 1/s: \
                 from {} Pa (flaw_density = {} 1/m^3) to {} Pa (flaw_density = {} 1/m^3)",
                plain(*target_pa),
                plain(*rate),
                plain_sig(weakest.1, 4),
                plain_sig(weakest.0, 4),
                plain_sig(strongest.1, 4),
                plain_sig(strongest.0, 4)
            ),
        }
    }
}

impl std::error::Error for DriverError {}

/// Result of [`calibrate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Calibration {
    /// Flaw density that gives the target strength \[1/m^3\].
    pub flaw_density: f64,
    /// Strength reached with it \[Pa\].
    pub strength_pa: f64,
    /// Driver runs used.
    pub iterations: u32,
}

/// The per-component controls of a path at driving rate `rate`.
fn controls(path: &Path, rate: f64) -> [Control; 6] {
    use Control::{StrainRate, Stress};
    match path {
        Path::UniaxialStress => [
            StrainRate(-rate),
            Stress(0.0),
            Stress(0.0),
            StrainRate(0.0),
            StrainRate(0.0),
            StrainRate(0.0),
        ],
        Path::UniaxialStrain => [
            StrainRate(-rate),
            StrainRate(0.0),
            StrainRate(0.0),
            StrainRate(0.0),
            StrainRate(0.0),
            StrainRate(0.0),
        ],
        Path::Hydrostatic => [
            StrainRate(-rate),
            StrainRate(-rate),
            StrainRate(-rate),
            StrainRate(0.0),
            StrainRate(0.0),
            StrainRate(0.0),
        ],
        Path::SimpleShear => [StrainRate(0.0); 6],
        Path::Table(c) => *c,
        Path::Triaxial { confinement } => [
            StrainRate(-rate),
            Stress(-confinement),
            Stress(-confinement),
            StrainRate(0.0),
            StrainRate(0.0),
            StrainRate(0.0),
        ],
    }
}

/// F = exp(ε) for a symmetric Hencky strain in Voigt form (tensor shears).
pub fn stretch_from_log_strain(e: &[f64; 6]) -> Mat3 {
    if e[3] == 0.0 && e[4] == 0.0 && e[5] == 0.0 {
        return [
            e[0].exp(),
            0.0,
            0.0,
            0.0,
            e[1].exp(),
            0.0,
            0.0,
            0.0,
            e[2].exp(),
        ];
    }
    let m = nalgebra::Matrix3::new(e[0], e[3], e[4], e[3], e[1], e[5], e[4], e[5], e[2]);
    let eig = m.symmetric_eigen();
    let q = eig.eigenvectors;
    let l = eig.eigenvalues.map(f64::exp);
    let f = q * nalgebra::Matrix3::from_diagonal(&l) * q.transpose();
    let mut out = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            out[3 * i + j] = f[(i, j)];
        }
    }
    out
}

fn simple_shear(gamma: f64) -> Mat3 {
    let mut f = IDENTITY;
    f[1] = gamma;
    f
}

/// Solves the small dense system a x = b (n ≤ 6) by Gaussian elimination with pivoting.
fn solve_small(a: &mut [[f64; 6]; 6], b: &mut [f64; 6], n: usize) -> bool {
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .unwrap();
        if a[p][c] == 0.0 || !a[p][c].is_finite() {
            return false;
        }
        a.swap(c, p);
        b.swap(c, p);
        for r in c + 1..n {
            let f = a[r][c] / a[c][c];
            let pivot_row = a[c];
            for (x, &p) in a[r][c..n].iter_mut().zip(&pivot_row[c..n]) {
                *x -= f * p;
            }
            b[r] -= f * b[c];
        }
    }
    for r in (0..n).rev() {
        let mut s = b[r];
        for k in r + 1..n {
            s -= a[r][k] * b[k];
        }
        b[r] = s / a[r][r];
    }
    true
}

/// Runs one point along `path` (see the module docs).
pub fn run_point(
    m: &Material,
    path: &Path,
    opts: &DriverOptions,
) -> Result<PointResult, DriverError> {
    run_point_from(m, path, opts, |s| m.init_state(s))
}

/// [`run_point`] for a point with its own flaw realisation: the state from
/// [`Material::init_state_sampled`] with `volume` \[m^3\] and `seed` (`flaw_sampling` = 1,
/// EXTENSIONS_SPEC §E2.3).
pub fn run_point_sampled(
    m: &Material,
    path: &Path,
    opts: &DriverOptions,
    volume: f64,
    seed: u64,
) -> Result<PointResult, DriverError> {
    run_point_from(m, path, opts, |s| m.init_state_sampled(s, volume, seed))
}

/// [`run_point`] from the state that `init` writes.
fn run_point_from(
    m: &Material,
    path: &Path,
    opts: &DriverOptions,
    init: impl FnOnce(&mut [f64]) -> Result<(), UpdateError>,
) -> Result<PointResult, DriverError> {
    let check = |name: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(DriverError::Options(format!(
                "{name} must be finite and > 0, got {}",
                plain(v)
            )))
        }
    };
    check("rate", opts.rate)?;
    check("strain_increment", opts.strain_increment)?;
    check("max_strain", opts.max_strain)?;
    let triaxial = match *path {
        Path::Triaxial { confinement } => {
            if !(confinement.is_finite() && confinement >= 0.0) {
                return Err(DriverError::Options(format!(
                    "confinement must be finite and >= 0 (Pa, compression positive), got {}",
                    plain(confinement)
                )));
            }
            Some(confinement)
        }
        _ => None,
    };
    if !(0.0..1.0).contains(&opts.stop_fraction) {
        return Err(DriverError::Options(format!(
            "stop_fraction must be in [0, 1), got {}",
            plain(opts.stop_fraction)
        )));
    }
    let ctl = controls(path, opts.rate);
    let shear = matches!(path, Path::SimpleShear);
    let drive_rate = if shear {
        opts.rate
    } else {
        ctl.iter()
            .map(|c| match c {
                Control::StrainRate(r) => r.abs(),
                Control::Stress(_) => 0.0,
            })
            .fold(0.0, f64::max)
    };
    if drive_rate <= 0.0 {
        return Err(DriverError::Options(
            "the path must prescribe at least one non-zero strain rate".into(),
        ));
    }
    let dt = opts.strain_increment / drive_rate;
    let unknown: Vec<usize> = (0..6)
        .filter(|&i| matches!(ctl[i], Control::Stress(_)))
        .collect();
    let lay = m.layout();
    let mut state = vec![0.0; m.state_len()];
    init(&mut state).map_err(DriverError::Update)?;
    let mut trial = state.clone();
    let mut eps = [0.0f64; 6];
    let mut eps_prev = eps;
    let mut f_old = IDENTITY;
    let mut res = PointResult {
        peak_stress_pa: 0.0,
        stress_at_peak: [0.0; 6],
        strain_at_peak: 0.0,
        peaked: false,
        damage_at_peak: 0.0,
        final_damage: 0.0,
        failed: false,
        updates: 0,
        unreliable_steps: 0,
        control_misses: 0,
        max_control_residual_pa: 0.0,
        final_stress: [0.0; 6],
        curve: Vec::new(),
    };
    let read = |st: &[f64], off: Option<usize>, default: f64| off.map_or(default, |i| st[i]);
    let theta0 = m.params().reference_temperature();
    let mut time = 0.0;
    let mut step: usize = 0;
    let max_steps = (opts.max_strain / opts.strain_increment).ceil() as usize + 1;
    // The strength measure: |σ12| in shear, the differential stress σ22 − σ11 in triaxial
    // compression, −σ11 otherwise.
    let axial = |s: &[f64; 6]| {
        if shear {
            s[3].abs()
        } else if triaxial.is_some() {
            s[1] - s[0]
        } else {
            -s[0]
        }
    };
    // A granular material keeps a deviator after failure: its run goes on.
    let granular = m.effects().granular && lay.granular.is_some();
    let sc = StepContext {
        m,
        ctl: &ctl,
        unknown: &unknown,
        shear,
        rate: opts.rate,
        granular,
    };
    // Triaxial: first the hydrostatic ramp to the confinement (no stress controls).
    let ramp_ctl = controls(&Path::Hydrostatic, opts.rate);
    let ramp = StepContext {
        ctl: &ramp_ctl,
        unknown: &[],
        ..sc
    };
    let mut ramping = triaxial.is_some_and(|p| p > 0.0);
    // Driver sub-division level: a step reported unreliable is redone in 2^level pieces.
    let mut level = 0u32;
    let mut done = 0u32; // pieces done at this level
    while step < max_steps {
        let pieces = 1u32 << level;
        let h = dt / pieces as f64;
        let out = if ramping { &ramp } else { &sc }.solve(
            h,
            time + h,
            &eps,
            &eps_prev,
            &f_old,
            &state,
            &mut trial,
            &mut res,
        );
        let (e_new, sig, info, f1) = match out {
            Ok(v) => v,
            Err(e) if level < 20 && !matches!(e, DriverError::Options(_)) => {
                // Cut the step (the update asked for it, or Newton left the admissible set).
                level += 1;
                done *= 2;
                continue;
            }
            Err(e) => return Err(e),
        };
        if info.reliability == Reliability::Unreliable && level < 20 {
            res.unreliable_steps += 1;
            let cut = (1.0 / info.pnewdt.max(0.1)).log2().ceil().max(1.0) as u32;
            level += cut;
            done <<= cut;
            continue;
        }
        // Accept the piece.
        state.copy_from_slice(&trial);
        eps_prev = eps;
        eps = e_new;
        f_old = f1;
        time += h;
        done += 1;
        if done == pieces {
            // A whole driver step is complete: coarsen again.
            step += 1;
            level = 0;
            done = 0;
        } else if done % 2 == 0 && level > 0 {
            level -= 1;
            done /= 2;
        }
        // The driving strain, signed: the normal component of largest magnitude.
        let strain = if shear {
            opts.rate * time
        } else {
            eps.iter()
                .take(3)
                .fold(0.0f64, |a, &v| if v.abs() > a.abs() { v } else { a })
        };
        let damage = read(&state, lay.damage, 0.0);
        let failed = read(&state, lay.failed, 0.0) != 0.0;
        res.final_stress = sig;
        if ramping {
            ramping = -sig[1] < triaxial.unwrap_or(0.0);
            res.final_damage = damage;
            res.failed = failed;
            if failed && !granular {
                break;
            }
            continue;
        }
        let a = axial(&sig);
        if a > res.peak_stress_pa {
            res.peak_stress_pa = a;
            res.stress_at_peak = sig;
            res.strain_at_peak = strain;
            res.damage_at_peak = damage;
        }
        res.peaked = a < (1.0 - PEAK_DROP) * res.peak_stress_pa;
        if (done == 0 && step % opts.record_every.max(1) == 0) || failed {
            res.curve.push(CurvePoint {
                time,
                strain,
                stress: sig,
                damage,
                temperature: read(&state, lay.temperature, theta0),
            });
        }
        res.final_damage = damage;
        res.failed = failed;
        let dropped = triaxial.is_none()
            && res.peak_stress_pa > 0.0
            && a < opts.stop_fraction * res.peak_stress_pa;
        if (failed && !granular) || dropped {
            break;
        }
    }
    Ok(res)
}

/// What one driver step needs to know about the path.
struct StepContext<'a> {
    m: &'a Material,
    ctl: &'a [Control; 6],
    unknown: &'a [usize],
    shear: bool,
    rate: f64,
    /// Granular flow on: a failed point still carries a deviator, so the controls still hold.
    granular: bool,
}

type StepOut = ([f64; 6], [f64; 6], crate::material::StepInfo, Mat3);

impl StepContext<'_> {
    /// One increment of length `dt` ending at `time`: advances the strain-controlled
    /// components and solves for the stress-controlled ones by Newton with a finite-difference
    /// Jacobian, the state frozen at t_n (§23.5). Leaves the end state in `trial`.
    #[allow(clippy::too_many_arguments)]
    fn solve(
        &self,
        dt: f64,
        time: f64,
        eps: &[f64; 6],
        eps_prev: &[f64; 6],
        f_old: &Mat3,
        state: &[f64],
        trial: &mut [f64],
        res: &mut PointResult,
    ) -> Result<StepOut, DriverError> {
        let (m, ctl, unknown) = (self.m, self.ctl, self.unknown);
        let nu = unknown.len();
        let mut e_new = *eps;
        for i in 0..6 {
            e_new[i] = match ctl[i] {
                Control::StrainRate(r) => eps[i] + r * dt,
                // Start from the previous increment's rate of change (bounded).
                Control::Stress(_) => eps[i] + (eps[i] - eps_prev[i]).clamp(-1e-3, 1e-3),
            };
        }
        let eval = |e: &[f64; 6], trial: &mut [f64], sig: &mut [f64; 6], res: &mut PointResult| {
            trial.copy_from_slice(state);
            res.updates += 1;
            let f1 = if self.shear {
                simple_shear(self.rate * time)
            } else {
                stretch_from_log_strain(e)
            };
            m.update(dt, f_old, &f1, sig, trial)
                .map(|info| (info, f1))
                .map_err(DriverError::Update)
        };
        let mut sig = [0.0; 6];
        let (mut info, mut f1) = eval(&e_new, trial, &mut sig, res)?;
        let stop = |info: &crate::material::StepInfo| info.failed_now && !self.granular;
        if nu == 0 || stop(&info) {
            // A point that fails carries only the hydrostatic stress of eq. (9): the stress
            // controls can no longer be met, so the run ends with this step.
            return Ok((e_new, sig, info, f1));
        }
        let resid = |s: &[f64; 6]| -> [f64; 6] {
            let mut r = [0.0; 6];
            for (k, &i) in unknown.iter().enumerate() {
                if let Control::Stress(target) = ctl[i] {
                    r[k] = s[i] - target;
                }
            }
            r
        };
        let norm = |r: &[f64; 6]| r[..nu].iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let scale = sig.iter().fold(0.0f64, |a, &v| a.max(v.abs())).max(1e6);
        // Converged at 1e-7 of the largest stress; the adaptive damage sub-stepping makes the
        // response piecewise smooth, so a stalled iteration is accepted, and counted when it
        // misses by more than 1e-4.
        let (tol, tol_stall) = (1e-7 * scale, 1e-4 * scale);
        let mut r = resid(&sig);
        let mut best = (norm(&r), e_new);
        let mut iter = 0;
        while norm(&r) > tol && !stop(&info) {
            iter += 1;
            if iter > 12 {
                e_new = best.1;
                let out = eval(&e_new, trial, &mut sig, res)?;
                info = out.0;
                f1 = out.1;
                if best.0 > tol_stall {
                    res.control_misses += 1;
                }
                res.max_control_residual_pa = res.max_control_residual_pa.max(best.0);
                break;
            }
            let mut jac = [[0.0f64; 6]; 6];
            let h = 1e-6;
            for (c, &i) in unknown.iter().enumerate() {
                let mut ep = e_new;
                ep[i] += h;
                let mut sp = [0.0; 6];
                eval(&ep, trial, &mut sp, res)?;
                let rp = resid(&sp);
                for k in 0..nu {
                    jac[k][c] = (rp[k] - r[k]) / h;
                }
            }
            let mut dx = [0.0; 6];
            for k in 0..nu {
                dx[k] = -r[k];
            }
            if !solve_small(&mut jac, &mut dx, nu) {
                // Fall back to the undamaged isotropic stiffness (a chord step).
                let g = m.params().shear_modulus();
                let k = m.eos().k0();
                for (kk, &i) in unknown.iter().enumerate() {
                    let d = if i < 3 { k + 4.0 / 3.0 * g } else { 2.0 * g };
                    dx[kk] = -r[kk] / d;
                }
            }
            // Bounded Newton step: strains move by at most 1e-3 per iteration.
            let big = dx[..nu].iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let damp = if big > 1e-3 { 1e-3 / big } else { 1.0 };
            for (k, &i) in unknown.iter().enumerate() {
                e_new[i] += damp * dx[k];
            }
            let out = eval(&e_new, trial, &mut sig, res)?;
            info = out.0;
            f1 = out.1;
            r = resid(&sig);
            if norm(&r) < best.0 {
                best = (norm(&r), e_new);
            }
        }
        Ok((e_new, sig, info, f1))
    }
}

/// Finds the flaw density that gives `target_strength` (peak uniaxial-stress compressive
/// strength, Pa) at `opts.rate`, holding every other parameter fixed (paper section 3.2).
///
/// Strength falls with flaw density while the flaws can grow: the search steps by decades
/// from the given density η0 (at most [`CALIBRATION_DECADES`] each way) until a decade
/// brackets the target, and refines by bisection on log(density) to
/// [`CALIBRATION_TOLERANCE`] relative strength.
/// Only responses that peaked ([`PointResult::peaked`]) count as strengths, and the range
/// ends where the strength stops changing monotonically: towards low densities the path no
/// longer peaks within `opts.max_strain`; towards high ones the flaws' spacing η^(-1/3)
/// falls below their size and their wings cannot grow (MODEL_SPEC §6's wing-length cap), so
/// the strength rises again. A target outside the range gives [`DriverError::OutOfRange`]
/// with both ends.
pub fn calibrate(
    params: &Params,
    target_strength: f64,
    opts: &DriverOptions,
) -> Result<Calibration, DriverError> {
    if !(target_strength.is_finite() && target_strength > 0.0) {
        return Err(DriverError::Options(format!(
            "target_strength must be finite and > 0, got {}",
            plain(target_strength)
        )));
    }
    let eta0 = params.flaw_density();
    if eta0.is_nan() || eta0 <= 0.0 {
        return Err(DriverError::Options(format!(
            "flaw_density must be > 0 to calibrate, got {}",
            plain(eta0)
        )));
    }
    let mut iterations = 0u32;
    let mut strength = |eta: f64| -> Result<(f64, bool), DriverError> {
        iterations += 1;
        let mut p = params.clone();
        p.set_unchecked(idx::FLAW_DENSITY, eta);
        let m = Material::new(p).map_err(DriverError::Params)?;
        let r = run_point(&m, &Path::UniaxialStress, opts)?;
        Ok((r.peak_stress_pa, r.peaked))
    };
    let n = CALIBRATION_DECADES;
    let eta = |k: i32| eta0 * 10f64.powi(k);
    // Decade k's (strength, peaked), evaluated once.
    let mut table: Vec<Option<(f64, bool)>> = vec![None; (2 * n + 1) as usize];
    let mut at = |k: i32| -> Result<(f64, bool), DriverError> {
        let slot = &mut table[(k + n) as usize];
        if let Some(v) = *slot {
            return Ok(v);
        }
        let v = strength(eta(k))?;
        *slot = Some(v);
        Ok(v)
    };
    // Start from the nearest decade that peaked.
    let mut k0 = None;
    for d in 0..=n {
        for k in [d, -d] {
            if k0.is_none() && at(k)?.1 {
                k0 = Some(k);
            }
        }
        if k0.is_some() {
            break;
        }
    }
    let Some(k0) = k0 else {
        return Err(DriverError::Options(format!(
            "no flaw density from {} to {} 1/m^3 gives a peaked uniaxial-stress response \
             within max_strain = {}",
            plain_sig(eta(-n), 4),
            plain_sig(eta(n), 4),
            plain(opts.max_strain)
        )));
    };
    // The last decade from k0 in direction `dir` (−1: towards strong, +1: towards weak)
    // along which the response peaks and the strength moves monotonically, stopping early at
    // the first decade that passes `target` (if given).
    type Probe<'a> = dyn FnMut(i32) -> Result<(f64, bool), DriverError> + 'a;
    let walk = |at: &mut Probe, dir: i32, target: Option<f64>| -> Result<i32, DriverError> {
        let mut k = k0;
        loop {
            let s = at(k)?.0;
            if let Some(t) = target {
                if (dir < 0 && s >= t) || (dir > 0 && s <= t) {
                    return Ok(k);
                }
            }
            let next = k + dir;
            if next.abs() > n {
                return Ok(k);
            }
            let (s_next, peaked) = at(next)?;
            let monotone = if dir < 0 { s_next > s } else { s_next < s };
            if !(peaked && monotone) {
                return Ok(k);
            }
            k = next;
        }
    };
    let s0 = at(k0)?.0;
    let dir = if s0 < target_strength { -1 } else { 1 };
    let k = walk(&mut at, dir, Some(target_strength))?;
    let s_k = at(k)?.0;
    let inside = if dir < 0 {
        s_k >= target_strength
    } else {
        s_k <= target_strength
    };
    if !inside {
        let other = walk(&mut at, -dir, None)?;
        let (weak, strong) = if dir < 0 { (other, k) } else { (k, other) };
        return Err(DriverError::OutOfRange {
            target_pa: target_strength,
            rate: opts.rate,
            weakest: (eta(weak), at(weak)?.0),
            strongest: (eta(strong), at(strong)?.0),
        });
    }
    // [lo, hi]: strength(lo) >= target >= strength(hi).
    let (k_lo, k_hi) = if k == k0 {
        (k, k)
    } else if dir < 0 {
        (k, k + 1)
    } else {
        (k - 1, k)
    };
    let (mut lo, s_lo) = (eta(k_lo), at(k_lo)?.0);
    let (mut hi, s_hi) = (eta(k_hi), at(k_hi)?.0);
    let (mut best, mut s_best) = if (s_lo - target_strength).abs() < (s_hi - target_strength).abs()
    {
        (lo, s_lo)
    } else {
        (hi, s_hi)
    };
    for _ in 0..60 {
        if (s_best - target_strength).abs() <= CALIBRATION_TOLERANCE * target_strength || lo == hi {
            break;
        }
        let mid = (lo.ln() + 0.5 * (hi.ln() - lo.ln())).exp();
        let (s, _) = strength(mid)?;
        if s > target_strength {
            lo = mid;
        } else {
            hi = mid;
        }
        best = mid;
        s_best = s;
    }
    Ok(Calibration {
        flaw_density: best,
        strength_pa: s_best,
        iterations,
    })
}

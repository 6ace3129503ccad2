//! What an update reports: the step report of a successful increment (MODEL_SPEC §22.4)
//! and the error of one that could not be performed (§22.6), and the checks of the
//! end-of-increment values that decide between them.
#![forbid(unsafe_code)]

use crate::numfmt::plain;
use crate::tensor::Voigt;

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

impl StepInfo {
    /// A reliable report with no sub-steps, evaluations or energies and the step-cut factor
    /// `pnewdt` (the start of every update's report with 1; NaN marks a point a batch did not
    /// update).
    pub const fn empty(pnewdt: f64) -> StepInfo {
        StepInfo {
            reliability: Reliability::Reliable,
            pnewdt,
            wave_speed: 0.0,
            dissipated_energy: 0.0,
            stored_energy: 0.0,
            substeps: 0,
            evaluations: 0,
            failed_now: false,
            pressure0: 0.0,
        }
    }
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
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct UpdateError {
    /// Category.
    pub kind: UpdateErrorKind,
    /// Message naming the quantity and value.
    pub message: String,
    /// Suggested time-step ratio: 0.5, or 1 for malformed arguments.
    pub pnewdt: f64,
}

pub(super) fn err(kind: UpdateErrorKind, message: String) -> UpdateError {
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
pub(super) fn first_where(v: &[f64], bad: impl Fn(f64) -> bool) -> Option<usize> {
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
pub(super) fn check_finite_output(sig: &Voigt, named: &[(&str, f64)]) -> Result<(), UpdateError> {
    if let Some(k) = sig.iter().position(|v| !v.is_finite()) {
        return Err(err(
            UpdateErrorKind::NonPhysical,
            format!(
                "stress component {k} is not finite ({}): the deformation is beyond the range the model can represent",
                plain(sig[k])
            ),
        ));
    }
    if let Some((name, v)) = named.iter().find(|(_, v)| !v.is_finite()) {
        return Err(err(
            UpdateErrorKind::NonPhysical,
            format!("end-of-increment {name} is not finite ({})", plain(*v)),
        ));
    }
    Ok(())
}

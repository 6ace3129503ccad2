//! From the core's outcomes to the ABI's: the status of an update error or a step report,
//! the step-cut factor of an ABI-level failure, and the C reports (`TrStepInfo`) of a
//! successful and of a failed increment.

use std::ffi::c_int;

use super::boundary::copy_message;
use super::capi::TrStatus::{self, *};
use super::capi::{TrStepInfo, TR_MESSAGE_LEN};
use crate::material::{Reliability, StepInfo, UpdateErrorKind};

/// The ABI status of a core update error.
pub(crate) fn code_of(kind: UpdateErrorKind) -> TrStatus {
    match kind {
        UpdateErrorKind::InvalidArgument => TR_ERR_INVALID_ARGUMENT,
        UpdateErrorKind::NonFinite => TR_ERR_NON_FINITE,
        UpdateErrorKind::NonPhysical => TR_ERR_NON_PHYSICAL,
        UpdateErrorKind::Integration => TR_ERR_INTEGRATION,
    }
}

/// The ABI status of a successful increment.
pub(crate) fn status_of(info: &StepInfo) -> TrStatus {
    match info.reliability {
        Reliability::Reliable => TR_OK,
        Reliability::Unreliable => TR_UNRELIABLE,
    }
}

/// Step-cut factor reported for an ABI-level failure: a smaller step helps only for the
/// integration and physics errors.
pub(crate) fn fail_pnewdt(code: TrStatus) -> f64 {
    match code {
        TR_ERR_NON_PHYSICAL | TR_ERR_INTEGRATION => 0.5,
        _ => 1.0,
    }
}

/// The C report of a successful increment.
pub(crate) fn step_info(info: &StepInfo) -> TrStepInfo {
    TrStepInfo {
        status: status_of(info) as c_int,
        failed_now: c_int::from(info.failed_now),
        substeps: info.substeps,
        evaluations: info.evaluations,
        pnewdt: info.pnewdt,
        wave_speed: info.wave_speed,
        dissipated_energy: info.dissipated_energy,
        stored_energy: info.stored_energy,
        pressure0: info.pressure0,
        message: [0; TR_MESSAGE_LEN],
    }
}

/// The C report of an increment that could not be performed.
pub(crate) fn error_info(code: TrStatus, pnewdt: f64, message: &str) -> TrStepInfo {
    let mut info = step_info(&StepInfo::empty(pnewdt));
    info.status = code as c_int;
    copy_message(&mut info.message, message);
    info
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CStr;

    #[test]
    fn every_core_error_kind_maps_to_its_own_code() {
        let kinds = [
            (UpdateErrorKind::InvalidArgument, TR_ERR_INVALID_ARGUMENT),
            (UpdateErrorKind::NonFinite, TR_ERR_NON_FINITE),
            (UpdateErrorKind::NonPhysical, TR_ERR_NON_PHYSICAL),
            (UpdateErrorKind::Integration, TR_ERR_INTEGRATION),
        ];
        for (kind, code) in kinds {
            assert_eq!(code_of(kind), code);
            let info = error_info(code, 0.5, "what went wrong");
            assert_eq!(info.status, code as c_int);
            assert_eq!((info.failed_now, info.substeps, info.pnewdt), (0, 0, 0.5));
            // SAFETY: error_info NUL-terminates the message.
            let text = unsafe { CStr::from_ptr(info.message.as_ptr()) };
            assert_eq!(text.to_str().unwrap(), "what went wrong");
        }
        // A smaller step helps only where the physics or the integration failed.
        assert_eq!(fail_pnewdt(TR_ERR_INTEGRATION), 0.5);
        assert_eq!(fail_pnewdt(TR_ERR_WRONG_SIZE), 1.0);
    }
}

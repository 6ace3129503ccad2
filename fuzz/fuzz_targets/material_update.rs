//! Fuzzes the C ABI: arbitrary bytes become a property array for `tr_material_new` and a
//! short sequence of increments (F pairs, dt, state overrides) for `tr_material_update`.
//!
//! Invariants checked on every call (MODEL_SPEC §22.6):
//! - no panic anywhere (libfuzzer-sys aborts on any panic, even one the ABI would catch, and
//!   `TR_ERR_PANIC` is asserted absent);
//! - `tr_material_new`: on error `*out` is untouched and the message is non-empty;
//! - `tr_material_update`: on success (`TR_OK`, `TR_UNRELIABLE`) stress and state are finite
//!   and `0 < pnewdt <= 1`; on error stress and state are bit-for-bit untouched and the
//!   report carries a non-empty, NUL-terminated message.
//!
//! Run: `cargo fuzz run material_update --sanitizer none -- -max_total_time=300`.
#![no_main]

use std::ffi::c_char;
use std::ptr;

use libfuzzer_sys::fuzz_target;

#[path = "bytes.rs"]
#[allow(dead_code)]
mod bytes;
use bytes::Bytes;
use tonge_ramesh::capi::{
    tr_material_free, tr_material_new, tr_material_state_init, tr_material_state_len,
    tr_material_update, TrMaterial, TrStatus, TrStepInfo, TR_MESSAGE_LEN,
};
use tonge_ramesh::params::idx;
use tonge_ramesh::Params;

fn is_error(code: i32) -> bool {
    code < 0
}

fuzz_target!(|data: &[u8]| {
    let mut input = Bytes::new(data);
    let mode = input.u8();
    let preset = if mode & 1 == 0 { "basalt" } else { "pyrex" };
    let mut props = Params::preset(preset).unwrap().to_props().to_vec();
    if mode & 2 != 0 {
        // Arbitrary property values (mostly rejected: exercises validation).
        for (i, p) in props.iter_mut().enumerate() {
            let v = input.value(*p);
            if input.u8() % 4 == 0 || i < 2 {
                *p = v;
            }
        }
    } else {
        // A few overrides of a preset (mostly accepted: exercises the update).
        for _ in 0..(input.u8() % 6) {
            let i = (input.u8() as usize) % idx::COUNT;
            props[i] = match PROP_KIND[i] {
                Kind::Switch(n) => (input.u8() % n) as f64,
                Kind::Real => input.value(props[i]),
            };
        }
    }
    // Keep one call bounded in time: the cap and bin count are admissible up to 1e9 and
    // 4096, but an update then legitimately costs up to 1e9 x 4096 evaluations.
    props[idx::MAX_EVALUATIONS] = props[idx::MAX_EVALUATIONS].min(5000.0);
    props[idx::NUM_BINS] = props[idx::NUM_BINS].min(64.0);
    let props_len = if mode & 4 != 0 && input.u8() == 0 {
        idx::COUNT - 1
    } else {
        idx::COUNT
    };

    let mut handle: *mut TrMaterial = ptr::null_mut();
    let mut msg = [1 as c_char; 256];
    // SAFETY: props is valid for props_len reads, handle writable, msg valid for 256 bytes.
    let rc = unsafe {
        tr_material_new(
            props.as_ptr(),
            props_len,
            &mut handle,
            msg.as_mut_ptr(),
            msg.len(),
        )
    };
    assert_ne!(rc, TrStatus::TR_ERR_PANIC as i32);
    assert!(msg.contains(&0), "message not NUL-terminated");
    if is_error(rc) {
        assert!(handle.is_null(), "out written on error");
        assert_ne!(msg[0], 0, "empty message for error {rc}");
        return;
    }
    assert!(!handle.is_null());

    // SAFETY: handle is live until tr_material_free below.
    let n = unsafe { tr_material_state_len(handle) };
    let mut state = vec![0.0; n];
    // SAFETY: state is valid for n writes.
    let rc = unsafe { tr_material_state_init(handle, state.as_mut_ptr(), n) };
    assert_eq!(rc, 0);
    for _ in 0..(input.u8() % 4) {
        if n > 0 {
            let i = (input.u8() as usize) % n;
            state[i] = input.value(state[i].max(1e-6));
        }
    }

    let mut f0 = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    let steps = 1 + input.u8() % 4;
    for _ in 0..steps {
        let f1 = input.deformation(0.2, 0.2);
        let dt = input.value(1e-7).abs() * if input.u8() == 255 { -1.0 } else { 1.0 };
        let before = state.clone();
        if std::env::var_os("FUZZ_TRACE").is_some() {
            // Replay aid: the inputs of the call about to be made.
            eprintln!("props {props:?}\ndt {dt:e}\nf0 {f0:?}\nf1 {f1:?}\nstate {state:?}");
        }
        let mut stress = [7.0f64; 6];
        let mut info = TrStepInfo {
            status: 99,
            failed_now: 0,
            substeps: 0,
            evaluations: 0,
            pnewdt: f64::NAN,
            wave_speed: f64::NAN,
            dissipated_energy: f64::NAN,
            stored_energy: f64::NAN,
            pressure0: f64::NAN,
            message: [1 as c_char; TR_MESSAGE_LEN],
        };
        // SAFETY: f0/f1 valid for 9 reads, stress for 6 writes, state for n reads and writes,
        // info writable; handle live.
        let rc = unsafe {
            tr_material_update(
                handle,
                dt,
                f0.as_ptr(),
                f1.as_ptr(),
                stress.as_mut_ptr(),
                state.as_mut_ptr(),
                n,
                &mut info,
            )
        };
        assert_ne!(
            rc,
            TrStatus::TR_ERR_PANIC as i32,
            "panic: {:?}",
            message(&info)
        );
        assert_eq!(info.status, rc);
        assert!(info.message.contains(&0), "message not NUL-terminated");
        if is_error(rc) {
            assert_eq!(stress, [7.0; 6], "stress written on error {rc}");
            assert!(
                state
                    .iter()
                    .zip(&before)
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "state written on error {rc}: {:?}",
                message(&info)
            );
            assert_ne!(info.message[0], 0, "empty message for error {rc}");
            assert!(info.pnewdt == 0.5 || info.pnewdt == 1.0, "{}", info.pnewdt);
        } else {
            assert!(
                stress.iter().all(|v| v.is_finite()),
                "non-finite stress {stress:?} with status {rc}"
            );
            assert!(
                state.iter().all(|v| v.is_finite()),
                "non-finite state {state:?} with status {rc}"
            );
            assert!(info.pnewdt > 0.0 && info.pnewdt <= 1.0, "{}", info.pnewdt);
            assert!(
                info.wave_speed.is_finite() && info.wave_speed >= 0.0,
                "wave speed {:e}: props {props:?} dt {dt:e} f0 {f0:?} f1 {f1:?} state {before:?}",
                info.wave_speed
            );
            f0 = f1;
        }
    }
    // SAFETY: handle from tr_material_new, not used afterwards.
    unsafe { tr_material_free(handle) };
});

fn message(info: &TrStepInfo) -> String {
    let bytes: Vec<u8> = info
        .message
        .iter()
        .take_while(|&&c| c != 0)
        .map(|&c| c as u8)
        .collect();
    String::from_utf8_lossy(&bytes).into_owned()
}

/// How a fuzzed override of property i is drawn: a switch with n values, or a real.
#[derive(Clone, Copy)]
enum Kind {
    Switch(u8),
    Real,
}

const PROP_KIND: [Kind; idx::COUNT] = {
    let mut k = [Kind::Real; idx::COUNT];
    k[idx::EOS_MODEL] = Kind::Switch(2);
    k[idx::DAMAGE_MODEL] = Kind::Switch(3);
    k[idx::HEATING] = Kind::Switch(2);
    k[idx::FAILURE] = Kind::Switch(2);
    k[idx::BIN_RULE] = Kind::Switch(3);
    k[idx::NUM_BINS] = Kind::Switch(65);
    k[idx::MAX_EVALUATIONS] = Kind::Switch(255);
    k[idx::PLANE_STRAIN] = Kind::Switch(2);
    k[idx::INTEGRATOR] = Kind::Switch(2);
    k
};

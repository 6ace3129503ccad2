//! Property tests: random admissible deformation paths and parameters never produce
//! a non-finite stress or state, never decrease damage, rotate correctly under a superposed
//! rotation, and leave stress and state untouched whenever an error is returned; random
//! malformed input never panics and either succeeds with finite output or is a clean error.
//! Bounded: a few seconds in release mode.

use proptest::prelude::*;
use proptest::test_runner::Config;

use tonge_ramesh::params::property_index;
use tonge_ramesh::tensor::{
    det, mat_to_voigt, mul, rotation, transpose, voigt_to_mat, Mat3, Voigt,
};
use tonge_ramesh::{Material, Params, Reliability};

fn config(cases: u32) -> Config {
    Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    }
}

/// An admissible material: a preset with random switches, bins and flaw density.
#[derive(Clone, Debug)]
struct MaterialCase {
    preset: &'static str,
    num_bins: f64,
    damage_model: f64,
    bin_rule: f64,
    log10_flaw_density: f64,
    plane_strain: f64,
    heating: f64,
    failure: f64,
    eos_model: f64,
}

impl MaterialCase {
    fn build(&self) -> Material {
        let mut p = Params::preset(self.preset).unwrap();
        for (k, v) in [
            ("num_bins", self.num_bins),
            ("damage_model", self.damage_model),
            ("bin_rule", self.bin_rule),
            ("flaw_density", 10f64.powf(self.log10_flaw_density)),
            ("plane_strain", self.plane_strain),
            ("heating", self.heating),
            ("failure", self.failure),
            ("eos_model", self.eos_model),
        ] {
            p.set_unchecked(property_index(k).unwrap(), v);
        }
        Material::new(p).unwrap_or_else(|e| panic!("{self:?}: {e}"))
    }
}

fn material_case() -> impl Strategy<Value = MaterialCase> {
    (
        prop_oneof![Just("basalt"), Just("pyrex")],
        1u32..=40,
        0u32..=2,
        0u32..=2,
        8.0f64..22.0,
        0u32..=1,
        0u32..=1,
        0u32..=1,
        0u32..=1,
    )
        .prop_map(
            |(preset, nb, dm, br, eta, ps, heat, fail, eos)| MaterialCase {
                preset,
                num_bins: nb as f64,
                damage_model: dm as f64,
                bin_rule: br as f64,
                log10_flaw_density: eta,
                plane_strain: ps as f64,
                heating: heat as f64,
                failure: fail as f64,
                eos_model: eos as f64,
            },
        )
}

/// One point of a path: principal log strains, a small shear, a rotation of the principal
/// axes, and the increment's duration. det F = e^{e1+e2+e3} ∈ [e^-0.15, e^0.09]: inside
/// both presets' EOS caps.
#[derive(Clone, Debug)]
struct PathPoint {
    strains: [f64; 3],
    shear: f64,
    axis: [f64; 3],
    angle: f64,
    log10_dt: f64,
}

impl PathPoint {
    fn f(&self) -> Mat3 {
        let [a, b, c] = self.strains.map(f64::exp);
        let u = [a, self.shear, 0.0, 0.0, b, 0.0, 0.0, 0.0, c];
        mul(&rotation(self.axis, self.angle), &u)
    }
}

fn path_point() -> impl Strategy<Value = PathPoint> {
    (
        [-0.05f64..0.03, -0.05f64..0.03, -0.05f64..0.03],
        -0.01f64..0.01,
        [0.1f64..1.0, -1.0f64..1.0, -1.0f64..1.0],
        -3.2f64..3.2,
        -10.0f64..-4.0,
    )
        .prop_map(|(strains, shear, axis, angle, log10_dt)| PathPoint {
            strains,
            shear,
            axis,
            angle,
            log10_dt,
        })
}

fn rotate(q: &Mat3, s: &Voigt) -> Voigt {
    mat_to_voigt(&mul(&mul(q, &voigt_to_mat(s)), &transpose(q)))
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

proptest! {
    #![proptest_config(config(256))]

    /// Along a random admissible path, every increment either succeeds with a finite stress
    /// and state, non-decreasing damage, irreversible failure, wings that grow by at most
    /// C_R/α_c·dt (paper eq. 8) and the exact isentropic temperature (§23.1, 1e-12), and a
    /// stress that rotates with a superposed rotation (1e-6 of the stress scale; the state
    /// then agrees to 1e-6 relative) — or it fails with stress and state untouched (§22.6).
    #[test]
    fn random_paths_stay_finite_monotone_and_objective(
        case in material_case(),
        path in prop::collection::vec(path_point(), 1..12),
        q_axis in [-1.0f64..1.0, -1.0f64..1.0, 0.1f64..1.0],
        q_angle in -100.0f64..100.0,
    ) {
        let m = case.build();
        let lay = m.layout().clone();
        let q = rotation(q_axis, q_angle);
        let v_max = m.limiting_crack_speed();
        let gamma0 = m.params().gruneisen_gamma();
        let mut state = vec![0.0; m.state_len()];
        m.init_state(&mut state).unwrap();
        let mut f0 = tonge_ramesh::tensor::IDENTITY;
        for (i, pt) in path.iter().enumerate() {
            let f1 = pt.f();
            let dt = 10f64.powf(pt.log10_dt);
            let before = state.clone();
            let mut sig = [7.0; 6];
            let mut rotated_state = state.clone();
            let mut rotated_sig = [7.0; 6];
            let res = m.update(dt, &f0, &f1, &mut sig, &mut state);
            let res_q = m.update(dt, &mul(&q, &f0), &mul(&q, &f1), &mut rotated_sig, &mut rotated_state);
            match res {
                Err(e) => {
                    prop_assert_eq!(bits(&state), bits(&before), "step {}: {}", i, e.message);
                    prop_assert_eq!(sig, [7.0; 6]);
                    prop_assert!(!e.message.is_empty());
                    if res_q.is_err() {
                        prop_assert_eq!(bits(&rotated_state), bits(&before));
                        prop_assert_eq!(rotated_sig, [7.0; 6]);
                    }
                    // Keep going from the unchanged state.
                    continue;
                }
                Ok(info) => {
                    prop_assert!(sig.iter().all(|v| v.is_finite()), "step {}: {:?}", i, sig);
                    prop_assert!(state.iter().all(|v| v.is_finite()), "step {}: {:?}", i, state);
                    prop_assert!(info.wave_speed.is_finite() && info.wave_speed >= 0.0);
                    prop_assert!(info.dissipated_energy.is_finite());
                    if let Some(it) = lay.temperature {
                        let expect = before[it] * (-gamma0 * (det(&f1) - det(&f0))).exp();
                        prop_assert!((state[it] - expect).abs() <= 1e-12 * expect);
                    }
                    if let Some(id) = lay.damage {
                        prop_assert!(state[id] >= before[id], "step {}: damage decreased", i);
                        let fl = lay.failed.unwrap();
                        prop_assert!(state[fl] >= before[fl], "step {}: failure reverted", i);
                        let w = lay.wing_lengths.unwrap();
                        for k in 0..lay.num_bins {
                            let (l0, l1) = (before[w + k], state[w + k]);
                            prop_assert!(l1 >= l0, "step {}: wing {} shrank", i, k);
                            prop_assert!(
                                l1 - l0 <= v_max * dt * (1.0 + 1e-12) + 1e-15 * l0,
                                "step {}: wing {} grew {:e} in {:e} s", i, k, l1 - l0, dt
                            );
                        }
                    }
                    // Objectivity of the stress: the end state evaluated at Q F1 (dt = 0, no
                    // growth) carries Q σ Qᵀ (1e-6 of the stress scale).
                    let mut st_q = state.clone();
                    let mut sig_q = [7.0; 6];
                    let qf1 = mul(&q, &f1);
                    if let Err(e) = m.update(0.0, &qf1, &qf1, &mut sig_q, &mut st_q) {
                        return Err(TestCaseError::fail(format!("step {i}: {}", e.message)));
                    }
                    let r = rotate(&q, &sig);
                    let scale = sig.iter().fold(1.0f64, |a, v| a.max(v.abs()));
                    for k in 0..6 {
                        prop_assert!(
                            (r[k] - sig_q[k]).abs() <= 1e-6 * scale,
                            "step {}: component {}: {:e} vs {:e}", i, k, r[k], sig_q[k]
                        );
                    }
                    // The rotated increment: an error there too is a failure; an unreliable
                    // one (cap hit, §22.5 step 5.8) is not integrated to tolerance.
                    let info_q = match res_q {
                        Ok(x) => x,
                        Err(e) => return Err(TestCaseError::fail(format!(
                            "step {i}: rotated update failed: {}", e.message))),
                    };
                    // §22.5 step 9: f = 1 when reliable, max(0.1, 0.9 t_c/Δt) < 1 when not.
                    for r in [&info, &info_q] {
                        if r.reliability == Reliability::Reliable {
                            prop_assert_eq!(r.pnewdt, 1.0, "step {}: reliable with f < 1", i);
                        } else {
                            prop_assert!(
                                (0.1..1.0).contains(&r.pnewdt),
                                "step {}: unreliable with f = {}", i, r.pnewdt
                            );
                        }
                    }
                    if info.reliability != Reliability::Reliable
                        || info_q.reliability != Reliability::Reliable
                    {
                        f0 = f1;
                        continue;
                    }
                    // Adaptive sub-step sequences are sensitive to round-off, so the rotated
                    // increment's wings agree to the integration tolerance, not to round-off:
                    // a sub-step moves a wing by at most tol_l (l + 0.27 s) (§22.5 step 5.4),
                    // so allow 0.3 relative plus 0.1 s_k. D = Σ w l³ follows the wings; with
                    // equal damage the stresses agree to 1e-6.
                    if let Some(w) = lay.wing_lengths {
                        for k in 0..lay.num_bins {
                            let (a, b) = (state[w + k], rotated_state[w + k]);
                            let s_k = m.bins()[k].size;
                            prop_assert!(
                                (a - b).abs() <= 0.3 * a.max(b) + 0.1 * s_k,
                                "step {}: wing {}: {:e} vs {:e} (s = {:e})", i, k, a, b, s_k
                            );
                        }
                        let (a, b) = (state[lay.damage.unwrap()], rotated_state[lay.damage.unwrap()]);
                        if a == b {
                            let r = rotate(&q, &sig);
                            for k in 0..6 {
                                prop_assert!((r[k] - rotated_sig[k]).abs() <= 1e-6 * scale);
                            }
                        }
                    }
                    if let Some(it) = lay.temperature {
                        let (a, b) = (state[it], rotated_state[it]);
                        prop_assert!((a - b).abs() <= 1e-12 * a);
                    }
                }
            }
            f0 = f1;
        }
    }
}

/// A value for a malformed-input test: finite and ordinary, extreme, or non-finite.
fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -2.0f64..2.0,
        1 => Just(0.0),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(1e300),
        1 => Just(-1e-300),
        1 => Just(5e-324),
        1 => prop::num::f64::ANY,
    ]
}

proptest! {
    #![proptest_config(config(2048))]

    /// Malformed or extreme input (F entries, state slots and dt drawn from ordinary,
    /// extreme and non-finite values) never panics: the update either succeeds with a finite
    /// stress and state, or returns an error with a message and pnewdt 0.5 or 1, leaving
    /// stress and state bit-for-bit untouched (§22.6).
    #[test]
    fn malformed_input_is_clean_error_or_finite(
        case in material_case(),
        near_identity in any::<bool>(),
        f0 in prop::array::uniform9(wild()),
        f1 in prop::array::uniform9(wild()),
        garbage in prop::collection::vec((0usize..64, wild()), 0..4),
        dt in prop_oneof![Just(0.0), Just(1e-7), Just(-1e-7), Just(f64::NAN), Just(1e300), wild()],
    ) {
        let m = case.build();
        let mut state = vec![0.0; m.state_len()];
        m.init_state(&mut state).unwrap();
        for (i, v) in garbage {
            if !state.is_empty() {
                let n = state.len();
                state[i % n] = v;
            }
        }
        let shift = |f: [f64; 9]| -> Mat3 {
            if near_identity {
                let mut g = tonge_ramesh::tensor::IDENTITY;
                for k in 0..9 {
                    g[k] += 0.05 * f[k];
                }
                g
            } else {
                f
            }
        };
        let (f0, f1) = (shift(f0), shift(f1));
        let before = state.clone();
        let mut sig = [7.0; 6];
        match m.update(dt, &f0, &f1, &mut sig, &mut state) {
            Ok(_) => {
                prop_assert!(sig.iter().all(|v| v.is_finite()), "{:?}", sig);
                prop_assert!(state.iter().all(|v| v.is_finite()), "{:?}", state);
            }
            Err(e) => {
                prop_assert_eq!(bits(&state), bits(&before), "{}", e.message);
                prop_assert_eq!(sig, [7.0; 6]);
                prop_assert!(!e.message.is_empty());
                prop_assert!(e.pnewdt == 0.5 || e.pnewdt == 1.0);
            }
        }
    }
}

proptest! {
    #![proptest_config(config(128))]

    /// Granular flow (`granular_flow = 1`, EXTENSIONS_SPEC E1.12) from a failed point (or, with
    /// failure off, one past D_c) along random paths with shears up to 0.3, random ζ, B, t_c:
    /// every increment succeeds with a finite stress and state, J_GP ≥ 1 and non-decreasing
    /// dissipation — or fails with stress and state untouched.
    #[test]
    fn granular_flow_stays_finite(
        preset in prop_oneof![Just("basalt"), Just("pyrex")],
        failure in 0u32..=1,
        zeta in 0.0f64..=1.0,
        cohesion in prop_oneof![Just(0.0), 1e6f64..1e8],
        log10_tc in prop_oneof![Just(f64::NEG_INFINITY), -9.0f64..-5.0],
        path in prop::collection::vec(
            ([-0.08f64..0.05, -0.08f64..0.05, -0.08f64..0.05], -0.3f64..0.3, -10.0f64..-5.0),
            1..10,
        ),
    ) {
        let mut p = Params::preset(preset).unwrap();
        for (k, v) in [
            ("granular_flow", 1.0),
            ("failure", failure as f64),
            ("granular_dilatancy", zeta),
            ("granular_cohesion", cohesion),
            ("granular_relaxation_time", 10f64.powf(log10_tc)),
        ] {
            p.set_unchecked(property_index(k).unwrap(), v);
        }
        let m = Material::new(p).unwrap();
        let lay = m.layout().clone();
        let mut st = vec![0.0; m.state_len()];
        m.init_state(&mut st).unwrap();
        if failure == 1 {
            st[lay.failed.unwrap()] = 1.0;
        }
        st[lay.localized.unwrap()] = 1.0;
        for (k, b) in m.bins().iter().enumerate() {
            st[lay.wing_lengths.unwrap() + k] = b.max_wing_length;
        }
        let (i_jgp, i_w) = (
            lay.offset("granular_volume_ratio").unwrap(),
            lay.dissipated_energy.unwrap(),
        );
        let mut f0 = tonge_ramesh::tensor::IDENTITY;
        for ([a, b, c], g, log10_dt) in path {
            let f1 = [a.exp(), g, 0.0, 0.0, b.exp(), 0.0, 0.0, 0.0, c.exp()];
            let before = st.clone();
            let mut sig = [7.0; 6];
            match m.update(10f64.powf(log10_dt), &f0, &f1, &mut sig, &mut st) {
                Ok(_) => {
                    prop_assert!(sig.iter().chain(&st).all(|v| v.is_finite()), "{sig:?} {st:?}");
                    prop_assert!(st[i_jgp] >= 1.0);
                    prop_assert!(st[i_w] >= before[i_w]);
                    f0 = f1;
                }
                Err(e) => {
                    prop_assert_eq!(sig, [7.0; 6], "{}", e.message);
                    prop_assert_eq!(bits(&st), bits(&before), "{}", e.message);
                }
            }
        }
    }
}

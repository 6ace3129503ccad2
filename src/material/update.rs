//! The material-point update (MODEL_SPEC §22.5): the call's checks, then steps 1–8 for one
//! point, committing the stress and state only when every result is finite (§22.6).
#![forbid(unsafe_code)]

use super::granular::{GranularIn, GRANULAR_SLOTS};
use super::growth::PointBins;
use super::integration::Integration;
use super::report::{
    check_finite_output, err, first_where, StepInfo, UpdateError, UpdateErrorKind,
};
use super::thermal::THETA_FLOOR;
use super::Material;
use crate::numfmt::plain;
use crate::params::DamageModel;
use crate::tensor::{Mat3, Voigt};

/// Largest number of bins whose work arrays live on the stack (beyond it, one allocation
/// per update).
const STACK_BINS: usize = 64;

thread_local! {
    /// Scratch for materials with more than STACK_BINS bins (a reusable buffer, not state).
    static SCRATCH: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Runs `f` on a zeroed work array of `len` = 3·nb values (5·nb with flaw sampling: the
/// point's densities and caps too) without allocating per call. The stack array is sized to
/// the next of 48, 96 or 192 values, so that a 20-bin material zeroes 0.75 KiB per update
/// rather than the 1.5 KiB of the largest size.
#[inline]
fn with_work<R>(len: usize, f: impl FnOnce(&mut [f64]) -> R) -> R {
    #[inline(always)]
    fn on_stack<const N: usize, R>(len: usize, f: impl FnOnce(&mut [f64]) -> R) -> R {
        let mut stack = [0.0f64; N];
        f(&mut stack[..len])
    }
    if len <= 48 {
        on_stack::<48, R>(len, f)
    } else if len <= 96 {
        on_stack::<96, R>(len, f)
    } else if len <= 3 * STACK_BINS {
        on_stack::<{ 3 * STACK_BINS }, R>(len, f)
    } else {
        SCRATCH.with(|c| match c.try_borrow_mut() {
            Ok(mut v) => {
                v.clear();
                v.resize(len, 0.0);
                f(&mut v)
            }
            // Re-entered (cannot happen through the public API): fall back to a fresh buffer.
            Err(_) => f(&mut vec![0.0; len]),
        })
    }
}

impl Material {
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
        self.update_checked(dt, [f0, f1], stress, state)
    }

    /// [`Material::update`] for a caller that has already passed `dt` and the state length
    /// through [`Material::check_call`]: the batch checks them once for all its points.
    #[inline(never)]
    pub(crate) fn update_checked(
        &self,
        dt: f64,
        [f0, f1]: [&Mat3; 2],
        stress: &mut Voigt,
        state: &mut [f64],
    ) -> Result<StepInfo, UpdateError> {
        debug_assert!(self.check_call(dt, state.len()).is_ok());
        // Steps 1 (the point's values) to 8 of §22.5.
        let (j_n, j_1, theta_n) = self.check_point(f0, f1, state)?;
        // Step 2: temperature, exact isentrope (§23.1).
        // Floored at THETA_FLOOR so that debris expanding without bound (J ≫ 1 in a failed
        // point) never cools to 0 K, which the next increment would reject.
        let theta_1 = self.theta_at(j_1, j_n, theta_n).max(THETA_FLOOR);

        let mut info = StepInfo::empty(1.0);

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

        self.update_damaged(
            dt,
            [f0, f1],
            [j_n, j_1],
            [theta_n, theta_1],
            stress,
            state,
            info,
        )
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
                format!("dt must be finite and >= 0, got {}", plain(dt)),
            ));
        }
        Ok(())
    }

    /// Step 1 of §22.5 for the point's values: finite F0, F1 and state, admissible J_n and
    /// J_{n+1}, a positive temperature. Returns (J_n, J_{n+1}, θ_n).
    #[inline(always)]
    fn check_point(
        &self,
        f0: &Mat3,
        f1: &Mat3,
        state: &[f64],
    ) -> Result<(f64, f64, f64), UpdateError> {
        // Step 1: check the point's inputs.
        for (name, f) in [("F0", f0), ("F1", f1)] {
            if let Some(k) = f.iter().position(|v| !v.is_finite()) {
                return Err(err(
                    UpdateErrorKind::NonFinite,
                    format!("{name}[{k}] must be finite, got {}", plain(f[k])),
                ));
            }
        }
        if let Some(k) = first_where(state, |v| !v.is_finite()) {
            return Err(err(
                UpdateErrorKind::NonFinite,
                format!(
                    "state slot `{}` must be finite, got {}",
                    self.layout.slots[k].name,
                    plain(state[k])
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
                        format!("temperature must be > 0 K, got {}", plain(th)),
                    ));
                }
                th
            }
            None => self.theta0,
        };
        Ok((j_n, j_1, theta_n))
    }

    /// Steps 3–8 of §22.5 for a material with damage, after steps 1–2 (`f` = (F_n, F_{n+1}),
    /// `j` = (J_n, J_{n+1}), `theta` = (θ_n, θ_{n+1})).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn update_damaged(
        &self,
        dt: f64,
        [f0, f1]: [&Mat3; 2],
        [j_n, j_1]: [f64; 2],
        [theta_n, theta_1]: [f64; 2],
        stress: &mut Voigt,
        state: &mut [f64],
        mut info: StepInfo,
    ) -> Result<StepInfo, UpdateError> {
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
                format!("wing_length_{k} must be >= 0, got {}", plain(l_n[k])),
            ));
        }
        let was_failed = state[i_fail] != 0.0;
        let sampled = self.effects.flaw_sampling;
        if sampled {
            self.check_sampled(state)?;
        }

        // Work arrays: l (working copy) and l̇ (and, with flaw sampling, a copy of the
        // point's w'_k and caps); on the stack up to STACK_BINS bins, else in a per-thread
        // scratch buffer reused across updates (no allocation per update).
        with_work(if sampled { 5 * nb } else { 3 * nb }, |work| {
            let (l, rest) = work.split_at_mut(nb);
            let (ldot, rest) = rest.split_at_mut(nb);
            let (k_end, point) = rest.split_at_mut(nb);
            l.copy_from_slice(&state[i_l..i_l + nb]);
            let pb = if sampled {
                // E2.3 step 9: the point's w'_k in place of w_k, and its caps (8.7).
                let (w, cap) = point.split_at_mut(nb);
                let (i_w, i_c) = (lay.flaw_densities.unwrap(), lay.wing_caps.unwrap());
                w.copy_from_slice(&state[i_w..i_w + nb]);
                cap.copy_from_slice(&state[i_c..i_c + nb]);
                PointBins {
                    w,
                    l_max: cap,
                    l_cap: cap,
                }
            } else {
                self.material_bins()
            };

            let Integration {
                d,
                failed,
                mut dissipated,
                d_at_fail,
                end_eval,
            } = if was_failed || dt == 0.0 {
                // Step 3 (failed points keep l and D) and step 4 with Δt = 0.
                Integration::unchanged(self.damage_of(pb, l), was_failed)
            } else {
                self.integrate_damage(dt, f0, f1, j_n, theta_n, l, ldot, k_end, &mut info, pb)?
            };

            // Step 7: end-of-increment damage.
            let d_end = d_at_fail.unwrap_or(d);
            // Step 8: stress.
            // The reused evaluation was at the unfloored θ(J_{n+1}): only when θ_{n+1} is it.
            let same_theta = theta_1 > THETA_FLOOR;
            let (mut sig, eos, tr) = match end_eval {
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
            let mut release = 0.0;
            if failed && !was_failed {
                info.failed_now = true;
                // §23.2: the energy released at failure is W(F, D_fail) − W_failed(F). An
                // unreliable sub-step (§22.5 step 5.7) can overshoot D_fail, where κ* and κ_G
                // are negative (H-21) and W(F, D) would make the dissipation negative.
                let d_w = d_end.min(self.d_fail);
                release = self.stored_energy(&eos, tr, d_w, false)
                    - self.stored_energy(&eos, tr, d_w, true);
            }
            self.finish(&mut info, j_1, &eos, tr, d_end, failed);
            // Granular flow (EXTENSIONS_SPEC E1.12–E1.13), only when switched on: past D_c
            // or failed, it replaces the stress, the temperature (the isentrope of J_el) and
            // the energy books: the damage dissipation and eq. 9's release at failure become
            // those of the granular stored energy (§23.2 with it).
            let mut granular_slots = None;
            let mut theta_end = theta_1;
            if let Some(gc) = &self.granular {
                if failed || d_end > self.d_c {
                    let i_g = lay.granular.unwrap_or(0);
                    let out = self.granular_step(
                        gc,
                        &GranularIn {
                            dt,
                            f0,
                            f1,
                            j_n,
                            j_1,
                            theta_n,
                            d_n: state[i_d].min(self.d_fail),
                            d: d_end.min(self.d_fail),
                            failed_n: was_failed,
                            failed,
                            active_n: state[i_loc] != 0.0 || was_failed,
                            slots: &state[i_g..i_g + GRANULAR_SLOTS],
                        },
                    )?;
                    sig = out.sig;
                    release = 0.0;
                    dissipated = out.released + out.dissipated;
                    theta_end = out.theta;
                    info.wave_speed = out.wave_speed;
                    info.stored_energy = out.stored / self.rho0;
                    info.pressure0 = out.eos.pressure;
                    if let Some(k) = first_where(&out.slots, |v| !v.is_finite()) {
                        return Err(err(
                            UpdateErrorKind::NonFinite,
                            format!(
                                "granular flow gave a non-finite state slot `{}`: {}",
                                lay.slots[i_g + k].name,
                                plain(out.slots[k])
                            ),
                        ));
                    }
                    granular_slots = Some((i_g, out.slots));
                }
            }
            dissipated += release;
            info.dissipated_energy = dissipated;

            let w_d = state[i_w] + dissipated;
            check_finite_output(
                &sig,
                &[
                    ("temperature", theta_end),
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
                state[i] = theta_end;
            }
            state[i_d] = d_end;
            state[i_fail] = if failed { 1.0 } else { 0.0 };
            if d_end > self.d_c {
                state[i_loc] = 1.0;
            }
            state[i_w] = w_d;
            state[i_l..i_l + nb].copy_from_slice(l);
            if let Some((i_g, v)) = granular_slots {
                state[i_g..i_g + GRANULAR_SLOTS].copy_from_slice(&v);
            }
            *stress = sig;
            Ok(info)
        })
    }
}

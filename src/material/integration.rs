//! Damage integration over one increment: the adaptive explicit sub-stepping of MODEL_SPEC
//! §22.5 steps 4–7 (trial, accept or shrink, failure test, evaluation cap) and the exact
//! critical-damage regime of step 6.
#![forbid(unsafe_code)]

use super::growth::{stress_intensity_pi, Eval, PointBins};
use super::report::{Reliability, StepInfo, UpdateError};
use super::Material;
use crate::eos::EosPoint;
use crate::tensor::{det, lerp, Mat3};

/// What the damage integration of one increment produced (§22.5 steps 4–7).
pub(super) struct Integration {
    /// Damage after the last accepted sub-step.
    pub(super) d: f64,
    /// The failed flag.
    pub(super) failed: bool,
    /// Energy dissipated by damage growth in the increment \[J/m^3\].
    pub(super) dissipated: f64,
    /// Damage at the instant of failure, when D_fail was reached (step 7).
    pub(super) d_at_fail: Option<f64>,
    /// The last evaluation, when it was at F_{n+1}: step 8 reuses its kinematics and EOS
    /// (same F and θ), and its stress too when D did not change.
    pub(super) end_eval: Option<Eval>,
}

impl Integration {
    /// Nothing integrated: damage `d`, the given failed flag.
    pub(super) fn unchanged(d: f64, failed: bool) -> Integration {
        Integration {
            d,
            failed,
            dissipated: 0.0,
            d_at_fail: None,
            end_eval: None,
        }
    }
}

impl Material {
    /// Steps 4–6 of §22.5 for a point that has not failed and Δt > 0: the damage sub-step
    /// loop over one increment, from the lengths `l` (advanced in place; `ldot` and `k_end`
    /// are work space). Fills the report's sub-step and evaluation counts and, after an exhausted
    /// budget (step 5.8), its reliability and step-cut factor.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn integrate_damage(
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
        pb: PointBins<'_>,
    ) -> Result<Integration, UpdateError> {
        let mut run = Integration::unchanged(self.damage_of(pb, l), false);
        let mut t = 0.0;
        let mut h_p = dt;
        let mut m: u32 = 0;
        let mut budget_hit = false;
        let mut t_c = 0.0;
        let mut first = true;
        while t < dt {
            // Step 5.1: regime test (step 6 ends the increment).
            if run.d > self.d_c {
                self.critical_step(dt - t, f1, j_n, theta_n, l, &mut run, pb);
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
                let ev = self.growth_rates(&f, j_n, theta_n, run.d, l, ldot, pb)?;
                m += 1;
                // Step 5.4: trial update (ldot becomes the trial lengths l′) and q. Exact
                // shortcut: with no bin growing, l′ = l, ΔD = 0 and q = 0.
                let (d_trial, q_l) = if ev.grows || !self.growth_shortcut {
                    self.trial_increments(h, l, ldot, k_end, &ev, pb)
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
            if self.accept(&ev, last, l, ldot, d_trial, &mut run, info, pb) {
                break;
            }
            t = if last { dt } else { t + h };
            h_p = h;
            // Step 5.8: budget exhausted: the rest of the increment in one step.
            if budget_hit && t < dt {
                if run.d > self.d_c {
                    self.critical_step(dt - t, f1, j_n, theta_n, l, &mut run, pb);
                } else {
                    let ev = self.growth_rates(f1, j_n, theta_n, run.d, l, ldot, pb)?;
                    m += 1;
                    let (d_trial, _) = self.trial_increments(dt - t, l, ldot, k_end, &ev, pb);
                    self.accept(&ev, true, l, ldot, d_trial, &mut run, info, pb);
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

    /// Step 5.4 of §22.5: turns the rates in `lt` into the sub-step's trial lengths l′ (in
    /// place) and returns the trial damage D(l′) and the length measure
    /// max (l′ − l)/(tol_l (l + 0.27 s)). Explicit Euler l′ = min(l + h l̇, l_max); with the
    /// equilibrium-limited integrator a wing whose explicit step would carry K_I below K_IC
    /// stops where K_I = K_IC under the sub-step's σ^e (it cannot overshoot its equilibrium).
    /// `k_end` is work space (it marks the wings to limit).
    pub(super) fn trial_increments(
        &self,
        h: f64,
        l: &[f64],
        lt: &mut [f64],
        k_end: &mut [f64],
        ev: &Eval,
        pb: PointBins<'_>,
    ) -> (f64, f64) {
        let n = l.len();
        let c = &self.columns;
        let lt = &mut lt[..n];
        let l_max = &pb.l_max[..n];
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
        let (w, s027) = (&pb.w[..n], &c.s027[..n]);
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
    pub(super) fn apply_increments(
        &self,
        l: &mut [f64],
        lt: &[f64],
        d_trial: f64,
        d0: f64,
        pb: PointBins<'_>,
    ) -> (f64, bool) {
        if d_trial <= self.d_fail || d0 >= self.d_fail {
            l.copy_from_slice(lt);
            return (d_trial, d_trial > self.d_fail);
        }
        let d_at = |s: f64, l: &[f64]| -> f64 {
            pb.w.iter()
                .zip(l)
                .zip(lt)
                .map(|((&w, &lk), &y1)| {
                    let y = lk + s * (y1 - lk);
                    w * y * y * y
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
        (self.damage_of(pb, l), true)
    }

    /// Steps 5.6–5.7 of §22.5: accepts the sub-step's trial lengths `lt` and damage
    /// `d_trial` (from [`Material::trial_increments`]) evaluated in `ev`, never past D_fail;
    /// `last` when the sub-step ends the increment. Returns true when the point failed (the
    /// loop stops).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn accept(
        &self,
        ev: &Eval,
        last: bool,
        l: &mut [f64],
        lt: &[f64],
        d_trial: f64,
        run: &mut Integration,
        info: &mut StepInfo,
        pb: PointBins<'_>,
    ) -> bool {
        let d = run.d;
        let grew = (ev.grows || !self.growth_shortcut) && lt.iter().zip(&*l).any(|(a, b)| a != b);
        let (d_acc, hit_fail) = if grew {
            self.apply_increments(l, lt, d_trial, d, pb)
        } else {
            (d, false) // nothing grew: l and D stay exactly as they are
        };
        run.dissipated += self.damage_release(&ev.kin.eos, ev.kin.tr_bbar, d, d_acc);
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
        if self.degradation.fails_at(d_acc) {
            run.failed = true;
            return true;
        }
        false
    }

    /// Step 6 of §22.5 over the remaining time `tau_r`: the critical regime and its
    /// dissipation, and failure when D_fail is reached.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn critical_step(
        &self,
        tau_r: f64,
        f1: &Mat3,
        j_n: f64,
        theta_n: f64,
        l: &mut [f64],
        run: &mut Integration,
        pb: PointBins<'_>,
    ) {
        let (dd, fail_d) = self.critical_regime(tau_r, l, run.d, pb);
        run.dissipated += self.critical_dissipation(f1, j_n, theta_n, run.d, dd);
        run.d = dd;
        if let Some(df) = fail_d {
            run.d_at_fail = Some(df);
            run.failed = self.effects.failure;
        }
    }

    /// Critical-damage regime (rule 9.1), integrated exactly over τ_r (§22.5 step 6).
    /// Advances `l`; returns the new D and, when D_fail is reached, the damage at failure.
    pub(super) fn critical_regime(
        &self,
        tau_r: f64,
        l: &mut [f64],
        d0: f64,
        pb: PointBins<'_>,
    ) -> (f64, Option<f64>) {
        let v = self.v_max;
        // A bin grows when it is active (cap > −∞) and its wing is past 0.001 s_k (9.1).
        let grows =
            |k: usize, lk: f64| pb.l_cap[k] > f64::NEG_INFINITY && lk > self.bin_const[k].l_active;
        let d_of = |tau: f64, l: &[f64]| -> f64 {
            l.iter()
                .enumerate()
                .map(|(k, &lk)| {
                    let x = if grows(k, lk) {
                        (lk + v * tau).min(pb.l_max[k].max(lk))
                    } else {
                        lk
                    };
                    pb.w[k] * x * x * x
                })
                .sum()
        };
        let advance = |tau: f64, l: &mut [f64]| {
            for (k, lk) in l.iter_mut().enumerate() {
                if grows(k, *lk) {
                    *lk = (*lk + v * tau).min(pb.l_max[k].max(*lk));
                }
            }
        };
        if d0 >= self.d_fail {
            return (d0, Some(d0));
        }
        let d_end = d_of(tau_r, l);
        if d_end < self.d_fail {
            advance(tau_r, l);
            return (self.damage_of(pb, l), None);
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
        (self.damage_of(pb, l), Some(self.d_fail))
    }

    /// Dissipation of the critical regime: the integral of the bracket over its ΔD with F
    /// frozen at F_{n+1} (§22.5 step 6), by `damage_release`.
    pub(super) fn critical_dissipation(
        &self,
        f1: &Mat3,
        j_n: f64,
        theta_n: f64,
        d0: f64,
        d1: f64,
    ) -> f64 {
        let j = det(f1);
        let theta = self.theta_at(j, j_n, theta_n);
        let (_, eos, tr_bbar) = self.stress(f1, theta, d0, false);
        self.damage_release(&eos, tr_bbar, d0, d1)
    }

    /// Dissipation of a damage increment d0 → d1 at one state (§22.5 steps 5.6 and 6,
    /// §23.2): the integral of the bracket [a_p χ_p ρ0 E + ½ a_G G0 (tr b̄ − 3)] over D,
    /// which is the drop W(d0) − W(d1) of the stored energy at that state (written through
    /// the drops of the factors, free of cancellation). Taken exactly, not as the bracket at
    /// d0 times ΔD: the bracket jumps where the κ1 floor of eq. 6 takes over (χ_p → 0) and
    /// where the κ2 floor of a material that cannot fail does, and a large increment across
    /// either would book energy that W never held. With failure on,
    /// the integral stops at D_fail, where the failure's own release (step 8) takes over.
    #[inline]
    pub(super) fn damage_release(&self, eos: &EosPoint, tr_bbar: f64, d0: f64, d1: f64) -> f64 {
        let d1 = if self.effects.failure {
            d1.min(self.d_fail)
        } else {
            d1
        };
        if d1 <= d0 {
            return 0.0;
        }
        // W = κ_p ρ0 E + ½ κ_G G0 (tr b̄ − 3) (§23.2), linear in each factor
        let (dk_p, dk_g) = self.degradation.factor_drops(d0, d1, eos.pressure);
        dk_p * self.rho0 * eos.energy + 0.5 * dk_g * self.g0 * (tr_bbar - 3.0)
    }
}

//! Bounded-Pareto flaw distribution (paper eq. 11, MODEL_SPEC §6.1) and its discretisation
//! into bins (§6.2, §22.1 item 6). Bins are numbered from the largest flaws down.
#![forbid(unsafe_code)]

use crate::params::{BinRule, Params};

/// One flaw family: number density, representative size and crack-length cap.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlawBin {
    /// Number density w_k \[1/m^3\].
    pub density: f64,
    /// Representative flaw size s_k \[m\].
    pub size: f64,
    /// Lower and upper edge of the bin \[m\] (equal for the midpoint rule's point bins).
    pub edges: (f64, f64),
    /// Wing-length cap l_max = max(0, w^{-1/3} − s) (eq. 8.7, clamped, H-16).
    pub max_wing_length: f64,
}

/// The bounded Pareto distribution on [s_min, s_max] with exponent α.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundedPareto {
    /// s_min \[m\].
    pub s_min: f64,
    /// s_max \[m\].
    pub s_max: f64,
    /// α [-].
    pub alpha: f64,
}

impl BoundedPareto {
    /// Probability density g(s), eq. (6.1) (paper eq. 11).
    pub fn pdf(&self, s: f64) -> f64 {
        if s < self.s_min || s > self.s_max {
            return 0.0;
        }
        let a = self.alpha;
        // H-24: (α/s)(s_min/s)^α / (1 − (s_min/s_max)^α) with the normalisation by expm1:
        // the literal s_min^α s^{−α−1} is 0·∞ for large α, and 1 − r^α rounds to 0 for tiny α.
        a / s * (self.s_min / s).powf(a) / (-(a * (self.s_min / self.s_max).ln()).exp_m1())
    }

    /// Cumulative distribution F(s), eq. (6.2).
    pub fn cdf(&self, s: f64) -> f64 {
        if s <= self.s_min {
            return 0.0;
        }
        if s >= self.s_max {
            return 1.0;
        }
        let a = self.alpha;
        // -expm1(a ln(smin/s)) / -expm1(a ln(smin/smax)): accurate for small alpha too.
        (-(a * (self.s_min / s).ln()).exp_m1()) / (-(a * (self.s_min / self.s_max).ln()).exp_m1())
    }

    /// Probability mass F(hi) − F(lo) of [lo, hi], written without the cancellation of two
    /// CDF values near 1 (the largest bins): (s_min/lo)^α (1 − (lo/hi)^α)/(1 − (s_min/s_max)^α).
    pub fn mass(&self, lo: f64, hi: f64) -> f64 {
        let (lo, hi) = (lo.max(self.s_min), hi.min(self.s_max));
        if hi <= lo {
            return 0.0;
        }
        let a = self.alpha;
        // ln(x/y) as ln1p((x − y)/y): exact differences of close sizes (Sterbenz) keep the
        // logarithms accurate when the bin or the whole distribution is narrow.
        let ln_ratio = |x: f64, y: f64| ((x - y) / y).ln_1p();
        (a * ln_ratio(self.s_min, lo)).exp() * (-(a * ln_ratio(lo, hi)).exp_m1())
            / (-(a * ln_ratio(self.s_min, self.s_max)).exp_m1())
    }

    /// n-th raw moment of the distribution restricted to [a, b], eq. (6.4), with the α = n
    /// special case evaluated in a form that is continuous across it (H-24).
    pub fn moment(&self, n: f64, a: f64, b: f64) -> f64 {
        let al = self.alpha;
        if b <= a {
            return a.powf(n);
        }
        let ln_ba = (b / a).ln();
        // Normalisation: 1 − (a/b)^α = −expm1(−α ln(b/a)).
        let norm = -(-al * ln_ba).exp_m1();
        // ∫_a^b α a^α s^{n−α−1} ds = α a^n ∫_0^{ln(b/a)} e^{(n−α)u} du
        let k = n - al;
        let integral = if (k * ln_ba).abs() < 1e-8 {
            ln_ba * (1.0 + 0.5 * k * ln_ba)
        } else {
            (k * ln_ba).exp_m1() / k
        };
        al * a.powf(n) * integral / norm
    }
}

/// The bins of one material, built once (spec 22.1 item 6).
pub fn build_bins(p: &Params) -> Vec<FlawBin> {
    let dist = BoundedPareto {
        s_min: p.min_flaw_size(),
        s_max: p.max_flaw_size(),
        alpha: p.pareto_exponent(),
    };
    let eta = p.flaw_density();
    let n = p.num_bins();
    let cap = |w: f64, s: f64| {
        if w > 0.0 {
            (w.powf(-1.0 / 3.0) - s).max(0.0)
        } else {
            0.0
        }
    };
    let mut bins = Vec::with_capacity(n);
    match p.bin_rule() {
        BinRule::ExactUniform | BinRule::ExactLogarithmic => {
            let edge = |j: usize| -> f64 {
                if j == 0 {
                    return dist.s_max;
                }
                if j == n {
                    return dist.s_min;
                }
                let f = j as f64 / n as f64;
                match p.bin_rule() {
                    BinRule::ExactUniform => dist.s_max - f * (dist.s_max - dist.s_min),
                    _ => dist.s_max * (dist.s_min / dist.s_max).powf(f),
                }
            };
            for k in 0..n {
                let (hi, lo) = (edge(k), edge(k + 1));
                // (6.7): w_k = η [F(e_k) − F(e_{k+1})], s_k = M3(e_{k+1}, e_k)^{1/3}
                let w = eta * dist.mass(lo, hi);
                let s = dist.moment(3.0, lo, hi).cbrt();
                bins.push(FlawBin {
                    density: w,
                    size: s,
                    edges: (lo, hi),
                    max_wing_length: cap(w, s),
                });
            }
        }
        BinRule::Midpoint => {
            // (6.5)–(6.6): s_k = s_max − (k + ½)Δs, w_k = η g(s_k) Δs.
            let ds = (dist.s_max - dist.s_min) / n as f64;
            for k in 0..n {
                let s = dist.s_max - (k as f64 + 0.5) * ds;
                let w = eta * dist.pdf(s) * ds;
                bins.push(FlawBin {
                    density: w,
                    size: s,
                    edges: (s - 0.5 * ds, s + 0.5 * ds),
                    max_wing_length: cap(w, s),
                });
            }
        }
    }
    bins
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn with(name: &str, sets: &[(&str, f64)]) -> Params {
        let mut p = Params::preset(name).unwrap();
        for &(k, v) in sets {
            p.set_unchecked(crate::params::property_index(k).unwrap(), v);
        }
        p.validate().unwrap();
        p
    }

    /// §17.5: exact moments of the presets' distributions.
    #[test]
    fn pareto_moments_match_spec() {
        let b = BoundedPareto {
            s_min: 1e-6,
            s_max: 1e-3,
            alpha: 4.5,
        };
        assert_relative_eq!(b.moment(1.0, 1e-6, 1e-3), 1.285714e-6, max_relative = 1e-6);
        assert_relative_eq!(b.moment(3.0, 1e-6, 1e-3), 2.999905e-18, max_relative = 1e-6);
        let p = BoundedPareto {
            s_min: 1e-6,
            s_max: 75e-6,
            alpha: 3.0,
        };
        assert_relative_eq!(p.moment(1.0, 1e-6, 75e-6), 1.499737e-6, max_relative = 1e-6);
        assert_relative_eq!(
            p.moment(3.0, 1e-6, 75e-6),
            1.295250e-17,
            max_relative = 1e-6
        );
    }

    /// The α = n special case of (6.4) is the limit of the general formula.
    #[test]
    fn moment_continuous_at_alpha_equal_n() {
        for n in [1.0, 2.0, 3.0, 6.0] {
            let at = BoundedPareto {
                s_min: 1e-6,
                s_max: 1e-4,
                alpha: n,
            };
            let exact = n * 1e-6f64.powf(n) * (100.0f64).ln() / (1.0 - (0.01f64).powf(n));
            assert_relative_eq!(at.moment(n, 1e-6, 1e-4), exact, max_relative = 1e-10);
            let near = BoundedPareto {
                alpha: n * (1.0 + 1e-7),
                ..at
            };
            assert_relative_eq!(near.moment(n, 1e-6, 1e-4), exact, max_relative = 1e-5);
        }
    }

    /// §17.5: Pyrex, 5 uniform exact-mass bins.
    #[test]
    fn pyrex_uniform_exact_bins() {
        let p = with("pyrex", &[("num_bins", 5.0), ("bin_rule", 0.0)]);
        let bins = build_bins(&p);
        let w = [1.106638e7, 3.051400e7, 1.210723e8, 1.093147e9, 4.998744e12];
        let s = [
            66.790583e-6,
            51.764220e-6,
            36.562505e-6,
            20.854651e-6,
            2.023240e-6,
        ];
        for k in 0..5 {
            assert_relative_eq!(bins[k].density, w[k], max_relative = 1e-6);
            assert_relative_eq!(bins[k].size, s[k], max_relative = 1e-6);
        }
        assert_moments(&bins, (5e12, 1e-12), 6.476248e-5);
        // and exactly η E[s³] (the identity of exact-mass bins, §6.7): round-off
        let pareto = BoundedPareto {
            s_min: 1e-6,
            s_max: 75e-6,
            alpha: 3.0,
        };
        let sws3: f64 = bins.iter().map(|b| b.density * b.size.powi(3)).sum();
        assert_relative_eq!(
            sws3,
            5e12 * pareto.moment(3.0, 1e-6, 75e-6),
            max_relative = 1e-12
        );
    }

    /// Σw (to its relative tolerance) and Σws³ (to 1e-6 relative) of the bins.
    fn assert_moments(bins: &[FlawBin], (sum_w, tol_w): (f64, f64), sum_ws3: f64) {
        let sw: f64 = bins.iter().map(|b| b.density).sum();
        assert_relative_eq!(sw, sum_w, max_relative = tol_w);
        let sws3: f64 = bins.iter().map(|b| b.density * b.size.powi(3)).sum();
        assert_relative_eq!(sws3, sum_ws3, max_relative = 1e-6);
    }

    /// §17.5: Pyrex, 5 midpoint bins (PTR rule).
    #[test]
    fn pyrex_midpoint_bins() {
        let p = with("pyrex", &[("num_bins", 5.0), ("bin_rule", 2.0)]);
        let bins = build_bins(&p);
        let w = [1.063083e7, 2.856395e7, 1.064681e8, 7.663057e8, 4.458994e10];
        let s = [67.6e-6, 52.8e-6, 38.0e-6, 23.2e-6, 8.4e-6];
        for k in 0..5 {
            assert_relative_eq!(bins[k].density, w[k], max_relative = 1e-6);
            assert_relative_eq!(bins[k].size, s[k], max_relative = 1e-9);
        }
    }

    /// §17.5: basalt midpoint bins, N_b = 10: Σw = 5.518191e10, Σws³ = 8.037792e-3.
    #[test]
    fn basalt_midpoint_bins() {
        let p = with("basalt", &[("num_bins", 10.0), ("bin_rule", 2.0)]);
        let bins = build_bins(&p);
        assert_relative_eq!(bins[0].density, 5.653192e3, max_relative = 1e-6);
        assert_relative_eq!(bins[9].density, 5.503085e10, max_relative = 1e-6);
        assert_moments(&bins, (5.518191e10, 1e-6), 8.037792e-3);
    }

    /// Exact-mass logarithmic bins hold the whole density and third moment for any N_b.
    #[test]
    fn log_bins_exact_mass() {
        for n in [1.0, 7.0, 20.0, 160.0] {
            let p = with("basalt", &[("num_bins", n)]);
            let bins = build_bins(&p);
            let sw: f64 = bins.iter().map(|b| b.density).sum();
            assert_relative_eq!(sw, 3e17, max_relative = 1e-12);
            let sws3: f64 = bins.iter().map(|b| b.density * b.size.powi(3)).sum();
            // Σ w s³ = η E[s³] is an identity of exact-mass bins (s_k³ is the bin's third
            // moment, §6.7): round-off over the bins. η E[s³] = 0.89997 (§17.5, printed to
            // 5 digits: half a unit is 5e-6).
            let pareto = BoundedPareto {
                s_min: 1e-6,
                s_max: 1e-3,
                alpha: 4.5,
            };
            assert_relative_eq!(
                sws3,
                3e17 * pareto.moment(3.0, 1e-6, 1e-3),
                max_relative = 1e-12
            );
            assert!((sws3 - 0.89997).abs() <= 5e-6, "{sws3}");
            assert!(bins.iter().all(|b| b.max_wing_length >= 0.0));
        }
    }
}

//! Per-point flaw realisations (EXTENSIONS_SPEC §E2.3): a fully specified integer random
//! stream, a Poisson sampler whose result depends on that stream only, and the bin counts of
//! one point.
//!
//! Reproducibility. Every draw is made from [`SplitMix64`] (Steele, Lea and Flood 2014; the
//! reference C code of Vigna, <https://prng.di.unimi.it/splitmix64.c>), whose output is
//! defined by 64-bit integer arithmetic alone. Uniform variates are `(x >> 11) + ½` times
//! 2⁻⁵³, exact in f64. The Poisson sampler uses only IEEE-754 basic operations (+, −, ×,
//! ÷, √, floor), which are correctly rounded on every conforming platform, and logarithms
//! and exponentials written here in those operations ([`det_ln`], [`det_exp`]) instead of
//! the platform's libm, whose last bit differs between platforms and could flip an
//! acceptance test and so an integer draw. The same seed and volume therefore give the same
//! counts, bit for bit, on every platform.
//!
//! Poisson(λ), exact for every λ (E2.3 step 3): sequential-search inversion for λ < 10, and
//! Hörmann's transformed rejection with squeeze (PTRS; W. Hörmann, "The transformed
//! rejection method for generating Poisson random variables", Insurance: Mathematics and
//! Economics 12 (1993) 39–45) for λ ≥ 10. Counts are f64 (λ reaches 10¹¹).
#![forbid(unsafe_code)]

/// SplitMix64: a 64-bit state advanced by the golden-ratio increment and mixed by the
/// finaliser of Stafford's "Mix13" (the reference algorithm; its output for a given seed is
/// fixed by integer arithmetic).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

/// The SplitMix64 finaliser (Mix13): a bijection of u64 that scatters every input bit.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl SplitMix64 {
    /// The stream starting from `seed`.
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64 { state: seed }
    }

    /// Next 64-bit output.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        mix64(self.state)
    }

    /// A uniform variate in the open interval (0, 1): ((x >> 11) + ½) 2⁻⁵³, exact.
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) * (1.0 / 9_007_199_254_740_992.0)
    }
}

/// The seed of one point from a global seed and a persistent point id (a host particle
/// index, or element × 64 + integration point; E2.3 step 7): two rounds of [`mix64`], so
/// that neighbouring ids give unrelated streams. Independent of order and threading.
pub fn point_seed(global: u64, id: u64) -> u64 {
    mix64(mix64(global ^ 0x6a09_e667_f3bc_c908).wrapping_add(id))
}

/// ln 2 split so that `e * LN2_HI` is exact for |e| < 2¹¹ (fdlibm's constants).
const LN2_HI: f64 = 6.931_471_803_691_238e-1;
const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;

/// ln x for finite x > 0 in IEEE basic operations only (platform-independent to the bit):
/// x = 2^e m with m in [√½, √2), ln m = 2 atanh f with f = (m − 1)/(m + 1), |f| ≤ 0.1716,
/// summed to f²³ (the next term is below 1e-18 of ln m). Relative error a few ulp.
pub fn det_ln(x: f64) -> f64 {
    debug_assert!(x > 0.0 && x.is_finite());
    let (mut x, mut e) = (x, 0i64);
    if x < f64::MIN_POSITIVE {
        x *= 18_014_398_509_481_984.0; // 2^54: subnormal to normal
        e -= 54;
    }
    let bits = x.to_bits();
    e += ((bits >> 52) & 0x7ff) as i64 - 1023;
    let mut m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
    if m > std::f64::consts::SQRT_2 {
        m *= 0.5;
        e += 1;
    }
    let f = (m - 1.0) / (m + 1.0);
    let f2 = f * f;
    // 2 atanh f = 2 (f + f³/3 + ... + f²³/23), Horner in f².
    let mut p = 1.0 / 23.0;
    for k in (0..11).rev() {
        p = p * f2 + 1.0 / (2 * k + 1) as f64;
    }
    let e = e as f64;
    e * LN2_HI + (2.0 * f * p + e * LN2_LO)
}

/// e^x for finite x in IEEE basic operations only: x = n ln 2 + r with |r| ≤ ½ ln 2, e^r by
/// its Taylor series to r¹⁷ (remainder below 1e-18), times 2ⁿ. Relative error a few ulp;
/// 0 below −745, +∞ above 709.
pub fn det_exp(x: f64) -> f64 {
    if x < -745.0 {
        return 0.0;
    }
    if x > 709.0 {
        return f64::INFINITY;
    }
    let n = (x * std::f64::consts::LOG2_E + 0.5).floor();
    let r = (x - n * LN2_HI) - n * LN2_LO;
    let mut p = 1.0;
    for k in (1..=17).rev() {
        p = 1.0 + p * r / k as f64;
    }
    // 2ⁿ in two factors so that n down to −1074 stays representable.
    let n = n as i64;
    let (a, b) = (n / 2, n - n / 2);
    let pow2 = |k: i64| f64::from_bits(((k + 1023) as u64) << 52);
    p * pow2(a) * pow2(b)
}

/// ln k! for a whole number k ≥ 0: the exact product below 23 (k! is exact in f64 to 22!),
/// else Stirling's series to the x⁻⁷ term at x = k + 1 (error below 1e-16).
fn ln_factorial(k: f64) -> f64 {
    if k < 23.0 {
        let mut p = 1.0;
        let mut i = 2.0;
        while i <= k {
            p *= i;
            i += 1.0;
        }
        return det_ln(p);
    }
    let x = k + 1.0;
    let ix2 = 1.0 / (x * x);
    // ln Γ(x) = (x − ½) ln x − x + ½ ln 2π + 1/(12x) − 1/(360x³) + 1/(1260x⁵) − 1/(1680x⁷)
    let series = (1.0 / 12.0 - ix2 * (1.0 / 360.0 - ix2 * (1.0 / 1260.0 - ix2 / 1680.0))) / x;
    (x - 0.5) * det_ln(x) - x + 0.918_938_533_204_672_7 + series
}

/// A Poisson(λ) variate (λ ≥ 0 finite) from `rng`, as f64: inversion for λ < 10, PTRS for
/// λ ≥ 10 (module docs). λ = 0 gives 0 without a draw.
pub fn poisson(lambda: f64, rng: &mut SplitMix64) -> f64 {
    if lambda <= 0.0 {
        return 0.0;
    }
    if lambda < 10.0 {
        // Sequential search: the smallest k with U ≤ F(k). The tail beyond k = 200 holds
        // less than 1e-150 of the mass at λ < 10.
        let u = rng.uniform();
        let mut p = det_exp(-lambda);
        let mut f = p;
        let mut k = 0.0;
        while u > f && k < 200.0 {
            k += 1.0;
            p *= lambda / k;
            f += p;
        }
        return k;
    }
    // PTRS (Hörmann 1993, algorithm PTRS), its constants as published.
    let slam = lambda.sqrt();
    let loglam = det_ln(lambda);
    let b = 0.931 + 2.53 * slam;
    let a = -0.059 + 0.02483 * b;
    let inv_alpha = 1.1239 + 1.1328 / (b - 3.4);
    let v_r = 0.9277 - 3.6224 / (b - 2.0);
    loop {
        let u = rng.uniform() - 0.5;
        let v = rng.uniform();
        let us = 0.5 - u.abs();
        let k = ((2.0 * a / us + b) * u + lambda + 0.43).floor();
        if us >= 0.07 && v <= v_r {
            return k;
        }
        if k < 0.0 || (us < 0.013 && v > us) {
            continue;
        }
        // ln(V α⁻¹/(a/us² + b)) ≤ −λ + k ln λ − ln k!
        let lhs = det_ln(v) + det_ln(inv_alpha) - det_ln(a / (us * us) + b);
        if lhs <= -lambda + k * loglam - ln_factorial(k) {
            return k;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SplitMix64 reference outputs for seed 1234567, from Vigna's reference C code
    /// (splitmix64.c, `x = 1234567; next()` five times).
    #[test]
    fn splitmix64_reference_vectors() {
        let mut r = SplitMix64::new(1_234_567);
        let want: [u64; 5] = [
            6_457_827_717_110_365_317,
            3_203_168_211_198_807_973,
            9_817_491_932_198_370_423,
            4_593_380_528_125_082_431,
            16_408_922_859_458_223_821,
        ];
        for w in want {
            assert_eq!(r.next_u64(), w);
        }
    }

    /// det_ln and det_exp agree with the correctly rounded values to a few ulp over the
    /// ranges the sampler uses (and ln 1 = 0, e^0 = 1 exactly).
    #[test]
    fn deterministic_ln_exp_accuracy() {
        assert_eq!(det_ln(1.0), 0.0);
        assert_eq!(det_exp(0.0), 1.0);
        assert!((det_ln(2.0) - std::f64::consts::LN_2).abs() <= 2.0 * f64::EPSILON);
        assert!((det_exp(1.0) - std::f64::consts::E).abs() <= 4.0 * f64::EPSILON);
        let mut r = SplitMix64::new(7);
        for _ in 0..10_000 {
            let u = r.uniform();
            let x = (u * 60.0 - 30.0) * 23.0; // 10^-300 .. 10^300
            let y = 10f64.powf(x / 23.0 * 10.0);
            let rel = (det_ln(y) - y.ln()).abs() / y.ln().abs().max(1e-300);
            assert!(
                rel <= 4e-16 || (det_ln(y) - y.ln()).abs() <= 4e-16,
                "ln {y}"
            );
            let z = -u * 700.0;
            let rel = (det_exp(z) - z.exp()).abs() / z.exp();
            assert!(rel <= 1e-14, "exp {z}: {rel}");
        }
    }

    /// Sample mean and variance of Poisson(λ) within 5 standard errors of λ (the variance's
    /// standard error from the fourth central moment λ + 3λ², n draws), for the inversion
    /// and PTRS ranges and across their boundary.
    #[test]
    fn poisson_moments() {
        let n = 40_000usize;
        for (i, &lam) in [0.035405, 0.7, 3.0, 9.99, 10.0, 37.0, 1e4, 1e11]
            .iter()
            .enumerate()
        {
            let mut r = SplitMix64::new(point_seed(11, i as u64));
            let xs: Vec<f64> = (0..n).map(|_| poisson(lam, &mut r)).collect();
            assert!(xs.iter().all(|&x| x >= 0.0 && x.fract() == 0.0));
            let mean = xs.iter().sum::<f64>() / n as f64;
            let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            let se_mean = (lam / n as f64).sqrt();
            assert!(
                (mean - lam).abs() <= 5.0 * se_mean,
                "λ = {lam}: mean {mean}"
            );
            let se_var = ((lam + 2.0 * lam * lam) / n as f64).sqrt();
            assert!((var - lam).abs() <= 5.0 * se_var, "λ = {lam}: var {var}");
        }
    }

    /// P(0) = e^{−λ} (E3.3: bin 0 of basalt at 1e-6 m³, λ = 0.035405, P(empty) = 0.96521)
    /// and P(k) of PTRS at λ = 20 against the pmf, within 5 binomial standard errors.
    #[test]
    fn poisson_pmf() {
        let n = 100_000usize;
        let mut r = SplitMix64::new(3);
        let zeros = (0..n).filter(|_| poisson(0.035405, &mut r) == 0.0).count();
        let p0 = 0.96521;
        let se = (p0 * (1.0 - p0) / n as f64).sqrt();
        assert!((zeros as f64 / n as f64 - p0).abs() <= 5.0 * se);
        let lam: f64 = 20.0;
        let mut counts = [0usize; 40];
        for _ in 0..n {
            let k = poisson(lam, &mut r) as usize;
            if k < 40 {
                counts[k] += 1;
            }
        }
        let mut pk = (-lam).exp();
        for (k, &c) in counts.iter().enumerate() {
            if k > 0 {
                pk *= lam / k as f64;
            }
            let se = (pk * (1.0 - pk) / n as f64).sqrt();
            assert!(
                (c as f64 / n as f64 - pk).abs() <= 5.0 * se + 1e-5,
                "k = {k}: {} vs {pk}",
                c as f64 / n as f64
            );
        }
    }

    /// The stream of one seed is reproducible and different seeds give different streams.
    #[test]
    fn seeds_reproducible_and_distinct() {
        let draw = |s| {
            let mut r = SplitMix64::new(point_seed(42, s));
            (0..8).map(|_| poisson(1e3, &mut r)).collect::<Vec<_>>()
        };
        assert_eq!(draw(5), draw(5));
        assert_ne!(draw(5), draw(6));
        assert_ne!(point_seed(1, 2), point_seed(2, 1));
    }
}

//! Per-point flaw realisations (`flaw_sampling` = 1, EXTENSIONS_SPEC §E2.3): the state, the
//! statistics of the counts against E3.3, reproducibility, and the size effect of E2.5.

use tonge_ramesh::driver::{run_point, run_point_sampled, DriverOptions, Path};
use tonge_ramesh::flaws::BoundedPareto;
use tonge_ramesh::sampling::point_seed;
use tonge_ramesh::{Material, Params, UpdateErrorKind};

fn material(name: &str, sampling: bool) -> Material {
    let mut p = Params::preset(name).unwrap();
    p.set("flaw_sampling", if sampling { 1.0 } else { 0.0 })
        .unwrap();
    Material::new(p).unwrap()
}

fn sampled(m: &Material, v: f64, seed: u64) -> Vec<f64> {
    let mut s = vec![0.0; m.state_len()];
    m.init_state_sampled(&mut s, v, seed).unwrap();
    s
}

/// The counts n_k = w'_k V of a sampled state.
fn counts(m: &Material, s: &[f64], v: f64) -> Vec<f64> {
    let i = m.layout().flaw_densities.unwrap();
    s[i..i + m.layout().num_bins]
        .iter()
        .map(|w| (w * v).round())
        .collect()
}

/// Slots only when on: 1 + 2 N_b more, after the others; off, the layout is unchanged.
#[test]
fn slots_only_when_on() {
    let (off, on) = (material("basalt", false), material("basalt", true));
    assert_eq!(on.state_len(), off.state_len() + 1 + 2 * 20);
    assert!(off.layout().flaw_volume.is_none() && off.layout().flaw_densities.is_none());
    assert_eq!(on.layout().flaw_volume, Some(off.state_len()));
    let mut p = Params::preset("basalt").unwrap();
    p.set("damage_model", 0.0).unwrap();
    p.set("flaw_sampling", 1.0).unwrap();
    let elastic = Material::new(p).unwrap();
    assert!(!elastic.effects().flaw_sampling && elastic.layout().flaw_volume.is_none());
}

/// E3.3: Σ_k λ_k = η_f V exactly (3.0e5 at 1e-12 m³); bin 0 at 1e-6 m³ (edges 10^-3.15 and
/// 10^-3 m) has λ_0 = η V (s_min/e_1)^α (1 − (e_1/s_max)^α)/(1 − (s_min/s_max)^α)
/// = 3e11 · 10^-12.825 (1 − 10^-0.675)/(1 − 10^-13.5) = 0.0354002 (E3.3 prints 0.035405,
/// 1.4e-4 away), P(empty) = e^-λ_0 = 0.96522 (E3.3: 0.96521).
#[test]
fn bin_means_match_e33() {
    let m = material("basalt", true);
    let lam: f64 = m.bins().iter().map(|b| b.density * 1e-12).sum();
    assert!((lam - 3.0e5).abs() <= 1e-10 * 3.0e5, "{lam}");
    let l0 = m.bins()[0].density * 1e-6;
    let hand = 3e11 * 10f64.powf(-12.825) * (1.0 - 10f64.powf(-0.675)) / (1.0 - 10f64.powf(-13.5));
    assert!((l0 - hand).abs() <= 1e-11 * hand, "{l0} vs {hand}");
    assert!((l0 - 0.035405).abs() <= 2e-4 * 0.035405);
    assert!(((-l0).exp() - 0.96521).abs() <= 2e-5);
}

/// The same seed and volume give a bit-identical state; another seed or volume another one;
/// the densities are whole counts over V and the caps follow (8.7) with w'_k.
#[test]
fn reproducible_realisations() {
    let m = material("basalt", true);
    let a = sampled(&m, 1e-9, 17);
    let b = sampled(&m, 1e-9, 17);
    assert_eq!(
        a.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        b.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
    assert_ne!(a, sampled(&m, 1e-9, 18));
    assert_ne!(a, sampled(&m, 2e-9, 17));
    let lay = m.layout();
    assert_eq!(a[lay.flaw_volume.unwrap()], 1e-9);
    for (k, bin) in m.bins().iter().enumerate() {
        let w = a[lay.flaw_densities.unwrap() + k];
        let n = w * 1e-9;
        assert!(
            (n - n.round()).abs() < 1e-6 * n.max(1.0),
            "bin {k}: n = {n}"
        );
        let cap = a[lay.wing_caps.unwrap() + k];
        let want = if n > 0.5 {
            ((1e-9 / n.round()).cbrt() - bin.size).max(0.0)
        } else {
            0.0
        };
        assert!(
            (cap - want).abs() <= 1e-12 * want.max(1e-9),
            "bin {k}: {cap} vs {want}"
        );
    }
}

/// E3.3 at V = 1e-6 m³: over 1e5 realisations the sample mean of n_k lies within 4σ of λ_k
/// (σ = √(λ_k/N), Poisson variance) for every bin, and the mean of Σ w'_k s_k³ within 1 % of
/// η E[s³] = 0.900.
#[test]
fn mean_counts_within_poisson_bounds() {
    let m = material("basalt", true);
    let v = 1e-6;
    let n = 100_000;
    let nb = m.bins().len();
    let mut sum = vec![0.0; nb];
    let mut sws3 = 0.0;
    let mut s = vec![0.0; m.state_len()];
    for i in 0..n {
        m.init_state_sampled(&mut s, v, point_seed(5, i)).unwrap();
        for (k, c) in counts(&m, &s, v).into_iter().enumerate() {
            sum[k] += c;
            sws3 += c / v * m.bins()[k].size.powi(3);
        }
    }
    for (k, bin) in m.bins().iter().enumerate() {
        let lam = bin.density * v;
        let mean = sum[k] / n as f64;
        let sigma = (lam / n as f64).sqrt();
        assert!(
            (mean - lam).abs() <= 4.0 * sigma,
            "bin {k}: {mean} vs {lam}"
        );
    }
    let m3 = sws3 / n as f64;
    assert!((m3 - 0.900).abs() <= 0.009, "{m3}");
}

/// E3.3 at V = 1e-12 m³: the fraction of points with at least one flaw in the seven largest
/// bins (sizes above e_7 = 10^-4.05 m) is 1 − exp(−Λ), Λ = η V [F(s_max) − F(e_7)] from the
/// bounded Pareto (paper eq. 11), within 4 binomial σ over 1e5 points.
#[test]
fn rare_large_flaws_at_small_volume() {
    let m = material("basalt", true);
    let v = 1e-12;
    let e7 = 1e-3 * 10f64.powf(-3.0 * 7.0 / 20.0);
    let (a, smin, smax) = (4.5, 1e-6, 1e-3);
    let tail = ((smin / e7).powf(a) - (smin / smax).powf(a)) / (1.0 - (smin / smax).powf(a));
    let big_lambda = 3e17 * v * tail;
    let p = 1.0 - (-big_lambda).exp();
    let n = 100_000u64;
    let mut s = vec![0.0; m.state_len()];
    let mut hits = 0u64;
    for i in 0..n {
        m.init_state_sampled(&mut s, v, point_seed(9, i)).unwrap();
        if counts(&m, &s, v)[..7].iter().any(|&c| c > 0.0) {
            hits += 1;
        }
    }
    let sigma = (p * (1.0 - p) / n as f64).sqrt();
    let frac = hits as f64 / n as f64;
    assert!((frac - p).abs() <= 4.0 * sigma, "{frac} vs {p}");
    // and the check of the formula against the library's own bin masses
    let dist = BoundedPareto {
        s_min: smin,
        s_max: smax,
        alpha: a,
    };
    assert!((dist.mass(e7, smax) - tail).abs() <= 1e-9 * tail);
}

/// A state initialised without a realisation is refused by the update (state and stress
/// untouched); bad volumes and a material without sampling are refused by the init.
#[test]
fn unsampled_and_bad_input_refused() {
    let m = material("basalt", true);
    let mut s = vec![0.0; m.state_len()];
    m.init_state(&mut s).unwrap();
    let before = s.clone();
    let mut sig = [1.0; 6];
    let f1 = tonge_ramesh::tensor::diag(0.999, 1.0, 1.0);
    let e = m
        .update(1e-7, &tonge_ramesh::tensor::IDENTITY, &f1, &mut sig, &mut s)
        .unwrap_err();
    assert_eq!(e.kind, UpdateErrorKind::InvalidArgument);
    assert!(e.message.contains("flaw_volume"), "{}", e.message);
    assert_eq!((s, sig), (before, [1.0; 6]));
    // a negative sampled density or cap is refused, naming the slot
    let mut s = sampled(&m, 1e-9, 1);
    for slot in ["flaw_density_3", "wing_cap_7"] {
        let i = m.layout().offset(slot).unwrap();
        let keep = s[i];
        s[i] = -1.0;
        let before = s.clone();
        let e = m
            .update(1e-7, &tonge_ramesh::tensor::IDENTITY, &f1, &mut sig, &mut s)
            .unwrap_err();
        assert_eq!(e.kind, UpdateErrorKind::NonPhysical);
        assert!(e.message.contains(slot), "{}", e.message);
        assert_eq!(s, before);
        s[i] = keep;
    }
    let mut s = vec![7.0; m.state_len()];
    for v in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = m.init_state_sampled(&mut s, v, 1).unwrap_err();
        assert!(e.message.contains("volume"), "{}", e.message);
        assert!(s.iter().all(|&x| x == 7.0));
    }
    let off = material("basalt", false);
    let mut s = vec![0.0; off.state_len()];
    let e = off.init_state_sampled(&mut s, 1e-9, 1).unwrap_err();
    assert!(e.message.contains("flaw_sampling"), "{}", e.message);
}

fn opts() -> DriverOptions {
    DriverOptions {
        rate: 1.0,
        strain_increment: 1e-5,
        ..Default::default()
    }
}

/// A tiny point (V = 1e-12 m³, most large-flaw bins empty) driven to failure: every stress
/// and state value stays finite, and empty bins keep l_k = 0 (E3.3: no NaN from empty bins).
#[test]
fn empty_bins_stay_inert_to_failure() {
    let m = material("basalt", true);
    let v = 1e-12;
    let mut s = sampled(&m, v, 3);
    let lay = m.layout().clone();
    let (iw, il) = (lay.flaw_densities.unwrap(), lay.wing_lengths.unwrap());
    let empty: Vec<usize> = (0..lay.num_bins).filter(|&k| s[iw + k] == 0.0).collect();
    assert!(empty.len() >= 5, "{empty:?}");
    let mut sig = [0.0; 6];
    let mut e = 0.0;
    let f = |e: f64| tonge_ramesh::tensor::diag((-e).exp(), (0.3 * e).exp(), (0.3 * e).exp());
    while s[lay.failed.unwrap()] == 0.0 && e < 0.1 {
        m.update(1e-6, &f(e), &f(e + 1e-4), &mut sig, &mut s)
            .unwrap();
        e += 1e-4;
        assert!(sig.iter().chain(&s).all(|x| x.is_finite()));
    }
    assert!(s[lay.damage.unwrap()] > 0.0);
    for k in empty {
        assert_eq!(s[il + k], 0.0, "empty bin {k} grew");
    }
}

/// E2.5: at V = 1 m³ every bin holds at least 3.5e4 flaws (λ_0 = 3.5e4), the densities are
/// within 0.6 % of w_k and the strength is the deterministic one to 1 %; at V = 1e-12 m³ the
/// largest bins are almost always empty and the mean strength of 12 points is higher than
/// the deterministic strength, with a spread between points.
#[test]
fn size_effect_in_compression() {
    let (det_m, m) = (material("basalt", false), material("basalt", true));
    let det = run_point(&det_m, &Path::UniaxialStress, &opts())
        .unwrap()
        .peak_stress_pa;
    let big = run_point_sampled(&m, &Path::UniaxialStress, &opts(), 1.0, 1)
        .unwrap()
        .peak_stress_pa;
    assert!((big - det).abs() <= 0.01 * det, "{big} vs {det}");
    let small: Vec<f64> = (0..12)
        .map(|i| {
            run_point_sampled(&m, &Path::UniaxialStress, &opts(), 1e-12, point_seed(2, i))
                .unwrap()
                .peak_stress_pa
        })
        .collect();
    let mean = small.iter().sum::<f64>() / small.len() as f64;
    assert!(mean > 1.02 * det, "mean {mean} vs deterministic {det}");
    let (lo, hi) = small
        .iter()
        .fold((f64::MAX, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    assert!(hi > lo, "no spread: {small:?}");
}

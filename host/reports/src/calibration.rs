//! Writes `docs/calibration.md`: uniaxial-stress compressive strength of both presets against
//! strain rate for each binning rule, and the flaw densities that `calibrate` finds for the
//! paper's quasi-static strengths (450 MPa basalt, 1 GPa Pyrex).
//!
//! It ends with the strength distribution against point volume with per-point flaw
//! realisations (`flaw_sampling` = 1, EXTENSIONS_SPEC §E2.5): mean, spread and Weibull fits.
//!
//! Run: `brittle report calibration [--quick] [--out docs]`
//! (`--quick` skips the slowest rate, 1e-2 1/s, which takes minutes).

use std::fmt::Write as _;
use std::time::Instant;

use tonge_ramesh::driver::{
    calibrate, run_point, run_point_sampled, Calibration, DriverOptions, Path, PointResult,
};
use tonge_ramesh::numfmt::plain;
use tonge_ramesh::{Material, Params};

const RULES: [(f64, &str); 3] = [
    (1.0, "exact-mass logarithmic (default)"),
    (0.0, "exact-mass uniform"),
    (2.0, "paper/PTR midpoint"),
];

fn params(name: &str, rule: f64) -> Params {
    let mut p = Params::preset(name).unwrap();
    p.set("bin_rule", rule).unwrap();
    p
}

fn strength(p: &Params, rate: f64) -> (PointResult, f64) {
    let m = Material::new(p.clone()).unwrap();
    let t = Instant::now();
    let r = run_point(
        &m,
        &Path::UniaxialStress,
        &DriverOptions {
            rate,
            ..Default::default()
        },
    )
    .unwrap_or_else(|e| panic!("driver failed at rate {} 1/s: {e}", plain(rate)));
    (r, t.elapsed().as_secs_f64())
}

/// The strain rates of the report \[1/s\] (`quick`: without the slowest, 1e-2 1/s).
fn rates(quick: bool) -> Vec<f64> {
    if quick {
        vec![1.0, 1e2, 1e3, 1e4, 1e5]
    } else {
        vec![1e-2, 1.0, 1e2, 1e3, 1e4, 1e5]
    }
}

/// Every (preset, rule, rate) run of the strength tables and its result.
struct Runs {
    /// (preset, index into [`RULES`], rate), in the order they were listed.
    jobs: Vec<(&'static str, usize, f64)>,
    /// The result of each job: the driver's result and its wall time \[s\].
    results: Vec<Option<(PointResult, f64)>>,
}

impl Runs {
    /// The result of preset `name` with rule `rule` at `rate`.
    fn get(&self, name: &str, rule: usize, rate: f64) -> (PointResult, f64) {
        let i = self
            .jobs
            .iter()
            .position(|&(n, r, x)| n == name && r == rule && x == rate)
            .unwrap();
        self.results[i].clone().unwrap()
    }
}

/// Runs every (preset, rule, rate) on `threads` threads, each taking the next job.
fn run_all(rates: &[f64], threads: usize) -> Runs {
    let jobs: Vec<(&str, usize, f64)> = ["basalt", "pyrex"]
        .iter()
        .flat_map(|&n| (0..RULES.len()).flat_map(move |r| rates.iter().map(move |&x| (n, r, x))))
        .collect();
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results = std::sync::Mutex::new(vec![None; jobs.len()]);
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(&(name, rule, rate)) = jobs.get(i) else {
                    break;
                };
                let r = strength(&params(name, RULES[rule].0), rate);
                results.lock().unwrap()[i] = Some(r);
            });
        }
    });
    let results = results.into_inner().unwrap();
    Runs { jobs, results }
}

/// One preset calibrated at 1 1/s.
struct Calibrated {
    /// Preset name.
    name: &'static str,
    /// The paper's quasi-static strength \[Pa\].
    target: f64,
    /// The preset's Table 1 flaw density \[1/m³\].
    table1_density: f64,
    /// The preset's strength at 1 1/s with its Table 1 density \[Pa\].
    base: f64,
    /// What `calibrate` found.
    c: Calibration,
}

/// Calibrates the flaw density of both presets to the paper's strengths at 1 1/s.
fn calibrate_presets(runs: &Runs) -> Vec<Calibrated> {
    let mut cal = Vec::new();
    for (name, target) in [("basalt", 450e6), ("pyrex", 1e9)] {
        let p = params(name, 1.0);
        let c = calibrate(
            &p,
            target,
            &DriverOptions {
                rate: 1.0,
                ..Default::default()
            },
        )
        .unwrap_or_else(|e| panic!("calibration of {name} failed: {e}"));
        let (base, _) = runs.get(name, 0, 1.0);
        cal.push(Calibrated {
            name,
            target,
            table1_density: p.flaw_density(),
            base: base.peak_stress_pa,
            c,
        });
    }
    cal
}

/// Writes `calibration.md` into `out` (`quick`: without the slowest rate); returns its path.
pub fn write(out: &std::path::Path, quick: bool) -> Result<std::path::PathBuf, String> {
    let rates = rates(quick);
    let started = Instant::now();
    // Every (preset, rule, rate) run, in parallel over the available cores.
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let runs = run_all(&rates, threads);
    let mut md = String::new();
    write_intro(&mut md, quick);
    for name in ["basalt", "pyrex"] {
        write_strength_table(&mut md, name, &rates, &runs);
    }
    // Calibration at 1 1/s, the quasi-static reference of the report.
    let cal = calibrate_presets(&runs);
    write_calibration_table(&mut md, &cal);
    write_how_close(&mut md, &runs, &cal);
    write_size_effect(&mut md, threads);
    writeln!(
        md,
        "\nWall time of this report: {:.0} s on {threads} threads.",
        started.elapsed().as_secs_f64()
    )
    .unwrap();
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let path = out.join("calibration.md");
    std::fs::write(&path, md).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(path)
}

/// The title, the generating command and how each strength is measured.
fn write_intro(md: &mut String, quick: bool) {
    writeln!(
        md,
        "# Calibration: uniaxial-stress strength against strain rate\n"
    )
    .unwrap();
    writeln!(
        md,
        "Generated by `brittle report calibration --out docs{}`; do not edit by hand.\n",
        if quick { " --quick" } else { "" }
    )
    .unwrap();
    writeln!(
        md,
        "Each value is the peak axial compressive stress of one material point driven by \
         `tonge_ramesh::driver::run_point` in uniaxial stress (lateral stresses held at zero by \
         Newton iteration, state frozen at t_n, MODEL_SPEC §23.5) at a constant axial Hencky \
         strain rate, with the driver's default strain increments of {:.0e} and the \
         library's default damage integration (equilibrium-limited, tol_D = 1e-3, \
         tol_l = 0.1, at most 1000 rate evaluations per increment; the driver cuts any \
         increment the update reports unreliable). Table 1 parameters, 20 bins, \
         self-consistent interaction, θ0 = 295 K.\n",
        DriverOptions::default().strain_increment
    )
    .unwrap();
}

/// The strength of preset `name` per binning rule and rate, and its damage at the peak.
fn write_strength_table(md: &mut String, name: &str, rates: &[f64], runs: &Runs) {
    writeln!(md, "## {name}\n").unwrap();
    write!(md, "| binning rule |").unwrap();
    for r in rates {
        write!(md, " {r:.0e} 1/s |").unwrap();
    }
    writeln!(md).unwrap();
    write!(md, "|---|").unwrap();
    for _ in rates {
        write!(md, "---:|").unwrap();
    }
    writeln!(md).unwrap();
    for (k, rule) in RULES.iter().enumerate() {
        write!(md, "| {} |", rule.1).unwrap();
        for &r in rates {
            let (res, _) = runs.get(name, k, r);
            write!(md, " {:.0} MPa |", res.peak_stress_pa / 1e6).unwrap();
        }
        writeln!(md).unwrap();
    }
    writeln!(md).unwrap();
    write!(md, "Damage at the peak (default rule):").unwrap();
    for &r in rates {
        let (res, _) = runs.get(name, 0, r);
        write!(md, " {:.0e} 1/s: {:.3};", r, res.damage_at_peak).unwrap();
    }
    writeln!(md, "\n").unwrap();
}

/// The flaw-density section: how `calibrate` works and its table of both presets.
fn write_calibration_table(md: &mut String, cal: &[Calibrated]) {
    writeln!(
        md,
        "## Flaw density for the paper's quasi-static strengths\n"
    )
    .unwrap();
    writeln!(
        md,
        "`brittle calibrate` (`tonge_ramesh::driver::calibrate`) brackets the flaw density by \
         factors of 10 and bisects on its logarithm until the strength at 1 1/s is within \
         0.1 % of the target, everything else held at Table 1 (default binning). Only \
         responses whose stress peaked count as strengths; a target outside the strengths \
         the decades reach is refused with both ends of that range.\n"
    )
    .unwrap();
    writeln!(md, "| preset | target | Table 1 density | strength with it | calibrated density | strength reached | driver runs |").unwrap();
    writeln!(md, "|---|---:|---:|---:|---:|---:|---:|").unwrap();
    for x in cal {
        let (name, target, c) = (x.name, x.target, &x.c);
        writeln!(
            md,
            "| {name} | {:.0} MPa | {:.2e} 1/m³ | {:.0} MPa | {:.3e} 1/m³ | {:.1} MPa | {} |",
            target / 1e6,
            x.table1_density,
            x.base / 1e6,
            c.flaw_density,
            c.strength_pa / 1e6,
            c.iterations
        )
        .unwrap();
    }
    writeln!(md).unwrap();
}

/// How close the Table 1 defaults come to the paper, the rate sensitivity, and why.
fn write_how_close(md: &mut String, runs: &Runs, cal: &[Calibrated]) {
    let ratio = |name: &str| {
        runs.get(name, 0, 1e4).0.peak_stress_pa / runs.get(name, 0, 1.0).0.peak_stress_pa
    };
    let (rb, rp) = (ratio("basalt"), ratio("pyrex"));
    writeln!(md, "## How close the defaults come, and why\n").unwrap();
    for x in cal {
        let (name, target, base, c) = (x.name, x.target, x.base, &x.c);
        writeln!(
            md,
            "- **{name}**: Table 1 gives {:.0} MPa at 1 1/s against the paper's {:.0} MPa \
             ({:+.1} %); the calibrated density is {:.2}× Table 1.",
            base / 1e6,
            target / 1e6,
            100.0 * (base - target) / target,
            c.flaw_density / Params::preset(name).unwrap().flaw_density()
        )
        .unwrap();
    }
    write_rate_sensitivity(md, rb, rp);
    write_why_differ(md);
}

/// The rate-sensitivity item: strength ratios from 1 to 1e4 1/s of basalt (`rb`) and Pyrex
/// (`rp`).
fn write_rate_sensitivity(md: &mut String, rb: f64, rp: f64) {
    writeln!(
        md,
        "- **Rate sensitivity**: from 1 to 1e4 1/s the strength grows ×{rb:.2} for basalt and \
         ×{rp:.2} for Pyrex{}. Basalt's limiting crack speed C_R/α_c = 584 m/s (α_c = 5) is five \
         times lower than Pyrex's 3197 m/s (α_c = 1), so its cracks lag the load sooner as the \
         rate rises; this is the paper's \"much greater rate sensitivity for basalt\".",
        if rb > rp {
            ", as the paper reports"
        } else {
            " — unlike the paper"
        }
    )
    .unwrap();
}

/// The item on why the numbers differ from the paper's.
fn write_why_differ(md: &mut String) {
    writeln!(
        md,
        "- **Why the numbers differ from the paper's**: the paper does not state its number of \
         bins or where each bin's representative size sits (MODEL_SPEC A-10); this library uses \
         exact-mass bins (Σw = η, Σws³ = η E[s³]) on logarithmic edges, the closed-face friction \
         rule for F_w, the self-consistent interaction of §7.4 with the tangent modulus, and \
         the critical-damage rule (9.1), all fixed by MODEL_SPEC §21. With the paper/PTR \
         midpoint rule the 20 bins miss almost all small flaws (Σw/η = 3.7e-6 for basalt, \
         §6.2), which is why that row differs most. Where a preset's Table 1 strength misses \
         the paper's value, the calibrated density above restores it, as the paper's own \
         section 3.2 fit did for its discretisation."
    )
    .unwrap();
}

/// Point volumes of the size-effect section \[m^3\].
const VOLUMES: [f64; 6] = [1e-12, 1e-10, 1e-8, 1e-6, 1e-4, 1e-2];

/// Realisations per preset and volume.
const REALISATIONS: usize = 64;

/// Peak uniaxial compressive strengths at 1 1/s of `n` sampled points of volume `v` (seeds
/// `point_seed(1, i)`, i = 0..n), on `threads` threads, in seed order.
fn sampled_strengths(name: &str, v: f64, n: usize, threads: usize) -> Vec<f64> {
    let mut p = Params::preset(name).unwrap();
    p.set("flaw_sampling", 1.0).unwrap();
    let m = Material::new(p).unwrap();
    let opts = DriverOptions {
        rate: 1.0,
        ..Default::default()
    };
    let next = std::sync::atomic::AtomicUsize::new(0);
    let out = std::sync::Mutex::new(vec![0.0; n]);
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                if i >= n {
                    break;
                }
                let seed = tonge_ramesh::sampling::point_seed(1, i as u64);
                let r = run_point_sampled(&m, &Path::UniaxialStress, &opts, v, seed)
                    .unwrap_or_else(|e| panic!("{name} at V = {v:e}: {e}"));
                out.lock().unwrap()[i] = r.peak_stress_pa;
            });
        }
    });
    out.into_inner().unwrap()
}

/// Two-parameter Weibull fit P(σ) = 1 − exp(−(σ/σ0)^m) by least squares of
/// ln(−ln(1 − F_i)) on ln σ_i with Bernard's median ranks F_i = (i − 0.3)/(n + 0.4):
/// returns (m, σ0).
fn weibull_fit(xs: &[f64]) -> (f64, f64) {
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len() as f64;
    let pts: Vec<(f64, f64)> = v
        .iter()
        .enumerate()
        .map(|(i, &x)| {
            let f = (i as f64 + 1.0 - 0.3) / (n + 0.4);
            (x.ln(), (-(1.0 - f).ln()).ln())
        })
        .collect();
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let m = sxy / sxx;
    (m, (mx - my / m).exp())
}

/// Mean and sample standard deviation.
fn mean_sd(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

/// The size-effect section: strength distribution against point volume with flaw sampling.
fn write_size_effect(md: &mut String, threads: usize) {
    let started = Instant::now();
    writeln!(
        md,
        "\n## Strength distribution against point volume (flaw sampling)\n"
    )
    .unwrap();
    writeln!(
        md,
        "With `flaw_sampling = 1` each point draws the number of flaws in bin k from \
         Poisson(w_k V), V its volume, and holds w'_k = n_k/V in its state \
         (EXTENSIONS_SPEC §E2.3; `tonge_ramesh::Material::init_state_sampled`, bin sizes kept). \
         Below, {REALISATIONS} points per preset and volume (seeds `point_seed(1, i)`, \
         i = 0..{REALISATIONS}) are driven like the tables above (uniaxial stress, 1 1/s, \
         Table 1 parameters, default binning). Spread = sample standard deviation. Weibull: \
         P(σ) = 1 − exp(−(σ/σ0)^m) fitted by least squares on median ranks at each volume; \
         the size-effect modulus m_V = −1/slope of ln(mean) against ln V from 1e-12 to \
         1e-6 m³ (a weakest-link material has m_V = m; E2.5 expects \
         2α for tension, 9 for basalt and 6 for Pyrex, and a weaker dependence in \
         compression).\n"
    )
    .unwrap();
    writeln!(md, "| preset | V (m³) | mean | spread | spread/mean | Weibull m | Weibull σ0 | deterministic |").unwrap();
    writeln!(md, "|---|---:|---:|---:|---:|---:|---:|---:|").unwrap();
    let mut slopes = Vec::new();
    for name in ["basalt", "pyrex"] {
        let det = strength(&params(name, 1.0), 1.0).0.peak_stress_pa;
        let mut means = Vec::new();
        for v in VOLUMES {
            let xs = sampled_strengths(name, v, REALISATIONS, threads);
            let (mean, sd) = mean_sd(&xs);
            let (m, s0) = weibull_fit(&xs);
            means.push(mean);
            writeln!(
                md,
                "| {name} | {v:.0e} | {:.0} MPa | {:.1} MPa | {:.3} | {m:.1} | {:.0} MPa | {:.0} MPa |",
                mean / 1e6,
                sd / 1e6,
                sd / mean,
                s0 / 1e6,
                det / 1e6
            )
            .unwrap();
        }
        // m_V from 1e-12 to 1e-6 m³ (VOLUMES[0] and VOLUMES[3]).
        let slope = (means[3] / means[0]).ln() / (VOLUMES[3] / VOLUMES[0]).ln();
        slopes.push((name, slope, means[0] / det, means[means.len() - 1] / det));
    }
    writeln!(md).unwrap();
    for (name, slope, small, large) in slopes {
        writeln!(
            md,
            "- **{name}**: mean strength ∝ V^{slope:.4} from 1e-12 to 1e-6 m³ (m_V = {}); \
             the mean is {small:.3}× the deterministic strength at {:.0e} m³ and {large:.3}× \
             at {:.0e} m³.",
            if slope < 0.0 {
                format!("{:.0}", -1.0 / slope)
            } else {
                "none: the mean does not fall with V".to_string()
            },
            VOLUMES[0],
            VOLUMES[VOLUMES.len() - 1],
        )
        .unwrap();
    }
    writeln!(
        md,
        "\nWall time of this section: {:.0} s on {threads} threads.",
        started.elapsed().as_secs_f64()
    )
    .unwrap();
}

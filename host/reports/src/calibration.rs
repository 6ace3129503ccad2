//! Writes `docs/calibration.md`: uniaxial-stress compressive strength of both presets against
//! strain rate for each binning rule, and the flaw densities that `calibrate` finds for the
//! paper's quasi-static strengths (450 MPa basalt, 1 GPa Pyrex).
//!
//! Run: `brittle report calibration [--quick] [--out docs]`
//! (`--quick` skips the slowest rate, 1e-2 1/s, which takes minutes).

use std::fmt::Write as _;
use std::time::Instant;

use tonge_ramesh::driver::{calibrate, run_point, Calibration, DriverOptions, Path, PointResult};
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

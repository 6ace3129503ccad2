//! `brittle study`: what accuracy costs in time, for the single material point.
//!
//! For each numerical choice (bins and binning rule, damage tolerance, interaction, driver
//! step) the peak uniaxial-stress strength and the damage history are compared with a
//! converged reference, and the cost is measured as wall time per run and per update. The
//! report (`accuracy.md`) tabulates error against cost, plots it on log axes with the Pareto
//! front marked, and recommends the cheapest settings for 1 %, 5 % and 10 % error.

use std::fmt::Write as _;
use std::path::Path as FsPath;
use std::time::Instant;

use brittle_core::impact::figures::legend_and_present;
use brittle_core::impact::{ImpactSummary, MeasuredRun};
use plotters::prelude::*;
use tonge_ramesh::driver::{run_point, DriverOptions, Path, PointResult};
use tonge_ramesh::{Material, Params};

use crate::markdown;

/// One setting of the study: the parameter overrides and the driver step.
#[derive(Clone, Debug)]
pub struct Setting {
    /// Which choice this setting belongs to (one curve per family).
    pub family: String,
    /// Short label, e.g. `bins=20`.
    pub label: String,
    /// Property overrides applied to the preset.
    pub sets: Vec<(&'static str, f64)>,
    /// Driver strain increment.
    pub strain_increment: f64,
}

/// The measured outcome of one setting at one (preset, rate).
#[derive(Clone, Debug)]
pub struct Sample {
    /// The setting.
    pub setting: Setting,
    /// Preset name.
    pub preset: &'static str,
    /// Axial strain rate \[1/s\].
    pub rate: f64,
    /// Relative error of the peak strength against the reference.
    pub peak_error: f64,
    /// Largest damage difference against the reference up to the earlier of the two peak
    /// strains, relative to the reference's damage at its peak.
    pub damage_error: f64,
    /// Wall time of the run \[s\] (median of the repeats).
    pub wall_s: f64,
    /// Wall time per material update \[s\].
    pub per_update_s: f64,
    /// Peak strength \[Pa\].
    pub peak_pa: f64,
}

/// The driver's default strain increment, which every setting but the driver-step ones uses.
fn default_step() -> f64 {
    DriverOptions::default().strain_increment
}

/// The label of the MODEL_SPEC §22.7 setting (explicit Euler, tol_D = 1e-4).
const SPEC22: &str = "§22.7: explicit, tol_D=1e-4";

/// A run longer than this \[s\] is not repeated (its median is of one run).
const REPEAT_BELOW_S: f64 = 5.0;

/// A setting of `family` at the driver's default strain increment.
fn setting(family: &str, label: String, sets: Vec<(&'static str, f64)>) -> Setting {
    Setting {
        family: family.into(),
        label,
        sets,
        strain_increment: default_step(),
    }
}

/// The settings of one property `key`: one per (value, label).
fn key_settings(
    family: &str,
    key: &'static str,
    values: impl IntoIterator<Item = (f64, String)>,
) -> Vec<Setting> {
    values
        .into_iter()
        .map(|(x, label)| setting(family, label, vec![(key, x)]))
        .collect()
}

fn settings(quick: bool) -> Vec<Setting> {
    let mut v = Vec::new();
    let bins: &[usize] = if quick {
        &[1, 2, 5, 10, 20, 40]
    } else {
        &[1, 2, 5, 10, 20, 40, 80]
    };
    for (rule, name) in [(1.0, "log"), (0.0, "uniform"), (2.0, "midpoint")] {
        if quick && rule == 0.0 {
            continue;
        }
        for &n in bins {
            let sets = vec![("num_bins", n as f64), ("bin_rule", rule)];
            v.push(setting(
                &format!("bins ({name})"),
                format!("{name} bins={n}"),
                sets,
            ));
        }
    }
    let tols: &[f64] = if quick {
        &[1e-2, 1e-3, 1e-4]
    } else {
        &[1e-2, 1e-3, 1e-4, 1e-5]
    };
    let tols = tols.iter().map(|&t| (t, format!("tol_D={t:.0e}")));
    v.extend(key_settings("damage tolerance", "damage_tolerance", tols));
    let integrators = [(0.0, "explicit"), (1.0, "equilibrium-limited")];
    let integrators = integrators.map(|(i, name)| (i, format!("integrator {name}")));
    v.extend(key_settings("integrator", "integrator", integrators));
    // MODEL_SPEC §22.5–22.7 as printed: explicit Euler at tol_D = 1e-4.
    let spec22 = vec![("integrator", 0.0), ("damage_tolerance", 1e-4)];
    v.push(setting("integrator", SPEC22.into(), spec22));
    let interaction =
        [(2.0, "on"), (1.0, "off")].map(|(m, name)| (m, format!("interaction {name}")));
    v.extend(key_settings("interaction", "damage_model", interaction));
    let steps: &[f64] = if quick {
        &[1e-5, 4e-6, 2e-6]
    } else {
        &[2e-5, 1e-5, 4e-6, 2e-6, 1e-6]
    };
    for &h in steps {
        v.push(Setting {
            strain_increment: h,
            ..setting("driver step", format!("de={h:.0e}"), vec![])
        });
    }
    v
}

fn run(
    preset: &str,
    rate: f64,
    sets: &[(&str, f64)],
    step: f64,
) -> Result<(PointResult, f64), String> {
    let mut p = Params::preset(preset).ok_or_else(|| format!("unknown preset {preset}"))?;
    for &(k, x) in sets {
        p.set(k, x).map_err(|e| e.to_string())?;
    }
    let m = Material::new(p).map_err(|e| e.to_string())?;
    let opts = DriverOptions {
        rate,
        strain_increment: step,
        record_every: 1,
        ..Default::default()
    };
    let t = Instant::now();
    let r = run_point(&m, &Path::UniaxialStress, &opts).map_err(|e| e.to_string())?;
    Ok((r, t.elapsed().as_secs_f64()))
}

/// Damage at compressive axial strain magnitude `e` by linear interpolation of a curve (the
/// driver's strains are tension positive, so a compressive path's are negative).
fn damage_at(r: &PointResult, e: f64) -> f64 {
    let c = &r.curve;
    match c.iter().position(|p| -p.strain >= e) {
        None => c.last().map_or(0.0, |p| p.damage),
        Some(0) => c[0].damage,
        Some(i) => {
            let (a, b) = (&c[i - 1], &c[i]);
            let w = if -b.strain > -a.strain {
                (e + a.strain) / (a.strain - b.strain)
            } else {
                1.0
            };
            a.damage + w * (b.damage - a.damage)
        }
    }
}

/// How the damage grew: the largest difference of the damage histories up to the earlier
/// of the two peak strains, relative to the reference's damage at its peak. Up to the
/// later peak it would measure when failure happens (after its peak a point fails within a
/// few increments and D jumps to D_fail, so that a run peaking a little early would read
/// about D_fail / D_peak whatever its damage did before), which the peak error already
/// measures.
fn damage_error(r: &PointResult, reference: &PointResult) -> f64 {
    let end = (-r.strain_at_peak).min(-reference.strain_at_peak);
    let scale = reference.damage_at_peak.max(f64::MIN_POSITIVE);
    (1..=200)
        .map(|k| {
            let e = end * k as f64 / 200.0;
            (damage_at(r, e) - damage_at(reference, e)).abs()
        })
        .fold(0.0, f64::max)
        / scale
}

/// What the study runs: the rates, presets, settings and the converged reference.
struct Plan {
    /// Axial strain rates \[1/s\].
    rates: Vec<f64>,
    /// Presets, each run at every rate.
    presets: [&'static str; 2],
    /// Property overrides of the converged reference.
    reference_sets: Vec<(&'static str, f64)>,
    /// The reference's driver step at quasi-static rates.
    quasi_static_step: f64,
    /// Runs per setting (the median is kept).
    repeats: usize,
    /// The settings under test.
    settings: Vec<Setting>,
}

impl Plan {
    /// The reference's driver step at `rate`.
    fn reference_step(&self, rate: f64) -> f64 {
        if rate < 10.0 {
            self.quasi_static_step
        } else {
            5e-7
        }
    }
}

/// The plan of the study (`quick`: fewer rates and settings, a cheaper reference).
fn plan(quick: bool) -> Plan {
    // --quick leaves out the quasi-static rate, whose explicit damage integration is the
    // costliest (every increment is limited by the crack-relaxation time).
    let rates: Vec<f64> = if quick {
        vec![1e3, 1e4]
    } else {
        vec![1.0, 1e3, 1e4]
    };
    // Converged reference: many bins, tight tolerances, small driver steps, and the plain
    // explicit integrator (as the sub-steps shrink, the equilibrium limit stops acting, so
    // both integrators converge to the same solution; the reference does not depend on the
    // default under test). The evaluation cap stays at its default: at 1 1/s the increments
    // that reach it are reported unreliable and the driver redoes them in smaller pieces,
    // which converges the reference in the driver step (uncapped, a 5e-6 strain step leaves
    // Pyrex's peak 12 % low: the frozen-state lateral iteration lags the damage).
    let reference_sets: Vec<(&str, f64)> = if quick {
        vec![
            ("num_bins", 80.0),
            ("damage_tolerance", 1e-5),
            ("length_tolerance", 0.05),
            ("integrator", 0.0),
        ]
    } else {
        vec![
            ("num_bins", 160.0),
            ("damage_tolerance", 1e-6),
            ("length_tolerance", 0.02),
            ("integrator", 0.0),
        ]
    };
    Plan {
        rates,
        presets: ["basalt", "pyrex"],
        reference_sets,
        // Finer than the finest driver-step setting (1e-6). At 1 1/s the reference peak still
        // moves by 1 % (basalt) between strain steps of 5e-6 and 1e-6; at 2.5e-7 both presets
        // are within 0.06 % of the extrapolated limit. At 1e3 and 1e4 1/s, 5e-6 and 1e-6
        // agree to 1e-5.
        quasi_static_step: 2.5e-7,
        repeats: if quick { 1 } else { 3 },
        settings: settings(quick),
    }
}

/// One run of the study: a preset at a rate, with a setting (its index) or the reference.
#[derive(Clone, Copy)]
struct Job {
    /// Preset name.
    preset: &'static str,
    /// Axial strain rate \[1/s\].
    rate: f64,
    /// Index of the setting in [`Plan::settings`]; `None` for the reference.
    setting: Option<usize>,
}

/// Every run of the plan: per (preset, rate), the reference first, then each setting.
fn jobs(plan: &Plan) -> Vec<Job> {
    let mut jobs = Vec::new();
    for &preset in &plan.presets {
        for &rate in &plan.rates {
            jobs.push(Job {
                preset,
                rate,
                setting: None,
            });
            for i in 0..plan.settings.len() {
                jobs.push(Job {
                    preset,
                    rate,
                    setting: Some(i),
                });
            }
        }
    }
    jobs
}

/// Runs one job `plan.repeats` times (once if a run is slow): its result and median wall time.
fn run_job(plan: &Plan, job: Job) -> Result<(PointResult, f64), String> {
    let (sets, step) = match job.setting {
        None => (plan.reference_sets.clone(), plan.reference_step(job.rate)),
        Some(i) => (
            plan.settings[i].sets.clone(),
            plan.settings[i].strain_increment,
        ),
    };
    let mut best: Option<(PointResult, f64)> = None;
    let mut times = Vec::new();
    for _ in 0..plan.repeats {
        let (res, t) = run(job.preset, job.rate, &sets, step)?;
        times.push(t);
        best = Some((res, 0.0));
        if t > REPEAT_BELOW_S {
            break;
        }
    }
    times.sort_by(f64::total_cmp);
    let (res, _) = best.unwrap();
    Ok((res, times[times.len() / 2]))
}

/// Runs every job in parallel; the results are in the order of `jobs`.
fn run_jobs(plan: &Plan, jobs: &[Job]) -> Vec<Result<(PointResult, f64), String>> {
    use rayon::prelude::*;
    jobs.par_iter().map(|&job| run_job(plan, job)).collect()
}

/// The converged reference run of one (preset, rate).
struct Reference {
    /// Preset name.
    preset: &'static str,
    /// Axial strain rate \[1/s\].
    rate: f64,
    /// The run.
    result: PointResult,
    /// Its median wall time \[s\].
    wall_s: f64,
}

/// The sample of setting `setting` from its run `res` against the `reference` run.
fn sample(
    setting: &Setting,
    job: Job,
    res: &PointResult,
    wall: f64,
    reference: &PointResult,
) -> Sample {
    Sample {
        setting: setting.clone(),
        preset: job.preset,
        rate: job.rate,
        peak_error: (res.peak_stress_pa - reference.peak_stress_pa).abs()
            / reference.peak_stress_pa,
        damage_error: damage_error(res, reference),
        wall_s: wall,
        per_update_s: wall / res.updates.max(1) as f64,
        peak_pa: res.peak_stress_pa,
    }
}

/// Splits the results into the references and the samples compared with them; the first
/// failed run (in job order) is the error.
fn reduce(
    plan: &Plan,
    jobs: &[Job],
    results: Vec<Result<(PointResult, f64), String>>,
) -> Result<(Vec<Reference>, Vec<Sample>), String> {
    let mut samples = Vec::new();
    let mut references: Vec<Reference> = Vec::new();
    for (&job, result) in jobs.iter().zip(results) {
        let (p, r) = (job.preset, job.rate);
        let (res, wall) =
            result.map_err(|e| format!("{p} at {} 1/s: {e}", tonge_ramesh::numfmt::plain(r)))?;
        match job.setting {
            None => references.push(Reference {
                preset: p,
                rate: r,
                result: res,
                wall_s: wall,
            }),
            Some(i) => {
                let reference = references
                    .iter()
                    .find(|x| x.preset == p && x.rate == r)
                    .expect("reference precedes its settings");
                let s = sample(&plan.settings[i], job, &res, wall, &reference.result);
                samples.push(s);
            }
        }
    }
    Ok((references, samples))
}

/// Runs the single-point study and writes `accuracy.md` and its plots into `out`.
pub fn run_study(quick: bool, out: &FsPath) -> Result<Vec<Sample>, String> {
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let plan = plan(quick);
    let jobs = jobs(&plan);
    let started = Instant::now();
    let results = run_jobs(&plan, &jobs);
    let (references, samples) = reduce(&plan, &jobs, results)?;
    let mut md = String::new();
    write_title(&mut md, quick, out);
    write_method(&mut md, &plan);
    write_references(&mut md, &references);
    write_cases(&mut md, &plan, &samples, out)?;
    write_recommendation(&mut md, &plan, &samples);
    write_defaults(&mut md, &plan, &samples);
    benchmark_section(&mut md);
    let (points, rounds) = if quick { (20_000, 5) } else { (100_000, 21) };
    crate::batch_timing::section(&mut md, &crate::batch_timing::measure(points, rounds)?);
    write_impact(&mut md, quick)?;
    writeln!(
        md,
        "\nStudy wall time: {:.0} s.",
        started.elapsed().as_secs_f64()
    )
    .unwrap();
    std::fs::write(out.join("accuracy.md"), md)
        .map_err(|e| format!("cannot write accuracy.md: {e}"))?;
    Ok(samples)
}

/// The title of `accuracy.md` and the command that generated it.
fn write_title(md: &mut String, quick: bool, out: &FsPath) {
    let cmd = if quick {
        "brittle study --quick"
    } else {
        "brittle study"
    };
    writeln!(
        md,
        "# Accuracy against cost\n\nGenerated by `{cmd} --out {}`; do not edit by hand.\n",
        out.display()
    )
    .unwrap();
}

/// The method paragraph of the single-point part: what is varied, the reference, the cost.
fn write_method(md: &mut String, plan: &Plan) {
    let (repeats, quasi_static_step) = (plan.repeats, plan.quasi_static_step);
    writeln!(
        md,
        "## Single material point\n\nEach setting changes one choice from the library default \
         (20 exact-mass logarithmic bins, the equilibrium-limited integrator, tol_D = 1e-3, \
         tol_l = 0.1, interaction on) and drives one point in uniaxial stress \
         (`tonge_ramesh::driver::run_point`, strain increment {:.0e}, the driver's default, \
         unless the setting changes it) to past its peak. Errors are against a converged \
         reference ({}, strain increment {:.0e}{}): the relative error of the peak \
         compressive strength, and the largest difference of the damage history up to the \
         earlier of the two peak strains, relative to the reference's damage at its peak (up \
         to the later one it would count the jump to D_fail of a point that peaks a little \
         early, which the peak error already measures). Cost is the wall time of the run \
         ({} of {repeats} repeat{}; runs over {REPEAT_BELOW_S} s are not repeated) on one \
         core of this machine, \
         and the wall time per material update (Newton iterations of the driver included). \
         The row `{SPEC22}` is MODEL_SPEC §22.5–22.7 as printed.\n",
        default_step(),
        plan.reference_sets
            .iter()
            .map(|(k, v)| format!("{k} = {v}"))
            .collect::<Vec<_>>()
            .join(", "),
        plan.reference_step(1e3),
        if plan
            .rates
            .iter()
            .any(|&r| plan.reference_step(r) != plan.reference_step(1e3))
        {
            format!(", {quasi_static_step:.1e} at 1 1/s")
        } else {
            String::new()
        },
        if repeats > 1 { "median" } else { "one" },
        if repeats > 1 { "s" } else { "" },
    )
    .unwrap();
}

/// The table of the reference runs.
fn write_references(md: &mut String, references: &[Reference]) {
    writeln!(md, "References:\n").unwrap();
    markdown::table_head(
        md,
        &[
            "preset",
            "rate 1/s",
            "peak strength",
            "damage at peak",
            "wall s",
        ],
        "lrrrr",
    );
    for x in references {
        let (p, r, res, wall) = (x.preset, x.rate, &x.result, x.wall_s);
        writeln!(
            md,
            "| {p} | {r:.0e} | {:.1} MPa | {:.4} | {wall:.2} |",
            res.peak_stress_pa / 1e6,
            res.damage_at_peak
        )
        .unwrap();
    }
    writeln!(md).unwrap();
}

/// The samples of one (preset, rate), in the order they were run.
fn case_samples<'a>(samples: &'a [Sample], p: &str, r: f64) -> Vec<&'a Sample> {
    samples
        .iter()
        .filter(|s| s.preset == p && s.rate == r)
        .collect()
}

/// One plot and one table per (preset, rate).
fn write_cases(
    md: &mut String,
    plan: &Plan,
    samples: &[Sample],
    out: &FsPath,
) -> Result<(), String> {
    for &p in &plan.presets {
        for &r in &plan.rates {
            write_case(md, p, r, &case_samples(samples, p, r), out)?;
        }
    }
    Ok(())
}

/// The error-against-cost plot of preset `p` at rate `r` and its table of settings.
fn write_case(
    md: &mut String,
    p: &str,
    r: f64,
    sel: &[&Sample],
    out: &FsPath,
) -> Result<(), String> {
    let file = format!("accuracy-{p}-{r:.0e}.png");
    plot_error_cost(
        &out.join(&file),
        &format!("{p}, {r:.0e} 1/s: peak-strength error vs cost"),
        sel,
    )?;
    writeln!(md, "### {p} at {r:.0e} 1/s\n\n![{p} {r:.0e}]({file})\n").unwrap();
    markdown::table_head(
        md,
        &[
            "setting",
            "peak error",
            "damage error",
            "wall s",
            "µs/update",
            "Pareto",
        ],
        "lrrrrc",
    );
    let front = pareto(sel);
    for (k, s) in sel.iter().enumerate() {
        writeln!(
            md,
            "| {} | {:.2e} | {:.2e} | {:.3} | {:.2} | {} |",
            s.setting.label,
            s.peak_error,
            s.damage_error,
            s.wall_s,
            s.per_update_s * 1e6,
            if front.contains(&k) { "●" } else { "" }
        )
        .unwrap();
    }
    writeln!(md).unwrap();
    Ok(())
}

/// The cheapest setting of preset `p` whose peak error stays within `target` at every rate:
/// its label, worst error and cost (largest wall time over the rates).
fn cheapest_within(
    plan: &Plan,
    samples: &[Sample],
    p: &str,
    target: f64,
) -> Option<(String, f64, f64)> {
    let mut best: Option<(String, f64, f64)> = None;
    for st in &plan.settings {
        let sel: Vec<&Sample> = samples
            .iter()
            .filter(|s| s.preset == p && s.setting.label == st.label)
            .collect();
        let worst = sel.iter().map(|s| s.peak_error).fold(0.0, f64::max);
        let cost = sel.iter().map(|s| s.wall_s).fold(0.0, f64::max);
        if worst <= target && best.as_ref().is_none_or(|b| cost < b.2) {
            best = Some((st.label.clone(), worst, cost));
        }
    }
    best
}

/// The recommendation table: the cheapest setting per preset for 1 %, 5 % and 10 % error.
fn write_recommendation(md: &mut String, plan: &Plan, samples: &[Sample]) {
    writeln!(md, "## Recommendation\n\nThe cheapest single setting whose peak-strength error stays within the target at every rate of a preset (cost: the largest wall time over the rates):\n").unwrap();
    markdown::table_head(
        md,
        &[
            "preset",
            "target",
            "cheapest setting",
            "worst error",
            "cost s",
        ],
        "lrlrr",
    );
    for &p in &plan.presets {
        for target in [0.01, 0.05, 0.10] {
            match cheapest_within(plan, samples, p, target) {
                Some((l, e, c)) => writeln!(
                    md,
                    "| {p} | {:.0} % | {l} | {e:.2e} | {c:.3} |",
                    target * 100.0
                )
                .unwrap(),
                None => writeln!(
                    md,
                    "| {p} | {:.0} % | none of the settings | – | – |",
                    target * 100.0
                )
                .unwrap(),
            }
        }
    }
}

/// One setting over every (preset, rate) case of the study.
struct SettingSummary {
    /// Its worst peak-strength error.
    worst: f64,
    /// The case of the worst error (`preset rate 1/s`).
    at: String,
    /// Total wall time over the cases \[s\].
    total: f64,
    /// Wall time of its slowest run \[s\].
    slowest: f64,
    /// In how many cases it is on the Pareto front.
    on_front: usize,
    /// How many cases it ran in.
    cases: usize,
}

/// The summary of the setting labelled `label` over every (preset, rate) case.
fn summarize(plan: &Plan, samples: &[Sample], label: &str) -> SettingSummary {
    let (mut worst, mut at, mut total, mut slowest) = (0.0f64, String::new(), 0.0, 0.0f64);
    let (mut on_front, mut cases) = (0, 0);
    for &p in &plan.presets {
        for &r in &plan.rates {
            let sel = case_samples(samples, p, r);
            let front = pareto(&sel);
            if let Some(k) = sel.iter().position(|s| s.setting.label == label) {
                if sel[k].peak_error >= worst {
                    worst = sel[k].peak_error;
                    at = format!("{p} {r:.0e} 1/s");
                }
                total += sel[k].wall_s;
                slowest = slowest.max(sel[k].wall_s);
                cases += 1;
                on_front += usize::from(front.contains(&k));
            }
        }
    }
    SettingSummary {
        worst,
        at,
        total,
        slowest,
        on_front,
        cases,
    }
}

/// The defaults section: the library default against MODEL_SPEC §22.7 and the explicit
/// integrator at the default tolerance, over every (preset, rate) case.
fn write_defaults(md: &mut String, plan: &Plan, samples: &[Sample]) {
    writeln!(
        md,
        "\n## Defaults\n\nThe library's defaults are 20 exact-mass logarithmic bins, the \
         equilibrium-limited integrator (`integrator = 1`) and tol_D = 1e-3, where MODEL_SPEC \
         §22.7 has explicit Euler at tol_D = 1e-4. The three compared over both presets and \
         all rates of this study:\n\n\
         | setting | worst peak error | in | total wall s | slowest run s | on the Pareto front |\n\
         |---|---:|---|---:|---:|---:|"
    )
    .unwrap();
    let rows = [
        ("library default", "log bins=20"),
        ("MODEL_SPEC §22.7", SPEC22),
        ("explicit at tol_D = 1e-3", "integrator explicit"),
    ];
    let mut measured = Vec::new();
    for (name, label) in rows {
        let s = summarize(plan, samples, label);
        let (worst, at, total, slowest) = (s.worst, s.at, s.total, s.slowest);
        let (on_front, cases) = (s.on_front, s.cases);
        writeln!(
            md,
            "| {name} (`{label}`) | {:.2} % | {at} | {total:.3} | {slowest:.3} | {on_front} of {cases} |",
            worst * 100.0
        )
        .unwrap();
        measured.push((worst, total));
    }
    write_defaults_verdict(md, measured[0], measured[1], measured[2].0);
}

/// The paragraph under the defaults table: (worst error, total wall time) of the default
/// and of §22.7, and the worst error of the explicit integrator at the default tolerance.
fn write_defaults_verdict(md: &mut String, default: (f64, f64), spec22: (f64, f64), e_err: f64) {
    let ((d_err, d_cost), (s_err, s_cost)) = (default, spec22);
    writeln!(
        md,
        "\nThe default's worst peak-strength error is {:.2} % against {:.2} % for §22.7, for \
         {:.2} times its total wall time; {}. Without the equilibrium limit the same tolerance \
         leaves a worst error of {:.2} %: at quasi-static rates every growing wing relaxes to \
         K_I = K_IC within a small fraction of an increment, and an explicit step longer than \
         that carries it past its equilibrium by up to the sub-step tolerances, which the tight \
         tol_D of §22.7 has to suppress. The recommendation table gives the cheapest setting \
         for a looser target.\n",
        d_err * 100.0,
        s_err * 100.0,
        d_cost / s_cost,
        if d_err <= s_err && d_cost <= s_cost {
            "it is both more accurate in the worst case and cheaper"
        } else if d_cost <= s_cost {
            "it is cheaper but less accurate in the worst case"
        } else {
            "it is not cheaper"
        },
        e_err * 100.0
    )
    .unwrap();
}

/// The impact section, or the line saying `--quick` left it out.
fn write_impact(md: &mut String, quick: bool) -> Result<(), String> {
    if !quick {
        impact_section(md)?;
    } else {
        writeln!(
            md,
            "\n## Impact\n\nLeft out by `--quick`; `brittle study` runs it."
        )
        .unwrap();
    }
    Ok(())
}

/// Indices of the samples on the Pareto front (no other sample is both cheaper and more
/// accurate).
fn pareto(s: &[&Sample]) -> Vec<usize> {
    (0..s.len())
        .filter(|&i| {
            !s.iter().enumerate().any(|(j, o)| {
                j != i
                    && o.wall_s <= s[i].wall_s
                    && o.peak_error <= s[i].peak_error
                    && (o.wall_s < s[i].wall_s || o.peak_error < s[i].peak_error)
            })
        })
        .collect()
}

fn plot_error_cost(path: &FsPath, title: &str, s: &[&Sample]) -> Result<(), String> {
    let e = |x: &dyn std::fmt::Display| x.to_string();
    let floor = 1e-6;
    let err = |x: &Sample| x.peak_error.max(floor);
    let (tmin, tmax) = s.iter().fold((f64::INFINITY, 0.0f64), |(a, b), x| {
        (a.min(x.wall_s), b.max(x.wall_s))
    });
    let emax = s.iter().map(|x| err(x)).fold(floor, f64::max);
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(
            (tmin * 0.7..tmax * 1.4).log_scale(),
            (floor * 0.7..emax * 2.0).log_scale(),
        )
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .x_desc("wall time per run [s]")
        .y_desc("relative error of peak strength")
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .x_label_formatter(&|v| format!("{v:.0e}"))
        .draw()
        .map_err(|x| e(&x))?;
    let mut families: Vec<&str> = s.iter().map(|x| x.setting.family.as_str()).collect();
    families.dedup();
    families.sort_unstable();
    families.dedup();
    for (k, fam) in families.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        let pts: Vec<(f64, f64)> = s
            .iter()
            .filter(|x| x.setting.family == *fam)
            .map(|x| (x.wall_s, err(x)))
            .collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
            .map_err(|x| e(&x))?
            .label(*fam)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
            });
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled())))
            .map_err(|x| e(&x))?;
    }
    let front = pareto(s);
    let mut fp: Vec<(f64, f64)> = front.iter().map(|&i| (s[i].wall_s, err(s[i]))).collect();
    fp.sort_by(|a, b| a.0.total_cmp(&b.0));
    chart
        .draw_series(LineSeries::new(fp.clone(), BLACK.stroke_width(1)))
        .map_err(|x| e(&x))?
        .label("Pareto front")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK));
    chart
        .draw_series(fp.iter().map(|&p| Cross::new(p, 7, BLACK.stroke_width(2))))
        .map_err(|x| e(&x))?;
    legend_and_present(&mut chart, &root, SeriesLabelPosition::UpperRight).map_err(|x| e(&x))
}

/// The label of the impact run with MODEL_SPEC §22.7's settings.
const IMPACT_SPEC22: &str = "cell 3 mm, §22.7: explicit, tol_D = 1e-4";

/// One coarse impact run: the built-in default scene with `sets`, no VTU frames.
fn impact_run(sets: &[String]) -> Result<MeasuredRun, String> {
    let mut all = vec!["output.vtu=false".to_string()];
    all.extend(sets.iter().cloned());
    let scene = brittle_core::input::scene::load_default(&all)?;
    let mut sim = brittle_core::input::Simulation::new(scene)?;
    let out = std::env::temp_dir().join(format!("brittle-study-impact-{}", std::process::id()));
    let opts = brittle_core::run::RunOptions {
        out_dir: out.clone(),
        progress: false,
        json: None,
        threads: rayon::current_num_threads(),
    };
    let r = brittle_core::impact::run(&mut sim, &opts)?;
    std::fs::remove_dir_all(&out).ok();
    Ok(r)
}

/// An impact value of a run, NaN where the run has none.
fn impact_value(r: &MeasuredRun, f: fn(&ImpactSummary) -> Option<f64>) -> f64 {
    r.impact.as_ref().and_then(f).unwrap_or(f64::NAN)
}

/// The values of the impact table that the default and §22.7 are compared on.
type Measured = (&'static str, fn(&MeasuredRun) -> f64);

/// The impact part: crater and damage fronts of the default scene against cell size and
/// particles per cell (with wall time), and against bins and damage tolerance at a fixed grid.
fn impact_section(md: &mut String) -> Result<(), String> {
    let both = |prop: &str, x: f64| {
        vec![
            format!("materials.glass.{prop}={x}"),
            format!("materials.rock.{prop}={x}"),
        ]
    };
    writeln!(
        md,
        "\n## Impact\n\nThe built-in default scene (a 6.5 mm Pyrex sphere at 2.2 km/s into a \
         60 mm bonded Pyrex/basalt cube, half model, MUSL, to 4.7 µs after impact) with one \
         choice changed at a time. Crater (the open hole), failed zone and damage fronts are the \
         host's measurements (see docs/impact.md for their definitions); wall time is the whole \
         run on all cores of this machine.\n"
    )
    .unwrap();
    markdown::table_head(
        md,
        &[
            "setting",
            "particles",
            "crater depth mm",
            "crater diameter mm",
            "front basalt mm",
            "front glass mm",
            "wall s",
        ],
        "lrrrrrr",
    );
    let mut cases: Vec<(String, Vec<String>)> = Vec::new();
    for h in [0.003, 0.002] {
        for ppc in [1, 8] {
            cases.push((
                format!("cell {:.1} mm, ppc {ppc}", h * 1e3),
                vec![format!("grid.cell_size={h}"), format!("grid.ppc={ppc}")],
            ));
        }
    }
    for nb in [5.0, 10.0, 20.0, 40.0] {
        let mut s = vec!["grid.cell_size=0.003".to_string()];
        s.extend(both("num_bins", nb));
        cases.push((format!("cell 3 mm, {nb} bins"), s));
    }
    for tol in [1e-2, 1e-3, 1e-4, 1e-5] {
        let mut s = vec!["grid.cell_size=0.003".to_string()];
        s.extend(both("damage_tolerance", tol));
        cases.push((format!("cell 3 mm, tol_D = {tol:.0e}"), s));
    }
    let mut s = vec!["grid.cell_size=0.003".to_string()];
    s.extend(both("integrator", 0.0));
    cases.push(("cell 3 mm, integrator explicit".into(), s));
    let mut s = vec!["grid.cell_size=0.003".to_string()];
    s.extend(both("integrator", 0.0));
    s.extend(both("damage_tolerance", 1e-4));
    cases.push((IMPACT_SPEC22.into(), s));
    let measured: [Measured; 7] = [
        ("crater_depth_m", |r| impact_value(r, |i| i.crater_depth_m)),
        ("crater_diameter_m", |r| {
            impact_value(r, |i| i.crater_diameter_m)
        }),
        ("damage_front_basalt_m", |r| {
            impact_value(r, |i| i.damage_front_basalt_m)
        }),
        ("damage_front_glass_m", |r| {
            impact_value(r, |i| i.damage_front_glass_m)
        }),
        ("failed_zone_depth_basalt_m", |r| {
            impact_value(r, |i| i.failed_zone_depth_basalt_m)
        }),
        ("failed_zone_depth_glass_m", |r| {
            impact_value(r, |i| i.failed_zone_depth_glass_m)
        }),
        ("failed_particles", |r| r.summary().failed_particles as f64),
    ];
    let mut by_label: Vec<(String, Vec<f64>, f64)> = Vec::new();
    for (label, sets) in cases {
        let v = impact_run(&sets)?;
        writeln!(
            md,
            "| {label} | {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} |",
            v.summary().particles,
            impact_value(&v, |i| i.crater_depth_m) * 1e3,
            impact_value(&v, |i| i.crater_diameter_m) * 1e3,
            impact_value(&v, |i| i.damage_front_basalt_m) * 1e3,
            impact_value(&v, |i| i.damage_front_glass_m) * 1e3,
            v.summary().wall_s,
        )
        .unwrap();
        let vals = measured.iter().map(|(_, get)| get(&v)).collect();
        by_label.push((label, vals, v.summary().wall_s));
    }
    // The library default (the scenes' settings) against MODEL_SPEC §22.7.
    let pick = |l: &str| by_label.iter().find(|(x, _, _)| x == l);
    if let (Some(loose), Some(tight)) = (pick("cell 3 mm, tol_D = 1e-3"), pick(IMPACT_SPEC22)) {
        let worst = measured
            .iter()
            .enumerate()
            .map(|(i, k)| {
                let (a, b) = (loose.1[i], tight.1[i]);
                let rel = if b != 0.0 {
                    (a - b).abs() / b.abs()
                } else {
                    (a - b).abs()
                };
                (rel, k.0)
            })
            .fold((0.0, ""), |m, x| if x.0 > m.0 { x } else { m });
        writeln!(
            md,
            "\nThe library default (equilibrium-limited, tol_D = 1e-3; the `tol_D = 1e-3` row, \
             which the built-in scene and `scenes/impact-*.toml` use) against MODEL_SPEC §22.7 \
             (explicit, tol_D = 1e-4): at 3 mm cells it changes the crater depth and diameter, \
             the damage fronts, the failed-zone depths and the failed count by at most \
             {:.2} % (`{}`), and takes {:.2} times the wall time.",
            worst.0 * 100.0,
            worst.1,
            loose.2 / tight.2
        )
        .unwrap();
    }
    Ok(())
}

/// One criterion benchmark: median time per iteration \[s\] and the iteration's throughput in
/// elements (1 when the benchmark declares none), read from
/// `target/criterion/<id>/new/{estimates,benchmark}.json`.
fn criterion_result(id: &str) -> Option<(f64, f64)> {
    let root = std::env::var("CARGO_TARGET_DIR").unwrap_or_else(|_| "target".into());
    let dir = FsPath::new(&root).join("criterion").join(id).join("new");
    let read = |f: &str| -> Option<serde_json::Value> {
        serde_json::from_str(&std::fs::read_to_string(dir.join(f)).ok()?).ok()
    };
    let median = read("estimates.json")?
        .get("median")?
        .get("point_estimate")?
        .as_f64()?
        * 1e-9;
    let elements = read("benchmark.json")
        .and_then(|b| b.get("throughput")?.get("Elements")?.as_f64())
        .unwrap_or(1.0);
    Some((median, elements))
}

/// Median time per element (update, point or particle step) of one benchmark \[s\].
fn per_element(id: &str) -> Option<f64> {
    criterion_result(id).map(|(t, n)| t / n)
}

/// The per-update benchmarks of the performance table: criterion id, row label and target
/// time per update \[s\] where there is one.
const UPDATE_BENCHMARKS: [(&str, &str, Option<f64>); 14] = [
    (
        "update_damaging_path/interaction/20",
        "damaging path, 20 bins, interaction (mean per update)",
        Some(0.5e-6),
    ),
    (
        "update_damaging_path/spec22_interaction/20",
        "damaging path, 20 bins, interaction, MODEL_SPEC §22.7 (explicit, tol_D = 1e-4)",
        None,
    ),
    (
        "update_damaging_path/no_interaction/20",
        "damaging path, 20 bins, no interaction",
        None,
    ),
    (
        "update_damaging_path/interaction/5",
        "damaging path, 5 bins, interaction",
        None,
    ),
    (
        "update_damaging_path/interaction/40",
        "damaging path, 40 bins, interaction",
        None,
    ),
    (
        "update_damaging/interaction/20",
        "near-peak increment, 20 bins, interaction",
        Some(0.5e-6),
    ),
    (
        "update_damaging/interaction/80",
        "near-peak increment, 80 bins, interaction",
        None,
    ),
    (
        "update_elastic/full_model_20_bins",
        "elastic increment, full model",
        None,
    ),
    ("update_elastic/damage_off", "damage off", Some(0.1e-6)),
    (
        "update_elastic/damage_off_heating_off",
        "damage and heating off",
        None,
    ),
    ("update_elastic/heating_off", "heating off", None),
    ("abi_overhead/rust_update", "Rust call (damage off)", None),
    (
        "abi_overhead/c_update_no_info",
        "C ABI call (damage off)",
        None,
    ),
    (
        "abi_overhead/c_update_with_info",
        "C ABI call with TrStepInfo",
        None,
    ),
];

/// `yes` or `no`: whether a target is met.
fn met(ok: bool) -> &'static str {
    if ok {
        "yes"
    } else {
        "no"
    }
}

/// The library's and the host's performance targets against the criterion medians of
/// `cargo bench --bench update` and `cargo bench -p brittle --bench step` (run before the
/// study; the section says which are missing).
fn benchmark_section(md: &mut String) {
    write_benchmark_intro(md);
    let mut missing = Vec::new();
    write_update_rows(md, &mut missing);
    write_batch_rows(md, &mut missing);
    write_host_step(md, &mut missing);
    missing.dedup();
    if !missing.is_empty() {
        writeln!(
            md,
            "\n(No criterion results for: {}. Run the benchmarks first.)",
            missing.join(", ")
        )
        .unwrap();
    }
    write_where_the_time_goes(md);
}

/// The heading of the performance section and what its benchmarks measure.
fn write_benchmark_intro(md: &mut String) {
    writeln!(
        md,
        "\n## Performance (criterion)\n\nMedians from `cargo bench --bench update` \
         (benches/update.rs) and `cargo bench -p brittle --bench step` (host/benches/step.rs), \
         read from target/criterion by this command; run the benchmarks first. Times are per \
         update, per point or per particle step, on one core unless a row says otherwise. \
         The damaging path is every increment of a basalt point on a uniaxial-strain-rate \
         path at 1e4 1/s from the first one that grows damage to failure; the near-peak \
         point is the single increment of that path at D ≈ 0.03, where growth is fastest.\n"
    )
    .unwrap();
}

/// The table head and one row per update benchmark; the ids without results go to `missing`.
fn write_update_rows(md: &mut String, missing: &mut Vec<&'static str>) {
    markdown::table_head(md, &["benchmark", "median", "target", "met"], "lrrc");
    for (id, label, target) in UPDATE_BENCHMARKS {
        let Some(t) = per_element(id) else {
            missing.push(id);
            continue;
        };
        let (tg, ok) = match target {
            Some(x) => (format!("≤ {:.2} µs", x * 1e6), met(t <= x)),
            None => ("–".into(), ""),
        };
        writeln!(md, "| {label} | {:.3} µs | {tg} | {ok} |", t * 1e6).unwrap();
    }
}

/// The rows of the batch against single calls (Rust and C ABI) and the note on their drift;
/// the groups without results go to `missing`.
fn write_batch_rows(md: &mut String, missing: &mut Vec<&'static str>) {
    // The batch against single calls over the same 100,000 points (same run, same arrays):
    // point-major against single calls on point-major arrays, component-major against
    // single calls by a caller that gathers from component-major arrays itself.
    for (model, label) in [("damage_off", "damage off"), ("full_model", "full model")] {
        for (layout, single, against) in [
            ("point_major", "single_calls", "single calls"),
            (
                "component_major",
                "component_major_single_calls",
                "single calls with the caller's gather",
            ),
        ] {
            let id = format!("batch_100k/{model}_{layout}");
            let single = format!("batch_100k/{model}_{single}");
            match (per_element(&id), per_element(&single)) {
                (Some(b), Some(s1)) => writeln!(
                    md,
                    "| batch of 100,000 points, {label}, {layout} | {:.3} µs per point | ≤ {against} ({:.3} µs) | {} |",
                    b * 1e6,
                    s1 * 1e6,
                    met(b <= s1)
                )
                .unwrap(),
                _ => missing.push("batch_100k"),
            }
        }
    }
    match (
        per_element("abi_batch_100k/c_batch"),
        per_element("abi_batch_100k/c_single_calls"),
    ) {
        (Some(b), Some(s1)) => writeln!(
            md,
            "| C ABI: tr_material_update_batch over 100,000 points, damage off | {:.3} µs per point | ≤ tr_material_update calls ({:.3} µs) | {} |",
            b * 1e6,
            s1 * 1e6,
            met(b <= s1)
        )
        .unwrap(),
        _ => missing.push("abi_batch_100k"),
    }
    writeln!(
        md,
        "\nThe batch rows compare criterion groups that ran one after the other, between \
         which this machine's speed drifts by more than the few percent they differ by; \
         the paired rounds of \"Batch against single calls, interleaved\" below are the \
         measurement that decides the batch target."
    )
    .unwrap();
}

/// The host-step table: particle-steps per second per core, and the full model against
/// elastic; `host_step` goes to `missing` without results.
fn write_host_step(md: &mut String, missing: &mut Vec<&'static str>) {
    let host = |id: &str| per_element(&format!("host_step/{id}"));
    let (Some(e1), Some(e2), Some(f1), Some(f2)) = (
        host("elastic_1_threads"),
        host("elastic_2_threads"),
        host("full_model_1_threads"),
        host("full_model_2_threads"),
    ) else {
        missing.push("host_step");
        return;
    };
    writeln!(
        md,
        "\nHost step (host/benches/step.rs: the default scene at 1.5 mm cells, about 256,000 \
         particles, timed from 1.5 µs):\n\n\
         | model | particle-steps/s, 1 thread | 2 threads | scaling | cost vs elastic |\n\
         |---|---:|---:|---:|---:|"
    )
    .unwrap();
    for (label, a, b) in [("elastic", e1, e2), ("full model", f1, f2)] {
        writeln!(
            md,
            "| {label} | {:.2e} | {:.2e} | {:.2}× | {:.2}× |",
            1.0 / a,
            1.0 / b,
            a / b,
            a / e1
        )
        .unwrap();
    }
    if let (Some(t1), Some(t2)) = (
        host("full_model_spec22_1_threads"),
        host("full_model_spec22_2_threads"),
    ) {
        writeln!(
            md,
            "| full model, MODEL_SPEC §22.7 (explicit, tol_D = 1e-4) | {:.2e} | {:.2e} | {:.2}× | {:.2}× |",
            1.0 / t1,
            1.0 / t2,
            t1 / t2,
            t1 / e1
        )
        .unwrap();
    }
    writeln!(
        md,
        "\nTargets: elastic at least 1.4e6 particle-steps/s per core: {}; \
         full model at most about twice the elastic cost: {} with the library defaults.",
        met(1.0 / e1 >= 1.4e6),
        met(f1 / e1 <= 2.0)
    )
    .unwrap();
}

/// Where the update's time goes, from profiling.
fn write_where_the_time_goes(md: &mut String) {
    writeln!(
        md,
        "\nWhere the time goes (`valgrind --tool=callgrind` on `cargo run --release --example \
         profile_update -- damaging`, and `perf record`): per rate evaluation, the per-bin \
         growth-rate loop (two square roots and two divisions per bin, vectorized across bins) \
         and, with the equilibrium-limited integrator, the same K_I at the end of the trial; \
         the self-consistent solve of MODEL_SPEC §7.4 (`interaction::Matrix::solve`, reduced in \
         closed form to a real 2×2 system), whose square roots and divisions form one \
         dependency chain; the stress with its cube root and EOS exponential; and the \
         trigonometric eigenvalues when σ has shear components. Per update, the number of \
         evaluations is set by the sub-step controller of MODEL_SPEC §22.5: a point that goes \
         from onset to D_c needs about D_c/tol_D accepted sub-steps over its life, and every \
         trial after a cut doubles the step and is often rejected again, so that tol_D is the \
         setting that buys the most time (compare the §22.7 row of the table above with the \
         default).\n"
    )
    .unwrap();
}

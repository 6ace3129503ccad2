//! `brittle effects`: what each physics switch costs and what it changes, written
//! to `effects.md` (and the raw numbers to `effects.json`).
//!
//! For a set of switch combinations, each applied to every material of the scene (the
//! built-in default impact unless a scene file is given):
//! - (a, c) the scene runs in-process without VTU output; its per-phase wall times, CPU time,
//!   balances and measurements (energy error, largest damage, failed particles and, when the
//!   run's summary has them, crater and damage fronts) are read from the run's JSON summary,
//!   and the bytes per particle from the allocated arrays;
//! - (b) the single-point update of each material is timed with `std::time::Instant` along a
//!   fixed damaging path, median of repeats;
//! - (d) the library's exact shortcuts are switched off
//!   ([`Simulation::set_exact_shortcuts`]) and the scene's material phase is timed again,
//!   on and off runs alternating, the least time of the repeats kept; the histories of the
//!   on and off runs are compared byte for byte.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use serde_json::{json, Value};
use tonge_ramesh::Material;

use brittle_core::impact::{ImpactDetails, ImpactSummary, ImpactTracker};
use brittle_core::input::matspec::describe_switches;
use brittle_core::input::scene::{self, Scene};
use brittle_core::input::Simulation;
use brittle_core::output::{write_history_row, RunSummary};
use brittle_core::run::{run_observed, RunObserver, RunOptions, RunResult};
use brittle_core::solver::constitutive::retry_copy_bytes_per_particle;

use crate::markdown;

/// End time of the default scene's runs in the report \[s\] (the scene's own end time).
pub const DEFAULT_END: f64 = 5e-6;

/// Arguments of `brittle effects`.
#[derive(Args, Debug, Clone)]
pub struct EffectsArgs {
    /// Scene file (TOML); without it the built-in default scene.
    pub scene: Option<PathBuf>,
    /// Output folder for effects.md and effects.json (`--out docs` rewrites the committed
    /// ones).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// End time of every run (s) [default: 5e-6 for the built-in scene, else the scene's].
    #[arg(long, allow_negative_numbers = true)]
    pub end: Option<f64>,
    /// Override a scene key (as for `brittle run`); repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Worker threads [default: all cores].
    #[arg(long)]
    pub threads: Option<usize>,
    /// Increments of the single-point path.
    #[arg(long, default_value_t = 4000)]
    pub point_updates: usize,
    /// Repeats of each single-point timing (the median is reported).
    #[arg(long, default_value_t = 21)]
    pub point_repeats: usize,
    /// Runs of the scene with the exact shortcuts on and off each (alternating; the least
    /// material-phase time is reported).
    #[arg(long, default_value_t = 2)]
    pub shortcut_repeats: usize,
}

/// One combination of switches, applied to every material of the scene.
#[derive(Clone, Copy, Debug)]
pub struct Combo {
    /// Short label.
    pub label: &'static str,
    /// Material-table keys and TOML values, e.g. `("damage", "\"off\"")`.
    pub sets: &'static [(&'static str, &'static str)],
}

impl Combo {
    /// What changes from the scene's own switches, e.g. `damage = off, heating = false`.
    pub fn change(&self) -> String {
        if self.sets.is_empty() {
            return "the scene's switches".into();
        }
        let sets: Vec<String> = self
            .sets
            .iter()
            .map(|(k, v)| format!("{k} = {}", v.trim_matches('"')))
            .collect();
        sets.join(", ")
    }
}

/// The combinations: the scene as given, each switch turned down on its own (granular flow,
/// off by default, turned on), and all off.
pub const COMBOS: &[Combo] = &[
    Combo {
        label: "default",
        sets: &[],
    },
    Combo {
        label: "no-interaction",
        sets: &[("damage", "\"no-interaction\"")],
    },
    Combo {
        label: "damage-off",
        sets: &[("damage", "\"off\"")],
    },
    Combo {
        label: "heating-off",
        sets: &[("heating", "false")],
    },
    Combo {
        label: "failure-off",
        sets: &[("failure", "false")],
    },
    Combo {
        label: "granular-on",
        sets: &[("granular_flow", "true")],
    },
    Combo {
        label: "eos-linear",
        sets: &[("eos", "\"linear\"")],
    },
    Combo {
        label: "flaw-sampling",
        sets: &[("flaw_sampling", "1")],
    },
    Combo {
        label: "all-off",
        sets: &[
            ("damage", "\"off\""),
            ("heating", "false"),
            ("failure", "false"),
            ("eos", "\"linear\""),
        ],
    },
];

/// Bytes per particle of one material in a run.
#[derive(Clone, Debug)]
pub struct MaterialBytes {
    /// Scene material name.
    pub name: String,
    /// Switches in force.
    pub switches: String,
    /// Library state [bytes per particle].
    pub state: usize,
    /// Start-of-step copy for retries (damage only) [bytes per particle].
    pub retry_copy: usize,
    /// Host arrays [bytes per particle].
    pub host: usize,
}

impl MaterialBytes {
    /// Everything per particle of this material.
    pub fn total(&self) -> usize {
        self.state + self.retry_copy + self.host
    }
}

/// One run of the scene.
#[derive(Clone, Debug)]
pub struct SceneRun {
    /// Index into [`COMBOS`].
    pub combo: usize,
    /// Exact shortcuts on.
    pub shortcuts: bool,
    /// The run's summary.
    pub summary: RunSummary,
    /// Its impact measurements (scenes with an `[impact]` table).
    pub impact: Option<ImpactSummary>,
    /// Its `summary.json`, as written.
    pub json: Value,
    /// The run's history rows, as `history.csv` holds them (to compare runs).
    pub history: String,
    /// Bytes per particle per material.
    pub bytes: Vec<MaterialBytes>,
}

impl SceneRun {
    /// Particle updates performed.
    pub fn particle_steps(&self) -> f64 {
        self.summary.particle_steps as f64
    }
    /// Wall time of the step phases (P2G, grid, G2P, XPIC, material) \[s\].
    pub fn step_wall(&self) -> f64 {
        self.summary.step_wall()
    }
    /// Wall time of the material phase \[s\].
    pub fn material_wall(&self) -> f64 {
        self.summary.timings_s.material
    }
    /// CPU time (all threads) of the material phase \[s\].
    pub fn material_cpu(&self) -> f64 {
        self.summary.timings_s.material_cpu
    }
    /// The impact values of the report's table: crater depth and diameter, failed-zone
    /// depth in basalt and glass, damage front in basalt and glass \[m\].
    fn impact_values(&self) -> [Option<f64>; 6] {
        match &self.impact {
            Some(i) => [
                i.crater_depth_m,
                i.crater_diameter_m,
                i.failed_zone_depth_basalt_m,
                i.failed_zone_depth_glass_m,
                i.damage_front_basalt_m,
                i.damage_front_glass_m,
            ],
            None => [None; 6],
        }
    }
}

/// Timing of the single-point update of one material along the path.
#[derive(Clone, Debug)]
pub struct PointTiming {
    /// Index into [`COMBOS`].
    pub combo: usize,
    /// Scene material name.
    pub material: String,
    /// Exact shortcuts on.
    pub shortcuts: bool,
    /// State \[bytes\].
    pub state_bytes: usize,
    /// Time per update of each repeat (`Instant`, wall) \[s\].
    pub per_update_s: Vec<f64>,
    /// CPU time of the timing thread per update of each repeat \[s\] (no waits for a core).
    pub cpu_per_update_s: Vec<f64>,
    /// Updates performed per repeat (fewer than the path's when an update failed).
    pub updates: usize,
    /// Updates that grew damage (the rest were elastic or of a failed point).
    pub growing: usize,
    /// Damage at the end of the path (0 without damage).
    pub final_damage: f64,
    /// Whether the point failed on the path.
    pub failed: bool,
    /// Largest compressive axial stress −σ11 on the path \[Pa\].
    pub peak_stress_pa: f64,
}

impl PointTiming {
    /// Median time per update \[s\].
    pub fn median(&self) -> f64 {
        median(&self.per_update_s)
    }
    /// Median thread CPU time per update \[s\].
    pub fn cpu_median(&self) -> f64 {
        median(&self.cpu_per_update_s)
    }
}

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    match s.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => s[n / 2],
        n => 0.5 * (s[n / 2 - 1] + s[n / 2]),
    }
}

/// Axial strain rate of the single-point path \[1/s\].
pub const POINT_RATE: f64 = 1e4;
/// Largest axial compressive strain of the single-point path [-].
pub const POINT_STRAIN: f64 = 0.02;
/// Lateral stretch per unit axial compression of the path (F22 = F33 = exp(ν ε)).
pub const POINT_LATERAL: f64 = 0.26;

fn path_f(e: f64) -> [f64; 9] {
    let lat = (POINT_LATERAL * e).exp();
    [(-e).exp(), 0.0, 0.0, 0.0, lat, 0.0, 0.0, 0.0, lat]
}

/// The fixed path: F = diag(e^−ε, e^{νε}, e^{νε}), ε from 0 to [`POINT_STRAIN`] in `n` equal
/// increments at [`POINT_RATE`]; returns the deformation gradients and the time increment.
pub fn point_path(n: usize) -> (Vec<[f64; 9]>, f64) {
    let de = POINT_STRAIN / n as f64;
    (
        (0..=n).map(|k| path_f(k as f64 * de)).collect(),
        de / POINT_RATE,
    )
}

/// CPU time of the calling thread \[s\] (`CLOCK_THREAD_CPUTIME_ID`).
pub fn thread_cpu_seconds() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes into the timespec we own; the clock id is valid on Linux.
    if unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) } != 0 {
        return f64::NAN;
    }
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// One timed pass of `m` along the path `fs` from the initial state; appends the time per
/// update to `out.per_update_s` and records what the path did.
fn time_pass(m: &Material, fs: &[[f64; 9]], dt: f64, out: &mut PointTiming) {
    let mut state = vec![0.0; m.state_len()];
    if m.effects().flaw_sampling {
        // A realisation of 1 m³: every bin holds at least 3.5e4 flaws for basalt, so the path
        // is the deterministic one to within a percent and the time is the sampling's cost.
        m.init_state_sampled(&mut state, 1.0, 1)
    } else {
        m.init_state(&mut state)
    }
    .expect("initial state");
    let lay = m.layout();
    let mut sig = [0.0; 6];
    let mut peak = 0.0f64;
    let mut done = 0;
    let (mut growing, mut d_last) = (0, 0.0);
    let c0 = thread_cpu_seconds();
    let t0 = Instant::now();
    for w in fs.windows(2) {
        if m.update(dt, &w[0], &w[1], &mut sig, &mut state).is_err() {
            break;
        }
        peak = peak.max(-sig[0]);
        if let Some(i) = lay.damage {
            growing += usize::from(state[i] > d_last);
            d_last = state[i];
        }
        done += 1;
    }
    let el = t0.elapsed().as_secs_f64();
    let cpu = thread_cpu_seconds() - c0;
    out.per_update_s.push(el / done.max(1) as f64);
    out.cpu_per_update_s.push(cpu / done.max(1) as f64);
    out.updates = done;
    out.growing = growing;
    out.peak_stress_pa = peak;
    out.final_damage = lay.damage.map_or(0.0, |i| state[i]);
    out.failed = lay.failed.is_some_and(|i| state[i] != 0.0);
}

/// Times each material along the path of `n` increments, `repeats` times; the repeats go
/// round the materials in turn, so that a burst of other work on the machine falls on all
/// of them alike.
pub fn time_points(
    list: &[(&Material, usize, &str, bool)],
    n: usize,
    repeats: usize,
) -> Vec<PointTiming> {
    let (fs, dt) = point_path(n);
    let mut out: Vec<PointTiming> = list
        .iter()
        .map(|&(m, combo, name, shortcuts)| PointTiming {
            combo,
            material: name.to_string(),
            shortcuts,
            state_bytes: 8 * m.state_len(),
            per_update_s: Vec::new(),
            cpu_per_update_s: Vec::new(),
            updates: 0,
            growing: 0,
            final_damage: 0.0,
            failed: false,
            peak_stress_pa: 0.0,
        })
        .collect();
    for _ in 0..repeats.max(1) {
        for (o, (m, ..)) in out.iter_mut().zip(list) {
            time_pass(m, &fs, dt, o);
        }
    }
    out
}

/// Impact measurements for the built-in scene when it has no `[impact]` table of its own
/// (its bodies and materials: projectile, glass, rock = basalt).
const DEFAULT_IMPACT: [&str; 3] = [
    "impact.projectile=\"projectile\"",
    "impact.basalt=\"rock\"",
    "impact.glass=\"glass\"",
];

fn load_scene(a: &EffectsArgs, extra: &[String]) -> Result<Scene, String> {
    let mut sets = Vec::new();
    if a.scene.is_none() && scene::load_default(&a.set)?.impact.is_none() {
        sets.extend(DEFAULT_IMPACT.iter().map(|s| s.to_string()));
    }
    sets.extend_from_slice(&a.set);
    sets.extend_from_slice(extra);
    let mut s = match &a.scene {
        Some(p) => scene::load_file(p, &sets)?,
        None => scene::load_default(&sets)?,
    };
    match (a.end, &a.scene) {
        (Some(t), _) => s.solver.end_time = t,
        (None, None) => s.solver.end_time = DEFAULT_END,
        (None, Some(_)) => {}
    }
    s.vtu = false;
    Ok(s)
}

fn combo_sets(base: &Scene, c: &Combo) -> Vec<String> {
    let mut v = Vec::new();
    for m in &base.materials {
        for (k, val) in c.sets {
            v.push(format!("materials.{}.{k}={val}", m.name));
        }
    }
    v
}

fn run_scene(
    a: &EffectsArgs,
    base: &Scene,
    combo: usize,
    shortcuts: bool,
    work: &Path,
    threads: usize,
) -> Result<SceneRun, String> {
    let scene = load_scene(a, &combo_sets(base, &COMBOS[combo]))?;
    let mut sim = Simulation::new(scene)?;
    sim.set_exact_shortcuts(shortcuts);
    let host = sim.particles.host_bytes_per_particle();
    let bytes = sim
        .scene
        .materials
        .iter()
        .zip(&sim.materials)
        .map(|(sm, m)| MaterialBytes {
            name: sm.name.clone(),
            switches: describe_switches(m.params()),
            state: 8 * m.state_len(),
            retry_copy: retry_copy_bytes_per_particle(m),
            host,
        })
        .collect();
    let label = COMBOS[combo].label;
    let opts = RunOptions {
        out_dir: work.join(format!("{label}-{}", on_off(shortcuts))),
        progress: false,
        json: None,
        threads,
    };
    let mut history = HistoryRows::default();
    let mut tracker = ImpactTracker::new(&sim);
    let mut observers: Vec<&mut dyn RunObserver> = Vec::new();
    if let Some(t) = tracker.as_mut() {
        observers.push(t);
    }
    observers.push(&mut history);
    let r = run_observed(&mut sim, &opts, &mut observers)
        .map_err(|e| format!("effects: run {label}: {e}"))?;
    let impact = match &tracker {
        Some(t) => Some(t.summary(&impact_files(&r)?)),
        None => None,
    };
    Ok(SceneRun {
        combo,
        shortcuts,
        json: r.json(),
        summary: r.summary,
        impact,
        history: history.text,
        bytes,
    })
}

/// The files the impact measurements wrote (their summary entry `impact.files`).
fn impact_files(r: &RunResult) -> Result<Vec<PathBuf>, String> {
    let files = r.json()["impact"]["files"].clone();
    serde_json::from_value(files).map_err(|e| format!("effects: impact.files: {e}"))
}

/// The run's history rows (as `history.csv` holds them, without its header), kept in memory
/// to compare runs.
#[derive(Default)]
struct HistoryRows {
    text: String,
    every: u64,
}

impl HistoryRows {
    fn row(&mut self, sim: &Simulation) {
        let mut line = Vec::new();
        write_history_row(&mut line, sim).expect("writing to memory");
        self.text.push_str(&String::from_utf8_lossy(&line));
    }
}

impl RunObserver for HistoryRows {
    fn on_start(&mut self, sim: &Simulation) {
        self.every = sim.scene.history_every;
        self.row(sim);
    }
    fn on_step(&mut self, sim: &Simulation) {
        if sim.steps.is_multiple_of(self.every) {
            self.row(sim);
        }
    }
    fn finish(&mut self, sim: &Simulation) -> Vec<String> {
        if !sim.steps.is_multiple_of(self.every) {
            self.row(sim);
        }
        Vec::new()
    }
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".into())
}

/// Everything measured by one `brittle effects` call.
#[derive(Clone, Debug)]
pub struct Measurements {
    /// One run per combination (shortcuts on), in [`COMBOS`] order.
    pub runs: Vec<SceneRun>,
    /// Extra runs of the first combination for the shortcut comparison, alternating on/off
    /// (the first "on" run is `runs[0]`).
    pub shortcut_runs: Vec<SceneRun>,
    /// Single-point timings, per combination and material, shortcuts on; then the first
    /// combination with shortcuts off.
    pub points: Vec<PointTiming>,
    /// Load average at the start and at the end.
    pub load: (String, String),
    /// Wall time of the whole command \[s\].
    pub wall_s: f64,
    /// Worker threads.
    pub threads: usize,
    /// Depth of the target's far face below the impact point, along the impact axis \[m\]
    /// (scenes with impact measurements).
    pub target_depth_m: Option<f64>,
}

impl Measurements {
    /// The single-point timing of `material` in the default combination, with the
    /// shortcuts on or off.
    pub fn default_point(&self, material: &str, shortcuts: bool) -> Option<&PointTiming> {
        self.points
            .iter()
            .find(|p| p.combo == 0 && p.shortcuts == shortcuts && p.material == material)
    }
}

/// Depth below the impact point of the target's far face (bodies outside the projectile's
/// velocity field) along the impact axis.
fn target_depth(scene: &Scene) -> Option<f64> {
    let spec = scene.impact.as_ref()?;
    let g = &spec.geometry;
    let pfield = scene.bodies[spec.projectile].field;
    scene
        .bodies
        .iter()
        .filter(|b| b.field != pfield)
        .flat_map(|b| {
            let (lo, hi) = b.geometry.bounds();
            [g.depth(&lo), g.depth(&hi)]
        })
        .reduce(f64::max)
}

/// Runs every measurement.
pub fn measure(a: &EffectsArgs, work: &Path) -> Result<Measurements, String> {
    let t0 = Instant::now();
    let load0 = load_average();
    let threads = rayon::current_num_threads();
    let base = load_scene(a, &[])?;
    // (b) single point first: short, and on a quieter machine than after the runs
    let mut mats: Vec<(Material, usize, String, bool)> = Vec::new();
    for (ci, c) in COMBOS.iter().enumerate() {
        let scene = load_scene(a, &combo_sets(&base, c))?;
        for sm in &scene.materials {
            let m = Material::new(sm.spec.params.clone())
                .map_err(|e| format!("materials.{}.{}: {}", sm.name, e.field, e.message))?;
            if ci == 0 {
                let off = m.clone().with_shortcuts(false);
                mats.push((off, 0, sm.name.clone(), false));
            }
            mats.push((m, ci, sm.name.clone(), true));
        }
    }
    let list: Vec<_> = mats
        .iter()
        .map(|(m, c, n, s)| (m, *c, n.as_str(), *s))
        .collect();
    let points = time_points(&list, a.point_updates, a.point_repeats);
    eprintln!(
        "effects: single-point timings done ({:.1} s)",
        t0.elapsed().as_secs_f64()
    );
    let total = COMBOS.len() + (2 * a.shortcut_repeats).saturating_sub(1);
    let mut k = 0;
    let mut step = |what: &str, r: &SceneRun| {
        k += 1;
        eprintln!(
            "effects: [{k}/{total}] {what}: {} steps, material phase {:.1} s, wall {:.1} s",
            r.summary.steps,
            r.material_wall(),
            r.summary.wall_s
        );
    };
    let mut runs = Vec::new();
    let mut shortcut_runs = Vec::new();
    for ci in 0..COMBOS.len() {
        let r = run_scene(a, &base, ci, true, work, threads)?;
        step(COMBOS[ci].label, &r);
        runs.push(r);
        if ci == 0 {
            // right after the first "on" run: off, then further on/off pairs
            for rep in 0..a.shortcut_repeats {
                if rep > 0 {
                    let r = run_scene(a, &base, 0, true, work, threads)?;
                    step("default, shortcuts on", &r);
                    shortcut_runs.push(r);
                }
                let r = run_scene(a, &base, 0, false, work, threads)?;
                step("default, shortcuts off", &r);
                shortcut_runs.push(r);
            }
        }
    }
    Ok(Measurements {
        runs,
        shortcut_runs,
        points,
        load: (load0, load_average()),
        wall_s: t0.elapsed().as_secs_f64(),
        threads,
        target_depth_m: target_depth(&base),
    })
}

fn us(x: f64) -> String {
    format!("{:.3}", x * 1e6)
}

fn opt_m(v: Option<f64>) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{:.2}", x * 1e3),
        _ => "—".into(),
    }
}

/// The markdown report.
pub fn report(a: &EffectsArgs, m: &Measurements, command: &str) -> String {
    let mut s = String::new();
    write_intro(&mut s, m, command);
    write_scene(&mut s, a, m);
    write_cost(&mut s, m);
    write_point_table(&mut s, a, m);
    write_switch_changes(&mut s, m);
    write_impact_measurements(&mut s, m);
    write_shortcut_runs(&mut s, m);
    write_shortcut_points(&mut s, m);
    write_host_notes(&mut s);
    s
}

/// Title, the command and the machine.
fn write_intro(s: &mut String, m: &Measurements, command: &str) {
    let _ = writeln!(s, "# What the physics switches cost and what they change\n");
    let _ = writeln!(
        s,
        "Written by `{command}`; every number below is that command's own output. \
         The raw numbers are in `effects.json`.\n"
    );
    let _ = writeln!(
        s,
        "**Machine**: {} worker thread(s) on a machine with {} logical CPU(s), shared with \
         other jobs that may have been running (load average {} at the start, {} at the end; \
         1, 5, 15 min). Wall times on a shared machine carry noise of tens of percent and more; \
         the CPU times (which leave out the waits for a core) are the steadier measure, and the \
         ratios below are taken from them. The whole report \
         took {:.0} s.\n",
        m.threads,
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        m.load.0,
        m.load.1,
        m.wall_s
    );
}

/// The scene, the combinations and the default combination's switches.
fn write_scene(s: &mut String, a: &EffectsArgs, m: &Measurements) {
    let r0 = &m.runs[0];
    let sm = &r0.summary;
    let _ = writeln!(
        s,
        "**Scene**: {} ({} particles, {} x {} x {} cells of {} m), run to t = {:.3e} s{} \
         without VTU output. Each combination applies its switches to every material of the \
         scene (glass = Pyrex, rock = basalt in the built-in scene); everything else is the \
         scene's.{}\n",
        sm.scene,
        sm.particles,
        sm.cells[0],
        sm.cells[1],
        sm.cells[2],
        Value::from(sm.cell_size_m),
        sm.end_time_s,
        if a.scene.is_none() && a.end.is_none() {
            " (the built-in scene runs 20 µs; shortened so that the report takes minutes)"
        } else {
            ""
        },
        if a.set.is_empty() {
            String::new()
        } else {
            format!(" Overrides: `{}`.", a.set.join("`, `"))
        }
    );
    markdown::table_head(s, &["combination", "switches changed"], "");
    for c in COMBOS {
        let _ = writeln!(s, "| {} | {} |", c.label, c.change());
    }
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "Switches of the scene's materials in the `default` combination: {}.\n",
        markdown::join(
            r0.bytes
                .iter()
                .map(|b| format!("{}: {}", b.name, b.switches)),
            "; "
        )
    );
}

/// (a): time and bytes per particle-step of each combination.
fn write_cost(s: &mut String, m: &Measurements) {
    let r0 = &m.runs[0];
    let _ = writeln!(s, "## (a) Cost of the impact per particle-step\n");
    let _ = writeln!(
        s,
        "Wall time of the step phases (P2G, grid, G2P, XPIC, material; the run's `timings_s`) \
         and of the material phase alone, divided by the particle-steps (active particles \
         summed over steps); CPU time is the process's user + system time over all threads, of \
         the whole time loop (`cpu_s`) and of the material phase (`timings_s.material_cpu`). Bytes per particle are those allocated: the library state, \
         the start-of-step copy the material phase keeps for retries (materials with damage) \
         and the host's per-particle arrays (as `brittle run --explain` prints them). \
         `x default` is the CPU time per particle-step relative to the default (ratios of wall \
         times move with the load of the other jobs on a shared machine).\n"
    );
    let names = markdown::join(r0.bytes.iter().map(|b| &b.name), " / ");
    markdown::table_head(
        s,
        &[
            "combination".to_string(),
            format!("state bytes/particle ({names})"),
            format!("total bytes/particle ({names})"),
            "steps".into(),
            "particle-steps".into(),
            "step wall / particle-step [µs]".into(),
            "material phase / particle-step [µs]".into(),
            "CPU / particle-step [µs]".into(),
            "material CPU / particle-step [µs]".into(),
            "x default (CPU)".into(),
            "retried updates".into(),
        ],
        "",
    );
    let ref_cost = r0.summary.cpu_s / r0.particle_steps();
    for r in &m.runs {
        let ps = r.particle_steps();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.2} | {} |",
            COMBOS[r.combo].label,
            markdown::join(r.bytes.iter().map(|b| b.state), " / "),
            markdown::join(r.bytes.iter().map(MaterialBytes::total), " / "),
            r.summary.steps,
            r.summary.particle_steps,
            us(r.step_wall() / ps),
            us(r.material_wall() / ps),
            us(r.summary.cpu_s / ps),
            us(r.material_cpu() / ps),
            r.summary.cpu_s / ps / ref_cost,
            r.summary.retried_updates,
        );
    }
    let _ = writeln!(s);
}

/// Least and largest of `v` (∞ and 0 for none).
fn range(v: &[f64]) -> (f64, f64) {
    (
        v.iter().cloned().fold(f64::INFINITY, f64::min),
        v.iter().cloned().fold(0.0, f64::max),
    )
}

/// (b): the single-point timings with the shortcuts on.
fn write_point_table(s: &mut String, a: &EffectsArgs, m: &Measurements) {
    let _ = writeln!(s, "## (b) Single-point update\n");
    let _ = writeln!(
        s,
        "`Material::update` called in-process along one fixed damaging path: \
         F = diag(e^-ε, e^(νε), e^(νε)) with ν = {POINT_LATERAL}, ε from 0 to {POINT_STRAIN} in \
         {} equal increments at {POINT_RATE:e} 1/s, from the initial state (with flaw sampling, a realisation of 1 m³), with the scene's \
         material parameters, on one thread. Each repeat times the whole path with \
         `std::time::Instant` (wall) and with the thread's CPU clock \
         (`CLOCK_THREAD_CPUTIME_ID`, which leaves out the waits for a core on a shared \
         machine); the repeats go round all the rows in turn, so that a burst of other work \
         falls on all alike. The table gives the medians over {} repeats of the time per \
         update, the range of the wall times, and the CPU median relative to the default \
         combination. The last columns show what the switches change on this path.\n",
        a.point_updates, a.point_repeats
    );
    markdown::table_head(
        s,
        &[
            "combination",
            "material",
            "state bytes",
            "median wall per update [µs]",
            "wall range [µs]",
            "median CPU per update [µs]",
            "x default (CPU)",
            "updates",
            "of which grew damage",
            "damage at the end",
            "failed",
            "peak −σ11 [Pa]",
        ],
        "",
    );
    for p in m.points.iter().filter(|p| p.shortcuts) {
        let (lo, hi) = range(&p.per_update_s);
        let reference = m
            .default_point(&p.material, true)
            .map_or(f64::NAN, PointTiming::cpu_median);
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {}–{} | {} | {:.2} | {} | {} | {:.4} | {} | {:.4e} |",
            COMBOS[p.combo].label,
            p.material,
            p.state_bytes,
            us(p.median()),
            us(lo),
            us(hi),
            us(p.cpu_median()),
            p.cpu_median() / reference,
            p.updates,
            p.growing,
            p.final_damage,
            yes_no(p.failed),
            p.peak_stress_pa
        );
    }
    let _ = writeln!(s);
}

fn yes_no(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

fn on_off(b: bool) -> &'static str {
    if b {
        "on"
    } else {
        "off"
    }
}

/// (c), first table: energy error, contact dissipation, damage and failed particles.
fn write_switch_changes(s: &mut String, m: &Measurements) {
    let _ = writeln!(s, "## (c) What each switch changes in the impact\n");
    let _ = writeln!(
        s,
        "At the end of each run: `energy_error` (relative change of the total energy with \
         every sink booked: kinetic + internal + contact potential + contact numerical loss + \
         dissipated + viscous + viscous lag + degradation switch − heat + friction + contact \
         guard + velocity filter + outflow), the contact's booked dissipation (friction, guard and its numerical \
         loss) relative to the initial total, the largest damage, the failed \
         and eroded particles.\n"
    );
    markdown::table_head(
        s,
        &[
            "combination",
            "energy error",
            "contact dissipated / E0",
            "max damage",
            "failed particles",
            "eroded",
        ],
        "",
    );
    for r in &m.runs {
        let v = &r.summary;
        let _ = writeln!(
            s,
            "| {} | {:.3e} | {:.3e} | {:.4} | {} | {} |",
            COMBOS[r.combo].label,
            v.energy_error,
            v.energy_j.contact_dissipated / v.energy_j.initial_total,
            v.max_damage,
            v.failed_particles,
            v.eroded_particles,
        );
    }
    let _ = writeln!(s);
}

/// (c), second table: the impact measurements of each run (or why there are none).
fn write_impact_measurements(s: &mut String, m: &Measurements) {
    if !m.runs.iter().any(|r| r.impact.is_some()) {
        let _ = writeln!(
            s,
            "The runs' summaries have no crater or damage-front keys (no `[impact]` table in \
             this scene), so the crater and damage fronts are not reported."
        );
        let _ = writeln!(s);
        return;
    }
    let _ = writeln!(
        s,
        "The run's impact measurements (`crater_depth_m`, `crater_diameter_m`, \
         `failed_zone_depth_basalt_m`, `failed_zone_depth_glass_m`, \
         `damage_front_basalt_m`, `damage_front_glass_m` and the particle counts under \
         `impact` in the summary; definitions in `host/core/src/impact/mod.rs`). The crater is the \
         open hole left in the target (current positions); the failed zone is the failed \
         target material connected to the impact site (initial positions, outside the band \
         along the glass–basalt interface), so it is empty without failure; a damage front \
         is the farthest initial distance from the impact point of a target particle of \
         that material with D at or above the threshold.{}\n",
        match m.target_depth_m {
            Some(d) => format!(
                " The target's far face lies {:.2} mm below the impact point; a depth \
                 marked * reaches it (within a particle spacing): the hole or the failed \
                 zone has gone through the target and its depth cannot show what a switch \
                 does, so compare the damage fronts and the damaged counts.",
                d * 1e3
            ),
            None => String::new(),
        }
    );
    markdown::table_head(
        s,
        &[
            "combination",
            "crater depth [mm]",
            "crater diameter [mm]",
            "failed-zone depth basalt [mm]",
            "failed-zone depth glass [mm]",
            "damage front basalt [mm]",
            "damage front glass [mm]",
            "damaged basalt particles",
            "damaged glass particles",
            "failed target particles",
        ],
        "",
    );
    for r in &m.runs {
        write_impact_row(s, r, m.target_depth_m);
    }
    let _ = writeln!(s);
}

/// One run's row of the impact table; a depth that reaches the far face at `target_depth`
/// is marked *.
fn write_impact_row(s: &mut String, r: &SceneRun, target_depth: Option<f64>) {
    let v = r.impact_values();
    let imp = |k: fn(&ImpactDetails) -> usize| match &r.impact {
        Some(i) => k(&i.impact).to_string(),
        None => "—".into(),
    };
    let spacing = r
        .impact
        .as_ref()
        .map_or(0.0, |i| i.impact.particle_spacing_m);
    let depth = |k: usize| {
        let through = match (target_depth, v[k]) {
            (Some(d), Some(c)) => c > 0.0 && c >= d - spacing,
            _ => false,
        };
        format!("{}{}", opt_m(v[k]), if through { " *" } else { "" })
    };
    let _ = writeln!(
        s,
        "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
        COMBOS[r.combo].label,
        depth(0),
        opt_m(v[1]),
        depth(2),
        depth(3),
        opt_m(v[4]),
        opt_m(v[5]),
        imp(|i| i.damaged_basalt_particles),
        imp(|i| i.damaged_glass_particles),
        imp(|i| i.failed_target_particles),
    );
}

/// (d), scene runs: the material phase of every run with the shortcuts on and off, and
/// what the difference amounts to.
fn write_shortcut_runs(s: &mut String, m: &Measurements) {
    let _ = writeln!(s, "## (d) What the exact shortcuts save\n");
    let _ = writeln!(
        s,
        "The library skips the crack-growth machinery for a point whose stress cannot make any \
         flaw grow in the step, and reuses the last evaluation's stress; neither changes a \
         result (`tests/shortcut.rs` checks bit-for-bit equality). `brittle run --no-shortcuts` \
         (a measurement switch) turns them off. The `default` combination ran {} time(s) with \
         the shortcuts on and {} time(s) off, alternating. The table gives every run's \
         material phase: wall time (`timings_s.material`) and CPU time of the process over all \
         threads (`timings_s.material_cpu`; on a shared machine the CPU time is the steadier \
         of the two, as the wall time also counts the waits for a core).\n",
        1 + m.shortcut_runs.iter().filter(|r| r.shortcuts).count(),
        m.shortcut_runs.iter().filter(|r| !r.shortcuts).count()
    );
    let r0 = &m.runs[0];
    let all: Vec<&SceneRun> = std::iter::once(r0).chain(&m.shortcut_runs).collect();
    markdown::table_head(
        s,
        &[
            "run",
            "shortcuts",
            "material phase wall [s]",
            "material phase CPU [s]",
            "material CPU / particle-step [µs]",
            "retries (thread-s)",
            "CPU of the run [s]",
        ],
        "",
    );
    for (i, r) in all.iter().enumerate() {
        let _ = writeln!(
            s,
            "| {} | {} | {:.2} | {:.2} | {} | {:.2} | {:.2} |",
            i + 1,
            on_off(r.shortcuts),
            r.material_wall(),
            r.material_cpu(),
            us(r.material_cpu() / r.particle_steps()),
            r.summary.timings_s.material_retries_thread_s,
            r.summary.cpu_s,
        );
    }
    let _ = writeln!(s);
    write_shortcut_verdict(s, &all, all.iter().all(|r| r.history == r0.history));
}

/// The material-phase times of `runs` with the shortcuts `on` (or off).
fn pick(runs: &[&SceneRun], on: bool, f: fn(&SceneRun) -> f64) -> Vec<f64> {
    runs.iter()
        .filter(|r| r.shortcuts == on)
        .map(|r| f(r))
        .collect()
}

/// The paragraph on the shortcut runs: means and ranges of the material phase with and
/// without, whether the two kinds are separated, and whether the histories agree.
fn write_shortcut_verdict(s: &mut String, all: &[&SceneRun], identical: bool) {
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let lo = |v: &[f64]| v.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = |v: &[f64]| v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let (cpu_on, cpu_off) = (
        pick(all, true, SceneRun::material_cpu),
        pick(all, false, SceneRun::material_cpu),
    );
    let (wall_on, wall_off) = (
        pick(all, true, SceneRun::material_wall),
        pick(all, false, SceneRun::material_wall),
    );
    let (con, coff) = (mean(&cpu_on), mean(&cpu_off));
    // separated only when the gap between the kinds exceeds the spread within each kind
    let spread = ((hi(&cpu_on) - lo(&cpu_on)) / lo(&cpu_on))
        .max((hi(&cpu_off) - lo(&cpu_off)) / lo(&cpu_off));
    let gap = if con <= coff {
        (lo(&cpu_off) - hi(&cpu_on)) / hi(&cpu_on)
    } else {
        (lo(&cpu_on) - hi(&cpu_off)) / hi(&cpu_off)
    };
    let verdict = if gap > spread {
        format!(
            "the two kinds of runs are separated by more than the spread within each kind \
             (up to {:.1} %)",
            100.0 * spread
        )
    } else {
        format!(
            "the difference is not larger than the spread between runs of the same kind (up \
             to {:.1} %), so it is not resolved by these runs",
            100.0 * spread
        )
    };
    let _ = writeln!(
        s,
        "Material-phase CPU time, mean of the runs: {con:.2} s with the shortcuts ({:.2}–{:.2}), \
         {coff:.2} s without ({:.2}–{:.2}); switching them off changes it by {:+.1} % on this \
         impact; {verdict}. Wall time of the material phase: {:.2}–{:.2} s with, {:.2}–{:.2} s \
         without. Histories (energies, momentum, damage, failed particles at every step) of \
         all on and off runs identical: **{}**.\n",
        lo(&cpu_on),
        hi(&cpu_on),
        lo(&cpu_off),
        hi(&cpu_off),
        100.0 * (coff - con) / con,
        lo(&wall_on),
        hi(&wall_on),
        lo(&wall_off),
        hi(&wall_off),
        yes_no(identical)
    );
}

/// (d), single point: medians with the shortcuts on and off.
fn write_shortcut_points(s: &mut String, m: &Measurements) {
    let _ = writeln!(
        s,
        "Single point, the path of (b), shortcuts on and off (medians over the same repeats):\n"
    );
    markdown::table_head(
        s,
        &[
            "material",
            "median wall per update, on [µs]",
            "off [µs]",
            "off/on",
            "median CPU per update, on [µs]",
            "off [µs]",
            "off/on",
        ],
        "",
    );
    for p in m.points.iter().filter(|p| p.combo == 0 && p.shortcuts) {
        if let Some(q) = m.default_point(&p.material, false) {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.3} | {} | {} | {:.3} |",
                p.material,
                us(p.median()),
                us(q.median()),
                q.median() / p.median(),
                us(p.cpu_median()),
                us(q.cpu_median()),
                q.cpu_median() / p.cpu_median()
            );
        }
    }
    let _ = writeln!(s);
}

/// How the host's arrays and outputs follow the switches.
fn write_host_notes(s: &mut String) {
    let _ = writeln!(s, "## How the host follows the switches\n");
    let _ = writeln!(
        s,
        "- The library state holds only the slots the switches need: no flaw, damage or failure \
           slots with damage off, no temperature with heating off (`state bytes` above).\n\
         - The host allocates its optional per-particle arrays only when the scene needs them: \
           q and its work with the artificial viscosity on, the step displacement with MUSL, \
           the projected velocity with XPIC; the material phase keeps a start-of-step copy only \
           for materials with damage. `brittle run --explain` prints these bytes.\n\
         - The VTU frames carry temperature only when a material heats, damage and failed only \
           when a material has damage, viscosity only when it is on.\n\
         - Shock heating from the viscous work is skipped for materials without temperature."
    );
}

/// JSON of the measurements.
pub fn to_json(m: &Measurements, command: &str) -> Value {
    let runs: Vec<Value> = m
        .runs
        .iter()
        .chain(&m.shortcut_runs)
        .map(|r| {
            json!({
                "combination": COMBOS[r.combo].label,
                "shortcuts": r.shortcuts,
                "bytes_per_particle": r.bytes.iter().map(|b| json!({
                    "material": b.name, "switches": b.switches, "state": b.state,
                    "retry_copy": b.retry_copy, "host": b.host, "total": b.total(),
                })).collect::<Vec<_>>(),
                "summary": r.json,
            })
        })
        .collect();
    let points: Vec<Value> = m
        .points
        .iter()
        .map(|p| {
            json!({
                "combination": COMBOS[p.combo].label,
                "material": p.material,
                "shortcuts": p.shortcuts,
                "state_bytes": p.state_bytes,
                "per_update_s": p.per_update_s,
                "median_per_update_s": p.median(),
                "thread_cpu_per_update_s": p.cpu_per_update_s,
                "median_thread_cpu_per_update_s": p.cpu_median(),
                "updates": p.updates,
                "damage_growing_updates": p.growing,
                "final_damage": p.final_damage,
                "failed": p.failed,
                "peak_stress_pa": p.peak_stress_pa,
            })
        })
        .collect();
    json!({
        "command": command,
        "threads": m.threads,
        "load_average_start": m.load.0,
        "load_average_end": m.load.1,
        "wall_s": m.wall_s,
        "runs": runs,
        "points": points,
    })
}

/// `brittle effects`: measures and writes `effects.md` and `effects.json` into `a.out`.
pub fn cmd_effects(a: EffectsArgs) -> Result<(), String> {
    brittle_core::run::set_threads(a.threads)?;
    if let Some(t) = a.end {
        if !(t > 0.0 && t.is_finite()) {
            return Err(format!("--end must be > 0, got {t}"));
        }
    }
    if a.point_updates == 0 || a.point_repeats == 0 || a.shortcut_repeats == 0 {
        return Err("--point-updates, --point-repeats and --shortcut-repeats must be >= 1".into());
    }
    std::fs::create_dir_all(&a.out)
        .map_err(|e| format!("cannot create --out {}: {e}", a.out.display()))?;
    let work = std::env::temp_dir().join(format!("brittle-effects-{}", std::process::id()));
    let command = std::iter::once("brittle".to_string())
        .chain(std::env::args().skip(1))
        .collect::<Vec<_>>()
        .join(" ");
    let m = measure(&a, &work);
    std::fs::remove_dir_all(&work).ok();
    let m = m?;
    let md = a.out.join("effects.md");
    std::fs::write(&md, report(&a, &m, &command))
        .map_err(|e| format!("cannot write {}: {e}", md.display()))?;
    let js = a.out.join("effects.json");
    let text = serde_json::to_string_pretty(&to_json(&m, &command)).expect("serialisable");
    std::fs::write(&js, text).map_err(|e| format!("cannot write {}: {e}", js.display()))?;
    println!(
        "wrote {} and {} ({:.0} s)",
        md.display(),
        js.display(),
        m.wall_s
    );
    Ok(())
}

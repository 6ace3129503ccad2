//! `brittle report impact`: runs the paper's two impacts (`scenes/impact-1.0kms.toml`,
//! `scenes/impact-2.2kms.toml`) at several resolutions, or reads the outputs of earlier runs,
//! and writes `impact.md` with its figures: the damage field on the symmetry plane (like the
//! paper's Fig. 2), the damage fronts with the P- and S-wave lines (like Fig. 3), the crater
//! (the open hole) against the paper's simulated and experimental values, the failed zone per
//! material and along the interface, and a convergence table with the wall time and particle
//! count of each run.
//!
//! Resolutions run coarse to fine, both speeds at each, within a time budget: before each run
//! its wall time is estimated from the same speed's previous run as w (h_prev/h)^4 (particles
//! ∝ h^-3, steps ∝ h^-1 at a fixed CFL number); a run that would end past the budget is skipped
//! and the report says so with the estimate.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;

use crate::figures::ConvergenceLine;
use crate::impact_compare::{self, Variant, VARIANTS};
use brittle_core::impact::figures::{self, FrontRun, PlanePanel};
use brittle_core::impact::run;
use brittle_core::impact::ImpactSummary;
use brittle_core::impact::{
    read_history_csv, read_plane_csv, ImpactRecord, PlanePoint, WaveSpeeds, HISTORY_HEADER,
};
use brittle_core::input::Simulation;
use brittle_core::output::RunSummary;
use brittle_core::run::RunOptions;
use tonge_ramesh::numfmt::plain;

/// Arguments of `brittle report impact`.
#[derive(Args, Debug)]
pub struct ImpactArgs {
    /// What to run and where to write.
    #[command(flatten)]
    pub report: ImpactReport,
    /// Worker threads [default: all cores].
    #[arg(long)]
    pub threads: Option<usize>,
}

/// One of the paper's impacts with its published values.
#[derive(Clone, Copy, Debug)]
pub struct Case {
    /// Label, e.g. "2.2 km/s".
    pub label: &'static str,
    /// Scene file name.
    pub file: &'static str,
    /// Scene file of the experiment's conditions (offset impact site, support table).
    pub experiment_file: &'static str,
    /// Folder-name key.
    pub key: &'static str,
    /// The paper's simulated end time after impact \[s\] (§4).
    pub end_after_impact: f64,
    /// The paper's simulated crater depth and diameter \[m\] (§4; 1 mm cells, 8 per cell).
    pub paper_sim: (f64, f64),
    /// The experiments' crater depth and diameter \[m\] (§4).
    pub experiment: (f64, f64),
}

/// The paper's two impacts (seed paper §4: "For the impact at 1.0 km/s the crater depth at the
/// end of the simulation (52 µs) was 8 mm with a diameter of 21 mm. This compares to a crater
/// depth of 3.9 mm and diameter of 20 mm in the experiments. ... 2.2 km/s ... 21 mm ... 29 mm
/// at 77 µs. The experimental crater depth was 9.0 mm with a crater diameter of 33 mm").
pub const CASES: [Case; 2] = [
    Case {
        label: "1.0 km/s",
        file: "impact-1.0kms.toml",
        experiment_file: "experiment-1.0kms.toml",
        key: "1.0kms",
        end_after_impact: 52e-6,
        paper_sim: (8e-3, 21e-3),
        experiment: (3.9e-3, 20e-3),
    },
    Case {
        label: "2.2 km/s",
        file: "impact-2.2kms.toml",
        experiment_file: "experiment-2.2kms.toml",
        key: "2.2kms",
        end_after_impact: 77e-6,
        paper_sim: (21e-3, 29e-3),
        experiment: (9.0e-3, 33e-3),
    },
];

/// Entry point of `brittle report impact`.
pub fn cmd_impact(o: ImpactArgs) -> Result<(), String> {
    brittle_core::run::set_threads(o.threads)?;
    let md = impact_report(&o.report)?;
    println!("wrote {}", md.display());
    Ok(())
}

/// Options of the impact report (the arguments of `brittle report impact` but the threads).
#[derive(Args, Clone, Debug)]
pub struct ImpactReport {
    /// Folder for impact.md and the PNG figures (`--out docs` rewrites the committed ones).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Folder holding impact-1.0kms.toml and impact-2.2kms.toml.
    #[arg(long, default_value = "scenes")]
    pub scenes: PathBuf,
    /// Folder for the runs' outputs (one sub-folder per speed and resolution).
    #[arg(long, default_value = "out/impact-report")]
    pub runs: PathBuf,
    /// Cell sizes (m), comma separated, run coarse to fine.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "0.005,0.0025,0.002",
        allow_negative_numbers = true
    )]
    pub cells: Vec<f64>,
    /// Particles per cell (1, 8, 27 or 64).
    #[arg(long, default_value_t = 8)]
    pub ppc: u32,
    /// Cell sizes (m) at which the other step schemes (update-stress-last, and MUSL with an
    /// XPIC(2) blend) are run beside the scenes' own MUSL, comma separated; the option alone
    /// for none.
    #[arg(
        long,
        value_delimiter = ',',
        num_args = 0..,
        default_value = "0.005,0.0025"
    )]
    pub scheme_cells: Vec<f64>,
    /// Wall-time budget for the runs (s).
    #[arg(
        long = "budget",
        value_name = "BUDGET",
        default_value_t = 1500.0,
        allow_negative_numbers = true
    )]
    pub budget_s: f64,
    /// Read the outputs of earlier runs where they exist instead of running again.
    #[arg(long)]
    pub reuse: bool,
    /// Cell sizes (m) of the variant comparison, comma separated: every variant runs at
    /// `--compare-at` (the finest by default), the variants marked for the mesh sensitivity at
    /// each; the option alone for none.
    #[arg(
        long,
        value_delimiter = ',',
        num_args = 0..,
        default_value = "0.005,0.0025",
        allow_negative_numbers = true
    )]
    pub compare_cells: Vec<f64>,
    /// The cell size (m) at which every variant is compared, one of `--compare-cells`
    /// [default: the finest of them].
    #[arg(long)]
    pub compare_at: Option<f64>,
    /// Variants of the comparison by key, comma separated (paper, experiment, ...) [default:
    /// every variant].
    #[arg(long, value_delimiter = ',')]
    pub variants: Vec<String>,
}

impl ImpactReport {
    /// The cell size of the variant comparison: `--compare-at`, else the finest of
    /// `--compare-cells` (None without them).
    pub fn comparison_cell(&self) -> Option<f64> {
        self.compare_at
            .or_else(|| self.compare_cells.iter().copied().reduce(f64::min))
    }
}

/// A finished (or re-read) run.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// Index into [`CASES`].
    pub case: usize,
    /// Cell size \[m\].
    pub cell: f64,
    /// Particles per cell.
    pub ppc: u32,
    /// The run's summary.
    pub summary: RunSummary,
    /// Its impact measurements.
    pub impact: ImpactSummary,
    /// Impact measurements.
    pub records: Vec<ImpactRecord>,
    /// Symmetry-plane layer at the end.
    pub plane: Vec<PlanePoint>,
    /// Read from an earlier run rather than run now.
    pub reused: bool,
    /// Step scheme: index into [`SCHEMES`] (0: the scenes' own).
    pub scheme: usize,
    /// Variant of the comparison: index into [`VARIANTS`] (None: the scenes' own run).
    pub variant: Option<usize>,
}

/// A step scheme of the comparison: label, `--set` overrides on top of the scene, and the
/// expected wall time relative to the scene's own scheme (for the budget estimate).
#[derive(Clone, Copy, Debug)]
pub struct SchemeVariant {
    /// Label in the tables and folder names.
    pub label: &'static str,
    /// Overrides.
    pub sets: &'static [&'static str],
    /// Expected wall time relative to the scene's own scheme.
    pub cost: f64,
}

/// The scenes' own scheme (MUSL, FLIP) and the two it is compared with.
pub const SCHEMES: [SchemeVariant; 3] = [
    SchemeVariant {
        label: "musl",
        sets: &[],
        cost: 1.0,
    },
    SchemeVariant {
        label: "usl",
        sets: &["solver.scheme=usl"],
        cost: 0.9,
    },
    SchemeVariant {
        label: "musl+xpic0.1",
        sets: &[
            "solver.scheme=musl",
            "solver.xpic=true",
            "solver.pic_fraction=0.1",
        ],
        cost: 1.3,
    },
];

impl Outcome {
    fn t_impact(&self) -> f64 {
        self.impact.impact.t_impact_s
    }
    fn waves(&self) -> Vec<WaveSpeeds> {
        let mut v = Vec::new();
        for label in ["basalt", "glass"] {
            if let Some(w) = self.impact.impact.waves.get(label) {
                v.push(WaveSpeeds {
                    label,
                    p: w.p_wave_speed_m_per_s,
                    s: w.s_wave_speed_m_per_s,
                });
            }
        }
        v
    }
    pub(crate) fn last(&self) -> ImpactRecord {
        self.records.last().copied().unwrap_or_default()
    }
}

/// A run skipped for the budget.
#[derive(Clone, Debug)]
pub struct Skipped {
    /// Index into [`CASES`].
    pub case: usize,
    /// Cell size \[m\].
    pub cell: f64,
    /// Estimated wall time \[s\].
    pub estimate_s: f64,
    /// Step scheme: index into [`SCHEMES`].
    pub scheme: usize,
    /// Variant of the comparison (None: the scenes' own run).
    pub variant: Option<usize>,
}

/// One run of the report: a speed at a cell size, with a step scheme or a comparison variant.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Job {
    cell: f64,
    case: usize,
    scheme: usize,
    variant: Option<usize>,
}

impl Job {
    /// The run's folder.
    fn dir(&self, o: &ImpactReport) -> PathBuf {
        match self.variant {
            Some(v) => impact_compare::run_dir(&o.runs, v, self.case, self.cell, o.ppc),
            None => run_dir(&o.runs, &CASES[self.case], self.cell, o.ppc, self.scheme),
        }
    }

    /// The scene file.
    fn scene(&self, o: &ImpactReport) -> PathBuf {
        match self.variant {
            Some(v) => o.scenes.join(VARIANTS[v].scene_file(self.case)),
            None => o.scenes.join(CASES[self.case].file),
        }
    }

    /// The `--set` overrides on top of the scene.
    fn sets(&self, o: &ImpactReport) -> Vec<String> {
        let mut sets = vec![
            format!("grid.cell_size={}", self.cell),
            format!("grid.ppc={}", o.ppc),
            "output.vtu=false".to_string(),
        ];
        sets.extend(SCHEMES[self.scheme].sets.iter().map(|x| x.to_string()));
        if let Some(v) = self.variant {
            sets.extend(VARIANTS[v].sets.iter().map(|x| x.to_string()));
        }
        sets
    }

    /// Progress label, e.g. "2.2 km/s at h = 5 mm (usl)".
    fn label(&self) -> String {
        let tag = match self.variant {
            Some(v) => format!(" ({})", VARIANTS[v].label),
            None if self.scheme != 0 => format!(" ({})", SCHEMES[self.scheme].label),
            None => String::new(),
        };
        format!(
            "{} at h = {} mm{tag}",
            CASES[self.case].label,
            self.cell * 1e3
        )
    }
}

fn run_dir(runs: &Path, case: &Case, cell: f64, ppc: u32, scheme: usize) -> PathBuf {
    let tag = if scheme == 0 {
        String::new()
    } else {
        format!("-{}", SCHEMES[scheme].label)
    };
    runs.join(format!("{}-h{}mm-ppc{}{tag}", case.key, cell * 1e3, ppc))
}

fn read_outcome(dir: &Path, job: &Job, ppc: u32, reused: bool) -> Result<Outcome, String> {
    let sp = dir.join("summary.json");
    let text =
        std::fs::read_to_string(&sp).map_err(|e| format!("cannot read {}: {e}", sp.display()))?;
    let json: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", sp.display()))?;
    if json.get("crater_depth_m").is_none() {
        return Err(format!(
            "{}: no crater_depth_m (not an impact run)",
            sp.display()
        ));
    }
    let summary: RunSummary =
        serde_json::from_value(json.clone()).map_err(|e| format!("{}: {e}", sp.display()))?;
    let impact: ImpactSummary =
        serde_json::from_value(json).map_err(|e| format!("{}: {e}", sp.display()))?;
    let records = read_history_csv(&dir.join("impact.csv"))?;
    let plane = read_plane_csv(&dir.join("impact_plane.csv"))?;
    Ok(Outcome {
        case: job.case,
        cell: job.cell,
        ppc,
        summary,
        impact,
        records,
        plane,
        reused,
        scheme: job.scheme,
        variant: job.variant,
    })
}

fn run_case(o: &ImpactReport, job: &Job) -> Result<Outcome, String> {
    let dir = job.dir(o);
    let file = job.scene(o);
    let scene = brittle_core::input::scene::load_file(&file, &job.sets(o))?;
    if scene.impact.is_none() {
        return Err(format!("{}: no [impact] table", file.display()));
    }
    let mut sim = Simulation::new(scene)?;
    let opts = RunOptions {
        out_dir: dir.clone(),
        progress: false,
        json: None,
        threads: rayon::current_num_threads(),
    };
    let r = run(&mut sim, &opts)?;
    let impact = r
        .impact
        .ok_or_else(|| format!("{}: no impact measurements", dir.display()))?;
    Ok(Outcome {
        case: job.case,
        cell: job.cell,
        ppc: o.ppc,
        summary: r.run.summary,
        impact,
        records: r.records,
        plane: r.plane,
        reused: false,
        scheme: job.scheme,
        variant: job.variant,
    })
}

/// An error naming `option` unless every cell size is > 0 and finite.
fn check_cells(option: &str, cells: &[f64]) -> Result<(), String> {
    match cells.iter().find(|h| !(**h > 0.0 && h.is_finite())) {
        Some(h) => Err(format!("{option}: a cell size must be > 0, got {h}")),
        None => Ok(()),
    }
}

/// `cells` without repeats, coarse to fine.
fn coarse_to_fine(cells: &[f64]) -> Vec<f64> {
    let mut cells = cells.to_vec();
    cells.sort_by(|a, b| b.total_cmp(a));
    cells.dedup();
    cells
}

/// The runs in order: the scenes' own scheme at every resolution, coarse to fine (the
/// 2.2 km/s impact first: it is the one the paper's Fig. 3 shows), then the other schemes at
/// `scheme_cells`, then the `selected` variants of the comparison (every one at the finest of
/// `compare_cells`, those marked for the mesh sensitivity at each; the paper model's runs are
/// the scenes' own, run once).
fn plan(o: &ImpactReport, selected: &[usize]) -> Vec<Job> {
    let job = |cell, case, scheme, variant| Job {
        cell,
        case,
        scheme,
        variant,
    };
    let mut plan = Vec::new();
    for cell in coarse_to_fine(&o.cells) {
        for case in [1, 0] {
            plan.push(job(cell, case, 0, None));
        }
    }
    for cell in coarse_to_fine(&o.scheme_cells) {
        for case in [1, 0] {
            for scheme in 1..SCHEMES.len() {
                plan.push(job(cell, case, scheme, None));
            }
        }
    }
    let compare = coarse_to_fine(&o.compare_cells);
    let at = o.comparison_cell();
    for &cell in &compare {
        for case in [1, 0] {
            for &v in selected {
                if !(Some(cell) == at || VARIANTS[v].mesh) {
                    continue;
                }
                let j = if VARIANTS[v].is_paper() {
                    job(cell, case, 0, None)
                } else {
                    job(cell, case, 0, Some(v))
                };
                if !plan.contains(&j) {
                    plan.push(j);
                }
            }
        }
    }
    plan
}

/// Estimated wall time \[s\] of a run: the same variant's previous run of the speed, else
/// the same speed's own-scheme run at this cell size, else its previous own-scheme run,
/// scaled as (h_prev/h)^4 (particles ∝ h^-3, steps ∝ h^-1) and, for the last two, by the
/// relative cost of the scheme and the variant; None before the first run of the speed.
fn estimate_wall(done: &[Outcome], job: &Job) -> Option<f64> {
    let own = |r: &&Outcome| r.case == job.case && r.scheme == 0 && r.variant.is_none();
    let scale = |p: &Outcome| p.summary.wall_s * (p.cell / job.cell).powi(4);
    let variant = job.variant.and_then(|_| {
        done.iter()
            .rev()
            .find(|r| r.case == job.case && r.variant == job.variant)
    });
    if let Some(p) = variant {
        return Some(scale(p));
    }
    let cost = SCHEMES[job.scheme].cost * job.variant.map_or(1.0, |v| VARIANTS[v].cost);
    let same = done.iter().filter(own).find(|r| r.cell == job.cell);
    let prev = done.iter().rev().find(own);
    same.or(prev).map(|p| scale(p) * cost)
}

/// Wall time \[s\] of the runs read back: counted as time spent, so that a --reuse report
/// takes the same decisions as the run that produced the outputs.
fn reused_wall(done: &[Outcome]) -> f64 {
    done.iter()
        .filter(|r| r.reused)
        .map(|r| r.summary.wall_s)
        .sum()
}

/// Runs (or reads) the impacts and writes `impact.md` and its figures; returns the path.
pub fn impact_report(o: &ImpactReport) -> Result<PathBuf, String> {
    if o.cells.is_empty() {
        return Err("--cells: give at least one cell size".into());
    }
    check_cells("--cells", &o.cells)?;
    check_cells("--scheme-cells", &o.scheme_cells)?;
    check_cells("--compare-cells", &o.compare_cells)?;
    if let Some(h) = o.compare_at {
        if !o.compare_cells.contains(&h) {
            return Err(format!(
                "--compare-at {} must be one of --compare-cells{}",
                plain(h),
                list(&o.compare_cells)
            ));
        }
    }
    let selected = impact_compare::select(&o.variants)?;
    if !o.compare_cells.is_empty() {
        let vars: Vec<Variant> = selected.iter().map(|&v| VARIANTS[v]).collect();
        impact_compare::check(&o.scenes, &vars)?;
    }
    std::fs::create_dir_all(&o.out)
        .map_err(|e| format!("cannot create --out {}: {e}", o.out.display()))?;
    let start = Instant::now();
    let mut done: Vec<Outcome> = Vec::new();
    let mut skipped: Vec<Skipped> = Vec::new();
    for job in plan(o, &selected) {
        let label = job.label();
        let dir = job.dir(o);
        if o.reuse && dir.join("summary.json").exists() {
            match read_outcome(&dir, &job, o.ppc, true) {
                Ok(r) => {
                    eprintln!("{label}: read {}", dir.display());
                    done.push(r);
                    continue;
                }
                Err(e) => eprintln!("{e}; running it again"),
            }
        }
        let estimate = estimate_wall(&done, &job);
        let elapsed = start.elapsed().as_secs_f64() + reused_wall(&done);
        if let Some(e) = estimate {
            if elapsed + e > o.budget_s {
                eprintln!(
                    "{label}: skipped, estimated {e:.0} s with {:.0} s of the {:.0} s budget left",
                    o.budget_s - elapsed,
                    o.budget_s
                );
                skipped.push(Skipped {
                    case: job.case,
                    cell: job.cell,
                    estimate_s: e,
                    scheme: job.scheme,
                    variant: job.variant,
                });
                continue;
            }
        }
        eprintln!(
            "{label}, {} per cell: running{} ...",
            o.ppc,
            estimate
                .map(|e| format!(" (estimated {e:.0} s)"))
                .unwrap_or_default()
        );
        let r = run_case(o, &job)?;
        eprintln!(
            "  {} particles, {} steps, wall {:.1} s, energy error {:.4}",
            r.summary.particles, r.summary.steps, r.summary.wall_s, r.summary.energy_error
        );
        done.push(r);
    }
    let total = start.elapsed().as_secs_f64() + reused_wall(&done);
    let (compared, done): (Vec<Outcome>, Vec<Outcome>) =
        done.into_iter().partition(|r| r.variant.is_some());
    let (main, variants): (Vec<Outcome>, Vec<Outcome>) =
        done.into_iter().partition(|r| r.scheme == 0);
    let runs = Runs {
        main: &main,
        schemes: &variants,
        compared: &compared,
    };
    write_report(o, &runs, &selected, &skipped, total)
}

/// The finished runs of a report: the scenes' own, the other schemes', the variants'.
struct Runs<'a> {
    main: &'a [Outcome],
    schemes: &'a [Outcome],
    compared: &'a [Outcome],
}

fn finest(done: &[Outcome], case: usize) -> Option<&Outcome> {
    done.iter()
        .filter(|r| r.case == case)
        .min_by(|a, b| a.cell.total_cmp(&b.cell))
}

fn mm(x: f64) -> String {
    if x.is_finite() {
        format!("{:.1}", x * 1e3)
    } else {
        "–".into()
    }
}

/// Time after impact until which `front` stays ahead of c (t − t_impact), the last such
/// time \[s\] (None when it never is).
fn ahead_until(r: &Outcome, front: impl Fn(&ImpactRecord) -> f64, c: f64) -> Option<f64> {
    let t0 = r.t_impact();
    r.records
        .iter()
        .filter(|x| x.time > t0 && front(x) > c * (x.time - t0))
        .map(|x| x.time - t0)
        .fold(None, |a: Option<f64>, t| Some(a.map_or(t, |a| a.max(t))))
}

const DEFINITIONS: &str = "\
- **Impact axis and point.** The projectile moves along −z; the impact axis is the line through
  the sphere's centre along its velocity, the impact point P = (0, 0, 50 mm) is where it pierces
  the target's top face z = 50 mm: the first contact point of the undiscretised sphere, reached
  at t_impact = gap / speed = 0.5 µs in both scenes. Depth below the top face d(X) = 50 mm − z,
  radius from the axis r(X) = (x² + y²)^½; h is the cell size, h_p = h/2 the particle spacing
  for 8 particles per cell.
- **Crater** (the open hole, like the paper's post-mortem crater; *current* positions x of the
  active target particles, failed or not: failed material still in place is material, only
  material pushed away opens a hole). The target around the axis is cut into columns, the axis
  column r ≤ max(h, 2 h_p) and annuli h_p wide outside it (full circles: the reference counts
  below account for the half model's symmetry plane), and each column into depth bins h_p high
  from the original top face (negative depth above it). A bin is *filled* when it holds at least
  half the particles that the column's top layer 0 ≤ d < h_p held initially. A column's surface depth
  z_s is found scanning from above: the first filled bin that starts a run of at least two
  filled bins (so that a sparse ejecta cloud or a lone fragment is not the surface), z_s = its
  shallowest particle's depth − h_p/2 (0 for the undisturbed face); a column with no such run
  has nothing left, z_s = its initial bottom.
  - **Crater depth** (`crater_depth_m`) = max(z_s of the axis column, 0).
  - **Crater diameter** (`crater_diameter_m`, the opening at the original top face) = 2 × the
    outer edge of the last column, going outward from the axis, before the surface is back at
    the face (z_s ≤ h_p/2); 0 when the axis column is not below the face.
  - **Rim diameter** (`crater_rim_diameter_m`) = 2 × the mid radius of the column with the
    highest surface (most negative z_s) outside the opening, out to 3 opening radii, when it
    rises more than h_p/2 above the face (else the opening diameter); 0 without a hole.
- **Failed zone** (*initial* positions X, a Lagrangian measure like the damage fronts): the
  target particles that have failed (library state `failed` = 1, or eroded by the host after a
  failed update) and are connected to the impact site — a flood fill over the initial particle
  lattice (6 neighbours) from the failed particles within one cell h of P
  (`failed_zone_particles`). The *interface* is the plane midway between the glass and the
  basalt particles (here y = 0); the *band* is the failed zone's particles within 2h of it.
  - **Failed-zone depth** in basalt or glass (`failed_zone_depth_basalt_m`,
    `failed_zone_depth_glass_m`) = max over the failed zone's particles of that material outside
    the band of d(X) + h_p/2; **failed-zone radius** (`failed_zone_radius_basalt_m`,
    `failed_zone_radius_glass_m`) = max over the same particles of |X − P| + h_p/2. Outside the
    band so that the failed sheet along the interface does not count (which also leaves out the
    slab |y| ≤ 2h under the impact point: a hemispherical zone of radius R gives about
    (R² − 4h²)^½).
  - **Interface failed length** (`interface_failed_length_m`) = max over the band of
    |X − P| + h_p/2: how far the failed sheet runs along the interface.
- **Damage front** in basalt or glass (`damage_front_basalt_m`, `damage_front_glass_m`) =
  max |X − P| over the target particles of that material with damage D ≥ 0.1 (the critical
  damage D_c of Table 1), on initial positions: ejecta do not stretch it, and since damage is
  irreversible (paper eq. 10) it never decreases. The projectile (also Pyrex) is not counted.
- **Wave positions**: c (t − t_impact) with each material's undamaged longitudinal speed
  c_L = ((K0 + 4/3 G0)/ρ0)^½, K0 = ρ0 C0² (`Material::reference_wave_speed`) and shear speed
  c_s = (G0/ρ0)^½.
";

fn write_report(
    o: &ImpactReport,
    runs: &Runs,
    selected: &[usize],
    skipped: &[Skipped],
    total_s: f64,
) -> Result<PathBuf, String> {
    let (done, variants) = (runs.main, runs.schemes);
    // figures from the finest run of each speed
    let fin: Vec<&Outcome> = (0..CASES.len()).filter_map(|c| finest(done, c)).collect();
    if fin.is_empty() {
        return Err("no run finished: nothing to report".into());
    }
    let d_fail = preset_failure_damage();
    write_figures(o, done, &fin, &d_fail)?;
    let mut md = String::new();
    let w = &mut md;
    write_intro(w, o);
    write_damage_section(w, &d_fail);
    write_fronts_section(w, &fin);
    write_crater_section(w, &fin);
    write_failed_zone_section(w, &fin);
    write_convergence_table(w, done);
    write_run_costs(w, o, done, total_s);
    write_resolution_changes(w, done);
    write_skipped(w, skipped);
    write_paper_resolution(w, &fin);
    write_scheme_table(w, done, variants);
    let compare = coarse_to_fine(&o.compare_cells);
    impact_compare::write_section(
        w,
        selected,
        &compare,
        o.comparison_cell(),
        done,
        runs.compared,
    );
    let _ = writeln!(
        w,
        "## History files\n\n`impact.csv` of each run (in `{}`): {}; one row every 0.5 µs and \
         at the end.",
        o.runs.display(),
        HISTORY_HEADER.split(',').collect::<Vec<_>>().join(", ")
    );
    let path = o.out.join("impact.md");
    std::fs::write(&path, md).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(path)
}

/// Cell sizes as an option value, e.g. ` 0.005,0.0025` (with its leading space; empty when
/// there are none: the option alone).
fn list(cells: &[f64]) -> String {
    cells
        .iter()
        .map(|h| format!("{h}"))
        .fold(String::new(), |a, h| {
            if a.is_empty() {
                format!(" {h}")
            } else {
                format!("{a},{h}")
            }
        })
}

/// Title, how the report was made, the experiments and the definitions.
fn write_intro(w: &mut String, o: &ImpactReport) {
    let cells: Vec<String> = o.cells.iter().map(|h| format!("{h}")).collect();
    let _ = writeln!(
        w,
        "# The paper's impact experiments: crater, damage and damage fronts\n"
    );
    let _ = writeln!(
        w,
        "Generated by `brittle report impact --out {} --cells {} --scheme-cells{} \
         --compare-cells{}{}{} --ppc {} --budget {}{}` (the scenes in `{}`, the runs' outputs \
         in `{}`). Do not edit by hand.\n",
        o.out.display(),
        cells.join(","),
        list(&o.scheme_cells),
        list(&o.compare_cells),
        o.compare_at
            .map_or(String::new(), |h| format!(" --compare-at {}", plain(h))),
        if o.variants.is_empty() {
            String::new()
        } else {
            format!(" --variants {}", o.variants.join(","))
        },
        o.ppc,
        o.budget_s,
        if o.reuse { " --reuse" } else { "" },
        o.scenes.display(),
        o.runs.display()
    );
    let _ = writeln!(
        w,
        "Tonge & Ramesh, sections 3–4: a Pyrex sphere 6.5 mm in diameter hits a 100 mm cube made of \
         a Pyrex half-cube bonded to a basalt half-cube, centred on the glass–basalt interface, the \
         cube floating in space, at 1.0 and 2.2 km/s; Table 1 materials (presets `pyrex` and \
         `basalt`, interaction damage, Mie–Grüneisen EOS, heating, failure), the projectile made of \
         the same Pyrex. Half model: the plane x = 0 contains the impact axis and is normal to the \
         interface y = 0 (glass y < 0, basalt y > 0); it is a symmetric (roller) face, every other \
         face is free. Frictionless particle-pair (penalty) contact between projectile and target, \
         MUSL scheme (the scenes' `solver.scheme`). The runs end 52 and 77 µs \
         after impact, the paper's end times. The paper used 1 mm cells with 8 particles per cell.\n"
    );
    let _ = writeln!(
        w,
        "Scenes: `scenes/impact-1.0kms.toml`, `scenes/impact-2.2kms.toml`; a run is \
         `brittle run scenes/impact-2.2kms.toml --set grid.cell_size=0.0025 --set grid.ppc=8`, \
         which writes `impact.csv` (the history below), `impact_plane.csv`, `impact_damage.png`, \
         `impact_fronts.png` and the summary keys `crater_depth_m`, `crater_diameter_m`, \
         `crater_rim_diameter_m`, `failed_zone_depth_basalt_m`, `failed_zone_depth_glass_m`, \
         `failed_zone_radius_basalt_m`, `failed_zone_radius_glass_m`, \
         `interface_failed_length_m`, `damage_front_basalt_m`, `damage_front_glass_m`.\n"
    );
    let _ = writeln!(w, "## Definitions\n\n{DEFINITIONS}");
}

/// The largest damage at failure D_fail of the two presets (basalt, Pyrex).
fn preset_failure_damage() -> Vec<f64> {
    ["basalt", "pyrex"]
        .iter()
        .filter_map(|n| tonge_ramesh::Params::preset(n))
        .filter_map(|p| tonge_ramesh::Material::new(p).ok())
        .map(|m| m.failure_damage())
        .collect()
}

/// Upper end of the damage colour scale: the largest of `d_fail` (0.3 when none is > 0).
fn damage_colour_scale(d_fail: &[f64]) -> f64 {
    let scale = d_fail.iter().copied().fold(0.0, f64::max);
    if scale > 0.0 {
        scale
    } else {
        0.3
    }
}

/// Farthest point of the cube from the impact point \[m\].
fn cube_reach() -> f64 {
    ((50e-3f64).powi(2) * 2.0 + (100e-3f64).powi(2)).sqrt()
}

/// The three figures: damage on the symmetry plane and damage fronts of the finest runs
/// `fin`, and the convergence of every run in `done`.
fn write_figures(
    o: &ImpactReport,
    done: &[Outcome],
    fin: &[&Outcome],
    d_fail: &[f64],
) -> Result<(), String> {
    let scale = damage_colour_scale(d_fail);
    let panels: Vec<PlanePanel> = fin
        .iter()
        .map(|r| PlanePanel {
            title: format!(
                "{}, h = {} mm, t = {:.0} us after impact",
                CASES[r.case].label,
                r.cell * 1e3,
                (r.summary.end_time_s - r.t_impact()) * 1e6
            ),
            points: r.plane.clone(),
            spacing: r.impact.impact.particle_spacing_m,
            lateral_axis: "y".into(),
            // the paper's scenes: half models on the symmetric face x = 0, Pyrex at y < 0
            // bonded to basalt at y > 0
            slice: "x = 0 mm (symmetry plane)".into(),
            sides: ["glass".into(), "basalt".into()],
        })
        .collect();
    let threshold = fin[0].impact.impact.damage_threshold;
    figures::damage_planes(&o.out.join("impact-damage.png"), &panels, scale, threshold)?;
    let runs: Vec<FrontRun> = fin
        .iter()
        .map(|r| {
            FrontRun::from_records(
                &format!("{}, h = {} mm", CASES[r.case].label, r.cell * 1e3),
                &r.records,
                r.t_impact(),
                true,
                true,
            )
        })
        .collect();
    figures::fronts(
        &o.out.join("impact-fronts.png"),
        &runs,
        &fin[0].waves(),
        cube_reach(),
        threshold,
    )?;
    crate::figures::convergence(
        &o.out.join("impact-convergence.png"),
        &convergence_lines(done),
    )
}

/// The lines of the convergence figure: per speed, crater depth and diameter (with the
/// paper's simulated values) and the failed-zone depth in basalt and glass, against h.
fn convergence_lines(done: &[Outcome]) -> Vec<ConvergenceLine> {
    type Value = fn(&ImpactRecord) -> f64;
    let mut lines = Vec::new();
    for (case, c) in CASES.iter().enumerate() {
        let pts: Vec<&Outcome> = done.iter().filter(|r| r.case == case).collect();
        if pts.is_empty() {
            continue;
        }
        let quantities: [(&str, Value, Option<f64>); 4] = [
            ("crater depth", |l| l.crater.depth, Some(c.paper_sim.0)),
            (
                "crater diameter",
                |l| l.crater.diameter,
                Some(c.paper_sim.1),
            ),
            ("failed-zone depth, basalt", |l| l.zone.depth_basalt, None),
            ("failed-zone depth, glass", |l| l.zone.depth_glass, None),
        ];
        for (what, value, paper) in quantities {
            lines.push(ConvergenceLine {
                label: format!("{} {what}", c.label),
                points: pts.iter().map(|r| (r.cell, value(&r.last()))).collect(),
                paper,
            });
        }
    }
    lines
}

/// The damage figure's section.
fn write_damage_section(w: &mut String, d_fail: &[f64]) {
    let scale = damage_colour_scale(d_fail);
    let _ = writeln!(w, "## Final damage on the symmetry plane (cf. Fig. 2)\n");
    let _ = writeln!(
        w,
        "![damage on the symmetry plane](impact-damage.png)\n\n\
         The particles of the layer next to the symmetry plane x = 0 at their current positions at \
         the end, coloured by damage D from 0 (blue) to {scale:.3} (red), the larger damage at \
         failure D_fail of the two materials ({}); the projectile is grey. Finest resolution run \
         of each speed.\n",
        d_fail
            .iter()
            .zip(["basalt", "Pyrex"])
            .map(|(d, n)| format!("{n} {d:.3}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
}

/// The fronts figure's section, with when each front runs ahead of the wave lines.
fn write_fronts_section(w: &mut String, fin: &[&Outcome]) {
    let max_d = cube_reach();
    let _ = writeln!(w, "## Damage fronts against time (cf. Fig. 3)\n");
    let _ = writeln!(
        w,
        "![damage fronts](impact-fronts.png)\n\n\
         Damage front (D ≥ 0.1) in the basalt (solid) and the glass (dashed) against time after \
         impact, with the P-wave (solid) and S-wave (dashed) positions of the glass (black) and \
         the basalt (grey), clipped at the farthest point of the cube ({:.0} mm). The paper's \
         experimental front (2.2 km/s, seen through the glass) is only available as its figure \
         and is not reproduced here.\n",
        max_d * 1e3
    );
    for r in fin {
        write_front_bullet(w, r);
    }
    let _ = writeln!(
        w,
        "\nThe paper (§4) finds the glass front the largest and faster than the basalt front, and at \
         early times for 2.2 km/s a damage zone faster than the shear wave in either material.\n"
    );
    let lead = fin
        .iter()
        .map(|r| {
            let cl = r.waves().iter().map(|w| w.p).fold(0.0, f64::max);
            let t0 = r.t_impact();
            r.records
                .iter()
                .map(|x| (x.front_basalt.max(x.front_glass) - cl * (x.time - t0).max(0.0)) / r.cell)
                .fold(f64::NEG_INFINITY, f64::max)
        })
        .fold(f64::NEG_INFINITY, f64::max);
    if lead > 0.0 {
        let _ = writeln!(
            w,
            "Early on the fronts lead the faster P-wave line c_L (t − t_impact) by up to {lead:.1} \
             cells: the waves leave from the whole contact patch (radius up to the projectile's \
             3.25 mm), not from P alone. `host/tests/impact.rs` bounds the fronts by \
             c_L (t − t0) + R_p + h from the first contact t0.\n"
        );
    }
}

/// One run's bullet of the fronts section: the final fronts and until when each runs ahead
/// of the S- and P-wave lines.
fn write_front_bullet(w: &mut String, r: &Outcome) {
    let c = &CASES[r.case];
    let l = r.last();
    let waves = r.waves();
    let speed = |label: &str| waves.iter().find(|w| w.label == label).cloned();
    let _ = write!(
        w,
        "- {} (h = {} mm): at the end the front is {} mm in the basalt and {} mm in the glass",
        c.label,
        r.cell * 1e3,
        mm(l.front_basalt),
        mm(l.front_glass)
    );
    if let (Some(b), Some(g)) = (speed("basalt"), speed("glass")) {
        let sb = ahead_until(r, |x| x.front_basalt, b.s);
        let sg = ahead_until(r, |x| x.front_glass, g.s);
        let pb = ahead_until(r, |x| x.front_basalt, b.p);
        let pg = ahead_until(r, |x| x.front_glass, g.p);
        let t = |x: Option<f64>| match x {
            Some(t) => format!("until {:.1} µs", t * 1e6),
            None => "never".into(),
        };
        let _ = write!(
            w,
            "; the basalt front is ahead of the basalt S-wave {} and of its P-wave {}; \
                 the glass front is ahead of the glass S-wave {} and of its P-wave {}",
            t(sb),
            t(pb),
            t(sg),
            t(pg)
        );
    }
    let _ = writeln!(w, ".");
}

/// The crater of the finest runs against the paper's simulated and experimental values.
fn write_crater_section(w: &mut String, fin: &[&Outcome]) {
    let _ = writeln!(w, "## Crater against the paper\n");
    let _ = writeln!(
        w,
        "| impact | end (after impact) | run: h | crater depth | crater diameter | rim diameter | paper simulation (1 mm): depth | diameter | experiment: depth | diameter |\n\
         |---|---|---|---|---|---|---|---|---|---|"
    );
    for r in fin {
        let c = &CASES[r.case];
        let l = r.last();
        let _ = writeln!(
            w,
            "| {} | {:.0} µs | {} mm | {} mm | {} mm | {} mm | {} mm | {} mm | {} mm | {} mm |",
            c.label,
            (r.summary.end_time_s - r.t_impact()) * 1e6,
            r.cell * 1e3,
            mm(l.crater.depth),
            mm(l.crater.diameter),
            mm(l.crater.rim_diameter),
            mm(c.paper_sim.0),
            mm(c.paper_sim.1),
            mm(c.experiment.0),
            mm(c.experiment.1)
        );
    }
    let _ = writeln!(
        w,
        "\nThe crater here is the open hole left in the target at the end (current positions, see \
         Definitions), the quantity the experiments measure on the recovered target; the paper \
         does not say how it measured its simulated craters. The failed material around it, most \
         of which MPM keeps in place unless it is pushed away, is the failed zone below.\n"
    );
}

/// The failed zone of the finest runs.
fn write_failed_zone_section(w: &mut String, fin: &[&Outcome]) {
    let _ = writeln!(w, "## Failed zone\n");
    let _ = writeln!(
        w,
        "| impact | run: h | depth, basalt | depth, glass | radius, basalt | radius, glass | along the interface | failed-zone particles |\n\
         |---|---|---|---|---|---|---|---|"
    );
    for r in fin {
        let z = r.last().zone;
        let _ = writeln!(
            w,
            "| {} | {} mm | {} mm | {} mm | {} mm | {} mm | {} mm | {} |",
            CASES[r.case].label,
            r.cell * 1e3,
            mm(z.depth_basalt),
            mm(z.depth_glass),
            mm(z.radius_basalt),
            mm(z.radius_glass),
            mm(z.interface_length),
            z.particles
        );
    }
    let _ = writeln!(
        w,
        "\nFailed target material connected to the impact site, on initial positions (see \
         Definitions): depth below the top face and distance from the impact point in each \
         material outside the band within 2h of the interface, and the reach of the failed sheet \
         inside that band. The paper (§4) describes a damaged region near the impact site \
         extending along the glass–basalt interface.\n"
    );
}

/// The runs of `done` by speed, coarse to fine.
fn by_case_and_cell(done: &[Outcome]) -> Vec<&Outcome> {
    let mut rows: Vec<&Outcome> = done.iter().collect();
    rows.sort_by(|a, b| a.case.cmp(&b.case).then(b.cell.total_cmp(&a.cell)));
    rows
}

/// The convergence section: the figure and the table of every run.
fn write_convergence_table(w: &mut String, done: &[Outcome]) {
    let _ = writeln!(w, "## Convergence\n");
    let _ = writeln!(
        w,
        "![crater against cell size](impact-convergence.png)\n\n\
         Crater depth and diameter and the failed-zone depth in basalt and glass against cell \
         size; dotted: the paper's simulated crater depth and diameter (1 mm cells), in the \
         colour of the line they belong to.\n"
    );
    let _ = writeln!(
        w,
        "| impact | h [mm] | per cell | particles | steps | wall [s] | CPU [s] | crater depth [mm] | crater diameter [mm] | rim diameter [mm] | failed zone basalt [mm] | failed zone glass [mm] | front basalt [mm] | front glass [mm] | energy error | contact loss / E0 | projectile mass / sphere |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in by_case_and_cell(done) {
        let [crater, opening, rim, zone_basalt, zone_glass, _, _, _, front_basalt, front_glass] =
            r.last().lengths().map(mm);
        let e0 = r.summary.energy_j.initial_total;
        let contact = r.summary.energy_j.contact_dissipated;
        let _ = writeln!(
            w,
            "| {} | {} | {} | {} | {} | {:.1} | {:.1} | {} | {} | {} | {} | {} | {} | {} | {:.3} | {:.3} | {:.3} |",
            CASES[r.case].label,
            r.cell * 1e3,
            r.ppc,
            r.summary.particles,
            r.summary.steps,
            r.summary.wall_s,
            r.summary.cpu_s,
            crater,
            opening,
            rim,
            zone_basalt,
            zone_glass,
            front_basalt,
            front_glass,
            r.summary.energy_error,
            contact / e0,
            r.impact.impact.projectile_mass_kg
                / r.impact.impact.projectile_exact_mass_kg.unwrap_or(f64::NAN)
        );
    }
}

/// The runs' cost: total time against the budget, reused runs, thread use, and any negative
/// viscous work.
fn write_run_costs(w: &mut String, o: &ImpactReport, done: &[Outcome], total_s: f64) {
    let threads = done.first().map(|r| r.summary.threads).unwrap_or(0);
    let rows = by_case_and_cell(done);
    let _ = writeln!(
        w,
        "\nWall and CPU time of the time loop on {threads} threads (all runs of this report: {:.0} s \
         wall in total, budget {:.0} s). The energy error is the relative change of the total \
         energy with every sink booked (kinetic + stored + contact potential + contact \
         numerical loss + dissipated + viscous + viscous lag + degradation switch − heat + \
         friction + contact guard + velocity filter + outflow); the contact loss is the part the contact itself \
         books (friction, the deep-penetration guard, and its numerical loss: the work its \
         normal forces took from the particles minus their potential). The projectile's \
         particle mass differs from the sphere's because its 6.5 mm \
         diameter spans only a few particle spacings.\n",
        total_s,
        o.budget_s
    );
    let n_reused = rows.iter().filter(|r| r.reused).count();
    if n_reused > 0 {
        let _ = writeln!(
            w,
            "{n_reused} of the {} runs were read from the outputs of an earlier `brittle report \
             impact` in the same folder (`--reuse`); their times are those of that run.\n",
            rows.len()
        );
    }
    let (cpu, wall): (f64, f64) = rows.iter().fold((0.0, 0.0), |(c, t), r| {
        (c + r.summary.cpu_s, t + r.summary.wall_s)
    });
    if wall > 0.0 && threads > 0 {
        let use_ = cpu / (wall * threads as f64);
        let _ = writeln!(
            w,
            "The runs of this report used {:.0} % of their {threads} threads on average (CPU time / \
             (wall time × threads)){}\n",
            100.0 * use_,
            if use_ < 0.8 {
                ": the machine was shared with other work, so the wall times (and the budget cut \
                 below) are longer than on an idle machine; the CPU times are the better measure \
                 of cost."
            } else {
                "."
            }
        );
    }
    let negative_viscous: Vec<String> = rows
        .iter()
        .filter(|r| r.summary.energy_j.viscous < 0.0)
        .map(|r| format!("{} at h = {} mm", CASES[r.case].label, r.cell * 1e3))
        .collect();
    if !negative_viscous.is_empty() {
        let _ = writeln!(
            w,
            "The host books a negative artificial-viscosity work in {} (viscosity work should only \
             dissipate: the viscous pressure of a step is computed from the previous step's rate \
             of deformation).\n",
            negative_viscous.join(", ")
        );
    }
}

/// How much the measurements change between the two finest cell sizes of each speed.
fn write_resolution_changes(w: &mut String, done: &[Outcome]) {
    for case in 0..CASES.len() {
        let mut pts: Vec<&Outcome> = done.iter().filter(|r| r.case == case).collect();
        pts.sort_by(|a, b| b.cell.total_cmp(&a.cell));
        if pts.len() >= 2 {
            let (a, b) = (pts[pts.len() - 2], pts[pts.len() - 1]);
            let rel = |x: f64, y: f64| {
                if x != 0.0 {
                    100.0 * (y - x) / x
                } else {
                    f64::NAN
                }
            };
            let _ = writeln!(
                w,
                "- {}: from h = {} to {} mm the crater depth changes by {:+.0} %, its diameter by \
                 {:+.0} %, the failed-zone depth by {:+.0} % in the basalt and {:+.0} % in the \
                 glass, the basalt front by {:+.0} % and the glass front by {:+.0} %.",
                CASES[case].label,
                a.cell * 1e3,
                b.cell * 1e3,
                rel(a.last().crater.depth, b.last().crater.depth),
                rel(a.last().crater.diameter, b.last().crater.diameter),
                rel(a.last().zone.depth_basalt, b.last().zone.depth_basalt),
                rel(a.last().zone.depth_glass, b.last().zone.depth_glass),
                rel(a.last().front_basalt, b.last().front_basalt),
                rel(a.last().front_glass, b.last().front_glass)
            );
        }
    }
    let _ = writeln!(w);
}

/// The runs skipped for the budget.
fn write_skipped(w: &mut String, skipped: &[Skipped]) {
    if !skipped.is_empty() {
        let _ = writeln!(w, "### Resolutions that did not fit\n");
        for s in skipped {
            let _ = writeln!(
                w,
                "- {} at h = {} mm ({}): skipped, estimated {:.0} s ({:.1} min) wall from the same \
                 speed's runs scaled by (h_prev/h)^4 and the relative cost of the scheme or variant.",
                CASES[s.case].label,
                s.cell * 1e3,
                s.variant
                    .map_or(SCHEMES[s.scheme].label, |v| VARIANTS[v].label),
                s.estimate_s,
                s.estimate_s / 60.0
            );
        }
        let _ = writeln!(w);
    }
}

/// What the paper's 1 mm resolution would cost, when it was not run.
fn write_paper_resolution(w: &mut String, fin: &[&Outcome]) {
    // the paper's 1 mm resolution
    if let Some(r) = fin.iter().copied().max_by(|a, b| a.case.cmp(&b.case)) {
        if r.cell > 1e-3 * (1.0 + 1e-9) {
            let est = r.summary.wall_s * (r.cell / 1e-3).powi(4);
            let parts = r.summary.particles as f64 * (r.cell / 1e-3).powi(3);
            let _ = writeln!(
                w,
                "The paper's resolution, 1 mm cells with 8 particles per cell, was not run: for {} it \
                 would take about {:.1} million particles and, by the same scaling from h = {} mm, \
                 about {:.1} h of wall time here.\n",
                CASES[r.case].label,
                parts * 1e-6,
                r.cell * 1e3,
                est / 3600.0
            );
        }
    }
}

/// The scheme comparison: every run of `variants` beside the own-scheme run of the same speed
/// and cell size.
fn write_scheme_table(w: &mut String, done: &[Outcome], variants: &[Outcome]) {
    let _ = writeln!(
        w,
        "## Step schemes
"
    );
    let _ = writeln!(
        w,
        "The scenes run MUSL (the velocity gradient from the re-mapped particle momenta) with a \
         pure FLIP velocity update. Beside it, at the cell sizes of `--scheme-cells`: \
         update-stress-last (`solver.scheme = \"usl\"`, the velocity gradient from the updated \
         grid velocities) and MUSL with an XPIC(2) blend of 10 % (`solver.xpic = true`, \
         `solver.pic_fraction = 0.1`, Hammerquist & Nairn 2017). The energy error is the \
         relative change of the total energy with every sink booked; what it shows is the \
         scheme's own loss or gain. The velocity filter is the kinetic energy that the blend's \
         PIC part took from the particles (booked, so not part of the energy error), against \
         the initial total.\n"
    );
    if variants.is_empty() {
        let _ = writeln!(
            w,
            "No other scheme was run (`--scheme-cells` empty or over the budget).\n"
        );
        return;
    }
    let _ = writeln!(
        w,
        "| impact | h [mm] | scheme | energy error | velocity filter / E0 | crater depth [mm] | crater diameter [mm] | failed zone depth basalt / glass [mm] | front basalt / glass [mm] | steps | wall [s] |\n\
         |---|---|---|---|---|---|---|---|---|---|---|"
    );
    let mut rows: Vec<&Outcome> = variants
        .iter()
        .chain(done.iter().filter(|r| {
            variants
                .iter()
                .any(|v| v.case == r.case && v.cell == r.cell)
        }))
        .collect();
    rows.sort_by(|a, b| {
        a.case
            .cmp(&b.case)
            .then(b.cell.total_cmp(&a.cell))
            .then(a.scheme.cmp(&b.scheme))
    });
    for r in rows {
        let [crater, opening, _, zone_basalt, zone_glass, _, _, _, front_basalt, front_glass] =
            r.last().lengths().map(mm);
        let _ = writeln!(
            w,
            "| {} | {} | {} | {:+.4} | {:.4} | {} | {} | {} / {} | {} / {} | {} | {:.0} |",
            CASES[r.case].label,
            r.cell * 1e3,
            SCHEMES[r.scheme].label,
            r.summary.energy_error,
            r.summary.energy_j.velocity_filter / r.summary.energy_j.initial_total,
            crater,
            opening,
            zone_basalt,
            zone_glass,
            front_basalt,
            front_glass,
            r.summary.steps,
            r.summary.wall_s
        );
    }
    let _ = writeln!(w);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cases_hold_the_papers_values() {
        // seed paper §4
        assert_eq!(CASES[0].paper_sim, (8e-3, 21e-3));
        assert_eq!(CASES[0].experiment, (3.9e-3, 20e-3));
        assert_eq!(CASES[1].paper_sim, (21e-3, 29e-3));
        assert_eq!(CASES[1].experiment, (9.0e-3, 33e-3));
        assert_eq!(
            (CASES[0].end_after_impact, CASES[1].end_after_impact),
            (52e-6, 77e-6)
        );
    }

    #[test]
    fn scenes_end_at_the_papers_times_after_impact() {
        let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
        for c in &CASES {
            let s = brittle_core::input::scene::load_file(&dir.join(c.file), &[]).unwrap();
            let g = s.impact.as_ref().unwrap().geometry.clone();
            assert!(
                (s.solver.end_time - g.t_impact - c.end_after_impact).abs() < 1e-12,
                "{}: end {} impact {}",
                c.file,
                s.solver.end_time,
                g.t_impact
            );
            // the sphere of the paper: 6.5 mm in diameter
            assert!((g.projectile_radius - 3.25e-3).abs() < 1e-12);
            let v: f64 = c.label.trim_end_matches(" km/s").parse().unwrap();
            assert!((g.speed - 1e3 * v).abs() < 1e-9);
        }
    }

    #[test]
    fn errors_name_the_option() {
        let o = ImpactReport {
            out: std::env::temp_dir().join("brittle-report-test"),
            scenes: PathBuf::from("nowhere"),
            runs: std::env::temp_dir().join("brittle-report-test-runs"),
            cells: vec![-1.0],
            scheme_cells: vec![],
            ppc: 8,
            budget_s: 1.0,
            reuse: false,
            compare_cells: vec![],
            compare_at: None,
            variants: vec![],
        };
        assert!(impact_report(&o)
            .unwrap_err()
            .contains("--cells: a cell size must be > 0, got -1"));
        let o = ImpactReport {
            cells: vec![0.005],
            compare_cells: vec![0.005, 0.0],
            ..o
        };
        assert!(impact_report(&o)
            .unwrap_err()
            .contains("--compare-cells: a cell size must be > 0, got 0"));
        let o = ImpactReport {
            compare_cells: vec![0.005],
            variants: vec!["nope".into()],
            ..o
        };
        assert!(impact_report(&o)
            .unwrap_err()
            .contains("--variants: unknown variant \"nope\""));
        let o = ImpactReport {
            variants: vec![],
            compare_at: Some(0.0025),
            ..o
        };
        assert!(impact_report(&o)
            .unwrap_err()
            .contains("--compare-at 0.0025 must be one of --compare-cells 0.005"));
        let o = ImpactReport { cells: vec![], ..o };
        assert!(impact_report(&o).unwrap_err().contains("--cells"));
    }
}

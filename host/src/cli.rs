//! Command line: `brittle run`, `brittle point`, `brittle calibrate`, `brittle props`.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::{Args, Parser, Subcommand};
use serde_json::json;
use tonge_ramesh::driver::{
    calibrate, run_point, run_point_sampled, DriverOptions, Path as LoadPath, CALIBRATION_TOLERANCE,
};
use tonge_ramesh::numfmt::{plain, plain_sig};
use tonge_ramesh::Material;

use brittle_core::examples;
use brittle_core::impact::{run, run_with};
use brittle_core::input::matspec::{self, describe_switches};
use brittle_core::input::scene::{self, Scene};
use brittle_core::input::Simulation;
use brittle_core::run::{set_threads, RunOptions};
use brittle_core::solver::constitutive::retry_copy_bytes_per_particle;

#[derive(Parser, Debug)]
#[command(
    name = "brittle",
    version,
    about = "GIMP impact host and single-point driver for the Tonge–Ramesh brittle-damage model"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand, Debug)]
enum Cmd {
    /// Run a scene (the built-in default scene when none is given).
    #[command(after_help = "Examples:\n  \
        brittle run --out out/default\n  \
        brittle run scenes/impact-1.0kms.toml --set grid.cell_size=0.004 --threads 2\n  \
        brittle run --print-default > my.toml\n  \
        brittle run --list-examples\n  \
        brittle run --example plate-impact")]
    Run(RunArgs),
    /// Drive one material point along a loading path.
    #[command(
        after_help = "Stresses and strains are tension positive: compression gives \
        negative values.\n\nExamples:\n  \
        brittle point --material basalt --path uniaxial-stress --rate 1 --json p.json --csv c.csv\n  \
        brittle point --material rock.toml --path hydrostatic --rate 1e3 --max-strain 0.02"
    )]
    Point(PointArgs),
    /// Find the flaw density giving a target uniaxial compressive strength.
    #[command(after_help = "Examples:\n  \
        brittle calibrate --material basalt --target-strength 450e6 --rate 1 --json c.json\n  \
        brittle calibrate --material pyrex --target-strength 1e9 --write-params pyrex-1GPa.toml")]
    Calibrate(CalibrateArgs),
    /// Print a material's UMAT cards: *USER MATERIAL (PROPS) and *DEPVAR (STATEV) for
    /// Abaqus or CalculiX, or the same as JSON.
    #[command(after_help = "Examples:\n  \
        brittle props --material basalt --set flaw_density=1e17 --format abaqus\n  \
        brittle props --file rock.toml --format calculix")]
    Props(PropsArgs),
    /// Measure what accuracy costs in time and write accuracy.md with its plots.
    #[command(after_help = "Examples:\n  \
        brittle study --quick            # writes out/accuracy.md\n  \
        brittle study --out docs         # rewrites the committed docs/accuracy.md")]
    Study(brittle_reports::StudyArgs),
    /// Write a generated report: accuracy, effects, impact, calibration, properties or scene.
    #[command(after_help = "Examples:\n  \
        brittle report properties            # writes out/properties.md\n  \
        brittle report calibration --out docs")]
    Report(brittle_reports::ReportArgs),
    /// Measure what each physics switch costs and changes and write effects.md.
    #[command(after_help = "Examples:\n  \
        brittle effects --end 2e-6           # writes out/effects.md and out/effects.json\n  \
        brittle effects --out docs")]
    Effects(brittle_reports::effects::EffectsArgs),
}

#[derive(Args, Debug)]
struct RunArgs {
    /// Scene file (TOML); without it the built-in default scene runs.
    scene: Option<PathBuf>,
    /// Output folder [default: out/<scene name>].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads [default: all cores].
    #[arg(long)]
    threads: Option<usize>,
    /// Also write the JSON summary here.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Override a scene key (dotted path), e.g. grid.cell_size=0.004 or
    /// materials.glass.flaw_density=1e13; repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Print, per material, the switches in force, the state slots and the bytes per
    /// particle, and exit.
    #[arg(long)]
    explain: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Measurement switch: run with the library's exact shortcuts off (same results, more
    /// time), to time what they save.
    #[arg(long, hide = true)]
    no_shortcuts: bool,
    /// Print the built-in default scene and exit.
    #[arg(long)]
    print_default: bool,
    /// Run a built-in example scene (see --list-examples) instead of a scene file; it ends
    /// by comparing what it measured with the exact answer [default out: out/NAME].
    #[arg(long, value_name = "NAME")]
    example: Option<String>,
    /// List the built-in examples, one line each, and exit.
    #[arg(long)]
    list_examples: bool,
}

#[derive(Args, Debug)]
struct PointArgs {
    /// Preset name (basalt, pyrex) or a TOML parameter file.
    #[arg(long)]
    material: String,
    /// Loading path: uniaxial-stress, uniaxial-strain, hydrostatic, simple-shear, triaxial.
    #[arg(long, default_value = "uniaxial-stress")]
    path: String,
    /// Strain rate (1/s).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    rate: f64,
    /// Confining pressure of `--path triaxial` (Pa, compression positive; default 0): the
    /// lateral stresses are held at -P while the axial strain is driven at `--rate`.
    #[arg(long, allow_negative_numbers = true)]
    confinement: Option<f64>,
    /// Write the result as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Write the stress–strain curve as CSV.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Override a property, e.g. flaw_density=1e17; repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Largest driving strain [-].
    #[arg(long, allow_negative_numbers = true)]
    max_strain: Option<f64>,
    /// Strain increment per step [-] (default 2e-6, within 1 % of converged peaks from
    /// 1e-2 to 1e3 1/s).
    #[arg(long, allow_negative_numbers = true)]
    strain_increment: Option<f64>,
    /// Volume of the point (m^3): drive a point with its own flaw realisation (implies
    /// flaw_sampling = 1; each bin's count is Poisson(w_k V)).
    #[arg(long, allow_negative_numbers = true)]
    volume: Option<f64>,
    /// Seed of the point's flaw realisation (with --volume; default 0).
    #[arg(long)]
    seed: Option<u64>,
}

#[derive(Args, Debug)]
struct CalibrateArgs {
    /// Preset name (basalt, pyrex) or a TOML parameter file.
    #[arg(long)]
    material: String,
    /// Target peak uniaxial compressive strength (Pa).
    #[arg(long, allow_negative_numbers = true)]
    target_strength: f64,
    /// Strain rate (1/s).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    rate: f64,
    /// Write the result as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Override a property; repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Write the calibrated material as a TOML parameter file (every property, the
    /// calibrated flaw_density), for `brittle point --material FILE` or a scene's
    /// `[materials.NAME]` `file = "FILE"`.
    #[arg(long, value_name = "FILE")]
    write_params: Option<PathBuf>,
}

#[derive(Args, Debug)]
#[command(group = clap::ArgGroup::new("source").required(true).args(["material", "file"]))]
struct PropsArgs {
    /// Preset name (basalt, pyrex) or a TOML parameter file.
    #[arg(long)]
    material: Option<String>,
    /// A TOML parameter file (as `--material FILE.toml`).
    #[arg(long)]
    file: Option<PathBuf>,
    /// Override a property, e.g. flaw_density=1e17; repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Output format: abaqus, calculix or json.
    #[arg(long, default_value = "abaqus")]
    format: String,
    /// Material name of the *MATERIAL card [default: TONGE_RAMESH; @ABAQUS_TONGERAMESH for
    /// calculix].
    #[arg(long)]
    name: Option<String>,
}

/// Entry point; returns the process exit code.
pub fn main() -> i32 {
    let cli = Cli::parse();
    let result = match cli.cmd {
        Cmd::Run(a) => cmd_run(a),
        Cmd::Point(a) => cmd_point(a),
        Cmd::Calibrate(a) => cmd_calibrate(a),
        Cmd::Props(a) => cmd_props(a),
        Cmd::Report(a) => brittle_reports::cmd_report(a),
        Cmd::Effects(a) => brittle_reports::effects::cmd_effects(a),
        Cmd::Study(a) => brittle_reports::cmd_study(a),
    };
    match result {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {e}");
            1
        }
    }
}

fn load_scene(a: &RunArgs) -> Result<Scene, String> {
    if let Some(name) = &a.example {
        if let Some(p) = &a.scene {
            return Err(format!(
                "--example {name} runs a built-in scene: give either --example or a scene file ({}), not both",
                p.display()
            ));
        }
        return examples::find(name)?.load(&a.set);
    }
    match &a.scene {
        Some(p) => scene::load_file(p, &a.set),
        None => scene::load_default(&a.set),
    }
}

/// `items` joined by `, `, or `empty` when there are none.
fn list_or(items: &[&str], empty: &str) -> String {
    if items.is_empty() {
        empty.to_string()
    } else {
        items.join(", ")
    }
}

/// The `--explain` text for a scene. The bytes per particle are those the run allocates: the
/// host arrays the scene needs (measured on the seeded particles), the material's state and,
/// with damage, the retry copy.
pub fn explain(scene: &Scene) -> Result<String, String> {
    let mut s = String::new();
    use std::fmt::Write as _;
    let _ = writeln!(s, "scene: {}", scene.source);
    let _ = writeln!(
        s,
        "grid: {} x {} x {} cells of {} m, {} particles per cell",
        scene.solver.ncell[0],
        scene.solver.ncell[1],
        scene.solver.ncell[2],
        scene.solver.cell_size,
        scene.solver.per_axis.pow(3)
    );
    let mut materials = Vec::new();
    for m in &scene.materials {
        let mat = Material::new(m.spec.params.clone())
            .map_err(|e| format!("materials.{}.{}: {}", m.name, e.field, e.message))?;
        materials.push(mat);
    }
    let (particles, warnings) = brittle_core::input::seed::seed(scene, &materials)?;
    let host = particles.host_bytes_per_particle();
    let optional = particles.optional_arrays();
    let _ = writeln!(
        s,
        "host arrays: {host} bytes per particle (optional arrays allocated: {})",
        list_or(&optional, "none")
    );
    for (mi, (m, mat)) in scene.materials.iter().zip(&materials).enumerate() {
        let count = particles
            .material
            .iter()
            .filter(|&&x| x as usize == mi)
            .count();
        let _ = writeln!(
            s,
            "\nmaterial {}: {}",
            m.name,
            describe_switches(mat.params())
        );
        let used: Vec<_> = scene
            .bodies
            .iter()
            .filter(|b| scene.materials[b.material].name == m.name)
            .map(|b| b.name.as_str())
            .collect();
        let _ = writeln!(s, "  bodies: {}", list_or(&used, "(none)"));
        let _ = writeln!(s, "  particles: {count}");
        let lay = mat.layout();
        let _ = writeln!(s, "  state: {} slots", lay.len());
        for slot in &lay.slots {
            // One line per run of per-bin slots (wing lengths; with flaw sampling the
            // densities and caps too).
            let per_bin = ["wing_length_", "flaw_density_", "wing_cap_"]
                .into_iter()
                .find(|p| slot.name.starts_with(p));
            if let Some(prefix) = per_bin {
                if slot.name == format!("{prefix}0") {
                    let _ = writeln!(
                        s,
                        "    {prefix}0 .. {prefix}{} [{}]: {} ({} bins)",
                        lay.num_bins.saturating_sub(1),
                        slot.unit,
                        slot.description,
                        lay.num_bins
                    );
                }
                continue;
            }
            let _ = writeln!(s, "    {} [{}]: {}", slot.name, slot.unit, slot.description);
        }
        let state_bytes = 8 * lay.len();
        let retry = retry_copy_bytes_per_particle(mat);
        let _ = writeln!(
            s,
            "  bytes per particle: {} ({} state + {} retry copy + {} host arrays)",
            state_bytes + retry + host,
            state_bytes,
            retry,
            host
        );
        let unused = mat.params().unused_properties();
        if !unused.is_empty() {
            let _ = writeln!(
                s,
                "  properties unused by these switches: {}",
                unused.join(", ")
            );
        }
    }
    let _ = writeln!(s, "\nparticles: {}", particles.len());
    for w in scene.warnings.iter().chain(&warnings) {
        let _ = writeln!(s, "{w}");
    }
    Ok(s)
}

fn cmd_run(a: RunArgs) -> Result<(), String> {
    if a.print_default {
        print!("{}", scene::DEFAULT_SCENE);
        return Ok(());
    }
    if a.list_examples {
        print!("{}", examples::listing());
        return Ok(());
    }
    let scene = load_scene(&a)?;
    if a.explain {
        print!("{}", explain(&scene)?);
        return Ok(());
    }
    set_threads(a.threads)?;
    let threads = rayon::current_num_threads();
    let name = a
        .scene
        .as_deref()
        .and_then(Path::file_stem)
        .map(|s| s.to_string_lossy().into_owned())
        .or_else(|| a.example.clone())
        .unwrap_or_else(|| "default".into());
    let out_dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&name));
    let mut sim = Simulation::new(scene)?;
    if a.no_shortcuts {
        sim.set_exact_shortcuts(false);
    }
    for w in &sim.warnings {
        eprintln!("{w}");
    }
    eprintln!(
        "{}: {} particles, {} x {} x {} cells, {} threads, end time {} s",
        sim.scene.source,
        sim.particles.len(),
        sim.scene.solver.ncell[0],
        sim.scene.solver.ncell[1],
        sim.scene.solver.ncell[2],
        threads,
        plain_sig(sim.scene.solver.end_time, 4)
    );
    let opts = RunOptions {
        out_dir,
        progress: !a.quiet,
        json: a.json.clone(),
        threads,
    };
    let mut demo = match &a.example {
        Some(n) => Some(examples::Demo::new(examples::find(n)?, &sim)?),
        None => None,
    };
    let r = match demo.as_mut() {
        Some(d) => run_with(&mut sim, &opts, &mut [d])?,
        None => run(&mut sim, &opts)?,
    };
    let s = r.summary();
    // as written to summary.json: a non-finite value is null there, printed as 0
    let finite = |x: f64| if x.is_finite() { x } else { 0.0 };
    println!(
        "done: {} steps, t = {} s, wall {} s, {} particle-steps/s, energy error {}, momentum error {}",
        s.steps,
        plain_sig(sim.time, 5),
        plain_sig(finite(s.wall_s), 4),
        plain_sig(finite(s.particle_steps_per_s), 4),
        plain_sig(finite(s.energy_error), 3),
        plain_sig(finite(s.momentum_error), 3)
    );
    if sim.balance.flows.eroded > 0 {
        println!(
            "warning: {} particles were eroded after failed material updates",
            sim.balance.flows.eroded
        );
    }
    let files = &r.run.files;
    println!("outputs in {}:", files.dir.display());
    if let Some(p) = &files.pvd {
        println!("  {} (ParaView time series)", p.display());
    }
    println!("  {} (energies, momentum, dt)", files.history.display());
    let resolved = files.dir.join("scene.toml");
    if resolved.exists() {
        println!(
            "  {} (the resolved scene: `brittle run {}` reruns it)",
            resolved.display(),
            resolved.display()
        );
    }
    println!("  {} (summary)", files.summary.display());
    for f in r.impact.iter().flat_map(|i| &i.impact.files) {
        println!("  {} (impact measurements)", f.display());
    }
    if let Some(j) = &a.json {
        println!("  {}", j.display());
    }
    if let Some(d) = &demo {
        print!("{}", d.report());
    }
    Ok(())
}

fn driver_material(
    material: &str,
    sets: &[String],
) -> Result<(matspec::MaterialSpec, Material), String> {
    material_from(matspec::from_arg(material)?, material, sets)
}

/// A material spec with the `--set` overrides applied, its unused-property warnings printed
/// and its material built; `what` names the source in messages.
fn material_from(
    mut spec: matspec::MaterialSpec,
    what: &str,
    sets: &[String],
) -> Result<(matspec::MaterialSpec, Material), String> {
    matspec::apply_sets(&mut spec, sets)?;
    for w in spec.unused_warnings("--material") {
        eprintln!("{w}");
    }
    let m = Material::new(spec.params.clone())
        .map_err(|e| format!("--material {what}: {}", e.message))?;
    Ok((spec, m))
}

fn cmd_props(a: PropsArgs) -> Result<(), String> {
    let format = crate::props::CardFormat::parse(&a.format)
        .ok_or_else(|| format!("--format {}: expected abaqus, calculix or json", a.format))?;
    let (spec, _) = match (&a.material, &a.file) {
        (Some(m), _) => driver_material(m, &a.set)?,
        (None, Some(f)) => material_from(matspec::load_file(f)?, &f.display().to_string(), &a.set)?,
        (None, None) => return Err("give --material or --file".into()),
    };
    let (text, warnings) = crate::props::card(&spec.params, a.name.as_deref(), format)?;
    for w in warnings {
        eprintln!("{w}");
    }
    print!("{text}");
    Ok(())
}

fn cmd_point(a: PointArgs) -> Result<(), String> {
    let mut path = LoadPath::parse(&a.path).ok_or_else(|| {
        format!(
            "--path {}: expected uniaxial-stress, uniaxial-strain, hydrostatic, simple-shear or triaxial",
            a.path
        )
    })?;
    if !(a.rate.is_finite() && a.rate > 0.0) {
        return Err(format!("--rate must be > 0, got {}", plain(a.rate)));
    }
    if let Some(p) = a.confinement {
        if !(p.is_finite() && p >= 0.0) {
            return Err(format!(
                "--confinement must be finite and >= 0 (Pa, compression positive), got {}",
                plain(p)
            ));
        }
        match &mut path {
            LoadPath::Triaxial { confinement } => *confinement = p,
            _ => {
                return Err(format!(
                    "--confinement {} applies to --path triaxial only, got --path {}",
                    plain(p),
                    a.path
                ))
            }
        }
    }
    // --volume implies flaw_sampling = 1 (set before the user's --set, which may not turn
    // it off); --seed needs --volume; flaw_sampling = 1 needs --volume.
    let mut sets = a.set.clone();
    if let Some(v) = a.volume {
        if !(v.is_finite() && v > 0.0) {
            return Err(format!(
                "--volume must be finite and > 0 m^3, got {}",
                plain(v)
            ));
        }
        sets.insert(0, "flaw_sampling=1".to_string());
    } else if a.seed.is_some() {
        return Err("--seed needs --volume (the seed of a sampled point's flaws)".into());
    }
    let (_, m) = driver_material(&a.material, &sets)?;
    match (a.volume, m.effects().flaw_sampling) {
        (Some(_), false) => {
            return Err(
                "--volume needs flaw_sampling = 1 and damage on; --set flaw_sampling=0 or damage_model=0 turned it off"
                    .into(),
            )
        }
        (None, true) => {
            return Err("flaw_sampling = 1 needs --volume V (the point's volume in m^3)".into())
        }
        _ => {}
    }
    let mut opts = DriverOptions {
        rate: a.rate,
        ..DriverOptions::default()
    };
    if let Some(x) = a.max_strain {
        opts.max_strain = x;
    }
    if let Some(x) = a.strain_increment {
        opts.strain_increment = x;
    }
    let t = Instant::now();
    let r = match a.volume {
        Some(v) => run_point_sampled(&m, &path, &opts, v, a.seed.unwrap_or(0)),
        None => run_point(&m, &path, &opts),
    }
    .map_err(|e| format!("point driver: {e}"))?;
    let wall = t.elapsed().as_secs_f64();
    // Tension positive like the library: the driving component's stress at the peak (σ12 for
    // simple shear, σ11 otherwise).
    let shear = matches!(path, LoadPath::SimpleShear);
    let peak_signed = r.stress_at_peak[if shear { 3 } else { 0 }];
    let out = json!({
        "material": a.material,
        "path": a.path,
        "rate": a.rate,
        "max_strain": opts.max_strain,
        "strain_increment": opts.strain_increment,
        "set": a.set,
        "version": env!("CARGO_PKG_VERSION"),
        "sign_convention": SIGN_CONVENTION,
        "confinement_pa": match path {
            LoadPath::Triaxial { confinement } => Some(confinement),
            _ => None,
        },
        "peak_stress_pa": peak_signed,
        "strain_at_peak": r.strain_at_peak,
        "peaked": r.peaked,
        "damage_at_peak": r.damage_at_peak,
        "final_damage": r.final_damage,
        "failed": r.failed,
        "updates": r.updates,
        "unreliable_steps": r.unreliable_steps,
        "final_deviatoric_stress_pa": r.final_deviatoric_stress_pa(),
        "final_pressure_pa": r.final_pressure_pa(),
        "volume_m3": a.volume,
        "seed": a.volume.map(|_| a.seed.unwrap_or(0)),
        "wall_s": wall,
    });
    println!(
        "peak stress {} Pa at strain {}{}, damage at peak {}, final damage {}, failed {}, {} updates, {} s",
        plain_sig(peak_signed, 7),
        plain_sig(r.strain_at_peak, 7),
        if r.peaked {
            ""
        } else {
            " (no peak: the stress rose to the end of the path)"
        },
        plain_sig(r.damage_at_peak, 5),
        plain_sig(r.final_damage, 5),
        r.failed,
        r.updates,
        plain_sig(wall, 3)
    );
    if let Some(j) = &a.json {
        std::fs::write(j, serde_json::to_string_pretty(&out).expect("json"))
            .map_err(|e| format!("cannot write --json {}: {e}", j.display()))?;
    }
    if let Some(c) = &a.csv {
        let write = || -> std::io::Result<()> {
            let mut w = std::io::BufWriter::new(std::fs::File::create(c)?);
            writeln!(w, "# {SIGN_CONVENTION}")?;
            writeln!(
                w,
                "time_s,strain,s11_pa,s22_pa,s33_pa,s12_pa,s13_pa,s23_pa,damage,temperature_k"
            )?;
            for p in &r.curve {
                let s = p.stress;
                writeln!(
                    w,
                    "{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
                    p.time, p.strain, s[0], s[1], s[2], s[3], s[4], s[5], p.damage, p.temperature
                )?;
            }
            w.flush()
        };
        write().map_err(|e| format!("cannot write --csv {}: {e}", c.display()))?;
    }
    Ok(())
}

/// The sign convention of `brittle point`'s outputs, stated in its CSV header and JSON.
const SIGN_CONVENTION: &str = "tension positive: stress and strain are negative in compression; \
     strain is the driving Hencky strain (axial e11 for uniaxial-stress, uniaxial-strain, \
     hydrostatic and triaxial, the shear gamma for simple-shear); final_pressure_pa = -tr(sigma)/3 \
     is compression positive and final_deviatoric_stress_pa is the von Mises stress (3/2 s:s)^0.5";

fn cmd_calibrate(a: CalibrateArgs) -> Result<(), String> {
    if !(a.rate.is_finite() && a.rate > 0.0) {
        return Err(format!("--rate must be > 0, got {}", plain(a.rate)));
    }
    if !(a.target_strength.is_finite() && a.target_strength > 0.0) {
        return Err(format!(
            "--target-strength must be > 0, got {}",
            plain(a.target_strength)
        ));
    }
    let (spec, _) = driver_material(&a.material, &a.set)?;
    let opts = DriverOptions {
        rate: a.rate,
        ..DriverOptions::default()
    };
    let t = Instant::now();
    let c = calibrate(&spec.params, a.target_strength, &opts)
        .map_err(|e| format!("calibration: {e}"))?;
    let wall = t.elapsed().as_secs_f64();
    println!(
        "flaw_density = {} 1/m^3 gives strength_pa = {} Pa ({} driver runs, {} s)",
        plain_sig(c.flaw_density, 7),
        plain_sig(c.strength_pa, 7),
        c.iterations,
        plain_sig(wall, 3)
    );
    if let Some(f) = &a.write_params {
        let mut params = spec.params.clone();
        params
            .set("flaw_density", c.flaw_density)
            .map_err(|e| format!("calibration: {}", e.message))?;
        let header = format!(
            "brittle calibrate --material {} --target-strength {} --rate {}{}: flaw_density \
             gives {} Pa in uniaxial stress (brittle {})",
            a.material,
            plain(a.target_strength),
            plain(a.rate),
            a.set
                .iter()
                .map(|s| format!(" --set {s}"))
                .collect::<String>(),
            plain_sig(c.strength_pa, 7),
            env!("CARGO_PKG_VERSION")
        );
        let base = if tonge_ramesh::Params::preset(&a.material).is_some() {
            a.material.as_str()
        } else {
            "basalt"
        };
        std::fs::write(f, matspec::to_toml(&params, base, &header))
            .map_err(|e| format!("cannot write --write-params {}: {e}", f.display()))?;
        println!("wrote {}", f.display());
    }
    if let Some(j) = &a.json {
        let out = json!({
            "material": a.material,
            "path": "uniaxial-stress",
            "rate": a.rate,
            "max_strain": opts.max_strain,
            "strain_increment": opts.strain_increment,
            "set": a.set,
            "version": env!("CARGO_PKG_VERSION"),
            "target_strength_pa": a.target_strength,
            "tolerance": CALIBRATION_TOLERANCE,
            "flaw_density": c.flaw_density,
            "strength_pa": c.strength_pa,
            "iterations": c.iterations,
            "write_params": a.write_params,
            "wall_s": wall,
        });
        std::fs::write(j, serde_json::to_string_pretty(&out).expect("json"))
            .map_err(|e| format!("cannot write --json {}: {e}", j.display()))?;
    }
    Ok(())
}

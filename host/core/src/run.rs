//! A full run: time loop with VTU frames, history rows, progress bar and the JSON summary;
//! what else a run records (the impact measurements) comes in through [`RunObserver`]s.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::input::Simulation;
use crate::output::{summary, write_vtu, History, OutputFiles, RunSummary, Series};

use tonge_ramesh::numfmt::plain_sig;

/// Options of a run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Output folder.
    pub out_dir: PathBuf,
    /// Show progress: a bar on a terminal, else (a batch job's log) a plain line on stderr
    /// every few seconds and one at the end.
    pub progress: bool,
    /// Extra copy of the JSON summary.
    pub json: Option<PathBuf>,
    /// Threads in use (for the summary).
    pub threads: usize,
}

/// Result of a run.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// The summary.
    pub summary: RunSummary,
    /// The observers' summary entries (JSON objects), in observer order.
    pub observed: Vec<serde_json::Value>,
    /// Files written.
    pub files: OutputFiles,
}

impl RunResult {
    /// `summary.json` as a JSON value: the summary with the observers' entries added.
    pub fn json(&self) -> serde_json::Value {
        let mut s = serde_json::to_value(&self.summary).expect("serialisable summary");
        if let Some(obj) = s.as_object_mut() {
            for o in &self.observed {
                if let Some(entries) = o.as_object() {
                    obj.extend(entries.clone());
                }
            }
        }
        s
    }
}

/// What a run calls besides its own outputs: measurements that watch the run.
pub trait RunObserver {
    /// Before the first step, after the first frame and history row.
    fn on_start(&mut self, sim: &Simulation) {
        self.on_step(sim);
    }
    /// After every step (after its history row, before its frame).
    fn on_step(&mut self, sim: &Simulation);
    /// After every VTU frame written.
    fn on_output(&mut self, _sim: &Simulation) {}
    /// After the last step and the last outputs: the final measurement; returns the
    /// warnings a user must see (they go to stderr and into the summary).
    fn finish(&mut self, _sim: &Simulation) -> Vec<String> {
        Vec::new()
    }
    /// Writes the observer's files into `dir`; returns its summary entries (a JSON object
    /// whose keys join the top level of `summary.json`).
    fn write(&mut self, _sim: &Simulation, _dir: &Path) -> Result<serde_json::Value, String> {
        Ok(serde_json::Value::Object(Default::default()))
    }
}

/// Runs `sim` to its end time, writing outputs into `opts.out_dir`, calling `observers`.
pub fn run_observed(
    sim: &mut Simulation,
    opts: &RunOptions,
    observers: &mut [&mut dyn RunObserver],
) -> Result<RunResult, String> {
    let mut out = RunWriter::create(&opts.out_dir, sim)?;
    out.frame(sim)?;
    out.history_row(sim)?;
    for o in observers.iter_mut() {
        o.on_start(sim);
    }
    let terminal = std::io::stderr().is_terminal();
    let bar = progress_bar(opts.progress && terminal);
    let start = Instant::now();
    let cpu0 = crate::output::process_cpu_seconds();
    let mut progress = Progress::new(start, (opts.progress && !terminal).then(plain_every));
    let last_frame_step = time_loop(sim, &mut out, observers, &bar, &mut progress)?;
    bar.finish_and_clear();
    progress.last_line(sim);
    out.finish(sim, observers, last_frame_step)?;
    let wall = start.elapsed().as_secs_f64();
    let cpu = crate::output::process_cpu_seconds() - cpu0;
    report_warnings(sim, observers);
    let summary = summary(sim, wall, cpu, opts.threads, &out.files);
    let mut observed = Vec::new();
    for o in observers.iter_mut() {
        observed.push(o.write(sim, &opts.out_dir)?);
    }
    let result = RunResult {
        summary,
        observed,
        files: out.files,
    };
    write_summary(&result, opts)?;
    Ok(result)
}

/// The files a run writes as it goes: history rows, VTU frames and their PVD series.
struct RunWriter {
    files: OutputFiles,
    history: History,
    series: Series,
}

impl RunWriter {
    /// Creates the output folder `dir` and the history file.
    fn create(dir: &Path, sim: &Simulation) -> Result<RunWriter, String> {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create --out {}: {e}", dir.display()))?;
        remove_stale_frames(dir)?;
        std::fs::write(dir.join("scene.toml"), &sim.scene.resolved)
            .map_err(|e| io_error(dir, "scene.toml", e))?;
        let files = OutputFiles {
            dir: dir.to_path_buf(),
            pvd: sim.scene.vtu.then(|| dir.join("particles.pvd")),
            history: dir.join("history.csv"),
            summary: dir.join("summary.json"),
        };
        let history =
            History::create(&files.history).map_err(|e| io_error(dir, "history.csv", e))?;
        Ok(RunWriter {
            files,
            history,
            series: Series::default(),
        })
    }

    /// The message of an error writing `what` in the output folder.
    fn io(&self, what: &str, e: std::io::Error) -> String {
        io_error(&self.files.dir, what, e)
    }

    /// Writes a VTU frame and rewrites the PVD series (nothing without VTU output).
    fn frame(&mut self, sim: &mut Simulation) -> Result<(), String> {
        let Some(pvd) = &self.files.pvd else {
            return Ok(());
        };
        let t = Instant::now();
        let name = format!("particles_{:05}.vtu", self.series.frames.len());
        write_vtu(&self.files.dir.join(&name), sim, sim.scene.vtu_base64)
            .map_err(|e| self.io(&name, e))?;
        self.series.frames.push((sim.time, name));
        self.series
            .write(pvd)
            .map_err(|e| self.io("particles.pvd", e))?;
        sim.timings.output += t.elapsed().as_secs_f64();
        Ok(())
    }

    /// Writes a history row.
    fn history_row(&mut self, sim: &Simulation) -> Result<(), String> {
        let r = self.history.row(sim);
        r.map_err(|e| self.io("history.csv", e))
    }

    /// The last frame and history row where the loop did not write them; flushes the history.
    fn finish(
        &mut self,
        sim: &mut Simulation,
        observers: &mut [&mut dyn RunObserver],
        last_frame_step: u64,
    ) -> Result<(), String> {
        if last_frame_step != sim.steps {
            self.frame(sim)?;
            for o in observers.iter_mut() {
                o.on_output(sim);
            }
        }
        if !sim.steps.is_multiple_of(sim.scene.history_every) {
            self.history_row(sim)?;
        }
        let r = self.history.flush();
        r.map_err(|e| self.io("history.csv", e))
    }
}

/// Whether `name` is a file of the VTU series a run writes: `particles.pvd` or
/// `particles_<digits>.vtu`.
pub fn is_frame_file(name: &str) -> bool {
    name == "particles.pvd"
        || name
            .strip_prefix("particles_")
            .and_then(|r| r.strip_suffix(".vtu"))
            .is_some_and(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()))
}

/// Removes the VTU series an earlier run left in `dir` ([`is_frame_file`]; nothing else), so
/// that the folder holds only this run's frames.
fn remove_stale_frames(dir: &Path) -> Result<(), String> {
    let entries = std::fs::read_dir(dir).map_err(|e| format!("reading {}: {e}", dir.display()))?;
    for entry in entries.flatten() {
        let name = entry.file_name();
        if name.to_str().is_some_and(is_frame_file) && entry.path().is_file() {
            std::fs::remove_file(entry.path()).map_err(|e| {
                format!(
                    "removing the earlier run's {} in {}: {e}",
                    name.to_string_lossy(),
                    dir.display()
                )
            })?;
        }
    }
    Ok(())
}

/// The message of an error writing `what` in the output folder `dir`.
fn io_error(dir: &Path, what: &str, e: std::io::Error) -> String {
    format!("writing {what} in {}: {e}", dir.display())
}

/// The progress bar (hidden unless `show`), 1000 positions over the run.
fn progress_bar(show: bool) -> ProgressBar {
    let bar = if show {
        ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::stderr_with_hz(4))
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {percent:>3}% {msg} [{elapsed_precise}, eta {eta}]")
            .expect("valid template"),
    );
    bar
}

/// Steps `sim` to its end time with history rows, frames and observer calls; returns the
/// step of the last frame written.
fn time_loop(
    sim: &mut Simulation,
    out: &mut RunWriter,
    observers: &mut [&mut dyn RunObserver],
    bar: &ProgressBar,
    progress: &mut Progress,
) -> Result<u64, String> {
    let every = sim.scene.output_every;
    let mut next_frame = every;
    let mut last_frame_step = 0;
    while !sim.done() {
        sim.step()?;
        check_energy(sim)?;
        if sim.steps.is_multiple_of(sim.scene.history_every) {
            out.history_row(sim)?;
        }
        for o in observers.iter_mut() {
            o.on_step(sim);
        }
        if every > 0.0 && sim.time >= next_frame * (1.0 - 1e-9) {
            out.frame(sim)?;
            for o in observers.iter_mut() {
                o.on_output(sim);
            }
            last_frame_step = sim.steps;
            while next_frame <= sim.time * (1.0 + 1e-9) {
                next_frame += every;
            }
        }
        progress.update(sim, bar);
    }
    Ok(last_frame_step)
}

/// Stops an unstable run: the energy balance must stay finite.
fn check_energy(sim: &Simulation) -> Result<(), String> {
    if !sim.balance.total().is_finite() {
        return Err(format!(
            "non-finite energy at step {} (t = {} s): the run is unstable; reduce time.cfl or grid.cell_size",
            sim.steps,
            plain_sig(sim.time, 7)
        ));
    }
    Ok(())
}

/// Seconds between the plain progress lines: 5, or `BRITTLE_PROGRESS_EVERY_S` (an internal
/// knob for the tests).
fn plain_every() -> Duration {
    let every = std::env::var("BRITTLE_PROGRESS_EVERY_S")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s >= 0.0)
        .unwrap_or(5.0);
    Duration::from_secs_f64(every)
}

/// The progress state: when the bar was last drawn and the particle-step count then; the
/// interval of the plain lines (None: no plain lines) and when the last one was printed.
struct Progress {
    last_draw: Instant,
    last_ps: u64,
    last_t: Instant,
    start: Instant,
    plain: Option<Duration>,
    last_plain: Instant,
}

impl Progress {
    /// A progress state for a loop that started at `start`, printing a plain line every
    /// `plain` (when given).
    fn new(start: Instant, plain: Option<Duration>) -> Progress {
        Progress {
            last_draw: Instant::now(),
            last_ps: 0,
            last_t: start,
            start,
            plain,
            last_plain: start,
        }
    }

    /// Redraws `bar` (time, step, dt and rate) at most every 250 ms; prints a plain line
    /// when its interval has passed.
    fn update(&mut self, sim: &Simulation, bar: &ProgressBar) {
        if self
            .plain
            .is_some_and(|every| self.last_plain.elapsed() >= every)
        {
            self.last_plain = Instant::now();
            eprintln!("{}", self.line(sim));
        }
        if bar.is_hidden() || self.last_draw.elapsed() <= Duration::from_millis(250) {
            return;
        }
        let now = Instant::now();
        let rate = (sim.particle_steps - self.last_ps) as f64 / (now - self.last_t).as_secs_f64();
        (self.last_ps, self.last_t, self.last_draw) = (sim.particle_steps, now, now);
        bar.set_position((1000.0 * sim.time / sim.scene.solver.end_time) as u64);
        bar.set_message(format!(
            "t {:.3}/{:.3} us  step {}  dt {:.2} ns  {:.3} M particle-steps/s",
            sim.time * 1e6,
            sim.scene.solver.end_time * 1e6,
            sim.steps,
            sim.last_dt * 1e9,
            rate * 1e-6
        ));
    }

    /// The plain progress line: simulated time, step, dt, particle-steps per second of wall
    /// time so far and the time left at the pace so far.
    fn line(&self, sim: &Simulation) -> String {
        let wall = self.start.elapsed().as_secs_f64();
        let end = sim.scene.solver.end_time;
        let rate = if wall > 0.0 {
            sim.particle_steps as f64 / wall
        } else {
            0.0
        };
        let eta = if sim.time > 0.0 {
            format!("{:.0} s", wall * (end - sim.time).max(0.0) / sim.time)
        } else {
            "?".into()
        };
        format!(
            "progress: t {:.4}/{:.4} us  step {}  dt {:.3} ns  {:.3e} particle-steps/s  elapsed {wall:.1} s  eta {eta}",
            sim.time * 1e6,
            end * 1e6,
            sim.steps,
            sim.last_dt * 1e9,
            rate
        )
    }

    /// The last plain line, at the end of the loop (when plain lines are on).
    fn last_line(&self, sim: &Simulation) {
        if self.plain.is_some() {
            eprintln!("{}", self.line(sim));
        }
    }
}

/// The observers' final measurements and the end-of-run warnings, printed and kept in `sim`.
fn report_warnings(sim: &mut Simulation, observers: &mut [&mut dyn RunObserver]) {
    let mut observed = Vec::new();
    for o in observers.iter_mut() {
        observed.extend(o.finish(sim));
    }
    for w in end_of_run_warnings(sim, observed) {
        eprintln!("{w}");
        sim.warnings.push(w);
    }
}

/// Writes `summary.json` and the `--json` copy.
fn write_summary(result: &RunResult, opts: &RunOptions) -> Result<(), String> {
    let text = serde_json::to_string_pretty(&result.json()).expect("serialisable summary");
    std::fs::write(&result.files.summary, &text)
        .map_err(|e| io_error(&opts.out_dir, "summary.json", e))?;
    if let Some(j) = &opts.json {
        std::fs::write(j, &text)
            .map_err(|e| format!("cannot write --json {}: {e}", j.display()))?;
    }
    Ok(())
}

/// Largest |energy_error| a run ends with before it warns.
pub const ENERGY_WARNING: f64 = 0.05;

/// What a user must know about a finished run: an energy balance that does not close to
/// [`ENERGY_WARNING`], the observers' warnings (`observed`: e.g. damage that reaches the
/// target's faces, so that the measurements are cut off by the domain), and particles held
/// at the host's temperature floor.
pub fn end_of_run_warnings(sim: &Simulation, observed: Vec<String>) -> Vec<String> {
    let mut out = Vec::new();
    let e = sim.balance.energy_error();
    if !(e.abs() <= ENERGY_WARNING) {
        out.push(format!(
            "warning: energy_error = {e:.4} (|error| > {ENERGY_WARNING}): the energy balance does not close; refine grid.cell_size or lower time.cfl, or see docs/impact.md for what each scheme loses"
        ));
    }
    out.extend(observed);
    let floor = crate::solver::constitutive::TEMPERATURE_FLOOR;
    let mut at_floor = 0usize;
    for b in &sim.particles.blocks {
        if let Some(ti) = sim.materials[b.material].layout().temperature {
            at_floor += (b.start..b.end)
                .filter(|&i| {
                    sim.particles.status[i] == crate::solver::particles::Status::Active
                        && b.state[(i - b.start) * b.state_len + ti] <= floor
                })
                .count();
        }
    }
    if at_floor > 0 {
        out.push(format!(
            "warning: {at_floor} particles sit at the temperature floor of {floor} K (the isentrope of failed material that expands without bound underflows; their thermal energy is not physical)"
        ));
    }
    out
}

/// Sizes rayon's global pool to `--threads N` (all cores when not given); 0 is an error.
pub fn set_threads(threads: Option<usize>) -> Result<(), String> {
    if let Some(n) = threads {
        if n == 0 {
            return Err("--threads must be >= 1, got 0".into());
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| format!("--threads {n}: {e}"))?;
    }
    Ok(())
}

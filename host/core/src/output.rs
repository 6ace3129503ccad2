//! Outputs: VTU particle files (XML VTK UnstructuredGrid with one vertex cell per active
//! particle, ASCII or base64 binary) with a PVD time series for ParaView, the CSV history of
//! energies, momentum and time step, and the JSON summary.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use serde_json::json;

use crate::input::Simulation;
use crate::solver::balance::Balance;
use crate::solver::particles::{det3, Status};
use crate::solver::timing::Timings;

const B64: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// Standard base64 (RFC 4648) with padding.
pub fn base64(data: &[u8]) -> String {
    let mut out = String::with_capacity(data.len().div_ceil(3) * 4);
    for c in data.chunks(3) {
        let b = [c[0], *c.get(1).unwrap_or(&0), *c.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        out.push(B64[(n >> 18) as usize & 63] as char);
        out.push(B64[(n >> 12) as usize & 63] as char);
        out.push(if c.len() > 1 {
            B64[(n >> 6) as usize & 63] as char
        } else {
            '='
        });
        out.push(if c.len() > 2 {
            B64[n as usize & 63] as char
        } else {
            '='
        });
    }
    out
}

/// A data array's values.
enum Values {
    F64(Vec<f64>),
    F32(Vec<f32>),
    I32(Vec<i32>),
    I64(Vec<i64>),
    U8(Vec<u8>),
}

impl Values {
    fn type_name(&self) -> &'static str {
        match self {
            Values::F64(_) => "Float64",
            Values::F32(_) => "Float32",
            Values::I32(_) => "Int32",
            Values::I64(_) => "Int64",
            Values::U8(_) => "UInt8",
        }
    }

    fn bytes(&self) -> Vec<u8> {
        match self {
            Values::F64(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::F32(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::I32(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::I64(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::U8(v) => v.clone(),
        }
    }

    fn ascii(&self) -> String {
        let mut s = String::new();
        use std::fmt::Write as _;
        match self {
            Values::F64(v) => v.iter().for_each(|x| {
                let _ = write!(s, "{x:e} ");
            }),
            Values::F32(v) => v.iter().for_each(|x| {
                let _ = write!(s, "{x:e} ");
            }),
            Values::I32(v) => v.iter().for_each(|x| {
                let _ = write!(s, "{x} ");
            }),
            Values::I64(v) => v.iter().for_each(|x| {
                let _ = write!(s, "{x} ");
            }),
            Values::U8(v) => v.iter().for_each(|x| {
                let _ = write!(s, "{x} ");
            }),
        }
        s
    }
}

fn data_array(
    w: &mut impl Write,
    name: &str,
    ncomp: usize,
    vals: &Values,
    b64: bool,
) -> io::Result<()> {
    data_array_with(w, name, ncomp, "", vals, b64)
}

/// A data array whose start tag carries the extra attributes `attrs` (each with a leading
/// space, e.g. ` ComponentName0="sigma_xx"`).
fn data_array_with(
    w: &mut impl Write,
    name: &str,
    ncomp: usize,
    attrs: &str,
    vals: &Values,
    b64: bool,
) -> io::Result<()> {
    let fmt = if b64 { "binary" } else { "ascii" };
    writeln!(
        w,
        "<DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{ncomp}\"{attrs} format=\"{fmt}\">",
        vals.type_name(),
        xml_escape(name)
    )?;
    if b64 {
        let data = vals.bytes();
        let mut all = (data.len() as u64).to_le_bytes().to_vec();
        all.extend_from_slice(&data);
        writeln!(w, "{}", base64(&all))?;
    } else {
        writeln!(w, "{}", vals.ascii())?;
    }
    writeln!(w, "</DataArray>")
}

/// `text` with the characters XML gives a meaning in attribute values escaped.
fn xml_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// Names of the six stress components in the order the VTU array holds them (ParaView's
/// symmetric-tensor order XX, YY, ZZ, XY, YZ, XZ).
pub const STRESS_COMPONENTS: [&str; 6] = [
    "sigma_xx", "sigma_yy", "sigma_zz", "sigma_xy", "sigma_yz", "sigma_xz",
];

/// The FieldData of a frame: `TimeValue` (the simulated time of the frame, which ParaView
/// reads as the dataset's time), `step`, and one one-value Int32 array per material
/// (`material:NAME`) and per body (`body:NAME`) holding the id that the `material` and
/// `body` point arrays use for it. Integer arrays rather than VTK string arrays: every VTK
/// reader reads them, and ParaView lists them with their values in the Information panel
/// and the spreadsheet view.
fn field_data(w: &mut impl Write, sim: &Simulation) -> io::Result<()> {
    let one = |w: &mut dyn Write, ty: &str, name: &str, v: String| {
        writeln!(
            w,
            "<DataArray type=\"{ty}\" Name=\"{}\" NumberOfTuples=\"1\" format=\"ascii\">\n{v}\n</DataArray>",
            xml_escape(name)
        )
    };
    writeln!(w, "<FieldData>")?;
    one(w, "Float64", "TimeValue", format!("{:e}", sim.time))?;
    one(w, "Int64", "step", sim.steps.to_string())?;
    for (i, m) in sim.scene.materials.iter().enumerate() {
        one(w, "Int32", &format!("material:{}", m.name), i.to_string())?;
    }
    for (i, b) in sim.scene.bodies.iter().enumerate() {
        one(w, "Int32", &format!("body:{}", b.name), i.to_string())?;
    }
    writeln!(w, "</FieldData>")
}

/// Writes the active particles to a VTU file.
pub fn write_vtu(path: &Path, sim: &Simulation, b64: bool) -> io::Result<()> {
    let p = &sim.particles;
    let idx: Vec<usize> = (0..p.len())
        .filter(|&i| p.status[i] == Status::Active)
        .collect();
    let n = idx.len();
    // fields only some physics has: written when some material (or the viscosity) has them
    let (mut any_temperature, mut any_damage) = (false, false);
    for blk in &p.blocks {
        let lay = sim.materials[blk.material].layout();
        any_temperature |= lay.temperature.is_some();
        any_damage |= lay.damage.is_some();
    }
    let any_viscosity = !p.q.is_empty();
    // per-particle slot lookups
    let mut damage = vec![0f32; if any_damage { n } else { 0 }];
    let mut temperature = vec![0f32; if any_temperature { n } else { 0 }];
    let mut failed = vec![0u8; if any_damage { n } else { 0 }];
    for (k, &i) in idx.iter().enumerate() {
        if !(any_damage || any_temperature) {
            break;
        }
        let (b, off) = p.block_of(i);
        let blk = &p.blocks[b];
        let lay = sim.materials[blk.material].layout();
        let st = &blk.state[off * blk.state_len..(off + 1) * blk.state_len];
        if let Some(d) = lay.damage {
            damage[k] = st[d] as f32;
        }
        if let Some(t) = lay.temperature {
            temperature[k] = st[t] as f32;
        }
        if let Some(f) = lay.failed {
            failed[k] = (st[f] != 0.0) as u8;
        }
    }
    let mut w = vtk_open(
        path,
        "UnstructuredGrid",
        "version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\"",
    )?;
    field_data(&mut w, sim)?;
    writeln!(w, "<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">")?;
    writeln!(w, "<Points>")?;
    let pts = Values::F64(idx.iter().flat_map(|&i| p.x[i]).collect());
    data_array(&mut w, "position", 3, &pts, b64)?;
    writeln!(w, "</Points>")?;
    writeln!(w, "<Cells>")?;
    data_array(
        &mut w,
        "connectivity",
        1,
        &Values::I64((0..n as i64).collect()),
        b64,
    )?;
    data_array(
        &mut w,
        "offsets",
        1,
        &Values::I64((1..=n as i64).collect()),
        b64,
    )?;
    data_array(&mut w, "types", 1, &Values::U8(vec![1u8; n]), b64)?;
    writeln!(w, "</Cells>")?;
    writeln!(
        w,
        "<PointData Vectors=\"velocity\" Tensors=\"stress\" Scalars=\"{}\">",
        if any_damage { "damage" } else { "pressure" }
    )?;
    // the particle's index in storage, which never changes during a run (particles that
    // leave or erode are flagged, not removed): rows of two frames match by `id`
    let id = Values::I64(idx.iter().map(|&i| i as i64).collect());
    data_array(&mut w, "id", 1, &id, b64)?;
    let vel = Values::F32(idx.iter().flat_map(|&i| p.v[i].map(|x| x as f32)).collect());
    data_array(&mut w, "velocity", 3, &vel, b64)?;
    // current volume V = V0 det F [m^3] and mass [kg], e.g. to size glyphs
    let volume = Values::F64(idx.iter().map(|&i| p.vol0[i] * det3(&p.f[i])).collect());
    data_array(&mut w, "volume", 1, &volume, b64)?;
    let mass = Values::F64(idx.iter().map(|&i| p.mass[i]).collect());
    data_array(&mut w, "mass", 1, &mass, b64)?;
    // One 6-component tensor in ParaView's symmetric-tensor order XX, YY, ZZ, XY, YZ, XZ, its
    // components named by ComponentName attributes: ParaView lists `stress_sigma_xx` ... in
    // its array menus and still treats the array as a tensor (Tensor Glyph, eigenvalues),
    // which six separate scalars would lose.
    let names: String = STRESS_COMPONENTS
        .iter()
        .enumerate()
        .map(|(k, c)| format!(" ComponentName{k}=\"{c}\""))
        .collect();
    let stress = Values::F32(
        idx.iter()
            .flat_map(|&i| {
                let s = p.stress[i];
                [s[0], s[1], s[2], s[3], s[5], s[4]].map(|x| x as f32)
            })
            .collect(),
    );
    data_array_with(&mut w, "stress", 6, &names, &stress, b64)?;
    let pressure = Values::F32(
        idx.iter()
            .map(|&i| {
                let s = p.stress[i];
                (-(s[0] + s[1] + s[2]) / 3.0 + p.viscosity(i)) as f32
            })
            .collect(),
    );
    data_array(&mut w, "pressure", 1, &pressure, b64)?;
    if any_viscosity {
        data_array(
            &mut w,
            "viscosity",
            1,
            &Values::F32(idx.iter().map(|&i| p.q[i] as f32).collect()),
            b64,
        )?;
    }
    if any_damage {
        data_array(&mut w, "damage", 1, &Values::F32(damage), b64)?;
    }
    if any_temperature {
        data_array(&mut w, "temperature", 1, &Values::F32(temperature), b64)?;
    }
    for (name, index) in [("material", &p.material), ("body", &p.body)] {
        let values = Values::I32(idx.iter().map(|&i| index[i] as i32).collect());
        data_array(&mut w, name, 1, &values, b64)?;
    }
    if any_damage {
        data_array(&mut w, "failed", 1, &Values::U8(failed), b64)?;
    }
    writeln!(w, "</PointData>")?;
    writeln!(w, "</Piece>")?;
    vtk_close(w, "UnstructuredGrid")
}

/// Creates the VTK XML file `path` and opens its `<VTKFile type="{kind}" {attributes}>` and
/// `<{kind}>` elements.
fn vtk_open(path: &Path, kind: &str, attributes: &str) -> io::Result<BufWriter<File>> {
    let mut w = BufWriter::new(File::create(path)?);
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(w, "<VTKFile type=\"{kind}\" {attributes}>")?;
    writeln!(w, "<{kind}>")?;
    Ok(w)
}

/// Closes the elements [`vtk_open`] opened and flushes the file.
fn vtk_close(mut w: BufWriter<File>, kind: &str) -> io::Result<()> {
    writeln!(w, "</{kind}>")?;
    writeln!(w, "</VTKFile>")?;
    w.flush()
}

/// A PVD time series: frames written so far (rewritten after every frame).
#[derive(Debug, Default)]
pub struct Series {
    /// (time, file name relative to the PVD).
    pub frames: Vec<(f64, String)>,
}

impl Series {
    /// Writes the PVD collection.
    pub fn write(&self, path: &Path) -> io::Result<()> {
        let mut w = vtk_open(
            path,
            "Collection",
            "version=\"0.1\" byte_order=\"LittleEndian\"",
        )?;
        for (t, f) in &self.frames {
            writeln!(
                w,
                "<DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{f}\"/>"
            )?;
        }
        vtk_close(w, "Collection")
    }
}

/// The CSV history.
pub struct History {
    w: BufWriter<File>,
}

/// Columns of the history CSV.
pub const HISTORY_COLUMNS: &str = "time_s,step,dt_s,kinetic_j,internal_j,dissipated_j,viscous_j,viscous_lag_j,degradation_switch_j,heat_j,contact_potential_j,friction_j,contact_guard_j,contact_numerical_j,velocity_filter_j,outflow_j,total_j,energy_error,momentum_x,momentum_y,momentum_z,momentum_error,active,failed,max_damage,eroded,left_grid";

impl History {
    /// Creates the file and writes the header.
    pub fn create(path: &Path) -> io::Result<History> {
        let mut w = BufWriter::new(File::create(path)?);
        writeln!(w, "{HISTORY_COLUMNS}")?;
        Ok(History { w })
    }

    /// Appends one row.
    pub fn row(&mut self, sim: &Simulation) -> io::Result<()> {
        write_history_row(&mut self.w, sim)
    }

    /// Flushes.
    pub fn flush(&mut self) -> io::Result<()> {
        self.w.flush()
    }
}

/// Writes one row of the history CSV ([`HISTORY_COLUMNS`]) for the present state of `sim`.
pub fn write_history_row(w: &mut impl Write, sim: &Simulation) -> io::Result<()> {
    let b = &sim.balance;
    let p = b.total_momentum();
    writeln!(
        w,
        "{:e},{},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{},{},{:e},{},{}",
        sim.time,
        sim.steps,
        sim.last_dt,
        b.kinetic,
        b.internal,
        b.flows.dissipated,
        b.flows.viscous,
        b.flows.viscous_lag,
        b.flows.degradation_switch,
        b.flows.heat,
        b.contact_potential,
        b.friction,
        b.contact_guard,
        b.contact_numerical(),
        b.flows.velocity_filter,
        b.flows.outflow_energy,
        b.total(),
        b.energy_error(),
        p[0],
        p[1],
        p[2],
        b.momentum_error(),
        sim.active,
        b.failed,
        b.max_damage,
        b.flows.eroded,
        b.flows.left
    )
}

/// Output files of a run.
#[derive(Clone, Debug, Default)]
pub struct OutputFiles {
    /// Output folder.
    pub dir: PathBuf,
    /// PVD series (None without VTU output).
    pub pvd: Option<PathBuf>,
    /// History CSV.
    pub history: PathBuf,
    /// Summary JSON.
    pub summary: PathBuf,
}

pub use crate::solver::timing::process_cpu_seconds;

/// Energies of the balance \[J\] (`energy_j` in the summary).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EnergySummary {
    /// Kinetic energy.
    pub kinetic: f64,
    /// Internal (stored) energy.
    pub internal: f64,
    /// Dissipated by damage and failure.
    pub dissipated: f64,
    /// Work of the artificial viscosity where it dissipates (≥ 0, all of it heat).
    pub viscous: f64,
    /// Work of the artificial viscosity where it is negative (the lagged q; ≤ 0).
    #[serde(default)]
    pub viscous_lag: f64,
    /// Minus the jumps of the stored energy at changes of sign of P0 (paper eqs. 6, 9).
    #[serde(default)]
    pub degradation_switch: f64,
    /// Heat.
    pub heat: f64,
    /// Carried out by particles that left or eroded.
    pub outflow: f64,
    /// Potential of the contact springs.
    pub contact_potential: f64,
    /// Friction work.
    pub friction: f64,
    /// Kinetic energy removed by the contact's penetration guard.
    pub contact_guard: f64,
    /// Work of the contact's normal forces minus their potential: its integration error.
    #[serde(default)]
    pub contact_numerical: f64,
    /// friction + contact_guard + contact_numerical.
    pub contact_dissipated: f64,
    /// Kinetic energy the PIC/XPIC part of the velocity update took (0 for pure FLIP).
    #[serde(default)]
    pub velocity_filter: f64,
    /// Work of the body force (`loads.gravity`) on the motion; the total subtracts it (0
    /// without gravity).
    #[serde(default)]
    pub body_force_work: f64,
    /// Total of the balance.
    pub total: f64,
    /// Total at the start.
    pub initial_total: f64,
}

impl EnergySummary {
    /// The books of the balance `b`.
    pub fn of(b: &Balance) -> EnergySummary {
        EnergySummary {
            kinetic: b.kinetic,
            internal: b.internal,
            dissipated: b.flows.dissipated,
            viscous: b.flows.viscous,
            viscous_lag: b.flows.viscous_lag,
            degradation_switch: b.flows.degradation_switch,
            heat: b.flows.heat,
            outflow: b.flows.outflow_energy,
            contact_potential: b.contact_potential,
            friction: b.friction,
            contact_guard: b.contact_guard,
            contact_numerical: b.contact_numerical(),
            contact_dissipated: b.contact_dissipated(),
            velocity_filter: b.flows.velocity_filter,
            body_force_work: b.body_force_work,
            total: b.total(),
            initial_total: b.initial_total,
        }
    }
}

/// The pair contact of a run (`contact` in the summary).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactSummary {
    /// Penalty factor β.
    pub penalty: f64,
    /// Coulomb coefficient, or the string "no-slip".
    pub friction: serde_json::Value,
    /// Largest spring frequency \[1/s\].
    pub omega_max_per_s: f64,
    /// ω_max dt of the last step.
    pub omega_dt: f64,
    /// Pairs in contact now.
    pub pairs_now: usize,
    /// Pairs stopped by the guard, cumulative.
    pub guard_firings: u64,
    /// Largest overlap −g/(r_p + r_q) seen.
    pub max_overlap: f64,
}

/// One material of the run (`materials` in the summary).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MaterialSummary {
    /// Scene name.
    pub name: String,
    /// Switches in force.
    pub switches: String,
    /// State values per particle.
    pub state_len: usize,
}

/// Files of the run (`outputs` in the summary).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct OutputsSummary {
    /// Output folder.
    pub dir: PathBuf,
    /// PVD series (None without VTU output).
    pub pvd: Option<PathBuf>,
    /// History CSV.
    pub history: PathBuf,
    /// Summary JSON.
    pub summary: PathBuf,
}

/// The version of the program that ran: the crate version plus the git commit when built
/// from a checkout, `-dirty` when tracked files differed from it (`build.rs`), e.g.
/// `0.1.0 (git 42927e7)`.
pub const VERSION: &str = env!("BRITTLE_VERSION");

/// The command line of this process, each argument quoted by
/// [`shell_quote`](crate::input::scene::shell_quote): pasted into a
/// shell it runs the same command.
pub fn command_line() -> String {
    let words: Vec<String> = std::env::args_os()
        .map(|a| crate::input::scene::shell_quote(&a.to_string_lossy()))
        .collect();
    words.join(" ")
}

/// The summary of a run; serialised (keys sorted) it is `summary.json`, together with the
/// observers' entries (the impact measurements).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// Version of the program ([`VERSION`]).
    #[serde(default)]
    pub version: String,
    /// Command line of the run ([`command_line`]).
    #[serde(default)]
    pub command_line: String,
    /// Scene source.
    pub scene: String,
    /// Steps taken.
    pub steps: u64,
    /// Particles seeded.
    pub particles: usize,
    /// Particles still active.
    pub active_particles: usize,
    /// Cells per axis.
    pub cells: [usize; 3],
    /// Cell size \[m\].
    pub cell_size_m: f64,
    /// Simulated time at the end \[s\].
    pub end_time_s: f64,
    /// Wall time of the time loop \[s\].
    pub wall_s: f64,
    /// Threads in use.
    pub threads: usize,
    /// Particle updates performed.
    pub particle_steps: u64,
    /// Particle updates per second of step time.
    pub particle_steps_per_s: f64,
    /// Particle updates per second of wall time.
    pub particle_steps_per_s_wall: f64,
    /// CPU time of the time loop (all threads) \[s\].
    pub cpu_s: f64,
    /// Particle updates per CPU second.
    pub particle_steps_per_cpu_s: f64,
    /// Relative energy error of the balance.
    pub energy_error: f64,
    /// Relative momentum error.
    pub momentum_error: f64,
    /// Energies.
    pub energy_j: EnergySummary,
    /// Pair contact (None with one velocity field).
    pub contact: Option<ContactSummary>,
    /// Total momentum at the end \[kg m/s\].
    pub momentum: [f64; 3],
    /// Initial momentum \[kg m/s\].
    pub initial_momentum: [f64; 3],
    /// Failed particles.
    pub failed_particles: usize,
    /// Largest damage.
    pub max_damage: f64,
    /// Eroded particles.
    pub eroded_particles: usize,
    /// Particles that left the grid.
    pub left_grid_particles: usize,
    /// Material updates redone.
    pub retried_updates: usize,
    /// Rate evaluations of the library.
    pub material_evaluations: u64,
    /// Updates reported unreliable.
    pub unreliable_updates: usize,
    /// Last time step \[s\].
    pub last_dt_s: f64,
    /// The library's exact shortcuts were on.
    pub exact_shortcuts: bool,
    /// Host bytes per particle.
    pub host_bytes_per_particle: usize,
    /// Wall time per phase.
    pub timings_s: Timings,
    /// Materials.
    pub materials: Vec<MaterialSummary>,
    /// Warnings.
    pub warnings: Vec<String>,
    /// Files.
    pub outputs: OutputsSummary,
}

impl RunSummary {
    /// Wall time of the step phases (P2G, grid, G2P, XPIC, material) \[s\].
    pub fn step_wall(&self) -> f64 {
        let t = &self.timings_s;
        t.p2g + t.grid + t.g2p + t.xpic + t.material
    }
}

/// The summary of a run. `cpu_s` is the CPU time (all threads) of the time loop.
pub fn summary(
    sim: &Simulation,
    wall_s: f64,
    cpu_s: f64,
    threads: usize,
    files: &OutputFiles,
) -> RunSummary {
    let b = &sim.balance;
    let t = &sim.timings;
    let materials = sim
        .scene
        .materials
        .iter()
        .zip(&sim.materials)
        .map(|(sm, m)| MaterialSummary {
            name: sm.name.clone(),
            switches: crate::input::matspec::describe_switches(m.params()),
            state_len: m.state_len(),
        })
        .collect();
    let step_wall = t.p2g + t.grid + t.contact + t.g2p + t.material;
    let per = |n: u64, s: f64| if s > 0.0 { n as f64 / s } else { 0.0 };
    RunSummary {
        version: VERSION.to_string(),
        command_line: command_line(),
        scene: sim.scene.source.clone(),
        steps: sim.steps,
        particles: sim.particles.len(),
        active_particles: sim.active,
        cells: sim.scene.solver.ncell,
        cell_size_m: sim.grid.h,
        end_time_s: sim.time,
        wall_s,
        threads,
        particle_steps: sim.particle_steps,
        particle_steps_per_s: per(sim.particle_steps, step_wall),
        particle_steps_per_s_wall: per(sim.particle_steps, wall_s),
        cpu_s,
        particle_steps_per_cpu_s: per(sim.particle_steps, cpu_s),
        energy_error: b.energy_error(),
        momentum_error: b.momentum_error(),
        energy_j: EnergySummary::of(b),
        contact: sim.contact.as_ref().map(|c| ContactSummary {
            penalty: c.law().penalty,
            friction: if c.law().friction.is_finite() {
                json!(c.law().friction)
            } else {
                json!("no-slip")
            },
            omega_max_per_s: c.omega_max,
            omega_dt: c.omega_max * sim.last_dt,
            pairs_now: sim.contact_sums.pairs,
            guard_firings: sim.guard_firings,
            max_overlap: sim.max_contact_overlap,
        }),
        momentum: b.total_momentum(),
        initial_momentum: b.initial_momentum,
        failed_particles: b.failed,
        max_damage: b.max_damage,
        eroded_particles: b.flows.eroded,
        left_grid_particles: b.flows.left,
        retried_updates: b.flows.retried,
        material_evaluations: b.flows.evaluations,
        unreliable_updates: b.flows.unreliable,
        last_dt_s: sim.last_dt,
        exact_shortcuts: sim.exact_shortcuts,
        host_bytes_per_particle: sim.particles.host_bytes_per_particle(),
        timings_s: Timings {
            material_retries_thread_s: b.flows.retry_s,
            ..*t
        },
        materials,
        warnings: sim.warnings.clone(),
        outputs: OutputsSummary {
            dir: files.dir.clone(),
            pvd: files.pvd.clone(),
            history: files.history.clone(),
            summary: files.summary.clone(),
        },
    }
}

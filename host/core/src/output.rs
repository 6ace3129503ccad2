//! Outputs: VTU particle files (XML VTK UnstructuredGrid with one vertex cell per active
//! particle, ASCII or base64 binary) with a PVD time series for ParaView, the CSV history of
//! energies, momentum and time step, and the JSON summary.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use serde_json::json;

use crate::solver::particles::Status;
use crate::input::Simulation;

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
    let fmt = if b64 { "binary" } else { "ascii" };
    writeln!(
        w,
        "<DataArray type=\"{}\" Name=\"{name}\" NumberOfComponents=\"{ncomp}\" format=\"{fmt}\">",
        vals.type_name()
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
    let mut w = BufWriter::new(File::create(path)?);
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(
        w,
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
    )?;
    writeln!(w, "<UnstructuredGrid>")?;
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
    let vel = Values::F32(idx.iter().flat_map(|&i| p.v[i].map(|x| x as f32)).collect());
    data_array(&mut w, "velocity", 3, &vel, b64)?;
    // ParaView symmetric-tensor order XX, YY, ZZ, XY, YZ, XZ
    let stress = Values::F32(
        idx.iter()
            .flat_map(|&i| {
                let s = p.stress[i];
                [s[0], s[1], s[2], s[3], s[5], s[4]].map(|x| x as f32)
            })
            .collect(),
    );
    data_array(&mut w, "stress", 6, &stress, b64)?;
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
    data_array(
        &mut w,
        "material",
        1,
        &Values::I32(idx.iter().map(|&i| p.material[i] as i32).collect()),
        b64,
    )?;
    data_array(
        &mut w,
        "body",
        1,
        &Values::I32(idx.iter().map(|&i| p.body[i] as i32).collect()),
        b64,
    )?;
    if any_damage {
        data_array(&mut w, "failed", 1, &Values::U8(failed), b64)?;
    }
    writeln!(w, "</PointData>")?;
    writeln!(w, "</Piece>")?;
    writeln!(w, "</UnstructuredGrid>")?;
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
        let mut w = BufWriter::new(File::create(path)?);
        writeln!(w, "<?xml version=\"1.0\"?>")?;
        writeln!(
            w,
            "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">"
        )?;
        writeln!(w, "<Collection>")?;
        for (t, f) in &self.frames {
            writeln!(
                w,
                "<DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{f}\"/>"
            )?;
        }
        writeln!(w, "</Collection>")?;
        writeln!(w, "</VTKFile>")?;
        w.flush()
    }
}

/// The CSV history.
pub struct History {
    w: BufWriter<File>,
}

/// Columns of the history CSV.
pub const HISTORY_COLUMNS: &str = "time_s,step,dt_s,kinetic_j,internal_j,dissipated_j,viscous_j,heat_j,contact_potential_j,friction_j,contact_guard_j,outflow_j,total_j,energy_error,momentum_x,momentum_y,momentum_z,momentum_error,active,failed,max_damage,eroded,left_grid";

impl History {
    /// Creates the file and writes the header.
    pub fn create(path: &Path) -> io::Result<History> {
        let mut w = BufWriter::new(File::create(path)?);
        writeln!(w, "{HISTORY_COLUMNS}")?;
        Ok(History { w })
    }

    /// Appends one row.
    pub fn row(&mut self, sim: &Simulation) -> io::Result<()> {
        let b = &sim.balance;
        let p = b.total_momentum();
        writeln!(
            self.w,
            "{:e},{},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{},{},{:e},{},{}",
            sim.time,
            sim.steps,
            sim.last_dt,
            b.kinetic,
            b.internal,
            b.dissipated,
            b.viscous,
            b.heat,
            b.contact_potential,
            b.friction,
            b.contact_guard,
            b.outflow_energy,
            b.total(),
            b.energy_error(),
            p[0],
            p[1],
            p[2],
            b.momentum_error(),
            sim.active,
            b.failed,
            b.max_damage,
            b.eroded,
            b.left
        )
    }

    /// Flushes.
    pub fn flush(&mut self) -> io::Result<()> {
        self.w.flush()
    }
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

/// The JSON summary of a run. `cpu_s` is the CPU time (all threads) of the time loop.
pub fn summary(
    sim: &Simulation,
    wall_s: f64,
    cpu_s: f64,
    threads: usize,
    files: &OutputFiles,
) -> serde_json::Value {
    let b = &sim.balance;
    let t = &sim.timings;
    let materials: Vec<_> = sim
        .scene
        .materials
        .iter()
        .zip(&sim.materials)
        .map(|(sm, m)| {
            json!({
                "name": sm.name,
                "switches": crate::input::matspec::describe_switches(m.params()),
                "state_len": m.state_len(),
            })
        })
        .collect();
    let step_wall = t.p2g + t.grid + t.contact + t.g2p + t.material;
    json!({
        "scene": sim.scene.source,
        "steps": sim.steps,
        "particles": sim.particles.len(),
        "active_particles": sim.active,
        "cells": sim.scene.ncell,
        "cell_size_m": sim.grid.h,
        "end_time_s": sim.time,
        "wall_s": wall_s,
        "threads": threads,
        "particle_steps": sim.particle_steps,
        "particle_steps_per_s": if step_wall > 0.0 { sim.particle_steps as f64 / step_wall } else { 0.0 },
        "particle_steps_per_s_wall": if wall_s > 0.0 { sim.particle_steps as f64 / wall_s } else { 0.0 },
        "cpu_s": cpu_s,
        "particle_steps_per_cpu_s": if cpu_s > 0.0 { sim.particle_steps as f64 / cpu_s } else { 0.0 },
        "energy_error": b.energy_error(),
        "momentum_error": b.momentum_error(),
        "energy_j": {
            "kinetic": b.kinetic,
            "internal": b.internal,
            "dissipated": b.dissipated,
            "viscous": b.viscous,
            "heat": b.heat,
            "outflow": b.outflow_energy,
            "contact_potential": b.contact_potential,
            "friction": b.friction,
            "contact_guard": b.contact_guard,
            "contact_dissipated": b.friction + b.contact_guard,
            "total": b.total(),
            "initial_total": b.initial_total,
        },
        "contact": sim.contact.as_ref().map(|c| json!({
            "penalty": c.law().penalty,
            "friction": if c.law().friction.is_finite() { json!(c.law().friction) } else { json!("no-slip") },
            "omega_max_per_s": c.omega_max,
            "omega_dt": c.omega_max * sim.last_dt,
            "pairs_now": sim.contact_sums.pairs,
            "guard_firings": sim.guard_firings,
            "max_overlap": sim.max_contact_overlap,
        })),
        "momentum": b.total_momentum(),
        "initial_momentum": b.initial_momentum,
        "failed_particles": b.failed,
        "max_damage": b.max_damage,
        "eroded_particles": b.eroded,
        "left_grid_particles": b.left,
        "retried_updates": b.retried,
        "material_evaluations": b.evaluations,
        "unreliable_updates": b.unreliable,
        "last_dt_s": sim.last_dt,
        "exact_shortcuts": sim.exact_shortcuts,
        "host_bytes_per_particle": sim.particles.host_bytes_per_particle(),
        "timings_s": {
            "setup": t.setup,
            "p2g": t.p2g,
            "grid": t.grid,
            "contact": t.contact,
            "g2p": t.g2p,
            "xpic": t.xpic,
            "material": t.material,
            "material_cpu": t.material_cpu,
            "material_retries_thread_s": b.retry_s,
            "output": t.output,
        },
        "materials": materials,
        "warnings": sim.warnings,
        "outputs": {
            "dir": files.dir,
            "pvd": files.pvd,
            "history": files.history,
            "summary": files.summary,
        },
    })
}

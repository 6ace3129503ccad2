//! Helpers shared by the host's verification tests.
#![allow(dead_code)]

pub mod scene_text;

use std::path::{Path, PathBuf};
use std::process::Command;

use brittle_core::input::scene::{load, Scene};
use brittle_core::input::Simulation;

pub use scene_text::*;

/// Loads a scene from TOML text.
pub fn scene(toml: &str) -> Scene {
    load(toml, "test scene", Path::new("."), &[]).expect("valid scene")
}

/// Builds a simulation from TOML text.
pub fn sim(toml: &str) -> Simulation {
    Simulation::new(scene(toml)).expect("simulation builds")
}

/// Steps until the scene ends.
pub fn run_to_end(sim: &mut Simulation) {
    while !sim.done() {
        sim.step().expect("step");
    }
}

/// Steps until the simulated time reaches `t` (or the scene ends).
pub fn advance(sim: &mut Simulation, t: f64) {
    while sim.time < t && !sim.done() {
        sim.step().expect("step");
    }
}

/// Longitudinal wave speed c_L = sqrt((K0 + 4/3 G0)/rho0) of a material.
pub fn c_l(rho0: f64, c0: f64, g0: f64) -> f64 {
    ((rho0 * c0 * c0 + 4.0 / 3.0 * g0) / rho0).sqrt()
}

/// Sum of m v over the particles selected by `pick(index)`.
pub fn momentum(sim: &Simulation, pick: impl Fn(usize) -> bool) -> [f64; 3] {
    let p = &sim.particles;
    let mut out = [0.0; 3];
    for i in 0..p.len() {
        if p.status[i] == brittle_core::solver::particles::Status::Active && pick(i) {
            for (o, v) in out.iter_mut().zip(p.v[i]) {
                *o += p.mass[i] * v;
            }
        }
    }
    out
}

/// The grid, boundary and time tables of a one-cell-thick bar in uniaxial strain along x:
/// cells of size `h` from `xmin` to `xmax`, symmetric (roller) faces on y and z, CFL 0.3,
/// and an end time far beyond what the tests advance to.
pub fn uniaxial_strain_bar(xmin: f64, xmax: f64, h: f64) -> String {
    format!(
        r#"
[grid]
min = [{xmin}, 0.0, 0.0]
max = [{xmax}, {h}, {h}]
cell_size = {h}
ppc = 8
[boundary]
y_min = "symmetric"
y_max = "symmetric"
z_min = "symmetric"
z_max = "symmetric"
[time]
end = 1.0
cfl = 0.3
"#
    )
}

/// A small impact: a Pyrex ball (radius 1.2 mm) moving down at `speed` onto a basalt block of
/// 4 mm (half model about the symmetric plane x = 0, 1 mm cells), ending at `end`. `glass` and
/// `rock` are further lines of the two material tables, `extra` further tables.
pub fn ball_on_block(end: f64, speed: f64, glass: &str, rock: &str, extra: &str) -> String {
    format!(
        "{grid}[boundary]\nx_min = \"symmetric\"\n[time]\nend = {end:?}\n{extra}
[materials.glass]\npreset = \"pyrex\"\n{glass}
[materials.rock]\npreset = \"basalt\"\n{rock}\n{block}{ball}",
        grid = grid([0.0; 3], [0.004, 0.004, 0.008], 0.001),
        block = cuboid("block", "rock", [0.0; 3], [0.004; 3], ""),
        ball = sphere(
            "ball",
            "glass",
            [0.0, 0.002, 0.0055],
            0.0012,
            [0.0, 0.0, -speed]
        ),
    )
}

/// A fresh directory under the system's temporary one, removed again when dropped.
pub struct TempDir(PathBuf);

impl TempDir {
    /// `brittle-{tag}-{process id}`, created empty.
    pub fn new(tag: &str) -> TempDir {
        let dir = std::env::temp_dir().join(format!("brittle-{tag}-{}", std::process::id()));
        std::fs::remove_dir_all(&dir).ok();
        std::fs::create_dir_all(&dir).expect("temporary directory");
        TempDir(dir)
    }

    /// A path inside the directory.
    pub fn join(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        std::fs::remove_dir_all(&self.0).ok();
    }
}

/// The `brittle` binary of this package.
pub fn brittle() -> Command {
    Command::new(env!("CARGO_BIN_EXE_brittle"))
}

/// Asserts that `text` contains every one of `parts`; `what` names the text in the message.
pub fn assert_has_all<S: AsRef<str>>(text: &str, parts: impl IntoIterator<Item = S>, what: &str) {
    for p in parts {
        let p = p.as_ref();
        // a short text (a report, a listing) is shown whole; a long one (a VTU file) is not
        let shown = if text.len() < 4000 { text } else { "" };
        assert!(text.contains(p), "{what} lacks `{p}`:\n{shown}");
    }
}

/// The VTU data arrays every frame has.
pub const VTU_ALWAYS: [&str; 5] = ["velocity", "stress", "pressure", "material", "body"];

/// The VTU data arrays a frame has only when some material or option has them.
pub const VTU_OPTIONAL: [&str; 4] = ["temperature", "damage", "failed", "viscosity"];

/// The `Name="..."` attributes of the VTU data arrays `names`.
pub fn vtu_arrays<'a>(
    names: impl IntoIterator<Item = &'a &'a str> + 'a,
) -> impl Iterator<Item = String> + 'a {
    names.into_iter().map(|n| format!("Name=\"{n}\""))
}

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

// Stepping, wave speeds, momenta and the uniaxial-strain bar: written once, in the
// verification cases that the report and these tests share.
#[allow(unused_imports)] // each test binary uses some of them
pub use brittle_reports::verification::{advance, c_l, momentum, uniaxial_strain_bar};

/// A small impact: a Pyrex ball (radius 1.2 mm) moving down at `speed` onto a basalt block of
/// 4 mm (half model about the symmetric plane x = 0, 1 mm cells), ending at `end`. `glass` and
/// `rock` are further lines of the two material tables, `extra` further tables.
pub fn ball_on_block(end: f64, speed: f64, glass: &str, rock: &str, extra: &str) -> String {
    format!(
        "{grid}[boundary]\nx_min = \"symmetric\"\n{time}{extra}\n{glass_table}{glass}\n{rock_table}{rock}\n{block}{ball}",
        grid = grid([0.0; 3], [0.004, 0.004, 0.008], 0.001),
        time = end_time(end),
        glass_table = preset("glass", "pyrex"),
        rock_table = preset("rock", "basalt"),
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

//! TOML text of scene pieces. Shared by the host's integration tests (`common::scene_text`) and by
//! brittle-core's unit tests (included there with `#[path]`), so it uses nothing but `std`.
#![allow(dead_code)]

/// The `[grid]` table: the box `min`..`max` in cells of size `cell_size`.
pub fn grid(min: [f64; 3], max: [f64; 3], cell_size: f64) -> String {
    format!("[grid]\nmin = {min:?}\nmax = {max:?}\ncell_size = {cell_size:?}\n")
}

/// The `[time]` table: the run ends at `end` \[s\].
pub fn end_time(end: f64) -> String {
    format!("[time]\nend = {end:?}\n")
}

/// A material `[materials.name]` of a preset, all its properties at the preset's values.
pub fn preset(name: &str, preset: &str) -> String {
    format!("[materials.{name}]\npreset = \"{preset}\"\n")
}

/// Turns the artificial viscosity off.
pub const NO_VISCOSITY: &str = "[viscosity]\nenabled = false\n";

/// An elastic material `[materials.name]` of a preset: damage off, linear EOS, no heating.
pub fn elastic(name: &str, preset_name: &str) -> String {
    preset(name, preset_name) + "damage = \"off\"\neos = \"linear\"\nheating = false\n"
}

/// A `[[bodies]]` box `min`..`max`; `extra` holds further `key = value` lines of the body.
pub fn cuboid(name: &str, material: &str, min: [f64; 3], max: [f64; 3], extra: &str) -> String {
    format!(
        "[[bodies]]\nname = \"{name}\"\nmaterial = \"{material}\"\nshape = \"box\"\nmin = {min:?}\nmax = {max:?}\n{extra}\n"
    )
}

/// A `[[bodies]]` sphere of `radius` about `center` moving at `velocity`.
pub fn sphere(
    name: &str,
    material: &str,
    center: [f64; 3],
    radius: f64,
    velocity: [f64; 3],
) -> String {
    format!(
        "[[bodies]]\nname = \"{name}\"\nmaterial = \"{material}\"\nshape = \"sphere\"\ncenter = {center:?}\nradius = {radius:?}\nvelocity = {velocity:?}\n"
    )
}

/// The `field = "..."` line that puts a body in a named velocity field.
pub fn field(name: &str) -> String {
    format!("field = \"{name}\"")
}

/// The paper scenes' target of side `s`: the half block 0 <= x <= s, |y| <= s, |z| <= s
/// (symmetric plane x = 0), glass for y < 0 and rock (basalt) for y > 0, both in the velocity
/// field "target"; `names` are the glass and the rock body's names.
pub fn split_target(names: [&str; 2], s: f64) -> String {
    let f = field("target");
    cuboid(names[0], "glass", [0.0, -s, -s], [s, 0.0, s], &f)
        + &cuboid(names[1], "rock", [0.0, 0.0, -s], [s, s, s], &f)
}

/// The paper scenes' layout: the `split_target` of side `s` (glass and rock bodies named
/// `names[0]` and `names[1]`) and a glass sphere `names[2]` of `radius` centred on the z axis
/// at `z`, moving down at `speed`.
pub fn split_target_and_projectile(
    names: [&str; 3],
    s: f64,
    z: f64,
    radius: f64,
    speed: f64,
) -> String {
    split_target([names[0], names[1]], s)
        + &sphere(names[2], "glass", [0.0, 0.0, z], radius, [0.0, 0.0, -speed])
}

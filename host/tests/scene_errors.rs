//! Every mistake a user can make in a scene gives a message naming the key and the value.
#![allow(clippy::needless_range_loop)]

use std::path::Path;

use brittle_core::input::scene::{load, load_default};

mod common;

/// A Pyrex box in a 10 mm grid: only the required keys.
fn base() -> String {
    format!(
        "{}{}{}[[bodies]]\nmaterial = \"glass\"\nshape = \"box\"\nmin = [0.0, 0.0, 0.0]\nmax = [0.005, 0.005, 0.005]\n",
        common::grid([0.0; 3], [0.01; 3], 0.001),
        common::end_time(1e-6),
        common::preset("glass", "pyrex"),
    )
}

fn err(text: &str, sets: &[&str]) -> String {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    match load(text, "s.toml", Path::new("."), &sets) {
        Ok(_) => panic!("expected an error for {sets:?}"),
        Err(e) => e,
    }
}

fn has(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "message `{msg}` lacks `{p}`");
    }
}

/// For each `(set, parts)`: the base scene with the override `set` is refused with a message
/// that contains every one of `parts`.
fn refused(cases: &[(&str, &[&str])]) {
    for (set, parts) in cases {
        has(&err(&base(), &[set]), parts);
    }
}

#[test]
fn base_scene_and_default_scene_load() {
    load(&base(), "s.toml", Path::new("."), &[]).unwrap();
    let d = load_default(&[]).unwrap();
    assert!(d.bodies.len() >= 3 && d.materials.len() == 2);
}

#[test]
fn unknown_keys_are_named() {
    refused(&[
        (
            "grid.cel_size=0.002",
            &["grid", "cel_size", "unknown field"],
        ),
        ("tiem.end=1", &["tiem", "unknown field"]),
        ("bodies.0.radiuss=1", &["bodies[0]", "radiuss"]),
    ]);
}

#[test]
fn bad_values_are_named_with_the_value() {
    refused(&[
        ("time.cfl=2", &["time.cfl", "(0, 1]", "2"]),
        ("grid.cell_size=-1", &["grid.cell_size", "-1"]),
        ("grid.ppc=6", &["grid.ppc = 6", "1, 8, 27 or 64"]),
        (
            "grid.shape=gimp",
            &["grid.shape = \"gimp\"", "ugimp", "cpgimp"],
        ),
        (
            "boundary.x_min=wall",
            &["boundary.x_min = \"wall\"", "symmetric"],
        ),
        ("grid.cell_size=fast", &["grid.cell_size", "fast"]),
        ("solver.scheme=rk4", &["solver.scheme = \"rk4\""]),
        (
            "loads.gravity_ramp=-1e-6",
            &["loads.gravity_ramp", "-0.000001"],
        ),
        ("contact.friction=-0.1", &["contact.friction", "-0.1"]),
    ]);
}

#[test]
fn material_mistakes_are_named() {
    refused(&[
        (
            "materials.glass.preset=glass",
            &["materials.glass.preset", "glass", "basalt, pyrex"],
        ),
        (
            "materials.glass.damage=full",
            &["materials.glass.damage = \"full\"", "interaction"],
        ),
        (
            "materials.glass.eos=ideal-gas",
            &["materials.glass.eos", "mie-gruneisen"],
        ),
        (
            "materials.glass.flaw_densty=1e13",
            &["materials.glass.flaw_densty", "unknown key", "flaw_density"],
        ),
        (
            "materials.glass.density=-5",
            &["materials.glass.density", "-5"],
        ),
        (
            "materials.glass.heating=maybe",
            &["materials.glass.heating", "maybe"],
        ),
        (
            "bodies.0.material=steel",
            &["bodies[0].material = \"steel\"", "glass"],
        ),
        (
            "materials.glass.file=missing.toml",
            &["materials.glass.file", "missing.toml"],
        ),
    ]);
}

#[test]
fn body_geometry_mistakes_are_named() {
    refused(&[
        (
            "bodies.0.shape=sphere",
            &["bodies[0].min", "not used by shape = \"sphere\""],
        ),
        ("bodies.0.shape=cone", &["bodies[0].shape = \"cone\""]),
        (
            "bodies.0.max=[0.0, 0.005, 0.005]",
            &["bodies[0].max[0]", "bodies[0].min[0]"],
        ),
        (
            "bodies.3.velocity=[0,0,1]",
            &["bodies", "index 3 out of range"],
        ),
    ]);
}

#[test]
fn set_overrides_apply() {
    let s = load(
        &base(),
        "s.toml",
        Path::new("."),
        &[
            "grid.cell_size=0.002".into(),
            "materials.glass.flaw_density=1e13".into(),
            "materials.glass.damage=off".into(),
        ],
    )
    .unwrap();
    assert_eq!(s.solver.cell_size, 0.002);
    assert_eq!(s.solver.ncell, [5, 5, 5]);
    let p = &s.materials[0].spec.params;
    assert_eq!(p.flaw_density(), 1e13);
    assert_eq!(p.damage_model(), tonge_ramesh::DamageModel::Off);
    // flaw_density is unused with damage off: a warning names it
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("materials.glass.flaw_density")),
        "{:?}",
        s.warnings
    );
}

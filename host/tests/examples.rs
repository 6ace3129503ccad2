//! `brittle run --list-examples` and `brittle run --example NAME`: the listing names every
//! example (and every file of scenes/examples is one), a wrong name or a scene file with
//! `--example` is refused, and each example runs and its measured values satisfy the physics
//! it shows, against exact values derived here from the library's preset parameters (paper
//! Table 1).

mod common;

use std::path::PathBuf;

use brittle_core::examples::EXAMPLES;
use common::{brittle, TempDir};
use serde_json::Value;
use tonge_ramesh::Params;

#[test]
fn the_listing_names_every_example_and_every_example_file() {
    let out = brittle().args(["run", "--list-examples"]).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.lines().count(), EXAMPLES.len(), "{text}");
    for (line, e) in text.lines().zip(&EXAMPLES) {
        assert!(line.starts_with(e.name), "{line}");
        assert!(line.contains(e.description), "{line}");
    }
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes/examples");
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|f| f.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    let mut names: Vec<String> = EXAMPLES
        .iter()
        .map(|e| format!("{}.toml", e.name))
        .collect();
    names.sort();
    assert_eq!(files, names, "scenes/examples holds exactly the examples");
    for e in &EXAMPLES {
        let file = std::fs::read_to_string(dir.join(format!("{}.toml", e.name))).unwrap();
        assert!(file == e.scene, "{} is not the embedded scene", e.name);
    }
}

#[test]
fn a_wrong_name_or_a_scene_file_with_example_is_refused() {
    let out = brittle()
        .args(["run", "--example", "no-such-example"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    common::assert_has_all(&err, EXAMPLES.iter().map(|e| e.name), "the error");
    assert!(err.contains("no-such-example"), "{err}");
    let out = brittle()
        .args(["run", "scenes/default.toml", "--example", "free-bar"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--example") && err.contains("not both"),
        "{err}"
    );
}

/// Runs example `name` (2 threads, no VTU frames); returns its checks and what it printed
/// (stdout, then stderr).
fn run_example(name: &str) -> (Vec<Value>, String) {
    let dir = TempDir::new(&format!("example-{name}"));
    let json = dir.join("summary.json");
    let out = brittle()
        .args(["run", "--example", name, "--quiet", "--threads", "2"])
        .args(["--set", "output.vtu=false", "--out"])
        .arg(dir.join("out"))
        .arg("--json")
        .arg(&json)
        .output()
        .unwrap();
    let stdout =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "--example {name}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        dir.join("out/summary.json").exists(),
        "no summary in the out folder"
    );
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(summary["example"]["name"], name);
    let checks = summary["example"]["checks"].as_array().unwrap().clone();
    assert!(
        stdout.contains(&format!("example {name}:")),
        "no end-of-run comparison:\n{stdout}"
    );
    (checks, stdout)
}

/// The check whose quantity starts with `q`: (measured, exact).
fn check(checks: &[Value], q: &str) -> (f64, Option<f64>) {
    let c = checks
        .iter()
        .find(|c| c["quantity"].as_str().unwrap().starts_with(q))
        .unwrap_or_else(|| panic!("no check `{q}` in {checks:?}"));
    let measured = c["measured"]
        .as_f64()
        .unwrap_or_else(|| panic!("{q} not measured"));
    (measured, c["exact"].as_f64())
}

fn close(x: f64, exact: f64, tol: f64, what: &str) {
    assert!(
        ((x - exact) / exact).abs() < tol,
        "{what}: {x} vs {exact} (tolerance {} %)",
        100.0 * tol
    );
}

/// Pyrex flyer at V = 1000 m/s on Pyrex (Table 1: rho0 = 2230 kg/m^3, C0 = 4564 m/s,
/// S = 1.73): u_p = V/2, U_s = C0 + S u_p, P = rho0 U_s u_p, each within 3 % (the
/// tolerance of tests/plate_impact.rs).
#[test]
fn plate_impact_meets_the_hugoniot_jump() {
    let (checks, _) = run_example("plate-impact");
    let p = Params::preset("pyrex").unwrap();
    let up = 1000.0 / 2.0;
    let us = p.bulk_sound_speed() + p.hugoniot_slope() * up;
    let pressure = p.density() * us * up;
    for (q, exact) in [
        ("particle velocity", up),
        ("shock speed", us),
        ("pressure", pressure),
    ] {
        let (m, e) = check(&checks, q);
        close(e.expect("an exact value"), exact, 1e-12, q);
        close(m, exact, 0.03, q);
    }
}

/// Basalt bar of L = 0.1 m: period 2L/c_L, c_L = sqrt((rho0 C0^2 + 4/3 G0)/rho0), within 1 %
/// (the tolerance of tests/bar_vibration.rs); the first zero crossing of the left half's
/// momentum at T/4 within 3 % (the velocity jump the halves start with is smeared over a
/// cell of the grid).
#[test]
fn free_bar_vibrates_with_the_period_2l_over_c() {
    let (checks, _) = run_example("free-bar");
    let p = Params::preset("basalt").unwrap();
    let rho = p.density();
    let c = ((rho * p.bulk_sound_speed().powi(2) + 4.0 / 3.0 * p.shear_modulus()) / rho).sqrt();
    let period = 2.0 * 0.1 / c;
    let (m, e) = check(&checks, "period");
    close(e.unwrap(), period, 1e-12, "exact period");
    close(m, period, 0.01, "period");
    let (m, _) = check(&checks, "first zero crossing");
    close(m, period / 4.0, 0.03, "first crossing");
}

/// Elastic spheres: the bodies keep their energy within 2 % of E0 (the tolerance of
/// tests/contact_energy.rs) and their momentum to 1e-10; the restitution agrees within 2 %
/// with what energy and momentum conservation leave it, e = sqrt(1 - E_vib/(mu v^2/2)), and
/// lies in (0.8, 1]: an elastic collision keeps most of its relative motion.
#[test]
fn sphere_bounce_keeps_energy_and_momentum() {
    let (checks, _) = run_example("sphere-bounce");
    let (held, _) = check(&checks, "energy the bodies hold");
    assert!((held - 1.0).abs() <= 0.02, "bodies hold {held} E0");
    let (p, _) = check(&checks, "momentum along the line");
    assert!((p - 1.0).abs() <= 1e-10, "momentum after/before {p}");
    let (e, from_energy) = check(&checks, "coefficient of restitution");
    let from_energy = from_energy.expect("e from the energy");
    close(e, from_energy, 0.02, "restitution vs energy");
    assert!(e > 0.8 && e <= 1.0, "e = {e}");
}

/// The full model at 2 km/s: a crater opens (depth > 0, opening > 0), shallower than the
/// 8 mm block; the failed zone reaches beyond the crater's opening and stays inside the block
/// (no face-reached warning); every failed point is damaged, so the damage front reaches at
/// least the failed zone's radius (within a particle spacing, 0.5 mm).
#[test]
fn small_crater_opens_a_crater_inside_a_failed_zone() {
    let (checks, printed) = run_example("small-crater");
    let (depth, _) = check(&checks, "crater depth");
    let (opening, _) = check(&checks, "crater opening");
    let (radius, _) = check(&checks, "failed zone radius");
    let (front, _) = check(&checks, "damage front");
    assert!(depth > 0.0 && depth < 0.008, "crater depth {depth}");
    assert!(opening > 0.0, "crater opening {opening}");
    assert!(
        radius > opening / 2.0,
        "failed zone {radius} vs crater {opening}"
    );
    assert!(
        radius < 0.008,
        "failed zone radius {radius} reaches the faces"
    );
    assert!(
        front >= radius - 0.5e-3,
        "damage front {front} < failed zone {radius}"
    );
    assert!(!printed.contains("reaches the target"), "{printed}");
}

//! The command line: `brittle run` writes VTU/PVD, CSV and the JSON summary with the keys the
//! issue names; `--explain` describes the materials; errors name the flag or key.
#![allow(clippy::needless_range_loop)]

mod common;

use std::path::Path;
use std::process::Output;

use common::brittle;

/// Asserts that the command succeeded and reads the JSON file it wrote, checking that every
/// key of `keys` is present.
fn succeeded_json(o: &Output, json: &Path, keys: &[&str]) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap();
    for k in keys {
        assert!(s.get(k).is_some(), "{} lacks {k}", json.display());
    }
    s
}

/// The impact of `common::ball_on_block` at 500 m/s (undamaged glass) over 0.3 µs, with an
/// output frame every 0.1 µs.
fn scene() -> String {
    common::ball_on_block(
        0.3e-6,
        500.0,
        "damage = \"off\"",
        "",
        "[output]\nevery = 0.1e-6",
    )
}

#[test]
fn run_writes_outputs_and_summary_keys() {
    let dir = common::TempDir::new("cli");
    let scene_file = dir.join("s.toml");
    std::fs::write(&scene_file, scene()).unwrap();
    let out = dir.join("out");
    let json = dir.join("summary-copy.json");
    let o = brittle()
        .args([
            "run",
            scene_file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--json",
            json.to_str().unwrap(),
            "--threads",
            "2",
            "--quiet",
            "--set",
            "time.cfl=0.25",
        ])
        .output()
        .unwrap();
    let s = succeeded_json(
        &o,
        &json,
        &[
            "steps",
            "particles",
            "end_time_s",
            "wall_s",
            "particle_steps_per_s",
            "energy_error",
            "momentum_error",
            "timings_s",
        ],
    );
    assert!((s["end_time_s"].as_f64().unwrap() - 0.3e-6).abs() < 1e-15);
    for k in ["p2g", "grid", "g2p", "material", "output"] {
        assert!(s["timings_s"].get(k).is_some(), "timings lack {k}");
    }
    let pvd = std::fs::read_to_string(out.join("particles.pvd")).unwrap();
    assert!(pvd.matches("<DataSet").count() >= 4, "{pvd}");
    let vtu = std::fs::read_to_string(out.join("particles_00001.vtu")).unwrap();
    // the rock damages and heats, the viscosity is on: the optional arrays are written too
    let arrays = common::VTU_ALWAYS.iter().chain(&common::VTU_OPTIONAL);
    common::assert_has_all(&vtu, common::vtu_arrays(arrays), "VTU");
    let hist = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let header = hist.lines().next().unwrap();
    let columns = [
        "kinetic_j",
        "internal_j",
        "dissipated_j",
        "viscous_j",
        "momentum_x",
        "dt_s",
    ];
    common::assert_has_all(header, columns, "history");
}

#[test]
fn explain_lists_switches_slots_and_bytes() {
    let o = brittle().args(["run", "--explain"]).output().unwrap();
    assert!(o.status.success());
    let t = String::from_utf8_lossy(&o.stdout);
    let parts = [
        "material glass",
        "material rock",
        "damage = interaction",
        "temperature [K]",
        "wing_length_0",
        "bytes per particle",
    ];
    common::assert_has_all(&t, parts, "--explain");
    let o = brittle()
        .args([
            "run",
            "--explain",
            "--set",
            "materials.glass.damage=off",
            "--set",
            "materials.glass.heating=false",
        ])
        .output()
        .unwrap();
    let t = String::from_utf8_lossy(&o.stdout);
    assert!(
        t.contains("material glass: damage = off, eos = mie-gruneisen, heating = false"),
        "{t}"
    );
    assert!(t.contains("state: 0 slots"), "{t}");
}

#[test]
fn errors_name_the_key() {
    let o = brittle()
        .args(["run", "--set", "grid.cell_size=abc", "--explain"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("grid.cell_size"), "{e}");
    let o = brittle()
        .args(["run", "/nonexistent/scene.toml"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent/scene.toml"));
    let o = brittle()
        .args(["point", "--material", "granite"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--material granite"));
    let o = brittle()
        .args(["point", "--material", "basalt", "--set", "flaw_densty=1"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&o.stderr).contains("flaw_densty"));
}

#[test]
fn point_writes_json_keys() {
    let dir = common::TempDir::new("point");
    let json = dir.join("p.json");
    let csv = dir.join("c.csv");
    let o = brittle()
        .args([
            "point",
            "--material",
            "basalt",
            "--path",
            "uniaxial-stress",
            "--rate",
            "1",
            "--json",
            json.to_str().unwrap(),
            "--csv",
            csv.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let s = succeeded_json(
        &o,
        &json,
        &[
            "peak_stress_pa",
            "strain_at_peak",
            "damage_at_peak",
            "final_damage",
            "failed",
            "updates",
            "wall_s",
        ],
    );
    // basalt's quasi-static strength is of the order of the paper's 450 MPa
    let peak = s["peak_stress_pa"].as_f64().unwrap();
    assert!(peak > 1e8 && peak < 2e9, "peak {peak}");
    assert!(std::fs::read_to_string(&csv).unwrap().lines().count() > 10);
}

//! The command line: `brittle run` writes VTU/PVD, CSV and the JSON summary with the keys the
//! issue names; `--explain` describes the materials; errors name the flag or key.
#![allow(clippy::needless_range_loop)]

mod common;

use std::path::Path;
use std::process::{Command, Output};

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

/// Runs `brittle ARGS`, asserts that it fails, and returns its stderr.
fn failure_of(args: &[&str]) -> String {
    let o = brittle().args(args).output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!o.status.success(), "{args:?} succeeded: {e}");
    e
}

/// `brittle COMMAND --material basalt`, to which a test adds its arguments.
fn basalt(command: &str) -> Command {
    let mut c = brittle();
    c.args([command, "--material", "basalt"]);
    c
}

/// The error of `brittle COMMAND --material basalt ARGS...`, which must fail.
fn basalt_failure(command: &str, args: &[&str]) -> String {
    failure_of(&[&[command, "--material", "basalt"], args].concat())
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
    // granular flow: the switch and its eight slots
    let o = brittle()
        .args([
            "run",
            "--explain",
            "--set",
            "materials.rock.granular_flow=true",
        ])
        .output()
        .unwrap();
    let t = String::from_utf8_lossy(&o.stdout);
    common::assert_has_all(
        &t,
        [
            "failure = true, granular_flow = false",
            "failure = true, granular_flow = true",
            "state: 33 slots",
            "granular_volume_ratio [-]",
            "granular_bbar_11 [-]",
        ],
        "--explain with granular flow",
    );
}

#[test]
fn errors_name_the_key() {
    let e = failure_of(&["run", "--set", "grid.cell_size=abc", "--explain"]);
    assert!(e.contains("grid.cell_size"), "{e}");
    assert!(failure_of(&["run", "/nonexistent/scene.toml"]).contains("/nonexistent/scene.toml"));
    assert!(failure_of(&["point", "--material", "granite"]).contains("--material granite"));
    assert!(basalt_failure("point", &["--set", "flaw_densty=1"]).contains("flaw_densty"));
}

#[test]
fn point_writes_json_keys() {
    let dir = common::TempDir::new("point");
    let json = dir.join("p.json");
    let csv = dir.join("c.csv");
    let o = basalt("point")
        .args([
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
            "final_deviatoric_stress_pa",
            "final_pressure_pa",
            "wall_s",
        ],
    );
    // basalt's quasi-static strength is of the order of the paper's 450 MPa; compression is
    // negative (tension positive)
    let peak = -s["peak_stress_pa"].as_f64().unwrap();
    assert!(peak > 1e8 && peak < 2e9, "peak {peak}");
    assert!(std::fs::read_to_string(&csv).unwrap().lines().count() > 10);
    // basalt in uniaxial compression at 1/s fails after its peak: a real maximum
    assert_eq!(s["peaked"], serde_json::json!(true));
    // the settings that produced it
    assert_eq!(s["material"], "basalt");
    assert_eq!(s["path"], "uniaxial-stress");
    assert_eq!(s["rate"].as_f64(), Some(1.0));
    assert_eq!(s["max_strain"].as_f64(), Some(0.05));
    assert_eq!(s["strain_increment"].as_f64(), Some(2e-6));
    assert_eq!(s["set"], serde_json::json!([]));
    assert_eq!(s["version"], env!("CARGO_PKG_VERSION"));
    assert!(s["sign_convention"]
        .as_str()
        .unwrap()
        .contains("tension positive"));
}

/// `--path triaxial --confinement P`: the lateral stresses end at −P (JSON
/// `final_pressure_pa` = P + q/3 with q = `final_deviatoric_stress_pa`, the von Mises stress
/// σ22 − σ11 of an axisymmetric state), and bad confinements are refused by name.
#[test]
fn point_triaxial_confinement_and_final_stress_keys() {
    let dir = common::TempDir::new("point-triaxial");
    let json = dir.join("t.json");
    let args = "point --material basalt --path triaxial --confinement 2e8 --max-strain 0.005 \
                --strain-increment 1e-5 --json";
    let o = brittle()
        .args(args.split_whitespace())
        .arg(&json)
        .output()
        .unwrap();
    let s = succeeded_json(
        &o,
        &json,
        &[
            "final_deviatoric_stress_pa",
            "final_pressure_pa",
            "confinement_pa",
        ],
    );
    assert_eq!(s["path"], "triaxial");
    assert_eq!(s["confinement_pa"].as_f64(), Some(2e8));
    let q = s["final_deviatoric_stress_pa"].as_f64().unwrap();
    let p = s["final_pressure_pa"].as_f64().unwrap();
    assert!(q > 1e8, "q {q}");
    assert!((p - (2e8 + q / 3.0)).abs() <= 1e-4 * p, "P {p}, q {q}");
    for (bad, shown) in [("-1", "-1"), ("nan", "NaN"), ("inf", "inf")] {
        let e = failure_of(&[
            "point",
            "--material",
            "basalt",
            "--path",
            "triaxial",
            "--confinement",
            bad,
        ]);
        assert!(
            e.contains("--confinement must be finite and >= 0") && e.contains(shown),
            "{bad}: {e}"
        );
    }
    let e = failure_of(&["point", "--material", "basalt", "--confinement", "1e8"]);
    assert!(e.contains("--path triaxial only"), "{e}");
}

/// Every subcommand's help.
fn help_of(args: &[&str]) -> String {
    let o = brittle().args(args).arg("--help").output().unwrap();
    assert!(o.status.success(), "{args:?} --help failed");
    String::from_utf8(o.stdout).unwrap()
}

const SUBCOMMANDS: [&[&str]; 12] = [
    &["run"],
    &["point"],
    &["calibrate"],
    &["props"],
    &["study"],
    &["effects"],
    &["report"],
    &["report", "accuracy"],
    &["report", "effects"],
    &["report", "impact"],
    &["report", "calibration"],
    &["report", "properties"],
];

#[test]
fn help_has_no_escapes_and_an_example_everywhere() {
    let top = help_of(&[]);
    assert!(!top.contains('\\'), "brittle --help:\n{top}");
    for sub in SUBCOMMANDS {
        let h = help_of(sub);
        assert!(!h.contains('\\'), "{sub:?} --help shows an escape:\n{h}");
        // an example is a line that runs the command itself
        let cmd = format!("brittle {}", sub.join(" "));
        assert!(
            h.contains("Example") && h.lines().any(|l| l.trim_start().starts_with(&cmd)),
            "{sub:?} --help has no example:\n{h}"
        );
    }
    // the units read plainly
    assert!(help_of(&["point"]).contains("Strain rate (1/s)"));
}

#[test]
fn report_commands_write_under_out_by_default() {
    for sub in SUBCOMMANDS
        .iter()
        .filter(|s| matches!(s[0], "study" | "effects") || (s[0] == "report" && s.len() == 2))
    {
        let h = help_of(sub);
        let line = h
            .lines()
            .skip_while(|l| !l.contains("--out <OUT>"))
            .take(3)
            .collect::<Vec<_>>()
            .join(" ");
        assert!(line.contains("[default: out]"), "{sub:?}: {line}");
    }
}

#[test]
fn negative_numbers_are_values() {
    for (command, args) in [
        ("point", &["--rate", "-5"][..]),
        ("calibrate", &["--target-strength", "4.5e8", "--rate", "-5"]),
    ] {
        let e = basalt_failure(command, args);
        assert!(
            e.contains("--rate must be > 0, got -5"),
            "{command} {args:?}: {e}"
        );
    }
    let e = basalt_failure("calibrate", &["--target-strength", "-1"]);
    assert!(e.contains("--target-strength must be > 0, got -1"), "{e}");
}

#[test]
fn numbers_in_messages_are_plain() {
    // a library range error through --set: the bound and the value as written
    let e = basalt_failure("point", &["--set", "fracture_toughness=0"]);
    assert!(e.contains("fracture_toughness must be > 0, got 0"), "{e}");
    let e = basalt_failure("point", &["--set", "kappa2=1e-6", "--set", "kappa1=1e-7"]);
    assert!(e.contains("= 1e-7") || e.contains("got 1e-7"), "{e}");
    assert!(!e.contains("e0"), "{e}");
}

/// The numbers of `text` that follow `before` (each up to the next space).
fn numbers_after(text: &str, before: &str) -> Vec<f64> {
    text.split(before)
        .skip(1)
        .map(|r| r.split_whitespace().next().unwrap().parse().unwrap())
        .collect()
}

#[test]
fn calibrate_refuses_an_unreachable_target_naming_the_range() {
    let e = basalt_failure("calibrate", &["--target-strength", "1"]);
    assert!(e.contains("outside what the flaw density can reach"), "{e}");
    // "from S_weak Pa (flaw_density = ...) to S_strong Pa (flaw_density = ...)"
    let s = [numbers_after(&e, "from "), numbers_after(&e, ") to ")].concat();
    let eta = numbers_after(&e, "flaw_density = ");
    assert_eq!((s.len(), eta.len()), (2, 2), "{e}");
    // the weak end is the dense one, and 1 Pa lies below the whole range, which holds the
    // paper's 450 MPa (basalt, quasi-static)
    assert!(eta[0] > eta[1], "{e}");
    assert!(1.0 < s[0] && s[0] < 450e6 && 450e6 < s[1], "{e}");
}

#[test]
fn calibrate_writes_params_that_point_and_scenes_accept() {
    let dir = common::TempDir::new("calibrate-params");
    let params = dir.join("basalt-450.toml");
    let cj = dir.join("c.json");
    let target = 450e6;
    let o = basalt("calibrate")
        .args(["--target-strength", "450e6"])
        .args(["--write-params", params.to_str().unwrap()])
        .args(["--json", cj.to_str().unwrap()])
        .output()
        .unwrap();
    let c = succeeded_json(&o, &cj, &["flaw_density", "strength_pa", "tolerance"]);
    assert_eq!(c["write_params"], params.to_str().unwrap());
    assert_eq!(c["target_strength_pa"].as_f64(), Some(target));
    assert_eq!(c["version"], env!("CARGO_PKG_VERSION"));
    // every other property as the preset has it, the flaw density calibrated
    let props = |args: &[&str]| -> serde_json::Value {
        let o = brittle()
            .arg("props")
            .args(args)
            .args(["--format", "json"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let (file, preset) = (
        props(&["--file", params.to_str().unwrap()]),
        props(&["--material", "basalt"]),
    );
    let names = preset["property_names"].as_array().unwrap();
    for (i, n) in names.iter().enumerate() {
        let (a, b) = (
            file["props"][i].as_f64().unwrap(),
            preset["props"][i].as_f64().unwrap(),
        );
        if n == "flaw_density" {
            assert_eq!(Some(a), c["flaw_density"].as_f64());
        } else {
            assert_eq!(a, b, "{n}");
        }
    }
    // point --material FILE gives the calibrated strength within the calibration tolerance
    let pj = dir.join("p.json");
    let o = brittle()
        .args(["point", "--material", params.to_str().unwrap(), "--json"])
        .arg(&pj)
        .output()
        .unwrap();
    let p = succeeded_json(&o, &pj, &["peak_stress_pa"]);
    let strength = -p["peak_stress_pa"].as_f64().unwrap();
    let tol = c["tolerance"].as_f64().unwrap();
    assert!(
        (strength / target - 1.0).abs() <= tol,
        "{strength} vs {target}"
    );
    // and a scene's material table takes it as its file
    let scene_file = dir.join("s.toml");
    let rock = format!("file = {:?}", params.to_str().unwrap());
    std::fs::write(
        &scene_file,
        common::ball_on_block(0.1e-6, 500.0, "", &rock, ""),
    )
    .unwrap();
    let o = brittle()
        .args(["run", scene_file.to_str().unwrap(), "--explain"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn point_signs_are_tension_positive_and_peaked_only_at_a_maximum() {
    let dir = common::TempDir::new("point-signs");
    let csv = dir.join("c.csv");
    let o = basalt("point")
        .args(["--max-strain", "0.002", "--csv"])
        .arg(&csv)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert!(lines.next().unwrap().contains("tension positive"), "{text}");
    assert!(lines.next().unwrap().starts_with("time_s,strain,s11_pa"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    // compression along 1 with free sides: negative strain and negative axial stress
    // (about E ε, E = 9KG/(3K + G) = 73 GPa for basalt), lateral stresses held at zero
    let last = rows.last().unwrap();
    assert!((last[1] + 0.002).abs() < 1e-5, "strain {}", last[1]);
    assert!(
        last[2] < -0.9 * 73e9 * 0.002 && last[2] > -1.1 * 73e9 * 0.002,
        "{last:?}"
    );
    for r in &rows {
        assert!(r[1] <= 0.0 && r[2] <= 0.0, "{r:?}");
        assert!(r[3].abs() < 1e-3 * r[2].abs().max(1e6), "{r:?}");
    }
    // hydrostatic compression grows no damage (MODEL_SPEC 17.10): the pressure rises to the
    // end of the path, which is no peak
    let pj = dir.join("h.json");
    let o = basalt("point")
        .args(["--path", "hydrostatic"])
        .args(["--max-strain", "0.005", "--json"])
        .arg(&pj)
        .output()
        .unwrap();
    let h = succeeded_json(&o, &pj, &["peaked", "peak_stress_pa", "strain_at_peak"]);
    assert_eq!(h["peaked"], serde_json::json!(false));
    assert_eq!(h["final_damage"].as_f64(), Some(0.0));
    assert!(h["peak_stress_pa"].as_f64().unwrap() < 0.0);
    assert!((h["strain_at_peak"].as_f64().unwrap() + 0.005).abs() < 1e-5);
}

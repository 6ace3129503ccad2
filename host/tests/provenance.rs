//! What a run folder records about itself: the resolved scene (`scene.toml`), which reruns
//! to the same summary; `version` and `command_line` in summary.json; VTU frames with particle
//! ids, volume, mass, named stress components and the names of the material and body ids;
//! no frames of an earlier run left beside the new series; plain progress lines on stderr
//! when it is not a terminal.

mod common;

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Output;

use common::brittle;

/// Cell size of the test runs \[m\]: the default scene at 6 mm cells, about 4000 particles.
const H: f64 = 0.006;

/// The overrides of the test runs: the default scene, coarse, 2 µs (at these cells the
/// particles of projectile and target, 3 mm apart, touch after about 1.4 µs), frames every
/// 0.5 µs in ASCII.
fn sets() -> Vec<String> {
    vec![
        format!("grid.cell_size={H}"),
        "time.end=2e-6".into(),
        "output.format=ascii".into(),
    ]
}

/// Runs `brittle run` with `args` and the `--set` overrides `sets`; panics with its stderr
/// when it fails.
fn run(args: &[&str], sets: &[String], env: &[(&str, &str)]) -> Output {
    let mut c = brittle();
    c.arg("run").args(args);
    for s in sets {
        c.args(["--set", s]);
    }
    for (k, v) in env {
        c.env(k, v);
    }
    let o = c.output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The keys of summary.json that depend on the machine, the folder or the command rather
/// than on the physics (and `impact.files`, paths in the folder).
const NOT_PHYSICS: [&str; 10] = [
    "wall_s",
    "cpu_s",
    "particle_steps_per_s",
    "particle_steps_per_s_wall",
    "particle_steps_per_cpu_s",
    "timings_s",
    "scene",
    "outputs",
    "command_line",
    "threads",
];

#[test]
fn run_folder_holds_the_resolved_scene_which_reruns_to_the_same_summary() {
    let dir = common::TempDir::new("provenance-rerun");
    let (a, b) = (dir.join("a"), dir.join("b"));
    run(
        &["--out", a.to_str().unwrap(), "--threads", "2", "--quiet"],
        &sets(),
        &[],
    );
    let scene = a.join("scene.toml");
    assert!(scene.is_file(), "no scene.toml in the run folder");
    let sa = read_json(&a.join("summary.json"));
    let version = sa["version"].as_str().unwrap();
    assert!(
        version.starts_with(env!("CARGO_PKG_VERSION")),
        "version {version}"
    );
    // built from a checkout: the commit is named (a source archive has no git to ask)
    let head = std::process::Command::new("git")
        .args(["rev-parse", "--short", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()
        .filter(|h| h.status.success());
    if let Some(h) = head {
        let commit = String::from_utf8_lossy(&h.stdout).trim().to_string();
        assert!(
            version.contains(&format!("(git {commit}")),
            "version {version}, HEAD {commit}"
        );
    }
    let cl = sa["command_line"].as_str().unwrap();
    assert!(cl.starts_with(env!("CARGO_BIN_EXE_brittle")), "{cl}");
    assert!(
        cl.ends_with(&format!(
            "run --out {} --threads 2 --quiet --set grid.cell_size={H} --set time.end=2e-6 --set output.format=ascii",
            a.display()
        )),
        "{cl}"
    );
    // the copy alone, on another thread count (results do not depend on it)
    run(
        &[
            scene.to_str().unwrap(),
            "--out",
            b.to_str().unwrap(),
            "--threads",
            "1",
            "--quiet",
        ],
        &[],
        &[],
    );
    let sb = read_json(&b.join("summary.json"));
    let physics = |s: &serde_json::Value| {
        let mut m = s.as_object().unwrap().clone();
        for k in NOT_PHYSICS {
            assert!(m.remove(k).is_some(), "summary lacks {k}");
        }
        // the paths of the impact measurements' files
        let impact = m["impact"].as_object_mut().unwrap();
        assert!(impact.remove("files").is_some());
        m
    };
    let (pa, pb) = (physics(&sa), physics(&sb));
    assert!(pa["steps"].as_u64().unwrap() > 10);
    assert!(
        pa["max_damage"].as_f64().unwrap() > 0.0,
        "the impact happened"
    );
    for (k, v) in &pa {
        assert_eq!(Some(v), pb.get(k), "summary key {k} differs on the rerun");
    }
    assert_eq!(pa.len(), pb.len());
    // the rerun resolves to the same scene
    let body = |p: &Path| {
        let t = std::fs::read_to_string(p.join("scene.toml")).unwrap();
        t[t.find("\n\n").unwrap()..].to_string()
    };
    assert_eq!(body(&a), body(&b));
}

/// One ASCII data array of a VTU file: its start tag and its values.
struct Array {
    tag: String,
    values: Vec<f64>,
}

/// The data arrays of an ASCII VTU file by name.
fn arrays(vtu: &str) -> BTreeMap<String, Array> {
    let mut out = BTreeMap::new();
    let mut rest = vtu;
    while let Some(i) = rest.find("<DataArray ") {
        let tag_end = i + rest[i..].find('>').unwrap();
        let tag = &rest[i..=tag_end];
        let body_end = tag_end + rest[tag_end..].find("</DataArray>").unwrap();
        let values = rest[tag_end + 1..body_end]
            .split_whitespace()
            .map(|x| x.parse().unwrap())
            .collect();
        let name = tag
            .split("Name=\"")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap();
        out.insert(
            name.to_string(),
            Array {
                tag: tag.to_string(),
                values,
            },
        );
        rest = &rest[body_end..];
    }
    out
}

/// Asserts that the rows of the frame `frame` (`what` in messages) are particles of the first
/// frame `first`, followed by their ids: the ids increase, and every row keeps the material,
/// body and mass of its id.
fn assert_rows_follow_ids(
    frame: &BTreeMap<String, Array>,
    first: &BTreeMap<String, Array>,
    what: &str,
) {
    let id = &frame["id"].values;
    assert!(
        id.windows(2).all(|w| w[0] < w[1]),
        "{what}: ids not increasing"
    );
    for (row, &i) in id.iter().enumerate() {
        let i = i as usize;
        for name in ["material", "body", "mass"] {
            assert_eq!(
                frame[name].values[row], first[name].values[i],
                "{what} id {i} {name}"
            );
        }
    }
}

/// (time, file) of each frame of a PVD series.
fn pvd_frames(pvd: &str) -> Vec<(f64, String)> {
    pvd.lines()
        .filter(|l| l.contains("<DataSet"))
        .map(|l| {
            let attr = |a: &str| {
                l.split(&format!("{a}=\""))
                    .nth(1)
                    .unwrap()
                    .split('"')
                    .next()
                    .unwrap()
                    .to_string()
            };
            (attr("timestep").parse().unwrap(), attr("file"))
        })
        .collect()
}

#[test]
fn vtu_frames_carry_ids_volume_mass_named_stress_and_id_names() {
    let dir = common::TempDir::new("provenance-vtu");
    let out = dir.join("out");
    run(&["--out", out.to_str().unwrap(), "--quiet"], &sets(), &[]);
    let frames = pvd_frames(&std::fs::read_to_string(out.join("particles.pvd")).unwrap());
    assert_eq!(frames.len(), 5, "frames at 0, 0.5, 1, 1.5 and 2 µs");
    let read = |f: &str| arrays(&std::fs::read_to_string(out.join(f)).unwrap());
    let first = read(&frames[0].1);
    // the names of the ids: materials in name order, bodies in scene order
    for (name, id) in [
        ("material:glass", 0.0),
        ("material:rock", 1.0),
        ("body:target-glass", 0.0),
        ("body:target-basalt", 1.0),
        ("body:projectile", 2.0),
    ] {
        assert_eq!(first[name].values, [id], "{name}");
    }
    let stress = &first["stress"].tag;
    assert!(stress.contains("NumberOfComponents=\"6\""), "{stress}");
    for (k, c) in [
        "sigma_xx", "sigma_yy", "sigma_zz", "sigma_xy", "sigma_yz", "sigma_xz",
    ]
    .iter()
    .enumerate()
    {
        assert!(
            stress.contains(&format!("ComponentName{k}=\"{c}\"")),
            "{stress}"
        );
    }
    // seeded: ids 0..n, volume h^3/ppc (8 per cell), mass rho0 V with rho0 of paper Table 1
    let n = first["id"].values.len();
    let ids: Vec<f64> = (0..n).map(|i| i as f64).collect();
    assert_eq!(first["id"].values, ids);
    let v0 = (H / 2.0).powi(3);
    let mut per_material = [0usize; 2];
    for p in 0..n {
        assert!((first["volume"].values[p] / v0 - 1.0).abs() < 1e-12);
        let m = first["material"].values[p] as usize;
        let rho0 = [2230.0, 2874.0][m];
        per_material[m] += 1;
        assert!((first["mass"].values[p] / (rho0 * v0) - 1.0).abs() < 1e-12);
    }
    assert!(per_material.iter().all(|&k| k > 0), "{per_material:?}");
    let mut compressed = false;
    for (k, (t, file)) in frames.iter().enumerate() {
        let a = read(file);
        // the frame's time: the PVD's, in its FieldData too, the first step at or past the
        // requested output time k * 0.5 µs
        assert_eq!(a["TimeValue"].values, [*t], "{file}");
        assert!(*t >= k as f64 * 0.5e-6 * (1.0 - 1e-9), "{file} at {t}");
        // rows follow their particle: every id keeps its material, body and mass
        assert_rows_follow_ids(&a, &first, file);
        compressed |= a["volume"].values.iter().any(|&v| v < v0 * (1.0 - 1e-3));
    }
    assert!(
        compressed,
        "the impact compresses some particle: volume follows det F"
    );
}

#[test]
fn a_run_removes_the_frames_an_earlier_run_left() {
    let dir = common::TempDir::new("provenance-stale");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    for f in [
        "particles_00042.vtu",
        "particles.pvd",
        "notes.txt",
        "particles_final.vtu",
    ] {
        std::fs::write(out.join(f), "earlier").unwrap();
    }
    run(&["--out", out.to_str().unwrap(), "--quiet"], &sets(), &[]);
    let mut on_disk: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("particles_") && n.ends_with(".vtu"))
        .collect();
    on_disk.sort();
    let pvd = std::fs::read_to_string(out.join("particles.pvd")).unwrap();
    let mut listed: Vec<String> = pvd_frames(&pvd).into_iter().map(|(_, f)| f).collect();
    // what is not a frame of the series stays
    listed.push("particles_final.vtu".into());
    listed.sort();
    assert_eq!(on_disk, listed);
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "earlier"
    );
}

#[test]
fn progress_lines_go_to_stderr_without_a_terminal() {
    let dir = common::TempDir::new("provenance-progress");
    let out = dir.join("out");
    // a line at every step (interval 0) and one at the end; stderr is a pipe here
    let o = run(
        &["--out", out.to_str().unwrap()],
        &sets(),
        &[("BRITTLE_PROGRESS_EVERY_S", "0")],
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    let lines: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("progress: "))
        .collect();
    let steps = read_json(&out.join("summary.json"))["steps"]
        .as_u64()
        .unwrap();
    assert_eq!(lines.len() as u64, steps + 1, "{stderr}");
    let last = lines.last().unwrap();
    for part in [
        "t 2.0000/2.0000 us",
        &format!("step {steps} "),
        "dt ",
        "particle-steps/s",
        "eta 0 s",
    ] {
        assert!(last.contains(part), "last line lacks `{part}`: {last}");
    }
    // --quiet: none
    let o = run(&["--out", out.to_str().unwrap(), "--quiet"], &sets(), &[]);
    assert!(!String::from_utf8_lossy(&o.stderr).contains("progress: "));
}

#[test]
fn ids_follow_their_particles_when_some_leave_the_grid() {
    // two bonded bars (glass behind rock) moving +x at 2 km/s through the free face x_max:
    // over 1.2 µs the rock's 2 mm leave the 4 mm grid, the glass stays
    let h = 0.001;
    let v = "velocity = [2000.0, 0.0, 0.0]\nfield = \"bar\"";
    let scene = format!(
        "{}[boundary]\ny_min = \"symmetric\"\ny_max = \"symmetric\"\nz_min = \"symmetric\"\nz_max = \"symmetric\"\n[time]\nend = 1.2e-6\n[output]\nevery = 0.4e-6\nformat = \"ascii\"\n{}{}{}{}{}",
        common::grid([0.0; 3], [0.004, h, h], h),
        common::NO_VISCOSITY,
        common::elastic("glass", "pyrex"),
        common::elastic("rock", "basalt"),
        common::cuboid("back", "glass", [0.0; 3], [0.002, h, h], v),
        common::cuboid("front", "rock", [0.002, 0.0, 0.0], [0.004, h, h], v),
    );
    let dir = common::TempDir::new("provenance-ids");
    let (file, out) = (dir.join("bars.toml"), dir.join("out"));
    std::fs::write(&file, scene).unwrap();
    run(
        &[
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
        &[],
        &[],
    );
    let frames = pvd_frames(&std::fs::read_to_string(out.join("particles.pvd")).unwrap());
    let read = |f: &str| arrays(&std::fs::read_to_string(out.join(f)).unwrap());
    let first = read(&frames[0].1);
    let last = read(&frames.last().unwrap().1);
    let (n0, n) = (first["id"].values.len(), last["id"].values.len());
    let left = read_json(&out.join("summary.json"))["left_grid_particles"]
        .as_u64()
        .unwrap() as usize;
    assert!(
        left > 0 && n == n0 - left,
        "{n0} seeded, {n} in the last frame, {left} left"
    );
    assert_rows_follow_ids(&last, &first, "last frame");
    let id = &last["id"].values;
    for (row, &i) in id.iter().enumerate() {
        let i = i as usize;
        // the row is the particle seeded as id i: it is where that one went, 2 km/s x 1.2 µs
        // = 2.4 mm on (the bars fly free, unstressed)
        let dx = last["position"].values[3 * row] - first["position"].values[3 * i];
        assert!((dx - 2.4e-3).abs() < 1e-6, "id {i} moved {dx} m");
    }
    // the glass (material 0) stays: its ids are all there
    let glass = (0..n0)
        .filter(|&i| first["material"].values[i] == 0.0)
        .count();
    let kept = (0..n)
        .filter(|&r| last["material"].values[r] == 0.0)
        .count();
    assert_eq!(glass, kept);
}

//! `brittle effects` on a very coarse, very short default scene: the report has a
//! row for every combination in each section, the state bytes follow the switches, damage
//! off damages nothing, and the shortcut runs give identical histories.

use std::process::Command;

#[test]
fn effects_report_covers_every_combination() {
    let dir = std::env::temp_dir().join(format!("brittle-effects-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_brittle"))
        .args([
            "effects",
            "--out",
            dir.to_str().unwrap(),
            "--end",
            "0.2e-6",
            "--set",
            "grid.cell_size=0.004",
            "--threads",
            "2",
            "--point-updates",
            "300",
            "--point-repeats",
            "2",
            "--shortcut-repeats",
            "1",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(dir.join("effects.md")).unwrap();
    for h in ["## (a)", "## (b)", "## (c)", "## (d)", "2 worker thread(s)"] {
        assert!(md.contains(h), "effects.md lacks {h}");
    }
    let rows = |label: &str| {
        md.lines()
            .filter(|l| l.starts_with(&format!("| {label} |")))
            .count()
    };
    for c in brittle_reports::effects::COMBOS {
        // combination table, (a), two materials in (b), the two tables of (c)
        assert_eq!(rows(c.label), 6, "rows of {}:\n{md}", c.label);
    }
    assert!(md.contains("identical: **yes**"), "{md}");
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("effects.json")).unwrap()).unwrap();
    let runs = j["runs"].as_array().unwrap();
    assert_eq!(runs.len(), brittle_reports::effects::COMBOS.len() + 1);
    let run = |label: &str| {
        runs.iter()
            .find(|r| r["combination"] == label && r["shortcuts"] == true)
            .unwrap()
    };
    let state = |label: &str| -> Vec<u64> {
        run(label)["bytes_per_particle"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| b["state"].as_u64().unwrap())
            .collect()
    };
    // temperature only without damage; nothing at all with everything off
    assert_eq!(state("damage-off"), vec![8, 8]);
    assert_eq!(state("all-off"), vec![0, 0]);
    assert!(state("heating-off")[0] + 8 == state("default")[0]);
    // granular flow adds its eight slots (b̄_e, J_GP, γ_GP) to every damaged material
    for (g, d) in state("granular-on").iter().zip(state("default")) {
        assert_eq!(*g, d + 64);
    }
    // flaw sampling adds the volume and two slots per bin (20 bins)
    assert_eq!(state("flaw-sampling")[0], state("default")[0] + 8 * 41);
    for label in ["damage-off", "all-off"] {
        let s = &run(label)["summary"];
        assert_eq!(s["max_damage"].as_f64().unwrap(), 0.0);
        assert_eq!(s["failed_particles"].as_u64().unwrap(), 0);
    }
    // the built-in scene gets impact measurements; no failure, no failed zone (the crater, an
    // open hole, needs no failure, only material pushed away)
    // the crater (an open hole) can be no deeper than the projectile has travelled since it
    // touched, V (t_end − t_impact), plus one cell for the column measurement (it need not be
    // positive this early: 0 is a valid depth)
    let key = |label: &str, k: &str| run(label)["summary"][k].as_f64().unwrap();
    let scene = brittle_core::input::scene::load_default(&["grid.cell_size=0.004".to_string()])
        .expect("default scene");
    let geometry = &scene.impact.as_ref().expect("[impact]").geometry;
    let speed = scene.bodies[2]
        .velocity
        .iter()
        .map(|v| v * v)
        .sum::<f64>()
        .sqrt();
    let reach = speed * (0.2e-6 - geometry.t_impact).max(0.0) + 0.004;
    for label in ["default", "damage-off", "failure-off"] {
        let depth = key(label, "crater_depth_m");
        assert!(
            (0.0..=reach).contains(&depth),
            "{label}: crater depth {depth} m outside [0, {reach}] m"
        );
    }
    for k in ["failed_zone_depth_basalt_m", "failed_zone_depth_glass_m"] {
        assert_eq!(key("damage-off", k), 0.0);
        assert_eq!(key("failure-off", k), 0.0);
    }
    assert_eq!(
        run("failure-off")["summary"]["impact"]["failed_zone_particles"].as_u64(),
        Some(0)
    );
    for p in j["points"].as_array().unwrap() {
        let cpu = p["median_thread_cpu_per_update_s"].as_f64().unwrap();
        assert!(cpu > 0.0 && cpu.is_finite(), "{p}");
    }
    let off = runs.iter().find(|r| r["shortcuts"] == false).unwrap();
    assert_eq!(off["summary"]["exact_shortcuts"], false);
    assert_eq!(run("default")["summary"]["exact_shortcuts"], true);
    std::fs::remove_dir_all(&dir).ok();
}

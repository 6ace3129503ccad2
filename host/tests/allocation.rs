//! The host pays only for the physics a scene asks for: the optional per-particle
//! arrays exist only when the scene's options need them, the VTU frames carry temperature,
//! damage and viscosity only when some material or option has them, `--explain` reports the
//! bytes the run allocates, and switching the library's exact shortcuts off changes nothing.

mod common;

use std::path::Path;

use brittle::cli::explain;
use brittle_core::input::scene::load;
use brittle_core::input::Simulation;
use brittle_core::output::write_vtu;

/// A small impact: a glass ball on a rock block. `{glass}`, `{rock}` and `{extra}` are filled
/// in by the tests.
const SCENE: &str = r#"
[grid]
min = [0.0, 0.0, 0.0]
max = [0.004, 0.004, 0.008]
cell_size = 0.001
[boundary]
x_min = "symmetric"
[time]
end = 0.6e-6
{extra}
[materials.glass]
preset = "pyrex"
{glass}
[materials.rock]
preset = "basalt"
{rock}
[[bodies]]
name = "block"
material = "rock"
shape = "box"
min = [0.0, 0.0, 0.0]
max = [0.004, 0.004, 0.004]
[[bodies]]
name = "ball"
material = "glass"
shape = "sphere"
center = [0.0, 0.002, 0.0055]
radius = 0.0012
velocity = [0.0, 0.0, -2000.0]
"#;

fn scene_text(glass: &str, rock: &str, extra: &str) -> String {
    SCENE
        .replace("{glass}", glass)
        .replace("{rock}", rock)
        .replace("{extra}", extra)
}

fn build(glass: &str, rock: &str, extra: &str) -> Simulation {
    let scene = load(&scene_text(glass, rock, extra), "test", Path::new("."), &[]).unwrap();
    Simulation::new(scene).unwrap()
}

fn vtu_text(sim: &Simulation, tag: &str) -> String {
    let path = std::env::temp_dir().join(format!("brittle-alloc-{}-{tag}.vtu", std::process::id()));
    write_vtu(&path, sim, false).unwrap();
    let t = std::fs::read_to_string(&path).unwrap();
    std::fs::remove_file(&path).ok();
    t
}

const VISCOSITY_OFF: &str = "[viscosity]\nenabled = false";
const MUSL_XPIC: &str = "[solver]\nscheme = \"musl\"\npic_fraction = 0.1\nxpic = true";

#[test]
fn optional_arrays_follow_the_scene() {
    let lean = build("", "", VISCOSITY_OFF);
    let p = &lean.particles;
    assert!(p.q.is_empty() && p.q_work.is_empty(), "viscosity off: no q");
    assert!(p.dx.is_empty(), "USL: no step displacement");
    assert!(p.u.is_empty(), "no XPIC: no projected velocity");
    assert!(lean.xnodes.is_none());

    let full = build("", "", MUSL_XPIC);
    let n = full.particles.len();
    assert_eq!(full.particles.q.len(), n);
    assert_eq!(full.particles.q_work.len(), n);
    assert_eq!(full.particles.dx.len(), n);
    assert_eq!(full.particles.u.len(), n);
    // q, q_work (f64 each), dx and u ([f64; 3] each)
    assert_eq!(
        full.particles.host_bytes_per_particle() - lean.particles.host_bytes_per_particle(),
        8 + 8 + 24 + 24
    );

    // both step and stay finite; the lean one books no viscous work
    for mut sim in [lean, full] {
        common::advance(&mut sim, 0.15e-6);
        assert!(sim.steps > 0);
        assert!(sim.balance.total().is_finite());
        if sim.particles.q.is_empty() {
            assert_eq!(sim.balance.viscous, 0.0);
        } else {
            assert!(
                sim.balance.viscous > 0.0,
                "the impact compresses: q does work"
            );
        }
    }
}

#[test]
fn outputs_only_what_some_material_has() {
    // no material heats or damages, viscosity off
    let off = "damage = \"off\"\nheating = false";
    let mut sim = build(off, off, VISCOSITY_OFF);
    common::advance(&mut sim, 0.05e-6);
    let t = vtu_text(&sim, "off");
    for name in ["temperature", "damage", "failed", "viscosity"] {
        assert!(!t.contains(&format!("Name=\"{name}\"")), "VTU has {name}");
    }
    for name in ["velocity", "stress", "pressure", "material", "body"] {
        assert!(t.contains(&format!("Name=\"{name}\"")), "VTU lacks {name}");
    }
    // one material heats (rock), one damages (glass), viscosity on
    let mut sim = build("heating = false", "damage = \"off\"", "");
    common::advance(&mut sim, 0.05e-6);
    let t = vtu_text(&sim, "on");
    for name in ["temperature", "damage", "failed", "viscosity"] {
        assert!(t.contains(&format!("Name=\"{name}\"")), "VTU lacks {name}");
    }
}

/// The `bytes per particle: N (...)` value of each material in `--explain` order.
fn explained_bytes(text: &str) -> Vec<usize> {
    text.lines()
        .filter_map(|l| l.trim().strip_prefix("bytes per particle: "))
        .map(|r| r.split_whitespace().next().unwrap().parse().unwrap())
        .collect()
}

#[test]
fn explain_reports_the_allocated_bytes() {
    let text = scene_text("heating = false", "", VISCOSITY_OFF);
    let scene = load(&text, "test", Path::new("."), &[]).unwrap();
    let e = explain(&scene).unwrap();
    let sim = Simulation::new(scene).unwrap();
    let host = sim.particles.host_bytes_per_particle();
    assert!(
        e.contains(&format!("host arrays: {host} bytes per particle")),
        "{e}"
    );
    assert!(e.contains("optional arrays allocated: none"), "{e}");
    // glass (no heating) holds one slot fewer in its state and in its retry copy than rock
    let b = explained_bytes(&e);
    assert_eq!(b.len(), 2, "{e}");
    assert_eq!(b[1] - b[0], 8 + 8, "{e}");
    let glass = &sim.materials[0];
    assert!(glass.layout().temperature.is_none());
    assert_eq!(
        b[0],
        host + 8 * glass.state_len() + 8 * glass.state_len() + 48,
        "{e}"
    );
    // the viscosity adds its two arrays to every material's bytes
    let with_q = load(
        &scene_text("heating = false", "", ""),
        "test",
        Path::new("."),
        &[],
    )
    .unwrap();
    let b2 = explained_bytes(&explain(&with_q).unwrap());
    assert_eq!(b2[0] - b[0], 16);
    assert_eq!(b2[1] - b[1], 16);
}

#[test]
fn no_shortcuts_changes_nothing() {
    let mut on = build("", "", "");
    let mut off = build("", "", "");
    off.set_exact_shortcuts(false);
    assert!(on.exact_shortcuts && !off.exact_shortcuts);
    for _ in 0..40 {
        if on.done() {
            break;
        }
        on.step().unwrap();
        off.step().unwrap();
    }
    assert!(on.balance.max_damage > 0.0, "the impact must damage");
    assert_eq!(on.particles.stress, off.particles.stress);
    assert_eq!(on.particles.x, off.particles.x);
    for (a, b) in on.particles.blocks.iter().zip(&off.particles.blocks) {
        assert_eq!(a.state, b.state);
    }
    assert_eq!(on.balance.total(), off.balance.total());
}

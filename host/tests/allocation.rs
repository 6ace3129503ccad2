//! The host pays only for the physics a scene asks for: the optional per-particle
//! arrays exist only when the scene's options need them, the VTU frames carry temperature,
//! damage and viscosity only when some material or option has them, `--explain` reports the
//! bytes the run allocates, and switching the library's exact shortcuts off changes nothing.

mod common;

use brittle::cli::explain;
use brittle_core::input::Simulation;
use brittle_core::output::write_vtu;

/// The impact of `common::ball_on_block` at 2 km/s over 0.6 µs; `glass`, `rock` and `extra`
/// are filled in by the tests.
fn scene_text(glass: &str, rock: &str, extra: &str) -> String {
    common::ball_on_block(0.6e-6, 2000.0, glass, rock, extra)
}

fn build(glass: &str, rock: &str, extra: &str) -> Simulation {
    common::sim(&scene_text(glass, rock, extra))
}

fn vtu_text(sim: &Simulation, tag: &str) -> String {
    let dir = common::TempDir::new(&format!("alloc-{tag}"));
    let path = dir.join("particles.vtu");
    write_vtu(&path, sim, false).unwrap();
    std::fs::read_to_string(&path).unwrap()
}

const MUSL_XPIC: &str = "[solver]\nscheme = \"musl\"\npic_fraction = 0.1\nxpic = true";

#[test]
fn optional_arrays_follow_the_scene() {
    let lean = build("", "", common::NO_VISCOSITY);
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
            assert_eq!(sim.balance.flows.viscous, 0.0);
        } else {
            assert!(
                sim.balance.flows.viscous > 0.0,
                "the impact compresses: q does work"
            );
        }
    }
}

#[test]
fn outputs_only_what_some_material_has() {
    // no material heats or damages, viscosity off
    let off = "damage = \"off\"\nheating = false";
    let mut sim = build(off, off, common::NO_VISCOSITY);
    common::advance(&mut sim, 0.05e-6);
    let t = vtu_text(&sim, "off");
    for name in common::vtu_arrays(&common::VTU_OPTIONAL) {
        assert!(!t.contains(&name), "VTU has {name}");
    }
    common::assert_has_all(&t, common::vtu_arrays(&common::VTU_ALWAYS), "VTU");
    // one material heats (rock), one damages (glass), viscosity on
    let mut sim = build("heating = false", "damage = \"off\"", "");
    common::advance(&mut sim, 0.05e-6);
    let t = vtu_text(&sim, "on");
    common::assert_has_all(&t, common::vtu_arrays(&common::VTU_OPTIONAL), "VTU");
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
    let scene = common::scene(&scene_text("heating = false", "", common::NO_VISCOSITY));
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
    let with_q = common::scene(&scene_text("heating = false", "", ""));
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

//! The scene schema (`brittle_core::input::schema`, behind docs/scene.md) is the parser's: each
//! table's unknown-key error lists exactly the schema's keys of that table, every key's
//! example value is accepted, every stated default is what the parser uses without the key,
//! and a material table accepts every library property by name.

use std::collections::BTreeSet;
use std::path::Path;

use brittle_core::input::scene::{load, Scene};
use brittle_core::input::schema::{keys_of, KeyDefault, PROPERTY_KEY, SCENE_KEYS, SCENE_TABLES};
use tonge_ramesh::params::PropKind;
use tonge_ramesh::{Params, PROPERTIES};

mod common;

/// A scene that gives only the required keys (every other key at its default): a basalt
/// block and a Pyrex sphere above it, with an `[impact]` table naming only the basalt.
fn minimal() -> String {
    format!(
        "{}{}{}{}[[bodies]]\nmaterial = \"rock\"\nshape = \"box\"\nmin = [0.0, 0.0, 0.0]\nmax = [0.004, 0.004, 0.004]\n{}[impact]\nbasalt = \"rock\"\n",
        common::grid([0.0; 3], [0.004, 0.004, 0.008], 0.001),
        common::end_time(1e-6),
        common::preset("rock", "basalt"),
        common::preset("glass", "pyrex"),
        common::sphere("projectile", "glass", [0.002, 0.002, 0.0055], 0.0012, [0.0, 0.0, -500.0]),
    )
}
fn scene(sets: &[String]) -> Result<Scene, String> {
    load(&minimal(), "minimal scene", Path::new("."), sets)
}

/// The minimal scene with one `--set`.
fn scene_with(set: &str) -> Result<Scene, String> {
    scene(&[set.to_string()])
}

/// A schema path made concrete for `--set`: body 0, material `rock`.
fn concrete(path: &str) -> String {
    path.replace("bodies.N.", "bodies.0.")
        .replace("materials.NAME.", "materials.rock.")
}

/// The names listed after the last "expected" of an unknown-key message.
fn listed(message: &str) -> BTreeSet<String> {
    let tail = message.rsplit("expected").next().unwrap_or("");
    tail.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .filter(|w| !w.is_empty() && !["one", "of", "or"].contains(w))
        .map(str::to_string)
        .collect()
}

#[test]
fn each_tables_unknown_key_error_lists_exactly_the_schemas_keys() {
    let top: BTreeSet<String> = SCENE_TABLES
        .iter()
        .map(|t| t.path.split('.').next().unwrap().to_string())
        .collect();
    let err = scene(&["zz_unknown=1".into()]).unwrap_err();
    assert_eq!(listed(&err), top, "top level: {err}");
    for t in SCENE_TABLES {
        if t.path == "materials.NAME" {
            continue; // its keys are the properties: see every_library_property_...
        }
        let set = format!(
            "{}.zz_unknown=1",
            concrete(&format!("{}.", t.path)).trim_end_matches('.')
        );
        let err = scene_with(&set).expect_err(&set);
        assert!(err.contains("zz_unknown"), "{set}: {err}");
        let schema: BTreeSet<String> = keys_of(t.path).map(|k| k.name().to_string()).collect();
        assert_eq!(listed(&err), schema, "table {}: {err}", t.header);
    }
}

#[test]
fn every_keys_example_is_accepted_as_its_type() {
    for k in SCENE_KEYS.iter().filter(|k| k.path != PROPERTY_KEY) {
        let set = format!("{}={}", concrete(k.path), k.example);
        if let Err(e) = scene_with(&set) {
            // a shape key on the wrong shape, or a file that is not there, is reported as such
            for bad in ["unknown field", "unknown key", "invalid type", "must be a"] {
                assert!(!e.contains(bad), "--set {set}: {e}");
            }
        }
    }
    // the keys of a box by centre and size, and of a half-box, on body 0
    let corners = "min = [0.0, 0.0, 0.0]\nmax = [0.004, 0.004, 0.004]\n";
    let minimal = minimal();
    assert!(minimal.contains(corners));
    let centred = minimal.replace(
        corners,
        "center = [0.002, 0.002, 0.002]\nsize = [0.004, 0.004, 0.004]\n",
    );
    let s = load(&centred, "box", Path::new("."), &[]).expect("box of center and size");
    assert_eq!(s.bodies[0].geometry.bounds(), ([0.0; 3], [0.004; 3]));
    let half = [
        "bodies.0.shape=\"half-box\"".to_string(),
        "bodies.0.keep=\"-z\"".into(),
    ];
    let s = load(&centred, "half-box", Path::new("."), &half).expect("half-box");
    assert_eq!(
        s.bodies[0].geometry.bounds(),
        ([0.0; 3], [0.004, 0.004, 0.002])
    );
}

/// The scene's Debug text with the explicitly-set property lists cleared (setting a property
/// to its preset value records it as set, which changes nothing else) and without the
/// resolved text (it records what was given, `--set` overrides and material keys included;
/// that it loads back to the same scene is tested in provenance.rs and scene.rs).
fn normalized(mut s: Scene) -> String {
    for m in &mut s.materials {
        m.spec.explicit.clear();
    }
    s.resolved.clear();
    format!("{s:?}")
}

#[test]
fn every_stated_default_is_the_parsers() {
    let base = normalized(scene(&[]).expect("minimal scene"));
    let mut checked = 0;
    for k in SCENE_KEYS {
        if let KeyDefault::Value(v) = k.default {
            let set = format!("{}={v}", concrete(k.path));
            let with = normalized(scene_with(&set).unwrap_or_else(|e| panic!("{set}: {e}")));
            assert!(
                with == base,
                "--set {set} changes the scene: the default is not {v}"
            );
            checked += 1;
        }
    }
    assert!(checked >= 30, "only {checked} defaults checked");
}

#[test]
fn every_library_property_is_accepted_by_name_in_a_material_table() {
    let basalt = Params::preset("basalt").unwrap();
    for (i, p) in PROPERTIES.iter().enumerate() {
        // the preset value is admissible; a distinct admissible value where there is room
        let value = basalt.get(i);
        let set = format!("materials.rock.{}={value:e}", p.name);
        let s = scene_with(&set).unwrap_or_else(|e| panic!("--set {set}: {e}"));
        let rock = s.materials.iter().find(|m| m.name == "rock").unwrap();
        assert_eq!(rock.spec.params.get(i), value, "{set}");
        assert!(rock.spec.explicit.iter().any(|n| n == p.name), "{set}");
        if p.kind == PropKind::Flag {
            let set = format!("materials.rock.{}=false", p.name);
            let s = scene_with(&set).unwrap_or_else(|e| panic!("--set {set}: {e}"));
            let rock = s.materials.iter().find(|m| m.name == "rock").unwrap();
            assert_eq!(rock.spec.params.get(i), 0.0, "{set}");
        }
    }
    // the unknown-key error names the table's own keys and every property
    let err = scene_with("materials.rock.no_such_property=1").unwrap_err();
    let own = keys_of("materials.NAME").filter(|k| k.path != PROPERTY_KEY);
    for name in own
        .map(|k| k.name())
        .chain(PROPERTIES.iter().map(|p| p.name))
    {
        assert!(err.contains(name), "the error lacks {name}: {err}");
    }
    // and the table's own keys other than the properties are exactly these
    let accepted: Vec<&str> = keys_of("materials.NAME")
        .filter(|k| k.path != PROPERTY_KEY)
        .map(|k| k.name())
        .collect();
    assert_eq!(accepted, ["preset", "file", "damage", "eos"]);
}

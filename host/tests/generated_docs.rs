//! The committed reports that are cheap to regenerate are current: `brittle report
//! properties` writes exactly docs/properties.md and `brittle report scene` exactly
//! docs/scene.md (the C API tables of docs/c-api.md are checked by the library's
//! tests/c_api_doc.rs).

mod common;

use common::{brittle, TempDir};

#[test]
fn properties_doc_is_current() {
    let dir = TempDir::new("properties-doc");
    let out = dir.join("docs");
    let status = brittle()
        .args(["report", "properties", "--out"])
        .arg(&out)
        .output()
        .expect("run brittle");
    assert!(
        status.status.success(),
        "brittle report properties failed: {}",
        String::from_utf8_lossy(&status.stderr)
    );
    let fresh = std::fs::read_to_string(out.join("properties.md")).unwrap();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let committed = std::fs::read_to_string(root.join("docs/properties.md")).unwrap();
    assert!(
        fresh == committed,
        "docs/properties.md is stale: regenerate it with `brittle report properties --out docs`"
    );
}

#[test]
fn scene_doc_is_current() {
    let dir = TempDir::new("scene-doc");
    let out = dir.join("docs");
    let status = brittle()
        .args(["report", "scene", "--out"])
        .arg(&out)
        .output()
        .expect("run brittle");
    assert!(
        status.status.success(),
        "brittle report scene failed: {}",
        String::from_utf8_lossy(&status.stderr)
    );
    let fresh = std::fs::read_to_string(out.join("scene.md")).unwrap();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let committed = std::fs::read_to_string(root.join("docs/scene.md")).unwrap();
    assert!(
        fresh == committed,
        "docs/scene.md is stale: regenerate it with `brittle report scene --out docs`"
    );
    // every key of the schema is documented on its own row
    for k in brittle_core::input::schema::SCENE_KEYS {
        let row = format!("| `{}` |", k.path);
        assert!(committed.contains(&row), "docs/scene.md lacks {}", k.path);
    }
}

//! The committed reports that are cheap to regenerate are current: `brittle report
//! properties` writes exactly docs/properties.md and `brittle report scene` exactly
//! docs/scene.md (the C API tables of docs/c-api.md are checked by the library's
//! tests/c_api_doc.rs).

mod common;

use common::{brittle, TempDir};

/// Asserts that `brittle report {report} --out DIR` writes `{report}.md` exactly as committed
/// under docs/; returns the committed text.
fn assert_current(report: &str) -> String {
    let dir = TempDir::new(&format!("{report}-doc"));
    let out = dir.join("docs");
    let status = brittle()
        .args(["report", report, "--out"])
        .arg(&out)
        .output()
        .expect("run brittle");
    assert!(
        status.status.success(),
        "brittle report {report} failed: {}",
        String::from_utf8_lossy(&status.stderr)
    );
    let file = format!("{report}.md");
    let fresh = std::fs::read_to_string(out.join(&file)).unwrap();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let committed = std::fs::read_to_string(root.join("docs").join(&file)).unwrap();
    assert!(
        fresh == committed,
        "docs/{file} is stale: regenerate it with `brittle report {report} --out docs`"
    );
    committed
}

#[test]
fn properties_doc_is_current() {
    assert_current("properties");
}

#[test]
fn scene_doc_is_current() {
    let committed = assert_current("scene");
    // every key of the schema is documented on its own row
    for k in brittle_core::input::schema::SCENE_KEYS {
        let row = format!("| `{}` |", k.path);
        assert!(committed.contains(&row), "docs/scene.md lacks {}", k.path);
    }
}

//! The host's layers (see `host/README.md`): the solver (`brittle-core/src/solver`) imports
//! only the library, itself and general-purpose crates (serde's derives included: a type the
//! outputs serialise may live in the solver, no data format may); scene input and run outputs never
//! import the impact measurements; the reports sit in their own crate, which `brittle-core`
//! does not depend on (a crate boundary: Cargo forbids the cycle).

use std::path::{Path, PathBuf};

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// Lines of the files under `dir` (relative to `host/core/src`) naming one of `forbidden`.
fn offending(dir: &str, forbidden: &[&str]) -> Vec<String> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("core/src");
    let mut files = Vec::new();
    let path = root.join(dir);
    if path.is_dir() {
        sources(&path, &mut files);
    } else {
        files.push(path);
    }
    assert!(!files.is_empty(), "no sources under {dir}");
    let mut out = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        for (k, line) in text.lines().enumerate() {
            if let Some(bad) = forbidden.iter().find(|b| line.contains(*b)) {
                out.push(format!("{}:{}: {bad}: {}", f.display(), k + 1, line.trim()));
            }
        }
    }
    out
}

#[test]
fn solver_imports_neither_input_outputs_measurements_nor_plots() {
    let bad = offending(
        "solver",
        &[
            "crate::input",
            "crate::output",
            "crate::run",
            "crate::impact",
            "brittle_reports",
            "plotters",
            "serde_json",
            "toml",
            "indicatif",
            "std::fs",
        ],
    );
    assert!(
        bad.is_empty(),
        "solver layer reaches up:\n{}",
        bad.join("\n")
    );
}

#[test]
fn input_and_outputs_do_not_import_the_measurements() {
    for dir in ["input", "output.rs", "run.rs"] {
        let bad = offending(dir, &["crate::impact", "brittle_reports", "plotters"]);
        assert!(bad.is_empty(), "{dir} reaches up:\n{}", bad.join("\n"));
    }
}

#[test]
fn core_does_not_depend_on_the_reports() {
    let toml = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("core/Cargo.toml");
    let text = std::fs::read_to_string(toml).unwrap();
    assert!(
        !text.contains("brittle-reports"),
        "brittle-core depends on brittle-reports"
    );
    assert!(
        !text.contains("clap"),
        "brittle-core depends on the command line"
    );
}

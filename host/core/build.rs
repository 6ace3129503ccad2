//! Build script of brittle-core: the version string of the run summary (`version` in
//! summary.json), the crate version plus the git commit when built from a checkout, e.g.
//! `0.1.0 (git 42927e7)`, or `0.1.0 (git 42927e7-dirty)` when tracked files differ from that
//! commit. Without git (a source archive) it is the crate version alone.
//!
//! The script reruns when HEAD, the branch it points to or this crate's sources change, so
//! the commit is always the one built; the `-dirty` mark is the state of the tree at the last
//! such rerun (not the index: `git status` rewrites it, and every rewrite would rebuild the
//! host).

use std::path::PathBuf;
use std::process::Command;

/// Output of `git ARGS` run in this crate's folder, trimmed; None when git is missing or fails.
fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    let version = env!("CARGO_PKG_VERSION");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=src");
    let full = match git(&["rev-parse", "--short", "HEAD"]) {
        Some(commit) if !commit.is_empty() => {
            // HEAD and the ref it names: a checkout or a commit
            for p in ["HEAD", "packed-refs"] {
                if let Some(path) = git(&["rev-parse", "--git-path", p]) {
                    rerun_if_exists(path);
                }
            }
            if let Some(r) = git(&["symbolic-ref", "-q", "HEAD"]) {
                if let Some(path) = git(&["rev-parse", "--git-path", &r]) {
                    rerun_if_exists(path);
                }
            }
            let dirty = git(&["status", "--porcelain", "--untracked-files=no"])
                .is_some_and(|s| !s.is_empty());
            format!(
                "{version} (git {commit}{})",
                if dirty { "-dirty" } else { "" }
            )
        }
        _ => version.to_string(),
    };
    println!("cargo:rustc-env=BRITTLE_VERSION={full}");
}

/// Reruns the script when `path` (relative to this crate's folder, or absolute) changes.
fn rerun_if_exists(path: String) {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path);
    if p.exists() {
        println!("cargo:rerun-if-changed={}", p.display());
    }
}

//! The tables of `docs/c-api.md` that come from the code are current: the status codes
//! (`TrStatus`: name, value, meaning) and the fields of `TrStepInfo`, both generated from
//! their declarations and doc comments in `src/ffi/capi.rs` (which also produce the header)
//! and compared with the committed doc. Regenerate with
//! `TR_BLESS_DOCS=1 cargo test --test c_api_doc`.

use std::ffi::CStr;
use std::path::PathBuf;

use tonge_ramesh::capi::tr_status_str;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The items of the `pub struct`/`pub enum` named `decl` in the ABI source: each
/// `(doc comment, declaration line)`, the doc comment's lines joined by spaces.
fn items(decl: &str) -> Vec<(String, String)> {
    let src = std::fs::read_to_string(root().join("src/ffi/capi.rs")).unwrap();
    let body = src
        .split_once(&format!("{decl} {{\n"))
        .unwrap_or_else(|| panic!("no `{decl}` in src/ffi/capi.rs"))
        .1;
    let body = body.split_once("\n}").unwrap().0;
    let mut out = Vec::new();
    let mut doc: Vec<&str> = Vec::new();
    for line in body.lines().map(str::trim) {
        if let Some(d) = line.strip_prefix("///") {
            doc.push(d.trim());
        } else if !line.is_empty() && !line.starts_with("#[") {
            out.push((doc.join(" "), line.trim_end_matches(',').to_owned()));
            doc.clear();
        }
    }
    out
}

fn status_str(code: i32) -> String {
    // SAFETY: tr_status_str returns a static NUL-terminated string.
    unsafe { CStr::from_ptr(tr_status_str(code)) }
        .to_str()
        .unwrap()
        .to_owned()
}

fn status_table() -> String {
    let mut t = String::from("| code | value | meaning | stress and state |\n|---|---|---|---|\n");
    let mut values = Vec::new();
    for (doc, line) in items("pub enum TrStatus") {
        let (name, value) = line.split_once(" = ").expect("`NAME = value`");
        let value: i32 = value.parse().unwrap();
        values.push(value);
        let effect = if value >= 0 { "written" } else { "untouched" };
        t += &format!("| `{name}` | {value} | {doc} | {effect} |\n");
    }
    // The library knows exactly these codes.
    let known: Vec<i32> = (-100..100)
        .filter(|&c| status_str(c) != "unknown status code")
        .collect();
    values.sort_unstable();
    assert_eq!(values, known, "TrStatus against tr_status_str");
    t
}

fn c_type(rust: &str) -> String {
    match rust {
        "c_int" => "int".into(),
        "u32" => "uint32_t".into(),
        "f64" => "double".into(),
        "usize" => "size_t".into(),
        _ => match rust
            .strip_prefix("[c_char; ")
            .and_then(|r| r.strip_suffix(']'))
        {
            Some(n) => format!("char[{n}]"),
            None => panic!("no C type for `{rust}`"),
        },
    }
}

fn step_info_table() -> String {
    let mut t = String::from("| field | C type | meaning |\n|---|---|---|\n");
    for (doc, line) in items("pub struct TrStepInfo") {
        let (name, ty) = line
            .strip_prefix("pub ")
            .and_then(|l| l.split_once(": "))
            .expect("`pub name: type`");
        t += &format!("| `{name}` | `{}` | {doc} |\n", c_type(ty));
    }
    t
}

/// Replaces (with `TR_BLESS_DOCS`) or checks the table between the markers of `name`.
fn check_table(name: &str, fresh: &str) {
    let path = root().join("docs/c-api.md");
    let doc = std::fs::read_to_string(&path).unwrap();
    let begin = format!("<!-- {name}: generated from src/ffi/capi.rs by tests/c_api_doc.rs -->\n");
    let end = format!("<!-- end of {name} -->");
    let (head, rest) = doc
        .split_once(&begin)
        .unwrap_or_else(|| panic!("docs/c-api.md has no marker `{}`", begin.trim()));
    let (committed, tail) = rest.split_once(&end).expect("end marker");
    if std::env::var_os("TR_BLESS_DOCS").is_some() {
        std::fs::write(&path, format!("{head}{begin}{fresh}{end}{tail}")).unwrap();
        return;
    }
    assert_eq!(
        committed, fresh,
        "the {name} in docs/c-api.md is stale: regenerate it with \
         `TR_BLESS_DOCS=1 cargo test --test c_api_doc`"
    );
}

/// One test for both tables, so that blessing rewrites the doc from one thread.
#[test]
fn c_api_tables_are_current() {
    check_table("status table", &status_table());
    check_table("TrStepInfo table", &step_info_table());
}

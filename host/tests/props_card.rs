//! `brittle props`: the printed `*USER MATERIAL` card reads back to exactly the library's
//! property array (bit for bit, in the table's order, 8 values per line), `*DEPVAR` is the
//! UMAT state length with one comment line per slot, `--set` changes exactly the property
//! it names, errors name the field, and `--format json` parses and round-trips.

mod common;

use std::process::Output;

use common::{brittle, TempDir};
use tonge_ramesh::{Material, Params, PROPERTIES};

/// Runs `brittle props ARGS` and returns stdout; panics with stderr when it fails.
fn props(args: &[&str]) -> String {
    let o = run(args);
    assert!(
        o.status.success(),
        "brittle props {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

fn run(args: &[&str]) -> Output {
    brittle().arg("props").args(args).output().unwrap()
}

/// The `NSTATV` the library's `umat_` requires for a material: its state length plus the
/// status slot (what `tr_umat_nstatv` returns).
fn umat_nstatv(m: &Material) -> usize {
    m.state_len() + 1
}

/// The slot names of the UMAT layout: the material's state, then the status slot (the name
/// the C header documents).
fn umat_slot_names(m: &Material) -> Vec<String> {
    let mut names: Vec<String> = m.layout().slots.iter().map(|s| s.name.clone()).collect();
    names.push("umat_status".to_string());
    names
}

/// A parsed deck fragment: the `*MATERIAL` name, the `*USER MATERIAL` values with the
/// number of values on each data line, the `*DEPVAR` count and the slot comments after it.
struct Deck {
    name: String,
    constants: usize,
    values: Vec<f64>,
    per_line: Vec<usize>,
    depvar: usize,
    slot_comments: Vec<(usize, String)>,
}

/// Reads the card as an input-deck reader would: `**` lines are comments, a line starting
/// with `*` is a keyword line, the others are data lines of the last keyword.
fn parse(text: &str) -> Deck {
    let mut deck = Deck {
        name: String::new(),
        constants: 0,
        values: Vec::new(),
        per_line: Vec::new(),
        depvar: usize::MAX,
        slot_comments: Vec::new(),
    };
    let mut keyword = String::new();
    for line in text.lines() {
        if let Some(c) = line.strip_prefix("**") {
            // After *DEPVAR, `** i name [unit]: description` names slot i.
            let mut words = c.split_whitespace();
            if let (true, Some(Ok(i)), Some(name)) = (
                keyword == "*DEPVAR",
                words.next().map(str::parse::<usize>),
                words.next(),
            ) {
                deck.slot_comments.push((i, name.to_string()));
            }
            continue;
        }
        if line.starts_with('*') {
            let mut parts = line.split(',').map(str::trim);
            keyword = parts.next().unwrap().to_ascii_uppercase();
            for p in parts {
                let (k, v) = p.split_once('=').expect("key=value");
                match (keyword.as_str(), k.trim().to_ascii_uppercase().as_str()) {
                    ("*MATERIAL", "NAME") => deck.name = v.trim().to_string(),
                    ("*USER MATERIAL", "CONSTANTS") => deck.constants = v.trim().parse().unwrap(),
                    _ => panic!("unexpected parameter {p} on {line}"),
                }
            }
            continue;
        }
        match keyword.as_str() {
            "*USER MATERIAL" => {
                let fields: Vec<f64> = line
                    .split(',')
                    .map(|f| {
                        f.trim()
                            .parse()
                            .unwrap_or_else(|_| panic!("field `{f}` of `{line}`"))
                    })
                    .collect();
                deck.per_line.push(fields.len());
                deck.values.extend(fields);
            }
            "*DEPVAR" => deck.depvar = line.trim().parse().unwrap(),
            "*DENSITY" => {}
            k => panic!("data line `{line}` under {k}"),
        }
    }
    deck
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Checks a parsed deck against `params`: the values bit for bit, the counts, 8 values per
/// line, the slot comments in the library's order.
fn check_deck(deck: &Deck, params: &Params) {
    let m = Material::new(params.clone()).unwrap();
    assert_eq!(deck.constants, PROPERTIES.len(), "CONSTANTS");
    assert_eq!(bits(&deck.values), bits(&params.to_props()), "PROPS");
    let (last, full) = deck.per_line.split_last().unwrap();
    assert!(full.iter().all(|&n| n == 8), "{:?}", deck.per_line);
    assert!((1..=8).contains(last), "{:?}", deck.per_line);
    assert_eq!(deck.depvar, umat_nstatv(&m), "DEPVAR");
    let names: Vec<(usize, String)> = umat_slot_names(&m)
        .into_iter()
        .enumerate()
        .map(|(i, s)| (i + 1, s))
        .collect();
    assert_eq!(deck.slot_comments, names);
}

#[test]
fn abaqus_card_reads_back_to_the_presets_bit_for_bit() {
    for preset in Params::PRESETS {
        let text = props(&["--material", preset]);
        let deck = parse(&text);
        assert_eq!(deck.name, "TONGE_RAMESH");
        check_deck(&deck, &Params::preset(preset).unwrap());
        assert!(text.contains("CMNAME"), "{text}");
    }
}

#[test]
fn calculix_card_names_the_material_as_the_calculix_client_does() {
    let o = run(&["--material", "pyrex", "--format", "calculix"]);
    assert!(o.status.success());
    // CalculiX reads 20 characters of a field: the presets need no more.
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let deck = parse(&String::from_utf8(o.stdout).unwrap());
    let client = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/clients/calculix.sh"),
    )
    .unwrap();
    assert!(
        client.contains(&format!("MAT=\"{}\"", deck.name)),
        "the CalculiX client names its material otherwise than {}",
        deck.name
    );
    check_deck(&deck, &Params::preset("pyrex").unwrap());
    let named = parse(&props(&[
        "--material",
        "basalt",
        "--format",
        "ccx",
        "--name",
        "ABAQUS_ROCK",
    ]));
    assert_eq!(named.name, "ABAQUS_ROCK");
}

#[test]
fn set_changes_exactly_the_named_property() {
    let base = Params::preset("basalt").unwrap().to_props();
    for (name, value) in [
        ("flaw_density", 1.234_567_890_123_4e13_f64),
        ("damage_model", 0.0),
        ("shear_modulus", 31.5e9),
    ] {
        let set = format!("{name}={value:e}");
        let deck = parse(&props(&["--material", "basalt", "--set", &set]));
        let i = tonge_ramesh::params::property_index(name).unwrap();
        for (k, (a, b)) in deck.values.iter().zip(&base).enumerate() {
            if k == i {
                assert_eq!(a.to_bits(), value.to_bits(), "{name}");
            } else {
                assert_eq!(
                    a.to_bits(),
                    b.to_bits(),
                    "{} changed by --set {set}",
                    PROPERTIES[k].name
                );
            }
        }
        let mut p = Params::preset("basalt").unwrap();
        p.set(name, value).unwrap();
        check_deck(&deck, &p);
    }
}

#[test]
fn errors_name_the_field() {
    for (args, names) in [
        (
            vec!["--material", "basalt", "--set", "no_such_property=1"],
            "no_such_property",
        ),
        (
            vec!["--material", "basalt", "--set", "flaw_density=-1"],
            "flaw_density",
        ),
        (vec!["--material", "granite"], "granite"),
        (
            vec!["--material", "basalt", "--format", "ansys"],
            "--format",
        ),
        (vec!["--material", "basalt", "--name", "A,B"], "--name"),
    ] {
        let o = run(&args);
        assert!(!o.status.success(), "{args:?} succeeded");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(names), "{args:?}: {err}");
    }
}

#[test]
fn json_parses_and_round_trips() {
    let mut want = Params::preset("pyrex").unwrap();
    want.set("num_bins", 7.0).unwrap();
    let text = props(&[
        "--material",
        "pyrex",
        "--set",
        "num_bins=7",
        "--format",
        "json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let values: Vec<f64> = v["props"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(bits(&values), bits(&want.to_props()));
    assert_eq!(Params::from_props(&values).unwrap(), want);
    assert_eq!(v["nprops"].as_u64().unwrap() as usize, PROPERTIES.len());
    let names: Vec<&str> = v["property_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_str().unwrap())
        .collect();
    let table: Vec<&str> = PROPERTIES.iter().map(|p| p.name).collect();
    assert_eq!(names, table);
    let m = Material::new(want).unwrap();
    let slots: Vec<String> = v["state_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_str().unwrap().to_string())
        .collect();
    assert_eq!(slots, umat_slot_names(&m));
    assert_eq!(v["nstatv"].as_u64().unwrap() as usize, umat_nstatv(&m));
    // The JSON text of the same material read from a file is the same.
    let dir = TempDir::new("props-json");
    let file = dir.join("p.toml");
    std::fs::write(&file, "preset = \"pyrex\"\nnum_bins = 7\n").unwrap();
    let from_file = props(&["--file", file.to_str().unwrap(), "--format", "json"]);
    assert_eq!(from_file, text);
}

#[test]
fn parameter_file_with_set_on_top() {
    let dir = TempDir::new("props-file");
    let file = dir.join("glass.toml");
    std::fs::write(
        &file,
        "preset = \"pyrex\"\nflaw_density = 2e13\ndamage = \"no-interaction\"\n",
    )
    .unwrap();
    let mut want = Params::preset("pyrex").unwrap();
    want.set("flaw_density", 2e13).unwrap();
    want.set("damage_model", 1.0).unwrap();
    want.set("critical_damage", 0.05).unwrap();
    let path = file.to_str().unwrap();
    for args in [
        vec!["--file", path, "--set", "critical_damage=0.05"],
        vec!["--material", path, "--set", "critical_damage=0.05"],
    ] {
        check_deck(&parse(&props(&args)), &want);
    }
    let o = run(&["--file", path, "--material", "basalt"]);
    assert!(!o.status.success(), "--file and --material together");
}

//! Material specifications: a preset or a parameter file, physics switches and property
//! overrides, read from a TOML table (a scene's `[materials.NAME]` or a parameter file given
//! to `brittle point --material FILE.toml`). Every error names the key and the value.
//!
//! Keys of a material table:
//! - `preset = "basalt" | "pyrex"`: base parameters (paper Table 1).
//! - `file = "params.toml"`: a parameter file (same keys, no `file`), relative to the scene.
//! - `damage = "interaction" | "no-interaction" | "off"` (property `damage_model` 2, 1, 0).
//! - `eos = "mie-gruneisen" | "linear"` (property `eos_model` 1, 0).
//! - `heating = true | false`, `failure = true | false`.
//! - any property of `tonge_ramesh::PROPERTIES` by name, e.g. `flaw_density = 1e13`.

use std::path::Path;

use tonge_ramesh::params::{property_index, PropKind};
use tonge_ramesh::{Params, PROPERTIES};

/// A resolved material: validated parameters and the properties the user set explicitly.
#[derive(Clone, Debug)]
pub struct MaterialSpec {
    /// Validated parameters.
    pub params: Params,
    /// Property names set explicitly (switches included), for the unused-property warning.
    pub explicit: Vec<String>,
}

impl MaterialSpec {
    /// Warnings for properties set explicitly that the chosen switches make irrelevant.
    pub fn unused_warnings(&self, path: &str) -> Vec<String> {
        let unused = self.params.unused_properties();
        self.explicit
            .iter()
            .filter(|n| unused.contains(&n.as_str()))
            .map(|n| {
                format!(
                    "warning: {path}.{n} is set but unused with the switches in force ({})",
                    describe_switches(&self.params)
                )
            })
            .collect()
    }
}

/// One-line description of a material's switches, e.g. `damage = interaction, eos =
/// mie-gruneisen, heating = true, failure = true, granular_flow = false`.
pub fn describe_switches(p: &Params) -> String {
    let e = p.effects();
    let damage = match e.damage {
        tonge_ramesh::DamageModel::Off => "off",
        tonge_ramesh::DamageModel::NoInteraction => "no-interaction",
        tonge_ramesh::DamageModel::Interaction => "interaction",
    };
    let eos = match e.eos {
        tonge_ramesh::EosModel::Linear => "linear",
        tonge_ramesh::EosModel::MieGruneisen => "mie-gruneisen",
    };
    let mut text = format!(
        "damage = {damage}, eos = {eos}, heating = {}, failure = {}, granular_flow = {}",
        e.heating, e.failure, e.granular
    );
    if e.flaw_sampling {
        text.push_str(", flaw_sampling = 1 (per-particle flaw realisations, solver.seed)");
    }
    text
}

fn type_name(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) => "an integer",
        toml::Value::Float(_) => "a float",
        toml::Value::Boolean(_) => "a boolean",
        toml::Value::Datetime(_) => "a datetime",
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
    }
}

fn as_str<'a>(v: &'a toml::Value, key: &str) -> Result<&'a str, String> {
    v.as_str()
        .ok_or_else(|| format!("{key} must be a string, got {} ({v})", type_name(v)))
}

fn as_number(v: &toml::Value, key: &str, flag: bool) -> Result<f64, String> {
    match v {
        toml::Value::Integer(i) => Ok(*i as f64),
        toml::Value::Float(x) => Ok(*x),
        toml::Value::Boolean(b) if flag => Ok(if *b { 1.0 } else { 0.0 }),
        _ => Err(format!(
            "{key} must be a number{}, got {} ({v})",
            if flag { " or a boolean" } else { "" },
            type_name(v)
        )),
    }
}

/// Builds a material from a TOML table. `path` is the dotted key of the table for messages
/// (e.g. `materials.glass`), `base_dir` the folder relative paths in `file` refer to.
pub fn from_table(
    table: &toml::Table,
    path: &str,
    base_dir: &Path,
    allow_file: bool,
) -> Result<MaterialSpec, String> {
    let key = |k: &str| format!("{path}.{k}");
    let mut spec = match table.get("preset") {
        Some(v) => {
            let name = as_str(v, &key("preset"))?;
            let params = Params::preset(name).ok_or_else(|| {
                format!(
                    "{} = \"{name}\": unknown preset; expected one of {}",
                    key("preset"),
                    Params::PRESETS.join(", ")
                )
            })?;
            MaterialSpec {
                params,
                explicit: Vec::new(),
            }
        }
        None => MaterialSpec {
            params: Params::preset("basalt").expect("basalt preset"),
            explicit: Vec::new(),
        },
    };
    let has_preset = table.contains_key("preset");
    if let Some(v) = table.get("file") {
        if !allow_file {
            return Err(format!(
                "{}: a parameter file cannot name another file",
                key("file")
            ));
        }
        let file = as_str(v, &key("file"))?;
        let full = base_dir.join(file);
        let inner = load_file(&full).map_err(|e| format!("{}: {e}", key("file")))?;
        spec = merge(spec, inner, has_preset);
    } else if !has_preset {
        return Err(format!(
            "{path}: give `preset` (one of {}) or `file` (a parameter file)",
            Params::PRESETS.join(", ")
        ));
    }
    let mut p = spec.params.clone();
    let mut set = |name: &str, value: f64, explicit: &mut Vec<String>| {
        let i = property_index(name).expect("known property");
        p.set_unchecked(i, value);
        if !explicit.iter().any(|n| n == name) {
            explicit.push(name.to_string());
        }
    };
    for (k, v) in table {
        match k.as_str() {
            "preset" | "file" => {}
            "damage" | "eos" => {
                // The keyword spellings of the two model switches.
                let (prop, choices, expected): (&str, &[(&str, f64)], &str) = if k == "damage" {
                    (
                        "damage_model",
                        &[("off", 0.0), ("no-interaction", 1.0), ("interaction", 2.0)],
                        "\"interaction\", \"no-interaction\" or \"off\"",
                    )
                } else {
                    (
                        "eos_model",
                        &[("linear", 0.0), ("mie-gruneisen", 1.0)],
                        "\"mie-gruneisen\" or \"linear\"",
                    )
                };
                let s = as_str(v, &key(k))?;
                let model = choices
                    .iter()
                    .find(|(name, _)| *name == s)
                    .map(|&(_, model)| model)
                    .ok_or_else(|| format!("{} = \"{s}\": expected {expected}", key(k)))?;
                if table.contains_key(prop) {
                    return Err(format!("{path}: give either `{k}` or `{prop}`, not both"));
                }
                set(prop, model, &mut spec.explicit);
            }
            name => {
                let Some(i) = property_index(name) else {
                    // the table's own keys from the scene schema, then the property names
                    let own: Vec<&str> = crate::input::schema::keys_of("materials.NAME")
                        .filter(|d| d.path != crate::input::schema::PROPERTY_KEY)
                        .map(|d| d.name())
                        .collect();
                    return Err(format!(
                        "{}: unknown key; expected {}, heating, failure or a property name ({})",
                        key(k),
                        own.join(", "),
                        PROPERTIES
                            .iter()
                            .map(|d| d.name)
                            .collect::<Vec<_>>()
                            .join(", ")
                    ));
                };
                let flag = PROPERTIES[i].kind == PropKind::Flag;
                let value = as_number(v, &key(k), flag)?;
                set(name, value, &mut spec.explicit);
            }
        }
    }
    p.validate()
        .map_err(|e| format!("{path}.{}: {}", e.field, e.message))?;
    spec.params = p;
    Ok(spec)
}

/// Overlays a file's material on a preset: the file's explicitly set properties win; without
/// a preset in the table the file's base is used whole.
fn merge(base: MaterialSpec, file: MaterialSpec, table_has_preset: bool) -> MaterialSpec {
    if !table_has_preset {
        return file;
    }
    let mut p = base.params.clone();
    for name in &file.explicit {
        let i = property_index(name).expect("known property");
        p.set_unchecked(i, file.params.get(i));
    }
    MaterialSpec {
        params: p,
        explicit: file.explicit,
    }
}

/// Reads a parameter file: a TOML table of property = value, optionally `preset = "..."` and
/// the switch keys of [`from_table`].
pub fn load_file(path: &Path) -> Result<MaterialSpec, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read parameter file {}: {e}", path.display()))?;
    let table: toml::Table =
        toml::from_str(&text).map_err(|e| format!("parameter file {}: {e}", path.display()))?;
    let mut table = table;
    if !table.contains_key("preset") {
        // a file without a preset starts from basalt only if it names every property
        let missing: Vec<_> = PROPERTIES
            .iter()
            .filter(|d| !table.contains_key(d.name))
            .map(|d| d.name)
            .collect();
        if !missing.is_empty() {
            return Err(format!(
                "parameter file {}: give `preset = \"basalt\"` or `\"pyrex\"` as a base, or set every property (missing: {})",
                path.display(),
                missing.join(", ")
            ));
        }
        table.insert("preset".into(), toml::Value::String("basalt".into()));
        let mut spec = from_table(&table, &path.display().to_string(), Path::new("."), false)?;
        spec.explicit.retain(|n| n != "preset");
        return Ok(spec);
    }
    let dir = path.parent().unwrap_or(Path::new("."));
    from_table(&table, &path.display().to_string(), dir, false)
}

/// `--material` argument of `brittle point` / `calibrate`: a preset name or a TOML file.
pub fn from_arg(arg: &str) -> Result<MaterialSpec, String> {
    if let Some(p) = Params::preset(arg) {
        return Ok(MaterialSpec {
            params: p,
            explicit: Vec::new(),
        });
    }
    let path = Path::new(arg);
    if path.exists() || arg.ends_with(".toml") {
        return load_file(path);
    }
    Err(format!(
        "--material {arg}: neither a preset ({}) nor a parameter file",
        Params::PRESETS.join(", ")
    ))
}

/// Applies `name=value` property overrides (`--set` of `brittle point`).
pub fn apply_sets(spec: &mut MaterialSpec, sets: &[String]) -> Result<(), String> {
    for s in sets {
        let (name, value) = s
            .split_once('=')
            .ok_or_else(|| format!("--set {s}: expected name=value"))?;
        let (name, value) = (name.trim(), value.trim());
        let Some(i) = property_index(name) else {
            return Err(format!(
                "--set {s}: unknown property `{name}`; expected one of {}",
                PROPERTIES
                    .iter()
                    .map(|d| d.name)
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        };
        let v: f64 = match value {
            "true" if PROPERTIES[i].kind == PropKind::Flag => 1.0,
            "false" if PROPERTIES[i].kind == PropKind::Flag => 0.0,
            _ => value
                .parse()
                .map_err(|_| format!("--set {s}: `{value}` is not a number"))?,
        };
        spec.params
            .set(name, v)
            .map_err(|e| format!("--set {s}: {}", e.message))?;
        if !spec.explicit.iter().any(|n| n == name) {
            spec.explicit.push(name.to_string());
        }
    }
    Ok(())
}

/// A parameter file holding every property of `p` (the form [`load_file`] reads, and a
/// scene's `[materials.NAME]` takes as `file = "..."` or as its own body): `preset =
/// "{preset}"` as the base, then one `name = value` line per property with its unit, after
/// `header` as a comment. Reals are written in the shortest form that reads back to the same
/// value, whole numbers as integers and switches as booleans.
pub fn to_toml(p: &Params, preset: &str, header: &str) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    for line in header.lines() {
        let _ = writeln!(s, "# {line}");
    }
    let _ = writeln!(
        s,
        "preset = \"{preset}\"  # the base; every property below overrides it"
    );
    for (i, d) in PROPERTIES.iter().enumerate() {
        let v = p.get(i);
        let value = match d.kind {
            PropKind::Flag => (v != 0.0).to_string(),
            PropKind::Integer => format!("{}", v as i64),
            // `{:?}` keeps a decimal point or exponent, so TOML reads a float back
            PropKind::Real => format!("{v:?}"),
        };
        let _ = writeln!(s, "{} = {value}  # [{}]", d.name, d.unit);
    }
    s
}

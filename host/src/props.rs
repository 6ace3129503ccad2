//! The material cards of `brittle props`: a material's flat property array (`PROPS`) and the
//! UMAT state layout (`STATEV`) as an Abaqus or CalculiX input-deck fragment, or as JSON.
//!
//! Everything comes from the library's tables: the values and their order from
//! [`tonge_ramesh::PROPERTIES`] (so a property appended to the table is printed without a
//! change here), the state slots from the material's [`tonge_ramesh::StateLayout`] through
//! [`umat_state_slots`]. Values are written in the shortest form that reads back to exactly
//! the same `f64` ([`fortran_real`]).

use std::fmt::Write as _;

use serde_json::json;
use tonge_ramesh::{Material, Params, PROPERTIES};

/// Output formats of `brittle props`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CardFormat {
    /// Abaqus/Standard and Abaqus/Explicit input (`*MATERIAL`, `*USER MATERIAL`, `*DEPVAR`).
    Abaqus,
    /// CalculiX input: the same keywords, the material named for CalculiX's Abaqus-UMAT
    /// interface.
    Calculix,
    /// `{"props": [...], "state_names": [...], ...}`.
    Json,
}

impl CardFormat {
    /// Parses `abaqus`, `calculix` or `json`.
    pub fn parse(s: &str) -> Option<CardFormat> {
        match s.trim().to_ascii_lowercase().as_str() {
            "abaqus" => Some(CardFormat::Abaqus),
            "calculix" | "ccx" => Some(CardFormat::Calculix),
            "json" => Some(CardFormat::Json),
            _ => None,
        }
    }

    /// The material name used when none is given: the CalculiX one is what
    /// `tests/clients/calculix.sh` uses (`@ABAQUS_<NAME>` makes a ccx built with external
    /// behaviours load `lib<NAME>.so` and call its `umat_`).
    pub fn default_name(self) -> &'static str {
        match self {
            CardFormat::Calculix => "@ABAQUS_TONGERAMESH",
            CardFormat::Abaqus | CardFormat::Json => "TONGE_RAMESH",
        }
    }
}

/// Values per data line of `*USER MATERIAL` (Abaqus and CalculiX read at most 8).
pub const VALUES_PER_LINE: usize = 8;

/// Longest field CalculiX reads from a data line (it reads each value as `f20.0`).
pub const CALCULIX_FIELD: usize = 20;

/// One slot of the UMAT's `STATEV`, in order.
#[derive(Clone, Debug, PartialEq)]
pub struct StateSlotCard {
    /// Slot name, e.g. `temperature` or `wing_length_3`.
    pub name: String,
    /// SI unit ("-" for dimensionless).
    pub unit: String,
    /// What it holds.
    pub description: String,
}

/// The slots of `STATEV` as `umat_`/`vumat_` use it, `NSTATV` = its length: the material's
/// state layout, then the status slot of the last increment (`umat_status`).
pub fn umat_state_slots(m: &Material) -> Vec<StateSlotCard> {
    let card = |name: &str, unit: &str, description: &str| StateSlotCard {
        name: name.to_string(),
        unit: unit.to_string(),
        description: description.to_string(),
    };
    let (name, unit, description) = tonge_ramesh::umat::STATUS_SLOT;
    let mut slots: Vec<StateSlotCard> = m
        .layout()
        .slots
        .iter()
        .map(|s| card(&s.name, s.unit, s.description))
        .collect();
    slots.push(card(name, unit, description));
    debug_assert_eq!(slots.len(), tonge_ramesh::umat::umat_nstatv(m));
    slots
}

/// `v` in the shortest text that reads back to exactly `v`, in a form Fortran list-directed
/// and `F`/`E` edit-descriptor reads (and C `strtod`) accept: Rust's shortest round-trip
/// digits, in plain decimal (`2874.0`, `0.001`) unless the exponent form (`2.9e10`, `1e-6`)
/// is more than three characters shorter (so `1000.0` stays, `1600000.0` becomes `1.6e6`). Non-finite values are written as Rust prints them
/// (`NaN`, `inf`); validated properties never hold one.
pub fn fortran_real(v: f64) -> String {
    let plain = format!("{v:?}");
    let exp = format!("{v:e}");
    if exp.len() + 3 < plain.len() {
        exp
    } else {
        plain
    }
}

/// Checks a material name for a keyword line: non-empty, at most 80 characters (Abaqus'
/// and CalculiX's limit), no comma, quote, `*` at the start or control characters.
pub fn check_name(name: &str) -> Result<(), String> {
    let bad = name.is_empty()
        || name.chars().count() > 80
        || name.starts_with('*')
        || name.chars().any(|c| c == ',' || c == '"' || c.is_control());
    if bad {
        return Err(format!(
            "--name `{name}`: a material name must be 1 to 80 characters without commas, quotes, control characters or a leading `*`"
        ));
    }
    Ok(())
}

/// The card (or JSON object) of `params` in `format`, the material named `name` (the
/// format's default when `None`). Also returns warnings (a CalculiX field over 20
/// characters).
pub fn card(
    params: &Params,
    name: Option<&str>,
    format: CardFormat,
) -> Result<(String, Vec<String>), String> {
    let name = name.unwrap_or(format.default_name());
    check_name(name)?;
    let m = Material::new(params.clone()).map_err(|e| format!("{}: {}", e.field, e.message))?;
    let props = params.to_props();
    let slots = umat_state_slots(&m);
    let mut warnings = Vec::new();
    let text = match format {
        CardFormat::Json => {
            let v = json!({
                "material": name,
                "nprops": props.len(),
                "props": props.to_vec(),
                "property_names": PROPERTIES.iter().map(|p| p.name).collect::<Vec<_>>(),
                "property_units": PROPERTIES.iter().map(|p| p.unit).collect::<Vec<_>>(),
                "nstatv": slots.len(),
                "state_names": slots.iter().map(|s| s.name.as_str()).collect::<Vec<_>>(),
                "state_units": slots.iter().map(|s| s.unit.as_str()).collect::<Vec<_>>(),
            });
            let mut s = serde_json::to_string_pretty(&v).expect("json");
            s.push('\n');
            s
        }
        CardFormat::Abaqus | CardFormat::Calculix => {
            let fields: Vec<String> = props.iter().map(|&v| fortran_real(v)).collect();
            if format == CardFormat::Calculix {
                warnings.extend(calculix_name_warning(name));
                for (i, f) in fields.iter().enumerate() {
                    if f.len() > CALCULIX_FIELD {
                        warnings.push(format!(
                            "warning: PROPS({}) {} = {f} is {} characters; CalculiX reads only the first {CALCULIX_FIELD} of a field",
                            i + 1,
                            PROPERTIES[i].name,
                            f.len()
                        ));
                    }
                }
            }
            deck_text(name, format, &fields, &slots, params)
        }
    };
    Ok((text, warnings))
}

/// How a CalculiX built with external behaviours reads `@ABAQUS_<LIB>[_<FUNCTION>]`: a
/// warning when the name does not make it call `umat_` of one library.
pub fn calculix_name_warning(name: &str) -> Option<String> {
    let upper = name.to_ascii_uppercase();
    if upper.starts_with("@ABAQUSNL") {
        return Some(format!(
            "warning: --name {name}: CalculiX's @ABAQUSNL interface is not the one the library is tested with (@ABAQUS_<LIB>)"
        ));
    }
    let rest = upper.strip_prefix("@ABAQUS_")?;
    let (lib, function) = rest.split_once('_')?;
    Some(format!(
        "warning: --name {name}: CalculiX will load lib{lib}.so and call `{}`, not umat_ (an `_` after @ABAQUS_<LIB> names the function)",
        &name[name.len() - function.len()..]
    ))
}

/// The `*MATERIAL` ... `*DEPVAR` text.
fn deck_text(
    name: &str,
    format: CardFormat,
    fields: &[String],
    slots: &[StateSlotCard],
    params: &Params,
) -> String {
    let mut s = String::new();
    let code = match format {
        CardFormat::Calculix => "CalculiX",
        _ => "Abaqus",
    };
    let _ = writeln!(
        s,
        "** Tonge-Ramesh material for the {code} UMAT interface (written by `brittle props`)."
    );
    let _ = writeln!(
        s,
        "** CMNAME: the library does not read the material name: the material is defined by"
    );
    let _ = writeln!(
        s,
        "** PROPS alone, so any name works and several materials may share one umat_/vumat_."
    );
    match format {
        CardFormat::Calculix => {
            for line in [
                "** CalculiX calls the Abaqus UMAT interface for names beginning with ABAQUS:",
                "** @ABAQUS_<NAME> makes a ccx built with external behaviours load lib<NAME>.so",
                "** and call its umat_ (<NAME> without `_`); ABAQUS<...> (no @) calls the umat",
                "** linked into ccx.",
            ] {
                let _ = writeln!(s, "{line}");
            }
        }
        _ => {
            let _ = writeln!(
                s,
                "** Abaqus passes the name, upper-cased, as CMNAME (at most 80 characters)."
            );
        }
    }
    let _ = writeln!(
        s,
        "** PROPS (NPROPS = {}, the library's property table in order):",
        fields.len()
    );
    for (i, (p, f)) in PROPERTIES.iter().zip(fields).enumerate() {
        let _ = writeln!(s, "**   {:>2} {} = {f} [{}]", i + 1, p.name, p.unit);
    }
    let _ = writeln!(s, "*MATERIAL, NAME={name}");
    let _ = writeln!(s, "*DENSITY");
    let _ = writeln!(s, "{}", fortran_real(params.density()));
    let _ = writeln!(s, "*USER MATERIAL, CONSTANTS={}", fields.len());
    for line in fields.chunks(VALUES_PER_LINE) {
        let _ = writeln!(s, "{}", line.join(", "));
    }
    let _ = writeln!(s, "*DEPVAR");
    let _ = writeln!(s, "{}", slots.len());
    let _ = writeln!(
        s,
        "** STATEV (NSTATV = {}; the all-zero STATEV of the first increment is initialised):",
        slots.len()
    );
    for (i, slot) in slots.iter().enumerate() {
        let _ = writeln!(
            s,
            "** {} {} [{}]: {}",
            i + 1,
            slot.name,
            slot.unit,
            slot.description
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fortran_real_round_trips_and_prefers_the_shorter_form() {
        for v in [
            2874.0,
            29.0e9,
            1e-6,
            0.001,
            3e17,
            std::f64::consts::FRAC_PI_2,
            -1.5e-300,
            5e-324,
            f64::MAX,
            20.0,
            0.0,
            -0.0,
            0.1 + 0.2,
        ] {
            let s = fortran_real(v);
            let back: f64 = s.parse().unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{v:e} written as {s}");
            assert!(!s.contains(['E', ' ']), "{s}");
        }
        assert_eq!(fortran_real(2874.0), "2874.0");
        assert_eq!(fortran_real(20.0), "20.0");
        assert_eq!(fortran_real(29.0e9), "2.9e10");
        assert_eq!(fortran_real(1e-6), "1e-6");
        assert_eq!(fortran_real(1000.0), "1000.0");
        assert_eq!(fortran_real(1.6e6), "1.6e6");
    }

    #[test]
    fn names_are_checked() {
        assert!(check_name("BASALT_1").is_ok());
        assert!(check_name("@ABAQUS_TONGERAMESH").is_ok());
        for bad in ["", "A,B", "*A", "a\nb", &"x".repeat(81)] {
            assert!(check_name(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn calculix_names_that_do_not_call_umat_are_warned_about() {
        assert_eq!(calculix_name_warning("@ABAQUS_TONGERAMESH"), None);
        assert_eq!(calculix_name_warning("ABAQUS_TONGE_RAMESH"), None);
        let w = calculix_name_warning("@ABAQUS_TONGE_RAMESH").unwrap();
        assert!(w.contains("libTONGE.so") && w.contains("`RAMESH`"), "{w}");
        assert!(calculix_name_warning("@ABAQUSNL_TR").is_some());
    }

    #[test]
    fn formats_parse() {
        assert_eq!(CardFormat::parse("Abaqus"), Some(CardFormat::Abaqus));
        assert_eq!(CardFormat::parse("calculix"), Some(CardFormat::Calculix));
        assert_eq!(CardFormat::parse("json"), Some(CardFormat::Json));
        assert_eq!(CardFormat::parse("ansys"), None);
    }
}

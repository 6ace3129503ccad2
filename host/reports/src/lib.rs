//! `brittle-reports`: the generators of the host's reports, above the solver, its outputs
//! and the impact measurements (`brittle-core`), behind one command:
//! `brittle report accuracy|effects|impact|calibration|properties|scene|verification`.
//!
//! - [`study`]: what accuracy costs (`accuracy.md`), with [`batch_timing`];
//! - [`effects`]: what each physics switch costs and changes (`effects.md`, `effects.json`);
//! - [`impact_report`]: the paper's impacts (`impact.md`), with the figures over several runs
//!   ([`figures`]) and the comparison of model and condition variants ([`impact_compare`]);
//! - [`calibration`]: strength against strain rate (`calibration.md`);
//! - [`properties`]: the property table and state layout (`properties.md`);
//! - [`scene_doc`]: every key of a scene file, from the scene schema (`scene.md`);
//! - [`verification`]: the verification cases against their exact answers (`verification.md`).
#![warn(missing_docs)]
#![allow(clippy::needless_range_loop)]
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::path::PathBuf;

use clap::{Args, Subcommand};

pub mod batch_timing;
pub mod calibration;
pub mod effects;
pub mod figures;
pub mod impact_compare;
pub mod impact_report;
pub mod properties;
pub mod scene_doc;
pub mod study;
pub mod verification;

/// Markdown pieces the reports share.
pub(crate) mod markdown {
    use std::fmt::Write as _;

    /// Writes a table's header row and its rule: one title per column, `align` one letter
    /// per column (`l` left, `r` right, `c` centred; empty: every column left).
    pub fn table_head<S: AsRef<str>>(out: &mut String, cols: &[S], align: &str) {
        let _ = write!(out, "|");
        for c in cols {
            let _ = write!(out, " {} |", c.as_ref());
        }
        let _ = write!(out, "\n|");
        for k in 0..cols.len() {
            let rule = match align.as_bytes().get(k) {
                Some(b'r') => "---:",
                Some(b'c') => ":---:",
                _ => "---",
            };
            let _ = write!(out, "{rule}|");
        }
        let _ = writeln!(out);
    }

    /// `items` as text joined by `sep`.
    pub fn join<T: std::fmt::Display>(items: impl IntoIterator<Item = T>, sep: &str) -> String {
        items
            .into_iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(sep)
    }

    /// `items` joined by `, `, or `empty` when there are none.
    pub fn list_or<T: std::fmt::Display>(items: &[T], empty: &str) -> String {
        if items.is_empty() {
            empty.to_string()
        } else {
            join(items, ", ")
        }
    }

    #[cfg(test)]
    mod tests {
        #[test]
        fn table_head_writes_titles_and_rule() {
            let mut s = String::new();
            super::table_head(&mut s, &["a", "b", "c"], "lrc");
            assert_eq!(s, "| a | b | c |\n|---|---:|:---:|\n");
            let mut s = String::new();
            super::table_head(&mut s, &["x", "y"], "");
            assert_eq!(s, "| x | y |\n|---|---|\n");
            assert_eq!(super::list_or::<&str>(&[], "none"), "none");
            assert_eq!(super::list_or(&["p", "q"], "none"), "p, q");
        }
    }
}

/// `brittle report ...`
#[derive(Args, Debug)]
pub struct ReportArgs {
    #[command(subcommand)]
    what: ReportWhat,
}

#[derive(Subcommand, Debug)]
enum ReportWhat {
    /// Measure what accuracy costs in time and write accuracy.md with its plots
    /// (also `brittle study`).
    #[command(after_help = "Examples:\n  \
        brittle report accuracy --quick      # writes out/accuracy.md\n  \
        brittle report accuracy --out docs   # rewrites the committed docs/accuracy.md")]
    Accuracy(StudyArgs),
    /// Measure what each physics switch costs and changes and write effects.md
    /// (also `brittle effects`).
    #[command(after_help = "Examples:\n  \
        brittle report effects --end 2e-6    # writes out/effects.md and out/effects.json\n  \
        brittle report effects --out docs")]
    Effects(effects::EffectsArgs),
    /// The paper's 1.0 and 2.2 km/s impacts: run them (or read earlier outputs) and write
    /// impact.md with its figures.
    #[command(after_help = "Examples:\n  \
        brittle report impact --cells 0.005 --scheme-cells 0.005   # writes out/impact.md\n  \
        brittle report impact --reuse --out docs")]
    Impact(impact_report::ImpactArgs),
    /// Uniaxial-stress strength of both presets against strain rate: calibration.md.
    #[command(after_help = "Examples:\n  \
        brittle report calibration --quick   # writes out/calibration.md\n  \
        brittle report calibration --out docs")]
    Calibration(CalibrationArgs),
    /// The property table and the state layout of the library: properties.md.
    #[command(after_help = "Examples:\n  \
        brittle report properties            # writes out/properties.md\n  \
        brittle report properties --out docs")]
    Properties(PropertiesArgs),
    /// Every table and key of a scene file, from the scene schema: scene.md.
    #[command(after_help = "Examples:\n  \
        brittle report scene                 # writes out/scene.md\n  \
        brittle report scene --out docs")]
    Scene(SceneArgs),
    /// Every verification case against its exact or published answer: verification.md.
    #[command(after_help = "Examples:\n  \
        brittle report verification          # writes out/verification.md (about 100 s)\n  \
        brittle report verification --out docs")]
    Verification(VerificationArgs),
}

/// Arguments of `brittle report verification`.
#[derive(Args, Debug)]
pub struct VerificationArgs {
    /// Output folder for verification.md (`--out docs` rewrites the committed one).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
}

/// Arguments of `brittle report accuracy` (and `brittle study`).
#[derive(Args, Debug)]
pub struct StudyArgs {
    /// Fewer settings and a cheaper reference (a few minutes).
    #[arg(long)]
    pub quick: bool,
    /// Output folder for accuracy.md and the PNG plots (`--out docs` rewrites the committed
    /// ones).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
}

/// Arguments of `brittle report calibration`.
#[derive(Args, Debug)]
pub struct CalibrationArgs {
    /// Skip the slowest rate, 1e-2 1/s, which takes minutes.
    #[arg(long)]
    pub quick: bool,
    /// Output folder for calibration.md (`--out docs` rewrites the committed one).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
}

/// Arguments of `brittle report properties`.
#[derive(Args, Debug)]
pub struct PropertiesArgs {
    /// Output folder for properties.md (`--out docs` rewrites the committed one).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
}

/// Arguments of `brittle report scene`.
#[derive(Args, Debug)]
pub struct SceneArgs {
    /// Output folder for scene.md (`--out docs` rewrites the committed one).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
}

/// Entry point of `brittle report`.
pub fn cmd_report(a: ReportArgs) -> Result<(), String> {
    match a.what {
        ReportWhat::Accuracy(a) => cmd_study(a),
        ReportWhat::Effects(a) => effects::cmd_effects(a),
        ReportWhat::Impact(a) => impact_report::cmd_impact(a),
        ReportWhat::Calibration(a) => {
            let path = calibration::write(&a.out, a.quick)?;
            println!("wrote {}", path.display());
            Ok(())
        }
        ReportWhat::Properties(a) => {
            let path = properties::write(&a.out)?;
            println!("wrote {}", path.display());
            Ok(())
        }
        ReportWhat::Scene(a) => {
            let path = scene_doc::write(&a.out)?;
            println!("wrote {}", path.display());
            Ok(())
        }
        ReportWhat::Verification(a) => {
            let (path, all) = verification::write(&a.out)?;
            println!("wrote {}", path.display());
            if all {
                Ok(())
            } else {
                Err(format!(
                    "some verification checks fail: see {}",
                    path.display()
                ))
            }
        }
    }
}

/// Entry point of `brittle report accuracy` and `brittle study`.
pub fn cmd_study(a: StudyArgs) -> Result<(), String> {
    let s = study::run_study(a.quick, &a.out)?;
    println!(
        "wrote {} ({} samples)",
        a.out.join("accuracy.md").display(),
        s.len()
    );
    Ok(())
}

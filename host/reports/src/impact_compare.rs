//! The comparison section of `brittle report impact`: variants of the paper's model and of
//! its conditions, each a set of scene overrides, run at the comparison's resolution for both
//! speeds, against the paper's simulation and the experiment; and the mesh sensitivity of the
//! failed zone of the variants marked for it, at every comparison resolution.
//!
//! A variant is one entry of [`VARIANTS`]: the scenes it starts from (the paper's, or the
//! experiment's conditions: offset impact site, support table) and `--set` overrides on top,
//! material properties by their library names (a material table accepts every library
//! property by name). Adding a variant is adding one entry; the report refuses, naming the
//! property, a variant that sets a property this build of the library does not have.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use tonge_ramesh::params::property_index;

use crate::impact_report::{Outcome, CASES};

/// The scenes a variant starts from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Conditions {
    /// The paper's scenes (`impact-*.toml`): centred on the interface, the cube floating.
    Paper,
    /// The experiment's (`experiment-*.toml`): the impact site offset into the basalt, the
    /// cube resting on a support table.
    Experiment,
}

/// A variant of the comparison.
#[derive(Clone, Copy, Debug)]
pub struct Variant {
    /// Key: `--variants`, folder names.
    pub key: &'static str,
    /// Label in the tables.
    pub label: &'static str,
    /// The scenes it starts from.
    pub conditions: Conditions,
    /// `--set` overrides on top of the scene (e.g. `materials.basalt.PROPERTY=1`).
    pub sets: &'static [&'static str],
    /// Also run at every comparison cell size for the mesh sensitivity of the failed zone.
    pub mesh: bool,
    /// Expected wall time relative to the paper model's run (for the budget estimate until
    /// the variant has run once).
    pub cost: f64,
}

impl Variant {
    /// The paper's model in the paper's scenes: the scenes' own runs.
    pub fn is_paper(&self) -> bool {
        self.conditions == Conditions::Paper && self.sets.is_empty()
    }

    /// The variant's scene file for the impact `case`.
    pub fn scene_file(&self, case: usize) -> &'static str {
        match self.conditions {
            Conditions::Paper => CASES[case].file,
            Conditions::Experiment => CASES[case].experiment_file,
        }
    }
}

/// The variants, in the order of the tables; the first is the reference the others are
/// compared with (crater against the experiment; for those marked `mesh`, the change of the
/// failed zone between the two finest comparison cell sizes). `cost` is the run's cost
/// relative to the paper model's, for the time budget.
pub const VARIANTS: &[Variant] = &[
    Variant {
        key: "paper",
        label: "paper model",
        conditions: Conditions::Paper,
        sets: &[],
        mesh: true,
        cost: 1.0,
    },
    Variant {
        key: "granular",
        label: "+ granular flow",
        conditions: Conditions::Paper,
        sets: &[
            "materials.basalt.granular_flow=1",
            "materials.glass.granular_flow=1",
        ],
        mesh: false,
        cost: 1.0,
    },
    Variant {
        key: "flaws",
        label: "+ flaw sampling",
        conditions: Conditions::Paper,
        sets: &[
            "materials.basalt.flaw_sampling=1",
            "materials.glass.flaw_sampling=1",
        ],
        mesh: true,
        cost: 1.1,
    },
    Variant {
        key: "experiment",
        label: "+ experiment's conditions",
        conditions: Conditions::Experiment,
        sets: &[],
        mesh: false,
        // the cube rests on the table: the pair springs limit the step for the whole run
        // (5.6 times the paper model's wall time at 5 mm cells)
        cost: 5.0,
    },
    Variant {
        key: "all",
        label: "all together",
        conditions: Conditions::Experiment,
        sets: &[
            "materials.basalt.granular_flow=1",
            "materials.glass.granular_flow=1",
            "materials.basalt.flaw_sampling=1",
            "materials.glass.flaw_sampling=1",
        ],
        mesh: false,
        cost: 5.5,
    },
];

/// The variants that `--variants` names (every one when empty), in table order.
pub fn select(keys: &[String]) -> Result<Vec<usize>, String> {
    for k in keys {
        if !VARIANTS.iter().any(|v| v.key == k) {
            return Err(format!(
                "--variants: unknown variant \"{k}\"; expected one of {}",
                VARIANTS
                    .iter()
                    .map(|v| v.key)
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
    }
    Ok((0..VARIANTS.len())
        .filter(|&i| keys.is_empty() || keys.iter().any(|k| k == VARIANTS[i].key))
        .collect())
}

/// The material property that the override `set` (`materials.NAME.KEY=VALUE`) names when
/// neither the library nor the material table knows it; None for any other override.
pub fn unknown_property(set: &str) -> Option<&str> {
    let key = set.split('=').next()?.trim();
    let mut parts = key.split('.');
    if parts.next() != Some("materials") {
        return None;
    }
    let (_, name) = (parts.next()?, parts.next()?);
    let own = brittle_core::input::schema::keys_of("materials.NAME")
        .filter(|d| d.path != brittle_core::input::schema::PROPERTY_KEY)
        .any(|d| d.name() == name);
    (!own && property_index(name).is_none()).then_some(name)
}

/// Checks the variants `vars` before anything runs: their properties must be the library's
/// (the error names the property), and each of their scenes must load with the overrides.
pub fn check(scenes: &Path, vars: &[Variant]) -> Result<(), String> {
    for var in vars {
        for set in var.sets {
            if let Some(name) = unknown_property(set) {
                return Err(format!(
                    "variant \"{}\" ({}): `{set}` sets the property `{name}`, which this build \
                     of the library does not have (its properties: docs/properties.md); leave \
                     the variant out with --variants",
                    var.key, var.label
                ));
            }
        }
        for case in 0..CASES.len() {
            let path = scenes.join(var.scene_file(case));
            let sets: Vec<String> = var.sets.iter().map(|s| s.to_string()).collect();
            let scene = brittle_core::input::scene::load_file(&path, &sets)
                .map_err(|e| format!("variant \"{}\": {e}", var.key))?;
            if scene.impact.is_none() {
                return Err(format!(
                    "variant \"{}\": {}: no [impact] table",
                    var.key,
                    path.display()
                ));
            }
        }
    }
    Ok(())
}

/// Folder of variant `v`'s run of `case` at `cell` (not for the paper model, whose runs are
/// the scenes' own).
pub fn run_dir(runs: &Path, v: usize, case: usize, cell: f64, ppc: u32) -> PathBuf {
    runs.join(format!(
        "{}-h{}mm-ppc{ppc}-{}",
        CASES[case].key,
        cell * 1e3,
        VARIANTS[v].key
    ))
}

/// The run of variant `v` for `case` at `cell`: for the paper model the scenes' own run
/// (`main`), else the variant's (`runs`).
fn find<'a>(
    main: &'a [Outcome],
    runs: &'a [Outcome],
    v: usize,
    case: usize,
    cell: f64,
) -> Option<&'a Outcome> {
    if VARIANTS[v].is_paper() {
        main.iter().find(|r| r.case == case && r.cell == cell)
    } else {
        runs.iter()
            .find(|r| r.variant == Some(v) && r.case == case && r.cell == cell)
    }
}

fn mm(x: f64) -> String {
    if x.is_finite() {
        format!("{:.1}", x * 1e3)
    } else {
        "–".into()
    }
}

/// Failed-zone volume of a run \[m³\]: its particles times their initial volume h_p³, doubled
/// for a half model (a symmetric face through the impact point).
fn failed_volume(r: &Outcome) -> f64 {
    let hp = r.impact.impact.particle_spacing_m;
    r.last().zone.particles as f64 * hp.powi(3) * 2.0
}

/// How `value` stands against the experiment's `target` compared with the reference's
/// `reference` (which is called `what`): closer, farther or as close, within `tol`.
fn closer(value: f64, reference: f64, target: f64, tol: f64, what: &str) -> String {
    let (a, b) = ((value - target).abs(), (reference - target).abs());
    if (a - b).abs() <= tol {
        format!("as close as {what}")
    } else if a < b {
        format!("closer than {what}")
    } else {
        format!("farther than {what}")
    }
}

/// The comparison section (with the mesh sensitivity), from the scenes' own runs `main` and
/// the variants' runs `runs`, at the cell size `at` (the mesh sensitivity between the two
/// finest of `cells`).
pub fn write_section(
    w: &mut String,
    selected: &[usize],
    cells: &[f64],
    at: Option<f64>,
    main: &[Outcome],
    runs: &[Outcome],
) {
    let _ = writeln!(w, "## Variants against the experiment\n");
    let Some(cell) = at else {
        let _ = writeln!(
            w,
            "No comparison was run (`--compare-cells` without cell sizes).\n"
        );
        return;
    };
    write_variants_intro(w, selected, cell, runs);
    let _ = writeln!(
        w,
        "| impact | variant | crater depth [mm] | crater diameter [mm] | failed zone depth basalt / glass [mm] | failed zone radius basalt / glass [mm] | along the interface [mm] | failed volume [cm³] | front basalt / glass [mm] | energy error | wall [s] |\n\
         |---|---|---|---|---|---|---|---|---|---|---|"
    );
    for (case, c) in CASES.iter().enumerate() {
        for &v in selected {
            let Some(r) = find(main, runs, v, case, cell) else {
                let _ = writeln!(
                    w,
                    "| {} | {} | not run (over the budget) | | | | | | | | |",
                    c.label, VARIANTS[v].label
                );
                continue;
            };
            let l = r.last();
            let z = l.zone;
            let _ = writeln!(
                w,
                "| {} | {} | {} | {} | {} / {} | {} / {} | {} | {:.1} | {} / {} | {:+.4} | {:.0} |",
                c.label,
                VARIANTS[v].label,
                mm(l.crater.depth),
                mm(l.crater.diameter),
                mm(z.depth_basalt),
                mm(z.depth_glass),
                mm(z.radius_basalt),
                mm(z.radius_glass),
                mm(z.interface_length),
                failed_volume(r) * 1e6,
                mm(l.front_basalt),
                mm(l.front_glass),
                r.summary.energy_error,
                r.summary.wall_s
            );
        }
        let _ = writeln!(
            w,
            "| {} | paper's simulation (1 mm cells) | {} | {} | | | | | | | |\n\
             | {} | experiment | {} | {} | | | | | | | |",
            c.label,
            mm(c.paper_sim.0),
            mm(c.paper_sim.1),
            c.label,
            mm(c.experiment.0),
            mm(c.experiment.1)
        );
    }
    let _ = writeln!(
        w,
        "\nThe paper's simulated craters (§4): depth 8 and 21 mm, diameter 21 and 29 mm; the \
         experiment's: depth 3.9 and 9.0 mm, diameter 20 and 33 mm (1.0 and 2.2 km/s). The paper \
         reports no failed zone or damage front as numbers (its Figs. 2 and 3 only). Failed \
         volume: the failed-zone particles times their initial volume h_p³, doubled for the \
         half model.\n"
    );
    write_conclusions(w, selected, cell, main, runs);
    write_mesh_sensitivity(w, selected, cells, main, runs);
}

/// What the variants are, the resolution and why, and the experiment's assumptions.
fn write_variants_intro(w: &mut String, selected: &[usize], cell: f64, runs: &[Outcome]) {
    let _ = writeln!(
        w,
        "Variants of the paper model and of its conditions at h = {} mm for both speeds (the \
         report's `--compare-at`), each the scenes with `--set` overrides:\n",
        cell * 1e3
    );
    for &v in selected {
        let var = &VARIANTS[v];
        let scenes = match var.conditions {
            Conditions::Paper => "`scenes/impact-*.toml`",
            Conditions::Experiment => "`scenes/experiment-*.toml`",
        };
        let sets = if var.sets.is_empty() {
            "no overrides".to_string()
        } else {
            var.sets
                .iter()
                .map(|s| format!("`{s}`"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let _ = writeln!(w, "- {} (`{}`): {scenes}, {sets}.", var.label, var.key);
    }
    let point = runs
        .iter()
        .filter(|r| {
            r.variant
                .is_some_and(|v| VARIANTS[v].conditions == Conditions::Experiment)
        })
        .map(|r| r.impact.impact.impact_point_m)
        .next();
    let at = point
        .map(|p| {
            format!(
                ", the impact point P = ({}, {}, {}) mm",
                mm(p[0]),
                mm(p[1]),
                mm(p[2])
            )
        })
        .unwrap_or_default();
    let _ = writeln!(
        w,
        "\nThe experiment's conditions (`scenes/experiment-1.0kms.toml`, \
         `scenes/experiment-2.2kms.toml`; paper §5: \"the impact site was offset into the \
         basalt\", the face opposite the impact site \"was resting on the support table\"). The \
         paper gives neither the offset nor the table; assumed: the impact site 5 mm into the \
         basalt along +y{at}, so that the whole sphere (radius 3.25 mm) lands on basalt near \
         the interface seen through the glass, and the crater and failed zone are measured \
         around that axis; a steel table 20 mm thick reaching 10 mm beyond the cube on every \
         side, elastic (damage off, so no failure; no heating, linear EOS, ρ = 7850 kg/m³, \
         C0 = 4570 m/s, G = 80 GPa), in a velocity field of its own meeting the cube's bottom \
         face through the frictionless pair contact, touching at t = 0 without preload; \
         `[impact] support = \"table\"` keeps it out of every measurement. Gravity is left out: \
         over 77 µs it moves the cube by g t²/2 = 3e-8 m, and the cube's weight (ρ g H ≈ 2.6 \
         kPa) is five orders of magnitude below the basalt's strength.\n"
    );
    let at_cell: Vec<f64> = runs
        .iter()
        .filter(|r| r.cell == cell)
        .map(|r| r.summary.wall_s)
        .collect();
    if !at_cell.is_empty() {
        let mean = at_cell.iter().sum::<f64>() / at_cell.len() as f64;
        let _ = writeln!(
            w,
            "The resolution is the finest that the report's time allows: a \
             run's cost grows as h⁻⁴ (particles ∝ h⁻³, steps ∝ h⁻¹), and the variants' runs at \
             h = {} mm took {:.0} s of wall time on average here, so halving h would take about \
             {:.1} h for the {} of them. The convergence table above shows how much the \
             measurements still change with h: the variants are compared with each other at one \
             resolution.\n",
            cell * 1e3,
            mean,
            16.0 * mean * at_cell.len() as f64 / 3600.0,
            at_cell.len()
        );
    }
}

/// One crater measure's verdict: `what` = `value` against the experiment's `exp`, compared
/// with the reference run's value `base` (with its label) when given and with the paper's
/// simulated `paper`.
fn verdict(
    what: &str,
    value: f64,
    base: Option<(f64, &str)>,
    (paper, exp): (f64, f64),
    tol: f64,
) -> String {
    let mut v = format!(
        "{what} {} mm against the experiment's {} mm, ",
        mm(value),
        mm(exp)
    );
    if let Some((b, label)) = base {
        let _ = write!(
            v,
            "{} ({} mm) and ",
            closer(value, b, exp, tol, &format!("the {label} here")),
            mm(b)
        );
    }
    let _ = write!(
        v,
        "{} ({} mm)",
        closer(value, paper, exp, tol, "the paper's simulation"),
        mm(paper)
    );
    v
}

/// The computed verdicts: each variant's crater against the experiment, compared with the
/// reference variant run here and with the paper's own simulation.
fn write_conclusions(
    w: &mut String,
    selected: &[usize],
    cell: f64,
    main: &[Outcome],
    runs: &[Outcome],
) {
    let Some(&base) = selected.first() else {
        return;
    };
    for (case, c) in CASES.iter().enumerate() {
        let Some(b) = find(main, runs, base, case, cell) else {
            continue;
        };
        let lb = b.last();
        for &v in selected {
            let Some(r) = find(main, runs, v, case, cell) else {
                continue;
            };
            // the crater is measured in steps of h_p: a difference below h_p/2 is no difference
            let tol = 0.5 * r.impact.impact.particle_spacing_m;
            let l = r.last();
            let label = VARIANTS[base].label;
            let (db, wb) = if v == base {
                (None, None)
            } else {
                (
                    Some((lb.crater.depth, label)),
                    Some((lb.crater.diameter, label)),
                )
            };
            let _ = writeln!(
                w,
                "- {}, {} (h = {} mm): {}; {}.",
                c.label,
                VARIANTS[v].label,
                cell * 1e3,
                verdict(
                    "crater depth",
                    l.crater.depth,
                    db,
                    (c.paper_sim.0, c.experiment.0),
                    tol
                ),
                verdict(
                    "diameter",
                    l.crater.diameter,
                    wb,
                    (c.paper_sim.1, c.experiment.1),
                    tol
                ),
            );
        }
    }
    let _ = writeln!(
        w,
        "\nCloser or farther: the distance to the experiment's value, within half a particle \
         spacing (the crater's measuring step) counted as equal.\n"
    );
}

/// Relative change from `a` to `b` \[%\] (NaN when `a` is 0).
fn rel(a: f64, b: f64) -> f64 {
    if a != 0.0 {
        100.0 * (b - a) / a
    } else {
        f64::NAN
    }
}

fn pct(x: f64) -> String {
    if x.is_finite() {
        format!("{x:+.0} %")
    } else {
        "–".into()
    }
}

/// The failed-zone measures of the mesh sensitivity: label and value.
type Measure = (&'static str, fn(&Outcome) -> f64);

const MEASURES: [Measure; 5] = [
    ("depth, basalt", |r| r.last().zone.depth_basalt),
    ("depth, glass", |r| r.last().zone.depth_glass),
    ("radius, basalt", |r| r.last().zone.radius_basalt),
    ("radius, glass", |r| r.last().zone.radius_glass),
    ("volume", failed_volume),
];

/// Mesh sensitivity of the failed zone: each variant marked `mesh`, at the two finest of
/// `cells`; the change from the coarser to the finer, and whether it is smaller than the
/// first variant's.
fn write_mesh_sensitivity(
    w: &mut String,
    selected: &[usize],
    cells: &[f64],
    main: &[Outcome],
    runs: &[Outcome],
) {
    let _ = writeln!(w, "### Mesh sensitivity of the failed zone\n");
    let mut cells = cells.to_vec();
    cells.sort_by(|a, b| b.total_cmp(a));
    cells.dedup();
    let mesh: Vec<usize> = selected
        .iter()
        .copied()
        .filter(|&v| VARIANTS[v].mesh)
        .collect();
    if cells.len() < 2 || mesh.is_empty() {
        let _ = writeln!(
            w,
            "Not run: it needs two `--compare-cells` and a variant marked for it.\n"
        );
        return;
    }
    let (hc, hf) = (cells[cells.len() - 2], cells[cells.len() - 1]);
    let _ = writeln!(
        w,
        "The failed zone of the variants marked for it ({}) at h = {} and {} mm, and its change \
         from the coarser to the finer mesh (depth and radius as in the failed-zone table, \
         volume as above).\n",
        mesh.iter()
            .map(|&v| VARIANTS[v].label)
            .collect::<Vec<_>>()
            .join(", "),
        hc * 1e3,
        hf * 1e3
    );
    let mut head = "| impact | variant |".to_string();
    let mut rule = "|---|---|".to_string();
    for (name, _) in MEASURES {
        let unit = if name == "volume" { "cm³" } else { "mm" };
        let _ = write!(
            head,
            " {name} at {} / {} mm [{unit}] | change |",
            hc * 1e3,
            hf * 1e3
        );
        rule.push_str("---|---|");
    }
    let _ = writeln!(w, "{head}\n{rule}");
    let show = |name: &str, x: f64| {
        if name == "volume" {
            format!("{:.1}", x * 1e6)
        } else {
            mm(x)
        }
    };
    // per case and variant: the relative changes, for the verdicts
    let mut changes: Vec<(usize, usize, Vec<f64>)> = Vec::new();
    for (case, c) in CASES.iter().enumerate() {
        for &v in &mesh {
            let (Some(a), Some(b)) = (find(main, runs, v, case, hc), find(main, runs, v, case, hf))
            else {
                let _ = writeln!(
                    w,
                    "| {} | {} | not run at both (over the budget) |{}",
                    c.label,
                    VARIANTS[v].label,
                    " |".repeat(2 * MEASURES.len() - 1)
                );
                continue;
            };
            let mut row = format!("| {} | {} |", c.label, VARIANTS[v].label);
            let mut ch = Vec::new();
            for (name, f) in MEASURES {
                let d = rel(f(a), f(b));
                let _ = write!(
                    row,
                    " {} / {} | {} |",
                    show(name, f(a)),
                    show(name, f(b)),
                    pct(d)
                );
                ch.push(d);
            }
            let _ = writeln!(w, "{row}");
            changes.push((case, v, ch));
        }
    }
    let _ = writeln!(w);
    let base = mesh[0];
    for (case, v, ch) in changes.iter().filter(|(_, v, _)| *v != base) {
        let Some((_, _, cb)) = changes.iter().find(|(c, b, _)| c == case && *b == base) else {
            continue;
        };
        let verdict: Vec<String> = MEASURES
            .iter()
            .zip(ch.iter().zip(cb))
            .map(|((name, _), (x, y))| {
                let word = if !(x.is_finite() && y.is_finite()) {
                    "not comparable"
                } else if x.abs() < y.abs() {
                    "smaller"
                } else if x.abs() > y.abs() {
                    "larger"
                } else {
                    "the same"
                };
                format!("{name} {} against {} ({word})", pct(*x), pct(*y))
            })
            .collect();
        let _ = writeln!(
            w,
            "- {}, {} against the {}: change from h = {} to {} mm of the failed-zone {}.",
            CASES[*case].label,
            VARIANTS[*v].label,
            VARIANTS[base].label,
            hc * 1e3,
            hf * 1e3,
            verdict.join(", ")
        );
    }
    if mesh.len() < 2 {
        let _ = writeln!(
            w,
            "Of the variants run, only \"{}\" is marked for the mesh sensitivity: nothing to \
             compare it with.",
            VARIANTS[base].label
        );
    }
    let _ = writeln!(w);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_variant_resolves_against_the_library_and_its_scenes_load() {
        let scenes = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
        check(&scenes, VARIANTS).unwrap();
        assert!(VARIANTS[0].is_paper(), "the reference is the paper model");
        for (i, v) in VARIANTS.iter().enumerate() {
            assert!(
                VARIANTS[..i].iter().all(|o| o.key != v.key),
                "{} twice",
                v.key
            );
        }
    }

    /// The experiment's scenes are the paper's with the impact site 5 mm into the basalt
    /// (y > 0) on the symmetry plane x = 0, and a support table under the bottom face inside
    /// the grid, left out of the target; same projectile, speed, impact time and end time.
    #[test]
    fn experiment_scenes_offset_into_the_basalt_on_a_table() {
        let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
        for c in &CASES {
            let load = |f: &str| brittle_core::input::scene::load_file(&dir.join(f), &[]).unwrap();
            let (paper, exp) = (load(c.file), load(c.experiment_file));
            let (gp, ge) = (
                paper.impact.as_ref().unwrap().geometry.clone(),
                exp.impact.as_ref().unwrap().geometry.clone(),
            );
            assert_eq!(ge.point, [0.0, 0.005, 0.05], "{}", c.experiment_file);
            assert_eq!(gp.point, [0.0, 0.0, 0.05]);
            assert!((ge.t_impact - gp.t_impact).abs() < 1e-15);
            assert_eq!(
                (ge.speed, ge.projectile_radius),
                (gp.speed, gp.projectile_radius)
            );
            assert_eq!(exp.solver.end_time, paper.solver.end_time);
            let spec = exp.impact.as_ref().unwrap();
            let table = &exp.bodies[spec.support.expect("a support body")];
            let basalt = spec.basalt.unwrap();
            let b = exp.bodies.iter().find(|b| b.material == basalt).unwrap();
            // the impact point lies on the basalt's top face
            let (blo, bhi) = b.geometry.bounds();
            assert!(ge.point[1] > blo[1] && ge.point[1] < bhi[1] && bhi[2] == ge.top);
            // the table: under the cube's bottom face z = -50 mm, in a field of its own,
            // inside the grid
            let (tlo, thi) = table.geometry.bounds();
            assert_eq!(thi[2], -0.05);
            assert!(exp
                .bodies
                .iter()
                .all(|o| std::ptr::eq(o, table) || o.field != table.field));
            let s = &exp.solver;
            for d in 0..3 {
                let top = s.origin[d] + s.cell_size * s.ncell[d] as f64;
                assert!(tlo[d] >= s.origin[d] && thi[d] <= top + 1e-12, "axis {d}");
            }
        }
    }

    #[test]
    fn a_variant_with_an_unknown_property_is_refused_naming_it() {
        let scenes = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
        let bad = Variant {
            key: "bad",
            label: "+ nothing",
            conditions: Conditions::Paper,
            sets: &[
                "materials.basalt.flaw_density=1e18",
                "materials.basalt.no_such_property=1",
            ],
            mesh: false,
            cost: 1.0,
        };
        let e = check(&scenes, &[bad]).unwrap_err();
        assert!(
            e.contains("variant \"bad\"") && e.contains("sets the property `no_such_property`"),
            "{e}"
        );
        // an admissible override of a known property passes, an inadmissible one names the key
        let ok = Variant {
            sets: &["materials.basalt.flaw_density=1e18"],
            ..bad
        };
        check(&scenes, &[ok]).unwrap();
        let out_of_range = Variant {
            sets: &["materials.basalt.flaw_density=-1"],
            ..bad
        };
        let e = check(&scenes, &[out_of_range]).unwrap_err();
        assert!(e.contains("flaw_density"), "{e}");
    }

    #[test]
    fn an_unknown_property_is_named() {
        assert_eq!(
            unknown_property("materials.basalt.no_such_property=1"),
            Some("no_such_property")
        );
        assert_eq!(unknown_property("materials.basalt.flaw_density=1e18"), None);
        assert_eq!(unknown_property("materials.basalt.preset=\"pyrex\""), None);
        assert_eq!(unknown_property("materials.basalt.damage=\"off\""), None);
        assert_eq!(unknown_property("grid.cell_size=0.004"), None);
    }

    #[test]
    fn selection_follows_the_table_and_names_an_unknown_key() {
        assert_eq!(
            select(&[]).unwrap(),
            (0..VARIANTS.len()).collect::<Vec<_>>()
        );
        let at = |key: &str| VARIANTS.iter().position(|v| v.key == key).unwrap();
        assert_eq!(
            select(&["experiment".into(), "paper".into()]).unwrap(),
            vec![at("paper"), at("experiment")],
            "table order, not the order asked"
        );
        let e = select(&["nope".into()]).unwrap_err();
        assert!(e.contains("--variants: unknown variant \"nope\""), "{e}");
    }

    #[test]
    fn closer_compares_distances_to_the_target() {
        // target 9: 10 is 1 away, 21 is 12 away
        assert_eq!(closer(10.0, 21.0, 9.0, 0.5, "x"), "closer than x");
        assert_eq!(closer(21.0, 10.0, 9.0, 0.5, "x"), "farther than x");
        // 8.6 and 9.3 are 0.4 and 0.3 away: equal within 0.5
        assert_eq!(closer(8.6, 9.3, 9.0, 0.5, "x"), "as close as x");
    }
}

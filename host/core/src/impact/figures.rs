//! PNG figures of one impact run (plotters): the damage field on the symmetry plane at the
//! end time (like the paper's Fig. 2), the damage-front position against time with the P- and
//! S-wave lines (like its Fig. 3).

use std::ops::Range;
use std::path::Path;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::impact::{ImpactRecord, ImpactTracker, PlanePoint, WaveSpeeds};
use tonge_ramesh::numfmt::plain;

fn err(x: impl std::fmt::Display) -> String {
    format!("plot: {x}")
}

/// Dark violet (0) → teal → yellow (1): viridis (Smith & van der Walt's map, matplotlib's
/// default; plotters' control points), perceptually uniform with lightness rising
/// monotonically, so equal steps of damage read as equal steps of colour (also in grey).
pub fn viridis(t: f64) -> RGBColor {
    use plotters::style::colors::colormaps::{ColorMap, ViridisRGB};
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    ViridisRGB.get_color(t as f32)
}

/// Colour of the projectile's particles in the damage figure (not coloured by damage).
pub const PROJECTILE_GREY: RGBColor = RGBColor(150, 150, 150);

/// One panel of the damage figure.
#[derive(Clone, Debug)]
pub struct PlanePanel {
    /// Caption.
    pub title: String,
    /// Particles of the plane layer.
    pub points: Vec<PlanePoint>,
    /// Particle spacing \[m\] (the side of each drawn square).
    pub spacing: f64,
    /// Name of the lateral axis ("y").
    pub lateral_axis: String,
    /// The slice the particles come from, e.g. "x = 0 mm (symmetry plane)".
    pub slice: String,
    /// Names of the target materials on the negative and the positive lateral side (empty
    /// when none), written in the panel's upper corners.
    pub sides: [String; 2],
}

/// The damage field on the symmetry plane: each particle of the layer next to the plane is a
/// square of the particle spacing at its current position, coloured by damage from 0 to
/// `scale` (viridis); projectile particles grey, with a legend. Panels side by side with one
/// colour bar, on which the damage-front `threshold` is marked.
pub fn damage_planes(
    path: &Path,
    panels: &[PlanePanel],
    scale: f64,
    threshold: f64,
) -> Result<(), String> {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in panels {
        for q in &p.points {
            let s = 0.5 * p.spacing;
            lo[0] = lo[0].min(q.lateral - s);
            hi[0] = hi[0].max(q.lateral + s);
            lo[1] = lo[1].min(q.height - s);
            hi[1] = hi[1].max(q.height + s);
        }
    }
    if !lo[0].is_finite() {
        (lo, hi) = ([-0.01, -0.01], [0.01, 0.01]);
    }
    let mm = |x: f64| x * 1e3;
    let (pw, ph) = (520u32, 560u32);
    let bar = 170u32;
    let n = panels.len().max(1) as u32;
    let root = BitMapBackend::new(path, (pw * n + bar, ph)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (left, right) = root.split_horizontally(pw * n);
    let areas = left.split_evenly((1, n as usize));
    for (panel, area) in panels.iter().zip(&areas) {
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(mm(lo[0])..mm(hi[0]), mm(lo[1])..mm(hi[1]))
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(format!(
                "{} [mm]; particles of the slice {}",
                panel.lateral_axis, panel.slice
            ))
            .y_desc("height above the target's top face [mm]")
            .draw()
            .map_err(err)?;
        let s = 0.5 * panel.spacing;
        let square = |q: &PlanePoint, colour: RGBColor| {
            Rectangle::new(
                [
                    (mm(q.lateral - s), mm(q.height - s)),
                    (mm(q.lateral + s), mm(q.height + s)),
                ],
                colour.filled(),
            )
        };
        chart
            .draw_series(
                panel
                    .points
                    .iter()
                    .filter(|q| q.target)
                    .map(|q| square(q, viridis(q.damage / scale))),
            )
            .map_err(err)?;
        let projectile: Vec<&PlanePoint> = panel.points.iter().filter(|q| !q.target).collect();
        if !projectile.is_empty() {
            chart
                .draw_series(projectile.iter().map(|q| square(q, PROJECTILE_GREY)))
                .map_err(err)?
                .label("projectile (grey, not coloured by damage)")
                .legend(|(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 10, y + 5)], PROJECTILE_GREY.filled())
                });
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(SeriesLabelPosition::LowerMiddle)
                .label_font(("sans-serif", 14))
                .draw()
                .map_err(err)?;
        }
        // the target materials, each on its side of the impact point, in the lower corners
        // (far from the impact, undamaged: the dark end of the map, so in white)
        let style = ("sans-serif", 18).into_font().color(&WHITE);
        let (x0, x1) = (mm(lo[0]), mm(hi[0]));
        let y = mm(lo[1]) + 0.12 * (mm(hi[1]) - mm(lo[1]));
        for (k, name) in panel.sides.iter().enumerate() {
            if name.is_empty() {
                continue;
            }
            let (x, pos) = if k == 0 {
                (x0 + 0.03 * (x1 - x0), Pos::new(HPos::Left, VPos::Bottom))
            } else {
                (x1 - 0.03 * (x1 - x0), Pos::new(HPos::Right, VPos::Bottom))
            };
            let label = if k == 0 {
                format!("<- {name} ({} < 0)", panel.lateral_axis)
            } else {
                format!("{name} ({} > 0) ->", panel.lateral_axis)
            };
            chart
                .draw_series(std::iter::once(Text::new(
                    label,
                    (x, y),
                    style.clone().pos(pos),
                )))
                .map_err(err)?;
        }
    }
    let mut cb = ChartBuilder::on(&right)
        .margin_top(40)
        .margin_bottom(50)
        .margin_right(10)
        .y_label_area_size(45)
        .caption("damage D", ("sans-serif", 16))
        .build_cartesian_2d(0.0..1.0, 0.0..scale)
        .map_err(err)?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_label_style(("sans-serif", 14))
        .y_label_formatter(&|v| format!("{v:.2}"))
        .draw()
        .map_err(err)?;
    let steps = 100;
    cb.draw_series((0..steps).map(|k| {
        let a = scale * k as f64 / steps as f64;
        let b = scale * (k + 1) as f64 / steps as f64;
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            viridis((a + b) / (2.0 * scale)).filled(),
        )
    }))
    .map_err(err)?;
    if threshold > 0.0 && threshold <= scale {
        // the damage front's threshold: a line across the bar, labelled
        cb.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, threshold), (1.0, threshold)],
            RED.stroke_width(3),
        )))
        .map_err(err)?;
        cb.draw_series(std::iter::once(Text::new(
            format!("front: D >= {}", plain(threshold)),
            (0.04, threshold),
            ("sans-serif", 12)
                .into_font()
                .color(&WHITE)
                .pos(Pos::new(HPos::Left, VPos::Bottom)),
        )))
        .map_err(err)?;
    }
    root.present().map_err(err)?;
    Ok(())
}

/// Damage-front history of one run, times after impact.
#[derive(Clone, Debug, Default)]
pub struct FrontRun {
    /// Legend prefix, e.g. "2.2 km/s".
    pub label: String,
    /// Time after impact \[s\].
    pub t: Vec<f64>,
    /// Damage front in basalt \[m\] (None when not measured).
    pub basalt: Option<Vec<f64>>,
    /// Damage front in glass \[m\].
    pub glass: Option<Vec<f64>>,
}

impl FrontRun {
    /// From measurements, with the impact time `t_impact`; `basalt` / `glass` say which
    /// fronts were measured. Points before the impact are left out.
    pub fn from_records(
        label: &str,
        records: &[ImpactRecord],
        t_impact: f64,
        basalt: bool,
        glass: bool,
    ) -> FrontRun {
        let r: Vec<&ImpactRecord> = records.iter().filter(|r| r.time >= t_impact).collect();
        FrontRun {
            label: label.to_string(),
            t: r.iter().map(|r| r.time - t_impact).collect(),
            basalt: basalt.then(|| r.iter().map(|r| r.front_basalt).collect()),
            glass: glass.then(|| r.iter().map(|r| r.front_glass).collect()),
        }
    }

    /// From a tracker's measurements.
    pub fn from_tracker(t: &ImpactTracker, label: &str) -> FrontRun {
        FrontRun::from_records(
            label,
            &t.records,
            t.spec.geometry.t_impact,
            t.spec.basalt.is_some(),
            t.spec.glass.is_some(),
        )
    }
}

/// Line colours, one per run (fronts) or per line (convergence: four lines per impact).
pub const RUN_COLOURS: [RGBColor; 8] = [
    RGBColor(200, 30, 30),
    RGBColor(30, 60, 200),
    RGBColor(230, 140, 0),
    RGBColor(20, 140, 40),
    RGBColor(150, 60, 160),
    RGBColor(0, 170, 190),
    RGBColor(120, 80, 30),
    RGBColor(230, 90, 160),
];

/// Damage-front position against time after impact for each run (basalt solid, glass dashed),
/// with the P-wave (solid) and S-wave (dashed) lines of each material (black: glass, grey:
/// basalt), clipped at `max_distance` (the farthest target point) \[m\]; the title states the
/// damage `threshold` that defines the front.
pub fn fronts(
    path: &Path,
    runs: &[FrontRun],
    waves: &[WaveSpeeds],
    max_distance: f64,
    threshold: f64,
) -> Result<(), String> {
    let us = |t: f64| t * 1e6;
    let mm = |x: f64| x * 1e3;
    let t_end = runs
        .iter()
        .flat_map(|r| r.t.last().copied())
        .fold(1e-6, f64::max);
    let y_max = mm(max_distance.max(1e-3)) * 1.05;
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let mut chart = titled_chart(
        &root,
        &format!(
            "damage front (farthest point with D >= {}) and waves from the impact point",
            plain(threshold)
        ),
        0.0..us(t_end),
        0.0..y_max,
    )
    .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("time after impact [us]")
        .y_desc("distance from the impact point [mm]")
        .draw()
        .map_err(err)?;
    for w in waves {
        let colour = if w.label == "glass" {
            RGBColor(0, 0, 0)
        } else {
            RGBColor(130, 130, 130)
        };
        for (kind, c) in [("P", w.p), ("S", w.s)] {
            let t_hit = (y_max / 1e3 / c).min(t_end);
            let pts = vec![(0.0, 0.0), (us(t_hit), mm(c * t_hit))];
            let label = format!("{kind}-wave, {} ({c:.0} m/s)", w.label);
            let style = colour.stroke_width(1);
            if kind == "P" {
                chart
                    .draw_series(LineSeries::new(pts, style))
                    .map_err(err)?
                    .label(label)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
            } else {
                chart
                    .draw_series(DashedLineSeries::new(pts, 6, 4, style))
                    .map_err(err)?
                    .label(label)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 6, y)], style));
            }
        }
    }
    for (k, r) in runs.iter().enumerate() {
        let colour = RUN_COLOURS[k % RUN_COLOURS.len()];
        if let Some(b) = &r.basalt {
            let pts: Vec<(f64, f64)> = r.t.iter().zip(b).map(|(&t, &x)| (us(t), mm(x))).collect();
            let style = colour.stroke_width(2);
            chart
                .draw_series(LineSeries::new(pts, style))
                .map_err(err)?
                .label(format!("{}: basalt", r.label))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
        }
        if let Some(g) = &r.glass {
            let pts: Vec<(f64, f64)> = r.t.iter().zip(g).map(|(&t, &x)| (us(t), mm(x))).collect();
            let style = colour.stroke_width(2);
            chart
                .draw_series(DashedLineSeries::new(pts, 8, 5, style))
                .map_err(err)?
                .label(format!("{}: glass", r.label))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 8, y)], style));
        }
    }
    legend_and_present(&mut chart, &root, SeriesLabelPosition::LowerRight).map_err(err)
}

/// A chart with f64 axes.
pub type LineChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A chart on `root` over `x` × `y` with the layout of the line figures: a 20-point
/// `title`, a margin of 12 and label areas of 45 (x) and 60 (y) pixels.
pub fn titled_chart<'a, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, Shift>,
    title: &str,
    x: Range<f64>,
    y: Range<f64>,
) -> Result<LineChart<'a, DB>, DrawingAreaErrorKind<DB::ErrorType>> {
    ChartBuilder::on(root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(x, y)
}

/// Draws the legend of `chart` (white box, black border) at `position` and writes `root`
/// out: the last step of every figure with a legend.
pub fn legend_and_present<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    root: &DrawingArea<DB, Shift>,
    position: SeriesLabelPosition,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(position)
        .draw()?;
    root.present()
}

//! Figures over several impact runs: crater and failed-zone size against cell size.

use std::path::Path;

use brittle_core::impact::figures::{legend_and_present, titled_chart, RUN_COLOURS};
use plotters::prelude::*;

fn err(x: impl std::fmt::Display) -> String {
    format!("plot: {x}")
}

/// One line of the convergence figure: a value against cell size.
#[derive(Clone, Debug)]
pub struct ConvergenceLine {
    /// Legend label.
    pub label: String,
    /// (cell size \[m\], value \[m\]).
    pub points: Vec<(f64, f64)>,
    /// The paper's simulated value \[m\] (a horizontal line in the same colour).
    pub paper: Option<f64>,
}

/// Crater and failed-zone sizes against cell size, with the paper's simulated values as
/// horizontal dotted lines.
pub fn convergence(path: &Path, lines: &[ConvergenceLine]) -> Result<(), String> {
    let mm = |x: f64| x * 1e3;
    let (mut hmax, mut vmax) = (0.0f64, 1e-3f64);
    for l in lines {
        for &(h, v) in &l.points {
            hmax = hmax.max(h);
            vmax = vmax.max(v);
        }
        if let Some(p) = l.paper {
            vmax = vmax.max(p);
        }
    }
    if !(hmax > 0.0) {
        hmax = 2e-3;
    }
    let root = BitMapBackend::new(path, (800, 520)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let mut chart = titled_chart(
        &root,
        "crater and failed zone against cell size",
        0.0..mm(hmax) * 1.1,
        0.0..mm(vmax) * 1.15,
    )
    .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("cell size h [mm]")
        .y_desc("[mm]")
        .draw()
        .map_err(err)?;
    for (k, l) in lines.iter().enumerate() {
        let colour = RUN_COLOURS[k % RUN_COLOURS.len()];
        let style = colour.stroke_width(2);
        let pts: Vec<(f64, f64)> = l.points.iter().map(|&(h, v)| (mm(h), mm(v))).collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), style))
            .map_err(err)?
            .label(l.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 4, colour.filled())))
            .map_err(err)?;
        if let Some(p) = l.paper {
            let thin = colour.stroke_width(1);
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(0.0, mm(p)), (mm(hmax) * 1.1, mm(p))],
                    2,
                    4,
                    thin,
                ))
                .map_err(err)?;
        }
    }
    legend_and_present(&mut chart, &root, SeriesLabelPosition::UpperLeft).map_err(err)
}

#[cfg(test)]
mod tests {
    use super::*;
    use brittle_core::impact::figures::{damage_planes, fronts, viridis, FrontRun, PlanePanel};
    use brittle_core::impact::{PlanePoint, WaveSpeeds};

    /// Relative luminance (Rec. 709 weights on the sRGB values).
    fn luminance(c: RGBColor) -> f64 {
        0.2126 * c.0 as f64 + 0.7152 * c.1 as f64 + 0.0722 * c.2 as f64
    }

    #[test]
    fn viridis_ends_and_rising_lightness() {
        // viridis runs from dark violet #440154 to yellow (#FDE725; plotters' last control
        // point is 254, 232, 37)
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(254, 232, 37));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        assert_eq!(viridis(2.0), viridis(1.0));
        // perceptually ordered: lightness rises with damage (jet's falls past yellow)
        let l: Vec<f64> = (0..=50)
            .map(|k| luminance(viridis(k as f64 / 50.0)))
            .collect();
        assert!(l.windows(2).all(|w| w[1] > w[0]), "{l:?}");
    }

    #[test]
    fn figures_write_pngs() {
        let dir = std::env::temp_dir().join(format!("brittle-figures-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let pts: Vec<PlanePoint> = (0..400)
            .map(|k| PlanePoint {
                lateral: 0.001 * (k % 20) as f64 - 0.01,
                height: -0.001 * (k / 20) as f64,
                damage: 0.3 * (k % 20) as f64 / 20.0,
                failed: false,
                target: k > 3,
            })
            .collect();
        let panel = PlanePanel {
            title: "test".into(),
            points: pts,
            spacing: 0.001,
            lateral_axis: "y".into(),
            slice: "x = 0 mm (symmetry plane)".into(),
            sides: ["glass".into(), "basalt".into()],
        };
        let p = dir.join("plane.png");
        damage_planes(&p, &[panel.clone(), panel], 0.3, 0.1).unwrap();
        assert!(std::fs::metadata(&p).unwrap().len() > 1000);
        let run = FrontRun {
            label: "run".into(),
            t: vec![0.0, 1e-6, 2e-6],
            basalt: Some(vec![0.0, 0.002, 0.004]),
            glass: Some(vec![0.0, 0.003, 0.006]),
        };
        let waves = [WaveSpeeds {
            label: "glass",
            p: 6000.0,
            s: 3500.0,
        }];
        let f = dir.join("fronts.png");
        fronts(&f, &[run], &waves, 0.1, 0.1).unwrap();
        assert!(std::fs::metadata(&f).unwrap().len() > 1000);
        let c = dir.join("conv.png");
        let line = ConvergenceLine {
            label: "depth".into(),
            points: vec![(0.004, 0.01), (0.002, 0.012)],
            paper: Some(0.008),
        };
        convergence(&c, &[line]).unwrap();
        assert!(std::fs::metadata(&c).unwrap().len() > 1000);
        let _ = std::fs::remove_dir_all(&dir);
    }
}

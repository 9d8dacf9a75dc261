//! The trade-off plots: per sensor group, the relative error against the
//! reference (solid) and the reported relative σ (dashed) against wall
//! time, log–log, one colour per configuration (plotters' SVG backend).

use super::{Config, GroupTrade};
use plotters::prelude::*;
use std::path::Path;

/// A colour per configuration: hue by estimator, shade by heuristic and
/// sampler.
fn colour(c: &Config, all: &[Config]) -> RGBColor {
    let i = all.iter().position(|x| x == c).unwrap_or(0);
    let palette = [
        RGBColor(31, 119, 180),
        RGBColor(174, 199, 232),
        RGBColor(23, 190, 207),
        RGBColor(158, 218, 229),
        RGBColor(214, 39, 40),
        RGBColor(255, 152, 150),
        RGBColor(227, 119, 194),
        RGBColor(247, 182, 210),
        RGBColor(44, 160, 44),
        RGBColor(152, 223, 138),
        RGBColor(188, 189, 34),
        RGBColor(219, 219, 141),
    ];
    palette[i % palette.len()]
}

/// Write the plot of one group to `path` (an SVG file).
pub fn plot_group(path: &Path, g: &GroupTrade, configs: &[Config]) -> Result<(), String> {
    let fail = |e: &dyn std::fmt::Display| format!("{}: cannot draw the plot: {e}", path.display());
    let positive = |x: f64| x.is_finite() && x > 0.0;
    let pts: Vec<_> = g
        .points
        .iter()
        .filter(|p| positive(p.time_s) && positive(p.rel_std_error))
        .collect();
    let (mut t0, mut t1, mut e0, mut e1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for p in &pts {
        t0 = t0.min(p.time_s);
        t1 = t1.max(p.time_s);
        for e in [p.rel_error, p.rel_std_error]
            .into_iter()
            .filter(|&e| positive(e))
        {
            e0 = e0.min(e);
            e1 = e1.max(e);
        }
    }
    if pts.is_empty() || t0 >= t1 || e0 >= e1 {
        (t0, t1, e0, e1) = (1e-3, 1.0, 1e-4, 1.0);
    }
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "{}: relative error (solid) and reported σ (dashed)",
                g.sensor
            ),
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(
            (t0 / 1.5..t1 * 1.5).log_scale(),
            (e0 / 2.0..e1 * 2.0).log_scale(),
        )
        .map_err(|e| fail(&e))?;
    chart
        .configure_mesh()
        .x_desc("wall time [s]")
        .y_desc("relative error")
        .x_label_formatter(&|x| format!("{x:.0e}"))
        .y_label_formatter(&|y| format!("{y:.0e}"))
        .draw()
        .map_err(|e| fail(&e))?;
    for c in configs {
        let line: Vec<_> = pts.iter().filter(|p| p.config == *c).collect();
        if line.is_empty() {
            continue;
        }
        let col = colour(c, configs);
        let err: Vec<(f64, f64)> = line
            .iter()
            .filter(|p| positive(p.rel_error))
            .map(|p| (p.time_s, p.rel_error))
            .collect();
        let sig: Vec<(f64, f64)> = line.iter().map(|p| (p.time_s, p.rel_std_error)).collect();
        chart
            .draw_series(LineSeries::new(err, col.stroke_width(2)))
            .map_err(|e| fail(&e))?
            .label(c.label())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2)));
        chart
            .draw_series(DashedLineSeries::new(sig, 6, 4, col.stroke_width(1)))
            .map_err(|e| fail(&e))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerLeft)
        .draw()
        .map_err(|e| fail(&e))?;
    root.present().map_err(|e| fail(&e))?;
    Ok(())
}

/// A file name for a sensor: letters, digits, `-` and `_` kept, anything
/// else `_`.
pub fn file_name(sensor: &str) -> String {
    let s: String = sensor
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() {
        "sensor".into()
    } else {
        s
    }
}

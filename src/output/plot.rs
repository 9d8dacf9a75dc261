//! Plots of patch grids (`radsense run ... --plot DIR`, docs/formats.md):
//! for every `patches` sensor laid out as a grid on a rectangle, an SVG
//! map `DIR/<sensor>.svg` drawn with the plotters crate, as lighting
//! engineers read a work plane: each patch in false colour (viridis, on a
//! linear scale from 0 to a round number at or above the largest value),
//! isolines at round values with their labels, a colour bar labelled in
//! the sensor's unit, and in the title the minimum, mean and maximum, the
//! uniformity min/mean and the largest relative standard error.
//!
//! The map is seen from the grid's front side: x runs along `u` and y
//! along `v`, from the corner center − u − v, so that bin j·nu + i (i
//! along u, j along v, docs/formats.md) sits in column i and row j from
//! the bottom, and u × v points toward the viewer.

use super::false_color;
use super::Row;
use crate::geometry::Shape;
use crate::run::RunResult;
use crate::scene::Scene;
use crate::sensor::patches::PatchLayout;
use crate::sensor::SensorKind;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// A patch grid's values and its size, what a plot needs.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid<'a> {
    /// Sensor name (the title and the file name).
    pub name: &'a str,
    /// Unit symbol of the values.
    pub unit: &'a str,
    /// Cells along u and along v.
    pub nu: usize,
    /// Cells along v.
    pub nv: usize,
    /// Full edge lengths 2|u| and 2|v| of the rectangle [m].
    pub size: [f64; 2],
    /// Value per bin, j·nu + i.
    pub values: Vec<f64>,
    /// Standard error per bin, in the same unit.
    pub errors: Vec<f64>,
}

/// A round step near `range / count`: 1, 2 or 5 times a power of ten.
pub fn nice_step(range: f64, count: f64) -> f64 {
    if !(range > 0.0 && range.is_finite()) {
        return 1.0;
    }
    let raw = range / count;
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    p * if m <= 1.0 {
        1.0
    } else if m <= 2.0 {
        2.0
    } else if m <= 5.0 {
        5.0
    } else {
        10.0
    }
}

/// The isolines of `level` through a grid of point values `z` (`nx` × `ny`,
/// x-major rows: z[j·nx + i] at (x[i], y[j])), by marching squares with
/// linear interpolation along the cell edges; a saddle is split by the
/// cell's mean. Returns segments as pairs of points.
pub fn isolines(
    z: &[f64],
    nx: usize,
    ny: usize,
    x: &[f64],
    y: &[f64],
    level: f64,
) -> Vec<[(f64, f64); 2]> {
    let mut out = Vec::new();
    if nx < 2 || ny < 2 {
        return out;
    }
    let at = |i: usize, j: usize| z[j * nx + i];
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            // Corners counter-clockwise from (i, j).
            let c = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let v = c.map(|(a, b)| at(a, b));
            let above = v.map(|x| x >= level);
            let mut cuts: Vec<(usize, (f64, f64))> = Vec::new();
            for e in 0..4 {
                let (a, b) = (e, (e + 1) % 4);
                if above[a] != above[b] {
                    let t = (level - v[a]) / (v[b] - v[a]);
                    let (pa, pb) = (c[a], c[b]);
                    let px = x[pa.0] + t * (x[pb.0] - x[pa.0]);
                    let py = y[pa.1] + t * (y[pb.1] - y[pa.1]);
                    cuts.push((e, (px, py)));
                }
            }
            match cuts.len() {
                2 => out.push([cuts[0].1, cuts[1].1]),
                4 => {
                    // Saddle: corners 0 and 2 are on one side. If the centre
                    // is on their side, they connect through it.
                    let centre = v.iter().sum::<f64>() / 4.0 >= level;
                    let p = |e: usize| cuts[e].1;
                    if centre == above[0] {
                        out.push([p(0), p(1)]);
                        out.push([p(2), p(3)]);
                    } else {
                        out.push([p(3), p(0)]);
                        out.push([p(1), p(2)]);
                    }
                }
                _ => {}
            }
        }
    }
    out
}

/// Draws the map of `grid` as an SVG document.
pub fn svg(grid: &Grid) -> Result<String, String> {
    let fail = |e: String| format!("cannot draw the plot of {:?}: {e}", grid.name);
    let n = grid.values.len().max(1) as f64;
    let (lo, hi) = grid
        .values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let mean = grid.values.iter().sum::<f64>() / n;
    let worst_rel = grid
        .values
        .iter()
        .zip(&grid.errors)
        .map(|(&v, &e)| if v != 0.0 { e / v.abs() } else { 0.0 })
        .fold(0.0, f64::max);
    // The scale: 0 … a round number at or above the largest value.
    let step = nice_step(hi.max(0.0), 5.0);
    let top = if hi > 0.0 {
        (hi / step).ceil() * step
    } else {
        1.0
    };
    let [lu, lv] = grid.size;
    let plot_w = 560.0;
    let plot_h = (plot_w * lv / lu).clamp(160.0, 840.0);
    let (w, h) = (plot_w as u32 + 230, plot_h as u32 + 110);
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
        let (left, right) = root.split_horizontally(w - 130);
        let uniformity = if mean > 0.0 { lo / mean } else { 0.0 };
        let title = format!(
            "{} [{}]: min {}, mean {}, max {}, min/mean {:.2}, σ/value ≤ {:.1e}",
            grid.name,
            grid.unit,
            false_color::label(lo),
            false_color::label(mean),
            false_color::label(hi),
            uniformity,
            worst_rel
        );
        let mut chart = ChartBuilder::on(&left)
            .caption(title, ("sans-serif", 15))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..lu, 0.0..lv)
            .map_err(|e| fail(e.to_string()))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("along u [m]")
            .y_desc("along v [m]")
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 14))
            .draw()
            .map_err(|e| fail(e.to_string()))?;
        let (du, dv) = (lu / grid.nu as f64, lv / grid.nv as f64);
        let cells = (0..grid.nv).flat_map(|j| (0..grid.nu).map(move |i| (i, j)));
        chart
            .draw_series(cells.map(|(i, j)| {
                let [r, g, b] = false_color::color(grid.values[j * grid.nu + i], top);
                let (x0, y0) = (i as f64 * du, j as f64 * dv);
                Rectangle::new([(x0, y0), (x0 + du, y0 + dv)], RGBColor(r, g, b).filled())
            }))
            .map_err(|e| fail(e.to_string()))?;
        // Isolines through the cell centres, at round values inside the range.
        let xs: Vec<f64> = (0..grid.nu).map(|i| (i as f64 + 0.5) * du).collect();
        let ys: Vec<f64> = (0..grid.nv).map(|j| (j as f64 + 0.5) * dv).collect();
        let iso_step = nice_step(hi - lo, 6.0);
        let mut level = (lo / iso_step).floor() * iso_step + iso_step;
        while level < hi && hi > lo {
            let segs = isolines(&grid.values, grid.nu, grid.nv, &xs, &ys, level);
            let ink = if level > 0.6 * top { BLACK } else { WHITE };
            if let Some(mid) = segs.get(segs.len() / 2) {
                let p = ((mid[0].0 + mid[1].0) / 2.0, (mid[0].1 + mid[1].1) / 2.0);
                chart
                    .draw_series(std::iter::once(Text::new(
                        false_color::label(level),
                        p,
                        ("sans-serif", 11).into_font().color(&ink),
                    )))
                    .map_err(|e| fail(e.to_string()))?;
            }
            chart
                .draw_series(
                    segs.into_iter()
                        .map(|s| PathElement::new(vec![s[0], s[1]], ink.stroke_width(1))),
                )
                .map_err(|e| fail(e.to_string()))?;
            level += iso_step;
        }
        // The colour bar, labelled in the unit.
        let mut bar = ChartBuilder::on(&right)
            .margin_top(40)
            .margin_bottom(52)
            .margin_right(8)
            .right_y_label_area_size(70)
            .build_cartesian_2d(0.0..1.0, 0.0..top)
            .map_err(|e| fail(e.to_string()))?;
        bar.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(grid.unit)
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 14))
            .y_label_formatter(&|v| false_color::label(*v))
            .draw()
            .map_err(|e| fail(e.to_string()))?;
        let slices = 128;
        bar.draw_series((0..slices).map(|k| {
            let (a, b) = (k as f64 / slices as f64, (k + 1) as f64 / slices as f64);
            let [r, g, bl] = false_color::color(a + 0.5 / slices as f64, 1.0);
            Rectangle::new(
                [(0.0, a * top), (1.0, b * top)],
                RGBColor(r, g, bl).filled(),
            )
        }))
        .map_err(|e| fail(e.to_string()))?;
        root.present().map_err(|e| fail(e.to_string()))?;
    }
    Ok(out)
}

/// The patch grids of a run: (group index, its [`Grid`]). Groups the
/// estimator cannot reach and patches that are not a grid (whole shapes,
/// per-triangle bins) are left out.
pub fn grids<'a>(scene: &'a Scene, result: &RunResult) -> Vec<(usize, Grid<'a>)> {
    let mut out = Vec::new();
    for (k, (g, r)) in scene.sensors.iter().zip(&result.groups).enumerate() {
        let Some((nu, nv, size)) = layout(g) else {
            continue;
        };
        if r.unreachable.is_some() {
            continue;
        }
        let bins = g.bins() as usize;
        out.push((
            k,
            Grid {
                name: &g.name,
                unit: g.unit.symbol(),
                nu,
                nv,
                size,
                values: (0..bins).map(|b| r.tally.mean(b)).collect(),
                errors: (0..bins).map(|b| r.tally.std_error(b)).collect(),
            },
        ));
    }
    out
}

/// A patch grid's cells along u and v and its edge lengths [m]; `None`
/// for other sensors (whole shapes, per-triangle bins, probes, …).
fn layout(g: &crate::sensor::SensorGroup) -> Option<(usize, usize, [f64; 2])> {
    let SensorKind::Patches(p) = &g.kind else {
        return None;
    };
    let PatchLayout::Grid { rect, nu, nv, .. } = &p.layout else {
        return None;
    };
    let Shape::Rectangle { u, v, .. } = rect else {
        return None;
    };
    Some((
        *nu as usize,
        *nv as usize,
        [2.0 * u.length(), 2.0 * v.length()],
    ))
}

/// A grid whose name and unit it owns: one channel of a spectral run's
/// patch grid.
pub struct ChannelGrid {
    /// `<sensor> (<channel>)`: the title.
    pub name: String,
    /// `<sensor>-<channel>`: the file name's stem (made safe when written).
    pub file: String,
    /// The channel's unit.
    pub unit: String,
    /// The layout and values.
    pub grid: Grid<'static>,
}

/// The patch grids of a spectral run, one per grid sensor and channel,
/// from its rows (the channels: weighted sums of the bands). A channel
/// that has a bin without a value is left out, as an unreachable group is
/// by [`grids`].
pub fn channel_grids(scene: &Scene, rows: &[Row]) -> Vec<ChannelGrid> {
    let mut out = Vec::new();
    for g in &scene.sensors {
        let Some((nu, nv, size)) = layout(g) else {
            continue;
        };
        let mine: Vec<&Row> = rows.iter().filter(|r| r.sensor == g.name).collect();
        let mut channels: Vec<Option<&str>> = Vec::new();
        for r in &mine {
            if !channels.contains(&r.channel) {
                channels.push(r.channel);
            }
        }
        for c in channels {
            let cells: Vec<&&Row> = mine.iter().filter(|r| r.channel == c).collect();
            let Some(values) = cells.iter().map(|r| r.value).collect::<Option<Vec<f64>>>() else {
                continue;
            };
            if values.len() != g.bins() as usize {
                continue;
            }
            out.push(ChannelGrid {
                name: match c {
                    Some(c) => format!("{} ({c})", g.name),
                    None => g.name.clone(),
                },
                file: match c {
                    Some(c) => format!("{}-{c}", g.name),
                    None => g.name.clone(),
                },
                unit: cells.first().map_or(String::new(), |r| r.unit.to_string()),
                grid: Grid {
                    name: "",
                    unit: "",
                    nu,
                    nv,
                    size,
                    values,
                    errors: cells.iter().map(|r| r.std_error.unwrap_or(0.0)).collect(),
                },
            });
        }
    }
    out
}

/// Writes `dir/<sensor>-<channel>.svg` (made safe) for every channel of
/// every patch grid of a spectral run's rows; returns the files written.
pub fn write_channel_plots(
    scene: &Scene,
    rows: &[Row],
    dir: &Path,
) -> Result<Vec<PathBuf>, String> {
    let mut written = Vec::new();
    for ChannelGrid {
        name,
        file,
        unit,
        grid,
    } in channel_grids(scene, rows)
    {
        let grid = Grid {
            name: &name,
            unit: &unit,
            ..grid
        };
        let doc = svg(&grid)?;
        let path = dir.join(format!("{}.svg", super::preview::safe_name(&file)));
        super::file::write_atomically(&path, doc.as_bytes())
            .map_err(|e| format!("--plot: {}: cannot write plot: {e}", path.display()))?;
        written.push(path);
    }
    Ok(written)
}

/// Whether the scene has a patch grid to plot (checked before the run).
pub fn has_grid(scene: &Scene) -> bool {
    scene.sensors.iter().any(|g| {
        matches!(&g.kind, SensorKind::Patches(p) if matches!(p.layout, PatchLayout::Grid { .. }))
    })
}

/// Writes `dir/<sensor>.svg` for every patch grid of the run (file names
/// made safe as for previews), each through a temporary file and a rename.
/// Returns the files written.
pub fn write_plots(scene: &Scene, result: &RunResult, dir: &Path) -> Result<Vec<PathBuf>, String> {
    let mut written = Vec::new();
    for (_, grid) in grids(scene, result) {
        let doc = svg(&grid)?;
        let path = dir.join(format!("{}.svg", super::preview::safe_name(grid.name)));
        super::file::write_atomically(&path, doc.as_bytes())
            .map_err(|e| format!("--plot: {}: cannot write plot: {e}", path.display()))?;
        written.push(path);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_are_round() {
        assert_eq!(nice_step(10.0, 5.0), 2.0);
        assert_eq!(nice_step(7.0, 5.0), 2.0);
        assert_eq!(nice_step(0.3, 6.0), 0.05);
        assert_eq!(nice_step(450.0, 5.0), 100.0);
        assert_eq!(nice_step(0.0, 5.0), 1.0);
    }

    /// A plane z = x on a 3 × 2 grid of points at x = 0, 1, 2: the level
    /// 0.5 is the vertical line x = 0.5, one segment per cell row.
    #[test]
    fn isolines_of_a_plane_are_straight() {
        let z = [0.0, 1.0, 2.0, 0.0, 1.0, 2.0];
        let segs = isolines(&z, 3, 2, &[0.0, 1.0, 2.0], &[0.0, 3.0], 0.5);
        assert_eq!(segs.len(), 1);
        let s = segs[0];
        assert!((s[0].0 - 0.5).abs() < 1e-12 && (s[1].0 - 0.5).abs() < 1e-12);
        let ys = [s[0].1, s[1].1];
        assert!(ys.contains(&0.0) && ys.contains(&3.0));
        // A level outside the values: nothing.
        assert!(isolines(&z, 3, 2, &[0.0, 1.0, 2.0], &[0.0, 3.0], 5.0).is_empty());
        // A saddle gives two segments.
        let s = isolines(&[1.0, 0.0, 0.0, 1.0], 2, 2, &[0.0, 1.0], &[0.0, 1.0], 0.5);
        assert_eq!(s.len(), 2);
    }

    #[test]
    fn svg_has_cells_isolines_and_the_unit() {
        let values: Vec<f64> = (0..12).map(|k| 100.0 + 10.0 * (k % 4) as f64).collect();
        let grid = Grid {
            name: "plane",
            unit: "W m^-2",
            nu: 4,
            nv: 3,
            size: [2.0, 1.5],
            values,
            errors: vec![1.0; 12],
        };
        let doc = svg(&grid).expect("draws");
        assert!(doc.starts_with("<svg"), "{}", &doc[..60.min(doc.len())]);
        assert!(doc.contains("W m^-2") && doc.contains("plane"));
        // 12 cells and 128 bar slices as rectangles, isolines at 110, 120.
        assert!(doc.matches("<rect").count() >= 12 + 128);
        assert!(doc.contains(">\n110\n</text>"), "isoline label 110");
        assert!(doc.contains(">\n120\n</text>"), "isoline label 120");
        assert!(doc.contains("<polyline") || doc.contains("<path"));
    }
}

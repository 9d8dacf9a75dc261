//! The `viewfactors` command's matrix: F_IJ between the patch bins of a
//! sensor file (`sensor[bin]`) or between the scene's shapes, from the
//! front side of I (the side its normal points to) to either side of J,
//! at a stated target of 1e-6 relative (plus 1e-12 absolute) per entry;
//! JSON and CSV output, and reading either back for a patch-level solve.

use super::context::Ctx;
use super::element::Geom;
use super::formfactor::element_pair;
use super::mesh::Element;
use crate::geometry::Shape;
use crate::scene::{InputError, Scene};
use crate::sensor::patches::PatchLayout;
use crate::sensor::SensorKind;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Relative target of every entry's quadrature error.
pub const TARGET_REL: f64 = 1e-6;
/// Absolute floor of the target.
pub const TARGET_ABS: f64 = 1e-12;

/// A view-factor matrix (docs/formats.md, "View factors").
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Matrix {
    /// Surface names: `sensor[bin]` or shape names.
    pub names: Vec<String>,
    /// Areas [m²].
    pub areas: Vec<f64>,
    /// F_IJ (dimensionless), row I.
    pub matrix: Vec<Vec<f64>>,
    /// Error estimate of each entry (dimensionless).
    pub error: Vec<Vec<f64>>,
    /// max |A_I F_IJ − A_J F_JI| / (A_I F_IJ) over front-to-front pairs
    /// with F_IJ > 1e-12.
    pub reciprocity_error: f64,
    /// Σ_J F_IJ per row (1 for a closed enclosure).
    pub closure: Vec<f64>,
}

/// The whole-primitive element of a scene primitive.
pub fn prim_geom(s: &Shape) -> Geom {
    match *s {
        Shape::Rectangle { center, u, v } => Geom::Quad {
            corner: center - u - v,
            e1: 2.0 * u,
            e2: 2.0 * v,
        },
        Shape::Triangle { p } => Geom::Tri { p },
        Shape::Disk {
            center,
            normal,
            radius,
        } => {
            let (a, b) = normal.any_orthonormal_pair();
            Geom::Sector {
                center,
                normal,
                e: [a, b],
                r: [0.0, radius],
                phi: [0.0, 2.0 * PI],
            }
        }
        Shape::Sphere { center, radius } => Geom::SphereCell {
            center,
            radius,
            z: [-1.0, 1.0],
            phi: [0.0, 2.0 * PI],
        },
    }
}

fn element(geom: Geom, prim: Option<u32>) -> Element {
    Element {
        geom,
        area: geom.area(),
        prim,
        shape: None,
        rho: 0.0,
        emit: [0.0; 2],
        coarse: 0,
    }
}

/// The surfaces: names and their elements.
fn surfaces(
    scene: &Scene,
    use_sensors: bool,
    sensors_file: &str,
) -> Result<Vec<(String, Vec<Element>)>, InputError> {
    let prims = scene.geometry.prims();
    if !use_sensors {
        return Ok(scene
            .shapes
            .iter()
            .map(|s| {
                let els = (s.first_prim..s.first_prim + s.prim_count)
                    .map(|k| element(prim_geom(&prims[k as usize].shape), Some(k)))
                    .collect();
                (s.name.clone(), els)
            })
            .collect());
    }
    let mut out = Vec::new();
    for g in &scene.sensors {
        let SensorKind::Patches(p) = &g.kind else {
            continue;
        };
        match &p.layout {
            PatchLayout::Grid {
                rect: Shape::Rectangle { center, u, v },
                nu,
                nv,
                prim,
                ..
            } => {
                let (e1, e2) = (2.0 * *u / *nu as f64, 2.0 * *v / *nv as f64);
                for j in 0..*nv {
                    for i in 0..*nu {
                        let corner = *center - *u - *v + i as f64 * e1 + j as f64 * e2;
                        out.push((
                            format!("{}[{}]", g.name, j * nu + i),
                            vec![element(Geom::Quad { corner, e1, e2 }, *prim)],
                        ));
                    }
                }
            }
            PatchLayout::Grid { .. } => {}
            PatchLayout::Whole { first_prim, .. } => {
                let els = (0..p.prims.len() as u32)
                    .map(|k| element(prim_geom(&p.prims[k as usize]), Some(first_prim + k)))
                    .collect();
                out.push((format!("{}[0]", g.name), els));
            }
            PatchLayout::PerTriangle { first_prim } => {
                for (k, s) in p.prims.iter().enumerate() {
                    out.push((
                        format!("{}[{k}]", g.name),
                        vec![element(prim_geom(s), Some(first_prim + k as u32))],
                    ));
                }
            }
        }
    }
    if out.is_empty() {
        return Err(InputError {
            file: sensors_file.into(),
            field: "sensors".into(),
            message: "no patch sensors: view factors are computed between patch bins (omit --sensors for shapes)".into(),
        });
    }
    Ok(out)
}

/// Compute the matrix (both directions of every pair independently, so
/// that the reciprocity error checks the integration).
pub fn compute(scene: &Scene, use_sensors: bool, sensors_file: &str) -> Result<Matrix, InputError> {
    let surf = surfaces(scene, use_sensors, sensors_file)?;
    let ctx = Ctx::new(&scene.geometry, TARGET_REL, TARGET_ABS, 64);
    let areas: Vec<f64> = surf
        .iter()
        .map(|(_, e)| e.iter().map(|x| x.area).sum())
        .collect();
    let n = surf.len();
    // Per row: (F, error, front-to-front F).
    let rows: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = (0..n)
        .into_par_iter()
        .map(|a| {
            let mut f = vec![0.0; n];
            let mut err = vec![0.0; n];
            let mut ff = vec![0.0; n];
            for b in 0..n {
                for (ki, i) in surf[a].1.iter().enumerate() {
                    for (kj, j) in surf[b].1.iter().enumerate() {
                        if a == b && ki == kj {
                            continue;
                        }
                        let (v, e) = element_pair(&ctx, i, j, [true, false]);
                        f[b] += v[0][0] + v[0][1];
                        ff[b] += v[0][0];
                        err[b] += e;
                    }
                }
                f[b] /= areas[a];
                ff[b] /= areas[a];
                err[b] /= areas[a];
            }
            (f, err, ff)
        })
        .collect();
    let mut reciprocity_error = 0.0f64;
    for a in 0..n {
        for b in 0..n {
            let fab = rows[a].2[b];
            if a != b && fab > 1e-12 {
                let r = (areas[a] * fab - areas[b] * rows[b].2[a]).abs() / (areas[a] * fab);
                reciprocity_error = reciprocity_error.max(r);
            }
        }
    }
    let closure = rows.iter().map(|r| r.0.iter().sum()).collect();
    let (matrix, error): (Vec<_>, Vec<_>) = rows.into_iter().map(|(f, e, _)| (f, e)).unzip();
    Ok(Matrix {
        names: surf.into_iter().map(|(n, _)| n).collect(),
        areas,
        matrix,
        error,
        reciprocity_error,
        closure,
    })
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// CSV: a header row of names (after an empty first cell), then one row
/// per name, its name first.
pub fn write_csv(w: &mut dyn std::io::Write, m: &Matrix) -> std::io::Result<()> {
    let head: Vec<String> = m.names.iter().map(|n| csv_field(n)).collect();
    writeln!(w, ",{}", head.join(","))?;
    for (name, row) in m.names.iter().zip(&m.matrix) {
        let vals: Vec<String> = row.iter().map(|v| format!("{v:e}")).collect();
        writeln!(w, "{},{}", csv_field(name), vals.join(","))?;
    }
    Ok(())
}

/// Read a matrix back from its JSON, or from its CSV (names and F only:
/// areas, errors and the checks are then empty or zero).
pub fn read(text: &str, file: &str) -> Result<Matrix, InputError> {
    let bad = |field: &str, message: String| InputError {
        file: file.into(),
        field: field.into(),
        message,
    };
    if text.trim_start().starts_with('{') {
        let m: Matrix = serde_json::from_str(text)
            .map_err(|e| bad("", format!("not a view-factor matrix: {e}")))?;
        let n = m.names.len();
        if m.matrix.len() != n || m.matrix.iter().any(|r| r.len() != n) || m.areas.len() != n {
            return Err(bad(
                "matrix",
                format!("expected {n} × {n} entries and {n} areas"),
            ));
        }
        return Ok(m);
    }
    let mut lines = text.lines();
    let head = lines.next().ok_or_else(|| bad("", "empty file".into()))?;
    let names: Vec<String> = split_csv(head).into_iter().skip(1).collect();
    let n = names.len();
    let mut matrix = Vec::with_capacity(n);
    for (k, line) in lines.enumerate() {
        let cells = split_csv(line);
        if cells.len() != n + 1 || cells[0] != names.get(k).cloned().unwrap_or_default() {
            return Err(bad(
                &format!("row {}", k + 2),
                format!(
                    "expected {} followed by {n} numbers",
                    names.get(k).map_or("no row", |s| s.as_str())
                ),
            ));
        }
        let row = cells[1..]
            .iter()
            .map(|c| {
                c.trim()
                    .parse::<f64>()
                    .map_err(|_| bad(&format!("row {}", k + 2), format!("not a number: {c:?}")))
            })
            .collect::<Result<Vec<f64>, _>>()?;
        matrix.push(row);
    }
    if matrix.len() != n {
        return Err(bad(
            "",
            format!("expected {n} rows, found {}", matrix.len()),
        ));
    }
    Ok(Matrix {
        areas: vec![0.0; n],
        error: vec![vec![0.0; n]; n],
        reciprocity_error: 0.0,
        closure: matrix.iter().map(|r| r.iter().sum()).collect(),
        names,
        matrix,
    })
}

fn split_csv(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// Solve the patch-level system (I − ρF)B = E on a matrix read back, with
/// nalgebra's LU: B per surface [W m⁻²] for reflectances ρ and emitted
/// radiosities E (π L_e) [W m⁻²].
pub fn solve_matrix(m: &Matrix, rho: &[f64], e: &[f64]) -> Option<Vec<f64>> {
    let n = m.names.len();
    if rho.len() != n || e.len() != n {
        return None;
    }
    let a = nalgebra::DMatrix::from_fn(n, n, |i, j| {
        f64::from(u8::from(i == j)) - rho[i] * m.matrix[i][j]
    });
    let b = a.lu().solve(&nalgebra::DVector::from_column_slice(e))?;
    Some(b.iter().copied().collect())
}

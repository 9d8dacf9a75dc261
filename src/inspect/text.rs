//! The [`Report`] as text for people: one table per kind of thing.

use super::Report;
use std::io::{self, Write};

/// A number in a table: four significant digits, or exponent form.
fn num(x: f64) -> String {
    crate::output::false_color::label(x)
}

fn vec3(v: [f64; 3]) -> String {
    format!("({}, {}, {})", num(v[0]), num(v[1]), num(v[2]))
}

/// Writes `rows` under `header`, columns padded to their widest cell.
fn table(s: &mut dyn Write, header: &[&str], rows: &[Vec<String>]) -> io::Result<()> {
    let mut width: Vec<usize> = header.iter().map(|h| h.chars().count()).collect();
    for r in rows {
        for (w, c) in width.iter_mut().zip(r) {
            *w = (*w).max(c.chars().count());
        }
    }
    let line = |cells: Vec<&str>| -> String {
        let mut out = String::new();
        for (k, (c, w)) in cells.iter().zip(&width).enumerate() {
            if k + 1 == cells.len() {
                out.push_str(c);
            } else {
                out.push_str(&format!("{c:<w$}  "));
            }
        }
        out.trim_end().to_string()
    };
    writeln!(s, "  {}", line(header.to_vec()))?;
    for r in rows {
        writeln!(s, "  {}", line(r.iter().map(String::as_str).collect()))?;
    }
    Ok(())
}

/// Writes the report as tables.
pub fn write_text(s: &mut dyn Write, r: &Report) -> io::Result<()> {
    match &r.sensors_file {
        Some(f) => writeln!(s, "{} + {}", r.scene, f)?,
        None => writeln!(s, "{} (no sensor file)", r.scene)?,
    }
    writeln!(s, "\nshapes ({}):", r.shapes.len())?;
    let rows: Vec<Vec<String>> = r
        .shapes
        .iter()
        .map(|x| {
            vec![
                x.name.clone(),
                match x.triangles {
                    Some(n) => format!("{} ({n})", x.kind),
                    None => x.kind.to_string(),
                },
                x.material.clone(),
                num(x.area_m2),
                x.emission.map_or("-".into(), num),
                x.gltf.clone().unwrap_or_default(),
            ]
        })
        .collect();
    table(
        s,
        &[
            "name",
            "type",
            "material",
            "area [m^2]",
            "L_e [W m^-2 sr^-1]",
            "glTF file",
        ],
        &rows,
    )?;
    writeln!(s, "\nmaterials ({}):", r.materials.len())?;
    let rows: Vec<Vec<String>> = r
        .materials
        .iter()
        .map(|m| {
            vec![
                m.name.clone(),
                m.kind.to_string(),
                m.parameters.clone(),
                m.source.clone().unwrap_or_default(),
            ]
        })
        .collect();
    table(s, &["name", "type", "parameters", "glTF source"], &rows)?;
    writeln!(s, "\nlights ({}):", r.lights.len())?;
    let rows: Vec<Vec<String>> = r
        .lights
        .iter()
        .map(|l| {
            vec![
                l.name.clone(),
                l.kind.to_string(),
                num(l.power_w),
                format!("{:.3}", l.selection),
            ]
        })
        .collect();
    table(s, &["name", "type", "power [W]", "selection"], &rows)?;
    writeln!(s, "\ncameras ({}):", r.cameras.len())?;
    let rows: Vec<Vec<String>> = r
        .cameras
        .iter()
        .map(|c| {
            vec![
                c.name.clone(),
                vec3(c.position),
                vec3(c.forward),
                c.fov_deg.map_or("-".into(), |f| format!("{f:.2}")),
                c.resolution
                    .map_or("-".into(), |[w, h]| format!("{w} × {h}")),
                c.source.clone(),
            ]
        })
        .collect();
    table(
        s,
        &[
            "name",
            "position [m]",
            "forward",
            "fov [deg]",
            "pixels",
            "source",
        ],
        &rows,
    )?;
    writeln!(s, "\nsensors ({}):", r.sensors.len())?;
    let rows: Vec<Vec<String>> = r
        .sensors
        .iter()
        .map(|x| {
            vec![
                x.name.clone(),
                x.kind.to_string(),
                x.bins.to_string(),
                x.unit.to_string(),
                x.layout.clone(),
            ]
        })
        .collect();
    table(s, &["name", "type", "bins", "unit", "layout"], &rows)?;
    writeln!(s, "\nbounds:")?;
    match (r.bounds.min, r.bounds.max) {
        (Some(lo), Some(hi)) => writeln!(s, "  geometry box {} to {} m", vec3(lo), vec3(hi))?,
        _ => writeln!(s, "  no geometry")?,
    }
    writeln!(
        s,
        "  bounding sphere centre {} m, radius {} m",
        vec3(r.bounds.sphere_center),
        num(r.bounds.sphere_radius)
    )?;
    writeln!(s, "\nwarnings ({}):", r.warnings.len())?;
    for w in &r.warnings {
        writeln!(s, "  {w}")?;
    }
    Ok(())
}

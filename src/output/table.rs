//! The measurement vector as a table for people.

use super::{notes, Row, Sources};
use crate::run::{RunResult, Settings};
use std::io::{self, Write};

/// A table for people.
pub fn write_table(
    s: &mut dyn Write,
    src: &Sources,
    settings: &Settings,
    result: &RunResult,
    rows: &[Row],
) -> io::Result<()> {
    writeln!(
        s,
        "radsense {}: {} + {}  [{}, seed {}]",
        env!("CARGO_PKG_VERSION"),
        src.scene,
        src.sensors,
        settings.estimator.strategies.name(),
        settings.seed
    )?;
    let w = rows
        .iter()
        .map(|r| r.sensor.len())
        .max()
        .unwrap_or(6)
        .max(6);
    writeln!(
        s,
        "{:<w$} {:>5} {:>14} {:>12} {:>8}  {:<13} {:>10}",
        "sensor", "bin", "value", "std_error", "rel", "unit", "samples"
    )?;
    for r in rows {
        match (r.value, r.std_error) {
            (Some(v), Some(e)) => {
                let rel = if v != 0.0 {
                    format!("{:.2e}", e / v.abs())
                } else {
                    "-".into()
                };
                writeln!(
                    s,
                    "{:<w$} {:>5} {:>14.6e} {:>12.3e} {:>8}  {:<13} {:>10}",
                    r.sensor, r.bin, v, e, rel, r.unit, r.samples
                )?;
            }
            _ => {
                writeln!(
                    s,
                    "{:<w$} {:>5} {:>14} {:>12} {:>8}  {:<13} {:>10}",
                    r.sensor, r.bin, "UNREACHABLE", "-", "-", r.unit, 0
                )?;
            }
        }
    }
    writeln!(
        s,
        "{} paths, {} rays in {:.2} s ({:.3e} paths/s, {:.3e} rays/s)",
        result.paths,
        result.counters.rays,
        result.time_s,
        result.paths as f64 / result.time_s.max(1e-9),
        result.counters.rays as f64 / result.time_s.max(1e-9)
    )?;
    for n in notes(settings, result) {
        writeln!(s, "note: {n}")?;
    }
    Ok(())
}

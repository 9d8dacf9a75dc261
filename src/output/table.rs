//! The measurement vector as a table for people.

use super::{flag_summary, notes, Row, Sources};
use crate::run::{RunResult, Settings};
use std::io::{self, Write};

/// The width of a table's channel column: 0 (no column) when no row has
/// a channel, else the longest label and at least "channel"; spectral
/// rows show their channel after the bin.
pub fn channel_width(rows: &[Row]) -> usize {
    rows.iter()
        .filter_map(|r| r.channel.map(str::len))
        .max()
        .map_or(0, |n| n.max(7))
}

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
        if result.auto.is_empty() {
            settings.estimator.strategies.name()
        } else {
            "auto"
        },
        settings.seed
    )?;
    for c in &result.auto {
        let eff: Vec<String> = c
            .efficiency
            .iter()
            .map(|(s, e)| format!("{} {e:.3e}", s.name()))
            .collect();
        writeln!(
            s,
            "auto: {} -> {} (pilot efficiency 1/(σ_rel² t) [1/s]: {})",
            c.sensor,
            c.estimator.name(),
            eff.join(", ")
        )?;
    }
    let w = rows
        .iter()
        .map(|r| r.sensor.len())
        .max()
        .unwrap_or(6)
        .max(6);
    // Units longer than the grey ones (W m^-2 sr^-1 nm^-1) widen their
    // column instead of pushing the samples out of line.
    let uw = rows.iter().map(|r| r.unit.len()).max().unwrap_or(0).max(13);
    let cw = channel_width(rows);
    let channel = |c: Option<&str>| {
        if cw == 0 {
            String::new()
        } else {
            format!(" {:<cw$}", c.unwrap_or("-"))
        }
    };
    writeln!(
        s,
        "{:<w$} {:>5}{} {:>14} {:>12} {:>8}  {:<uw$} {:>10}",
        "sensor",
        "bin",
        channel(Some("channel").filter(|_| cw > 0)),
        "value",
        "std_error",
        "rel",
        "unit",
        "samples"
    )?;
    // Rows are formatted on every thread, in chunks (`chunks.rs`), each
    // reason once while it repeats.
    super::chunks::write_chunked(s, rows, |chunk, _, buf| {
        let mut reasons = super::Reasons::default();
        for r in chunk {
            let why = reasons.of(r);
            match (r.unreachable, r.value, r.std_error) {
                (None, Some(v), e) => {
                    let rel = match e {
                        Some(e) if v != 0.0 => format!("{:.2e}", e / v.abs()),
                        _ => "-".into(),
                    };
                    // A value without an error bar (one replicate, an
                    // overflow) shows "-" and says why; it is not
                    // unreachable.
                    let e = e.map_or("-".to_string(), |e| format!("{e:.3e}"));
                    write!(
                        buf,
                        "{:<w$} {:>5}{} {:>14.6e} {:>12} {:>8}  {:<uw$} {:>10}",
                        r.sensor,
                        r.bin,
                        channel(r.channel),
                        v,
                        e,
                        rel,
                        r.unit,
                        r.samples,
                    )?;
                }
                (unreachable, _, _) => {
                    write!(
                        buf,
                        "{:<w$} {:>5}{} {:>14} {:>12} {:>8}  {:<uw$} {:>10}",
                        r.sensor,
                        r.bin,
                        channel(r.channel),
                        if unreachable.is_some() {
                            "UNREACHABLE"
                        } else {
                            "-"
                        },
                        "-",
                        "-",
                        r.unit,
                        if unreachable.is_some() { 0 } else { r.samples },
                    )?;
                }
            }
            match why {
                Some(why) if r.unreachable.is_none() => writeln!(buf, "  UNCONVERGED: {why}")?,
                _ => buf.push(b'\n'),
            }
        }
        Ok(())
    })?;
    writeln!(
        s,
        "{} paths, {} rays in {:.2} s ({:.3e} paths/s, {:.3e} rays/s)",
        result.paths,
        result.counters.rays,
        result.time_s,
        result.paths as f64 / result.time_s.max(1e-9),
        result.counters.rays as f64 / result.time_s.max(1e-9)
    )?;
    if let Some(line) = flag_summary(rows) {
        writeln!(s, "{line}")?;
    }
    for n in notes(settings, result) {
        writeln!(s, "note: {n}")?;
    }
    Ok(())
}

//! The measurement vector as CSV (docs/formats.md, "Output").

use super::Row;
use std::io::{self, Write};

/// CSV with a header row; unreachable values are empty fields. Radiosity
/// rows add a last column, `discretization_error` (docs/formats.md).
pub fn write_csv(s: &mut dyn Write, rows: &[Row]) -> io::Result<()> {
    let disc = rows.iter().any(|r| r.discretization_error.is_some());
    let extra = if disc { ",discretization_error" } else { "" };
    writeln!(s, "sensor,bin,value,std_error,unit,samples,status{extra}")?;
    for r in rows {
        let num = |x: Option<f64>| x.map(|v| format!("{v:e}")).unwrap_or_default();
        let name = if r.sensor.contains([',', '"', '\n']) {
            format!("\"{}\"", r.sensor.replace('"', "\"\""))
        } else {
            r.sensor.to_string()
        };
        let extra = if disc {
            format!(",{}", num(r.discretization_error))
        } else {
            String::new()
        };
        writeln!(
            s,
            "{name},{},{},{},{},{},{}{extra}",
            r.bin,
            num(r.value),
            num(r.std_error),
            r.unit,
            r.samples,
            r.status()
        )?;
    }
    Ok(())
}

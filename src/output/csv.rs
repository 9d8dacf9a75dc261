//! The measurement vector as CSV (docs/formats.md, "Output").

use super::Row;
use crate::run::RunResult;
use std::borrow::Cow;
use std::io::{self, Write};

/// A CSV field, quoted when it must be (RFC 4180).
fn field(text: &str) -> Cow<'_, str> {
    if text.contains([',', '"', '\n']) {
        Cow::Owned(format!("\"{}\"", text.replace('"', "\"\"")))
    } else {
        Cow::Borrowed(text)
    }
}

/// CSV with a header row; unreachable values are empty fields, and
/// `reason` (after `status`) is empty when the status is `ok`. Radiosity
/// rows add a last column, `discretization_error` (docs/formats.md).
pub fn write_csv(s: &mut dyn Write, rows: &[Row]) -> io::Result<()> {
    write_csv_marked(s, rows, false)
}

/// [`write_csv`] of a run's rows: a run that a signal stopped
/// (`result.interrupted`) adds a last column `interrupted`, `true` on
/// every row, so that no reader takes the file for a finished run
/// (docs/formats.md).
pub fn write_run_csv(s: &mut dyn Write, result: &RunResult, rows: &[Row]) -> io::Result<()> {
    write_csv_marked(s, rows, result.interrupted)
}

fn write_csv_marked(s: &mut dyn Write, rows: &[Row], interrupted: bool) -> io::Result<()> {
    let disc = rows.iter().any(|r| r.discretization_error.is_some());
    // Spectral outputs name each row's channel after its bin.
    let spectral = rows.iter().any(|r| r.channel.is_some());
    let channel_head = if spectral { ",channel" } else { "" };
    let extra = if disc { ",discretization_error" } else { "" };
    let mark = if interrupted { ",interrupted" } else { "" };
    writeln!(
        s,
        "sensor,bin{channel_head},value,std_error,unit,samples,status,reason{extra}{mark}"
    )?;
    // Rows are formatted on every thread, in chunks (`chunks.rs`).
    super::chunks::write_chunked(s, rows, |chunk, _, buf| {
        let mut reasons = super::Reasons::default();
        // The quoted reason, formatted again only when it changes.
        let mut reason: (Option<u64>, String) = (None, String::new());
        for r in chunk {
            let num = |buf: &mut Vec<u8>, x: Option<f64>| match x {
                Some(v) => write!(buf, "{v:e}"),
                None => Ok(()),
            };
            write!(buf, "{},{}", field(r.sensor), r.bin)?;
            if spectral {
                write!(buf, ",{}", field(r.channel.unwrap_or_default()))?;
            }
            buf.push(b',');
            num(buf, r.value)?;
            buf.push(b',');
            num(buf, r.std_error)?;
            let (text, id) = reasons.of_numbered(r);
            if reason.0 != Some(id) {
                reason = (Some(id), field(text.unwrap_or_default()).into_owned());
            }
            write!(
                buf,
                ",{},{},{},{}",
                field(r.unit),
                r.samples,
                r.status(),
                reason.1
            )?;
            if disc {
                buf.push(b',');
                num(buf, r.discretization_error)?;
            }
            if interrupted {
                buf.extend_from_slice(b",true");
            }
            buf.push(b'\n');
        }
        Ok(())
    })
}

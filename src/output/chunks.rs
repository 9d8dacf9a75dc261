//! Formatting many rows on every thread, in order: a 1024² camera is a
//! million rows and about a gigabyte of JSON, and formatting them one by
//! one on one thread took longer than the run (issue 10). Rows are cut
//! into chunks formatted in parallel, a window of chunks at a time, and
//! written in order, so memory stays bounded by the window, not the output.

use super::Row;
use rayon::prelude::*;
use std::io::{self, Write};

/// Rows per chunk formatted by one task.
const CHUNK: usize = 2048;
/// Chunks formatted before they are written (bounds the memory held:
/// two windows of 32 × 2048 rows × ~600 bytes).
const WINDOW: usize = 32;

/// Write `rows` to `w`, each chunk formatted by `format` (which appends
/// its bytes to the buffer it is given), in row order. `format` is told
/// whether its chunk is the first one. A window of chunks is written
/// while the next is formatted (the write is a copy into the kernel as
/// large as the formatting), into buffers reused from window to window.
pub(crate) fn write_chunked<F>(w: &mut dyn Write, rows: &[Row], format: F) -> io::Result<()>
where
    F: Fn(&[Row], bool, &mut Vec<u8>) -> io::Result<()> + Sync,
{
    let chunks: Vec<&[Row]> = rows.chunks(CHUNK).collect();
    let windows: Vec<&[&[Row]]> = chunks.chunks(WINDOW).collect();
    let fill = |window: &[&[Row]], first: bool, bufs: &mut Vec<Vec<u8>>| -> io::Result<()> {
        bufs.resize_with(window.len(), Vec::new);
        bufs.par_iter_mut()
            .zip(window.par_iter())
            .enumerate()
            .try_for_each(|(i, (buf, chunk))| {
                buf.clear();
                format(chunk, first && i == 0, buf)
            })
    };
    let (mut ready, mut next) = (Vec::new(), Vec::new());
    if let Some(first) = windows.first() {
        fill(first, true, &mut ready)?;
    }
    for k in 0..windows.len() {
        // The next window is formatted on the pool while this thread
        // writes (the writer need not be sent to another thread).
        let mut formatted = Ok(());
        let written = rayon::in_place_scope(|s| {
            if let Some(window) = windows.get(k + 1) {
                let (next, formatted) = (&mut next, &mut formatted);
                s.spawn(move |_| *formatted = fill(window, false, next));
            }
            ready.iter().try_for_each(|b| w.write_all(b))
        });
        written?;
        formatted?;
        std::mem::swap(&mut ready, &mut next);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::json::{write_report, Measurements};
    use super::super::Row;
    use super::{CHUNK, WINDOW};
    use crate::run::trust::{Diagnostics, Problem, Verdict};
    use serde::Serialize;

    #[derive(Serialize)]
    struct Report<'a> {
        name: &'a str,
        measurements: Measurements<'a>,
    }

    fn row(bin: u32) -> Row<'static> {
        Row {
            sensor: "cam",
            bin,
            channel: (bin % 2 == 1).then_some("V"),
            value: Some(f64::from(bin) * 0.25),
            std_error: (!bin.is_multiple_of(3)).then_some(0.5),
            unit: "W m^-2",
            samples: 7,
            unreachable: None,
            unconverged: bin.is_multiple_of(5).then_some("too few"),
            // Every shape of entry: with and without diagnostics, null
            // and non-null tail indices, non-ASCII and escaped reasons.
            verdict: (!bin.is_multiple_of(4)).then(|| Verdict {
                diagnostics: Diagnostics {
                    nonzero_samples: u64::from(bin),
                    max_sample_share: 1.0 / f64::from(bin + 1),
                    max_replicate_share: 0.5,
                    max_replicate_z: 1e-7 * f64::from(bin),
                    tail_index: bin.is_multiple_of(3).then_some(1.75),
                    replicates: (bin % 33) as usize,
                    unsampled_share: 1e300,
                },
                problems: match bin % 7 {
                    0 => vec![Problem::NoSample],
                    1 => vec![Problem::Other("a \"quoted\"\n reason ± 1".into())],
                    2 => vec![Problem::FewReplicates(1), Problem::OneSample(1.0)],
                    _ => vec![],
                },
            }),
            bins: 1,
            discretization_error: bin.is_multiple_of(11).then_some(2.5e-3),
        }
    }

    /// The spliced, parallel report is byte for byte serde_json's pretty
    /// print of the whole report, across chunk and window boundaries and
    /// for an empty array.
    #[test]
    fn chunked_json_is_serde_pretty_json() {
        for n in [0, 1, CHUNK, CHUNK * WINDOW + 3, CHUNK * (WINDOW + 1) + 1] {
            let rows: Vec<Row> = (0..n as u32).map(row).collect();
            let whole = Report {
                name: "x",
                measurements: Measurements(&rows),
            };
            let mut expected = serde_json::to_vec_pretty(&whole).unwrap();
            expected.push(b'\n');
            let head = Report {
                name: "x",
                measurements: Measurements(&[]),
            };
            let mut got = Vec::new();
            write_report(&mut got, &head, &rows).unwrap();
            assert!(got == expected, "{n} rows: the spliced JSON differs");
        }
    }
}

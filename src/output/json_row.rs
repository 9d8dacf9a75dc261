//! One measurement of the JSON report, formatted by hand: a 1024² camera
//! writes a million of them, and serde's pretty printer (formatting each
//! entry, then indenting its lines into place) took longer than the run
//! (issue 10). The bytes are exactly those serde_json's pretty printer
//! writes for the entry at its place in the report (`chunks.rs` tests it):
//! the same number formatting (serde_json's own formatter), the same
//! escaping, the same keys in the same order.

use super::{Reasons, Row};
use crate::run::trust::Diagnostics;
use serde_json::ser::{CompactFormatter, Formatter};
use std::io;

/// Indentation of an entry's fields (the entry itself is at four spaces).
const FIELD: &[u8] = b"\n      ";
/// Indentation of the fields of its `diagnostics`.
const DIAGNOSTIC: &[u8] = b"\n        ";

/// The state kept from one row to the next: the last reason, already
/// escaped as a JSON string (consecutive pixels mostly share it).
#[derive(Default)]
pub(crate) struct RowWriter {
    reasons: Reasons,
    /// The escaped JSON string of `reasons`' current text.
    reason_json: Vec<u8>,
    /// Which of `reasons`' texts `reason_json` escapes.
    reason_of: Option<u64>,
}

/// Append `"key": ` after the field indentation `indent`.
fn key(buf: &mut Vec<u8>, indent: &[u8], name: &str) {
    buf.extend_from_slice(indent);
    buf.push(b'"');
    buf.extend_from_slice(name.as_bytes());
    buf.extend_from_slice(b"\": ");
}

/// The separator after the previous member, then [`key`].
fn next_key(buf: &mut Vec<u8>, indent: &[u8], name: &str) {
    buf.push(b',');
    key(buf, indent, name);
}

/// A string as JSON (serde_json's escaping).
fn string(buf: &mut Vec<u8>, s: &str) -> io::Result<()> {
    serde_json::to_writer(&mut *buf, s).map_err(io::Error::other)
}

/// A number as serde_json writes it (`null` when not finite).
fn float(buf: &mut Vec<u8>, x: f64) -> io::Result<()> {
    if x.is_finite() {
        CompactFormatter.write_f64(buf, x)
    } else {
        buf.extend_from_slice(b"null");
        Ok(())
    }
}

/// An optional number: `null` when absent.
fn opt_float(buf: &mut Vec<u8>, x: Option<f64>) -> io::Result<()> {
    match x {
        Some(v) => float(buf, v),
        None => {
            buf.extend_from_slice(b"null");
            Ok(())
        }
    }
}

/// An unsigned integer.
fn uint(buf: &mut Vec<u8>, n: u64) -> io::Result<()> {
    CompactFormatter.write_u64(buf, n)
}

impl RowWriter {
    /// Append row `r` as an entry of the pretty-printed `measurements`
    /// array, from its opening brace to its closing one (the separator
    /// and the entry's own indentation are the caller's).
    pub(crate) fn write(&mut self, buf: &mut Vec<u8>, r: &Row) -> io::Result<()> {
        buf.push(b'{');
        key(buf, FIELD, "sensor");
        string(buf, r.sensor)?;
        next_key(buf, FIELD, "bin");
        uint(buf, u64::from(r.bin))?;
        if let Some(c) = r.channel {
            next_key(buf, FIELD, "channel");
            string(buf, c)?;
        }
        next_key(buf, FIELD, "value");
        opt_float(buf, r.value)?;
        next_key(buf, FIELD, "std_error");
        opt_float(buf, r.std_error)?;
        if let Some(d) = r.discretization_error {
            next_key(buf, FIELD, "discretization_error");
            float(buf, d)?;
        }
        next_key(buf, FIELD, "unit");
        string(buf, r.unit)?;
        next_key(buf, FIELD, "samples");
        uint(buf, r.samples)?;
        next_key(buf, FIELD, "status");
        string(buf, r.status())?;
        let (text, id) = self.reasons.of_numbered(r);
        if let Some(text) = text {
            if self.reason_of != Some(id) {
                self.reason_json.clear();
                string(&mut self.reason_json, text)?;
                self.reason_of = Some(id);
            }
            next_key(buf, FIELD, "reason");
            buf.extend_from_slice(&self.reason_json);
        }
        if let Some(v) = &r.verdict {
            next_key(buf, FIELD, "diagnostics");
            diagnostics(buf, &v.diagnostics)?;
        }
        buf.extend_from_slice(b"\n    }");
        Ok(())
    }
}

/// The `diagnostics` object, at its place in an entry.
fn diagnostics(buf: &mut Vec<u8>, d: &Diagnostics) -> io::Result<()> {
    // Destructured, so that a new field cannot be forgotten here.
    let Diagnostics {
        nonzero_samples,
        max_sample_share,
        max_replicate_share,
        max_replicate_z,
        tail_index,
        replicates,
        unsampled_share,
    } = d;
    buf.push(b'{');
    key(buf, DIAGNOSTIC, "nonzero_samples");
    uint(buf, *nonzero_samples)?;
    for (name, x) in [
        ("max_sample_share", Some(*max_sample_share)),
        ("max_replicate_share", Some(*max_replicate_share)),
        ("max_replicate_z", Some(*max_replicate_z)),
        ("tail_index", *tail_index),
    ] {
        next_key(buf, DIAGNOSTIC, name);
        opt_float(buf, x)?;
    }
    next_key(buf, DIAGNOSTIC, "replicates");
    uint(buf, *replicates as u64)?;
    next_key(buf, DIAGNOSTIC, "unsampled_share");
    float(buf, *unsampled_share)?;
    buf.extend_from_slice(b"\n      }");
    Ok(())
}

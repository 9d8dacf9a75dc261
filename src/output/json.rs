//! The measurement vector as JSON (docs/formats.md, "Output"), streamed
//! one measurement at a time. Keys come in reading order: what was run,
//! how long it took and what to note, then the measurements, each as
//! sensor, bin, value, std_error, unit, samples, status, reason,
//! diagnostics.

use super::{notes, Row, Sources};
use crate::run::trust::Diagnostics;
use crate::run::{RunResult, Settings};
use serde::ser::{SerializeSeq, Serializer};
use serde::Serialize;
use std::io::{self, Write};

/// The run's settings as written to outputs.
#[derive(Serialize)]
pub struct SettingsJson {
    estimator: &'static str,
    mis: &'static str,
    sampler: &'static str,
    strategy: Option<[usize; 2]>,
    spp: Option<u64>,
    time_limit_s: Option<f64>,
    rel_error: Option<f64>,
    abs_error: f64,
    max_depth: Option<u32>,
    biased: bool,
    seed: u64,
}

/// Settings as written to outputs.
pub fn settings_json(settings: &Settings) -> SettingsJson {
    let e = &settings.estimator;
    SettingsJson {
        estimator: e.strategies.name(),
        mis: e.heuristic.name(),
        sampler: settings.sampler.name(),
        strategy: e.only.map(|(s, t)| [s, t]),
        spp: settings.stop.spp,
        time_limit_s: settings.stop.time,
        rel_error: settings.stop.rel_error,
        abs_error: settings.stop.abs_error,
        max_depth: e.max_depth,
        biased: e.max_depth.is_some(),
        seed: settings.seed,
    }
}

/// One entry of the JSON `measurements` array.
#[derive(Serialize)]
struct Measurement<'a> {
    sensor: &'a str,
    bin: u32,
    #[serde(skip_serializing_if = "Option::is_none")]
    channel: Option<&'a str>,
    value: Option<f64>,
    std_error: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    discretization_error: Option<f64>,
    unit: &'a str,
    samples: u64,
    status: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    reason: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    diagnostics: Option<&'a Diagnostics>,
}

impl<'a> Measurement<'a> {
    /// The entry of row `r`, its reason taken from `reasons`.
    fn of(r: &'a Row<'a>, reasons: &'a mut super::Reasons) -> Self {
        Measurement {
            sensor: r.sensor,
            bin: r.bin,
            channel: r.channel,
            value: r.value,
            std_error: r.std_error,
            discretization_error: r.discretization_error,
            unit: r.unit,
            samples: r.samples,
            status: r.status(),
            reason: reasons.of(r),
            diagnostics: r.verdict.as_ref().map(|v| &v.diagnostics),
        }
    }
}

/// The rows as a JSON array, serialised one by one (the `measurements` of
/// a report; [`write_report`] writes large arrays faster).
pub struct Measurements<'a>(pub &'a [Row<'a>]);

impl Serialize for Measurements<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut seq = serializer.serialize_seq(Some(self.0.len()))?;
        let mut reasons = super::Reasons::default();
        for r in self.0 {
            seq.serialize_element(&Measurement::of(r, &mut reasons))?;
        }
        seq.end()
    }
}

/// Where the `measurements` array of a pretty-printed report opens:
/// the report's last field, given empty.
const EMPTY_TAIL: &[u8] = b"[]\n}";

/// Write `report`, pretty-printed, with `rows` as its `measurements`.
/// The report's last field must be `measurements`, given empty: the rows
/// are formatted on every thread (`chunks.rs`) and spliced in, byte for
/// byte what serde_json's pretty printer writes for the whole report
/// (each entry indented by four spaces, its fields by six).
pub(crate) fn write_report<R: Serialize>(
    w: &mut dyn Write,
    report: &R,
    rows: &[Row],
) -> io::Result<()> {
    let head = serde_json::to_vec_pretty(report)?;
    let Some(open) = head.strip_suffix(EMPTY_TAIL).filter(|_| !rows.is_empty()) else {
        w.write_all(&head)?;
        return w.write_all(b"\n");
    };
    w.write_all(open)?;
    w.write_all(b"[")?;
    super::chunks::write_chunked(w, rows, |chunk, first, buf| {
        let mut writer = super::json_row::RowWriter::default();
        for (i, r) in chunk.iter().enumerate() {
            buf.extend_from_slice(if first && i == 0 {
                b"\n    "
            } else {
                b",\n    "
            });
            writer.write(buf, r)?;
        }
        Ok(())
    })?;
    w.write_all(b"\n  ]\n}\n")
}

/// The JSON measurement vector (docs/formats.md, "Output").
#[derive(Serialize)]
struct Report<'a> {
    radsense: &'static str,
    scene: &'a str,
    sensors: &'a str,
    settings: SettingsJson,
    #[serde(skip_serializing_if = "is_false")]
    interrupted: bool,
    time_s: f64,
    paths: u64,
    rays: u64,
    nonfinite_samples: u64,
    truncated_paths: u64,
    notes: Vec<String>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    auto: Vec<AutoJson>,
    measurements: Measurements<'a>,
}

/// Serde's test for a field written only when true.
fn is_false(b: &bool) -> bool {
    !*b
}

/// One entry of the `auto` array (`--estimator auto`).
#[derive(Serialize)]
struct AutoJson {
    sensor: String,
    estimator: &'static str,
    efficiency: serde_json::Map<String, serde_json::Value>,
}

/// Write the JSON measurement vector to `w` (pretty-printed, one
/// measurement at a time: nothing the size of the output is built).
pub fn write_json(
    w: &mut dyn Write,
    src: &Sources,
    settings: &Settings,
    result: &RunResult,
    rows: &[Row],
) -> io::Result<()> {
    let mut settings_out = settings_json(settings);
    if !result.auto.is_empty() {
        settings_out.estimator = "auto";
    }
    let auto = result
        .auto
        .iter()
        .map(|c| AutoJson {
            sensor: c.sensor.clone(),
            estimator: c.estimator.name(),
            efficiency: c
                .efficiency
                .iter()
                .map(|(s, e)| (s.name().to_string(), serde_json::json!(e)))
                .collect(),
        })
        .collect();
    let report = Report {
        radsense: env!("CARGO_PKG_VERSION"),
        scene: src.scene,
        sensors: src.sensors,
        settings: settings_out,
        interrupted: result.interrupted,
        time_s: result.time_s,
        paths: result.paths,
        rays: result.counters.rays,
        nonfinite_samples: result.counters.nonfinite,
        truncated_paths: result.counters.truncated + result.counters.trapped,
        notes: notes(settings, result),
        auto,
        measurements: Measurements(&[]),
    };
    write_report(w, &report, rows)
}

//! The measurement vector: JSON (the contract of DESIGN.md, "Output"),
//! CSV, and a table for the terminal.

use super::{RunResult, Settings};
use crate::scene::Scene;
use serde::ser::{SerializeSeq, Serializer};
use serde::Serialize;
use serde_json::{json, Value};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// The temporary file an output is written to before it is renamed into
/// place: `<path>.radsense-partial`.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(".radsense-partial");
    PathBuf::from(s)
}

/// Write `bytes` to `path` through [`partial_path`] and a rename, so that
/// a reader never finds a partial file at `path` (a failed write removes
/// the temporary and leaves `path` as it was).
pub fn write_atomically(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_atomically_with(path, &mut |w| w.write_all(bytes))
}

/// [`write_atomically`] for output that `write` streams into a buffered
/// writer, so that a large output (a megapixel camera's measurement
/// vector) is never held in memory whole.
pub fn write_atomically_with(
    path: &Path,
    write: &mut dyn FnMut(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    let tmp = partial_path(path);
    let done = std::fs::File::create(&tmp)
        .and_then(|f| {
            let mut w = BufWriter::new(f);
            write(&mut w)?;
            w.into_inner().map_err(|e| e.into_error())?.sync_all()
        })
        .and_then(|()| std::fs::rename(&tmp, path));
    if done.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    done
}

/// One measurement row.
#[derive(Clone, Debug, PartialEq)]
pub struct Row<'a> {
    /// Sensor (group) name.
    pub sensor: &'a str,
    /// Bin index within the group.
    pub bin: u32,
    /// Estimate, `None` if the estimator cannot reach it.
    pub value: Option<f64>,
    /// Standard error of the estimate.
    pub std_error: Option<f64>,
    /// Unit symbol.
    pub unit: &'static str,
    /// Iterations (independent samples) behind the estimate.
    pub samples: u64,
    /// Why the estimator cannot reach the measurement, if so.
    pub unreachable: Option<&'static str>,
    // --- radiosity hook (issue 13) ---
    /// Radiosity only: estimate of |value − exact| from one refinement
    /// (not a standard error); `None` for the Monte Carlo estimators.
    pub discretization_error: Option<f64>,
    // --- end radiosity hook ---
}

/// The rows of a run, in sensor-file and bin order.
pub fn rows<'a>(scene: &'a Scene, result: &RunResult) -> Vec<Row<'a>> {
    let mut out = Vec::with_capacity(scene.sensors.iter().map(|g| g.bins() as usize).sum());
    for (g, r) in scene.sensors.iter().zip(&result.groups) {
        for b in 0..g.bins() as usize {
            let reachable = r.unreachable.is_none();
            out.push(Row {
                sensor: &g.name,
                bin: b as u32,
                value: reachable.then(|| r.tally.mean(b)),
                std_error: reachable.then(|| r.tally.std_error(b)),
                unit: g.unit.symbol(),
                samples: r.tally.n,
                unreachable: r.unreachable,
                discretization_error: None,
            });
        }
    }
    out
}

/// Where the inputs came from, for the report header.
pub struct Sources<'a> {
    /// Scene file (or a description of the embedded scene).
    pub scene: &'a str,
    /// Sensor file.
    pub sensors: &'a str,
}

/// Settings as written to outputs.
pub fn settings_json(settings: &Settings) -> Value {
    let e = &settings.estimator;
    json!({
        "estimator": e.strategies.name(),
        "mis": match e.heuristic { crate::estimator::Heuristic::Balance => "balance", crate::estimator::Heuristic::Power => "power" },
        "sampler": match settings.sampler {
            crate::math::sampler::SamplerKind::Sobol => "sobol",
            crate::math::sampler::SamplerKind::Independent => "independent",
        },
        "strategy": e.only.map(|(s, t)| json!([s, t])),
        "spp": settings.stop.spp,
        "time_limit_s": settings.stop.time,
        "rel_error": settings.stop.rel_error,
        "abs_error": settings.stop.abs_error,
        "max_depth": e.max_depth,
        "biased": e.max_depth.is_some(),
        "seed": settings.seed,
    })
}

/// Notes that a reader of the numbers must see.
pub fn notes(settings: &Settings, result: &RunResult) -> Vec<String> {
    let mut n = result.partial_reach.clone();
    if let Some(d) = settings.estimator.max_depth {
        n.push(format!(
            "paths truncated at {d} bounces: the estimates are biased low"
        ));
    }
    if result.counters.nonfinite > 0 {
        n.push(format!(
            "{} non-finite contributions were dropped",
            result.counters.nonfinite
        ));
    }
    if result.counters.truncated > 0 {
        n.push(format!(
            "{} subpaths reached the safety cap of {} vertices (a scene that never absorbs light?): biased low",
            result.counters.truncated,
            crate::estimator::walk::SAFETY_MAX_VERTICES
        ));
    }
    for r in result.groups.iter() {
        if let Some(why) = r.unreachable {
            let s = format!("unreachable under this estimator: {why}");
            if !n.contains(&s) {
                n.push(s);
            }
        }
    }
    n
}

/// One entry of the JSON `measurements` array (keys in alphabetical
/// order, as everywhere in the file).
#[derive(Serialize)]
struct Measurement<'a> {
    bin: u32,
    // --- radiosity hook (issue 13) ---
    #[serde(skip_serializing_if = "Option::is_none")]
    discretization_error: Option<f64>,
    // --- end radiosity hook ---
    #[serde(skip_serializing_if = "Option::is_none")]
    reason: Option<&'static str>,
    samples: u64,
    sensor: &'a str,
    status: &'static str,
    std_error: Option<f64>,
    unit: &'static str,
    value: Option<f64>,
}

/// The rows as a JSON array, serialised one by one.
pub struct Measurements<'a>(pub &'a [Row<'a>]);

impl Serialize for Measurements<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut seq = serializer.serialize_seq(Some(self.0.len()))?;
        for r in self.0 {
            seq.serialize_element(&Measurement {
                bin: r.bin,
                discretization_error: r.discretization_error,
                reason: r.unreachable,
                samples: r.samples,
                sensor: r.sensor,
                status: if r.unreachable.is_some() {
                    "unreachable"
                } else {
                    "ok"
                },
                std_error: r.std_error,
                unit: r.unit,
                value: r.value,
            })?;
        }
        seq.end()
    }
}

/// The JSON measurement vector (DESIGN.md, "Output"; keys in alphabetical
/// order).
#[derive(Serialize)]
struct Report<'a> {
    measurements: Measurements<'a>,
    nonfinite_samples: u64,
    notes: Vec<String>,
    paths: u64,
    radsense: &'static str,
    rays: u64,
    scene: &'a str,
    sensors: &'a str,
    settings: Value,
    time_s: f64,
    truncated_paths: u64,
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
    let report = Report {
        measurements: Measurements(rows),
        nonfinite_samples: result.counters.nonfinite,
        notes: notes(settings, result),
        paths: result.paths,
        radsense: env!("CARGO_PKG_VERSION"),
        rays: result.counters.rays,
        scene: src.scene,
        sensors: src.sensors,
        settings: settings_json(settings),
        time_s: result.time_s,
        truncated_paths: result.counters.truncated,
    };
    serde_json::to_writer_pretty(&mut *w, &report)?;
    w.write_all(b"\n")
}

/// CSV with a header row; unreachable values are empty fields.
pub fn write_csv(s: &mut dyn Write, rows: &[Row]) -> io::Result<()> {
    // --- radiosity hook (issue 13): a discretization_error column ---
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
        let status = if r.unreachable.is_some() {
            "unreachable"
        } else {
            "ok"
        };
        let extra = if disc {
            format!(",{}", num(r.discretization_error))
        } else {
            String::new()
        };
        writeln!(
            s,
            "{name},{},{},{},{},{},{status}{extra}",
            r.bin,
            num(r.value),
            num(r.std_error),
            r.unit,
            r.samples
        )?;
    }
    Ok(())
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

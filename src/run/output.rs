//! The measurement vector: JSON (the contract of DESIGN.md, "Output"),
//! CSV, and a table for the terminal.

use super::{RunResult, Settings};
use crate::scene::Scene;
use serde_json::{json, Value};
use std::fmt::Write as _;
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
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = partial_path(path);
    let done = std::fs::write(&tmp, bytes).and_then(|()| std::fs::rename(&tmp, path));
    if done.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    done
}

/// One measurement row.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Sensor (group) name.
    pub sensor: String,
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
}

/// The rows of a run, in sensor-file and bin order.
pub fn rows(scene: &Scene, result: &RunResult) -> Vec<Row> {
    let mut out = Vec::new();
    for (g, r) in scene.sensors.iter().zip(&result.groups) {
        for b in 0..g.bins() as usize {
            let reachable = r.unreachable.is_none();
            out.push(Row {
                sensor: g.name.clone(),
                bin: b as u32,
                value: reachable.then(|| r.tally.mean(b)),
                std_error: reachable.then(|| r.tally.std_error(b)),
                unit: g.unit.symbol(),
                samples: r.tally.n,
                unreachable: r.unreachable,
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

/// The JSON measurement vector.
pub fn to_json(src: &Sources, settings: &Settings, result: &RunResult, rows: &[Row]) -> Value {
    let measurements: Vec<Value> = rows
        .iter()
        .map(|r| {
            let mut m = json!({
                "sensor": r.sensor,
                "bin": r.bin,
                "value": r.value,
                "std_error": r.std_error,
                "unit": r.unit,
                "samples": r.samples,
                "status": if r.unreachable.is_some() { "unreachable" } else { "ok" },
            });
            if let Some(why) = r.unreachable {
                m["reason"] = json!(why);
            }
            m
        })
        .collect();
    json!({
        "radsense": env!("CARGO_PKG_VERSION"),
        "scene": src.scene,
        "sensors": src.sensors,
        "settings": settings_json(settings),
        "time_s": result.time_s,
        "paths": result.paths,
        "rays": result.counters.rays,
        "nonfinite_samples": result.counters.nonfinite,
        "truncated_paths": result.counters.truncated,
        "notes": notes(settings, result),
        "measurements": measurements,
    })
}

/// CSV with a header row; unreachable values are empty fields.
pub fn to_csv(rows: &[Row]) -> String {
    let mut s = String::from("sensor,bin,value,std_error,unit,samples,status\n");
    for r in rows {
        let num = |x: Option<f64>| x.map(|v| format!("{v:e}")).unwrap_or_default();
        let name = if r.sensor.contains([',', '"', '\n']) {
            format!("\"{}\"", r.sensor.replace('"', "\"\""))
        } else {
            r.sensor.clone()
        };
        let status = if r.unreachable.is_some() {
            "unreachable"
        } else {
            "ok"
        };
        let _ = writeln!(
            s,
            "{name},{},{},{},{},{},{status}",
            r.bin,
            num(r.value),
            num(r.std_error),
            r.unit,
            r.samples
        );
    }
    s
}

/// A table for people.
pub fn to_table(src: &Sources, settings: &Settings, result: &RunResult, rows: &[Row]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "radsense {}: {} + {}  [{}, seed {}]",
        env!("CARGO_PKG_VERSION"),
        src.scene,
        src.sensors,
        settings.estimator.strategies.name(),
        settings.seed
    );
    let w = rows
        .iter()
        .map(|r| r.sensor.len())
        .max()
        .unwrap_or(6)
        .max(6);
    let _ = writeln!(
        s,
        "{:<w$} {:>5} {:>14} {:>12} {:>8}  {:<13} {:>10}",
        "sensor", "bin", "value", "std_error", "rel", "unit", "samples"
    );
    for r in rows {
        match (r.value, r.std_error) {
            (Some(v), Some(e)) => {
                let rel = if v != 0.0 {
                    format!("{:.2e}", e / v.abs())
                } else {
                    "-".into()
                };
                let _ = writeln!(
                    s,
                    "{:<w$} {:>5} {:>14.6e} {:>12.3e} {:>8}  {:<13} {:>10}",
                    r.sensor, r.bin, v, e, rel, r.unit, r.samples
                );
            }
            _ => {
                let _ = writeln!(
                    s,
                    "{:<w$} {:>5} {:>14} {:>12} {:>8}  {:<13} {:>10}",
                    r.sensor, r.bin, "UNREACHABLE", "-", "-", r.unit, 0
                );
            }
        }
    }
    let _ = writeln!(
        s,
        "{} paths, {} rays in {:.2} s ({:.3e} paths/s, {:.3e} rays/s)",
        result.paths,
        result.counters.rays,
        result.time_s,
        result.paths as f64 / result.time_s.max(1e-9),
        result.counters.rays as f64 / result.time_s.max(1e-9)
    );
    for n in notes(settings, result) {
        let _ = writeln!(s, "note: {n}");
    }
    s
}

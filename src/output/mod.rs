//! Presenting results: the measurement vector as JSON (the contract of
//! docs/formats.md, "Output"), CSV and a table for the terminal, camera
//! images as EXR and 8-bit PNG previews, and the atomic file writes they
//! share. Nothing here runs an estimator: it reads a [`RunResult`].

mod csv;
pub mod file;
pub mod image;
mod json;
pub mod preview;
mod table;

pub use csv::write_csv;
pub use file::{partial_path, write_atomically, write_atomically_with};
pub use json::{settings_json, write_json, Measurements};
pub use table::write_table;

use crate::run::{RunResult, Settings};
use crate::scene::Scene;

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
    /// Radiosity only: an estimate of |value − exact| from one refinement
    /// (not a standard error; docs/radiosity.md); `None` for the Monte
    /// Carlo estimators.
    pub discretization_error: Option<f64>,
}

impl Row<'_> {
    /// The row's `status`: `unreachable` or `ok`.
    pub fn status(&self) -> &'static str {
        if self.unreachable.is_some() {
            "unreachable"
        } else {
            "ok"
        }
    }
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

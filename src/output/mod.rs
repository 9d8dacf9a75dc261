//! Presenting results: the measurement vector as JSON (the contract of
//! docs/formats.md, "Output"), CSV and a table for the terminal, camera
//! images as EXR and 8-bit PNG previews (grey or false colour), SVG plots
//! of patch grids, and the atomic file writes they share. Nothing here runs an estimator: it reads a [`RunResult`].

pub mod channels;
mod chunks;
mod csv;
pub mod false_color;
pub mod file;
pub mod image;
mod json;
mod json_row;
pub mod plot;
pub mod preview;
mod table;

pub use csv::{write_csv, write_run_csv};
pub use file::{check_writable, same_file, write_atomically, write_atomically_with};
pub(crate) use json::write_report;
pub use json::{settings_json, write_json, Measurements};
pub use table::{channel_width, write_table};

use crate::run::trust::{self, Verdict};
use crate::run::{RunResult, Settings};
use crate::scene::Scene;
use rayon::prelude::*;

/// One measurement row.
#[derive(Clone, Debug, PartialEq)]
pub struct Row<'a> {
    /// Sensor (group) name.
    pub sensor: &'a str,
    /// Bin index within the group.
    pub bin: u32,
    /// The sensor's output this row is (`"380-480 nm"`, `"V"`, `"X"`, …;
    /// docs/formats.md, "Spectra"); `None` for a grey measurement.
    pub channel: Option<&'a str>,
    /// Estimate, `None` if the estimator cannot reach it.
    pub value: Option<f64>,
    /// Standard error of the estimate.
    pub std_error: Option<f64>,
    /// Unit symbol.
    pub unit: &'a str,
    /// Iterations (independent samples) behind the estimate.
    pub samples: u64,
    /// Why the estimator cannot reach the measurement, if so.
    pub unreachable: Option<&'static str>,
    /// Why the error bar is missing although the measurement is reachable
    /// (too few replicates, an overflow), if so.
    pub unconverged: Option<&'static str>,
    /// Whether the error bar can be trusted, and the numbers behind it
    /// (reachable measurements; docs/physics.md, "Diagnostics").
    pub verdict: Option<Verdict>,
    /// Bins in the measurement's group (for the reasons' path counts).
    pub bins: u32,
    /// Radiosity only: an estimate of |value − exact| from one refinement
    /// (not a standard error; docs/radiosity.md); `None` for the Monte
    /// Carlo estimators.
    pub discretization_error: Option<f64>,
}

impl Row<'_> {
    /// The row's `status`: `unreachable`, `unconverged` (no error bar:
    /// `std_error` is null; or the value and σ are printed, but there is
    /// evidence that σ cannot be trusted) or `ok`.
    pub fn status(&self) -> &'static str {
        if self.unreachable.is_some() {
            "unreachable"
        } else if self.unconverged.is_some() || self.flagged() {
            "unconverged"
        } else {
            "ok"
        }
    }

    /// Whether the verdict found a problem.
    pub fn flagged(&self) -> bool {
        self.verdict
            .as_ref()
            .is_some_and(|v| !v.problems.is_empty())
    }

    /// The row's `reason` in words: why it is unreachable or unconverged.
    pub fn reason(&self) -> Option<String> {
        if let Some(r) = self.unreachable {
            return Some(r.to_string());
        }
        let mut words: Vec<String> = self.unconverged.iter().map(|r| r.to_string()).collect();
        if let Some(v) = &self.verdict {
            // Without an error bar, "too few replicates for its degrees of
            // freedom" repeats what `unconverged` already says.
            let moot = |p: &&trust::Problem| {
                self.std_error.is_none() && matches!(p, trust::Problem::FewReplicates(_))
            };
            words.extend(
                v.problems
                    .iter()
                    .filter(|p| !moot(p))
                    .map(|p| p.words(self.samples, u64::from(self.bins))),
            );
        }
        (!words.is_empty()).then(|| words.join("; "))
    }
}

/// The `reason` of consecutive rows, formatted once while it repeats: the
/// pixels of a large camera that got one sample each share one reason,
/// and formatting it a million times is most of the cost of writing them.
#[derive(Default)]
pub(crate) struct Reasons {
    /// What the last reason was formatted from.
    key: Option<ReasonKey>,
    /// The last reason.
    text: Option<String>,
    /// How many times a reason was formatted (numbers `text`).
    formatted: u64,
}

/// Everything [`Row::reason`] reads.
type ReasonKey = (
    Option<&'static str>,
    Option<&'static str>,
    Vec<trust::Problem>,
    u64,
    u32,
);

impl Reasons {
    /// [`Row::reason`] of `r`, reusing the previous row's text when it
    /// would read the same.
    pub(crate) fn of(&mut self, r: &Row) -> Option<&str> {
        self.of_numbered(r).0
    }

    /// [`Reasons::of`], with a number that changes whenever the text
    /// was formatted anew (so that what is derived from it, its escaped
    /// JSON, is derived once too).
    pub(crate) fn of_numbered(&mut self, r: &Row) -> (Option<&str>, u64) {
        let problems = r.verdict.as_ref().map_or(&[][..], |v| &v.problems[..]);
        let same = self.key.as_ref().is_some_and(|k| {
            k.0 == r.unreachable
                && k.1 == r.unconverged
                && k.2 == problems
                && k.3 == r.samples
                && k.4 == r.bins
        });
        if !same {
            self.key = Some((
                r.unreachable,
                r.unconverged,
                problems.to_vec(),
                r.samples,
                r.bins,
            ));
            self.text = r.reason();
            self.formatted += 1;
        }
        (self.text.as_deref(), self.formatted)
    }
}

/// Why a reachable measurement has no error bar: fewer than two filled
/// replicates (a time budget that allowed one unit of work), or a value
/// or σ that is not finite (sums beyond f64's range). Never `ok` with a
/// null `std_error` (docs/formats.md, "The measurement vector").
fn no_error_bar(t: &crate::run::tally::Tally, value: f64, sigma: f64) -> Option<&'static str> {
    if t.replicates_filled() < 2 {
        Some("fewer than two replicates have samples: no error estimate (give more time or --spp)")
    } else if !(value.is_finite() && sigma.is_finite()) {
        Some("the sums overflowed f64: the value and its error are not representable")
    } else {
        None
    }
}

/// The rows of a run, in sensor-file and bin order.
pub fn rows<'a>(scene: &'a Scene, result: &RunResult) -> Vec<Row<'a>> {
    let mut out = Vec::with_capacity(scene.sensors.iter().map(|g| g.bins() as usize).sum());
    for (g, r) in scene.sensors.iter().zip(&result.groups) {
        // Judging a bin reads only its own tallies: a million camera
        // pixels are judged on every thread of the caller's pool.
        out.par_extend((0..g.bins() as usize).into_par_iter().map(|b| {
            let reachable = r.unreachable.is_none();
            let col = r.tally.column(b);
            let (value, sigma) = (col.mean(), col.std_error());
            let unconverged = reachable
                .then(|| no_error_bar(&r.tally, value, sigma))
                .flatten();
            let verdict = reachable.then(|| {
                let mut v = trust::judge_column(&r.tally, &col, &r.record, b);
                for (_, why) in r.flags.iter().filter(|(fb, _)| *fb as usize == b) {
                    v.problems.push(why.clone());
                }
                v
            });
            Row {
                sensor: &g.name,
                bin: b as u32,
                channel: None,
                value: (reachable && value.is_finite()).then_some(value),
                std_error: (reachable && unconverged.is_none()).then_some(sigma),
                unit: g.unit.symbol(),
                samples: r.tally.n,
                unreachable: r.unreachable,
                unconverged,
                verdict,
                bins: g.bins(),
                discretization_error: None,
            }
        }));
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

/// How many rows are flagged `unconverged`, and how many for each kind of
/// reason (the summary line of the table and of standard error).
pub fn flag_summary(rows: &[Row]) -> Option<String> {
    // One pass over the rows (a camera has a million), counting each row
    // once under every kind of problem it has.
    let mut flagged = 0usize;
    let mut per_kind = [0usize; trust::KINDS.len()];
    for v in rows
        .iter()
        .filter(|r| r.flagged())
        .filter_map(|r| r.verdict.as_ref())
    {
        flagged += 1;
        let mut seen = 0u32;
        for p in &v.problems {
            seen |= 1 << p.kind();
        }
        for (k, n) in per_kind.iter_mut().enumerate() {
            *n += usize::from(seen & (1 << k) != 0);
        }
    }
    if flagged == 0 {
        return None;
    }
    let parts: Vec<String> = trust::KINDS
        .iter()
        .zip(per_kind)
        .filter(|&(_, n)| n > 0)
        .map(|(name, n)| format!("{n} {name}"))
        .collect();
    Some(format!(
        "{} of {} measurements unconverged (the error bar cannot be trusted): {}",
        flagged,
        rows.len(),
        parts.join(", ")
    ))
}

/// The note of a run that a signal stopped (docs/formats.md).
pub const INTERRUPTED_NOTE: &str = "interrupted (SIGINT or SIGTERM) before the stopping rule was met: each measurement is the estimate of the iterations done (its samples), not of the run asked for; a run with --checkpoint continues with --resume";

/// Notes that a reader of the numbers must see.
pub fn notes(settings: &Settings, result: &RunResult) -> Vec<String> {
    let mut n = Vec::new();
    if result.interrupted {
        n.push(INTERRUPTED_NOTE.to_string());
    }
    n.extend(result.partial_reach.iter().cloned());
    if let Some(t) = settings.stop.time {
        // A run never cuts short its first unit of each group (src/run/
        // mod.rs, `must_run`): a megapixel camera's pass can outlast the
        // budget, and the reader should not think the limit was ignored.
        if !result.interrupted && result.time_s > 1.2 * t + 0.1 {
            n.push(format!(
                "the run took {:.2} s against --time {t} s: the work every run does whatever the budget (one iteration of each sensor group, every pixel of a camera; for small groups one unit per replicate) took longer than the budget",
                result.time_s
            ));
        }
    }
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
    if result.counters.trapped > 0 {
        n.push(format!(
            "{} subpaths ended after {} lossless specular bounces in a row (light trapped by total internal reflection): what they would still have carried is missing, biased low if it could reach an emitter or a sensor",
            result.counters.trapped,
            crate::estimator::walk::MAX_LOSSLESS_BOUNCES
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

//! The radiosity measurement vector: the same rows as the Monte Carlo
//! estimators (src/output/), with `std_error: null` and a
//! `discretization_error`, and settings that say how the system was
//! solved.

use super::{Options, Outcome};
use crate::output::{Measurements, Row};
use serde::Serialize;
use std::io::{self, Write};

/// What `notes` says about the error column.
pub const ERROR_NOTE: &str = "radiosity: discretization_error is not a standard error: it is |v_h - v_2h| (the reported mesh h against its coarsening 2h, each coarse element the union of four reported ones) plus the quadrature error estimate of the gather, an estimate of |value - exact|; std_error is null";

/// Why a patch in a thin gap is `unconverged` (`gap.rs`).
pub const GAP_REASON: &str = "radiosity: another surface covers this patch a small fraction of its size away (a thin gap); the light that reaches it through the gap comes from a boundary layer the elements cannot resolve, so the value and its discretization_error may both be far too small (docs/radiosity.md, \"Thin gaps\")";

/// The rows (value, no standard error, the refinement estimate; `samples`
/// is the number of elements of the reported mesh).
pub fn rows(o: &Outcome) -> Vec<Row<'_>> {
    o.measurements
        .iter()
        .map(|m| Row {
            sensor: &m.sensor,
            bin: m.bin,
            channel: None,
            value: Some(m.value),
            std_error: None,
            unit: m.unit,
            samples: o.elements.0 as u64,
            unreachable: None,
            // A deterministic value: no error bar to judge, and its
            // status is `ok` with the discretisation error beside it,
            // unless the patch lies in a thin gap.
            unconverged: m.gap.map(|_| GAP_REASON),
            verdict: None,
            bins: 1,
            discretization_error: Some(m.discretization_error),
        })
        .collect()
}

/// The table's summary line when patches lie in thin gaps.
pub fn gap_summary(rows: &[Row]) -> Option<String> {
    let n = rows
        .iter()
        .filter(|r| r.unconverged == Some(GAP_REASON))
        .count();
    (n > 0).then(|| {
        format!(
            "{n} of {} measurements unconverged (radiosity cannot vouch for the value): {n} in a thin gap",
            rows.len()
        )
    })
}

/// Settings as written to outputs, in reading order.
#[derive(Serialize)]
pub struct Settings {
    estimator: &'static str,
    max_element: f64,
    elements: usize,
    coarse_elements: usize,
    unknowns: usize,
    solver: &'static str,
    residual: f64,
    coarse_residual: f64,
    cg_iterations: usize,
    form_factor_error: f64,
    form_factor_target: f64,
    matrix_bytes: u64,
}

/// Settings as written to outputs.
pub fn settings_json(opts: &Options, o: &Outcome) -> Settings {
    Settings {
        estimator: "radiosity",
        max_element: o.max_element,
        elements: o.elements.0,
        coarse_elements: o.elements.1,
        unknowns: o.unknowns.0,
        solver: o.method,
        residual: o.residual.0,
        coarse_residual: o.residual.1,
        cg_iterations: o.iterations,
        form_factor_error: o.form_factor_error,
        form_factor_target: opts.target_rel,
        matrix_bytes: o.matrix_bytes,
    }
}

/// The report, keys in reading order (as the Monte Carlo one's).
#[derive(Serialize)]
struct Report<'a> {
    radsense: &'static str,
    scene: &'a str,
    sensors: &'a str,
    settings: Settings,
    time_s: f64,
    notes: Vec<String>,
    measurements: Measurements<'a>,
}

/// What a report says beside its rows.
pub struct Context<'a> {
    /// The scene file, as the report names it.
    pub scene: &'a str,
    /// The sensor file, as the report names it.
    pub sensors: &'a str,
    /// The options of the solve.
    pub opts: &'a Options,
    /// The solve the settings describe (band 1's for a spectral scene:
    /// every band has the same mesh).
    pub outcome: &'a Outcome,
    /// Wall time of every solve [s].
    pub time_s: f64,
    /// Notes after [`ERROR_NOTE`].
    pub notes: &'a [String],
}

impl Context<'_> {
    fn notes(&self) -> Vec<String> {
        std::iter::once(ERROR_NOTE.to_string())
            .chain(self.notes.iter().cloned())
            .collect()
    }
}

/// Write the JSON measurement vector.
pub fn write_json(w: &mut dyn Write, c: &Context, rows: &[Row]) -> io::Result<()> {
    let r = Report {
        radsense: env!("CARGO_PKG_VERSION"),
        scene: c.scene,
        sensors: c.sensors,
        settings: settings_json(c.opts, c.outcome),
        time_s: c.time_s,
        notes: c.notes(),
        measurements: Measurements(&[]),
    };
    crate::output::write_report(w, &r, rows)
}

/// A table for people; spectral rows show their channel after the bin.
pub fn write_table(w: &mut dyn Write, c: &Context, rows: &[Row]) -> io::Result<()> {
    let o = c.outcome;
    writeln!(
        w,
        "radsense {}: {} + {}  [radiosity, {} elements ({} coarse), {} unknowns, {}, residual {:.1e}]",
        env!("CARGO_PKG_VERSION"),
        c.scene,
        c.sensors,
        o.elements.0,
        o.elements.1,
        o.unknowns.0,
        o.method,
        o.residual.0
    )?;
    let wd = rows
        .iter()
        .map(|r| r.sensor.len())
        .max()
        .unwrap_or(6)
        .max(6);
    let uw = rows.iter().map(|r| r.unit.len()).max().unwrap_or(0).max(13);
    let cw = crate::output::channel_width(rows);
    let channel = |name: &str| {
        if cw == 0 {
            String::new()
        } else {
            format!(" {name:<cw$}")
        }
    };
    writeln!(
        w,
        "{:<wd$} {:>5}{} {:>14} {:>12} {:>8}  {:<uw$}",
        "sensor",
        "bin",
        channel("channel"),
        "value",
        "discr_error",
        "rel",
        "unit"
    )?;
    for r in rows {
        let (v, d) = (
            r.value.unwrap_or(0.0),
            r.discretization_error.unwrap_or(0.0),
        );
        let rel = if v != 0.0 {
            format!("{:.2e}", d / v.abs())
        } else {
            "-".into()
        };
        write!(
            w,
            "{:<wd$} {:>5}{} {:>14.6e} {:>12.3e} {:>8}  {:<uw$}",
            r.sensor,
            r.bin,
            channel(r.channel.unwrap_or("-")),
            v,
            d,
            rel,
            r.unit
        )?;
        match r.unconverged {
            Some(why) => writeln!(w, "  UNCONVERGED: {why}")?,
            None => writeln!(w)?,
        }
    }
    if let Some(line) = gap_summary(rows) {
        writeln!(w, "{line}")?;
    }
    writeln!(
        w,
        "form factors {:.2} s, solves {:.2} s, gathers {:.2} s, total {:.2} s",
        o.seconds[0], o.seconds[1], o.seconds[2], c.time_s
    )?;
    for n in c.notes() {
        writeln!(w, "note: {n}")?;
    }
    Ok(())
}

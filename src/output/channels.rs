//! The rows of a spectral run: each sensor's channels (its bands, V,
//! X/Y/Z or a responsivity) as weighted sums of its band values, with
//! their standard errors and what makes them untrustworthy
//! (docs/physics.md, "Spectra"; `sensor/response.rs` for the weights).
//!
//! The bands are independent runs (each has its own seed), so the
//! variance of C = Σ_b w_b Q_b is Σ_b w_b² σ_b², exactly. Radiosity's
//! discretisation errors (one mesh for every band) add as Σ_b |w_b| d_b. A channel is
//! `unconverged` when a band it sums (w_b ≠ 0) is, and says which.

use super::Row;
use crate::run::trust::{Problem, Verdict};
use crate::scene::Scene;
use crate::sensor::response::Channel;

/// What a channel needs of one band's row (owned: the band's scene is
/// gone by the time the channels are summed).
#[derive(Clone, Debug)]
pub struct BandRow {
    /// Estimate.
    pub value: Option<f64>,
    /// Its standard error.
    pub std_error: Option<f64>,
    /// Iterations behind it.
    pub samples: u64,
    /// Why the estimator cannot reach it, if so.
    pub unreachable: Option<&'static str>,
    /// Why it has no error bar, if so.
    pub unconverged: Option<&'static str>,
    /// Its verdict.
    pub verdict: Option<Verdict>,
    /// Radiosity: its discretisation error (`None` for Monte Carlo).
    pub discretization_error: Option<f64>,
}

impl BandRow {
    /// The owned part of `r`.
    pub fn of(r: Row<'_>) -> Self {
        BandRow {
            value: r.value,
            std_error: r.std_error,
            samples: r.samples,
            unreachable: r.unreachable,
            unconverged: r.unconverged,
            verdict: r.verdict,
            discretization_error: r.discretization_error,
        }
    }
}

/// Why a channel has no error bar: a band it sums has none.
const BAND_WITHOUT_ERROR: &str = "a band this channel sums has no error bar";

/// The rows of `scene`'s sensors (the band-0 scene: names and bins) from
/// `bands[b]`, the rows of band b in [`super::rows`] order, labelled
/// `labels[b]` (empty for a grey scene's one band), with `channels[g]`
/// the channels of group g. Order: group, bin, channel.
pub fn channel_rows<'a>(
    scene: &'a Scene,
    channels: &'a [Vec<Channel>],
    bands: &[Vec<BandRow>],
    labels: &[String],
) -> Vec<Row<'a>> {
    let mut out = Vec::new();
    let mut offset = 0;
    for (g, group_channels) in scene.sensors.iter().zip(channels) {
        for bin in 0..g.bins() as usize {
            for c in group_channels {
                let parts: Vec<(f64, &BandRow, &str)> = c
                    .weights
                    .iter()
                    .zip(bands)
                    .zip(labels)
                    .filter(|((w, _), _)| **w != 0.0)
                    .map(|((w, rows), l)| (*w, &rows[offset + bin], l.as_str()))
                    .collect();
                out.push(combine(&g.name, bin as u32, g.bins(), c, &parts));
            }
        }
        offset += g.bins() as usize;
    }
    out
}

/// One channel's row from its weighted band rows (weight, row, label).
fn combine<'a>(
    sensor: &'a str,
    bin: u32,
    bins: u32,
    c: &'a Channel,
    parts: &[(f64, &BandRow, &str)],
) -> Row<'a> {
    let samples = parts.iter().map(|p| p.1.samples).min().unwrap_or(0);
    let unreachable = parts.iter().find_map(|p| p.1.unreachable);
    let value: Option<f64> = parts.iter().map(|(w, r, _)| r.value.map(|v| w * v)).sum();
    let variance: Option<f64> = parts
        .iter()
        .map(|(w, r, _)| r.std_error.map(|s| (w * s) * (w * s)))
        .sum();
    let std_error = variance.map(f64::sqrt).filter(|s| s.is_finite());
    // Radiosity's errors are estimates of |value − exact| from one mesh
    // shared by every band: they add linearly, a bound, not in quadrature.
    let discretization_error: Option<f64> = parts
        .iter()
        .map(|(w, r, _)| r.discretization_error.map(|d| w.abs() * d))
        .sum();
    let unconverged = (unreachable.is_none()
        && std_error.is_none()
        && discretization_error.is_none())
    .then_some(if parts.len() == 1 {
        parts[0].1.unconverged.unwrap_or(BAND_WITHOUT_ERROR)
    } else {
        BAND_WITHOUT_ERROR
    });
    // The problems of every band summed, labelled by band when there are
    // bands; the diagnostics of the band that holds most of the value.
    let mut labelled: Vec<(Problem, Vec<String>)> = Vec::new();
    let mut note = |p: Problem, label: &str| match labelled.iter_mut().find(|(q, _)| *q == p) {
        Some((_, labels)) => labels.push(label.to_string()),
        None => labelled.push((p, vec![label.to_string()])),
    };
    for (_, r, label) in parts {
        let Some(v) = &r.verdict else { continue };
        for p in &v.problems {
            note(p.clone(), label);
        }
        if parts.len() > 1 && r.std_error.is_none() && r.unreachable.is_none() {
            if let Some(why) = r.unconverged {
                note(Problem::Other(why.to_string()), label);
            }
        }
    }
    // The same problem in several bands is said once, with the first
    // band and how many others share it.
    let problems: Vec<Problem> = labelled
        .into_iter()
        .map(|(p, labels)| match &labels[..] {
            [one] if one.is_empty() => p,
            [one] => Problem::InBand(one.clone(), Box::new(p)),
            [first, ..] => Problem::InBand(
                format!("{first} and {} other bands", labels.len() - 1),
                Box::new(p),
            ),
            [] => p,
        })
        .collect();
    let dominant = parts
        .iter()
        .filter(|p| p.1.verdict.is_some())
        .max_by(|a, b| {
            let held = |p: &(f64, &BandRow, &str)| (p.0 * p.1.value.unwrap_or(0.0)).abs();
            held(a).total_cmp(&held(b))
        });
    let verdict = (unreachable.is_none())
        .then(|| dominant.and_then(|d| d.1.verdict.clone()))
        .flatten()
        .map(|v| Verdict {
            diagnostics: v.diagnostics,
            problems,
        });
    Row {
        sensor,
        bin,
        // A grey sensor's one pass-through channel is unlabelled.
        channel: (!c.label.is_empty()).then_some(c.label.as_str()),
        value: value.filter(|v| v.is_finite() && unreachable.is_none()),
        std_error: std_error.filter(|_| unreachable.is_none()),
        unit: &c.unit,
        samples,
        unreachable,
        unconverged,
        verdict,
        bins,
        discretization_error,
    }
}

//! `radsense tradeoff`: the speed–accuracy trade of every estimator,
//! measured on the user's own scene (docs/tradeoff.md).
//!
//! For every sensor group and every configuration (bdpt, path and light,
//! each with both MIS heuristics and both samplers) the group alone runs at
//! doubling iteration counts from 32 while the next run is predicted to
//! stay within the time budget. Each run gives, against a reference, the
//! relative error (the RMS over the group's bins of (value − ref)/ref),
//! the relative standard error the run reports (the RMS of σ/|ref|), the
//! wall time t and the efficiency 1/(σ_rel² t), from which the time to a
//! relative error e is 1/(efficiency · e²). The reference is a measurement
//! vector the user gives (`--reference R.json`) or, without one, a long run
//! of the configuration that was most efficient at its largest budget, with
//! another seed (said in the report, and written as `reference.json`).
//! [`plot`] draws the results.

pub mod plot;
mod reference;

pub use reference::{read_reference, Reference};

use crate::estimator::{Heuristic, Strategies};
use crate::math::sampler::SamplerKind;
use crate::output;
use crate::output::channels::channel_rows;
use crate::run::{self, Settings, Stop};
use crate::scene::Scene;
use crate::spectral_run::{band_labels, band_rows, channels_of, each_band};
use std::io::{self, Write};

/// What a trade runs on: a grey scene, or every band of a spectral one
/// (loaded once, band 0 first: each configuration runs all of them, as
/// `radsense run` does, and is measured on the channels).
pub enum Subject<'a> {
    /// A grey scene.
    Grey(&'a mut Scene),
    /// The scenes of a spectral scene's bands.
    Bands(&'a mut [Scene]),
}

impl Subject<'_> {
    fn scenes(&mut self) -> &mut [Scene] {
        match self {
            Subject::Grey(s) => std::slice::from_mut(&mut **s),
            Subject::Bands(b) => b,
        }
    }

    /// The scene (the first band's, for a spectral one).
    pub fn first(&self) -> &Scene {
        match self {
            Subject::Grey(s) => s,
            Subject::Bands(b) => &b[0],
        }
    }

    /// The (bin, channel) of every row of group `g`, in row order (the
    /// channel `""` where a grey scene has none).
    pub fn keys(&self, g: usize) -> Vec<(u32, String)> {
        let scene = self.first();
        let bins = scene.sensors.get(g).map_or(0, |s| s.bins());
        match self {
            Subject::Grey(_) => (0..bins).map(|b| (b, String::new())).collect(),
            Subject::Bands(_) => {
                let channels = channels_of(scene);
                (0..bins)
                    .flat_map(|b| channels[g].iter().map(move |c| (b, c.label.clone())))
                    .collect()
            }
        }
    }
}

/// One configuration of the trade.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// Strategy subset.
    pub strategies: Strategies,
    /// MIS heuristic.
    pub heuristic: Heuristic,
    /// Sampler of the leading dimensions.
    pub sampler: SamplerKind,
}

impl Config {
    /// The CSV names: estimator, mis, sampler.
    pub fn names(&self) -> (&'static str, &'static str, &'static str) {
        (
            self.strategies.name(),
            self.heuristic.name(),
            self.sampler.name(),
        )
    }

    /// "bdpt/balance/sobol".
    pub fn label(&self) -> String {
        let (e, m, s) = self.names();
        format!("{e}/{m}/{s}")
    }

    /// The run settings at `spp` iterations and `seed`.
    pub fn settings(&self, seed: u64, spp: u64) -> Settings {
        let mut s = Settings::fixed(self.strategies, seed, spp);
        s.estimator.heuristic = self.heuristic;
        s.sampler = self.sampler;
        s.stop = Stop {
            spp: Some(spp),
            ..Stop::default()
        };
        s
    }
}

/// Every configuration of the given estimators.
pub fn configs(estimators: &[Strategies]) -> Vec<Config> {
    let mut out = Vec::new();
    for &strategies in estimators {
        for heuristic in [Heuristic::Balance, Heuristic::Power] {
            for sampler in [SamplerKind::Sobol, SamplerKind::Independent] {
                out.push(Config {
                    strategies,
                    heuristic,
                    sampler,
                });
            }
        }
    }
    out
}

/// One run of one configuration on one sensor group.
#[derive(Clone, Debug)]
pub struct Point {
    /// The configuration.
    pub config: Config,
    /// Iterations.
    pub spp: u64,
    /// Wall time [s].
    pub time_s: f64,
    /// Sensor (group) name.
    pub sensor: String,
    /// RMS over the bins of (value − ref)/ref.
    pub rel_error: f64,
    /// RMS over the bins of σ/|ref|.
    pub rel_std_error: f64,
    /// 1/(rel_std_error² · time_s) [1/s].
    pub efficiency: f64,
    /// Bins flagged `unconverged` in this run.
    pub flagged: usize,
}

impl Point {
    /// Predicted time [s] to a relative standard error `e`.
    pub fn time_to(&self, e: f64) -> f64 {
        1.0 / (self.efficiency * e * e)
    }
}

/// Per bin: value, standard error and whether it is flagged.
type Values = Vec<(f64, f64, bool)>;

/// One run: configuration, iterations, wall time, values.
type Run = (Config, u64, f64, Values);

/// Iterations of the first run of each configuration.
pub const FIRST_SPP: u64 = 32;

/// Largest iteration count tried (a guard for trivially fast groups).
pub const MAX_SPP: u64 = 1 << 26;

/// Per-row values and standard errors of group 0 of `scenes` (scenes of
/// one group: a grey scene, or every band) under `config`; `None` if
/// unreachable.
fn measure(scenes: &[Scene], config: &Config, seed: u64, spp: u64) -> (Option<Values>, f64) {
    let settings = config.settings(seed, spp);
    let values = |rows: &[output::Row]| -> Option<Values> {
        rows.iter()
            .map(|r| Some((r.value?, r.std_error?, r.flagged())))
            .collect()
    };
    if let [scene] = scenes {
        if !scene.is_spectral() {
            let result = run::run(scene, &settings, &mut |_, _| {});
            return (values(&output::rows(scene, &result)), result.time_s);
        }
    }
    let bands = each_band(scenes.len(), &settings, &mut |b, s| {
        let r = run::run(&scenes[b], s, &mut |_, _| {});
        let rows = band_rows(&scenes[b], &r);
        Ok((r, rows))
    });
    let Ok((result, bands, _)) = bands else {
        return (None, 0.0);
    };
    let first = &scenes[0];
    let channels = channels_of(first);
    let rows = channel_rows(first, &channels, &bands, &band_labels(first));
    (values(&rows), result.time_s)
}

/// RMS of (value − ref)/ref and of σ/|ref| over the bins with ref ≠ 0.
fn errors(values: &[(f64, f64, bool)], reference: &[f64]) -> Option<(f64, f64)> {
    let (mut e2, mut s2, mut n) = (0.0, 0.0, 0usize);
    for (&(v, s, _), &r) in values.iter().zip(reference) {
        if r != 0.0 && r.is_finite() {
            e2 += ((v - r) / r).powi(2);
            s2 += (s / r).powi(2);
            n += 1;
        }
    }
    (n > 0).then(|| ((e2 / n as f64).sqrt(), (s2 / n as f64).sqrt()))
}

/// What the trade of one group found.
#[derive(Clone, Debug)]
pub struct GroupTrade {
    /// Sensor (group) name.
    pub sensor: String,
    /// Every run, configuration by configuration, budgets doubling.
    pub points: Vec<Point>,
    /// Where the reference came from, in words.
    pub reference: String,
    /// Configurations that cannot reach the group.
    pub unreachable: Vec<Config>,
}

/// The trade on every group of `scene`: each group runs alone (its
/// sensors swapped in one by one, so that its time is its own) for every
/// configuration at budgets doubling while the next run is predicted to
/// take at most `time` seconds. `progress` gets one line per run.
pub fn tradeoff(
    mut subject: Subject<'_>,
    configs: &[Config],
    time: f64,
    reference: Option<&Reference>,
    seed: u64,
    progress: &mut dyn FnMut(String),
) -> Vec<GroupTrade> {
    let keys: Vec<Vec<(u32, String)>> = (0..subject.first().sensors.len())
        .map(|g| subject.keys(g))
        .collect();
    // Every band's groups and responses, swapped in one group at a time.
    let saved: Vec<_> = subject
        .scenes()
        .iter_mut()
        .map(|s| {
            (
                std::mem::take(&mut s.sensors),
                std::mem::take(&mut s.responses),
            )
        })
        .collect();
    let groups = saved[0].0.clone();
    let mut out = Vec::new();
    for (gi, g) in groups.iter().enumerate() {
        for (s, (sensors, responses)) in subject.scenes().iter_mut().zip(&saved) {
            s.sensors = vec![sensors[gi].clone()];
            s.responses = responses.get(gi).cloned().into_iter().collect();
        }
        let scene = &*subject.scenes();
        // Runs first, then the reference (a long run of the best needs the
        // runs to know the best).
        let mut runs: Vec<Run> = Vec::new();
        let mut unreachable = Vec::new();
        for c in configs {
            let mut spp = FIRST_SPP;
            loop {
                let (values, t) = measure(scene, c, seed, spp);
                let Some(values) = values else {
                    unreachable.push(*c);
                    break;
                };
                progress(format!("{} {} spp {spp}: {t:.2} s", g.name, c.label()));
                runs.push((*c, spp, t, values));
                if 2.0 * t > time || spp >= MAX_SPP {
                    break;
                }
                spp *= 2;
            }
        }
        let (refvals, said) = match reference.and_then(|r| r.group(&g.name, &keys[gi])) {
            Some(v) => (v, "the given reference file".to_string()),
            None => {
                // The configuration with the lowest σ_rel² t at its
                // largest budget (relative to its own values).
                let best = best_config(&runs);
                match best {
                    Some((c, spp)) => {
                        let n = (spp * 4).min(MAX_SPP);
                        progress(format!("{} reference: {} spp {n}", g.name, c.label()));
                        let (values, t) = measure(scene, &c, seed.wrapping_add(1000), n);
                        let values = values.unwrap_or_default();
                        let rel = errors(&values, &values.iter().map(|v| v.0).collect::<Vec<_>>())
                            .map_or(f64::NAN, |e| e.1);
                        (
                            values.iter().map(|v| v.0).collect(),
                            format!(
                                "a run of {} at {n} iterations (seed {}, {t:.1} s, its own relative σ {rel:.1e})",
                                c.label(),
                                seed.wrapping_add(1000)
                            ),
                        )
                    }
                    None => (
                        Vec::new(),
                        "none (no configuration reaches the group)".into(),
                    ),
                }
            }
        };
        let points = runs
            .iter()
            .filter_map(|(c, spp, t, values)| {
                let (rel_error, rel_std_error) = errors(values, &refvals)?;
                Some(Point {
                    config: *c,
                    spp: *spp,
                    time_s: *t,
                    sensor: g.name.clone(),
                    rel_error,
                    rel_std_error,
                    efficiency: efficiency(rel_std_error, *t),
                    flagged: values.iter().filter(|v| v.2).count(),
                })
            })
            .collect();
        out.push(GroupTrade {
            sensor: g.name.clone(),
            points,
            reference: said,
            unreachable,
        });
    }
    for (s, (sensors, responses)) in subject.scenes().iter_mut().zip(saved) {
        s.sensors = sensors;
        s.responses = responses;
    }
    out
}

/// 1/(σ² t), finite (0 when it cannot be told).
fn efficiency(rel_std_error: f64, t: f64) -> f64 {
    let e = 1.0 / (rel_std_error * rel_std_error * t.max(1e-9));
    if e.is_finite() {
        e
    } else {
        0.0
    }
}

/// The most efficient configuration at its largest budget, by its own
/// relative σ, among runs without flagged bins when there are any.
fn best_config(runs: &[Run]) -> Option<(Config, u64)> {
    let mut best: Option<(Config, u64, (usize, f64))> = None;
    for (i, (c, spp, t, values)) in runs.iter().enumerate() {
        let last = runs.get(i + 1).is_none_or(|n| n.0 != *c);
        if !last {
            continue;
        }
        let own: Vec<f64> = values.iter().map(|v| v.0).collect();
        let Some((_, s)) = errors(values, &own) else {
            continue;
        };
        let flagged = values.iter().filter(|v| v.2).count();
        let key = (flagged, -efficiency(s, *t));
        if best.as_ref().is_none_or(|b| key < b.2) {
            best = Some((*c, *spp, key));
        }
    }
    best.map(|(c, spp, _)| (c, spp))
}

/// The CSV of docs/formats.md: one row per configuration, budget and
/// sensor.
pub fn write_csv(w: &mut dyn Write, trades: &[GroupTrade]) -> io::Result<()> {
    writeln!(
        w,
        "estimator,mis,sampler,spp,time_s,sensor,rel_error,rel_std_error,efficiency"
    )?;
    for g in trades {
        for p in &g.points {
            let (e, m, s) = p.config.names();
            writeln!(
                w,
                "{e},{m},{s},{},{:e},{},{:e},{:e},{:e}",
                p.spp,
                p.time_s,
                csv_field(&p.sensor),
                p.rel_error,
                p.rel_std_error,
                p.efficiency
            )?;
        }
    }
    Ok(())
}

fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// A Markdown summary: per group, the reference, and per configuration
/// its largest run with the predicted times to 1e-2, 1e-3 and 1e-4.
pub fn summary(trades: &[GroupTrade]) -> String {
    let mut s = String::new();
    for g in trades {
        s.push_str(&format!(
            "\n## {}\n\nReference: {}.\n\n| configuration | spp | time [s] | rel. error | rel. σ | efficiency [1/s] | to 1e-2 | to 1e-3 | to 1e-4 | flagged |\n|---|---|---|---|---|---|---|---|---|---|\n",
            g.sensor, g.reference
        ));
        let mut last: Vec<&Point> = Vec::new();
        for (i, p) in g.points.iter().enumerate() {
            if g.points.get(i + 1).is_none_or(|n| n.config != p.config) {
                last.push(p);
            }
        }
        last.sort_by(|a, b| b.efficiency.total_cmp(&a.efficiency));
        for p in last {
            s.push_str(&format!(
                "| {} | {} | {:.2} | {:.2e} | {:.2e} | {:.3e} | {} | {} | {} | {} |\n",
                p.config.label(),
                p.spp,
                p.time_s,
                p.rel_error,
                p.rel_std_error,
                p.efficiency,
                duration(p.time_to(1e-2)),
                duration(p.time_to(1e-3)),
                duration(p.time_to(1e-4)),
                p.flagged
            ));
        }
        for c in &g.unreachable {
            s.push_str(&format!(
                "| {} | unreachable | | | | | | | | |\n",
                c.label()
            ));
        }
    }
    s
}

/// Seconds in a readable unit.
fn duration(t: f64) -> String {
    if !t.is_finite() {
        "—".into()
    } else if t < 120.0 {
        format!("{t:.2} s")
    } else if t < 7200.0 {
        format!("{:.1} min", t / 60.0)
    } else if t < 172_800.0 {
        format!("{:.1} h", t / 3600.0)
    } else {
        format!("{:.0} d", t / 86400.0)
    }
}

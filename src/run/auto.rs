//! `--estimator auto`: model only what the scene requires, applied to the
//! estimator (docs/physics.md, "Choosing the estimator").
//!
//! Every sensor group runs alone ([`PILOT_SPP`] iterations) under bdpt,
//! path and light tracing. Each pilot's efficiency is 1/(σ_rel² t), σ_rel
//! the RMS over the group's bins of σ/|value|, t its wall time; a pilot
//! with measurements flagged `unconverged` or unreachable ranks below one
//! with fewer, whatever its efficiency (its σ cannot be trusted). The group
//! then runs under the best one with the run's stopping rule. Where two
//! pilots' values differ by more than [`DISAGREE_Z`] combined standard
//! errors, one of them is wrong with an error bar that does not say so
//! (issue 11's tiny emitter under path tracing): the measurement is flagged
//! with both values, whatever the chosen estimator reads.

use super::{run, trust, GroupResult, RunResult, Settings, Stop};
use crate::estimator::{Counters, Strategies};
use crate::scene::Scene;
use std::time::Instant;

/// Iterations of each pilot run.
pub const PILOT_SPP: u64 = 64;

/// Pilots whose values differ by more than this many combined standard
/// errors disagree.
pub const DISAGREE_Z: f64 = 5.0;

/// The estimators the pilots compare.
pub const CANDIDATES: [Strategies; 3] = [Strategies::Bdpt, Strategies::Path, Strategies::Light];

/// The choice for one sensor group (the output's `auto` array).
#[derive(Clone, Debug)]
pub struct Choice {
    /// Sensor (group) name.
    pub sensor: String,
    /// The estimator the group ran with.
    pub estimator: Strategies,
    /// Each candidate's pilot efficiency 1/(σ_rel² t) [1/s] (0 when it
    /// cannot reach the group or has no error bar).
    pub efficiency: Vec<(Strategies, f64)>,
    /// Each candidate's measurements flagged in its pilot.
    pub flagged: Vec<(Strategies, usize)>,
}

/// One pilot: per bin value and σ (None if unreachable), flagged bins,
/// efficiency.
struct Pilot {
    values: Option<Vec<(f64, f64)>>,
    flagged: usize,
    efficiency: f64,
}

fn pilot(scene: &Scene, settings: &Settings, s: Strategies) -> Pilot {
    let mut p = *settings;
    p.estimator.strategies = s;
    p.estimator.only = None;
    p.stop = Stop {
        spp: Some(PILOT_SPP),
        ..Stop::default()
    };
    let result = run(scene, &p, &mut |_, _| {});
    let (mut values, mut flagged) = (None, 0);
    for g in &result.groups {
        let bins = g.tally.bins();
        if g.unreachable.is_some() {
            flagged += bins;
            continue;
        }
        values = Some(
            (0..bins)
                .map(|b| (g.tally.mean(b), g.tally.std_error(b)))
                .collect::<Vec<_>>(),
        );
        flagged += (0..bins)
            .filter(|&b| !trust::judge(&g.tally, &g.record, b).problems.is_empty())
            .count();
    }
    let efficiency = values.as_ref().map_or(0.0, |v| {
        let rel: Vec<f64> = v
            .iter()
            .filter(|(m, _)| *m != 0.0)
            .map(|(m, e)| (e / m).powi(2))
            .collect();
        if rel.is_empty() {
            return 0.0;
        }
        let r2 = rel.iter().sum::<f64>() / rel.len() as f64;
        let e = 1.0 / (r2 * result.time_s.max(1e-9));
        if e.is_finite() {
            e
        } else {
            0.0
        }
    });
    Pilot {
        values,
        flagged,
        efficiency,
    }
}

/// Run every group under the estimator its pilots found best. The scene's
/// groups are swapped in one at a time (each runs alone, so its time is
/// its own) and put back. With `--time T`, what the pilots leave of T is
/// shared evenly among the groups still to run.
pub fn run_auto(
    scene: &mut Scene,
    settings: &Settings,
    progress: &mut dyn FnMut(Option<f64>, f64),
) -> RunResult {
    run_groups(scene, settings, None, progress)
}

/// [`run_auto`] with the choices made already, one per group (the bands
/// of a spectral scene after the first, which run under the first band's
/// choices: docs/physics.md, "Choosing the estimator"): no pilots, and
/// the choices are reported as they were made.
pub fn run_chosen(
    scene: &mut Scene,
    settings: &Settings,
    choices: &[Choice],
    progress: &mut dyn FnMut(Option<f64>, f64),
) -> RunResult {
    run_groups(scene, settings, Some(choices), progress)
}

fn run_groups(
    scene: &mut Scene,
    settings: &Settings,
    given: Option<&[Choice]>,
    progress: &mut dyn FnMut(Option<f64>, f64),
) -> RunResult {
    let start = Instant::now();
    let groups = std::mem::take(&mut scene.sensors);
    let n = groups.len();
    let mut results: Vec<GroupResult> = Vec::with_capacity(n);
    let mut choices = Vec::with_capacity(n);
    let (mut counters, mut paths) = (Counters::default(), 0u64);
    let mut partial: Vec<String> = Vec::new();
    let mut interrupted = false;
    for (gi, g) in groups.iter().enumerate() {
        scene.sensors = vec![g.clone()];
        let chosen = given.and_then(|c| c.iter().find(|c| c.sensor == g.name));
        let pilots: Vec<(Strategies, Pilot)> = match chosen {
            Some(_) => Vec::new(),
            None => CANDIDATES
                .iter()
                .map(|&s| (s, pilot(scene, settings, s)))
                .collect(),
        };
        let best = match chosen {
            Some(c) => c.estimator,
            None => pilots
                .iter()
                .filter(|(_, p)| p.values.is_some())
                .min_by(|a, b| {
                    (a.1.flagged, -a.1.efficiency)
                        .partial_cmp(&(b.1.flagged, -b.1.efficiency))
                        .unwrap_or(std::cmp::Ordering::Equal)
                })
                .map_or(settings.estimator.strategies, |(s, _)| *s),
        };
        let mut s = *settings;
        s.estimator.strategies = best;
        s.estimator.only = None;
        if let Some(t) = settings.stop.time {
            let left = (t - start.elapsed().as_secs_f64()).max(0.0);
            s.stop.time = Some((left / (n - gi) as f64).max(1e-3));
        }
        let r = run(scene, &s, &mut |f, _| {
            progress(
                f.map(|f| (gi as f64 + f) / n as f64),
                start.elapsed().as_secs_f64(),
            )
        });
        counters.add(&r.counters);
        paths += r.paths;
        interrupted |= r.interrupted;
        for note in r.partial_reach {
            if !partial.contains(&note) {
                partial.push(note);
            }
        }
        let mut group = r
            .groups
            .into_iter()
            .next()
            .unwrap_or_else(|| GroupResult::new(g.tally_bins(), Some("the group did not run")));
        group.flags.extend(disagreements(&pilots));
        results.push(group);
        choices.push(match chosen {
            Some(c) => c.clone(),
            None => Choice {
                sensor: g.name.clone(),
                estimator: best,
                efficiency: pilots.iter().map(|(s, p)| (*s, p.efficiency)).collect(),
                flagged: pilots.iter().map(|(s, p)| (*s, p.flagged)).collect(),
            },
        });
    }
    scene.sensors = groups;
    RunResult {
        groups: results,
        counters,
        paths,
        time_s: start.elapsed().as_secs_f64(),
        partial_reach: partial,
        auto: choices,
        interrupted,
    }
}

/// The bins where two pilots disagree beyond [`DISAGREE_Z`] combined
/// standard errors, with the reason in words.
fn disagreements(pilots: &[(Strategies, Pilot)]) -> Vec<(u32, trust::Problem)> {
    let mut out = Vec::new();
    let bins = pilots
        .iter()
        .filter_map(|(_, p)| p.values.as_ref().map(Vec::len))
        .max()
        .unwrap_or(0);
    for b in 0..bins {
        let mut worst: Option<(f64, String)> = None;
        for (i, (sa, pa)) in pilots.iter().enumerate() {
            for (sb, pb) in &pilots[i + 1..] {
                let (Some(va), Some(vb)) = (pa.values.as_ref(), pb.values.as_ref()) else {
                    continue;
                };
                let ((ma, ea), (mb, eb)) = (va[b], vb[b]);
                // A pilot that sampled nothing (0 ± 0) says nothing about
                // the other's error bar: it is its own `no sample` flag.
                if (ma == 0.0 && ea == 0.0) || (mb == 0.0 && eb == 0.0) {
                    continue;
                }
                let s = (ea * ea + eb * eb).sqrt();
                let d = (ma - mb).abs();
                let z = if s > 0.0 {
                    d / s
                } else if d > 0.0 {
                    f64::INFINITY
                } else {
                    0.0
                };
                if z > DISAGREE_Z && worst.as_ref().is_none_or(|w| z > w.0) {
                    let zs = if z < 1e3 {
                        format!("{z:.1}")
                    } else if z.is_finite() {
                        format!("{z:.1e}")
                    } else {
                        "∞".into()
                    };
                    worst = Some((
                        z,
                        format!(
                            "the {PILOT_SPP}-iteration pilots disagree: {} reads {ma:.4e} ± {ea:.1e}, {} {mb:.4e} ± {eb:.1e} ({zs} σ apart): one error bar is wrong",
                            sa.name(),
                            sb.name()
                        ),
                    ));
                }
            }
        }
        if let Some((_, why)) = worst {
            out.push((b as u32, trust::Problem::Other(why)));
        }
    }
    out
}

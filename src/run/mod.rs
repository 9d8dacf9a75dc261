//! Running estimators: sample allocation, parallel execution, accumulation
//! and stopping rules (docs/architecture.md, "Seams"; docs/theory.md §8, §9).
//!
//! The work of a sensor group is cut into fixed *units* of consecutive
//! iterations; the cut depends only on the group's bin count, every path's
//! random stream only on (seed, group, iteration, bin), and unit results are
//! merged in unit order. So the output is bit-identical for any thread
//! count, and for any stopping rule that ends at the same iteration count.

pub mod plan;
pub mod reach;
pub mod tally;

use crate::estimator::{Counters, Estimator, Heuristic, Scratch, Strategies, Tracer};
use crate::math::sampler::{Sampler, SamplerKind};
use crate::scene::Scene;
use plan::{plan_round, unit_iterations, Unit, MAX_ROUND_UNITS};
use rayon::prelude::*;
use std::time::Instant;
use tally::{Tally, REPLICATES};

/// When to stop.
#[derive(Clone, Copy, Debug, Default)]
pub struct Stop {
    /// Fixed number of iterations per group.
    pub spp: Option<u64>,
    /// Time budget [s].
    pub time: Option<f64>,
    /// Target relative standard error for every measurement.
    pub rel_error: Option<f64>,
    /// Absolute standard error that also counts as converged (in each
    /// measurement's unit); 0 by default.
    pub abs_error: f64,
}

/// Iterations before the error-based rule is consulted, so that the
/// standard error estimate itself is meaningful.
pub const MIN_ITERATIONS_FOR_ERROR_RULE: u64 = 64;

/// Run settings.
#[derive(Clone, Copy, Debug)]
pub struct Settings {
    /// Estimator and strategy subset.
    pub estimator: Estimator,
    /// Random seed.
    pub seed: u64,
    /// Stopping rule.
    pub stop: Stop,
    /// How the leading dimensions are sampled.
    pub sampler: SamplerKind,
}

impl Settings {
    /// Defaults for a fixed-count run: the balance heuristic, unbounded
    /// depth, the Sobol' sampler, `spp` iterations at `seed`.
    pub fn fixed(strategies: Strategies, seed: u64, spp: u64) -> Self {
        Settings {
            estimator: Estimator {
                strategies,
                heuristic: Heuristic::Balance,
                max_depth: None,
                only: None,
            },
            seed,
            stop: Stop {
                spp: Some(spp),
                ..Stop::default()
            },
            sampler: SamplerKind::Sobol,
        }
    }
}

/// The results for one sensor group.
#[derive(Clone, Debug)]
pub struct GroupResult {
    /// Statistics of the iteration totals, per bin.
    pub tally: Tally,
    /// `Some(reason)` when the estimator provably cannot reach the group.
    pub unreachable: Option<&'static str>,
}

/// The results of a run.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// Per group, in sensor-file order.
    pub groups: Vec<GroupResult>,
    /// Event counts.
    pub counters: Counters,
    /// Eye–light subpath pairs traced.
    pub paths: u64,
    /// Wall time [s].
    pub time_s: f64,
    /// Light the estimator provably cannot sample in this scene (notes).
    pub partial_reach: Vec<String>,
}

/// Trace one unit, leaving the per-bin sums of its iteration totals
/// (divided by the bin count) in `sums`, which it resizes and overwrites.
fn run_unit(
    scene: &Scene,
    settings: &Settings,
    unit: Unit,
    scratch: &mut Scratch,
    sums: &mut Vec<f64>,
    counters: &mut Counters,
) {
    let g = &scene.sensors[unit.group as usize];
    let bins = g.bins() as usize;
    let inv_bins = 1.0 / bins as f64;
    sums.clear();
    sums.resize(bins, 0.0);
    let replicate = unit.replicate() as u64;
    let base = unit.replicate_offset();
    let tracer = Tracer {
        scene,
        est: &settings.estimator,
    };
    for it in unit.first..unit.first + unit.count {
        let k = base + (it - unit.first);
        for b in 0..bins as u32 {
            let mut sampler = Sampler::for_pair(
                settings.sampler,
                settings.seed,
                unit.group,
                it,
                b,
                replicate,
                k,
            );
            tracer.trace_pair(
                unit.group,
                b,
                &mut sampler,
                scratch,
                counters,
                &mut |bin, v| {
                    sums[bin as usize] += v;
                },
            );
        }
    }
    // Every contribution is divided by the bin count: the group's
    // densities are mixtures over its bins (sensor module doc).
    for a in sums.iter_mut() {
        *a *= inv_bins;
    }
}

/// A round's per-unit sums are collected and then merged when they fit in
/// this many values (16 MiB); larger rounds (cameras: a unit's sums are an
/// image) run per replicate.
const COLLECT_LIMIT: usize = 1 << 21;

/// Run the units of one round and add their sums into the tallies. For
/// every replicate, its units' sums are added to its row in unit order
/// whichever way the round runs, so the result does not depend on the way
/// or on the thread count.
///
/// Small rounds run unit by unit in parallel (fine-grained tasks keep both
/// threads busy to the end of the round) and are merged afterwards. Large
/// ones run as one task per (group, replicate) that adds each unit into
/// that replicate's row as it goes: memory stays at the tally plus one row
/// per thread (collecting every unit first would hold a round's worth of
/// images, gigabytes for a megapixel camera).
fn run_round(
    scene: &Scene,
    settings: &Settings,
    plan: &[Unit],
    groups: &mut [GroupResult],
) -> Counters {
    let size: usize = plan
        .iter()
        .map(|u| scene.sensors[u.group as usize].bins() as usize)
        .sum();
    let counters = if size <= COLLECT_LIMIT {
        run_by_unit(scene, settings, plan, groups)
    } else {
        run_by_replicate(scene, settings, plan, groups)
    };
    for u in plan {
        groups[u.group as usize].tally.count(u.replicate(), u.count);
    }
    let mut total = Counters::default();
    for c in &counters {
        total.add(c);
    }
    total
}

/// Add a unit's per-bin sums into its replicate's row: the one place the
/// tally's sums grow, so both ways of running a round add alike.
#[inline]
fn add_unit(row: &mut [f64], sums: &[f64]) {
    for (a, b) in row.iter_mut().zip(sums) {
        *a += *b;
    }
}

/// [`run_round`] unit by unit, merged in plan (= unit) order.
fn run_by_unit(
    scene: &Scene,
    settings: &Settings,
    plan: &[Unit],
    groups: &mut [GroupResult],
) -> Vec<Counters> {
    let results: Vec<(Vec<f64>, Counters)> = plan
        .par_iter()
        .map_init(Scratch::default, |scratch, &u| {
            let (mut sums, mut counters) = (Vec::new(), Counters::default());
            run_unit(scene, settings, u, scratch, &mut sums, &mut counters);
            (sums, counters)
        })
        .collect();
    plan.iter()
        .zip(results)
        .map(|(u, (sums, counters))| {
            add_unit(groups[u.group as usize].tally.row_mut(u.replicate()), &sums);
            counters
        })
        .collect()
}

/// [`run_round`] as one task per (group, replicate).
fn run_by_replicate(
    scene: &Scene,
    settings: &Settings,
    plan: &[Unit],
    groups: &mut [GroupResult],
) -> Vec<Counters> {
    let mut chains: Vec<Vec<Unit>> = vec![Vec::new(); groups.len() * REPLICATES];
    for u in plan {
        chains[u.group as usize * REPLICATES + u.replicate()].push(*u);
    }
    let mut tasks: Vec<(&mut [f64], Vec<Unit>)> = Vec::new();
    let mut chains = chains.into_iter();
    for g in groups.iter_mut() {
        for row in g.tally.rows_mut() {
            let units = chains.next().unwrap_or_default();
            if !units.is_empty() {
                tasks.push((row, units));
            }
        }
    }
    tasks
        .into_par_iter()
        .map_init(
            || (Scratch::default(), Vec::new()),
            |(scratch, sums), (row, units)| {
                let mut counters = Counters::default();
                for u in units {
                    run_unit(scene, settings, u, scratch, sums, &mut counters);
                    add_unit(row, sums);
                }
                counters
            },
        )
        .collect()
}

/// Whether every measurement of a group meets the error target.
fn converged(t: &Tally, stop: &Stop) -> bool {
    let Some(e) = stop.rel_error else {
        return false;
    };
    if t.n < MIN_ITERATIONS_FOR_ERROR_RULE || t.replicates_filled() < REPLICATES {
        return false;
    }
    (0..t.bins()).all(|i| t.std_error(i) <= e * t.mean(i).abs() + stop.abs_error)
}

/// Run the estimator over every sensor group. `progress` is called after
/// each round with the fraction done (when known) and the elapsed time.
/// Rounds double in size from one unit per group up to a cap; stopping
/// rules are checked between rounds.
pub fn run(
    scene: &Scene,
    settings: &Settings,
    progress: &mut dyn FnMut(Option<f64>, f64),
) -> RunResult {
    let start = Instant::now();
    let ngroups = scene.sensors.len();
    let mut groups: Vec<GroupResult> = scene
        .sensors
        .iter()
        .map(|g| GroupResult {
            tally: Tally::new(g.bins() as usize),
            unreachable: reach::unreachable(scene, g, &settings.estimator),
        })
        .collect();
    let mut counters = Counters::default();
    let mut paths = 0u64;
    let stop = settings.stop;
    let target = stop.spp;
    let mut active: Vec<bool> = groups.iter().map(|g| g.unreachable.is_none()).collect();
    // Units per group per round: the first round fills every replicate,
    // later rounds double.
    let mut round_units = REPLICATES as u64;
    let per_unit: Vec<u64> = scene
        .sensors
        .iter()
        .map(|g| unit_iterations(g.bins(), target))
        .collect();
    loop {
        let done: Vec<Option<u64>> = groups
            .iter()
            .zip(&active)
            .map(|(g, &a)| a.then_some(g.tally.n))
            .collect();
        let plan = plan_round(&done, &per_unit, round_units, target);
        if plan.is_empty() {
            break;
        }
        let t0 = Instant::now();
        counters.add(&run_round(scene, settings, &plan, &mut groups));
        for u in &plan {
            paths += u.count * scene.sensors[u.group as usize].bins() as u64;
        }
        let elapsed = start.elapsed().as_secs_f64();
        let round_time = t0.elapsed().as_secs_f64();
        for gi in 0..ngroups {
            if active[gi] {
                let t = &groups[gi].tally;
                if target.is_some_and(|n| t.n >= n) || converged(t, &stop) {
                    active[gi] = false;
                }
            }
        }
        let fraction = match (target, stop.time) {
            (Some(n), _) => {
                let done: u64 = groups
                    .iter()
                    .filter(|g| g.unreachable.is_none())
                    .map(|g| g.tally.n.min(n))
                    .sum();
                let total = n * groups.iter().filter(|g| g.unreachable.is_none()).count() as u64;
                Some(if total > 0 {
                    done as f64 / total as f64
                } else {
                    1.0
                })
            }
            (None, Some(t)) => Some((elapsed / t).min(1.0)),
            _ => None,
        };
        progress(fraction, elapsed);
        if !active.iter().any(|&a| a) {
            break;
        }
        if let Some(limit) = stop.time {
            // Stop when the next (twice as large) round would overrun.
            let next_time = round_time
                * if round_units < MAX_ROUND_UNITS {
                    2.0
                } else {
                    1.0
                };
            if elapsed + next_time > limit {
                break;
            }
        }
        // Round sizes grow by a fixed rule, not by timing, so the error
        // rule is checked at the same iteration counts on every machine.
        round_units = (round_units * 2).min(MAX_ROUND_UNITS);
    }
    RunResult {
        groups,
        counters,
        paths,
        time_s: start.elapsed().as_secs_f64(),
        partial_reach: reach::partial(scene, &settings.estimator),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimator::Strategies;
    use std::path::Path;

    /// The two ways of running a round give bit-identical tallies and
    /// counts (each replicate's row receives its units in unit order).
    #[test]
    fn rounds_by_unit_and_by_replicate_agree_bit_for_bit() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let scene = crate::scene::load_files(
            &root.join("scenes/default.json"),
            &root.join("sensors/default.json"),
        )
        .expect("default scene");
        let settings = Settings::fixed(Strategies::Bdpt, 3, 200);
        let fresh = || -> Vec<GroupResult> {
            scene
                .sensors
                .iter()
                .map(|g| GroupResult {
                    tally: Tally::new(g.bins() as usize),
                    unreachable: None,
                })
                .collect()
        };
        // Two rounds of 64 units per group, planned as the run loop plans
        // them (units of at most 3 iterations, so that 64 units span every
        // replicate twice).
        let (mut a, mut b) = (fresh(), fresh());
        let per: Vec<u64> = scene
            .sensors
            .iter()
            .map(|g| unit_iterations(g.bins(), Some(200)).min(3))
            .collect();
        for round in 0..2u64 {
            let done: Vec<Option<u64>> = per.iter().map(|p| Some(round * 64 * p)).collect();
            let plan = plan_round(&done, &per, 64, None);
            assert_eq!(plan.len(), 64 * per.len());
            let ca = run_by_unit(&scene, &settings, &plan, &mut a);
            let cb = run_by_replicate(&scene, &settings, &plan, &mut b);
            let total = |c: &[Counters]| c.iter().map(|c| c.rays).sum::<u64>();
            assert_eq!(total(&ca), total(&cb));
            assert!(total(&ca) > 0);
        }
        for (ga, gb) in a.iter().zip(&b) {
            let bits = |t: &Tally| t.sums.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&ga.tally), bits(&gb.tally));
            assert!(ga.tally.sums.iter().any(|&x| x != 0.0));
        }
    }
}

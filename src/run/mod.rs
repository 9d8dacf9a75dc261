//! Running estimators: sample allocation, parallel execution, accumulation
//! and stopping rules (docs/architecture.md, "Seams"; docs/theory.md §8, §9).
//!
//! The work of a sensor group is cut into fixed *units* of consecutive
//! iterations; the cut depends only on the group's bin count, every path's
//! random stream only on (seed, group, iteration, bin), and unit results are
//! merged in unit order. So the output is bit-identical for any thread
//! count, and for any stopping rule that ends at the same iteration count.

pub mod auto;
pub mod checkpoint;
pub mod components;
pub mod diagnostics;
pub mod execute;
pub mod hash;
pub mod inputs;
pub mod interrupt;
pub mod memory;
pub mod near;
pub mod plan;
pub mod progress;
pub mod reach;
pub mod shard;
pub mod state;
pub mod tally;
pub mod trust;

use crate::estimator::{Counters, Estimator, Heuristic, Strategies};
use crate::math::sampler::SamplerKind;
use crate::scene::Scene;
use diagnostics::Record;
use plan::{plan_round, unit_iterations, Unit, MAX_ROUND_UNITS};
pub use progress::Progress;
pub use state::{Shard, State};
use std::time::{Duration, Instant};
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
    /// What tells whether the error bars can be trusted ([`trust`]).
    pub record: Record,
    /// Reasons not to trust bins that the record cannot show: a point
    /// sensor next to a surface under light tracing ([`near`]), the
    /// pilots' disagreement of `--estimator auto`; as (bin, problem).
    pub flags: Vec<(u32, trust::Problem)>,
}

impl GroupResult {
    /// An empty result for a group of `bins` bins.
    pub fn new(bins: usize, unreachable: Option<&'static str>) -> Self {
        GroupResult {
            tally: Tally::new(bins),
            unreachable,
            record: Record::new(bins),
            flags: Vec::new(),
        }
    }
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
    /// Notes for the output: light the estimator provably cannot sample in
    /// this scene, and what the command line adds (`--estimator auto` names
    /// radiosity where it applies).
    pub partial_reach: Vec<String>,
    /// Under `--estimator auto`: the estimator chosen for each group
    /// ([`auto`]); empty otherwise.
    pub auto: Vec<auto::Choice>,
    /// SIGINT or SIGTERM stopped the run before its stopping rule: the
    /// results are those of the iterations done (docs/formats.md).
    pub interrupted: bool,
}

/// Whether a group's next unit runs even when the budget is spent: its
/// first unit (every group gets a result), and for groups of several
/// iterations per unit the units until every replicate has one. A run
/// stopped after that has done `n` iterations in full units of
/// `per_unit`, so `--spp n` cuts its work into the same units and gives
/// the same values, bit for bit (`plan::unit_iterations`).
fn must_run(t: &Tally, per_unit: u64) -> bool {
    t.n == 0 || (per_unit > 1 && t.n < per_unit * REPLICATES as u64)
}

/// The time budget: the wall time per pair measured so far (the first
/// pieces are the pilot) predicts whether the next piece would end past
/// the deadline.
#[derive(Default)]
struct Budget {
    pairs: u64,
    time: Duration,
}

impl Budget {
    fn record(&mut self, pairs: u64, time: Duration) {
        self.pairs += pairs;
        self.time += time;
    }

    fn would_overrun(&self, piece: &execute::Piece, deadline: Option<Instant>) -> bool {
        let Some(deadline) = deadline else {
            return false;
        };
        let now = Instant::now();
        if now >= deadline {
            return true;
        }
        if self.pairs == 0 {
            return false;
        }
        let per_pair = self.time.as_secs_f64() / self.pairs as f64;
        let predicted = Duration::from_secs_f64((per_pair * piece.pairs as f64).min(1e9));
        now + predicted > deadline
    }
}

/// Whether every measurement of a group meets the error target, with an
/// error bar that can be trusted: a measurement the verdict of [`trust`]
/// flags holds the group back (its σ says nothing yet), except one that no
/// sample has reached at all: more iterations rarely change that (a pixel
/// that sees only the void), and its row stays flagged in the output
/// (docs/physics.md, "Stopping rules").
fn converged(g: &GroupResult, stop: &Stop) -> bool {
    let t = &g.tally;
    let Some(e) = stop.rel_error else {
        return false;
    };
    if t.n < MIN_ITERATIONS_FOR_ERROR_RULE || t.replicates_filled() < REPLICATES {
        return false;
    }
    (0..t.bins()).all(|i| {
        t.std_error(i) <= e * t.mean(i).abs() + stop.abs_error
            && trust::judge(t, &g.record, i)
                .problems
                .iter()
                .all(|p| *p == trust::Problem::NoSample)
    })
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
    run_observed(scene, settings, &mut |p| progress(p.fraction, p.elapsed))
}

/// [`run`], with the whole state after each round handed to `observe`
/// (the tallies so far: a progress display shows which measurements hold
/// the run up, see [`progress`]).
pub fn run_observed(
    scene: &Scene,
    settings: &Settings,
    observe: &mut dyn FnMut(&Progress),
) -> RunResult {
    let state = run_state(
        scene,
        settings,
        State::fresh(scene, settings),
        observe,
        &mut |_| {},
    );
    finish(scene, settings, state)
}

/// The iterations per unit of every group (`plan::unit_iterations`).
pub fn units_of(scene: &Scene, settings: &Settings) -> Vec<u64> {
    scene
        .sensors
        .iter()
        .map(|g| unit_iterations(g.bins(), settings.stop.spp))
        .collect()
}

/// Run from `state` (a fresh one, a checkpoint's, a shard's) until the
/// stopping rule or a signal ends the run, and return the state then.
/// `observe` is called after each round, `boundary` after every piece of
/// work (a unit boundary: where a checkpoint may be written). A run that
/// computes only some replicates (a shard) takes no notice of a stopping
/// rule other than `--spp`.
pub fn run_state(
    scene: &Scene,
    settings: &Settings,
    mut st: State,
    observe: &mut dyn FnMut(&Progress),
    boundary: &mut dyn FnMut(&State),
) -> State {
    let start = Instant::now();
    let before = st.elapsed_s;
    let ngroups = scene.sensors.len();
    let stop = settings.stop;
    let target = stop.spp;
    let sharded = st.partial();
    let per_unit = units_of(scene, settings);
    let deadline = stop
        .time
        .map(|t| start + Duration::from_secs_f64((t - before).max(0.0)));
    let mut budget = Budget::default();
    let mut bufs = execute::Buffers::default();
    let held = |st: &State, u: &Unit| st.held[u.group as usize] & (1 << u.replicate()) != 0;
    while !st.complete {
        // A round planned from the counts at its start: the same plan on
        // resumption as before the stop.
        let resumed = st.round_start.is_some();
        let round_start: Vec<Option<u64>> = match st.round_start.take() {
            Some(s) => s,
            None => (0..ngroups)
                .map(|g| st.active[g].then_some(st.next[g]))
                .collect(),
        };
        let full = plan_round(&round_start, &per_unit, st.round_units, target);
        if full.is_empty() {
            st.complete = true;
            break;
        }
        let plan: Vec<Unit> = full.iter().filter(|u| held(&st, u)).copied().collect();
        let skip = if resumed {
            (st.plan_done as usize).min(plan.len())
        } else {
            0
        };
        st.round_start = Some(round_start);
        st.plan_done = skip as u64;
        let todo = &plan[skip..];
        let mut stopped = false;
        let pieces = execute::pieces(scene, todo, deadline.is_some());
        let required = |p: &execute::Piece, groups: &[GroupResult]| {
            !sharded
                && todo[p.start..p.end]
                    .iter()
                    .any(|u| must_run(&groups[u.group as usize].tally, u.per_unit))
        };
        let mut next = 0;
        while next < pieces.len() {
            let mut piece = pieces[next];
            next += 1;
            let must = required(&piece, &st.groups);
            if !must && (interrupt::requested() || budget.would_overrun(&piece, deadline)) {
                stopped = true;
                st.interrupted = interrupt::requested();
                break;
            }
            // Work that runs whatever the budget runs as one piece, as
            // parallel as can be.
            while must
                && !piece.tiled
                && next < pieces.len()
                && !pieces[next].tiled
                && piece.values + pieces[next].values <= execute::COLLECT_LIMIT
                && required(&pieces[next], &st.groups)
            {
                piece.end = pieces[next].end;
                piece.pairs += pieces[next].pairs;
                piece.values += pieces[next].values;
                next += 1;
            }
            let t0 = Instant::now();
            st.counters.add(&execute::run_piece(
                scene,
                settings,
                todo,
                &piece,
                &mut st.groups,
                &mut bufs,
            ));
            st.paths += piece.pairs;
            st.plan_done = (skip + piece.end) as u64;
            st.elapsed_s = before + start.elapsed().as_secs_f64();
            budget.record(piece.pairs, t0.elapsed());
            boundary(&st);
        }
        let elapsed = before + start.elapsed().as_secs_f64();
        if !stopped {
            // The round is done: its iterations, and the groups whose rule
            // is met (checked only here, so that a resumed run checks at
            // the same counts).
            for u in &full {
                let g = u.group as usize;
                st.next[g] = st.next[g].max(u.first + u.count);
            }
            st.round_start = None;
            st.plan_done = 0;
            for gi in 0..ngroups {
                if st.active[gi] {
                    let done = if sharded {
                        st.next[gi]
                    } else {
                        st.groups[gi].tally.n
                    };
                    if target.is_some_and(|n| done >= n)
                        || (!sharded && converged(&st.groups[gi], &stop))
                    {
                        st.active[gi] = false;
                    }
                }
            }
        }
        let fraction = match (target, stop.time) {
            (Some(n), _) => {
                let reachable: Vec<usize> = (0..ngroups)
                    .filter(|&g| st.groups[g].unreachable.is_none())
                    .collect();
                let done: u64 = reachable
                    .iter()
                    .map(|&g| {
                        if sharded {
                            st.next[g]
                        } else {
                            st.groups[g].tally.n
                        }
                        .min(n)
                    })
                    .sum();
                let total = n * reachable.len() as u64;
                Some(if total > 0 {
                    done as f64 / total as f64
                } else {
                    1.0
                })
            }
            (None, Some(t)) => Some((elapsed / t).min(1.0)),
            _ => None,
        };
        st.elapsed_s = elapsed;
        observe(&Progress {
            fraction,
            elapsed,
            groups: &st.groups,
            active: &st.active,
        });
        if stopped {
            // A budget that ran out ends the run; a signal leaves it to be
            // resumed.
            st.complete = !st.interrupted;
            break;
        }
        if !st.active.iter().any(|&a| a) || deadline.is_some_and(|d| Instant::now() >= d) {
            st.complete = true;
            break;
        }
        // Round sizes grow by a fixed rule, not by timing, so the error
        // rule is checked at the same iteration counts on every machine.
        st.round_units = (st.round_units * 2).min(MAX_ROUND_UNITS);
    }
    st.elapsed_s = before + start.elapsed().as_secs_f64();
    st
}

/// The result of a run that has ended in `state` (done, interrupted, or
/// merged from shards): the flags that need the scene and the final
/// iteration counts, and the notes.
pub fn finish(scene: &Scene, settings: &Settings, state: State) -> RunResult {
    let mut groups = state.groups;
    for (g, r) in scene.sensors.iter().zip(groups.iter_mut()) {
        if r.unreachable.is_some() {
            continue;
        }
        for b in 0..g.bins() as usize {
            if let Some(why) = near::near_surface(scene, g, &settings.estimator, b, r.tally.n) {
                // On each of the bin's components (`components`).
                for k in 0..g.components() {
                    let bin = (k * g.bins() as usize + b) as u32;
                    r.flags
                        .push((bin, trust::Problem::NearSurface(why.clone())));
                }
            }
        }
    }
    RunResult {
        groups,
        counters: state.counters,
        paths: state.paths,
        time_s: state.elapsed_s,
        partial_reach: reach::partial(scene, &settings.estimator),
        auto: Vec::new(),
        interrupted: state.interrupted,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimator::Strategies;
    use diagnostics::UnitRecord;
    use plan::Unit;
    use std::path::Path;

    /// A large unit traced tile by tile in parallel gives the sums of the
    /// same unit traced by one thread, bit for bit (a 320 × 240 camera:
    /// 76 800 pairs, 19 tiles).
    #[test]
    fn tiled_units_equal_sequential_units_bit_for_bit() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let scene_text = std::fs::read_to_string(root.join("scenes/default.json")).expect("scene");
        let sensors = r#"{ "sensors": [ { "name": "cam", "type": "thin_lens", "position": [0, -0.9, 1.0],
            "look_at": [0, 0.5, 0.8], "up": [0, 0, 1], "fov_deg": 80, "resolution": [320, 240] } ] }"#;
        let scene =
            crate::scene::load_texts(&scene_text, "default", sensors, "cam").expect("scene");
        let settings = Settings::fixed(Strategies::Bdpt, 3, 64);
        // Unit 33 records no MIS shares, unit 147 does (19 + 4 · 32: units
        // of one iteration begin at unit 19 and record every 32nd; and so
        // replays the weights of every strategy).
        for index in [33, 147] {
            let unit = Unit {
                group: 0,
                index,
                first: index,
                count: 1,
                per_unit: 1,
            };
            assert!(unit.count * u64::from(scene.sensors[0].bins()) >= execute::BIG_PAIRS);
            let (mut a, mut b) = (Vec::new(), Vec::new());
            let (mut ra, mut rb) = (UnitRecord::default(), UnitRecord::default());
            let mut ca = Counters::default();
            let mut scratch = crate::estimator::Scratch::default();
            execute::run_unit(
                &scene,
                &settings,
                unit,
                &mut scratch,
                (&mut a, &mut ra),
                &mut ca,
            );
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(2)
                .build()
                .expect("pool");
            let cb = pool.install(|| {
                execute::run_unit_tiled(&scene, &settings, unit, (&mut b, &mut rb), &mut Vec::new())
            });
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a), bits(&b));
            assert!(a.iter().filter(|&&x| x != 0.0).count() > 1000);
            assert_eq!((ca.rays, ca.nonfinite), (cb.rays, cb.nonfinite));
            // The diagnostics too: counts, maxima and the shares.
            let (mut ta, mut tb) = (Record::new(a.len()), Record::new(b.len()));
            ta.totals.add(&ra);
            tb.totals.add(&rb);
            assert_eq!(ta.totals.nonzero, tb.totals.nonzero);
            assert_eq!(ta.totals.counts, tb.totals.counts);
            assert_eq!(bits(&ta.totals.top), bits(&tb.totals.top));
            assert!(ta.totals.nonzero.iter().any(|&x| x > 0));
            assert_eq!(ra.shares().map(bits), rb.shares().map(bits));
            assert_eq!(ra.shares().is_some(), index == 147);
            if let Some(sh) = ra.shares() {
                assert!(sh.iter().any(|&x| x != 0.0));
            }
        }
    }
}

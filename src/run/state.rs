//! The state of a run between two units of work: everything the run loop
//! needs to go on as if it had never stopped (docs/scaling.md,
//! "Checkpoints"). A checkpoint (`run/checkpoint.rs`) is this state in a
//! file; a shard's partial result (`run/shard.rs`) is the state of a run
//! that computes some replicates only.
//!
//! The loop's decisions depend only on what is here: which units a round
//! plans depends on the iteration counts at the round's start and the
//! round's size; the units of a round run in plan order, so the units done
//! are a prefix of the plan ([`State::plan_done`]); every replicate's row
//! receives its units' sums in unit order. A run resumed from a state
//! therefore adds the same numbers in the same order as one that never
//! stopped: the same bits.

use super::reach;
use super::tally::{Tally, ALL_REPLICATES};
use super::{GroupResult, Settings};
use crate::estimator::Counters;
use crate::scene::Scene;

/// Shard `index` of `count` (`--shard K/M`): the part of a fixed-count
/// run's (group, replicate) work it computes is [`super::shard::assign`]'s.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// K, 0 ≤ K < M.
    pub index: u32,
    /// M ≥ 1.
    pub count: u32,
}

/// The state of a run at a unit boundary.
#[derive(Clone, Debug)]
pub struct State {
    /// Per group: the tally of the replicates held and the record.
    pub groups: Vec<GroupResult>,
    /// Per group: the first iteration of the full run not yet planned (the
    /// iterations of all rounds finished so far; a shard skips the units of
    /// the replicates it does not hold).
    pub next: Vec<u64>,
    /// Per group: whether it still runs (not stopped by its rule).
    pub active: Vec<bool>,
    /// Units per group of the current (or next) round.
    pub round_units: u64,
    /// Mid-round: the iteration counts the current round was planned from
    /// (`None` for a stopped group); `None` between rounds.
    pub round_start: Option<Vec<Option<u64>>>,
    /// Mid-round: how many units of the round's plan (of the replicates
    /// held) are done.
    pub plan_done: u64,
    /// Event counts of the units done.
    pub counters: Counters,
    /// Pairs traced.
    pub paths: u64,
    /// Wall time spent so far [s], over every session of the run.
    pub elapsed_s: f64,
    /// Per group: the replicates this run computes (bit r: replicate r).
    pub held: Vec<u32>,
    /// The stopping rule has ended the run (nothing is left to do).
    pub complete: bool,
    /// A signal stopped the run before its rule did.
    pub interrupted: bool,
}

impl State {
    /// The state before any work, for a run that computes the replicates
    /// `held[g]` of each group `g` (every replicate: [`State::fresh`]).
    pub fn new(scene: &Scene, settings: &Settings, held: Vec<u32>) -> State {
        let groups: Vec<GroupResult> = scene
            .sensors
            .iter()
            .zip(&held)
            .map(|(g, &mask)| {
                let bins = g.tally_bins();
                let mut r =
                    GroupResult::new(bins, reach::unreachable(scene, g, &settings.estimator));
                if mask != ALL_REPLICATES {
                    r.tally = Tally::holding(bins, mask);
                    let per_unit = super::plan::unit_iterations(g.bins(), settings.stop.spp);
                    if mask & (1 << super::diagnostics::share_replicate(per_unit)) == 0 {
                        // Only one replicate's units record MIS shares.
                        r.record.shares = Vec::new();
                    }
                }
                r
            })
            .collect();
        State {
            active: groups.iter().map(|g| g.unreachable.is_none()).collect(),
            next: vec![0; groups.len()],
            groups,
            round_units: super::tally::REPLICATES as u64,
            round_start: None,
            plan_done: 0,
            counters: Counters::default(),
            paths: 0,
            elapsed_s: 0.0,
            held,
            complete: false,
            interrupted: false,
        }
    }

    /// The state before any work of a run of every replicate.
    pub fn fresh(scene: &Scene, settings: &Settings) -> State {
        Self::new(scene, settings, vec![ALL_REPLICATES; scene.sensors.len()])
    }

    /// Whether the run computes only part of the replicates (a shard).
    pub fn partial(&self) -> bool {
        self.held.iter().any(|&m| m != ALL_REPLICATES)
    }

    /// Whether the run holds a record of MIS shares for `g` (its replicate
    /// 0).
    pub fn holds_shares(&self, g: usize) -> bool {
        self.held[g] & 1 != 0
    }
}

impl State {
    /// Check a state read from a file against the `scene` it is to go on
    /// with (the sensors' count and bins, the replicates held) and take
    /// from the scene what the file does not hold: which groups the
    /// estimator cannot reach. `held` is what the run computes.
    pub fn attach(
        &mut self,
        scene: &Scene,
        settings: &Settings,
        held: &[u32],
    ) -> Result<(), String> {
        if self.groups.len() != scene.sensors.len() {
            return Err(format!(
                "it holds {} sensor groups, the sensor file {}",
                self.groups.len(),
                scene.sensors.len()
            ));
        }
        for (gi, (g, r)) in scene.sensors.iter().zip(self.groups.iter_mut()).enumerate() {
            if r.tally.bins() != g.tally_bins() {
                return Err(format!(
                    "sensor {:?} has {} bins, the state {}",
                    g.name,
                    g.tally_bins(),
                    r.tally.bins()
                ));
            }
            if self.held[gi] != held[gi] {
                return Err(format!(
                    "sensor {:?}: the state holds other replicates than this run computes",
                    g.name
                ));
            }
            r.unreachable = reach::unreachable(scene, g, &settings.estimator);
        }
        if self.next.len() != self.groups.len()
            || self.active.len() != self.groups.len()
            || self
                .round_start
                .as_ref()
                .is_some_and(|s| s.len() != self.groups.len())
        {
            return Err("its loop position does not match its groups".into());
        }
        Ok(())
    }
}

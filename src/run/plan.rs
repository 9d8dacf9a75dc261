//! How a run's work is cut: units of consecutive iterations of one sensor
//! group, dealt to replicates, and rounds of units. The cut is a function
//! of the bin counts and the settings only, never of timing or threads,
//! so results depend only on the seed and the iteration counts.

use super::tally::REPLICATES;

/// Largest number of units per group in one round.
pub const MAX_ROUND_UNITS: u64 = 256;

/// Pairs (eye + light subpath) per work unit, roughly.
const PAIRS_PER_UNIT: u64 = 1024;

/// Iterations in one unit of a group with `bins` bins: about
/// `PAIRS_PER_UNIT` pairs, but small enough that a fixed iteration count
/// `spp` fills every replicate. A function of the settings only, so results
/// stay independent of timing and threads.
pub fn unit_iterations(bins: u32, spp: Option<u64>) -> u64 {
    let by_pairs = (PAIRS_PER_UNIT / bins.max(1) as u64).max(1);
    match spp {
        Some(n) => by_pairs.min(n.div_ceil(REPLICATES as u64)).max(1),
        None => by_pairs,
    }
}

/// One work unit: iterations [first, first + count) of a group, the
/// `index`-th unit of that group, of `per_unit` iterations when full.
#[derive(Clone, Copy, Debug)]
pub struct Unit {
    /// The sensor group.
    pub group: u32,
    /// The unit's index within its group.
    pub index: u64,
    /// First iteration.
    pub first: u64,
    /// Iterations in this unit (`per_unit`, or fewer at a fixed count's end).
    pub count: u64,
    /// Iterations of a full unit of the group.
    pub per_unit: u64,
}

impl Unit {
    /// The replicate the unit's iterations belong to (unit u goes to
    /// replicate u mod R).
    pub fn replicate(&self) -> usize {
        (self.index % REPLICATES as u64) as usize
    }

    /// The position of the unit's first iteration within its replicate's
    /// sequence of iterations.
    pub fn replicate_offset(&self) -> u64 {
        (self.index / REPLICATES as u64) * self.per_unit
    }
}

/// Plan one round: for every group `g` with `done[g] = Some(n)` (n
/// iterations done; `None`: the group has stopped), `round_units` units of
/// `per_unit[g]` iterations from iteration n on, or fewer up to `target`
/// iterations. Units come group by group, in iteration order.
pub fn plan_round(
    done: &[Option<u64>],
    per_unit: &[u64],
    round_units: u64,
    target: Option<u64>,
) -> Vec<Unit> {
    let mut plan = Vec::new();
    for (gi, (done, &per)) in done.iter().zip(per_unit).enumerate() {
        let Some(mut next) = *done else {
            continue;
        };
        for _ in 0..round_units {
            let count = match target {
                Some(n) => per.min(n.saturating_sub(next)),
                None => per,
            };
            if count == 0 {
                break;
            }
            plan.push(Unit {
                group: gi as u32,
                index: next / per,
                first: next,
                count,
                per_unit: per,
            });
            next += count;
        }
    }
    plan
}

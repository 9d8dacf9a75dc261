//! What the run records, besides the replicate sums, to tell whether an
//! error bar can be trusted (docs/physics.md, "Diagnostics"; the verdict
//! itself is `run/trust.rs`).
//!
//! Per bin: how many iterations contributed anything, and the [`TOP`]
//! largest iteration totals (one *sample* is one iteration's total for
//! the bin, the quantity the estimate averages, docs/theory.md §8), whose
//! spread estimates the tail of the samples' distribution (Hill 1975). Per bin and per
//! strategy (s, t) of paths of at most [`WEIGHED_MAX_VERTICES`] vertices:
//! how many contributions the strategy made, and, in a fixed subset of the
//! iterations of one replicate ([`records_shares`], [`share_stride`]), the
//! part of the bin's value that MIS hands to it from the
//! paths the *other* strategies sampled. For a path x sampled by strategy j
//! with weight w_j, the part w_j w_k f/p_j is what the combination would
//! have credited to strategy k had k sampled x; its expectation summed over
//! j ≠ k is ∫ w_k (1 − w_k) f, a lower bound of strategy k's expected share
//! ∫ w_k f (Veach 1997 §9.2: E_j[w_k f/p_j] = ∫ w_k f where p_j > 0). A
//! strategy that holds such a share and has never contributed is a part of
//! the value the error bar cannot see (issue 11's 1° meter).
//!
//! Everything here is an integer count, a maximum, or a sum over the share
//! units (all of one replicate) taken in unit order, so the record is the same for any
//! thread count.

use super::plan::Unit;
use crate::estimator::{Contribution, WEIGHED_MAX_VERTICES};

/// Fewer iterations with a non-zero total than this: too few to trust σ
/// (`run/trust.rs`; here because it also decides where the shares begin,
/// [`first_share_unit`]).
pub const MIN_NONZERO: u64 = 20;

/// Largest samples kept per bin.
pub const TOP: usize = 8;

/// Strategies followed one by one: every (s, t) with 2 ≤ s + t ≤
/// [`WEIGHED_MAX_VERTICES`].
pub const TRACKED: usize = 12;

/// Per bin, the shares hold one slot per tracked strategy and, last, the
/// sum of every contribution of the same units (what the shares are
/// fractions of).
pub const SHARE_STRIDE: usize = TRACKED + 1;

/// The index of strategy (s, t) among the [`TRACKED`] ones: paths of n = s
/// + t vertices come in order of n, then of s.
#[inline]
pub fn strategy_index(s: usize, t: usize) -> Option<usize> {
    let n = s + t;
    (2..=WEIGHED_MAX_VERTICES)
        .contains(&n)
        .then(|| n * (n + 1) / 2 - 3 + s)
}

/// The strategy (s, t) of a [`strategy_index`].
pub fn strategy_of(k: usize) -> (usize, usize) {
    let mut n = 2;
    while (n + 1) * (n + 2) / 2 - 3 <= k {
        n += 1;
    }
    let s = k + 3 - n * (n + 1) / 2;
    (s, n - s)
}

/// The record of one unit, filled in the hot loop (reused from unit to
/// unit: nothing is allocated per path).
///
/// A unit of one iteration (a camera's: one sample of every pixel) keeps
/// no per-bin arrays: its samples are its sums, read once at the end, and
/// its strategy counts are a list of (bin, strategy) slots. Resetting and
/// merging a dozen per-bin arrays for every iteration of a megapixel
/// camera cost more than recording its contributions (issue 11).
#[derive(Default)]
pub struct UnitRecord {
    /// Whether the unit is one iteration (the lists below, not the arrays).
    one: bool,
    /// One iteration: the (bin × [`TRACKED`] + strategy) slot of every
    /// counted contribution.
    hits: Vec<u32>,
    /// One iteration: (bin, |sample| / bins) of every non-zero sample.
    closed: Vec<(u32, f64)>,
    /// Several iterations: per bin, its record (one place per bin: a
    /// contribution touches one cache line or two, not five arrays).
    bins: Vec<BinRecord>,
    /// Per bin × strategy: the delegated shares (share units only).
    shares: Vec<f64>,
    /// Whether this is a share unit, and which of its iterations record.
    share_its: ShareIterations,
}

/// The record of one bin in a unit of several iterations.
#[derive(Clone, Copy, Default)]
struct BinRecord {
    /// 1 + the iteration whose total `current` holds (0: none yet).
    tag: u64,
    /// The total of the iteration `tag` names, so far.
    current: f64,
    /// Iterations whose total was non-zero.
    nonzero: u64,
    /// The largest |iteration totals|, in decreasing order (0 where fewer
    /// were seen).
    top: [f64; TOP],
    /// Per strategy: contributions (saturating).
    counts: [u16; TRACKED],
}

impl BinRecord {
    /// Close the current iteration total.
    #[inline(always)]
    fn close(&mut self) {
        if self.tag != 0 && self.current != 0.0 {
            self.nonzero += 1;
            insert_top(&mut self.top, self.current.abs());
        }
    }
}

/// The iterations of a unit that record shares: none, or every
/// [`share_stride`]-th from the unit's first.
#[derive(Clone, Copy, Debug, Default)]
pub struct ShareIterations {
    on: bool,
    first: u64,
    stride: u64,
}

impl ShareIterations {
    /// Whether iteration `it` records shares (and so wants the weights of
    /// every strategy).
    #[inline]
    pub fn wants(&self, it: u64) -> bool {
        self.on && (it - self.first).is_multiple_of(self.stride)
    }
}

impl UnitRecord {
    /// Start a unit of a group with `bins` bins; `unit` decides whether
    /// shares are recorded ([`records_shares`]).
    pub fn start(&mut self, bins: usize, unit: &Unit) {
        self.share_its = ShareIterations {
            on: records_shares(unit),
            first: unit.first,
            stride: share_stride(unit.per_unit),
        };
        self.shares.clear();
        if self.share_its.on {
            self.shares.resize(bins * SHARE_STRIDE, 0.0);
        }
        self.one = unit.count == 1;
        if self.one {
            self.hits.clear();
            self.closed.clear();
            return;
        }
        self.bins.clear();
        self.bins.resize(bins, BinRecord::default());
    }

    /// Whether iteration `it` of this unit wants the weights of every
    /// strategy (and records its shares).
    #[inline]
    pub fn wants_weights(&self, it: u64) -> bool {
        self.share_its.wants(it)
    }

    /// Which iterations of this unit record shares (a copy, for tiles
    /// traced in parallel).
    pub fn share_iterations(&self) -> ShareIterations {
        self.share_its
    }

    /// Record contribution `c` of iteration `it`. A one-iteration unit's
    /// path is a push, small enough to inline into the hot loop; the
    /// per-bin records of longer units and the shares are out of line.
    #[inline(always)]
    pub fn record(&mut self, it: u64, c: &Contribution) {
        let b = c.bin as usize;
        if self.one {
            // Its samples are its sums (read at `finish`).
            if let Some(k) = strategy_index(c.s, c.t) {
                self.hits.push((b * TRACKED + k) as u32);
            }
        } else {
            self.record_in_bins(it, b, c);
        }
        if self.share_its.on {
            self.share(it, b, c);
        }
    }

    /// [`UnitRecord::record`] for a unit of several iterations: the
    /// iteration total of bin `b` and its strategy count.
    #[inline(never)]
    fn record_in_bins(&mut self, it: u64, b: usize, c: &Contribution) {
        let r = &mut self.bins[b];
        let tag = it + 1;
        if r.tag == tag {
            r.current += c.value;
        } else {
            r.close();
            r.tag = tag;
            r.current = c.value;
        }
        if let Some(k) = strategy_index(c.s, c.t) {
            r.counts[k] = r.counts[k].saturating_add(1);
        }
    }

    /// In a share unit: add contribution `c` to its bin's base and, if its
    /// iteration records shares, the parts that MIS credits to the other
    /// strategies of its path, value · w_k. The shares and their base come
    /// from the same iterations, so that their ratio estimates the
    /// strategy's share.
    #[cold]
    fn share(&mut self, it: u64, b: usize, c: &Contribution) {
        if !self.share_its.wants(it) {
            return;
        }
        self.shares[b * SHARE_STRIDE + TRACKED] += c.value;
        if c.weights.is_empty() || strategy_index(c.s, c.t).is_none() {
            return;
        }
        let n = c.s + c.t;
        for (sp, &w) in c.weights.iter().enumerate() {
            if sp != c.s && w > 0.0 {
                if let Some(k) = strategy_index(sp, n - sp) {
                    self.shares[b * SHARE_STRIDE + k] += c.value * w;
                }
            }
        }
    }

    /// End the unit: close every bin and divide by the bin count, as the
    /// sums are. `sums` are the unit's per-bin sums before that division
    /// (a one-iteration unit's samples).
    pub fn finish(&mut self, inv_bins: f64, sums: &[f64]) {
        if self.one {
            for (b, &x) in sums.iter().enumerate() {
                if x != 0.0 {
                    self.closed.push((b as u32, x.abs() * inv_bins));
                }
            }
            for x in self.shares.iter_mut() {
                *x *= inv_bins;
            }
            return;
        }
        for r in self.bins.iter_mut() {
            r.close();
            for x in r.top.iter_mut() {
                *x *= inv_bins;
            }
        }
        for x in self.shares.iter_mut() {
            *x *= inv_bins;
        }
    }

    /// The unit's shares (share units), to be merged in unit order.
    pub fn take_shares(&mut self) -> Option<Vec<f64>> {
        self.share_its.on.then(|| std::mem::take(&mut self.shares))
    }

    /// The unit's shares, borrowed (share units).
    pub fn shares(&self) -> Option<&[f64]> {
        self.share_its.on.then_some(&self.shares[..])
    }
}

/// Whether a unit records delegated shares: units u₀, u₀ + k, u₀ + 2k, …
/// of its group ([`first_share_unit`], k = [`share_units`]), a fixed
/// subset of the units, so that the explicit weights of every strategy
/// cost little (docs/performance.md). They all belong to one
/// replicate ([`share_replicate`]), and every unit's shares are merged in
/// plan order however the round runs, so the sums are the same for any
/// thread count and any cut into shards.
#[inline]
pub fn records_shares(unit: &Unit) -> bool {
    let u0 = first_share_unit(unit.per_unit);
    unit.index >= u0 && (unit.index - u0).is_multiple_of(share_units(unit.per_unit))
}

/// The units from one share unit to the next in a group of `per_unit`
/// iterations per unit: 128, or 32 when a unit holds fewer than
/// [`SHARE_ITERATIONS`] iterations (a camera's units hold one). A share
/// unit gives each bin as many share samples as it records iterations, so
/// a camera pixel would otherwise have one below 148 samples per pixel,
/// and none at all whenever that one sample was 0 (a pixel of sky half
/// hidden by a bar): then a strategy that holds part of its value and has
/// not contributed cannot be seen. Both are multiples of the replicate
/// count, so that the share units all belong to one replicate.
pub fn share_units(per_unit: u64) -> u64 {
    let r = crate::run::tally::REPLICATES as u64;
    if per_unit < SHARE_ITERATIONS {
        r
    } else {
        4 * r
    }
}

/// The first unit of a group of `per_unit` iterations per unit that
/// records shares: the earliest unit at whose end a bin can have
/// [`MIN_NONZERO`] non-zero samples. Before it every bin is flagged for too
/// few samples whatever the shares say, so a short run (a camera below 20
/// samples per pixel, whose units are one iteration each) does not pay for
/// shares it cannot use; at or after it, every bin has its shares.
pub fn first_share_unit(per_unit: u64) -> u64 {
    MIN_NONZERO.div_ceil(per_unit.max(1)) - 1
}

/// The replicate that holds a group's share units ([`records_shares`]).
pub fn share_replicate(per_unit: u64) -> usize {
    (first_share_unit(per_unit) % crate::run::tally::REPLICATES as u64) as usize
}

/// Within a share unit, every `share_stride`-th iteration records shares
/// (at least [`SHARE_ITERATIONS`] of a full unit). A unit of a single
/// meter holds up to 1024 iterations; a share is compared with σ only for
/// a strategy that has contributed fewer than 16 times, and there it needs
/// its order of magnitude, not its digits (an unseen share is typically
/// many σ), which 32 iterations give at a 32nd of the cost.
pub fn share_stride(per_unit: u64) -> u64 {
    (per_unit / SHARE_ITERATIONS).max(1)
}

/// The fewest iterations of a full share unit that record shares.
pub const SHARE_ITERATIONS: u64 = 32;

/// The record of a group: counts and maxima of all its units, shares of
/// its share units.
#[derive(Clone, Debug, Default)]
pub struct Record {
    /// Counts and maxima.
    pub totals: Totals,
    /// Per bin × [`SHARE_STRIDE`]: for each strategy ([`strategy_index`])
    /// Σ value · w_k over the contributions of the other strategies in the
    /// units that record shares, then Σ value over all their
    /// contributions (divided by the bin count).
    pub shares: Vec<f64>,
}

/// The part of a [`Record`] that any unit adds to, in any order.
#[derive(Clone, Debug, Default)]
pub struct Totals {
    /// Per bin: iterations whose total was non-zero.
    pub nonzero: Vec<u64>,
    /// Per bin × [`TOP`]: the largest |iteration totals| in decreasing
    /// order (already divided by the bin count, like the sums).
    pub top: Vec<f64>,
    /// Per bin × strategy ([`strategy_index`]): non-zero contributions.
    pub counts: Vec<u32>,
}

impl Record {
    /// An empty record over `bins` bins.
    pub fn new(bins: usize) -> Self {
        Record {
            totals: Totals {
                nonzero: vec![0; bins],
                top: vec![0.0; bins * TOP],
                counts: vec![0; bins * TRACKED],
            },
            shares: vec![0.0; bins * SHARE_STRIDE],
        }
    }
}

impl Totals {
    /// Add a unit's counts and maxima (any order gives the same result).
    pub fn add(&mut self, u: &UnitRecord) {
        if u.one {
            for &(b, x) in &u.closed {
                let b = b as usize;
                self.nonzero[b] += 1;
                insert_top(&mut self.top[b * TOP..(b + 1) * TOP], x);
            }
            for &i in &u.hits {
                let a = &mut self.counts[i as usize];
                *a = a.saturating_add(1);
            }
            return;
        }
        for (((n, top), counts), r) in self
            .nonzero
            .iter_mut()
            .zip(self.top.chunks_mut(TOP))
            .zip(self.counts.chunks_mut(TRACKED))
            .zip(&u.bins)
        {
            *n += r.nonzero;
            for &x in r.top.iter().take_while(|&&x| x > 0.0) {
                insert_top(top, x);
            }
            for (a, &b) in counts.iter_mut().zip(&r.counts) {
                *a = a.saturating_add(u32::from(b));
            }
        }
    }
}

impl Totals {
    /// Add another record's counts and maxima (a shard's, `run/shard.rs`):
    /// the same result as if this record had seen its units, in any
    /// order (the largest samples of a union are the largest of the
    /// parts' largest; the counts add, saturating).
    pub fn merge(&mut self, o: &Totals) {
        for (a, b) in self.nonzero.iter_mut().zip(&o.nonzero) {
            *a += b;
        }
        for (a, b) in self.top.chunks_mut(TOP).zip(o.top.chunks(TOP)) {
            for &x in b.iter().take_while(|&&x| x > 0.0) {
                insert_top(a, x);
            }
        }
        for (a, &b) in self.counts.iter_mut().zip(&o.counts) {
            *a = a.saturating_add(b);
        }
    }
}

/// Insert `x` into `top`, kept in decreasing order, if it is among the
/// largest (the multiset of the largest values does not depend on the
/// order of insertion).
#[inline]
fn insert_top(top: &mut [f64], x: f64) {
    let last = top.len() - 1;
    if x <= top[last] {
        return;
    }
    let mut i = last;
    while i > 0 && top[i - 1] < x {
        top[i] = top[i - 1];
        i -= 1;
    }
    top[i] = x;
}

/// Add a share unit's shares into a group's (in unit order).
pub fn add_shares(shares: &mut [f64], unit: &[f64]) {
    for (a, b) in shares.iter_mut().zip(unit) {
        *a += b;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strategy_indices_are_dense_and_invertible() {
        let mut seen = [false; TRACKED];
        for n in 2..=WEIGHED_MAX_VERTICES {
            for s in 0..=n {
                let k = strategy_index(s, n - s).expect("tracked");
                assert!(!seen[k]);
                seen[k] = true;
                assert_eq!(strategy_of(k), (s, n - s));
            }
        }
        assert!(seen.iter().all(|&x| x));
        assert_eq!(strategy_index(1, 0), None);
        assert_eq!(strategy_index(3, 2), None);
    }

    /// A one-iteration unit's lists give the group record the per-bin
    /// arrays would have given it: the same contributions, recorded as
    /// one iteration of a unit of one (a camera's) and of a unit of two
    /// (whose second iteration is empty), add the same counts, non-zero
    /// samples and largest samples, bit for bit, with and without shares.
    #[test]
    fn one_iteration_lists_equal_the_per_bin_arrays() {
        let bins = 37;
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let made: Vec<(u32, f64, usize, usize)> = (0..500)
            .map(|_| {
                let r = next();
                let (s, t) =
                    [(0, 2), (1, 1), (1, 2), (2, 1), (0, 3), (2, 3), (1, 4)][(r % 7) as usize];
                let v = ((r >> 8) % 1000) as f64 * 1e-3 - 0.25;
                ((r >> 32) as u32 % bins, v, s, t)
            })
            .collect();
        let weights = [0.25, 0.5, 0.25, 0.0, 0.0, 0.0];
        for with_shares in [false, true] {
            let mut totals = Vec::new();
            for count in [1, 2] {
                // A group's share unit comes later when its units are
                // shorter (`first_share_unit`).
                let index = first_share_unit(count) + u64::from(!with_shares);
                let unit = Unit {
                    group: 0,
                    index,
                    first: 10,
                    count,
                    per_unit: count,
                };
                let mut rec = UnitRecord::default();
                rec.start(bins as usize, &unit);
                let mut sums = vec![0.0; bins as usize];
                for &(bin, value, s, t) in &made {
                    sums[bin as usize] += value;
                    let w = if rec.wants_weights(10) {
                        &weights[..s + t + 1]
                    } else {
                        &[]
                    };
                    rec.record(
                        10,
                        &Contribution {
                            bin,
                            value,
                            s,
                            t,
                            weights: w,
                            bands: &[],
                        },
                    );
                }
                rec.finish(1.0 / f64::from(bins), &sums);
                let mut r = Record::new(bins as usize);
                r.totals.add(&rec);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                let shares = rec.shares().map(bits);
                totals.push((
                    r.totals.nonzero,
                    r.totals.counts,
                    bits(&r.totals.top),
                    shares,
                ));
            }
            assert_eq!(totals[0], totals[1], "shares: {with_shares}");
            assert!(totals[0].0.iter().filter(|&&n| n > 0).count() > 30);
            assert_eq!(totals[0].3.is_some(), with_shares);
        }
    }

    /// The first share unit is the earliest at whose end a bin can hold
    /// MIN_NONZERO samples: before it every bin is flagged for too few
    /// samples, so shares there would be paid for and never read. Later
    /// share units follow every 128 units (every 32 for units of fewer
    /// than 32 iterations), all in one replicate, and a share unit records
    /// at least 32 iterations, evenly spaced.
    #[test]
    fn shares_begin_where_a_bin_can_first_be_trusted() {
        for per_unit in 1..=2048u64 {
            let u0 = first_share_unit(per_unit);
            assert!(u0 * per_unit < MIN_NONZERO, "{per_unit}");
            assert!((u0 + 1) * per_unit >= MIN_NONZERO, "{per_unit}");
            let unit = |index| Unit {
                group: 0,
                index,
                first: index * per_unit,
                count: per_unit,
                per_unit,
            };
            let share: Vec<u64> = (0..600).filter(|&i| records_shares(&unit(i))).collect();
            let k = if per_unit < SHARE_ITERATIONS { 32 } else { 128 };
            let expected: Vec<u64> = (0..).map(|j| u0 + j * k).take_while(|&i| i < 600).collect();
            assert_eq!(share, expected, "{per_unit}");
            assert!(share
                .iter()
                .all(|&i| unit(i).replicate() == share_replicate(per_unit)));
            let mut rec = UnitRecord::default();
            rec.start(1, &unit(u0 + k));
            let its = (0..per_unit)
                .filter(|&i| rec.wants_weights((u0 + k) * per_unit + i))
                .count() as u64;
            assert!(its >= SHARE_ITERATIONS.min(per_unit), "{per_unit}: {its}");
            assert!(its <= 2 * SHARE_ITERATIONS, "{per_unit}: {its}");
            rec.start(1, &unit(u0 + 1));
            assert!(!rec.wants_weights((u0 + 1) * per_unit));
        }
    }

    #[test]
    fn the_largest_samples_are_kept_in_any_order() {
        let xs = [3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0, 5.0, 3.0, 5.0];
        let mut a = [0.0; TOP];
        let mut b = [0.0; TOP];
        xs.iter().for_each(|&x| insert_top(&mut a, x));
        xs.iter().rev().for_each(|&x| insert_top(&mut b, x));
        assert_eq!(a, b);
        assert_eq!(a, [9.0, 6.0, 5.0, 5.0, 5.0, 4.0, 3.0, 3.0]);
    }
}

//! Running the units of a round in parallel, in an order that lets a run
//! stop between any two of them (docs/theory.md §8; docs/physics.md,
//! "Stopping rules").
//!
//! The units of a round are taken in plan order and run piece by piece: a
//! *piece* is either a batch of small units run side by side (one unit per
//! task), or one large unit (a camera's iteration: at least [`BIG_PAIRS`]
//! pairs) whose pairs are cut into fixed tiles traced in parallel. Every
//! piece is finished before the next starts, so the units done when a run
//! stops (a time budget, an interrupt) are always a prefix of each group's
//! units, and their sums reach each replicate's row in unit order: the
//! result is the one a fixed `--spp` equal to the iteration count gives,
//! bit for bit, whatever the thread count.
//!
//! A tile records its contributions in the order they are made, and the
//! tiles are replayed in order into the unit's sums and its diagnostics
//! record (`run/diagnostics.rs`): the same additions in the same order as
//! one thread tracing the unit alone.

use super::components::{spread, Mix};
use super::diagnostics::{add_shares, Totals, UnitRecord};
use super::plan::Unit;
use super::{GroupResult, Settings};
use crate::estimator::{Contribution, Counters, Pair, Scratch, Tracer};
use crate::math::sampler::Sampler;
use crate::scene::Scene;
use rayon::prelude::*;
use std::sync::Mutex;

/// Pairs from which a unit is traced tile by tile: a camera of 256 × 256
/// pixels or more.
pub const BIG_PAIRS: u64 = 1 << 16;

/// Pairs per tile of a large unit.
const TILE_PAIRS: u64 = 4096;

/// Small units per batch, per worker thread.
const UNITS_PER_THREAD: usize = 16;

/// One work piece: a range of the plan.
#[derive(Clone, Copy, Debug)]
pub struct Piece {
    /// Range of plan indices.
    pub start: usize,
    /// End of the range (exclusive).
    pub end: usize,
    /// Whether it is one large unit traced by tiles.
    pub tiled: bool,
    /// Pairs in the piece.
    pub pairs: u64,
    /// Per-bin sums the piece's units hold at once (small units).
    pub values: u64,
}

/// Most per-bin sums a batch of small units holds at once (16 MiB): the
/// units' sums are collected and then merged in order.
pub const COLLECT_LIMIT: u64 = 1 << 21;

/// Cut `plan` into pieces (see the module documentation). Without
/// `stoppable` (no time budget) small units are not batched: one piece
/// runs them all side by side, as parallel as can be.
pub fn pieces(scene: &Scene, plan: &[Unit], stoppable: bool) -> Vec<Piece> {
    let batch = if stoppable {
        UNITS_PER_THREAD * rayon::current_num_threads().max(1)
    } else {
        usize::MAX
    };
    let pairs = |u: &Unit| u.count * u64::from(scene.sensors[u.group as usize].bins());
    let mut out: Vec<Piece> = Vec::new();
    for (i, u) in plan.iter().enumerate() {
        let p = pairs(u);
        if p >= BIG_PAIRS {
            out.push(Piece {
                start: i,
                end: i + 1,
                tiled: true,
                pairs: p,
                values: 0,
            });
            continue;
        }
        let bins = scene.sensors[u.group as usize].tally_bins() as u64;
        match out.last_mut() {
            Some(last)
                if !last.tiled
                    && last.end - last.start < batch
                    && last.values + bins <= COLLECT_LIMIT =>
            {
                last.end = i + 1;
                last.pairs += p;
                last.values += bins;
            }
            _ => out.push(Piece {
                start: i,
                end: i + 1,
                tiled: false,
                pairs: p,
                values: bins,
            }),
        }
    }
    out
}

/// Trace pair (iteration `it`, bin `b`) of `unit`, sending contributions to
/// `sink`.
/// Always inlined: its caller's loop then hoists the per-unit part of the
/// sampler's keying out of the per-pair work (as the loop of one function
/// did before the tiles).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn trace(
    tracer: &Tracer,
    settings: &Settings,
    unit: &Unit,
    it: u64,
    b: u32,
    scratch: &mut Scratch,
    counters: &mut Counters,
    all_weights: bool,
    sink: &mut impl FnMut(&Contribution),
) {
    let k = unit.replicate_offset() + (it - unit.first);
    let mut sampler = Sampler::for_pair(
        settings.sampler,
        settings.seed,
        unit.group,
        it,
        b,
        unit.replicate() as u64,
        k,
        tracer.est.sampler_sets(),
    );
    let pair = Pair {
        group: unit.group,
        bin: b,
        all_weights,
    };
    tracer.trace_pair(pair, &mut sampler, scratch, counters, sink);
}

/// Trace one unit on this thread, leaving the per-bin sums of its
/// iteration totals (divided by the bin count) in `sums`, which it resizes
/// and overwrites, and its diagnostics in `rec`.
pub fn run_unit(
    scene: &Scene,
    settings: &Settings,
    unit: Unit,
    scratch: &mut Scratch,
    (sums, rec): (&mut Vec<f64>, &mut UnitRecord),
    counters: &mut Counters,
) {
    let group = &scene.sensors[unit.group as usize];
    let bins = group.bins();
    sums.clear();
    sums.resize(group.tally_bins(), 0.0);
    rec.start(group.tally_bins(), &unit);
    let tracer = Tracer {
        scene,
        est: &settings.estimator,
    };
    let mix = Mix::of(scene, unit.group);
    for it in unit.first..unit.first + unit.count {
        let all_weights = rec.wants_weights(it);
        for b in 0..bins {
            trace(
                &tracer,
                settings,
                &unit,
                it,
                b,
                scratch,
                counters,
                all_weights,
                &mut |c| {
                    spread(mix.as_ref(), c, &mut |c| {
                        sums[c.bin as usize] += c.value;
                        rec.record(it, c);
                    })
                },
            );
        }
    }
    rec.finish(1.0 / f64::from(bins), sums);
    scale(sums, bins);
}

/// Every contribution is divided by the bin count: the group's densities
/// are mixtures over its bins (docs/theory.md §8).
fn scale(sums: &mut [f64], bins: u32) {
    let inv_bins = 1.0 / f64::from(bins);
    for a in sums.iter_mut() {
        *a *= inv_bins;
    }
}

/// One contribution of a tile, as [`Contribution`] without the borrow:
/// its weights are `weights[w_start..w_end]` of the tile's buffer.
#[derive(Clone, Copy)]
struct Made {
    it: u64,
    bin: u32,
    value: f64,
    s: u32,
    t: u32,
    w_start: u32,
    w_end: u32,
}

/// A tile's contributions in the order they were made, and its counts.
#[derive(Default)]
pub struct TileBuf {
    records: Vec<Made>,
    weights: Vec<f64>,
    counters: Counters,
}

/// [`run_unit`] with the unit's pairs cut into tiles traced in parallel
/// and replayed in order: the same sums and record, bit for bit. `bufs`
/// are reused between calls (the records of one batch of tiles).
pub fn run_unit_tiled(
    scene: &Scene,
    settings: &Settings,
    unit: Unit,
    (sums, rec): (&mut Vec<f64>, &mut UnitRecord),
    bufs: &mut Vec<TileBuf>,
) -> Counters {
    let group = &scene.sensors[unit.group as usize];
    let bins = group.bins();
    sums.clear();
    sums.resize(group.tally_bins(), 0.0);
    rec.start(group.tally_bins(), &unit);
    let share_its = rec.share_iterations();
    let mix = Mix::of(scene, unit.group);
    let tracer = Tracer {
        scene,
        est: &settings.estimator,
    };
    let pairs = unit.count * u64::from(bins);
    let tiles = pairs.div_ceil(TILE_PAIRS);
    let batch = 2 * rayon::current_num_threads().max(1);
    if bufs.len() < batch {
        bufs.resize_with(batch, TileBuf::default);
    }
    let mut counters = Counters::default();
    let mut next = 0u64;
    while next < tiles {
        let n = (tiles - next).min(batch as u64) as usize;
        bufs[..n].par_iter_mut().enumerate().for_each_init(
            Scratch::default,
            |scratch, (k, buf)| {
                buf.records.clear();
                buf.weights.clear();
                buf.counters = Counters::default();
                let first = (next + k as u64) * TILE_PAIRS;
                let last = (first + TILE_PAIRS).min(pairs);
                for pair in first..last {
                    let it = unit.first + pair / u64::from(bins);
                    let b = (pair % u64::from(bins)) as u32;
                    let (records, weights) = (&mut buf.records, &mut buf.weights);
                    let all_weights = share_its.wants(it);
                    trace(
                        &tracer,
                        settings,
                        &unit,
                        it,
                        b,
                        scratch,
                        &mut buf.counters,
                        all_weights,
                        &mut |c| {
                            let w_start = weights.len() as u32;
                            weights.extend_from_slice(c.weights);
                            let w_end = weights.len() as u32;
                            spread(mix.as_ref(), c, &mut |c| {
                                records.push(Made {
                                    it,
                                    bin: c.bin,
                                    value: c.value,
                                    s: c.s as u32,
                                    t: c.t as u32,
                                    w_start,
                                    w_end,
                                })
                            });
                        },
                    );
                }
            },
        );
        for buf in &bufs[..n] {
            for m in &buf.records {
                sums[m.bin as usize] += m.value;
                rec.record(
                    m.it,
                    &Contribution {
                        bin: m.bin,
                        value: m.value,
                        s: m.s as usize,
                        t: m.t as usize,
                        weights: &buf.weights[m.w_start as usize..m.w_end as usize],
                        bands: &[],
                    },
                );
            }
            counters.add(&buf.counters);
        }
        next += n as u64;
    }
    rec.finish(1.0 / f64::from(bins), sums);
    scale(sums, bins);
    counters
}

/// Add a unit's per-bin sums into its replicate's row: the one place the
/// tally's sums grow, so every way of running a unit adds alike.
#[inline]
fn add_unit(row: &mut [f64], sums: &[f64]) {
    for (a, b) in row.iter_mut().zip(sums) {
        *a += *b;
    }
}

/// Reused buffers of the large units.
#[derive(Default)]
pub struct Buffers {
    sums: Vec<f64>,
    rec: UnitRecord,
    tiles: Vec<TileBuf>,
}

/// Add a finished unit into its group: the sums into its replicate's row,
/// its iterations, and its record (the counts and maxima in any order; the
/// MIS shares in unit order, as every piece is added in plan order).
fn add_to_group(g: &mut GroupResult, u: &Unit, sums: &[f64], rec: &UnitRecord) {
    add_unit(g.tally.row_mut(u.replicate()), sums);
    g.tally.count(u.replicate(), u.count);
    g.record.totals.add(rec);
    if let Some(sh) = rec.shares() {
        add_shares(&mut g.record.shares, sh);
    }
}

/// Run one piece of `plan` and add its units into `groups` (indexed by
/// group): sums, iteration counts and diagnostics.
pub fn run_piece(
    scene: &Scene,
    settings: &Settings,
    plan: &[Unit],
    piece: &Piece,
    groups: &mut [GroupResult],
    bufs: &mut Buffers,
) -> Counters {
    let units = &plan[piece.start..piece.end];
    let mut counters = Counters::default();
    if piece.tiled {
        for u in units {
            let c = run_unit_tiled(
                scene,
                settings,
                *u,
                (&mut bufs.sums, &mut bufs.rec),
                &mut bufs.tiles,
            );
            add_to_group(&mut groups[u.group as usize], u, &bufs.sums, &bufs.rec);
            counters.add(&c);
        }
        return counters;
    }
    // The records' counts and maxima do not depend on the order units add
    // to them: one lock per group, taken once per unit. The MIS shares
    // (one unit in 32 or 128 has them) are collected and added in unit order.
    let totals: Vec<Mutex<Totals>> = groups
        .iter_mut()
        .map(|g| Mutex::new(std::mem::take(&mut g.record.totals)))
        .collect();
    type Out = (Vec<f64>, Option<Vec<f64>>, Counters);
    let results: Vec<Out> = units
        .par_iter()
        .map_init(
            || (Scratch::default(), UnitRecord::default()),
            |(scratch, rec), &u| {
                let (mut sums, mut c) = (Vec::new(), Counters::default());
                run_unit(scene, settings, u, scratch, (&mut sums, rec), &mut c);
                totals[u.group as usize]
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .add(rec);
                (sums, rec.take_shares(), c)
            },
        )
        .collect();
    for (g, t) in groups.iter_mut().zip(totals) {
        g.record.totals = t.into_inner().unwrap_or_else(|e| e.into_inner());
    }
    for (u, (sums, shares, c)) in units.iter().zip(results) {
        let g = &mut groups[u.group as usize];
        add_unit(g.tally.row_mut(u.replicate()), &sums);
        g.tally.count(u.replicate(), u.count);
        if let Some(sh) = shares {
            add_shares(&mut g.record.shares, &sh);
        }
        counters.add(&c);
    }
    counters
}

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
//! A tile records its contributions as (bin, value) in the order they are
//! made, and the tiles are replayed in order into the unit's sums: the same
//! additions in the same order as one thread tracing the unit alone.

use super::plan::Unit;
use super::tally::Tally;
use super::Settings;
use crate::estimator::{Counters, Scratch, Tracer};
use crate::math::sampler::Sampler;
use crate::scene::Scene;
use rayon::prelude::*;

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
        let bins = u64::from(scene.sensors[u.group as usize].bins());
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
    sink: &mut impl FnMut(u32, f64),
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
    );
    tracer.trace_pair(unit.group, b, &mut sampler, scratch, counters, sink);
}

/// Trace one unit on this thread, leaving the per-bin sums of its
/// iteration totals (divided by the bin count) in `sums`, which it resizes
/// and overwrites.
pub fn run_unit(
    scene: &Scene,
    settings: &Settings,
    unit: Unit,
    scratch: &mut Scratch,
    sums: &mut Vec<f64>,
    counters: &mut Counters,
) {
    let bins = scene.sensors[unit.group as usize].bins();
    sums.clear();
    sums.resize(bins as usize, 0.0);
    let tracer = Tracer {
        scene,
        est: &settings.estimator,
    };
    for it in unit.first..unit.first + unit.count {
        for b in 0..bins {
            trace(
                &tracer,
                settings,
                &unit,
                it,
                b,
                scratch,
                counters,
                &mut |bin, v| {
                    sums[bin as usize] += v;
                },
            );
        }
    }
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

/// A tile's contributions in the order they were made, and its counts.
#[derive(Default)]
pub struct TileBuf {
    records: Vec<(u32, f64)>,
    counters: Counters,
}

/// [`run_unit`] with the unit's pairs cut into tiles traced in parallel
/// and replayed in order: the same sums, bit for bit. `bufs` are reused
/// between calls (the records of one batch of tiles).
pub fn run_unit_tiled(
    scene: &Scene,
    settings: &Settings,
    unit: Unit,
    sums: &mut Vec<f64>,
    bufs: &mut Vec<TileBuf>,
) -> Counters {
    let bins = scene.sensors[unit.group as usize].bins();
    sums.clear();
    sums.resize(bins as usize, 0.0);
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
                buf.counters = Counters::default();
                let first = (next + k as u64) * TILE_PAIRS;
                let last = (first + TILE_PAIRS).min(pairs);
                for pair in first..last {
                    let it = unit.first + pair / u64::from(bins);
                    let b = (pair % u64::from(bins)) as u32;
                    let records = &mut buf.records;
                    trace(
                        &tracer,
                        settings,
                        &unit,
                        it,
                        b,
                        scratch,
                        &mut buf.counters,
                        &mut |bin, v| records.push((bin, v)),
                    );
                }
            },
        );
        for buf in &bufs[..n] {
            for &(bin, v) in &buf.records {
                sums[bin as usize] += v;
            }
            counters.add(&buf.counters);
        }
        next += n as u64;
    }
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
    tiles: Vec<TileBuf>,
}

/// Run one piece of `plan` and add its units into the tallies of `groups`
/// (indexed by group), counting their iterations.
pub fn run_piece(
    scene: &Scene,
    settings: &Settings,
    plan: &[Unit],
    piece: &Piece,
    tallies: &mut [&mut Tally],
    bufs: &mut Buffers,
) -> Counters {
    let units = &plan[piece.start..piece.end];
    let mut counters = Counters::default();
    if piece.tiled {
        for u in units {
            let c = run_unit_tiled(scene, settings, *u, &mut bufs.sums, &mut bufs.tiles);
            let t = &mut *tallies[u.group as usize];
            add_unit(t.row_mut(u.replicate()), &bufs.sums);
            t.count(u.replicate(), u.count);
            counters.add(&c);
        }
        return counters;
    }
    let results: Vec<(Vec<f64>, Counters)> = units
        .par_iter()
        .map_init(Scratch::default, |scratch, &u| {
            let (mut sums, mut c) = (Vec::new(), Counters::default());
            run_unit(scene, settings, u, scratch, &mut sums, &mut c);
            (sums, c)
        })
        .collect();
    for (u, (sums, c)) in units.iter().zip(results) {
        let t = &mut *tallies[u.group as usize];
        add_unit(t.row_mut(u.replicate()), &sums);
        t.count(u.replicate(), u.count);
        counters.add(&c);
    }
    counters
}

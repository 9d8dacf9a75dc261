//! Memory a run needs, known before it is spent (docs/formats.md, "Limits").
//!
//! The large allocations of a run grow with the bin counts: the tally (32
//! replicate sums per bin), one unit's sums per worker, the output rows,
//! and for cameras the image buffers; the BVH grows with the primitive
//! count and is built with the scene (its estimate, [`BVH_BYTES_PER_PRIM`],
//! is checked there). [`check`] refuses a run whose estimate exceeds the
//! limit (`--max-memory`, else the memory the machine has available),
//! naming the sensor that needs the most.

use super::tally::REPLICATES;
use crate::scene::Scene;
use crate::sensor::SensorKind;

/// Bytes per primitive of the scene's geometry and BVH, with the build's
/// temporaries: the primitive and its per-query tables (about 300 bytes),
/// obvhs's build (boxes, PLOC's clusters and the binary BVH, about 200) and
/// the compressed wide BVH with its decoded nodes (about 100), doubled for
/// safety. Measured: 200 000 triangles peak at about 130 MB resident.
pub const BVH_BYTES_PER_PRIM: u64 = 1024;

/// Bytes per bin of one output row (`output::Row`, 200 bytes; a test
/// checks the size) with its share of the row vector's growth.
pub const ROW_BYTES: u64 = 256;

/// Bytes per bin of a group's diagnostics record (`run/diagnostics.rs`:
/// non-zero count 8, the 8 largest samples 64, 12 strategy counts 48, 13
/// MIS share sums 104).
pub const RECORD_BYTES: u64 = 224;

/// Bytes per bin of one thread's unit record (the same fields as
/// [`RECORD_BYTES`] with 16-bit counts, a tag and a running total).
pub const UNIT_RECORD_BYTES: u64 = 240;

/// Bytes per pixel of a camera's image outputs (values and errors in f64,
/// then f32 channels and the encoder's copy).
pub const IMAGE_BYTES: u64 = 40;

/// The estimate for one sensor group of `bins` bins with `threads` workers.
pub fn group_bytes(bins: u64, threads: u64, camera: bool) -> u64 {
    group_bytes_held(bins, threads, camera, REPLICATES as u64)
}

/// [`group_bytes`] for a tally that holds `rows` replicate rows (a shard
/// keeps only its replicates', docs/scaling.md).
pub fn group_bytes_held(bins: u64, threads: u64, camera: bool, rows: u64) -> u64 {
    let per_bin =
        rows * 8 + 8 * (threads + 2) + ROW_BYTES + RECORD_BYTES + UNIT_RECORD_BYTES * threads;
    let per_bin = per_bin + if camera { IMAGE_BYTES } else { 0 };
    bins.saturating_mul(per_bin)
}

/// The memory the machine has available now [bytes]; `None` where it
/// cannot be read.
pub fn available() -> Option<u64> {
    crate::input::limits::available_memory()
}

/// `bytes` for a message: `1.5 GiB`, `12 MiB`, `900 KiB`.
pub fn human(bytes: u64) -> String {
    let b = bytes as f64;
    let (v, unit) = if b >= (1u64 << 40) as f64 {
        (b / (1u64 << 40) as f64, "TiB")
    } else if b >= (1u64 << 30) as f64 {
        (b / (1u64 << 30) as f64, "GiB")
    } else if b >= (1u64 << 20) as f64 {
        (b / (1u64 << 20) as f64, "MiB")
    } else {
        (b / 1024.0, "KiB")
    };
    format!("{v:.1} {unit}")
}

/// [`check`] for a run that computes the replicates `held[g]` of each
/// group only (a shard: its tally holds those rows; docs/scaling.md).
pub fn check_held(
    scene: &Scene,
    threads: usize,
    held: &[u32],
    limit: Option<u64>,
) -> Result<(), String> {
    check_with(scene, threads, held, limit)
}

/// Refuses a run of `scene` with `threads` workers that would need more
/// than `limit` bytes (`--max-memory`; without it, the machine's available
/// memory). The message names the largest sensor and the bytes needed.
pub fn check(scene: &Scene, threads: usize, limit: Option<u64>) -> Result<(), String> {
    check_with(scene, threads, &vec![u32::MAX; scene.sensors.len()], limit)
}

fn check_with(
    scene: &Scene,
    threads: usize,
    held: &[u32],
    limit: Option<u64>,
) -> Result<(), String> {
    let (limit, whose) = match limit {
        Some(l) => (l, "--max-memory"),
        None => match available() {
            Some(a) => (a, "the memory available on this machine"),
            None => return Ok(()),
        },
    };
    let threads = threads as u64;
    let groups: Vec<(&str, u64)> = scene
        .sensors
        .iter()
        .zip(held)
        .map(|(g, &h)| {
            let camera = matches!(g.kind, SensorKind::Camera(_));
            (
                g.name.as_str(),
                group_bytes_held(
                    g.tally_bins() as u64,
                    threads,
                    camera,
                    h.count_ones() as u64,
                ),
            )
        })
        .collect();
    let bvh = (scene.geometry.prims().len() as u64).saturating_mul(BVH_BYTES_PER_PRIM);
    let total = groups
        .iter()
        .fold(bvh, |acc, (_, b)| acc.saturating_add(*b));
    if total <= limit {
        return Ok(());
    }
    let (name, bytes) = groups
        .iter()
        .max_by_key(|(_, b)| *b)
        .copied()
        .unwrap_or(("", 0));
    Err(format!(
        "the run needs about {} of memory, more than {whose} ({}); sensor {name:?} alone needs {} ({} bytes: {} replicate sums per bin and the outputs)",
        human(total),
        human(limit),
        human(bytes),
        bytes,
        REPLICATES
    ))
}

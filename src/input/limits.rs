//! The magnitudes an input may have (docs/formats.md, "Limits"), derived
//! from the arithmetic they go through.
//!
//! - Coordinates and lengths: the code squares lengths (edge lengths d²,
//!   areas from cross products, the bounding radius R² in the power of the
//!   lights at infinity) and divides by them (area densities 1/A, the
//!   geometry term cos/d²), and MIS multiplies a few such densities. With
//!   every coordinate and length at most [`MAX_LENGTH`] = 1e15 m (about
//!   6700 au) in magnitude and every positive length at least
//!   [`MIN_LENGTH`] = 1e-9 m (a nanometre, below the wavelength of light,
//!   where geometric optics ends), a product of up to eight lengths or
//!   inverse lengths stays within 1e±144, far inside f64's 1e±308, and the
//!   scene diagonal (2√3·1e15 m) squares without overflow. obvhs never sees
//!   world units: the BVH frame rescales the scene to a diagonal of
//!   (512, 1024] by a power of two (`geometry/traversal_frame.rs`), so the
//!   f32 range is never the limit.
//! - Radiometric magnitudes (radiance, intensity, irradiance): at most
//!   [`MAX_RADIOMETRIC`] = 1e30 in their units. A light's power is its
//!   magnitude times at most an area (≤ 1e31 m² · 4π²): below 1e63; a
//!   contribution is the emitted magnitude times path factors bounded by
//!   the geometry above, and the tally sums up to 2⁶⁴ of them. Standard
//!   errors are computed from scaled deviations (`run/tally.rs`), so no
//!   value is ever squared raw.
//! - glTF instancing: at most [`MAX_GLTF_INSTANCES`] mesh instances and
//!   [`MAX_GLTF_TRIANGLES`] triangles per import, counted on the node
//!   graph before anything is read (a graph that doubles at every level
//!   reaches 2²¹ instances in 21 nodes).

/// Largest magnitude of a coordinate or a length [m].
pub const MAX_LENGTH: f64 = 1e15;

/// Smallest positive length: radii, half-edges, triangle edges, camera
/// lengths [m].
pub const MIN_LENGTH: f64 = 1e-9;

/// Largest radiance [W m⁻² sr⁻¹], intensity [W sr⁻¹] or irradiance [W m⁻²].
pub const MAX_RADIOMETRIC: f64 = 1e30;

/// Most mesh instances one glTF import may place.
pub const MAX_GLTF_INSTANCES: u64 = 1 << 20;

/// Most triangles one glTF import may place (instances times the
/// triangles of their meshes).
pub const MAX_GLTF_TRIANGLES: u64 = 1 << 24;

/// The message for a length outside [`MIN_LENGTH`], [`MAX_LENGTH`], or
/// `None` when `x` (> 0) is inside.
pub fn length_problem(x: f64) -> Option<String> {
    if x > MAX_LENGTH {
        Some(format!("too large: {x:e} m exceeds the limit of {MAX_LENGTH:e} m (docs/formats.md, \"Limits\")"))
    } else if x < MIN_LENGTH {
        Some(format!("too small: {x:e} m is below the limit of {MIN_LENGTH:e} m (docs/formats.md, \"Limits\")"))
    } else {
        None
    }
}

/// Bytes every bin of a sensor costs at least: the 32 replicate sums of
/// the tally and one value of the sensor's own tables.
pub const MIN_BYTES_PER_BIN: u64 = 32 * 8 + 8;

/// The memory the machine has available now [bytes] (Linux:
/// `MemAvailable` of /proc/meminfo); `None` where it cannot be read.
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib.saturating_mul(1024))
}

/// The message for a sensor of `bins` bins that cannot fit in the
/// machine's memory even at [`MIN_BYTES_PER_BIN`], or `None`. Checked as
/// the sensor is read, before the scene allocates anything per bin; the
/// run's fuller estimate (`run::memory`) follows.
pub fn bins_problem(bins: u64) -> Option<String> {
    let need = bins.saturating_mul(MIN_BYTES_PER_BIN);
    let have = available_memory()?;
    (need > have).then(|| {
        format!(
            "{bins} bins need at least {} GiB ({MIN_BYTES_PER_BIN} bytes each for the replicate sums), more than the {} GiB of memory available",
            need >> 30,
            have >> 30
        )
    })
}

//! Camera images: a camera group's pixels as an OpenEXR file (the `exr`
//! crate). Channel `Y` holds the pixel values, channel `std_error.Y` (layer
//! `std_error`) their standard errors, both 32-bit float in the camera's
//! unit (W m⁻² sr⁻¹, W m⁻² or W); rows from the top of the image as a viewer
//! sees it, the order of the bins. The measurement vector still carries
//! every pixel: the image is a view of it.

use crate::run::RunResult;
use crate::scene::Scene;
use crate::sensor::SensorKind;
use std::path::{Path, PathBuf};

/// Writes an image of `width` × `height` pixels with values `values` and
/// standard errors `errors` (row-major from the top-left) to `path`.
pub fn write_exr(
    path: &Path,
    width: usize,
    height: usize,
    values: &[f64],
    errors: &[f64],
) -> Result<(), String> {
    use exr::prelude::*;
    let channels = SpecificChannels::build()
        .with_channel("Y")
        .with_channel("std_error.Y")
        .with_pixel_fn(|pos: Vec2<usize>| {
            let i = pos.y() * width + pos.x();
            (values[i] as f32, errors[i] as f32)
        });
    // Encoded in memory, then written through a temporary file and a
    // rename: a failed write never leaves a partial image behind.
    let mut bytes = std::io::Cursor::new(Vec::new());
    Image::from_channels((width, height), channels)
        .write()
        .to_buffered(&mut bytes)
        .map_err(|e| format!("{}: cannot write image: {e}", path.display()))?;
    super::file::write_atomically(path, bytes.get_ref())
        .map_err(|e| format!("{}: cannot write image: {e}", path.display()))
}

/// Writes the image of every camera that asks for one (`image`, a path
/// relative to the directory `base` of its sensor file). Returns the paths
/// written. Cameras the estimator cannot reach are skipped.
pub fn write_camera_images(
    scene: &Scene,
    result: &RunResult,
    base: &Path,
) -> Result<Vec<PathBuf>, String> {
    let mut written = Vec::new();
    for (g, r) in scene.sensors.iter().zip(&result.groups) {
        let SensorKind::Camera(c) = &g.kind else {
            continue;
        };
        let Some(name) = &c.image else { continue };
        if r.unreachable.is_some() {
            continue;
        }
        let n = g.bins() as usize;
        let values: Vec<f64> = (0..n).map(|i| r.tally.mean(i)).collect();
        let errors: Vec<f64> = (0..n).map(|i| r.tally.std_error(i)).collect();
        let path = base.join(name);
        write_exr(&path, c.width as usize, c.height as usize, &values, &errors)?;
        written.push(path);
    }
    Ok(written)
}

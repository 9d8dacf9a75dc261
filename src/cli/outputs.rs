//! The files a run will write, checked before it starts (docs/formats.md,
//! "Output files"): every directory exists and takes new files, no target
//! is read-only or a directory, and no two outputs of the run name the
//! same file. A run that could not write its results is refused (exit 2)
//! before any work is done.

use super::{usage, Failure};
use crate::output::{check_writable, preview, same_file};
use crate::scene::Scene;
use crate::sensor::SensorKind;
use std::path::{Path, PathBuf};

/// One output of a run: what writes it (for messages) and where.
struct Output {
    what: String,
    path: PathBuf,
}

/// The camera images of `scene`, relative to the sensor file's directory
/// `base` (as `output::image::write_camera_images` writes them).
fn images(scene: &Scene, base: &Path) -> Vec<Output> {
    scene
        .sensors
        .iter()
        .filter_map(|g| match &g.kind {
            SensorKind::Camera(c) => c.image.as_ref().map(|name| Output {
                what: format!("the image of camera {:?}", g.name),
                path: base.join(name),
            }),
            _ => None,
        })
        .collect()
}

/// Checks every output of the run: `-o`, the camera images (relative to
/// `base`) and the previews.
pub(super) fn check(
    output: Option<&Path>,
    scene: &Scene,
    base: &Path,
    previews: Option<&[preview::Target]>,
) -> Result<(), Failure> {
    let mut all: Vec<Output> = Vec::new();
    if let Some(p) = output {
        all.push(Output {
            what: "-o".into(),
            path: p.to_path_buf(),
        });
    }
    all.extend(images(scene, base));
    for t in previews.unwrap_or_default() {
        all.push(Output {
            what: format!("the --preview of camera {:?}", scene.sensors[t.group].name),
            path: t.path.clone(),
        });
    }
    for (k, o) in all.iter().enumerate() {
        if let Some(first) = all[..k].iter().find(|f| same_file(&f.path, &o.path)) {
            return Err(usage(format!(
                "{}: {} and {} would both write this file (one would overwrite the other)",
                o.path.display(),
                first.what,
                o.what
            )));
        }
        check_writable(&o.path).map_err(|e| {
            usage(format!(
                "{}: cannot write {} there: {e}",
                o.path.display(),
                o.what
            ))
        })?;
    }
    Ok(())
}

/// Checks the state files of a run before it starts: a shard's `-o` (its
/// partial result) and `--checkpoint`, which must be writable and
/// distinct.
pub(super) fn check_state_files(
    part: Option<&Path>,
    checkpoint: Option<&Path>,
) -> Result<(), Failure> {
    let files: Vec<(&str, &Path)> = [("-o", part), ("--checkpoint", checkpoint)]
        .into_iter()
        .filter_map(|(w, p)| p.map(|p| (w, p)))
        .collect();
    if let [(_, a), (_, b)] = files[..] {
        if same_file(a, b) {
            return Err(usage(format!(
                "{}: -o and --checkpoint would both write this file",
                b.display()
            )));
        }
    }
    for (what, p) in files {
        check_writable(p)
            .map_err(|e| usage(format!("{}: cannot write {what} there: {e}", p.display())))?;
    }
    Ok(())
}

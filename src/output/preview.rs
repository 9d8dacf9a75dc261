//! Camera previews (`radsense run --preview PATH.png`, docs/cameras.md):
//! an 8-bit grey-scale PNG (the `png` crate) of each camera group, a quick
//! look and not a measurement. A pixel is tone-mapped as
//! `srgb(clamp(value / white, 0, 1))`, with `white` the 99.5th percentile
//! (nearest rank) of the image's finite positive values, so that a few
//! bright pixels (an emitter seen directly, a caustic) clip instead of
//! darkening the rest; an image with no positive value is black. The
//! measurement vector and the EXR output ([`super::image`]) keep the
//! values themselves.

use crate::run::RunResult;
use crate::scene::Scene;
use crate::sensor::SensorKind;
use std::path::{Path, PathBuf};

/// Percentile of the positive pixel values mapped to white, in tenths of
/// a percent (99.5 %): an integer, so the rank is exact.
pub const WHITE_PER_MILLE: usize = 995;

/// The white point of `values`: the nearest-rank 99.5th percentile of the
/// finite positive values (the smallest of them that at least 99.5 % are
/// ≤ to); 0 when there are none.
pub fn white_point(values: &[f64]) -> f64 {
    let mut v: Vec<f64> = values
        .iter()
        .copied()
        .filter(|x| x.is_finite() && *x > 0.0)
        .collect();
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    let rank = (WHITE_PER_MILLE * v.len()).div_ceil(1000);
    v[rank.clamp(1, v.len()) - 1]
}

/// The sRGB transfer curve (IEC 61966-2-1) of a linear x in [0, 1].
pub fn srgb_encode(x: f64) -> f64 {
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// The 8-bit grey level of `value` at white point `white`: 0 for values ≤ 0
/// (and anything non-finite, which the run never passes: such
/// contributions are dropped and counted), 255 at and above `white`, the
/// sRGB curve in between; all 0 when `white` ≤ 0 (an all-black image).
pub fn tone(value: f64, white: f64) -> u8 {
    if !(white > 0.0 && value > 0.0) || value.is_nan() {
        return 0;
    }
    let x = (value / white).min(1.0);
    (255.0 * srgb_encode(x)).round().clamp(0.0, 255.0) as u8
}

/// The grey levels of a whole image, with its own white point.
pub fn tone_map(values: &[f64]) -> Vec<u8> {
    let white = white_point(values);
    values.iter().map(|&v| tone(v, white)).collect()
}

/// Encodes `width` × `height` grey levels (row-major from the top-left)
/// as an 8-bit grey-scale PNG in memory.
pub fn encode_png(width: u32, height: u32, grey: &[u8]) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, width, height);
    enc.set_color(png::ColorType::Grayscale);
    enc.set_depth(png::BitDepth::Eight);
    // The levels are sRGB-encoded: say so, so viewers do not guess.
    enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    let mut w = enc
        .write_header()
        .map_err(|e| format!("cannot encode PNG: {e}"))?;
    w.write_image_data(grey)
        .map_err(|e| format!("cannot encode PNG: {e}"))?;
    w.finish().map_err(|e| format!("cannot encode PNG: {e}"))?;
    Ok(out)
}

/// One preview to write: the camera's group index and its file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Target {
    /// Index of the camera group in the scene's sensors.
    pub group: usize,
    /// File to write.
    pub path: PathBuf,
}

/// `path` with `-<name>` inserted before its extension (`out.png`,
/// `cam` → `out-cam.png`; no extension: appended). Characters that cannot
/// stand in a file name on common systems become `_`.
pub fn suffixed(path: &Path, name: &str) -> PathBuf {
    let safe: String = name
        .chars()
        .map(|c| {
            if c.is_control() || matches!(c, '/' | '\\' | ':' | '*' | '?' | '"' | '<' | '>' | '|') {
                '_'
            } else {
                c
            }
        })
        .collect();
    let stem = path.file_stem().unwrap_or_default().to_string_lossy();
    let file = match path.extension() {
        Some(ext) => format!("{stem}-{safe}.{}", ext.to_string_lossy()),
        None => format!("{stem}-{safe}"),
    };
    path.with_file_name(file)
}

/// The files `--preview path` writes for `scene`, checked before the run:
/// one camera → `path` itself, several → [`suffixed`] by sensor name.
/// Errors (for exit code 2): no camera, two cameras whose file names
/// coincide, a directory that does not exist.
pub fn plan(scene: &Scene, path: &Path) -> Result<Vec<Target>, String> {
    let flag = format!("--preview {}", path.display());
    if path.file_name().is_none() {
        return Err(format!("{flag}: expected a file name (PATH.png)"));
    }
    let cameras: Vec<(usize, &str)> = scene
        .sensors
        .iter()
        .enumerate()
        .filter(|(_, g)| matches!(g.kind, SensorKind::Camera(_)))
        .map(|(i, g)| (i, g.name.as_str()))
        .collect();
    let targets: Vec<Target> = match cameras.as_slice() {
        [] => {
            return Err(format!(
                "{flag}: the run has no camera (thin_lens sensor) to preview"
            ))
        }
        [(group, _)] => vec![Target {
            group: *group,
            path: path.to_path_buf(),
        }],
        several => several
            .iter()
            .map(|&(group, name)| Target {
                group,
                path: suffixed(path, name),
            })
            .collect(),
    };
    for (k, t) in targets.iter().enumerate() {
        if let Some(o) = targets[..k].iter().find(|o| o.path == t.path) {
            return Err(format!(
                "{flag}: cameras {:?} and {:?} would both write {}",
                scene.sensors[o.group].name,
                scene.sensors[t.group].name,
                t.path.display()
            ));
        }
    }
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
    if let Some(d) = dir.filter(|d| !d.is_dir()) {
        return Err(format!("{flag}: directory {} does not exist", d.display()));
    }
    Ok(targets)
}

/// What [`write_previews`] did.
#[derive(Clone, Debug, Default)]
pub struct Written {
    /// Files written.
    pub paths: Vec<PathBuf>,
    /// Cameras skipped, with the reason (the estimator cannot reach them).
    pub skipped: Vec<(String, &'static str)>,
}

/// Writes the previews of `targets` (from [`plan`]) after a run. Every
/// image is encoded first and each file goes through a temporary file
/// beside it: on an error no preview file is left half-written, and none
/// of this call's files is left at all.
pub fn write_previews(
    scene: &Scene,
    result: &RunResult,
    targets: &[Target],
) -> Result<Written, String> {
    let mut done = Written::default();
    let mut files = Vec::new();
    for t in targets {
        let (g, r) = (&scene.sensors[t.group], &result.groups[t.group]);
        let SensorKind::Camera(c) = &g.kind else {
            continue;
        };
        if let Some(why) = r.unreachable {
            done.skipped.push((g.name.clone(), why));
            continue;
        }
        let values: Vec<f64> = (0..g.bins() as usize).map(|i| r.tally.mean(i)).collect();
        let png = encode_png(c.width, c.height, &tone_map(&values))
            .map_err(|e| format!("{}: {e}", t.path.display()))?;
        files.push((t.path.clone(), png));
    }
    // All temporaries first, then all renames: every preview or none.
    let tmp = |p: &Path| super::file::partial_path(p);
    let clean = |n: usize| {
        for (p, _) in &files[..n] {
            let _ = std::fs::remove_file(tmp(p));
        }
    };
    for (k, (p, bytes)) in files.iter().enumerate() {
        if let Err(e) = std::fs::write(tmp(p), bytes) {
            clean(k + 1);
            return Err(format!(
                "--preview: {}: cannot write image: {e}",
                p.display()
            ));
        }
    }
    for (k, (p, _)) in files.iter().enumerate() {
        if let Err(e) = std::fs::rename(tmp(p), p) {
            clean(files.len());
            for (q, _) in &files[..k] {
                let _ = std::fs::remove_file(q);
            }
            return Err(format!(
                "--preview: {}: cannot write image: {e}",
                p.display()
            ));
        }
        done.paths.push(p.clone());
    }
    Ok(done)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tone_curve_ends_and_monotone() {
        assert_eq!(tone(0.0, 2.0), 0);
        assert_eq!(tone(2.0, 2.0), 255);
        assert_eq!(tone(7.0, 2.0), 255, "above white clips");
        assert_eq!(tone(1.0, 0.0), 0, "no white point: black");
        assert_eq!(tone(f64::NAN, 1.0), 0);
        // sRGB: linear 0.5 → 0.7354 → 188; 18 % grey → 118.
        assert_eq!(tone(0.5, 1.0), 188);
        assert_eq!(tone(0.18, 1.0), 118);
        let levels: Vec<u8> = (0..=40_000)
            .map(|k| tone(k as f64 / 20_000.0, 1.5))
            .collect();
        assert!(levels.windows(2).all(|w| w[0] <= w[1]), "monotone");
        // Every level is used: the curve is steep near black, not lossy.
        assert!((0..=255u8).all(|l| levels.contains(&l)));
        // The curve is continuous at its break (0.0031308), up to the
        // rounding of the standard's constants (~1e-7, far below a level).
        let b = 0.003_130_8;
        assert!((srgb_encode(b) - srgb_encode(b + 1e-12)).abs() < 1e-6);
    }

    #[test]
    fn white_point_is_the_nearest_rank_percentile() {
        assert_eq!(white_point(&[]), 0.0);
        assert_eq!(white_point(&[0.0, 0.0, f64::NAN]), 0.0);
        // Below 200 values the 99.5th percentile is the maximum.
        assert_eq!(white_point(&[0.0, 3.0, 1.0, 2.0]), 3.0);
        // 1000 values 1..=1000: rank 995; five bright pixels clip.
        let v: Vec<f64> = (1..=1000).map(f64::from).collect();
        assert_eq!(white_point(&v), 995.0);
        let g = tone_map(&v);
        assert!(g[994..].iter().all(|&l| l == 255));
        assert!(g[..994].windows(2).all(|w| w[0] <= w[1]) && g[899] < 255);
    }

    #[test]
    fn suffix_goes_before_the_extension() {
        let p = Path::new("dir/out.png");
        assert_eq!(suffixed(p, "cam"), Path::new("dir/out-cam.png"));
        assert_eq!(suffixed(p, "a/b"), Path::new("dir/out-a_b.png"));
        assert_eq!(suffixed(Path::new("out"), "c"), Path::new("out-c"));
    }
}

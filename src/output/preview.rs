//! Camera previews (`radsense run --preview PATH.png`, docs/cameras.md):
//! an 8-bit PNG (the `png` crate) of each camera group, a quick look and
//! not a measurement. A pixel is tone-mapped as
//! `srgb(clamp(value / white, 0, 1))`. The white point is `--white W`, or
//! the 99.5th percentile (nearest rank) of the finite positive values of
//! the pixels that do not see an emitter directly (one ray per pixel
//! centre, `Scene::pixels_seeing_emitters`), so that a lamp in view, a
//! caustic or a firefly clips instead of darkening the rest; `--exposure
//! EV` divides it by 2^EV. An image with no positive value is black.
//! `--false-color` draws viridis with a legend instead of grey
//! ([`super::false_color`]). The measurement vector and the EXR output
//! ([`super::image`]) keep the values themselves.

use super::Row;
use crate::run::RunResult;
use crate::scene::Scene;
use crate::sensor::thin_lens::ThinLens;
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

/// [`white_point`] of the pixels not flagged in `emitters` (the pixels
/// that see an emitter directly); of all pixels when none of the others
/// has a positive value (an image filled by emitters).
pub fn white_point_without(values: &[f64], emitters: &[bool]) -> f64 {
    let rest: Vec<f64> = values
        .iter()
        .zip(emitters.iter().chain(std::iter::repeat(&false)))
        .filter(|(_, &e)| !e)
        .map(|(&v, _)| v)
        .collect();
    match white_point(&rest) {
        w if w > 0.0 => w,
        _ => white_point(values),
    }
}

/// How a preview turns values into levels (`--white`, `--exposure`,
/// `--false-color`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Look {
    /// The value shown as white, in the camera's unit; `None`: the
    /// percentile of the pixels that see no emitter.
    pub white: Option<f64>,
    /// Exposure in stops: the white point is divided by 2^EV (+1 shows
    /// everything twice as bright).
    pub exposure_ev: f64,
    /// Viridis with a legend of values and the unit instead of grey.
    pub false_color: bool,
}

impl Look {
    /// The white point of an image with pixel `values`, `emitters` flagging
    /// the pixels that see an emitter directly, in the camera's unit.
    pub fn white(&self, values: &[f64], emitters: &[bool]) -> f64 {
        let w = self
            .white
            .unwrap_or_else(|| white_point_without(values, emitters));
        w / self.exposure_ev.exp2()
    }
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
    encode(width, height, grey, png::ColorType::Grayscale)
}

/// Encodes `width` × `height` RGB pixels (3 bytes each, row-major from the
/// top-left) as an 8-bit colour PNG in memory.
pub fn encode_rgb_png(width: u32, height: u32, rgb: &[u8]) -> Result<Vec<u8>, String> {
    encode(width, height, rgb, png::ColorType::Rgb)
}

fn encode(width: u32, height: u32, data: &[u8], color: png::ColorType) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, width, height);
    enc.set_color(color);
    enc.set_depth(png::BitDepth::Eight);
    // The levels are sRGB-encoded: say so, so viewers do not guess.
    enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    let mut w = enc
        .write_header()
        .map_err(|e| format!("cannot encode PNG: {e}"))?;
    w.write_image_data(data)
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
    let safe = safe_name(name);
    let stem = path.file_stem().unwrap_or_default().to_string_lossy();
    let file = match path.extension() {
        Some(ext) => format!("{stem}-{safe}.{}", ext.to_string_lossy()),
        None => format!("{stem}-{safe}"),
    };
    path.with_file_name(file)
}

/// `name` with the characters that cannot stand in a file name on common
/// systems (`/ \ : * ? " < > |`, control characters) replaced by `_`.
pub fn safe_name(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_control() || matches!(c, '/' | '\\' | ':' | '*' | '?' | '"' | '<' | '>' | '|') {
                '_'
            } else {
                c
            }
        })
        .collect()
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

/// Writes the previews of `targets` (from [`plan`]) after a run, as
/// `look` says. Every image is encoded first and each file goes through a
/// temporary file beside it: on an error no preview file is left
/// half-written, and none of this call's files is left at all.
pub fn write_previews(
    scene: &Scene,
    result: &RunResult,
    targets: &[Target],
    look: &Look,
) -> Result<Written, String> {
    write_each(scene, targets, |t, c| {
        let r = &result.groups[t.group];
        if let Some(why) = r.unreachable {
            return Ok(Image::Skip(why));
        }
        let g = &scene.sensors[t.group];
        let values: Vec<f64> = (0..g.bins() as usize).map(|i| r.tally.mean(i)).collect();
        let white = look.white(&values, &scene.pixels_seeing_emitters(c));
        one_value(&values, c, white, g.unit.symbol(), look).map(Image::Png)
    })
}

/// A camera's preview, or why it has none.
enum Image {
    /// The encoded PNG.
    Png(Vec<u8>),
    /// The reason it is skipped.
    Skip(&'static str),
}

/// The loop both writers share: `make` encodes each camera target's image
/// (or says why it is skipped); then every file is written, or none
/// ([`commit`]). An encoding error names the target's file.
fn write_each(
    scene: &Scene,
    targets: &[Target],
    mut make: impl FnMut(&Target, &ThinLens) -> Result<Image, String>,
) -> Result<Written, String> {
    let mut done = Written::default();
    let mut files = Vec::new();
    for t in targets {
        let g = &scene.sensors[t.group];
        let SensorKind::Camera(c) = &g.kind else {
            continue;
        };
        match make(t, c).map_err(|e| format!("{}: {e}", t.path.display()))? {
            Image::Png(png) => files.push((t.path.clone(), png)),
            Image::Skip(why) => done.skipped.push((g.name.clone(), why)),
        }
    }
    commit(files, done)
}

/// The PNG of a camera with one value per pixel: grey, or false colour
/// with a legend in `unit` when `look` asks for it.
fn one_value(
    values: &[f64],
    c: &ThinLens,
    white: f64,
    unit: &str,
    look: &Look,
) -> Result<Vec<u8>, String> {
    if look.false_color {
        let img = super::false_color::render(values, c.width, c.height, white, unit);
        encode_rgb_png(img.width, img.height, &img.rgb)
    } else {
        let grey: Vec<u8> = values.iter().map(|&v| tone(v, white)).collect();
        encode_png(c.width, c.height, &grey)
    }
}

/// Linear sRGB (D65 white) from CIE 1931 XYZ: the matrix of IEC 61966-2-1.
pub fn xyz_to_linear_srgb([x, y, z]: [f64; 3]) -> [f64; 3] {
    [
        3.2406 * x - 1.5372 * y - 0.4986 * z,
        -0.9689 * x + 1.8758 * y + 0.0415 * z,
        0.0557 * x - 0.2040 * y + 1.0570 * z,
    ]
}

/// Why a camera of several channels other than X, Y, Z has no preview.
pub const NO_SINGLE_IMAGE: &str = "its channels are neither one value nor X, Y, Z (give the camera a cie1931_xyz or photopic response for a preview; its EXR has every channel)";

/// Writes the previews of a spectral run's cameras from its rows (the
/// channels): a camera whose channels are X, Y, Z in colour (linear sRGB
/// from XYZ, the white point from Y, then the sRGB curve), one with a
/// single channel as a grey run's camera; any other is skipped, with the
/// reason. Every file or none, as [`write_previews`].
pub fn write_channel_previews(
    scene: &Scene,
    rows: &[Row],
    targets: &[Target],
    look: &Look,
) -> Result<Written, String> {
    write_each(scene, targets, |t, c| {
        let g = &scene.sensors[t.group];
        // Per channel, its values in bin order (rows are bin-major).
        let mut channels: Vec<(Option<&str>, Vec<f64>, &str)> = Vec::new();
        let mut unreachable = None;
        for r in rows.iter().filter(|r| r.sensor == g.name) {
            unreachable = unreachable.or(r.unreachable);
            match channels.iter_mut().find(|(ch, _, _)| *ch == r.channel) {
                Some((_, v, _)) => v.push(r.value.unwrap_or(0.0)),
                None => channels.push((r.channel, vec![r.value.unwrap_or(0.0)], r.unit)),
            }
        }
        if let Some(why) = unreachable {
            return Ok(Image::Skip(why));
        }
        let emitters = scene.pixels_seeing_emitters(c);
        let of = |name: &str| channels.iter().find(|(ch, _, _)| *ch == Some(name));
        match (channels.as_slice(), of("X"), of("Y"), of("Z")) {
            (_, Some(x), Some(y), Some(z)) if channels.len() == 3 => {
                let white = look.white(&y.1, &emitters);
                if look.false_color {
                    one_value(&y.1, c, white, y.2, look)
                } else {
                    let mut rgb = Vec::with_capacity(3 * y.1.len());
                    for k in 0..y.1.len() {
                        for v in xyz_to_linear_srgb([x.1[k], y.1[k], z.1[k]]) {
                            rgb.push(tone(v, white));
                        }
                    }
                    encode_rgb_png(c.width, c.height, &rgb)
                }
                .map(Image::Png)
            }
            ([(_, values, unit)], ..) => {
                one_value(values, c, look.white(values, &emitters), unit, look).map(Image::Png)
            }
            _ => Ok(Image::Skip(NO_SINGLE_IMAGE)),
        }
    })
}

/// Stage every file, then rename them all: every preview or none (a
/// failed temporary removes the ones before it when they drop).
fn commit(files: Vec<(PathBuf, Vec<u8>)>, mut done: Written) -> Result<Written, String> {
    let mut staged = Vec::new();
    for (p, bytes) in &files {
        let s = super::file::stage(p, bytes)
            .map_err(|e| format!("--preview: {}: cannot write image: {e}", p.display()))?;
        staged.push(s);
    }
    for (k, s) in staged.into_iter().enumerate() {
        let p = &files[k].0;
        if let Err(e) = s.commit() {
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
    fn emitters_are_left_out_of_the_white_point() {
        // 300 wall pixels at 1..=300 and 10 lamp pixels at 1000.
        let mut v: Vec<f64> = (1..=300).map(f64::from).collect();
        v.extend([1000.0; 10]);
        let mut lamp = vec![false; 300];
        lamp.extend([true; 10]);
        // With the lamp: rank ⌈0.995 · 310⌉ = 309, a lamp pixel.
        assert_eq!(white_point(&v), 1000.0);
        // Without: rank ⌈0.995 · 300⌉ = 299 of the walls.
        assert_eq!(white_point_without(&v, &lamp), 299.0);
        // All emitters: the whole image.
        assert_eq!(white_point_without(&v, &vec![true; 310]), 1000.0);
        let look = Look {
            exposure_ev: 1.0,
            ..Look::default()
        };
        assert_eq!(look.white(&v, &lamp), 149.5);
        let fixed = Look {
            white: Some(8.0),
            exposure_ev: -2.0,
            false_color: false,
        };
        assert_eq!(fixed.white(&v, &lamp), 32.0);
    }

    /// The D65 white (X, Y, Z) = (0.95047, 1, 1.08883) is sRGB white,
    /// and the sRGB primaries' XYZ columns come back as the primaries.
    #[test]
    fn xyz_of_d65_white_and_primaries_are_srgb() {
        let w = xyz_to_linear_srgb([0.95047, 1.0, 1.08883]);
        assert!(w.iter().all(|c| (c - 1.0).abs() < 1e-3), "{w:?}");
        let red = xyz_to_linear_srgb([0.4124, 0.2126, 0.0193]);
        assert!((red[0] - 1.0).abs() < 1e-3 && red[1].abs() < 1e-3 && red[2].abs() < 1e-3);
    }

    #[test]
    fn suffix_goes_before_the_extension() {
        let p = Path::new("dir/out.png");
        assert_eq!(suffixed(p, "cam"), Path::new("dir/out-cam.png"));
        assert_eq!(suffixed(p, "a/b"), Path::new("dir/out-a_b.png"));
        assert_eq!(suffixed(Path::new("out"), "c"), Path::new("out-c"));
    }
}

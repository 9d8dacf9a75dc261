//! The camera benchmark (`radsense bench --camera`): throughput and
//! equal-time error of BDPT against its path-tracing subset on the shipped
//! Cornell-box-like room (scenes/cornell_box.json: diffuse walls, two
//! diffuse spheres, one area light), seen by a radiance camera.
//!
//! Error is the RMSE over the pixels against a long BDPT reference run,
//! with the reference's own variance taken out: for independent runs
//! E[(x − r)²] = MSE(x) + σ_r², so MSE(x) ≈ mean((x − r)²) − mean(σ_r²).
//! Each run also reports the mean of its own σ², which should match its
//! MSE if the error bars are honest and the estimator unbiased.

use super::settings;
use crate::estimator::Strategies;
use crate::run::{self, RunResult, Stop};
use crate::scene::load::{load_texts, CORNELL_SCENE};
use crate::scene::{InputError, Scene};

/// A radiance camera of `width` × `height` pixels in the room, placed as in
/// sensors/cornell_box.json.
pub fn cornell_camera(width: u32, height: u32) -> Result<Scene, InputError> {
    let sensors = format!(
        r#"{{ "sensors": [ {{ "name": "cam", "type": "thin_lens", "position": [0.5, 0.5, 2.4],
        "look_at": [0.5, 0.5, 0.5], "up": [0, 1, 0], "fov_deg": 35,
        "resolution": [{width}, {height}], "quantity": "radiance" }} ] }}"#
    );
    load_texts(CORNELL_SCENE, "cornell_box", &sensors, "camera")
}

/// Identical throughput runs per estimator (odd, for a median).
const THROUGHPUT_REPEATS: usize = 5;

/// Pixel values and standard errors of group 0 of a run, and the standard
/// error of their sum.
fn pixels(r: &RunResult) -> (Vec<f64>, Vec<f64>, f64) {
    let t = &r.groups[0].tally;
    let (v, e) = (0..t.bins()).map(|i| (t.mean(i), t.std_error(i))).unzip();
    (v, e, t.std_error_of_sum())
}

/// Error of an image against a reference image.
#[derive(Clone, Copy, Debug)]
pub struct ImageError {
    /// RMSE over the pixels with the reference's variance removed, relative
    /// to the mean pixel value of the reference.
    pub rel_rmse: f64,
    /// sqrt(mean σ²) of the image's own error bars, relative likewise.
    pub rel_sigma: f64,
    /// The per-pixel relative error, sqrt(mean(((x − r)² − σ_r²)/r²)) over
    /// the pixels with r > 0 (the square root of the "relMSE" of rendering
    /// papers): unlike `rel_rmse` not dominated by the brightest pixels.
    pub pixel_rel_error: f64,
    /// The difference of the image sums in standard errors,
    /// (Σx − Σr)/sqrt(σ²(Σx) + σ²(Σr)), with the σ of each sum from its
    /// run's replicate totals (`Tally::std_error_of_sum`: pixels are not
    /// independent, light-tracing splats and the Sobol' points tie them):
    /// |z| of a few at most for an unbiased image. (The mean of the per-pixel z
    /// is no test of bias at low sample counts: a pixel's error and its
    /// estimated σ are correlated when its samples are skewed.)
    pub bias_z: f64,
    /// (mean pixel of the image) / (mean pixel of the reference) − 1.
    pub rel_bias: f64,
}

/// Compare image (`x`, `sx`) with reference (`r`, `sr`); `sum_sigma` are
/// the standard errors of the two images' pixel sums (of x, of r).
pub fn image_error(
    x: &[f64],
    sx: &[f64],
    r: &[f64],
    sr: &[f64],
    sum_sigma: (f64, f64),
) -> ImageError {
    let n = x.len() as f64;
    let mean_r = r.iter().sum::<f64>() / n;
    let mean_x = x.iter().sum::<f64>() / n;
    let mse_raw = x.iter().zip(r).map(|(a, b)| (a - b) * (a - b)).sum::<f64>() / n;
    let var_r = sr.iter().map(|s| s * s).sum::<f64>() / n;
    let var_x = sx.iter().map(|s| s * s).sum::<f64>() / n;
    let bias_z =
        (mean_x - mean_r) * n / (sum_sigma.0 * sum_sigma.0 + sum_sigma.1 * sum_sigma.1).sqrt();
    let (mut rel, mut lit) = (0.0, 0usize);
    for ((a, b), eb) in x.iter().zip(r).zip(sr) {
        if *b > 0.0 {
            rel += ((a - b) * (a - b) - eb * eb) / (b * b);
            lit += 1;
        }
    }
    ImageError {
        pixel_rel_error: (rel / lit.max(1) as f64).max(0.0).sqrt(),
        rel_rmse: (mse_raw - var_r).max(0.0).sqrt() / mean_r,
        rel_sigma: var_x.sqrt() / mean_r,
        bias_z,
        rel_bias: mean_x / mean_r - 1.0,
    }
}

/// Run the camera benchmark, handing each line to `out` as it goes
/// (which returns false to stop early, a closed pipe): throughput at
/// `throughput_res`² with max depth 5 (the rs_pbrt comparison of issue 3),
/// then at `res`² unbounded depth a reference of `reference_spp` iterations
/// and, for bdpt and path, a run of `seconds` each and its error.
pub fn camera(
    res: u32,
    throughput_res: u32,
    reference_spp: u64,
    seconds: f64,
    out: &mut dyn FnMut(String) -> bool,
) -> Result<(), InputError> {
    let small = cornell_camera(throughput_res, throughput_res)?;
    for s in [Strategies::Bdpt, Strategies::Path] {
        let stop = Stop {
            spp: Some(64),
            ..Stop::default()
        };
        // Identical runs differ by up to ±20 % on a shared virtual machine
        // (docs/performance.md): report the median and the range of a few.
        let mut runs: Vec<RunResult> = (0..THROUGHPUT_REPEATS)
            .map(|_| run::run(&small, &settings(s, 1, stop, Some(5)), &mut |_, _| {}))
            .collect();
        runs.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
        let rate = |r: &RunResult| r.paths as f64 / r.time_s;
        let (fast, median, slow) = (&runs[0], &runs[runs.len() / 2], &runs[runs.len() - 1]);
        if !out(format!(
            "{0}x{0} max depth 5  {1:<5} {2:>9} samples in {3:6.2} s (median of {4}): {5:.3e} samples/s (range {6:.3e}–{7:.3e}), {8:.3e} rays/s",
            throughput_res,
            s.name(),
            median.paths,
            median.time_s,
            THROUGHPUT_REPEATS,
            rate(median),
            rate(slow),
            rate(fast),
            median.counters.rays as f64 / median.time_s
        )) {
            return Ok(());
        }
    }
    let scene = cornell_camera(res, res)?;
    let stop = Stop {
        spp: Some(reference_spp),
        ..Stop::default()
    };
    let reference = run::run(
        &scene,
        &settings(Strategies::Bdpt, 99, stop, None),
        &mut |_, _| {},
    );
    let (r, sr, sum_r) = pixels(&reference);
    let e = image_error(&r, &sr, &r, &vec![0.0; sr.len()], (sum_r, 0.0));
    if !out(format!(
        "{res}x{res} reference: bdpt, {reference_spp} spp, {:.1} s, {:.3e} samples/s, own relative σ {:.2e}",
        reference.time_s,
        reference.paths as f64 / reference.time_s,
        e.rel_sigma
    )) {
        return Ok(());
    }
    for s in [Strategies::Bdpt, Strategies::Path] {
        let stop = Stop {
            time: Some(seconds),
            ..Stop::default()
        };
        let run = run::run(&scene, &settings(s, 7, stop, None), &mut |_, _| {});
        let (x, sx, sum_x) = pixels(&run);
        let e = image_error(&x, &sx, &r, &sr, (sum_x, sum_r));
        let spp = run.groups[0].tally.n;
        if !out(format!(
            "{res}x{res} {:<5} {spp:>5} spp in {:6.2} s ({:.3e} samples/s): RMSE/mean {:.3e} (own σ {:.3e}), efficiency {:.3e} /s; per-pixel relative error {:.3e}, efficiency {:.3e} /s; mean-pixel bias {:+.2e} ({:+.2}σ)",
            s.name(),
            run.time_s,
            run.paths as f64 / run.time_s,
            e.rel_rmse,
            e.rel_sigma,
            1.0 / (e.rel_rmse * e.rel_rmse * run.time_s),
            e.pixel_rel_error,
            1.0 / (e.pixel_rel_error * e.pixel_rel_error * run.time_s),
            e.rel_bias,
            e.bias_z
        )) {
            return Ok(());
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn image_error_removes_the_reference_variance() {
        // x = r + 0.1 exactly: RMSE 0.1 (relative 0.1 for a mean of 1)
        // whatever σ_x; σ_r² = 0.0009 inflates the raw MSE and is removed.
        let r = vec![1.0; 100];
        let x: Vec<f64> = (0..100)
            .map(|i| 1.0 + if i % 2 == 0 { 0.1 } else { -0.1 })
            .collect();
        let e = image_error(&x, &[0.1; 100], &r, &[0.0; 100], (1.0, 0.0));
        assert!((e.rel_rmse - 0.1).abs() < 1e-12 && (e.rel_sigma - 0.1).abs() < 1e-12);
        assert!(e.bias_z.abs() < 1e-12 && e.rel_bias.abs() < 1e-12);
        assert!((e.pixel_rel_error - 0.1).abs() < 1e-12);
        let e2 = image_error(&x, &[0.1; 100], &r, &[0.03; 100], (1.0, 0.3));
        let expect = (0.01f64 - 0.0009).sqrt();
        assert!((e2.rel_rmse - expect).abs() < 1e-12, "{}", e2.rel_rmse);
    }

    #[test]
    fn the_benchmark_camera_loads() {
        let s = cornell_camera(16, 8).expect("loads");
        assert_eq!(s.sensors[0].bins(), 128);
    }
}

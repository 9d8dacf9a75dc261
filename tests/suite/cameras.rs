//! Thin-lens and pinhole cameras (issue 3, docs/cameras.md) against exact
//! answers and against each other, pixel by pixel, at fixed seeds:
//! |estimate − exact| ≤ 4σ and a relative bound, plus the spread of the
//! z-scores over the image (mean z² near 1).

use crate::support::aperture;
use crate::support::run::measure;

use radsense::estimator::Strategies;
use radsense::output::image;
use radsense::run::{run, Settings};
use radsense::scene::load_texts;
use radsense::scene::Scene;
use std::f64::consts::PI;

fn file(rel: &str) -> String {
    std::fs::read_to_string(format!("{}/{rel}", env!("CARGO_MANIFEST_DIR"))).expect("file")
}

/// Every pixel within 4σ and `rel` of `exact(bin)`; mean z² below 2.
fn check_exact(what: &str, px: &[(f64, f64)], exact: impl Fn(usize) -> f64, rel: f64) {
    let mut z2 = 0.0;
    for (i, &(v, e)) in px.iter().enumerate() {
        let x = exact(i);
        let z = (v - x) / e;
        assert!(
            e > 0.0 && z.abs() <= 4.0 && (v - x).abs() <= rel * x.abs(),
            "{what}[{i}] = {v} ± {e}, exact {x} (z = {z:.2})"
        );
        z2 += z * z;
    }
    let z2 = z2 / px.len() as f64;
    println!("{what}: mean z² = {z2:.2} over {} pixels", px.len());
    assert!(px.len() < 8 || z2 < 2.0, "{what}: mean z² = {z2}");
}

/// Two estimates of the same image agree: max |z| ≤ 4.5, mean z² in
/// [0.4, 2].
fn check_agree(what: &str, a: &[(f64, f64)], b: &[(f64, f64)]) {
    let z: Vec<f64> = a
        .iter()
        .zip(b)
        .map(|(&(x, ex), &(y, ey))| (x - y) / (ex * ex + ey * ey).sqrt())
        .collect();
    let z2 = z.iter().map(|z| z * z).sum::<f64>() / z.len() as f64;
    let zmax = z.iter().fold(0.0f64, |m, z| m.max(z.abs()));
    println!("{what}: mean z² = {z2:.2}, max |z| = {zmax:.2}");
    assert!(zmax <= 4.5 && (0.4..2.0).contains(&z2), "{what}: {z:?}");
}

fn furnace_cameras() -> Scene {
    let sensors = r#"{ "sensors": [
      { "name": "pinhole", "type": "thin_lens", "position": [0.1, -0.2, 0.3], "look_at": [0.5, 0.4, 0.1],
        "up": [0, 0, 1], "fov_deg": 70, "resolution": [8, 6] },
      { "name": "lens", "type": "thin_lens", "position": [-0.2, 0.1, -0.3], "look_at": [0.3, 0.2, 0.4],
        "up": [0, 1, 0], "fov_deg": 100, "resolution": [8, 6], "aperture_radius": 0.2, "focus_distance": 0.7 } ] }"#;
    load_texts(
        &file("scenes/analytic/furnace_05.json"),
        "furnace",
        sensors,
        "s",
    )
    .expect("loads")
}

/// Walls L_e = 1, ρ = 0.5: every pixel reads L_e/(1 − ρ) = 2 in radiance
/// mode, pinhole and thin lens, for every estimator.
#[test]
fn furnace_pixels_read_the_enclosure_radiance() {
    let scene = furnace_cameras();
    for (s, spp, rel) in [
        (Strategies::Bdpt, 1024, 0.05),
        (Strategies::Path, 1024, 0.08),
        (Strategies::Light, 2048, 0.25),
    ] {
        let px = measure(&scene, s, 3, spp);
        for (g, name) in px.iter().zip(["pinhole", "lens"]) {
            check_exact(&format!("{} {name}", s.name()), g, |_| 2.0, rel);
        }
    }
}

/// A uniform Lambertian emitter plane (L = 1) filling the view of a camera
/// at the origin looking along +z: f = 5 cm, z_f = 2 m, a = 2 cm.
fn emitter_plane(lens_in_scene: bool) -> Scene {
    let scene = r#"{ "materials": { "black": { "type": "diffuse", "reflectance": 0 } },
      "shapes": [ { "name": "wall", "type": "rectangle", "center": [0, 0, 5], "u": [3.5, 0, 0], "v": [0, -2.5, 0],
        "material": "black", "emission": { "radiance": 1.0 } } ] }"#;
    let cam = |name: &str, q: &str| {
        format!(
            r#"{{ "name": "{name}", "type": "thin_lens", "position": [0, 0, 0], "look_at": [0, 0, 1], "up": [0, 1, 0],
            "resolution": [9, 7], "aperture_radius": 0.02, "focus_distance": 2.0, "quantity": "{q}",
            "focal_length": 0.05, "film_size": [0.06, 0.04], "lens_in_scene": {lens_in_scene} }}"#
        )
    };
    let sensors = format!(
        r#"{{ "sensors": [ {}, {} ] }}"#,
        cam("e", "irradiance"),
        cam("phi", "flux")
    );
    load_texts(scene, "plane", &sensors, "s").expect("loads")
}

const A: f64 = 0.02;
const D: f64 = 0.05 * 2.0 / (2.0 - 0.05);
const FILM: [f64; 2] = [0.06, 0.04];
const RES: [usize; 2] = [9, 7];

/// Irradiance at film point (px, py) [m] behind the aperture (radius A at
/// distance D) under uniform L = 1.
fn film_irradiance(px: f64, py: f64) -> f64 {
    aperture::film_irradiance(A, D, px, py)
}

/// Mean irradiance over pixel `bin`'s film area (6 × 6 midpoint rule).
fn pixel_irradiance(bin: usize) -> f64 {
    let (i, j) = (bin % RES[0], bin / RES[0]);
    let (w, h) = (FILM[0] / RES[0] as f64, FILM[1] / RES[1] as f64);
    let n = 6;
    let mut sum = 0.0;
    for a in 0..n {
        for b in 0..n {
            let x = -0.5 * FILM[0] + (i as f64 + (a as f64 + 0.5) / n as f64) * w;
            let y = 0.5 * FILM[1] - (j as f64 + (b as f64 + 0.5) / n as f64) * h;
            sum += film_irradiance(x, y);
        }
    }
    sum / (n * n) as f64
}

/// On-axis pixel: E = πL a²/(a² + d²); the corner pixel against the
/// numerical integral over the aperture; flux = E × pixel area.
#[test]
fn film_irradiance_matches_the_thin_lens() {
    let center = RES[0] * (RES[1] / 2) + RES[0] / 2;
    let closed = PI * A * A / (A * A + D * D);
    // The integrator itself: the on-axis point value, and the small
    // variation of E over the central pixel.
    assert!((film_irradiance(0.0, 0.0) / closed - 1.0).abs() < 1e-4);
    let e_center = pixel_irradiance(center);
    assert!(
        (e_center / closed - 1.0).abs() < 0.01,
        "{e_center} vs {closed}"
    );
    let e_corner = pixel_irradiance(0);
    assert!(e_corner < 0.6 * e_center, "the corner shows the fall-off");
    let exact: Vec<f64> = (0..RES[0] * RES[1]).map(pixel_irradiance).collect();
    let pixel_area = FILM[0] * FILM[1] / (RES[0] * RES[1]) as f64;
    for lens_in_scene in [false, true] {
        let scene = emitter_plane(lens_in_scene);
        for (s, spp) in [
            (Strategies::Bdpt, 4096),
            (Strategies::Path, 4096),
            (Strategies::Light, 8192),
        ] {
            let px = measure(&scene, s, 5, spp);
            let what = format!("{} lens_in_scene={lens_in_scene}", s.name());
            check_exact(&format!("{what} E"), &px[0], |k| exact[k], 0.06);
            check_exact(
                &format!("{what} flux"),
                &px[1],
                |k| exact[k] * pixel_area,
                0.06,
            );
        }
    }
}

/// Strategy (1, 1) alone (a light point joined to a lens point, weight 1)
/// on the emitter plane, 12 seeds × 1024 iterations, both cameras: its
/// contributions are bounded (docs/cameras.md, "Variance of light tracing
/// into a camera"), so its replicate error bars must be honest.
///
/// - Against the exact image: with R = 32 replicates each z is close to
///   Student-t with ν = 31, E[z²] = ν/(ν−2), Var[z²] =
///   3ν²/((ν−2)(ν−4)) − E[z²]²; the mean over the n = 12·63·2 values must
///   lie within 4 of its standard deviations, widened by 1.25 for the
///   (measured, small at this count) correlation of neighbouring pixels.
/// - Without the exact image: the spread of each pixel's estimate across
///   the seeds (11 dof) against its mean reported σ², summed over the
///   pixels, ratio 1 within 4 × 1.25 × √(2/11/126).
/// - The pooled estimate of every pixel within 4.5 σ of the exact one.
#[test]
fn light_to_lens_error_bars_are_honest() {
    let scene = emitter_plane(false);
    let npix = RES[0] * RES[1];
    let exact: Vec<f64> = (0..npix).map(pixel_irradiance).collect();
    let pixel_area = FILM[0] * FILM[1] / npix as f64;
    let seeds = 12u64;
    // Per group and pixel, per seed: (value, σ) in irradiance units.
    let mut est = vec![vec![Vec::new(); npix]; 2];
    let mut z2 = 0.0;
    for seed in 1..=seeds {
        let mut settings = Settings::fixed(Strategies::Light, seed, 1024);
        settings.estimator.only = Some((1, 1));
        let r = run(&scene, &settings, &mut |_, _| {});
        for (g, scale) in [(0, 1.0), (1, pixel_area)] {
            let t = &r.groups[g].tally;
            for (i, x) in exact.iter().enumerate() {
                let (v, e) = (t.mean(i) / scale, t.std_error(i) / scale);
                assert!(e > 0.0, "group {g} pixel {i} at seed {seed}: σ = 0");
                z2 += ((v - x) / e).powi(2);
                est[g][i].push((v, e));
            }
        }
    }
    let n = (seeds as usize * npix * 2) as f64;
    let z2 = z2 / n;
    let nu = 31.0;
    let mean = nu / (nu - 2.0);
    let var = 3.0 * nu * nu / ((nu - 2.0) * (nu - 4.0)) - mean * mean;
    let tol = 4.0 * 1.25 * (var / n).sqrt();
    // The seed spread against the reported errors, and the pooled bias.
    let (mut spread, mut reported, mut zmax) = (0.0, 0.0, 0.0f64);
    for g in &est {
        for (px, x) in g.iter().zip(&exact) {
            let k = px.len() as f64;
            let m = px.iter().map(|p| p.0).sum::<f64>() / k;
            spread += px.iter().map(|p| (p.0 - m).powi(2)).sum::<f64>() / (k - 1.0);
            let s2 = px.iter().map(|p| p.1 * p.1).sum::<f64>() / k;
            reported += s2;
            zmax = zmax.max((m - x).abs() / (s2 / k).sqrt());
        }
    }
    let ratio = spread / reported;
    let ratio_tol = 4.0 * 1.25 * (2.0 / (seeds as f64 - 1.0) / (2 * npix) as f64).sqrt();
    println!(
        "(1,1): mean z² = {z2:.3} (expected {mean:.3} ± {tol:.3}), seed spread / reported σ² = \
         {ratio:.3} (1 ± {ratio_tol:.3}), pooled max |z| = {zmax:.2}"
    );
    assert!((z2 - mean).abs() <= tol, "mean z² = {z2}");
    assert!((ratio - 1.0).abs() <= ratio_tol, "spread / σ² = {ratio}");
    assert!(zmax <= 4.5, "pooled max |z| = {zmax}");
}

/// A camera in the default room (radiance mode), 8 × 6 pixels.
fn room_camera(extra: &str) -> Scene {
    let sensors = format!(
        r#"{{ "sensors": [ {{ "name": "cam", "type": "thin_lens", "position": [0, -0.9, 1.0],
        "look_at": [0, 0.5, 0.8], "up": [0, 0, 1], "fov_deg": 80, "resolution": [8, 6] {extra} }} ] }}"#
    );
    load_texts(&file("scenes/default.json"), "default", &sensors, "s").expect("loads")
}

/// BDPT, path tracing and light tracing agree pixel by pixel.
#[test]
fn estimators_agree_on_the_room_image() {
    let scene = room_camera(r#", "aperture_radius": 0.05, "focus_distance": 1.5"#);
    let bdpt = measure(&scene, Strategies::Bdpt, 11, 512);
    let path = measure(&scene, Strategies::Path, 12, 512);
    let light = measure(&scene, Strategies::Light, 13, 2048);
    check_agree("bdpt vs path", &bdpt[0], &path[0]);
    check_agree("bdpt vs light", &bdpt[0], &light[0]);
    check_agree("path vs light", &path[0], &light[0]);
}

/// A thin lens with a tiny aperture reads what the pinhole reads.
#[test]
fn small_aperture_tends_to_the_pinhole() {
    let pin = measure(&room_camera(""), Strategies::Bdpt, 21, 512);
    let lens = room_camera(r#", "aperture_radius": 0.0005, "focus_distance": 1.0"#);
    let lens = measure(&lens, Strategies::Bdpt, 22, 512);
    check_agree("pinhole vs a = 0.5 mm", &pin[0], &lens[0]);
    let wide = room_camera(r#", "aperture_radius": 0.3, "focus_distance": 0.3"#);
    let wide = measure(&wide, Strategies::Bdpt, 22, 512);
    let z2 = pin[0]
        .iter()
        .zip(&wide[0])
        .map(|(a, b)| (a.0 - b.0).powi(2) / (a.1 * a.1 + b.1 * b.1))
        .sum::<f64>()
        / pin[0].len() as f64;
    assert!(
        z2 > 4.0,
        "a wide, defocused aperture must differ (mean z² {z2})"
    );
}

/// Write the sensor file `sensors` (JSON text) at `path` and run the CLI on
/// the default room with it and `args`.
fn run_default_room(path: &std::path::Path, sensors: &str, args: &[&str]) -> std::process::Output {
    std::fs::write(path, sensors).expect("write");
    std::process::Command::new(env!("CARGO_BIN_EXE_radsense"))
        .args([
            "run",
            concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/default.json"),
        ])
        .arg("--sensors")
        .arg(path)
        .args(args)
        .output()
        .expect("runs")
}

/// A camera whose `image` goes to a directory that does not exist: found
/// before the run (exit code 2) naming the file, and nothing left.
#[test]
fn a_failed_exr_write_names_the_file_and_leaves_nothing() {
    let dir = std::env::temp_dir().join(format!("radsense-exr-fail-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let o = run_default_room(
        &dir.join("cams.json"),
        r#"{ "sensors": [ { "name": "cam", "type": "thin_lens", "position": [0, -0.9, 1.0],
        "look_at": [0, 0.5, 0.8], "up": [0, 0, 1], "fov_deg": 80, "resolution": [8, 6],
        "image": "missing/cam.exr" } ] }"#,
        &["--spp", "2", "--quiet"],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("missing/cam.exr") && err.contains("cannot write the image of camera"),
        "{err}"
    );
    let img = dir.join("missing/cam.exr");
    assert!(!img.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// `image` writes value and σ channels that match the measurement vector,
/// relative to the sensor file; a 256 × 256 camera runs.
#[test]
fn cli_writes_the_exr_image() {
    let dir = std::env::temp_dir().join(format!("radsense-cam-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("sub/img")).expect("dir");
    let out = dir.join("out.json");
    let o = run_default_room(
        &dir.join("sub/cams.json"),
        r#"{ "sensors": [ { "name": "cam", "type": "thin_lens", "position": [0, -0.9, 1.0],
        "look_at": [0, 0.5, 0.8], "up": [0, 0, 1], "fov_deg": 80, "resolution": [240, 160],
        "image": "img/cam.exr" } ] }"#,
        &[
            "--spp",
            "2",
            "--estimator",
            "path",
            "--quiet",
            "-o",
            out.to_str().expect("utf-8"),
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).expect("out")).expect("json");
    let rows = v["measurements"].as_array().expect("rows");
    // A non-square image: rows and columns cannot be swapped unnoticed.
    let (w, h) = (240usize, 160usize);
    assert_eq!(rows.len(), w * h);
    use exr::prelude::*;
    let img = read()
        .no_deep_data()
        .largest_resolution_level()
        .specific_channels()
        .required("Y")
        .required("std_error.Y")
        .collect_pixels(
            |res, _| vec![(0.0f32, 0.0f32); res.width() * res.height()],
            |px: &mut Vec<(f32, f32)>, pos, (y, e): (f32, f32)| {
                px[pos.y() * 240 + pos.x()] = (y, e)
            },
        )
        .first_valid_layer()
        .all_attributes()
        .from_file(dir.join("sub/img/cam.exr"))
        .expect("reads the image");
    // Written through a temporary file that is gone once it is in place.
    assert!(crate::support::run::temporaries(&dir.join("sub/img")).is_empty());
    let size = img.layer_data.size;
    assert_eq!((size.width(), size.height()), (w, h));
    let px = &img.layer_data.channel_data.pixels;
    for k in 0..w * h {
        let (y, e) = px[k];
        let value = rows[k]["value"].as_f64().expect("value");
        let err = rows[k]["std_error"].as_f64().expect("σ");
        assert_eq!(rows[k]["bin"].as_u64(), Some(k as u64));
        assert!(
            (y as f64 - value).abs() <= 1e-6 * value.abs().max(1.0),
            "{k}"
        );
        assert!((e as f64 - err).abs() <= 1e-6 * err.abs().max(1.0), "{k}");
    }
    let _ = std::fs::remove_dir_all(&dir);
    let _ = image::write_exr; // the library entry point is public too
}

/// The standard error of an image's sum (its total flux, the mean pixel)
/// comes from the replicate totals (`Tally::std_error_of_sum`, whose
/// correlation-keeping the tally's unit test shows), not from the pixels
/// taken as independent: over 96 seeds, the spread of the image sums
/// matches the mean reported σ² of the sum (ratio 1 within 4 × the spread
/// of a 95-dof variance ratio, a quarter more for the noise of the
/// reported σ), for light tracing (whose splats tie pixels together) and
/// for bdpt, in the room camera. (In this room the pixels are nearly
/// independent: both ways agree to about 10 %.)
#[test]
fn the_error_of_an_image_sum_comes_from_the_replicates() {
    let scene = room_camera("");
    let seeds = 96u64;
    for (strategies, spp) in [(Strategies::Light, 256u64), (Strategies::Bdpt, 32)] {
        let (mut sums, mut rep2, mut indep2) = (Vec::new(), 0.0, 0.0);
        for seed in 1..=seeds {
            let r = run(
                &scene,
                &Settings::fixed(strategies, 100 + seed, spp),
                &mut |_, _| {},
            );
            let t = &r.groups[0].tally;
            sums.push((0..t.bins()).map(|b| t.mean(b)).sum::<f64>());
            rep2 += t.std_error_of_sum().powi(2);
            indep2 += (0..t.bins()).map(|b| t.std_error(b).powi(2)).sum::<f64>();
        }
        let k = seeds as f64;
        let m = sums.iter().sum::<f64>() / k;
        let spread = sums.iter().map(|s| (s - m).powi(2)).sum::<f64>() / (k - 1.0);
        let (ratio, ratio_indep) = (spread / (rep2 / k), spread / (indep2 / k));
        let tol = 4.0 * 1.25 * (2.0 / (k - 1.0)).sqrt();
        println!(
            "{strategies:?}: image-sum spread / reported σ² = {ratio:.3} (1 ± {tol:.2}); \
             with pixels taken as independent {ratio_indep:.3}"
        );
        assert!(
            (ratio.ln()).abs() <= (1.0 + tol).ln(),
            "{strategies:?}: spread / σ² of the image sum = {ratio}"
        );
    }
}

/// A pinhole looking at a black two-sided lamp (L = 2) in front of a white
/// wall that the lamp lights: pixels wholly inside the lamp's image see
/// one uniform emitter, the rest see the lamp's edge or the lit wall.
fn lamp_in_view() -> Scene {
    let scene = r#"{ "materials": { "black": { "type": "diffuse", "reflectance": 0 },
        "white": { "type": "diffuse", "reflectance": 0.8 } },
      "shapes": [
        { "name": "lamp", "type": "rectangle", "center": [0, 0, 3], "u": [1, 0, 0], "v": [0, -0.7, 0],
          "material": "black", "emission": { "radiance": 2.0 }, "two_sided": true },
        { "name": "wall", "type": "rectangle", "center": [0, 0, 3.5], "u": [5, 0, 0], "v": [0, -5, 0],
          "material": "white" } ] }"#;
    let sensors = r#"{ "sensors": [ { "name": "cam", "type": "thin_lens", "position": [0, 0, 0],
        "look_at": [0, 0, 1], "up": [0, 1, 0], "fov_deg": 60, "resolution": [16, 12] } ] }"#;
    load_texts(scene, "lamp", sensors, "s").expect("loads")
}

/// Inside the lamp's image strategy (0, 2) alone weighs the direct view
/// (docs/theory.md §6.2): those pixels read L = 2 exactly, with a zero
/// error bar (to rounding), under bdpt and path; the edge and wall pixels keep the
/// balance heuristic, and every pixel agrees with light tracing, which
/// has no (0, 2).
#[test]
fn pixels_inside_a_lamp_read_its_radiance_exactly() {
    let scene = lamp_in_view();
    let inside = &scene.sensors[0].uniform_emitter;
    // The lamp spans |x| ≤ 1/(3 tan 30°) = 0.577 of the half-width and
    // 0.7/(3 · 0.75 tan 30°) = 0.539 of the half-height: 9 of 16 columns
    // and 6 of 12 rows hold at least a partial lamp pixel, 8 × 6 wholly.
    let marked: Vec<usize> = (0..inside.len()).filter(|&b| inside[b]).collect();
    let cols = |c: std::ops::Range<usize>, r: std::ops::Range<usize>| -> Vec<usize> {
        r.flat_map(|j| c.clone().map(move |i| j * 16 + i)).collect()
    };
    assert_eq!(marked, cols(4..12, 3..9), "pixels inside the lamp");
    let light = measure(&scene, Strategies::Light, 5, 4096).remove(0);
    for s in [Strategies::Bdpt, Strategies::Path] {
        let px = measure(&scene, s, 5, 256).remove(0);
        for &b in &marked {
            let (v, e) = px[b];
            // Exact but for rounding in the sums.
            assert!(
                (v - 2.0).abs() <= 1e-12 && e <= 1e-12,
                "{} [{b}] = {v} ± {e}",
                s.name()
            );
            let (vl, el) = light[b];
            assert!(
                (vl - 2.0).abs() <= 4.0 * el && (vl - 2.0).abs() <= 0.05,
                "light [{b}] {vl} ± {el}"
            );
        }
        let rest: Vec<usize> = (0..px.len()).filter(|b| !inside[*b]).collect();
        let pick = |img: &[(f64, f64)]| rest.iter().map(|&b| img[b]).collect::<Vec<_>>();
        check_agree(
            &format!("{} vs light, outside the lamp", s.name()),
            &pick(&px),
            &pick(&light),
        );
    }
}

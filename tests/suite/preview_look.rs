//! How previews look (issue 15, item 3; docs/cameras.md, "Previews"): the
//! white point leaves out the pixels that see an emitter, so the shipped
//! Cornell boxes are neither black nor washed out; `--white`, `--exposure`
//! and `--false-color` do what they say, pixel for pixel.

use radsense::output::false_color::color;
use radsense::output::preview::{tone, white_point, white_point_without};
use radsense::scene::Scene;
use radsense::sensor::SensorKind;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh directory per call: tests run in parallel.
fn tmp() -> PathBuf {
    static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("radsense-look-{}-{k}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("tmp dir");
    dir
}

/// Runs `radsense run scene --sensors sensors` with `args` and a preview;
/// returns the camera's pixel values (from `-o`), the PNG's size, colour
/// type and bytes.
fn run(
    scene: &Path,
    sensors: &Path,
    args: &[&str],
) -> (Vec<f64>, u32, u32, png::ColorType, Vec<u8>) {
    let dir = tmp();
    let (out, look) = (dir.join("out.json"), dir.join("look.png"));
    let o = Command::new(env!("CARGO_BIN_EXE_radsense"))
        .arg("run")
        .arg(scene)
        .arg("--sensors")
        .arg(sensors)
        .args([
            "-q",
            "-o",
            out.to_str().expect("utf-8"),
            "--preview",
            look.to_str().expect("utf-8"),
        ])
        .args(args)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).expect("out")).expect("json");
    let values: Vec<f64> = v["measurements"]
        .as_array()
        .expect("rows")
        .iter()
        .filter(|r| r["unit"] == "W m^-2 sr^-1")
        .map(|r| r["value"].as_f64().expect("value"))
        .collect();
    let f = std::fs::File::open(&look).expect("preview");
    let mut reader = png::Decoder::new(std::io::BufReader::new(f))
        .read_info()
        .expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("decodes");
    buf.truncate(info.buffer_size());
    let _ = std::fs::remove_dir_all(&dir);
    (values, info.width, info.height, info.color_type, buf)
}

/// The camera of a scene and which of its pixels see an emitter directly.
fn emitter_mask(scene: &Path, sensors: &Path) -> (u32, u32, Vec<bool>) {
    let s: Scene = radsense::load_files(scene, sensors).expect("loads");
    let cam = s
        .sensors
        .iter()
        .find_map(|g| match &g.kind {
            SensorKind::Camera(c) => Some(c),
            _ => None,
        })
        .expect("a camera");
    (cam.width, cam.height, s.pixels_seeing_emitters(cam))
}

fn median(mut v: Vec<u8>) -> u8 {
    v.sort_unstable();
    v[v.len() / 2]
}

/// The shipped Cornell boxes: the lamp covers about 1 % of the pixels,
/// all in the top part of the image; with the lamp left out of the white
/// point, the median wall pixel is between levels 80 and 200. With the
/// old rule (the lamp included) it would be below 80: this test fails
/// if the mask is ignored.
#[test]
fn cornell_box_preview_median_wall_pixel_is_mid_grey() {
    for (scene, sensors, spp) in [
        ("scenes/cornell_box.json", "sensors/cornell_box.json", "16"),
        ("scenes/cornell.json", "sensors/cornell.json", "64"),
    ] {
        let (scene, sensors) = (root().join(scene), root().join(sensors));
        let (w, h, mask) = emitter_mask(&scene, &sensors);
        let lamp = mask.iter().filter(|&&m| m).count();
        let frac = lamp as f64 / mask.len() as f64;
        assert!(
            (0.004..0.02).contains(&frac),
            "{}: lamp covers {frac}",
            scene.display()
        );
        for (k, _) in mask.iter().enumerate().filter(|(_, &m)| m) {
            assert!((k as u32 / w) < h / 3, "lamp pixel {k} not near the top");
        }
        let (values, pw, ph, ct, levels) = run(&scene, &sensors, &["--spp", spp]);
        assert_eq!((pw, ph, ct), (w, h, png::ColorType::Grayscale));
        let walls: Vec<u8> = levels
            .iter()
            .zip(&mask)
            .filter(|(_, &m)| !m)
            .map(|(&l, _)| l)
            .collect();
        let m = median(walls);
        assert!(
            (80..=200).contains(&m),
            "{}: median wall level {m}",
            scene.display()
        );
        let old = white_point(&values);
        let old_levels: Vec<u8> = values
            .iter()
            .zip(&mask)
            .filter(|(_, &m)| !m)
            .map(|(&v, _)| tone(v, old))
            .collect();
        assert!(
            median(old_levels) < 80,
            "{}: the lamp in the white point darkens",
            scene.display()
        );
    }
}

/// `--white W` maps W to 255, `--exposure EV` divides the white point by
/// 2^EV, and both combine; every pixel is the tone of its value.
#[test]
fn white_and_exposure_set_the_scale() {
    let dir = tmp();
    let sensors = dir.join("cam.json");
    std::fs::write(
        &sensors,
        r#"{ "sensors": [ { "name": "cam", "type": "thin_lens", "position": [0.5, 0.5, 2.4],
            "look_at": [0.5, 0.5, 0.5], "up": [0, 1, 0], "fov_deg": 35, "resolution": [32, 32] } ] }"#,
    )
    .expect("sensors");
    let scene = root().join("scenes/cornell_box.json");
    let (_, _, mask) = emitter_mask(&scene, &sensors);
    /// Options, and the white point they give from the percentile's.
    type Case = (Vec<&'static str>, fn(f64) -> f64);
    let cases: [Case; 3] = [
        (vec!["--white", "2"], |_| 2.0),
        (vec!["--exposure", "1"], |w0| w0 / 2.0),
        (vec!["--exposure", "-1.5", "--white", "0.5"], |_| {
            0.5 * 2f64.powf(1.5)
        }),
    ];
    for (args, white) in cases {
        let mut a = vec!["--spp", "8"];
        a.extend(args.iter().copied());
        let (values, w, _, ct, levels) = run(&scene, &sensors, &a);
        assert_eq!((w, ct), (32, png::ColorType::Grayscale));
        let wp = white(white_point_without(&values, &mask));
        for (k, (&l, &v)) in levels.iter().zip(&values).enumerate() {
            assert_eq!(l, tone(v, wp), "{args:?}: pixel {k}, value {v}, white {wp}");
        }
    }
    // --false-color: viridis on 0 … white, the legend to the right.
    let (values, w, h, ct, rgb) = run(&scene, &sensors, &["--spp", "8", "--false-color"]);
    assert_eq!(ct, png::ColorType::Rgb);
    assert!(w > 32 + 64 && h >= 32, "{w} × {h}");
    let wp = white_point_without(&values, &mask);
    for j in 0..32usize {
        for i in 0..32usize {
            let k = 3 * (j * w as usize + i);
            assert_eq!(
                &rgb[k..k + 3],
                &color(values[j * 32 + i], wp),
                "pixel ({i}, {j})"
            );
        }
    }
    // The options need --preview; a white point that is not positive is
    // bad input, found before the run.
    let bad = |args: &[&str]| {
        let o = Command::new(env!("CARGO_BIN_EXE_radsense"))
            .arg("run")
            .arg(&scene)
            .arg("--sensors")
            .arg(&sensors)
            .args(["--spp", "4", "-q"])
            .args(args)
            .output()
            .expect("runs");
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let err = bad(&["--white", "1"]);
    assert!(err.contains("--preview"), "{err}");
    let look = dir.join("x.png");
    let err = bad(&["--preview", look.to_str().expect("utf-8"), "--white", "-1"]);
    assert!(err.contains("--white"), "{err}");
    assert!(!look.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

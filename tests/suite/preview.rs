//! `radsense run --preview PATH.png` (issue 3, docs/cameras.md): the
//! binary writes 8-bit grey PNGs of its cameras, decoded here with the
//! `png` crate: size, tone (a bright and a dim emitter), the naming rule
//! for several cameras, skipped cameras and the errors.

use radsense::output::preview::{tone, white_point};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh directory per call: tests run in parallel.
fn tmp_dir() -> PathBuf {
    static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("radsense-preview-{}-{k}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("tmp dir");
    dir
}

fn text(o: &[u8]) -> String {
    String::from_utf8_lossy(o).into_owned()
}

/// Two emitters at z = 5 facing a camera at the origin that looks along
/// +z with up +y: image-right = forward × up = −x, so the bright one
/// (L = 1, x > 0) fills the left half of the image and the dim one
/// (L = 0.05, x < 0) the right half, top to bottom, whatever the lens.
const SCENE: &str = r#"{ "materials": { "black": { "type": "diffuse", "reflectance": 0 } },
  "shapes": [
    { "name": "bright", "type": "rectangle", "center": [3, 0, 5], "u": [3, 0, 0], "v": [0, -4, 0],
      "material": "black", "emission": { "radiance": 1.0 } },
    { "name": "dim", "type": "rectangle", "center": [-3, 0, 5], "u": [3, 0, 0], "v": [0, -4, 0],
      "material": "black", "emission": { "radiance": 0.05 } } ] }"#;

/// A camera entry at the origin looking along +z (fov 60°, so the view
/// at z = 5 is |x| ≤ 2.9: inside the emitters).
fn camera(name: &str, res: [u32; 2], extra: &str) -> String {
    format!(
        r#"{{ "name": "{name}", "type": "thin_lens", "position": [0, 0, 0], "look_at": [0, 0, 1],
        "up": [0, 1, 0], "fov_deg": 60, "resolution": [{}, {}] {extra} }}"#,
        res[0], res[1]
    )
}

/// Writes the scene and a sensor file with `sensors` into `dir`; returns
/// their paths.
fn files(dir: &Path, sensors: &[String]) -> (PathBuf, PathBuf) {
    let (scene, sens) = (dir.join("scene.json"), dir.join("sensors.json"));
    std::fs::write(&scene, SCENE).expect("scene");
    std::fs::write(
        &sens,
        format!(r#"{{ "sensors": [ {} ] }}"#, sensors.join(", ")),
    )
    .expect("sensors");
    (scene, sens)
}

fn run(scene: &Path, sensors: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_radsense"))
        .arg("run")
        .arg(scene)
        .arg("--sensors")
        .arg(sensors)
        .args(["--quiet", "--seed", "3"])
        .args(args)
        .output()
        .expect("runs")
}

/// Decodes an 8-bit grey PNG: (width, height, levels row-major).
fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let f = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(std::io::BufReader::new(f))
        .read_info()
        .expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("decodes");
    assert_eq!(info.color_type, png::ColorType::Grayscale);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// One camera → exactly PATH, of the camera's size, and every level is
/// the tone of the measurement vector's value at the image's white point;
/// the bright half (L = 1) is white or nearly so (the 99.5th percentile
/// sits a little above 1 by noise) and every bright pixel is brighter than
/// every dim one (L = 0.05, about the sRGB level of 0.05); nothing else
/// is left in the directory.
#[test]
fn preview_shows_the_bright_emitter_brighter() {
    let dir = tmp_dir();
    let (scene, sensors) = files(&dir, &[camera("cam", [64, 48], "")]);
    let out = dir.join("look.png");
    let json = dir.join("out.json");
    let o = run(
        &scene,
        &sensors,
        &[
            "--spp",
            "128",
            "-o",
            json.to_str().expect("utf-8"),
            "--preview",
            out.to_str().expect("utf-8"),
        ],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let (w, h, px) = decode(&out);
    assert_eq!((w, h), (64, 48));
    assert_eq!(px.len(), 64 * 48);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).expect("out")).expect("json");
    let values: Vec<f64> = v["measurements"]
        .as_array()
        .expect("rows")
        .iter()
        .map(|r| r["value"].as_f64().expect("value"))
        .collect();
    assert_eq!(values.len(), px.len());
    let white = white_point(&values);
    assert!((1.0..1.3).contains(&white), "white point {white}");
    for (k, (&l, &x)) in px.iter().zip(&values).enumerate() {
        assert_eq!(l, tone(x, white), "pixel {k}: value {x}, white {white}");
    }
    let (mut bright, mut dim) = (Vec::new(), Vec::new());
    for j in 0..48 {
        for i in 0..64 {
            if i < 32 { &mut bright } else { &mut dim }.push(px[j * 64 + i]);
        }
    }
    let min_bright = *bright.iter().min().expect("pixels");
    let max_dim = *dim.iter().max().expect("pixels");
    assert!(
        min_bright > max_dim + 100,
        "bright ≥ {min_bright}, dim ≤ {max_dim}"
    );
    let mean = |l: &[u8]| l.iter().map(|&x| x as f64).sum::<f64>() / l.len() as f64;
    assert!(mean(&bright) > 235.0, "bright mean {}", mean(&bright));
    let expect_dim = tone(0.05, white) as f64;
    assert!((50.0..70.0).contains(&expect_dim));
    assert!(
        (mean(&dim) - expect_dim).abs() < 4.0,
        "dim mean {} vs {expect_dim}",
        mean(&dim)
    );
    let left: Vec<_> = std::fs::read_dir(&dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name())
        .collect();
    assert_eq!(
        left.len(),
        4,
        "only scene, sensors, output and preview: {left:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Several cameras → PATH with `-<name>` before the extension, one per
/// camera with its own size; a non-camera sensor gets none and PATH itself
/// is not written.
#[test]
fn several_cameras_are_named_by_sensor() {
    let dir = tmp_dir();
    let probe = r#"{ "name": "probe", "type": "irradiance_probe", "points": [ { "position": [0, 0, 1], "normal": [0, 0, 1] } ] }"#;
    let (scene, sensors) = files(
        &dir,
        &[
            camera("wide", [16, 12], ""),
            probe.to_string(),
            camera(
                "lens",
                [8, 8],
                r#", "aperture_radius": 0.05, "focus_distance": 5"#,
            ),
        ],
    );
    let out = dir.join("img.png");
    let o = run(
        &scene,
        &sensors,
        &["--spp", "8", "--preview", out.to_str().expect("utf-8")],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(!out.exists(), "several cameras: no file at PATH itself");
    assert_eq!(decode(&dir.join("img-wide.png")).0, 16);
    let (w, h, px) = decode(&dir.join("img-lens.png"));
    assert_eq!((w, h), (8, 8));
    assert!(px[8 * 4 + 1] > px[8 * 4 + 6], "bright left, dim right");
    assert!(!dir.join("img-probe.png").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A camera the estimator cannot reach is skipped with a note; the others
/// are written (t = 0 alone reaches only a lens in the scene).
#[test]
fn unreachable_camera_is_skipped_with_a_note() {
    let dir = tmp_dir();
    let (scene, sensors) = files(
        &dir,
        &[
            camera("virtual", [4, 4], ""),
            camera(
                "real",
                [4, 4],
                r#", "aperture_radius": 0.3, "focus_distance": 5, "lens_in_scene": true"#,
            ),
        ],
    );
    let out = dir.join("p.png");
    let o = run(
        &scene,
        &sensors,
        &[
            "--spp",
            "64",
            "--strategy",
            "2,0",
            "--preview",
            out.to_str().expect("utf-8"),
        ],
    );
    let err = text(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("--preview") && err.contains("\"virtual\" skipped"),
        "{err}"
    );
    assert!(!dir.join("p-virtual.png").exists());
    assert_eq!(decode(&dir.join("p-real.png")).0, 4);
    let _ = std::fs::remove_dir_all(&dir);
}

/// No camera in the run, or a directory that does not exist: exit code 2,
/// a message naming `--preview`, checked before the run, so that no file
/// (neither a preview nor the `-o` output) is written.
#[test]
fn preview_errors_are_bad_input_and_write_nothing() {
    let dir = tmp_dir();
    let probe = r#"{ "name": "probe", "type": "irradiance_probe", "points": [ { "position": [0, 0, 1], "normal": [0, 0, 1] } ] }"#;
    let (scene, sensors) = files(&dir, &[probe.to_string()]);
    let out = dir.join("x.png");
    let json = dir.join("out.json");
    let o = run(
        &scene,
        &sensors,
        &[
            "--spp",
            "8",
            "-o",
            json.to_str().expect("utf-8"),
            "--preview",
            out.to_str().expect("utf-8"),
        ],
    );
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--preview") && err.contains("no camera"),
        "{err}"
    );
    let (scene2, sensors2) = files(&dir, &[camera("cam", [4, 4], "")]);
    let missing = dir.join("no/such/dir/x.png");
    let o = run(
        &scene2,
        &sensors2,
        &["--spp", "8", "--preview", missing.to_str().expect("utf-8")],
    );
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--preview") && err.contains("does not exist"),
        "{err}"
    );
    let left: Vec<_> = std::fs::read_dir(&dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name())
        .collect();
    assert_eq!(left.len(), 2, "only scene and sensors: {left:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

//! `run --plot DIR` (SVG maps of patch grids) and `run --image-dir DIR`
//! (camera EXRs by sensor name), issue 15, items 4 and 5; docs/formats.md,
//! "Command line".

use crate::support::run::{radsense, text};
use std::path::{Path, PathBuf};

/// A fresh directory per call: tests run in parallel.
fn tmp() -> PathBuf {
    crate::support::run::fresh_dir("plots")
}

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// The office example: one SVG for its work-plane grid (not for the
/// probes or the camera), an SVG document with the sensor's name, its
/// unit, one cell per bin coloured by value, and the extremes of the
/// measurement vector in its title.
#[test]
fn plot_writes_one_svg_per_patch_grid() {
    let dir = tmp();
    let out = dir.join("out.json");
    let o = radsense(&[
        "run",
        "scenes/office.json",
        "--sensors",
        "sensors/office.json",
        "--spp",
        "16",
        "--plot",
        dir.to_str().expect("utf-8"),
        "-o",
        out.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(files(&dir), ["out.json", "workplane.svg"]);
    let svg = std::fs::read_to_string(dir.join("workplane.svg")).expect("svg");
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert!(svg.contains("workplane [W m^-2]"), "title");
    // 240 cells, 128 slices of the colour bar, the background.
    assert!(svg.matches("<rect").count() >= 240 + 128);
    assert!(svg.contains("<polyline"), "isolines");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).expect("out")).expect("json");
    let values: Vec<f64> = v["measurements"]
        .as_array()
        .expect("rows")
        .iter()
        .filter(|r| r["sensor"] == "workplane")
        .map(|r| r["value"].as_f64().expect("value"))
        .collect();
    assert_eq!(values.len(), 240);
    let max = values.iter().copied().fold(0.0, f64::max);
    let label = radsense::output::false_color::label(max);
    assert!(
        svg.contains(&format!("max {label},")),
        "max {label} in the title"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--plot` into a directory that does not exist, or without a patch grid
/// (the glTF Cornell box's patch is a whole mesh), is bad input found
/// before the run: exit 2, nothing written.
#[test]
fn plot_errors_are_bad_input() {
    let dir = tmp();
    let out = dir.join("out.json");
    let o = radsense(&[
        "run",
        "scenes/parallel_squares.json",
        "--sensors",
        "sensors/parallel_squares.json",
        "--spp",
        "4",
        "--plot",
        dir.join("missing").to_str().expect("utf-8"),
        "-o",
        out.to_str().expect("utf-8"),
    ]);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--plot") && err.contains("does not exist"),
        "{err}"
    );
    let o = radsense(&[
        "run",
        "scenes/cornell.json",
        "--sensors",
        "sensors/cornell.json",
        "--spp",
        "4",
        "--plot",
        dir.to_str().expect("utf-8"),
        "-o",
        out.to_str().expect("utf-8"),
    ]);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("no patch grid"), "{err}");
    assert!(files(&dir).is_empty(), "{:?}", files(&dir));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--image-dir DIR` writes every camera to DIR/<sensor>.exr, whether or
/// not its sensor file names an `image`, and the sensor file's `image`
/// is not written; a missing directory is exit 2.
#[test]
fn image_dir_overrides_the_sensor_files_image() {
    let dir = tmp();
    let images = dir.join("images");
    std::fs::create_dir_all(&images).expect("dir");
    let sensors = dir.join("sensors.json");
    let cam = |name: &str, extra: &str| {
        format!(
            r#"{{ "name": "{name}", "type": "thin_lens", "position": [0.5, 0.5, 2.4], "look_at": [0.5, 0.5, 0.5],
              "up": [0, 1, 0], "fov_deg": 35, "resolution": [8, 6] {extra} }}"#
        )
    };
    std::fs::write(
        &sensors,
        format!(
            r#"{{ "sensors": [ {}, {} ] }}"#,
            cam("named", r#", "image": "named.exr""#),
            cam("plain/one", "")
        ),
    )
    .expect("sensors");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/cornell_box.json");
    let args = |image_dir: &Path| -> Vec<String> {
        [
            "run",
            scene.to_str().expect("utf-8"),
            "--sensors",
            sensors.to_str().expect("utf-8"),
            "--spp",
            "4",
            "-q",
            "--format",
            "csv",
            "--image-dir",
            image_dir.to_str().expect("utf-8"),
        ]
        .map(String::from)
        .to_vec()
    };
    let a = args(&images);
    let o = radsense(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(files(&images), ["named.exr", "plain_one.exr"]);
    assert!(
        !dir.join("named.exr").exists(),
        "the sensor file's image is overridden"
    );
    let exr = std::fs::read(images.join("named.exr")).expect("exr");
    assert_eq!(&exr[..4], &[0x76, 0x2f, 0x31, 0x01], "OpenEXR magic number");
    let a = args(&dir.join("missing"));
    let o = radsense(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--image-dir") && err.contains("does not exist"),
        "{err}"
    );
    assert!(o.stdout.is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

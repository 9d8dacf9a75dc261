//! What `radsense run` prints at the terminal (issue 15, item 2;
//! docs/formats.md, "Command line"): a one-line summary instead of the
//! table when the measurement vector goes to a file, and one note, during
//! the run, when a `--rel-error` target looks unreachable because a value
//! is consistent with zero.

use crate::support::run::{radsense, text};
use std::path::{Path, PathBuf};

/// A fresh directory per call: tests run in parallel.
fn tmp() -> PathBuf {
    crate::support::run::fresh_dir("term")
}

/// With `-o` the terminal gets one line, not the table: the file, the
/// number of measurements and sensors, the iterations, the largest
/// relative error and where it is, the time. The file holds every row.
#[test]
fn the_table_is_suppressed_with_output() {
    let out = tmp().join("out.json");
    let o = radsense(&["run", "--spp", "64", "-o", out.to_str().expect("utf-8")]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let stdout = text(&o.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 1, "{stdout}");
    let line = lines[0];
    assert!(
        line.starts_with(&format!("wrote {}: ", out.display())),
        "{line}"
    );
    assert!(
        line.contains("19 measurements of 3 sensor(s), 64 iterations"),
        "{line}"
    );
    assert!(line.contains("largest σ/value"), "{line}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).expect("written")).expect("json");
    assert_eq!(v["measurements"].as_array().map(Vec::len), Some(19));
    // -q: nothing at all.
    let o = radsense(&[
        "run",
        "--spp",
        "8",
        "-q",
        "-o",
        out.to_str().expect("utf-8"),
    ]);
    assert!(
        o.status.success() && o.stdout.is_empty(),
        "{}",
        text(&o.stdout)
    );
}

/// A 4 × 4 grid of virtual patches under a black plate with a 2 cm hole,
/// lit by a lamp above the plate: each patch sees the lamp only through
/// the hole, so after the first round its value is a few rare hits, and
/// some are consistent with zero. Returns the scene and sensor files.
fn hole(dir: &Path) -> (PathBuf, PathBuf) {
    let h: f64 = 0.02;
    let (a, c) = ((1.0 - h / 2.0) / 2.0, (1.0 + h / 2.0) / 2.0);
    let rect = |name: &str, center: [f64; 3], u: [f64; 3], v: [f64; 3]| {
        format!(
            r#"{{ "name": "{name}", "type": "rectangle", "center": {center:?}, "u": {u:?}, "v": {v:?}, "material": "black" }}"#
        )
    };
    let plates = [
        rect("l", [-c, 0.0, 1.0], [a, 0.0, 0.0], [0.0, 1.0, 0.0]),
        rect("r", [c, 0.0, 1.0], [a, 0.0, 0.0], [0.0, 1.0, 0.0]),
        rect("b", [0.0, -c, 1.0], [h / 2.0, 0.0, 0.0], [0.0, a, 0.0]),
        rect("t", [0.0, c, 1.0], [h / 2.0, 0.0, 0.0], [0.0, a, 0.0]),
    ];
    let scene = format!(
        r#"{{ "materials": {{ "black": {{ "type": "diffuse", "reflectance": 0 }} }},
  "shapes": [ {{ "name": "lamp", "type": "rectangle", "center": [0, 0, 2], "u": [0.5, 0, 0], "v": [0, -0.5, 0],
      "material": "black", "emission": {{ "radiance": 1.0 }} }}, {} ] }}"#,
        plates.join(", ")
    );
    let sensors = r#"{ "sensors": [ { "name": "below", "type": "patches",
  "rectangle": { "center": [0, 0, 0], "u": [0.5, 0, 0], "v": [0, 0.5, 0] }, "grid": [4, 4] } ] }"#;
    let (s, n) = (dir.join("hole.json"), dir.join("hole_sensors.json"));
    std::fs::write(&s, scene).expect("scene");
    std::fs::write(&n, sensors).expect("sensors");
    (s, n)
}

/// The note comes once, names a measurement of the grid and suggests
/// `--abs-error`; with an `--abs-error` that covers the values, or with
/// `-q`, there is none.
#[test]
fn an_unreachable_relative_target_is_said_once() {
    let dir = tmp();
    let (scene, sensors) = hole(&dir);
    let (scene, sensors) = (
        scene.to_str().expect("utf-8"),
        sensors.to_str().expect("utf-8"),
    );
    let run = |extra: &[&str]| {
        let mut args = vec!["run", scene, "--sensors", sensors, "--rel-error", "0.01"];
        args.extend_from_slice(extra);
        let o = radsense(&args);
        assert!(o.status.success(), "{}", text(&o.stderr));
        text(&o.stderr)
    };
    let err = run(&[
        "--time",
        "1",
        "-o",
        dir.join("a.json").to_str().expect("utf-8"),
    ]);
    assert_eq!(err.matches("looks unreachable").count(), 1, "{err}");
    assert!(err.contains("for below["), "{err}");
    assert!(
        err.contains("consistent with zero") && err.contains("--abs-error"),
        "{err}"
    );
    let err = run(&[
        "--abs-error",
        "1e-3",
        "-o",
        dir.join("b.json").to_str().expect("utf-8"),
    ]);
    assert!(!err.contains("looks unreachable"), "{err}");
    let err = run(&[
        "--time",
        "0.5",
        "-q",
        "-o",
        dir.join("c.json").to_str().expect("utf-8"),
    ]);
    // Quiet: no note; what stays is the warning that error bars cannot
    // be trusted (it is said in every output, docs/formats.md).
    assert!(
        err.lines().all(|l| l.starts_with("radsense: warning:")),
        "{err}"
    );
    assert!(!err.contains("looks unreachable"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

//! Regression cases of issue 10: every input that once panicked, aborted,
//! hung or overflowed silently, each ending now in a clean error (exit 2,
//! one line naming the file and field) or a correct result
//! (docs/formats.md, "Limits"; docs/validation.md, "Robustness").

use crate::support::run::{clean_outcome, fresh_dir, run_limited, text};
use std::path::Path;
use std::time::Duration;

const WHITE: &str = r#""materials": { "w": { "type": "diffuse", "reflectance": 0.5 },
    "glass": { "type": "dielectric", "ior": 1.5 } }"#;

/// Writes `scene` and `sensors` into a fresh directory; their paths.
fn files(tag: &str, scene: &str, sensors: &str) -> (String, String) {
    let dir = fresh_dir(tag);
    let (a, b) = (dir.join("scene.json"), dir.join("sensors.json"));
    std::fs::write(&a, scene).expect("scene");
    std::fs::write(&b, sensors).expect("sensors");
    (a.display().to_string(), b.display().to_string())
}

const PROBE: &str = r#"{ "sensors": [ { "name": "p", "type": "fluence_probe", "points": [ { "position": [0.1, 0.2, 0.3] } ] } ] }"#;

fn lamp_scene(extra_shape: &str, radiance: &str) -> String {
    format!(
        r#"{{ {WHITE}, "shapes": [
        {{ "name": "lamp", "type": "rectangle", "center": [0, 0, 1], "u": [0.5, 0, 0], "v": [0, -0.5, 0],
           "material": "w", "emission": {{ "radiance": {radiance} }} }},
        {{ "name": "floor", "type": "rectangle", "center": [0, 0, 0], "u": [0.5, 0, 0], "v": [0, 0.5, 0], "material": "w" }}
        {extra_shape} ] }}"#
    )
}

const FLOOR: &str =
    r#"{ "sensors": [ { "name": "f", "type": "patches", "on": "floor", "grid": [2, 2] } ] }"#;

/// Runs the case and asserts a clean outcome; returns the output.
fn clean(args: &[&str], files: &[&str]) -> std::process::Output {
    let (o, _) = run_limited(args, Duration::from_secs(60)).expect("finished within 60 s");
    if let Err(why) = clean_outcome(&o, files) {
        panic!("{args:?}: {why}");
    }
    o
}

fn error_line(o: &std::process::Output) -> String {
    text(&o.stderr)
        .lines()
        .last()
        .unwrap_or_default()
        .to_string()
}

/// Coordinates and lengths: both sides of every limit (1e15 m, 1e-9 m).
/// Beyond them obvhs panicked (ploc/mod.rs:467, bvh2_to_cwbvh.rs:369).
#[test]
fn geometry_limits_on_both_sides() {
    let cases = [
        (
            r#", { "name": "s", "type": "sphere", "center": [1e15, 0, 0], "radius": 1, "material": "w" }"#,
            true,
        ),
        (
            r#", { "name": "s", "type": "sphere", "center": [1.01e15, 0, 0], "radius": 1, "material": "w" }"#,
            false,
        ),
        (
            r#", { "name": "s", "type": "sphere", "center": [0, 0, 1e300], "radius": 1, "material": "w" }"#,
            false,
        ),
        (
            r#", { "name": "s", "type": "sphere", "center": [0, 0, 3], "radius": 1e-9, "material": "w" }"#,
            true,
        ),
        (
            r#", { "name": "s", "type": "sphere", "center": [0, 0, 3], "radius": 0.99e-9, "material": "w" }"#,
            false,
        ),
        (
            r#", { "name": "t", "type": "triangles", "positions": [[0,0,5],[1e154,0,5],[0,1e154,5]], "indices": [[0,1,2]], "material": "w" }"#,
            false,
        ),
        (
            r#", { "name": "t", "type": "triangles", "positions": [[0,0,5],[1e-10,0,5],[0,1,5]], "indices": [[0,1,2]], "material": "w" }"#,
            false,
        ),
    ];
    for (k, (shape, ok)) in cases.iter().enumerate() {
        let (s, n) = files("geo", &lamp_scene(shape, "1"), FLOOR);
        let o = clean(
            &[
                "run",
                &s,
                "--sensors",
                &n,
                "--spp",
                "4",
                "-q",
                "--format",
                "csv",
            ],
            &[&s],
        );
        assert_eq!(o.status.success(), *ok, "case {k}: {}", error_line(&o));
        if !ok {
            let e = error_line(&o);
            assert!(
                e.contains("shapes[2]") && (e.contains("limit") || e.contains("too")),
                "case {k}: {e}"
            );
        }
    }
    // A sensor or an aperture at 1e300 (a panic in obvhs before).
    for sensor in [
        r#"{ "sensors": [ { "name": "p", "type": "fluence_probe", "points": [ { "position": [1e300, 0, 0] } ] } ] }"#,
        r#"{ "sensors": [ { "name": "c", "type": "thin_lens", "position": [0, 0, 3], "look_at": [0, 0, 0], "up": [0, 1, 0],
            "fov_deg": 40, "resolution": [4, 4], "aperture_radius": 1e300, "focus_distance": 3 } ] }"#,
    ] {
        let (s, n) = files("geo", &lamp_scene("", "1"), sensor);
        let o = clean(
            &[
                "run",
                &s,
                "--sensors",
                &n,
                "--spp",
                "4",
                "-q",
                "--format",
                "csv",
            ],
            &[&n],
        );
        assert_eq!(o.status.code(), Some(2));
    }
}

/// Radiometric magnitudes: 1e30 runs with a finite σ (it printed null with
/// status ok from 1e155); above it a clean error. At 1e308 the light
/// selection's total overflowed and every value read 0 ± 0.
#[test]
fn radiometric_limits_on_both_sides() {
    let (s, n) = files("rad", &lamp_scene("", "1e30"), FLOOR);
    let o = clean(
        &[
            "run",
            &s,
            "--sensors",
            &n,
            "--spp",
            "64",
            "-q",
            "--format",
            "csv",
        ],
        &[&s],
    );
    let (s1, n1) = files("rad", &lamp_scene("", "1"), FLOOR);
    let o1 = clean(
        &[
            "run",
            &s1,
            "--sensors",
            &n1,
            "--spp",
            "64",
            "-q",
            "--format",
            "csv",
        ],
        &[&s1],
    );
    // Linear in the radiance: the same samples, scaled by 1e30.
    let first = |o: &std::process::Output| -> (f64, f64) {
        let out = text(&o.stdout);
        let f: Vec<String> = out
            .lines()
            .nth(1)
            .expect("row")
            .split(',')
            .map(String::from)
            .collect();
        (f[2].parse().expect("value"), f[3].parse().expect("σ"))
    };
    let ((v, e), (v1, e1)) = (first(&o), first(&o1));
    assert!(v1 > 0.0 && e1 > 0.0);
    assert!(
        (v / 1e30 - v1).abs() <= 1e-9 * v1 && (e / 1e30 - e1).abs() <= 1e-6 * e1,
        "{v} {e} vs {v1} {e1}"
    );
    for r in ["1.1e30", "1e308"] {
        let (s, n) = files("rad", &lamp_scene("", r), FLOOR);
        let o = clean(
            &[
                "run",
                &s,
                "--sensors",
                &n,
                "--spp",
                "4",
                "-q",
                "--format",
                "csv",
            ],
            &[&s],
        );
        assert_eq!(o.status.code(), Some(2));
        assert!(
            error_line(&o).contains("emission.radiance"),
            "{}",
            error_line(&o)
        );
    }
}

/// NaN, Infinity and 1e999 are named by field, like every other bad value.
#[test]
fn non_finite_literals_are_named_by_field() {
    for (lit, field) in [
        ("NaN", "shapes[0].radius"),
        ("Infinity", "shapes[0].radius"),
        ("-Infinity", "shapes[0].radius"),
        ("1e999", "shapes[0].radius"),
    ] {
        let scene = format!(
            r#"{{ {WHITE}, "shapes": [ {{ "name": "s", "type": "sphere", "center": [0, 0, 0], "radius": {lit}, "material": "w" }} ] }}"#
        );
        let (s, n) = files("lit", &scene, PROBE);
        let o = clean(&["run", &s, "--sensors", &n, "--spp", "4", "-q"], &[&s]);
        let e = error_line(&o);
        assert!(e.contains(field) && e.contains(lit), "{lit}: {e}");
    }
    let scene = format!(
        r#"{{ {WHITE}, "shapes": [ {{ "name": NaN, "type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "w" }} ] }}"#
    );
    let (s, n) = files("lit", &scene, PROBE);
    let o = clean(&["run", &s, "--sensors", &n, "-q"], &[&s]);
    assert!(
        error_line(&o).contains("shapes[0].name: expected a string, got NaN"),
        "{}",
        error_line(&o)
    );
}

/// Negative numbers for unsigned options say "must be ≥ 0".
#[test]
fn negative_counts_say_must_be_non_negative() {
    for opt in ["--spp", "--seed", "--threads", "--max-depth"] {
        let (o, _) = run_limited(&["run", opt, "-1"], Duration::from_secs(20)).expect("ends");
        assert_eq!(o.status.code(), Some(2));
        assert!(
            text(&o.stderr).contains("must be ≥ 0"),
            "{opt}: {}",
            text(&o.stderr)
        );
    }
}

/// Huge grids and resolutions are refused with the sensor's name and the
/// bytes it needs (they aborted with "memory allocation failed" before);
/// `--threads 100000` is capped with a note.
#[test]
fn memory_is_known_before_it_is_spent() {
    for sensor in [
        r#"{ "name": "big", "type": "patches", "on": "floor", "grid": [65535, 65535] }"#,
        r#"{ "name": "big", "type": "patches", "on": "floor", "grid": [4294967295, 1] }"#,
        r#"{ "name": "big", "type": "thin_lens", "position": [0, 0, 3], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_deg": 40, "resolution": [65535, 65535] }"#,
    ] {
        let (s, n) = files(
            "mem",
            &lamp_scene("", "1"),
            &format!(r#"{{ "sensors": [ {sensor} ] }}"#),
        );
        let o = clean(&["run", &s, "--sensors", &n, "--spp", "4", "-q"], &[&n]);
        assert_eq!(o.status.code(), Some(2));
        let e = error_line(&o);
        assert!(e.contains("sensors[0]") && e.contains("memory"), "{e}");
    }
    let (s, n) = files("mem", &lamp_scene("", "1"), FLOOR);
    let o = clean(
        &[
            "run",
            &s,
            "--sensors",
            &n,
            "--spp",
            "4",
            "-q",
            "--max-memory",
            "1K",
        ],
        &["--max-memory"],
    );
    assert_eq!(o.status.code(), Some(2));
    let (o, t) = run_limited(
        &[
            "run",
            "--spp",
            "8",
            "-q",
            "--threads",
            "100000",
            "--format",
            "csv",
        ],
        Duration::from_secs(60),
    )
    .expect("ends");
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("capped at"), "{}", text(&o.stderr));
    assert!(t < Duration::from_secs(20), "{t:?}");
}

/// Light and sensor inside a closed glass cube (n = 1.5): paths trapped
/// by total internal reflection end after a bounded number of lossless
/// bounces (flagged in a note), and BDPT joins only the vertices that can
/// be joined: `--spp 64` in well under 2 s (BDPT took 40 s for `--spp 8`).
#[test]
fn light_trapped_in_glass_costs_bounded_time() {
    let face = |name: &str, c: &str, u: &str, v: &str| {
        format!(
            r#"{{ "name": "{name}", "type": "rectangle", "center": {c}, "u": {u}, "v": {v}, "material": "glass" }}"#
        )
    };
    let faces = [
        face("px", "[1,0,0]", "[0,1,0]", "[0,0,1]"),
        face("nx", "[-1,0,0]", "[0,0,1]", "[0,1,0]"),
        face("py", "[0,1,0]", "[0,0,1]", "[1,0,0]"),
        face("ny", "[0,-1,0]", "[1,0,0]", "[0,0,1]"),
        face("pz", "[0,0,1]", "[1,0,0]", "[0,1,0]"),
        face("nz", "[0,0,-1]", "[0,1,0]", "[1,0,0]"),
    ];
    let scene = format!(
        r#"{{ {WHITE}, "shapes": [ {} ], "lights": [ {{ "type": "point", "position": [0.3, 0, 0], "intensity": 1 }} ] }}"#,
        faces.join(", ")
    );
    let (s, n) = files("trap", &scene, PROBE);
    for e in ["bdpt", "path", "light"] {
        let (o, t) = run_limited(
            &[
                "run",
                &s,
                "--sensors",
                &n,
                "--spp",
                "64",
                "-q",
                "--estimator",
                e,
                "-o",
                &format!("{n}.{e}.json"),
            ],
            Duration::from_secs(60),
        )
        .expect("ends");
        assert!(o.status.success(), "{}", text(&o.stderr));
        assert!(t < Duration::from_secs(2), "{e}: {t:?}");
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(format!("{n}.{e}.json")).expect("out"))
                .expect("json");
        // The direct light I/d² is exact; the trapped part cannot reach a probe.
        let d2 = 0.2f64.powi(2) + 0.2f64.powi(2) + 0.3f64.powi(2);
        let value = v["measurements"][0]["value"].as_f64().expect("value");
        assert!((value - 1.0 / d2).abs() < 1e-9 * value, "{e}: {value}");
        assert!(
            v["truncated_paths"].as_u64() > Some(0),
            "{e}: the cube traps light"
        );
    }
}

/// 200k coincident triangles build and trace in seconds (PLOC's ties made
/// the build quadratic: over 60 s).
#[test]
fn coincident_triangles_build_in_seconds() {
    let n = 200_000;
    let tris = vec!["[0,1,2]"; n].join(",");
    let scene = format!(
        r#"{{ {WHITE}, "shapes": [
        {{ "name": "tris", "type": "triangles", "positions": [[0,0,0],[1,0,0],[0,1,0]], "indices": [{tris}], "material": "w" }},
        {{ "name": "lamp", "type": "rectangle", "center": [0.3, 0.3, 1], "u": [0.2, 0, 0], "v": [0, -0.2, 0], "material": "w", "emission": {{ "radiance": 1 }} }} ] }}"#
    );
    let (s, n2) = files(
        "coinc",
        &scene,
        r#"{ "sensors": [ { "name": "p", "type": "patches", "on": "tris" } ] }"#,
    );
    let (o, t) = run_limited(
        &[
            "run",
            &s,
            "--sensors",
            &n2,
            "--spp",
            "16",
            "-q",
            "--format",
            "csv",
        ],
        Duration::from_secs(60),
    )
    .expect("ends");
    clean_outcome(&o, &[&s]).expect("clean");
    assert!(o.status.success());
    assert!(t < Duration::from_secs(5), "{t:?}");
}

/// `--time 1` on a 1024² camera stops after the units that fit in the
/// budget (38 s before: the first round was 32 full images), records the
/// iterations it did, and says that one replicate gives no error bar. On
/// a quiet machine the whole command returns within 2 s; the machine the
/// tests run on is shared, so the test bounds the work done (iterations)
/// rather than the wall time.
#[test]
fn a_time_budget_holds_on_a_megapixel_camera() {
    let sensors = r#"{ "sensors": [ { "name": "cam", "type": "thin_lens", "position": [0.5, 0.5, 2.4], "look_at": [0.5, 0.5, 0.5],
        "up": [0, 1, 0], "fov_deg": 35, "resolution": [1024, 1024] } ] }"#;
    let dir = fresh_dir("time");
    let n = dir.join("cam.json");
    std::fs::write(&n, sensors).expect("sensors");
    let out = dir.join("out.json");
    let (o, t) = run_limited(
        &[
            "run",
            "scenes/cornell_box.json",
            "--sensors",
            n.to_str().expect("utf-8"),
            "--time",
            "1",
            "-q",
            "-o",
            out.to_str().expect("utf-8"),
        ],
        Duration::from_secs(120),
    )
    .expect("ends");
    assert!(o.status.success(), "{}", text(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).expect("out")).expect("json");
    let rows = v["measurements"].as_array().expect("rows");
    assert_eq!(rows.len(), 1024 * 1024);
    let samples = rows[0]["samples"].as_u64().expect("samples");
    let time_s = v["time_s"].as_f64().expect("time");
    eprintln!("--time 1, 1024² camera: {samples} iterations, run {time_s:.2} s, command {t:?}");
    assert!(
        (1..=4).contains(&samples),
        "{samples} iterations in a 1 s budget"
    );
    assert_eq!(v["paths"].as_u64(), Some(samples * 1024 * 1024));
    if samples == 1 {
        assert_eq!(rows[0]["status"], "unconverged");
        assert!(rows[0]["std_error"].is_null());
        // Without an error bar the reason says so once: the degrees of
        // freedom of a σ that does not exist are not a second reason.
        let why = rows[0]["reason"].as_str().expect("reason");
        assert!(why.starts_with("fewer than two replicates"), "{why}");
        assert!(!why.contains("degrees of freedom"), "{why}");
    }
}

/// glTF files: an out-of-range POSITION accessor (a panic in gltf-json's
/// mesh.rs:151), a NORMAL accessor of the wrong type, asset version 1.0,
/// a negative KHR_materials_ior and exponential instancing each give a
/// clean error naming the file.
#[test]
fn gltf_errors_are_clean() {
    let base: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/cornell.gltf"))
            .expect("gltf"),
    )
    .expect("json");
    let mut cases: Vec<(serde_json::Value, &str)> = Vec::new();
    for bad in [99u64, 1e10 as u64] {
        let mut g = base.clone();
        g["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = bad.into();
        cases.push((g, "POSITION"));
    }
    let mut g = base.clone();
    let n = g["accessors"].as_array().map_or(0, Vec::len);
    g["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = n.into();
    cases.push((g, "POSITION"));
    // A NORMAL attribute that names the index accessor (SCALAR u16).
    let mut g = base.clone();
    let indices = g["meshes"][0]["primitives"][0]["indices"].clone();
    g["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = indices;
    cases.push((g, "NORMAL: accessors"));
    let mut g = base.clone();
    g["asset"]["version"] = "1.0".into();
    cases.push((g, "asset.version"));
    let mut g = base.clone();
    g["materials"][0]["extensions"] = serde_json::json!({ "KHR_materials_ior": { "ior": -1.0 } });
    cases.push((g, "KHR_materials_ior"));
    // 2^21 instances in 22 nodes: each node lists the next one twice.
    let mut g = base.clone();
    let mesh_node = serde_json::json!({ "mesh": 0 });
    let mut nodes = vec![mesh_node];
    for k in 1..=21 {
        nodes.push(serde_json::json!({ "children": [k - 1, k - 1] }));
    }
    g["nodes"] = nodes.into();
    g["scenes"] = serde_json::json!([ { "nodes": [21] } ]);
    g["scene"] = 0.into();
    cases.push((g, "mesh instances"));
    for (g, phrase) in cases {
        let dir = fresh_dir("gltf");
        std::fs::write(dir.join("x.gltf"), g.to_string()).expect("gltf");
        let scene = dir.join("scene.json");
        std::fs::write(
            &scene,
            r#"{ "shapes": [ { "name": "c", "type": "gltf", "file": "x.gltf" } ] }"#,
        )
        .expect("scene");
        let sensors = dir.join("s.json");
        std::fs::write(&sensors, PROBE).expect("sensors");
        let (s, n) = (scene.display().to_string(), sensors.display().to_string());
        let o = clean(
            &["run", &s, "--sensors", &n, "--spp", "4", "-q"],
            &["x.gltf"],
        );
        assert_eq!(o.status.code(), Some(2), "{phrase}");
        assert!(
            error_line(&o).contains(phrase),
            "{phrase}: {}",
            error_line(&o)
        );
    }
}

/// The memory estimate's per-bin row size covers an output row.
#[test]
fn the_memory_estimate_covers_an_output_row() {
    let row = std::mem::size_of::<radsense::output::Row>() as u64;
    assert!(row <= radsense::run::memory::ROW_BYTES, "{row}");
    // The diagnostics record per bin (u64 count, f64 maxima, u32 strategy
    // counts, f64 shares) and a thread's unit record (u64 tag, f64 total,
    // u64 count, f64 maxima, u16 counts, f64 shares).
    use radsense::run::diagnostics::{SHARE_STRIDE, TOP, TRACKED};
    let record = (8 + 8 * TOP + 4 * TRACKED + 8 * SHARE_STRIDE) as u64;
    assert!(record <= radsense::run::memory::RECORD_BYTES, "{record}");
    let unit = (8 + 8 + 8 + 8 * TOP + 2 * TRACKED + 8 * SHARE_STRIDE) as u64;
    assert!(unit <= radsense::run::memory::UNIT_RECORD_BYTES, "{unit}");
}

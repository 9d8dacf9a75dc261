//! Radiosity through the command line: `viewfactors` writes JSON and CSV
//! that read back, `run --estimator radiosity` writes the measurement
//! vector, and bad input is refused with the file and field.

use crate::radiosity::P;
use crate::support::run::{fresh_dir, radsense};
use radsense::radiosity::{self, viewfactors, Options};
use radsense::scene::load_files;
use std::path::Path;

/// A file `name` in a fresh temporary directory.
fn tmp(name: &str) -> std::path::PathBuf {
    fresh_dir("radiosity").join(name)
}

/// `viewfactors` writes the JSON of docs/formats.md and the CSV matrix, and both
/// read back to the same matrix, which the patch-level solver accepts
/// (the furnace: B = π L_e/(1 − ρ) from the read-back matrix).
#[test]
fn viewfactors_command_writes_json_and_csv_that_read_back() {
    let (j, c) = (tmp("f.json"), tmp("f.csv"));
    for out in [&j, &c] {
        let o = radsense(&[
            "viewfactors",
            "scenes/analytic/furnace_05.json",
            "-o",
            out.to_str().expect("utf-8"),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let text = std::fs::read_to_string(&j).expect("json");
    let v: serde_json::Value = serde_json::from_str(&text).expect("json");
    let keys: Vec<&str> = v
        .as_object()
        .expect("object")
        .keys()
        .map(|k| k.as_str())
        .collect();
    assert_eq!(keys.len(), 6, "{keys:?}");
    for k in [
        "names",
        "areas",
        "matrix",
        "error",
        "reciprocity_error",
        "closure",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert_eq!(v["names"][0], "floor");
    let a = viewfactors::read(&text, "f.json").expect("json back");
    let csv = std::fs::read_to_string(&c).expect("csv");
    assert!(
        csv.starts_with(",floor,ceiling,west,east,south,north\nfloor,"),
        "{csv}"
    );
    let b = viewfactors::read(&csv, "f.csv").expect("csv back");
    assert_eq!(a.names, b.names);
    for (ra, rb) in a.matrix.iter().zip(&b.matrix) {
        for (x, y) in ra.iter().zip(rb) {
            assert!((x - y).abs() <= 1e-15 * x.abs().max(1e-300), "{x} {y}");
        }
    }
    let e = std::f64::consts::PI;
    let bsol = viewfactors::solve_matrix(&b, &[0.5; 6], &[e; 6]).expect("solve");
    for x in bsol {
        assert!((x - 2.0 * e).abs() < 1e-12, "{x}");
    }
    // Patch bins and a bad CSV.
    let o = radsense(&[
        "viewfactors",
        "scenes/analytic/furnace_05.json",
        "--sensors",
        "sensors/analytic/furnace_05.json",
    ]);
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    assert_eq!(
        v["names"],
        serde_json::json!(["floor[0]", "floor[1]", "floor[2]", "floor[3]"])
    );
    let err = viewfactors::read(",a,b\na,1,x\nb,0,1\n", "bad.csv").expect_err("bad");
    assert!(
        err.to_string().contains("bad.csv") && err.to_string().contains("row 2"),
        "{err}"
    );
}

/// `run --estimator radiosity`: the measurement vector with std_error
/// null and a discretization_error, in JSON and CSV.
#[test]
fn radiosity_run_writes_the_measurement_vector() {
    let j = tmp("r.json");
    let o = radsense(&[
        "run",
        "scenes/analytic/parallel_squares.json",
        "--sensors",
        "sensors/analytic/parallel_squares.json",
        "--estimator",
        "radiosity",
        "-q",
        "-o",
        j.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&j).expect("out")).expect("json");
    assert_eq!(v["settings"]["estimator"], "radiosity");
    let m = &v["measurements"][0];
    assert!(m["std_error"].is_null(), "{m}");
    assert_eq!(m["status"], "ok");
    let (value, d) = (
        m["value"].as_f64().expect("value"),
        m["discretization_error"].as_f64().expect("d"),
    );
    assert!(
        (value - 0.6277684243304007).abs() < 1e-9 && d < 1e-9,
        "{value} {d}"
    );
    assert!(v["notes"][0]
        .as_str()
        .expect("note")
        .contains("not a standard error"));
    let o = radsense(&[
        "run",
        "scenes/analytic/parallel_squares.json",
        "--sensors",
        "sensors/analytic/parallel_squares.json",
        "--estimator",
        "radiosity",
        "--format",
        "csv",
    ]);
    let csv = String::from_utf8_lossy(&o.stdout).into_owned();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("sensor,bin,value,std_error,unit,samples,status,reason,discretization_error")
    );
    let row: Vec<&str> = lines.next().expect("row").split(',').collect();
    assert_eq!(row.len(), 9, "{row:?}");
    assert_eq!(row[7], "", "no reason: the row is ok");
    assert_eq!(row[3], "");
    assert_eq!(row[6], "ok");
}

/// Bad input: clear errors naming the file and the field, exit 2, no
/// output file; never a panic.
#[test]
fn radiosity_bad_input() {
    let out = tmp("never.json");
    let cases: [(&[&str], &[&str]); 5] = [
        // Non-diffuse materials: the shapes are named.
        (
            &[
                "run",
                "scenes/analytic/mirror.json",
                "--sensors",
                "sensors/analytic/mirror.json",
            ],
            &[
                "mirror.json",
                "shapes[].material",
                "not diffuse",
                "\"mirror\"",
            ],
        ),
        // A camera, probes or a meter inside a sphere (glass sphere: its
        // material is named first).
        (
            &[
                "run",
                "scenes/analytic/glass_sphere.json",
                "--sensors",
                "sensors/analytic/glass_sphere.json",
            ],
            &["glass_sphere.json", "dielectric"],
        ),
        (
            &[
                "run",
                "scenes/default.json",
                "--sensors",
                "sensors/default.json",
                "--max-element",
                "0",
            ],
            &["--max-element", "positive"],
        ),
        // Too fine a mesh: refused before any memory is spent.
        (
            &[
                "run",
                "scenes/default.json",
                "--sensors",
                "sensors/default.json",
                "--max-element",
                "0.001",
            ],
            &["--max-element", "GB", "larger --max-element"],
        ),
        (
            &[
                "viewfactors",
                "scenes/default.json",
                "--sensors",
                "sensors/analytic/disk_probe.json",
            ],
            &["disk_probe.json"],
        ),
    ];
    for (args, want) in cases {
        let mut a: Vec<&str> = args.to_vec();
        if a[0] == "run" {
            a.extend([
                "--estimator",
                "radiosity",
                "-o",
                out.to_str().expect("utf-8"),
            ]);
        }
        let o = radsense(&a);
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert_eq!(o.status.code(), Some(2), "{a:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        for w in want {
            assert!(err.contains(w), "{a:?}: missing {w:?} in {err}");
        }
        assert!(!out.exists());
    }
    // The dense solver refuses a system beyond the memory limit and names
    // the iterative option.
    let room = load_files(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/default.json"),
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("sensors/default.json"),
    )
    .expect("room");
    let o = Options {
        method: radiosity::Method::Dense,
        memory_limit: 5_000_000,
        ..Options::default()
    };
    let msg = radiosity::run(&room, &P, &o)
        .expect_err("refused")
        .to_string();
    assert!(
        msg.contains("--solver iterative") && msg.contains("GB"),
        "{msg}"
    );
}

/// `--estimator auto` names radiosity where every surface is diffuse (the
/// parallel squares) and not where one is not (the glass slab).
#[test]
fn auto_names_radiosity_where_it_applies() {
    let notes = |scene: &str, sensors: &str| -> Vec<String> {
        let o = crate::support::run::radsense(&[
            "run",
            scene,
            "--sensors",
            sensors,
            "--estimator",
            "auto",
            "--spp",
            "256",
            "--format",
            "json",
            "-q",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
        v["notes"]
            .as_array()
            .expect("notes")
            .iter()
            .map(|n| n.as_str().expect("text").to_string())
            .collect()
    };
    let says = |n: &[String]| {
        n.iter()
            .any(|t| t.contains("--estimator radiosity also applies"))
    };
    assert!(says(&notes(
        "scenes/parallel_squares.json",
        "sensors/parallel_squares.json"
    )));
    assert!(!says(&notes(
        "scenes/analytic/slab.json",
        "sensors/analytic/slab.json"
    )));
}

/// A spectral scene under `--estimator radiosity`: one solve per band on
/// shared form factors, the channels of every response, each within 2d
/// (+ 1e-9 relative) of the exact value of exact.json's spectral furnace
/// (two bands and a luminance), with `channel`, `discretization_error`
/// and status `ok` on every row and the bands' note; CSV carries both
/// columns.
#[test]
fn spectral_radiosity_gives_every_channel() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let cases = radsense::validate::load_cases(root).expect("cases");
    let case = cases
        .iter()
        .find(|c| c.name == "spectral_furnace")
        .expect("spectral_furnace");
    // The spectral furnace by radiosity, written to `name`.
    let solve = |name: &str| {
        let out = tmp(name);
        let o = radsense(&[
            "run",
            "scenes/analytic/spectral_furnace.json",
            "--sensors",
            "sensors/analytic/spectral_furnace.json",
            "--estimator",
            "radiosity",
            "-q",
            "-o",
            out.to_str().expect("utf-8"),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read_to_string(&out).expect("out")
    };
    let v: serde_json::Value = serde_json::from_str(&solve("spectral.json")).expect("json");
    let rows = v["measurements"].as_array().expect("rows");
    assert!(rows
        .iter()
        .all(|m| m["status"] == "ok" && m["std_error"].is_null()));
    for e in &case.exact {
        let m = rows
            .iter()
            .find(|m| {
                m["sensor"] == e.sensor.as_str()
                    && m["bin"] == e.bin
                    && m["channel"].as_str() == e.channel.as_deref()
            })
            .unwrap_or_else(|| panic!("no row for {} {:?}", e.sensor, e.channel));
        let (value, d) = (
            m["value"].as_f64().expect("value"),
            m["discretization_error"].as_f64().expect("d"),
        );
        assert!(
            (value - e.value).abs() <= 2.0 * d + 1e-9 * e.value.abs(),
            "{} {:?}: {value} vs {} (d {d})",
            e.sensor,
            e.channel,
            e.value
        );
        assert_eq!(m["unit"], e.unit.as_str());
    }
    let notes = v["notes"].as_array().expect("notes");
    assert!(notes.iter().any(|n| n
        .as_str()
        .is_some_and(|n| n.starts_with("spectral scene: 2 bands"))));
    let csv = solve("spectral.csv");
    assert_eq!(
        csv.lines().next(),
        Some("sensor,bin,channel,value,std_error,unit,samples,status,reason,discretization_error")
    );
    assert_eq!(csv.lines().count(), rows.len() + 1);
}

/// A patch in a thin gap says so in every output: the four ceiling cells
/// behind the Cornell room's lamp (1 mm under the ceiling) are
/// `unconverged` with the thin-gap reason in JSON and in the table, with
/// a summary line; every other measurement is `ok`.
#[test]
fn patches_in_a_thin_gap_are_flagged_in_every_output() {
    let j = tmp("gap.json");
    let scene = [
        "run",
        "scenes/cornell_box.json",
        "--sensors",
        "sensors/cornell_walls.json",
    ];
    let o = radsense(
        &[
            &scene[..],
            &["--estimator", "radiosity", "-o", j.to_str().expect("utf-8")],
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("4 of 324 measurements unconverged"));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&j).expect("json")).expect("json");
    let m = v["measurements"].as_array().expect("rows");
    let flagged: Vec<String> = m
        .iter()
        .filter(|r| r["status"] != "ok")
        .map(|r| {
            assert_eq!(r["status"], "unconverged");
            assert!(
                r["reason"].as_str().expect("reason").contains("thin gap"),
                "{r}"
            );
            format!("{}[{}]", r["sensor"].as_str().expect("name"), r["bin"])
        })
        .collect();
    assert_eq!(
        flagged,
        ["ceiling[27]", "ceiling[28]", "ceiling[35]", "ceiling[36]"]
    );
    let t = radsense(&[&scene[..], &["--estimator", "radiosity"]].concat());
    let table = String::from_utf8_lossy(&t.stdout);
    assert_eq!(
        table
            .matches("UNCONVERGED: radiosity: another surface")
            .count(),
        4
    );
    assert!(table.contains(
        "4 of 324 measurements unconverged (radiosity cannot vouch for the value): 4 in a thin gap"
    ));
}

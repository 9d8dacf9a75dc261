//! The command line as a user meets it: the default run, output files and
//! formats, and clear errors with exit code 2 for bad input.

use crate::support::run::{csv_fields, radsense, text};
use std::path::PathBuf;
use std::process::Command;

/// A fresh directory per call: tests run in parallel.
fn tmp(name: &str) -> PathBuf {
    static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("radsense-cli-{}-{k}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp dir");
    dir.join(name)
}

#[test]
fn default_run_prints_the_measurement_vector() {
    let o = radsense(&["run", "--spp", "64"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    for name in ["floor", "probes", "meter", "W m^-2", "W m^-2 sr^-1"] {
        assert!(out.contains(name), "missing {name} in\n{out}");
    }
    // 16 floor patches + 2 probes + 1 meter.
    assert_eq!(
        out.lines()
            .filter(|l| l.ends_with(" 64") || l.contains(" 64  UNCONVERGED"))
            .count(),
        19,
        "{out}"
    );
}

#[test]
fn json_output_follows_the_contract() {
    let path = tmp("out.json");
    let o = radsense(&[
        "run",
        "scenes/parallel_squares.json",
        "--sensors",
        "sensors/parallel_squares.json",
        "--spp",
        "4096",
        "-o",
        path.to_str().expect("utf-8"),
        "-q",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).expect("written")).expect("json");
    assert!(v["radsense"].is_string());
    assert_eq!(v["scene"], "scenes/parallel_squares.json");
    assert_eq!(v["settings"]["estimator"], "bdpt");
    assert_eq!(v["settings"]["spp"], 4096);
    assert_eq!(v["settings"]["seed"], 1);
    assert!(v["time_s"].as_f64().is_some() && v["paths"].as_u64() == Some(4096));
    let m = &v["measurements"][0];
    assert_eq!(m["sensor"], "receiver");
    assert_eq!(m["bin"], 0);
    assert_eq!(m["unit"], "W m^-2");
    assert_eq!(m["samples"], 4096);
    assert_eq!(m["status"], "ok");
    assert!(m.get("reason").is_none(), "{m}");
    let (value, err) = (
        m["value"].as_f64().expect("value"),
        m["std_error"].as_f64().expect("σ"),
    );
    assert!(
        err > 0.0 && (value - 0.6277684).abs() < 5.0 * err,
        "{value} ± {err}"
    );
    assert!(crate::support::run::temporaries(path.parent().expect("dir")).is_empty());
}

/// An output that cannot be written is an error naming the file, found
/// before the run (exit 2), and nothing is left behind.
#[test]
fn unwritable_output_is_an_error() {
    let dir = tmp("no-such-dir");
    let _ = std::fs::remove_dir_all(&dir);
    let path = dir.join("out.json");
    let o = radsense(&[
        "run",
        "--spp",
        "8",
        "-q",
        "-o",
        path.to_str().expect("utf-8"),
    ]);
    // Found before the run (bad options, exit 2), not after the work.
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert!(
        err.contains("out.json") && err.contains("cannot write -o there"),
        "{err}"
    );
    assert!(!path.exists());
}

/// Standard output that cannot be written (a full disk behind a
/// redirection: Linux's /dev/full) is an error, not a silently truncated
/// table; a reader closing the pipe early is not.
#[cfg(target_os = "linux")]
#[test]
fn unwritable_standard_output_is_an_error() {
    let full = std::fs::OpenOptions::new().write(true).open("/dev/full");
    let Ok(full) = full else {
        eprintln!("no /dev/full here: skipped");
        return;
    };
    let o = Command::new(env!("CARGO_BIN_EXE_radsense"))
        .args(["run", "--spp", "8"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(full)
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o.stderr).contains("cannot write to standard output"),
        "{}",
        text(&o.stderr)
    );
}

#[test]
fn csv_output_has_a_header_and_one_row_per_bin() {
    let o = radsense(&["run", "--spp", "32", "--format", "csv"]);
    assert!(o.status.success());
    let out = text(&o.stdout);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(
        lines[0],
        "sensor,bin,value,std_error,unit,samples,status,reason"
    );
    assert_eq!(lines.len(), 20);
    assert!(lines[1].starts_with("floor,0,") && lines[1].ends_with(",32,ok,"));
}

/// `-o` to a `.csv` file writes CSV (what a user naming it expects),
/// any other name JSON, and `--format` overrides the name.
#[test]
fn the_output_name_chooses_csv_unless_format_says_otherwise() {
    let header = "sensor,bin,value,std_error,unit,samples,status,reason";
    for (name, format, csv) in [
        ("out.csv", None, true),
        ("OUT.CSV", None, true),
        ("out.json", None, false),
        ("out", None, false),
        ("out.csv", Some("json"), false),
        ("out.json", Some("csv"), true),
    ] {
        let path = tmp(name);
        let p = path.to_str().expect("utf-8");
        let mut args = vec!["run", "--spp", "4", "-q", "-o", p];
        if let Some(f) = format {
            args.extend(["--format", f]);
        }
        let o = radsense(&args);
        assert!(o.status.success(), "{}", text(&o.stderr));
        let written = std::fs::read_to_string(&path).expect("written");
        if csv {
            assert_eq!(written.lines().next(), Some(header), "{name} {format:?}");
        } else {
            let v: serde_json::Value = serde_json::from_str(&written).expect("JSON");
            assert_eq!(v["measurements"].as_array().map(Vec::len), Some(19));
        }
    }
}

/// The CSV rows say exactly what the JSON measurements say, field by
/// field (every CSV column is a key of the JSON rows; numbers equal to
/// the last bit), for a run with a sensor whose name holds a comma and a
/// quote (quoted in the CSV) and an unreachable row (empty fields, never
/// 0 ± 0).
#[test]
fn csv_rows_equal_the_json_measurements() {
    let sensors = tmp("csv.json");
    std::fs::write(
        &sensors,
        r#"{"sensors":[
          {"name":"floor, \"north\" half","type":"patches","on":"floor","grid":[2,1]},
          {"name":"ideal","type":"radiance_meter","position":[0,0,1],"direction":[0,0,-1]},
          {"name":"wide","type":"radiance_meter","position":[0,0,1],"direction":[0,0,-1],"half_angle_deg":30}]}"#,
    )
    .expect("write");
    let run = |format: &str| {
        let o = radsense(&[
            "run",
            "scenes/default.json",
            "--sensors",
            sensors.to_str().expect("utf-8"),
            "--estimator",
            "light",
            "--spp",
            "64",
            "--format",
            format,
        ]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        text(&o.stdout)
    };
    let (csv, json) = (run("csv"), run("json"));
    let v: serde_json::Value = serde_json::from_str(&json).expect("json");
    let rows = v["measurements"].as_array().expect("rows");
    let mut lines = csv.lines();
    let header = csv_fields(lines.next().expect("header"));
    assert_eq!(
        &header[..7],
        [
            "sensor",
            "bin",
            "value",
            "std_error",
            "unit",
            "samples",
            "status"
        ]
    );
    let lines: Vec<&str> = lines.collect();
    assert_eq!(lines.len(), rows.len());
    assert_eq!(rows.len(), 4);
    let mut unreachable = 0;
    for (line, row) in lines.iter().zip(rows) {
        let fields = csv_fields(line);
        assert_eq!(fields.len(), header.len(), "{line}");
        for (name, field) in header.iter().zip(&fields) {
            let j = &row[name.as_str()];
            match j {
                serde_json::Value::Null => assert_eq!(field, "", "{name} of {row}"),
                serde_json::Value::Number(n) => {
                    let parsed: f64 = field
                        .parse()
                        .unwrap_or_else(|_| panic!("{name}: {field:?}"));
                    let x = n.as_f64().expect("number");
                    assert_eq!(
                        parsed.to_bits(),
                        x.to_bits(),
                        "{name}: CSV {field} vs JSON {x}"
                    );
                }
                serde_json::Value::String(s) => assert_eq!(field, s, "{name}"),
                other => panic!("{name}: unexpected JSON {other}"),
            }
        }
        if row["status"] == "unreachable" {
            unreachable += 1;
            assert!(row["value"].is_null());
        }
    }
    assert_eq!(rows[0]["sensor"], "floor, \"north\" half");
    assert!(
        lines[0].starts_with("\"floor, \"\"north\"\" half\","),
        "{}",
        lines[0]
    );
    assert_eq!(unreachable, 1, "the ideal meter under light tracing");
}

#[test]
fn unreachable_measurements_are_said_not_zeroed() {
    let sensors = tmp("ideal.json");
    std::fs::write(
        &sensors,
        r#"{"sensors":[{"name":"ideal","type":"radiance_meter","position":[0,0,1],"direction":[0,0,-1]}]}"#,
    )
    .expect("write");
    let o = radsense(&[
        "run",
        "scenes/default.json",
        "--sensors",
        sensors.to_str().expect("utf-8"),
        "--estimator",
        "light",
        "--spp",
        "16",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    let m = &v["measurements"][0];
    assert_eq!(m["status"], "unreachable");
    assert!(m["value"].is_null() && m["std_error"].is_null());
    assert!(m["reason"].as_str().is_some_and(|r| !r.is_empty()), "{m}");
    assert!(v["notes"].as_array().is_some_and(|n| !n.is_empty()));
    let table = radsense(&[
        "run",
        "scenes/default.json",
        "--sensors",
        sensors.to_str().expect("utf-8"),
        "--estimator",
        "light",
        "--spp",
        "16",
    ]);
    assert!(text(&table.stdout).contains("UNREACHABLE"));
}

#[test]
fn truncation_is_reported_as_biased() {
    let o = radsense(&["run", "--spp", "16", "--max-depth", "2", "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    assert_eq!(v["settings"]["biased"], true);
    assert!(v["notes"][0].as_str().is_some_and(|n| n.contains("biased")));
}

/// Bad input: exit code 2, one line on stderr naming the file and field,
/// no output file.
fn rejects(scene: &str, sensors: &str, expect: &[&str]) {
    let sp = tmp("bad_scene.json");
    let np = tmp("bad_sensors.json");
    std::fs::write(&sp, scene).expect("write");
    std::fs::write(&np, sensors).expect("write");
    let out = tmp("never.json");
    let _ = std::fs::remove_file(&out);
    let o = radsense(&[
        "run",
        sp.to_str().expect("utf-8"),
        "--sensors",
        np.to_str().expect("utf-8"),
        "--spp",
        "4",
        "-o",
        out.to_str().expect("utf-8"),
    ]);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    assert!(!err.contains("panicked"), "{err}");
    for e in expect {
        assert!(err.contains(e), "expected {e:?} in {err:?}");
    }
    assert!(!out.exists(), "no output file on error");
}

const GOOD_SCENE: &str = r#"{"materials":{"m":{"type":"diffuse","reflectance":0.5}},"shapes":[{"name":"floor","type":"rectangle","center":[0,0,0],"u":[1,0,0],"v":[0,1,0],"material":"m"}],"lights":[{"type":"point","position":[0,0,1],"intensity":1}]}"#;
const GOOD_SENSORS: &str = r#"{"sensors":[{"name":"p","type":"patches","on":"floor"}]}"#;

#[test]
fn good_files_run() {
    let sp = tmp("good_scene.json");
    let np = tmp("good_sensors.json");
    std::fs::write(&sp, GOOD_SCENE).expect("write");
    std::fs::write(&np, GOOD_SENSORS).expect("write");
    let o = radsense(&[
        "run",
        sp.to_str().expect("utf-8"),
        "--sensors",
        np.to_str().expect("utf-8"),
        "--spp",
        "8",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
}

#[test]
fn malformed_json() {
    rejects(
        "{\"shapes\": [",
        GOOD_SENSORS,
        &["bad_scene.json", "malformed JSON", "line 1"],
    );
}

#[test]
fn unknown_material() {
    rejects(
        &GOOD_SCENE.replace("\"material\":\"m\"", "\"material\":\"nope\""),
        GOOD_SENSORS,
        &["bad_scene.json", "shapes[0].material", "nope"],
    );
}

#[test]
fn patch_on_a_missing_shape() {
    rejects(
        GOOD_SCENE,
        &GOOD_SENSORS.replace("floor", "flor"),
        &["bad_sensors.json", "sensors[0].on", "flor"],
    );
}

#[test]
fn zero_area_rectangle() {
    rejects(
        &GOOD_SCENE.replace("\"v\":[0,1,0]", "\"v\":[2,0,0]"),
        GOOD_SENSORS,
        &["shapes[0]", "zero-area"],
    );
}

#[test]
fn negative_radiance() {
    let scene = GOOD_SCENE.replace(
        "\"material\":\"m\"}",
        "\"material\":\"m\",\"emission\":{\"radiance\":-1}}",
    );
    rejects(
        &scene,
        GOOD_SENSORS,
        &["shapes[0].emission.radiance", "negative"],
    );
}

#[test]
fn reflectance_above_one() {
    rejects(
        &GOOD_SCENE.replace("0.5", "1.5"),
        GOOD_SENSORS,
        &["materials", "reflectance"],
    );
}

#[test]
fn overflowing_number() {
    rejects(
        &GOOD_SCENE.replace("\"intensity\":1", "\"intensity\":1e999"),
        GOOD_SENSORS,
        &["bad_scene.json"],
    );
}

#[test]
fn zero_grid() {
    rejects(
        GOOD_SCENE,
        &GOOD_SENSORS.replace("\"on\":\"floor\"", "\"on\":\"floor\",\"grid\":[0,4]"),
        &["sensors[0].grid"],
    );
}

#[test]
fn missing_file() {
    let o = radsense(&[
        "run",
        "scenes/does_not_exist.json",
        "--sensors",
        "sensors/default.json",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("does_not_exist.json"));
}

#[test]
fn bad_options() {
    for args in [
        vec!["run", "--estimator", "magic"],
        vec!["run", "--spp", "0"],
        vec!["run", "--rel-error", "-1"],
        vec!["run", "--threads", "0"],
        vec!["run", "scenes/default.json"],
        vec!["run", "--strategy", "1"],
    ] {
        let o = radsense(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o.stderr));
        assert!(!text(&o.stderr).contains("panicked"));
    }
}

/// The camera benchmark checks its arguments before running anything.
#[test]
fn camera_benchmark_rejects_bad_arguments() {
    for (args, name) in [
        (&["bench", "--camera", "--seconds=0"][..], "--seconds"),
        (&["bench", "--camera", "--seconds=nan"][..], "--seconds"),
        (
            &["bench", "--camera", "--resolution", "0"][..],
            "--resolution",
        ),
        (
            &["bench", "--camera", "--reference-spp", "0"][..],
            "--reference-spp",
        ),
    ] {
        let o = radsense(args);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(name), "{args:?}: {err}");
        assert!(!text(&o.stdout).contains("samples/s"), "{args:?} ran");
    }
}

/// `validate` and `bench` stop quietly when the reader of their output
/// goes away (`radsense validate | head -1`): exit 0, no panic; they wrote
/// with `println!`, which panics on a closed pipe.
#[test]
fn validate_and_bench_stop_quietly_on_a_closed_pipe() {
    use std::io::{BufRead, BufReader};
    use std::process::Stdio;
    for args in [
        vec!["validate", "--scale", "0.01"],
        vec!["bench", "--spp", "20000"],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_radsense"))
            .args(&args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("runs");
        let mut first = String::new();
        BufReader::new(child.stdout.take().expect("stdout"))
            .read_line(&mut first)
            .expect("one line");
        assert!(!first.is_empty(), "{args:?}: no output");
        // The reader is gone: the pipe is closed.
        let o = child.wait_with_output().expect("exits");
        let err = text(&o.stderr);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(!err.contains("standard output"), "{args:?}: {err}");
        // validate at a hundredth of its budget may fail checks (exit 1);
        // bench has nothing to fail.
        let ok = if args[0] == "bench" {
            vec![0]
        } else {
            vec![0, 1]
        };
        assert!(
            o.status.code().is_some_and(|c| ok.contains(&c)),
            "{args:?}: {:?} {err}",
            o.status
        );
    }
}

/// The three writers give every row the same reason: JSON, CSV (quoted
/// where it has a comma) and the table, for the default scene at one
/// iteration (no error bar anywhere) and at 4 (an error bar of 3 degrees
/// of freedom, which is a reason). Without an error bar the reason says
/// so once, not a second time as degrees of freedom.
#[test]
fn json_csv_and_table_give_the_same_reasons() {
    for spp in ["1", "4"] {
        let out = |format: &str| {
            let o = radsense(&["run", "--spp", spp, "--format", format]);
            assert!(o.status.success(), "{}", text(&o.stderr));
            text(&o.stdout)
        };
        let v: serde_json::Value = serde_json::from_str(&out("json")).expect("json");
        let rows = v["measurements"].as_array().expect("rows");
        let json: Vec<String> = rows
            .iter()
            .map(|m| m["reason"].as_str().unwrap_or_default().to_string())
            .collect();
        let csv = out("csv");
        let head = csv_fields(csv.lines().next().expect("header"));
        let col = head.iter().position(|h| h == "reason").expect("reason");
        let from_csv: Vec<String> = csv
            .lines()
            .skip(1)
            .map(|l| csv_fields(l)[col].clone())
            .collect();
        assert_eq!(from_csv, json, "--spp {spp}: CSV reasons");
        let table = out("table");
        let from_table: Vec<String> = table
            .lines()
            .skip(2)
            .take(rows.len())
            .map(|l| {
                l.split_once("  UNCONVERGED: ")
                    .map_or("", |(_, why)| why)
                    .to_string()
            })
            .collect();
        assert_eq!(from_table, json, "--spp {spp}: table reasons");
        for (m, why) in rows.iter().zip(&json) {
            if m["std_error"].is_null() {
                assert!(why.starts_with("fewer than two replicates"), "{m}");
                assert!(!why.contains("degrees of freedom"), "{m}");
            }
        }
        if spp == "1" {
            assert!(rows.iter().all(|m| m["std_error"].is_null()));
        } else {
            assert!(json.iter().all(|w| w.contains("3 degrees of freedom")));
        }
    }
}

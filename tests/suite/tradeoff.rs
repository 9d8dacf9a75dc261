//! `radsense tradeoff` and `--estimator auto` from the command line: the
//! CSV with the contract's header, one SVG per sensor drawn by plotters,
//! bad input named; the `auto` array with an efficiency per candidate.

use crate::support::run::{fresh_dir, radsense};

/// A file `name` in a fresh temporary directory.
fn tmp(name: &str) -> std::path::PathBuf {
    fresh_dir("tradeoff").join(name)
}

#[test]
fn tradeoff_writes_the_csv_and_one_plot_per_sensor() {
    let dir = tmp("out");
    let o = radsense(&[
        "tradeoff",
        "scenes/parallel_squares.json",
        "--sensors",
        "sensors/parallel_squares.json",
        "--time",
        "0.02",
        "--estimators",
        "path,light",
        "-q",
        "-o",
        dir.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.join("tradeoff.csv")).expect("csv");
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("estimator,mis,sampler,spp,time_s,sensor,rel_error,rel_std_error,efficiency")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // path and light, two heuristics, two samplers, at least one budget each.
    for e in ["path", "light"] {
        for m in ["balance", "power"] {
            for s in ["sobol", "independent"] {
                assert!(
                    rows.iter().any(|r| r[0] == e && r[1] == m && r[2] == s),
                    "{e} {m} {s}"
                );
            }
        }
    }
    for r in &rows {
        assert_eq!(r.len(), 9);
        assert_eq!(r[5], "receiver");
        for x in [r[4], r[6], r[7], r[8]] {
            let v: f64 = x.parse().expect("number");
            assert!(v.is_finite() && v >= 0.0, "{r:?}");
        }
    }
    let svg = std::fs::read_to_string(dir.join("receiver.svg")).expect("svg");
    assert!(svg.starts_with("<svg") && svg.contains("path/balance/sobol"));
    let summary = String::from_utf8_lossy(&o.stdout);
    assert!(
        summary.contains("Reference: a run of") && summary.contains("to 1e-4"),
        "{summary}"
    );
}

/// A spectral scene: every configuration runs all bands and is measured
/// on the channels, here against the exact values of the two-band furnace
/// (scenes/analytic/exact.json) given as a reference file with channels.
/// At each configuration's largest budget the RMS relative error is
/// within 4 times the RMS relative σ the runs report.
#[test]
fn tradeoff_measures_a_spectral_scene_on_its_channels() {
    let dir = tmp("spectral");
    let exact: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/analytic/exact.json"),
        )
        .expect("exact.json"),
    )
    .expect("json");
    let case = exact["cases"]
        .as_array()
        .expect("cases")
        .iter()
        .find(|c| c["name"] == "spectral_furnace")
        .expect("case");
    let reference = serde_json::json!({ "measurements": case["exact"] });
    let rpath = tmp("spectral-reference.json");
    std::fs::write(&rpath, reference.to_string()).expect("reference");
    let o = radsense(&[
        "tradeoff",
        "scenes/analytic/spectral_furnace.json",
        "--sensors",
        "sensors/analytic/spectral_furnace.json",
        "--reference",
        rpath.to_str().expect("utf-8"),
        "--time",
        "0.05",
        "--estimators",
        "bdpt,path",
        "-q",
        "-o",
        dir.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.join("tradeoff.csv")).expect("csv");
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    for sensor in ["meter", "probe", "luminance"] {
        assert!(dir.join(format!("{sensor}.svg")).exists(), "{sensor}.svg");
        for e in ["bdpt", "path"] {
            for m in ["balance", "power"] {
                for sm in ["sobol", "independent"] {
                    let last = rows
                        .iter()
                        .filter(|r| r[0] == e && r[1] == m && r[2] == sm && r[5] == sensor)
                        .max_by_key(|r| r[3].parse::<u64>().expect("spp"))
                        .unwrap_or_else(|| panic!("{sensor} {e} {m} {sm}: no row"));
                    let (err, sigma): (f64, f64) = (
                        last[6].parse().expect("rel_error"),
                        last[7].parse().expect("rel_std_error"),
                    );
                    assert!(
                        sigma > 0.0 && err <= 4.0 * sigma,
                        "{sensor} {e}/{m}/{sm} at {} spp: rel. error {err} against σ {sigma}",
                        last[3]
                    );
                }
            }
        }
    }
}

#[test]
fn tradeoff_names_bad_input() {
    let dir = tmp("bad");
    let d = dir.to_str().expect("utf-8");
    let o = radsense(&[
        "tradeoff",
        "scenes/parallel_squares.json",
        "--sensors",
        "sensors/parallel_squares.json",
        "--estimators",
        "bdpt,photon",
        "-o",
        d,
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--estimators"));
    let bad = tmp("ref.json");
    std::fs::write(
        &bad,
        r#"{"measurements": [{"sensor": "receiver", "bin": 0, "value": "x"}]}"#,
    )
    .expect("write");
    let o = radsense(&[
        "tradeoff",
        "scenes/parallel_squares.json",
        "--sensors",
        "sensors/parallel_squares.json",
        "--reference",
        bad.to_str().expect("utf-8"),
        "-o",
        d,
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("ref.json") && err.contains("measurements[0].value"),
        "{err}"
    );
    assert!(!err.contains("panicked"));
}

#[test]
fn auto_reports_the_choice_and_the_efficiencies() {
    let o = radsense(&[
        "run",
        "scenes/parallel_squares.json",
        "--sensors",
        "sensors/parallel_squares.json",
        "--estimator",
        "auto",
        "--spp",
        "512",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    assert_eq!(v["settings"]["estimator"], "auto");
    let auto = v["auto"].as_array().expect("auto array");
    assert_eq!(auto.len(), 1);
    assert_eq!(auto[0]["sensor"], "receiver");
    let chosen = auto[0]["estimator"].as_str().expect("name");
    assert!(["bdpt", "path", "light"].contains(&chosen));
    for e in ["bdpt", "path", "light"] {
        assert!(
            auto[0]["efficiency"][e].as_f64().expect("number") > 0.0,
            "{e}"
        );
    }
    let m = &v["measurements"][0];
    assert_eq!(m["status"], "ok", "{m}");
    let exact = 0.6277684243304007;
    let (x, s) = (
        m["value"].as_f64().expect("v"),
        m["std_error"].as_f64().expect("s"),
    );
    assert!(
        (x - exact).abs() <= 4.0 * s && (x - exact).abs() < 3e-2 * exact,
        "{x} ± {s}"
    );
}

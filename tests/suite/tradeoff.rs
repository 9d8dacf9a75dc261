//! `radsense tradeoff` and `--estimator auto` from the command line: the
//! CSV with the contract's header, one SVG per sensor drawn by plotters,
//! bad input named; the `auto` array with an efficiency per candidate.

use std::process::Command;

fn radsense(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_radsense"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("runs")
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("radsense-tradeoff-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("tmp");
    d.join(name)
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

//! The stopping rules (docs/physics.md, "Stopping rules"), tested for what
//! they promise rather than for termination: `--rel-error` stops at the
//! first round that reaches the target (not one round early, not later),
//! with or without `--abs-error`; its bias on a skewed case, measured over
//! seeds, stays inside a stated bound; a bin whose value is exactly 0 lets
//! the run stop and stays flagged; `--time` ends between 0.3 T and 1.2 T
//! after more than one round, and a rerun with `--spp` equal to the
//! iterations it did gives the same bits.

use radsense::estimator::{Estimator, Heuristic, Strategies};
use radsense::load_texts;
use radsense::math::sampler::SamplerKind;
use radsense::run::{
    run, run_observed, trust, GroupResult, Settings, Stop, MIN_ITERATIONS_FOR_ERROR_RULE,
};
use radsense::scene::Scene;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn file(rel: &str) -> String {
    std::fs::read_to_string(root().join(rel)).expect("repository file")
}

fn settings(strategies: Strategies, seed: u64, stop: Stop) -> Settings {
    Settings {
        estimator: Estimator {
            strategies,
            heuristic: Heuristic::Balance,
            max_depth: None,
            only: None,
        },
        seed,
        stop,
        sampler: SamplerKind::Sobol,
    }
}

/// Whether a group meets the `--rel-error` rule as the docs state it:
/// at least 64 iterations and every replicate filled, every measurement
/// with σ ≤ E·|value| + A and no flag other than "no sample contributed".
/// Written here from docs/physics.md, apart from the run's own rule.
fn meets_rule(g: &GroupResult, e: f64, a: f64) -> bool {
    let t = &g.tally;
    t.n >= MIN_ITERATIONS_FOR_ERROR_RULE
        && t.replicates_filled() == radsense::run::tally::REPLICATES
        && (0..t.bins()).all(|i| {
            t.std_error(i) <= e * t.mean(i).abs() + a
                && trust::judge(t, &g.record, i)
                    .problems
                    .iter()
                    .all(|p| *p == trust::Problem::NoSample)
        })
}

/// Runs `scene` under `--rel-error e --abs-error a` and checks, round by
/// round, that every group ran on while it did not meet the rule and
/// stopped at the first round where it did. Returns the final result's
/// iteration counts per group.
fn stops_at_first_round_at_target(scene: &Scene, s: &Settings) -> Vec<u64> {
    let (e, a) = (s.stop.rel_error.expect("rel"), s.stop.abs_error);
    let mut rounds = 0;
    let mut stopped_at: Vec<Option<u64>> = vec![None; scene.sensors.len()];
    let r = run_observed(scene, s, &mut |p| {
        rounds += 1;
        for (gi, g) in p.groups.iter().enumerate() {
            if stopped_at[gi].is_some() || g.unreachable.is_some() {
                continue;
            }
            let meets = meets_rule(g, e, a);
            if p.active[gi] {
                assert!(
                    !meets,
                    "group {gi} met the rule at {} iterations (round {rounds}) and ran on",
                    g.tally.n
                );
            } else {
                assert!(
                    meets,
                    "group {gi} stopped at {} iterations (round {rounds}) without meeting the rule",
                    g.tally.n
                );
                stopped_at[gi] = Some(g.tally.n);
            }
        }
    });
    assert!(rounds > 1, "the rule was checked more than once");
    r.groups
        .iter()
        .zip(&stopped_at)
        .map(|(g, at)| {
            assert_eq!(Some(g.tally.n), *at, "every group stopped by the rule");
            g.tally.n
        })
        .collect()
}

/// The default room under BDPT at 1 %: every group stops at its first
/// round at the target (mutation check: a rule one round late, or one
/// that stops before every replicate is filled, fails here).
#[test]
fn rel_error_stops_at_the_first_round_at_target() {
    let scene = load_texts(
        &file("scenes/default.json"),
        "default",
        &file("sensors/default.json"),
        "default",
    )
    .expect("loads");
    let s = settings(
        Strategies::Bdpt,
        3,
        Stop {
            rel_error: Some(0.01),
            ..Stop::default()
        },
    );
    let n = stops_at_first_round_at_target(&scene, &s);
    assert!(n.iter().all(|&n| n >= MIN_ITERATIONS_FOR_ERROR_RULE));
}

/// The parallel squares' emitter over a strip of two patch bins under a
/// black roof at z = 0.5 that starts at x = 0.45: bin 0 (x ∈ [−0.5, 1.5])
/// is lit, bin 1 (x ∈ [1.5, 3.5]) sees no point of the emitter (every line
/// from it to the emitter crosses z = 0.5 at x ≥ 0.5), so its value is
/// exactly 0. Everything is black: no indirect light.
fn roofed_strip() -> Scene {
    let scene = r#"{
      "materials": { "black": { "type": "diffuse", "reflectance": 0.0 } },
      "shapes": [
        { "name": "emitter", "type": "rectangle", "center": [0, 0, 1], "u": [0.5, 0, 0], "v": [0, -0.5, 0],
          "material": "black", "emission": { "radiance": 1.0 } },
        { "name": "roof", "type": "rectangle", "center": [2.225, 0, 0.5], "u": [1.775, 0, 0], "v": [0, 3, 0],
          "material": "black" }
      ]
    }"#;
    let sensors = r#"{ "sensors": [
      { "name": "strip", "type": "patches", "quantity": "irradiance", "grid": [2, 1],
        "rectangle": { "center": [1.5, 0, 0], "u": [2, 0, 0], "v": [0, 0.5, 0] } }
    ] }"#;
    load_texts(scene, "roofed strip", sensors, "strip sensors").expect("loads")
}

/// A bin whose value is exactly 0 (no sample can reach it) does not hold
/// `--rel-error` back: the run stops, the bin reads 0 ± 0 and is flagged
/// "no sample contributed", and the lit bin meets the target (3e-4,
/// several rounds).
#[test]
fn a_zero_valued_bin_lets_the_run_stop_and_stays_flagged() {
    let scene = roofed_strip();
    let s = settings(
        Strategies::Bdpt,
        5,
        Stop {
            rel_error: Some(3e-4),
            ..Stop::default()
        },
    );
    let n = stops_at_first_round_at_target(&scene, &s);
    let r = run(&scene, &s, &mut |_, _| {});
    let t = &r.groups[0].tally;
    assert_eq!(t.n, n[0], "the same run twice");
    assert!(t.mean(0) > 0.01, "bin 0 is lit: {}", t.mean(0));
    assert!(t.std_error(0) <= 3e-4 * t.mean(0));
    assert_eq!((t.mean(1), t.std_error(1)), (0.0, 0.0));
    let v = trust::judge(t, &r.groups[0].record, 1);
    assert_eq!(v.problems, vec![trust::Problem::NoSample]);
    let rows = radsense::output::rows(&scene, &r);
    let zero = rows
        .iter()
        .find(|row| row.sensor == "strip" && row.bin == 1)
        .expect("row");
    assert_eq!(zero.status(), "unconverged");
    assert!(
        zero.reason()
            .is_some_and(|w| w.contains("no sample contributed")),
        "{:?}",
        zero.reason()
    );
    assert!(n[0] < 1 << 20, "stopped after {} iterations", n[0]);
}

/// The roofed strip with a white floor (z = −0.001) and a white roof:
/// bin 1 sees no point of the emitter and is lit only by light that
/// bounced off the floor and the roof's underside, about 20× dimmer than
/// bin 0 and relatively far noisier.
fn roofed_strip_lit_indirectly() -> Scene {
    let scene = r#"{
      "materials": { "black": { "type": "diffuse", "reflectance": 0.0 },
                     "white": { "type": "diffuse", "reflectance": 0.8 } },
      "shapes": [
        { "name": "emitter", "type": "rectangle", "center": [0, 0, 1], "u": [0.5, 0, 0], "v": [0, -0.5, 0],
          "material": "black", "emission": { "radiance": 1.0 } },
        { "name": "roof", "type": "rectangle", "center": [2.225, 0, 0.5], "u": [1.775, 0, 0], "v": [0, 3, 0],
          "material": "white" },
        { "name": "floor", "type": "rectangle", "center": [2, 0, -0.001], "u": [6, 0, 0], "v": [0, 6, 0],
          "material": "white" }
      ]
    }"#;
    let sensors = r#"{ "sensors": [
      { "name": "strip", "type": "patches", "quantity": "irradiance", "grid": [2, 1],
        "rectangle": { "center": [1.5, 0, 0], "u": [2, 0, 0], "v": [0, 0.5, 0] } }
    ] }"#;
    load_texts(scene, "roofed strip, white", sensors, "strip sensors").expect("loads")
}

/// `--abs-error` on a dim bin: with E = 0.5 % alone the dim bin holds the
/// group back (about 10⁵ iterations); with A = 1e-4 W m⁻² the group stops
/// at the first round where every bin has σ ≤ E·|value| + A, A was needed
/// there (the dim bin's σ > E·|value|), and it stopped earlier than
/// without A.
#[test]
fn abs_error_stops_a_dim_bin() {
    let scene = roofed_strip_lit_indirectly();
    let (e, a) = (0.005, 1e-4);
    let stop = |abs_error| Stop {
        rel_error: Some(e),
        abs_error,
        ..Stop::default()
    };
    let with_a = stops_at_first_round_at_target(&scene, &settings(Strategies::Bdpt, 9, stop(a)));
    let without = stops_at_first_round_at_target(&scene, &settings(Strategies::Bdpt, 9, stop(0.0)));
    assert!(with_a[0] < without[0], "{with_a:?} vs {without:?}");
    let r = run(
        &scene,
        &settings(Strategies::Bdpt, 9, stop(a)),
        &mut |_, _| {},
    );
    let t = &r.groups[0].tally;
    let (v, sigma) = (t.mean(1), t.std_error(1));
    assert!(t.mean(0) > 10.0 * v && v > 0.0, "bin 1 is dim: {v}");
    assert!(sigma <= e * v + a);
    assert!(sigma > e * v, "the absolute term was needed: {v} ± {sigma}");
}

/// The mean z and mean z² of `case` under `strategies` stopped by
/// `--rel-error e`, over `seeds` seeds (5000 + k) and every exact value.
fn stopped_z(case: &str, strategies: Strategies, e: f64, seeds: u64) -> (f64, f64) {
    let (scene, exact) = crate::support::run::analytic_case(case);
    let (mut zs, mut z2s, mut count) = (0.0, 0.0, 0usize);
    let mut iterations = Vec::new();
    for seed in 0..seeds {
        let s = settings(
            strategies,
            5000 + seed,
            Stop {
                rel_error: Some(e),
                ..Stop::default()
            },
        );
        let r = run(&scene, &s, &mut |_, _| {});
        for &(gi, b, value) in &exact {
            let t = &r.groups[gi].tally;
            let z = (t.mean(b) - value) / t.std_error(b);
            zs += z;
            z2s += z * z;
            count += 1;
            iterations.push(t.n);
        }
    }
    iterations.sort_unstable();
    iterations.dedup();
    let (mz, mz2) = (zs / count as f64, z2s / count as f64);
    println!(
        "{case} {} at {e}: mean z {mz:.3}, mean z² {mz2:.3} over {seeds} seeds; stopped at {iterations:?} iterations",
        strategies.name()
    );
    (mz, mz2)
}

/// Two-sided bounds for `seeds` stopped runs if the rule had no bias: z
/// has (nearly) Student's t distribution with 31 degrees of freedom (32
/// replicates), E z² = 31/29 = 1.069, Var z² = 2.54; the bounds are 3
/// standard errors of the mean over the seeds (the bins of one run are
/// correlated, so the seeds, not the bins, are counted).
fn assert_unbiased_stop(mz: f64, mz2: f64, seeds: u64) {
    let k = seeds as f64;
    let (ez2, var_z2) = (31.0 / 29.0, 2.54);
    let bz = 3.0 * (ez2 / k).sqrt();
    let bz2 = 3.0 * (var_z2 / k).sqrt();
    assert!(mz.abs() <= bz, "mean z {mz}: bias beyond ±{bz:.2}");
    assert!(
        (mz2 - ez2).abs() <= bz2,
        "mean z² {mz2} outside {ez2:.2} ± {bz2:.2}"
    );
}

/// The bias of stopping on the estimated error, measured on skewed
/// cases: stopping when σ̂ first meets the target favours runs that have
/// not yet drawn a large sample, whose means sit low. The run's verdict
/// (run/trust.rs) holds a group back while a heavy tail or a rare strategy
/// is flagged, and at 32 seeds no bias shows: the albedo-0.95 furnace
/// under path tracing (paths of about 20 bounces) at 2 %, mean z ≈ 0.02
/// (docs/physics.md, "Stopping rules").
#[test]
fn rel_error_stopping_bias_is_bounded_long_paths() {
    let (mz, mz2) = stopped_z("furnace_095", Strategies::Path, 0.02, 32);
    assert_unbiased_stop(mz, mz2, 32);
}

/// The same for light tracing into a 45° radiance meter (splats that grow
/// as 1/d² near it) in the albedo-0.5 furnace at 0.4 %: the runs stop
/// after 3 or 4 rounds depending on their samples, mean z ≈ 0.1.
#[test]
fn rel_error_stopping_bias_is_bounded_light_splats() {
    let (mz, mz2) = stopped_z("furnace_05", Strategies::Light, 0.004, 32);
    assert_unbiased_stop(mz, mz2, 32);
}

/// `--time 2` on the parallel squares from the command line: the run
/// ends between 0.3 T and 1.2 T (its own `time_s`), after more than its
/// first round (32 units), and `--spp` equal to the iterations it did gives
/// the same values and standard errors, bit for bit.
#[test]
fn time_budget_ends_near_the_budget_and_reruns_bit_for_bit() {
    let args = |extra: &[&str]| {
        let mut v = vec![
            "run",
            "scenes/parallel_squares.json",
            "--sensors",
            "sensors/parallel_squares.json",
            "--seed",
            "4",
            "--format",
            "json",
            "--quiet",
        ];
        v.extend_from_slice(extra);
        v.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let json = |a: Vec<String>| -> serde_json::Value {
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        let o = crate::support::run::command(&a).output().expect("runs");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).expect("json")
    };
    let budget = 2.0;
    let timed = json(args(&["--time", "2"]));
    let t = timed["time_s"].as_f64().expect("time_s");
    assert!(
        (0.3 * budget..=1.2 * budget).contains(&t),
        "ran {t} s of a {budget} s budget"
    );
    // Within the budget: no note says it was exceeded.
    let notes = timed["notes"].as_array().expect("notes");
    assert!(notes
        .iter()
        .all(|n| !n.as_str().unwrap_or("").contains("against --time")));
    let m = &timed["measurements"][0];
    let n = m["samples"].as_u64().expect("samples");
    let first_round = 32 * radsense::run::plan::unit_iterations(1, None);
    assert!(n > first_round, "{n} iterations: one round only");
    let fixed = json(args(&["--spp", &n.to_string()]));
    let f = &fixed["measurements"][0];
    assert_eq!(f["samples"].as_u64(), Some(n));
    for key in ["value", "std_error"] {
        let (a, b) = (m[key].as_f64().expect(key), f[key].as_f64().expect(key));
        assert_eq!(a.to_bits(), b.to_bits(), "{key}: {a} vs {b}");
    }
}

/// A camera whose first pass (every pixel once) outlasts `--time`: the
/// run still gives every pixel its sample, and a note says that the
/// budget was exceeded and why.
#[test]
fn a_first_pass_longer_than_the_budget_is_said() {
    let dir = crate::support::run::fresh_dir("time-pass");
    let sensors = dir.join("cam.json");
    std::fs::write(
        &sensors,
        r#"{"sensors": [{"name": "cam", "type": "thin_lens", "position": [0, -0.95, 1.0],
            "look_at": [0, 0, 0.9], "up": [0, 0, 1], "fov_deg": 70, "resolution": [512, 512]}]}"#,
    )
    .expect("write");
    let o = crate::support::run::command(&[
        "run",
        "scenes/default.json",
        "--sensors",
        sensors.to_str().expect("utf-8"),
        "--time",
        "0.01",
        "-o",
        dir.join("out.json").to_str().expect("utf-8"),
        "-q",
    ])
    .output()
    .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out.json")).expect("out"))
            .expect("json");
    let t = v["time_s"].as_f64().expect("time_s");
    assert!(t > 0.112, "one pass of 512² took only {t} s");
    let notes: Vec<&str> = v["notes"]
        .as_array()
        .expect("notes")
        .iter()
        .filter_map(|n| n.as_str())
        .collect();
    assert!(
        notes
            .iter()
            .any(|n| n.contains("against --time 0.01 s") && n.contains("every pixel of a camera")),
        "{notes:?}"
    );
    let rows = v["measurements"].as_array().expect("rows");
    assert_eq!(rows.len(), 512 * 512);
    assert!(rows.iter().all(|r| r["samples"] == 1));
}

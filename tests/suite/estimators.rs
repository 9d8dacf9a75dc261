//! Estimators against each other and against the run's promises: each
//! strategy alone converges to the same answer, results do not depend on
//! the thread count, truncation and unreachable measurements are reported.

use radsense::estimator::{Estimator, Heuristic, Strategies};
use radsense::math::sampler::SamplerKind;
use radsense::run::{run, Settings, Stop};
use radsense::scene::load_texts;
use radsense::scene::Scene;

fn file(rel: &str) -> String {
    std::fs::read_to_string(format!("{}/{rel}", env!("CARGO_MANIFEST_DIR"))).expect("file")
}

fn settings(
    strategies: Strategies,
    only: Option<(usize, usize)>,
    max_depth: Option<u32>,
    spp: u64,
) -> Settings {
    let mut s = to_error(strategies, only, max_depth, 0.0);
    s.stop = Stop {
        spp: Some(spp),
        ..Stop::default()
    };
    s
}

/// Run until every measurement's relative standard error is at most `e`.
fn to_error(
    strategies: Strategies,
    only: Option<(usize, usize)>,
    max_depth: Option<u32>,
    e: f64,
) -> Settings {
    Settings {
        estimator: Estimator {
            strategies,
            heuristic: Heuristic::Balance,
            max_depth,
            only,
        },
        seed: 7,
        stop: Stop {
            rel_error: Some(e),
            ..Stop::default()
        },
        sampler: SamplerKind::Sobol,
    }
}

/// The default room with a larger lamp (so that pure path tracing finds
/// it often enough), one patch covering the floor (intersectable, so every
/// strategy applies) and a wide radiance meter.
fn room() -> Scene {
    let sensors = r#"{"sensors":[
        {"name":"floor","type":"patches","on":"floor","quantity":"flux"},
        {"name":"meter","type":"radiance_meter","position":[0,-0.5,1],"direction":[0,1,0],"half_angle_deg":40}]}"#;
    let scene = file("scenes/default.json").replace(
        r#""u": [0.25, 0, 0], "v": [0, -0.25, 0]"#,
        r#""u": [0.7, 0, 0], "v": [0, -0.7, 0]"#,
    );
    assert!(scene.contains("0.7, 0, 0"), "the lamp was enlarged");
    load_texts(&scene, "default", sensors, "sensors").expect("loads")
}

/// The room with two GGX conductor spheres, a rough one (r = 0.4) and a
/// glossy one (r = 0.25, α = 0.0625), so that glossy vertices take part in
/// every strategy: their importance-mode evaluation (light subpaths),
/// their reverse densities (walks) and MIS next to a peaked lobe. (With
/// r = 0.1, next-event estimation alone, (1, 2), is so heavy-tailed that
/// 1 % error bars at a few thousand iterations are not to be trusted;
/// tests/suite/mis.rs takes the near-specular lobes.)
fn room_with_ggx() -> Scene {
    let sensors = r#"{"sensors":[
        {"name":"floor","type":"patches","on":"floor","quantity":"flux"},
        {"name":"meter","type":"radiance_meter","position":[0,-0.5,1],"direction":[0,1,0],"half_angle_deg":40}]}"#;
    let mut v: serde_json::Value =
        serde_json::from_str(&file("scenes/default.json")).expect("json");
    v["materials"]["rough"] =
        serde_json::json!({ "type": "conductor", "roughness": 0.4, "reflectance": 0.9 });
    v["materials"]["sharp"] =
        serde_json::json!({ "type": "conductor", "roughness": 0.25, "reflectance": 0.8 });
    let shapes = v["shapes"].as_array_mut().expect("shapes");
    for sh in shapes.iter_mut() {
        if sh["name"] == "lamp" {
            sh["u"] = serde_json::json!([0.7, 0, 0]);
            sh["v"] = serde_json::json!([0, -0.7, 0]);
        }
    }
    shapes.push(serde_json::json!({ "name": "g1", "type": "sphere", "center": [-0.45, 0.4, 0.35], "radius": 0.35, "material": "rough" }));
    shapes.push(serde_json::json!({ "name": "g2", "type": "sphere", "center": [-0.4, -0.35, 1.3], "radius": 0.3, "material": "sharp" }));
    load_texts(&v.to_string(), "ggx room", sensors, "sensors").expect("loads")
}

/// Measurement 0 of every group: (value, standard error) per group.
fn values(scene: &Scene, s: &Settings) -> Vec<(f64, f64)> {
    let r = run(scene, s, &mut |_, _| {});
    r.groups
        .iter()
        .map(|g| (g.tally.mean(0), g.tally.std_error(0)))
        .collect()
}

fn value(scene: &Scene, s: &Settings, group: usize) -> (f64, f64) {
    values(scene, s)[group]
}

/// Measurement 0 of every group to about the relative error of `s`'s
/// error rule, without that rule's bias: stopping when the estimated error
/// first meets the target favours runs that have not yet drawn a rare
/// large sample, whose mean and error are both low (for a skewed strategy
/// such as (3,1) the stopped means sit about 1σ low on average). So a
/// pilot run finds the iteration count and a second run with another seed
/// does exactly that many iterations, independently of its own samples.
fn values_to_error(scene: &Scene, s: &Settings) -> Vec<(f64, f64)> {
    let pilot = run(scene, s, &mut |_, _| {});
    let n = pilot.groups.iter().map(|g| g.tally.n).max().unwrap_or(2);
    let mut fixed = *s;
    fixed.seed = s.seed.wrapping_add(1000);
    fixed.stop = Stop {
        spp: Some(n),
        ..Stop::default()
    };
    values(scene, &fixed)
}

/// Strategies (s, t) with s + t = n, used alone and unweighted, estimate
/// the same quantity: the contribution of paths with n − 2 bounces, in
/// every sensor group of `scene` (a floor patch, which light subpaths can
/// hit, and a 40° meter, which they cannot: t = 0 is checked on the patch
/// only, and must give exactly 0 at the meter).
///
/// Bounds: |z| ≤ 4 with the two runs' own σ, and a relative bound sized to
/// the σ the runs were *asked* for (independent of their estimates): each
/// strategy runs to σ_rel ≈ e, the MIS reference to e/2 (≈ e/√2 for a
/// difference of two truncations), so the difference has σ_rel ≈ 1.1–1.2 e
/// and the bound 5.5·e·√(1 + 1/2) ≈ 6.7 e is about 5.5σ.
fn strategies_agree_in(scene: &Scene, n: usize, label: &str) {
    let e = 0.01;
    let rel_bound = 5.5 * e * 1.5f64.sqrt();
    let mut results = Vec::new();
    for s in 0..=n {
        let v = values_to_error(
            scene,
            &to_error(Strategies::Bdpt, Some((s, n - s)), None, e),
        );
        for (g, &(x, sx)) in v.iter().enumerate() {
            let reachable = n - s > 0 || g == 0;
            assert!(
                if reachable {
                    x > 0.0 && sx > 0.0
                } else {
                    x == 0.0 && sx == 0.0
                },
                "{label}: strategy ({s},{}) group {g} gave {x} ± {sx}",
                n - s
            );
        }
        results.push((s, v));
    }
    // The MIS combination over exactly these paths.
    let all = {
        let hi = values_to_error(
            scene,
            &to_error(Strategies::Bdpt, None, Some(n as u32 - 2), e / 2.0),
        );
        if n == 2 {
            hi
        } else {
            // Paths of exactly n − 2 bounces: difference of two truncations
            // with independent seeds.
            let mut lo_s = to_error(Strategies::Bdpt, None, Some(n as u32 - 3), e / 2.0);
            lo_s.seed = 8;
            let lo = values_to_error(scene, &lo_s);
            hi.iter()
                .zip(&lo)
                .map(|(h, l)| (h.0 - l.0, (h.1 * h.1 + l.1 * l.1).sqrt()))
                .collect()
        }
    };
    for (s, v) in &results {
        for (g, (&(x, sx), &(a, sa))) in v.iter().zip(&all).enumerate() {
            if n - s == 0 && g != 0 {
                continue;
            }
            let z = (x - a) / (sx * sx + sa * sa).sqrt();
            let rel = (x - a).abs() / a;
            println!(
                "{label} n = {n} group {g}: ({s},{}) {x:.6} ± {sx:.2e}, MIS {a:.6} ± {sa:.2e}, z = {z:+.2}",
                n - s
            );
            assert!(
                z.abs() <= 4.0 && rel <= rel_bound,
                "{label} group {g}: strategy ({s},{}) = {x} ± {sx} vs MIS {a} ± {sa}",
                n - s
            );
        }
    }
}

fn strategies_agree(n: usize) {
    strategies_agree_in(&room(), n, "room");
}

#[test]
fn direct_strategies_agree() {
    strategies_agree(2);
}

#[test]
fn one_bounce_strategies_agree() {
    strategies_agree(3);
}

#[test]
fn two_bounce_strategies_agree() {
    strategies_agree(4);
}

/// One bounce in the room with GGX spheres: every strategy alone against
/// the MIS combination.
#[test]
fn one_bounce_strategies_agree_with_ggx() {
    strategies_agree_in(&room_with_ggx(), 3, "ggx room");
}

/// The three estimators in the room with GGX spheres, unbounded depth:
/// bdpt, path and light agree in every group within 4σ and a relative
/// bound of 5.5σ of the asked-for error (1 % each: σ_rel of the difference
/// ≈ 1.4 %).
#[test]
fn estimators_agree_with_ggx() {
    let scene = room_with_ggx();
    let e = 0.01;
    let runs: Vec<(Strategies, Vec<(f64, f64)>)> =
        [Strategies::Bdpt, Strategies::Path, Strategies::Light]
            .into_iter()
            .map(|st| (st, values_to_error(&scene, &to_error(st, None, None, e))))
            .collect();
    let (_, reference) = &runs[0];
    for (st, v) in &runs[1..] {
        for (g, (&(x, sx), &(a, sa))) in v.iter().zip(reference).enumerate() {
            let z = (x - a) / (sx * sx + sa * sa).sqrt();
            let rel = (x - a).abs() / a;
            println!("ggx room group {g}: {st:?} {x:.6} ± {sx:.2e} vs bdpt {a:.6} ± {sa:.2e}, z = {z:+.2}");
            assert!(
                z.abs() <= 4.0 && rel <= 5.5 * e * 2f64.sqrt(),
                "group {g}: {st:?} {x} ± {sx} vs bdpt {a} ± {sa}"
            );
        }
    }
}

#[test]
fn results_do_not_depend_on_threads() {
    let scene = load_texts(
        &file("scenes/default.json"),
        "d",
        &file("sensors/default.json"),
        "s",
    )
    .expect("loads");
    let s = settings(Strategies::Bdpt, None, None, 300);
    let go = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        pool.install(|| run(&scene, &s, &mut |_, _| {}))
    };
    let (a, b) = (go(1), go(2));
    for (ga, gb) in a.groups.iter().zip(&b.groups) {
        assert_eq!(ga.tally.n, 300);
        assert_eq!(ga.tally.counts, gb.tally.counts);
        let bits = |t: &radsense::run::tally::Tally| {
            t.sums.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        };
        assert_eq!(bits(&ga.tally), bits(&gb.tally));
    }
    assert_eq!(a.paths, b.paths);
    assert_eq!(a.counters, b.counters);
}

#[test]
fn truncation_gives_the_truncated_series() {
    // Furnace, ρ = 0.5, L_e = 1: paths of at most D bounces sum to
    // Σ_{k≤D} ρ^k; every estimator must give exactly that.
    let sensors = r#"{"sensors":[{"name":"meter","type":"radiance_meter","position":[0,0,0],"direction":[0,0,1],"half_angle_deg":30}]}"#;
    let scene =
        load_texts(&file("scenes/analytic/furnace_05.json"), "f", sensors, "s").expect("loads");
    for strategies in [Strategies::Bdpt, Strategies::Path, Strategies::Light] {
        let (v, e) = value(&scene, &settings(strategies, None, Some(2), 40_000), 0);
        let exact = 1.75;
        assert!(
            (v - exact).abs() <= 4.0 * e && (v - exact).abs() <= 0.02 * exact,
            "{strategies:?}: {v} ± {e}"
        );
    }
}

#[test]
fn ideal_meter_is_measured_or_reported_unreachable() {
    let sensors = r#"{"sensors":[{"name":"ideal","type":"radiance_meter","position":[0.2,0,0],"direction":[0.6,0,0.8]}]}"#;
    let scene =
        load_texts(&file("scenes/analytic/furnace_05.json"), "f", sensors, "s").expect("loads");
    for strategies in [Strategies::Bdpt, Strategies::Path] {
        let r = run(
            &scene,
            &settings(strategies, None, None, 20_000),
            &mut |_, _| {},
        );
        let t = &r.groups[0].tally;
        assert!(r.groups[0].unreachable.is_none());
        let (v, e) = (t.mean(0), t.std_error(0));
        assert!(
            (v - 2.0).abs() <= 4.0 * e && (v - 2.0).abs() <= 0.02,
            "{strategies:?}: {v} ± {e}"
        );
    }
    let r = run(
        &scene,
        &settings(Strategies::Light, None, None, 100),
        &mut |_, _| {},
    );
    assert!(r.groups[0].unreachable.is_some());
    assert_eq!(
        r.groups[0].tally.n, 0,
        "no work is wasted on an unreachable group"
    );
}

#[test]
fn rel_error_rule_stops_at_the_target() {
    let scene = load_texts(
        &file("scenes/default.json"),
        "d",
        &file("sensors/default.json"),
        "s",
    )
    .expect("loads");
    let s = Settings {
        estimator: Estimator {
            strategies: Strategies::Bdpt,
            heuristic: Heuristic::Balance,
            max_depth: None,
            only: None,
        },
        seed: 3,
        stop: Stop {
            rel_error: Some(0.03),
            ..Stop::default()
        },
        sampler: SamplerKind::Sobol,
    };
    let r = run(&scene, &s, &mut |_, _| {});
    for g in &r.groups {
        let t = &g.tally;
        assert!(t.n >= radsense::run::MIN_ITERATIONS_FOR_ERROR_RULE);
        for i in 0..t.bins() {
            assert!(
                t.std_error(i) <= 0.03 * t.mean(i).abs(),
                "bin {i}: {} ± {}",
                t.mean(i),
                t.std_error(i)
            );
        }
    }
}

#[test]
fn error_bars_are_honest_across_seeds() {
    // z = (estimate − exact)/σ over independent seeds must have unit
    // spread: a σ that is too small (or too large) shows up here.
    let scene = load_texts(
        &file("scenes/parallel_squares.json"),
        "squares",
        &file("sensors/parallel_squares.json"),
        "s",
    )
    .expect("loads");
    let exact = 0.6277684243304007;
    for sampler in [SamplerKind::Sobol, SamplerKind::Independent] {
        let mut z2 = 0.0;
        let seeds = 24;
        for seed in 0..seeds {
            let mut s = settings(Strategies::Bdpt, None, None, 16_384);
            s.seed = 1000 + seed;
            s.sampler = sampler;
            let (v, e) = value(&scene, &s, 0);
            z2 += ((v - exact) / e).powi(2);
        }
        let mean_z2 = z2 / seeds as f64;
        // χ²(24)/24 lies in [0.45, 1.75] with probability 0.99; the
        // replicate σ (31 degrees of freedom) widens that a little.
        assert!(
            (0.35..2.2).contains(&mean_z2),
            "{sampler:?}: mean z² = {mean_z2}"
        );
    }
}

#[test]
fn a_strategy_that_cannot_reach_says_so() {
    // Point light only: the eye subpath can never hit it (s = 0).
    let scene = load_texts(
        &file("scenes/analytic/point_patch.json"),
        "p",
        &file("sensors/analytic/point_patch.json"),
        "s",
    )
    .expect("loads");
    let r = run(
        &scene,
        &settings(Strategies::Bdpt, Some((0, 2)), None, 64),
        &mut |_, _| {},
    );
    assert!(r.groups.iter().all(|g| g.unreachable.is_some()));
    // The virtual plate cannot be hit (t = 0); the receiver can.
    let r = run(
        &scene,
        &settings(Strategies::Bdpt, Some((2, 0)), None, 64),
        &mut |_, _| {},
    );
    assert!(r.groups[0].unreachable.is_none() && r.groups[1].unreachable.is_some());
}

#[test]
fn caustics_out_of_reach_of_a_subset_are_noted() {
    // A point light above a glass sphere over the receiver: the caustic
    // is out of path tracing's reach (s ≤ 1), and a probe behind glass out
    // of light tracing's (t ≤ 1). Both must be said; bdpt reaches both.
    let scene = file("scenes/analytic/point_patch.json").replace(
        r#""black": {"#,
        r#""glass": { "type": "dielectric", "ior": 1.5 }, "black": {"#,
    );
    let scene = scene.replace(
        r#""shapes": ["#,
        r#""shapes": [{"name":"ball","type":"sphere","center":[0,0,0.5],"radius":0.2,"material":"glass"},"#,
    );
    assert!(
        scene.contains("dielectric") && scene.contains("ball"),
        "scene edited"
    );
    let sensors = r#"{"sensors":[{"name":"floor","type":"patches","on":"receiver"},
        {"name":"probe","type":"irradiance_probe","points":[{"position":[0,0,0.05],"normal":[0,0,1]}]}]}"#;
    let scene = load_texts(&scene, "caustic", sensors, "s").expect("loads");
    let notes = |s| run(&scene, &settings(s, None, None, 8), &mut |_, _| {}).partial_reach;
    assert!(notes(Strategies::Path)
        .iter()
        .any(|n| n.contains("caustics")));
    assert!(notes(Strategies::Light).iter().any(|n| n.contains("probe")));
    assert!(notes(Strategies::Bdpt).is_empty());
}

//! Issue 11's tables, row by row: every case comes out right within its
//! error bar or flagged `unconverged` with a reason, never a confident
//! wrong value; and the smooth cases raise no false alarm
//! (docs/physics.md, "Diagnostics").

use crate::support::scenes::*;
use radsense::estimator::Strategies;
use radsense::math::sampler::SamplerKind;

const ALL: [Strategies; 3] = [Strategies::Bdpt, Strategies::Path, Strategies::Light];

fn file(rel: &str) -> String {
    std::fs::read_to_string(format!("{}/{rel}", env!("CARGO_MANIFEST_DIR"))).expect("file")
}

/// Row 1: a 1° meter looking at a black emitter. At 8192 iterations
/// (seed 1) strategy (1, 1), which MIS gives 1.9e-5 of the value, has not
/// fired: bdpt and path read 0.999981 with σ ~ 1e-13 (10⁸ σ off) and must
/// say so; light tracing has (almost) nothing.
#[test]
fn meter_facing_an_emitter_names_the_strategy_that_did_not_fire() {
    let scene = meter_room();
    for s in [Strategies::Bdpt, Strategies::Path] {
        let r = &measure(&scene, &settings(s, 1, 8192))[0];
        let v = r.value.expect("reachable");
        assert!((v - 0.999981).abs() < 2e-6, "{r:?}");
        assert!(r.std_error < 1e-10 && r.z(1.0).abs() > 1e4, "{r:?}");
        assert_eq!(r.status, "unconverged", "{r:?}");
        assert!(
            r.reason
                .contains("strategy (1,1) holds about 1.9e-5 of the value")
                && r.reason.contains("in 0 of 8 192 iterations"),
            "{}",
            r.reason
        );
    }
    let r = &measure(&scene, &settings(Strategies::Light, 1, 8192))[0];
    assert!(r.flagged() && r.honest(1.0, 4.0, 0.02), "{r:?}");
}

/// The same meter at several budgets and seeds: honest every time.
#[test]
fn meter_facing_an_emitter_is_honest_at_any_budget() {
    let scene = meter_room();
    for s in ALL {
        // Light tracing's few contributions carry a large σ.
        let rel = if s == Strategies::Light { 0.5 } else { 0.02 };
        for (seed, spp) in [(2, 4096), (3, 65536), (4, 131072)] {
            let r = &measure(&scene, &settings(s, seed, spp))[0];
            assert!(r.honest(1.0, 4.0, rel), "{} {spp}: {r:?}", s.name());
        }
    }
}

/// Row 2: light tracing into 1° meters in four closed furnaces (L_e/(1 −
/// ρ) = 0.2, 0.67, 1.33, 10): 0 ± 0 `ok` before; now "no sample
/// contributed", or few, or right.
#[test]
fn light_tracing_into_narrow_meters_says_no_sample_contributed() {
    let cases = [(0.2, 0.0), (1.0 / 3.0, 0.5), (2.0 / 3.0, 0.5), (1.0, 0.9)];
    let mut shapes = Vec::new();
    let mut sensors = Vec::new();
    let mut materials = Vec::new();
    let names = ["m0", "m1", "m2", "m3"];
    for (i, &(le, rho)) in cases.iter().enumerate() {
        let x = 3.0 * i as f64;
        shapes.extend(closed_box(names[i], [x, 0.0, 0.0], [0.5; 3], names[i], le));
        materials.push((names[i], rho));
        sensors.push(meter(
            &format!("meter{i}"),
            [x + 0.1, 0.05, -0.1],
            [0.3, 0.5, 0.8],
            1.0,
        ));
    }
    let scene = load(&scene_doc(&materials, &shapes, ""), &sensors_doc(&sensors));
    let exact = cases.map(|(le, rho)| le / (1.0 - rho));
    let mut said = 0;
    for spp in [4096, 65536] {
        let rs = measure(&scene, &settings(Strategies::Light, 1, spp));
        for (r, &e) in rs.iter().zip(&exact) {
            assert!(r.honest(e, 4.0, 0.25), "{spp}: {r:?}");
            assert!(r.value != Some(0.0) || r.flagged(), "0 ± 0 ok: {r:?}");
            said += usize::from(r.reason.contains("no sample contributed"));
        }
    }
    assert!(said >= 3, "the zero readings say why");
}

/// Row 3: a 10 m × 10 m black receiver under a 1 cm × 1 cm emitter 1 mm
/// above it (E = π L A/100 m² = 3.14e-6). Path tracing samples the 1 cm
/// around the emitter in about 1 of 10⁶ iterations: its value is a few
/// rare samples of a tail that falls off as x^−½.
#[test]
fn a_tiny_emitter_over_a_huge_receiver_is_flagged_under_path_tracing() {
    let scene = load(
        &scene_doc(
            &[("black", 0.0)],
            &[
                rect(
                    "receiver",
                    [0.0; 3],
                    [5.0, 0.0, 0.0],
                    [0.0, 5.0, 0.0],
                    "black",
                    0.0,
                ),
                rect(
                    "lamp",
                    [0.0, 0.0, 0.001],
                    [0.005, 0.0, 0.0],
                    [0.0, -0.005, 0.0],
                    "black",
                    1.0,
                ),
            ],
            "",
        ),
        r#"{ "sensors": [ { "name": "receiver", "type": "patches", "on": "receiver" } ] }"#,
    );
    // π · 1e-4 W, all but 4e-8 of it onto the receiver, over 100 m².
    let exact = std::f64::consts::PI * 1e-6 * (1.0 - 4e-8);
    for seed in 1..=4 {
        let r = &measure(&scene, &settings(Strategies::Path, seed, 100_000))[0];
        assert!(r.flagged(), "path, seed {seed}: {r:?}");
        assert!(
            r.reason.contains("heavy tail") || r.reason.contains("one sample"),
            "{r:?}"
        );
        for s in [Strategies::Bdpt, Strategies::Light] {
            let r = &measure(&scene, &settings(s, seed, 20_000))[0];
            assert!(
                !r.flagged() && r.honest(exact, 4.0, 1e-3),
                "{}: {r:?}",
                s.name()
            );
        }
    }
}

/// Row 4: an L-shaped closed room, albedo 0.99, every wall emitting 0.01
/// (L = 1 everywhere), a 1° meter, light tracing.
#[test]
fn light_tracing_in_an_l_shaped_room_of_albedo_0_99_is_honest() {
    let le = 0.01;
    let w = "w";
    let shapes = vec![
        rect(
            "fa",
            [1.0, 0.5, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 0.5, 0.0],
            w,
            le,
        ),
        rect(
            "fb",
            [0.5, 1.5, 0.0],
            [0.5, 0.0, 0.0],
            [0.0, 0.5, 0.0],
            w,
            le,
        ),
        rect(
            "ca",
            [1.0, 0.5, 1.0],
            [1.0, 0.0, 0.0],
            [0.0, -0.5, 0.0],
            w,
            le,
        ),
        rect(
            "cb",
            [0.5, 1.5, 1.0],
            [0.5, 0.0, 0.0],
            [0.0, -0.5, 0.0],
            w,
            le,
        ),
        rect(
            "y0",
            [1.0, 0.0, 0.5],
            [0.0, 0.0, 0.5],
            [1.0, 0.0, 0.0],
            w,
            le,
        ),
        rect(
            "x2",
            [2.0, 0.5, 0.5],
            [0.0, 0.0, 0.5],
            [0.0, 0.5, 0.0],
            w,
            le,
        ),
        rect(
            "y1",
            [1.5, 1.0, 0.5],
            [0.5, 0.0, 0.0],
            [0.0, 0.0, 0.5],
            w,
            le,
        ),
        rect(
            "x1",
            [1.0, 1.5, 0.5],
            [0.0, 0.0, 0.5],
            [0.0, 0.5, 0.0],
            w,
            le,
        ),
        rect(
            "y2",
            [0.5, 2.0, 0.5],
            [0.5, 0.0, 0.0],
            [0.0, 0.0, 0.5],
            w,
            le,
        ),
        rect(
            "x0",
            [0.0, 1.0, 0.5],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 0.5],
            w,
            le,
        ),
    ];
    let scene = load(
        &scene_doc(&[(w, 0.99)], &shapes, ""),
        &sensors_doc(&[
            meter("meter", [0.5, 1.5, 0.5], [0.6, -0.8, 0.0], 1.0),
            meter("corner", [0.05, 0.05, 0.5], [-0.7, -0.7, 0.1], 1.0),
        ]),
    );
    for seed in 1..=6 {
        for r in measure(&scene, &settings(Strategies::Light, seed, 1024)) {
            assert!(r.honest(1.0, 4.0, 0.5), "seed {seed}: {r:?}");
        }
    }
}

/// Row 5: an office, 80 probes on the work plane, direct light only
/// (`--max-depth 0`), `--rel-error 0.005`, bdpt: every probe against the
/// exact direct irradiance of the six Lambertian luminaires (Lambert's
/// polygon formula).
#[test]
fn office_probes_to_a_relative_error_are_honest() {
    let mut shapes = vec![
        rect(
            "floor",
            [5.0, 4.0, 0.0],
            [5.0, 0.0, 0.0],
            [0.0, 4.0, 0.0],
            "floor",
            0.0,
        ),
        rect(
            "ceiling",
            [5.0, 4.0, 3.0],
            [5.0, 0.0, 0.0],
            [0.0, -4.0, 0.0],
            "wall",
            0.0,
        ),
        rect(
            "wx0",
            [0.0, 4.0, 1.5],
            [0.0, 4.0, 0.0],
            [0.0, 0.0, 1.5],
            "wall",
            0.0,
        ),
        rect(
            "wx1",
            [10.0, 4.0, 1.5],
            [0.0, 0.0, 1.5],
            [0.0, 4.0, 0.0],
            "wall",
            0.0,
        ),
        rect(
            "wy0",
            [5.0, 0.0, 1.5],
            [0.0, 0.0, 1.5],
            [5.0, 0.0, 0.0],
            "wall",
            0.0,
        ),
        rect(
            "wy1",
            [5.0, 8.0, 1.5],
            [5.0, 0.0, 0.0],
            [0.0, 0.0, 1.5],
            "wall",
            0.0,
        ),
    ];
    let mut lamps = Vec::new();
    for i in 0..3 {
        for j in 0..2 {
            let c = [2.0 + 3.0 * i as f64, 2.5 + 3.0 * j as f64, 2.99];
            lamps.push(c);
            shapes.push(rect(
                &format!("lum{i}{j}"),
                c,
                [0.6, 0.0, 0.0],
                [0.0, -0.15, 0.0],
                "black",
                300.0,
            ));
        }
    }
    let points: Vec<[f64; 3]> = (0..80)
        .map(|k| [0.5 + (k / 8) as f64, 0.5 + (k % 8) as f64, 0.8])
        .collect();
    let probes: Vec<String> = points
        .iter()
        .map(|p| format!(r#"{{ "position": {p:?}, "normal": [0, 0, 1] }}"#))
        .collect();
    let scene = load(
        &scene_doc(
            &[("wall", 0.7), ("floor", 0.3), ("black", 0.0)],
            &shapes,
            "",
        ),
        &format!(
            r#"{{ "sensors": [ {{ "name": "workplane", "type": "irradiance_probe", "points": [ {} ] }} ] }}"#,
            probes.join(", ")
        ),
    );
    let exact: Vec<f64> = points
        .iter()
        .map(|p| {
            lamps
                .iter()
                .map(|c| lambert_rect(300.0, *c, 0.6, 0.15, *p))
                .sum()
        })
        .collect();
    for seed in 1..=2 {
        let rs = measure_to(&scene, Strategies::Bdpt, seed, 0.005, Some(0));
        for (r, &e) in rs.iter().zip(&exact) {
            assert!(r.honest(e, 4.5, 0.03), "seed {seed}: {r:?} against {e}");
        }
    }
}

/// Irradiance on an upward unit normal at `p` from a downward Lambertian
/// rectangle of radiance `l`, centre `c`, half-sizes `a` × `b`: Lambert's
/// polygon formula E = (L/2) Σ γ_i n·(r_i × r_{i+1})/|r_i × r_{i+1}|.
fn lambert_rect(l: f64, c: [f64; 3], a: f64, b: f64, p: [f64; 3]) -> f64 {
    let corners = [(-a, -b), (a, -b), (a, b), (-a, b)];
    let r: Vec<[f64; 3]> = corners
        .iter()
        .map(|(x, y)| [c[0] + x - p[0], c[1] + y - p[1], c[2] - p[2]])
        .collect();
    let mut sum = 0.0;
    for k in 0..4 {
        let (u, v) = (r[k], r[(k + 1) % 4]);
        let cr = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let len = |x: [f64; 3]| (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
        let cos = (u[0] * v[0] + u[1] * v[1] + u[2] * v[2]) / (len(u) * len(v));
        sum += cos.clamp(-1.0, 1.0).acos() * cr[2] / len(cr);
    }
    0.5 * l * sum.abs()
}

/// A camera (40 × 20 pixels, 30° across) under a uniform sky (L = 1) over
/// a grey disk: each of the 10 sky rows is seen past a bar across the
/// middle half of the row, 5 m away, emitting `bar` (0: black). A sky
/// pixel reads (1 + bar)/2 and is not one uniform emitter (where (0, 2)
/// alone would be exact, docs/theory.md §6.2).
fn sky_past_bars(bar: f64) -> radsense::scene::Scene {
    // Tangent-plane pixels of height h; at depth 5 m an offset τ is 5τ m.
    let t_y = (15f64).to_radians().tan() * 20.0 / 40.0;
    let h = 2.0 * t_y / 20.0;
    let emission = if bar > 0.0 {
        format!(r#", "emission": {{ "radiance": {bar} }}"#)
    } else {
        String::new()
    };
    let bars: Vec<String> = (0..10)
        .map(|j| {
            let tc = t_y - (j as f64 + 0.5) * h;
            format!(
                r#"{{ "name": "bar{j}", "type": "rectangle", "center": [0, 5, {}], "u": [3, 0, 0],
                "v": [0, 0, {}], "material": "black"{emission} }}"#,
                1.5 + 5.0 * tc,
                5.0 * 0.25 * h
            )
        })
        .collect();
    let scene = load(
        &format!(
            r#"{{ "materials": {{ "g": {{ "type": "diffuse", "reflectance": 0.3 }},
                "black": {{ "type": "diffuse", "reflectance": 0 }} }},
              "shapes": [ {{ "name": "ground", "type": "disk", "center": [0, 0, 0], "normal": [0, 0, 1], "radius": 20, "material": "g" }}, {} ],
              "lights": [ {{ "type": "environment", "radiance": 1.0 }} ] }}"#,
            bars.join(", ")
        ),
        r#"{ "sensors": [ { "name": "cam", "type": "thin_lens", "position": [0, 0, 1.5], "look_at": [0, 10, 1.5],
          "up": [0, 0, 1], "fov_deg": 30, "resolution": [40, 20] } ] }"#,
    );
    // (Rows 10–15 look below the horizon, past the disk's rim, at sky.)
    assert!(scene.sensors[0].uniform_emitter[..400].iter().all(|u| !u));
    scene
}

/// Row 6: sky pixels of a camera at 128 and 256 spp, each seen past a bar
/// of radiance L/2 ([`sky_past_bars`]): strategy (1, 1) holds a few per
/// cent of each sky pixel and lands in it a few times; pixels it missed
/// read low with a tiny σ and must say so.
#[test]
fn sky_pixels_that_light_tracing_missed_say_so() {
    let scene = sky_past_bars(0.5);
    let mut missed = 0;
    for (spp, sampler) in [(128, SamplerKind::Sobol), (256, SamplerKind::Independent)] {
        let mut s = settings(Strategies::Bdpt, 1, spp);
        s.sampler = sampler;
        let rs = measure(&scene, &s);
        // The upper half of the image is sky.
        let mut ok = 0;
        for r in rs.iter().filter(|r| r.bin < 400) {
            assert!(r.honest(0.75, 4.0, 0.1), "{spp}: {r:?}");
            missed += usize::from(r.reason.contains("strategy (1,1)"));
            ok += usize::from(r.status == "ok");
        }
        println!("{spp} spp: {ok} of 400 sky pixels ok");
        assert!(
            ok >= 150,
            "{spp} spp: only {ok} sky pixels ok: flags cannot stand in for estimates"
        );
    }
    assert!(missed > 0, "some sky pixel is flagged for (1,1)");
}

/// The same behind black bars: half of every sky pixel's samples are 0,
/// so a pixel's MIS-share samples may all be 0 and tell nothing about
/// (1, 1). With one share unit in 128 a quarter of these pixels read
/// low, unflagged, at 128 spp (100 of 400; docs/physics.md,
/// "Diagnostics"); with one in 32 for cameras, none.
#[test]
fn sky_pixels_behind_black_bars_have_their_shares() {
    let scene = sky_past_bars(0.0);
    for spp in [128, 256] {
        let rs = measure(&scene, &settings(Strategies::Bdpt, 1, spp));
        let sky: Vec<_> = rs.iter().filter(|r| r.bin < 400).collect();
        for r in &sky {
            assert!(r.honest(0.5, 4.0, 0.1), "{spp}: {r:?}");
        }
        let ok = sky.iter().filter(|r| r.status == "ok").count();
        println!("{spp} spp: {ok} of 400 sky pixels ok");
        assert!(
            ok >= 150,
            "{spp} spp: only {ok} sky pixels ok: flags cannot stand in for estimates"
        );
    }
}

/// False alarms are failures too: the smooth cases stay `ok`.
#[test]
fn smooth_cases_raise_no_false_alarm() {
    let analytic = |name: &str| {
        load(
            &file(&format!("scenes/analytic/{name}.json")),
            &file(&format!("sensors/analytic/{name}.json")),
        )
    };
    let mut checked = 0;
    let runs: [(&str, Strategies, u64); 7] = [
        ("parallel_squares", Strategies::Bdpt, 16384),
        ("parallel_squares", Strategies::Path, 16384),
        ("parallel_squares", Strategies::Light, 16384),
        ("furnace_05", Strategies::Bdpt, 16384),
        ("furnace_05", Strategies::Path, 16384),
        ("furnace_05", Strategies::Light, 16384),
        ("furnace_095", Strategies::Path, 16384),
    ];
    for (name, s, spp) in runs {
        let scene = analytic(name);
        for r in measure(&scene, &settings(s, 5, spp)) {
            assert_eq!(r.status, "ok", "{name} {}: {r:?}", s.name());
            checked += 1;
        }
    }
    // The camera furnace of tests/suite/cameras.rs.
    let scene = load(
        &file("scenes/analytic/furnace_05.json"),
        r#"{ "sensors": [
          { "name": "pinhole", "type": "thin_lens", "position": [0.1, -0.2, 0.3], "look_at": [0.5, 0.4, 0.1],
            "up": [0, 0, 1], "fov_deg": 70, "resolution": [8, 6] },
          { "name": "lens", "type": "thin_lens", "position": [-0.2, 0.1, -0.3], "look_at": [0.3, 0.2, 0.4],
            "up": [0, 1, 0], "fov_deg": 100, "resolution": [8, 6], "aperture_radius": 0.2, "focus_distance": 0.7 } ] }"#,
    );
    for (s, spp) in [
        (Strategies::Bdpt, 1024),
        (Strategies::Path, 1024),
        (Strategies::Light, 2048),
    ] {
        for r in measure(&scene, &settings(s, 3, spp)) {
            assert_eq!(r.status, "ok", "camera furnace {}: {r:?}", s.name());
            checked += 1;
        }
    }
    assert!(checked > 300);
}

//! MIS bookkeeping: the weights of all strategies that can make a path sum
//! to one, and the densities the random walk stores are the ones the
//! weights assume (docs/theory.md §6–7).

use radsense::bsdf::TransportMode;
use radsense::endpoint::{EndpointPoint, FirstRay};
use radsense::estimator::mis::reference::{weight, MisScratch};
use radsense::estimator::mis::Connection;
use radsense::estimator::vertex::{Densities, Kind, Role, Vertex};
use radsense::estimator::walk::{walk, Reach};
use radsense::estimator::{Counters, Estimator, Heuristic, Strategies};
use radsense::light::{Light, LightAt, LightPoint};
use radsense::math::sampler::{Sampler, Side};
use radsense::scene::load_texts;
use radsense::scene::Scene;

/// A closed cube whose walls all emit and scatter, with a patch sensor on
/// the floor: every split of every path is a valid strategy.
fn furnace() -> Scene {
    let scene = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/analytic/furnace_05.json"
    ))
    .expect("scene");
    let sensors = r#"{"sensors":[{"name":"floor","type":"patches","on":"floor","grid":[2,2]}]}"#;
    load_texts(&scene, "furnace", sensors, "sensors").expect("loads")
}

/// An eye subpath of at least `n` vertices, from the walk itself.
fn eye_path(scene: &Scene, seed: u64, n: usize) -> Vec<Vertex> {
    for k in 0.. {
        let mut sampler = Sampler::new(&[seed, k], None);
        let rng = sampler.rng();
        let g = &scene.sensors[0];
        let bin = (k % 4) as u32;
        let p = g.sample_in_bin(bin, rng.uniform2(), rng.uniform());
        let mut path = vec![Vertex::sensor(&p, bin, false)];
        let d = g.sample_dir(bin, &p, rng.uniform2()).expect("direction");
        let start = FirstRay {
            origin: p.p,
            from: p.prim,
            dir: d.w,
            beta: path[0].beta * d.value * d.w.dot(p.n.expect("normal")).abs() / d.pdf,
            pdf_dir: d.pdf,
            first_area_factor: None,
        };
        walk(
            scene,
            &mut sampler,
            Side::Eye,
            start,
            Reach {
                max_vertices: n,
                roulette_from: 1,
            },
            &mut path,
            &mut Counters::default(),
        );
        if path.len() == n {
            return path;
        }
    }
    unreachable!()
}

/// The delayed roulette (docs/theory.md §9): in the closed furnace (albedo
/// 0.5, nothing escapes, nothing is black) a walk ends only by roulette,
/// so with roulette from vertex k every walk keeps vertices 0 … k, and
/// with roulette from the first bounce about half end at vertex 1. The
/// estimators' rule: eye subpaths of path tracing and BDPT from vertex 3,
/// light subpaths from vertex 1.
#[test]
fn roulette_starts_where_the_strategies_say() {
    assert_eq!(Strategies::Path.roulette_from(Side::Eye), 3);
    assert_eq!(Strategies::Bdpt.roulette_from(Side::Eye), 3);
    assert_eq!(Strategies::Bdpt.roulette_from(Side::Light), 1);
    assert_eq!(Strategies::Light.roulette_from(Side::Eye), 1);
    let scene = furnace();
    for roulette_from in [1usize, 3, 5] {
        let (mut shortest, mut at_min) = (usize::MAX, 0);
        let runs = 2000;
        for k in 0..runs {
            let mut sampler = Sampler::new(&[77, k], None);
            let rng = sampler.rng();
            let g = &scene.sensors[0];
            let p = g.sample_in_bin(0, rng.uniform2(), rng.uniform());
            let mut path = vec![Vertex::sensor(&p, 0, false)];
            let d = g.sample_dir(0, &p, rng.uniform2()).expect("direction");
            let start = FirstRay {
                origin: p.p,
                from: p.prim,
                dir: d.w,
                beta: 1.0,
                pdf_dir: d.pdf,
                first_area_factor: None,
            };
            let reach = Reach {
                max_vertices: usize::MAX,
                roulette_from,
            };
            let mut counters = Counters::default();
            walk(
                &scene,
                &mut sampler,
                Side::Eye,
                start,
                reach,
                &mut path,
                &mut counters,
            );
            shortest = shortest.min(path.len());
            at_min += usize::from(path.len() == roulette_from + 1);
        }
        assert_eq!(shortest, roulette_from + 1, "roulette from {roulette_from}");
        // Survival 0.5 at the first roulette vertex: about half end there.
        let f = at_min as f64 / runs as f64;
        assert!((f - 0.5).abs() < 0.05, "roulette from {roulette_from}: {f}");
    }
}

fn role(i: usize, n: usize) -> Role {
    if i == 0 {
        Role::LightEnd
    } else if i == n - 1 {
        Role::SensorEnd
    } else {
        Role::Scatter
    }
}

/// Split the complete path x (x₀ on a light … x_{n−1} on the sensor) into
/// the subpaths strategy s would have traced, with the densities each walk
/// stores.
// Index arithmetic over two coupled arrays is the point here.
#[allow(clippy::needless_range_loop)]
fn split(d: &Densities, x: &[Vertex], s: usize) -> (Vec<Vertex>, Vec<Vertex>) {
    let n = x.len();
    let imp = TransportMode::Importance;
    let rad = TransportMode::Radiance;
    let mut light: Vec<Vertex> = x[..s].to_vec();
    for i in 0..s {
        light[i].pdf_fwd = if i == 0 {
            d.light_origin(&x[0])
        } else {
            d.pdf(
                &x[i - 1],
                role(i - 1, n),
                (i >= 2).then(|| &x[i - 2]),
                &x[i],
                imp,
            )
        };
        light[i].pdf_rev = if i + 2 < s {
            d.pdf(&x[i + 1], Role::Scatter, Some(&x[i + 2]), &x[i], rad)
        } else {
            0.0
        };
        light[i].kind = match (i, x[0].kind) {
            // A delta light's endpoint keeps its own kind.
            (0, k @ Kind::Light(_)) => k,
            (0, _) => Kind::Light(d.light_of(&x[0]).expect("x0 emits")),
            _ => Kind::Surface,
        };
    }
    let t = n - s;
    let mut eye: Vec<Vertex> = (0..t).map(|k| x[n - 1 - k]).collect();
    for k in 0..t {
        let i = n - 1 - k;
        eye[k].pdf_fwd = if k == 0 {
            d.sensor_origin(&x[i])
        } else {
            d.pdf(
                &x[i + 1],
                role(i + 1, n),
                (k >= 2).then(|| &x[i + 2]),
                &x[i],
                rad,
            )
        };
        eye[k].kind = if k == 0 { Kind::Sensor } else { Kind::Surface };
        eye[k].pdf_rev = if k + 2 < t {
            d.pdf(&x[i - 1], Role::Scatter, Some(&x[i - 2]), &x[i], imp)
        } else {
            0.0
        };
    }
    (light, eye)
}

/// The MIS weight strategy s gives the complete path x.
fn weight_of(
    d: &Densities,
    est: &Estimator,
    x: &[Vertex],
    s: usize,
    scratch: &mut MisScratch,
) -> f64 {
    let n = x.len();
    let (light, eye) = split(d, x, s);
    let c = Connection {
        light: &light,
        eye: &eye,
        s,
        t: n - s,
        light0: (s == 1).then(|| &light[0]),
        sensor0: (n - s == 1 && s >= 2).then(|| &eye[0]),
    };
    weight(d, est, &c, scratch)
}

fn weights_sum(heuristic: Heuristic) {
    let scene = furnace();
    check_weights(&scene, heuristic);
}

fn check_weights(scene: &Scene, heuristic: Heuristic) {
    let est = Estimator {
        strategies: Strategies::Bdpt,
        heuristic,
        max_depth: None,
        only: None,
    };
    let mut scratch = MisScratch::default();
    let mut checked = 0;
    for seed in 0..40u64 {
        let n = 2 + (seed as usize % 6);
        let z = eye_path(scene, seed, n);
        let bin = z[0].bin;
        let d = Densities {
            scene,
            group: &scene.sensors[0],
            bin,
        };
        // x₀ is the last eye vertex (an emitting wall), x_{n−1} the sensor point.
        let mut x: Vec<Vertex> = z.iter().rev().copied().collect();
        x[n - 1].bin = bin;
        let mut sum = 0.0;
        let mut ws = Vec::new();
        for s in 0..=n {
            let w = weight_of(&d, &est, &x, s, &mut scratch);
            assert!(
                w > 0.0 && w <= 1.0 + 1e-12,
                "weight {w} for s = {s}, n = {n}"
            );
            ws.push(w);
            sum += w;
        }
        assert!(
            (sum - 1.0).abs() < 1e-9,
            "weights {ws:?} sum to {sum} for n = {n}"
        );
        checked += 1;
    }
    assert_eq!(checked, 40);
}

#[test]
fn balance_weights_sum_to_one() {
    weights_sum(Heuristic::Balance);
}

#[test]
fn power_weights_sum_to_one() {
    weights_sum(Heuristic::Power);
}

#[test]
fn walk_stores_the_densities_mis_assumes() {
    let scene = furnace();
    for seed in 0..20u64 {
        let z = eye_path(&scene, 100 + seed, 6);
        let d = Densities {
            scene: &scene,
            group: &scene.sensors[0],
            bin: z[0].bin,
        };
        let rad = TransportMode::Radiance;
        let imp = TransportMode::Importance;
        for k in 1..z.len() {
            let r = if k == 1 {
                Role::SensorEnd
            } else {
                Role::Scatter
            };
            let fwd = d.pdf(&z[k - 1], r, (k >= 2).then(|| &z[k - 2]), &z[k], rad);
            assert!(
                (z[k].pdf_fwd / fwd - 1.0).abs() < 1e-9,
                "pdf_fwd of z{k}: {} vs {fwd}",
                z[k].pdf_fwd
            );
        }
        for k in 0..z.len() - 2 {
            let rev = d.pdf(&z[k + 1], Role::Scatter, Some(&z[k + 2]), &z[k], imp);
            assert!(
                (z[k].pdf_rev / rev - 1.0).abs() < 1e-9,
                "pdf_rev of z{k}: {} vs {rev}",
                z[k].pdf_rev
            );
        }
    }
}

/// The furnace with a mirror and a glass sphere inside and the three delta
/// lights: eye subpaths pass delta vertices, and paths end on a light that
/// cannot be hit (point, spot, directional).
fn delta_scene() -> Scene {
    let scene = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/analytic/furnace_05.json"
    ))
    .expect("scene");
    let mut v: serde_json::Value = serde_json::from_str(&scene).expect("json");
    v["materials"]["mirror"] = serde_json::json!({ "type": "mirror", "reflectance": 0.9 });
    v["materials"]["glass"] = serde_json::json!({ "type": "dielectric", "ior": 1.5 });
    // GGX conductors: a rough one and a nearly specular one (a lobe a few
    // degrees wide, where MIS hands most of the weight to BSDF sampling).
    v["materials"]["rough"] =
        serde_json::json!({ "type": "conductor", "roughness": 0.3, "reflectance": 0.9 });
    v["materials"]["sharp"] =
        serde_json::json!({ "type": "conductor", "roughness": 0.05, "reflectance": 0.95 });
    let shapes = v["shapes"].as_array_mut().expect("shapes");
    shapes.push(serde_json::json!({ "name": "m", "type": "sphere", "center": [-0.4, 0, -0.3], "radius": 0.45, "material": "mirror" }));
    shapes.push(serde_json::json!({ "name": "g", "type": "sphere", "center": [0.45, 0.1, 0.2], "radius": 0.45, "material": "glass" }));
    // GGX conductors (materials above).
    shapes.push(serde_json::json!({ "name": "r", "type": "sphere", "center": [0.5, -0.55, -0.6], "radius": 0.3, "material": "rough" }));
    shapes.push(serde_json::json!({ "name": "s", "type": "sphere", "center": [-0.5, 0.55, 0.55], "radius": 0.3, "material": "sharp" }));
    v["lights"] = serde_json::json!([
        { "type": "point", "position": [0, 0.6, 0.6], "intensity": 2.0 },
        { "type": "spot", "position": [0, 0, 0.95], "direction": [0, 0, -1], "intensity": 3.0, "half_angle_deg": 90 },
        { "type": "directional", "direction": [0.3, 0.2, -1], "irradiance": 1.5 }
    ]);
    let sensors = r#"{"sensors":[{"name":"floor","type":"patches","on":"floor","grid":[2,2]}]}"#;
    load_texts(&v.to_string(), "delta", sensors, "sensors").expect("loads")
}

/// Random paths through delta vertices (mirror, glass) ending on each delta
/// light: the weights of exactly the strategies that remain valid sum to 1.
/// Valid here, written independently of mis.rs: s ≥ 1 (the light cannot be
/// hit), and the connecting edge (x_{s−1}, x_s) has no delta end (s = n,
/// hitting the floor sensor, needs no connection).
fn delta_weights_sum(heuristic: Heuristic) {
    let scene = delta_scene();
    let est = Estimator {
        strategies: Strategies::Bdpt,
        heuristic,
        max_depth: None,
        only: None,
    };
    let first_delta = scene
        .lights
        .lights
        .iter()
        .position(|l| l.is_delta())
        .expect("delta lights");
    let mut scratch = MisScratch::default();
    let (mut checked, mut with_delta, mut per_light) = (0, 0, [0usize; 3]);
    let mut with_ggx = 0;
    for seed in 0..600u64 {
        let m = 2 + (seed as usize % 6);
        let z = eye_path(&scene, 1000 + seed, m);
        let bin = z[0].bin;
        let d = Densities {
            scene: &scene,
            group: &scene.sensors[0],
            bin,
        };
        // x₀ a delta light, x₁ … the eye subpath reversed.
        let which = (seed % 3) as usize;
        let l = (first_delta + which) as u32;
        let pmf = scene.lights.pmf(l);
        let x1 = z[m - 1];
        let x0 = match &scene.lights.lights[l as usize] {
            Light::Directional(dl) => Vertex::light(&LightPoint {
                light: l,
                at: LightAt::Infinite {
                    p: x1.p,
                    w: dl.toward_light(),
                },
                pdf: pmf,
            }),
            light => {
                let p = light.delta_position().expect("delta position");
                let pt = EndpointPoint {
                    p,
                    n: None,
                    prim: None,
                    pdf: 1.0,
                };
                Vertex::light(&LightPoint {
                    light: l,
                    at: LightAt::Point(pt),
                    pdf: pmf,
                })
            }
        };
        let mut x = vec![x0];
        x.extend(z.iter().rev().copied());
        let n = x.len();
        x[n - 1].bin = bin;
        x[n - 1].delta = false;
        let valid = |s: usize| s >= 1 && (s == n || (!x[s - 1].delta && !x[s].delta));
        let strategies: Vec<usize> = (0..=n).filter(|&s| valid(s)).collect();
        if x[1..n - 1].iter().any(|v| v.delta) {
            with_delta += 1;
        }
        if x[1..n - 1].iter().any(|v| {
            v.kind == Kind::Surface && matches!(v.bsdf.bsdf, radsense::bsdf::Bsdf::Conductor(_))
        }) {
            with_ggx += 1;
        }
        let mut sum = 0.0;
        let mut ws = Vec::new();
        for &s in &strategies {
            let w = weight_of(&d, &est, &x, s, &mut scratch);
            assert!(
                w > 0.0 && w <= 1.0 + 1e-12,
                "weight {w} for s = {s}, n = {n}, light {which}"
            );
            ws.push((s, w));
            sum += w;
        }
        // At least s = n (the light subpath hits the floor) is valid.
        assert!(!strategies.is_empty());
        assert!(
            (sum - 1.0).abs() < 1e-9,
            "weights {ws:?} sum to {sum} for n = {n}, light {which}, delta {:?}",
            x.iter().map(|v| v.delta).collect::<Vec<_>>()
        );
        checked += 1;
        per_light[which] += 1;
    }
    assert_eq!(checked, 600);
    // The sample exercises delta vertices and every light.
    assert!(
        with_delta > 100,
        "only {with_delta} paths with delta vertices"
    );
    assert!(with_ggx > 50, "only {with_ggx} paths with GGX vertices");
    assert!(per_light.iter().all(|&k| k == 200));
}

#[test]
fn balance_weights_sum_to_one_through_delta_vertices() {
    delta_weights_sum(Heuristic::Balance);
}

#[test]
fn power_weights_sum_to_one_through_delta_vertices() {
    delta_weights_sum(Heuristic::Power);
}

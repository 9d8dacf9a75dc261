//! The recursive MIS weight against the explicit reference weight, on
//! every connection of the paths of every shipped scene.

use super::*;

/// Every name reads back as what wrote it, and no other name reads.
#[test]
fn names_read_back() {
    use crate::math::sampler::SamplerKind;
    for n in Strategies::NAMES {
        assert_eq!(Strategies::from_name(n).map(Strategies::name), Some(n));
    }
    for n in Heuristic::NAMES {
        assert_eq!(Heuristic::from_name(n).map(Heuristic::name), Some(n));
    }
    for n in SamplerKind::NAMES {
        assert_eq!(SamplerKind::from_name(n).map(SamplerKind::name), Some(n));
    }
    assert!(Strategies::from_name("auto").is_none() && Heuristic::from_name("Balance").is_none());
}

use std::path::Path;

fn scenes() -> Vec<(String, Scene)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut out = Vec::new();
    let mut pairs: Vec<(String, String)> = vec![
        ("scenes/default.json".into(), "sensors/default.json".into()),
        (
            "scenes/cornell_box.json".into(),
            "sensors/cornell_box.json".into(),
        ),
        ("scenes/cornell.json".into(), "sensors/cornell.json".into()),
        (
            "scenes/goniometric.json".into(),
            "sensors/goniometric.json".into(),
        ),
    ];
    let mut names: Vec<String> = std::fs::read_dir(root.join("sensors/analytic"))
        .expect("sensors/analytic")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    for n in names {
        pairs.push((
            format!("scenes/analytic/{n}"),
            format!("sensors/analytic/{n}"),
        ));
    }
    for (sc, se) in pairs {
        let scene = crate::scene::load_files(&root.join(&sc), &root.join(&se)).expect(&sc);
        out.push((sc, scene));
    }
    // Cameras of every kind, the lens in the scene, meters, fluence.
    let sensors = r#"{ "sensors": [
      { "name": "lens", "type": "thin_lens", "position": [0, -0.9, 1.0], "look_at": [0, 0.5, 0.8],
        "up": [0, 0, 1], "fov_deg": 80, "resolution": [4, 3], "aperture_radius": 0.1,
        "focus_distance": 1.2, "lens_in_scene": true },
      { "name": "film", "type": "thin_lens", "position": [0, -0.9, 1.0], "look_at": [0, 0.5, 0.8],
        "up": [0, 0, 1], "resolution": [4, 3], "aperture_radius": 0.05, "focus_distance": 1.2,
        "quantity": "irradiance", "focal_length": 0.05, "film_size": [0.036, 0.024] },
      { "name": "pinhole", "type": "thin_lens", "position": [0, -0.9, 1.0], "look_at": [0, 0.5, 0.8],
        "up": [0, 0, 1], "fov_deg": 60, "resolution": [4, 3] } ] }"#;
    let text = std::fs::read_to_string(root.join("scenes/default.json")).expect("default");
    let scene = crate::scene::load_texts(&text, "default", sensors, "cameras").expect("cameras");
    out.push(("default + cameras".into(), scene));
    // GGX conductors, rough and nearly specular, among the diffuse walls.
    let mut v: serde_json::Value = serde_json::from_str(&text).expect("json");
    v["materials"]["rough"] =
        serde_json::json!({ "type": "conductor", "roughness": 0.4, "reflectance": 0.9 });
    v["materials"]["sharp"] =
        serde_json::json!({ "type": "conductor", "roughness": 0.05, "reflectance": 0.8 });
    let shapes = v["shapes"].as_array_mut().expect("shapes");
    shapes.push(serde_json::json!({ "name": "g1", "type": "sphere", "center": [-0.45, 0.4, 0.35], "radius": 0.35, "material": "rough" }));
    shapes.push(serde_json::json!({ "name": "g2", "type": "sphere", "center": [-0.4, -0.35, 1.3], "radius": 0.3, "material": "sharp" }));
    let sensors = std::fs::read_to_string(root.join("sensors/default.json")).expect("sensors");
    let scene = crate::scene::load_texts(&v.to_string(), "ggx", &sensors, "default sensors")
        .expect("ggx room");
    out.push(("default + GGX spheres".into(), scene));
    out
}

#[test]
fn fast_weights_equal_the_reference() {
    let mut total = 0;
    for (name, scene) in scenes() {
        for strategies in [Strategies::Bdpt, Strategies::Path, Strategies::Light] {
            for heuristic in [Heuristic::Balance, Heuristic::Power] {
                let est = Estimator {
                    strategies,
                    heuristic,
                    max_depth: None,
                    only: None,
                };
                let mut scratch = Scratch::default();
                let mut counters = Counters::default();
                let tracer = Tracer {
                    scene: &scene,
                    est: &est,
                };
                for group in 0..scene.sensors.len() as u32 {
                    let bins = scene.sensors[group as usize].bins();
                    for it in 0..1000u64 {
                        let bin = (it % bins as u64) as u32;
                        let mut sampler = Sampler::new(&[9, group as u64, it], None);
                        // Every other pair also records every
                        // strategy's weight (the share units'
                        // `weights_edge`, checked by `check_all`).
                        let pair = Pair {
                            group,
                            bin,
                            all_weights: it % 2 == 0,
                        };
                        tracer.trace_pair(
                            pair,
                            &mut sampler,
                            &mut scratch,
                            &mut counters,
                            &mut |_| {},
                        );
                    }
                }
                let (n, worst) = mis::reference::take_checked();
                assert!(
                    worst < 1e-9,
                    "{name} {} {heuristic:?}: fast and reference weights differ by {worst:e} (relative) over {n} connections",
                    strategies.name()
                );
                println!(
                    "{name} {} {heuristic:?}: {n} connections, worst {worst:e}",
                    strategies.name()
                );
                total += n;
            }
        }
    }
    assert!(total > 100_000, "only {total} connections checked");
}

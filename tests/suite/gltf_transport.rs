//! glTF imports run through the estimators: an imported coloured point
//! light against the exact value of the point_patch case, and the
//! imported Cornell box against a hand-written scene file of the same
//! triangles, materials and emitter, measurement by measurement.

use crate::support::gltf_builder::{cornell, Builder, D, H, LIGHT, LIGHT_RADIANCE, W};
use crate::support::gltf_files::{root, scene_with, tmp};
use crate::support::run::measure;
use radsense::estimator::Strategies;
use radsense::input::{luminance, LUMENS_PER_WATT};
use radsense::scene::load_files;
use serde_json::json;

/// The exact irradiance of the point_patch case: a point light of
/// I = 1 W sr⁻¹ 1 m above the centre of a 1 m × 1 m square; by symmetry
/// every quarter, and so the whole square and each half, has the same
/// mean (scenes/analytic/exact.json).
const POINT_PATCH: f64 = 0.8054316831613233;

/// A black 1 m × 1 m quad at z = 0 (front +z, as two triangles split
/// along a diagonal) under a KHR_lights_punctual point light 1 m above its
/// centre, coloured (1, 0.5, 0.25), whose candela are chosen so that the
/// radiometric intensity is 1 W sr⁻¹ after the luminance weighting and the
/// 683 lm/W of docs/gltf.md: the patch on the whole quad and each of its
/// triangles must read the point_patch value, with every estimator.
#[test]
fn imported_coloured_point_light_gives_the_point_patch_value() {
    let color = [1.0f32, 0.5, 0.25];
    let candela = (LUMENS_PER_WATT / luminance(color)) as f32;
    let mut b = Builder {
        materials: vec![json!({ "name": "black",
            "pbrMetallicRoughness": { "baseColorFactor": [0.0, 0.0, 0.0, 1.0], "metallicFactor": 0.0 } })],
        ..Builder::default()
    };
    b.extensions_used = vec!["KHR_lights_punctual".into()];
    b.lights =
        vec![json!({ "name": "bulb", "type": "point", "intensity": candela, "color": color })];
    let q = [
        [-0.5, -0.5, 0.0],
        [0.5, -0.5, 0.0],
        [0.5, 0.5, 0.0],
        [-0.5, 0.5, 0.0],
    ];
    let mesh = b.quad("receiver", q, 0);
    b.node(json!({ "name": "receiver", "mesh": mesh }));
    b.node(json!({ "name": "bulb", "translation": [0.0, 0.0, 1.0],
        "extensions": { "KHR_lights_punctual": { "light": 0 } } }));
    let scene_path = scene_with(&[("lit.gltf", b.embedded().as_bytes())], "lit.gltf");
    let sensors = tmp().join("sensors.json");
    std::fs::write(
        &sensors,
        r#"{ "sensors": [
          { "name": "whole", "type": "patches", "on": "m/receiver", "quantity": "irradiance" },
          { "name": "halves", "type": "patches", "on": "m/receiver", "per_triangle": true, "quantity": "irradiance" } ] }"#,
    )
    .expect("write");
    let scene = load_files(scene_path.as_ref(), &sensors).expect("loads");
    assert_eq!(scene.lights.lights.len(), 1, "one imported light");
    for st in [Strategies::Bdpt, Strategies::Path, Strategies::Light] {
        let m = measure(&scene, st, 3, 100_000);
        for (g, bins) in m.iter().enumerate() {
            for (b, &(v, s)) in bins.iter().enumerate() {
                let z = (v - POINT_PATCH) / s;
                let rel = (v / POINT_PATCH - 1.0).abs();
                println!("{st:?} group {g} bin {b}: {v:.6} ± {s:.1e}, z = {z:+.2}");
                // σ_rel is about 1e-4 here (docs/validation.md,
                // point_patch): the relative bound is about 7σ, and a
                // luminance weighting off by a channel would be 20 % off.
                assert!(
                    z.abs() <= 4.0 && rel <= 7e-4,
                    "{st:?} group {g} bin {b}: {v} ± {s} vs {POINT_PATCH}"
                );
            }
        }
    }
}

/// The shipped glTF Cornell box written by hand: the same six quads as
/// `triangles` shapes (the same two triangles per quad, in the same
/// winding), diffuse reflectances that are the luminances of the glTF base
/// colours, the light's L_e = emissiveFactor × strength from its front.
fn hand_written_cornell() -> String {
    let white = luminance([0.73, 0.73, 0.73]);
    let red = luminance([0.65, 0.05, 0.05]);
    let green = luminance([0.12, 0.45, 0.15]);
    let light = luminance([0.78, 0.78, 0.78]);
    let [x0, x1, z0, z1, y] = LIGHT;
    let quads: [(&str, [[f32; 3]; 4], &str); 6] = [
        (
            "floor",
            [[0.0, 0.0, 0.0], [0.0, 0.0, D], [W, 0.0, D], [W, 0.0, 0.0]],
            "white",
        ),
        (
            "ceiling",
            [[0.0, H, 0.0], [W, H, 0.0], [W, H, D], [0.0, H, D]],
            "white",
        ),
        (
            "back",
            [[0.0, 0.0, D], [0.0, H, D], [W, H, D], [W, 0.0, D]],
            "white",
        ),
        (
            "red",
            [[W, 0.0, 0.0], [W, 0.0, D], [W, H, D], [W, H, 0.0]],
            "red",
        ),
        (
            "green",
            [[0.0, 0.0, 0.0], [0.0, H, 0.0], [0.0, H, D], [0.0, 0.0, D]],
            "green",
        ),
        (
            "light",
            [[x0, y, z0], [x1, y, z0], [x1, y, z1], [x0, y, z1]],
            "light",
        ),
    ];
    let shapes: Vec<serde_json::Value> = quads
        .iter()
        .map(|(name, q, m)| {
            let mut s = json!({ "name": name, "type": "triangles",
                "positions": q.map(|p| p.map(f64::from)), "indices": [[0, 1, 2], [0, 2, 3]],
                "material": m });
            if *name == "light" {
                s["emission"] = json!({ "radiance": f64::from(LIGHT_RADIANCE) });
            }
            s
        })
        .collect();
    json!({
        "materials": {
            "white": { "type": "diffuse", "reflectance": white },
            "red": { "type": "diffuse", "reflectance": red },
            "green": { "type": "diffuse", "reflectance": green },
            "light": { "type": "diffuse", "reflectance": light }
        },
        "shapes": shapes
    })
    .to_string()
}

/// The same measurements in the imported and the hand-written Cornell box
/// (independent seeds): every bin agrees within 4σ of the difference and
/// within 2 % (σ_rel of each run is about 0.3 %, of the difference 0.4 %:
/// the bound is 5σ), and the z of the 7 bins spread as they should.
#[test]
fn imported_cornell_box_measures_like_its_hand_written_twin() {
    // The shipped file is the builder's (tests/suite/gltf.rs checks it).
    assert_eq!(
        std::fs::read_to_string(root().join("scenes/cornell.gltf")).expect("shipped"),
        cornell().embedded()
    );
    let dir = tmp();
    let twin = dir.join("twin.json");
    std::fs::write(&twin, hand_written_cornell()).expect("write");
    let sensors = |prefix: &str| {
        format!(
            r#"{{ "sensors": [
          {{ "name": "floor", "type": "patches", "on": "{prefix}floor", "quantity": "irradiance" }},
          {{ "name": "back", "type": "patches", "on": "{prefix}back", "per_triangle": true, "quantity": "irradiance" }},
          {{ "name": "red", "type": "patches", "on": "{prefix}red", "per_triangle": true, "quantity": "flux" }},
          {{ "name": "probe", "type": "irradiance_probe", "points": [ {{ "position": [0.278, 0.27, 0.28], "normal": [0, -1, 0] }} ] }},
          {{ "name": "meter", "type": "radiance_meter", "position": [0.278, 0.27, -0.3], "direction": [0, 0, 1], "half_angle_deg": 15 }} ] }}"#
        )
    };
    let (ga, gb) = (dir.join("gltf_sensors.json"), dir.join("twin_sensors.json"));
    std::fs::write(&ga, sensors("cornell/")).expect("write");
    std::fs::write(&gb, sensors("")).expect("write");
    let imported = load_files(&root().join("scenes/cornell.json"), &ga).expect("loads");
    let written = load_files(&twin, &gb).expect("loads");
    let a = measure(&imported, Strategies::Bdpt, 11, 6000);
    let b = measure(&written, Strategies::Bdpt, 12, 6000);
    let mut zs = Vec::new();
    for (g, (ba, bb)) in a.iter().zip(&b).enumerate() {
        assert_eq!(ba.len(), bb.len(), "group {g}: bins");
        for (k, (&(va, sa), &(vb, sb))) in ba.iter().zip(bb).enumerate() {
            let z = (va - vb) / (sa * sa + sb * sb).sqrt();
            println!("group {g} bin {k}: imported {va:.6} ± {sa:.1e}, written {vb:.6} ± {sb:.1e}, z = {z:+.2}");
            assert!(va > 0.0 && vb > 0.0, "group {g} bin {k}: nothing measured");
            assert!(
                z.abs() <= 4.0 && (va / vb - 1.0).abs() <= 0.02,
                "group {g} bin {k}: {va} ± {sa} vs {vb} ± {sb}"
            );
            zs.push(z);
        }
    }
    assert_eq!(zs.len(), 1 + 2 + 2 + 1 + 1);
    let mean = zs.iter().sum::<f64>() / zs.len() as f64;
    // The mean of 7 independent unit normals has σ = 0.38.
    assert!(mean.abs() <= 1.2, "mean z {mean:+.2} over {zs:?}");
}

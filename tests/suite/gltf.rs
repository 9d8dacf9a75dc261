//! glTF 2.0 import (issue 4 §3, issue 3 §5; docs/gltf.md): the shipped
//! Cornell box, node transforms with mirroring, the material and light
//! mapping, clear errors for bad files, `from_gltf` cameras, and a run of
//! the imported box through the command line.

use crate::support::gltf_builder as builder;
use crate::support::gltf_files as files;

use builder::{cornell, Builder, D, H, LIGHT, LIGHT_RADIANCE, W};
use files::{load, root, scene_with, tmp};
use glam::{DMat3, DMat4, DQuat, DVec3};
use radsense::estimator::Strategies;
use radsense::input::*;
use radsense::run::{run, Settings};
use radsense::scene::Scene;
use serde_json::json;

/// (area, unit normal) of every triangle of a triangles shape.
fn triangles(s: &ShapeDesc) -> Vec<(f64, DVec3, [DVec3; 3])> {
    let ShapeGeometry::Triangles { positions, indices } = &s.geometry else {
        panic!("{} is not triangles", s.name)
    };
    indices
        .iter()
        .map(|t| {
            let p = t.map(|i| positions[i as usize]);
            let c = (p[1] - p[0]).cross(p[2] - p[0]);
            (0.5 * c.length(), c.normalize(), p)
        })
        .collect()
}

#[test]
fn shipped_cornell_file_is_the_generated_one() {
    let path = root().join("scenes/cornell.gltf");
    let text = cornell().embedded();
    if std::env::var_os("RADSENSE_WRITE_GLTF").is_some() {
        std::fs::write(&path, &text).expect("write scenes/cornell.gltf");
    }
    let shipped = std::fs::read_to_string(&path).expect("scenes/cornell.gltf");
    assert!(
        shipped == text,
        "scenes/cornell.gltf differs from tests/suite/support/gltf_builder.rs::cornell(); \
         regenerate with RADSENSE_WRITE_GLTF=1 cargo test --release cornell"
    );
}

#[test]
fn cornell_box_imports_with_areas_normals_materials_and_emitter() {
    let s = load(root().join("scenes/cornell.json").to_str().expect("utf-8")).expect("loads");
    let (w, h, d) = (f64::from(W), f64::from(H), f64::from(D));
    let [x0, x1, z0, z1, _] = LIGHT.map(f64::from);
    let centre = DVec3::new(w / 2.0, h / 2.0, d / 2.0);
    // (name, area, inward normal, reflectance, emission)
    let expect = [
        ("cornell/floor", w * d, DVec3::Y, 0.73, None),
        ("cornell/ceiling", w * d, -DVec3::Y, 0.73, None),
        ("cornell/back", w * h, -DVec3::Z, 0.73, None),
        (
            "cornell/red",
            d * h,
            -DVec3::X,
            0.2126 * 0.65 + 0.7152 * 0.05 + 0.0722 * 0.05,
            None,
        ),
        (
            "cornell/green",
            d * h,
            DVec3::X,
            0.2126 * 0.12 + 0.7152 * 0.45 + 0.0722 * 0.15,
            None,
        ),
        (
            "cornell/light",
            (x1 - x0) * (z1 - z0),
            -DVec3::Y,
            0.78,
            Some(f64::from(LIGHT_RADIANCE)),
        ),
    ];
    assert_eq!(s.shapes.len(), expect.len());
    for (shape, (name, area, normal, refl, emission)) in s.shapes.iter().zip(expect) {
        assert_eq!(shape.name, name);
        let tris = triangles(shape);
        let total: f64 = tris.iter().map(|t| t.0).sum();
        assert!(
            (total - area).abs() < 1e-6 * area,
            "{name}: area {total} vs {area}"
        );
        for (_, n, p) in &tris {
            assert!((*n - normal).length() < 1e-6, "{name}: normal {n}");
            // Fronts face the inside of the box.
            assert!(n.dot(centre - p[0]) > 0.0, "{name} faces outward");
        }
        match s.materials[shape.material].kind {
            MaterialKind::Diffuse { reflectance } => {
                assert!(
                    (reflectance - refl).abs() < 1e-6,
                    "{name}: {reflectance} vs {refl}"
                )
            }
            ref k => panic!("{name}: {k:?}"),
        }
        match (shape.emission, emission) {
            (Some(a), Some(b)) => assert!((a - b).abs() < 1e-6 * b, "{name}: {a}"),
            (a, b) => assert_eq!(a, b, "{name}"),
        }
        assert!(!shape.two_sided);
    }
    assert_eq!(s.materials[s.shapes[0].material].name, "cornell/white");
    assert_eq!(s.imports.len(), 1);
    assert_eq!(s.imports[0].shapes, 0..6);
    assert!(s.warnings().is_empty(), "{:?}", s.warnings());
    let cam = &s.imports[0].cameras[0];
    assert_eq!((cam.name.as_str(), cam.node.as_str()), ("camera", "camera"));
    assert!((cam.forward - DVec3::Z).length() < 1e-6 && (cam.up - DVec3::Y).length() < 1e-6);
    assert!((cam.position - DVec3::new(w / 2.0, h / 2.0, -0.8)).length() < 1e-6);
}

/// A builder with one triangle (0,0,0) (1,0,0) (0,1,0), front +z, under a
/// parent node `parent` and a child node `child` (a TRS object).
fn transformed(parent: serde_json::Value, child: serde_json::Value) -> Builder {
    let mut b = Builder {
        materials: vec![
            json!({ "name": "grey", "pbrMetallicRoughness": { "metallicFactor": 0.0 } }),
        ],
        ..Builder::default()
    };
    let mesh = b.mesh(
        "tri",
        &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        None,
        Some(0),
    );
    let mut c = child;
    c["mesh"] = json!(mesh);
    c["name"] = json!("child");
    let ci = b.node(c);
    let mut p = parent;
    p["children"] = json!([ci]);
    b.node(p);
    b
}

fn trs(t: [f64; 3], r: DQuat, s: [f64; 3]) -> (serde_json::Value, DMat4) {
    let j = json!({ "translation": t, "rotation": [r.x, r.y, r.z, r.w], "scale": s });
    let m = DMat4::from_scale_rotation_translation(s.into(), r, t.into());
    (j, m)
}

#[test]
fn node_transforms_with_mirroring_keep_positions_and_fronts() {
    let (pj, pm) = trs(
        [1.0, 2.0, 3.0],
        DQuat::from_rotation_z(0.5 * std::f64::consts::PI),
        [1.0, 1.0, 1.0],
    );
    let r = DQuat::from_axis_angle(DVec3::new(1.0, 1.0, 0.0).normalize(), 0.7);
    let (cj, cm) = trs([0.5, -1.0, 0.0], r, [2.0, -1.0, 0.5]);
    let b = transformed(pj, cj);
    let m = pm * cm;
    assert!(DMat3::from_mat4(m).determinant() < 0.0);
    let bin = b.bin.clone();
    // The same document three ways: embedded, external .bin, .glb.
    let variants = [
        scene_with(&[("t.gltf", b.embedded().as_bytes())], "t.gltf"),
        scene_with(
            &[
                ("t.gltf", b.external("t data.bin").as_bytes()),
                ("t data.bin", &bin),
            ],
            "t.gltf",
        ),
        scene_with(&[("t.glb", &b.glb())], "t.glb"),
    ];
    let local = [DVec3::ZERO, DVec3::X, DVec3::Y];
    let normal = (DMat3::from_mat4(m).inverse().transpose() * DVec3::Z).normalize();
    for path in &variants {
        let s = load(path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.shapes.len(), 1);
        assert_eq!(s.shapes[0].name, "m/child");
        let ShapeGeometry::Triangles { positions, .. } = &s.shapes[0].geometry else {
            panic!()
        };
        for (p, q) in positions.iter().zip(local) {
            let want = m.transform_point3(q);
            assert!((*p - want).length() < 1e-5, "{p} vs {want}");
        }
        let (_, n, _) = triangles(&s.shapes[0])[0];
        assert!((n - normal).length() < 1e-5, "front {n} vs {normal}");
    }
    // Without the mirroring the winding is kept as it is.
    let (cj, cm) = trs([0.0; 3], r, [2.0, 1.0, 0.5]);
    let b = transformed(json!({}), cj);
    let s = load(&scene_with(
        &[("t.gltf", b.embedded().as_bytes())],
        "t.gltf",
    ))
    .expect("loads");
    let (_, n, _) = triangles(&s.shapes[0])[0];
    let want = (DMat3::from_mat4(cm).inverse().transpose() * DVec3::Z).normalize();
    assert!((n - want).length() < 1e-5);
}

#[test]
fn materials_lights_and_unmapped_features() {
    let mut b = Builder {
        materials: vec![
            json!({ "name": "metal", "pbrMetallicRoughness": { "baseColorFactor": [0.9, 0.9, 0.9, 1], "metallicFactor": 1.0, "roughnessFactor": 0.3 } }),
            json!({ "name": "glass", "pbrMetallicRoughness": { "metallicFactor": 0.0, "roughnessFactor": 0.0 },
                "extensions": { "KHR_materials_transmission": { "transmissionFactor": 1.0 }, "KHR_materials_ior": { "ior": 1.33 } } }),
            json!({ "name": "lamp", "doubleSided": true, "emissiveFactor": [1.0, 0.0, 0.0],
                "pbrMetallicRoughness": { "metallicFactor": 0.0, "baseColorTexture": { "index": 0 } } }),
        ],
        ..Builder::default()
    };
    b.extensions_used = [
        "KHR_materials_transmission",
        "KHR_materials_ior",
        "KHR_lights_punctual",
        "KHR_materials_clearcoat",
    ]
    .map(String::from)
    .to_vec();
    b.extra.insert("textures".into(), json!([{ "source": 0 }]));
    b.extra
        .insert("images".into(), json!([{ "uri": "wood.png" }]));
    b.lights = vec![
        json!({ "name": "bulb", "type": "point", "intensity": 683.0, "color": [1.0, 1.0, 1.0] }),
        json!({ "type": "spot", "intensity": 1366.0, "spot": { "outerConeAngle": 0.5, "innerConeAngle": 0.375 } }),
        json!({ "type": "directional", "intensity": 6830.0 }),
    ];
    let tri = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    for m in 0..3 {
        let mesh = b.mesh(&format!("mesh{m}"), &tri, None, Some(m));
        b.node(json!({ "mesh": mesh }));
    }
    // The textured lamp's texture coordinates; vertex colours on the metal.
    let uv = b.floats(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
    b.meshes[2]["primitives"][0]["attributes"]["TEXCOORD_0"] = json!(uv);
    let colours = b.floats(&[[1.0, 1.0, 1.0]; 3]);
    b.meshes[0]["primitives"][0]["attributes"]["COLOR_0"] = json!(colours);
    let nomat = b.mesh("plain", &tri, None, None);
    b.node(json!({ "name": "plain", "mesh": nomat }));
    let mut lines = b.mesh("lines", &tri[..2], None, None);
    b.meshes[lines]["primitives"][0]["mode"] = json!(1);
    b.node(json!({ "name": "wire", "mesh": lines }));
    lines = b.mesh("unused", &tri, None, None);
    let _ = lines;
    b.node(json!({ "name": "lamp", "translation": [0, 0, 2], "extensions": { "KHR_lights_punctual": { "light": 0 } } }));
    b.node(json!({ "translation": [1, 0, 2], "extensions": { "KHR_lights_punctual": { "light": 1 } } }));
    b.node(json!({ "rotation": [std::f64::consts::FRAC_1_SQRT_2, 0, 0, std::f64::consts::FRAC_1_SQRT_2], "extensions": { "KHR_lights_punctual": { "light": 2 } } }));
    b.scene = Some(vec![0, 1, 2, 3, 4, 5, 6, 7]);
    // A grey texture: sRGB level 188 and white, mean linear 0.7514.
    let wood = crate::support::gltf_files::png(2, 1, 3, &[188, 188, 188, 255, 255, 255]);
    let s = load(&scene_with(
        &[("m.gltf", b.embedded().as_bytes()), ("wood.png", &wood)],
        "m.gltf",
    ))
    .expect("loads");
    let names: Vec<&str> = s.shapes.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["m/mesh0", "m/mesh1", "m/mesh2", "m/plain"]);
    let kind = |i: usize| &s.materials[s.shapes[i].material].kind;
    assert_eq!(
        kind(0),
        &MaterialKind::Conductor {
            roughness: 0.3f32 as f64,
            reflectance: kind_f(0.9)
        }
    );
    assert_eq!(
        kind(1),
        &MaterialKind::Dielectric {
            ior: 1.33f32 as f64
        }
    );
    let grey = (crate::support::gltf_files::srgb_level_to_linear(188) + 1.0) / 2.0;
    match kind(2) {
        MaterialKind::Diffuse { reflectance } => {
            assert!((reflectance - grey).abs() < 1e-6, "{reflectance} vs {grey}")
        }
        k => panic!("{k:?}"),
    }
    assert_eq!(
        kind(3),
        &MaterialKind::Conductor {
            roughness: 1.0,
            reflectance: 1.0
        }
    );
    assert!((s.shapes[2].emission.expect("emits") - 0.2126).abs() < 1e-6);
    assert!(s.shapes[2].two_sided);
    assert_eq!(s.lights.len(), 3);
    match &s.lights[0] {
        LightDesc::Point {
            position,
            intensity,
        } => {
            assert!((*position - DVec3::new(0.0, 0.0, 2.0)).length() < 1e-9);
            assert!(
                (intensity - 1.0).abs() < 1e-6,
                "683 cd = 1 W/sr, got {intensity}"
            );
        }
        l => panic!("{l:?}"),
    }
    match &s.lights[1] {
        LightDesc::Spot {
            direction,
            intensity,
            half_angle_deg,
            ..
        } => {
            assert!((*direction + DVec3::Z).length() < 1e-9);
            assert!(
                (intensity - 2.0).abs() < 1e-6
                    && (half_angle_deg - 0.5f64.to_degrees()).abs() < 1e-4
            );
        }
        l => panic!("{l:?}"),
    }
    match &s.lights[2] {
        LightDesc::Directional {
            direction,
            irradiance,
        } => {
            // −Z rotated a quarter turn about +x points along +y.
            assert!((*direction - DVec3::Y).length() < 1e-6, "{direction}");
            assert!((irradiance - 10.0).abs() < 1e-5);
        }
        l => panic!("{l:?}"),
    }
    let w = s.warnings().join("\n");
    for phrase in [
        "extension KHR_materials_clearcoat is used but not mapped",
        "meshes[0] (\"mesh0\").primitives[0]: vertex colours (COLOR_0) not mapped",
        "mode Lines is not mapped",
        "meshes not used by any node of the imported scene, not imported: unused",
        "no material: the glTF default material",
    ] {
        assert!(w.contains(phrase), "missing {phrase:?} in\n{w}");
    }
    assert!(w.starts_with(&s.file), "{w}");
    assert!(
        !w.contains("innerConeAngle"),
        "¾ of outer is the mapped falloff: {w}"
    );
}

fn kind_f(x: f32) -> f64 {
    // Luminance of a grey f32 colour, as the import computes it.
    let x = f64::from(x);
    0.2126 * x + 0.7152 * x + 0.0722 * x
}

/// The Cornell scene with the given sensors JSON.
fn cornell_scene(sensors: &str) -> Scene {
    let path = root().join("scenes/cornell.json");
    let desc = load(path.to_str().expect("utf-8")).expect("loads");
    let s = parse_sensors(sensors, "sensors.json", &desc).unwrap_or_else(|e| panic!("{e}"));
    Scene::build(&desc, &s).expect("builds")
}

#[test]
fn gltf_camera_matches_the_hand_written_thin_lens() {
    let g = r#"{ "sensors": [ { "name": "c", "type": "thin_lens", "from_gltf": "camera",
                 "resolution": [16, 16], "aperture_radius": 0.01, "focus_distance": 1.0 } ] }"#;
    let f = |x: f32| f64::from(x);
    let yfov = f64::from((2.0 * (12.5f64 / 35.0).atan()) as f32);
    let (px, py) = (f(W / 2.0), f(H / 2.0));
    let hand = format!(
        r#"{{ "sensors": [ {{ "name": "c", "type": "thin_lens", "position": [{px}, {py}, {pz}],
             "look_at": [{px}, {py}, {lz}], "up": [0, 1, 0], "fov_deg": {fov},
             "resolution": [16, 16], "aperture_radius": 0.01, "focus_distance": 1.0 }} ] }}"#,
        pz = f(-0.8),
        lz = f(-0.8) + 1.0,
        fov = yfov.to_degrees()
    );
    let (a, b) = (cornell_scene(g), cornell_scene(&hand));
    let cam = |s: &Scene| match &s.sensors[0].kind {
        radsense::sensor::SensorKind::Camera(c) => c.clone(),
        _ => panic!("not a camera"),
    };
    let (ca, cb) = (cam(&a), cam(&b));
    for (u, v) in [
        (ca.position, cb.position),
        (ca.forward, cb.forward),
        (ca.up, cb.up),
        (ca.right, cb.right),
    ] {
        assert!((u - v).length() < 1e-12, "{u} vs {v}");
    }
    assert!((ca.tan_half - cb.tan_half).length() < 1e-12);
    let pixels = |s: &Scene| {
        let r = run(s, &Settings::fixed(Strategies::Bdpt, 7, 8), &mut |_, _| {});
        (0..r.groups[0].tally.bins())
            .map(|i| r.groups[0].tally.mean(i))
            .collect::<Vec<f64>>()
    };
    let (pa, pb) = (pixels(&a), pixels(&b));
    let worst = pa
        .iter()
        .zip(&pb)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "pixels differ by {worst}");
    assert!(pa.iter().any(|&x| x > 1.0));
}

#[test]
fn cli_runs_the_imported_cornell_box() {
    let out = tmp().join("out.json");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_radsense"))
        .args([
            "run",
            "scenes/cornell.json",
            "--sensors",
            "sensors/cornell.json",
            "--spp",
            "16",
            "-q",
            "-o",
        ])
        .arg(&out)
        .current_dir(root())
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).expect("out")).expect("json");
    let m = v["measurements"].as_array().expect("measurements");
    assert_eq!(m.len(), 1 + 64 * 64);
    let floor = m[0]["value"].as_f64().expect("value");
    assert_eq!(m[0]["unit"], "W m^-2");
    // About L_e A / h² ≈ 0.45 W m⁻² directly below the light, plus interreflection.
    assert!(floor > 0.2 && floor < 2.0, "floor irradiance {floor}");
    // Row 9, column 32 of the image sees the light: about L_e = 10.
    let px = &m[1 + 9 * 64 + 32];
    assert_eq!(px["unit"], "W m^-2 sr^-1");
    let l = px["value"].as_f64().expect("value");
    assert!((9.0..12.5).contains(&l), "light pixel {l}");
}

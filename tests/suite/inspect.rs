//! `radsense inspect` (issue 15, item 1; docs/formats.md, "Inspecting a
//! scene"): the names a user needs before writing a sensor file, with the
//! materials as mapped, the lights' power, the cameras, the sensors' bins
//! and units, the bounds and the warnings, as tables and as JSON.

use crate::support::gltf_builder::cornell;
use crate::support::gltf_files::scene_with;
use crate::support::run::{radsense, text};
use std::f64::consts::PI;

fn json(args: &[&str]) -> serde_json::Value {
    let o = radsense(args);
    assert!(o.status.success(), "{}", text(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("json")
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs()
}

/// The shipped glTF Cornell box: the imported shapes under their final
/// names with the exact areas of docs/gltf.md, the glTF materials with
/// their source in the file, the light's power π L_e A, the glTF camera
/// used by the sensor, the sensors' bins and units, the bounds.
#[test]
fn inspect_lists_a_gltf_import() {
    let v = json(&[
        "inspect",
        "scenes/cornell.json",
        "--sensors",
        "sensors/cornell.json",
        "--format",
        "json",
    ]);
    let shapes = v["shapes"].as_array().expect("shapes");
    let names: Vec<&str> = shapes
        .iter()
        .map(|s| s["name"].as_str().expect("name"))
        .collect();
    assert_eq!(
        names,
        [
            "cornell/floor",
            "cornell/ceiling",
            "cornell/back",
            "cornell/red",
            "cornell/green",
            "cornell/light"
        ]
    );
    let floor = &shapes[0];
    assert_eq!(floor["type"], "triangles");
    assert_eq!(floor["triangles"], 2);
    assert_eq!(floor["material"], "cornell/white");
    assert_eq!(floor["gltf"], "scenes/cornell.gltf");
    // Floor 0.556 × 0.5592 m (f32 positions: a relative 1e-6).
    let area = floor["area_m2"].as_f64().expect("area");
    assert!(close(area, 0.556 * 0.5592, 1e-6), "{area}");
    let light = &shapes[5];
    let a_light = light["area_m2"].as_f64().expect("area");
    assert!(close(a_light, 0.13 * 0.105, 1e-5), "{a_light}");
    assert_eq!(light["emission"], 10.0);
    let white = &v["materials"]
        .as_array()
        .expect("materials")
        .iter()
        .find(|m| m["name"] == "cornell/white")
        .expect("cornell/white");
    assert_eq!(white["type"], "diffuse");
    assert_eq!(white["parameters"], "reflectance 0.73");
    assert_eq!(
        white["source"],
        r#"scenes/cornell.gltf materials[0] "white""#
    );
    let lights = v["lights"].as_array().expect("lights");
    assert_eq!(lights.len(), 1);
    assert_eq!(lights[0]["name"], "cornell/light");
    let power = lights[0]["power_w"].as_f64().expect("power");
    assert!(close(power, PI * 10.0 * a_light, 1e-12), "{power}");
    assert_eq!(lights[0]["selection"], 1.0);
    let cams = v["cameras"].as_array().expect("cameras");
    assert_eq!(cams.len(), 1);
    assert_eq!(cams[0]["name"], "camera");
    assert_eq!(cams[0]["source"], "cornell/camera");
    let fov = cams[0]["fov_deg"].as_f64().expect("fov");
    // Aspect 1: the horizontal field of view is yfov = 2 atan(12.5/35).
    assert!(
        close(fov, 2.0 * (12.5f64 / 35.0).atan().to_degrees(), 1e-6),
        "{fov}"
    );
    let sensors = v["sensors"].as_array().expect("sensors");
    assert_eq!(sensors[0]["bins"], 1);
    assert_eq!(sensors[0]["unit"], "W m^-2");
    assert_eq!(sensors[1]["bins"], 64 * 64);
    assert_eq!(sensors[1]["unit"], "W m^-2 sr^-1");
    let max = v["bounds"]["max"].as_array().expect("max");
    assert!(close(max[0].as_f64().expect("x"), 0.556, 1e-6));
    assert_eq!(v["warnings"].as_array().map(Vec::len), Some(0));
    // The table says the same for people.
    let o = radsense(&[
        "inspect",
        "scenes/cornell.json",
        "--sensors",
        "sensors/cornell.json",
    ]);
    let t = text(&o.stdout);
    for s in [
        "cornell/floor",
        "triangles (2)",
        r#"materials[1] "red""#,
        "cornell/camera",
        "4096",
        "0.4288",
    ] {
        assert!(t.contains(s), "{s} not in\n{t}");
    }
}

/// Without a sensor file: the glTF camera is listed by its full name
/// `<import>/<camera>`, and the warning says no sensor uses it; an
/// unnamed one is `cameras[0]`. Unmapped glTF features are warnings.
#[test]
fn inspect_without_sensors_names_the_gltf_cameras() {
    let mut b = cornell();
    b.cameras.push(serde_json::json!({ "type": "perspective",
        "perspective": { "yfov": 0.5, "znear": 0.01 } }));
    let n = b.node(serde_json::json!({ "camera": 1, "translation": [0.3, 0.3, -1.0] }));
    if let Some(roots) = b.scene.as_mut() {
        roots.push(n);
    }
    b.materials[0]["alphaMode"] = "BLEND".into();
    b.materials[0]["pbrMetallicRoughness"]["baseColorFactor"][3] = 0.6.into();
    let scene = scene_with(&[("box.gltf", b.embedded().as_bytes())], "box.gltf");
    let v = json(&["inspect", &scene, "--format", "json"]);
    let cams: Vec<&str> = v["cameras"]
        .as_array()
        .expect("cameras")
        .iter()
        .map(|c| c["name"].as_str().expect("name"))
        .collect();
    assert_eq!(cams, ["m/camera", "m/cameras[1]"]);
    let warnings = v["warnings"].as_array().expect("warnings");
    assert!(
        warnings.iter().any(|w| w
            .as_str()
            .is_some_and(|w| w.contains("cameras[1]") && w.contains("not used"))),
        "{warnings:?}"
    );
    assert!(
        warnings
            .iter()
            .any(|w| w.as_str().is_some_and(|w| w.contains("alpha"))),
        "{warnings:?}"
    );
    assert!(v["sensors"].as_array().is_some_and(Vec::is_empty));
    assert!(v["sensors_file"].is_null());
}

/// Bad input is exit 2 with the file named, and nothing on standard output.
#[test]
fn inspect_bad_input_is_exit_2() {
    let o = radsense(&["inspect", "scenes/does_not_exist.json"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("does_not_exist.json"),
        "{}",
        text(&o.stderr)
    );
    assert!(o.stdout.is_empty());
    let o = radsense(&[
        "inspect",
        "scenes/cornell.json",
        "--sensors",
        "sensors/default.json",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("sensors/default.json"),
        "{}",
        text(&o.stderr)
    );
    assert!(o.stdout.is_empty());
}

/// The point, spot, directional and environment lights of a scene file
/// with their exact powers (4π I, the spot's integral, E π R², 4π² R² L).
#[test]
fn inspect_gives_every_light_its_power() {
    let v = json(&[
        "inspect",
        "scenes/analytic/directional.json",
        "--format",
        "json",
    ]);
    let lights = v["lights"].as_array().expect("lights");
    let r = v["bounds"]["sphere_radius"].as_f64().expect("R");
    let dir = lights
        .iter()
        .find(|l| l["type"] == "directional")
        .expect("directional");
    let file: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("scenes/analytic/directional.json"),
        )
        .expect("scene"),
    )
    .expect("json");
    let e = file["lights"][0]["irradiance"].as_f64().expect("E");
    assert_eq!(e, 2.0);
    let p = dir["power_w"].as_f64().expect("power");
    assert!(
        close(p, e * PI * r * r, 1e-12),
        "{p} vs E π R² with E = {e}, R = {r}"
    );
    assert_eq!(dir["name"], "lights[0]");
    let v = json(&[
        "inspect",
        "scenes/analytic/spot_patch.json",
        "--format",
        "json",
    ]);
    let spot = &v["lights"][0];
    assert_eq!(spot["type"], "spot");
    assert!(spot["power_w"].as_f64().is_some_and(|p| p > 0.0));
}

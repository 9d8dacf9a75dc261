//! Helpers shared by the input-validation test crates
//! (tests/suite/input_errors.rs, tests/suite/sensor_errors.rs); each uses a subset.
//!
//! Case tables are one case per line: `(document, field, phrase)` where the
//! error must have exactly `field` and a message containing `phrase`.
#![allow(dead_code)]

use glam::DVec3;
use radsense::input::*;

pub const SCENE: &str = "scenes/x.json";
pub const SENSORS: &str = "sensors/s.json";

pub fn check(
    result: Result<impl std::fmt::Debug, InputError>,
    file: &str,
    field: &str,
    phrase: &str,
) -> InputError {
    let err = match result {
        Ok(desc) => panic!("expected an error at {field:?}, got {desc:?}"),
        Err(e) => e,
    };
    assert_eq!(
        (err.file.as_str(), err.field.as_str()),
        (file, field),
        "{err}"
    );
    assert!(err.message.contains(phrase), "{err:?} lacks {phrase:?}");
    err
}

/// Parses `json` as a scene that must fail at `field` with `phrase`.
pub fn scene_err(json: &str, field: &str, phrase: &str) -> InputError {
    check(parse_scene(json, SCENE), SCENE, field, phrase)
}

pub fn scene_ok(json: &str) -> SceneDesc {
    parse_scene(json, SCENE).unwrap_or_else(|e| panic!("{e}"))
}

/// A scene with one material "white" and the given shapes JSON (an array).
pub fn with_shapes(shapes: &str) -> String {
    let white = r#""white": { "type": "diffuse", "reflectance": 0.5 }"#;
    format!(r#"{{ "materials": {{ {white} }}, "shapes": {shapes} }}"#)
}

/// A scene with the given single shape, which must fail.
pub fn shape_err(shape: &str, field: &str, phrase: &str) -> InputError {
    scene_err(&with_shapes(&format!("[{shape}]")), field, phrase)
}

/// The one shape of a scene with the given single shape.
pub fn shape_ok(shape: &str) -> ShapeDesc {
    scene_ok(&with_shapes(&format!("[{shape}]")))
        .shapes
        .remove(0)
}

pub fn light_err(light: &str, field: &str, phrase: &str) -> InputError {
    scene_err(&format!(r#"{{ "lights": [{light}] }}"#), field, phrase)
}

/// The scene sensors are checked against: shapes lamp, floor (rectangles),
/// ball (sphere), tri (triangles).
#[rustfmt::skip]
pub fn test_scene() -> SceneDesc {
    scene_ok(&with_shapes(r#"[
        { "name": "lamp", "type": "rectangle", "center": [0, 0, 1], "u": [0.5, 0, 0], "v": [0, -0.5, 0], "material": "white" },
        { "name": "floor", "type": "rectangle", "center": [0, 0, 0], "u": [0.5, 0, 0], "v": [0, 0.5, 0], "material": "white" },
        { "name": "ball", "type": "sphere", "center": [0, 0, 0.3], "radius": 0.2, "material": "white" },
        { "name": "tri", "type": "triangles", "positions": [[0,0,0],[1,0,0],[0,1,0]], "indices": [[0, 1, 2]], "material": "white" }
    ]"#))
}

pub fn sensors_err(json: &str, field: &str, phrase: &str) -> InputError {
    check(
        parse_sensors(json, SENSORS, &test_scene()),
        SENSORS,
        field,
        phrase,
    )
}

/// A sensor file with the given single sensor, which must fail.
pub fn sensor_err(sensor: &str, field: &str, phrase: &str) -> InputError {
    sensors_err(&format!(r#"{{ "sensors": [{sensor}] }}"#), field, phrase)
}

/// The kind of the one sensor of a file with the given single sensor.
pub fn sensor_ok(sensor: &str) -> SensorSpec {
    let json = format!(r#"{{ "sensors": [{sensor}] }}"#);
    let s = parse_sensors(&json, SENSORS, &test_scene()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.sensors.len(), 1);
    s.sensors[0].kind.clone()
}

pub fn v(x: f64, y: f64, z: f64) -> DVec3 {
    DVec3::new(x, y, z)
}

pub const SPHERE: &str = r#""type": "sphere", "center": [0,0,0], "radius": 1, "material": "white""#;

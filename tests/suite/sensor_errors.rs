//! Sensor file validation: every rule has a bad document here (case
//! tables as in tests/suite/input_errors.rs), and good documents parse to the
//! expected sensor kinds.

use crate::support::input as support;

use glam::DVec3;
use radsense::input::*;
use support::*;

// ---------------------------------------------------------------- sensors

#[test]
#[rustfmt::skip]
fn sensors_top_level_names_and_types() {
    sensors_err("{}", "sensors", "missing required field");
    sensors_err(r#"{ "sensors": [], "scene": "x" }"#, "scene", "unknown field; expected one of sensors");
    sensors_err(r#"{ "sensors": {} }"#, "sensors", "expected an array");
    sensors_err(r#"{ "sensors": [ 1 ] }"#, "sensors[0]", "expected an object, got 1");
    sensors_err("{ \"sensors\": [\n", "", "line 2, column 0: malformed JSON");
    assert!(parse_sensors(r#"{ "sensors": [] }"#, SENSORS, &test_scene()).unwrap().sensors.is_empty());
    let probe = r#""type": "fluence_probe", "points": [ { "position": [0,0,0] } ]"#;
    let twice = format!(r#"{{ "sensors": [ {{ "name": "p", {probe} }}, {{ "name": "p", {probe} }} ] }}"#);
    sensors_err(&twice, "sensors[1].name", "duplicate sensor name \"p\": sensors[0] already has it");
    sensor_err(&format!(r#"{{ "name": "", {probe} }}"#), "sensors[0].name", "must not be empty");
    sensor_err(&format!(r#"{{ {probe} }}"#), "sensors[0].name", "missing required field");
    sensor_err(r#"{ "name": "c", "type": "thin_lens" }"#, "sensors[0].position", "missing required field");
    sensor_err(r#"{ "name": "c", "type": "camera" }"#, "sensors[0].type", "unknown sensor type \"camera\"; expected one of patches, irradiance_probe, fluence_probe, radiance_meter");
    sensor_err(r#"{ "name": "c", "on": "floor" }"#, "sensors[0].type", "missing required field");
    sensor_err(r#"{ "name": "c", "tipe": "patches" }"#, "sensors[0].tipe", "did you mean \"type\"?");
}

#[test]
#[rustfmt::skip]
fn patches_on_or_rectangle() {
    let e = sensor_err(r#"{ "name": "f", "type": "patches", "on": "flor" }"#, "sensors[0].on", "no shape named \"flor\" in scenes/x.json (shapes: ball, floor, lamp, tri)");
    assert_eq!(e.to_string(), "sensors/s.json: sensors[0].on: no shape named \"flor\" in scenes/x.json (shapes: ball, floor, lamp, tri); did you mean \"floor\"?");
    let on_floor = r#"{ "sensors": [ { "name": "f", "type": "patches", "on": "floor" } ] }"#;
    check(parse_sensors(on_floor, SENSORS, &scene_ok("{}")), SENSORS, "sensors[0].on", "no shape named \"floor\" in scenes/x.json (it has no shapes)");
    sensor_err(r#"{ "name": "f", "type": "patches" }"#, "sensors[0]", "needs exactly one of \"on\"");
    sensor_err(r#"{ "name": "f", "type": "patches", "on": "floor", "rectangle": { "center": [0,0,0], "u": [1,0,0], "v": [0,1,0] } }"#, "sensors[0]", "not both");
    sensor_err(r#"{ "name": "f", "type": "patches", "on": 3 }"#, "sensors[0].on", "expected a string");
    sensor_err(r#"{ "name": "f", "type": "patches", "rectangle": { "center": [0,0,0], "u": [1,0,0], "v": [2,0,0] } }"#, "sensors[0].rectangle", "zero-area rectangle");
    sensor_err(r#"{ "name": "f", "type": "patches", "rectangle": { "center": [0,0,0], "u": [1,0,0], "w": [0,1,0] } }"#, "sensors[0].rectangle.w", "unknown field; expected one of center, u, v");
    sensor_err(r#"{ "name": "f", "type": "patches", "rectangle": { "center": [0,0,0], "u": [1,0,0] } }"#, "sensors[0].rectangle.v", "missing required field");
    sensor_err(r#"{ "name": "f", "type": "patches", "rectangle": [0,0,0] }"#, "sensors[0].rectangle", "expected an object");
    sensor_err(r#"{ "name": "f", "type": "patches", "on": "floor", "size": 2 }"#, "sensors[0].size", "unknown field");
    let expected = SensorSpec::Patches { target: PatchTarget::On { shape: 2 }, grid: [1, 1], quantity: Quantity::Irradiance, two_sided: false, per_triangle: false };
    assert_eq!(sensor_ok(r#"{ "name": "f", "type": "patches", "on": "ball" }"#), expected);
}

#[test]
#[rustfmt::skip]
fn patches_grid() {
    let on = |shape: &str, grid: &str| format!(r#"{{ "name": "f", "type": "patches", "on": "{shape}", "grid": {grid} }}"#);
    sensor_err(&on("floor", "[0, 4]"), "sensors[0].grid[0]", "expected an integer >= 1, got 0");
    sensor_err(&on("floor", "[4, -1]"), "sensors[0].grid[1]", "integer >= 1");
    sensor_err(&on("floor", "[4]"), "sensors[0].grid", "expected a grid [nu, nv] of 2 integers >= 1, got an array of 1 element");
    sensor_err(&on("floor", "[100000, 100000]"), "sensors[0].grid", "too many patches");
    sensor_err(&on("ball", "[2, 2]"), "sensors[0].grid", "a grid other than [1, 1] needs a rectangle, but shape \"ball\" is a sphere");
    sensor_err(&on("tri", "[1, 2]"), "sensors[0].grid", "per_triangle");
    assert!(matches!(sensor_ok(&on("ball", "[1, 1]")), SensorSpec::Patches { grid: [1, 1], .. }));
    assert!(matches!(sensor_ok(&on("lamp", "[3, 2]")), SensorSpec::Patches { grid: [3, 2], .. }));
    let own = r#"{ "name": "f", "type": "patches", "rectangle": { "center": [0,0,0], "u": [1,0,0], "v": [0,1,0] }, "grid": [5, 1] }"#;
    assert!(matches!(sensor_ok(own), SensorSpec::Patches { grid: [5, 1], target: PatchTarget::Rectangle { .. }, .. }));
}

#[test]
#[rustfmt::skip]
fn patches_per_triangle_quantity_two_sided() {
    let p = |extra: &str| format!(r#"{{ "name": "f", "type": "patches", {extra} }}"#);
    let own = r#""rectangle": { "center": [0,0,0], "u": [1,0,0], "v": [0,1,0] }"#;
    sensor_err(&p(r#""on": "floor", "per_triangle": true"#), "sensors[0].per_triangle", "needs \"on\" a triangles shape, but shape \"floor\" is a rectangle");
    sensor_err(&p(&format!(r#"{own}, "per_triangle": true"#)), "sensors[0].per_triangle", "this sensor has its own rectangle");
    sensor_err(&p(r#""on": "tri", "per_triangle": 1"#), "sensors[0].per_triangle", "expected true or false, got 1");
    sensor_err(&p(r#""on": "floor", "quantity": "radiance""#), "sensors[0].quantity", "unknown quantity \"radiance\" for patches; expected one of irradiance, flux");
    sensor_err(&p(r#""on": "floor", "quantity": "flx""#), "sensors[0].quantity", "did you mean \"flux\"?");
    sensor_err(&p(r#""on": "floor", "two_sided": null"#), "sensors[0].two_sided", "expected true or false, got null");
    assert!(matches!(sensor_ok(&p(r#""on": "tri", "per_triangle": true"#)), SensorSpec::Patches { per_triangle: true, .. }));
    assert!(matches!(sensor_ok(&p(r#""on": "tri", "per_triangle": false"#)), SensorSpec::Patches { per_triangle: false, .. }));
    assert!(matches!(sensor_ok(&p(r#""on": "floor", "quantity": "flux""#)), SensorSpec::Patches { quantity: Quantity::Flux, .. }));
    assert!(matches!(sensor_ok(&p(r#""on": "floor", "two_sided": true"#)), SensorSpec::Patches { two_sided: true, .. }));
}

#[test]
#[rustfmt::skip]
fn probe_rules() {
    let irr = |points: &str| format!(r#"{{ "name": "p", "type": "irradiance_probe", "points": {points} }}"#);
    sensor_err(&irr("[]"), "sensors[0].points", "expected a non-empty array of points");
    sensor_err(r#"{ "name": "p", "type": "irradiance_probe" }"#, "sensors[0].points", "missing required field");
    sensor_err(&irr(r#"[ { "position": [0,0,0] } ]"#), "sensors[0].points[0].normal", "missing required field");
    sensor_err(&irr(r#"[ { "position": [0,0,0], "normal": [0,0,1] }, { "position": [0,0,0], "normal": [0,0,0] } ]"#), "sensors[0].points[1].normal", "non-zero direction");
    sensor_err(&irr(r#"[ { "position": [0,0,0], "normal": [0,0,1], "radius": 1 } ]"#), "sensors[0].points[0].radius", "unknown field; expected one of position, normal");
    sensor_err(&irr("[ [0,0,0] ]"), "sensors[0].points[0]", "expected an object");
    let k = sensor_ok(&irr(r#"[ { "position": [1,2,3], "normal": [0,0,5] }, { "position": [0,0,0], "normal": [-2,0,0] } ]"#));
    assert_eq!(k, SensorSpec::IrradianceProbe { points: vec![(v(1.0, 2.0, 3.0), DVec3::Z), (DVec3::ZERO, -DVec3::X)] });

    let flu = |points: &str| format!(r#"{{ "name": "p", "type": "fluence_probe", "points": {points} }}"#);
    sensor_err(&flu("[]"), "sensors[0].points", "non-empty array");
    sensor_err(&flu(r#"{ "position": [0,0,0] }"#), "sensors[0].points", "non-empty array of points");
    sensor_err(&flu(r#"[ { "position": [0,0,0], "normal": [0,0,1] } ]"#), "sensors[0].points[0].normal", "unknown field; expected one of position");
    sensor_err(&flu("[ { } ]"), "sensors[0].points[0].position", "missing required field");
    let k = sensor_ok(&flu(r#"[ { "position": [1,2,3] }, { "position": [0,0,0] } ]"#));
    assert_eq!(k, SensorSpec::FluenceProbe { points: vec![v(1.0, 2.0, 3.0), DVec3::ZERO] });
}

#[test]
#[rustfmt::skip]
fn radiance_meter_rules() {
    let meter = |extra: &str| format!(r#"{{ "name": "m", "type": "radiance_meter", "position": [0,0,0], "direction": [0,0,2]{extra} }}"#);
    sensor_err(&meter(r#", "half_angle_deg": 91"#), "sensors[0].half_angle_deg", "expected a number in [0, 90], got 91");
    sensor_err(&meter(r#", "half_angle_deg": -1"#), "sensors[0].half_angle_deg", "in [0, 90]");
    sensor_err(&meter(r#", "fov_deg": 3"#), "sensors[0].fov_deg", "unknown field; expected one of name, type, position, direction, half_angle_deg");
    sensor_err(r#"{ "name": "m", "type": "radiance_meter", "position": [0,0,0], "direction": [0,0,0] }"#, "sensors[0].direction", "non-zero direction");
    sensor_err(r#"{ "name": "m", "type": "radiance_meter", "direction": [0,0,1] }"#, "sensors[0].position", "missing required field");
    assert_eq!(sensor_ok(&meter("")), SensorSpec::RadianceMeter { position: DVec3::ZERO, direction: DVec3::Z, half_angle_deg: 0.0 });
    assert!(matches!(sensor_ok(&meter(r#", "half_angle_deg": 90"#)), SensorSpec::RadianceMeter { half_angle_deg: 90.0, .. }));
}

//! `thin_lens` sensor validation: every rule has a bad document here
//! (`(camera fields, field, phrase)`: the error must have exactly `field`
//! and a message containing `phrase`), and good documents parse to the
//! expected structs.

use glam::DVec3;
use radsense::input::*;
use radsense::sensor::thin_lens::Response;

const SENSORS: &str = "sensors/s.json";

fn scene() -> SceneDesc {
    parse_scene(r#"{ "materials": {}, "shapes": [] }"#, "scenes/x.json").expect("scene")
}

/// A camera with the given fields after `"name"` and `"type"`.
fn camera(fields: &str) -> String {
    format!(r#"{{ "sensors": [ {{ "name": "cam", "type": "thin_lens", {fields} }} ] }}"#)
}

const BASE: &str =
    r#""position": [0, -3, 0.5], "look_at": [0, 0, 0.5], "up": [0, 0, 1], "resolution": [4, 3]"#;

fn err(fields: &str, field: &str, phrase: &str) {
    match parse_sensors(&camera(fields), SENSORS, &scene()) {
        Ok(d) => panic!("expected an error at {field:?}, got {d:?}"),
        Err(e) => {
            assert_eq!((e.file.as_str(), e.field.as_str()), (SENSORS, field), "{e}");
            assert!(e.message.contains(phrase), "{e:?} lacks {phrase:?}");
        }
    }
}

fn ok(fields: &str) -> ThinLensDesc {
    let s = parse_sensors(&camera(fields), SENSORS, &scene()).unwrap_or_else(|e| panic!("{e}"));
    match &s.sensors[0].kind {
        SensorSpec::ThinLens(c) => c.clone(),
        k => panic!("not a camera: {k:?}"),
    }
}

#[test]
#[rustfmt::skip]
fn camera_fields_are_validated() {
    let b = BASE;
    err(r#""look_at": [0,0,0], "up": [0,0,1], "resolution": [4,3], "fov_deg": 40"#, "sensors[0].position", "missing required field");
    err(r#""position": [0,0,0], "up": [0,0,1], "resolution": [4,3], "fov_deg": 40"#, "sensors[0].look_at", "missing required field");
    err(r#""position": [0,0,0], "look_at": [0,0,0], "up": [0,0,1], "resolution": [4,3], "fov_deg": 40"#, "sensors[0].look_at", "must differ from position");
    err(r#""position": [0,0,0], "look_at": [0,0,1], "up": [0,0,2], "resolution": [4,3], "fov_deg": 40"#, "sensors[0].up", "parallel to the viewing direction");
    err(r#""position": [0,0,0], "look_at": [0,0,1], "up": [0,0,0], "resolution": [4,3], "fov_deg": 40"#, "sensors[0].up", "non-zero direction");
    err(r#""position": [0,0,0], "look_at": [0,0,1], "up": [0,1,0], "fov_deg": 40"#, "sensors[0].resolution", "missing required field");
    err(r#""position": [0,0,0], "look_at": [0,0,1], "up": [0,1,0], "resolution": [0, 3], "fov_deg": 40"#, "sensors[0].resolution[0]", "expected an integer >= 1, got 0");
    err(r#""position": [0,0,0], "look_at": [0,0,1], "up": [0,1,0], "resolution": [4], "fov_deg": 40"#, "sensors[0].resolution", "a resolution [w, h] of 2 integers");
    err(r#""position": [0,0,0], "look_at": [0,0,1], "up": [0,1,0], "resolution": [100000, 100000], "fov_deg": 40"#, "sensors[0].resolution", "too many pixels");
    err(b, "sensors[0].fov_deg", "missing required field");
    err(&format!("{b}, \"fov_deg\": 180"), "sensors[0].fov_deg", "in (0, 180) degrees");
    err(&format!("{b}, \"fov_deg\": \"wide\""), "sensors[0].fov_deg", "expected a finite number");
    err(&format!("{b}, \"fov_deg\": 40, \"aperture_radius\": -1"), "sensors[0].aperture_radius", "negative aperture radius");
    err(&format!("{b}, \"fov_deg\": 40, \"aperture_radius\": 0.1"), "sensors[0].focus_distance", "missing required field");
    err(&format!("{b}, \"fov_deg\": 40, \"aperture_radius\": 0.1, \"focus_distance\": 0"), "sensors[0].focus_distance", "expected a positive finite number");
    err(&format!("{b}, \"fov_deg\": 40, \"quantity\": \"radiant\""), "sensors[0].quantity", "did you mean \"radiance\"?");
    err(&format!("{b}, \"fov_deg\": 40, \"focal_length\": 0.05"), "sensors[0].focal_length", "only for the physical quantities");
    err(&format!("{b}, \"fov_deg\": 40, \"image\": \"cam.png\""), "sensors[0].image", "ending in .exr");
    err(&format!("{b}, \"fov_deg\": 40, \"lens_in_scene\": true"), "sensors[0].lens_in_scene", "cannot be hit");
    err(&format!("{b}, \"fov_deg\": 40, \"fov\": 40"), "sensors[0].fov", "unknown field; expected one of name, type, position");
    let phys = format!(r#"{b}, "quantity": "irradiance", "aperture_radius": 0.02, "focus_distance": 3"#);
    err(&format!("{phys}, \"fov_deg\": 40"), "sensors[0].fov_deg", "take focal_length and film_size");
    err(&phys, "sensors[0].focal_length", "missing required field");
    err(&format!("{phys}, \"focal_length\": 3"), "sensors[0].focal_length", "must be below focus_distance");
    err(&format!("{phys}, \"focal_length\": 0.05"), "sensors[0].film_size", "missing required field");
    err(&format!("{phys}, \"focal_length\": 0.05, \"film_size\": [0.036]"), "sensors[0].film_size", "a film size [w, h]");
    err(&format!("{phys}, \"focal_length\": 0.05, \"film_size\": [0.036, 0]"), "sensors[0].film_size[1]", "positive");
    let pin = format!(r#"{b}, "quantity": "flux", "focal_length": 0.05, "film_size": [0.036, 0.024]"#);
    err(&pin, "sensors[0].aperture_radius", "receives no irradiance");
}

#[test]
fn good_cameras_parse() {
    let c = ok(&format!(
        "{BASE}, \"fov_deg\": 40, \"aperture_radius\": 0.02, \"focus_distance\": 3, \"image\": \"cam.exr\""
    ));
    assert_eq!(c.position, DVec3::new(0.0, -3.0, 0.5));
    assert_eq!(c.resolution, [4, 3]);
    assert_eq!(c.quantity, Response::Radiance);
    assert_eq!((c.fov_deg, c.focal_length), (Some(40.0), None));
    assert_eq!(c.image.as_deref(), Some("cam.exr"));
    assert!(!c.lens_in_scene);
    // A pinhole needs no focus distance.
    let p = ok(&format!("{BASE}, \"fov_deg\": 40"));
    assert_eq!((p.aperture_radius, p.focus_distance), (0.0, 1.0));
    let f = ok(&format!(
        "{BASE}, \"quantity\": \"flux\", \"aperture_radius\": 0.02, \"focus_distance\": 3, \"focal_length\": 0.05, \"film_size\": [0.036, 0.024], \"lens_in_scene\": true"
    ));
    assert_eq!(f.quantity, Response::Flux);
    assert_eq!(f.film_size, Some([0.036, 0.024]));
    assert!(f.lens_in_scene);
}

//! glTF 2.0 import errors (docs/gltf.md): a missing, malformed or
//! unsupported file, a missing buffer, an index out of range, a degenerate
//! triangle: each an InputError at `shapes[i].file` naming the glTF detail.

use crate::support::gltf_builder as builder;
use crate::support::gltf_files as files;

use builder::Builder;
use files::{load, root, scene_with};
use radsense::input::*;
use serde_json::json;

fn err(path: &str, phrase: &str) {
    match load(path) {
        Ok(s) => panic!("expected an error with {phrase:?}, got {:?}", s.shapes),
        Err(e) => {
            assert!(e.file.ends_with("scene.json"), "{e}");
            assert_eq!(e.field, "shapes[0].file", "{e}");
            assert!(e.message.contains(phrase), "{e} lacks {phrase:?}");
        }
    }
}

#[test]
fn bad_files_give_clear_errors() {
    let one = |f: &dyn Fn(&mut Builder)| {
        let mut b = Builder::default();
        b.mesh(
            "tri",
            &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            Some(&[0, 1, 2]),
            None,
        );
        b.node(json!({ "mesh": 0 }));
        f(&mut b);
        b
    };
    err(
        &scene_with(&[], "none.gltf"),
        "none.gltf: cannot read the glTF file",
    );
    err(
        &scene_with(&[("x.gltf", b"{ not json")], "x.gltf"),
        "not a valid glTF 2.0 file",
    );
    err(
        &scene_with(&[("x.glb", b"glTF\x02\0\0\0\x0c\0\0\0")], "x.glb"),
        "not a valid glTF 2.0 file",
    );
    let b = one(&|_| {});
    err(
        &scene_with(&[("x.gltf", b.external("gone.bin").as_bytes())], "x.gltf"),
        "buffers[0]: cannot read",
    );
    let short = &b.bin[..10];
    err(
        &scene_with(
            &[("x.gltf", b.external("s.bin").as_bytes()), ("s.bin", short)],
            "x.gltf",
        ),
        "buffers[0] is too short",
    );
    let b = one(&|b| b.accessors[1]["bufferView"] = json!(7));
    err(
        &scene_with(&[("x.gltf", b.embedded().as_bytes())], "x.gltf"),
        "not a valid glTF 2.0 file",
    );
    // Index 5 of 3 vertices.
    let mut b = Builder::default();
    b.mesh(
        "tri",
        &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        Some(&[0, 1, 5]),
        None,
    );
    b.node(json!({ "mesh": 0 }));
    err(
        &scene_with(&[("x.gltf", b.embedded().as_bytes())], "x.gltf"),
        "index 5 (indices[2]) is out of range",
    );
    let mut b = Builder::default();
    b.mesh(
        "flat",
        &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
        None,
        None,
    );
    b.node(json!({ "mesh": 0 }));
    err(
        &scene_with(&[("x.gltf", b.embedded().as_bytes())], "x.gltf"),
        "meshes[0] (\"flat\").primitives[0]: triangle 0 (vertices 0, 1, 2) has zero area",
    );
    let b = one(&|b| {
        b.extra.insert(
            "extensionsRequired".into(),
            json!(["KHR_draco_mesh_compression"]),
        );
        b.extensions_used = vec!["KHR_draco_mesh_compression".into()];
    });
    err(
        &scene_with(&[("x.gltf", b.embedded().as_bytes())], "x.gltf"),
        "KHR_draco_mesh_compression\": Unsupported extension",
    );
    let b = one(&|b| b.accessors[0]["count"] = json!(300));
    err(
        &scene_with(&[("x.gltf", b.embedded().as_bytes())], "x.gltf"),
        "POSITION: accessors[0] needs",
    );
    // A sensor `on` the whole import is pointed at its parts.
    let s = load(root().join("scenes/cornell.json").to_str().expect("utf-8")).expect("loads");
    let sensors = r#"{ "sensors": [ { "name": "p", "type": "patches", "on": "cornell" } ] }"#;
    let e = parse_sensors(sensors, "s.json", &s).expect_err("not one shape");
    assert_eq!(e.field, "sensors[0].on");
    assert!(
        e.message.contains("is a glTF import, not one shape")
            && e.message.contains("cornell/floor"),
        "{e}"
    );
    let cam = r#"{ "sensors": [ { "name": "c", "type": "thin_lens", "from_gltf": "camra", "resolution": [4, 4] } ] }"#;
    let e = parse_sensors(cam, "s.json", &s).expect_err("no such camera");
    assert!(
        e.message.contains("did you mean \"cornell/camera\"")
            || e.message.contains("cameras: cornell/camera"),
        "{e}"
    );
    let cam = r#"{ "sensors": [ { "name": "c", "type": "thin_lens", "from_gltf": "camera", "resolution": [8, 4] } ] }"#;
    let e = parse_sensors(cam, "s.json", &s).expect_err("aspect");
    assert_eq!(e.field, "sensors[0].resolution", "{e}");
}

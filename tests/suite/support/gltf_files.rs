//! Files for the glTF tests: fresh directories and scenes that import a glTF.

#![allow(dead_code)]

use crate::support::gltf_builder::Builder;
use radsense::estimator::Strategies;
use radsense::input::{load_scene, InputError, SceneDesc};
use radsense::run::{run, Settings};
use radsense::scene::{load_files, Scene};
use serde_json::json;
use std::path::{Path, PathBuf};

pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh directory per call: tests run in parallel.
pub fn tmp() -> PathBuf {
    static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("radsense-gltf-{}-{k}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp dir");
    dir
}

/// Writes `files` into a fresh directory with a scene importing `main`
/// as shape "m"; returns the scene file's path.
pub fn scene_with(files: &[(&str, &[u8])], main: &str) -> String {
    let dir = tmp();
    for (name, bytes) in files {
        std::fs::write(dir.join(name), bytes).expect("write");
    }
    let scene = dir.join("scene.json");
    let text =
        format!(r#"{{ "shapes": [ {{ "name": "m", "type": "gltf", "file": "{main}" }} ] }}"#);
    std::fs::write(&scene, text).expect("write");
    scene.display().to_string()
}

pub fn load(path: &str) -> Result<SceneDesc, InputError> {
    load_scene(Path::new(path))
}

/// An 8-bit RGB or RGBA PNG (`channels` 3 or 4) of `w` × `h` texels.
pub fn png(w: u32, h: u32, channels: usize, data: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, w, h);
    enc.set_color(if channels == 4 {
        png::ColorType::Rgba
    } else {
        png::ColorType::Rgb
    });
    enc.set_depth(png::BitDepth::Eight);
    let mut wr = enc.write_header().expect("header");
    wr.write_image_data(data).expect("data");
    wr.finish().expect("finish");
    out
}

/// The sRGB decoding curve (IEC 61966-2-1) of an 8-bit level.
pub fn srgb_level_to_linear(level: u8) -> f64 {
    let c = f64::from(level) / 255.0;
    if c <= 0.040_45 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// (value, σ) of every bin of every group of a run.
pub fn measure(scene: &Scene, st: Strategies, seed: u64, spp: u64) -> Vec<Vec<(f64, f64)>> {
    let r = run(scene, &Settings::fixed(st, seed, spp), &mut |_, _| {});
    r.groups
        .iter()
        .map(|g| {
            (0..g.tally.bins())
                .map(|b| (g.tally.mean(b), g.tally.std_error(b)))
                .collect()
        })
        .collect()
}

/// A scene importing glTF `b` as "m" next to the scene file's own
/// `shapes` and `lights` (materials "black" and "grey", ρ = 0.5), with
/// the images `files`, and its sensors.
pub fn scene_of(
    b: &Builder,
    files: &[(&str, &[u8])],
    shapes: serde_json::Value,
    lights: serde_json::Value,
    sensors: serde_json::Value,
) -> Scene {
    let dir = tmp();
    std::fs::write(dir.join("m.gltf"), b.embedded()).expect("write");
    for (name, bytes) in files {
        std::fs::write(dir.join(name), bytes).expect("write");
    }
    let mut all = vec![json!({ "name": "m", "type": "gltf", "file": "m.gltf" })];
    all.extend(shapes.as_array().cloned().unwrap_or_default());
    let scene = json!({
        "materials": { "black": { "type": "diffuse", "reflectance": 0.0 },
            "grey": { "type": "diffuse", "reflectance": 0.5 } },
        "shapes": all, "lights": lights });
    std::fs::write(dir.join("scene.json"), scene.to_string()).expect("write");
    std::fs::write(dir.join("sensors.json"), sensors.to_string()).expect("write");
    load_files(&dir.join("scene.json"), &dir.join("sensors.json")).expect("loads")
}

/// A quad x, y ∈ [x0, x1] × [y0, y1] at height z, front +z (or −z with
/// `down`), with texture coordinates `uv(x, y)` at its corners, as a mesh
/// of two triangles in node `name`; returns nothing (the node is added).
pub fn quad(
    b: &mut Builder,
    name: &str,
    [x0, x1, y0, y1, z]: [f32; 5],
    down: bool,
    material: usize,
    uv: impl Fn(f32, f32) -> [f32; 2],
) {
    let mut p = [[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]];
    if down {
        p.swap(1, 3);
    }
    let tex = b.floats(&p.map(|q| uv(q[0], q[1])));
    let mesh = b.mesh_with(
        name,
        &p,
        &[0, 1, 2, 0, 2, 3],
        Some(material),
        &[("TEXCOORD_0", tex)],
    );
    b.node(json!({ "name": name, "mesh": mesh }));
}

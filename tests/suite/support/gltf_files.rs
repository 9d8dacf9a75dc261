//! Files for the glTF tests: fresh directories and scenes that import a glTF.

#![allow(dead_code)]

use radsense::input::{load_scene, InputError, SceneDesc};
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

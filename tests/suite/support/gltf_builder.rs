//! A tiny glTF 2.0 writer for tests: meshes with one binary buffer, raw
//! JSON for materials, nodes, cameras and lights; written as `.gltf` with
//! an embedded (base64) or external buffer, or as `.glb`. It also writes
//! the shipped Cornell box (`scenes/cornell.gltf`).

#![allow(dead_code)]

use base64::Engine as _;
use serde_json::{json, Value};

/// A glTF document being built.
#[derive(Default)]
pub struct Builder {
    pub bin: Vec<u8>,
    pub views: Vec<Value>,
    pub accessors: Vec<Value>,
    pub meshes: Vec<Value>,
    pub materials: Vec<Value>,
    pub nodes: Vec<Value>,
    pub cameras: Vec<Value>,
    pub lights: Vec<Value>,
    pub extensions_used: Vec<String>,
    /// Extra top-level fields (e.g. `extensionsRequired`).
    pub extra: serde_json::Map<String, Value>,
    /// The root nodes of the default scene; `None`: no `scenes` at all.
    pub scene: Option<Vec<usize>>,
}

impl Builder {
    fn push_view(&mut self, bytes: &[u8], target: u32) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.views.push(json!({ "buffer": 0, "byteOffset": offset,
            "byteLength": bytes.len(), "target": target }));
        self.views.len() - 1
    }

    /// A POSITION accessor of f32 VEC3.
    pub fn positions(&mut self, p: &[[f32; 3]]) -> usize {
        let bytes: Vec<u8> = p.iter().flatten().flat_map(|x| x.to_le_bytes()).collect();
        let view = self.push_view(&bytes, 34962);
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for q in p {
            for k in 0..3 {
                lo[k] = lo[k].min(q[k]);
                hi[k] = hi[k].max(q[k]);
            }
        }
        self.accessors
            .push(json!({ "bufferView": view, "componentType": 5126,
            "count": p.len(), "type": "VEC3", "min": lo, "max": hi }));
        self.accessors.len() - 1
    }

    /// An index accessor of u16 (or u32 if any index needs it).
    pub fn indices(&mut self, ix: &[u32]) -> usize {
        let wide = ix.iter().any(|&i| i > u16::MAX as u32);
        let bytes: Vec<u8> = if wide {
            ix.iter().flat_map(|i| i.to_le_bytes()).collect()
        } else {
            ix.iter().flat_map(|&i| (i as u16).to_le_bytes()).collect()
        };
        let view = self.push_view(&bytes, 34963);
        let ty = if wide { 5125 } else { 5123 };
        self.accessors.push(
            json!({ "bufferView": view, "componentType": ty, "count": ix.len(), "type": "SCALAR" }),
        );
        self.accessors.len() - 1
    }

    /// A mesh of one triangle primitive; returns the mesh index.
    pub fn mesh(
        &mut self,
        name: &str,
        p: &[[f32; 3]],
        ix: Option<&[u32]>,
        material: Option<usize>,
    ) -> usize {
        let pos = self.positions(p);
        let mut prim = json!({ "attributes": { "POSITION": pos } });
        if let Some(ix) = ix {
            prim["indices"] = json!(self.indices(ix));
        }
        if let Some(m) = material {
            prim["material"] = json!(m);
        }
        self.meshes
            .push(json!({ "name": name, "primitives": [prim] }));
        self.meshes.len() - 1
    }

    /// An f32 accessor of VEC2 or VEC3 (`TEXCOORD_n`, `NORMAL`).
    pub fn floats<const N: usize>(&mut self, v: &[[f32; N]]) -> usize {
        let bytes: Vec<u8> = v.iter().flatten().flat_map(|x| x.to_le_bytes()).collect();
        let view = self.push_view(&bytes, 34962);
        let ty = if N == 2 { "VEC2" } else { "VEC3" };
        self.accessors.push(
            json!({ "bufferView": view, "componentType": 5126, "count": v.len(), "type": ty }),
        );
        self.accessors.len() - 1
    }

    /// A mesh of one indexed triangle primitive with further attributes
    /// (`("TEXCOORD_0", accessor)`, …); returns the mesh index.
    pub fn mesh_with(
        &mut self,
        name: &str,
        p: &[[f32; 3]],
        ix: &[u32],
        material: Option<usize>,
        attributes: &[(&str, usize)],
    ) -> usize {
        let m = self.mesh(name, p, Some(ix), material);
        for (k, a) in attributes {
            self.meshes[m]["primitives"][0]["attributes"][*k] = json!(a);
        }
        m
    }

    /// A quad p0 p1 p2 p3 (front by the winding) as an indexed mesh.
    pub fn quad(&mut self, name: &str, q: [[f32; 3]; 4], material: usize) -> usize {
        self.mesh(name, &q, Some(&[0, 1, 2, 0, 2, 3]), Some(material))
    }

    /// A node; returns its index.
    pub fn node(&mut self, node: Value) -> usize {
        self.nodes.push(node);
        self.nodes.len() - 1
    }

    /// The JSON document with buffer `uri` (`None`: the GLB chunk).
    pub fn json(&self, uri: Option<&str>) -> Value {
        let mut buffer = json!({ "byteLength": self.bin.len() });
        if let Some(u) = uri {
            buffer["uri"] = json!(u);
        }
        let mut doc = json!({
            "asset": { "version": "2.0", "generator": "radsense tests/suite/support/gltf_builder.rs" },
            "buffers": [buffer],
            "bufferViews": self.views,
            "accessors": self.accessors,
            "meshes": self.meshes,
            "nodes": self.nodes,
        });
        if !self.materials.is_empty() {
            doc["materials"] = json!(self.materials);
        }
        if !self.cameras.is_empty() {
            doc["cameras"] = json!(self.cameras);
        }
        if !self.lights.is_empty() {
            doc["extensions"] = json!({ "KHR_lights_punctual": { "lights": self.lights } });
        }
        if !self.extensions_used.is_empty() {
            doc["extensionsUsed"] = json!(self.extensions_used);
        }
        if let Some(roots) = &self.scene {
            doc["scene"] = json!(0);
            doc["scenes"] = json!([{ "nodes": roots }]);
        }
        for (k, v) in &self.extra {
            doc[k] = v.clone();
        }
        doc
    }

    /// `.gltf` text with the buffer embedded as a base64 data URI.
    pub fn embedded(&self) -> String {
        let data = base64::engine::general_purpose::STANDARD.encode(&self.bin);
        let uri = format!("data:application/octet-stream;base64,{data}");
        serde_json::to_string_pretty(&self.json(Some(&uri))).expect("json") + "\n"
    }

    /// `.gltf` text referring to the buffer file `bin_name`.
    pub fn external(&self, bin_name: &str) -> String {
        serde_json::to_string_pretty(&self.json(Some(bin_name))).expect("json")
    }

    /// A binary `.glb` file.
    pub fn glb(&self) -> Vec<u8> {
        let mut js = serde_json::to_vec(&self.json(None)).expect("json");
        while !js.len().is_multiple_of(4) {
            js.push(b' ');
        }
        let mut bin = self.bin.clone();
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let total = 12 + 8 + js.len() + 8 + bin.len();
        let mut out = Vec::new();
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(js.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&js);
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
        out
    }
}

/// Cornell box dimensions [m]: width (x), height (y, up), depth (z).
pub const W: f32 = 0.556;
pub const H: f32 = 0.5488;
pub const D: f32 = 0.5592;
/// The light: x ∈ [0.213, 0.343], z ∈ [0.227, 0.332], 1 mm below the ceiling.
pub const LIGHT: [f32; 5] = [0.213, 0.343, 0.227, 0.332, 0.5478];
/// Emitted radiance of the light [W m⁻² sr⁻¹] (emissiveFactor 1 × strength).
pub const LIGHT_RADIANCE: f32 = 10.0;

/// The shipped Cornell box (`scenes/cornell.gltf`): an empty box open at
/// z = 0, Y up, the camera at z = −0.8 looking along +z.
pub fn cornell() -> Builder {
    let mut b = Builder::default();
    let pbr = |c: [f32; 3]| {
        json!({ "baseColorFactor": [c[0], c[1], c[2], 1.0],
        "metallicFactor": 0.0, "roughnessFactor": 1.0 })
    };
    b.materials = vec![
        json!({ "name": "white", "pbrMetallicRoughness": pbr([0.73, 0.73, 0.73]) }),
        json!({ "name": "red", "pbrMetallicRoughness": pbr([0.65, 0.05, 0.05]) }),
        json!({ "name": "green", "pbrMetallicRoughness": pbr([0.12, 0.45, 0.15]) }),
        json!({ "name": "light", "pbrMetallicRoughness": pbr([0.78, 0.78, 0.78]),
            "emissiveFactor": [1.0, 1.0, 1.0],
            "extensions": { "KHR_materials_emissive_strength": { "emissiveStrength": LIGHT_RADIANCE } } }),
    ];
    b.extensions_used = vec!["KHR_materials_emissive_strength".into()];
    let [x0, x1, z0, z1, y] = LIGHT;
    let quads: [(&str, [[f32; 3]; 4], usize); 6] = [
        (
            "floor",
            [[0.0, 0.0, 0.0], [0.0, 0.0, D], [W, 0.0, D], [W, 0.0, 0.0]],
            0,
        ),
        (
            "ceiling",
            [[0.0, H, 0.0], [W, H, 0.0], [W, H, D], [0.0, H, D]],
            0,
        ),
        (
            "back",
            [[0.0, 0.0, D], [0.0, H, D], [W, H, D], [W, 0.0, D]],
            0,
        ),
        (
            "red",
            [[W, 0.0, 0.0], [W, 0.0, D], [W, H, D], [W, H, 0.0]],
            1,
        ),
        (
            "green",
            [[0.0, 0.0, 0.0], [0.0, H, 0.0], [0.0, H, D], [0.0, 0.0, D]],
            2,
        ),
        (
            "light",
            [[x0, y, z0], [x1, y, z0], [x1, y, z1], [x0, y, z1]],
            3,
        ),
    ];
    let mut roots = Vec::new();
    for (name, q, m) in quads {
        let mesh = b.quad(name, q, m);
        roots.push(b.node(json!({ "name": name, "mesh": mesh })));
    }
    // 35 mm lens, 25 mm film: yfov = 2 atan(12.5 / 35).
    let yfov = 2.0 * (12.5f64 / 35.0).atan();
    b.cameras = vec![json!({ "name": "camera", "type": "perspective",
        "perspective": { "yfov": yfov, "aspectRatio": 1.0, "znear": 0.01 } })];
    // Rotated half a turn about +Y: the camera's −Z looks along +z.
    roots.push(b.node(json!({ "name": "camera", "camera": 0,
        "translation": [W / 2.0, H / 2.0, -0.8], "rotation": [0.0, 1.0, 0.0, 0.0] })));
    b.scene = Some(roots);
    b
}

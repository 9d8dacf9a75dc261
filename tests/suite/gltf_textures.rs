//! glTF textures as the file means them, in a single-band scene (issue 15,
//! item 6; docs/gltf.md, "Textures"): base colour, metallic-roughness and
//! emissive textures multiply their factors by their mean over the texels
//! (sRGB decoded for colours), so a textured material without factors is
//! not a white metal; a texture that is missing, undecodable or a Git LFS
//! pointer is an error naming it.

use crate::support::gltf_builder::Builder;
use crate::support::gltf_files::{load, png, scene_with, srgb_level_to_linear};
use base64::Engine as _;
use radsense::input::MaterialKind;
use serde_json::json;

const LFS: &[u8] = b"version https://git-lfs.github.com/spec/v1\noid sha256:0123abcd\nsize 48213\n";

/// One triangle with material 0 = `material`, images `images` (JSON).
fn builder(material: serde_json::Value, images: serde_json::Value) -> Builder {
    let mut b = Builder {
        materials: vec![material],
        ..Builder::default()
    };
    let tri = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let mesh = b.mesh("board", &tri, None, Some(0));
    b.node(json!({ "name": "board", "mesh": mesh }));
    b.scene = Some(vec![0]);
    let n = images.as_array().map_or(0, Vec::len);
    if n > 0 {
        b.extra.insert(
            "textures".into(),
            json!((0..n).map(|k| json!({ "source": k })).collect::<Vec<_>>()),
        );
        b.extra.insert("images".into(), images);
    }
    b
}

/// A wood-like material as exporters write it: textures and no factors
/// (metallicFactor defaults to 1). Its metallic channel (B) is 0, so it
/// is diffuse, with the luminance of the mean linear base colour:
/// texels (188, 94, 47) and (255, 200, 120) in sRGB.
#[test]
fn a_textured_material_without_factors_is_not_a_white_metal() {
    let base = png(2, 1, 3, &[188, 94, 47, 255, 200, 120]);
    // G = roughness 0.5 and 1.0 (linear), B = metallic 0.
    let mr = png(2, 1, 3, &[0, 128, 0, 0, 255, 0]);
    let data_uri = format!(
        "data:image/png;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&mr)
    );
    let b = builder(
        json!({ "name": "wood", "pbrMetallicRoughness": {
            "baseColorTexture": { "index": 0 }, "metallicRoughnessTexture": { "index": 1 } } }),
        json!([{ "uri": "wood%20base.png" }, { "uri": data_uri }]),
    );
    let scene = scene_with(
        &[
            ("m.gltf", b.embedded().as_bytes()),
            ("wood base.png", &base),
        ],
        "m.gltf",
    );
    let s = load(&scene).expect("loads");
    let mean = |a: u8, b: u8| (srgb_level_to_linear(a) + srgb_level_to_linear(b)) / 2.0;
    let y = 0.2126 * mean(188, 255) + 0.7152 * mean(94, 200) + 0.0722 * mean(47, 120);
    let MaterialKind::Diffuse { reflectance } = s.materials[s.shapes[0].material].kind else {
        panic!("{:?}", s.materials[s.shapes[0].material]);
    };
    assert!((reflectance - y).abs() < 1e-6, "{reflectance} vs {y}");
    let w = s.warnings().join("\n");
    assert!(
        w.contains("baseColorTexture (images[0]) taken as its mean"),
        "{w}"
    );
    assert!(w.contains("metallicRoughnessTexture (images[1])"), "{w}");
    // The same texture with metallic 1 (B = 255): a conductor whose F0 is
    // the same mean, roughness the mean of G times the factor 0.5.
    let mr = png(2, 1, 3, &[0, 128, 255, 0, 255, 255]);
    let b = builder(
        json!({ "name": "brass", "pbrMetallicRoughness": { "roughnessFactor": 0.5,
            "baseColorTexture": { "index": 0 }, "metallicRoughnessTexture": { "index": 1 } } }),
        json!([{ "uri": "base.png" }, { "uri": "mr.png" }]),
    );
    let scene = scene_with(
        &[
            ("m.gltf", b.embedded().as_bytes()),
            ("base.png", &base),
            ("mr.png", &mr),
        ],
        "m.gltf",
    );
    let s = load(&scene).expect("loads");
    let MaterialKind::Conductor {
        roughness,
        reflectance,
    } = s.materials[s.shapes[0].material].kind
    else {
        panic!("{:?}", s.materials[s.shapes[0].material]);
    };
    assert!((reflectance - y).abs() < 1e-6, "{reflectance} vs {y}");
    let g = (128.0 / 255.0 + 1.0) / 2.0;
    assert!((roughness - 0.5 * g).abs() < 1e-6, "{roughness}");
}

/// emissiveTexture × emissiveFactor × strength, sRGB decoded: half the
/// texels white, half black, factor 1 and strength 4: L_e = 2.
#[test]
fn an_emissive_texture_scales_the_emission() {
    let em = png(2, 2, 3, &[255, 255, 255, 0, 0, 0, 0, 0, 0, 255, 255, 255]);
    let mut b = builder(
        json!({ "name": "sign", "emissiveFactor": [1.0, 1.0, 1.0], "emissiveTexture": { "index": 0 },
            "pbrMetallicRoughness": { "metallicFactor": 0.0 },
            "extensions": { "KHR_materials_emissive_strength": { "emissiveStrength": 4.0 } } }),
        json!([{ "uri": "sign.png" }]),
    );
    b.extensions_used = vec!["KHR_materials_emissive_strength".into()];
    let scene = scene_with(
        &[("m.gltf", b.embedded().as_bytes()), ("sign.png", &em)],
        "m.gltf",
    );
    let s = load(&scene).expect("loads");
    let e = s.shapes[0].emission.expect("emits");
    assert!((e - 2.0).abs() < 1e-9, "{e}");
}

/// A texture that is missing, not an image, or a Git LFS pointer: an
/// error at the import's `file` that names the glTF file, the material and
/// the image; so is an LFS pointer in place of a buffer or of the glTF
/// file itself, with the size of the real file.
#[test]
fn unreadable_textures_and_lfs_pointers_are_named() {
    let mat =
        json!({ "name": "wood", "pbrMetallicRoughness": { "baseColorTexture": { "index": 0 } } });
    let b = builder(mat.clone(), json!([{ "uri": "gone.png", "name": "bark" }]));
    let e = load(&scene_with(
        &[("m.gltf", b.embedded().as_bytes())],
        "m.gltf",
    ))
    .expect_err("missing")
    .to_string();
    for s in [
        "shapes[0].file",
        "m.gltf",
        "material \"wood\"",
        "images[0] \"bark\"",
        "gone.png",
    ] {
        assert!(e.contains(s), "{s} not in {e}");
    }
    let b = builder(mat.clone(), json!([{ "uri": "bad.png" }]));
    let e = load(&scene_with(
        &[
            ("m.gltf", b.embedded().as_bytes()),
            ("bad.png", b"not a png"),
        ],
        "m.gltf",
    ))
    .expect_err("undecodable")
    .to_string();
    assert!(e.contains("cannot decode the image"), "{e}");
    let b = builder(mat, json!([{ "uri": "lfs.png" }]));
    let e = load(&scene_with(
        &[("m.gltf", b.embedded().as_bytes()), ("lfs.png", LFS)],
        "m.gltf",
    ))
    .expect_err("pointer")
    .to_string();
    assert!(
        e.contains("lfs.png is a Git LFS pointer") && e.contains("48213 bytes"),
        "{e}"
    );
    // A buffer and the glTF file itself.
    let b = builder(json!({ "name": "plain" }), json!([]));
    let e = load(&scene_with(
        &[("m.gltf", b.external("m.bin").as_bytes()), ("m.bin", LFS)],
        "m.gltf",
    ))
    .expect_err("buffer pointer")
    .to_string();
    assert!(
        e.contains("buffers[0]") && e.contains("m.bin is a Git LFS pointer"),
        "{e}"
    );
    let e = load(&scene_with(&[("m.glb", LFS)], "m.glb"))
        .expect_err("glb pointer")
        .to_string();
    assert!(
        e.contains("m.glb") && e.contains("the glTF file is a Git LFS pointer"),
        "{e}"
    );
}

//! glTF textures as the file means them, at import (issue 15, item 6;
//! docs/gltf.md, "Textures" and "Cut-outs"): base colour,
//! metallic-roughness and emissive textures become maps sampled at the
//! hit point's texture coordinates (what they do to the estimates is
//! tests/suite/gltf_surfaces.rs); the material's kind at the textures'
//! means is what `inspect` and the light's power use, so a textured
//! material without factors is not a white metal; alpha modes; a texture
//! that is missing, undecodable or a Git LFS pointer, and a texture
//! coordinate set a primitive lacks, are errors naming them.

use crate::support::gltf_builder::Builder;
use crate::support::gltf_files::{load, png, scene_with, srgb_level_to_linear};
use base64::Engine as _;
use radsense::input::MaterialKind;
use radsense::texture::{Filter, Wrap};
use serde_json::json;

const LFS: &[u8] = b"version https://git-lfs.github.com/spec/v1\noid sha256:0123abcd\nsize 48213\n";

/// One triangle with `TEXCOORD_0` and material 0 = `material`, images
/// `images` (JSON; texture k uses image k, with sampler `samplers[k]` if
/// given).
fn builder(material: serde_json::Value, images: serde_json::Value) -> Builder {
    let mut b = Builder {
        materials: vec![material],
        ..Builder::default()
    };
    let tri = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let uv = b.floats(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
    let mesh = b.mesh_with("board", &tri, &[0, 1, 2], Some(0), &[("TEXCOORD_0", uv)]);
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
/// is diffuse, at the luminance of the mean linear base colour (texels
/// (188, 94, 47) and (255, 200, 120) in sRGB), and its maps hold the
/// texels: the luminance and alpha, the roughness and metalness.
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
    let lin = srgb_level_to_linear;
    let y_of = |r: u8, g: u8, b: u8| 0.2126 * lin(r) + 0.7152 * lin(g) + 0.0722 * lin(b);
    let (y0, y1) = (y_of(188, 94, 47), y_of(255, 200, 120));
    let y = (y0 + y1) / 2.0;
    let m = &s.materials[s.shapes[0].material];
    let MaterialKind::Diffuse { reflectance } = m.kind else {
        panic!("{m:?}");
    };
    assert!((reflectance - y).abs() < 1e-6, "{reflectance} vs {y}");
    let maps = m.maps.as_ref().expect("textured");
    assert!(maps.bsdf_varies());
    let base_map = maps.base.as_ref().expect("base map");
    assert_eq!(base_map.uv_set, 0);
    assert_eq!(base_map.source, "images[0]");
    assert_eq!(base_map.texture.size(), [2, 1]);
    // glTF's default sampler: REPEAT, linear.
    assert_eq!(base_map.texture.wrap(), [Wrap::Repeat; 2]);
    assert_eq!(base_map.texture.filter(), Filter::Linear);
    let at = |u: f64| base_map.texture.sample(glam::DVec2::new(u, 0.5));
    assert!((at(0.25)[0] - y0).abs() < 1e-6 && (at(0.75)[0] - y1).abs() < 1e-6);
    assert_eq!(at(0.25)[1], 1.0, "an RGB image is opaque");
    let mr_map = maps.metal_rough.as_ref().expect("mr map");
    let g = |u: f64| mr_map.texture.sample(glam::DVec2::new(u, 0.5));
    assert!((g(0.25)[0] - 128.0 / 255.0).abs() < 1e-6 && g(0.75)[0] == 1.0);
    assert_eq!((g(0.25)[1], g(0.75)[1]), (0.0, 0.0));
    assert_eq!(maps.alpha_cutoff, None);
    let w = s.warnings().join("\n");
    assert!(!w.contains("not mapped"), "{w}");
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
/// texels white, half black, factor 1 and strength 4: L_e = 4 or 0 at the
/// texels, 2 on average (the emitter's radiance for its power); samplers
/// give the wrap modes and the filter.
#[test]
fn an_emissive_texture_is_a_map_of_radiance() {
    let em = png(2, 2, 3, &[255, 255, 255, 0, 0, 0, 0, 0, 0, 255, 255, 255]);
    let mut b = builder(
        json!({ "name": "sign", "emissiveFactor": [1.0, 1.0, 1.0], "emissiveTexture": { "index": 0 },
            "pbrMetallicRoughness": { "metallicFactor": 0.0 },
            "extensions": { "KHR_materials_emissive_strength": { "emissiveStrength": 4.0 } } }),
        json!([{ "uri": "sign.png" }]),
    );
    b.extra.insert(
        "samplers".into(),
        json!([{ "wrapS": 33071, "wrapT": 33648, "magFilter": 9728 }]),
    );
    b.extra
        .insert("textures".into(), json!([{ "source": 0, "sampler": 0 }]));
    b.extensions_used = vec!["KHR_materials_emissive_strength".into()];
    let scene = scene_with(
        &[("m.gltf", b.embedded().as_bytes()), ("sign.png", &em)],
        "m.gltf",
    );
    let s = load(&scene).expect("loads");
    let e = s.shapes[0].emission.expect("emits");
    assert!((e - 2.0).abs() < 1e-9, "{e}");
    let maps = s.materials[s.shapes[0].material]
        .maps
        .as_ref()
        .expect("maps");
    assert!(!maps.bsdf_varies(), "only the emission varies");
    let t = &maps.emissive.as_ref().expect("emissive map").texture;
    assert_eq!(t.wrap(), [Wrap::ClampToEdge, Wrap::MirroredRepeat]);
    assert_eq!(t.filter(), Filter::Nearest);
    let at = |u: f64, v: f64| t.sample(glam::DVec2::new(u, v))[0];
    assert_eq!((at(0.2, 0.2), at(0.7, 0.2), at(0.7, 0.7)), (4.0, 0.0, 4.0));
}

/// `alphaMode`: `OPAQUE` ignores alpha (no cut-out, no warning); `MASK`
/// cuts at `alphaCutoff` (default 0.5), and not at all where the alpha is
/// at least the cutoff everywhere; `BLEND` is a cut-out at 0.5 with a
/// warning that says so.
#[test]
fn alpha_modes() {
    let rgba = png(2, 1, 4, &[255, 255, 255, 0, 255, 255, 255, 204]);
    let case = |mode: serde_json::Value, texture: bool| {
        let mut m = json!({ "name": "leaf", "pbrMetallicRoughness": {
            "baseColorFactor": [1.0, 1.0, 1.0, 0.2], "metallicFactor": 0.0 } });
        for (k, v) in mode.as_object().expect("object") {
            m[k] = v.clone();
        }
        let images = if texture {
            m["pbrMetallicRoughness"]["baseColorFactor"] = json!([1.0, 1.0, 1.0, 1.0]);
            m["pbrMetallicRoughness"]["baseColorTexture"] = json!({ "index": 0 });
            json!([{ "uri": "leaf.png" }])
        } else {
            json!([])
        };
        let b = builder(m, images);
        let s = load(&scene_with(
            &[("m.gltf", b.embedded().as_bytes()), ("leaf.png", &rgba)],
            "m.gltf",
        ))
        .expect("loads");
        let cutoff = s.materials[s.shapes[0].material]
            .maps
            .as_ref()
            .and_then(|m| m.alpha_cutoff);
        (cutoff, s.warnings().join("\n"))
    };
    let (c, w) = case(json!({}), false);
    assert_eq!(c, None, "OPAQUE is the default");
    assert!(!w.contains("alpha"), "{w}");
    assert_eq!(case(json!({ "alphaMode": "MASK" }), true).0, Some(0.5));
    let (c, w) = case(json!({ "alphaMode": "MASK", "alphaCutoff": 0.25 }), false);
    assert_eq!(c, Some(0.25), "alpha 0.2 < 0.25 everywhere");
    assert!(w.contains("the surface is invisible"), "{w}");
    // Texel alphas 0 and 0.8: nothing is cut at a cutoff of 0.
    assert_eq!(
        case(json!({ "alphaMode": "MASK", "alphaCutoff": 0.0 }), true).0,
        None
    );
    let (c, w) = case(json!({ "alphaMode": "BLEND" }), true);
    assert_eq!(c, Some(0.5));
    assert!(
        w.contains("alphaMode BLEND approximated as a cut-out (MASK with alphaCutoff 0.5)"),
        "{w}"
    );
}

/// A texture that is missing, not an image, or a Git LFS pointer: an
/// error at the import's `file` that names the glTF file, the material and
/// the image; so is an LFS pointer in place of a buffer or of the glTF
/// file itself, with the size of the real file; and a textured material
/// on a primitive without the texture coordinates it is looked up with.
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
    assert!(
        e.contains("images[0]") && e.contains("cannot decode the image"),
        "{e}"
    );
    let b = builder(mat.clone(), json!([{ "uri": "lfs.png" }]));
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
    // The texture looked up with TEXCOORD_1, which the mesh lacks.
    let mut m1 = mat;
    m1["pbrMetallicRoughness"]["baseColorTexture"]["texCoord"] = json!(1);
    let b = builder(m1, json!([{ "uri": "ok.png" }]));
    let ok = png(1, 1, 3, &[10, 20, 30]);
    let e = load(&scene_with(
        &[("m.gltf", b.embedded().as_bytes()), ("ok.png", &ok)],
        "m.gltf",
    ))
    .expect_err("no TEXCOORD_1")
    .to_string();
    assert!(
        e.contains("meshes[0] (\"board\").primitives[0]") && e.contains("TEXCOORD_1"),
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

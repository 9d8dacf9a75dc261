//! Vertex normals as shading normals (issue 15, item 6; docs/theory.md
//! §11, docs/gltf.md "Vertex normals"): a quad whose vertex normals are
//! all tilted by 30° reflects what the rule says, exactly, under every
//! estimator (light tracing only with Veach's correction); on a curved
//! low-poly mesh whose
//! vertex normals differ from its faces' by up to 20°, bdpt, path and
//! light tracing agree (the importance-mode BSDF carries Veach's
//! correction, so eye and light subpaths evaluate one integrand); a flat
//! quad whose vertex normals are its face normal measures bit for bit
//! like the same quad without normals.

use crate::support::gltf_builder::Builder;
use crate::support::gltf_files::{measure, scene_of};
use radsense::estimator::Strategies;
use radsense::radiosity::quadrature::rule;
use serde_json::json;
use std::f64::consts::PI;

/// An icosahedron subdivided once (80 triangles) of radius `r` about
/// `c`, fronts outward; with the radial unit normals at its vertices.
fn icosphere(c: [f32; 3], r: f32) -> (Vec<[f32; 3]>, Vec<[f32; 3]>, Vec<u32>) {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut v: Vec<[f32; 3]> = vec![
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    let faces: [[u32; 3]; 20] = [
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    let unit = |p: [f32; 3]| {
        let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        [p[0] / l, p[1] / l, p[2] / l]
    };
    for p in &mut v {
        *p = unit(*p);
    }
    let mut mid = std::collections::HashMap::new();
    let mut ix = Vec::new();
    for f in faces {
        let mut m = [0u32; 3];
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            let key = (a.min(b), a.max(b));
            m[k] = *mid.entry(key).or_insert_with(|| {
                let (p, q) = (v[a as usize], v[b as usize]);
                v.push(unit([p[0] + q[0], p[1] + q[1], p[2] + q[2]]));
                v.len() as u32 - 1
            });
        }
        for tri in [
            [f[0], m[0], m[2]],
            [f[1], m[1], m[0]],
            [f[2], m[2], m[1]],
            m,
        ] {
            ix.extend(tri);
        }
    }
    let normals = v.clone();
    let pos = v
        .iter()
        .map(|p| [c[0] + r * p[0], c[1] + r * p[1], c[2] + r * p[2]])
        .collect();
    (pos, normals, ix)
}

/// A diffuse (ρ = 0.8) low-poly sphere with radial vertex normals over a
/// diffuse floor, lit by a disk lamp: patches on the floor (which light
/// subpaths can hit), an irradiance probe and a radiance meter looking at
/// the sphere. Each pair of estimators agrees in every bin within 4
/// combined standard errors and 3 %; light tracing without the
/// importance-mode correction of the shading normals fails this
/// (mutation-checked, docs/validation.md).
#[test]
fn bdpt_path_and_light_agree_on_a_smooth_shaded_mesh() {
    let (p, n, ix) = icosphere([0.0, 0.0, 0.35], 0.3);
    let mut b = Builder {
        materials: vec![json!({ "name": "clay", "pbrMetallicRoughness": {
            "baseColorFactor": [0.8, 0.8, 0.8, 1.0], "metallicFactor": 0.0 } })],
        ..Builder::default()
    };
    let normals = b.floats(&n);
    let mesh = b.mesh_with("ball", &p, &ix, Some(0), &[("NORMAL", normals)]);
    b.node(json!({ "name": "ball", "mesh": mesh }));
    b.scene = Some(vec![0]);
    let scene = scene_of(
        &b,
        &[],
        json!([
            { "name": "floor", "type": "rectangle", "center": [0, 0, 0],
              "u": [1, 0, 0], "v": [0, 1, 0], "material": "grey" },
            { "name": "lamp", "type": "disk", "center": [0.3, 0.2, 1.2], "normal": [0, 0, -1],
              "radius": 0.2, "material": "black", "emission": { "radiance": 5.0 } } ]),
        json!([]),
        json!({ "sensors": [
            { "name": "floor", "type": "patches", "on": "floor", "grid": [3, 3] },
            { "name": "probe", "type": "irradiance_probe",
              "points": [ { "position": [0.7, 0, 0.35], "normal": [-1, 0, 0] } ] },
            { "name": "meter", "type": "radiance_meter", "position": [0, -0.9, 0.5],
              "direction": [0, 1, -0.1], "half_angle_deg": 40 } ] }),
    );
    assert!(
        scene
            .geometry
            .prims()
            .iter()
            .enumerate()
            .all(|(i, q)| { q.owner != 0 || scene.geometry.is_smooth(i as u32) }),
        "every triangle of the ball has its own shading normal"
    );
    let runs: Vec<_> = [Strategies::Bdpt, Strategies::Path, Strategies::Light]
        .into_iter()
        .enumerate()
        .map(|(k, st)| (st, measure(&scene, st, 40 + k as u64, 1 << 13)))
        .collect();
    let mut zs = Vec::new();
    for i in 0..3 {
        for j in i + 1..3 {
            let ((sa, a), (sb, bb)) = (&runs[i], &runs[j]);
            for (g, (ga, gb)) in a.iter().zip(bb).enumerate() {
                for (k, (&(va, ea), &(vb, eb))) in ga.iter().zip(gb).enumerate() {
                    let z = (va - vb) / (ea * ea + eb * eb).sqrt();
                    println!("{sa:?} vs {sb:?} group {g} bin {k}: {va:.5} ± {ea:.1e} vs {vb:.5} ± {eb:.1e}, z = {z:+.2}");
                    assert!(va > 0.0 && vb > 0.0, "group {g} bin {k}: nothing measured");
                    assert!(
                        z.abs() <= 4.0 && (va / vb - 1.0).abs() <= 0.03,
                        "{sa:?} vs {sb:?} group {g} bin {k}: {va} ± {ea} vs {vb} ± {eb}"
                    );
                    zs.push(z);
                }
            }
        }
    }
    let rms = (zs.iter().map(|z| z * z).sum::<f64>() / zs.len() as f64).sqrt();
    println!("rms z {rms:.2} over {}", zs.len());
}

/// A diffuse quad under a point light and a lamp, with a probe and
/// patches: with vertex normals equal to its face normal (either
/// orientation, or off by 10⁻⁷ rad) its triangles are flat and every
/// estimate is bit for bit that of the quad without normals.
#[test]
fn face_normals_as_vertex_normals_change_nothing() {
    let q = [
        [-0.5f32, -0.5, 0.0],
        [0.5, -0.5, 0.0],
        [0.5, 0.5, 0.0],
        [-0.5, 0.5, 0.0],
    ];
    let run = |normal: Option<[f32; 3]>| {
        let mut b = Builder {
            materials: vec![json!({ "name": "paper", "pbrMetallicRoughness": {
                "baseColorFactor": [0.6, 0.6, 0.6, 1.0], "metallicFactor": 0.0 } })],
            ..Builder::default()
        };
        let attrs: Vec<(&str, usize)> = match normal {
            Some(nv) => vec![("NORMAL", b.floats(&[nv; 4]))],
            None => Vec::new(),
        };
        let mesh = b.mesh_with("paper", &q, &[0, 1, 2, 0, 2, 3], Some(0), &attrs);
        b.node(json!({ "name": "paper", "mesh": mesh }));
        b.scene = Some(vec![0]);
        let scene = scene_of(
            &b,
            &[],
            json!([{ "name": "lamp", "type": "rectangle", "center": [0.2, 0, 0.8],
                "u": [0.1, 0, 0], "v": [0, -0.1, 0], "material": "black",
                "emission": { "radiance": 3.0 } }]),
            json!([{ "type": "point", "position": [-0.3, 0.2, 0.5], "intensity": 0.5 }]),
            json!({ "sensors": [
                { "name": "paper", "type": "patches", "on": "m/paper", "per_triangle": true },
                { "name": "probe", "type": "irradiance_probe",
                  "points": [ { "position": [0, 0.1, 0.4], "normal": [0, 0, -1] } ] } ] }),
        );
        assert!((0..2).all(|p| !scene.geometry.is_smooth(p)), "{normal:?}");
        [Strategies::Bdpt, Strategies::Light]
            .map(|st| measure(&scene, st, 7, 512))
            .concat()
    };
    let plain = run(None);
    assert!(plain.iter().flatten().all(|&(v, _)| v > 0.0));
    for nv in [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0], [1e-7, 0.0, 1.0]] {
        let with = run(Some(nv));
        for (a, b) in plain.iter().flatten().zip(with.iter().flatten()) {
            assert_eq!(a.0.to_bits(), b.0.to_bits(), "{nv:?}: {a:?} vs {b:?}");
            assert_eq!(a.1.to_bits(), b.1.to_bits(), "{nv:?}: {a:?} vs {b:?}");
        }
    }
}

/// A diffuse quad (ρ = 0.8) at z = 0 whose four vertex normals are all
/// N_s = (sin 30°, 0, cos 30°): its shading normal is N_s everywhere, and
/// the rule of docs/theory.md §11 makes it reflect L(x → ω) = (ρ/π) I
/// (ω_L·N_s)/r_L² under a point light of intensity I (the shading cosine
/// at the light's side; the light and the probe are on N_s's side at
/// every point, so no point is cut). A downward irradiance probe at height
/// h reads E = (ρ I/π) ∫ (ω_L·N_s)/r_L² · h²/r_P⁴ dA (quadrature). Every
/// estimator agrees with it within 4σ and 1 %; without the importance-mode
/// correction bdpt reads 7.7 % less, 142σ off (mutation-checked).
#[test]
fn a_tilted_shading_normal_reflects_what_the_rule_says() {
    let q = [
        [-0.5f32, -0.5, 0.0],
        [0.5, -0.5, 0.0],
        [0.5, 0.5, 0.0],
        [-0.5, 0.5, 0.0],
    ];
    let tilt = 30f64.to_radians();
    let ns = [tilt.sin(), 0.0, tilt.cos()];
    let mut b = Builder {
        materials: vec![json!({ "name": "brushed", "pbrMetallicRoughness": {
            "baseColorFactor": [0.8, 0.8, 0.8, 1.0], "metallicFactor": 0.0 } })],
        ..Builder::default()
    };
    let normals = b.floats(&[ns.map(|c| c as f32); 4]);
    let mesh = b.mesh_with(
        "brushed",
        &q,
        &[0, 1, 2, 0, 2, 3],
        Some(0),
        &[("NORMAL", normals)],
    );
    b.node(json!({ "name": "brushed", "mesh": mesh }));
    b.scene = Some(vec![0]);
    let (light, probe) = ([0.8, 0.1, 0.6], [-0.2, 0.0, 0.5]);
    let scene = scene_of(
        &b,
        &[],
        json!([]),
        json!([{ "type": "point", "position": light, "intensity": 1.0 }]),
        json!({ "sensors": [ { "name": "probe", "type": "irradiance_probe",
            "points": [ { "position": probe, "normal": [0, 0, -1] } ] } ] }),
    );
    // The f32 normal as the file stores it.
    let ns = ns.map(|c| f64::from(c as f32));
    let len = (ns[0] * ns[0] + ns[2] * ns[2]).sqrt();
    let (t, w) = rule(64);
    let mut exact = 0.0;
    for (ti, wi) in t.iter().zip(w) {
        for (tj, wj) in t.iter().zip(w) {
            let (x, y) = (ti - 0.5, tj - 0.5);
            let l = [light[0] - x, light[1] - y, light[2]];
            let rl = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
            let cos_s = (l[0] * ns[0] + l[2] * ns[2]) / (rl * len);
            let p = [probe[0] - x, probe[1] - y, probe[2]];
            let rp2 = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
            let cos_sp = (p[0] * ns[0] + p[2] * ns[2]) / (rp2.sqrt() * len);
            assert!(cos_s > 0.0 && cos_sp > 0.0, "the case has no cut points");
            exact += wi * wj * 0.8 / PI * cos_s / (rl * rl) * probe[2] * probe[2] / (rp2 * rp2);
        }
    }
    for (k, st) in [Strategies::Bdpt, Strategies::Path, Strategies::Light]
        .into_iter()
        .enumerate()
    {
        let (v, s) = measure(&scene, st, 60 + k as u64, 1 << 18)[0][0];
        let z = (v - exact) / s;
        println!("{st:?}: {v:.6} ± {s:.1e} vs {exact:.6}, z = {z:+.2}");
        assert!(
            z.abs() <= 4.0 && (v / exact - 1.0).abs() <= 0.01,
            "{st:?}: {v} ± {s} vs {exact}"
        );
    }
}

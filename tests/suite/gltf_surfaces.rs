//! glTF materials that vary over their surfaces, run through the
//! estimators (issue 15, item 6; docs/gltf.md, "Textures", "Cut-outs",
//! "Vertex normals"): a textured quad whose exact value weights its
//! texels by a non-uniform irradiance (so the texture must be looked up at
//! each hit's texture coordinates, not taken by its mean); a cut-out
//! occluder between a point light and patches, and a cut-out emitter
//! under a sky, whose exact values count only the light through the open
//! part, for bdpt, path and light tracing; the BSDF at points of a quad
//! whose metalness texture switches it between diffuse and conductor.
//! Vertex normals are tests/suite/gltf_normals.rs.

use crate::support::gltf_builder::Builder;
use crate::support::gltf_files::{measure, png, quad, scene_of, srgb_level_to_linear};
use radsense::bsdf::Bsdf;
use radsense::estimator::Strategies;
use radsense::radiosity::exact::a1f12_parallel;
use radsense::radiosity::quadrature::rule;
use radsense::scene::Scene;
use serde_json::json;
use std::f64::consts::PI;

/// ∫∫ f over [x0, x1] × [y0, y1], split at the given lines (where f has
/// kinks), Gauss–Legendre of order 64 in each cell.
fn integrate(xs: &[f64], ys: &[f64], f: impl Fn(f64, f64) -> f64) -> f64 {
    let (t, w) = rule(64);
    let mut sum = 0.0;
    for xw in xs.windows(2) {
        for yw in ys.windows(2) {
            let (dx, dy) = (xw[1] - xw[0], yw[1] - yw[0]);
            for (ti, wi) in t.iter().zip(w) {
                for (tj, wj) in t.iter().zip(w) {
                    sum += wi * wj * dx * dy * f(xw[0] + ti * dx, yw[0] + tj * dy);
                }
            }
        }
    }
    sum
}

/// Bilinear lookup of a `w` × `h` texture (row-major from the top row)
/// at (u, v), wrap REPEAT in u and CLAMP_TO_EDGE in v: written out here
/// from OpenGL's rule, independently of `radsense::texture`.
fn bilinear(t: &[f64], w: usize, h: usize, u: f64, v: f64) -> f64 {
    let x = u * w as f64 - 0.5;
    let y = v * h as f64 - 0.5;
    let (i, j) = (x.floor(), y.floor());
    let (a, c) = (x - i, y - j);
    let col = |k: f64| (k.rem_euclid(w as f64)) as usize;
    let row = |k: f64| k.clamp(0.0, h as f64 - 1.0) as usize;
    let at = |ii: f64, jj: f64| t[row(jj) * w + col(ii)];
    (1.0 - c) * ((1.0 - a) * at(i, j) + a * at(i + 1.0, j))
        + c * ((1.0 - a) * at(i, j + 1.0) + a * at(i + 1.0, j + 1.0))
}

/// Checks every estimator's every bin against `exact` within 4σ and the
/// relative bound `rel`; returns the largest |z|.
fn check(scene: &Scene, spp: u64, exact: &[Vec<f64>], rel: f64, what: &str) -> f64 {
    let mut worst: f64 = 0.0;
    for (k, st) in [Strategies::Bdpt, Strategies::Path, Strategies::Light]
        .into_iter()
        .enumerate()
    {
        let m = measure(scene, st, 20 + k as u64, spp);
        for (g, bins) in m.iter().enumerate() {
            for (b, &(v, s)) in bins.iter().enumerate() {
                let x = exact[g][b];
                if x == 0.0 {
                    assert_eq!(
                        v, 0.0,
                        "{what} {st:?} group {g} bin {b}: {v} ± {s}, exact 0"
                    );
                    continue;
                }
                let z = (v - x) / s;
                println!(
                    "{what} {st:?} group {g} bin {b}: {v:.6} ± {s:.1e} vs {x:.6}, z = {z:+.2}"
                );
                assert!(
                    z.abs() <= 4.0 && (v / x - 1.0).abs() <= rel,
                    "{what} {st:?} group {g} bin {b}: {v} ± {s} vs {x}"
                );
                worst = worst.max(z.abs());
            }
        }
    }
    worst
}

/// A diffuse quad [0, 1]² at z = 0 whose base colour is a 2 × 2 sRGB
/// texture (REPEAT in u, CLAMP_TO_EDGE in v; u = 2x, so it repeats twice,
/// v = 1 − y) times a coloured factor, lit by a point light near its
/// (0, 1) corner and seen by a downward irradiance probe above it. The
/// probe reads E = (I/π) ∫ ρ(x) z_L z_P² / (r_L³ r_P⁴) dA, ρ(x) the
/// bilinear lookup of the texels' luminances Y(factor × texel) at x's
/// texture coordinates: the exact value, by quadrature split at the
/// texel centres. The dark texel lies under the light, so the texel mean
/// would read 51 % too much, far outside the error bars (checked). The
/// estimate is the same bit for bit on one thread and on two.
#[test]
fn a_textured_quad_weights_its_texels_by_the_irradiance() {
    let levels: [[u8; 3]; 4] = [
        [40, 30, 20],
        [230, 200, 180],
        [255, 255, 255],
        [180, 220, 120],
    ];
    let factor = [0.9, 0.7, 1.0];
    let image = png(2, 2, 3, &levels.concat());
    let mut b = Builder {
        materials: vec![json!({ "name": "tiles", "pbrMetallicRoughness": {
            "baseColorFactor": [factor[0], factor[1], factor[2], 1.0], "metallicFactor": 0.0,
            "baseColorTexture": { "index": 0 } } })],
        ..Builder::default()
    };
    b.extra
        .insert("images".into(), json!([{ "uri": "tiles.png" }]));
    b.extra.insert(
        "samplers".into(),
        json!([{ "wrapS": 10497, "wrapT": 33071 }]),
    );
    b.extra
        .insert("textures".into(), json!([{ "source": 0, "sampler": 0 }]));
    quad(
        &mut b,
        "tiles",
        [0.0, 1.0, 0.0, 1.0, 0.0],
        false,
        0,
        |x, y| [2.0 * x, 1.0 - y],
    );
    b.scene = Some(vec![0]);
    let (light, probe) = ([0.15, 0.8, 0.35], [0.2, 0.65, 0.3]);
    let scene = scene_of(
        &b,
        &[("tiles.png", &image)],
        json!([]),
        json!([{ "type": "point", "position": light, "intensity": 1.0 }]),
        json!({ "sensors": [ { "name": "probe", "type": "irradiance_probe",
            "points": [ { "position": probe, "normal": [0, 0, -1] } ] } ] }),
    );
    let lin = srgb_level_to_linear;
    let y: Vec<f64> = levels
        .iter()
        .map(|c| {
            0.2126 * factor[0] * lin(c[0]) + 0.7152 * factor[1] * lin(c[1]) + 0.0722 * lin(c[2])
        })
        .collect();
    let weight = |x: f64, yy: f64| {
        let rl = ((x - light[0]).powi(2) + (yy - light[1]).powi(2) + light[2] * light[2]).sqrt();
        let rp = ((x - probe[0]).powi(2) + (yy - probe[1]).powi(2) + probe[2] * probe[2]).sqrt();
        light[2] * probe[2] * probe[2] / (PI * rl.powi(3) * rp.powi(4))
    };
    let xs = [0.0, 0.125, 0.375, 0.625, 0.875, 1.0];
    let ys = [0.0, 0.25, 0.75, 1.0];
    let exact = integrate(&xs, &ys, |x, yy| {
        bilinear(&y, 2, 2, 2.0 * x, 1.0 - yy) * weight(x, yy)
    });
    let mean = y.iter().sum::<f64>() / 4.0 * integrate(&xs, &ys, weight);
    println!("exact {exact:.6}, with the texel mean {mean:.6}");
    assert!(
        (mean / exact - 1.0).abs() > 0.15,
        "the case must tell them apart"
    );
    let worst = check(&scene, 1 << 17, &[vec![exact]], 0.005, "textured quad");
    // The same bits on one thread and on two.
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        pool.install(|| measure(&scene, Strategies::Bdpt, 9, 4096))
    };
    let (one, two) = (on(1), on(2));
    assert_eq!(one[0][0].0.to_bits(), two[0][0].0.to_bits());
    assert_eq!(one[0][0].1.to_bits(), two[0][0].1.to_bits());
    // The mean-based reflectance would be this many σ off.
    let m = measure(&scene, Strategies::Path, 5, 1 << 17);
    let (v, s) = m[0][0];
    assert!(
        (v - mean).abs() > 20.0 * s,
        "{v} ± {s} vs mean-based {mean}"
    );
    println!("worst |z| {worst:.2}");
}

/// An alpha texture of 4 × 1 texels, alphas 0, 51, 230 and 255 (linear,
/// as glTF specifies for alpha), on a black base colour: with bilinear
/// lookup (CLAMP_TO_EDGE) alpha crosses the cutoff 0.5 between the
/// centres of texels 1 and 2, at u_c; where u < u_c it is below the
/// cutoff and the surface is cut away.
fn alpha_mask(b: &mut Builder) -> (Vec<u8>, f64) {
    let alphas = [0u8, 51, 230, 255];
    let rgba: Vec<u8> = alphas.iter().flat_map(|&a| [0, 0, 0, a]).collect();
    b.extra
        .insert("images".into(), json!([{ "uri": "mask.png" }]));
    b.extra.insert(
        "samplers".into(),
        json!([{ "wrapS": 33071, "wrapT": 33071 }]),
    );
    b.extra
        .insert("textures".into(), json!([{ "source": 0, "sampler": 0 }]));
    let (a1, a2) = (f64::from(alphas[1]) / 255.0, f64::from(alphas[2]) / 255.0);
    let u_c = 0.375 + 0.25 * (0.5 - a1) / (a2 - a1);
    (png(4, 1, 4, &rgba), u_c)
}

/// Mean irradiance over [x0, x1] × [y0, y1] (z = 0) from a point light of
/// intensity 1 at height h above the origin: its solid angle over the
/// area, Ω = Σ ±atan(ab / (h √(a² + b² + h²))) over the corners.
fn point_light_mean(h: f64, x: [f64; 2], y: [f64; 2]) -> f64 {
    let f = |a: f64, b: f64| (a * b / (h * (a * a + b * b + h * h).sqrt())).atan();
    let omega = f(x[1], y[1]) - f(x[0], y[1]) - f(x[1], y[0]) + f(x[0], y[0]);
    omega / ((x[1] - x[0]) * (y[1] - y[0]))
}

/// A black cut-out quad (alphaMode MASK) halfway between a point light and
/// a black receiver: the light reaches the receiver only through the part
/// of the mask where alpha < 0.5, x < x_m on the mask and so x < 2 x_m
/// on the receiver (the shadow's edge, central projection from the light).
/// Each of 4 patches reads the point light's mean irradiance over its
/// open part, exactly; the two patches in the shadow read exactly 0. Path
/// tracing gets there by shadow rays through the mask, light tracing by
/// light subpaths through it onto the patches.
#[test]
fn a_cut_out_lets_light_through_its_open_part_only() {
    let mut b = Builder {
        materials: vec![json!({ "name": "mask", "alphaMode": "MASK",
            "pbrMetallicRoughness": { "metallicFactor": 0.0, "baseColorTexture": { "index": 0 } } })],
        ..Builder::default()
    };
    let (mask, u_c) = alpha_mask(&mut b);
    quad(
        &mut b,
        "mask",
        [-1.0, 1.0, -1.0, 1.0, 0.5],
        false,
        0,
        |x, _| [(x + 1.0) / 2.0, 0.5],
    );
    b.scene = Some(vec![0]);
    let scene = scene_of(
        &b,
        &[("mask.png", &mask)],
        json!([{ "name": "floor", "type": "rectangle", "center": [0, 0, 0],
            "u": [0.5, 0, 0], "v": [0, 0.5, 0], "material": "black" }]),
        json!([{ "type": "point", "position": [0, 0, 1], "intensity": 1.0 }]),
        json!({ "sensors": [ { "name": "floor", "type": "patches", "on": "floor", "grid": [4, 1] } ] }),
    );
    let x_r = 2.0 * (2.0 * u_c - 1.0);
    let exact: Vec<f64> = (0..4)
        .map(|k| {
            let (x0, x1) = (-0.5 + 0.25 * k as f64, -0.25 + 0.25 * k as f64);
            let open = x1.min(x_r) - x0;
            if open <= 0.0 {
                0.0
            } else {
                point_light_mean(1.0, [x0, x0 + open], [-0.5, 0.5]) * open / 0.25
            }
        })
        .collect();
    println!("shadow edge at x = {x_r:.5}, exact {exact:?}");
    assert!(exact[1] > 0.0 && exact[1] < exact[0] && exact[2] == 0.0);
    check(&scene, 1 << 14, &[exact], 0.01, "mask");
}

/// A cut-out emitter (L = 1, facing down, emitting only where alpha ≥ 0.5)
/// under a uniform sky (L = 0.25) above a black receiver: where it is cut
/// away the receiver sees the sky through it. The patches read
/// E = π L_sky + π (L − L_sky) A₁F₁₂(patch, opaque part) / A_patch
/// (Howell's parallel rectangles, `radiosity::exact`): every estimator,
/// through s = 0 hits of the opaque part and of the sky through the hole,
/// next-event estimation (whose samples in the hole emit nothing), and
/// light subpaths from both lights.
#[test]
fn a_cut_out_emitter_emits_only_where_it_exists() {
    let mut b = Builder {
        materials: vec![json!({ "name": "lamp", "alphaMode": "MASK",
            "emissiveFactor": [1.0, 1.0, 1.0],
            "pbrMetallicRoughness": { "metallicFactor": 0.0, "baseColorTexture": { "index": 0 } } })],
        ..Builder::default()
    };
    let (mask, u_c) = alpha_mask(&mut b);
    quad(
        &mut b,
        "lamp",
        [-0.5, 0.5, -0.5, 0.5, 1.0],
        true,
        0,
        |x, _| [x + 0.5, 0.5],
    );
    b.scene = Some(vec![0]);
    let sky = 0.25;
    let scene = scene_of(
        &b,
        &[("mask.png", &mask)],
        json!([{ "name": "floor", "type": "rectangle", "center": [0, 0, 0],
            "u": [0.5, 0, 0], "v": [0, 0.5, 0], "material": "black" }]),
        json!([{ "type": "environment", "radiance": sky }]),
        json!({ "sensors": [ { "name": "floor", "type": "patches", "on": "floor", "grid": [2, 1] } ] }),
    );
    let x_m = u_c - 0.5;
    let exact: Vec<f64> = (0..2)
        .map(|k| {
            let x = [-0.5 + 0.5 * k as f64, 0.5 * k as f64];
            let af = a1f12_parallel(x, [-0.5, 0.5], [x_m, 0.5], [-0.5, 0.5], 1.0).a1f12;
            PI * sky + PI * (1.0 - sky) * af / 0.5
        })
        .collect();
    println!("opaque from x = {x_m:.5}, exact {exact:?}");
    check(&scene, 1 << 15, &[exact], 0.015, "cut-out emitter");
}

/// The BSDF at points of a quad whose metallic-roughness texture is
/// metal (B = 255, G = 64) in its left texel and not (B = 0) in its
/// right one, nearest filtering: a conductor of F0 = the base colour's
/// luminance and roughness 64/255 × factor on the left, diffuse on the
/// right; the factors multiply the texels.
#[test]
fn the_bsdf_follows_the_metalness_texture() {
    let mr = png(2, 1, 3, &[0, 64, 255, 0, 64, 0]);
    let mut b = Builder {
        materials: vec![json!({ "name": "inlay", "pbrMetallicRoughness": {
            "baseColorFactor": [0.5, 0.5, 0.5, 1.0], "roughnessFactor": 0.5,
            "metallicRoughnessTexture": { "index": 0 } } })],
        ..Builder::default()
    };
    b.extra
        .insert("images".into(), json!([{ "uri": "mr.png" }]));
    b.extra
        .insert("samplers".into(), json!([{ "magFilter": 9728 }]));
    b.extra
        .insert("textures".into(), json!([{ "source": 0, "sampler": 0 }]));
    quad(
        &mut b,
        "inlay",
        [0.0, 1.0, 0.0, 1.0, 0.0],
        false,
        0,
        |x, y| [x, y],
    );
    b.scene = Some(vec![0]);
    let scene = scene_of(
        &b,
        &[("mr.png", &mr)],
        json!([]),
        json!([{ "type": "point", "position": [0.5, 0.5, 1.0], "intensity": 1.0 }]),
        json!({ "sensors": [ { "name": "p", "type": "irradiance_probe",
            "points": [ { "position": [0.5, 0.5, 0.5], "normal": [0, 0, -1] } ] } ] }),
    );
    let at = |x: f64, y: f64| {
        let ray = radsense::geometry::Ray::new(glam::DVec3::new(x, y, 1.0), -glam::DVec3::Z);
        let hit = scene.geometry.intersect(&ray, None).expect("hit");
        scene.bsdf_at(hit.prim, hit.p, hit.n).bsdf
    };
    match at(0.2, 0.3) {
        Bsdf::Conductor(c) => {
            assert!((c.reflectance - 0.5).abs() < 1e-6, "{c:?}");
            assert!((c.roughness - 0.5 * 64.0 / 255.0).abs() < 1e-6, "{c:?}");
        }
        other => panic!("{other:?}"),
    }
    match at(0.8, 0.7) {
        Bsdf::Diffuse(d) => assert!((d.reflectance - 0.5).abs() < 1e-6, "{d:?}"),
        other => panic!("{other:?}"),
    }
}

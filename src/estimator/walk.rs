//! The random walk shared by eye and light subpaths (THEORY.md §7; Veach
//! 1997 §10.2): one function for both directions, parametrised by the
//! transport mode.

use super::vertex::{reverse_factor, to_area, Kind, Vertex};
use super::Counters;
use crate::bsdf::TransportMode;
use crate::endpoint::abs_cos;
use crate::geometry::Ray;
use crate::math::sampler::{Sampler, Side};
use crate::scene::Scene;
use glam::DVec3;

/// Hard cap on subpath length: reached only by scenes that never absorb
/// (reflectance 1 in a closed room); such paths are counted as truncated.
pub const SAFETY_MAX_VERTICES: usize = 1 << 16;

/// Where a walk starts: the vertex it leaves and the first direction.
pub struct WalkStart {
    /// Ray origin [m].
    pub origin: DVec3,
    /// Primitive the origin lies on.
    pub from: Option<u32>,
    /// Unit direction.
    pub dir: DVec3,
    /// Throughput after the first direction was sampled.
    pub beta: f64,
    /// Solid-angle density of the first direction (0 for a delta).
    pub pdf_dir: f64,
    /// Overrides the first hit's area density: Some(factor) gives
    /// pdf_fwd = factor·|cos θ| (the environment's disk, 1/(πR²)).
    pub first_area_factor: Option<f64>,
}

/// Extend `path` (which holds the endpoint) by a random walk: radiance
/// mode from a sensor (`Side::Eye`), importance mode from a light. Vertices are
/// pushed until the walk escapes, is absorbed, is ended by Russian roulette
/// or reaches `max_vertices`.
pub fn walk(
    scene: &Scene,
    sampler: &mut Sampler,
    side: Side,
    start: WalkStart,
    max_vertices: usize,
    path: &mut Vec<Vertex>,
    counters: &mut Counters,
) {
    let mut ray = Ray {
        origin: start.origin,
        dir: start.dir,
    };
    let mut from = start.from;
    let mut beta = start.beta;
    let mut pdf_dir = start.pdf_dir;
    let mut area_factor = start.first_area_factor;
    let mode = match side {
        Side::Eye => TransportMode::Radiance,
        Side::Light => TransportMode::Importance,
    };
    let limit = max_vertices.min(SAFETY_MAX_VERTICES);
    while path.len() < limit {
        counters.rays += 1;
        let Some(hit) = scene.geometry.intersect(&ray, from) else {
            // An eye ray that escapes reaches the environment (s = 0).
            if mode == TransportMode::Radiance && scene.lights.environment.is_some() {
                let mut v = Vertex::environment(ray.origin, ray.dir, beta, pdf_dir);
                if let Some(prev) = path.last() {
                    v.g_rev = reverse_factor(&v, prev);
                }
                path.push(v);
            }
            return;
        };
        let material = scene.material_of_prim(hit.prim);
        let mut v = Vertex {
            kind: Kind::Surface,
            p: hit.p,
            n: Some(hit.n),
            prim: Some(hit.prim),
            material,
            wo: -ray.dir,
            beta,
            pdf_fwd: 0.0,
            pdf_rev: 0.0,
            delta: false,
            bin: 0,
            g_rev: 0.0,
            mis_sum: 0.0,
        };
        let prev_index = path.len() - 1;
        let prev = &path[prev_index];
        if prev.is_infinite() {
            v.g_rev = reverse_factor(&v, prev);
            v.pdf_fwd = match area_factor.take() {
                Some(f) => f * hit.n.dot(ray.dir).abs(),
                None => to_area(pdf_dir, prev, &v),
            };
        } else {
            // One square root for both directions of the edge: the same
            // values as `to_area` and `reverse_factor`, which MIS relies on.
            let d = v.p - prev.p;
            let d2 = d.length_squared();
            let u = d / d2.sqrt();
            let (g_rev, g_fwd) = if d2 > 0.0 {
                (abs_cos(prev.n, u) / d2, abs_cos(v.n, u) / d2)
            } else {
                (0.0, 0.0)
            };
            v.g_rev = g_rev;
            v.pdf_fwd = match area_factor.take() {
                Some(f) => f * hit.n.dot(ray.dir).abs(),
                None => pdf_dir * g_fwd,
            };
        }
        path.push(v);
        if path.len() >= limit {
            if path.len() >= SAFETY_MAX_VERTICES {
                counters.truncated += 1;
            }
            return;
        }
        let bsdf = &scene.materials[material as usize];
        if bsdf.is_black() {
            return;
        }
        let k = prev_index + 1;
        let Some(bs) = bsdf.sample(hit.n, v.wo, sampler.bsdf(side, k), mode) else {
            return;
        };
        let cos_i = bs.wi.dot(hit.n).abs();
        let r = bs.f * cos_i / bs.pdf;
        if !r.is_finite() || r <= 0.0 {
            return;
        }
        // Reverse density at the previous vertex (pbrt 3rd ed. §16.3.1).
        let mut pdf_rev = bs.pdf_rev;
        let mut pdf_next = bs.pdf;
        if bs.delta {
            path[prev_index + 1].delta = true;
            pdf_rev = 0.0;
            pdf_next = 0.0;
        }
        path[prev_index].pdf_rev = pdf_rev * v.g_rev;
        // Russian roulette on the per-bounce weight: survival min(1, r)
        // keeps the throughput bounded, so variance stays finite even at
        // albedo 0.99 (DESIGN.md, "Error estimates").
        let q = r.min(1.0);
        if q < 1.0 && sampler.roulette(side, k) >= q {
            return;
        }
        beta *= r / q;
        pdf_dir = pdf_next;
        ray = Ray {
            origin: hit.p,
            dir: bs.wi,
        };
        from = Some(hit.prim);
    }
}

//! The random walk shared by eye and light subpaths (docs/theory.md §7; Veach
//! 1997 §10.2): one function for both directions, parametrised by the
//! transport mode.

use super::vertex::{reverse_factor, to_area, Kind, Vertex};
use super::Counters;
use crate::bsdf::TransportMode;
use crate::endpoint::{abs_cos, FirstRay};
use crate::geometry::Ray;
use crate::math::sampler::{Sampler, Side};
use crate::scene::Scene;

/// Hard cap on subpath length: reached only by scenes that never absorb
/// (reflectance 1 in a closed room); such paths are counted as truncated.
pub const SAFETY_MAX_VERTICES: usize = 1 << 16;

/// Most lossless specular bounces in a row a subpath may make: bounces
/// with no random choice and weight 1 (total internal reflection, a
/// mirror of reflectance 1). Light trapped so in a closed dielectric
/// never escapes and is never absorbed; its specular vertices cannot be
/// connected, so such a walk costs time (and BDPT the product of two such
/// lengths) without adding anything unless it meets an emitter or a
/// sensor. Past this many the subpath ends and is counted
/// (`Counters::trapped`, a note): the bounded-cost rule of docs/theory.md
/// §9, "Trapped light".
pub const MAX_LOSSLESS_BOUNCES: u32 = 1 << 14;

/// How far a walk may go: its vertex limit and the vertex from which
/// Russian roulette may end it (docs/theory.md §9, "Delayed roulette").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Reach {
    /// Most vertices the subpath may have, endpoint included.
    pub max_vertices: usize,
    /// The first vertex k (the endpoint is 0, the first surface vertex 1)
    /// whose bounce plays Russian roulette; bounces at k < `roulette_from`
    /// always continue.
    pub roulette_from: usize,
}

/// Extend `path` (which holds the endpoint) by a random walk: radiance
/// mode from a sensor (`Side::Eye`), importance mode from a light. Vertices are
/// pushed until the walk escapes, is absorbed, is ended by Russian roulette
/// (from vertex `reach.roulette_from` on) or reaches `reach.max_vertices`.
pub fn walk(
    scene: &Scene,
    sampler: &mut Sampler,
    side: Side,
    start: FirstRay,
    reach: Reach,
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
    let limit = reach.max_vertices.min(SAFETY_MAX_VERTICES);
    let mut lossless = 0u32;
    while path.len() < limit {
        counters.rays += 1;
        let Some(hit) = scene.geometry.intersect(&ray, from) else {
            // An eye ray that escapes reaches the environment (s = 0).
            if mode == TransportMode::Radiance && scene.lights.environment.is_some() {
                let mut v = Vertex::escaped(ray.origin, ray.dir, beta, pdf_dir);
                if let Some(prev) = path.last() {
                    v.g_rev = reverse_factor(&v, prev);
                }
                path.push(v);
            }
            return;
        };
        let bsdf = scene.bsdf_at(hit.prim, hit.p, hit.n);
        let mut v = Vertex {
            kind: Kind::Surface,
            p: hit.p,
            n: Some(hit.n),
            prim: Some(hit.prim),
            bsdf,
            wo: -ray.dir,
            beta,
            pdf_fwd: 0.0,
            pdf_rev: 0.0,
            delta: false,
            bin: 0,
            g_rev: 0.0,
            mis_sum: 0.0,
            infinite: false,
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
        // A deterministic lossless bounce (docs/theory.md §9, "Trapped
        // light"): no choice was made (probability 1) and nothing was lost.
        if bs.delta && bs.pdf >= 1.0 && (r - 1.0).abs() <= 1e-9 {
            lossless += 1;
            if lossless > MAX_LOSSLESS_BOUNCES {
                counters.trapped += 1;
                return;
            }
        } else {
            lossless = 0;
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
        // Russian roulette on the per-bounce weight r (docs/theory.md §9):
        // none before vertex `reach.roulette_from`, then survival min(1, r),
        // which keeps the throughput bounded, so variance stays finite even
        // at albedo 0.99. A specular transmission's r is the radiance-mode
        // index factor (η_o/η_t)² alone (its T was the discrete choice
        // probability), which is not a loss: it always continues, like
        // pbrt-v3's `etaScale` (§9, "Refraction and the roulette").
        let transmitted = bs.delta && bs.wi.dot(hit.n) * v.wo.dot(hit.n) < 0.0;
        let q = if k < reach.roulette_from || transmitted {
            1.0
        } else {
            r.min(1.0)
        };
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

//! Tests of `radsense::geometry`: analytic hits, area sampling, robustness
//! of a closed room at extreme offsets and scales, and BVH vs brute force.

use glam::{DMat3, DVec3};
use radsense::geometry::*;
use std::f64::consts::PI;

/// splitmix64: a tiny deterministic RNG so every test is reproducible.
struct Rng(u64);

impl Rng {
    fn u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn f64(&mut self) -> f64 {
        (self.u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn pair(&mut self) -> [f64; 2] {
        [self.f64(), self.f64()]
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.f64()
    }
    fn cube(&mut self, h: f64) -> DVec3 {
        DVec3::new(self.range(-h, h), self.range(-h, h), self.range(-h, h))
    }
    fn sphere(&mut self) -> DVec3 {
        let z = 1.0 - 2.0 * self.f64();
        let s = (1.0 - z * z).max(0.0).sqrt();
        let phi = 2.0 * PI * self.f64();
        DVec3::new(s * phi.cos(), s * phi.sin(), z)
    }
    /// Uniform on the hemisphere around `n` (reflecting a sphere sample).
    fn hemisphere(&mut self, n: DVec3) -> DVec3 {
        let d = self.sphere();
        if d.dot(n) < 0.0 {
            -d
        } else {
            d
        }
    }
}

fn v3(x: f64, y: f64, z: f64) -> DVec3 {
    DVec3::new(x, y, z)
}

fn rect(center: DVec3, u: DVec3, v: DVec3) -> Shape {
    Shape::Rectangle { center, u, v }
}

fn ball(center: DVec3, radius: f64) -> Shape {
    Shape::Sphere { center, radius }
}

fn prim(shape: Shape, owner: u32, index: u32) -> Prim {
    Prim {
        shape,
        owner,
        index,
    }
}

/// A geometry of the given shapes, each its own owner.
fn scene(shapes: &[Shape]) -> Geometry {
    let prims = shapes.iter().enumerate();
    Geometry::new(prims.map(|(i, &s)| prim(s, i as u32, 0)).collect())
}

/// The closest hit from `o` towards `towards` (any length).
fn cast(g: &Geometry, o: DVec3, towards: DVec3, from: Option<u32>) -> Option<Hit> {
    g.intersect(&Ray::new(o, towards.normalize()), from)
}

fn near(a: DVec3, b: DVec3) -> bool {
    (a - b).length() < 1e-12 * (1.0 + a.length())
}

#[track_caller]
fn assert_hit(h: Option<Hit>, t: f64, p: DVec3, n: DVec3) {
    let h = h.expect("expected a hit");
    assert!((h.t - t).abs() < 1e-12 * (1.0 + t), "t {} != {t}", h.t);
    assert!(
        near(h.p, p) && near(h.n, n),
        "p {} n {} != {p} {n}",
        h.p,
        h.n
    );
}

#[track_caller]
fn assert_misses(g: &Geometry, rays: &[(DVec3, DVec3)]) {
    for &(o, d) in rays {
        assert!(cast(g, o, d, None).is_none(), "{o} towards {d} hit");
    }
}

#[test]
fn rectangle_hits() {
    let (c, z) = (v3(1.0, 2.0, 3.0), DVec3::Z);
    let g = scene(&[rect(c, 2.0 * DVec3::X, DVec3::Y)]);
    let p = v3(1.5, 2.5, 3.0);
    assert_hit(cast(&g, p + 7.0 * z, -z, None), 7.0, p, z);
    // From behind: the front normal is reported either way.
    assert_hit(cast(&g, p - 4.0 * z, z, None), 4.0, p, z);
    let (o, p) = (v3(-1.0, 2.0, 5.0), v3(2.0, 2.5, 3.0));
    assert_hit(cast(&g, o, p - o, None), 13.25f64.sqrt(), p, z);
    assert!(cast(&g, v3(2.99, 2.9, 9.0), -z, None).is_some());
    // Outside the edges, parallel (in the plane or above it), pointing away.
    let d = v3(1.0, 1.0, 0.0);
    assert_misses(
        &g,
        &[
            (v3(3.01, 2.0, 9.0), -z),
            (v3(1.5, 3.01, 9.0), -z),
            (c, DVec3::X),
            (c + z, d),
            (c + z, z),
        ],
    );
    // Leaving the rectangle itself never re-hits it.
    assert!(cast(&g, c, v3(0.3, 0.1, 1.0), Some(0)).is_none() && g.escapes(c, Some(0), z));

    // A skewed parallelogram: points inside its bounding box but outside it.
    let skew = rect(DVec3::ZERO, DVec3::X, d);
    let g = scene(&[skew]);
    assert!(cast(&g, v3(1.4, 0.5, 1.0), -z, None).is_some());
    assert!(cast(&g, v3(0.1, 0.99, 1.0), -z, None).is_some());
    assert_misses(&g, &[(v3(-1.5, 0.5, 1.0), -z), (v3(0.1, 1.01, 1.0), -z)]);
    for (s, t) in [(0.25, 0.8), (0.0, 1.0), (0.6, 0.1)] {
        let p = (2.0 * s - 1.0) * DVec3::X + (2.0 * t - 1.0) * d;
        let (s2, t2) = skew.rect_coords(p).expect("rectangle has coordinates");
        assert!(
            (s2 - s).abs() < 1e-12 && (t2 - t).abs() < 1e-12,
            "{s2},{t2}"
        );
    }
    assert_eq!(ball(DVec3::ZERO, 1.0).rect_coords(DVec3::X), None);
}

#[test]
fn disk_hits() {
    let (c, n, e) = (DVec3::ONE, v3(1.0, 0.0, 1.0).normalize(), DVec3::Y);
    let g = scene(&[Shape::Disk {
        center: c,
        normal: n,
        radius: 0.5,
    }]);
    assert_hit(
        cast(&g, c + 0.3 * e + 2.0 * n, -n, None),
        2.0,
        c + 0.3 * e,
        n,
    );
    assert_hit(
        cast(&g, c + 0.49 * e - 3.0 * n, n, None),
        3.0,
        c + 0.49 * e,
        n,
    );
    let (o, p) = (c + 2.0 * n - 2.0 * e, c + 0.2 * n.cross(e));
    assert_hit(cast(&g, o, p - o, None), (p - o).length(), p, n);
    assert_misses(&g, &[(c + 0.51 * e + 2.0 * n, -n), (c + n, e), (c, e)]);
}

#[test]
fn sphere_hits() {
    let (c, r, z) = (DVec3::ONE, 2.0, DVec3::Z);
    let g = scene(&[ball(c, r)]);
    assert_hit(
        cast(&g, v3(1.0, 1.0, -5.0), z, None),
        4.0,
        v3(1.0, 1.0, -1.0),
        -z,
    );
    // From inside: the far side, front (outward) normal.
    assert_hit(
        cast(&g, c, DVec3::X, None),
        2.0,
        v3(3.0, 1.0, 1.0),
        DVec3::X,
    );
    let x = 2.999;
    let t = 6.0 - (r * r - (x - 1.0) * (x - 1.0)).sqrt();
    let p = v3(x, 1.0, -5.0 + t);
    assert_hit(cast(&g, v3(x, 1.0, -5.0), z, None), t, p, (p - c) / r);
    assert_misses(&g, &[(v3(3.001, 1.0, -5.0), z), (v3(1.0, 1.0, 5.0), z)]);
    // Grazing a unit sphere from 10⁷ m: b² − c would lose the discriminant.
    let (o, t) = (v3(0.999, 0.0, -1e7), 1e7 - (1.0 - 0.999f64 * 0.999).sqrt());
    let h = cast(&scene(&[ball(DVec3::ZERO, 1.0)]), o, z, None).expect("grazing hit");
    assert!((h.t - t).abs() < 1e-6, "t {} != {t}", h.t);
    // Leaving the sphere: inward hits the far root only, outward escapes.
    let (o, d) = (v3(1.0, 1.0, -1.0), v3(0.6, 0.0, 0.8));
    assert_hit(cast(&g, o, z, Some(0)), 4.0, v3(1.0, 1.0, 3.0), z);
    assert_hit(
        cast(&g, o, d, Some(0)),
        3.2,
        o + 3.2 * d,
        (o + 3.2 * d - c) / r,
    );
    assert!(cast(&g, o, -z, Some(0)).is_none() && g.escapes(o, Some(0), -z));
    assert!(!g.escapes(o, Some(0), z));
}

#[test]
fn triangle_hits() {
    let (o, z) = (DVec3::splat(5.0), DVec3::Z);
    let p = [o, o + DVec3::X, o + DVec3::Y];
    let g = scene(&[Shape::Triangle { p }]);
    let q = o + v3(0.2, 0.3, 0.0);
    assert_hit(cast(&g, q + z, -z, None), 1.0, q, z);
    let from = o + v3(-1.0, -2.0, 2.0);
    assert_hit(cast(&g, from, q - from, None), (q - from).length(), q, z);
    let miss = [
        (o + v3(0.6, 0.6, 1.0), -z),
        (o + v3(-0.01, 0.5, 1.0), -z),
        (o + v3(0.2, 0.2, 1.0), DVec3::X),
    ];
    assert_misses(&g, &miss);
    let g = scene(&[Shape::Triangle {
        p: [p[0], p[2], p[1]],
    }]);
    assert_hit(cast(&g, q + z, -z, None), 1.0, q, -z);
}

#[test]
fn closest_hit_and_queries() {
    let z = DVec3::Z;
    let t = Shape::Triangle {
        p: [v3(-1.0, -1.0, 10.0), v3(2.0, 0.0, 10.0), v3(0.0, 2.0, 10.0)],
    };
    let g = scene(&[t, ball(5.0 * z, 1.0), rect(DVec3::ZERO, DVec3::X, DVec3::Y)]);
    assert_eq!(g.prims().len(), 3);
    assert_eq!(g.bounds(), (v3(-1.0, -1.0, 0.0), v3(2.0, 2.0, 10.0)));
    let (mut o, mut from) = (-z, None);
    for (prim, t) in [(2, 1.0), (1, 4.0), (1, 2.0), (0, 4.0)] {
        let h = cast(&g, o, z, from).expect("chain of hits");
        assert_eq!((h.prim, h.t), (prim, t));
        (o, from) = (h.p, Some(h.prim));
    }
    assert!(cast(&g, o, z, from).is_none());
    assert!(g.escapes(o, from, z) && !g.escapes(-z, None, z));
    assert!(!g.visible(-z, None, 11.0 * z, None));
    assert!(g.visible(DVec3::ZERO, Some(2), 4.0 * z, Some(1)));
    assert!(!g.visible(DVec3::ZERO, Some(2), 6.0 * z, Some(1)));
    assert!(g.visible(4.0 * z, Some(1), 6.0 * z, Some(1)));
    assert!(g.visible(6.0 * z, Some(1), 10.0 * z, Some(0)));
    assert!(!g.visible(4.0 * z, Some(1), 10.0 * z, Some(0)));

    let empty = Geometry::new(Vec::new());
    assert!(empty.intersect(&Ray::new(DVec3::ZERO, z), None).is_none());
    assert!(empty.escapes(DVec3::ZERO, None, z) && empty.visible(DVec3::ZERO, None, z, None));
    assert_eq!(empty.bounds(), (DVec3::ZERO, DVec3::ZERO));
}

/// Samples `shape` and checks points on it (`on`), normals, bounds, the
/// centroid, and a chi-square test of uniformity over `cells` equal-area
/// cells (`cell` maps a point to its cell).
#[track_caller]
fn check_sampling(
    shape: Shape,
    (area, centroid, size): (f64, DVec3, f64),
    on: impl Fn(DVec3) -> bool,
    cell: impl Fn(DVec3) -> usize,
    cells: usize,
) {
    assert!(
        (shape.area() - area).abs() < 1e-12 * area,
        "area {}",
        shape.area()
    );
    const N: usize = 200_000;
    let mut rng = Rng(7);
    let (mut counts, mut mean) = (vec![0usize; cells], DVec3::ZERO);
    let (lo, hi) = shape.bounds();
    let slack = DVec3::splat(1e-12 * size);
    for _ in 0..N {
        let (p, n) = shape.sample_area(rng.pair());
        assert!(
            on(p) && p.cmpge(lo - slack).all() && p.cmple(hi + slack).all(),
            "{p}"
        );
        assert!(
            (n.length() - 1.0).abs() < 1e-12 && near(n, shape.normal_at(p)),
            "{n}"
        );
        mean += p / N as f64;
        counts[cell(p)] += 1;
    }
    let sd = 4.0 * size / (N as f64).sqrt();
    assert!((mean - centroid).length() < sd, "mean {mean} != {centroid}");
    let expect = N as f64 / cells as f64;
    let chi2: f64 = counts
        .iter()
        .map(|&c| (c as f64 - expect).powi(2) / expect)
        .sum();
    let dof = (cells - 1) as f64;
    assert!(
        chi2 < dof + 6.0 * (2.0 * dof).sqrt(),
        "chi2 {chi2}, {dof} dof"
    );
}

/// Index of `x ∈ [0, 1]` among `k` equal bins.
fn bin(x: f64, k: usize) -> usize {
    ((x * k as f64) as usize).min(k - 1)
}

#[test]
fn rectangle_sampling_is_uniform() {
    // Skewed parallelogram; cells on its (s, t) grid.
    let (c, u, v) = (v3(1.0, -2.0, 0.5), v3(2.0, 0.0, 0.5), v3(0.5, 1.0, 0.0));
    let shape = rect(c, u, v);
    let n = u.cross(v).normalize();
    let on = |p: DVec3| (p - c).dot(n).abs() < 1e-12;
    let cell = |p: DVec3| {
        shape
            .rect_coords(p)
            .map_or(0, |(s, t)| bin(s, 8) * 8 + bin(t, 8))
    };
    check_sampling(shape, (4.0 * u.cross(v).length(), c, 3.0), on, cell, 64);
}

#[test]
fn disk_sampling_is_uniform() {
    // Tilted disk; cells are 8 equal-area rings × 8 sectors.
    let (c, r, n) = (v3(0.0, 3.0, 1.0), 1.5, v3(1.0, -2.0, 2.0) / 3.0);
    let shape = Shape::Disk {
        center: c,
        normal: n,
        radius: r,
    };
    let (e1, e2) = n.any_orthonormal_pair();
    let on = |p: DVec3| (p - c).dot(n).abs() < 1e-12 && (p - c).length() <= r * (1.0 + 1e-12);
    let cell = |p: DVec3| {
        let q = p - c;
        let phi = q.dot(e2).atan2(q.dot(e1)) + PI;
        bin(q.length_squared() / (r * r), 8) * 8 + bin(phi / (2.0 * PI), 8)
    };
    check_sampling(shape, (PI * r * r, c, r), on, cell, 64);
}

#[test]
fn sphere_sampling_is_uniform() {
    // Cells are 8 z-bands (equal area by Archimedes) × 8 sectors.
    let (c, r) = (v3(-1.0, 0.5, 2.0), 0.7);
    let on = |p: DVec3| ((p - c).length() - r).abs() < 1e-12;
    let cell = |p: DVec3| {
        let q = (p - c) / r;
        bin((q.z + 1.0) / 2.0, 8) * 8 + bin((q.y.atan2(q.x) + PI) / (2.0 * PI), 8)
    };
    check_sampling(ball(c, r), (4.0 * PI * r * r, c, r), on, cell, 64);
}

#[test]
fn triangle_sampling_is_uniform() {
    let p = [v3(0.0, 0.0, 1.0), v3(2.0, 0.5, 1.0), v3(0.5, 3.0, 2.0)];
    let bary = |q: DVec3| {
        let (e1, e2, w) = (p[1] - p[0], p[2] - p[0], q - p[0]);
        let (d11, d12, d22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
        let det = d11 * d22 - d12 * d12;
        let (w1, w2) = (w.dot(e1), w.dot(e2));
        ((d22 * w1 - d12 * w2) / det, (d11 * w2 - d12 * w1) / det)
    };
    let n = (p[1] - p[0]).cross(p[2] - p[0]);
    let on = |q: DVec3| {
        let ((b1, b2), tol) = (bary(q), 1e-12);
        (q - p[0]).dot(n.normalize()).abs() < tol && b1.min(b2) > -tol && b1 + b2 < 1.0 + tol
    };
    // Cells: 4 equal-area bands of the weight of p0 (area fraction of
    // {w0 ≤ x} is 1 − (1 − x)²), each cut in 4 along the opposite edge.
    let cell = |q: DVec3| {
        let (b1, b2) = bary(q);
        let w0 = (1.0 - b1 - b2).clamp(0.0, 1.0);
        bin(1.0 - (1.0 - w0).powi(2), 4) * 4 + bin(b1 / (b1 + b2), 4)
    };
    let stats = (0.5 * n.length(), (p[0] + p[1] + p[2]) / 3.0, 3.0);
    check_sampling(Shape::Triangle { p }, stats, on, cell, 16);
}

/// A similarity transform `p ↦ t + s·R·p` from the unit test frame to world.
struct Xf {
    t: DVec3,
    s: f64,
    r: DMat3,
}

impl Xf {
    fn new(t: DVec3, s: f64, r: DMat3) -> Xf {
        Xf { t, s, r }
    }
    fn p(&self, p: DVec3) -> DVec3 {
        self.t + self.s * (self.r * p)
    }
    fn v(&self, v: DVec3) -> DVec3 {
        self.s * (self.r * v)
    }
    fn inv(&self, p: DVec3) -> DVec3 {
        self.r.transpose() * ((p - self.t) / self.s)
    }
}

const SPHERE_C: DVec3 = DVec3::new(0.2, -0.15, -0.2);
const SPHERE_R: f64 = 0.18;
const OCTA_C: DVec3 = DVec3::new(-0.2, 0.2, 0.15);
const OCTA_A: f64 = 0.15;
const FLOOR: u32 = 4;
const CEILING: u32 = 5;
const SPHERE: u32 = 6;

/// The unit room `[−½, ½]³`: 6 inward-facing walls (prims 0–5, wall `2k+1`
/// at `+½` on axis k), a sphere (6) and an outward octahedron mesh (7–14,
/// owner 7), all mapped through `xf`.
fn room(xf: &Xf) -> Vec<Prim> {
    let e = |i: usize| DVec3::AXES[i % 3];
    let mut prims = Vec::new();
    for k in 0..3 {
        for sigma in [-1.0, 1.0] {
            let (ea, eb) = (0.5 * e(k + 1), 0.5 * e(k + 2));
            let (u, v) = if sigma > 0.0 { (eb, ea) } else { (ea, eb) };
            let wall = rect(xf.p(0.5 * sigma * e(k)), xf.v(u), xf.v(v));
            prims.push(prim(wall, prims.len() as u32, 0));
        }
    }
    prims.push(prim(ball(xf.p(SPHERE_C), xf.s * SPHERE_R), SPHERE, 0));
    for j in 0..8u32 {
        let s = |b: u32| if j & (1 << b) != 0 { -1.0 } else { 1.0 };
        let v = |b: usize| xf.p(OCTA_C + OCTA_A * s(b as u32) * e(b));
        let (a, mut b, mut c) = (v(0), v(1), v(2));
        if s(0) * s(1) * s(2) < 0.0 {
            std::mem::swap(&mut b, &mut c);
        }
        prims.push(prim(Shape::Triangle { p: [a, b, c] }, 7, j));
    }
    prims
}

/// Unit-frame ground truth: does the segment a–b pass through the sphere
/// (`Some(true)`), clear it (`Some(false)`), or graze it (`None`)?
fn sphere_blocks(a: DVec3, b: DVec3) -> Option<bool> {
    let ab = b - a;
    let s = ((SPHERE_C - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
    let dist = (a + s * ab - SPHERE_C).length();
    ((dist - SPHERE_R).abs() > 1e-5).then_some(dist < SPHERE_R)
}

/// The same for the octahedron `|p − c|₁ ≤ a` (convex: ternary search).
fn octa_blocks(a: DVec3, b: DVec3) -> Option<bool> {
    let f = |s: f64| (a + s * (b - a) - OCTA_C).abs().element_sum();
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..200 {
        let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
        (lo, hi) = if f(m1) < f(m2) { (lo, m2) } else { (m1, hi) };
    }
    let m = f(0.5 * (lo + hi));
    ((m - OCTA_A).abs() > 1e-5).then_some(m < OCTA_A)
}

/// A room mapped through `xf`, with the resolution of its coordinates.
struct Room {
    xf: Xf,
    prims: Vec<Prim>,
    g: Geometry,
    diag: f64,
    /// How far a sampled point may sit off its surface: its rounding.
    res: f64,
    /// Below this |cos| a segment touching the sphere is ill-conditioned at
    /// the resolution `res`.
    grazing: f64,
}

impl Room {
    fn new(xf: Xf) -> Room {
        let prims = room(&xf);
        let g = Geometry::new(prims.clone());
        let (lo, hi) = g.bounds();
        let res = 2.0 * f64::EPSILON * lo.abs().max(hi.abs()).max_element();
        let grazing = (8.0 * res / (xf.s * SPHERE_R)).sqrt();
        let diag = (hi - lo).length();
        Room {
            xf,
            prims,
            g,
            diag,
            res,
            grazing,
        }
    }

    /// Rays from random surface points into the enclosed side hit a surface
    /// inside the room, never their own planar prim, and leave the sphere
    /// inwards through its far side.
    fn rays_stay_inside(&self, rng: &mut Rng) {
        let (g, xf) = (&self.g, &self.xf);
        let mut bad = Vec::new();
        for _ in 0..100_000 {
            let i = (rng.u64() % self.prims.len() as u64) as u32;
            let shape = self.prims[i as usize].shape;
            let (p, n) = shape.sample_area(rng.pair());
            let side = if i < 6 || rng.f64() < 0.5 { n } else { -n };
            let d = rng.hemisphere(side);
            let r = Ray::new(p, d);
            let hit = g.intersect(&r, Some(i));
            let ok = hit.is_some_and(|h| {
                let cos = -d.dot(n);
                let chord = -2.0 * (p - xf.p(SPHERE_C)).dot(d);
                let sphere_ok = match (i == SPHERE, cos > self.grazing) {
                    (false, _) => true,
                    (true, true) => {
                        let tol = 4.0 * self.res / cos + 1e-9 * self.diag;
                        h.prim == SPHERE && (h.t - chord).abs() <= tol
                    }
                    (true, false) => h.prim != SPHERE || cos > 0.0,
                };
                h.t > 0.0
                    && sphere_ok
                    && xf.inv(h.p).abs().max_element() <= 0.5 + 1e-6
                    && (h.p - r.at(h.t)).length() <= 1e-9 * self.diag
                    && (h.n - g.prim(h.prim).shape.normal_at(h.p)).length() < 1e-6
                    && !(h.prim == i && shape.is_planar())
            });
            if !ok || g.escapes(p, Some(i), d) {
                bad.push((i, p, d, hit));
            }
        }
        assert!(
            bad.is_empty(),
            "{} bad rays: {:?}",
            bad.len(),
            &bad[..bad.len().min(3)]
        );
    }

    /// Rays from inside aimed exactly at the room's edges and corners, where
    /// walls meet, do not slip through the seam.
    fn seams_are_closed(&self, rng: &mut Rng) {
        let (g, xf) = (&self.g, &self.xf);
        for k in 0..20_000 {
            let corner = DVec3::new(rng.f64(), rng.f64(), rng.f64()).map(|c| c.round() - 0.5);
            let axis = DVec3::AXES[k % 3];
            let along = if k % 4 == 3 {
                0.0
            } else {
                rng.range(-0.5, 0.5)
            };
            let target = xf.p(corner * (DVec3::ONE - axis) + along * axis);
            let o = xf.p(rng.cube(0.45));
            let (d, len) = ((target - o).normalize(), (target - o).length());
            let hit = g.intersect(&Ray::new(o, d), None);
            let inside =
                |h: Hit| h.t <= len * (1.0 + 1e-3) && xf.inv(h.p).abs().max_element() <= 0.5 + 1e-6;
            let (uo, ut) = (xf.inv(o), xf.inv(target));
            assert!(hit.is_some_and(inside), "leaked {uo} -> {ut}: {hit:?}");
            assert!(!g.escapes(o, None, d), "escaped {uo} -> {ut}");
        }
    }

    /// `visible` between the floor and the ceiling, the sphere and the mesh
    /// matches the unit-frame answer, both ways round.
    fn visibility_is_exact(&self, rng: &mut Rng) {
        let (g, xf, prims) = (&self.g, &self.xf, &self.prims);
        let check = |a: DVec3, pa: u32, b: DVec3, pb: u32, truth: bool| {
            let msg = format!("{} on {pa} to {} on {pb}", xf.inv(a), xf.inv(b));
            assert_eq!(g.visible(a, Some(pa), b, Some(pb)), truth, "{msg}");
            assert_eq!(g.visible(b, Some(pb), a, Some(pa)), truth, "{msg}");
        };
        let facing = |a: DVec3, b: DVec3, nb: DVec3| {
            let f = (a - b).dot(nb) / (a - b).length();
            (f.abs() > self.grazing.max(1e-5)).then_some(f > 0.0)
        };
        let (mut clear, mut blocked, mut checked) = (0, 0, 0);
        for _ in 0..20_000 {
            let (a, _) = prims[FLOOR as usize].shape.sample_area(rng.pair());
            let ua = xf.inv(a);
            let (b, _) = prims[CEILING as usize].shape.sample_area(rng.pair());
            let ub = xf.inv(b);
            if let (Some(s), Some(o)) = (sphere_blocks(ua, ub), octa_blocks(ua, ub)) {
                check(a, FLOOR, b, CEILING, !(s || o));
                clear += !(s || o) as u32;
                blocked += s as u32;
            }
            let (b, _) = prims[SPHERE as usize].shape.sample_area(rng.pair());
            let ub = xf.inv(b);
            let f = facing(ua, ub, (ub - SPHERE_C) / SPHERE_R);
            if let (Some(f), Some(o)) = (f, octa_blocks(ua, ub)) {
                check(a, FLOOR, b, SPHERE, f && !o);
                checked += 1;
            }
            let k = 7 + (rng.u64() % 8) as u32;
            let (b, nb) = prims[k as usize].shape.sample_area(rng.pair());
            let ub = xf.inv(b);
            let f = facing(ua, ub, xf.r.transpose() * nb);
            if let (Some(f), Some(s)) = (f, sphere_blocks(ua, ub)) {
                check(a, FLOOR, b, k, f && !s);
                checked += 1;
            }
        }
        assert!(
            clear > 1000 && blocked > 1000 && checked > 30_000,
            "{clear} {blocked} {checked}"
        );
    }
}

fn check_room(xf: Xf, seed: u64) {
    let (room, mut rng) = (Room::new(xf), Rng(seed));
    room.rays_stay_inside(&mut rng);
    room.seams_are_closed(&mut rng);
    room.visibility_is_exact(&mut rng);
}

#[test]
fn room_unit_scale() {
    check_room(Xf::new(DVec3::ZERO, 1.0, DMat3::IDENTITY), 1);
}

#[test]
fn room_far_from_origin() {
    check_room(Xf::new(DVec3::new(1e5, -1e5, 1e5), 1.0, DMat3::IDENTITY), 2);
}

#[test]
fn room_tiny() {
    check_room(Xf::new(DVec3::ZERO, 1e-4, DMat3::IDENTITY), 3);
}

#[test]
fn room_tiny_and_far() {
    check_room(
        Xf::new(DVec3::new(1e5, -1e5, 1e5), 1e-4, DMat3::IDENTITY),
        4,
    );
}

#[test]
fn room_rotated_tiny_and_far() {
    let r = DMat3::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
    check_room(Xf::new(DVec3::new(-3e4, 1e5, 7e4), 1e-4, r), 5);
}

/// Rays leaving a closed convex mesh from points on its edges and vertices
/// into the outer side must escape (no neighbour re-hit at t ≈ 0); rays
/// from face points into the inner side must hit another face.
fn check_convex_mesh(xf: Xf) {
    let prims: Vec<Prim> = room(&xf).split_off(7);
    let g = Geometry::new(prims.clone());
    let mut rng = Rng(31);
    for k in 0..50_000 {
        let j = (rng.u64() % 8) as u32;
        let Shape::Triangle { p } = prims[j as usize].shape else {
            unreachable!()
        };
        let n = prims[j as usize].shape.normal_at(p[0]);
        let (a, b) = (p[k % 3], p[(k + 1) % 3]);
        let s = if k % 5 == 0 { 0.0 } else { rng.f64() };
        let o = a + s * (b - a);
        let d = rng.hemisphere(n);
        let hit = g.intersect(&Ray::new(o, d), Some(j));
        assert!(hit.is_none() && g.escapes(o, Some(j), d), "{k}: {hit:?}");
        let (o, _) = prims[j as usize].shape.sample_area(rng.pair());
        let d = rng.hemisphere(-n);
        let hit = g.intersect(&Ray::new(o, d), Some(j));
        assert!(hit.is_some_and(|h| h.prim != j), "{k}: {hit:?}");
    }
}

#[test]
fn convex_mesh_edges() {
    check_convex_mesh(Xf::new(DVec3::ZERO, 1.0, DMat3::IDENTITY));
    let r = DMat3::from_axis_angle(DVec3::new(1.0, -1.0, 3.0).normalize(), 0.4);
    check_convex_mesh(Xf::new(DVec3::new(7e4, -1e5, 3e4), 1e-4, r));
}

/// A floor of 40×40 abutting tiles seen from 10⁴ room sizes away: every
/// ray aimed at the floor hits, and hits the tile it was aimed at.
fn check_tiles(xf: Xf) {
    const M: usize = 40;
    let h = 0.5 / M as f64;
    let tile = |k: usize| {
        let (i, j) = ((k / M) as f64, (k % M) as f64);
        let c = DVec3::new((2.0 * i + 1.0) * h - 0.5, (2.0 * j + 1.0) * h - 0.5, 0.0);
        let (u, v) = (xf.v(h * DVec3::X), xf.v(h * DVec3::Y));
        prim(rect(xf.p(c), u, v), k as u32, 0)
    };
    let g = Geometry::new((0..M * M).map(tile).collect());
    let mut rng = Rng(21);
    for _ in 0..10_000 {
        let o = 1e4 * rng.hemisphere(DVec3::Z);
        let target = DVec3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), 0.0);
        let d = (xf.p(target) - xf.p(o)).normalize();
        let hit = g.intersect(&Ray::new(xf.p(o), d), None);
        let cell = (target + 0.5) * M as f64;
        let f = cell.fract();
        let seam = f.min(1.0 - f).truncate().min_element();
        let want = cell.x as u32 * M as u32 + cell.y as u32;
        assert!(
            hit.is_some_and(|h| seam < 1e-4 || h.prim == want),
            "aimed at {target} from {o}: {hit:?}"
        );
    }
}

#[test]
fn far_views_of_tiles() {
    check_tiles(Xf::new(DVec3::ZERO, 1.0, DMat3::IDENTITY));
    let r = DMat3::from_rotation_x(0.3);
    check_tiles(Xf::new(DVec3::new(1e5, -1e5, 1e5), 1e-4, r));
}

/// Brute-force Möller–Trumbore, accepting barycentrics down to `−tol`.
fn brute(tris: &[[DVec3; 3]], o: DVec3, d: DVec3, tol: f64) -> Option<(f64, u32)> {
    let mut best: Option<(f64, u32)> = None;
    for (i, p) in tris.iter().enumerate() {
        let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
        let pv = d.cross(e2);
        let inv = 1.0 / e1.dot(pv);
        let s = o - p[0];
        let qv = s.cross(e1);
        let (b1, b2, t) = (s.dot(pv) * inv, d.dot(qv) * inv, e2.dot(qv) * inv);
        if b1 >= -tol
            && b2 >= -tol
            && b1 + b2 <= 1.0 + tol
            && t > 0.0
            && best.is_none_or(|b| t < b.0)
        {
            best = Some((t, i as u32));
        }
    }
    best
}

/// 10⁴ random triangles: BVH closest hits, escapes and segment visibility
/// agree with brute force for 10⁴ rays, some from far outside.
fn check_brute(xf: Xf, loose: f64) {
    let mut rng = Rng(11);
    let tris: Vec<[DVec3; 3]> = (0..10_000)
        .map(|_| {
            let c = rng.cube(1.0);
            [(); 3].map(|_| xf.p(c + 0.08 * rng.cube(1.0)))
        })
        .collect();
    let prims = tris.iter().enumerate();
    let g = Geometry::new(
        prims
            .map(|(i, &p)| prim(Shape::Triangle { p }, i as u32, 0))
            .collect(),
    );
    let (mut hits, mut edge_cases) = (0, 0);
    for k in 0..10_000 {
        let (o, d) = if k % 10 == 0 {
            let o = 1e4 * rng.sphere();
            (o, (rng.cube(1.0) - o).normalize())
        } else {
            (rng.cube(1.5), rng.sphere())
        };
        let (o, d) = (xf.p(o), xf.r * d);
        let got = g.intersect(&Ray::new(o, d), None).map(|h| (h.t, h.prim));
        let same = |want: Option<(f64, u32)>| match (got, want) {
            (None, None) => true,
            (Some((t, i)), Some((u, j))) => (t - u).abs() <= 1e-9 * t && (i == j || t == u),
            _ => false,
        };
        let (strict, wide) = (brute(&tris, o, d, 0.0), brute(&tris, o, d, loose));
        if !same(strict) {
            // Only within the documented edge slack may the answers differ.
            assert!(
                same(wide),
                "ray {k}: bvh {got:?} vs brute {strict:?} / {wide:?}"
            );
            edge_cases += 1;
        }
        hits += got.is_some() as u32;
        assert_eq!(g.escapes(o, None, d), got.is_none(), "ray {k}");
        let len = xf.s * rng.range(0.0, 3.0);
        if got.is_none_or(|(t, _)| (t - len).abs() > 1e-9 * len) {
            let open = got.is_none_or(|(t, _)| t > len);
            assert_eq!(
                g.visible(o, None, o + len * d, None),
                open,
                "ray {k}, len {len}"
            );
        }
    }
    assert!(
        hits > 3000 && edge_cases < 5,
        "{hits} hits, {edge_cases} edge cases"
    );
}

#[test]
fn bvh_matches_brute_force() {
    check_brute(Xf::new(DVec3::ZERO, 1.0, DMat3::IDENTITY), 1e-8);
}

#[test]
fn bvh_matches_brute_force_tiny_and_far() {
    let r = DMat3::from_axis_angle(DVec3::new(-2.0, 1.0, 0.5).normalize(), 1.1);
    check_brute(Xf::new(DVec3::new(1e5, 2e4, -1e5), 1e-4, r), 1e-4);
}

/// A degenerate mesh (many coincident triangles, plus a stack of nested
/// ones) makes a BVH far deeper than a sane one (over a hundred levels);
/// queries still work: the nearest copy is found and the stack blocks.
#[test]
fn degenerate_deep_bvh_is_traversed() {
    let tri = |s: f64, z: f64| Shape::Triangle {
        p: [
            DVec3::new(0.0, 0.0, z),
            DVec3::new(s, 0.0, z),
            DVec3::new(0.0, s, z),
        ],
    };
    let mut prims: Vec<Prim> = (0..1000).map(|i| prim(tri(1.0, 0.0), 0, i)).collect();
    // Nested, ever smaller copies above the stack, each its own owner.
    prims.extend(
        (0..200).map(|i| prim(tri(0.97f64.powi(i as i32), 1.0 + 1e-3 * i as f64), 1 + i, 0)),
    );
    let g = Geometry::new(prims);
    let o = DVec3::new(0.01, 0.01, 5.0);
    let hit = cast(&g, o, -DVec3::Z, None).expect("hits the nested stack");
    // The topmost nested triangle that still covers (0.01, 0.01), the
    // last i with 0.97^i > 0.02 (i = 128), is hit.
    let top = (0..200)
        .rev()
        .find(|&i| 0.97f64.powi(i) > 0.02)
        .expect("some");
    assert_eq!(top, 128);
    assert!(
        (hit.p.z - (1.0 + 1e-3 * top as f64)).abs() < 1e-12,
        "{:?}",
        hit.p
    );
    let below = DVec3::new(0.01, 0.01, -1.0);
    let h2 = cast(&g, below, DVec3::Z, None).expect("hits the coincident pile");
    assert!(h2.p.z.abs() < 1e-12 && h2.prim < 1000, "{h2:?}");
    assert!(!g.visible(o, None, below, None));
    assert!(g.visible(o, None, DVec3::new(2.0, 2.0, 5.0), None));
}

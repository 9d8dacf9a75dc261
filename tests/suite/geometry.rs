//! Tests of `radsense::geometry`: analytic hits, area sampling, and a
//! degenerate BVH. Robustness at extreme offsets and scales and the BVH
//! against brute force are in tests/suite/robustness.rs.

use crate::support::geometry as support;

use glam::DVec3;
use radsense::geometry::*;
use std::f64::consts::PI;
use support::*;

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

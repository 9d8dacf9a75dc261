//! Robustness of the ray queries: a closed room at extreme offsets and
//! scales (no leaks, no self-hits), convex mesh edges, far views of tiles,
//! and the BVH against brute force.

use crate::support::geometry as support;

use glam::{DMat3, DVec3};
use radsense::geometry::*;
use support::*;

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

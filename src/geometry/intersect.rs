//! Exact f64 ray–primitive tests on precomputed primitive data.
//!
//! All tests work on offsets `o − c` from a point of the primitive. When the
//! ray origin is near the primitive that subtraction is exact (Sterbenz), so
//! the remaining arithmetic sees scene-sized numbers even when the scene sits
//! far from the world origin.

use super::shape::{parallelogram_frame, triangle_normal, Shape};
use glam::DVec3;

/// Parametric slack of every edge test (relative to the primitive's size).
/// It overlaps neighbouring primitives by a negligible amount so that rays
/// through a shared edge or a room corner cannot slip between them.
const EDGE_SLACK: f64 = 1e-10;

/// Rounding budget of stored coordinates, in units of `ε·|coordinate|`.
/// Edges of primitives that should meet (a wall's edge and the floor plane)
/// are each only known to a few ulps of their coordinates; widening every
/// edge by that much keeps a room closed 10⁵ m from the origin.
const COORD_ULPS: f64 = 4.0;

/// A primitive prepared for intersection: normals, dual vectors and
/// tolerances computed once in f64.
#[derive(Clone, Debug)]
pub(crate) enum Prepared {
    /// `c + a·u + b·v`, accepted for `|a| ≤ 1 + tol_a`, `|b| ≤ 1 + tol_b`.
    Parallelogram {
        c: DVec3,
        n: DVec3,
        u: DVec3,
        v: DVec3,
        ud: DVec3,
        vd: DVec3,
        tol_a: f64,
        tol_b: f64,
    },
    /// Accepted for `|q| ≤ r_tol` in the plane.
    Disk {
        c: DVec3,
        n: DVec3,
        r_tol: f64,
    },
    Sphere {
        c: DVec3,
        r: f64,
    },
    /// Möller–Trumbore data; barycentrics accepted within `−tol`.
    Triangle {
        p0: DVec3,
        e1: DVec3,
        e2: DVec3,
        n: DVec3,
        tol: f64,
    },
}

/// The two roots `t0 ≤ t1` of `|oc + t·d| = r` for unit `d`, or `None` when
/// the line misses. `q = −(b + sign(b)·√disc)` avoids cancellation, and the
/// discriminant is taken as `r² − |oc − b·d|²` (distance of closest
/// approach), which stays accurate for distant origins.
pub(crate) fn sphere_roots(oc: DVec3, d: DVec3, r: f64) -> Option<(f64, f64)> {
    let q = sphere_far_root(oc, d, r)?;
    if q == 0.0 {
        return Some((0.0, 0.0));
    }
    let near = (oc.length_squared() - r * r) / q;
    Some(if near < q { (near, q) } else { (q, near) })
}

/// The root of `|oc + t·d| = r` with the larger magnitude. For an origin on
/// the sphere the other root is the origin itself, so this is the only
/// intersection that is not a self-hit.
pub(crate) fn sphere_far_root(oc: DVec3, d: DVec3, r: f64) -> Option<f64> {
    let b = oc.dot(d);
    let l = (oc - b * d).length();
    let disc = (r - l) * (r + l);
    if disc < 0.0 {
        return None;
    }
    Some(-(b + disc.sqrt().copysign(b)))
}

/// A bound on the absolute rounding of the coordinates of a shape (metres).
fn coord_tolerance(shape: &Shape) -> f64 {
    let (lo, hi) = shape.bounds();
    COORD_ULPS * f64::EPSILON * lo.abs().max(hi.abs()).max_element()
}

impl Prepared {
    /// Precomputes the intersection data of `shape`.
    pub(crate) fn new(shape: &Shape) -> Prepared {
        let pos_tol = coord_tolerance(shape);
        match *shape {
            Shape::Rectangle { center, u, v } => {
                let (n, ud, vd) = parallelogram_frame(u, v);
                Prepared::Parallelogram {
                    c: center,
                    n,
                    u,
                    v,
                    ud,
                    vd,
                    // |ud| is the change of `a` per metre across the u-edges.
                    tol_a: EDGE_SLACK + pos_tol * ud.length(),
                    tol_b: EDGE_SLACK + pos_tol * vd.length(),
                }
            }
            Shape::Disk {
                center,
                normal,
                radius,
            } => Prepared::Disk {
                c: center,
                n: normal,
                r_tol: radius * (1.0 + EDGE_SLACK) + pos_tol,
            },
            Shape::Sphere { center, radius } => Prepared::Sphere {
                c: center,
                r: radius,
            },
            Shape::Triangle { p } => {
                let e1 = p[1] - p[0];
                let e2 = p[2] - p[0];
                let twice_area = e1.cross(e2).length();
                let longest = e1.length().max(e2.length()).max((p[2] - p[1]).length());
                Prepared::Triangle {
                    p0: p[0],
                    e1,
                    e2,
                    n: triangle_normal(&p),
                    // A barycentric changes by at most longest/(2·area) per metre.
                    tol: EDGE_SLACK + pos_tol * longest / twice_area,
                }
            }
        }
    }

    /// Whether a ray leaving this primitive can never hit it again.
    pub(crate) fn is_planar(&self) -> bool {
        !matches!(self, Prepared::Sphere { .. })
    }

    /// The closest intersection of `o + t·d` (unit `d`) with `t` in the open
    /// interval `(t_lo, t_hi)`. Rays parallel to a plane miss.
    #[inline]
    pub(crate) fn hit(&self, o: DVec3, d: DVec3, t_lo: f64, t_hi: f64) -> Option<f64> {
        let inside = |t: f64| t > t_lo && t < t_hi;
        match *self {
            Prepared::Parallelogram {
                c,
                n,
                ud,
                vd,
                tol_a,
                tol_b,
                ..
            } => {
                let oc = o - c;
                let t = plane_t(oc, d, n)?;
                if !inside(t) {
                    return None;
                }
                let q = oc + t * d;
                (q.dot(ud).abs() <= 1.0 + tol_a && q.dot(vd).abs() <= 1.0 + tol_b).then_some(t)
            }
            Prepared::Disk { c, n, r_tol } => {
                let oc = o - c;
                let t = plane_t(oc, d, n)?;
                if !inside(t) {
                    return None;
                }
                let q = oc + t * d;
                (q.length_squared() <= r_tol * r_tol).then_some(t)
            }
            Prepared::Sphere { c, r } => {
                let (t0, t1) = sphere_roots(o - c, d, r)?;
                if inside(t0) {
                    Some(t0)
                } else {
                    inside(t1).then_some(t1)
                }
            }
            Prepared::Triangle {
                p0, e1, e2, tol, ..
            } => {
                let pv = d.cross(e2);
                let det = e1.dot(pv);
                if det == 0.0 {
                    return None;
                }
                let inv = 1.0 / det;
                let s = o - p0;
                let b1 = s.dot(pv) * inv;
                if b1 < -tol || b1 > 1.0 + tol {
                    return None;
                }
                let qv = s.cross(e1);
                let b2 = d.dot(qv) * inv;
                if b2 < -tol || b1 + b2 > 1.0 + tol {
                    return None;
                }
                let t = e2.dot(qv) * inv;
                inside(t).then_some(t)
            }
        }
    }

    /// The largest height `dot(x − p, n)` of a point `x` of the primitive
    /// above the plane through `p` with unit normal `n`.
    pub(crate) fn max_height(&self, p: DVec3, n: DVec3) -> f64 {
        match *self {
            Prepared::Parallelogram { c, u, v, .. } => {
                (c - p).dot(n) + u.dot(n).abs() + v.dot(n).abs()
            }
            Prepared::Disk { c, n: m, r_tol } => {
                let sin = (1.0 - m.dot(n).powi(2)).max(0.0).sqrt();
                (c - p).dot(n) + r_tol * sin
            }
            Prepared::Sphere { c, r } => (c - p).dot(n) + r,
            Prepared::Triangle { p0, e1, e2, .. } => {
                let h = (p0 - p).dot(n);
                h + e1.dot(n).max(e2.dot(n)).max(0.0)
            }
        }
    }

    /// For a sphere, the far root of `o + t·d` (the intersection that is
    /// not `o` itself when `o` lies on the sphere). `None` for planar shapes.
    pub(crate) fn far_root(&self, o: DVec3, d: DVec3) -> Option<f64> {
        match *self {
            Prepared::Sphere { c, r } => sphere_far_root(o - c, d, r),
            _ => None,
        }
    }

    /// Hit point and front unit normal at distance `t` along `o + t·d`.
    /// Sphere hits are projected onto the sphere so that a ray leaving the
    /// point starts on the surface its far-root rule assumes.
    pub(crate) fn surface_point(&self, o: DVec3, d: DVec3, t: f64) -> (DVec3, DVec3) {
        match *self {
            Prepared::Parallelogram { n, .. }
            | Prepared::Disk { n, .. }
            | Prepared::Triangle { n, .. } => (o + t * d, n),
            Prepared::Sphere { c, r } => {
                let n = ((o - c) + t * d).normalize();
                (c + r * n, n)
            }
        }
    }
}

/// Distance along `d` from `c + oc` to the plane through `c` with normal `n`,
/// or `None` when the ray is parallel to the plane.
fn plane_t(oc: DVec3, d: DVec3, n: DVec3) -> Option<f64> {
    let denom = d.dot(n);
    if denom == 0.0 {
        return None;
    }
    Some(-oc.dot(n) / denom)
}

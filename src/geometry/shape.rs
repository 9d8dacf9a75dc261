//! Primitive shapes: area, uniform area sampling, normals and bounds.
//!
//! Everything here is exact f64 geometry in world coordinates (metres);
//! ray intersection lives in `intersect.rs` because it needs per-primitive
//! precomputation and the self-intersection rules of the scene.

use crate::math::trig::sin_cos_turns;
use crate::math::warp::concentric_disk;
use glam::{DVec2, DVec3};
use std::f64::consts::PI;

/// A surface primitive in world coordinates (metres): one primitive of
/// the BVH, with what the ray tests need. A scene file's shape
/// (`input::ShapeGeometry`: a mesh with an index list, say) becomes one or
/// many of these when the scene is built.
///
/// Every shape has a *front* side given by its front unit normal; hits
/// report the front normal whichever side the ray arrives from, and the
/// caller decides the side from the sign of `dot(dir, n)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// The parallelogram `center + a·u + b·v`, `a, b ∈ [−1, 1]` (`u`, `v` are
    /// half-edge vectors in metres, not necessarily orthogonal, with
    /// `u × v ≠ 0`). Front normal `normalize(u × v)`.
    Rectangle {
        /// Centre point (metres).
        center: DVec3,
        /// First half-edge vector (metres).
        u: DVec3,
        /// Second half-edge vector (metres).
        v: DVec3,
    },
    /// A flat disk. Front normal `normal`.
    Disk {
        /// Centre point (metres).
        center: DVec3,
        /// Front unit normal.
        normal: DVec3,
        /// Radius (metres), `> 0`.
        radius: f64,
    },
    /// A sphere. Front normal points outward.
    Sphere {
        /// Centre point (metres).
        center: DVec3,
        /// Radius (metres), `> 0`.
        radius: f64,
    },
    /// A triangle with vertices `p` (metres). Front normal follows the
    /// winding: `normalize((p1 − p0) × (p2 − p0))`.
    Triangle {
        /// The three vertices (metres).
        p: [DVec3; 3],
    },
}

/// Front unit normal and dual vectors of the parallelogram spanned by the
/// half-edges `u`, `v`: for a point `q` (relative to the centre) in the
/// plane, `q = dot(q, ud)·u + dot(q, vd)·v`. The duals make the
/// edge-coordinate test exact for non-orthogonal edges too.
pub(crate) fn parallelogram_frame(u: DVec3, v: DVec3) -> (DVec3, DVec3, DVec3) {
    let n = u.cross(v).normalize();
    let vn = v.cross(n);
    let nu = n.cross(u);
    (n, vn / u.dot(vn), nu / v.dot(nu))
}

/// Front unit normal of a triangle from its winding.
pub(crate) fn triangle_normal(p: &[DVec3; 3]) -> DVec3 {
    (p[1] - p[0]).cross(p[2] - p[0]).normalize()
}

impl Shape {
    /// Surface area (m²), one side.
    pub fn area(&self) -> f64 {
        match *self {
            Shape::Rectangle { u, v, .. } => 4.0 * u.cross(v).length(),
            Shape::Disk { radius, .. } => PI * radius * radius,
            Shape::Sphere { radius, .. } => 4.0 * PI * radius * radius,
            Shape::Triangle { p } => 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length(),
        }
    }

    /// A point distributed uniformly by area (density `1/area()` per m²)
    /// from `u ∈ [0,1)²`, with the front unit normal there.
    ///
    /// Rectangle: `center + (2u0−1)·u + (2u1−1)·v`. Disk: concentric
    /// (Shirley–Chiu) map. Sphere: `z = 1 − 2u0`, `φ = 2π·u1`. Triangle:
    /// square-root parametrisation.
    pub fn sample_area(&self, u: [f64; 2]) -> (DVec3, DVec3) {
        match *self {
            Shape::Rectangle { u: eu, v: ev, .. } => {
                (self.sample_position(u), eu.cross(ev).normalize())
            }
            Shape::Disk { normal, .. } => (self.sample_position(u), normal),
            Shape::Sphere { center, radius } => {
                let z = 1.0 - 2.0 * u[0];
                // (1−z)(1+z) = 4u0(1−u0) avoids the cancellation of 1 − z² at the poles.
                let s = (4.0 * u[0] * (1.0 - u[0])).max(0.0).sqrt();
                let (sin, cos) = sin_cos_turns(u[1]);
                let n = DVec3::new(s * cos, s * sin, z);
                (center + radius * n, n)
            }
            Shape::Triangle { p } => {
                let su = u[0].sqrt();
                let b1 = u[1] * su;
                let b2 = su - b1;
                // Offsets from p0 keep full precision far from the origin.
                let q = p[0] + b1 * (p[1] - p[0]) + b2 * (p[2] - p[0]);
                (q, triangle_normal(&p))
            }
        }
    }

    /// The point of [`Shape::sample_area`] alone (for callers that know the
    /// normal of a planar shape).
    #[inline]
    pub fn sample_position(&self, u: [f64; 2]) -> DVec3 {
        match *self {
            Shape::Rectangle {
                center,
                u: eu,
                v: ev,
            } => center + (2.0 * u[0] - 1.0) * eu + (2.0 * u[1] - 1.0) * ev,
            Shape::Disk {
                center,
                normal,
                radius,
            } => {
                // Shirley–Chiu: it keeps strata compact, which matters for
                // stratified sensors.
                let DVec2 { x, y } = concentric_disk(u);
                let (e1, e2) = normal.any_orthonormal_pair();
                center + radius * (x * e1 + y * e2)
            }
            _ => self.sample_area(u).0,
        }
    }

    /// Front unit normal at the surface point `p` (metres).
    pub fn normal_at(&self, p: DVec3) -> DVec3 {
        match *self {
            Shape::Rectangle { u, v, .. } => u.cross(v).normalize(),
            Shape::Disk { normal, .. } => normal,
            Shape::Sphere { center, .. } => {
                debug_assert!(p != center, "normal_at the sphere centre");
                (p - center).normalize()
            }
            Shape::Triangle { p: v } => triangle_normal(&v),
        }
    }

    /// For a Rectangle, the coordinates `(s, t) ∈ [0,1]²` of the surface
    /// point `p` with `p = center + (2s−1)·u + (2t−1)·v` (clamped to the unit
    /// square so patch-grid indices stay in range despite rounding). `None`
    /// for other shapes.
    pub fn rect_coords(&self, p: DVec3) -> Option<(f64, f64)> {
        match *self {
            Shape::Rectangle { center, u, v } => {
                let (_, ud, vd) = parallelogram_frame(u, v);
                let q = p - center;
                let s = 0.5 * (q.dot(ud) + 1.0);
                let t = 0.5 * (q.dot(vd) + 1.0);
                Some((s.clamp(0.0, 1.0), t.clamp(0.0, 1.0)))
            }
            _ => None,
        }
    }

    /// Tight axis-aligned bounds `(min, max)` in metres.
    pub fn bounds(&self) -> (DVec3, DVec3) {
        match *self {
            Shape::Rectangle { center, u, v } => {
                let h = u.abs() + v.abs();
                (center - h, center + h)
            }
            Shape::Disk {
                center,
                normal,
                radius,
            } => {
                // Extent of a circle along axis i is r·sin(angle(normal, e_i)).
                let h = (DVec3::ONE - normal * normal).max(DVec3::ZERO).sqrt() * radius;
                (center - h, center + h)
            }
            Shape::Sphere { center, radius } => {
                (center - DVec3::splat(radius), center + DVec3::splat(radius))
            }
            Shape::Triangle { p } => (p[0].min(p[1]).min(p[2]), p[0].max(p[1]).max(p[2])),
        }
    }

    /// Is the shape planar (rectangle, disk, triangle)? A ray leaving a
    /// planar primitive cannot hit it again.
    pub fn is_planar(&self) -> bool {
        !matches!(self, Shape::Sphere { .. })
    }
}

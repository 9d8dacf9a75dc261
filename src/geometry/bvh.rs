//! The scene BVH: closest-hit, visibility and escape queries.

use super::frame::Frame;
use super::intersect::Prepared;
use super::ray::Ray;
use super::shape::Shape;
use glam::DVec3;
use obvhs::{
    aabb::Aabb,
    cwbvh::{builder::build_cwbvh, CwBvh},
    ray::RayHit,
    BvhBuildParams,
};
use std::fmt;
use std::time::Duration;

/// Minimum distance, relative to the scene diagonal, of a hit on another
/// primitive of the owner a ray leaves or reaches (mesh neighbours sharing
/// an edge with the end point).
const SIBLING_REL_EPS: f64 = 1e-9;

/// The same in ulps of the largest world coordinate: an end point is only
/// on its triangle to the resolution of its coordinates.
const SIBLING_COORD_ULPS: f64 = 4.0;

/// One primitive of the scene BVH.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prim {
    /// The surface (metres, world frame).
    pub shape: Shape,
    /// Index of the scene shape this primitive belongs to (its position in
    /// the scene file). Primitives of one owner form one mesh.
    pub owner: u32,
    /// Index within the owner (triangle index within a mesh; 0 otherwise).
    pub index: u32,
}

/// A ray–surface hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Distance along the ray (metres).
    pub t: f64,
    /// Hit point (metres, world frame).
    pub p: DVec3,
    /// Front unit normal of the primitive at `p`, whichever side was hit.
    pub n: DVec3,
    /// Index of the primitive in [`Geometry::prims`].
    pub prim: u32,
}

/// A primitive in BVH leaf order with what the traversal needs of it.
#[derive(Clone, Debug)]
struct Slot {
    surf: Prepared,
    prim: u32,
    owner: u32,
}

/// Heights above an end primitive's plane, relative to the scene diagonal,
/// that count as lying in the plane (shared mesh vertices, up to rounding).
const PLANE_REL_TOL: f64 = 1e-12;

/// An end point of a query that lies on a primitive.
#[derive(Clone, Copy)]
struct End {
    prim: u32,
    owner: u32,
    /// For a planar end primitive not containing the segment: a point of
    /// its plane and the unit normal pointing to the segment's side.
    plane: Option<(DVec3, DVec3)>,
}

/// A segment query `o + t·d`, `t ∈ (0, len)` (metres; `len` may be
/// infinite), with the primitives its end points lie on. `b` is the far
/// end point (only used when `to` is set).
struct Query {
    o: DVec3,
    d: DVec3,
    len: f64,
    from: Option<End>,
    to: Option<End>,
    b: DVec3,
}

/// Primitives and their BVH. Immutable after construction; `Send + Sync`,
/// so queries can run from many threads at once.
#[derive(Clone)]
pub struct Geometry {
    prims: Vec<Prim>,
    /// `slots[i]` is the primitive `bvh.primitive_indices[i]`.
    slots: Vec<Slot>,
    bvh: Option<CwBvh>,
    frame: Frame,
    bounds: (DVec3, DVec3),
    sibling_eps: f64,
    plane_tol: f64,
    /// Per primitive: a point of its plane and its unit normal if it is
    /// planar (the end-point rules and area sampling use them).
    planes: Vec<Option<(DVec3, DVec3)>>,
}

impl fmt::Debug for Geometry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Geometry")
            .field("prims", &self.prims.len())
            .field("bounds", &self.bounds)
            .finish_non_exhaustive()
    }
}

impl Geometry {
    /// Builds the BVH over `prims` (any number, including none).
    pub fn new(prims: Vec<Prim>) -> Geometry {
        let bounds = prims
            .iter()
            .map(|p| p.shape.bounds())
            .reduce(|(a0, a1), (b0, b1)| (a0.min(b0), a1.max(b1)))
            .unwrap_or((DVec3::ZERO, DVec3::ZERO));
        let frame = Frame::new(bounds.0, bounds.1);
        let diag = (bounds.1 - bounds.0).length();
        let coord = bounds.0.abs().max(bounds.1.abs()).max_element();
        let sibling_eps = SIBLING_REL_EPS * diag + SIBLING_COORD_ULPS * f64::EPSILON * coord;
        let plane_tol = PLANE_REL_TOL * diag;

        let (bvh, slots) = if prims.is_empty() {
            (None, Vec::new())
        } else {
            let aabbs: Vec<Aabb> = prims
                .iter()
                .map(|p| {
                    let (lo, hi) = p.shape.bounds();
                    frame.aabb(lo, hi)
                })
                .collect();
            let bvh = build_cwbvh(
                &aabbs,
                BvhBuildParams::medium_build(),
                &mut Duration::default(),
            );
            let slots = bvh
                .primitive_indices
                .iter()
                .map(|&i| {
                    let prim = &prims[i as usize];
                    Slot {
                        surf: Prepared::new(&prim.shape),
                        prim: i,
                        owner: prim.owner,
                    }
                })
                .collect();
            (Some(bvh), slots)
        };

        let planes = prims
            .iter()
            .map(|p| {
                let point = match p.shape {
                    Shape::Rectangle { center, .. } | Shape::Disk { center, .. } => Some(center),
                    Shape::Triangle { p } => Some(p[0]),
                    Shape::Sphere { .. } => None,
                };
                point.map(|point| (point, p.shape.normal_at(point)))
            })
            .collect();
        Geometry {
            planes,
            prims,
            slots,
            bvh,
            frame,
            bounds,
            sibling_eps,
            plane_tol,
        }
    }

    /// All primitives, indexed by [`Hit::prim`].
    pub fn prims(&self) -> &[Prim] {
        &self.prims
    }

    /// Primitive `i`. Panics if `i` is out of range (indices come from
    /// hits or from the caller's own primitive list).
    pub fn prim(&self, i: u32) -> &Prim {
        &self.prims[i as usize]
    }

    /// A point of primitive `i` for the unit square sample `u`, uniform by
    /// area, with its front unit normal ([`Shape::sample_area`], with the
    /// normal of a planar primitive computed once).
    #[inline]
    pub fn sample_prim(&self, i: u32, u: [f64; 2]) -> (DVec3, DVec3) {
        let shape = &self.prims[i as usize].shape;
        match self.planes[i as usize] {
            Some((_, n)) => (shape.sample_position(u), n),
            None => shape.sample_area(u),
        }
    }

    /// World bounds `(min, max)` of all primitives (metres); a degenerate
    /// box at the origin when there are none.
    pub fn bounds(&self) -> (DVec3, DVec3) {
        self.bounds
    }

    /// The end point on `prim`, for a segment leaving it along `away`.
    fn end(&self, prim: Option<u32>, away: DVec3) -> Option<End> {
        let p = prim?;
        let plane = self.planes[p as usize].and_then(|(point, n)| {
            let side = away.dot(n);
            (side != 0.0).then(|| (point, n * side.signum()))
        });
        Some(End {
            prim: p,
            owner: self.prim(p).owner,
            plane,
        })
    }

    /// The closest hit along `ray` with `t ∈ (0, ∞)`. `from` is the
    /// primitive the origin lies on (`None` for a free point): a planar
    /// `from` is never hit, a sphere `from` only at its far root; other
    /// primitives of the same owner are never hit when they lie wholly
    /// behind the plane of `from` (as seen along the ray), and otherwise
    /// only beyond a tiny distance (`1e-9` of the scene diagonal plus 4 ulps
    /// of the largest coordinate).
    pub fn intersect(&self, ray: &Ray, from: Option<u32>) -> Option<Hit> {
        let bvh = self.bvh.as_ref()?;
        let (tray, shift) = self
            .frame
            .traversal_ray(ray.origin, ray.dir, f64::INFINITY)?;
        let q = Query {
            o: ray.origin,
            d: ray.dir,
            len: f64::INFINITY,
            from: self.end(from, ray.dir),
            to: None,
            b: ray.origin,
        };
        // The exact f64 best hit is tracked here; obvhs only sees a rounded-up
        // f32 distance for pruning.
        let mut best: Option<(f64, usize)> = None;
        let mut rayhit = RayHit::none();
        bvh.ray_traverse(tray, &mut rayhit, |_, id| {
            let t_max = best.map_or(f64::INFINITY, |(t, _)| t);
            match self.candidate(&self.slots[id], &q, t_max) {
                Some(t) => {
                    best = Some((t, id));
                    self.frame.local_t(t, shift)
                }
                None => f32::INFINITY,
            }
        });
        let (t, id) = best?;
        let slot = &self.slots[id];
        let (p, n) = slot.surf.surface_point(ray.origin, ray.dir, t);
        Some(Hit {
            t,
            p,
            n,
            prim: slot.prim,
        })
    }

    /// True if the open segment between `a` (on primitive `a_prim`, or
    /// free) and `b` (on `b_prim`, or free) is unblocked. Planar end
    /// primitives never block; a sphere end primitive blocks only through
    /// its other intersection with the segment's line.
    pub fn visible(&self, a: DVec3, a_prim: Option<u32>, b: DVec3, b_prim: Option<u32>) -> bool {
        let diff = b - a;
        let len = diff.length();
        if len <= 0.0 {
            return true;
        }
        self.visible_along(a, a_prim, diff / len, len, b, b_prim)
    }

    /// [`Geometry::visible`] for a caller that already has the unit
    /// direction `dir` from `a` to `b` and their distance `len` > 0.
    pub fn visible_along(
        &self,
        a: DVec3,
        a_prim: Option<u32>,
        dir: DVec3,
        len: f64,
        b: DVec3,
        b_prim: Option<u32>,
    ) -> bool {
        let q = Query {
            o: a,
            d: dir,
            len,
            from: self.end(a_prim, dir),
            to: self.end(b_prim, -dir),
            b,
        };
        !self.any_hit(&q)
    }

    /// True if the ray from `origin` (on primitive `from`, or free) along
    /// the unit vector `dir` escapes to infinity unblocked.
    pub fn escapes(&self, origin: DVec3, from: Option<u32>, dir: DVec3) -> bool {
        let q = Query {
            o: origin,
            d: dir,
            len: f64::INFINITY,
            from: self.end(from, dir),
            to: None,
            b: origin,
        };
        !self.any_hit(&q)
    }

    fn any_hit(&self, q: &Query) -> bool {
        let Some(bvh) = self.bvh.as_ref() else {
            return false;
        };
        let Some((tray, _)) = self.frame.traversal_ray(q.o, q.d, q.len) else {
            return false;
        };
        // Any distance below the ray's tmax stops the traversal.
        !bvh.ray_traverse_miss(tray, |_, id| {
            match self.candidate(&self.slots[id], q, q.len) {
                Some(_) => 0.0,
                None => f32::INFINITY,
            }
        })
    }

    /// The distance at which `slot` blocks query `q` below `t_max`, applying
    /// the self-intersection rules for the end points.
    fn candidate(&self, slot: &Slot, q: &Query, t_max: f64) -> Option<f64> {
        let is_from = q.from.is_some_and(|e| e.prim == slot.prim);
        let is_to = q.to.is_some_and(|e| e.prim == slot.prim);
        if (is_from || is_to) && slot.surf.is_planar() {
            return None;
        }
        // A segment leaving the plane of a mesh triangle into one side cannot
        // hit a neighbour lying wholly on the other side (a convex edge): skip
        // it by geometry, not by distance, so grazing rays stay robust.
        let behind = |e: &End| {
            e.owner == slot.owner
                && e.plane
                    .is_some_and(|(p, n)| slot.surf.max_height(p, n) <= self.plane_tol)
        };
        if q.from.as_ref().is_some_and(behind) || q.to.as_ref().is_some_and(behind) {
            return None;
        }
        let eps = self.sibling_eps;
        let t_lo = if q.from.is_some_and(|e| e.owner == slot.owner) {
            eps
        } else {
            0.0
        };
        let mut t_hi = t_max;
        if q.to.is_some_and(|e| e.owner == slot.owner) {
            t_hi = t_hi.min(q.len - eps);
        }
        match (is_from, is_to) {
            (false, false) => slot.surf.hit(q.o, q.d, t_lo, t_hi),
            // A chord between two points of one sphere runs inside it.
            (true, true) => None,
            (true, false) => {
                let t = slot.surf.far_root(q.o, q.d)?;
                (t > t_lo && t < t_hi).then_some(t)
            }
            (false, true) => {
                // The root at b is b itself; the other one, seen from b.
                let back = slot.surf.far_root(q.b, -q.d)?;
                let t = q.len - back;
                (back > eps && t > t_lo && t < t_hi).then_some(t)
            }
        }
    }
}

//! The scene BVH: closest-hit, visibility and escape queries.

use super::intersect::Prepared;
use super::ray::Ray;
use super::shape::Shape;
use super::traversal_frame::TraversalFrame;
use super::traverse::Bvh;
use glam::DVec3;
use obvhs::{aabb::Aabb, cwbvh::builder::build_cwbvh, BvhBuildParams};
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

/// Per primitive (indexed like [`Geometry::prims`]): what a query needs to
/// know about an end point lying on it, in one place.
#[derive(Clone, Copy, Debug)]
struct PrimInfo {
    owner: u32,
    /// A point of its plane and its unit normal if it is planar (the
    /// end-point rules and area sampling use them).
    plane: Option<(DVec3, DVec3)>,
}

/// Heights above an end primitive's plane, relative to the scene diagonal,
/// that count as lying in the plane (shared mesh vertices, up to rounding).
const PLANE_REL_TOL: f64 = 1e-12;

/// "No primitive / no owner" in [`Query`]. Owners are checked to be below
/// it, so a free end point never matches a slot.
const NONE: u32 = u32::MAX;

/// An end point of a query that lies on a primitive, as the rare paths of
/// [`Geometry::candidate`] need it.
#[derive(Clone, Copy)]
struct End {
    owner: u32,
    /// For a planar end primitive not containing the segment: a point of
    /// its plane and the unit normal pointing to the segment's side.
    plane: Option<(DVec3, DVec3)>,
}

/// A segment query `o + t·d`, `t ∈ (0, len)` (metres; `len` may be
/// infinite), with the primitives its end points lie on (`from` at `o`,
/// `to` at the far end point `b`; [`NONE`] for a free point) and their
/// owners. Only ids are stored: the common case, a slot of neither owner,
/// needs nothing else, and the end planes are derived when needed.
struct Query {
    o: DVec3,
    d: DVec3,
    len: f64,
    b: DVec3,
    from: u32,
    from_owner: u32,
    to: u32,
    to_owner: u32,
}

/// Primitives and their BVH. Immutable after construction; `Send + Sync`,
/// so queries can run from many threads at once.
#[derive(Clone)]
pub struct Geometry {
    prims: Vec<Prim>,
    /// `slots[i]` is the primitive obvhs's `primitive_indices[i]` (leaf order).
    slots: Vec<Slot>,
    bvh: Option<Bvh>,
    frame: TraversalFrame,
    bounds: (DVec3, DVec3),
    sibling_eps: f64,
    plane_tol: f64,
    info: Vec<PrimInfo>,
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
        let frame = TraversalFrame::new(bounds.0, bounds.1);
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
            (Some(Bvh::new(&bvh)), slots)
        };

        let info = prims
            .iter()
            .map(|p| {
                assert!(p.owner != NONE, "primitive owner {NONE} is reserved");
                let point = match p.shape {
                    Shape::Rectangle { center, .. } | Shape::Disk { center, .. } => Some(center),
                    Shape::Triangle { p } => Some(p[0]),
                    Shape::Sphere { .. } => None,
                };
                PrimInfo {
                    owner: p.owner,
                    plane: point.map(|point| (point, p.shape.normal_at(point))),
                }
            })
            .collect();
        Geometry {
            info,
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
        match self.info[i as usize].plane {
            Some((_, n)) => (shape.sample_position(u), n),
            None => shape.sample_area(u),
        }
    }

    /// World bounds `(min, max)` of all primitives (metres); a degenerate
    /// box at the origin when there are none.
    pub fn bounds(&self) -> (DVec3, DVec3) {
        self.bounds
    }

    /// The end point on primitive `p` ([`NONE`]: a free point), for a
    /// segment leaving it along `away`.
    fn end(&self, p: u32, away: DVec3) -> Option<End> {
        let info = self.info.get(p as usize)?;
        let plane = info.plane.and_then(|(point, n)| {
            let side = away.dot(n);
            (side != 0.0).then(|| (point, n * side.signum()))
        });
        Some(End {
            owner: info.owner,
            plane,
        })
    }

    /// The query `o + t·d`, `t ∈ (0, len)`, from a point on `from` to the
    /// point `b` on `to`.
    #[inline(always)]
    fn query(
        &self,
        o: DVec3,
        from: Option<u32>,
        d: DVec3,
        len: f64,
        b: DVec3,
        to: Option<u32>,
    ) -> Query {
        let owner = |p: Option<u32>| p.map_or(NONE, |p| self.info[p as usize].owner);
        Query {
            o,
            d,
            len,
            b,
            from: from.unwrap_or(NONE),
            from_owner: owner(from),
            to: to.unwrap_or(NONE),
            to_owner: owner(to),
        }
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
        let (mut tray, shift) = self
            .frame
            .traversal_ray(ray.origin, ray.dir, f64::INFINITY)?;
        let q = self.query(ray.origin, from, ray.dir, f64::INFINITY, ray.origin, None);
        // The exact f64 best hit is tracked here; the traversal only sees a
        // rounded-up f32 distance for pruning.
        let mut best_t = f64::INFINITY;
        let mut best = usize::MAX;
        bvh.traverse(&mut tray, |tray, id| {
            if let Some(t) = self.candidate(&self.slots[id], &q, best_t) {
                best_t = t;
                best = id;
                tray.tmax = tray.tmax.min(self.frame.local_t(t, shift));
            }
            false
        });
        let slot = self.slots.get(best)?;
        let t = best_t;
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
        !self.any_hit(&self.query(a, a_prim, dir, len, b, b_prim))
    }

    /// True if the ray from `origin` (on primitive `from`, or free) along
    /// the unit vector `dir` escapes to infinity unblocked.
    pub fn escapes(&self, origin: DVec3, from: Option<u32>, dir: DVec3) -> bool {
        !self.any_hit(&self.query(origin, from, dir, f64::INFINITY, origin, None))
    }

    fn any_hit(&self, q: &Query) -> bool {
        let Some(bvh) = self.bvh.as_ref() else {
            return false;
        };
        let Some((mut tray, _)) = self.frame.traversal_ray(q.o, q.d, q.len) else {
            return false;
        };
        let mut hit = false;
        bvh.traverse(&mut tray, |_, id| {
            hit = self.candidate(&self.slots[id], q, q.len).is_some();
            hit
        });
        hit
    }

    /// The distance at which `slot` blocks query `q` below `t_max`, applying
    /// the self-intersection rules for the end points.
    #[inline(always)]
    fn candidate(&self, slot: &Slot, q: &Query, t_max: f64) -> Option<f64> {
        // The common case: neither end point lies on a primitive of this
        // slot's owner, so no end-point rule applies.
        if slot.owner != q.from_owner && slot.owner != q.to_owner {
            return slot.surf.hit(q.o, q.d, 0.0, t_max);
        }
        // The next most common: the slot is a planar end primitive.
        if (slot.prim == q.from || slot.prim == q.to) && slot.surf.is_planar() {
            return None;
        }
        self.candidate_near_end(slot, q, t_max)
    }

    /// [`Geometry::candidate`] for a slot of an end point's owner that is
    /// not a planar end primitive: a sphere end primitive or a mesh
    /// neighbour. Rare, so kept out of line.
    #[inline(never)]
    fn candidate_near_end(&self, slot: &Slot, q: &Query, t_max: f64) -> Option<f64> {
        let from = self.end(q.from, q.d);
        let to = self.end(q.to, -q.d);
        let is_from = q.from == slot.prim;
        let is_to = q.to == slot.prim;
        // A segment leaving the plane of a mesh triangle into one side cannot
        // hit a neighbour lying wholly on the other side (a convex edge): skip
        // it by geometry, not by distance, so grazing rays stay robust.
        let behind = |e: &End| {
            e.owner == slot.owner
                && e.plane
                    .is_some_and(|(p, n)| slot.surf.max_height(p, n) <= self.plane_tol)
        };
        if from.as_ref().is_some_and(behind) || to.as_ref().is_some_and(behind) {
            return None;
        }
        let eps = self.sibling_eps;
        let t_lo = if from.is_some_and(|e| e.owner == slot.owner) {
            eps
        } else {
            0.0
        };
        let mut t_hi = t_max;
        if to.is_some_and(|e| e.owner == slot.owner) {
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

//! The scene BVH: closest-hit, visibility and escape queries.

use super::attributes::{barycentric, Attributes};
use super::cutout::CutOut;
use super::intersect::Prepared;
use super::ray::Ray;
use super::shape::Shape;
use super::traversal_frame::TraversalFrame;
use super::traverse::Bvh;
use glam::{DVec2, DVec3};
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

/// What the primitives of one owner carry besides their shapes: vertex
/// attributes (texture coordinates, normals) and an alpha cut-out.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SurfaceData {
    /// Texture coordinates and vertex normals of a mesh's triangles.
    pub attributes: Option<Attributes>,
    /// Where the surface does not exist (`alphaMode: MASK`).
    pub cut_out: Option<CutOut>,
}

/// A primitive in BVH leaf order with what the traversal needs of it.
#[derive(Clone, Debug)]
struct Slot {
    surf: Prepared,
    prim: u32,
    owner: u32,
    /// Its owner has a cut-out: a hit counts only where it is opaque.
    masked: bool,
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
    /// Per owner (shorter than the owners: none for the rest).
    surfaces: Vec<SurfaceData>,
}

impl fmt::Debug for Geometry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Geometry")
            .field("prims", &self.prims.len())
            .field("bounds", &self.bounds)
            .finish_non_exhaustive()
    }
}

/// The primitives the BVH holds: every primitive but the exact copies of
/// an earlier triangle of the same owner (a mesh listing one triangle many
/// times). Copies coincide with their first: a ray meets them at the same
/// point, and a ray leaving one skips the others (a coincident plane of
/// the same owner), so the first answers for all. Without this, obvhs's
/// PLOC build is quadratic on identical boxes (its nearest-neighbour ties
/// merge one pair per pass) and every ray through the stack would test
/// every copy.
fn representatives(prims: &[Prim]) -> Vec<u32> {
    let mut seen: std::collections::HashSet<(u32, [u64; 9])> = std::collections::HashSet::new();
    (0..prims.len() as u32)
        .filter(|&i| {
            let p = &prims[i as usize];
            match p.shape {
                Shape::Triangle { p: v } => {
                    let key = [
                        v[0].x, v[0].y, v[0].z, v[1].x, v[1].y, v[1].z, v[2].x, v[2].y, v[2].z,
                    ]
                    .map(f64::to_bits);
                    seen.insert((p.owner, key))
                }
                _ => true,
            }
        })
        .collect()
}

impl Geometry {
    /// Builds the BVH over `prims` (any number, including none).
    pub fn new(prims: Vec<Prim>) -> Geometry {
        Geometry::with_surfaces(prims, Vec::new())
    }

    /// Builds the BVH over `prims`, whose owner `o` carries `surfaces[o]`
    /// (owners past the end carry nothing). Attributes must list one
    /// triangle per primitive of their owner, in `Prim::index` order.
    pub fn with_surfaces(prims: Vec<Prim>, surfaces: Vec<SurfaceData>) -> Geometry {
        let masked = |owner: u32| {
            surfaces
                .get(owner as usize)
                .is_some_and(|s| s.cut_out.is_some())
        };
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
            let reps = representatives(&prims);
            let aabbs: Vec<Aabb> = reps
                .iter()
                .map(|&i| {
                    let (lo, hi) = prims[i as usize].shape.bounds();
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
                .map(|&k| {
                    let i = reps[k as usize];
                    let prim = &prims[i as usize];
                    Slot {
                        surf: Prepared::new(&prim.shape),
                        prim: i,
                        owner: prim.owner,
                        masked: masked(prim.owner),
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
            surfaces,
        }
    }

    /// The vertex attributes of owner `owner`, if it has any.
    #[inline]
    pub fn attributes(&self, owner: u32) -> Option<&Attributes> {
        self.surfaces.get(owner as usize)?.attributes.as_ref()
    }

    /// Whether owner `owner` has a cut-out.
    pub fn has_cut_out(&self, owner: u32) -> bool {
        self.surfaces
            .get(owner as usize)
            .is_some_and(|s| s.cut_out.is_some())
    }

    /// Barycentric coordinates of the point `p` of triangle primitive
    /// `prim` (metres; `[1, 0, 0]` for other shapes).
    #[inline]
    pub fn barycentric(&self, prim: u32, p: DVec3) -> [f64; 3] {
        match &self.prims[prim as usize].shape {
            Shape::Triangle { p: v } => barycentric(v, p),
            _ => [1.0, 0.0, 0.0],
        }
    }

    /// Texture coordinates of set `set` at barycentric coordinates `b` of
    /// primitive `prim`; (0, 0) without them.
    #[inline]
    pub fn uv(&self, prim: u32, b: [f64; 3], set: u32) -> DVec2 {
        let q = &self.prims[prim as usize];
        self.attributes(q.owner)
            .map_or(DVec2::ZERO, |a| a.uv(q.index, b, set))
    }

    /// Whether primitive `prim` has a shading normal of its own (a smooth
    /// triangle of a mesh with vertex normals).
    #[inline]
    pub fn is_smooth(&self, prim: u32) -> bool {
        let q = &self.prims[prim as usize];
        self.attributes(q.owner)
            .is_some_and(|a| a.is_smooth(q.index))
    }

    /// The shading normal at barycentric coordinates `b` of primitive
    /// `prim` whose front normal is `ng` (in `ng`'s hemisphere), or `None`
    /// where it is the front normal (docs/theory.md §11).
    #[inline]
    pub fn shading_normal(&self, prim: u32, b: [f64; 3], ng: DVec3) -> Option<DVec3> {
        let q = &self.prims[prim as usize];
        self.attributes(q.owner)?.shading_normal(q.index, b, ng)
    }

    /// Whether the surface exists at the point `p` (metres) of primitive
    /// `prim`: false only in the cut-away part of a cut-out.
    #[inline]
    pub fn opaque(&self, prim: u32, p: DVec3) -> bool {
        let q = &self.prims[prim as usize];
        match self.surfaces.get(q.owner as usize) {
            Some(SurfaceData {
                cut_out: Some(c),
                attributes,
            }) => c.opaque(attributes.as_ref(), q.index, self.barycentric(prim, p)),
            _ => true,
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
            let slot = &self.slots[id];
            if let Some(t) = self.candidate(slot, &q, best_t) {
                // A hit in the cut-away part of a cut-out is no hit: the
                // traversal goes on past it. The point is the one
                // `surface_point` computes (planar), so the opacity seen
                // here is the one the hit's user sees.
                if slot.masked && !self.opaque(slot.prim, q.o + t * q.d) {
                    return false;
                }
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
            let slot = &self.slots[id];
            // The cut-away part of a cut-out does not block.
            hit = match self.candidate(slot, q, q.len) {
                Some(t) if slot.masked => self.opaque(slot.prim, q.o + t * q.d),
                found => found.is_some(),
            };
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

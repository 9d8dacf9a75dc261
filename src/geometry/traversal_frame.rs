//! The local f32 frame in which the BVH is traversed.
//!
//! World geometry is f64; the traversal (obvhs's node test, run on decoded
//! nodes in `traverse.rs`) is f32 and clamps every node's entry distance to
//! at least `1e-4` (obvhs's internal `EPSILON`, independent of the ray's
//! `tmin`). The frame therefore recentres the scene on its bounds'
//! centre and rescales it by a power of two (exact in binary) so that the
//! scene diagonal is `(512, 1024]` local units. Boxes are padded by a margin
//! of at least `5e-3` local units, far above both f32 resolution there
//! (`6e-5`) and the `1e-4` clamp, so the f32 traversal can only be
//! conservative: every padded box that contains a true hit point is entered
//! at least `margin` before the hit and left at least `margin` after it.

use super::traverse::Ray as TraversalRay;
use glam::{DVec3, Vec3A};
use obvhs::aabb::Aabb;

/// Scene diagonal in local units (the upper end of the power-of-two range).
const LOCAL_DIAGONAL: f64 = 1024.0;

/// Box padding relative to the scene diagonal.
const REL_MARGIN: f64 = 1e-5;

/// Box padding in ulps of the largest world coordinate, so that f64
/// rounding of far-off geometry can never push a hit outside its box.
const COORD_ULPS_MARGIN: f64 = 16.0;

/// Direction components below this are treated as zero. Their effect on
/// the traversal is below `1e-14` local units, and it keeps the f32
/// reciprocal finite.
const TINY_DIR: f64 = 1e-20;

/// Reciprocal used for a zero direction component: large enough that any
/// slab not containing the origin is culled, small enough that products
/// with local coordinates stay finite in f32.
const HUGE_INV: f32 = 1e30;

/// Affine map world → local (`(p − centre)·scale`) plus the clip box.
#[derive(Clone, Debug)]
pub(crate) struct TraversalFrame {
    centre: DVec3,
    scale: f64,
    margin: f64,
    clip_min: DVec3,
    clip_max: DVec3,
}

impl TraversalFrame {
    /// The frame for a scene with world bounds `[min, max]` (metres).
    pub(crate) fn new(min: DVec3, max: DVec3) -> TraversalFrame {
        let centre = 0.5 * (min + max);
        let diag = (max - min).length();
        let scale = if diag > 0.0 {
            (LOCAL_DIAGONAL / diag).log2().floor().exp2()
        } else {
            1.0
        };
        let coord = min.abs().max(max.abs()).max_element();
        let margin = (REL_MARGIN * diag + COORD_ULPS_MARGIN * f64::EPSILON * coord) * scale;
        let mut frame = TraversalFrame {
            centre,
            scale,
            margin,
            clip_min: DVec3::ZERO,
            clip_max: DVec3::ZERO,
        };
        // The clip box sits a further margin outside every padded prim box,
        // so an origin advanced to its surface is still clear of all boxes.
        frame.clip_min = frame.to_local(min) - DVec3::splat(2.0 * margin);
        frame.clip_max = frame.to_local(max) + DVec3::splat(2.0 * margin);
        frame
    }

    fn to_local(&self, p: DVec3) -> DVec3 {
        (p - self.centre) * self.scale
    }

    /// The padded f32 box of world bounds `[min, max]`, rounded outward.
    pub(crate) fn aabb(&self, min: DVec3, max: DVec3) -> Aabb {
        let lo = (self.to_local(min) - DVec3::splat(self.margin)).as_vec3();
        let hi = (self.to_local(max) + DVec3::splat(self.margin)).as_vec3();
        Aabb::new(
            Vec3A::new(lo.x.next_down(), lo.y.next_down(), lo.z.next_down()),
            Vec3A::new(hi.x.next_up(), hi.y.next_up(), hi.z.next_up()),
        )
    }

    /// The f32 traversal ray for the world segment `o + t·d`, `t ∈ [0,
    /// t_max]` (metres; `t_max` may be infinite), clipped to the scene's clip
    /// box, with the world distance by which its origin was advanced. `None`
    /// when the segment misses the clip box, i.e. cannot hit anything.
    ///
    /// Advancing a distant origin to the box keeps f32 coordinates small, so
    /// their rounding stays far below the margin.
    #[inline(always)]
    pub(crate) fn traversal_ray(
        &self,
        o: DVec3,
        d: DVec3,
        t_max: f64,
    ) -> Option<(TraversalRay, f64)> {
        let d = DVec3::select(d.abs().cmplt(DVec3::splat(TINY_DIR)), DVec3::ZERO, d);
        let ol = self.to_local(o);
        // One reciprocal per axis, used for the clip slabs and (rounded) for
        // the traversal: |d| ≥ TINY_DIR keeps it finite in f32, and its sign
        // is the direction's. A zero component gives ±∞ slab distances
        // (the origin inside that slab: no constraint; outside: a miss) or
        // NaN for an origin exactly on a clip plane, which f64::min/max
        // ignore, leaving +∞/−∞: a miss, correct since nothing lies on the
        // clip box.
        let zero = d.cmpeq(DVec3::ZERO);
        let inv = DVec3::select(zero, DVec3::splat(f64::INFINITY), DVec3::ONE / d);
        let inv_direction = DVec3::select(zero, DVec3::splat(HUGE_INV as f64), inv).as_vec3a();
        if ol.cmpge(self.clip_min).all() && ol.cmple(self.clip_max).all() {
            // The usual case, an origin inside the scene: nothing to clip.
            let tmax = ((t_max * self.scale) as f32).next_up();
            return Some((TraversalRay::new(ol.as_vec3a(), inv_direction, tmax), 0.0));
        }
        let ta = (self.clip_min - ol) * inv;
        let tb = (self.clip_max - ol) * inv;
        let near = ta.min(tb);
        let far = ta.max(tb);
        let t0 = near.max_element().max(0.0);
        let t1 = far.min_element().min(t_max * self.scale);
        if t0.is_nan() || t1.is_nan() || t0 > t1 {
            return None;
        }
        let origin = (ol + t0 * d).as_vec3a();
        let tmax = if t1.is_finite() {
            ((t1 - t0) as f32).next_up()
        } else {
            f32::INFINITY
        };
        Some((
            TraversalRay::new(origin, inv_direction, tmax),
            t0 / self.scale,
        ))
    }

    /// The traversal distance (local, f32, rounded up so pruning stays
    /// conservative) of a world hit distance `t` on a ray whose origin was
    /// advanced by `shift` metres.
    pub(crate) fn local_t(&self, t: f64, shift: f64) -> f32 {
        (((t - shift) * self.scale).max(0.0) as f32).next_up()
    }
}

//! Shapes, rays and the BVH.
//!
//! All geometry is in world coordinates, metres, `f64`: [`Shape`] (area,
//! uniform area sampling, normals, bounds), [`Ray`], and [`Geometry`], a
//! BVH over [`Prim`]s answering closest-hit ([`Geometry::intersect`]),
//! segment visibility ([`Geometry::visible`]) and escape
//! ([`Geometry::escapes`]) queries. A mesh's owner may carry vertex
//! attributes (texture coordinates and normals, `attributes.rs`) and an
//! alpha cut-out (`cutout.rs`), through which every query passes.
//!
//! # Robustness design
//!
//! The scene may sit 10⁵ m from the origin or be 10⁻⁴ m across, while the
//! BVH traversal (obvhs's, see `traverse.rs`) is `f32`. Nothing here uses an epsilon fixed in metres;
//! every tolerance is relative to the scene diagonal or to the resolution
//! of the coordinates themselves.
//!
//! * **Exact tests in f64.** The BVH only culls. Each primitive is tested
//!   exactly in `f64` inside the traversal closure, on offsets `o − c` from
//!   the primitive (exact by Sterbenz when `o` is near it, so far-off scenes
//!   keep full relative precision). The closure keeps the `f64` distance and
//!   primitive of the best hit itself and hands the traversal only a
//!   rounded-up `f32` distance, so its pruning is conservative.
//! * **Local f32 frame.** Boxes and rays are converted to `f32` in a frame
//!   centred on the scene bounds' centre and scaled by a power of two so the
//!   scene diagonal is 512–1024 units; that keeps coordinates small and
//!   clears the absolute `1e-4` minimum entry distance obvhs applies to
//!   every node. Every box is padded by `1e-5` of the diagonal plus 16 ulps
//!   of the largest world coordinate and rounded outward; a ray whose origin
//!   lies outside the scene is first advanced (in `f64`) to the scene's clip
//!   box. The padding exceeds the `f32` errors of origin, direction, box
//!   quantisation and slab arithmetic by well over an order of magnitude, so
//!   the traversal never culls a box holding a true hit.
//! * **Self-intersection by identity, not by distance.** A ray leaving a
//!   planar primitive (`from`) skips it entirely. A ray leaving a sphere
//!   uses only the far root `q = −(b + sign(b)·√disc)` of that sphere (the
//!   near root is the origin itself). Other primitives of the same owner (a
//!   mesh's neighbouring triangles at a shared edge) are skipped outright
//!   when they lie wholly on the far side of the plane of `from` from the
//!   ray (convex edges, coplanar neighbours: a ray leaving a plane cannot
//!   reach them), and otherwise count only beyond `1e-9` of the scene
//!   diagonal plus 4 ulps of the largest coordinate. Primitives of other
//!   owners count at any `t > 0`, so a ray leaving a floor right next to a
//!   wall still hits the wall.
//! * **Segment ends.** In [`Geometry::visible`] the target primitive is
//!   treated the same way from the other end: planar is skipped; a sphere
//!   blocks only through its other root, computed explicitly as the far
//!   root of the ray from `b` back towards `a`; same-owner neighbours obey
//!   the plane rule seen from `b` and count only up to `len − ε`. A chord
//!   between two points of one sphere is unblocked by that sphere.
//! * **Closed edges.** Edge tests accept `1e-10` of the primitive's size
//!   plus 4 ulps of its largest coordinate beyond the edge, so primitives
//!   that meet (room walls, mesh triangles) overlap by a negligible amount
//!   instead of leaving cracks. Rays parallel to a plane miss it.
//! * **Stable quadratics.** Sphere roots use `q = −(b + sign(b)·√disc)`,
//!   `t = (c/q, q)`, with `disc = r² − |oc − b·d|²` so a distant origin does
//!   not lose the discriminant to cancellation.
//!
//! What a caller can rely on: a ray leaving any point of a closed set of
//! primitives into the enclosed side hits a surface and never re-hits the
//! primitive it left at `t ≈ 0`; rays aimed at seams and corners do not
//! leak; closest hits agree with brute force up to the edge slack (tested
//! at 1 m and 10⁻⁴ m scale, at the origin and 10⁵ m from it, rotated).
//! Hit points carry the rounding of `o + t·d` (a few ulps of their
//! coordinates); pass the hit's primitive as `from` for the next ray rather
//! than offsetting the point. Limits, all at the resolution of the
//! coordinates: a ray leaving a sphere within `|cos| ≲ √(ulp/r)` of tangent
//! may miss its far side, and primitives of different owners that touch
//! (an object resting on a floor) are not protected from `t ≈ 0` hits.

pub mod attributes;
mod bvh;
pub mod cutout;
mod intersect;
mod ray;
mod shape;
mod traversal_frame;
mod traverse;

pub use bvh::{Geometry, Hit, Prim, SurfaceData};
pub use ray::Ray;
pub use shape::Shape;

//! What the view-factor integrals need of the scene: which primitives
//! might block between two elements (a conservative hull test, so that the
//! closed forms of `exact.rs` are used only where nothing can), visibility
//! by BVH shadow rays, the balls of the spheres (whose insides are seen only
//! from within), and the accuracy asked of the integrals
//! (docs/radiosity.md, "View factors").

use crate::geometry::Geometry;
use glam::DVec3;

/// A primitive that might block, as the hull test needs it.
#[derive(Clone, Copy, Debug)]
struct Occ {
    prim: u32,
    lo: DVec3,
    hi: DVec3,
    plane: Option<(DVec3, DVec3)>,
    sphere: Option<(DVec3, f64)>,
}

/// Above this many primitives every pair is treated as possibly occluded
/// (the per-pair hull test is linear in the primitive count).
pub const MAX_HULL_TEST_PRIMS: usize = 512;

/// What the integrals need of the scene, and the accuracy asked of them.
pub struct Ctx<'a> {
    /// The scene's primitives and BVH (visibility).
    pub geometry: &'a Geometry,
    occ: Vec<Occ>,
    all_occluded: bool,
    tol: f64,
    /// Target: |error| ≤ `target_rel`·|F| + `target_abs` per entry.
    pub target_rel: f64,
    /// Absolute floor of the target (dimensionless).
    pub target_abs: f64,
    /// Highest Gauss order per dimension.
    pub max_order: usize,
    /// Highest order when something may block (the integrand is then
    /// discontinuous and Gauss rules converge slowly: each order costs
    /// q⁴ shadow rays).
    pub max_order_occluded: usize,
}

impl<'a> Ctx<'a> {
    /// A context for `geometry` with the given target and highest order.
    pub fn new(geometry: &'a Geometry, target_rel: f64, target_abs: f64, max_order: usize) -> Self {
        let (lo, hi) = geometry.bounds();
        let tol = 1e-9 * (hi - lo).length().max(f64::MIN_POSITIVE);
        let prims = geometry.prims();
        let occ = prims
            .iter()
            .enumerate()
            .map(|(k, p)| {
                let (lo, hi) = p.shape.bounds();
                let plane = p
                    .shape
                    .is_planar()
                    .then(|| (p.shape.sample_position([0.5, 0.5]), p.shape.normal_at(lo)));
                let sphere = match p.shape {
                    crate::geometry::Shape::Sphere { center, radius } => Some((center, radius)),
                    _ => None,
                };
                Occ {
                    prim: k as u32,
                    lo,
                    hi,
                    plane,
                    sphere,
                }
            })
            .collect();
        Ctx {
            geometry,
            occ,
            all_occluded: prims.len() > MAX_HULL_TEST_PRIMS,
            tol,
            target_rel,
            target_abs,
            max_order,
            max_order_occluded: max_order.min(8),
        }
    }

    /// Conservative: false only if no primitive other than `ex` can meet
    /// the convex hull of `pts` (its box misses the hull's box, or the hull
    /// lies on one side of its plane).
    pub fn may_block(&self, pts: &[DVec3], ex: [Option<u32>; 2]) -> bool {
        if self.all_occluded {
            return true;
        }
        let lo = pts
            .iter()
            .fold(DVec3::splat(f64::INFINITY), |a, b| a.min(*b));
        let hi = pts
            .iter()
            .fold(DVec3::splat(f64::NEG_INFINITY), |a, b| a.max(*b));
        let t = self.tol;
        self.occ.iter().any(|o| {
            if ex.contains(&Some(o.prim)) {
                return false;
            }
            if (o.lo - hi).max_element() > t || (lo - o.hi).max_element() > t {
                return false;
            }
            match o.plane {
                Some((c, n)) => {
                    let (mut above, mut below) = (false, false);
                    for p in pts {
                        let d = n.dot(*p - c);
                        above |= d > t;
                        below |= d < -t;
                    }
                    above && below
                }
                None => match o.sphere {
                    // Separating axes: the hull's two end normals and the
                    // line between its first and last points.
                    Some((c, r)) => {
                        // A hull strictly inside the ball never meets its
                        // surface (the ball is convex).
                        if pts.iter().all(|p| (*p - c).length() < r - t) {
                            return false;
                        }
                        let axes = [
                            (pts[1] - pts[0]).cross(pts[2] - pts[0]),
                            (pts[pts.len() - 1] - pts[0]),
                            (pts[pts.len() - 2] - pts[pts.len() - 1])
                                .cross(pts[pts.len() - 3] - pts[pts.len() - 1]),
                        ];
                        !axes.iter().any(|a| {
                            let l = a.length();
                            if l.is_nan() || l <= 0.0 {
                                return false;
                            }
                            let a = *a / l;
                            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                            for p in pts {
                                let d = a.dot(*p);
                                lo = lo.min(d);
                                hi = hi.max(d);
                            }
                            let d = a.dot(c);
                            d - r > hi + t || d + r < lo - t
                        })
                    }
                    None => true,
                },
            }
        })
    }

    /// The sphere primitive `prim` is, if it is one: (centre [m], radius [m]).
    pub fn sphere_of(&self, prim: Option<u32>) -> Option<(DVec3, f64)> {
        prim.and_then(|k| self.occ.get(k as usize))
            .and_then(|o| o.sphere)
    }

    /// The length below which two points count as one [m] (1e-9 of the
    /// scene's diagonal).
    pub fn tol(&self) -> f64 {
        self.tol
    }

    /// The diagonal of the scene's bounds [m].
    pub fn geometry_diagonal(&self) -> f64 {
        self.tol * 1e9
    }

    /// Whether `y` (on `to`) is visible from `x` (on `from`).
    pub fn visible(&self, x: DVec3, from: Option<u32>, y: DVec3, to: Option<u32>) -> bool {
        self.geometry.visible(x, from, y, to)
    }
}

/// Whether `x` lies strictly inside the ball (centre `c`, radius `r`): a
/// point on the sphere (within rounding) is not.
#[inline]
pub fn strictly_inside(x: DVec3, c: DVec3, r: f64) -> bool {
    (x - c).length_squared() < r * r * (1.0 - 1e-9)
}

/// Whether an axis-aligned box has a point strictly inside the ball.
pub fn box_meets_ball(lo: DVec3, hi: DVec3, c: DVec3, r: f64) -> bool {
    strictly_inside(c.clamp(lo, hi), c, r)
}

//! The O(1) recursive form of the MIS weight (docs/theory.md §6.1): the
//! partial sums stored per subpath vertex, and the weight of a connection
//! from them.

use super::{remap0, Connection, Edge};
use crate::bsdf::TransportMode;
use crate::estimator::vertex::{Densities, Role, Vertex};
use crate::estimator::{Estimator, Heuristic, Strategies};

#[inline]
fn ratio(heuristic: Heuristic, num: f64, den: f64) -> f64 {
    let r = remap0(num) / remap0(den);
    match heuristic {
        Heuristic::Balance => r,
        Heuristic::Power => r * r,
    }
}

/// Store in each vertex of a subpath the partial MIS sum [`weight_edge`]
/// needs. With r_k = (pdf_rev/pdf_fwd)^β at vertex k of either subpath
/// (for an eye vertex the ratio pL/pE, for a light vertex pE/pL), and
/// `valid(j)` whether the strategy that takes j vertices from this side is
/// possible, S_0 = valid(0) and S_j = valid(j) + r_{j−1} S_{j−1}: the sum of
/// p_{other}/p_j over the strategies that take at most j vertices from this
/// side, relative to the one taking exactly j, as far as it depends on this
/// subpath alone. `valid(0)` is whether the other side's endpoint can be hit
/// (`endpoint_hittable`), `valid(j)` for j ≥ 1 that neither vertex j − 1
/// nor j is a delta vertex.
pub fn prepare(path: &mut [Vertex], endpoint_hittable: bool, heuristic: Heuristic) {
    let mut sum = if endpoint_hittable { 1.0 } else { 0.0 };
    // The previous vertex's delta flag and densities (not the vertex: a
    // copy of it would cost more than the sum).
    let mut prev: Option<(bool, f64, f64)> = None;
    for v in path.iter_mut() {
        if let Some((delta, pdf_rev, pdf_fwd)) = prev {
            let valid = !delta && !v.delta;
            sum = f64::from(u8::from(valid)) + ratio(heuristic, pdf_rev, pdf_fwd) * sum;
        }
        v.mis_sum = sum;
        prev = Some((v.delta, v.pdf_rev, v.pdf_fwd));
    }
}

/// The MIS weight of connection `c` by edge `e` (s ≥ 1, t ≥ 1) between
/// y = x_{s−1} and z = x_s, in O(1): the same value as [`super::reference::weight`] for the
/// strategy subsets of [`Strategies`], given subpaths that went through
/// [`prepare`].
///
/// 1/w = 1 + E + L, with E the sum over strategies with fewer eye vertices
/// and L over those with fewer light vertices. E = a_{t−1}·(valid(t−1) +
/// a_{t−2}·S_{t−2}), a_k the eye ratio pL/pE at z_k with the two densities the
/// connection changes (z_{t−1} generated from y, z_{t−2} generated through
/// z_{t−1}) and S the stored sum of z_{t−2}; L likewise on the light side.
/// Path and light tracing keep only the first term of one side.
#[inline]
pub fn weight_edge(
    d: &Densities,
    est: &Estimator,
    c: &Connection,
    y: &Vertex,
    z: &Vertex,
    e: &Edge,
) -> f64 {
    let (s, t) = (c.s, c.t);
    let eye = est.strategies.allows(s + 1, t - 1).then(|| Side {
        pdf: e.y_pdf * e.to_z,
        end: z,
        prev: (t >= 2).then(|| &c.eye[t - 2]),
        valid: if t == 1 {
            d.group.intersectable_shape().is_some()
        } else {
            !c.eye[t - 2].delta
        },
    });
    let light = est.strategies.allows(s - 1, t + 1).then(|| Side {
        pdf: e.z_pdf * e.to_y,
        end: y,
        prev: (s >= 2).then(|| &c.light[s - 2]),
        valid: if s == 1 {
            d.light_hittable(y)
        } else {
            !c.light[s - 2].delta
        },
    });
    combine(
        est,
        eye.map(|side| (side, || e.z_pdf_rev * z.g_rev)),
        light.map(|side| (side, || e.y_pdf_rev * y.g_rev)),
    )
}

/// The MIS weight of a connection without an edge: the eye subpath found
/// an emitter (s = 0) or the light subpath the sensor (t = 0). The same
/// recursion as [`weight_edge`] on the one side there is, with the
/// endpoint densities of the vertex that was hit.
pub fn weight_hit(d: &Densities, est: &Estimator, c: &Connection) -> f64 {
    let (s, t) = (c.s, c.t);
    debug_assert!(s == 0 || t == 0);
    let eye = (t >= 1 && est.strategies.allows(s + 1, t - 1)).then(|| {
        let z = c.x(s);
        Side {
            pdf: d.light_origin(z),
            end: z,
            prev: (t >= 2).then(|| c.x(s + 1)),
            valid: if t == 1 {
                d.group.intersectable_shape().is_some()
            } else {
                !c.x(s + 1).delta
            },
        }
    });
    let light = (s >= 1 && est.strategies.allows(s - 1, t + 1)).then(|| {
        let y = c.x(s - 1);
        // y_{s−1} is the path's last vertex when t = 0.
        let y_delta = t == 0 && d.group.delta_direction();
        Side {
            pdf: d.sensor_origin(y),
            end: y,
            prev: (s >= 2).then(|| c.x(s - 2)),
            valid: if s == 1 {
                d.light_hittable(y)
            } else {
                !c.x(s - 2).delta && !y_delta
            },
        }
    });
    combine(
        est,
        eye.map(|side| {
            let z = side.end;
            let next = move || {
                d.pdf_dir(z, Role::LightEnd, z.wo, z.wo, TransportMode::Importance) * z.g_rev
            };
            (side, next)
        }),
        light.map(|side| {
            let y = side.end;
            let next = move || {
                d.pdf_dir(y, Role::SensorEnd, y.wo, y.wo, TransportMode::Radiance) * y.g_rev
            };
            (side, next)
        }),
    )
}

/// One side of a connection in the recursive weight: the side's end
/// vertex (z = x_s for the eye side, y = x_{s−1} for the light side), the
/// density `pdf` of that vertex when generated from the other side, its
/// predecessor on its own subpath, and whether the strategy that takes the
/// end vertex away from this side is valid.
struct Side<'a> {
    pdf: f64,
    end: &'a Vertex,
    prev: Option<&'a Vertex>,
    valid: bool,
}

/// 1/w = 1 + E + L from the two sides, each with the density of its
/// predecessor generated through its end vertex (area measure, computed
/// only if needed). Each side's sum is a fraction num/den, so that the
/// weight costs one division: side = (n₁/d₁)·(v + (n₂/d₂)·S) = n₁(v d₂ +
/// n₂ S)/(d₁ d₂). Bdpt keeps the stored sum S of the predecessor; path and
/// light tracing only the first term.
#[inline(always)]
fn combine(
    est: &Estimator,
    eye: Option<(Side, impl FnOnce() -> f64)>,
    light: Option<(Side, impl FnOnce() -> f64)>,
) -> f64 {
    match est.heuristic {
        Heuristic::Balance => combine_in::<false>(est, eye, light),
        Heuristic::Power => combine_in::<true>(est, eye, light),
    }
}

/// [`combine`] for one heuristic (`POWER`: β = 2, else β = 1).
#[inline(always)]
fn combine_in<const POWER: bool>(
    est: &Estimator,
    eye: Option<(Side, impl FnOnce() -> f64)>,
    light: Option<(Side, impl FnOnce() -> f64)>,
) -> f64 {
    let all = est.strategies == Strategies::Bdpt;
    let (en, ed) = fraction::<POWER>(all, eye);
    let (ln, ld) = fraction::<POWER>(all, light);
    let w = ed * ld / (ed * ld + en * ld + ln * ed);
    if w.is_finite() {
        w
    } else {
        // The products over- or underflowed: divide side by side.
        1.0 / (1.0 + en / ed + ln / ld)
    }
}

/// One side's num/den of [`combine`]; (0, 1) for a side without strategies.
#[inline(always)]
fn fraction<const POWER: bool>(
    all: bool,
    side: Option<(Side, impl FnOnce() -> f64)>,
) -> (f64, f64) {
    let p = |x: f64| {
        let x = remap0(x);
        if POWER {
            x * x
        } else {
            x
        }
    };
    let Some((side, next)) = side else {
        return (0.0, 1.0);
    };
    let first = p(side.pdf);
    let den = p(side.end.pdf_fwd);
    match side.prev {
        Some(prev) if all => {
            let d2 = p(prev.pdf_fwd);
            (
                first * (if side.valid { d2 } else { 0.0 } + p(next()) * prev.mis_sum),
                den * d2,
            )
        }
        _ => (if side.valid { first } else { 0.0 }, den),
    }
}

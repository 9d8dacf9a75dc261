//! Multiple importance sampling weights over the (s, t) strategies
//! (THEORY.md §6; Veach 1997 §10.2; pbrt 3rd ed. §16.3.4).
//!
//! Two implementations of one formula: [`weight`], which writes out the
//! densities of the whole path and sums over every strategy (O(path
//! length); the reference, and what tests/mis.rs checks), and
//! [`weight_edge`] and [`weight_hit`], which the estimator uses: the sums over the strategies
//! that differ from (s, t) only inside one subpath are kept per subpath
//! vertex ([`prepare`]), so a connection costs four direction densities and
//! O(1) arithmetic (the recursion of Georgiev 2012, "Implementing vertex
//! connection and merging", written in the pL/pE ratios below). Unit tests
//! check that the two agree on the paths of every analytic scene.
//!
//! For a complete path x₀ … x_{n−1} (x₀ on a light, x_{n−1} on the sensor)
//! made by strategy s, let pL[i] be the density of x_i when generated from
//! the light side and pE[i] when generated from the eye side. Then
//! p_{s+1}/p_s = pL[s]/pE[s], and the weight is 1/Σ_{s'} (p_{s'}/p_s)^β over
//! the strategies s' that can produce the path and that the estimator uses.
//! Zero densities next to delta vertices are replaced by 1: a delta vertex
//! contributes the same factor to every strategy that can use it.

use super::vertex::{Densities, Role, Vertex};
use super::{Estimator, Heuristic, Strategies};
use crate::bsdf::TransportMode;

/// Per-thread buffers for the weight computation (no allocation per path).
#[derive(Default)]
pub struct MisScratch {
    pl: Vec<f64>,
    pe: Vec<f64>,
    delta: Vec<bool>,
    /// Unit tests: connections checked, and the largest relative
    /// difference between the fast and the reference weight.
    #[cfg(test)]
    pub(crate) checked: (u64, f64),
}

#[cfg(test)]
impl MisScratch {
    /// Compare the fast weight `fast` with the reference [`weight`].
    pub(crate) fn check(&mut self, d: &Densities, est: &Estimator, c: &Connection, fast: f64) {
        let reference = weight(d, est, c, self);
        let diff = (fast - reference).abs() / reference.abs().max(1e-300);
        let (n, worst) = self.checked;
        self.checked = (
            n + 1,
            if diff.is_nan() {
                f64::INFINITY
            } else {
                worst.max(diff)
            },
        );
    }
}

#[inline]
fn remap0(x: f64) -> f64 {
    if x != 0.0 {
        x
    } else {
        1.0
    }
}

/// The subpaths and the fresh endpoint samples of one (s, t) connection.
pub struct Connection<'a> {
    /// Light subpath y₀ … (only the first s are used; s = 1 uses `light0`).
    pub light: &'a [Vertex],
    /// Eye subpath z₀ … (only the first t are used; t = 1 uses `sensor0`).
    pub eye: &'a [Vertex],
    /// Light vertices used.
    pub s: usize,
    /// Eye vertices used.
    pub t: usize,
    /// A freshly sampled light endpoint (s = 1).
    pub light0: Option<&'a Vertex>,
    /// A freshly sampled sensor endpoint (t = 1 with s ≥ 2).
    pub sensor0: Option<&'a Vertex>,
}

impl Connection<'_> {
    /// Vertex x_i of the complete path.
    #[inline]
    fn x(&self, i: usize) -> &Vertex {
        if i < self.s {
            if i == 0 {
                if let Some(v) = self.light0 {
                    return v;
                }
            }
            &self.light[i]
        } else {
            let k = self.s + self.t - 1 - i;
            if k == 0 {
                if let Some(v) = self.sensor0 {
                    return v;
                }
            }
            &self.eye[k]
        }
    }
}

/// The MIS weight of connection `c` under estimator `est`.
pub fn weight(d: &Densities, est: &Estimator, c: &Connection, scratch: &mut MisScratch) -> f64 {
    let (s, t) = (c.s, c.t);
    let n = s + t;
    let MisScratch { pl, pe, delta, .. } = scratch;
    pl.clear();
    pe.clear();
    delta.clear();
    for i in 0..n {
        let v = c.x(i);
        if i < s {
            pl.push(v.pdf_fwd);
            pe.push(v.pdf_rev);
        } else {
            pl.push(v.pdf_rev);
            pe.push(v.pdf_fwd);
        }
        delta.push(v.delta);
    }
    // Endpoints play their endpoint role whatever subpath made them.
    delta[0] = false;
    delta[n - 1] = d.group.delta_direction();
    let role = |i: usize| {
        if i == 0 {
            Role::LightEnd
        } else if i == n - 1 {
            Role::SensorEnd
        } else {
            Role::Scatter
        }
    };
    let imp = TransportMode::Importance;
    let rad = TransportMode::Radiance;
    // Densities that change because of the connection (pbrt's four).
    if t > 0 {
        let pt = c.x(s);
        pl[s] = if s > 0 {
            let qs = c.x(s - 1);
            let prev = (s > 1).then(|| c.x(s - 2));
            d.pdf(qs, role(s - 1), prev, pt, imp)
        } else {
            d.light_origin(pt)
        };
        if t > 1 {
            let next = c.x(s + 1);
            pl[s + 1] = if s > 0 {
                d.pdf(pt, Role::Scatter, Some(c.x(s - 1)), next, imp)
            } else {
                d.pdf(pt, Role::LightEnd, None, next, imp)
            };
        }
    }
    if s > 0 {
        let qs = c.x(s - 1);
        pe[s - 1] = if t > 0 {
            let pt = c.x(s);
            let prev = (t > 1).then(|| c.x(s + 1));
            d.pdf(pt, role(s), prev, qs, rad)
        } else {
            d.sensor_origin(qs)
        };
        if s > 1 {
            let prev = c.x(s - 2);
            pe[s - 2] = if t > 0 {
                d.pdf(qs, Role::Scatter, Some(c.x(s)), prev, rad)
            } else {
                d.pdf(qs, Role::SensorEnd, None, prev, rad)
            };
        }
    }
    let light_hittable = d.light_hittable(c.x(0));
    let sensor_hittable = d.group.intersectable_shape().is_some();
    let valid = |sp: usize| -> bool {
        if !est.strategies.allows(sp, n - sp) {
            return false;
        }
        if sp == 0 {
            light_hittable
        } else if sp == n {
            sensor_hittable
        } else {
            !delta[sp - 1] && !delta[sp]
        }
    };
    let powr = |r: f64| match est.heuristic {
        Heuristic::Balance => r,
        Heuristic::Power => r * r,
    };
    let mut sum = 0.0;
    let mut r = 1.0;
    for i in s..n {
        r *= remap0(pl[i]) / remap0(pe[i]);
        if valid(i + 1) {
            sum += powr(r);
        }
    }
    r = 1.0;
    for i in (0..s).rev() {
        r *= remap0(pe[i]) / remap0(pl[i]);
        if valid(i) {
            sum += powr(r);
        }
    }
    1.0 / (1.0 + sum)
}

/// The edge of a connection with s ≥ 1 and t ≥ 1, between light-side
/// vertex y and eye-side vertex z, with the direction densities at both
/// ends as the contribution evaluated them (one BSDF, light or sensor
/// evaluation per end, [`crate::bsdf::PairEval`]).
#[derive(Clone, Copy, Debug)]
pub struct Edge {
    /// Area factor at z of a density leaving y: |cos θ_z| / d² (|cos θ_z|
    /// if y is at infinity, see [`Densities::pdf_dir`]).
    pub to_z: f64,
    /// Area factor at y of a density leaving z: |cos θ_y| / d² (1 if y is
    /// at infinity, whose "position" is a direction).
    pub to_y: f64,
    /// Solid-angle density of leaving y toward z in y's role (light
    /// endpoint for s = 1, else scatterer reached along `y.wo`); for y at
    /// infinity the disk density 1/(πR²).
    pub y_pdf: f64,
    /// Density of y scattering from the direction of z toward its own
    /// predecessor (s ≥ 2; unused otherwise).
    pub y_pdf_rev: f64,
    /// Solid-angle density of leaving z toward y in z's role (sensor
    /// endpoint for t = 1, else scatterer reached along `z.wo`).
    pub z_pdf: f64,
    /// Density of z scattering from the direction of y toward its own
    /// predecessor (t ≥ 2; unused otherwise).
    pub z_pdf_rev: f64,
}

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
    let mut prev: Option<Vertex> = None;
    for v in path.iter_mut() {
        if let Some(p) = prev {
            let valid = !p.delta && !v.delta;
            sum = f64::from(u8::from(valid)) + ratio(heuristic, p.pdf_rev, p.pdf_fwd) * sum;
        }
        v.mis_sum = sum;
        prev = Some(*v);
    }
}

/// The MIS weight of connection `c` by edge `e` (s ≥ 1, t ≥ 1) between
/// y = x_{s−1} and z = x_s, in O(1): the same value as [`weight`] for the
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

//! Multiple importance sampling weights over the (s, t) strategies
//! (THEORY.md §6; Veach 1997 §10.2; pbrt 3rd ed. §16.3.4).
//!
//! Two implementations of one formula: [`weight`], which writes out the
//! densities of the whole path and sums over every strategy (O(path
//! length); the reference, and what tests/mis.rs checks), and
//! [`weight_fast`], which the estimator uses: the sums over the strategies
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

/// Store in each vertex of a subpath the partial MIS sum [`weight_fast`]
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

/// The MIS weight of connection `c` (edge `e` when s ≥ 1 and t ≥ 1), in
/// O(1): the same value as [`weight`] for the strategy subsets of
/// [`Strategies`], given subpaths that went through [`prepare`].
///
/// 1/w = 1 + E + L, with E the sum over strategies with fewer eye vertices
/// and L over those with fewer light vertices. E = a_{t−1}·(valid(t−1) +
/// a_{t−2}·S_{t−2}), a_k the eye ratio pL/pE at z_k with the two densities the
/// connection changes (z_{t−1} generated from y, z_{t−2} generated through
/// z_{t−1}) and S the stored sum of z_{t−2}; L likewise on the light side.
/// Path and light tracing keep only the first term of one side.
pub fn weight_fast(d: &Densities, est: &Estimator, c: &Connection, e: Option<&Edge>) -> f64 {
    match est.heuristic {
        Heuristic::Balance => weight_fast_in::<false>(d, est, c, e),
        Heuristic::Power => weight_fast_in::<true>(d, est, c, e),
    }
}

/// [`weight_fast`] for a connection by edge `e` (s ≥ 1, t ≥ 1) between
/// y = x_{s−1} and z = x_s, which the caller has at hand: the same value
/// with the vertices read directly.
#[inline]
pub fn weight_edge(
    d: &Densities,
    est: &Estimator,
    c: &Connection,
    y: &Vertex,
    z: &Vertex,
    e: &Edge,
) -> f64 {
    match est.heuristic {
        Heuristic::Balance => weight_edge_in::<false>(d, est, c, y, z, e),
        Heuristic::Power => weight_edge_in::<true>(d, est, c, y, z, e),
    }
}

/// [`weight_edge`] for one heuristic (`POWER`: β = 2, else β = 1).
#[inline(always)]
fn weight_edge_in<const POWER: bool>(
    d: &Densities,
    est: &Estimator,
    c: &Connection,
    y: &Vertex,
    z: &Vertex,
    e: &Edge,
) -> f64 {
    let (s, t) = (c.s, c.t);
    let all = est.strategies == Strategies::Bdpt;
    let p = |x: f64| {
        let x = remap0(x);
        if POWER {
            x * x
        } else {
            x
        }
    };
    // As in `weight_fast_in`, each side as a fraction with one division.
    let (mut en, mut ed) = (0.0, 1.0);
    if est.strategies.allows(s + 1, t - 1) {
        let pl = p(e.y_pdf * e.to_z);
        ed = p(z.pdf_fwd);
        if t == 1 {
            if d.group.intersectable_shape().is_some() {
                en = pl;
            }
        } else {
            let zp = &c.eye[t - 2];
            let d2 = p(zp.pdf_fwd);
            let v = if zp.delta { 0.0 } else { d2 };
            en = if all {
                ed *= d2;
                pl * (v + p(e.z_pdf_rev * z.g_rev) * zp.mis_sum)
            } else if zp.delta {
                0.0
            } else {
                pl
            };
        }
    }
    let (mut ln, mut ld) = (0.0, 1.0);
    if est.strategies.allows(s - 1, t + 1) {
        let pe = p(e.z_pdf * e.to_y);
        ld = p(y.pdf_fwd);
        if s == 1 {
            if d.light_hittable(y) {
                ln = pe;
            }
        } else {
            let yp = &c.light[s - 2];
            let d2 = p(yp.pdf_fwd);
            let v = if yp.delta { 0.0 } else { d2 };
            ln = if all {
                ld *= d2;
                pe * (v + p(e.y_pdf_rev * y.g_rev) * yp.mis_sum)
            } else if yp.delta {
                0.0
            } else {
                pe
            };
        }
    }
    let w = ed * ld / (ed * ld + en * ld + ln * ed);
    if w.is_finite() {
        w
    } else {
        1.0 / (1.0 + en / ed + ln / ld)
    }
}

/// [`weight_fast`] for one heuristic (`POWER`: β = 2, else β = 1).
#[inline(always)]
fn weight_fast_in<const POWER: bool>(
    d: &Densities,
    est: &Estimator,
    c: &Connection,
    e: Option<&Edge>,
) -> f64 {
    let (s, t) = (c.s, c.t);
    let all = est.strategies == Strategies::Bdpt;
    // Each side's sum as a fraction num/den, so that the weight costs one
    // division: side = (n₁/d₁)·(v + (n₂/d₂)·S) = n₁(v d₂ + n₂ S)/(d₁ d₂).
    let p = |x: f64| {
        let x = remap0(x);
        if POWER {
            x * x
        } else {
            x
        }
    };
    let (mut en, mut ed) = (0.0, 1.0);
    // Eye side: strategy (s + 1, t − 1) and, for bdpt, those below it.
    if t >= 1 && est.strategies.allows(s + 1, t - 1) {
        let z = c.x(s);
        let pl = match e {
            None => d.light_origin(z),
            Some(e) => e.y_pdf * e.to_z,
        };
        let valid = if t == 1 {
            d.group.intersectable_shape().is_some()
        } else {
            !c.x(s + 1).delta
        };
        (en, ed) = (if valid { p(pl) } else { 0.0 }, p(z.pdf_fwd));
        if all && t >= 2 {
            let zp = c.x(s + 1);
            let pl_next = match e {
                None => d.pdf_dir(z, Role::LightEnd, z.wo, z.wo, TransportMode::Importance),
                Some(e) => e.z_pdf_rev,
            } * z.g_rev;
            let d2 = p(zp.pdf_fwd);
            en = p(pl) * (if valid { d2 } else { 0.0 } + p(pl_next) * zp.mis_sum);
            ed *= d2;
        }
    }
    let (mut ln, mut ld) = (0.0, 1.0);
    // Light side: strategy (s − 1, t + 1) and, for bdpt, those below it.
    if s >= 1 && est.strategies.allows(s - 1, t + 1) {
        let y = c.x(s - 1);
        let pe = match e {
            None => d.sensor_origin(y),
            Some(e) => e.z_pdf * e.to_y,
        };
        let valid = if s == 1 {
            d.light_hittable(y)
        } else {
            // y_{s−1} is the path's last vertex when t = 0.
            let y_delta = t == 0 && d.group.delta_direction();
            !c.x(s - 2).delta && !y_delta
        };
        (ln, ld) = (if valid { p(pe) } else { 0.0 }, p(y.pdf_fwd));
        if all && s >= 2 {
            let yp = c.x(s - 2);
            let pe_next = match e {
                None => d.pdf_dir(y, Role::SensorEnd, y.wo, y.wo, TransportMode::Radiance),
                Some(e) => e.y_pdf_rev,
            } * y.g_rev;
            let d2 = p(yp.pdf_fwd);
            ln = p(pe) * (if valid { d2 } else { 0.0 } + p(pe_next) * yp.mis_sum);
            ld *= d2;
        }
    }
    let w = ed * ld / (ed * ld + en * ld + ln * ed);
    if w.is_finite() {
        w
    } else {
        // The products over- or underflowed: divide side by side.
        1.0 / (1.0 + en / ed + ln / ld)
    }
}

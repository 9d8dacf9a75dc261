//! The reference MIS weight: the densities of the whole path written out
//! and summed over every strategy (O(path length)), and, in unit tests, the
//! check of the recursive weight the estimator uses against it.

use super::{remap0, Connection, Edge};
use crate::bsdf::TransportMode;
use crate::estimator::vertex::{Densities, Role, Vertex};
use crate::estimator::{Estimator, Heuristic};

/// Per-thread buffers for the weight computation (no allocation per path).
#[derive(Default)]
pub struct MisScratch {
    pl: Vec<f64>,
    pe: Vec<f64>,
    delta: Vec<bool>,
}

#[cfg(test)]
thread_local! {
    /// The scratch of [`check`] and its record: connections checked, and
    /// the largest relative difference between the fast and the reference
    /// weight. Per thread, so that release code never sees it.
    static CHECKED: std::cell::RefCell<(MisScratch, u64, f64)> =
        std::cell::RefCell::new((MisScratch::default(), 0, 0.0));
}

/// Unit tests: compare the weight `fast` the estimator computed for
/// connection `c` with the reference [`weight`], and keep the worst
/// relative difference ([`take_checked`]).
#[cfg(test)]
pub(crate) fn check(d: &Densities, est: &Estimator, c: &Connection, fast: f64) {
    CHECKED.with(|cell| {
        let (scratch, n, worst) = &mut *cell.borrow_mut();
        let reference = weight(d, est, c, scratch);
        let mut diff = (fast - reference).abs() / reference.abs().max(1e-300);
        // Every strategy's weight: the same w_s, and they sum to one.
        let mut all = Vec::new();
        weights(d, est, c, scratch, &mut all);
        let sum: f64 = all.iter().sum();
        diff = diff
            .max((all[c.s] - reference).abs() / reference.abs().max(1e-300))
            .max((sum - 1.0).abs());
        *n += 1;
        *worst = if diff.is_nan() {
            f64::INFINITY
        } else {
            worst.max(diff)
        };
    });
}

/// Unit tests: the connections [`check`]ed on this thread since the last
/// call, and the worst relative difference among them.
#[cfg(test)]
pub(crate) fn take_checked() -> (u64, f64) {
    CHECKED.with(|cell| {
        let (_, n, worst) = &mut *cell.borrow_mut();
        let out = (*n, *worst);
        *n = 0;
        *worst = 0.0;
        out
    })
}

/// The MIS weight of connection `c` under estimator `est`.
pub fn weight(d: &Densities, est: &Estimator, c: &Connection, scratch: &mut MisScratch) -> f64 {
    let v = Ratios::of(d, est, c, scratch);
    let (s, n) = (c.s, c.s + c.t);
    let mut sum = 0.0;
    let mut r = 1.0;
    for i in s..n {
        r *= remap0(scratch.pl[i]) / remap0(scratch.pe[i]);
        if v.valid(&scratch.delta, i + 1) {
            sum += v.pow(r);
        }
    }
    r = 1.0;
    for i in (0..s).rev() {
        r *= remap0(scratch.pe[i]) / remap0(scratch.pl[i]);
        if v.valid(&scratch.delta, i) {
            sum += v.pow(r);
        }
    }
    1.0 / (1.0 + sum)
}

/// The MIS weight every strategy s′ = 0 … n of the estimator gives the
/// path of connection `c` (n = s + t vertices), into `out[s′]`: 0 for the
/// strategies that cannot make it or that `est` leaves out, and
/// `out[c.s]` = [`weight`]. They sum to 1 (Veach 1997 §9.2). The run's
/// diagnostics use them to estimate each strategy's expected share
/// ∫ w_k f of a measurement from the paths the other strategies sampled
/// (docs/physics.md, "Diagnostics").
pub fn weights(
    d: &Densities,
    est: &Estimator,
    c: &Connection,
    scratch: &mut MisScratch,
    out: &mut Vec<f64>,
) {
    Ratios::of(d, est, c, scratch).all(c.s, scratch, out);
}

/// [`weights`] for a connection by an edge (s ≥ 1, t ≥ 1) without
/// re-evaluating a density: the four the connection changes are the
/// edge's, as [`super::weight_edge`] uses them (the worked example of
/// `mis/mod.rs`: pL[s] = y_pdf·to_z, pL[s+1] = z_pdf_rev·z.g_rev,
/// pE[s−1] = z_pdf·to_y, pE[s−2] = y_pdf_rev·y.g_rev), the others the
/// subpaths' stored ones. The same values as [`weights`] to rounding
/// (unit tests: [`check_all`]); the run's share units use it, so that
/// recording every strategy's weight costs no BSDF evaluation.
pub fn weights_edge(
    d: &Densities,
    est: &Estimator,
    c: &Connection,
    (y, z, e): (&Vertex, &Vertex, &Edge),
    scratch: &mut MisScratch,
    out: &mut Vec<f64>,
) {
    let (s, t) = (c.s, c.t);
    debug_assert!(s >= 1 && t >= 1);
    let v = Ratios::stored(d, est, c, scratch);
    scratch.pl[s] = e.y_pdf * e.to_z;
    if t > 1 {
        scratch.pl[s + 1] = e.z_pdf_rev * z.g_rev;
    }
    scratch.pe[s - 1] = e.z_pdf * e.to_y;
    if s > 1 {
        scratch.pe[s - 2] = e.y_pdf_rev * y.g_rev;
    }
    v.all(s, scratch, out);
}

/// Unit tests: compare every strategy's weight `fast` (from
/// [`weights_edge`]) with the reference [`weights`], into the record of
/// [`check`].
#[cfg(test)]
pub(crate) fn check_all(d: &Densities, est: &Estimator, c: &Connection, fast: &[f64]) {
    CHECKED.with(|cell| {
        let (scratch, n, worst) = &mut *cell.borrow_mut();
        let mut all = Vec::new();
        weights(d, est, c, scratch, &mut all);
        let diff = all.iter().zip(fast).map(|(a, b)| (a - b).abs()).fold(
            if all.len() == fast.len() {
                0.0
            } else {
                f64::INFINITY
            },
            f64::max,
        );
        *n += 1;
        *worst = if diff.is_nan() {
            f64::INFINITY
        } else {
            worst.max(diff)
        };
    });
}

impl Ratios<'_> {
    /// Every strategy's weight from the densities in `scratch`, into
    /// `out` (see [`weights`]).
    fn all(&self, s: usize, scratch: &MisScratch, out: &mut Vec<f64>) {
        let v = self;
        let n = self.n;
        out.clear();
        out.resize(n + 1, 0.0);
        // (p_{s′}/p_s)^β for every valid s′, then normalised.
        out[s] = 1.0;
        let mut r = 1.0;
        for i in s..n {
            r *= remap0(scratch.pl[i]) / remap0(scratch.pe[i]);
            if v.valid(&scratch.delta, i + 1) {
                out[i + 1] = v.pow(r);
            }
        }
        r = 1.0;
        for i in (0..s).rev() {
            r *= remap0(scratch.pe[i]) / remap0(scratch.pl[i]);
            if v.valid(&scratch.delta, i) {
                out[i] = v.pow(r);
            }
        }
        let sum: f64 = out.iter().sum();
        if sum.is_finite() && sum > 0.0 {
            for w in out.iter_mut() {
                *w /= sum;
            }
        } else {
            // Over- or underflowed ratios: no share can be told.
            out.iter_mut().for_each(|w| *w = 0.0);
        }
    }
}

/// What the explicit weights need besides the densities of the path
/// (left in the scratch by [`Ratios::of`]): which strategies are valid,
/// and the heuristic's exponent.
struct Ratios<'e> {
    est: &'e Estimator,
    n: usize,
    light_hittable: bool,
    sensor_hittable: bool,
}

impl<'e> Ratios<'e> {
    /// Fill `scratch` with pL, pE and the delta flags of the path of `c`,
    /// the four densities the connection changes recomputed (pbrt 3rd ed.
    /// §16.3.4).
    fn of(d: &Densities, est: &'e Estimator, c: &Connection, scratch: &mut MisScratch) -> Self {
        let ratios = Self::stored(d, est, c, scratch);
        let (s, t) = (c.s, c.t);
        let n = s + t;
        let MisScratch { pl, pe, .. } = scratch;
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
        ratios
    }

    /// Fill `scratch` with the stored pL, pE and delta flags of the path
    /// of `c` (before the connection's four changes).
    fn stored(d: &Densities, est: &'e Estimator, c: &Connection, scratch: &mut MisScratch) -> Self {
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
        Ratios {
            est,
            n,
            light_hittable: d.light_hittable(c.x(0)),
            sensor_hittable: d.group.intersectable_shape().is_some(),
        }
    }

    /// Whether strategy s′ can make the path and belongs to the estimator.
    #[inline]
    fn valid(&self, delta: &[bool], sp: usize) -> bool {
        if !self.est.strategies.allows(sp, self.n - sp) {
            return false;
        }
        if sp == 0 {
            self.light_hittable
        } else if sp == self.n {
            self.sensor_hittable
        } else {
            !delta[sp - 1] && !delta[sp]
        }
    }

    /// r^β.
    #[inline]
    fn pow(&self, r: f64) -> f64 {
        match self.est.heuristic {
            Heuristic::Balance => r,
            Heuristic::Power => r * r,
        }
    }
}

//! The reference MIS weight: the densities of the whole path written out
//! and summed over every strategy (O(path length)), and, in unit tests, the
//! check of the recursive weight the estimator uses against it.

use super::{remap0, Connection};
use crate::bsdf::TransportMode;
use crate::estimator::vertex::{Densities, Role};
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
        let diff = (fast - reference).abs() / reference.abs().max(1e-300);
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

//! Point sensors next to a surface under light tracing (issue 11's probe
//! 1e-9 m above a floor). A probe or meter at height h over a surface sees
//! that surface, in most of the directions that face it, within a few h of
//! its foot: light tracing reaches those directions only through light
//! vertices that land there (t = 1 connections; a point sensor cannot be
//! hit). When h is far below the spacing of the light vertices a run has
//! traced, none has, and the estimate silently lacks that part of the
//! view: unbiased in expectation, with a tail (P(G > g) ~ g^−2/3 for the
//! geometry term) that no finite run shows. This is a budget, not a proof:
//! the reason says so, and path tracing and bdpt, whose eye rays sample
//! those directions, are not concerned.

use crate::estimator::{Estimator, Strategies};
use crate::geometry::Ray;
use crate::scene::Scene;
use crate::sensor::{SensorGroup, SensorKind};
use glam::DVec3;

/// Whether `est` uses light-side strategies only (t ≤ 1).
fn light_only(est: &Estimator) -> bool {
    match est.only {
        Some((_, t)) => t <= 1,
        None => est.strategies == Strategies::Light,
    }
}

/// The distance from `p` to the nearest surface along the 26 axis, face
/// and corner directions of a cube (a lower bound of the view's reach, not
/// a closest-point query).
fn nearest_surface(scene: &Scene, p: DVec3) -> f64 {
    let mut h = f64::INFINITY;
    for x in -1..=1 {
        for y in -1..=1 {
            for z in -1..=1 {
                if (x, y, z) == (0, 0, 0) {
                    continue;
                }
                let dir = DVec3::new(x as f64, y as f64, z as f64).normalize();
                if let Some(hit) = scene.geometry.intersect(&Ray { origin: p, dir }, None) {
                    h = h.min(hit.t);
                }
            }
        }
    }
    h
}

/// A reason not to trust bin `bin` of group `g` after `iterations`
/// iterations of `est`, if the sensor point sits closer to a surface than
/// the light vertices' spacing, about R·√(4π/(n N)) for n iterations of N
/// bins in a scene of bounding radius R.
pub fn near_surface(
    scene: &Scene,
    g: &SensorGroup,
    est: &Estimator,
    bin: usize,
    iterations: u64,
) -> Option<String> {
    if !light_only(est) {
        return None;
    }
    let p = match &g.kind {
        SensorKind::Probe(pr) => *pr.positions.get(bin)?,
        SensorKind::Meter(m) => m.position,
        _ => return None,
    };
    let h = nearest_surface(scene, p);
    let n = (iterations.max(1) as f64) * f64::from(g.bins().max(1));
    let spacing = scene.lights.radius * (4.0 * std::f64::consts::PI / n).sqrt();
    (h < spacing).then(|| {
        format!(
            "the sensor point is {h:.1e} m from a surface, and light tracing's vertices lie about {spacing:.1e} m apart: the part of its view that faces the surface is seen only through vertices within a few {h:.1e} m of it, which no light path has reached"
        )
    })
}

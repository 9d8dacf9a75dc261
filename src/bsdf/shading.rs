//! Shading normals (docs/theory.md §11; Veach 1997 §5.3, eq. 5.19–5.20;
//! pbrt 3rd ed. §16.1.3): a BSDF evaluated in the frame of an
//! interpolated vertex normal N_s while the path integral keeps the
//! geometric normal N_g in every cosine and area density.
//!
//! The BSDF of the path integral at such a point, for light arriving
//! along ω₁ and leaving along ω₂ (both pointing away from the surface), is
//!
//!   f(ω₁ → ω₂) = f_s(ω₂, ω₁) · |ω₁·N_s| / |ω₁·N_g|,
//!
//! f_s the material's BSDF with N_s as its normal: multiplied by the
//! geometric cosine |ω₁·N_g| of the path integral it is the shading
//! integrand f_s |ω₁·N_s|. It is zero where the geometric and the shading
//! normal disagree on whether the light is reflected or transmitted
//! (pbrt's rule), so no light leaks through a surface. In the code's
//! convention f(wo, wi), `wo` toward where the walk came from:
//!
//! | mode | light flows | f(wo, wi) |
//! |---|---|---|
//! | radiance (from a sensor) | wi → wo | f_s(wo, wi) · \|wi·N_s\| / \|wi·N_g\| |
//! | importance (from a light) | wo → wi | f_s*(wo, wi) · \|wo·N_s\| / \|wo·N_g\| |
//!
//! The importance form is the same function seen from the light (f_s* =
//! f_s for the reciprocal lobes, the adjoint of `dielectric` otherwise),
//! so eye and light subpaths, and both ends of a connection, evaluate one
//! integrand: bdpt, path and light tracing estimate the same integral.
//! Divided by the radiance form's cosine ratio, the importance form is
//! Veach's correction |ωo·N_s||ωi·N_g| / (|ωo·N_g||ωi·N_s|) (eq. 5.20).
//! Densities are those of the lobes in the shading frame, whatever the
//! mode. Where N_s = N_g the factor is 1 (and such points are never given
//! a shading normal: `crate::geometry::attributes`).

use super::{Bsdf, BsdfSample, PairEval, TransportMode};
use glam::DVec3;

/// The factor turning the shading-frame BSDF at directions `wo`, `wi`
/// into the path integral's (module documentation), or `None` where the
/// geometric normal `ng` and the shading normal `ns` disagree on
/// reflection versus transmission (or a direction grazes the surface).
#[inline]
pub fn factor(ng: DVec3, ns: DVec3, wo: DVec3, wi: DVec3, mode: TransportMode) -> Option<f64> {
    let (go, gi) = (wo.dot(ng), wi.dot(ng));
    let (so, si) = (wo.dot(ns), wi.dot(ns));
    let g = go * gi;
    if g == 0.0 || (g > 0.0) != (so * si > 0.0) {
        return None;
    }
    Some(match mode {
        TransportMode::Radiance => si.abs() / gi.abs(),
        TransportMode::Importance => so.abs() / go.abs(),
    })
}

/// A sample of `bsdf` in the frame of `ns`, its value in the path
/// integral's convention (its density unchanged); `None` if the lobe
/// fails or the sampled direction is on the wrong side of the geometry.
/// Out of line, so that the code of surfaces without shading normals
/// stays as it was.
#[inline(never)]
pub fn sample(
    bsdf: &Bsdf,
    ng: DVec3,
    ns: DVec3,
    wo: DVec3,
    u: [f64; 2],
    mode: TransportMode,
) -> Option<BsdfSample> {
    let mut s = bsdf.sample(ns, wo, u, mode)?;
    s.f *= factor(ng, ns, wo, s.wi, mode)?;
    Some(s)
}

/// [`Bsdf::eval_pair`] in the frame of `ns`, the value in the path
/// integral's convention for `mode` (out of line, like [`sample`]).
#[inline(never)]
pub fn eval_pair(
    bsdf: &Bsdf,
    ng: DVec3,
    ns: DVec3,
    wo: DVec3,
    wi: DVec3,
    mode: TransportMode,
) -> PairEval {
    let e = bsdf.eval_pair(ns, wo, wi);
    match factor(ng, ns, wo, wi, mode) {
        Some(k) if e.f != 0.0 => PairEval { f: e.f * k, ..e },
        _ => PairEval::default(),
    }
}

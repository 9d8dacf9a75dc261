//! Lambertian reflection: f = ρ/π on the side the light arrives on.

use super::{cosine_on_side, BsdfSample, PairEval};
use crate::math::warp::cosine_hemisphere_pdf;
use glam::DVec3;
use std::f64::consts::FRAC_1_PI;

/// Lambertian reflector with hemispherical reflectance `reflectance` ∈ [0, 1].
/// It scatters on both sides (docs/formats.md, "Scene files") and
/// transmits nothing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diffuse {
    /// Hemispherical reflectance ρ (albedo), dimensionless.
    pub reflectance: f64,
}

impl Diffuse {
    /// f(wo, wi) = ρ/π when both directions are on the same side, else 0.
    #[inline]
    pub fn eval(&self, n: DVec3, wo: DVec3, wi: DVec3) -> f64 {
        if wo.dot(n) * wi.dot(n) > 0.0 {
            self.reflectance * FRAC_1_PI
        } else {
            0.0
        }
    }

    /// Cosine-weighted sampling on `wo`'s side: the weight f·cos/pdf is
    /// exactly ρ. f, the density and the reverse density come from the two
    /// cosines at once (the values of [`Diffuse::eval_pair`]).
    #[inline]
    pub fn sample(&self, n: DVec3, wo: DVec3, u: [f64; 2]) -> Option<BsdfSample> {
        if self.reflectance == 0.0 || wo.dot(n) == 0.0 {
            return None;
        }
        let wi = cosine_on_side(n, wo, u);
        let e = self.eval_pair(n, wo, wi);
        (e.pdf > 0.0).then_some(BsdfSample {
            wi,
            f: e.f,
            pdf: e.pdf,
            pdf_rev: e.pdf_rev,
            delta: false,
        })
    }

    /// [`Diffuse::eval`] and [`Diffuse::pdf`] both ways from two dot
    /// products (the same expressions, so the same values).
    #[inline]
    pub fn eval_pair(&self, n: DVec3, wo: DVec3, wi: DVec3) -> PairEval {
        let (co, ci) = (wo.dot(n), wi.dot(n));
        if co * ci > 0.0 {
            PairEval {
                f: self.reflectance * FRAC_1_PI,
                pdf: cosine_hemisphere_pdf(ci.abs()),
                pdf_rev: cosine_hemisphere_pdf(co.abs()),
            }
        } else {
            PairEval::default()
        }
    }

    #[inline]
    pub fn pdf(&self, n: DVec3, wo: DVec3, wi: DVec3) -> f64 {
        let (co, ci) = (wo.dot(n), wi.dot(n));
        if co * ci > 0.0 {
            cosine_hemisphere_pdf(ci.abs())
        } else {
            0.0
        }
    }
}

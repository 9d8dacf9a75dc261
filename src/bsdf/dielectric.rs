//! A smooth dielectric interface: Fresnel reflection and refraction, both
//! delta lobes, with the adjoint done right (docs/theory.md §2).
//!
//! # Sides
//!
//! The shape's front side (its front normal `n`) is the outside, index 1;
//! the back side is the inside, index `ior` (docs/materials.md, "dielectric"). Which
//! side a direction is on is decided by the sign of its dot product with
//! `n`, nothing else: a glass body is made of shapes whose fronts face out.
//!
//! # The transport-mode factor at a refraction
//!
//! Notation: `wo` is the direction the walk arrived from (toward the
//! previous vertex), `wi` the sampled direction; η_o is the index on `wo`'s
//! side, η_i on `wi`'s side. In radiance mode (walks from sensors) light
//! flows from `wi` to `wo`; in importance mode (walks from lights) light
//! flows from `wo` to `wi`.
//!
//! Radiance: at a smooth interface, the flux dΦ = L cos θ dω dA crossing it
//! is conserved up to the transmittance T = 1 − R, while Snell's law
//! η_i sin θ_i = η_o sin θ_o gives η_i² cos θ_i dω_i = η_o² cos θ_o dω_o
//! (Veach 1997, §5.2; pbrt 3rd ed., §8.2.3). Hence radiance entering a
//! medium is scaled by the square of the index ratio (Veach §5.2.1),
//!
//!   L_o = T · (η_o/η_i)² · L_i     (light from index η_i into index η_o),
//!
//! and the radiance-mode BSDF of refraction is (pbrt §8.2.3)
//!
//!   f(wo, wi) = (η_o/η_i)² · T · δ(wi − refract(wo)) / |cos θi|.
//!
//! Importance: the adjoint BSDF is f*(wo, wi) = f(wi, wo) (Veach §3.7.6;
//! pbrt 3rd ed., §16.1, "non-symmetric scattering").
//! Swapping the arguments swaps η_o ↔ η_i, and rewriting the delta function
//! of `wo` as one of `wi` brings the Jacobian dω_i/dω_o =
//! η_o² cos θ_o/(η_i² cos θ_i), which cancels the index ratio exactly:
//!
//!   f*(wo, wi) = T · δ(wi − refract(wo)) / |cos θi|      (Veach §5.2.2).
//!
//! So a walk from a sensor (radiance mode) multiplies its throughput by
//! T·(η_o/η_i)² when it refracts, a walk from a light (importance mode) by
//! T alone. With the index-ratio factor in importance mode, light tracing
//! behind glass would be wrong by a factor η² (tested in
//! `scenes/analytic/glass_block.json`). Reflection has no such factor.
//!
//! # Sampling
//!
//! Reflection is chosen with probability R (the unpolarised Fresnel
//! reflectance, `fresnel::dielectric`), refraction with T = 1 − R; past the
//! critical angle R = 1 (total internal reflection). Sampled weights
//! f·|cos θi|/pdf are 1 for reflection and 1 or (η_o/η_i)² for refraction.

use super::fresnel;
use super::mirror::reflect;
use super::{BsdfSample, TransportMode};
use glam::DVec3;

/// A smooth interface between index 1 (front side) and `ior` (back side).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dielectric {
    /// Index of refraction of the back side (inside) relative to the front
    /// side (outside, index 1); dimensionless, finite, > 0.
    pub ior: f64,
}

/// The refraction of unit `wo` through the interface with unit normal `n`
/// (either side), for relative index `eta` = η_o/η_t (index on `wo`'s side
/// over the far side) and the transmitted cosine `cos_t` > 0. The result
/// lies on the far side (pbrt 3rd ed., §8.2.3).
#[inline]
pub fn refract(wo: DVec3, n: DVec3, eta: f64, cos_t: f64) -> DVec3 {
    let n_o = if wo.dot(n) >= 0.0 { n } else { -n };
    let cos_o = wo.dot(n_o);
    (-eta * wo + (eta * cos_o - cos_t) * n_o).normalize()
}

impl Dielectric {
    /// (η_o, η_t): the index on `wo`'s side and on the far side.
    #[inline]
    pub fn indices(&self, n: DVec3, wo: DVec3) -> (f64, f64) {
        if wo.dot(n) >= 0.0 {
            (1.0, self.ior)
        } else {
            (self.ior, 1.0)
        }
    }

    /// Fresnel reflectance R for a walk arriving from `wo` (dimensionless).
    #[inline]
    pub fn reflectance(&self, n: DVec3, wo: DVec3) -> f64 {
        let (eta_o, eta_t) = self.indices(n, wo);
        fresnel::dielectric(wo.dot(n).abs(), eta_t / eta_o)
    }

    /// The transport-mode factor of a refraction from `wo`'s side (η_o) to
    /// the far side (η_t): (η_o/η_t)² in radiance mode, 1 in importance
    /// mode (module docs).
    #[inline]
    pub fn refraction_factor(eta_o: f64, eta_t: f64, mode: TransportMode) -> f64 {
        match mode {
            TransportMode::Radiance => (eta_o / eta_t) * (eta_o / eta_t),
            TransportMode::Importance => 1.0,
        }
    }

    /// Choose reflection (probability R) or refraction (T = 1 − R) with
    /// `u[0]`. `pdf` is that discrete probability and `f` = weight/|cos θi|
    /// with weight R or T·factor, so f·|cos θi|/pdf is 1 or the factor.
    pub fn sample(
        &self,
        n: DVec3,
        wo: DVec3,
        u: [f64; 2],
        mode: TransportMode,
    ) -> Option<BsdfSample> {
        let cos_o = wo.dot(n);
        if cos_o == 0.0 {
            return None;
        }
        let (eta_o, eta_t) = self.indices(n, wo);
        let r = fresnel::dielectric(cos_o.abs(), eta_t / eta_o);
        let transmitted = fresnel::cos_transmitted(cos_o.abs(), eta_t / eta_o);
        match transmitted {
            Some(cos_t) if u[0] >= r => {
                let t = 1.0 - r;
                let wi = refract(wo, n, eta_o / eta_t, cos_t);
                let cos_i = wi.dot(n).abs();
                if cos_i == 0.0 || t <= 0.0 {
                    return None;
                }
                Some(BsdfSample {
                    wi,
                    f: t * Self::refraction_factor(eta_o, eta_t, mode) / cos_i,
                    pdf: t,
                    pdf_rev: 0.0,
                    delta: true,
                })
            }
            _ => Some(BsdfSample {
                wi: reflect(wo, n),
                f: r / cos_o.abs(),
                pdf: r,
                pdf_rev: 0.0,
                delta: true,
            }),
        }
    }
}

//! A rough conductor: GGX microfacet reflection with Schlick's Fresnel, on
//! both sides of the surface; roughness 0 is a smooth (delta) conductor.
//!
//! # Parameters
//!
//! * `roughness` r ∈ [0, 1] (dimensionless, perceptual): the GGX width is
//!   **α = r²**, as in glTF 2.0 (`roughnessFactor`), Disney/Burley 2012 and
//!   Mitsuba 3's `principled`. r = 0 is not rejected: it is the smooth
//!   limit, an ideal specular reflection weighted by the same Fresnel term
//!   (a delta lobe, like `mirror`). Any r > 0 is the microfacet model
//!   itself, evaluated stably down to tiny α (connections to a very sharp
//!   lobe are exact but noisy).
//! * `reflectance` F0 ∈ [0, 1]: the reflectance at normal incidence, with
//!   Schlick's F(θ_d) = F0 + (1 − F0)(1 − cos θ_d)⁵, θ_d the angle between
//!   the incident direction and the microfacet normal.
//!
//! # Model
//!
//!   f(ωo, ωi) = F(ωo·m) D(m) G₂(ωo, ωi) / (4 |cos θo| |cos θi|),
//!   m = normalize(ωo + ωi)
//!
//! (Walter et al. 2007), with ωo and ωi on the same side of the surface;
//! the side ωo is on plays the role of the "upper" side, so the surface
//! reflects identically from both sides. f is symmetric in ωo, ωi (pure
//! reflection), so it is the same in both transport modes. Only single
//! scattering between microfacets is modelled: with F0 = 1 the albedo
//! ∫ f cos θi dωi is below 1 by the multiple-scattering loss: at normal
//! incidence 0.0001 for r = 0.1, 0.009 for r = 0.3, 0.18 for r = 0.6 and
//! 0.69 for r = 1 (α = 1, where half the microfacets reflect into the
//! surface); see `docs/materials.md` and `tests/suite/bsdf.rs`.
//!
//! Sampling draws a visible normal (Heitz 2018) and reflects ωo about it;
//! the density is G₁(ωo) D(m) / (4 |cos θo|), exact. Reflected directions
//! that fall below the surface are rejected (the sample fails), so the
//! density integrates to the visible fraction, ≤ 1.

use super::fresnel::schlick;
use super::ggx::Ggx;
use super::mirror::reflect;
use super::BsdfSample;
use crate::math::frame::Frame;
use glam::DVec3;

/// A GGX conductor (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conductor {
    /// Perceptual roughness r ∈ [0, 1], dimensionless; α = r².
    pub roughness: f64,
    /// Normal-incidence reflectance F0 ∈ [0, 1], dimensionless.
    pub reflectance: f64,
}

impl Conductor {
    /// The GGX width α = roughness² (dimensionless).
    #[inline]
    pub fn alpha(&self) -> f64 {
        self.roughness * self.roughness
    }

    /// Whether this is the smooth (delta) limit, roughness 0.
    #[inline]
    pub fn is_smooth(&self) -> bool {
        self.alpha() == 0.0
    }

    /// The local frame on `wo`'s side of the surface.
    #[inline]
    fn frame(n: DVec3, wo: DVec3) -> Frame {
        Frame::new(if wo.dot(n) >= 0.0 { n } else { -n })
    }

    /// f(wo, wi) [sr⁻¹]; 0 for the smooth conductor (a delta) and for
    /// directions on opposite sides.
    pub fn eval(&self, n: DVec3, wo: DVec3, wi: DVec3) -> f64 {
        if self.is_smooth() {
            return 0.0;
        }
        let fr = Self::frame(n, wo);
        let (o, i) = (fr.to_local(wo), fr.to_local(wi));
        if o.z <= 0.0 || i.z <= 0.0 {
            return 0.0;
        }
        let h = o + i;
        let m = h.normalize();
        let ggx = Ggx {
            alpha: self.alpha(),
        };
        let f = schlick(self.reflectance, o.dot(m));
        f * ggx.d(m) * ggx.g2(o, i) / (4.0 * o.z * i.z)
    }

    /// Solid-angle density [sr⁻¹] of [`Conductor::sample`]; 0 for the
    /// smooth conductor.
    pub fn pdf(&self, n: DVec3, wo: DVec3, wi: DVec3) -> f64 {
        if self.is_smooth() {
            return 0.0;
        }
        let fr = Self::frame(n, wo);
        Ggx {
            alpha: self.alpha(),
        }
        .pdf_reflected(fr.to_local(wo), fr.to_local(wi))
    }

    /// Sample wi: the mirror direction weighted by F(θo) for the smooth
    /// conductor (pdf 1, discrete), else a visible GGX normal reflected.
    pub fn sample(&self, n: DVec3, wo: DVec3, u: [f64; 2]) -> Option<BsdfSample> {
        let cos_o = wo.dot(n);
        if cos_o == 0.0 {
            return None;
        }
        if self.is_smooth() {
            let f = schlick(self.reflectance, cos_o.abs());
            return Some(BsdfSample {
                wi: reflect(wo, n),
                f: f / cos_o.abs(),
                pdf: 1.0,
                pdf_rev: 0.0,
                delta: true,
            });
        }
        let fr = Self::frame(n, wo);
        let o = fr.to_local(wo);
        let ggx = Ggx {
            alpha: self.alpha(),
        };
        let m = ggx.sample_visible_normal(o, u);
        let i = reflect(o, m);
        if i.z <= 0.0 || o.dot(m) <= 0.0 {
            return None;
        }
        let wi = fr.to_world(i);
        let pdf = self.pdf(n, wo, wi);
        let f = self.eval(n, wo, wi);
        (pdf > 0.0 && f > 0.0).then(|| BsdfSample {
            wi,
            f,
            pdf,
            pdf_rev: self.pdf(n, wi, wo),
            delta: false,
        })
    }
}

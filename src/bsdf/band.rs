//! What a BSDF's value in one wavelength band is, relative to its value in
//! the scene that paths are sampled in (docs/physics.md, "Spectra": paths
//! shared by the bands).
//!
//! Every material's only spectral parameter is its `reflectance` (a
//! dielectric has none: its `ior` is one number), and f is linear or
//! affine in it: ρ/π (diffuse), ρ δ (mirror), Schlick's
//! F(F0, cos θ_d) = F0 + (1 − F0)(1 − cos θ_d)⁵ times the GGX shape
//! (conductor, smooth or rough). So band b's f at a pair of directions is
//! the sampling scene's f times [`Bsdf::band_ratio`], and a path's band
//! throughput is its sampled throughput times the product of these ratios
//! over its vertices, delta lobes included.

use super::fresnel::schlick;
use super::Bsdf;
use glam::DVec3;

impl Bsdf {
    /// The reflectance the material has per band (dimensionless), `None`
    /// for a dielectric, which is the same in every band.
    pub fn reflectance(&self) -> Option<f64> {
        match self {
            Bsdf::Diffuse(d) => Some(d.reflectance),
            Bsdf::Mirror(m) => Some(m.reflectance),
            Bsdf::Conductor(c) => Some(c.reflectance),
            Bsdf::Dielectric(_) => None,
        }
    }

    /// The same material with reflectance `r` (a dielectric unchanged).
    pub fn with_reflectance(&self, r: f64) -> Bsdf {
        let mut out = *self;
        match &mut out {
            Bsdf::Diffuse(d) => d.reflectance = r,
            Bsdf::Mirror(m) => m.reflectance = r,
            Bsdf::Conductor(c) => c.reflectance = r,
            Bsdf::Dielectric(_) => {}
        }
        out
    }

    /// f_r(wo, wi) / f(wo, wi), where f_r is this material with
    /// reflectance `r` ([`Bsdf::with_reflectance`]): for a delta lobe the
    /// ratio of the lobe weights. `wo` and `wi` are unit directions away
    /// from the surface; only a conductor's ratio depends on them, through
    /// cos θ_d = wo · h with h the half vector (for the smooth conductor
    /// h = ±n, so cos θ_d = |cos θ_o|, the angle [`super::conductor`]'s
    /// delta lobe weighs by). 0 where this material's f is 0.
    #[inline]
    pub fn band_ratio(&self, r: f64, wo: DVec3, wi: DVec3) -> f64 {
        let ratio = |own: f64, other: f64| if own > 0.0 { other / own } else { 0.0 };
        match self {
            Bsdf::Diffuse(d) => ratio(d.reflectance, r),
            Bsdf::Mirror(m) => ratio(m.reflectance, r),
            Bsdf::Dielectric(_) => 1.0,
            Bsdf::Conductor(c) => {
                let h = (wo + wi).normalize_or_zero();
                let cos_d = wo.dot(h).abs();
                ratio(schlick(c.reflectance, cos_d), schlick(r, cos_d))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bsdf::{conductor::Conductor, diffuse::Diffuse, mirror::Mirror, TransportMode};

    /// The ratio is f with the other reflectance over f, at rough pairs
    /// of directions and for the delta lobes' sampled weights.
    #[test]
    fn band_ratio_is_the_ratio_of_the_values() {
        let n = DVec3::Z;
        let wo = DVec3::new(0.3, -0.2, 0.9).normalize();
        let wi = DVec3::new(-0.5, 0.1, 0.6).normalize();
        let mode = TransportMode::Radiance;
        for (b, r) in [
            (Bsdf::Diffuse(Diffuse { reflectance: 0.4 }), 0.9),
            (
                Bsdf::Conductor(Conductor {
                    roughness: 0.5,
                    reflectance: 0.3,
                }),
                0.8,
            ),
        ] {
            let own = b.eval(n, wo, wi, mode);
            let other = b.with_reflectance(r).eval(n, wo, wi, mode);
            assert!(own > 0.0);
            let want = other / own;
            let got = b.band_ratio(r, wo, wi);
            assert!((got - want).abs() <= 1e-12 * want, "{b:?}: {got} vs {want}");
        }
        for (b, r) in [
            (Bsdf::Mirror(Mirror { reflectance: 0.5 }), 0.2),
            (
                Bsdf::Conductor(Conductor {
                    roughness: 0.0,
                    reflectance: 0.6,
                }),
                0.1,
            ),
        ] {
            let s = b.sample(n, wo, [0.3, 0.7], mode).expect("sample");
            let t = b
                .with_reflectance(r)
                .sample(n, wo, [0.3, 0.7], mode)
                .expect("sample");
            let want = t.f / s.f;
            let got = b.band_ratio(r, wo, s.wi);
            assert!((got - want).abs() <= 1e-12 * want, "{b:?}: {got} vs {want}");
        }
    }
}

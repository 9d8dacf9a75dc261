//! The isotropic GGX (Trowbridge–Reitz) microfacet distribution in a local
//! frame whose z axis is the macro-surface normal: its normal density D,
//! Smith masking Λ/G₁, the height-correlated G₂, and sampling of the
//! distribution of visible normals with its exact density.
//!
//! References: Walter et al. 2007, "Microfacet models for refraction
//! through rough surfaces" (EGSR), §5.2; Heitz 2014, "Understanding the
//! masking-shadowing function in microfacet-based BRDFs" (JCGT 3(2)), §5;
//! Heitz 2018, "Sampling the GGX distribution of visible normals" (JCGT
//! 7(4)), the sampling routine of its appendix.

use glam::DVec3;
use std::f64::consts::PI;

/// GGX with roughness parameter α > 0 (dimensionless; α = roughness² by the
/// glTF/Disney convention, see `conductor`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ggx {
    /// α, > 0.
    pub alpha: f64,
}

impl Ggx {
    /// Normal distribution D(m) [sr⁻¹] of the local unit microfacet normal
    /// `m` (z up): D = 1/(π α² cos⁴θ (1 + tan²θ/α²)²) (Walter et al.),
    /// written through tan²θ = (x² + y²)/z² so that it stays accurate for
    /// tiny α. Normalised: ∫ D(m) cos θ_m dω_m = 1.
    #[inline]
    pub fn d(&self, m: DVec3) -> f64 {
        if m.z <= 0.0 {
            return 0.0;
        }
        let a2 = self.alpha * self.alpha;
        let z2 = m.z * m.z;
        let tan2 = (m.x * m.x + m.y * m.y) / z2;
        let k = 1.0 + tan2 / a2;
        1.0 / (PI * a2 * z2 * z2 * k * k)
    }

    /// Smith's Λ(v) = (−1 + √(1 + α² tan²θ_v))/2 (Heitz 2014) for a
    /// local direction `v` with v.z > 0.
    #[inline]
    pub fn lambda(&self, v: DVec3) -> f64 {
        let z2 = v.z * v.z;
        if z2 == 0.0 {
            return f64::INFINITY;
        }
        let a2_tan2 = self.alpha * self.alpha * (v.x * v.x + v.y * v.y) / z2;
        // (√(1 + x) − 1)/2 = x / (2(√(1 + x) + 1)), free of cancellation.
        a2_tan2 / (2.0 * ((1.0 + a2_tan2).sqrt() + 1.0))
    }

    /// Smith masking G₁(v) = 1/(1 + Λ(v)) (Heitz 2014).
    #[inline]
    pub fn g1(&self, v: DVec3) -> f64 {
        1.0 / (1.0 + self.lambda(v))
    }

    /// Height-correlated masking-shadowing G₂ = 1/(1 + Λ(wo) + Λ(wi))
    /// (Heitz 2014); symmetric in its arguments.
    #[inline]
    pub fn g2(&self, wo: DVec3, wi: DVec3) -> f64 {
        1.0 / (1.0 + self.lambda(wo) + self.lambda(wi))
    }

    /// Sample a microfacet normal from the distribution of normals visible
    /// from local direction `v` (v.z > 0), D_v(m) = G₁(v) max(0, v·m) D(m)/v.z
    /// (Heitz 2018).
    pub fn sample_visible_normal(&self, v: DVec3, u: [f64; 2]) -> DVec3 {
        let a = self.alpha;
        // Stretch the view direction to the hemisphere configuration.
        let vh = DVec3::new(a * v.x, a * v.y, v.z).normalize();
        let lensq = vh.x * vh.x + vh.y * vh.y;
        let t1 = if lensq > 0.0 {
            DVec3::new(-vh.y, vh.x, 0.0) / lensq.sqrt()
        } else {
            DVec3::X
        };
        let t2 = vh.cross(t1);
        // A uniform point on the projected disk, warped to the visible half.
        let r = u[0].sqrt();
        let (sin, cos) = crate::math::trig::sin_cos_turns(u[1]);
        let p1 = r * cos;
        let mut p2 = r * sin;
        let s = 0.5 * (1.0 + vh.z);
        p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * p2;
        let nh = p1 * t1 + p2 * t2 + (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt() * vh;
        // Unstretch.
        DVec3::new(a * nh.x, a * nh.y, nh.z.max(0.0)).normalize()
    }

    /// Solid-angle density [sr⁻¹] of the reflected direction `wi` =
    /// reflect(`wo`, m) when m is drawn by [`Ggx::sample_visible_normal`]
    /// from `wo` (both local, z > 0): D_v(m)/(4 |wo·m|) = G₁(wo) D(m)/(4 wo.z)
    /// (Heitz 2018, with the reflection Jacobian 1/(4|wo·m|)).
    #[inline]
    pub fn pdf_reflected(&self, wo: DVec3, wi: DVec3) -> f64 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let h = wo + wi;
        if h.length_squared() == 0.0 {
            return 0.0;
        }
        let m = h.normalize();
        self.g1(wo) * self.d(m) / (4.0 * wo.z)
    }
}

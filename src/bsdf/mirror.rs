//! Ideal specular reflection (a delta lobe) on both sides of the surface.

use super::BsdfSample;
use glam::DVec3;

/// A perfect mirror with reflectance ρ ∈ [0, 1] (dimensionless), the same
/// for every angle and on both sides:
///
///   f(ωo, ωi) = ρ · δ(ωi − reflect(ωo)) / |cos θi|,   reflect(ω) = 2(ω·n)n − ω
///
/// (pbrt 3rd ed. §8.2.2 with F = ρ). Reflection preserves solid
/// angle and cosine, so the BSDF is symmetric and the same in both
/// transport modes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mirror {
    /// Reflectance ρ, dimensionless, in [0, 1].
    pub reflectance: f64,
}

/// The mirror direction of unit `w` about unit normal `n` (either side).
#[inline]
pub fn reflect(w: DVec3, n: DVec3) -> DVec3 {
    2.0 * w.dot(n) * n - w
}

impl Mirror {
    /// The one possible direction, chosen with probability 1: `pdf` = 1
    /// (discrete), `f` = ρ/|cos θi|, so the walk's weight f·|cos θi|/pdf is ρ.
    #[inline]
    pub fn sample(&self, n: DVec3, wo: DVec3) -> Option<BsdfSample> {
        let cos = wo.dot(n);
        if self.reflectance == 0.0 || cos == 0.0 {
            return None;
        }
        Some(BsdfSample {
            wi: reflect(wo, n),
            f: self.reflectance / cos.abs(),
            pdf: 1.0,
            pdf_rev: 0.0,
            delta: true,
        })
    }
}

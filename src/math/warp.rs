//! Warps from the unit square to directions, with their solid-angle densities.

use super::frame::Frame;
use super::trig::{sin_cos_reduced, sin_cos_turns};
use glam::{DVec2, DVec3};
use std::f64::consts::{FRAC_1_PI, FRAC_PI_4, PI};

/// Concentric map of the square to the unit disk (Shirley & Chiu 1997);
/// uniform by area.
///
/// The angle is φ = (π/4)·q in the wedges |a| > |b| and π/2 − (π/4)·q in
/// the others, with |q| ≤ 1, so its sine and cosine are the short kernel
/// polynomials of [`sin_cos_reduced`] (swapped in the second case) instead
/// of a libm `sincos` with its general range reduction.
pub fn concentric_disk(u: [f64; 2]) -> DVec2 {
    let a = 2.0 * u[0] - 1.0;
    let b = 2.0 * u[1] - 1.0;
    if a == 0.0 && b == 0.0 {
        return DVec2::ZERO;
    }
    if a.abs() > b.abs() {
        let (s, c) = sin_cos_reduced(FRAC_PI_4 * (b / a));
        DVec2::new(a * c, a * s)
    } else {
        // cos(π/2 − x) = sin x, sin(π/2 − x) = cos x.
        let (s, c) = sin_cos_reduced(FRAC_PI_4 * (a / b));
        DVec2::new(b * s, b * c)
    }
}

/// Cosine-weighted direction on the hemisphere around `n` (Malley's method).
/// Density: cos θ / π per steradian.
pub fn cosine_hemisphere(n: DVec3, u: [f64; 2]) -> DVec3 {
    let d = concentric_disk(u);
    let z = (1.0 - d.length_squared()).max(0.0).sqrt();
    Frame::new(n).to_world(DVec3::new(d.x, d.y, z))
}

/// Density of [`cosine_hemisphere`] for a direction with cos θ = `cos_theta`.
#[inline]
pub fn cosine_hemisphere_pdf(cos_theta: f64) -> f64 {
    if cos_theta > 0.0 {
        cos_theta * FRAC_1_PI
    } else {
        0.0
    }
}

/// Uniform direction on the unit sphere (Archimedes: z uniform, azimuth
/// uniform). Density 1/(4π) per steradian.
pub fn uniform_sphere(u: [f64; 2]) -> DVec3 {
    let z = 1.0 - 2.0 * u[0];
    let r = (1.0 - z * z).max(0.0).sqrt();
    let (s, c) = sin_cos_turns(u[1]);
    DVec3::new(r * c, r * s, z)
}

/// Density of [`uniform_sphere`] [sr⁻¹].
pub const UNIFORM_SPHERE_PDF: f64 = 0.25 * FRAC_1_PI;

/// Solid angle of a cone of half-angle with cosine `cos_alpha` [sr]:
/// 2π(1 − cos α), computed without cancellation for small α.
pub fn cone_solid_angle(half_angle: f64) -> f64 {
    // 1 − cos α = 2 sin²(α/2)
    let s = (0.5 * half_angle).sin();
    4.0 * PI * s * s
}

/// Uniform direction in the cone of half-angle `half_angle` [rad] around
/// unit `axis`. Density 1/Ω with Ω = [`cone_solid_angle`].
pub fn uniform_cone(axis: DVec3, half_angle: f64, u: [f64; 2]) -> DVec3 {
    // 1 − cos θ uniform in [0, 1 − cos α], written via sin² for small angles.
    let s = (0.5 * half_angle).sin();
    let one_minus_cos = u[0] * 2.0 * s * s;
    let cos_t = 1.0 - one_minus_cos;
    let sin_t = (one_minus_cos * (2.0 - one_minus_cos)).max(0.0).sqrt();
    let (s, c) = sin_cos_turns(u[1]);
    Frame::new(axis).to_world(DVec3::new(sin_t * c, sin_t * s, cos_t))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::rng::Rng;

    #[test]
    fn warps_stay_in_their_domains() {
        let mut rng = Rng::from_key(&[7]);
        let n = DVec3::new(0.2, 0.3, -0.9).normalize();
        let mut mean_cos = 0.0;
        let m = 100_000;
        for _ in 0..m {
            let w = cosine_hemisphere(n, rng.uniform2());
            assert!((w.length() - 1.0).abs() < 1e-12 && w.dot(n) >= 0.0);
            mean_cos += w.dot(n);
            let c = uniform_cone(n, 0.1, rng.uniform2());
            assert!(c.dot(n) >= 0.1f64.cos() - 1e-12);
        }
        // E[cos θ] under cos θ/π is 2/3.
        mean_cos /= m as f64;
        assert!((mean_cos - 2.0 / 3.0).abs() < 4e-3);
        assert!((cone_solid_angle(PI / 2.0) - 2.0 * PI).abs() < 1e-12);
    }

    #[test]
    fn polynomial_warps_match_the_trigonometric_formulas() {
        // The maps as written with libm's sin and cos (Shirley & Chiu 1997;
        // φ = 2πu for the azimuth) on a dense grid, including the wedge
        // boundaries |a| = |b| and the edges of the square.
        let n = 1000;
        let mut worst = 0.0f64;
        for i in 0..=n {
            for j in 0..=n {
                let u = [i as f64 / n as f64, j as f64 / n as f64];
                let (a, b) = (2.0 * u[0] - 1.0, 2.0 * u[1] - 1.0);
                let d = concentric_disk(u);
                if a != 0.0 || b != 0.0 {
                    let (r, phi) = if a.abs() > b.abs() {
                        (a, (PI / 4.0) * (b / a))
                    } else {
                        (b, PI / 2.0 - (PI / 4.0) * (a / b))
                    };
                    let e = DVec2::new(r * phi.cos(), r * phi.sin());
                    worst = worst.max((d - e).abs().max_element());
                } else {
                    assert_eq!(d, DVec2::ZERO);
                }
                let w = uniform_sphere(u);
                let (z, phi) = (1.0 - 2.0 * u[0], 2.0 * PI * u[1]);
                let r = (1.0 - z * z).max(0.0).sqrt();
                let e = DVec3::new(r * phi.cos(), r * phi.sin(), z);
                worst = worst.max((w - e).abs().max_element());
            }
        }
        // Both sides round (the reference's angle by up to 7·10⁻¹⁶).
        assert!(worst <= 2e-15, "{worst:e}");
    }
}

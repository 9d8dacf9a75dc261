//! The exact film irradiance behind an ideal thin lens (docs/cameras.md),
//! shared by the camera tests.

use std::f64::consts::PI;

/// Irradiance [W m⁻²] at the film point (px, py) [m, from the optical
/// axis] behind a disk aperture of radius `a` at film distance `d`, under
/// uniform radiance L = 1: ∫_disk d² / (|p − l|² + d²)² dA_l, by the
/// midpoint rule in polar coordinates (200 × 256 cells).
pub fn film_irradiance(a: f64, d: f64, px: f64, py: f64) -> f64 {
    let (nr, nphi) = (200, 256);
    let mut sum = 0.0;
    for i in 0..nr {
        let r = (i as f64 + 0.5) / nr as f64 * a;
        for k in 0..nphi {
            let phi = (k as f64 + 0.5) / nphi as f64 * 2.0 * PI;
            let (dx, dy) = (px - r * phi.cos(), py - r * phi.sin());
            let q = dx * dx + dy * dy + d * d;
            sum += d * d / (q * q) * r;
        }
    }
    sum * (a / nr as f64) * (2.0 * PI / nphi as f64)
}

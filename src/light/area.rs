//! Lambertian area emission from a scene shape.

use crate::endpoint::{emits_toward, DirSample, EndpointPoint};
use crate::geometry::Geometry;
use crate::math::distribution::Discrete;
use crate::math::warp;
use glam::DVec3;
use std::f64::consts::PI;

/// A scene shape emitting constant radiance from its front (or both sides).
#[derive(Clone, Debug)]
pub struct AreaLight {
    /// Index of the emitting scene shape.
    pub shape: u32,
    /// Radiance L_e [W m⁻² sr⁻¹].
    pub radiance: f64,
    /// Emits from both sides.
    pub two_sided: bool,
    /// The shape's primitives (a contiguous range of the scene's prims).
    pub first_prim: u32,
    /// Choice of primitive by area.
    pub prim_dist: Discrete,
    /// Total area [m²].
    pub area: f64,
}

impl AreaLight {
    /// Φ = π L A per emitting side [W].
    pub fn power(&self) -> f64 {
        let sides = if self.two_sided { 2.0 } else { 1.0 };
        PI * self.radiance * self.area * sides
    }

    /// L_e leaving the point toward `w`.
    #[inline]
    pub fn radiance_toward(&self, n: DVec3, w: DVec3) -> f64 {
        if emits_toward(n, w, self.two_sided) {
            self.radiance
        } else {
            0.0
        }
    }

    /// Uniform point by area over the whole shape (density 1/A).
    pub fn sample_point(&self, geometry: &Geometry, u_prim: f64, u: [f64; 2]) -> EndpointPoint {
        let (i, _, _) = self.prim_dist.sample(u_prim);
        let prim = self.first_prim + i as u32;
        let (p, n) = geometry.sample_prim(prim, u);
        EndpointPoint {
            p,
            n: Some(n),
            prim: Some(prim),
            pdf: 1.0 / self.area,
        }
    }

    /// Cosine-weighted emission direction (split between sides if two-sided).
    pub fn sample_dir(&self, at: &EndpointPoint, u: [f64; 2]) -> Option<DirSample> {
        let n = at.n?;
        let (side, u0, side_p) = if self.two_sided {
            if u[0] < 0.5 {
                (n, 2.0 * u[0], 0.5)
            } else {
                (-n, 2.0 * u[0] - 1.0, 0.5)
            }
        } else {
            (n, u[0], 1.0)
        };
        let w = warp::cosine_hemisphere(side, [u0.min(1.0 - f64::EPSILON), u[1]]);
        let pdf = side_p * warp::cosine_hemisphere_pdf(w.dot(side));
        (pdf > 0.0).then_some(DirSample {
            w,
            pdf,
            value: self.radiance,
        })
    }

    /// Density of [`AreaLight::sample_dir`] [sr⁻¹].
    pub fn pdf_dir(&self, at: &EndpointPoint, w: DVec3) -> f64 {
        let Some(n) = at.n else { return 0.0 };
        let c = n.dot(w);
        if self.two_sided {
            0.5 * warp::cosine_hemisphere_pdf(c.abs())
        } else {
            warp::cosine_hemisphere_pdf(c)
        }
    }
}

//! Lambertian area emission from a scene shape, constant or varying over
//! it (a glTF `emissiveTexture` looked up at the point's texture
//! coordinates, a cut-out that emits nothing where it is cut away).
//!
//! Points are sampled uniformly by area over the whole shape, cut-away
//! parts included, where the radiance is 0: the density 1/A is the same
//! for light subpaths, next-event estimation and the eye subpaths that
//! find the light (which only ever find it where it exists), so the
//! estimate stays unbiased and MIS consistent; a sample in a hole is
//! wasted, not wrong (docs/gltf.md, "Cut-outs").

use crate::endpoint::{emits_toward, DirSample, EndpointPoint};
use crate::geometry::Geometry;
use crate::math::distribution::Discrete;
use crate::math::warp;
use crate::texture::Texture;
use glam::DVec3;
use std::f64::consts::PI;
use std::sync::Arc;

/// How an area light's radiance varies over its shape.
#[derive(Clone, Debug)]
pub struct Varying {
    /// L_e [W m⁻² sr⁻¹] in channel 0 of a texture looked up with the
    /// texture coordinate set `.1`; `None`: the light's constant radiance.
    pub texture: Option<(Arc<Texture>, u32)>,
    /// The shape has a cut-out: no emission where it is cut away.
    pub cut_out: bool,
}

/// A scene shape emitting Lambertian radiance from its front (or both
/// sides), constant or varying over it.
#[derive(Clone, Debug)]
pub struct AreaLight {
    /// Index of the emitting scene shape.
    pub shape: u32,
    /// Radiance L_e [W m⁻² sr⁻¹]; of a varying light, its mean over the
    /// texture, which only its power (the light's selection weight) uses.
    pub radiance: f64,
    /// How the radiance varies over the shape; `None`: constant.
    pub varying: Option<Box<Varying>>,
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

    /// L_e leaving the point `at` (with its front normal `n`) of `geometry`
    /// toward `w`.
    #[inline]
    pub fn radiance_toward(
        &self,
        geometry: &Geometry,
        at: &EndpointPoint,
        n: DVec3,
        w: DVec3,
    ) -> f64 {
        if emits_toward(n, w, self.two_sided) {
            self.radiance_at(geometry, at)
        } else {
            0.0
        }
    }

    /// L_e [W m⁻² sr⁻¹] at the point `at` of the shape (toward its
    /// emitting side): the constant radiance, or the texture's value
    /// there, and 0 where a cut-out removes the surface.
    #[inline]
    pub fn radiance_at(&self, geometry: &Geometry, at: &EndpointPoint) -> f64 {
        match &self.varying {
            None => self.radiance,
            Some(v) => self.varying_radiance_at(v, geometry, at),
        }
    }

    /// [`AreaLight::radiance_at`] of a varying light: kept out of line,
    /// so that constant lights pay one test.
    #[inline(never)]
    fn varying_radiance_at(&self, v: &Varying, geometry: &Geometry, at: &EndpointPoint) -> f64 {
        let Some(prim) = at.prim else {
            return self.radiance;
        };
        if v.cut_out && !geometry.opaque(prim, at.p) {
            return 0.0;
        }
        match &v.texture {
            Some((t, set)) => {
                let b = geometry.barycentric(prim, at.p);
                t.sample(geometry.uv(prim, b, *set))[0].max(0.0)
            }
            None => self.radiance,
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

    /// Cosine-weighted emission direction (split between sides if
    /// two-sided), its value the constant radiance ([`AreaLight::radiance_at`]
    /// gives a varying light's).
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

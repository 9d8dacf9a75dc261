//! Scattering functions.
//!
//! Directions `wo` and `wi` both point away from the surface; `n` is the
//! shape's front (geometric) normal. `f` is the BSDF value [sr⁻¹] without the
//! cosine factor. Transport mode matters only for refraction (docs/theory.md §2):
//! radiance mode is for paths traced from sensors, importance mode for paths
//! traced from lights. Reflection is self-adjoint; only the dielectric's
//! refraction differs between the modes (see `dielectric`).
//!
//! Delta lobes (mirror, dielectric, smooth conductor) are returned by
//! `sample` as `BsdfSample { delta: true, pdf: the discrete probability of
//! the lobe, f: lobe weight / |cos θi| }`, so the walk's weight f·|cos θi|/pdf
//! is the lobe's weight; `eval` and `pdf` are 0 for them (a delta cannot be
//! evaluated at a given pair of directions) and `is_delta` is true.
//!
//! A [`SurfaceBsdf`] is the BSDF at one surface point: its parameters
//! there (a textured material's, `crate::scene`) and, on a mesh with
//! vertex normals, the shading normal with the rule of [`shading`]
//! (docs/theory.md §11).

pub mod band;
pub mod conductor;
pub mod dielectric;
pub mod diffuse;
pub mod fresnel;
pub mod ggx;
pub mod mirror;
pub mod shading;

use crate::math::warp;
use glam::DVec3;

/// Which quantity a random walk carries (docs/theory.md §2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TransportMode {
    /// Walk from a sensor: carries radiance back toward the sensor.
    Radiance,
    /// Walk from a light: carries importance back toward the light.
    Importance,
}

/// A sampled scattering direction.
#[derive(Clone, Copy, Debug)]
pub struct BsdfSample {
    /// Sampled direction (unit, away from the surface).
    pub wi: DVec3,
    /// BSDF value f(wo, wi) [sr⁻¹] (for a delta lobe: its weight / |cos θi|).
    pub f: f64,
    /// Solid-angle density of `wi` [sr⁻¹] (for a delta lobe: the discrete
    /// probability of choosing it).
    pub pdf: f64,
    /// Solid-angle density of sampling `wo` given `wi` [sr⁻¹], the
    /// reverse density the walk's MIS needs ([`Bsdf::pdf`] with the
    /// directions swapped; 0 for a delta lobe).
    pub pdf_rev: f64,
    /// Whether the sample comes from a delta (specular) lobe.
    pub delta: bool,
}

/// A BSDF evaluated at one pair of directions, as a connection edge needs
/// it (Mitsuba 3's `eval_pdf`, extended to the reverse direction): the
/// value and both sampling densities from one set of dot products.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PairEval {
    /// f(wo, wi) [sr⁻¹].
    pub f: f64,
    /// Solid-angle density of sampling wi given wo [sr⁻¹].
    pub pdf: f64,
    /// Solid-angle density of sampling wo given wi [sr⁻¹] (the same pair
    /// seen from the other subpath; densities do not depend on the
    /// transport mode).
    pub pdf_rev: f64,
}

/// A material's BSDF.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bsdf {
    /// Lambertian reflection on both sides of the surface.
    Diffuse(diffuse::Diffuse),
    /// Ideal specular reflection on both sides (delta).
    Mirror(mirror::Mirror),
    /// Smooth dielectric interface: Fresnel reflection and refraction (delta).
    Dielectric(dielectric::Dielectric),
    /// GGX conductor with Schlick Fresnel, both sides (delta at roughness 0).
    Conductor(conductor::Conductor),
}

impl Bsdf {
    /// f(wo, wi) [sr⁻¹].
    #[inline]
    pub fn eval(&self, n: DVec3, wo: DVec3, wi: DVec3, _mode: TransportMode) -> f64 {
        match self {
            Bsdf::Diffuse(d) => d.eval(n, wo, wi),
            Bsdf::Mirror(_) | Bsdf::Dielectric(_) => 0.0,
            Bsdf::Conductor(c) => c.eval(n, wo, wi),
        }
    }

    /// Sample wi given wo.
    #[inline]
    pub fn sample(
        &self,
        n: DVec3,
        wo: DVec3,
        u: [f64; 2],
        mode: TransportMode,
    ) -> Option<BsdfSample> {
        match self {
            Bsdf::Diffuse(d) => d.sample(n, wo, u),
            Bsdf::Mirror(m) => m.sample(n, wo),
            Bsdf::Dielectric(d) => d.sample(n, wo, u, mode),
            Bsdf::Conductor(c) => c.sample(n, wo, u),
        }
    }

    /// Solid-angle density of sampling wi given wo [sr⁻¹].
    #[inline]
    pub fn pdf(&self, n: DVec3, wo: DVec3, wi: DVec3, _mode: TransportMode) -> f64 {
        match self {
            Bsdf::Diffuse(d) => d.pdf(n, wo, wi),
            Bsdf::Mirror(_) | Bsdf::Dielectric(_) => 0.0,
            Bsdf::Conductor(c) => c.pdf(n, wo, wi),
        }
    }

    /// f(wo, wi) and the densities of wi given wo and of wo given wi in
    /// one evaluation: the same values as [`Bsdf::eval`] and [`Bsdf::pdf`]
    /// both ways (a unit test checks it), for connections.
    #[inline]
    pub fn eval_pair(&self, n: DVec3, wo: DVec3, wi: DVec3) -> PairEval {
        match self {
            Bsdf::Diffuse(d) => d.eval_pair(n, wo, wi),
            Bsdf::Mirror(_) | Bsdf::Dielectric(_) => PairEval::default(),
            Bsdf::Conductor(c) => PairEval {
                f: c.eval(n, wo, wi),
                pdf: c.pdf(n, wo, wi),
                pdf_rev: c.pdf(n, wi, wo),
            },
        }
    }

    /// Whether every lobe is a delta distribution (such a vertex cannot be
    /// connected to: docs/theory.md §6).
    #[inline]
    pub fn is_delta(&self) -> bool {
        match self {
            Bsdf::Diffuse(_) => false,
            Bsdf::Mirror(_) | Bsdf::Dielectric(_) => true,
            Bsdf::Conductor(c) => c.is_smooth(),
        }
    }

    /// Whether the material scatters at all (a black surface ends walks).
    pub fn is_black(&self) -> bool {
        match self {
            Bsdf::Diffuse(d) => d.reflectance == 0.0,
            Bsdf::Mirror(m) => m.reflectance == 0.0,
            // Schlick's F is > 0 at grazing angles even for F0 = 0, and an
            // interface always reflects or transmits.
            Bsdf::Dielectric(_) | Bsdf::Conductor(_) => false,
        }
    }
}

/// Cosine-weighted sample on the side of `n` that `wo` is on.
#[inline]
pub(crate) fn cosine_on_side(n: DVec3, wo: DVec3, u: [f64; 2]) -> DVec3 {
    let side = if wo.dot(n) >= 0.0 { n } else { -n };
    warp::cosine_hemisphere(side, u)
}

/// The BSDF at one surface point: the lobes with their parameters there,
/// and the shading normal where it differs from the geometric one. Its
/// operations take the geometric front normal `ng`; without a shading
/// normal they are [`Bsdf`]'s own, unchanged (the same bits), with one
/// they follow [`shading`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceBsdf {
    /// The lobes and their parameters at the point.
    pub bsdf: Bsdf,
    /// Unit shading normal in the hemisphere of the geometric normal;
    /// `None` where it is the geometric normal.
    pub shading: Option<DVec3>,
}

impl SurfaceBsdf {
    /// A black surface (the placeholder of vertices that do not scatter).
    pub const BLACK: SurfaceBsdf = SurfaceBsdf {
        bsdf: Bsdf::Diffuse(diffuse::Diffuse { reflectance: 0.0 }),
        shading: None,
    };

    /// Sample wi given wo (see [`Bsdf::sample`]); `f` in the path
    /// integral's convention for `mode` ([`shading`]).
    #[inline]
    pub fn sample(
        &self,
        ng: DVec3,
        wo: DVec3,
        u: [f64; 2],
        mode: TransportMode,
    ) -> Option<BsdfSample> {
        match self.shading {
            None => self.bsdf.sample(ng, wo, u, mode),
            Some(ns) => shading::sample(&self.bsdf, ng, ns, wo, u, mode),
        }
    }

    /// f(wo, wi) for `mode` and both densities ([`Bsdf::eval_pair`]).
    #[inline]
    pub fn eval_pair(&self, ng: DVec3, wo: DVec3, wi: DVec3, mode: TransportMode) -> PairEval {
        match self.shading {
            None => self.bsdf.eval_pair(ng, wo, wi),
            Some(ns) => shading::eval_pair(&self.bsdf, ng, ns, wo, wi, mode),
        }
    }

    /// Solid-angle density of sampling wi given wo [sr⁻¹] (in the
    /// shading frame, whatever the mode).
    #[inline]
    pub fn pdf(&self, ng: DVec3, wo: DVec3, wi: DVec3, mode: TransportMode) -> f64 {
        self.bsdf.pdf(self.shading.unwrap_or(ng), wo, wi, mode)
    }

    /// Whether the material scatters at all here ([`Bsdf::is_black`]).
    #[inline]
    pub fn is_black(&self) -> bool {
        self.bsdf.is_black()
    }
}

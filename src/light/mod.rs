//! Lights: endpoints that emit radiance (docs/theory.md §1, §5).
//!
//! [`Lights`] offers the estimator what `crate::sensor::SensorGroup`
//! offers on the other side: choosing and placing an endpoint (a light
//! subpath's origin, [`Lights::sample_emission`], or a point toward a
//! scene point for s = 1, [`Lights::sample_toward`]), the emission toward
//! a direction ([`Lights::emitted`]) and the densities of given points and
//! directions. The estimator never looks at a light's type: a new light is
//! an arm of [`Light`] and of these operations.

pub mod area;
pub mod directional;
pub mod environment;
pub mod goniometric;
pub mod point;
mod sampling;
pub mod spot;

pub use sampling::{LightAt, LightPoint, LightUniforms};

use crate::endpoint::{DirSample, EndpointPoint};
use crate::geometry::Geometry;
use crate::math::distribution::Discrete;
use glam::DVec3;
use std::f64::consts::PI;

/// One light of the scene.
#[derive(Clone, Debug)]
pub enum Light {
    /// An emitting scene shape.
    Area(area::AreaLight),
    /// An isotropic point light.
    Point(point::PointLight),
    /// A point light emitting into a cone with a smooth falloff.
    Spot(spot::SpotLight),
    /// A point light whose intensity is a luminaire's photometric table.
    Goniometric(goniometric::GoniometricLight),
    /// A delta direction at infinity (sun-like).
    Directional(directional::DirectionalLight),
    /// A uniform environment at infinity.
    Environment(environment::Environment),
}

/// The scene's lights and the power-proportional selection among them.
#[derive(Clone, Debug)]
pub struct Lights {
    /// All lights.
    pub lights: Vec<Light>,
    /// Selection probability by emitted power.
    pub select: Option<Discrete>,
    /// Index of the environment light, if any: the light an escaped eye
    /// ray reaches.
    pub environment: Option<u32>,
    /// Centre of the scene's bounding sphere [m]: lights at infinity place
    /// the origins of their subpaths on a disk of this sphere.
    pub center: DVec3,
    /// Radius R of the scene's bounding sphere [m].
    pub radius: f64,
}

impl Lights {
    /// Build the selection distribution from each light's power [W]; the
    /// scene's bounding sphere (`center`, `radius` [m]) enters the power of
    /// lights at infinity and places their disks.
    pub fn new(lights: Vec<Light>, center: DVec3, radius: f64) -> Self {
        let powers: Vec<f64> = lights.iter().map(|l| l.power(radius)).collect();
        let select = Discrete::new(&powers);
        let environment = lights
            .iter()
            .position(|l| matches!(l, Light::Environment(_)))
            .map(|i| i as u32);
        Lights {
            lights,
            select,
            environment,
            center,
            radius,
        }
    }

    /// Probability of choosing light `i`.
    #[inline]
    pub fn pmf(&self, i: u32) -> f64 {
        self.select.as_ref().map_or(0.0, |d| d.pmf(i as usize))
    }

    /// Whether eye subpaths cannot hit light `l` (s = 0 is impossible for
    /// it): a delta position or a delta direction.
    #[inline]
    pub fn is_delta(&self, l: u32) -> bool {
        self.lights[l as usize].is_delta()
    }

    /// Radiance light `l` emits toward `w` [W m⁻² sr⁻¹] from its point
    /// `at` of `geometry` (a point or spot light's intensity [W sr⁻¹], a
    /// directional light's irradiance [W m⁻²]: the quantity its endpoint
    /// density is per, docs/theory.md §5).
    #[inline]
    pub fn emitted(&self, geometry: &Geometry, l: u32, at: &EndpointPoint, w: DVec3) -> f64 {
        match &self.lights[l as usize] {
            Light::Area(a) => at.n.map_or(0.0, |n| a.radiance_toward(geometry, at, n, w)),
            l @ (Light::Point(_) | Light::Spot(_) | Light::Goniometric(_)) => l.intensity_toward(w),
            Light::Directional(d) => d.irradiance,
            Light::Environment(e) => e.radiance,
        }
    }

    /// The origin density a point of light `l` found by an eye subpath
    /// would have had as a light subpath's origin: P(l) × position density
    /// (per m² on an area light, per sr for the environment's direction);
    /// 0 for delta lights, which cannot be found.
    #[inline]
    pub fn pdf_origin_found(&self, l: u32) -> f64 {
        let pmf = self.pmf(l);
        match &self.lights[l as usize] {
            Light::Area(a) => pmf / a.area,
            Light::Environment(_) => pmf * crate::math::warp::UNIFORM_SPHERE_PDF,
            Light::Point(_) | Light::Spot(_) | Light::Goniometric(_) | Light::Directional(_) => 0.0,
        }
    }

    /// Solid-angle density [sr⁻¹] of light `l` emitting toward `w` from
    /// its point `at` (see [`Light::pdf_dir`]).
    #[inline]
    pub fn pdf_dir(&self, l: u32, at: &EndpointPoint, w: DVec3) -> f64 {
        self.lights[l as usize].pdf_dir(at, w)
    }

    /// The density 1/(πR²) [m⁻²] of the disk on which lights at infinity
    /// place a subpath's origin (docs/theory.md §5).
    #[inline]
    pub fn disk_pdf(&self) -> f64 {
        let r = self.radius;
        1.0 / (PI * r * r)
    }
}

impl Light {
    /// Emitted power [W], used only to choose lights (the environment's is
    /// the flux it sends through the scene's bounding sphere, a directional
    /// light's the flux E πR² through the bounding disk).
    pub fn power(&self, scene_radius: f64) -> f64 {
        match self {
            Light::Area(a) => a.power(),
            Light::Point(p) => p.power(),
            Light::Spot(p) => p.power(),
            Light::Goniometric(g) => g.power(),
            Light::Directional(d) => d.power(scene_radius),
            Light::Environment(e) => e.power(scene_radius),
        }
    }

    /// The same light with its emission (radiance, intensity or
    /// irradiance) times `k` ≥ 0, and so its power: how the bands of a
    /// spectral scene differ, where paths are shared by the bands
    /// (`scene/bands.rs`). `None` for an area light whose radiance varies
    /// over it by a texture, which one factor cannot turn into another
    /// band's.
    pub fn scaled(&self, k: f64) -> Option<Light> {
        let mut out = self.clone();
        match &mut out {
            Light::Area(a) => {
                if a.varying.as_ref().is_some_and(|v| v.texture.is_some()) {
                    return None;
                }
                a.radiance *= k;
            }
            Light::Point(p) => p.intensity *= k,
            Light::Spot(p) => p.intensity *= k,
            Light::Goniometric(g) => g.scale(k),
            Light::Directional(d) => d.irradiance *= k,
            Light::Environment(e) => e.radiance *= k,
        }
        Some(out)
    }

    /// Whether the light cannot be hit (s = 0 is impossible for it): a
    /// delta position (point, spot, goniometric) or a delta direction
    /// (directional).
    pub fn is_delta(&self) -> bool {
        matches!(
            self,
            Light::Point(_) | Light::Spot(_) | Light::Goniometric(_) | Light::Directional(_)
        )
    }

    /// The intensity of a delta-position light (point, spot, goniometric)
    /// toward unit direction `w` [W sr⁻¹]; 0 for the other lights.
    #[inline]
    pub fn intensity_toward(&self, w: DVec3) -> f64 {
        match self {
            Light::Point(p) => p.intensity,
            Light::Spot(p) => p.intensity_toward(w),
            Light::Goniometric(g) => g.intensity_toward(w),
            _ => 0.0,
        }
    }

    /// The position of a delta-position light (point, spot, goniometric) [m].
    pub fn delta_position(&self) -> Option<DVec3> {
        match self {
            Light::Point(p) => Some(p.position),
            Light::Spot(p) => Some(p.position),
            Light::Goniometric(g) => Some(g.position),
            _ => None,
        }
    }

    /// The endpoint of a delta-position light: a free point with
    /// probability 1 (the origin of the scene for other lights).
    pub fn delta_point(&self) -> EndpointPoint {
        EndpointPoint {
            p: self.delta_position().unwrap_or_default(),
            n: None,
            prim: None,
            pdf: 1.0,
        }
    }

    /// Density of emitting toward `w` from `at` [sr⁻¹]. A directional
    /// light's first vertex is placed by its disk, not by a direction: its
    /// density is handled where vertices at infinity are (vertex.rs).
    pub fn pdf_dir(&self, at: &EndpointPoint, w: DVec3) -> f64 {
        match self {
            Light::Area(a) => a.pdf_dir(at, w),
            Light::Point(_) => point::PointLight::pdf_dir(),
            Light::Spot(p) => p.pdf_dir(w),
            Light::Goniometric(g) => g.pdf_dir(w),
            Light::Environment(_) => environment::Environment::pdf_dir(),
            Light::Directional(_) => 0.0,
        }
    }

    /// Sample an emission direction from `at`.
    pub fn sample_dir(&self, at: &EndpointPoint, u: [f64; 2]) -> Option<DirSample> {
        match self {
            Light::Area(a) => a.sample_dir(at, u),
            Light::Point(p) => Some(p.sample_dir(u)),
            Light::Spot(p) => Some(p.sample_dir(u)),
            Light::Goniometric(g) => Some(g.sample_dir(u)),
            Light::Environment(_) | Light::Directional(_) => None,
        }
    }
}

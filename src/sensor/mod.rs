//! Sensors: endpoints that emit importance W_e, grouped into measurement bins.
//!
//! A sensor group (a patch grid, a probe array, a meter, a camera) is
//! sampled like a film (docs/theory.md §8):
//! each iteration starts one eye subpath in every bin, and every density the
//! estimator sees is the group's *mixture* density, the equal mixture of its
//! bins' densities. Light-tracing connections (t = 1) sample the same
//! mixture. With N bins every contribution is then divided by N (see
//! `estimator`).
//!
//! Which bin a (point, direction) pair lands in is the sensor's business:
//! [`SensorGroup::importance_at`] returns the bin together with W_e. Probes
//! and patches keep the bin the point was sampled in or found in (the
//! `hint`: several probes may share one position), a camera computes its
//! pixel from the lens point and the direction (`thin_lens`).

pub mod meter;
pub mod patches;
pub mod probe;
pub mod response;
pub mod thin_lens;

use crate::endpoint::{DirSample, EndpointPoint};
use glam::DVec3;

/// The physical unit of a group's measurements.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unit {
    /// Irradiance [W m⁻²].
    Irradiance,
    /// Flux [W].
    Flux,
    /// Radiance [W m⁻² sr⁻¹].
    Radiance,
}

impl Unit {
    /// The unit string written to outputs.
    pub fn symbol(self) -> &'static str {
        match self {
            Unit::Irradiance => "W m^-2",
            Unit::Flux => "W",
            Unit::Radiance => "W m^-2 sr^-1",
        }
    }
}

/// The kinds of sensor.
#[derive(Clone, Debug)]
pub enum SensorKind {
    /// Patches on a surface (irradiance or flux).
    Patches(patches::Patches),
    /// Point probes (irradiance or fluence).
    Probe(probe::Probes),
    /// A radiance meter.
    Meter(meter::Meter),
    /// A thin-lens or pinhole camera: bins are pixels.
    Camera(thin_lens::ThinLens),
}

/// A sampled sensor point together with the bin it was sampled in.
#[derive(Clone, Copy, Debug)]
pub struct SensorPoint {
    /// The point, with the group's mixture density.
    pub point: EndpointPoint,
    /// Bin index: the bin chosen (patches, probes), the hint for
    /// [`SensorGroup::importance_at`]; a camera's pixel follows from the
    /// direction instead (0 here).
    pub bin: u32,
}

/// One sensor group: a named set of measurement bins.
#[derive(Clone, Debug)]
pub struct SensorGroup {
    /// Name from the sensor file.
    pub name: String,
    /// What it is.
    pub kind: SensorKind,
    /// Unit of its measurements.
    pub unit: Unit,
    /// Per bin (cameras; empty for the other sensors): whether the bin
    /// sees one emitter of uniform radiance over its whole footprint
    /// (`Scene::uniform_emitter_pixels`), where strategy (0, 2) alone
    /// weighs the two-vertex paths (docs/theory.md §6.2).
    pub uniform_emitter: Vec<bool>,
    /// In a scene whose bands share paths (`scene/bands.rs`): per channel
    /// of the group's response, its non-zero weights (band, w_b); the
    /// tally holds one set of bins per channel (channel-major). Empty
    /// otherwise: one set.
    pub mix: Vec<Vec<(u32, f64)>>,
}

impl SensorGroup {
    /// The sets of bins the group's tally holds: one per channel of its
    /// [`SensorGroup::mix`], or 1.
    #[inline]
    pub fn components(&self) -> usize {
        self.mix.len().max(1)
    }

    /// The bins of the group's tally: [`SensorGroup::bins`] times its
    /// [`SensorGroup::components`].
    #[inline]
    pub fn tally_bins(&self) -> usize {
        self.bins() as usize * self.components()
    }

    /// Number of bins (measurements).
    pub fn bins(&self) -> u32 {
        match &self.kind {
            SensorKind::Patches(p) => p.bins(),
            SensorKind::Probe(p) => p.bins(),
            SensorKind::Meter(_) => 1,
            SensorKind::Camera(c) => c.bins(),
        }
    }

    /// Whether light subpaths can hit the sensor (strategy t = 0).
    pub fn intersectable_shape(&self) -> Option<u32> {
        match &self.kind {
            SensorKind::Patches(p) => p.on_shape,
            SensorKind::Camera(c) => c.lens_shape,
            _ => None,
        }
    }

    /// Whether the sensor's directions are a delta (an ideal radiance meter):
    /// then no connection can end at it (t = 1 is impossible).
    pub fn delta_direction(&self) -> bool {
        matches!(&self.kind, SensorKind::Meter(m) if m.is_delta())
    }

    /// Sample a point uniformly within bin `bin` (for the eye subpath of
    /// that bin). The returned density is the group's mixture density.
    pub fn sample_in_bin(&self, bin: u32, u: [f64; 2], u_extra: f64) -> EndpointPoint {
        match &self.kind {
            SensorKind::Patches(p) => p.sample_in_bin(bin, u, u_extra),
            SensorKind::Probe(p) => p.point(bin),
            SensorKind::Meter(m) => m.point(),
            SensorKind::Camera(c) => c.lens_point(u),
        }
    }

    /// Sample a point from the group's mixture (for t = 1 connections). A
    /// camera samples a lens point only: no pixel is chosen.
    pub fn sample_point(&self, u_bin: f64, u: [f64; 2], u_extra: f64) -> SensorPoint {
        if let SensorKind::Camera(c) = &self.kind {
            return SensorPoint {
                point: c.lens_point(u),
                bin: 0,
            };
        }
        let n = self.bins();
        let bin = ((u_bin * n as f64) as u32).min(n - 1);
        SensorPoint {
            point: self.sample_in_bin(bin, u, u_extra),
            bin,
        }
    }

    /// Mixture density of a point in bin `bin` (per m², or a discrete
    /// probability for delta positions); a camera's is its lens density.
    pub fn pdf_position(&self, bin: u32) -> f64 {
        match &self.kind {
            SensorKind::Patches(p) => p.pdf_position(bin),
            SensorKind::Probe(p) => p.pdf_position(),
            SensorKind::Meter(_) => 1.0,
            SensorKind::Camera(c) => c.pdf_position(),
        }
    }

    /// The bin a point of the sensor's scene surface falls in (t = 0), for
    /// a hit on primitive `prim`; for a camera's lens 0, a hint only (the
    /// pixel follows from the direction, see [`SensorGroup::importance_at`]).
    pub fn bin_at_surface(&self, p: DVec3, prim: u32) -> Option<u32> {
        match &self.kind {
            SensorKind::Patches(pt) => pt.bin_at(p, prim),
            SensorKind::Camera(c) => (c.lens_prim == Some(prim)).then_some(0),
            _ => None,
        }
    }

    /// The bin that light arriving at sensor point `p` (normal `n`) from
    /// direction `w` (from the sensor toward where the light comes from)
    /// lands in, and its importance W_e there: per projected solid angle
    /// on a surface, per solid angle at a free point. `hint` is the bin the
    /// point was sampled in or found in; patches and probes keep it, a
    /// camera computes its pixel from `p` and `w`. `None`: no bin (a
    /// direction off a camera's film).
    #[inline]
    pub fn importance_at(
        &self,
        p: DVec3,
        n: Option<DVec3>,
        hint: u32,
        w: DVec3,
    ) -> Option<(u32, f64)> {
        match &self.kind {
            SensorKind::Patches(pt) => Some((hint, pt.importance(hint, n, w))),
            SensorKind::Probe(pr) => Some((hint, pr.importance(hint, w))),
            SensorKind::Meter(m) => Some((hint, m.importance(w))),
            SensorKind::Camera(c) => c.importance_at(p, w),
        }
    }

    /// [`SensorGroup::importance_at`] and [`SensorGroup::pdf_dir`] (of the
    /// hint bin) from one lookup, for a connection ending at the sensor:
    /// `(bin, W_e, density [sr⁻¹])`.
    #[inline]
    pub fn importance_and_pdf(
        &self,
        p: DVec3,
        n: Option<DVec3>,
        hint: u32,
        w: DVec3,
    ) -> Option<(u32, f64, f64)> {
        match &self.kind {
            SensorKind::Patches(pt) => Some((hint, pt.importance(hint, n, w), pt.pdf_dir(n, w))),
            SensorKind::Probe(pr) => Some((hint, pr.importance(hint, w), pr.pdf_dir(hint, w))),
            SensorKind::Meter(m) => Some((hint, m.importance(w), m.pdf_dir(w))),
            SensorKind::Camera(c) => c.importance_and_pdf(p, w),
        }
    }

    /// Sample the direction of an eye subpath leaving `point` in `bin`.
    pub fn sample_dir(&self, bin: u32, point: &EndpointPoint, u: [f64; 2]) -> Option<DirSample> {
        match &self.kind {
            SensorKind::Patches(p) => p.sample_dir(bin, point, u),
            SensorKind::Probe(p) => p.sample_dir(bin, u),
            SensorKind::Meter(m) => Some(m.sample_dir(u)),
            SensorKind::Camera(c) => c.sample_dir(bin, point, u),
        }
    }

    /// Density of [`SensorGroup::sample_dir`] [sr⁻¹] (1 for a delta) toward
    /// `w` from point `p` (normal `n`) of bin `bin`; a camera's is the
    /// mixture over its pixels and ignores `bin`.
    #[inline]
    pub fn pdf_dir(&self, bin: u32, p: DVec3, n: Option<DVec3>, w: DVec3) -> f64 {
        match &self.kind {
            SensorKind::Patches(pt) => pt.pdf_dir(n, w),
            SensorKind::Probe(pr) => pr.pdf_dir(bin, w),
            SensorKind::Meter(m) => m.pdf_dir(w),
            SensorKind::Camera(c) => c.pdf_dir(p, w),
        }
    }

    /// Points the group occupies, for the scene's bounding sphere.
    pub fn extent_points(&self) -> Vec<DVec3> {
        match &self.kind {
            SensorKind::Patches(p) => p.extent_points(),
            SensorKind::Probe(p) => p.positions(),
            SensorKind::Meter(m) => vec![m.position],
            SensorKind::Camera(c) => c.extent_points(),
        }
    }
}

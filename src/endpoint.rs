//! What lights and sensors share (docs/architecture.md, "Seams").
//!
//! Both are endpoints of paths: lights emit radiance L_e, sensors emit
//! importance W_e, and the transport code treats both alike. An endpoint
//! point is either on a surface (area density, the emission is per unit
//! *projected* solid angle so the cosine at the endpoint enters the geometry
//! term) or a free point (a delta position: point light, probe, meter; the
//! emission is per unit solid angle and no cosine applies at it).

use glam::DVec3;

/// A point on an endpoint, as sampled or as hit.
#[derive(Clone, Copy, Debug)]
pub struct EndpointPoint {
    /// Position [m].
    pub p: DVec3,
    /// Front unit normal for a point on a surface; `None` for a free point.
    pub n: Option<DVec3>,
    /// The scene primitive the point lies on, if it is on scene geometry.
    pub prim: Option<u32>,
    /// Density of the position: per m² on a surface, a discrete probability
    /// for a delta position. For sensors it is the group's mixture density
    /// (docs/theory.md §8).
    pub pdf: f64,
}

/// A sampled emission direction.
#[derive(Clone, Copy, Debug)]
pub struct DirSample {
    /// Unit direction, pointing away from the endpoint.
    pub w: DVec3,
    /// Solid-angle density [sr⁻¹]; 1 for a delta direction.
    pub pdf: f64,
    /// Emission along `w`: L_e [W m⁻² sr⁻¹] or W_e; see the module doc for
    /// which measure it is per.
    pub value: f64,
}

/// The first ray of a subpath, leaving its endpoint (a light's emission
/// or a sensor's importance): where the random walk starts.
#[derive(Clone, Copy, Debug)]
pub struct FirstRay {
    /// Ray origin [m].
    pub origin: DVec3,
    /// Primitive the origin lies on.
    pub from: Option<u32>,
    /// Unit direction.
    pub dir: DVec3,
    /// Throughput after the endpoint and the direction were sampled: the
    /// emission over both densities, and the cosine at a surface point.
    pub beta: f64,
    /// Solid-angle density of the direction [sr⁻¹]; 0 for a delta
    /// direction.
    pub pdf_dir: f64,
    /// For an origin on the disk of a light at infinity: the disk's
    /// density 1/(πR²) [m⁻²], which the first hit's |cos θ| turns into that
    /// hit's area density (docs/theory.md §5); `None` otherwise.
    pub first_area_factor: Option<f64>,
}

/// |cos| between a unit direction and an optional surface normal; 1 at a
/// free point (no projected-area factor there).
#[inline]
pub fn abs_cos(n: Option<DVec3>, w: DVec3) -> f64 {
    match n {
        Some(n) => n.dot(w).abs(),
        None => 1.0,
    }
}

/// Whether a one- or two-sided surface emits toward `w`.
#[inline]
pub fn emits_toward(n: DVec3, w: DVec3, two_sided: bool) -> bool {
    let c = n.dot(w);
    c > 0.0 || (two_sided && c < 0.0)
}

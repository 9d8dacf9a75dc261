//! Patches: irradiance or flux on parts of a surface (the patches of
//! radiosity). W_e = 1/A_j (irradiance) or 1 (flux) per projected solid
//! angle on the front side (both sides if two-sided), docs/theory.md §1.

use crate::endpoint::{DirSample, EndpointPoint};
use crate::geometry::Shape;
use crate::math::distribution::Discrete;
use crate::math::warp;
use glam::DVec3;

/// The surface the patches lie on and how it is cut into bins.
#[derive(Clone, Debug)]
pub enum PatchLayout {
    /// A rectangle cut into nu × nv equal cells; bin = j·nu + i with i along
    /// `u` and j along `v` (v-major).
    Grid {
        /// The rectangle (a scene shape's, or the sensor's own).
        rect: Shape,
        /// Its front unit normal.
        normal: DVec3,
        /// Cells along u.
        nu: u32,
        /// Cells along v.
        nv: u32,
        /// The scene primitive of the rectangle, if it is a scene shape.
        prim: Option<u32>,
    },
    /// One bin for a whole scene shape (any number of primitives).
    Whole {
        /// First primitive of the shape.
        first_prim: u32,
        /// Choice of primitive by area.
        prim_dist: Discrete,
    },
    /// One bin per triangle of a scene mesh.
    PerTriangle {
        /// First primitive of the mesh.
        first_prim: u32,
    },
}

/// A set of measuring patches.
#[derive(Clone, Debug)]
pub struct Patches {
    /// Layout of the bins.
    pub layout: PatchLayout,
    /// Area of each bin [m²].
    pub areas: Vec<f64>,
    /// Importance weight of each bin: 1/A_j (irradiance) or 1 (flux).
    pub weights: Vec<f64>,
    /// Measures on both sides.
    pub two_sided: bool,
    /// The scene shape the patches lie on (then light subpaths can hit
    /// them, strategy t = 0); `None` for a virtual, non-occluding patch.
    pub on_shape: Option<u32>,
    /// Primitives of the scene (copied shapes, for sampling per triangle).
    pub prims: Vec<Shape>,
}

impl Patches {
    /// Number of bins.
    pub fn bins(&self) -> u32 {
        self.areas.len() as u32
    }

    /// Mixture density of a point in `bin`: (1/N)·(1/A_j) [m⁻²].
    #[inline]
    pub fn pdf_position(&self, bin: u32) -> f64 {
        1.0 / (self.areas.len() as f64 * self.areas[bin as usize])
    }

    /// Uniform point in bin `bin`.
    pub fn sample_in_bin(&self, bin: u32, u: [f64; 2], u_extra: f64) -> EndpointPoint {
        let pdf = self.pdf_position(bin);
        match &self.layout {
            PatchLayout::Grid {
                rect,
                normal,
                nu,
                prim,
                ..
            } => {
                let (i, j) = (bin % nu, bin / nu);
                let nv = self.areas.len() as u32 / nu;
                let s = (i as f64 + u[0]) / *nu as f64;
                let t = (j as f64 + u[1]) / nv as f64;
                let Shape::Rectangle {
                    center,
                    u: eu,
                    v: ev,
                } = rect
                else {
                    unreachable!("a grid layout always holds a rectangle")
                };
                EndpointPoint {
                    p: *center + (2.0 * s - 1.0) * *eu + (2.0 * t - 1.0) * *ev,
                    n: Some(*normal),
                    prim: *prim,
                    pdf,
                }
            }
            PatchLayout::Whole {
                first_prim,
                prim_dist,
            } => {
                let (k, _, _) = prim_dist.sample(u_extra);
                let (p, n) = self.prims[k].sample_area(u);
                EndpointPoint {
                    p,
                    n: Some(n),
                    prim: Some(first_prim + k as u32),
                    pdf,
                }
            }
            PatchLayout::PerTriangle { first_prim } => {
                let (p, n) = self.prims[bin as usize].sample_area(u);
                EndpointPoint {
                    p,
                    n: Some(n),
                    prim: Some(first_prim + bin),
                    pdf,
                }
            }
        }
    }

    /// The bin containing point `p` of scene primitive `prim`, if the
    /// primitive belongs to these patches.
    pub fn bin_at(&self, p: DVec3, prim: u32) -> Option<u32> {
        match &self.layout {
            PatchLayout::Grid {
                rect,
                nu,
                prim: own,
                ..
            } => {
                if *own != Some(prim) {
                    return None;
                }
                let (s, t) = rect.rect_coords(p)?;
                let nv = self.areas.len() as u32 / nu;
                let i = ((s * *nu as f64) as i64).clamp(0, *nu as i64 - 1) as u32;
                let j = ((t * nv as f64) as i64).clamp(0, nv as i64 - 1) as u32;
                Some(j * nu + i)
            }
            PatchLayout::Whole { first_prim, .. } => {
                let k = prim.checked_sub(*first_prim)? as usize;
                (k < self.prims.len()).then_some(0)
            }
            PatchLayout::PerTriangle { first_prim } => {
                let k = prim.checked_sub(*first_prim)?;
                (k < self.bins()).then_some(k)
            }
        }
    }

    #[inline]
    fn faces(&self, n: DVec3, w: DVec3) -> bool {
        let c = n.dot(w);
        c > 0.0 || (self.two_sided && c < 0.0)
    }

    /// W_e per projected solid angle toward `w` (from the patch toward the
    /// light's origin).
    #[inline]
    pub fn importance(&self, bin: u32, n: Option<DVec3>, w: DVec3) -> f64 {
        match n {
            Some(n) if self.faces(n, w) => self.weights[bin as usize],
            _ => 0.0,
        }
    }

    /// Cosine-weighted direction on the measured side(s).
    pub fn sample_dir(&self, bin: u32, at: &EndpointPoint, u: [f64; 2]) -> Option<DirSample> {
        let n = at.n?;
        let (side, u0) = if self.two_sided {
            if u[0] < 0.5 {
                (n, 2.0 * u[0])
            } else {
                (-n, 2.0 * u[0] - 1.0)
            }
        } else {
            (n, u[0])
        };
        let w = warp::cosine_hemisphere(side, [u0.min(1.0 - f64::EPSILON), u[1]]);
        let pdf = self.pdf_dir(Some(n), w);
        (pdf > 0.0).then(|| DirSample {
            w,
            pdf,
            value: self.importance(bin, Some(n), w),
        })
    }

    /// Density of [`Patches::sample_dir`] [sr⁻¹].
    #[inline]
    pub fn pdf_dir(&self, n: Option<DVec3>, w: DVec3) -> f64 {
        let Some(n) = n else { return 0.0 };
        let c = n.dot(w);
        if self.two_sided {
            0.5 * warp::cosine_hemisphere_pdf(c.abs())
        } else {
            warp::cosine_hemisphere_pdf(c)
        }
    }

    /// Corner points, for bounds.
    pub fn extent_points(&self) -> Vec<DVec3> {
        let shapes: Vec<&Shape> = match &self.layout {
            PatchLayout::Grid { rect, .. } => vec![rect],
            _ => self.prims.iter().collect(),
        };
        shapes
            .iter()
            .flat_map(|s| {
                let (lo, hi) = s.bounds();
                [lo, hi]
            })
            .collect()
    }
}

//! Thin-lens and pinhole cameras: a sensor group whose bins are pixels
//! (docs/theory.md §1; the fields are in docs/formats.md, "Sensor
//! files", the derivations in docs/cameras.md).
//!
//! **Film coordinates.** Every pixel is a box on the *tangent plane*: a
//! scene direction ω leaving lens point l (camera coordinates: image-right
//! r, image-up u, forward f; l = (l_x, l_y, 0)) is followed to the plane of
//! focus z = z_f, hit at q; its film coordinates are (x, y) = q_xy / z_f, so
//! (x, y) = l_xy / z_f + ω_xy / ω_z (a pinhole: ω_xy / ω_z). The film
//! spans |x| ≤ t_x, |y| ≤ t_y; pixel (i, j), row-major from the top-left,
//! covers a box of tangent-plane area a_x = (2t_x / w)(2t_y / h). For the
//! physical quantities the real film sits at distance d behind the lens
//! (d = f z_f / (z_f − f)) and its point p_xy = −d (x, y) is the conjugate
//! of q: the real film area of a pixel is A_p = d² a_x.
//!
//! **The Jacobian.** At a fixed lens point, dω = cos³θ dA_x (θ: angle of ω
//! with the axis), whatever z_f and l: dA_q = z_f² dA_x and
//! dω = cos θ dA_q / |q − l|² with |q − l| = z_f / cos θ.
//!
//! **Importance** (per projected solid angle at the lens; a pinhole is a
//! free point and its W_e is per solid angle):
//!
//! - `radiance`: the pixel is the mean of L over its film box and the lens,
//!   I_j = (1/a_x)(1/πa²) ∫ dA_x ∫ dA_l L, so with dA_x = dω / cos³θ,
//!   W_e = 1 / (πa² a_x cos⁴θ) (pinhole: W_e = 1 / (a_x cos³θ)). A uniform
//!   L reads exactly L, at any aperture, focus and field of view.
//! - `irradiance`: the ideal thin lens keeps radiance, so the film point p
//!   receives E(p) = ∫_lens L cos⁴θ′ / d² dA_l (θ′: angle of l − p with
//!   the axis, tan θ′ = |(x, y) + l_xy / d|); the mean over the pixel's film
//!   area gives W_e = cos⁴θ′ / (A_p cos⁴θ). `flux`: W_e = cos⁴θ′ / cos⁴θ.
//!
//! **Densities.** An eye subpath of pixel j samples a lens point uniformly,
//! p_A = 1/(πa²) (a pinhole: a discrete 1), then a film point uniformly in
//! the pixel's box: p_j(ω) = 1 / (a_x cos³θ) [sr⁻¹]. At a given (l, ω) only
//! one pixel's density is non-zero, so the mixture over the N pixels is
//! p_σ(ω) = 1 / (N a_x cos³θ): the position density is the lens density and
//! the *direction* density carries the 1/N. The other sensors put the 1/N on
//! the position, because there the bin follows from the point and a t = 1
//! connection chooses a bin. A camera's t = 1 connection samples a lens
//! point only (density 1/(πa²), no bin choice: the pixel follows from the
//! direction toward the light vertex), so for its product of densities to
//! be the one of eye subpaths over all N tries of an iteration, the 1/N must
//! sit on the eye side's direction. MIS only compares the products along
//! each strategy, so both conventions are exact, and every contribution is
//! still divided by N (each iteration makes N tries of every strategy).

use super::Unit;
use crate::endpoint::{DirSample, EndpointPoint};
use crate::math::warp;
use glam::{DVec2, DVec3};
use std::f64::consts::PI;

/// What each pixel of a camera measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Response {
    /// Mean radiance through the aperture over the pixel's footprint
    /// [W m⁻² sr⁻¹].
    Radiance,
    /// Mean irradiance on the pixel's film area behind the lens [W m⁻²].
    Irradiance,
    /// Flux onto the pixel's film area [W].
    Flux,
}

/// A thin-lens (or pinhole) camera.
#[derive(Clone, Debug)]
pub struct ThinLens {
    /// Lens centre [m].
    pub position: DVec3,
    /// Unit image-right, normalize(forward × up).
    pub right: DVec3,
    /// Unit image-up, right × forward.
    pub up: DVec3,
    /// Unit viewing direction (the lens normal).
    pub forward: DVec3,
    /// Aperture radius a [m]; 0 is a pinhole.
    pub aperture_radius: f64,
    /// Focus distance z_f [m] (unused by a pinhole).
    pub focus_distance: f64,
    /// Film distance d behind the lens [m] (physical quantities; 1 for
    /// `radiance`, where it is not used).
    pub film_distance: f64,
    /// Pixels across.
    pub width: u32,
    /// Pixels down.
    pub height: u32,
    /// Half-extent of the film on the tangent plane, [t_x, t_y] (tangents
    /// of the half fields of view).
    pub tan_half: DVec2,
    /// Tangent-plane area of one pixel a_x (dimensionless).
    pub pixel_tan_area: f64,
    /// What a pixel measures.
    pub response: Response,
    /// Constant factor K of W_e: 1/(πa² a_x) (pinhole 1/a_x), 1/A_p, or 1.
    weight: f64,
    /// The lens disk's scene primitive, if the lens is in the scene.
    pub lens_prim: Option<u32>,
    /// The lens disk's scene shape, if the lens is in the scene.
    pub lens_shape: Option<u32>,
    /// EXR image path as written in the sensor file (relative to it).
    pub image: Option<String>,
}

/// How the film is specified.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Film {
    /// Full horizontal field of view [rad] (the `radiance` quantity).
    Fov(f64),
    /// Focal length f [m] and film size [w, h] [m] (physical quantities).
    Physical {
        /// Focal length f [m], below the focus distance.
        focal_length: f64,
        /// Film width and height [m].
        size: [f64; 2],
    },
}

impl ThinLens {
    /// A camera at `position` looking at `look_at` (≠ position) with `up`
    /// (not parallel to the view), `resolution` [w, h] pixels, aperture
    /// radius a ≥ 0 and focus distance z_f > 0 [m]. The inputs are
    /// validated by the sensor file's reader.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        position: DVec3,
        look_at: DVec3,
        up: DVec3,
        resolution: [u32; 2],
        aperture_radius: f64,
        focus_distance: f64,
        film: Film,
        response: Response,
    ) -> Self {
        let forward = (look_at - position).normalize();
        let right = forward.cross(up).normalize();
        let up = right.cross(forward);
        let [w, h] = resolution;
        let (tan_half, film_distance) = match film {
            Film::Fov(fov) => {
                let tx = (0.5 * fov).tan();
                (DVec2::new(tx, tx * h as f64 / w as f64), 1.0)
            }
            Film::Physical { focal_length, size } => {
                // Thin-lens equation 1/f = 1/z_f + 1/d.
                let d = focal_length * focus_distance / (focus_distance - focal_length);
                (DVec2::new(0.5 * size[0] / d, 0.5 * size[1] / d), d)
            }
        };
        let pixel_tan_area = 4.0 * tan_half.x * tan_half.y / (w as f64 * h as f64);
        let lens_area = if aperture_radius > 0.0 {
            PI * aperture_radius * aperture_radius
        } else {
            1.0
        };
        let weight = match response {
            Response::Radiance => 1.0 / (lens_area * pixel_tan_area),
            Response::Irradiance => 1.0 / (film_distance * film_distance * pixel_tan_area),
            Response::Flux => 1.0,
        };
        ThinLens {
            position,
            right,
            up,
            forward,
            aperture_radius,
            focus_distance,
            film_distance,
            width: w,
            height: h,
            tan_half,
            pixel_tan_area,
            response,
            weight,
            lens_prim: None,
            lens_shape: None,
            image: None,
        }
    }

    /// The unit of the pixels.
    pub fn unit(&self) -> Unit {
        match self.response {
            Response::Radiance => Unit::Radiance,
            Response::Irradiance => Unit::Irradiance,
            Response::Flux => Unit::Flux,
        }
    }

    /// Number of pixels.
    pub fn bins(&self) -> u32 {
        self.width * self.height
    }

    /// A pinhole (delta position).
    #[inline]
    pub fn is_pinhole(&self) -> bool {
        self.aperture_radius == 0.0
    }

    /// Lens position density: 1/(πa²) [m⁻²], or a discrete 1 for a pinhole.
    #[inline]
    pub fn pdf_position(&self) -> f64 {
        if self.is_pinhole() {
            1.0
        } else {
            1.0 / (PI * self.aperture_radius * self.aperture_radius)
        }
    }

    /// A uniform point on the lens (the same for every pixel).
    pub fn lens_point(&self, u: [f64; 2]) -> EndpointPoint {
        if self.is_pinhole() {
            return EndpointPoint {
                p: self.position,
                n: None,
                prim: None,
                pdf: 1.0,
            };
        }
        let d = warp::concentric_disk(u) * self.aperture_radius;
        EndpointPoint {
            p: self.position + d.x * self.right + d.y * self.up,
            n: Some(self.forward),
            prim: self.lens_prim,
            pdf: self.pdf_position(),
        }
    }

    /// Lens point p [m] in lens coordinates (l_x, l_y).
    #[inline]
    fn lens_coords(&self, p: DVec3) -> DVec2 {
        if self.is_pinhole() {
            return DVec2::ZERO;
        }
        let l = p - self.position;
        DVec2::new(l.dot(self.right), l.dot(self.up))
    }

    /// Film coordinates (x, y), lens coordinates and cos θ of direction `w`
    /// leaving lens point `p`, if it leaves toward the front.
    #[inline]
    fn film_coords(&self, p: DVec3, w: DVec3) -> Option<(DVec2, DVec2, f64)> {
        let cos = w.dot(self.forward);
        if cos.is_nan() || cos <= 0.0 {
            return None;
        }
        let l = self.lens_coords(p);
        let xy = DVec2::new(w.dot(self.right), w.dot(self.up)) / cos;
        Some((l / self.focus_distance + xy, l, cos))
    }

    /// The pixel containing film point (x, y).
    #[inline]
    fn pixel_of(&self, xy: DVec2) -> Option<u32> {
        let t = self.tan_half;
        let fx = (xy.x + t.x) / (2.0 * t.x) * self.width as f64;
        let fy = (t.y - xy.y) / (2.0 * t.y) * self.height as f64;
        let inside =
            (0.0..self.width as f64).contains(&fx) && (0.0..self.height as f64).contains(&fy);
        inside.then(|| {
            (fy as u32).min(self.height - 1) * self.width + (fx as u32).min(self.width - 1)
        })
    }

    /// W_e at film point `xy` through lens point `l` with cos θ = `cos`
    /// (module doc): per projected solid angle at a lens, per solid angle
    /// at a pinhole.
    #[inline]
    fn we(&self, xy: DVec2, l: DVec2, cos: f64) -> f64 {
        let c2 = cos * cos;
        match self.response {
            Response::Radiance if self.is_pinhole() => self.weight / (c2 * cos),
            Response::Radiance => self.weight / (c2 * c2),
            Response::Irradiance | Response::Flux => {
                // cos⁴θ′ = 1 / (1 + tan²θ′)², tan θ′ = |(x, y) + l / d|.
                let t2 = (xy + l / self.film_distance).length_squared();
                self.weight / ((1.0 + t2) * (1.0 + t2) * c2 * c2)
            }
        }
    }

    /// The pixel that direction `w` from lens point `p` lands in and its
    /// W_e; `None` if it misses the film.
    #[inline]
    pub fn importance_at(&self, p: DVec3, w: DVec3) -> Option<(u32, f64)> {
        let (xy, l, cos) = self.film_coords(p, w)?;
        let bin = self.pixel_of(xy)?;
        Some((bin, self.we(xy, l, cos)))
    }

    /// [`ThinLens::importance_at`] with the mixture density
    /// [`ThinLens::pdf_dir`] of the same direction: one film lookup.
    #[inline]
    pub fn importance_and_pdf(&self, p: DVec3, w: DVec3) -> Option<(u32, f64, f64)> {
        let (xy, l, cos) = self.film_coords(p, w)?;
        let bin = self.pixel_of(xy)?;
        Some((bin, self.we(xy, l, cos), self.mixture_pdf(cos)))
    }

    /// Direction from lens point `at` through a uniform film point of pixel
    /// `bin`, with the mixture density 1/(N a_x cos³θ) [sr⁻¹].
    pub fn sample_dir(&self, bin: u32, at: &EndpointPoint, u: [f64; 2]) -> Option<DirSample> {
        let (i, j) = ((bin % self.width) as f64, (bin / self.width) as f64);
        let t = self.tan_half;
        let xy = DVec2::new(
            -t.x + (i + u[0]) * 2.0 * t.x / self.width as f64,
            t.y - (j + u[1]) * 2.0 * t.y / self.height as f64,
        );
        let l = self.lens_coords(at.p);
        // Toward q = z_f (x, y, 1) from l (a pinhole: along (x, y, 1)).
        let local = (xy - l / self.focus_distance).extend(1.0);
        let local = local.normalize();
        let w = local.x * self.right + local.y * self.up + local.z * self.forward;
        let cos = local.z;
        Some(DirSample {
            w,
            pdf: self.mixture_pdf(cos),
            value: self.we(xy, l, cos),
        })
    }

    #[inline]
    fn mixture_pdf(&self, cos: f64) -> f64 {
        1.0 / (self.bins() as f64 * self.pixel_tan_area * cos * cos * cos)
    }

    /// Mixture density of [`ThinLens::sample_dir`] for direction `w` from
    /// lens point `p` [sr⁻¹]; 0 off the film.
    #[inline]
    pub fn pdf_dir(&self, p: DVec3, w: DVec3) -> f64 {
        match self.film_coords(p, w) {
            Some((xy, _, cos)) if self.pixel_of(xy).is_some() => self.mixture_pdf(cos),
            _ => 0.0,
        }
    }

    /// Points the camera occupies (lens rim), for bounds.
    pub fn extent_points(&self) -> Vec<DVec3> {
        let a = self.aperture_radius;
        [(-1.0, -1.0), (1.0, 1.0)]
            .iter()
            .map(|(s, t)| self.position + a * (s * self.right + t * self.up))
            .collect()
    }
}

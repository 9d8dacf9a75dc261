//! Radiance meter: mean incident radiance over a cone (docs/theory.md §1):
//! W_e = 1/(Ω cos θ) inside the cone, so that ∫ W_e L cos θ dω is the mean
//! of L over the cone's solid angle Ω. A half-angle of 0 is the ideal meter,
//! with a delta direction: no connection can end at it.

use crate::endpoint::{DirSample, EndpointPoint};
use crate::math::warp;
use glam::DVec3;

/// A radiance meter at a point, looking along `direction`.
#[derive(Clone, Debug)]
pub struct Meter {
    /// Position [m].
    pub position: DVec3,
    /// Unit viewing direction (toward where the measured light comes from).
    pub direction: DVec3,
    /// Cone half-angle [rad], ≥ 0.
    pub half_angle: f64,
    /// cos of the half-angle.
    pub cos_half_angle: f64,
    /// Cone solid angle Ω [sr].
    pub solid_angle: f64,
}

impl Meter {
    /// A meter with half-angle `half_angle` [rad].
    pub fn new(position: DVec3, direction: DVec3, half_angle: f64) -> Self {
        Meter {
            position,
            direction,
            half_angle,
            cos_half_angle: half_angle.cos(),
            solid_angle: warp::cone_solid_angle(half_angle),
        }
    }

    /// An ideal (α = 0) meter.
    pub fn is_delta(&self) -> bool {
        self.half_angle == 0.0
    }

    /// Its (delta) position.
    pub fn point(&self) -> EndpointPoint {
        EndpointPoint {
            p: self.position,
            n: None,
            prim: None,
            pdf: 1.0,
        }
    }

    /// W_e per steradian: 1/Ω in the cone; for the ideal meter 1 along its
    /// direction (a delta, only ever used through `sample_dir`).
    #[inline]
    pub fn importance(&self, w: DVec3) -> f64 {
        if self.is_delta() {
            return 0.0;
        }
        if self.in_cone(w) {
            1.0 / self.solid_angle
        } else {
            0.0
        }
    }

    fn in_cone(&self, w: DVec3) -> bool {
        // Compare 1 − cos θ with 1 − cos α without cancellation:
        // |w − d|² = 2(1 − cos θ) for unit vectors.
        let d2 = (w - self.direction).length_squared();
        let s = (0.5 * self.half_angle).sin();
        d2 <= 4.0 * s * s
    }

    /// Uniform direction in the cone (the axis for the ideal meter).
    pub fn sample_dir(&self, u: [f64; 2]) -> DirSample {
        if self.is_delta() {
            return DirSample {
                w: self.direction,
                pdf: 1.0,
                value: 1.0,
            };
        }
        let w = warp::uniform_cone(self.direction, self.half_angle, u);
        DirSample {
            w,
            pdf: 1.0 / self.solid_angle,
            value: 1.0 / self.solid_angle,
        }
    }

    /// Density of [`Meter::sample_dir`] [sr⁻¹].
    #[inline]
    pub fn pdf_dir(&self, w: DVec3) -> f64 {
        if self.is_delta() {
            0.0
        } else if self.in_cone(w) {
            1.0 / self.solid_angle
        } else {
            0.0
        }
    }
}

//! What a camera sees directly: one ray per pixel centre from the lens
//! centre, for previews that leave emitters out of their white point
//! (docs/cameras.md, "Previews"). Not a measurement: no random numbers,
//! no estimator, one closest-hit query per pixel.

use super::Scene;
use crate::endpoint::EndpointPoint;
use crate::geometry::Ray;
use crate::sensor::thin_lens::ThinLens;

impl Scene {
    /// Per pixel of `cam` (row-major from the top-left, the bin order):
    /// whether the ray through the pixel centre from the lens centre hits
    /// an emitter from its emitting side, or escapes to an environment
    /// light. A partly covered pixel at an emitter's edge may go either
    /// way; the preview's percentile absorbs the few of those.
    pub fn pixels_seeing_emitters(&self, cam: &ThinLens) -> Vec<bool> {
        let centre = EndpointPoint {
            p: cam.position,
            n: None,
            prim: None,
            pdf: 1.0,
        };
        let from = if cam.is_pinhole() {
            None
        } else {
            cam.lens_prim
        };
        (0..cam.bins())
            .map(|bin| {
                let Some(d) = cam.sample_dir(bin, &centre, [0.5, 0.5]) else {
                    return false;
                };
                match self.geometry.intersect(&Ray::new(cam.position, d.w), from) {
                    Some(hit) => self.light_of_prim(hit.prim).is_some_and(|l| {
                        let at = EndpointPoint {
                            p: hit.p,
                            n: Some(hit.n),
                            prim: Some(hit.prim),
                            pdf: 0.0,
                        };
                        self.lights.emitted(&self.geometry, l, &at, -d.w) > 0.0
                    }),
                    None => self.lights.environment.is_some(),
                }
            })
            .collect()
    }
}

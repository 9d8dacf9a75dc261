//! What a camera sees directly, by rays from the lens without random
//! numbers: one ray per pixel centre for previews that leave emitters out
//! of their white point (docs/cameras.md, "Previews"), and the pixels that
//! see nothing but one uniform emitter, where strategy (0, 2) alone is
//! exact (docs/theory.md §6.2). Not a measurement: no estimator.

use super::Scene;
use crate::endpoint::EndpointPoint;
use crate::geometry::Ray;
use crate::sensor::thin_lens::ThinLens;
use rayon::prelude::*;

/// Lens points (unit square, mapped to the disk) from which
/// [`Scene::uniform_emitter_pixels`] looks at the pixel corners through a
/// lens: the centre and four near the rim.
const LENS_POINTS: [[f64; 2]; 5] = [
    [0.5, 0.5],
    [0.02, 0.5],
    [0.98, 0.5],
    [0.5, 0.02],
    [0.5, 0.98],
];

impl Scene {
    /// Radiance [W m⁻² sr⁻¹] that the ray through film offset `u` of pixel
    /// `bin` from lens point `lens` meets first: an emitter's from its
    /// emitting side, or the environment light's if the ray escapes.
    /// `None` where it meets a surface that does not emit toward it (or
    /// escapes a scene without an environment light).
    fn radiance_seen(
        &self,
        cam: &ThinLens,
        bin: u32,
        lens: &EndpointPoint,
        u: [f64; 2],
    ) -> Option<f64> {
        let d = cam.sample_dir(bin, lens, u)?;
        let from = if cam.is_pinhole() {
            None
        } else {
            cam.lens_prim
        };
        let le = match self.geometry.intersect(&Ray::new(lens.p, d.w), from) {
            Some(hit) => {
                let l = self.light_of_prim(hit.prim)?;
                let at = EndpointPoint {
                    p: hit.p,
                    n: Some(hit.n),
                    prim: Some(hit.prim),
                    pdf: 0.0,
                };
                self.lights.emitted(&self.geometry, l, &at, -d.w)
            }
            None => {
                let l = self.lights.environment?;
                let at = EndpointPoint {
                    p: lens.p,
                    n: None,
                    prim: None,
                    pdf: 0.0,
                };
                self.lights.emitted(&self.geometry, l, &at, -d.w)
            }
        };
        (le > 0.0).then_some(le)
    }

    /// Per pixel of `cam` (row-major from the top-left, the bin order):
    /// whether the ray through the pixel centre from the lens centre hits
    /// an emitter from its emitting side, or escapes to an environment
    /// light. A partly covered pixel at an emitter's edge may go either
    /// way; the preview's percentile absorbs the few of those.
    pub fn pixels_seeing_emitters(&self, cam: &ThinLens) -> Vec<bool> {
        self.radiance_at_centres(cam)
            .iter()
            .map(Option::is_some)
            .collect()
    }

    /// Per pixel of `cam`: [`Scene::radiance_seen`] through the pixel
    /// centre from the lens centre.
    fn radiance_at_centres(&self, cam: &ThinLens) -> Vec<Option<f64>> {
        let centre = cam.lens_point([0.5, 0.5]);
        (0..cam.bins())
            .into_par_iter()
            .map(|bin| self.radiance_seen(cam, bin, &centre, [0.5, 0.5]))
            .collect()
    }

    /// Per pixel of `cam`: whether the rays through its centre (from the
    /// lens centre) and through its four corners (from the lens centre and,
    /// for a lens, four points near its rim) all meet emitted radiance, and
    /// the same radiance (to 1e-12 relative). There the two-vertex paths
    /// get all their MIS weight from strategy (0, 2) (docs/theory.md §6.2).
    /// A pixel wrongly marked (an occluder between the rays) costs
    /// variance, never bias: any partition of unity over the strategies is
    /// unbiased. Cost: one ray per pixel, and one per corner and lens point
    /// of the pixels whose centre sees an emitter (neighbouring pixels
    /// share their corners).
    pub fn uniform_emitter_pixels(&self, cam: &ThinLens) -> Vec<bool> {
        let seen = self.radiance_at_centres(cam);
        if seen.iter().all(Option::is_none) {
            return vec![false; seen.len()];
        }
        // A pinhole has one lens point, the centre (LENS_POINTS[0]).
        let lenses_used = if cam.is_pinhole() {
            1
        } else {
            LENS_POINTS.len()
        };
        let lenses: Vec<EndpointPoint> = LENS_POINTS[..lenses_used]
            .iter()
            .map(|&u| cam.lens_point(u))
            .collect();
        let (w, h) = (cam.width, cam.height);
        // Corner (i, j), 0 ≤ i ≤ w, 0 ≤ j ≤ h, is a corner of pixel
        // (min(i, w − 1), min(j, h − 1)) at film offset (i − that, j − that).
        let corners: Vec<Option<f64>> = (0..(w + 1) * (h + 1))
            .into_par_iter()
            .map(|k| {
                let (i, j) = (k % (w + 1), k / (w + 1));
                // Only the corners of pixels whose centre sees an emitter.
                let near = (i.saturating_sub(1)..=i.min(w - 1)).any(|pi| {
                    (j.saturating_sub(1)..=j.min(h - 1))
                        .any(|pj| seen[(pj * w + pi) as usize].is_some())
                });
                if !near {
                    return None;
                }
                let (pi, pj) = (i.min(w - 1), j.min(h - 1));
                let u = [f64::from(i - pi), f64::from(j - pj)];
                let first = self.radiance_seen(cam, pj * w + pi, &lenses[0], u)?;
                lenses[1..]
                    .iter()
                    .all(|lens| {
                        self.radiance_seen(cam, pj * w + pi, lens, u)
                            .is_some_and(|l| same(l, first))
                    })
                    .then_some(first)
            })
            .collect();
        (0..cam.bins())
            .map(|bin| {
                let (i, j) = (bin % w, bin / w);
                seen[bin as usize].is_some_and(|le| {
                    [(i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1)]
                        .iter()
                        .all(|&(ci, cj)| {
                            corners[(cj * (w + 1) + ci) as usize].is_some_and(|l| same(l, le))
                        })
                })
            })
            .collect()
    }
}

/// Two radiances equal to 1e-12 relative.
fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
}

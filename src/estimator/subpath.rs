//! Starting subpaths (pbrt's `GenerateCameraSubpath` and
//! `GenerateLightSubpath`): the endpoint from the sensor group or from the
//! lights, then the random walk of [`walk`]. The endpoints' sampling is the
//! sensor's and the lights' business; here they become vertices.

use super::vertex::Vertex;
use super::walk::{walk, Reach};
use super::Counters;
use crate::endpoint::{abs_cos, FirstRay};
use crate::light::LightUniforms;
use crate::math::sampler::{Sampler, Side};
use crate::scene::Scene;
use crate::sensor::SensorGroup;

/// Where subpaths are traced and how long they may grow.
pub struct Subpaths<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// Most vertices a subpath may have (endpoint included) and where its
    /// Russian roulette starts.
    pub reach: Reach,
}

impl Subpaths<'_> {
    /// The eye subpath of bin `bin` of `group`: z₀ sampled in the bin and,
    /// if `walk_on`, a random walk in radiance mode from it.
    #[inline]
    pub fn eye(
        &self,
        group: &SensorGroup,
        bin: u32,
        walk_on: bool,
        sampler: &mut Sampler,
        eye: &mut Vec<Vertex>,
        counters: &mut Counters,
    ) {
        let (u_pos, u_extra) = sampler.sensor_point();
        let z0p = group.sample_in_bin(bin, u_pos, u_extra);
        eye.push(Vertex::sensor(&z0p, bin, group.delta_direction()));
        if !walk_on {
            return;
        }
        let Some(ds) = group.sample_dir(bin, &z0p, sampler.sensor_dir()) else {
            return;
        };
        let cos = abs_cos(z0p.n, ds.w);
        let start = FirstRay {
            origin: z0p.p,
            from: z0p.prim,
            dir: ds.w,
            beta: eye[0].beta * ds.value * cos / ds.pdf,
            pdf_dir: if group.delta_direction() { 0.0 } else { ds.pdf },
            first_area_factor: None,
        };
        walk(
            self.scene,
            sampler,
            Side::Eye,
            start,
            self.reach,
            eye,
            counters,
        );
    }

    /// A light subpath: a light chosen by power, y₀ on it, then a random
    /// walk in importance mode along its first ray. Nothing without lights.
    #[inline]
    pub fn light(&self, sampler: &mut Sampler, light: &mut Vec<Vertex>, counters: &mut Counters) {
        let (select, prim, pos, dir) = sampler.light_start();
        let u = LightUniforms {
            select,
            prim,
            pos,
            dir,
        };
        let Some((y0, ray)) = self.scene.lights.sample_emission(&self.scene.geometry, u) else {
            return;
        };
        light.push(Vertex::light(&y0));
        let Some(start) = ray else {
            return;
        };
        walk(
            self.scene,
            sampler,
            Side::Light,
            start,
            self.reach,
            light,
            counters,
        );
    }
}

//! Starting light subpaths, and joining subpaths into complete paths: the
//! contribution f/p of each (s, t) strategy (THEORY.md §6; Veach 1997
//! §10.2.1) times its MIS weight.

use super::mis::{self, Connection, Edge, MisScratch};
use super::vertex::{Densities, Kind, Role, Vertex};
use super::walk::{walk, WalkStart};
use super::{Counters, Estimator};
use crate::bsdf::{PairEval, TransportMode};
use crate::endpoint::{abs_cos, EndpointPoint};
use crate::light::Light;
use crate::math::sampler::{Sampler, Side};
use crate::math::{frame::Frame, warp};
use crate::scene::Scene;
use crate::sensor::SensorGroup;
use glam::DVec3;
use std::f64::consts::PI;

/// Sample a light by power and start a light subpath from it (importance
/// mode). Pushes y₀ and the walk's vertices onto `light`.
pub fn start_light_subpath(
    scene: &Scene,
    sampler: &mut Sampler,
    max_vertices: usize,
    light: &mut Vec<Vertex>,
    counters: &mut Counters,
) {
    let Some(select) = scene.lights.select.as_ref() else {
        return;
    };
    let (u_select, u_prim, u_pos, u_dir) = sampler.light_start();
    let (l, pmf, _) = select.sample(u_select);
    let start = match &scene.lights.lights[l] {
        Light::Environment(env) => {
            // Direction toward the environment, then a point on the disk of
            // radius R facing it, outside the scene.
            let w = warp::uniform_sphere(u_dir);
            let r = scene.radius;
            let d = warp::concentric_disk(u_pos);
            let f = Frame::new(w);
            let origin = scene.center + r * (w + f.s * d.x + f.t * d.y);
            let pdf_origin = pmf * warp::UNIFORM_SPHERE_PDF;
            let pdf_pos = 1.0 / (PI * r * r);
            light.push(Vertex::environment(origin, w, 1.0 / pdf_origin, pdf_origin));
            WalkStart {
                origin,
                from: None,
                dir: -w,
                beta: env.radiance / (pdf_origin * pdf_pos),
                pdf_dir: 0.0,
                first_area_factor: Some(pdf_pos),
            }
        }
        Light::Area(a) => {
            let pt = a.sample_point(&scene.geometry, u_prim, u_pos);
            let y0 = Vertex::light(l as u32, &pt, pmf * pt.pdf);
            light.push(y0);
            let Some(ds) = a.sample_dir(&pt, u_dir) else {
                return;
            };
            WalkStart {
                origin: pt.p,
                from: pt.prim,
                dir: ds.w,
                beta: y0.beta * ds.value * abs_cos(pt.n, ds.w) / ds.pdf,
                pdf_dir: ds.pdf,
                first_area_factor: None,
            }
        }
        Light::Directional(dl) => {
            // A point on the disk of radius R perpendicular to d, outside
            // the scene (density 1/(πR²)); the direction is fixed.
            let w = dl.toward_light();
            let r = scene.radius;
            let d = warp::concentric_disk(u_pos);
            let f = Frame::new(w);
            let origin = scene.center + r * (w + f.s * d.x + f.t * d.y);
            let pdf_pos = 1.0 / (PI * r * r);
            light.push(Vertex::distant(l as u32, origin, w, pmf));
            WalkStart {
                origin,
                from: None,
                dir: dl.direction,
                beta: dl.irradiance / (pmf * pdf_pos),
                pdf_dir: 0.0,
                first_area_factor: Some(pdf_pos),
            }
        }
        Light::Point(_) | Light::Spot(_) => {
            let position = scene.lights.lights[l].delta_position().unwrap_or_default();
            let pt = EndpointPoint {
                p: position,
                n: None,
                prim: None,
                pdf: 1.0,
            };
            let y0 = Vertex::light(l as u32, &pt, pmf);
            light.push(y0);
            let Some(ds) = scene.lights.lights[l].sample_dir(&pt, u_dir) else {
                return;
            };
            if ds.value <= 0.0 {
                return;
            }
            WalkStart {
                origin: pt.p,
                from: None,
                dir: ds.w,
                beta: y0.beta * ds.value / ds.pdf,
                pdf_dir: ds.pdf,
                first_area_factor: None,
            }
        }
    };
    walk(
        scene,
        sampler,
        Side::Light,
        start,
        max_vertices,
        light,
        counters,
    );
}

/// What the connections need.
pub struct Ctx<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// Estimator settings.
    pub est: &'a Estimator,
    /// Densities for MIS.
    pub dens: &'a Densities<'a>,
    /// The sensor group measured.
    pub group: &'a SensorGroup,
}

impl Ctx<'_> {
    /// The MIS weight of connection `c` (with edge `e` if it has one):
    /// 1 for a strategy run alone, else the O(1) recursive weight. Unit
    /// tests also compute the explicit reference weight and compare.
    #[inline]
    fn weight(
        &self,
        c: &Connection,
        e: Option<(&Vertex, &Vertex, &Edge)>,
        mis: &mut MisScratch,
    ) -> f64 {
        if self.est.only.is_some() {
            return 1.0;
        }
        let w = match e {
            Some((y, z, e)) => mis::weight_edge(self.dens, self.est, c, y, z, e),
            None => mis::weight_hit(self.dens, self.est, c),
        };
        #[cfg(test)]
        mis.check(self.dens, self.est, c, w);
        #[cfg(not(test))]
        let _ = mis;
        w
    }

    /// Radiance (a point or spot light's intensity, a directional light's
    /// irradiance) a light-endpoint vertex emits toward `w`: a light
    /// endpoint, the environment, or a surface point of an emitter that an
    /// eye subpath hit.
    #[inline]
    fn emitted(&self, v: &Vertex, w: DVec3) -> f64 {
        let Some(l) = self.dens.light_of(v) else {
            return 0.0;
        };
        match &self.scene.lights.lights[l as usize] {
            Light::Area(a) => v.n.map_or(0.0, |n| a.radiance_toward(n, w)),
            Light::Point(p) => p.intensity,
            Light::Spot(p) => p.intensity_toward(w),
            Light::Directional(d) => d.irradiance,
            Light::Environment(e) => e.radiance,
        }
    }

    /// A light-side connection end toward `w` (from y): its factor in the
    /// contribution (the BSDF at a surface, L_e at a light endpoint), its
    /// density of leaving toward `w` in its role, and (surfaces) its
    /// density of scattering from `w` back to its predecessor.
    #[inline]
    fn light_end(&self, y: &Vertex, w: DVec3) -> PairEval {
        match y.kind {
            Kind::Surface => self.surface_end(y, w),
            Kind::Light(_) | Kind::Environment | Kind::Distant(_) => PairEval {
                f: self.emitted(y, w),
                pdf: self
                    .dens
                    .pdf_dir(y, Role::LightEnd, w, w, TransportMode::Importance),
                pdf_rev: 0.0,
            },
            Kind::Sensor => PairEval::default(),
        }
    }

    /// The BSDF of surface vertex `v` for its own `wo` and `w`, both ways.
    #[inline]
    fn surface_end(&self, v: &Vertex, w: DVec3) -> PairEval {
        match v.n {
            Some(n) => self.scene.materials[v.material as usize].eval_pair(n, v.wo, w),
            None => PairEval::default(),
        }
    }

    /// The eye-side connection end toward `w` (from z) and the bin the
    /// contribution lands in: at a sensor endpoint W_e, its direction
    /// density and the bin of the sensor's one lookup (a camera's pixel
    /// follows from the direction), elsewhere the BSDF both ways and the eye
    /// subpath's `bin`. A sensor whose bin follows from the direction must
    /// not let its direction density depend on the vertex's (hint) bin,
    /// which the reference MIS weight reads.
    #[inline]
    fn eye_end(&self, z: &Vertex, w: DVec3, bin: u32) -> Option<(u32, PairEval)> {
        match z.kind {
            Kind::Sensor => {
                let (b, we, pdf) = self.group.importance_and_pdf(z.p, z.n, z.bin, w)?;
                Some((
                    b,
                    PairEval {
                        f: we,
                        pdf,
                        pdf_rev: 0.0,
                    },
                ))
            }
            _ => Some((bin, self.surface_end(z, w))),
        }
    }

    /// Whether a subpath vertex can be an end of the connecting edge.
    #[inline]
    fn connectible(&self, v: &Vertex) -> bool {
        !v.delta && !v.is_infinite() && !matches!(v.kind, Kind::Light(_))
    }

    /// Join light-side vertex `y` (possibly a fresh light sample, possibly
    /// the environment) and eye-side vertex `z` (possibly a fresh sensor
    /// point) by one edge: β_y f_y G f_z β_z, if unoccluded, times the MIS
    /// weight of connection `c`; with the bin it lands in (`bin` unless `z`
    /// is a sensor endpoint, see [`Ctx::eye_end`]). Each end is evaluated
    /// once, for the contribution and the MIS densities together.
    fn join(
        &self,
        y: &Vertex,
        z: &Vertex,
        bin: u32,
        c: &Connection,
        mis: &mut MisScratch,
        counters: &mut Counters,
    ) -> Option<(u32, f64)> {
        // The edge, once: direction, distance and the cosines at both ends.
        let (w, dist) = if y.is_infinite() {
            (y.wo, f64::INFINITY)
        } else {
            let diff = y.p - z.p;
            let dist = diff.length();
            if dist == 0.0 {
                // Coincident vertices (measure zero): no direction.
                return None;
            }
            (diff / dist, dist)
        };
        // The eye side first: a camera rejects most directions outright.
        let (bin, ez) = self.eye_end(z, w, bin)?;
        if ez.f == 0.0 {
            return None;
        }
        let ey = self.light_end(y, -w);
        // G = |cos θ_z| |cos θ_y| / d² (|cos θ_z| toward infinity), and the
        // area factors MIS needs.
        let cz = abs_cos(z.n, w);
        let (to_z, to_y, g) = if y.is_infinite() {
            (cz, 1.0, cz)
        } else {
            let inv_d2 = 1.0 / (dist * dist);
            let cy = abs_cos(y.n, w);
            (cz * inv_d2, cy * inv_d2, cz * inv_d2 * cy)
        };
        let value = y.beta * ey.f * g * ez.f * z.beta;
        if value == 0.0 {
            return None;
        }
        counters.rays += 1;
        let visible = if y.is_infinite() {
            self.scene.geometry.escapes(z.p, z.prim, w)
        } else {
            self.scene
                .geometry
                .visible_along(z.p, z.prim, w, dist, y.p, y.prim)
        };
        if !visible {
            return None;
        }
        let edge = Edge {
            to_z,
            to_y,
            y_pdf: ey.pdf,
            y_pdf_rev: ey.pdf_rev,
            z_pdf: ez.pdf,
            z_pdf_rev: ez.pdf_rev,
        };
        Some((bin, value * self.weight(c, Some((y, z, &edge)), mis)))
    }

    /// Strategy (s, t) with t ≥ 1: returns (bin, weighted contribution).
    #[allow(clippy::too_many_arguments)]
    pub fn connect(
        &self,
        light: &[Vertex],
        eye: &[Vertex],
        s: usize,
        t: usize,
        sampler: &mut Sampler,
        mis: &mut MisScratch,
        counters: &mut Counters,
    ) -> Option<(u32, f64)> {
        let bin = eye[0].bin;
        let mut c = Connection {
            light,
            eye,
            s,
            t,
            light0: None,
            sensor0: None,
        };
        if s == 0 {
            // The eye subpath found an emitter by itself.
            let z = &eye[t - 1];
            let le = self.emitted(z, z.wo);
            return (le > 0.0).then(|| (bin, z.beta * le * self.weight(&c, None, mis)));
        }
        if s == 1 {
            // Next-event estimation: a fresh light sample toward z_{t−1}.
            let z = &eye[t - 1];
            if !self.connectible(z) {
                return None;
            }
            let (u_select, u) = sampler.nee(t - 1);
            let y0 = sample_light_toward(self.scene, z.p, u_select, u)?;
            c.light0 = Some(&y0);
            return self.join(&y0, z, bin, &c, mis, counters);
        }
        let y = &light[s - 1];
        if !self.connectible(y) {
            return None;
        }
        if t == 1 {
            // Light tracing: a fresh sensor point toward y_{s−1}.
            if self.group.delta_direction() {
                return None;
            }
            let (ub, u, ue) = sampler.sensor_connection(s - 1);
            let sp = self.group.sample_point(ub, u, ue);
            let z0 = Vertex::sensor(&sp.point, sp.bin, false);
            c.sensor0 = Some(&z0);
            return self.join(y, &z0, sp.bin, &c, mis, counters);
        }
        let z = &eye[t - 1];
        if !self.connectible(z) {
            return None;
        }
        self.join(y, z, bin, &c, mis, counters)
    }

    /// Strategy (s, 0): light vertex y_{s−1} lies on the sensor's surface.
    pub fn hit_sensor(
        &self,
        light: &[Vertex],
        eye: &[Vertex],
        s: usize,
        mis: &mut MisScratch,
    ) -> Option<(u32, f64)> {
        let y = &light[s - 1];
        if y.kind != Kind::Surface {
            return None;
        }
        let prim = y.prim?;
        if Some(self.scene.geometry.prim(prim).owner) != self.group.intersectable_shape() {
            return None;
        }
        let hint = self.group.bin_at_surface(y.p, prim)?;
        let (b, we) = self.group.importance_at(y.p, y.n, hint, y.wo)?;
        if we == 0.0 {
            return None;
        }
        // W_e is per projected solid angle here, like L_e for s = 0.
        let c = Connection {
            light,
            eye,
            s,
            t: 0,
            light0: None,
            sensor0: None,
        };
        Some((b, y.beta * we * self.weight(&c, None, mis)))
    }
}

/// Sample a light by power and a point on it toward reference point `p`
/// (strategy s = 1). Returns the light vertex: its `pdf_fwd` is the origin
/// density P(light) × position density and its `beta` the inverse. Area
/// lights are sampled uniformly by area, the environment uniformly on the
/// sphere, a directional light along its fixed direction (discrete, like
/// a point light's position): the same densities as light subpaths use, so
/// MIS sees one density per strategy.
pub fn sample_light_toward(
    scene: &Scene,
    p: glam::DVec3,
    u_select: f64,
    u: [f64; 2],
) -> Option<Vertex> {
    let select = scene.lights.select.as_ref()?;
    // The choice's leftover precision picks the primitive of an area light.
    let (l, pmf, u_prim) = select.sample(u_select);
    let v = match &scene.lights.lights[l] {
        Light::Area(a) => {
            let pt = a.sample_point(&scene.geometry, u_prim, u);
            Vertex::light(l as u32, &pt, pmf * pt.pdf)
        }
        Light::Directional(dl) => Vertex::distant(l as u32, p, dl.toward_light(), pmf),
        Light::Point(_) | Light::Spot(_) => {
            let pt = EndpointPoint {
                p: scene.lights.lights[l].delta_position().unwrap_or_default(),
                n: None,
                prim: None,
                pdf: 1.0,
            };
            Vertex::light(l as u32, &pt, pmf)
        }
        Light::Environment(_) => {
            let pdf = pmf * warp::UNIFORM_SPHERE_PDF;
            Vertex::environment(p, warp::uniform_sphere(u), 1.0 / pdf, pdf)
        }
    };
    // A light point at the reference point itself has no direction.
    (v.is_infinite() || v.p != p).then_some(v)
}

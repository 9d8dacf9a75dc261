//! Joining a light subpath and an eye subpath by one edge into a complete
//! path: the contribution f/p of each (s, t) strategy with s, t ≥ 1
//! (docs/theory.md §6; Veach 1997 §10.2.1) times its MIS weight. The
//! strategies without an edge (s = 0, t = 0) are in `hits`.

use super::mis::{self, Connection, Edge};
use super::vertex::{Densities, Kind, Role, Vertex};
use super::{AllWeights, Counters, Estimator, WEIGHED_MAX_VERTICES};
use crate::bsdf::{PairEval, TransportMode};
use crate::endpoint::{abs_cos, EndpointPoint};
use crate::math::sampler::Sampler;
use crate::scene::Scene;
use crate::sensor::SensorGroup;
use glam::DVec3;
use std::cell::RefCell;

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
    /// Where to leave the weights of every strategy of each short path
    /// (the run's diagnostics), if asked for.
    pub(super) all_weights: Option<&'a RefCell<AllWeights>>,
    /// The band throughput vectors, in a scene whose bands share paths.
    pub(super) bands: Option<super::bands::BandCtx<'a>>,
}

impl Ctx<'_> {
    /// The MIS weight of connection `c` (with edge `e` if it has one,
    /// landing in `bin`): 1 for a strategy run alone, 1 or 0 for a
    /// two-vertex path in a direct-only bin ([`Ctx::direct_only`]), else
    /// the O(1) recursive weight. Unit
    /// tests also compute the explicit reference weight and compare
    /// ([`mis::reference::check`]).
    #[inline]
    pub(super) fn weight(
        &self,
        c: &Connection,
        e: Option<(&Vertex, &Vertex, &Edge)>,
        bin: u32,
    ) -> f64 {
        if self.direct_only(c, bin) {
            if let Some(cell) = self.all_weights {
                let out = &mut cell.borrow_mut().out;
                out.clear();
                out.extend_from_slice(&[1.0, 0.0, 0.0]);
            }
            return if c.s == 0 { 1.0 } else { 0.0 };
        }
        if let Some(cell) = self.all_weights {
            let all = &mut *cell.borrow_mut();
            if self.est.only.is_none() && c.s + c.t <= WEIGHED_MAX_VERTICES {
                // By an edge, from the densities the contribution has
                // evaluated already; a hit re-evaluates its two.
                match e {
                    Some(edge) => mis::reference::weights_edge(
                        self.dens,
                        self.est,
                        c,
                        edge,
                        &mut all.mis,
                        &mut all.out,
                    ),
                    None => {
                        mis::reference::weights(self.dens, self.est, c, &mut all.mis, &mut all.out)
                    }
                }
                #[cfg(test)]
                mis::reference::check_all(self.dens, self.est, c, &all.out);
            } else {
                all.out.clear();
            }
        }
        if self.est.only.is_some() {
            return 1.0;
        }
        let w = match e {
            Some((y, z, e)) => mis::weight_edge(self.dens, self.est, c, y, z, e),
            None => mis::weight_hit(self.dens, self.est, c),
        };
        #[cfg(test)]
        mis::reference::check(self.dens, self.est, c, w);
        w
    }

    /// Whether connection `c` makes a two-vertex path (a sensor point and
    /// an emitter point) in a bin that sees one uniform emitter over its
    /// whole footprint (`SensorGroup::uniform_emitter`): there strategy
    /// (0, 2) alone gets the path's MIS weight, 1, and (1, 1) and (2, 0)
    /// get 0. Weights need only sum to one over the strategies that can
    /// make each path, and (0, 2) can make every such path of the bin; the
    /// bin follows from the path, so every strategy agrees on it
    /// (docs/theory.md §6.2). (0, 2) is exact there, while (1, 1) splats
    /// light samples a few at a time: a camera looking at a lamp.
    #[inline]
    pub(super) fn direct_only(&self, c: &Connection, bin: u32) -> bool {
        c.s + c.t == 2
            && self
                .group
                .uniform_emitter
                .get(bin as usize)
                .is_some_and(|&u| u)
            && self.est.only.is_none()
            && self.est.strategies.allows(0, 2)
    }

    /// Radiance (a point or spot light's intensity, a directional light's
    /// irradiance) a light-endpoint vertex emits toward `w`: a light
    /// endpoint, the environment, or a surface point of an emitter that an
    /// eye subpath hit.
    #[inline]
    pub(super) fn emitted(&self, v: &Vertex, w: DVec3) -> f64 {
        match self.dens.light_of(v) {
            Some(l) => {
                let at = EndpointPoint {
                    p: v.p,
                    n: v.n,
                    prim: v.prim,
                    pdf: 0.0,
                };
                self.scene.lights.emitted(&self.scene.geometry, l, &at, w)
            }
            None => 0.0,
        }
    }

    /// A light-side connection end toward `w` (from y): its factor in the
    /// contribution (the BSDF at a surface, L_e at a light endpoint), its
    /// density of leaving toward `w` in its role, and (surfaces) its
    /// density of scattering from `w` back to its predecessor.
    #[inline]
    fn light_end(&self, y: &Vertex, w: DVec3) -> PairEval {
        match y.kind {
            Kind::Surface => self.surface_end(y, w, TransportMode::Importance),
            Kind::Light(_) | Kind::Escaped => PairEval {
                f: self.emitted(y, w),
                pdf: self
                    .dens
                    .pdf_dir(y, Role::LightEnd, w, w, TransportMode::Importance),
                pdf_rev: 0.0,
            },
            Kind::Sensor => PairEval::default(),
        }
    }

    /// The BSDF of surface vertex `v` for its own `wo` and `w`, both ways,
    /// its value for the transport `mode` of `v`'s subpath (the two differ
    /// only with a shading normal, docs/theory.md §11).
    #[inline]
    fn surface_end(&self, v: &Vertex, w: DVec3, mode: TransportMode) -> PairEval {
        match v.n {
            Some(n) => v.bsdf.eval_pair(n, v.wo, w, mode),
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
            _ => Some((bin, self.surface_end(z, w, TransportMode::Radiance))),
        }
    }

    /// Whether a subpath vertex can be an end of the connecting edge.
    #[inline]
    pub(super) fn connectible(&self, v: &Vertex) -> bool {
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
        if value == 0.0 || self.direct_only(c, bin) {
            // A direct-only bin's (1, 1) weighs 0: no shadow ray.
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
        if let Some(bands) = &self.bands {
            bands.join(self.scene, y, z, c.s, c.t, w);
        }
        let edge = Edge {
            to_z,
            to_y,
            y_pdf: ey.pdf,
            y_pdf_rev: ey.pdf_rev,
            z_pdf: ez.pdf,
            z_pdf_rev: ez.pdf_rev,
        };
        Some((bin, value * self.weight(c, Some((y, z, &edge)), bin)))
    }

    /// Strategy (s, t) with s, t ≥ 1: returns (bin, weighted contribution).
    pub fn connect(
        &self,
        light: &[Vertex],
        eye: &[Vertex],
        s: usize,
        t: usize,
        sampler: &mut Sampler,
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
        debug_assert!(s >= 1 && t >= 1);
        if s == 1 {
            // Next-event estimation: a fresh light sample toward z_{t−1}.
            let z = &eye[t - 1];
            if !self.connectible(z) {
                return None;
            }
            let (u_select, u) = sampler.nee(t - 1);
            let lp = self
                .scene
                .lights
                .sample_toward(&self.scene.geometry, z.p, u_select, u)?;
            let y0 = Vertex::light(&lp);
            c.light0 = Some(&y0);
            return self.join(&y0, z, bin, &c, counters);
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
            return self.join(y, &z0, sp.bin, &c, counters);
        }
        let z = &eye[t - 1];
        if !self.connectible(z) {
            return None;
        }
        self.join(y, z, bin, &c, counters)
    }
}

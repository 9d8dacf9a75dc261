//! Answering the sensors from the radiosity solution B: patches on scene
//! surfaces from the irradiance of their elements (exact aggregation),
//! virtual patches and probes by a final gather of the view factors (or
//! solid angles) from them to every element (Cohen & Wallace §9.3), meters
//! and cameras by rays through Gauss rules over their own importance
//! (radiance B/π of the element hit, flat per element).

use super::context::Ctx;
use super::direct::{delta_at, delta_on, environment};
use super::element::Geom;
use super::formfactor::{element_pair, point_to_element};
use super::mesh::{Element, Mesh};
use super::quadrature::rule;
use super::system::Solved;
use crate::geometry::{Ray, Shape};
use crate::light::Light;
use crate::math::warp;
use crate::sensor::meter::Meter;
use crate::sensor::patches::{PatchLayout, Patches};
use crate::sensor::probe::{ProbeKind, Probes};
use crate::sensor::{SensorGroup, SensorKind};
use glam::DVec3;
use rayon::prelude::*;
use std::f64::consts::PI;

/// One measurement from the fine and the coarse solution.
#[derive(Clone, Copy, Debug, Default)]
pub struct Answer {
    /// From the fine mesh (reported).
    pub fine: f64,
    /// From the coarse mesh (for the refinement estimate).
    pub coarse: f64,
    /// Estimated quadrature error of the gather itself (same unit).
    pub quadrature: f64,
    /// The smallest thin gap over the measured element sides [m]
    /// (`gap.rs`): the value cannot be trusted.
    pub gap: Option<f64>,
}

/// Everything a gather reads.
pub struct Gather<'a> {
    /// Integration context.
    pub ctx: &'a Ctx<'a>,
    /// The scene.
    pub scene: &'a crate::scene::Scene,
    /// The mesh.
    pub mesh: &'a Mesh,
    /// The solutions.
    pub solved: &'a Solved,
    /// Per element and side, its thin gap, if any (`gap.rs`).
    pub gaps: &'a [[Option<f64>; 2]],
}

impl Gather<'_> {
    /// Radiosity of an element side: fine, coarse, and the fine one's
    /// quadrature error [W m⁻²].
    fn b(&self, e: usize, side: usize) -> (f64, f64, f64) {
        let c = self.mesh.elems[e].coarse as usize;
        (
            self.solved.fine.b[e][side],
            self.solved.coarse.b[c][side],
            self.solved.b_error[e][side],
        )
    }

    /// Incident radiance along a ray: fine, coarse, and the fine one's
    /// quadrature error [W m⁻² sr⁻¹].
    pub fn radiance(&self, origin: DVec3, from: Option<u32>, w: DVec3) -> (f64, f64, f64) {
        let env = environment(self.scene);
        let Some(hit) = self.ctx.geometry.intersect(&Ray::new(origin, w), from) else {
            return (env, env, 0.0);
        };
        let side = usize::from(hit.n.dot(w) > 0.0);
        let Some(e) = self.mesh.element_at(hit.prim, hit.p) else {
            return (0.0, 0.0, 0.0);
        };
        let (f, c, d) = self.b(e as usize, side);
        (f / PI, c / PI, d / PI)
    }

    /// Answer every bin of a group.
    pub fn group(&self, g: &SensorGroup) -> Vec<Answer> {
        match &g.kind {
            SensorKind::Patches(p) if p.on_shape.is_some() => self.patches_on(p),
            SensorKind::Patches(p) => self.patches_virtual(p),
            SensorKind::Probe(p) => (0..p.bins())
                .into_par_iter()
                .map(|k| self.probe(p, k))
                .collect(),
            SensorKind::Meter(m) => vec![self.meter(m)],
            SensorKind::Camera(_) => (0..g.bins())
                .into_par_iter()
                .map(|k| self.pixel(g, k))
                .collect(),
        }
    }

    fn patches_on(&self, p: &Patches) -> Vec<Answer> {
        let prims: Vec<u32> = match &p.layout {
            PatchLayout::Grid { prim, .. } => prim.iter().copied().collect(),
            PatchLayout::Whole { first_prim, .. } | PatchLayout::PerTriangle { first_prim } => {
                (*first_prim..first_prim + p.prims.len() as u32).collect()
            }
        };
        let mut out = vec![Answer::default(); p.bins() as usize];
        let sides: &[usize] = if p.two_sided { &[0, 1] } else { &[0] };
        for prim in prims {
            let Some(r) = self.mesh.prim_elems.get(prim as usize) else {
                continue;
            };
            for e in r.clone() {
                let el = &self.mesh.elems[e as usize];
                let Some(bin) = p.bin_at(el.geom.center(), prim) else {
                    continue;
                };
                let c = el.coarse as usize;
                out[bin as usize].quadrature += el.area * self.solved.direct_error[e as usize];
                for &s in sides {
                    if let Some(h) = self.gaps.get(e as usize).and_then(|g| g[s]) {
                        let a = &mut out[bin as usize];
                        a.gap = Some(a.gap.map_or(h, |x: f64| x.min(h)));
                    }
                    out[bin as usize].quadrature += el.area * self.solved.h_error[e as usize][s];
                    out[bin as usize].fine += el.area * self.solved.fine.h[e as usize][s];
                    out[bin as usize].coarse += el.area * self.solved.coarse.h[c][s];
                }
            }
        }
        for (k, a) in out.iter_mut().enumerate() {
            a.fine *= p.weights[k];
            a.coarse *= p.weights[k];
            a.quadrature *= p.weights[k];
        }
        out
    }

    fn patches_virtual(&self, p: &Patches) -> Vec<Answer> {
        let PatchLayout::Grid {
            rect: Shape::Rectangle { center, u, v },
            nu,
            nv,
            ..
        } = p.layout
        else {
            return vec![Answer::default(); p.bins() as usize];
        };
        let (e1, e2) = (2.0 * u / nu as f64, 2.0 * v / nv as f64);
        let c0 = center - u - v;
        let env = environment(self.scene);
        (0..nu * nv)
            .into_par_iter()
            .map(|bin| {
                let (i, j) = (bin % nu, bin / nu);
                let geom = Geom::Quad {
                    corner: c0 + i as f64 * e1 + j as f64 * e2,
                    e1,
                    e2,
                };
                let cell = Element {
                    geom,
                    area: geom.area(),
                    prim: None,
                    shape: None,
                    rho: 0.0,
                    emit: [0.0; 2],
                    coarse: 0,
                };
                let sides = [true, p.two_sided];
                let mut a = Answer::default();
                let mut closure = [0.0; 2];
                for (k, el) in self.mesh.elems.iter().enumerate() {
                    let (v, err) = element_pair(self.ctx, &cell, el, sides);
                    for (s, row) in v.iter().enumerate() {
                        for (sj, val) in row.iter().enumerate() {
                            let (bf, bc, db) = self.b(k, sj);
                            a.fine += val * bf;
                            a.coarse += val * bc;
                            a.quadrature += err * bf.abs().max(bc.abs()) + val.abs() * db;
                            closure[s] += val;
                        }
                    }
                }
                let (dir, derr) = delta_on(self.ctx, self.scene, &cell);
                let mut extra = 0.0;
                for s in 0..2 {
                    if sides[s] {
                        extra += dir[s] + env * PI * (1.0 - closure[s] / cell.area).max(0.0);
                    }
                }
                a.fine = a.fine / cell.area + extra;
                a.coarse = a.coarse / cell.area + extra;
                a.quadrature = a.quadrature / cell.area + derr;
                // Irradiance (weight 1/A) or flux (weight 1).
                let k = p.weights[bin as usize] * cell.area;
                a.fine *= k;
                a.coarse *= k;
                a.quadrature *= k;
                a
            })
            .collect()
    }

    fn probe(&self, p: &Probes, k: u32) -> Answer {
        let x = p.positions[k as usize];
        let n = match &p.kind {
            ProbeKind::Irradiance { normals } => Some(normals[k as usize]),
            ProbeKind::Fluence => None,
        };
        let env = environment(self.scene);
        let mut a = Answer::default();
        let mut seen = 0.0;
        let mut seen_err = 0.0;
        for (j, el) in self.mesh.elems.iter().enumerate() {
            let (v, err) = point_to_element(self.ctx, x, n, None, el);
            seen_err += err;
            for (s, val) in v.iter().enumerate() {
                if *val == 0.0 {
                    continue;
                }
                let (bf, bc, db) = self.b(j, s);
                // Irradiance Σ F B; fluence Σ Ω B/π.
                let k = if n.is_some() { 1.0 } else { 1.0 / PI };
                a.fine += k * val * bf;
                a.coarse += k * val * bc;
                a.quadrature += k * (err * bf.abs().max(bc.abs()) + val.abs() * db);
                seen += val;
            }
        }
        let mut direct = 0.0;
        for l in &self.scene.lights.lights {
            direct += match n {
                Some(n) => delta_at(self.ctx, l, x, n, None)[0],
                None => fluence_direct(self.ctx, l, x),
            };
        }
        let (sky, sky_err) = match n {
            Some(_) => (env * PI * (1.0 - seen).max(0.0), env * PI * seen_err),
            None => (env * (4.0 * PI - seen).max(0.0), env * seen_err),
        };
        a.quadrature += sky_err;
        a.fine += direct + sky;
        a.coarse += direct + sky;
        a
    }

    fn meter(&self, m: &Meter) -> Answer {
        let x = m.position;
        if m.is_delta() {
            let (f, c, d) = self.radiance(x, None, m.direction);
            return Answer {
                fine: f,
                coarse: c,
                quadrature: d,
                gap: None,
            };
        }
        let at = |q: usize| {
            let (nodes, w) = rule(q);
            let mut s = (0.0, 0.0, 0.0);
            for (a, wa) in nodes.iter().zip(w) {
                for (b, wb) in nodes.iter().zip(w) {
                    let d = warp::uniform_cone(m.direction, m.half_angle, [*a, *b]);
                    let (f, c, e) = self.radiance(x, None, d);
                    s.0 += wa * wb * f;
                    s.1 += wa * wb * c;
                    s.2 += wa * wb * e;
                }
            }
            s
        };
        let (lo, hi) = (at(16), at(32));
        let mut direct = 0.0;
        for l in &self.scene.lights.lights {
            direct += cone_direct(self.ctx, l, m, x);
        }
        Answer {
            fine: hi.0 + direct,
            coarse: hi.1 + direct,
            quadrature: (hi.0 - lo.0).abs() + hi.2,
            gap: None,
        }
    }

    fn pixel(&self, g: &SensorGroup, bin: u32) -> Answer {
        let n_bins = g.bins() as f64;
        let at = |q: usize| {
            let (nodes, w) = rule(q);
            let lens: Vec<([f64; 2], f64)> = match &g.kind {
                SensorKind::Camera(c) if c.aperture_radius > 0.0 => {
                    let mut v = Vec::new();
                    for (a, wa) in nodes.iter().zip(w) {
                        for (b, wb) in nodes.iter().zip(w) {
                            v.push(([*a, *b], wa * wb));
                        }
                    }
                    v
                }
                _ => vec![([0.5, 0.5], 1.0)],
            };
            let mut s = (0.0, 0.0, 0.0);
            for (ul, wl) in &lens {
                let pt = g.sample_in_bin(bin, *ul, 0.5);
                for (a, wa) in nodes.iter().zip(w) {
                    for (b, wb) in nodes.iter().zip(w) {
                        let Some(d) = g.sample_dir(bin, &pt, [*a, *b]) else {
                            continue;
                        };
                        if d.pdf <= 0.0 {
                            continue;
                        }
                        let k = d.value * crate::endpoint::abs_cos(pt.n, d.w)
                            / (pt.pdf * d.pdf * n_bins);
                        let (f, c, e) = self.radiance(pt.p, pt.prim, d.w);
                        s.0 += wl * wa * wb * k * f;
                        s.1 += wl * wa * wb * k * c;
                        s.2 += wl * wa * wb * k.abs() * e;
                    }
                }
            }
            s
        };
        let (lo, hi) = (at(2), at(4));
        Answer {
            fine: hi.0,
            coarse: hi.1,
            quadrature: (hi.0 - lo.0).abs() + hi.2,
            gap: None,
        }
    }
}

/// Fluence at a free point from one delta light [W m⁻²].
fn fluence_direct(ctx: &Ctx, l: &Light, x: DVec3) -> f64 {
    let g = ctx.geometry;
    if let Some(pos) = l.delta_position() {
        let d = x - pos;
        let r2 = d.length_squared();
        return if r2 > 0.0 && g.visible(x, None, pos, None) {
            l.intensity_toward(d / r2.sqrt()) / r2
        } else {
            0.0
        };
    }
    match l {
        Light::Directional(d) if g.escapes(x, None, d.toward_light()) => d.irradiance,
        _ => 0.0,
    }
}

/// A delta light's share of a cone meter's mean radiance (1/Ω) ∫ L dω.
fn cone_direct(ctx: &Ctx, l: &Light, m: &Meter, x: DVec3) -> f64 {
    let w = match (l, l.delta_position()) {
        (_, Some(pos)) => (pos - x).normalize_or_zero(),
        (Light::Directional(d), None) => d.toward_light(),
        _ => return 0.0,
    };
    if w.dot(m.direction) < m.cos_half_angle {
        return 0.0;
    }
    fluence_direct(ctx, l, x) / m.solid_angle
}

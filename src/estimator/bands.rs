//! Band throughput vectors: in a scene whose bands share paths
//! (`scene/bands.rs`), each contribution f/p of the sampling scene also
//! carries, per band b, the factor that turns it into band b's,
//!
//!   f_b(x̄)/f(x̄) = L_b/L · Π_{vertices} f_b(wo, wi)/f(wo, wi) ≤ 1,
//!
//! the light's emission ratio times the BSDF ratio at every scattering
//! vertex ([`crate::bsdf::Bsdf::band_ratio`]; geometry, sensor importance
//! and every density are the same in all bands). Each subpath keeps the
//! prefix product up to each vertex (the ratios of its vertices' sampled
//! directions, as β keeps their f·cos/p), and a strategy multiplies the two
//! prefixes by the ratios at the ends its edge joins. The MIS weights are
//! the sampling scene's, the same for every band: any weights that sum to
//! one keep each band unbiased (Veach 1997 §9.2).

use super::vertex::{Kind, Vertex};
use crate::scene::bands::BandTables;
use crate::scene::Scene;
use glam::DVec3;
use std::cell::RefCell;

/// The per-thread buffers of the band vectors: the hot loop allocates
/// nothing once they have grown.
#[derive(Default)]
pub struct BandScratch {
    /// Eye subpath: per vertex × B, the prefix ratios.
    pub(super) eye: Vec<f64>,
    /// Light subpath: per vertex × B, the prefix ratios.
    pub(super) light: Vec<f64>,
    /// The band ratios of the contribution at hand.
    pub(super) out: RefCell<Vec<f64>>,
}

/// What a connection reads of the band vectors.
pub(super) struct BandCtx<'a> {
    pub(super) tables: &'a BandTables,
    pub(super) eye: &'a [f64],
    pub(super) light: &'a [f64],
    pub(super) out: &'a RefCell<Vec<f64>>,
}

/// The BSDF ratios of surface vertex `v` scattering from its `wo` into
/// `wi`, multiplied into `acc`.
#[inline]
fn scatter(scene: &Scene, tables: &BandTables, v: &Vertex, wi: DVec3, acc: &mut [f64]) {
    let Some(prim) = v.prim else {
        return;
    };
    let r = tables.reflectances(scene.material_of_prim(prim));
    for (a, &rb) in acc.iter_mut().zip(r) {
        *a *= v.bsdf.bsdf.band_ratio(rb, v.wo, wi);
    }
}

/// Fill `out` with the prefix ratios of subpath `verts`: at its endpoint
/// 1 (a sensor) or the light's emission ratios, then at each vertex the
/// product of its predecessors' ratios for the directions they sampled.
pub(super) fn prefix(scene: &Scene, tables: &BandTables, verts: &[Vertex], out: &mut Vec<f64>) {
    let b = tables.count;
    out.clear();
    out.resize(verts.len() * b, 1.0);
    let Some(v0) = verts.first() else {
        return;
    };
    if let Kind::Light(l) = v0.kind {
        out[..b].copy_from_slice(tables.emissions(l));
    }
    for i in 1..verts.len() {
        let (done, next) = out.split_at_mut(i * b);
        let acc = &mut next[..b];
        acc.copy_from_slice(&done[(i - 1) * b..]);
        let prev = &verts[i - 1];
        if prev.kind == Kind::Surface {
            // The direction `prev` sampled: toward this vertex (an escaped
            // vertex's `wo` points away from the scene, the others' back).
            let v = &verts[i];
            let wi = if v.kind == Kind::Escaped { v.wo } else { -v.wo };
            scatter(scene, tables, prev, wi, acc);
        }
    }
}

impl BandCtx<'_> {
    /// The ratios of one end of a connection: subpath prefix `pre` of
    /// vertex `k`, times its scattering toward `w` (a surface) or its
    /// emission ratio (a fresh light endpoint), into `acc`.
    #[inline]
    fn end(&self, scene: &Scene, pre: &[f64], k: usize, v: &Vertex, w: DVec3, acc: &mut [f64]) {
        let b = self.tables.count;
        match v.kind {
            Kind::Surface => {
                for (a, p) in acc.iter_mut().zip(&pre[k * b..(k + 1) * b]) {
                    *a *= p;
                }
                scatter(scene, self.tables, v, w, acc);
            }
            Kind::Light(l) => {
                for (a, e) in acc.iter_mut().zip(self.tables.emissions(l)) {
                    *a *= e;
                }
            }
            Kind::Sensor | Kind::Escaped => {}
        }
    }

    /// The ratios of the path made by joining light vertex `y` (index
    /// s − 1 of its subpath, or a fresh light sample) and eye vertex `z`
    /// (index t − 1, or a fresh sensor point) along `w`, from z toward y.
    /// Out of line, as the two below: the grey loop only tests for them.
    #[inline(never)]
    pub(super) fn join(&self, scene: &Scene, y: &Vertex, z: &Vertex, s: usize, t: usize, w: DVec3) {
        let out = &mut *self.out.borrow_mut();
        out.clear();
        out.resize(self.tables.count, 1.0);
        self.end(scene, self.light, s - 1, y, -w, out);
        self.end(scene, self.eye, t - 1, z, w, out);
    }

    /// The ratios of eye subpath vertex `t − 1` finding light `l` by
    /// itself (s = 0).
    #[inline(never)]
    pub(super) fn hit_light(&self, l: Option<u32>, t: usize) {
        let b = self.tables.count;
        let out = &mut *self.out.borrow_mut();
        out.clear();
        let Some(l) = l else {
            out.resize(b, 0.0);
            return;
        };
        out.extend(
            self.eye[(t - 1) * b..t * b]
                .iter()
                .zip(self.tables.emissions(l))
                .map(|(p, e)| p * e),
        );
    }

    /// The ratios of light subpath vertex `s − 1` landing on the sensor
    /// by itself (t = 0): its prefix (W_e is the same in every band).
    #[inline(never)]
    pub(super) fn hit_sensor(&self, s: usize) {
        let b = self.tables.count;
        let out = &mut *self.out.borrow_mut();
        out.clear();
        out.extend_from_slice(&self.light[(s - 1) * b..s * b]);
    }
}

//! Thin gaps: an element side with another surface parallel to it, a
//! small fraction of the element's size away, covering most of it (a lamp
//! 1 mm under the ceiling). Light reaches such an element only through the
//! gap, from points within a few gap heights of the covering surface's
//! edge and at grazing angles: a boundary layer of width ~ the gap height,
//! which no Gauss rule over the element resolves and whose part the
//! refinement estimate |v_h − v_2h| cannot see either (both meshes miss
//! it). The radiosity of such a side, and a patch measured on it, is
//! therefore reported `unconverged` (docs/radiosity.md, "Thin gaps")
//! rather than as a value with a discretisation error that is too small.
//!
//! The test, per element side: rays along the side's normal from the
//! element's Gauss points of order [`ORDER`] (where the quadrature looks)
//! find the nearest surface in front. The side is in a thin gap when at
//! least [`COVERED`] of them meet one between [`TOUCHING`] and [`CLOSE`]
//! times the element's size away, and the heights they meet are alike
//! (the largest at most twice the smallest: a parallel surface, not a
//! sphere touching the floor, whose height grows with the square of the
//! distance from the contact and whose shadow the quadrature resolves). A
//! surface closer than [`TOUCHING`] lies on the element: no light passes,
//! and the value 0 is right.

use super::context::Ctx;
use super::mesh::Mesh;
use super::quadrature::rule;
use crate::geometry::Ray;
use rayon::prelude::*;

/// The Gauss order of the probe points per parameter (16 points).
const ORDER: usize = 4;

/// A surface nearer than this fraction of the element's size is close.
const CLOSE: f64 = 0.25;

/// A surface nearer than this fraction of the element's size touches it.
const TOUCHING: f64 = 1e-4;

/// The fraction of the probe points that must meet a close surface.
const COVERED: f64 = 0.75;

/// Per element of `mesh`, per side (front, back): the height of the thin
/// gap in front of that side [m], if it is in one (see the module
/// documentation). Curved elements (sphere cells) are never in one: their
/// normals diverge, and a surface parallel to them at a small distance is
/// another sphere's cell, whose exchange the quadrature resolves.
pub fn find(ctx: &Ctx, mesh: &Mesh) -> Vec<[Option<f64>; 2]> {
    let (nodes, _) = rule(ORDER);
    mesh.elems
        .par_iter()
        .map(|el| {
            let mut out = [None; 2];
            if el.geom.plane_normal().is_none() {
                return out;
            }
            let size = el.geom.size();
            for (side, slot) in out.iter_mut().enumerate() {
                let sign = if side == 0 { 1.0 } else { -1.0 };
                let (mut n, mut lo, mut hi) = (0usize, f64::INFINITY, 0.0f64);
                for &s in nodes {
                    for &t in nodes {
                        let q = el.geom.at(s, t);
                        let Some(hit) = ctx.geometry.intersect(&Ray::new(q.p, sign * q.n), el.prim)
                        else {
                            continue;
                        };
                        if hit.t <= CLOSE * size {
                            n += 1;
                            lo = lo.min(hit.t);
                            hi = hi.max(hit.t);
                        }
                    }
                }
                let probes = (nodes.len() * nodes.len()) as f64;
                if n as f64 >= COVERED * probes && lo > TOUCHING * size && hi <= 2.0 * lo {
                    *slot = Some(lo);
                }
            }
            out
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lamp 1 mm under a ceiling covers the ceiling's elements behind
    /// it (a gap of 1 mm, found on their front side); a sphere resting on
    /// a floor does not put the floor's elements in a gap, nor does a
    /// box face lying on the floor, nor open space.
    #[test]
    fn a_lamp_under_a_ceiling_is_a_gap_and_a_resting_ball_is_not() {
        let scene_text = r#"{ "materials": { "w": { "type": "diffuse", "reflectance": 0.5 } },
          "shapes": [
            { "name": "ceiling", "type": "rectangle", "center": [0, 0, 1], "u": [0.5, 0, 0], "v": [0, -0.5, 0], "material": "w" },
            { "name": "lamp", "type": "rectangle", "center": [0, 0, 0.999], "u": [0.2, 0, 0], "v": [0, 0.2, 0], "material": "w", "emission": { "radiance": 1 } },
            { "name": "floor", "type": "rectangle", "center": [0, 0, 0], "u": [0.5, 0, 0], "v": [0, 0.5, 0], "material": "w" },
            { "name": "ball", "type": "sphere", "center": [0.25, 0.25, 0.1], "radius": 0.1, "material": "w" },
            { "name": "tile", "type": "rectangle", "center": [-0.25, -0.25, 0], "u": [0.1, 0, 0], "v": [0, -0.1, 0], "material": "w" } ] }"#;
        let sensors = r#"{ "sensors": [ { "name": "p", "type": "irradiance_probe", "points": [ { "position": [0, 0, 0.5], "normal": [0, 0, 1] } ] } ] }"#;
        let scene =
            crate::scene::load_texts(scene_text, "s.json", sensors, "n.json").expect("scene");
        let p = super::super::Problem {
            scene_file: "s.json",
            sensors_file: "n.json",
        };
        let mesh = super::super::mesh::build(&scene, &p, 0.1).expect("mesh");
        let ctx = Ctx::new(&scene.geometry, 1e-3, 1e-9, 8);
        let gaps = find(&ctx, &mesh);
        let shape =
            |e: usize| super::super::mesh::shape_name(&scene, mesh.elems[e].shape.expect("shape"));
        let mut ceiling_gaps = 0;
        for (e, g) in gaps.iter().enumerate() {
            let c = mesh.elems[e].geom.center();
            match shape(e) {
                "ceiling" if c.x.abs() < 0.18 && c.y.abs() < 0.18 => {
                    let h = g[0].expect("a ceiling element behind the lamp is in a gap");
                    assert!((h - 0.001).abs() < 1e-6, "{h}");
                    assert!(g[1].is_none());
                    ceiling_gaps += 1;
                }
                "ceiling" if c.x.abs() > 0.22 || c.y.abs() > 0.22 => {
                    assert_eq!(*g, [None; 2], "{c}")
                }
                "floor" | "ball" | "tile" => assert_eq!(*g, [None; 2], "{} at {c}", shape(e)),
                _ => {}
            }
        }
        // The lamp covers 8 × 8 of the ceiling's 20 × 20 fine elements.
        assert_eq!(ceiling_gaps, 64);
    }
}

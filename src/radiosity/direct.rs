//! Direct irradiance from the delta and distant lights [W m⁻²]: point,
//! spot, goniometric and directional lights with shadows, and the environment through
//! the view factors (a side of element i sees the sky over the fraction
//! 1 − Σ_j F_ij of its hemisphere, so it receives π L (1 − Σ_j F_ij):
//! exact to the accuracy of the view factors; Cohen & Wallace §2.5 for the
//! closure relation).

use super::context::{strictly_inside, Ctx};
use super::element::QPoint;
use super::exact;
use super::mesh::Element;
use super::quadrature::rule;
use crate::light::Light;
use crate::scene::Scene;
use glam::DVec3;

/// (value, error estimate) per side.
pub type Sided = ([f64; 2], f64);

/// ∫ f dA / A over an element by Gauss rules of rising order until two
/// successive orders agree to the context's target.
pub fn mean_over(ctx: &Ctx, e: &Element, f: &dyn Fn(&QPoint) -> [f64; 2]) -> Sided {
    let q_at = |q: usize| {
        let (x, w) = rule(q);
        let mut s = [0.0; 2];
        for (a, wa) in x.iter().zip(w) {
            for (b, wb) in x.iter().zip(w) {
                let p = e.geom.at(*a, *b);
                let v = f(&p);
                s[0] += wa * wb * p.jac * v[0];
                s[1] += wa * wb * p.jac * v[1];
            }
        }
        [s[0] / e.area, s[1] / e.area]
    };
    // From orders 4, 8 and 16, and two successive agreements: a shadow
    // edge or the kink of a spot's falloff (C¹, not C²) can make two
    // orders agree by chance closer than either is to the integral (the
    // spot case of docs/validation.md was 2.4 times beyond |Q₈ − Q₄|).
    let mut older = q_at(4);
    let mut prev = q_at(8);
    let mut q = 16;
    let diff = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).abs().max((a[1] - b[1]).abs());
    loop {
        let cur = q_at(q);
        let err = diff(cur, prev).max(diff(prev, older));
        let big = cur[0].abs().max(cur[1].abs());
        // Direct light is linear in the element count: held to 1e-6.
        if err <= ctx.target_rel.min(1e-6) * big + 1e-12 * big || q >= 64 {
            return (cur, err);
        }
        older = prev;
        prev = cur;
        q *= 2;
    }
}

/// Irradiance at a point of a surface (front normal `n`, on primitive
/// `prim` or free) per side from one delta light (point, spot,
/// goniometric: its intensity toward the point; directional); 0 for the
/// others.
pub fn delta_at(ctx: &Ctx, light: &Light, p: DVec3, n: DVec3, prim: Option<u32>) -> [f64; 2] {
    let g = ctx.geometry;
    let mut out = [0.0; 2];
    match light {
        Light::Point(_) | Light::Spot(_) | Light::Goniometric(_) => {
            let Some(pos) = light.delta_position() else {
                return out;
            };
            let Some(w) = (p - pos).try_normalize() else {
                return out;
            };
            let intensity = light.intensity_toward(w);
            let d = pos - p;
            let r2 = d.length_squared();
            let c = n.dot(d) / r2.sqrt();
            // A sphere's inside (c < 0) is lit only from within its ball,
            // its outside only from without: the shadow ray skips the
            // sphere itself.
            let wrong_side = ctx
                .sphere_of(prim)
                .is_some_and(|(cs, rs)| (c < 0.0) != strictly_inside(pos, cs, rs));
            if r2 == 0.0
                || c == 0.0
                || intensity == 0.0
                || wrong_side
                || !g.visible(p, prim, pos, None)
            {
                return out;
            }
            out[usize::from(c < 0.0)] = intensity * c.abs() / r2;
        }
        Light::Directional(l) => {
            let w = l.toward_light();
            let c = n.dot(w);
            // Never a sphere's inside (c < 0 there is the far side).
            let inside = c < 0.0 && ctx.sphere_of(prim).is_some();
            if c != 0.0 && !inside && g.escapes(p, prim, w) {
                out[usize::from(c < 0.0)] = l.irradiance * c.abs();
            }
        }
        _ => {}
    }
    out
}

/// Mean direct irradiance per side of an element from the delta lights.
pub fn delta_on(ctx: &Ctx, scene: &Scene, e: &Element) -> Sided {
    let mut total = [0.0; 2];
    let mut err = 0.0;
    for light in &scene.lights.lights {
        // Closed forms, when nothing can cast a shadow: a point light on a
        // polygon gives I Ω / A (Ω its solid angle); a directional light
        // E |cos| on a plane.
        let mut hull = e.geom.hull();
        let exact_val = match light {
            Light::Point(l) => {
                hull.push(l.position);
                match (e.geom.polygon(), e.geom.plane_normal()) {
                    (Some(poly), Some(n)) if !ctx.may_block(&hull, [e.prim, None]) => {
                        let c = n.dot(l.position - e.geom.center());
                        let mut v = [0.0; 2];
                        v[usize::from(c < 0.0)] =
                            l.intensity * exact::polygon_solid_angle(l.position, &poly) / e.area;
                        Some(v)
                    }
                    _ => None,
                }
            }
            Light::Directional(l) => {
                let far = 4.0 * ctx.geometry_diagonal();
                let n: Vec<DVec3> = hull.iter().map(|p| *p - far * l.direction).collect();
                hull.extend(n);
                match e.geom.plane_normal() {
                    Some(n) if !ctx.may_block(&hull, [e.prim, None]) => {
                        let c = n.dot(l.toward_light());
                        let mut v = [0.0; 2];
                        v[usize::from(c < 0.0)] = l.irradiance * c.abs();
                        Some(v)
                    }
                    _ => None,
                }
            }
            Light::Spot(_) | Light::Goniometric(_) => None,
            _ => Some([0.0; 2]),
        };
        let (v, er) = match exact_val {
            Some(v) => (v, 0.0),
            None => mean_over(ctx, e, &|q: &QPoint| delta_at(ctx, light, q.p, q.n, e.prim)),
        };
        total[0] += v[0];
        total[1] += v[1];
        err += er;
    }
    (total, err)
}

/// The environment's radiance L [W m⁻² sr⁻¹] (0 without one).
pub fn environment(scene: &Scene) -> f64 {
    scene
        .lights
        .lights
        .iter()
        .map(|l| match l {
            Light::Environment(e) => e.radiance,
            _ => 0.0,
        })
        .sum()
}

//! View factors between elements and from points to elements, with
//! visibility: the closed forms of `exact.rs` where the configuration is
//! one of them and provably unoccluded, Gauss–Legendre product rules
//! elsewhere (with BVH shadow rays when something may block), each with an
//! error estimate: the difference between the rule of order q and q/2,
//! raised until it meets the target (docs/radiosity.md, "View factors").
//!
//! F_ij = (1/A_i) ∫_i ∫_j cos θ_i cos θ_j V / (π r²) dA_j dA_i
//! (Cohen & Wallace eq. 2.2). Sides: 0 is the front (the side the normal
//! points to), 1 the back; a sphere's front is its outside, its back its
//! inside, which is seen only from within its ball (the shadow rays skip
//! the primitives at both ends, so the sphere itself would not block a
//! view of its inside from outside: the ball test does).

use super::context::Ctx;
use super::context::{box_meets_ball, strictly_inside};
use super::element::{Geom, QPoint};
use super::exact;
use super::mesh::Element;
use super::quadrature::rule;
use glam::DVec3;
use std::f64::consts::PI;

/// A per-side pair of values: index = side of the *target* element.
pub type Sides = [f64; 2];

/// A_i F_ij between two cells of one sphere's inside, nothing blocking:
/// from any point of the inside, cos θ_x = cos θ_y = r / 2R, so the
/// kernel cos θ_x cos θ_y / (π r²) is 1 / (4π R²) whatever the distance,
/// and A_i F_ij = A_i A_j / (4π R²) (the self pair included; Siegel &
/// Howell, the sphere's inside exchanges with itself uniformly).
fn inside_pair(ai: f64, aj: f64, r: f64) -> f64 {
    ai * aj / (4.0 * PI * r * r)
}

/// The target side of element `j` seen along `d` (from the viewer to the
/// point of `j` with normal `nj`): front if the front faces the viewer.
#[inline]
fn side_seen(nj: DVec3, d: DVec3) -> usize {
    usize::from(nj.dot(d) >= 0.0)
}

/// Point-to-element integral by a Gauss rule of order `q`: the view factor
/// (`n` = Some(normal of the receiving side)) or the solid angle [sr]
/// (`n` = None), per side of `j`.
fn point_gauss(
    ctx: &Ctx,
    x: DVec3,
    n: Option<DVec3>,
    from: Option<u32>,
    j: &Element,
    occluded: bool,
    q: usize,
) -> Sides {
    point_gauss_at(ctx, x, n, from, j, occluded, &nodes_of(&j.geom, q))
}

/// The Gauss points of order q of an element, with weight × Jacobian.
fn nodes_of(g: &Geom, q: usize) -> Vec<(QPoint, f64)> {
    let (nodes, w) = rule(q);
    let mut out = Vec::with_capacity(nodes.len() * nodes.len());
    for (s, ws) in nodes.iter().zip(w) {
        for (t, wt) in nodes.iter().zip(w) {
            let p = g.at(*s, *t);
            out.push((p, ws * wt * p.jac));
        }
    }
    out
}

/// [`point_gauss`] on precomputed points of `j`.
fn point_gauss_at(
    ctx: &Ctx,
    x: DVec3,
    n: Option<DVec3>,
    from: Option<u32>,
    j: &Element,
    occluded: bool,
    pts: &[(QPoint, f64)],
) -> Sides {
    let target_ball = match j.geom {
        Geom::SphereCell { center, radius, .. } => Some((center, radius)),
        _ => None,
    };
    // A viewer on a sphere's inside (its normal pointing inward) sees only
    // points on that sphere or within its ball.
    let viewer_ball = match (n, ctx.sphere_of(from)) {
        (Some(n), Some((c, r))) if n.dot(x - c) < 0.0 => Some((c, r)),
        _ => None,
    };
    let mut out = [0.0; 2];
    if let (Some((_, r)), Some(_)) = (target_ball, n) {
        if from.is_some() && from == j.prim {
            // Both on one sphere: the outside sees none of its own points,
            // the inside all of them with the constant kernel of
            // [`inside_pair`] (coincident nodes of the self pair included).
            if viewer_ball.is_none() {
                return out;
            }
            let k = 1.0 / (4.0 * PI * r * r);
            for (QPoint { p, .. }, wj) in pts {
                if occluded && *p != x && !ctx.visible(x, from, *p, j.prim) {
                    continue;
                }
                out[1] += wj * k;
            }
            return out;
        }
    }
    let sees_inside = target_ball.is_some_and(|(c, r)| strictly_inside(x, c, r));
    for (QPoint { p, n: nj, .. }, wj) in pts {
        let (p, nj) = (*p, *nj);
        let d = p - x;
        let r2 = d.length_squared();
        if r2 == 0.0 {
            continue;
        }
        let r = r2.sqrt();
        let cx = match n {
            Some(n) => n.dot(d) / r,
            None => 1.0,
        };
        let cy = nj.dot(d) / r;
        let side = side_seen(nj, d);
        if cx <= 0.0 || cy == 0.0 || (target_ball.is_some() && side == 1 && !sees_inside) {
            continue;
        }
        if viewer_ball.is_some_and(|(c, rb)| !strictly_inside(p, c, rb)) {
            continue;
        }
        if occluded && !ctx.visible(x, from, p, j.prim) {
            continue;
        }
        let k = if n.is_some() {
            cx * cy.abs() / (PI * r2)
        } else {
            cy.abs() / r2
        };
        out[side] += wj * k;
    }
    out
}

/// A whole sphere seen from an outside point `x`: the solid angle
/// 2π(1 − cos α), sin α = r/d, or the view factor from a differential
/// element with normal `n`, (1/π) ∫_cone max(0, n·ω) dω, integrated over
/// the azimuth in closed form (∫₀^{2π} max(0, a + b cos ψ) dψ) and over the
/// cone's polar angle by a 64-point Gauss rule split where the horizon
/// starts to cut. When the sphere is wholly above the horizon this is the
/// closed form cos φ (r/d)² (Howell's catalogue, section B, differential
/// element to a sphere).
fn point_sphere(x: DVec3, n: Option<DVec3>, center: DVec3, r: f64) -> Option<f64> {
    let d = center - x;
    let dist = d.length();
    if dist <= r {
        return None;
    }
    let w = d / dist;
    let sin_a = r / dist;
    let cos_a = (1.0 - sin_a * sin_a).sqrt();
    let Some(n) = n else {
        return Some(2.0 * PI * sin_a * sin_a / (1.0 + cos_a));
    };
    let nw = n.dot(w);
    let nperp = (1.0 - nw * nw).max(0.0).sqrt();
    let alpha = sin_a.asin();
    // Wholly above the horizon: cos φ (r/d)².
    if nw >= 0.0 && nw.acos() + alpha <= 0.5 * PI {
        return Some(nw * sin_a * sin_a);
    }
    if nw <= 0.0 && (-nw).acos() + alpha <= 0.5 * PI {
        return Some(0.0);
    }
    // I(θ) = ∫ max(0, a + b cos ψ) dψ with a = cos θ n_w, b = sin θ n_⊥.
    let inner = |t: f64| {
        let (a, b) = (t.cos() * nw, t.sin() * nperp);
        if a >= b {
            2.0 * PI * a
        } else if a <= -b {
            0.0
        } else {
            let psi = (-a / b).acos();
            2.0 * (a * psi + b * psi.sin())
        }
    };
    // The kink a = ±b: tan θ = |n_w| / n_⊥.
    let kink = (nw.abs() / nperp.max(f64::MIN_POSITIVE)).atan();
    let mut cuts = vec![0.0, alpha];
    if kink > 0.0 && kink < alpha {
        cuts.insert(1, kink);
    }
    let (nodes, wts) = super::quadrature::rule(64);
    let mut f = 0.0;
    for k in 0..cuts.len() - 1 {
        let (lo, hi) = (cuts[k], cuts[k + 1]);
        for (t, wt) in nodes.iter().zip(wts) {
            let th = lo + t * (hi - lo);
            f += wt * (hi - lo) * th.sin() * inner(th);
        }
    }
    Some(f / PI)
}

/// The exact point-to-element value, if the element is a polygon, a whole
/// disk in a parallel plane or a whole sphere and nothing can block.
fn point_exact(x: DVec3, n: Option<DVec3>, j: &Element) -> Option<Sides> {
    if let Geom::SphereCell {
        center,
        radius,
        z,
        phi,
    } = j.geom
    {
        if z == [-1.0, 1.0] && phi == [0.0, 2.0 * PI] {
            return point_sphere(x, n, center, radius).map(|v| [v, 0.0]);
        }
        return None;
    }
    let nj = j.geom.plane_normal()?;
    let c = j.geom.center();
    let side = side_seen(nj, c - x);
    let h = nj.dot(x - c).abs();
    let mut out = [0.0; 2];
    if let Some(mut poly) = j.geom.polygon() {
        out[side] = match n {
            Some(n) => {
                exact::clip_to_half_space(&mut poly, x, n);
                exact::point_to_polygon(x, n, &poly)
            }
            None => exact::polygon_solid_angle(x, &poly),
        };
        return Some(out);
    }
    let (center, normal, r) = j.geom.whole_disk()?;
    let off = (x - center) - normal * normal.dot(x - center);
    match n {
        // Howell B-13: parallel planes, the disk wholly in front.
        Some(n) if n.dot(normal).abs() > 1.0 - 1e-12 && n.dot(center - x) > 0.0 => {
            out[side] = exact::point_to_parallel_disk(h, off.length(), r);
            Some(out)
        }
        None if off.length() <= 1e-12 * r => {
            out[side] = exact::disk_solid_angle_on_axis(h, r);
            Some(out)
        }
        _ => None,
    }
}

/// Point-to-element view factor (`n` = Some(receiving normal)) or solid
/// angle (`n` = None) per side of `j`, with an error estimate (the largest
/// over the sides).
pub fn point_to_element(
    ctx: &Ctx,
    x: DVec3,
    n: Option<DVec3>,
    from: Option<u32>,
    j: &Element,
) -> (Sides, f64) {
    let mut hull = j.geom.hull();
    hull.push(x);
    let occluded = ctx.may_block(&hull, [from, j.prim]);
    if !occluded {
        if let Some(v) = point_exact(x, n, j) {
            return (v, 1e-14 * (v[0] + v[1]));
        }
    }
    // Orders 1 and 2 can agree by chance across a shadow edge or the
    // horizon: start from 4 and 8.
    let mut prev = point_gauss(ctx, x, n, from, j, occluded, 4);
    let mut q = 8;
    loop {
        let cur = point_gauss(ctx, x, n, from, j, occluded, q);
        let err = (cur[0] - prev[0]).abs().max((cur[1] - prev[1]).abs());
        let big = cur[0].abs().max(cur[1].abs());
        let top = if occluded {
            ctx.max_order_occluded
        } else {
            ctx.max_order
        };
        if err <= ctx.target_rel * big + ctx.target_abs || q >= top {
            return (cur, err);
        }
        prev = cur;
        q *= 2;
    }
}

/// The rectangle of a quad element: (corner, e1, e2) if e1 ⊥ e2.
fn rectangle(g: &Geom) -> Option<(DVec3, DVec3, DVec3)> {
    match *g {
        Geom::Quad { corner, e1, e2 } if e1.dot(e2).abs() <= 1e-12 * e1.length() * e2.length() => {
            Some((corner, e1, e2))
        }
        _ => None,
    }
}

fn range(pts: &[DVec3], axis: DVec3, origin: DVec3) -> [f64; 2] {
    let v: Vec<f64> = pts.iter().map(|p| axis.dot(*p - origin)).collect();
    [
        v.iter().cloned().fold(f64::INFINITY, f64::min),
        v.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
    ]
}

fn along(e: DVec3, a: DVec3) -> bool {
    e.normalize().dot(a).abs() > 1.0 - 1e-12
}

/// A₁F₁₂ in closed form for aligned rectangles (parallel or perpendicular
/// planes) and coaxial whole disks: ((side of i, side of j), value, rounding).
fn pair_exact(i: &Geom, j: &Geom, tol: f64) -> Option<((usize, usize), f64, f64)> {
    if let (Some((ci, e1, e2)), Some((cj, f1, f2))) = (rectangle(i), rectangle(j)) {
        let ni = e1.cross(e2).normalize();
        let nj = f1.cross(f2).normalize();
        let (pi, pj) = (i.polygon()?, j.polygon()?);
        let cos = ni.dot(nj);
        if cos.abs() > 1.0 - 1e-12 {
            let ex = e1.normalize();
            let ey = ni.cross(ex);
            if !((along(f1, ex) || along(f1, ey)) && (along(f2, ex) || along(f2, ey))) {
                return None;
            }
            let c = ni.dot(cj - ci);
            if c.abs() <= tol {
                return Some(((0, 0), 0.0, 0.0));
            }
            let e = exact::a1f12_parallel(
                range(&pi, ex, ci),
                range(&pi, ey, ci),
                range(&pj, ex, ci),
                range(&pj, ey, ci),
                c.abs(),
            );
            let si = usize::from(c < 0.0);
            let sj = usize::from(nj.dot(ci - cj) < 0.0);
            return Some(((si, sj), e.a1f12, e.rounding));
        }
        if cos.abs() < 1e-12 {
            let ax = ni.cross(nj).normalize();
            if !((along(e1, ax) || along(e1, nj)) && (along(f1, ax) || along(f1, ni))) {
                return None;
            }
            let p0 = ni.dot(ci) * ni + nj.dot(cj) * nj;
            let y = range(&pi, nj, p0);
            let eta = range(&pj, ni, p0);
            let sy = if y[0] >= -tol {
                1.0
            } else if y[1] <= tol {
                -1.0
            } else {
                return None;
            };
            let se = if eta[0] >= -tol {
                1.0
            } else if eta[1] <= tol {
                -1.0
            } else {
                return None;
            };
            let flip = |r: [f64; 2], s: f64| {
                if s > 0.0 {
                    [r[0].max(0.0), r[1].max(0.0)]
                } else {
                    [(-r[1]).max(0.0), (-r[0]).max(0.0)]
                }
            };
            let e = exact::a1f12_perpendicular(
                range(&pi, ax, p0),
                flip(y, sy),
                range(&pj, ax, p0),
                flip(eta, se),
            );
            let si = usize::from(se < 0.0);
            let sj = usize::from(sy < 0.0);
            return Some(((si, sj), e.a1f12, e.rounding));
        }
        return None;
    }
    let (c1, n1, r1) = i.whole_disk()?;
    let (c2, n2, r2) = j.whole_disk()?;
    let d = c2 - c1;
    let h = n1.dot(d);
    if n1.dot(n2).abs() > 1.0 - 1e-12
        && (d - n1 * h).length() <= 1e-12 * d.length()
        && h.abs() > tol
    {
        let si = usize::from(h < 0.0);
        let sj = usize::from(n2.dot(-d) < 0.0);
        let f = exact::c41_coaxial_disks(r1, r2, h.abs());
        let a = PI * r1 * r1;
        return Some(((si, sj), a * f, 1e-14 * a * f));
    }
    None
}

/// A_i F_ij per (side of i, side of j) by an outer Gauss rule of order q
/// over i, the inner integral by [`point_gauss`] of the same order or in
/// closed form.
fn pair_gauss(
    ctx: &Ctx,
    i: &Element,
    j: &Element,
    sides: [bool; 2],
    occluded: bool,
    q: usize,
) -> [Sides; 2] {
    let inner = nodes_of(&j.geom, q);
    let polygon = j.geom.polygon().is_some() || j.geom.whole_disk().is_some();
    // The inside of a sphere cell i sees only what lies within its ball.
    let mut sides = sides;
    let mut ball = None;
    if let Geom::SphereCell { center, radius, .. } = i.geom {
        let (lo, hi) = j.geom.bounds();
        if i.prim != j.prim && !box_meets_ball(lo, hi, center, radius) {
            sides[1] = false;
        }
        ball = Some((center, radius));
    }
    let mut out = [[0.0; 2]; 2];
    for (QPoint { p, n, .. }, wi) in nodes_of(&i.geom, q) {
        for (side, on) in sides.iter().enumerate() {
            if !on {
                continue;
            }
            let ns = if side == 0 { n } else { -n };
            // The closed forms know nothing of the ball: not from inside.
            let exact = if occluded || !polygon || (side == 1 && ball.is_some()) {
                None
            } else {
                point_exact(p, Some(ns), j)
            };
            let v = exact
                .unwrap_or_else(|| point_gauss_at(ctx, p, Some(ns), i.prim, j, occluded, &inner));
            out[side][0] += wi * v[0];
            out[side][1] += wi * v[1];
        }
    }
    out
}

/// A_i F_ij per (side of i, side of j) [m²], with the largest error
/// estimate over the entries [m²]. `sides` says which sides of i are
/// wanted. `j` may be `i` itself (a sphere cell's inside sees itself).
pub fn element_pair(ctx: &Ctx, i: &Element, j: &Element, sides: [bool; 2]) -> ([Sides; 2], f64) {
    let mut hull = i.geom.hull();
    hull.extend(j.geom.hull());
    let occluded = ctx.may_block(&hull, [i.prim, j.prim]);
    if let (Geom::SphereCell { radius, .. }, Geom::SphereCell { .. }) = (i.geom, j.geom) {
        if !occluded && i.prim.is_some() && i.prim == j.prim {
            let mut out = [[0.0; 2]; 2];
            if sides[1] {
                out[1][1] = inside_pair(i.area, j.area, radius);
            }
            return (out, 1e-14 * out[1][1]);
        }
    }
    if !occluded {
        if let Some(((si, sj), v, err)) = pair_exact(&i.geom, &j.geom, ctx.tol()) {
            if err <= ctx.target_rel * v.abs() + ctx.target_abs * i.area {
                let mut out = [[0.0; 2]; 2];
                if sides[si] {
                    out[si][sj] = v;
                }
                return (out, err);
            }
        }
    }
    // Occluded pairs cost q⁴ rays: start from orders 2 and 4 (and from 1
    // and 2 for smooth, unoccluded integrands).
    let first = if occluded { 2 } else { 1 };
    let mut prev = pair_gauss(ctx, i, j, sides, occluded, first);
    let mut q = 2 * first;
    loop {
        let cur = pair_gauss(ctx, i, j, sides, occluded, q);
        let mut err = 0.0f64;
        let mut big = 0.0f64;
        for a in 0..2 {
            for b in 0..2 {
                err = err.max((cur[a][b] - prev[a][b]).abs());
                big = big.max(cur[a][b].abs());
            }
        }
        let top = if occluded {
            ctx.max_order_occluded
        } else {
            ctx.max_order
        };
        if err <= ctx.target_rel * big + ctx.target_abs * i.area || q >= top {
            return (cur, err);
        }
        prev = cur;
        q *= 2;
    }
}

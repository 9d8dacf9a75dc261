//! Closed-form view factors (Howell, "A Catalog of Radiation Heat Transfer
//! Configuration Factors", 3rd ed.; the C-numbers below are its entries),
//! and the exact point-to-polygon integrals (Lambert's contour formula,
//! the solid angle of a triangle of Van Oosterom & Strackee 1983).
//!
//! Lengths in metres; `a1f12` functions return A₁F₁₂ [m²], the others are
//! dimensionless view factors or solid angles [sr]. Every formula here is
//! for *unoccluded* configurations: the callers decide when that holds
//! (docs/radiosity.md, "When a formula is used").

use glam::DVec3;
use std::f64::consts::PI;

/// Howell C-11: two directly opposed, equal, parallel a × b rectangles a
/// distance c apart. F₁₂ (dimensionless).
pub fn c11_parallel_rectangles(a: f64, b: f64, c: f64) -> f64 {
    let (x, y) = (a / c, b / c);
    let (x2, y2) = (x * x, y * y);
    2.0 / (PI * x * y)
        * (0.5 * ((1.0 + x2) * (1.0 + y2) / (1.0 + x2 + y2)).ln()
            + x * (1.0 + y2).sqrt() * (x / (1.0 + y2).sqrt()).atan()
            + y * (1.0 + x2).sqrt() * (y / (1.0 + x2).sqrt()).atan()
            - x * x.atan()
            - y * y.atan())
}

/// Howell C-14: two perpendicular rectangles sharing an edge of length l;
/// rectangle 1 is w wide (away from the edge), rectangle 2 is h high.
/// F₁₂ (dimensionless).
pub fn c14_perpendicular_rectangles(l: f64, w: f64, h: f64) -> f64 {
    let (hh, ww) = (h / l, w / l);
    let (h2, w2) = (hh * hh, ww * ww);
    let s = (h2 + w2).sqrt();
    let a = (1.0 + w2) * (1.0 + h2) / (1.0 + w2 + h2);
    let b = w2 * (1.0 + w2 + h2) / ((1.0 + w2) * (w2 + h2));
    let c = h2 * (1.0 + h2 + w2) / ((1.0 + h2) * (h2 + w2));
    1.0 / (PI * ww)
        * (ww * (1.0 / ww).atan() + hh * (1.0 / hh).atan() - s * (1.0 / s).atan()
            + 0.25 * (a.ln() + w2 * b.ln() + h2 * c.ln()))
}

/// Howell C-41: from a disk of radius r1 to a parallel coaxial disk of
/// radius r2 a distance h away. F₁₂ (dimensionless).
pub fn c41_coaxial_disks(r1: f64, r2: f64, h: f64) -> f64 {
    let (big1, big2) = (r1 / h, r2 / h);
    let x = 1.0 + (1.0 + big2 * big2) / (big1 * big1);
    0.5 * (x - (x * x - 4.0 * (big2 / big1).powi(2)).max(0.0).sqrt())
}

/// Howell B-13: from a differential element to a disk of radius r in a
/// parallel plane a height h above it, the disk's centre offset a from the
/// element's normal line. F (dimensionless); on the axis r²/(h² + r²).
pub fn point_to_parallel_disk(h: f64, a: f64, r: f64) -> f64 {
    let z = a * a + h * h + r * r;
    0.5 * (1.0 - (a * a + h * h - r * r) / (z * z - 4.0 * a * a * r * r).max(0.0).sqrt())
}

/// Solid angle of a disk of radius r seen from a point on its axis a
/// distance h away [sr]: 2π(1 − h/√(h² + r²)).
pub fn disk_solid_angle_on_axis(h: f64, r: f64) -> f64 {
    // 1 − h/√(h²+r²) = r²/(√(h²+r²)(√(h²+r²)+h)) without cancellation.
    let s = (h * h + r * r).sqrt();
    2.0 * PI * r * r / (s * (s + h))
}

/// Primitive of the parallel-rectangle integral: A₁F₁₂ of two rectangles
/// with parallel edges in parallel planes a distance c apart is
/// (1/2π) Σ (−1)^{i+j+k+l} G(x_i − ξ_k, y_j − η_l) (Ehlert & Smith 1993,
/// the general form behind Howell C-11; derived in docs/radiosity.md).
fn g_parallel(u: f64, v: f64, c: f64) -> f64 {
    let s1 = (v * v + c * c).sqrt();
    let s2 = (u * u + c * c).sqrt();
    u * s1 * (u / s1).atan() + v * s2 * (v / s2).atan() - 0.5 * c * c * (u * u + v * v + c * c).ln()
}

/// Primitive of the perpendicular-rectangle integral: with rectangle 1 in
/// the plane z = 0 at y ≥ 0 and rectangle 2 in y = 0 at z ≥ 0 (common axis
/// x), A₁F₁₂ = (1/2π) Σ (−1)^{i+j+k+l} G(x_i − ξ_k, y_j, η_l), the general
/// form behind Howell C-14 (docs/radiosity.md).
fn g_perpendicular(u: f64, y: f64, eta: f64) -> f64 {
    let s2 = y * y + eta * eta;
    let s = s2.sqrt();
    let r2 = u * u + s2;
    let t = if s > 0.0 { u * s * (u / s).atan() } else { 0.0 };
    let l = if r2 > 0.0 {
        (u * u - s2) * r2.ln()
    } else {
        0.0
    };
    t + 0.25 * l
}

/// An exact value with a bound on its rounding error (both in m²).
#[derive(Clone, Copy, Debug)]
pub struct Exact {
    /// A₁F₁₂ [m²].
    pub a1f12: f64,
    /// Bound on the rounding error of the alternating sum [m²].
    pub rounding: f64,
}

/// A₁F₁₂ of the rectangles [x1, x2] × [y1, y2] (plane 0) and
/// [ξ1, ξ2] × [η1, η2] (a parallel plane a distance c ≠ 0 away), edges
/// parallel.
pub fn a1f12_parallel(x: [f64; 2], y: [f64; 2], xi: [f64; 2], eta: [f64; 2], c: f64) -> Exact {
    let mut s = 0.0;
    let mut big = 0.0f64;
    for (i, &xv) in x.iter().enumerate() {
        for (j, &yv) in y.iter().enumerate() {
            for (k, &xk) in xi.iter().enumerate() {
                for (l, &el) in eta.iter().enumerate() {
                    let t = g_parallel(xv - xk, yv - el, c);
                    big = big.max(t.abs());
                    s += if (i + j + k + l) % 2 == 0 { t } else { -t };
                }
            }
        }
    }
    Exact {
        a1f12: s / (2.0 * PI),
        rounding: 64.0 * f64::EPSILON * big / (2.0 * PI),
    }
}

/// A₁F₁₂ of the rectangles [x1, x2] × [y1, y2] in the plane z = 0 (y ≥ 0)
/// and [ξ1, ξ2] × [η1, η2] in the plane y = 0 (η = z ≥ 0), common axis x.
pub fn a1f12_perpendicular(x: [f64; 2], y: [f64; 2], xi: [f64; 2], eta: [f64; 2]) -> Exact {
    let mut s = 0.0;
    let mut big = 0.0f64;
    for (i, &xv) in x.iter().enumerate() {
        for (j, &yv) in y.iter().enumerate() {
            for (k, &xk) in xi.iter().enumerate() {
                for (l, &el) in eta.iter().enumerate() {
                    let t = g_perpendicular(xv - xk, yv, el);
                    big = big.max(t.abs());
                    s += if (i + j + k + l) % 2 == 0 { t } else { -t };
                }
            }
        }
    }
    Exact {
        a1f12: s / (2.0 * PI),
        rounding: 64.0 * f64::EPSILON * big / (2.0 * PI),
    }
}

/// Clip the convex polygon `poly` to the half-space n·(q − x) ≥ 0
/// (Sutherland–Hodgman), in place.
pub fn clip_to_half_space(poly: &mut Vec<DVec3>, x: DVec3, n: DVec3) {
    if poly.is_empty() {
        return;
    }
    let d: Vec<f64> = poly.iter().map(|q| n.dot(*q - x)).collect();
    if d.iter().all(|&v| v >= 0.0) {
        return;
    }
    let mut out = Vec::with_capacity(poly.len() + 2);
    for k in 0..poly.len() {
        let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
        let (da, db) = (d[k], d[(k + 1) % poly.len()]);
        if da >= 0.0 {
            out.push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            let t = da / (da - db);
            out.push(a + t * (b - a));
        }
    }
    *poly = out;
}

/// Lambert's contour formula (Howell, differential element to a polygon;
/// Cohen & Wallace eq. 4.19): the view factor from a differential element
/// at `x` with unit normal `n` to the polygon `poly` (convex, planar, lying
/// in n·(q − x) ≥ 0; clip it first), F = (1/2π) |Σ_k γ_k n·(R_k × R_{k+1})/|R_k × R_{k+1}||.
pub fn point_to_polygon(x: DVec3, n: DVec3, poly: &[DVec3]) -> f64 {
    let m = poly.len();
    if m < 3 {
        return 0.0;
    }
    let mut s = 0.0;
    for k in 0..m {
        let (a, b) = (poly[k] - x, poly[(k + 1) % m] - x);
        let c = a.cross(b);
        let cl = c.length();
        if cl == 0.0 {
            continue;
        }
        let gamma = cl.atan2(a.dot(b));
        s += gamma * n.dot(c) / cl;
    }
    (s / (2.0 * PI)).abs()
}

/// Solid angle of the convex planar polygon `poly` seen from `x` [sr]:
/// a fan of triangles, each by Van Oosterom & Strackee's
/// tan(Ω/2) = R₁·(R₂×R₃) / (r₁r₂r₃ + (R₁·R₂)r₃ + (R₁·R₃)r₂ + (R₂·R₃)r₁).
pub fn polygon_solid_angle(x: DVec3, poly: &[DVec3]) -> f64 {
    let mut s = 0.0;
    for k in 1..poly.len().saturating_sub(1) {
        let (a, b, c) = (poly[0] - x, poly[k] - x, poly[k + 1] - x);
        let (la, lb, lc) = (a.length(), b.length(), c.length());
        let num = a.dot(b.cross(c));
        let den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
        s += 2.0 * num.atan2(den);
    }
    s.abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_general_sums_reduce_to_the_catalogue() {
        let e = a1f12_parallel([0.0, 2.0], [0.0, 3.0], [0.0, 2.0], [0.0, 3.0], 1.5);
        let f = c11_parallel_rectangles(2.0, 3.0, 1.5);
        assert!(
            (e.a1f12 / 6.0 - f).abs() < 1e-13 * f,
            "{} {f}",
            e.a1f12 / 6.0
        );
        let e = a1f12_perpendicular([0.0, 1.0], [0.0, 2.0], [0.0, 1.0], [0.0, 0.7]);
        let f = c14_perpendicular_rectangles(1.0, 2.0, 0.7);
        assert!(
            (e.a1f12 / 2.0 - f).abs() < 1e-13 * f,
            "{} {f}",
            e.a1f12 / 2.0
        );
    }

    #[test]
    fn lambert_agrees_with_the_disk_and_square_limits() {
        // A unit square 1 m above its centre: 4 × (corner-element formula).
        let sq = [
            DVec3::new(-0.5, -0.5, 1.0),
            DVec3::new(0.5, -0.5, 1.0),
            DVec3::new(0.5, 0.5, 1.0),
            DVec3::new(-0.5, 0.5, 1.0),
        ];
        let f = point_to_polygon(DVec3::ZERO, DVec3::Z, &sq);
        // Howell B-3 for a corner element under a 0.5 × 0.5 rectangle at h = 1.
        let (a, b) = (0.5f64, 0.5f64);
        let (x, y) = (a, b);
        let corner = (1.0 / (2.0 * PI))
            * (x / (1.0 + x * x).sqrt() * (y / (1.0 + x * x).sqrt()).atan()
                + y / (1.0 + y * y).sqrt() * (x / (1.0 + y * y).sqrt()).atan());
        assert!((f - 4.0 * corner).abs() < 1e-14, "{f} {}", 4.0 * corner);
        let omega = polygon_solid_angle(DVec3::ZERO, &sq);
        assert!((omega - 4.0 * (0.25f64 / 1.5f64.sqrt()).atan()).abs() < 1e-14);
    }
}

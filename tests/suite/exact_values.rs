//! The exact values of the material cases in scenes/analytic/exact.json,
//! derived here from closed forms and quadrature, so that the numbers in
//! the file can be checked rather than trusted.

use radsense::bsdf::fresnel;
use radsense::validate::load_cases;
use std::f64::consts::PI;
use std::path::Path;

/// ior of every glass in the analytic cases.
const N: f64 = 1.5;

/// Configuration factor between parallel rectangles [x1,x2]×[y1,y2] at
/// z = 0 and [ξ1,ξ2]×[η1,η2] at z = c (Howell's catalogue, C-11 general
/// form; Ehlert & Smith 1993): F₁₂ = Σ (−1)^{i+j+k+l} G(x_i, y_j, η_k, ξ_l)
/// / ((x2 − x1)(y2 − y1)).
fn parallel_rectangles(x: [f64; 2], y: [f64; 2], xi: [f64; 2], eta: [f64; 2], c: f64) -> f64 {
    let g = |x: f64, y: f64, e: f64, s: f64| {
        let (dx, dy) = (x - s, y - e);
        let a = (dx * dx + c * c).sqrt();
        let b = (dy * dy + c * c).sqrt();
        (dy * a * (dy / a).atan() + dx * b * (dx / b).atan()
            - 0.5 * c * c * (dx * dx + dy * dy + c * c).ln())
            / (2.0 * PI)
    };
    let mut sum = 0.0;
    for (l, &s) in xi.iter().enumerate() {
        for (k, &e) in eta.iter().enumerate() {
            for (j, &yy) in y.iter().enumerate() {
                for (i, &xx) in x.iter().enumerate() {
                    let sign = if (i + j + k + l) % 2 == 0 { 1.0 } else { -1.0 };
                    sum += sign * g(xx, yy, e, s);
                }
            }
        }
    }
    sum / ((x[1] - x[0]) * (y[1] - y[0]))
}

/// 2 ∫₀¹ g(μ) μ dμ by composite Gauss–Legendre (8 points, `panels` panels).
fn cosine_average(g: impl Fn(f64) -> f64, panels: usize) -> f64 {
    2.0 * gauss_nodes(0.0, 1.0, panels)
        .into_iter()
        .map(|(mu, w)| w * g(mu) * mu)
        .sum::<f64>()
}

/// Mirror case: receiver [0, 1]×[−.5, .5] at z = 0.25 sees the emitter's
/// image [−1, 0]×[−.5, .5] at z = −0.25; E = ρ π L F.
fn mirror_exact() -> f64 {
    0.9 * PI * parallel_rectangles([0.0, 1.0], [-0.5, 0.5], [-1.0, 0.0], [-0.5, 0.5], 0.5)
}

/// Slab in a mirror box = an infinite slab between infinite planes:
/// E = π L · 2∫ T_slab(μ) μ dμ with T_slab = (1 − R)/(1 + R), R the
/// unpolarised Fresnel reflectance (all internal reflections summed), here
/// from the angle form of tests/suite/bsdf.rs, independent of the program's
/// own `fresnel::dielectric`.
fn slab_exact() -> f64 {
    PI * cosine_average(
        |mu| {
            let r = crate::bsdf::fresnel_from_angles(mu.acos(), N);
            (1.0 - r) / (1.0 + r)
        },
        4000,
    )
}

/// The same with polarisation kept (s and p summed separately): what a
/// polarisation-resolving simulation would give; reported, not used.
fn slab_polarised() -> f64 {
    PI * cosine_average(
        |mu| {
            let ct = (1.0 - (1.0 - mu * mu) / (N * N)).sqrt();
            let rs = ((mu - N * ct) / (mu + N * ct)).powi(2);
            let rp = ((N * mu - ct) / (N * mu + ct)).powi(2);
            0.5 * ((1.0 - rs) / (1.0 + rs) + (1.0 - rp) / (1.0 + rp))
        },
        4000,
    )
}

fn exact_of(case: &str, sensor: &str, bin: u32) -> f64 {
    let cases = load_cases(Path::new(env!("CARGO_MANIFEST_DIR"))).expect("cases");
    let c = cases.iter().find(|c| c.name == case).expect("case");
    c.exact
        .iter()
        .find(|e| e.sensor == sensor && e.bin == bin)
        .expect("value")
        .value
}

fn close(a: f64, b: f64) {
    assert!((a - b).abs() <= 1e-12 * b.abs(), "{a} vs {b}");
}

#[test]
fn parallel_rectangle_formula_reproduces_the_coaxial_squares() {
    let f = parallel_rectangles([-0.5, 0.5], [-0.5, 0.5], [-0.5, 0.5], [-0.5, 0.5], 1.0);
    close(PI * f, exact_of("parallel_squares", "receiver", 0));
}

#[test]
fn hemispherical_fresnel_reflectance() {
    let r_e = fresnel::hemispherical_reflectance(N, 2000);
    let r_i = fresnel::hemispherical_reflectance(1.0 / N, 2000);
    println!("r_e = {r_e:.8}, r_i = {r_i:.8}");
    // The value, and étendue conservation 1 − r_e = n²(1 − r_i).
    assert!((r_e - 0.09178).abs() < 5e-6, "{r_e}");
    assert!(((1.0 - r_e) - N * N * (1.0 - r_i)).abs() < 1e-7);
    // The quadrature has converged.
    assert!((r_e - fresnel::hemispherical_reflectance(N, 500)).abs() < 1e-13);
}

#[test]
fn material_cases_have_the_derived_values() {
    println!("mirror {:.16}", mirror_exact());
    println!(
        "slab {:.16} (with polarisation: {:.16})",
        slab_exact(),
        slab_polarised()
    );
    // The block's r_e from the independent angle form, and the program's
    // own quadrature of it.
    let r_e = cosine_average(|mu| crate::bsdf::fresnel_from_angles(mu.acos(), N), 4000);
    assert!((r_e - fresnel::hemispherical_reflectance(N, 2000)).abs() < 1e-12);
    println!("block {:.16}", PI * (1.0 - r_e));
    close(mirror_exact(), exact_of("mirror", "receiver", 0));
    close(slab_exact(), exact_of("slab", "receiver", 0));
    // Normal incidence through the slab: (1 − R)/(1 + R) = 2n/(n² + 1).
    close(2.0 * N / (N * N + 1.0), exact_of("slab", "meter", 0));
    close(PI * (1.0 - r_e), exact_of("glass_block", "detector", 4));
    // Inside glass, radiance is n² L T(0) at normal incidence.
    let r0 = ((N - 1.0) / (N + 1.0)).powi(2);
    close(N * N * (1.0 - r0), exact_of("glass_block", "meter", 0));
    // At the centre of a sphere every ray meets the surface normally, and
    // T Σ R^k = 1: radiance n² L in every direction.
    close(N * N, exact_of("glass_sphere", "meter", 0));
    close(PI * N * N, exact_of("glass_sphere", "irradiance", 0));
    close(4.0 * PI * N * N, exact_of("glass_sphere", "fluence", 0));
}

/// 1-D composite Gauss–Legendre nodes and weights on [a, b] (8 points per
/// panel, `panels` panels).
fn gauss_nodes(a: f64, b: f64, panels: usize) -> Vec<(f64, f64)> {
    const X: [f64; 4] = [
        0.1834346424956498,
        0.525532409916329,
        0.7966664774136267,
        0.9602898564975363,
    ];
    const W: [f64; 4] = [
        0.362683783378362,
        0.3137066458778873,
        0.2223810344533745,
        0.1012285362903763,
    ];
    let h = (b - a) / panels as f64;
    let mut out = Vec::with_capacity(8 * panels);
    for k in 0..panels {
        let c = a + (k as f64 + 0.5) * h;
        for (x, w) in X.iter().zip(W) {
            out.push((c - 0.5 * h * x, 0.5 * h * w));
            out.push((c + 0.5 * h * x, 0.5 * h * w));
        }
    }
    out
}

/// The spot's documented falloff (docs/physics.md, "Lights"), written out
/// again here rather than borrowed: I(θ) = I₀ smoothstep(cos θ_c, cos θ_s,
/// cos θ) with θ_s = ¾ θ_c.
fn spot_intensity(i0: f64, half_angle_deg: f64, cos_theta: f64) -> f64 {
    let cc = half_angle_deg.to_radians().cos();
    let cs = (0.75 * half_angle_deg).to_radians().cos();
    let t = ((cos_theta - cc) / (cs - cc)).clamp(0.0, 1.0);
    i0 * t * t * (3.0 - 2.0 * t)
}

/// Spot case (scenes/analytic/spot_patch.json): I₀ = 1.5 W/sr, θ_c = 30°,
/// at height h = 1 m above the cell [x0, x1]×[y0, y1] of the floor, pointing
/// down: E = (1/A) ∫∫ I(θ) cos θ / d² dA with cos θ = h/d.
fn spot_cell(x: [f64; 2], y: [f64; 2]) -> f64 {
    let h = 1.0;
    let xs = gauss_nodes(x[0], x[1], 150);
    let ys = gauss_nodes(y[0], y[1], 150);
    let mut sum = 0.0;
    for &(px, wx) in &xs {
        for &(py, wy) in &ys {
            let d2 = px * px + py * py + h * h;
            let d = d2.sqrt();
            let c = h / d;
            sum += wx * wy * spot_intensity(1.5, 30.0, c) * c / d2;
        }
    }
    sum / ((x[1] - x[0]) * (y[1] - y[0]))
}

/// The spot case's 3 × 3 grid on the rectangle centred (0.1, 0.05) with
/// half-edges 0.45 m, bin j·3 + i.
fn spot_bins() -> Vec<f64> {
    let mut out = Vec::new();
    for j in 0..3 {
        for i in 0..3 {
            let x0 = 0.1 - 0.45 + 0.3 * i as f64;
            let y0 = 0.05 - 0.45 + 0.3 * j as f64;
            out.push(spot_cell([x0, x0 + 0.3], [y0, y0 + 0.3]));
        }
    }
    out
}

/// The whole cone crosses the plate: flux = Φ = 2π I₀ ∫ smoothstep dμ, by
/// quadrature over μ = cos θ (the closed form (S2) is what is tested).
fn spot_power() -> f64 {
    let cc = 30f64.to_radians().cos();
    2.0 * PI
        * gauss_nodes(cc, 1.0, 400)
            .iter()
            .map(|&(mu, w)| w * spot_intensity(1.5, 30.0, mu))
            .sum::<f64>()
}

/// Directional case (scenes/analytic/directional.json): E = 2 W/m² along
/// d = (sin 30°, 0, −cos 30°). Floor cells receive E cos 30°; the sphere
/// (r = 0.2) casts an elliptic shadow of area π r²/cos 30° wholly inside
/// cell 1 (area 0.5 m²); the patch tilted by 40° about x has
/// cos θ = cos 30° cos 40°; the upward probe reads E cos 30°.
fn directional_values() -> [f64; 4] {
    let e = 2.0;
    let c30 = 30f64.to_radians().cos();
    let c40 = 40f64.to_radians().cos();
    let shadow = PI * 0.2 * 0.2 / c30;
    [
        e * c30,
        e * c30 * (1.0 - shadow / 0.5),
        e * c30 * c40,
        e * c30,
    ]
}

#[test]
fn light_cases_have_the_derived_values() {
    let bins = spot_bins();
    for (b, v) in bins.iter().enumerate() {
        println!("spot floor[{b}] {v:.16}");
    }
    let phi = spot_power();
    println!("spot power {phi:.16}");
    let d = directional_values();
    println!("directional {d:?}");
    // The quadrature has converged (and the closed form (S2) agrees).
    let cc = 30f64.to_radians().cos();
    let cs = 22.5f64.to_radians().cos();
    let closed = 2.0 * PI * 1.5 * ((1.0 - cs) + 0.5 * (cs - cc));
    assert!((phi / closed - 1.0).abs() < 1e-9, "{phi} vs {closed}");
    assert!(
        (spot_cell([0.1, 0.4], [0.05, 0.35]) - {
            let xs = gauss_nodes(0.1, 0.4, 75);
            let ys = gauss_nodes(0.05, 0.35, 75);
            let mut s = 0.0;
            for &(px, wx) in &xs {
                for &(py, wy) in &ys {
                    let d2: f64 = px * px + py * py + 1.0;
                    let c = 1.0 / d2.sqrt();
                    s += wx * wy * spot_intensity(1.5, 30.0, c) * c / d2;
                }
            }
            s / 0.09
        })
        .abs()
            < 1e-7
    );
    for (b, v) in bins.iter().enumerate() {
        close(*v, exact_of("spot_patch", "floor", b as u32));
    }
    close(closed, exact_of("spot_patch", "plate", 0));
    close(d[0], exact_of("directional", "floor", 0));
    close(d[1], exact_of("directional", "floor", 1));
    close(d[2], exact_of("directional", "tilted", 0));
    close(d[3], exact_of("directional", "up", 0));
}

/// GGX with Schlick's Fresnel written out independently of src/bsdf
/// (Walter et al. 2007 eq. 20 for f, eq. 33 for D; Heitz 2014 eq. 72 for
/// Λ, eq. 99 for the height-correlated G₂): f(ωo, ωi) for local
/// directions (z = the surface normal), roughness r (α = r²) and
/// normal-incidence reflectance f0.
fn ggx_f(o: [f64; 3], i: [f64; 3], r: f64, f0: f64) -> f64 {
    let a = r * r;
    if o[2] <= 0.0 || i[2] <= 0.0 {
        return 0.0;
    }
    let h = [o[0] + i[0], o[1] + i[1], o[2] + i[2]];
    let hl = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
    let m = [h[0] / hl, h[1] / hl, h[2] / hl];
    let cm = m[2];
    let d = a * a / (PI * (cm * cm * (a * a - 1.0) + 1.0).powi(2));
    let lambda = |v: [f64; 3]| {
        let t2 = (1.0 - v[2] * v[2]) / (v[2] * v[2]);
        0.5 * (-1.0 + (1.0 + a * a * t2).sqrt())
    };
    let g2 = 1.0 / (1.0 + lambda(o) + lambda(i));
    let cd = o[0] * m[0] + o[1] * m[1] + o[2] * m[2];
    let fr = f0 + (1.0 - f0) * (1.0 - cd).powi(5);
    fr * d * g2 / (4.0 * o[2] * i[2])
}

/// The conductor case (scenes/analytic/conductor.json): two rough GGX
/// plates [−1, 1]² (r = 0.5, F0 = 0.9) and [2, 4]×[−1, 1] (r = 0.35,
/// F0 = 0.7) at z = 0, lit by a directional light of E = 2 W/m² along
/// d = (sin 30°, 0, −cos 30°), read by downward irradiance probes 0.5 m
/// above each plate's centre. A probe reads the radiance the plates
/// reflect toward it: E_p = ∫∫ f(ωi, ωo) E cos 30° · (h/ρ)² / ρ² dx dy over
/// both plates (cos θ at the plate equals cos θ at the probe, h/ρ), by 2-D
/// Gauss–Legendre on `panels`² panels per plate.
fn conductor_values(panels: usize) -> [f64; 2] {
    let (e, s30, c30) = (2.0, 30f64.to_radians().sin(), 30f64.to_radians().cos());
    let wi = [-s30, 0.0, c30];
    let plates = [([-1.0, 1.0], 0.5, 0.9), ([2.0, 4.0], 0.35, 0.7)];
    let probes = [[0.0, 0.0, 0.5], [3.0, 0.0, 0.5]];
    probes.map(|p| {
        let mut sum = 0.0;
        for (xr, r, f0) in plates {
            let xs = gauss_nodes(xr[0], xr[1], panels);
            let ys = gauss_nodes(-1.0, 1.0, panels);
            for &(x, wx) in &xs {
                for &(y, wy) in &ys {
                    let d = [p[0] - x, p[1] - y, p[2]];
                    let rho2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                    let rho = rho2.sqrt();
                    let wo = [d[0] / rho, d[1] / rho, d[2] / rho];
                    let c = p[2] / rho;
                    sum += wx * wy * ggx_f(wo, wi, r, f0) * e * c30 * c * c / rho2;
                }
            }
        }
        sum
    })
}

#[test]
fn conductor_case_has_the_derived_values() {
    let v = conductor_values(320);
    println!("conductor {:.16} {:.16}", v[0], v[1]);
    // The quadrature has converged.
    let coarse = conductor_values(160);
    for k in 0..2 {
        assert!((v[k] / coarse[k] - 1.0).abs() < 1e-9, "{v:?} vs {coarse:?}");
    }
    // The independent f equals the program's GGX conductor.
    use radsense::bsdf::conductor::Conductor;
    let c = Conductor {
        roughness: 0.25,
        reflectance: 0.7,
    };
    let n = glam::DVec3::Z;
    for (o, i) in [
        (
            [0.3, 0.1, 0.9486832980505138],
            [-0.5, 0.0, 0.8660254037844386],
        ),
        ([0.0, 0.6, 0.8], [0.6, 0.0, 0.8]),
    ] {
        let (vo, vi) = (glam::DVec3::from(o), glam::DVec3::from(i));
        let a = c.eval(n, vo.normalize(), vi.normalize());
        let b = ggx_f(
            vo.normalize().to_array(),
            vi.normalize().to_array(),
            0.25,
            0.7,
        );
        assert!((a / b - 1.0).abs() < 1e-12, "{a} vs {b}");
    }
    close(v[0], exact_of("conductor", "rough", 0));
    close(v[1], exact_of("conductor", "sharp", 0));
}

/// Differential-to-rectangle view factor from a point on the normal
/// through a corner of an a × b rectangle at distance c (Howell B-3):
/// F = (1/2π)[A/√(1+A²) atan(B/√(1+A²)) + B/√(1+B²) atan(A/√(1+B²))],
/// A = a/c, B = b/c.
fn point_to_corner_rectangle(a: f64, b: f64, c: f64) -> f64 {
    let (x, y) = (a / c, b / c);
    let (sx, sy) = ((1.0 + x * x).sqrt(), (1.0 + y * y).sqrt());
    (x / sx * (y / sx).atan() + y / sy * (x / sy).atan()) / (2.0 * PI)
}

/// Solid angle of a square of half-side a seen from distance h on its
/// axis: Ω = 4 asin(a²/(a² + h²)).
fn square_solid_angle(a: f64, h: f64) -> f64 {
    4.0 * (a * a / (a * a + h * h)).asin()
}

/// The cases of finite-cone meters, patches on spheres and triangles, and
/// two-sided patches and emitters (issue 12, item 10).
fn sensor_case_values() -> Vec<(&'static str, &'static str, u32, f64)> {
    let mut out = Vec::new();
    // meter_disk: a disk of L = 1 subtending β = 10° on the axis of meters
    // of half-angle 20° and 5°. The meter's W_e = 1/(Ω cos θ) per projected
    // solid angle, i.e. the plain solid-angle mean over the cone:
    // L (1 − cos β)/(1 − cos α) for α > β (a cosine-weighted mean would be
    // L sin²β/sin²α, 0.4 % higher), and L inside the disk.
    let (b, a) = (10f64.to_radians(), 20f64.to_radians());
    out.push(("meter_disk", "wide", 0, (1.0 - b.cos()) / (1.0 - a.cos())));
    out.push(("meter_disk", "narrow", 0, 1.0));
    // sphere_patch: a point light of I = 1 at distance D = 2 from the
    // centre of a black sphere of radius R = 0.5: the sphere intercepts
    // I · 2π(1 − √(1 − R²/D²)), spread over its area 4πR² (front side,
    // one bin for the whole shape).
    let (r, d) = (0.5f64, 2.0f64);
    let flux = 2.0 * PI * (1.0 - (1.0 - r * r / (d * d)).sqrt());
    out.push(("sphere_patch", "ball", 0, flux / (4.0 * PI * r * r)));
    // triangle_patches: a square of half-side 0.5 as a fan of 4 triangles
    // (one bin each, area 0.25), a point light of I = 1 at 1 m above the
    // centre and one of I = 2 at 0.5 m below; by symmetry each triangle
    // receives a quarter of each light's flux I Ω. Front side: the light
    // above only; two-sided: both.
    let a = 0.5;
    let above = square_solid_angle(a, 1.0);
    let below = 2.0 * square_solid_angle(a, 0.5);
    for bin in 0..4 {
        out.push((
            "triangle_patches",
            "both",
            bin,
            (above + below) / 4.0 / 0.25,
        ));
        out.push(("triangle_patches", "front", bin, above / 4.0 / 0.25));
    }
    // two_sided_emitter: a square of half-side 0.5 emitting L = 1 from both
    // sides; probes 1 m away on its axis on either side read
    // E = π L F, F = 4 F_corner(0.5, 0.5, 1).
    let e = PI * 4.0 * point_to_corner_rectangle(0.5, 0.5, 1.0);
    out.push(("two_sided_emitter", "above", 0, e));
    out.push(("two_sided_emitter", "below", 0, e));
    out
}

#[test]
fn sensor_cases_have_the_derived_values() {
    // The corner formula reproduces the parallel-squares case's centre
    // value from a second formula: the centre of a square of half-side a
    // at distance c on its axis sees F = (2/π)[A/√(1+A²) atan(A/√(1+A²))]·2
    // with A = a/c (the corner formula with a = b, four times).
    let f = 4.0 * point_to_corner_rectangle(0.5, 0.5, 1.0);
    let x: f64 = 0.5;
    let s = (1.0 + x * x).sqrt();
    close(f, 4.0 * (x / s * (x / s).atan()) / PI);
    // The square's solid angle from the corner formula's relative: a
    // point light of I at height h gives each quarter I Ω/4; Ω from an
    // independent 2-D quadrature of h/ρ³ over the square.
    let q = {
        let xs = gauss_nodes(-0.5, 0.5, 40);
        let mut s = 0.0;
        for &(px, wx) in &xs {
            for &(py, wy) in &xs {
                let r2: f64 = px * px + py * py + 1.0;
                s += wx * wy / (r2 * r2.sqrt());
            }
        }
        s
    };
    assert!((q / square_solid_angle(0.5, 1.0) - 1.0).abs() < 1e-12);
    for (case, sensor, bin, v) in sensor_case_values() {
        println!("{case} {sensor}[{bin}] {v:.16}");
        close(v, exact_of(case, sensor, bin));
    }
}

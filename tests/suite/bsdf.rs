//! The materials alone: Fresnel values, sampling against `pdf` (χ²),
//! energy (white furnace), reciprocity, and the transport-mode factor of
//! refraction (docs/theory.md §2). Fixed seeds throughout.

use glam::DVec3;
use radsense::bsdf::conductor::Conductor;
use radsense::bsdf::dielectric::Dielectric;
use radsense::bsdf::mirror::Mirror;
use radsense::bsdf::{fresnel, Bsdf, TransportMode};
use radsense::math::rng::Rng;
use std::f64::consts::PI;

const RAD: TransportMode = TransportMode::Radiance;
const IMP: TransportMode = TransportMode::Importance;

fn dir(theta: f64, phi: f64) -> DVec3 {
    DVec3::new(
        theta.sin() * phi.cos(),
        theta.sin() * phi.sin(),
        theta.cos(),
    )
}

fn ggx(roughness: f64, f0: f64) -> Bsdf {
    Bsdf::Conductor(Conductor {
        roughness,
        reflectance: f0,
    })
}

// ------------------------------------------------------------- Fresnel

/// Unpolarised Fresnel reflectance from the angles themselves, the sine and
/// tangent form of the amplitude coefficients (Born & Wolf §1.5.2, eq. 21):
/// r_s = −sin(θ_i − θ_t)/sin(θ_i + θ_t), r_p = tan(θ_i − θ_t)/tan(θ_i + θ_t),
/// with Snell's law for θ_t. It shares no arithmetic with the cosine form
/// of `fresnel::dielectric`; normal incidence is its limit (n−1)²/(n+1)².
pub fn fresnel_from_angles(theta_i: f64, eta: f64) -> f64 {
    let sin_t = theta_i.sin() / eta;
    if sin_t >= 1.0 {
        return 1.0;
    }
    let theta_t = sin_t.asin();
    if theta_i < 1e-7 {
        return ((eta - 1.0) / (eta + 1.0)).powi(2);
    }
    let rs = -(theta_i - theta_t).sin() / (theta_i + theta_t).sin();
    let rp = (theta_i - theta_t).tan() / (theta_i + theta_t).tan();
    0.5 * (rs * rs + rp * rp)
}

/// `fresnel::dielectric` against the angle form at 2000 angles from normal
/// to grazing incidence, from both sides of four interfaces (glass, water,
/// diamond and their inverses, which have a critical angle), and right at
/// the critical angle. (The exact slab and glass-block values rest on it.)
#[test]
fn fresnel_matches_the_angle_form_at_every_angle() {
    let mut worst: f64 = 0.0;
    for eta in [1.5, 1.0 / 1.5, 1.333, 1.0 / 1.333, 2.42, 1.0 / 2.42] {
        for k in 0..2000 {
            let theta = (k as f64 + 0.5) / 2000.0 * 0.5 * PI;
            let a = fresnel::dielectric(theta.cos(), eta);
            let b = fresnel_from_angles(theta, eta);
            worst = worst.max((a - b).abs());
            assert!((a - b).abs() < 1e-12, "η = {eta}, θ = {theta}: {a} vs {b}");
        }
        if eta < 1.0 {
            // Just inside and just past the critical angle sin θ_c = η.
            let tc = eta.asin();
            for (theta, tir) in [(tc - 1e-9, false), (tc + 1e-9, true)] {
                let a = fresnel::dielectric(theta.cos(), eta);
                assert_eq!(a == 1.0, tir, "η = {eta}, θ_c ± 1e-9: R = {a}");
                assert!(a > 1.0 - 1e-3, "η = {eta}: R = {a} next to θ_c");
            }
        }
    }
    println!("worst |R − R_angles| = {worst:e}");
}

#[test]
fn fresnel_known_values() {
    let n: f64 = 1.5;
    let r0 = ((n - 1.0) / (n + 1.0)).powi(2);
    assert!((fresnel::dielectric(1.0, n) - r0).abs() < 1e-15);
    assert!((fresnel::dielectric(1.0, 1.0 / n) - r0).abs() < 1e-15);
    // Brewster's angle tan θ_B = n: r_p = 0, so R = r_s²/2.
    let tb = n.atan();
    let (ci, ct) = (tb.cos(), (1.0 - tb.sin().powi(2) / (n * n)).sqrt());
    let rs = ((ci - n * ct) / (ci + n * ct)).powi(2);
    assert!((fresnel::dielectric(ci, n) - 0.5 * rs).abs() < 1e-15);
    // Total internal reflection past the critical angle sin θ_c = 1/n.
    let tc = (1.0 / n).asin();
    assert!(fresnel::dielectric((tc + 1e-6).cos(), 1.0 / n) == 1.0);
    assert!(fresnel::dielectric((tc - 1e-3).cos(), 1.0 / n) < 1.0);
    // Stokes: the same R for corresponding angles on either side.
    let ti: f64 = 0.7;
    let tt = (ti.sin() / n).asin();
    assert!(
        (fresnel::dielectric(ti.cos(), n) - fresnel::dielectric(tt.cos(), 1.0 / n)).abs() < 1e-14
    );
    // Grazing: R → 1; ior 1: R = 0.
    assert!(fresnel::dielectric(0.0, n) == 1.0);
    assert!(fresnel::dielectric(0.3, 1.0) < 1e-20);
    assert!(
        (fresnel::schlick(0.04, 1.0) - 0.04).abs() < 1e-15 && fresnel::schlick(0.04, 0.0) == 1.0
    );
}

// --------------------------------------------------------- delta lobes

#[test]
fn delta_materials_are_delta_and_unevaluable() {
    let n = DVec3::Z;
    let (wo, wi) = (dir(0.3, 0.1), dir(0.3, 0.1 + PI));
    for b in [
        Bsdf::Mirror(Mirror { reflectance: 0.7 }),
        Bsdf::Dielectric(Dielectric { ior: 1.5 }),
        ggx(0.0, 0.5),
    ] {
        assert!(b.is_delta(), "{b:?}");
        assert_eq!(b.eval(n, wo, wi, RAD), 0.0);
        assert_eq!(b.pdf(n, wo, wi, IMP), 0.0);
        let s = b.sample(n, wo, [0.01, 0.5], RAD).expect("sample");
        assert!(s.delta);
    }
    assert!(!ggx(0.2, 0.5).is_delta());
}

#[test]
fn mirror_reflects_on_both_sides_with_weight_rho() {
    let m = Bsdf::Mirror(Mirror { reflectance: 0.7 });
    for n in [DVec3::Z, -DVec3::Z] {
        let wo = dir(0.8, 2.0);
        let s = m.sample(n, wo, [0.5, 0.5], IMP).expect("sample");
        assert!((s.wi - DVec3::new(-wo.x, -wo.y, wo.z)).length() < 1e-15);
        assert!((s.f * s.wi.dot(n).abs() / s.pdf - 0.7).abs() < 1e-15);
    }
    assert!(Bsdf::Mirror(Mirror { reflectance: 0.0 }).is_black());
}

/// Refraction obeys Snell's law, the lobes are chosen with probability R
/// and T, and the radiance-mode weight is the importance-mode weight times
/// (η_o/η_i)² (η_o on wo's side): radiance entering glass from air is
/// scaled by n², importance is not.
#[test]
fn dielectric_refraction_and_the_mode_factor() {
    let n = 1.5;
    let d = Bsdf::Dielectric(Dielectric { ior: n });
    let normal = DVec3::Z;
    for (wo, eta_o, eta_t) in [(dir(0.6, 0.4), 1.0, n), (-dir(0.3, 1.1), n, 1.0)] {
        let r = fresnel::dielectric(wo.z.abs(), eta_t / eta_o);
        let refr = |mode| {
            d.sample(normal, wo, [0.999_999, 0.5], mode)
                .expect("refraction")
        };
        let (sr, si) = (refr(RAD), refr(IMP));
        assert!(sr.wi.z * wo.z < 0.0, "refracted to the far side");
        // Snell: η_o sin θ_o = η_t sin θ_t, in the plane of incidence.
        let sin_o = (1.0 - wo.z * wo.z).sqrt();
        let sin_t = (1.0 - sr.wi.z * sr.wi.z).sqrt();
        assert!((eta_o * sin_o - eta_t * sin_t).abs() < 1e-14);
        assert!(wo.truncate().perp_dot(sr.wi.truncate()).abs() < 1e-14);
        assert!((sr.pdf - (1.0 - r)).abs() < 1e-15 && sr.delta);
        let w = |s: radsense::bsdf::BsdfSample| s.f * s.wi.z.abs() / s.pdf;
        assert!((w(si) - 1.0).abs() < 1e-14, "importance weight is T/T = 1");
        assert!(
            (w(sr) - (eta_o / eta_t).powi(2)).abs() < 1e-14,
            "radiance weight (η_o/η_t)²"
        );
        let refl = d.sample(normal, wo, [0.0, 0.5], RAD).expect("reflection");
        assert!((refl.pdf - r).abs() < 1e-15 && (w(refl) - 1.0).abs() < 1e-14);
        assert!((refl.wi - DVec3::new(-wo.x, -wo.y, wo.z)).length() < 1e-14);
    }
    // Beyond the critical angle from inside: always reflected, weight 1.
    let wo = -dir(0.9, 0.0);
    for u in [0.0, 0.5, 0.999_999] {
        let s = d.sample(normal, wo, [u, 0.5], RAD).expect("TIR");
        assert!(s.wi.z < 0.0 && s.pdf == 1.0);
    }
}

/// The slab at normal incidence with all internal reflections, run as the
/// random walk would: T = (1 − R)/(1 + R) = 2n/(n² + 1) in both modes.
#[test]
fn slab_at_normal_incidence_by_random_walk() {
    let n = 1.5;
    let d = Bsdf::Dielectric(Dielectric { ior: n });
    let exact = 2.0 * n / (n * n + 1.0);
    for mode in [RAD, IMP] {
        let mut rng = Rng::from_key(&[11, mode as u64]);
        let (mut sum, m) = (0.0, 200_000);
        for _ in 0..m {
            // Walk downward through the top face (front +z) and the bottom
            // face (front −z), 1 m apart; `z` is the position.
            let (mut z, mut w, mut beta) = (1.0, -DVec3::Z, 1.0);
            let transmitted = loop {
                let normal = if z == 1.0 { DVec3::Z } else { -DVec3::Z };
                let s = d.sample(normal, -w, rng.uniform2(), mode).expect("sample");
                beta *= s.f * s.wi.dot(normal).abs() / s.pdf;
                w = s.wi;
                let going_down = w.z < 0.0;
                if (z == 1.0 && !going_down) || (z == 0.0 && going_down) {
                    break going_down;
                }
                z = if going_down { 0.0 } else { 1.0 };
            };
            if transmitted {
                sum += beta;
            }
        }
        let t = sum / m as f64;
        let sigma = (exact * (1.0 - exact) / m as f64).sqrt();
        assert!((t - exact).abs() < 4.0 * sigma, "{mode:?}: {t} vs {exact}");
    }
}

// ------------------------------------------------------------- GGX

#[test]
fn conductor_is_reciprocal_and_two_sided() {
    let mut rng = Rng::from_key(&[3]);
    for _ in 0..1000 {
        let r = 0.05 + 0.95 * rng.uniform();
        let b = ggx(r, rng.uniform());
        let a = rng.uniform2();
        let c = rng.uniform2();
        let wo = dir((a[0] * 0.999).acos(), 2.0 * PI * a[1]);
        let wi = dir((c[0] * 0.999).acos(), 2.0 * PI * c[1]);
        let f = b.eval(DVec3::Z, wo, wi, RAD);
        assert!(f > 0.0 && f.is_finite());
        assert!((f - b.eval(DVec3::Z, wi, wo, IMP)).abs() <= 1e-12 * f);
        // The back side reflects the same (mirrored directions).
        assert!((f - b.eval(-DVec3::Z, -wo, -wi, RAD)).abs() <= 1e-12 * f);
        assert_eq!(b.eval(DVec3::Z, wo, -wi, RAD), 0.0, "no transmission");
    }
}

/// ∫ g(ωi) dωi over the upper hemisphere by the midpoint rule in (θ, φ),
/// dω = sin θ dθ dφ (fine enough for roughness ≥ 0.3: the lobe is then
/// ≥ 0.1 rad wide, resolved by 1000 steps in θ and 2000 in φ, which the
/// grazing lobes need: 200 steps in φ overestimate them by 1 %).
fn hemisphere_integral(g: impl Fn(DVec3) -> f64) -> f64 {
    let (nt, np) = (1000, 2000);
    let (dt, dp) = (0.5 * PI / nt as f64, 2.0 * PI / np as f64);
    let mut sum = 0.0;
    for i in 0..nt {
        let theta = (i as f64 + 0.5) * dt;
        for j in 0..np {
            sum += g(dir(theta, (j as f64 + 0.5) * dp)) * theta.sin();
        }
    }
    sum * dt * dp
}

/// The albedo ∫ f cos θi dωi.
fn albedo(b: &Bsdf, wo: DVec3) -> f64 {
    hemisphere_integral(|wi| b.eval(DVec3::Z, wo, wi, RAD) * wi.z)
}

/// White furnace: with F0 = 1 (F ≡ 1) the albedo is ≤ 1 and close to 1 at
/// low roughness; the deficit is the single-scattering loss. The sampled
/// weights f cos/pdf agree with the quadrature.
#[test]
fn conductor_white_furnace() {
    let mut report = String::new();
    for &(r, min_albedo) in &[(0.1, 0.999), (0.3, 0.98), (0.6, 0.79), (1.0, 0.30)] {
        let b = ggx(r, 1.0);
        for theta_deg in [0.0f64, 45.0, 75.0, 85.0] {
            let wo = dir(theta_deg.to_radians(), 0.3);
            // Quadrature only where it resolves the lobe.
            let a = if r >= 0.3 { albedo(&b, wo) } else { f64::NAN };
            let mut rng = Rng::from_key(&[5, (r * 100.0) as u64, theta_deg as u64]);
            let m = 100_000;
            let (mut s1, mut s2) = (0.0, 0.0);
            for _ in 0..m {
                if let Some(s) = b.sample(DVec3::Z, wo, rng.uniform2(), RAD) {
                    let w = s.f * s.wi.z.abs() / s.pdf;
                    s1 += w;
                    s2 += w * w;
                }
            }
            let mean = s1 / m as f64;
            let sigma = ((s2 / m as f64 - mean * mean) / m as f64).sqrt();
            report += &format!("roughness {r}: θo = {theta_deg}°: albedo {a:.4} (sampled {mean:.4} ± {sigma:.1e})\n");
            // Near grazing the loss of rough surfaces is largest.
            if theta_deg <= 45.0 {
                assert!(mean >= min_albedo, "{report}");
            }
            if r >= 0.3 {
                assert!(a <= 1.0 + 1e-3, "{report}");
                assert!((mean - a).abs() <= 4.0 * sigma + 2e-3, "{report}");
            }
            // Sampled weights never exceed the furnace bound by much:
            // f cos/pdf = F G2/G1 ≤ 1.
            assert!(mean <= 1.0 + 4.0 * sigma, "{report}");
        }
    }
    println!("{report}");
}

/// D is normalised, ∫ D(m) cos θm dωm = 1, and Smith's G₁ is consistent
/// with it: ∫ G₁(v) max(0, v·m) D(m) dωm = cos θv (projected area).
#[test]
fn ggx_is_normalised() {
    use radsense::bsdf::ggx::Ggx;
    for alpha in [0.09, 0.36, 1.0] {
        let g = Ggx { alpha };
        let norm = hemisphere_integral(|m| g.d(m) * m.z);
        assert!((norm - 1.0).abs() < 1e-3, "α = {alpha}: ∫D cos = {norm}");
        let v = dir(1.2, 0.4);
        let proj = hemisphere_integral(|m| g.g1(v) * v.dot(m).max(0.0) * g.d(m));
        assert!((proj - v.z).abs() < 1e-3, "α = {alpha}: {proj} vs {}", v.z);
    }
}

/// χ² test of the sampled directions against `pdf`, binned in (cos θ, φ)
/// (equal solid angle per bin); bins with expected count < 5 are pooled.
/// Returns the statistic's Wilson–Hilferty z-score (≈ N(0, 1) when the
/// density is right).
fn chi2_z(b: &Bsdf, pdf_of: &dyn Fn(DVec3) -> f64, wo: DVec3, seed: u64) -> f64 {
    let (nt, np, m) = (20usize, 40usize, 200_000usize);
    let mut counts = vec![0.0; nt * np];
    let mut rng = Rng::from_key(&[seed]);
    let bin = |w: DVec3| {
        let i = ((w.z.clamp(0.0, 1.0 - 1e-15)) * nt as f64) as usize;
        let phi = w.y.atan2(w.x).rem_euclid(2.0 * PI);
        let j = ((phi / (2.0 * PI)) * np as f64) as usize;
        i.min(nt - 1) * np + j.min(np - 1)
    };
    for _ in 0..m {
        if let Some(s) = b.sample(DVec3::Z, wo, rng.uniform2(), RAD) {
            counts[bin(s.wi)] += 1.0;
        }
    }
    // Expected counts: the density integrated over each bin (16×16
    // midpoint sub-cells in (μ, φ), dω = dμ dφ).
    let sub = 16;
    let mut expected = vec![0.0; nt * np];
    for (k, e) in expected.iter_mut().enumerate() {
        let (i, j) = (k / np, k % np);
        let mut sum = 0.0;
        for a in 0..sub {
            let mu = (i as f64 + (a as f64 + 0.5) / sub as f64) / nt as f64;
            for c in 0..sub {
                let phi = 2.0 * PI * (j as f64 + (c as f64 + 0.5) / sub as f64) / np as f64;
                sum += pdf_of(dir(mu.acos(), phi));
            }
        }
        *e = sum / (sub * sub) as f64 * (1.0 / nt as f64) * (2.0 * PI / np as f64) * m as f64;
    }
    let (mut chi2, mut dof, mut pooled_o, mut pooled_e) = (0.0, 0usize, 0.0, 0.0);
    for (o, e) in counts.iter().zip(&expected) {
        if *e < 5.0 {
            pooled_o += o;
            pooled_e += e;
        } else {
            chi2 += (o - e) * (o - e) / e;
            dof += 1;
        }
    }
    if pooled_e > 0.0 {
        chi2 += (pooled_o - pooled_e) * (pooled_o - pooled_e) / pooled_e.max(1.0);
        dof += 1;
    }
    let k = (dof - 1) as f64;
    ((chi2 / k).cbrt() - (1.0 - 2.0 / (9.0 * k))) / (2.0 / (9.0 * k)).sqrt()
}

#[test]
fn conductor_sampling_matches_pdf_chi2() {
    for (seed, &(r, theta_deg)) in [
        (0.3, 0.0),
        (0.3, 85.0),
        (0.4, 50.0),
        (0.7, 70.0),
        (1.0, 85.0),
    ]
    .iter()
    .enumerate()
    {
        let b = ggx(r, 0.8);
        let wo = dir(f64::to_radians(theta_deg), 0.7);
        let z = chi2_z(&b, &|wi| b.pdf(DVec3::Z, wo, wi, RAD), wo, 40 + seed as u64);
        println!("roughness {r}, θo = {theta_deg}°: χ² z = {z:+.2}");
        assert!(z.abs() < 3.5, "roughness {r}, θo {theta_deg}°: z = {z}");
        // The density integrates to the fraction of samples that succeed.
        let mut rng = Rng::from_key(&[77, seed as u64]);
        let ok = (0..100_000)
            .filter(|_| b.sample(DVec3::Z, wo, rng.uniform2(), RAD).is_some())
            .count() as f64
            / 1e5;
        let integral = hemisphere_integral(|wi| b.pdf(DVec3::Z, wo, wi, RAD));
        assert!(
            integral <= 1.0 + 2e-3 && (integral - ok).abs() < 5e-3,
            "∫pdf = {integral}, accepted {ok}"
        );
    }
}

/// The χ² test can fail: a density for the wrong roughness is rejected.
#[test]
fn chi2_rejects_a_wrong_pdf() {
    let b = ggx(0.5, 0.8);
    let wrong = ggx(0.55, 0.8);
    let wo = dir(0.6, 0.7);
    let z = chi2_z(&b, &|wi| wrong.pdf(DVec3::Z, wo, wi, RAD), wo, 9);
    assert!(z > 10.0, "z = {z}");
}

/// The fused evaluation of a connection edge gives exactly what `eval` and
/// `pdf` give separately, both ways, for every material and for pairs on
/// the same and on opposite sides.
#[test]
fn eval_pair_equals_eval_and_pdf_both_ways() {
    let materials = [
        Bsdf::Diffuse(radsense::bsdf::diffuse::Diffuse { reflectance: 0.7 }),
        ggx(0.3, 0.9),
        ggx(0.0, 0.5),
        Bsdf::Mirror(Mirror { reflectance: 0.9 }),
    ];
    let n = dir(0.3, 1.1);
    let mut checked = 0;
    for b in &materials {
        for (to, po) in [(0.2, 0.4), (1.2, 2.9), (2.5, 5.0)] {
            for (ti, pi) in [(0.7, 3.3), (1.5, 0.1), (2.9, 1.0)] {
                let (wo, wi) = (dir(to, po), dir(ti, pi));
                let e = b.eval_pair(n, wo, wi);
                assert_eq!(e.f, b.eval(n, wo, wi, RAD));
                assert_eq!(e.pdf, b.pdf(n, wo, wi, RAD));
                assert_eq!(e.pdf_rev, b.pdf(n, wi, wo, IMP));
                checked += usize::from(e.f > 0.0 && e.pdf > 0.0 && e.pdf_rev > 0.0);
            }
        }
    }
    assert!(checked >= 6, "only {checked} pairs with nonzero values");
}

/// A sample's reverse density is `pdf` with the directions swapped, for
/// every material with a non-delta lobe (the walk's MIS reads it).
#[test]
fn sampled_reverse_density_is_the_swapped_pdf() {
    let materials = [
        Bsdf::Diffuse(radsense::bsdf::diffuse::Diffuse { reflectance: 0.7 }),
        ggx(0.3, 0.9),
        ggx(0.8, 0.2),
    ];
    let n = dir(0.3, 1.1);
    let mut rng = Rng::from_key(&[41]);
    for b in &materials {
        let mut sampled = 0;
        for k in 0..200 {
            let wo = dir(0.1 + 1.4 * (k as f64 / 200.0), 0.37 * k as f64);
            let Some(s) = b.sample(n, wo, [rng.uniform(), rng.uniform()], RAD) else {
                continue;
            };
            assert!(!s.delta);
            assert_eq!(s.pdf_rev, b.pdf(n, s.wi, wo, IMP), "{b:?}");
            assert_eq!(s.pdf, b.pdf(n, wo, s.wi, RAD), "{b:?}");
            sampled += 1;
        }
        assert!(sampled > 100, "{b:?}: only {sampled} samples");
    }
}

//! Defocus through an ideal thin lens (issue 3): a small disk emitter off
//! the plane of focus spreads over the circle of confusion of diameter
//! c = A·|z − z_f|/z · f/(z_f − f) on the film, and the total flux over the
//! film is the exact integral of the camera's model.
//!
//! The model (docs/cameras.md) keeps radiance along every ray through the
//! lens, so film point p receives ∫_lens L cos⁴θ′/d² dA_l. Summed over the
//! film this is Φ = (L/z²) ∫_lens ∫_emitter cos⁴θ′ dA_e dA_l for an emitter
//! disk facing the lens at distance z, with tan θ′ = |l (1/f − 1/z) + e/z|
//! (θ′ the angle of the ray from the film point to the lens point). It is
//! *not* the flux through the aperture: a finite thin lens does not conserve
//! étendue, and the film receives 1/(1 + (a/d_z)²) of it (3.6 % less at
//! f/2.5), which the test also pins down against the form factor.

use radsense::estimator::Strategies;
use radsense::run::{run, Settings};
use radsense::scene::load_texts;
use std::f64::consts::PI;

const F: f64 = 0.05; // focal length [m]
const ZF: f64 = 1.0; // focus distance [m]
const A: f64 = 0.01; // aperture radius [m]
const RE: f64 = 0.002; // emitter radius [m]
const L: f64 = 1000.0; // emitter radiance [W m^-2 sr^-1]
const FILM: f64 = 0.004; // film side [m]
const RES: u32 = 32;

/// Form factor between coaxial parallel disks r1 → r2 at distance h
/// (Howell C-41): the exact flux through the aperture is π L A₁ F₁₂.
fn disk_to_disk(r1: f64, r2: f64, h: f64) -> f64 {
    let (a, b) = (r1 / h, r2 / h);
    let x = 1.0 + (1.0 + b * b) / (a * a);
    0.5 * (x - (x * x - 4.0 * (b / a) * (b / a)).sqrt())
}

/// Φ on the film by the midpoint rule in polar coordinates over the lens
/// and the emitter (the integrand depends on the angle between l and e only).
fn film_flux(z: f64) -> f64 {
    let k = 1.0 / F - 1.0 / z;
    let (nl, ne, na) = (400, 40, 64);
    let mut sum = 0.0;
    for i in 0..nl {
        let rl = A * (i as f64 + 0.5) / nl as f64;
        let wl = 2.0 * PI * rl * A / nl as f64;
        for j in 0..ne {
            let re = RE * (j as f64 + 0.5) / ne as f64;
            let we = re * RE / ne as f64; // × 2π/na per angle step below
            for m in 0..na {
                let phi = 2.0 * PI * (m as f64 + 0.5) / na as f64;
                let (u, v) = (rl * k, re / z);
                let t2 = u * u + v * v + 2.0 * u * v * phi.cos();
                sum += wl * we * (2.0 * PI / na as f64) / ((1.0 + t2) * (1.0 + t2));
            }
        }
    }
    L * sum / (z * z)
}

/// Per-pixel (value, σ) of a flux camera looking at the emitter at distance z.
fn image(z: f64, strategies: Strategies) -> Vec<(f64, f64)> {
    let scene = format!(
        r#"{{"materials":{{"black":{{"type":"diffuse","reflectance":0}}}},
            "shapes":[{{"name":"e","type":"disk","center":[0,0,{}],"normal":[0,0,1],"radius":{RE},
                        "material":"black","emission":{{"radiance":{L}}}}}]}}"#,
        -z
    );
    let sensors = format!(
        r#"{{"sensors":[{{"name":"cam","type":"thin_lens","position":[0,0,0],"look_at":[0,0,-1],"up":[0,1,0],
            "resolution":[{RES},{RES}],"aperture_radius":{A},"focus_distance":{ZF},"quantity":"flux",
            "focal_length":{F},"film_size":[{FILM},{FILM}]}}]}}"#
    );
    let scene = load_texts(&scene, "defocus", &sensors, "defocus").expect("loads");
    let r = run(&scene, &Settings::fixed(strategies, 5, 256), &mut |_, _| {});
    let t = &r.groups[0].tally;
    (0..t.bins()).map(|i| (t.mean(i), t.std_error(i))).collect()
}

/// Distance of pixel `b`'s centre from the film centre [m].
fn radius(b: usize) -> f64 {
    let pitch = FILM / RES as f64;
    let (i, j) = ((b as u32 % RES) as f64, (b as u32 / RES) as f64);
    let (x, y) = (
        (i + 0.5) * pitch - FILM / 2.0,
        (j + 0.5) * pitch - FILM / 2.0,
    );
    (x * x + y * y).sqrt()
}

fn check(z: f64, strategies: Strategies) -> usize {
    let img = image(z, strategies);
    let d = F * ZF / (ZF - F);
    let coc = 2.0 * A * (z - ZF).abs() / z * F / (ZF - F);
    let support = coc / 2.0 + RE * d / z;
    let pitch = FILM / RES as f64;
    let half_diagonal = pitch / std::f64::consts::SQRT_2;
    // Support: nothing outside the blur circle (plus a pixel).
    let mut lit = 0;
    for (b, &(v, _)) in img.iter().enumerate() {
        if radius(b) > support + half_diagonal {
            assert_eq!(
                v,
                0.0,
                "z = {z}: pixel {b} at {} m lit outside the support {support} m",
                radius(b)
            );
        }
        if v > 0.0 {
            lit += 1;
        }
    }
    // Conservation: the film receives all the flux through the aperture.
    let total: f64 = img.iter().map(|p| p.0).sum();
    let sigma: f64 = img.iter().map(|p| p.1 * p.1).sum::<f64>().sqrt();
    let exact = film_flux(z);
    // Against the aperture flux π L A_e F: the factor 1/(1 + (a/d_z)²)
    // with d_z the image distance, to the small-emitter approximation.
    let aperture = PI * L * PI * RE * RE * disk_to_disk(RE, A, z);
    let dz = F * z / (z - F);
    let ratio = exact / aperture;
    assert!(
        (ratio * (1.0 + (A / dz).powi(2)) - 1.0).abs() < 2e-3,
        "ratio {ratio}"
    );
    let dev = total - exact;
    assert!(
        dev.abs() <= 4.0 * sigma && dev.abs() <= 0.02 * exact,
        "z = {z} {strategies:?}: film flux {total} ± {sigma} vs {exact}"
    );
    lit
}

#[test]
fn defocused_emitter_fills_the_circle_of_confusion() {
    for s in [Strategies::Bdpt, Strategies::Light] {
        // 4 m: c/2 = 0.39 mm, 3.2 pixels — the image spreads.
        let lit = check(4.0, s);
        assert!(
            lit >= 20,
            "{s:?}: only {lit} pixels lit by a defocused emitter"
        );
    }
}

#[test]
fn focused_emitter_stays_small() {
    // At the focus distance c = 0: only the emitter's own image (0.1 mm).
    let lit = check(ZF, Strategies::Bdpt);
    assert!(lit <= 12, "{lit} pixels lit by an emitter in focus");
}

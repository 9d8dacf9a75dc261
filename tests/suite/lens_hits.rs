//! Lens hits alone (issue 3, docs/cameras.md "The lens in the scene"):
//! with `"lens_in_scene": true` the aperture is a disk that light subpaths
//! hit, and strategy (s, 0) alone, unweighted, must give every pixel's
//! exact value. The aperture is large (a = 0.5 m, f/1) so that t = 0 is
//! efficient and the lens coordinates matter: the pixel of a hit depends
//! on the hit point as much as on the direction.
//!
//! - (2, 0): a uniform emitter (L = 1) filling the view from every lens
//!   point, out of focus.
//! - (3, 0): a diffuse reflector (ρ) lit by a directional light (E) at
//!   cos α = 0.6: uniform radiance ρ E cos α / π toward the camera; the lens's
//!   shadow falls beside the reflector.
//! - (2, 0) again from the uniform environment, with the camera off the
//!   origin, tilted and rolled.
//! - (3, 0) from a point and a spot light beside the view, whose reflected
//!   radiance varies 5× over the image: against (1, 2) alone, pixel by
//!   pixel (z with both errors).
//!
//! In radiance mode every pixel reads that radiance; in irradiance mode
//! the radiance times the exact film integral of the pixel. Every pixel:
//! |z| ≤ 4 and a relative bound, at a fixed seed; mean z² below 2; and the
//! image's sum, where a bias common to all pixels would show first.

use crate::support::aperture;

use radsense::estimator::Strategies;
use radsense::run::{run, Settings};
use radsense::scene::load_texts;
use radsense::scene::Scene;
use std::f64::consts::PI;

/// Aperture radius a [m].
const A: f64 = 0.5;
/// Focus distance z_f [m].
const ZF: f64 = 2.0;
/// Focal length f [m] (irradiance mode).
const F: f64 = 1.0;
/// Film distance d = f z_f / (z_f − f) [m].
const D: f64 = F * ZF / (ZF - F);
/// Half field of view, tangents [t_x, t_y] (t_y = t_x h / w).
const TAN: [f64; 2] = [0.4, 0.4 * 4.0 / 6.0];
const RES: [usize; 2] = [6, 4];
/// The plane the camera sees, at z = 1.5 (before the plane of focus, so
/// out of focus: a ray through lens point l toward the focus point q
/// meets it at l (1 − 1.5/z_f) + 1.5 (x, y)); from any lens point the
/// view reaches |x| ≤ a/4 + 1.5 t_x = 0.725, |y| ≤ 0.525, inside its
/// half-extents 0.8 × 0.6. Close, so that a good part of the light hits
/// the lens (t = 0 alone needs it).
const PLANE: &str = r#""center": [0, 0, 1.5], "u": [0.8, 0, 0], "v": [0, -0.6, 0]"#;

/// The camera's pose in the emitter and reflector scenes: at the origin,
/// looking along +z (image-right −x, image-up +y).
const AXIAL: &str = r#""position": [0, 0, 0], "look_at": [0, 0, 1], "up": [0, 1, 0]"#;

/// A camera at `pose` with its lens in the scene: `radiance` (fov from
/// t_x) or `irradiance` (f, film 2 d t).
fn camera(quantity: &str, pose: &str) -> String {
    let film = match quantity {
        "radiance" => format!(r#""fov_deg": {}"#, 2.0 * TAN[0].atan().to_degrees()),
        _ => format!(
            r#""focal_length": {F}, "film_size": [{}, {}]"#,
            2.0 * D * TAN[0],
            2.0 * D * TAN[1]
        ),
    };
    format!(
        r#"{{ "sensors": [ {{ "name": "cam", "type": "thin_lens", {pose}, "resolution": [{}, {}], "aperture_radius": {A}, "focus_distance": {ZF},
        "quantity": "{quantity}", {film}, "lens_in_scene": true }} ] }}"#,
        RES[0], RES[1]
    )
}

/// The emitter plane (L = 1, black): only (2, 0) ends on the lens.
fn emitter_scene(quantity: &str) -> Scene {
    let scene = format!(
        r#"{{ "materials": {{ "black": {{ "type": "diffuse", "reflectance": 0 }} }},
        "shapes": [ {{ "name": "wall", "type": "rectangle", {PLANE}, "material": "black",
        "emission": {{ "radiance": 1.0 }} }} ] }}"#
    );
    load_texts(&scene, "emitter", &camera(quantity, AXIAL), "cam").expect("loads")
}

const RHO: f64 = 0.9;
const E_SUN: f64 = 2.0;

/// The reflector (ρ) under a directional light of irradiance E travelling
/// along (sin α, 0, cos α) = (0.8, 0, 0.6), from behind the camera: it
/// arrives on the lens's back (no (2, 0)), and the lens's shadow is the
/// disk translated to x = 1.5 tan α ± a = 2 ± 0.5, beside the reflector
/// (|x| ≤ 0.8): the reflector is lit uniformly wherever the camera sees it.
fn reflector_scene(quantity: &str) -> Scene {
    let scene = format!(
        r#"{{ "materials": {{ "grey": {{ "type": "diffuse", "reflectance": {RHO} }} }},
        "shapes": [ {{ "name": "wall", "type": "rectangle", {PLANE}, "material": "grey" }} ],
        "lights": [ {{ "type": "directional", "direction": [0.8, 0, 0.6], "irradiance": {E_SUN} }} ] }}"#
    );
    load_texts(&scene, "reflector", &camera(quantity, AXIAL), "cam").expect("loads")
}

/// Only the uniform environment (L = 1) and the lens, seen by a camera
/// off the origin, tilted and rolled: every ray through the lens sees L.
fn environment_scene(quantity: &str) -> Scene {
    let scene = r#"{ "lights": [ { "type": "environment", "radiance": 1.0 } ] }"#;
    let pose = r#""position": [3.3, -2.2, 1.1], "look_at": [4, -1, 2.5], "up": [0.3, 0.2, 1]"#;
    load_texts(scene, "environment", &camera(quantity, pose), "cam").expect("loads")
}

/// The reflector's radiance ρ E cos α / π.
fn reflected_radiance() -> f64 {
    RHO * E_SUN * 0.6 / PI
}

/// Irradiance at film point (x, y) (tangent coordinates: the film point is
/// −d (x, y)) under uniform L = 1 (the disk is symmetric).
fn film_irradiance(x: f64, y: f64) -> f64 {
    aperture::film_irradiance(A, D, D * x, D * y)
}

/// Mean irradiance over pixel `bin` (n × n midpoint rule over its box).
fn pixel_irradiance(bin: usize, n: usize) -> f64 {
    let (i, j) = ((bin % RES[0]) as f64, (bin / RES[0]) as f64);
    let (w, h) = (2.0 * TAN[0] / RES[0] as f64, 2.0 * TAN[1] / RES[1] as f64);
    let mut sum = 0.0;
    for a in 0..n {
        for b in 0..n {
            let x = -TAN[0] + (i + (a as f64 + 0.5) / n as f64) * w;
            let y = TAN[1] - (j + (b as f64 + 0.5) / n as f64) * h;
            sum += film_irradiance(x, y);
        }
    }
    sum / (n * n) as f64
}

/// The exact irradiance image for L = 1, with the integrator checked:
/// on axis E = π a² / (a² + d²), and the pixel means converged in n.
fn exact_irradiance() -> Vec<f64> {
    let closed = PI * A * A / (A * A + D * D);
    assert!((film_irradiance(0.0, 0.0) / closed - 1.0).abs() < 1e-4);
    let exact: Vec<f64> = (0..RES[0] * RES[1])
        .map(|k| pixel_irradiance(k, 6))
        .collect();
    let coarse = pixel_irradiance(0, 3);
    assert!(
        (coarse / exact[0] - 1.0).abs() < 1e-3,
        "{coarse} vs {}",
        exact[0]
    );
    // A large aperture: the corner pixel sees clearly less of the lens.
    assert!(exact[0] < 0.8 * closed);
    exact
}

/// Per pixel (value, σ) of strategy (s, 0) alone.
fn strategy_alone(scene: &Scene, s: usize, seed: u64, spp: u64) -> Vec<(f64, f64)> {
    strategy(scene, (s, 0), seed, spp)
}

/// Per pixel (value, σ) of strategy `st` alone.
fn strategy(scene: &Scene, st: (usize, usize), seed: u64, spp: u64) -> Vec<(f64, f64)> {
    let mut settings = Settings::fixed(Strategies::Bdpt, seed, spp);
    settings.estimator.only = Some(st);
    let r = run(scene, &settings, &mut |_, _| {});
    let g = &r.groups[0];
    assert!(g.unreachable.is_none());
    assert_eq!(r.counters.nonfinite, 0);
    (0..g.tally.bins())
        .map(|i| (g.tally.mean(i), g.tally.std_error(i)))
        .collect()
}

/// Every pixel within 4σ and `rel` of `exact(bin)`; mean z² below 2; the
/// sum over the image within 4σ and `rel / 4` of the exact sum (a bias
/// common to all pixels shows there first).
fn check_exact(what: &str, px: &[(f64, f64)], exact: impl Fn(usize) -> f64, rel: f64) {
    check(what, px, |k| (exact(k), 0.0), rel);
}

/// [`check_exact`] against a reference with its own standard error: every
/// z is (v − r)/sqrt(σ² + σ_r²).
fn check(what: &str, px: &[(f64, f64)], reference: impl Fn(usize) -> (f64, f64), rel: f64) {
    let mut z2 = 0.0;
    let mut worst: f64 = 0.0;
    let mut sig: f64 = 0.0;
    let (mut sum, mut sum_exact, mut var) = (0.0, 0.0, 0.0);
    for (i, &(v, e)) in px.iter().enumerate() {
        let (x, ex) = reference(i);
        sum += v;
        sum_exact += x;
        var += e * e + ex * ex;
        let z = (v - x) / (e * e + ex * ex).sqrt();
        assert!(
            e > 0.0 && z.abs() <= 4.0 && (v - x).abs() <= rel * x.abs(),
            "{what}[{i}] = {v} ± {e}, reference {x} ± {ex} (z = {z:.2})"
        );
        z2 += z * z;
        worst = worst.max((v / x - 1.0).abs());
        sig = sig.max(e / x);
    }
    let z2 = z2 / px.len() as f64;
    println!(
        "{what}: mean z² = {z2:.2}, max |rel| = {worst:.4}, max σ/reference = {sig:.4} over {} pixels",
        px.len()
    );
    assert!(z2 < 2.0, "{what}: mean z² = {z2}");
    let z = (sum - sum_exact) / var.sqrt();
    println!("{what}: image sum {sum} vs {sum_exact} (z = {z:.2})");
    assert!(
        z.abs() <= 4.0 && (sum - sum_exact).abs() <= 0.25 * rel * sum_exact,
        "{what}: image sum {sum} ± {}, reference {sum_exact} (z = {z:.2})",
        var.sqrt()
    );
}

/// The exact irradiance image, computed once for all tests.
fn exact() -> &'static [f64] {
    static EXACT: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    EXACT.get_or_init(exact_irradiance)
}

/// Iterations: t = 0 alone finds the lens on about 1 light path in 10
/// directly, 1 in 50 after the reflector (σ ≈ 1 % and 2.5 % per pixel).
const SPP: u64 = 1 << 18;

/// (2, 0), radiance: direct emission onto the lens reads L = 1.
#[test]
fn direct_lens_hits_alone_read_the_emitter_radiance() {
    let px = strategy_alone(&emitter_scene("radiance"), 2, 31, SPP);
    check_exact("(2,0) radiance", &px, |_| 1.0, 0.05);
}

/// (2, 0), irradiance: the exact film integral of every pixel.
#[test]
fn direct_lens_hits_alone_give_the_film_irradiance() {
    let px = strategy_alone(&emitter_scene("irradiance"), 2, 32, SPP);
    check_exact("(2,0) irradiance", &px, |k| exact()[k], 0.05);
}

/// (3, 0), radiance: light reflected once onto the lens reads ρ E cos α / π.
#[test]
fn reflected_lens_hits_alone_read_the_reflector_radiance() {
    let l = reflected_radiance();
    let px = strategy_alone(&reflector_scene("radiance"), 3, 41, SPP);
    check_exact("(3,0) radiance", &px, |_| l, 0.12);
}

/// (3, 0), irradiance: ρ E cos α / π times the film integral.
#[test]
fn reflected_lens_hits_alone_give_the_film_irradiance() {
    let l = reflected_radiance();
    let px = strategy_alone(&reflector_scene("irradiance"), 3, 42, SPP);
    check_exact("(3,0) irradiance", &px, |k| l * exact()[k], 0.12);
}

/// (2, 0) from the environment (light subpaths start on a disk outside the
/// scene), with a camera in a general pose: the film integral again.
#[test]
fn environment_lens_hits_alone_give_the_film_irradiance() {
    let px = strategy_alone(&environment_scene("irradiance"), 2, 51, SPP);
    check_exact("(2,0) environment irradiance", &px, |k| exact()[k], 0.1);
}

/// The reflector lit by a delta-position light (`light`: its JSON) at
/// (0, 0.9, 1): between the lens and the reflector, above the view (from
/// every lens point its direction maps off the film, so no light reaches
/// the lens unreflected), and no shadow of the lens falls on the reflector.
fn delta_light_scene(light: &str) -> Scene {
    let scene = format!(
        r#"{{ "materials": {{ "grey": {{ "type": "diffuse", "reflectance": {RHO} }} }},
        "shapes": [ {{ "name": "wall", "type": "rectangle", {PLANE}, "material": "grey" }} ],
        "lights": [ {light} ] }}"#
    );
    load_texts(&scene, "delta light", &camera("radiance", AXIAL), "cam").expect("loads")
}

/// (3, 0) alone, a point or spot light's light reflected onto the lens,
/// against (1, 2) alone, next-event estimation from the eye side (checked
/// against exact values in the analytic cases), pixel by pixel: the
/// reflected radiance varies over the reflector as cos θ/d² (and the
/// spot's falloff), so a wrong lens-hit density or pixel would show.
fn delta_light_lens_hits_agree(light: &str, seed: u64) {
    let scene = delta_light_scene(light);
    let hits = strategy_alone(&scene, 3, seed, 1 << 19);
    let nee = strategy(&scene, (1, 2), seed + 1, 1 << 15);
    check(&format!("(3,0) vs (1,2), {light}"), &hits, |k| nee[k], 0.15);
}

/// A point light: see [`delta_light_lens_hits_agree`].
#[test]
fn point_light_lens_hits_agree_with_next_event() {
    delta_light_lens_hits_agree(
        r#"{ "type": "point", "position": [0, 0.9, 1.0], "intensity": 1.0 }"#,
        61,
    );
}

/// A spot light aimed at the reflector: the view spans 27°–53° off its
/// axis, across its falloff (37.5°–50°) and its cutoff, so the image shows
/// the cone's edge: see [`delta_light_lens_hits_agree`].
#[test]
fn spot_light_lens_hits_agree_with_next_event() {
    delta_light_lens_hits_agree(
        r#"{ "type": "spot", "position": [0, 0.9, 1.0], "direction": [0, -0.9, 0.5], "intensity": 1.0, "half_angle_deg": 50 }"#,
        71,
    );
}

//! The extremes (issue 11, item 6): scenes at 1e-6 m and 1e6 m, 1e7 m from
//! the origin, grazing light at 89.99°, an emitter of 1e-10 m² over a
//! receiver of 1e4 m², radiances 1e12 apart in one scene, albedo 0.999,
//! an aperture of 1e-6 m and probes 1e-9 m above a surface. Every
//! estimator ends honest on each: within 4σ (and a relative bound) of the
//! exact value, or flagged `unconverged` with a reason; never a confident
//! wrong value. (Paths trapped by total internal reflection are issue
//! 10's; no case here needs one.)

use crate::support::scenes::*;
use radsense::estimator::Strategies;
use std::f64::consts::PI;

const ALL: [Strategies; 3] = [Strategies::Bdpt, Strategies::Path, Strategies::Light];

/// Check every reading of `scene` under every estimator against `exact`.
fn honest_everywhere(
    what: &str,
    scene: &radsense::scene::Scene,
    spp: [u64; 3],
    exact: &[f64],
    rel: f64,
) {
    for (s, n) in ALL.iter().zip(spp) {
        let rs = measure(scene, &settings(*s, 1, n));
        assert_eq!(rs.len(), exact.len());
        for (r, &e) in rs.iter().zip(exact) {
            println!(
                "{what} {}: {:?} ± {:.2e} (exact {e:.6e}) {} {}",
                s.name(),
                r.value,
                r.std_error,
                r.status,
                r.reason
            );
            assert!(
                r.honest(e, 4.0, rel),
                "{what} {}: {r:?}, exact {e}",
                s.name()
            );
        }
    }
}

/// Two coaxial squares of side `a` at distance `a`, offset by `o`: the
/// mean irradiance on the black receiver is π F L = 0.627768 at any scale.
fn squares(a: f64, o: [f64; 3]) -> radsense::scene::Scene {
    let h = a / 2.0;
    let shapes = [
        rect(
            "emitter",
            [o[0], o[1], o[2] + a],
            [h, 0.0, 0.0],
            [0.0, -h, 0.0],
            "black",
            1.0,
        ),
        rect("receiver", o, [h, 0.0, 0.0], [0.0, h, 0.0], "black", 0.0),
    ];
    load(
        &scene_doc(&[("black", 0.0)], &shapes, ""),
        r#"{ "sensors": [ { "name": "receiver", "type": "patches", "on": "receiver" } ] }"#,
    )
}

const SQUARES: f64 = 0.6277684243304007;

#[test]
fn scale_does_not_change_the_answer() {
    for a in [1e-6, 1e6] {
        honest_everywhere(
            &format!("squares at {a} m"),
            &squares(a, [0.0; 3]),
            [4096; 3],
            &[SQUARES],
            0.02,
        );
    }
}

#[test]
fn far_from_the_origin() {
    let o = [1e7, -1e7, 1e7];
    honest_everywhere(
        "squares 1e7 m out",
        &squares(1.0, o),
        [4096; 3],
        &[SQUARES],
        0.02,
    );
}

#[test]
fn grazing_light_at_89_99_degrees() {
    let t = 89.99f64.to_radians();
    let scene = load(
        &scene_doc(
            &[("grey", 0.0)],
            &[rect(
                "floor",
                [0.0; 3],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                "grey",
                0.0,
            )],
            &format!(
                r#"{{ "type": "directional", "direction": [{}, 0, {}], "irradiance": 1.0 }}"#,
                t.sin(),
                -t.cos()
            ),
        ),
        r#"{ "sensors": [ { "name": "floor", "type": "patches", "on": "floor" },
            { "name": "up", "type": "irradiance_probe", "points": [ { "position": [0, 0, 0.5], "normal": [0, 0, 1] } ] } ] }"#,
    );
    let e = t.cos();
    honest_everywhere("grazing", &scene, [4096, 4096, 16384], &[e, e], 0.05);
}

/// Irradiance at height h above the centre of... the other way round: the
/// view factor from a differential emitter at height `h` above the centre
/// of a parallel square of half-side `b` (four corner rectangles).
fn view_factor_point_square(b: f64, h: f64) -> f64 {
    let x = b / h;
    let s = (1.0 + x * x).sqrt();
    4.0 / (2.0 * PI) * 2.0 * (x / s * (x / s).atan())
}

#[test]
fn a_tiny_emitter_over_a_huge_receiver() {
    // 1e-5 m square (1e-10 m²), L = 1, 1 m above a 100 m × 100 m receiver.
    let h = 5e-6;
    let scene = load(
        &scene_doc(
            &[("black", 0.0)],
            &[
                rect(
                    "receiver",
                    [0.0; 3],
                    [50.0, 0.0, 0.0],
                    [0.0, 50.0, 0.0],
                    "black",
                    0.0,
                ),
                rect(
                    "lamp",
                    [0.0, 0.0, 1.0],
                    [h, 0.0, 0.0],
                    [0.0, -h, 0.0],
                    "black",
                    1.0,
                ),
            ],
            "",
        ),
        r#"{ "sensors": [ { "name": "receiver", "type": "patches", "on": "receiver" } ] }"#,
    );
    let exact = PI * 1e-10 * view_factor_point_square(50.0, 1.0) / 1e4;
    honest_everywhere(
        "1e-10 m² over 1e4 m²",
        &scene,
        [4096, 20000, 4096],
        &[exact],
        0.02,
    );
}

#[test]
fn radiances_1e12_apart_in_one_scene() {
    // Two disks r = 0.5 m, 1 m above two upward probes 100 m apart, behind
    // black walls: E = π L r²/(r² + h²) for L = 1e6 and 1e-6.
    let disk = |name: &str, x: f64, l: f64| {
        format!(
            r#"{{ "name": "{name}", "type": "disk", "center": [{x}, 0, 1], "normal": [0, 0, -1], "radius": 0.5, "material": "black", "emission": {{ "radiance": {l} }} }}"#
        )
    };
    let shapes = [
        disk("bright", 0.0, 1e6),
        disk("dim", 100.0, 1e-6),
        rect(
            "wall",
            [50.0, 0.0, 0.5],
            [0.0, 0.0, 5.0],
            [0.0, 5.0, 0.0],
            "black",
            0.0,
        ),
    ];
    let scene = load(
        &scene_doc(&[("black", 0.0)], &shapes, ""),
        r#"{ "sensors": [ { "name": "bright", "type": "irradiance_probe", "points": [ { "position": [0, 0, 0], "normal": [0, 0, 1] } ] },
            { "name": "dim", "type": "irradiance_probe", "points": [ { "position": [100, 0, 0], "normal": [0, 0, 1] } ] } ] }"#,
    );
    let e = PI * 0.25 / 1.25;
    honest_everywhere(
        "radiance ratio 1e12",
        &scene,
        [4096; 3],
        &[e * 1e6, e * 1e-6],
        0.05,
    );
}

#[test]
fn albedo_0_999() {
    // A closed unit cube, walls L_e = 0.001, ρ = 0.999: L = 1 everywhere.
    let shapes = closed_box("room", [0.0; 3], [0.5; 3], "white", 0.001);
    let scene = load(
        &scene_doc(&[("white", 0.999)], &shapes, ""),
        &sensors_doc(&[
            meter("meter", [0.1, 0.0, 0.0], [0.0, 0.6, 0.8], 45.0),
            r#"{ "name": "probe", "type": "irradiance_probe", "points": [ { "position": [0, 0, -0.2], "normal": [0, 0, 1] } ] }"#.into(),
        ]),
    );
    // Paths of about 1000 bounces: bdpt joins every pair of their vertices.
    honest_everywhere("albedo 0.999", &scene, [32, 256, 256], &[1.0, PI], 0.5);
}

#[test]
fn an_aperture_of_1e_6_m() {
    let shapes = closed_box("room", [0.0; 3], [0.5; 3], "grey", 1.0);
    let scene = load(
        &scene_doc(&[("grey", 0.5)], &shapes, ""),
        r#"{ "sensors": [ { "name": "cam", "type": "thin_lens", "position": [0, -0.3, 0], "look_at": [0, 1, 0],
            "up": [0, 0, 1], "fov_deg": 60, "resolution": [4, 3], "aperture_radius": 1e-6, "focus_distance": 0.5 } ] }"#,
    );
    honest_everywhere("aperture 1e-6 m", &scene, [512, 512, 2048], &[2.0; 12], 0.1);
}

#[test]
fn probes_1e_9_m_above_a_surface() {
    // The furnace (L = 2): an upward probe 1e-9 m above the floor reads
    // 2π, a fluence probe there 8π (half of its sphere sees the floor).
    let shapes = closed_box("room", [0.0; 3], [0.5; 3], "grey", 1.0);
    let z = -0.5 + 1e-9;
    let scene = load(
        &scene_doc(&[("grey", 0.5)], &shapes, ""),
        &format!(
            r#"{{ "sensors": [ {{ "name": "up", "type": "irradiance_probe", "points": [ {{ "position": [0.1, 0.2, {z}], "normal": [0, 0, 1] }} ] }},
                {{ "name": "fluence", "type": "fluence_probe", "points": [ {{ "position": [0.1, 0.2, {z}] }} ] }} ] }}"#
        ),
    );
    honest_everywhere(
        "probe 1e-9 m above",
        &scene,
        [2048; 3],
        &[2.0 * PI, 8.0 * PI],
        0.05,
    );
}

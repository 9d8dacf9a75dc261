//! Scenes written as JSON text for the tests of error bars that must say
//! when they cannot be trusted (tests/suite/flags.rs) and of the extremes
//! (tests/suite/extremes.rs), and a run that returns the output rows.
#![allow(dead_code)]

use radsense::estimator::{Heuristic, Strategies};
use radsense::math::sampler::SamplerKind;
use radsense::output::{rows, Row};
use radsense::run::{run, Settings, Stop};
use radsense::scene::{load_texts, Scene};

/// One measurement as a test reads it.
#[derive(Clone, Debug)]
pub struct Reading {
    pub sensor: String,
    pub bin: u32,
    pub value: Option<f64>,
    pub std_error: f64,
    pub status: String,
    pub reason: String,
    pub samples: u64,
}

impl Reading {
    fn of(r: &Row) -> Self {
        Reading {
            sensor: r.sensor.to_string(),
            bin: r.bin,
            value: r.value,
            std_error: r.std_error.unwrap_or(0.0),
            status: r.status().to_string(),
            reason: r.reason().unwrap_or_default(),
            samples: r.samples,
        }
    }

    /// (value − exact)/σ (infinite when σ = 0 and the value is off).
    pub fn z(&self, exact: f64) -> f64 {
        let v = self.value.unwrap_or(f64::NAN);
        if (v - exact).abs() <= 1e-12 * exact.abs() {
            0.0
        } else {
            (v - exact) / self.std_error
        }
    }

    pub fn flagged(&self) -> bool {
        self.status == "unconverged"
    }

    /// Honest: within `k` σ and `rel` of the exact value, or flagged with
    /// a reason (never a confident wrong value).
    pub fn honest(&self, exact: f64, k: f64, rel: f64) -> bool {
        let v = self.value.unwrap_or(f64::NAN);
        self.flagged() && !self.reason.is_empty()
            || (self.z(exact).abs() <= k && (v - exact).abs() <= rel * exact.abs())
    }
}

pub fn load(scene: &str, sensors: &str) -> Scene {
    load_texts(scene, "scene", sensors, "sensors").unwrap_or_else(|e| panic!("{e}"))
}

pub fn settings(strategies: Strategies, seed: u64, spp: u64) -> Settings {
    let mut s = Settings::fixed(strategies, seed, spp);
    s.estimator.heuristic = Heuristic::Balance;
    s.sampler = SamplerKind::Sobol;
    s
}

/// Run and read every measurement.
pub fn measure(scene: &Scene, s: &Settings) -> Vec<Reading> {
    let result = run(scene, s, &mut |_, _| {});
    rows(scene, &result).iter().map(Reading::of).collect()
}

/// Run to a relative error (with `--max-depth` if given) and read.
pub fn measure_to(
    scene: &Scene,
    strategies: Strategies,
    seed: u64,
    rel_error: f64,
    max_depth: Option<u32>,
) -> Vec<Reading> {
    let mut s = settings(strategies, seed, 2);
    s.stop = Stop {
        rel_error: Some(rel_error),
        ..Stop::default()
    };
    s.estimator.max_depth = max_depth;
    measure(scene, &s)
}

/// A rectangle shape as JSON.
pub fn rect(name: &str, c: [f64; 3], u: [f64; 3], v: [f64; 3], mat: &str, le: f64) -> String {
    let emit = if le > 0.0 {
        format!(r#", "emission": {{ "radiance": {le} }}"#)
    } else {
        String::new()
    };
    format!(
        r#"{{ "name": "{name}", "type": "rectangle", "center": {c:?}, "u": {u:?}, "v": {v:?}, "material": "{mat}"{emit} }}"#
    )
}

/// The six inward-facing walls of a box centred at `c` with half-sizes
/// `h`, all of material `mat` emitting `le`.
pub fn closed_box(name: &str, c: [f64; 3], h: [f64; 3], mat: &str, le: f64) -> Vec<String> {
    let [x, y, z] = c;
    let [a, b, d] = h;
    vec![
        rect(
            &format!("{name}_floor"),
            [x, y, z - d],
            [a, 0.0, 0.0],
            [0.0, b, 0.0],
            mat,
            le,
        ),
        rect(
            &format!("{name}_ceil"),
            [x, y, z + d],
            [a, 0.0, 0.0],
            [0.0, -b, 0.0],
            mat,
            le,
        ),
        rect(
            &format!("{name}_xp"),
            [x + a, y, z],
            [0.0, 0.0, d],
            [0.0, b, 0.0],
            mat,
            le,
        ),
        rect(
            &format!("{name}_xm"),
            [x - a, y, z],
            [0.0, b, 0.0],
            [0.0, 0.0, d],
            mat,
            le,
        ),
        rect(
            &format!("{name}_yp"),
            [x, y + b, z],
            [a, 0.0, 0.0],
            [0.0, 0.0, d],
            mat,
            le,
        ),
        rect(
            &format!("{name}_ym"),
            [x, y - b, z],
            [0.0, 0.0, d],
            [a, 0.0, 0.0],
            mat,
            le,
        ),
    ]
}

/// A scene document from materials (name, reflectance) and shapes.
pub fn scene_doc(materials: &[(&str, f64)], shapes: &[String], lights: &str) -> String {
    let mats: Vec<String> = materials
        .iter()
        .map(|(n, r)| format!(r#""{n}": {{ "type": "diffuse", "reflectance": {r} }}"#))
        .collect();
    let lights = if lights.is_empty() {
        String::new()
    } else {
        format!(r#", "lights": [{lights}]"#)
    };
    format!(
        r#"{{ "materials": {{ {} }}, "shapes": [ {} ]{lights} }}"#,
        mats.join(", "),
        shapes.join(",\n")
    )
}

/// A radiance meter as JSON.
pub fn meter(name: &str, p: [f64; 3], d: [f64; 3], half_angle_deg: f64) -> String {
    format!(
        r#"{{ "name": "{name}", "type": "radiance_meter", "position": {p:?}, "direction": {d:?}, "half_angle_deg": {half_angle_deg} }}"#
    )
}

/// A sensor document.
pub fn sensors_doc(sensors: &[String]) -> String {
    format!(r#"{{ "sensors": [ {} ] }}"#, sensors.join(",\n"))
}

/// Issue 11's first case: a 1° radiance meter 1 m in front of a black
/// Lambertian emitter (L = 1) of 10 m × 5 m, the wall of a closed diffuse
/// room (ρ = 0.5). The meter reads 1 exactly; MIS gives strategy (1, 1)
/// the weight Ω d²/A = 1.9e-5 of it, and (1, 1) lands in the 1° cone once
/// in about 52 000 iterations.
pub fn meter_room() -> Scene {
    let mut shapes = vec![
        rect(
            "floor",
            [0.0, 0.0, 0.0],
            [5.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            "white",
            0.0,
        ),
        rect(
            "ceiling",
            [0.0, 0.0, 5.0],
            [5.0, 0.0, 0.0],
            [0.0, -1.0, 0.0],
            "white",
            0.0,
        ),
        rect(
            "xp",
            [5.0, 0.0, 2.5],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 2.5],
            "white",
            0.0,
        ),
        rect(
            "xm",
            [-5.0, 0.0, 2.5],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 2.5],
            "white",
            0.0,
        ),
        rect(
            "ym",
            [0.0, -1.0, 2.5],
            [-5.0, 0.0, 0.0],
            [0.0, 0.0, -2.5],
            "white",
            0.0,
        ),
    ];
    shapes.push(rect(
        "lamp",
        [0.0, 1.0, 2.5],
        [5.0, 0.0, 0.0],
        [0.0, 0.0, 2.5],
        "black",
        1.0,
    ));
    load(
        &scene_doc(&[("white", 0.5), ("black", 0.0)], &shapes, ""),
        &sensors_doc(&[meter("meter", [0.0, 0.0, 2.5], [0.0, 1.0, 0.0], 1.0)]),
    )
}

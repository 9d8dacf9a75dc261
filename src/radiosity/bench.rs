//! The radiosity benchmark (`radsense bench --radiosity`, or
//! [`run`] from the library): form-factor time and memory, and the dense
//! and iterative solve times, at about 1 000, 3 000, 10 000 and 50 000
//! elements of the closed cube of scenes/analytic/furnace_05.json (every
//! pair in closed form, so the figures measure the solver's own costs;
//! solved with ρ = 0.8 and only the ceiling emitting),
//! and the form-factor time of the Cornell room (spheres: shadow rays) at
//! about 1 000 elements. Figures: docs/performance.md, "Radiosity".

use super::context::Ctx;
use super::solve::{solve, Method, Packed};
use super::system::{active_sides, form_factors};
use super::{mesh, Problem};
use crate::scene::{InputError, Scene};
use std::time::Instant;

const CUBE: &str = include_str!("../../scenes/analytic/furnace_05.json");
const CUBE_SENSORS: &str =
    r#"{ "sensors": [ { "name": "floor", "type": "patches", "on": "floor" } ] }"#;
const CORNELL_SENSORS: &str =
    r#"{ "sensors": [ { "name": "floor", "type": "patches", "on": "floor" } ] }"#;

/// The process's peak resident memory [bytes] (Linux; 0 elsewhere).
pub fn peak_rss() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with("VmHWM:")).and_then(|l| {
                l.split_whitespace()
                    .nth(1)
                    .and_then(|k| k.parse::<u64>().ok())
            })
        })
        .map_or(0, |kb| kb * 1024)
}

/// The coarse element size giving about `fine` elements after halving.
fn size_for(scene: &Scene, fine: usize) -> f64 {
    let (mut lo, mut hi) = (1e-4f64, 10.0f64);
    for _ in 0..60 {
        let m = (lo * hi).sqrt();
        if 4 * mesh::count(scene, m) > fine {
            lo = m;
        } else {
            hi = m;
        }
    }
    hi
}

/// Run the benchmark, printing one line per measurement.
pub fn run(out: &mut dyn FnMut(&str)) -> Result<(), InputError> {
    let p = Problem {
        scene_file: "furnace_05 (embedded)",
        sensors_file: "bench",
    };
    let cube = crate::scene::load_texts(CUBE, p.scene_file, CUBE_SENSORS, p.sensors_file)?;
    out(&format!(
        "radiosity bench: {} threads; peak memory at start {:.0} MB",
        rayon::current_num_threads(),
        peak_rss() as f64 / 1e6
    ));
    for target in [1000usize, 3000, 10000, 50000] {
        let m = size_for(&cube, target);
        let n = 4 * mesh::count(&cube, m);
        let bytes = Packed::bytes(n) * 3 / 2;
        if bytes > super::solve::DEFAULT_MEMORY_LIMIT {
            out(&format!(
                "cube {n:>6} elements (max-element {m:.4} m): refused: G and its errors need {:.1} GB (dense LU would need {:.1} GB more), over the {:.1} GB limit",
                bytes as f64 / 1e9,
                8.0 * (n as f64) * (n as f64) / 1e9,
                super::solve::DEFAULT_MEMORY_LIMIT as f64 / 1e9
            ));
            continue;
        }
        let mesh = mesh::build(&cube, &p, m)?;
        let ctx = Ctx::new(&cube.geometry, 1e-3, 1e-9, 8);
        let t = Instant::now();
        let active = active_sides(&ctx, &mesh.elems);
        let (g, index, _, errors) =
            form_factors(&ctx, &mesh.elems, &active, u64::MAX).map_err(|r| InputError {
                file: "bench".into(),
                field: String::new(),
                message: r.0,
            })?;
        drop(errors);
        let t_ff = t.elapsed().as_secs_f64();
        let pairs = (mesh.elems.len() * (mesh.elems.len() - 1) / 2) as f64;
        let mut area = vec![0.0; g.n];
        let mut rho = vec![0.0; g.n];
        let mut e = vec![0.0; g.n];
        for (i, ix) in index.iter().enumerate() {
            // ρ = 0.8 everywhere and only the ceiling (shape 1) emitting:
            // a non-uniform B, so that CG has work to do.
            if let Some(k) = ix[0] {
                area[k] = mesh.elems[i].area;
                rho[k] = 0.8;
                e[k] = if mesh.elems[i].shape == Some(1) {
                    std::f64::consts::PI
                } else {
                    0.0
                };
            }
        }
        let mut line = format!(
            "cube {:>6} elements: form factors {t_ff:>8.2} s ({:.2} µs/pair), G {:>7.1} MB",
            mesh.elems.len(),
            1e6 * t_ff / pairs,
            Packed::bytes(g.n) as f64 / 1e6
        );
        for method in [Method::Dense, Method::Iterative] {
            if method == Method::Dense && g.n > super::solve::DENSE_MAX {
                line += &format!(", lu skipped (> {} unknowns)", super::solve::DENSE_MAX);
                continue;
            }
            let t = Instant::now();
            let s = solve(&g, &area, &rho, &e, method, u64::MAX).map_err(|r| InputError {
                file: "bench".into(),
                field: String::new(),
                message: r.0,
            })?;
            line += &format!(
                ", {} {:.3} s (residual {:.1e}{})",
                s.method,
                t.elapsed().as_secs_f64(),
                s.residual,
                if s.iterations > 0 {
                    format!(", {} iterations", s.iterations)
                } else {
                    String::new()
                }
            );
        }
        line += &format!(", peak memory {:.0} MB", peak_rss() as f64 / 1e6);
        out(&line);
    }
    let cornell = crate::scene::load_texts(
        crate::scene::load::CORNELL_SCENE,
        "cornell_box",
        CORNELL_SENSORS,
        "bench",
    )?;
    let m = size_for(&cornell, 1000);
    let mesh = mesh::build(&cornell, &p, m)?;
    let ctx = Ctx::new(&cornell.geometry, 1e-3, 1e-9, 8);
    let mut ctx = ctx;
    ctx.max_order_occluded = 4;
    let t = Instant::now();
    let active = active_sides(&ctx, &mesh.elems);
    let (g, ..) = form_factors(&ctx, &mesh.elems, &active, u64::MAX).map_err(|r| InputError {
        file: "bench".into(),
        field: String::new(),
        message: r.0,
    })?;
    let t_ff = t.elapsed().as_secs_f64();
    let pairs = (mesh.elems.len() * (mesh.elems.len() - 1) / 2) as f64;
    out(&format!(
        "cornell {} elements (two spheres: shadow rays): form factors {t_ff:.2} s ({:.2} µs/pair), G {:.1} MB",
        mesh.elems.len(),
        1e6 * t_ff / pairs,
        Packed::bytes(g.n) as f64 / 1e6
    ));
    Ok(())
}

//! Seed sweeps with two-sided bounds (issue 12, item 2): the heavy-tailed
//! cases at reduced budgets over 24 seeds, every estimator. For each
//! measurement z = (estimate − exact)/σ; if σ is honest, z has (nearly)
//! Student's t distribution with 31 degrees of freedom (32 replicates):
//! E z = 0, E z² = 31/29, Var z² = 2.54. The mean z and the mean z² over
//! the seeds must lie within 3 standard errors of those (the measurements
//! of one run are correlated, so the bounds count seeds, not bins). A σ
//! that is 1.5× too small puts the mean z² at 2.4 (outside), 1.5× too
//! large at 0.48 (outside).

use crate::support::run::analytic_case;
use radsense::estimator::Strategies;
use radsense::load_texts;
use radsense::run::{run, Settings};
use radsense::scene::Scene;
use std::path::Path;

const SEEDS: u64 = 24;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Mean z and mean z² of `(group, bin, exact)` over the seeds, and the
/// bounds check (a measurement that is `unreachable` for the estimator is
/// skipped; zero-variance ones with σ = 0 must be exact).
fn sweep(scene: &Scene, exact: &[(usize, usize, f64)], s: Strategies, spp: u64, label: &str) {
    let (mut zs, mut z2s, mut count) = (0.0, 0.0, 0usize);
    let (mut flagged, mut z2_flagged) = (0usize, 0.0);
    for seed in 0..SEEDS {
        let r = run(
            scene,
            &Settings::fixed(s, 20_000 + seed, spp),
            &mut |_, _| {},
        );
        for &(g, b, x) in exact {
            if r.groups[g].unreachable.is_some() {
                continue;
            }
            let t = &r.groups[g].tally;
            let (m, e) = (t.mean(b), t.std_error(b));
            if e == 0.0 {
                assert!((m - x).abs() <= 1e-9 * x.abs(), "{label}: {m} ± 0 vs {x}");
                continue;
            }
            let z = (m - x) / e;
            if !radsense::run::trust::judge(t, &r.groups[g].record, b)
                .problems
                .is_empty()
            {
                flagged += 1;
                z2_flagged += z * z;
            }
            zs += z;
            z2s += z * z;
            count += 1;
        }
    }
    assert!(count > 0, "{label}: nothing measured");
    let (mz, mz2) = (zs / count as f64, z2s / count as f64);
    let k = SEEDS as f64;
    let (ez2, var_z2) = (31.0 / 29.0, 2.54);
    let (bz, bz2) = (3.0 * (ez2 / k).sqrt(), 3.0 * (var_z2 / k).sqrt());
    println!(
        "{label} {}: mean z {mz:+.3}, mean z² {mz2:.3} ({count} values; {flagged} flagged, their mean z² {:.2})",
        s.name(),
        z2_flagged / flagged.max(1) as f64
    );
    assert!(
        mz.abs() <= bz,
        "{label} {}: mean z {mz} beyond ±{bz:.2}",
        s.name()
    );
    assert!(
        (mz2 - ez2).abs() <= bz2,
        "{label} {}: mean z² {mz2} outside {ez2:.2} ± {bz2:.2}",
        s.name()
    );
}

/// The albedo-0.95 furnace (paths of about 20 bounces) at 1 000
/// iterations, every estimator.
#[test]
fn furnace_095_error_bars_are_honest_across_seeds() {
    let (scene, exact) = analytic_case("furnace_095");
    for s in [Strategies::Bdpt, Strategies::Path, Strategies::Light] {
        sweep(&scene, &exact, s, 1000, "furnace_095");
    }
}

/// The glass block (refraction both ways, total internal reflection, the
/// n² of the adjoint) at 10 000 iterations, every estimator.
#[test]
fn glass_block_error_bars_are_honest_across_seeds() {
    let (scene, exact) = analytic_case("glass_block");
    for s in [Strategies::Bdpt, Strategies::Path, Strategies::Light] {
        sweep(&scene, &exact, s, 10_000, "glass_block");
    }
}

/// A 6 × 6 pinhole camera inside the albedo-0.5 furnace: every pixel
/// reads L = L_e/(1 − ρ) = 2 exactly. Full BDPT into a camera and light
/// tracing's splats onto its image plane (the heavy-tailed (s, 1)
/// strategies), 64 iterations per pixel.
#[test]
fn camera_pixels_are_honest_across_seeds() {
    let scene_text =
        std::fs::read_to_string(root().join("scenes/analytic/furnace_05.json")).expect("scene");
    let sensors = r#"{ "sensors": [ { "name": "cam", "type": "thin_lens",
        "position": [0.2, -0.3, 0.1], "look_at": [0.5, 0.6, -0.2], "up": [0, 0, 1],
        "fov_deg": 70, "resolution": [6, 6], "quantity": "radiance" } ] }"#;
    let scene = load_texts(&scene_text, "furnace_05", sensors, "camera").expect("loads");
    let exact: Vec<(usize, usize, f64)> = (0..36).map(|b| (0, b, 2.0)).collect();
    for s in [Strategies::Bdpt, Strategies::Path, Strategies::Light] {
        sweep(&scene, &exact, s, 64, "furnace camera");
    }
}

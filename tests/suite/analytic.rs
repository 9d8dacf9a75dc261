//! Every estimator against every analytic case (scenes/analytic/exact.json):
//! |estimate − exact| ≤ 4σ and a relative bound, at a fixed seed.

use radsense::estimator::{Heuristic, Strategies};
use radsense::validate::{load_cases, markdown, run_case, run_case_with};
use std::path::Path;

/// Every estimator with the balance heuristic at seed 1, and BDPT with the
/// power heuristic too (the estimator whose weights it changes most), at
/// the independent seed `validate` gives the power rows (1001).
fn check_case(name: &str) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cases = load_cases(root).expect("cases file");
    let case = cases.iter().find(|c| c.name == name).expect("case exists");
    let mut checks = Vec::new();
    for s in [Strategies::Bdpt, Strategies::Path, Strategies::Light] {
        checks.extend(run_case(root, case, s, 1, 1.0).expect("case runs"));
    }
    checks.extend(
        run_case_with(
            root,
            case,
            Strategies::Bdpt,
            Heuristic::Power,
            radsense::validate::seed_for(1, Heuristic::Power),
            1.0,
        )
        .expect("case runs"),
    );
    let table = markdown(&checks);
    println!("{table}");
    assert!(!checks.is_empty());
    for c in &checks {
        assert!(
            c.value.is_some() || c.expect_unreachable,
            "{} {} {}[{}] unreachable\n{table}",
            c.case,
            c.estimator,
            c.sensor,
            c.bin
        );
        assert!(
            c.passes(),
            "{} {} {}[{}] failed\n{table}",
            c.case,
            c.estimator,
            c.sensor,
            c.bin
        );
    }
}

#[test]
fn parallel_squares() {
    check_case("parallel_squares");
}

#[test]
fn disk_probe() {
    check_case("disk_probe");
}

#[test]
fn point_light_patch() {
    check_case("point_patch");
}

#[test]
fn furnace_albedo_050() {
    check_case("furnace_05");
}

#[test]
fn furnace_albedo_095() {
    check_case("furnace_095");
}

#[test]
fn every_case_is_tested() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let names: Vec<String> = load_cases(root)
        .expect("cases")
        .into_iter()
        .map(|c| c.name)
        .collect();
    assert_eq!(
        names,
        [
            "parallel_squares",
            "disk_probe",
            "point_patch",
            "environment",
            "furnace_05",
            "furnace_095",
            "mirror",
            "slab",
            "glass_block",
            "glass_sphere",
            "spot_patch",
            "directional",
            "conductor",
            "meter_disk",
            "sphere_patch",
            "concentric_spheres",
            "triangle_patches",
            "two_sided_emitter",
            "spectral_furnace",
            "spectral_flat",
            "point_1000cd",
            "blackbody_luminance"
        ]
    );
}

/// Radiosity between concentric spheres (an emitting sphere inside a
/// diffuse one): patches on both, probes, a fluence probe and a meter in
/// the gap, every estimator.
#[test]
fn concentric_spheres() {
    check_case("concentric_spheres");
}

#[test]
fn environment() {
    check_case("environment");
}

/// Image method: a plane mirror between side-by-side squares.
#[test]
fn mirror() {
    check_case("mirror");
}

/// Glass slab (angle-dependent Fresnel, all internal reflections) in a
/// box of mirror walls; an ideal meter at normal incidence reads 2n/(n²+1).
#[test]
fn slab() {
    check_case("slab");
}

/// The adjoint test: light tracing behind glass is off by n² if the
/// importance-mode refraction carries the radiance factor.
#[test]
fn glass_block() {
    check_case("glass_block");
}

/// Radiance n² L at the centre of a glass sphere; out of light tracing's
/// reach, which must be reported.
#[test]
fn glass_sphere() {
    check_case("glass_sphere");
}

/// Spot light with its smooth falloff over a patch grid; the plate catches
/// the whole cone and reads the closed-form power.
#[test]
fn spot_patch() {
    check_case("spot_patch");
}

/// Directional light: cosine law on a tilted patch, and the exact shadow
/// of a sphere (a delta direction, reached only by s = 1).
#[test]
fn directional() {
    check_case("directional");
}

#[test]
fn ggx_conductor_plates() {
    check_case("conductor");
}

#[test]
fn finite_cone_meters_on_a_disk() {
    check_case("meter_disk");
}

#[test]
fn patch_on_a_sphere() {
    check_case("sphere_patch");
}

#[test]
fn per_triangle_and_two_sided_patches() {
    check_case("triangle_patches");
}

#[test]
fn two_sided_emitter() {
    check_case("two_sided_emitter");
}

/// The environment case's upward probe (docs/validation.md had it at
/// −3.89σ under bdpt and path at seed 1): over 20 seeds at a quarter of
/// the case's iterations, the mean z is within 4/√20 of 0 and the mean z²
/// within 4 standard deviations of its t-distribution value (31 dof).
#[test]
fn environment_probe_over_twenty_seeds() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cases = load_cases(root).expect("cases file");
    let case = cases
        .iter()
        .find(|c| c.name == "environment")
        .expect("case");
    for s in [Strategies::Bdpt, Strategies::Path] {
        let zs: Vec<f64> = (0..20u64)
            .map(|k| {
                let checks = run_case(root, case, s, 200 + k, 0.25).expect("runs");
                let c = checks.iter().find(|c| c.sensor == "up").expect("up");
                c.z()
            })
            .collect();
        let n = zs.len() as f64;
        let mean = zs.iter().sum::<f64>() / n;
        let z2 = zs.iter().map(|z| z * z).sum::<f64>() / n;
        let nu: f64 = 31.0;
        let (m2, var2) = (
            nu / (nu - 2.0),
            3.0 * nu * nu / ((nu - 2.0) * (nu - 4.0)) - (nu / (nu - 2.0)).powi(2),
        );
        println!("{s:?}: up[0] over 20 seeds: mean z {mean:+.2}, mean z² {z2:.2}");
        assert!(mean.abs() <= 4.0 / n.sqrt(), "{s:?}: mean z {mean}");
        assert!(
            (z2 - m2).abs() <= 4.0 * (var2 / n).sqrt(),
            "{s:?}: mean z² {z2}"
        );
    }
}

#[test]
fn spectral_two_band_furnace() {
    check_case("spectral_furnace");
}

#[test]
fn spectral_flat_bands_read_the_grey_answer() {
    check_case("spectral_flat");
}

#[test]
fn point_source_of_1000_cd() {
    check_case("point_1000cd");
}

#[test]
fn blackbody_luminance_is_its_luminous_efficacy() {
    check_case("blackbody_luminance");
}

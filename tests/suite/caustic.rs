//! A caustic: a Lambertian lamp above a glass sphere (n = 1.5) over a
//! diffuse floor, irradiance patches on the floor under the sphere (on a
//! surface, so light tracing can hit them: t = 0). The light reaching
//! the centre cells passes two delta (refraction) vertices. No exact value:
//! BDPT and light tracing must agree bin by bin within their error bars,
//! and path tracing (which finds the caustic only by hitting the lamp
//! through the sphere) agrees at a longer run (docs/validation.md).

use radsense::estimator::Strategies;
use radsense::output;
use radsense::run::{self, Settings};
use radsense::scene::load_files;
use std::path::Path;

/// (value, σ) per bin of the `under` grid.
fn run_with(strategies: Strategies, spp: u64, seed: u64) -> Vec<(f64, f64)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scene = load_files(
        &root.join("scenes/analytic/caustic.json"),
        &root.join("sensors/analytic/caustic.json"),
    )
    .expect("caustic scene loads");
    let result = run::run(
        &scene,
        &Settings::fixed(strategies, seed, spp),
        &mut |_, _| {},
    );
    output::rows(&scene, &result)
        .iter()
        .map(|r| (r.value.expect("reachable"), r.std_error.expect("error bar")))
        .collect()
}

/// |a − b| ≤ 4 √(σa² + σb²) and |a − b| ≤ rel·max(|b|, b_max/10) in every
/// bin (the floor keeps the relative bound meaningful in the dim, shadowed
/// cells, a tenth of the caustic's peak).
fn agree(a: &[(f64, f64)], b: &[(f64, f64)], rel: f64, what: &str) {
    assert_eq!(a.len(), 16);
    let floor = 0.1 * b.iter().map(|x| x.0).fold(0.0, f64::max);
    for (k, (&(va, sa), &(vb, sb))) in a.iter().zip(b).enumerate() {
        let z = (va - vb) / (sa * sa + sb * sb).sqrt();
        println!("{what} bin {k}: {va:.5} ± {sa:.1e} vs {vb:.5} ± {sb:.1e}: z = {z:+.2}");
        assert!(z.abs() <= 4.0, "{what} bin {k}: z = {z}");
        assert!(
            (va - vb).abs() <= rel * vb.abs().max(floor),
            "{what} bin {k}: relative deviation"
        );
    }
}

#[test]
fn bdpt_light_and_path_agree_on_the_caustic() {
    let bdpt = run_with(Strategies::Bdpt, 160_000, 1);
    let light = run_with(Strategies::Light, 160_000, 2);
    // The centre cells hold the caustic: well above the direct light of
    // the shadowed surroundings, so the test is about the caustic.
    let centre = [5, 6, 9, 10].map(|k| bdpt[k].0);
    let corner = [0, 3, 12, 15].map(|k| bdpt[k].0);
    assert!(
        centre.iter().all(|c| corner.iter().all(|o| c > o)),
        "no caustic: {centre:?} vs {corner:?}"
    );
    agree(&bdpt, &light, 0.03, "bdpt/light");
    let path = run_with(Strategies::Path, 400_000, 3);
    agree(&path, &bdpt, 0.05, "path/bdpt");
}

/// A point or spot light strictly inside a glass sphere over a floor: path
/// tracing provably cannot reach the floor (reach rule 4) and says so; BDPT
/// and light tracing see the caustic. A probe inside the sphere sees the
/// light directly, so the rule must not fire for it.
#[test]
fn enclosed_delta_light_is_out_of_path_tracings_reach() {
    let scene = |light: &str| {
        format!(
            r#"{{ "materials": {{ "glass": {{ "type": "dielectric", "ior": 1.5 }},
                              "floor": {{ "type": "diffuse", "reflectance": 0.5 }} }},
                "shapes": [
                  {{ "name": "floor", "type": "rectangle", "center": [0, 0, 0], "u": [1, 0, 0], "v": [0, 1, 0], "material": "floor" }},
                  {{ "name": "ball", "type": "sphere", "center": [0, 0, 0.6], "radius": 0.3, "material": "glass" }} ],
                "lights": [ {light} ] }}"#
        )
    };
    let sensors = r#"{ "sensors": [
        { "name": "floor", "type": "patches", "on": "floor", "grid": [2, 2] },
        { "name": "inside", "type": "irradiance_probe", "points": [ { "position": [0, 0, 0.5], "normal": [0, 0, 1] } ] } ] }"#;
    let point = r#"{ "type": "point", "position": [0, 0, 0.65], "intensity": 1 }"#;
    let spot = r#"{ "type": "spot", "position": [0.05, 0, 0.6], "direction": [0, 0, -1], "intensity": 1, "half_angle_deg": 60 }"#;
    for light in [point, spot] {
        let s = radsense::scene::load_texts(&scene(light), "enclosed", sensors, "sensors")
            .expect("loads");
        for st in [Strategies::Path, Strategies::Bdpt, Strategies::Light] {
            let result = run::run(&s, &Settings::fixed(st, 7, 2000), &mut |_, _| {});
            let rows = output::rows(&s, &result);
            for r in &rows {
                let out = r.sensor == "floor" && st == Strategies::Path;
                assert_eq!(
                    r.unreachable.is_some(),
                    out,
                    "{} {} {light}",
                    st.name(),
                    r.sensor
                );
                if out {
                    assert!(r
                        .unreachable
                        .is_some_and(|why| why.contains("path tracing")));
                } else {
                    assert!(
                        r.value.is_some_and(|v| v > 0.0),
                        "{} {}",
                        st.name(),
                        r.sensor
                    );
                }
            }
        }
    }
    // With the light outside the sphere, path tracing reaches the floor.
    let outside = r#"{ "type": "point", "position": [0, 0, 1.2], "intensity": 1 }"#;
    let s =
        radsense::scene::load_texts(&scene(outside), "outside", sensors, "sensors").expect("loads");
    let result = run::run(
        &s,
        &Settings::fixed(Strategies::Path, 7, 200),
        &mut |_, _| {},
    );
    assert!(result.groups.iter().all(|g| g.unreachable.is_none()));
}

//! Radiosity (issue 13): exact view factors, reciprocity and closure, the
//! diffuse analytic cases of docs/validation.md, BDPT against radiosity on
//! the Cornell room, and bad input.

use radsense::input::{parse_scene, parse_sensors};
use radsense::radiosity::exact::{
    c11_parallel_rectangles, c14_perpendicular_rectangles, c41_coaxial_disks,
};
use radsense::radiosity::viewfactors::{self, Matrix};
use radsense::radiosity::{self, Options, Outcome, Problem};
use radsense::scene::load_files;
use radsense::scene::Scene;
use std::path::Path;

pub fn scene_only(text: &str) -> Scene {
    let sd = parse_scene(text, "test.json").expect("scene");
    let ss = parse_sensors(r#"{"sensors": []}"#, "none", &sd).expect("sensors");
    Scene::build(&sd, &ss).expect("build")
}

pub fn with_sensors(scene: &str, sensors: &str) -> Scene {
    let sd = parse_scene(scene, "test.json").expect("scene");
    let ss = parse_sensors(sensors, "sensors.json", &sd).expect("sensors");
    Scene::build(&sd, &ss).expect("build")
}

fn entry(m: &Matrix, a: &str, b: &str) -> (f64, f64) {
    let i = m.names.iter().position(|n| n == a).expect("row");
    let j = m.names.iter().position(|n| n == b).expect("column");
    (m.matrix[i][j], m.error[i][j])
}

pub const P: Problem = Problem {
    scene_file: "scene",
    sensors_file: "sensors",
};

pub fn rect(name: &str, c: [f64; 3], u: [f64; 3], v: [f64; 3], extra: &str) -> String {
    format!(
        r#"{{ "name": "{name}", "type": "rectangle", "center": {c:?}, "u": {u:?}, "v": {v:?}, "material": "m"{extra} }}"#
    )
}

/// Howell C-11 and C-14 between shapes, C-41 between disks: closed forms
/// coded independently (exact.rs's catalogue functions) against the
/// general alternating sums the command uses, to 1e-6 relative; the
/// sphere-to-disk case (a numerical integral: the sphere's normals vary)
/// against the closed form of Howell's catalogue (sphere to a coaxial disk)
/// F = ½(1 − 1/√(1 + (r/h)²)) within its own error
/// estimate and 1e-6.
#[test]
fn exact_view_factors() {
    let s = format!(
        r#"{{ "materials": {{ "m": {{ "type": "diffuse", "reflectance": 0.5 }} }}, "shapes": [ {}, {}, {}, {},
        {{ "name": "d1", "type": "disk", "center": [10, 0, 0], "normal": [0, 0, 1], "radius": 0.4 }},
        {{ "name": "d2", "type": "disk", "center": [10, 0, 0.7], "normal": [0, 0, -1], "radius": 0.9 }},
        {{ "name": "ball", "type": "sphere", "center": [-10, 0, 0], "radius": 0.3 }},
        {{ "name": "target", "type": "disk", "center": [-10, 0, 1.2], "normal": [0, 0, -1], "radius": 0.8 }} ] }}"#,
        rect("a", [0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.5, 0.0], ""),
        rect("b", [0.0, 0.0, 0.8], [1.0, 0.0, 0.0], [0.0, -1.5, 0.0], ""),
        rect("c", [20.0, 1.5, 1.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], ""),
        rect("a2", [20.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.5, 0.0], ""),
    )
    .replace("\"radius\": 0.4 }", "\"radius\": 0.4, \"material\": \"m\" }")
    .replace("\"radius\": 0.9 }", "\"radius\": 0.9, \"material\": \"m\" }")
    .replace("\"radius\": 0.3 }", "\"radius\": 0.3, \"material\": \"m\" }")
    .replace("\"radius\": 0.8 }", "\"radius\": 0.8, \"material\": \"m\" }");
    let scene = scene_only(&s);
    let m = viewfactors::compute(&scene, false, "").expect("matrix");
    let close = |got: f64, want: f64, what: &str| {
        assert!(
            (got - want).abs() <= 1e-6 * want,
            "{what}: {got} vs {want} (rel {:.1e})",
            (got - want).abs() / want
        );
    };
    // a, b: 2 × 3 rectangles 0.8 apart (C-11).
    close(
        entry(&m, "a", "b").0,
        c11_parallel_rectangles(2.0, 3.0, 0.8),
        "C-11",
    );
    // a and c share the 2 m edge at y = 1.5; a is 3 wide, c is 2 high (C-14).
    close(
        entry(&m, "a2", "c").0,
        c14_perpendicular_rectangles(2.0, 3.0, 2.0),
        "C-14",
    );
    close(
        entry(&m, "c", "a2").0,
        c14_perpendicular_rectangles(2.0, 2.0, 3.0),
        "C-14 back",
    );
    close(
        entry(&m, "d1", "d2").0,
        c41_coaxial_disks(0.4, 0.9, 0.7),
        "C-41",
    );
    let (f, err) = entry(&m, "ball", "target");
    let want = 0.5 * (1.0 - 1.0 / (1.0 + (0.8f64 / 1.2).powi(2)).sqrt());
    assert!(
        (f - want).abs() <= 1e-6 * want,
        "sphere to disk {f} vs {want}"
    );
    assert!(err <= 1e-5 * want, "its error estimate {err}");
    // The exact entries really are exact: reciprocity of the closed forms.
    let (ab, ba) = (entry(&m, "a", "b").0, entry(&m, "b", "a").0);
    assert!((ab - ba).abs() <= 1e-12 * ab, "{ab} {ba}");
}

/// Reciprocity and closure on closed rooms: the furnace cube (closed
/// forms) to 1e-12, the default room with its sphere (numerical entries)
/// within the stated target, and both between 8 × 8 patch grids of the
/// Cornell room's walls.
#[test]
fn reciprocity_and_closure_on_a_closed_room() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let furnace = load_files(
        &root.join("scenes/analytic/furnace_05.json"),
        &root.join("sensors/analytic/furnace_05.json"),
    )
    .expect("furnace");
    let m = viewfactors::compute(&furnace, false, "").expect("matrix");
    for (k, c) in m.closure.iter().enumerate() {
        assert!((c - 1.0).abs() < 1e-12, "{}: closure {c}", m.names[k]);
    }
    assert!(m.reciprocity_error < 1e-12, "{}", m.reciprocity_error);
    // Opposite faces of a cube: C-11 with X = Y = 1.
    let (f, _) = entry(&m, "floor", "ceiling");
    assert!((f - c11_parallel_rectangles(2.0, 2.0, 2.0)).abs() < 1e-13);

    let room = load_files(
        &root.join("scenes/default.json"),
        &root.join("sensors/default.json"),
    )
    .expect("room");
    let m = viewfactors::compute(&room, false, "").expect("matrix");
    for (k, c) in m.closure.iter().enumerate() {
        let err: f64 = m.error[k].iter().sum();
        assert!(
            (c - 1.0).abs() <= 4.0 * err + 1e-6,
            "{}: closure {c} ± {err}",
            m.names[k]
        );
    }
    // The sphere rests on the floor: its pairs are numerical, and the
    // contact point limits them to about 1e-2; each pair's reciprocity gap
    // must lie within its error estimates.
    assert!(
        m.reciprocity_error < 0.05,
        "default room: {}",
        m.reciprocity_error
    );
    for a in 0..m.names.len() {
        for b in 0..m.names.len() {
            // Rows are from the front side: a pair seen front-to-back in
            // one direction only (the ceiling and the lamp's back) is not
            // reciprocal in this matrix.
            if m.matrix[a][b] == 0.0 || m.matrix[b][a] == 0.0 {
                continue;
            }
            let gap = (m.areas[a] * m.matrix[a][b] - m.areas[b] * m.matrix[b][a]).abs();
            let est = m.areas[a] * m.error[a][b] + m.areas[b] * m.error[b][a];
            assert!(
                gap <= 4.0 * est + 1e-12,
                "{} / {}: gap {gap:.2e}, estimates {est:.2e}",
                m.names[a],
                m.names[b]
            );
        }
    }

    let cornell = load_files(
        &root.join("scenes/cornell_box.json"),
        &root.join("sensors/cornell_walls.json"),
    )
    .expect("cornell");
    let m = viewfactors::compute(&cornell, true, "sensors/cornell_walls.json").expect("matrix");
    assert_eq!(m.names.len(), 320);
    assert_eq!(m.names[0], "floor[0]");
    assert!(
        m.reciprocity_error < 1e-3,
        "cornell: {}",
        m.reciprocity_error
    );
    // Patch rows do not close (the light and spheres are not patches);
    // every row sum stays below 1.
    let (lo, hi) = m
        .closure
        .iter()
        .fold((1.0f64, 0.0f64), |(a, b), &c| (a.min(c), b.max(c)));
    // The ceiling cells behind the lamp see only its back (closure 0); the
    // spheres, the lamp and the open front take the rest.
    assert!(
        lo >= 0.0 && hi < 1.0 + 1e-9,
        "closure of the patch rows in [{lo}, {hi}]"
    );
}

fn value(o: &Outcome, sensor: &str, bin: u32) -> (f64, f64) {
    let m = o
        .measurements
        .iter()
        .find(|m| m.sensor == sensor && m.bin == bin)
        .expect("measurement");
    (m.value, m.discretization_error)
}

/// Every diffuse analytic case of scenes/analytic/exact.json: radiosity
/// within 2 × its discretisation error (+ 1e-9 relative; the bound of
/// `radsense validate --radiosity`, `verify::Check::passes`) and within
/// the case's relative bound; the furnaces, where B is exact, to 1e-9.
#[test]
fn diffuse_analytic_cases() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cases = radsense::validate::load_cases(root).expect("cases");
    let mut ran = 0;
    for case in &cases {
        if !radsense::radiosity::verify::DIFFUSE_CASES.contains(&case.name.as_str()) {
            continue;
        }
        let scene = load_files(
            &root.join("scenes/analytic").join(&case.scene),
            &root.join("sensors/analytic").join(&case.sensors),
        )
        .expect("case");
        let o = radiosity::run(&scene, &P, &Options::default()).expect("solve");
        for e in &case.exact {
            let (v, d) = value(&o, &e.sensor, e.bin);
            let dev = (v - e.value).abs();
            let furnace = case.name.starts_with("furnace");
            let bound = if furnace {
                1e-9
            } else {
                radsense::radiosity::verify::ANALYTIC_REL_TOL
            };
            assert!(
                dev <= 2.0 * d + 1e-9 * e.value.abs(),
                "{} {}[{}]: {v} vs {} (discretisation error {d})",
                case.name,
                e.sensor,
                e.bin,
                e.value
            );
            assert!(
                dev <= bound * e.value.abs(),
                "{} {}[{}]: {v} vs {} (rel {:.1e})",
                case.name,
                e.sensor,
                e.bin,
                e.value,
                dev / e.value
            );
        }
        ran += 1;
    }
    assert_eq!(ran, 9);
}

/// A furnace whose B is exact: every element of the ρ = 0.95 cube has
/// B = π L_e/(1 − ρ), with both solvers, and the residual is tiny.
#[test]
fn furnace_radiosity_is_exact_with_both_solvers() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scene = load_files(
        &root.join("scenes/analytic/furnace_095.json"),
        &root.join("sensors/analytic/furnace_095.json"),
    )
    .expect("furnace");
    for method in [radiosity::Method::Dense, radiosity::Method::Iterative] {
        let o = radiosity::run(
            &scene,
            &P,
            &Options {
                method,
                max_element: Some(0.5),
                ..Options::default()
            },
        )
        .expect("solve");
        assert!(
            o.residual.0 < 1e-11,
            "{method:?}: residual {}",
            o.residual.0
        );
        let (v, d) = value(&o, "floor", 3);
        let exact = 20.0 * std::f64::consts::PI;
        assert!(
            (v - exact).abs() < 1e-9 * exact && d < 1e-8 * exact,
            "{method:?}: {v} ± {d}"
        );
        let (m, _) = value(&o, "meter", 0);
        assert!((m - 20.0).abs() < 1e-9 * 20.0, "{method:?}: meter {m}");
    }
}

/// BDPT against radiosity on the Cornell room (walls as 8 × 8 grids,
/// probes, a fluence probe and a cone meter): every measurement within
/// 4σ_BDPT + 2·discretisation error and 10 %; the discretisation error
/// shrinks when the mesh is halved.
#[test]
fn bdpt_agrees_with_radiosity_on_the_cornell_room() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (sp, np) = (
        root.join("scenes/cornell_box.json"),
        root.join("sensors/cornell_walls.json"),
    );
    let coarse = radiosity::verify::against_bdpt("cornell", &sp, &np, 4096, 1, Some(0.25), 0.1)
        .expect("coarse");
    let fine = radiosity::verify::against_bdpt("cornell", &sp, &np, 4096, 1, Some(0.125), 0.1)
        .expect("fine");
    let failed: Vec<&radiosity::verify::Check> = fine.iter().filter(|c| !c.passes()).collect();
    eprintln!("{}", radiosity::verify::markdown(&fine[..8]));
    // Radiosity flags exactly the four ceiling cells behind the lamp (a
    // gap of 1 mm, `radiosity::gap`), where it reads a fifth of BDPT's
    // value; every other row holds without an allowance.
    let flagged: Vec<&str> = fine
        .iter()
        .filter(|c| c.flagged)
        .map(|c| c.measurement.as_str())
        .collect();
    assert_eq!(
        flagged,
        ["ceiling[27]", "ceiling[28]", "ceiling[35]", "ceiling[36]"]
    );
    for c in fine.iter().filter(|c| c.flagged) {
        assert!(c.value < 0.5 * c.reference, "{c:?}");
    }
    assert!(
        failed.is_empty(),
        "{} of {} fail:\n{}",
        failed.len(),
        fine.len(),
        radiosity::verify::markdown(&failed.into_iter().cloned().collect::<Vec<_>>())
    );
    // Few rows may fall back on the combined bound alone (radiosity's own
    // estimate exceeds the relative bound: the sphere-floor contacts).
    let loose: Vec<radiosity::verify::Check> = fine
        .iter()
        .filter(|c| c.beyond_rel_bound())
        .cloned()
        .collect();
    eprintln!(
        "beyond the relative bound:\n{}",
        radiosity::verify::markdown(&loose)
    );
    assert!(
        loose.len() <= fine.len() / 10,
        "{} rows beyond the relative bound",
        loose.len()
    );
    let mean = |c: &[radiosity::verify::Check]| {
        c.iter()
            .map(|c| c.discretization_error / c.value.abs())
            .sum::<f64>()
            / c.len() as f64
    };
    let (dc, df) = (mean(&coarse), mean(&fine));
    eprintln!("mean relative discretisation error: {dc:.2e} at 0.25 m, {df:.2e} at 0.125 m");
    assert!(df < 0.9 * dc, "{df} vs {dc}");
    // The agreement is not vacuous: the errors are small.
    assert!(df < 0.05, "{df}");
}

/// The bands of a spectral scene share the form factors of band 0
/// (`radiosity::spectral`): every band's values and errors are those of
/// solving that band alone, bit for bit.
#[test]
fn spectral_bands_sharing_form_factors_equal_their_own_solves() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let st = std::fs::read_to_string(root.join("scenes/spectral_room.json")).expect("scene");
    let nt = std::fs::read_to_string(root.join("sensors/spectral_room.json")).expect("sensors");
    let load = |b: usize| radsense::scene::load::load_texts_band(&st, "s.json", &nt, "n.json", b);
    let first = load(0).expect("band 0");
    let o = Options {
        max_element: Some(0.5),
        ..Options::default()
    };
    let shared = radiosity::spectral::run_bands(&first, &load, &P, &o).expect("bands");
    assert_eq!(shared.outcomes.len(), 8);
    for (b, got) in shared.outcomes.iter().enumerate() {
        let alone = radiosity::run(&load(b).expect("band"), &P, &o).expect("solve");
        let bits = |o: &Outcome| -> Vec<(u64, u64)> {
            o.measurements
                .iter()
                .map(|m| (m.value.to_bits(), m.discretization_error.to_bits()))
                .collect()
        };
        assert_eq!(bits(got), bits(&alone), "band {b}");
    }
    // The bands differ (the test compares something).
    let v = |b: usize| shared.outcomes[b].measurements[0].value;
    assert!((v(0) - v(7)).abs() > 1e-3 * v(7).abs(), "{} {}", v(0), v(7));
}

/// The inside of a sphere (docs/radiosity.md, "View factors"): a lone
/// sphere's inside cells exchange in closed form (each row sums to 1 to
/// rounding, the diagonal is A²/(4πR²)); between concentric spheres the
/// outer inside sees the inner sphere over (r₁/r₂)² = 1/4 of its view and
/// closes to 1, and the inner outside sees only the outer inside, within
/// the view factors' own error estimates and within fixed bounds about
/// 2.5 times the largest deviation measured over the cells (the inner
/// sphere's share and the outer closure 2e-4: bound 5e-4; the inner
/// sphere's view of the outer 5.2e-4: bound 1e-3).
#[test]
fn sphere_insides_close_and_exchange_in_closed_form() {
    use radsense::radiosity::context::Ctx;
    use radsense::radiosity::{mesh, system};
    let sphere = |name: &str, r: f64| {
        format!(
            r#"{{ "name": "{name}", "type": "sphere", "center": [0, 0, 0], "radius": {r}, "material": "m" }}"#
        )
    };
    let scene_of = |shapes: &[String]| {
        scene_only(&format!(
            r#"{{ "materials": {{ "m": {{ "type": "diffuse", "reflectance": 0.5 }} }}, "shapes": [ {} ] }}"#,
            shapes.join(", ")
        ))
    };
    // Per element side (element, side): Σ_b G_ab / A over the columns b
    // of each shape, and the row's summed error estimates / A.
    let rows = |scene: &Scene, max_element: f64| {
        let m = mesh::build(scene, &P, max_element).expect("mesh");
        let ctx = Ctx::new(&scene.geometry, 1e-3, 1e-9, 8);
        let active = system::active_sides(&ctx, &m.elems);
        let (g, index, _, errors) =
            system::form_factors(&ctx, &m.elems, &active, u64::MAX).expect("form factors");
        let mut out = Vec::new();
        for (i, ei) in m.elems.iter().enumerate() {
            for si in 0..2 {
                let Some(a) = index[i][si] else { continue };
                let mut by_shape = [0.0f64; 2];
                let mut err = 0.0f64;
                for (j, ej) in m.elems.iter().enumerate() {
                    for b in index[j].iter().flatten() {
                        let v = g.get(a, *b);
                        by_shape[ej.shape.expect("shape") as usize] += v / ei.area;
                        let (lo, hi) = if a <= *b { (a, *b) } else { (*b, a) };
                        err += f64::from(errors[g.row_start(lo) + hi - lo]) / ei.area;
                    }
                }
                out.push((
                    ei.shape.expect("shape"),
                    si,
                    by_shape,
                    err,
                    g.get(a, a),
                    ei.area,
                ));
            }
        }
        out
    };
    let r = 0.7;
    let lone = rows(&scene_of(&[sphere("ball", r)]), 0.3);
    assert!(lone.len() > 16, "{} sides", lone.len());
    for (_, side, sums, _, diag, area) in &lone {
        assert_eq!(*side, 1, "a lone sphere's outside sees nothing: no unknown");
        assert!((sums[0] - 1.0).abs() < 1e-12, "closure {}", sums[0]);
        let want = area * area / (4.0 * std::f64::consts::PI * r * r);
        assert!((diag - want).abs() <= 1e-12 * want, "G_ii {diag} vs {want}");
    }
    let two = rows(
        &scene_of(&[sphere("inner", 0.5), sphere("outer", 1.0)]),
        0.45,
    );
    let mut seen = [0usize; 2];
    for (shape, side, sums, err, _, _) in &two {
        let (to_inner, to_outer) = (sums[0], sums[1]);
        match (shape, side) {
            // The inner sphere's outside: all of its view is the outer inside.
            (0, 0) => {
                let dev = (to_outer - 1.0).abs();
                assert!(dev <= 4.0 * err + 1e-9 && dev <= 1e-3, "{to_outer} ± {err}");
                assert_eq!(to_inner, 0.0);
                seen[0] += 1;
            }
            // The outer inside: 1/4 to the inner sphere, 3/4 to itself.
            (1, 1) => {
                let dev = (to_inner - 0.25).abs();
                assert!(dev <= 4.0 * err + 1e-9 && dev <= 5e-4, "{to_inner} ± {err}");
                let dev = (to_inner + to_outer - 1.0).abs();
                assert!(
                    dev <= 4.0 * err + 1e-9 && dev <= 5e-4,
                    "closure {} ± {err}",
                    to_inner + to_outer
                );
                seen[1] += 1;
            }
            // The inner inside sees only itself, in closed form.
            (0, 1) => assert!(
                (to_inner - 1.0).abs() < 1e-12 && to_outer == 0.0,
                "{sums:?}"
            ),
            // The outer outside sees nothing.
            _ => assert!(to_inner + to_outer == 0.0, "{shape} {side}: {sums:?}"),
        }
    }
    assert!(seen[0] > 0 && seen[1] > 0, "{seen:?}");
}

/// An integrating sphere: a point light I at the centre of a diffuse
/// sphere (R = 1 m, ρ = 0.5) lights the wall uniformly, so the wall's
/// irradiance is E = I/R² + ρ E (the inside sees itself whole): E =
/// I/(R²(1 − ρ)) = 2 W m⁻². A probe inside facing away from the light
/// reads the wall's π L = ρ E = 1, facing it I/d² + ρ E; a meter reads
/// ρE/π. Point light inside, the inside's unknowns and gathers from
/// inside: every value within 2d + 1e-9 relative and 1e-5 relative
/// (the closed forms of the inside pairs make the wall exact to
/// rounding; the probes' gathers are within 6e-7).
#[test]
fn integrating_sphere() {
    let scene = r#"{ "materials": { "m": { "type": "diffuse", "reflectance": 0.5 } },
        "shapes": [ { "name": "ball", "type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m" } ],
        "lights": [ { "type": "point", "position": [0, 0, 0], "intensity": 1 } ] }"#;
    let sensors = r#"{ "sensors": [
        { "name": "wall", "type": "patches", "on": "ball", "two_sided": true },
        { "name": "probe", "type": "irradiance_probe", "points": [
            { "position": [0.3, 0, 0], "normal": [1, 0, 0] },
            { "position": [0.3, 0, 0], "normal": [-1, 0, 0] } ] },
        { "name": "meter", "type": "radiance_meter", "position": [0, 0.2, 0], "direction": [0, 1, 0], "half_angle_deg": 20 } ] }"#;
    let s = with_sensors(scene, sensors);
    let o = radiosity::run(&s, &P, &Options::default()).expect("solve");
    let e = 2.0;
    for (sensor, bin, want) in [
        ("wall", 0, e),
        ("probe", 0, 0.5 * e),
        ("probe", 1, 1.0 / 0.09 + 0.5 * e),
        ("meter", 0, 0.5 * e / std::f64::consts::PI),
    ] {
        let (v, d) = value(&o, sensor, bin);
        let dev = (v - want).abs();
        assert!(
            dev <= 2.0 * d + 1e-9 * want && dev <= 1e-5 * want,
            "{sensor}[{bin}]: {v} ± {d} vs {want}"
        );
    }
}

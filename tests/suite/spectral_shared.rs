//! Bands that share paths (docs/physics.md, "Spectra"; src/scene/bands.rs,
//! src/estimator/bands.rs): one run whose paths carry a throughput per
//! band agrees with one run per band, on a scene with every material and
//! light kind whose value a band changes; a dim band rides the paths of a
//! bright one with honest error bars; a scene that cannot share paths says
//! why and runs band by band.

use crate::spectral::{check, furnace, furnace_sensors, row, spectral, spectral_with};
use crate::support::gltf_builder::Builder;
use crate::support::gltf_files::png;
use crate::support::run::fresh_dir;
use radsense::estimator::Strategies;
use radsense::output::Row;
use radsense::run::Settings;
use radsense::scene::load::load_texts_band;
use radsense::spectral_run::{run_bands, BandPaths};
use serde_json::{json, Value};

/// The spectral room (scenes/spectral_room.json) with spectral mirrors,
/// rough and smooth conductors, glass, and point, spot and environment
/// lights of their own spectra, beside its blackbody lamp; four bands.
fn rich_room() -> Value {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("scenes/spectral_room.json")).expect("scene");
    let mut s: Value = serde_json::from_str(&text).expect("json");
    s["bands_nm"] = json!([[380, 480], [480, 580], [580, 680], [680, 780]]);
    let m = &mut s["materials"];
    m["mirror"] = json!({"type": "mirror", "reflectance": [0.9, 0.2, 0.6, 0.95]});
    m["brass"] = json!({"type": "conductor", "roughness": 0.35,
        "reflectance": {"nm": [380, 500, 600, 780], "values": [0.3, 0.5, 0.9, 0.95]}});
    m["chrome"] =
        json!({"type": "conductor", "roughness": 0.0, "reflectance": [0.55, 0.6, 0.62, 0.65]});
    m["glass"] = json!({"type": "dielectric", "ior": 1.5});
    let shapes = s["shapes"].as_array_mut().expect("shapes");
    for sh in shapes.iter_mut() {
        match sh["name"].as_str() {
            Some("ball") => sh["material"] = json!("brass"),
            Some("box") => sh["material"] = json!("glass"),
            _ => {}
        }
    }
    shapes.push(json!({"name": "m1", "type": "sphere", "center": [0.2, 0.7, 0.15], "radius": 0.12, "material": "mirror"}));
    shapes.push(json!({"name": "c1", "type": "sphere", "center": [0.8, 0.75, 0.6], "radius": 0.1, "material": "chrome"}));
    s["lights"] = json!([
        {"type": "point", "position": [0.3, 0.4, 0.8], "intensity": {"illuminant": "D65", "scale": 0.02}},
        {"type": "spot", "position": [0.7, 0.3, 0.9], "direction": [0, 0.3, -1], "half_angle_deg": 40,
         "intensity": {"blackbody_k": 5000, "scale": 0.05}},
        {"type": "environment", "radiance": [0.01, 0.02, 0.0, 0.005]}
    ]);
    s
}

/// The spectral room's sensors (sensors/spectral_room.json), its lux grid
/// 2 × 2.
fn room_sensors() -> Value {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("sensors/spectral_room.json")).expect("sensors");
    let mut s: Value = serde_json::from_str(&text).expect("json");
    s["sensors"][0]["grid"] = json!([2, 2]);
    s
}

/// Every row of `a` and `b` (the same rows in the same order) agrees:
/// |a − b| ≤ 4.5 √(σ_a² + σ_b²) and ≤ 5 % of their mean. Every row of `a`
/// is `ok`; a row that `b`, the reference, flags is not compared, and at
/// most a quarter may be.
fn agree(what: &str, a: &[Row], b: &[Row]) {
    assert_eq!(a.len(), b.len(), "{what}: row counts");
    let mut skipped = 0;
    for (x, y) in a.iter().zip(b) {
        assert_eq!((x.sensor, x.bin, x.channel), (y.sensor, y.bin, y.channel));
        assert_eq!(x.status(), "ok", "{what}: {} {:?}", x.sensor, x.reason());
        if y.status() != "ok" {
            skipped += 1;
            assert!(
                4 * skipped <= a.len(),
                "{what}: {} {:?}",
                y.sensor,
                y.reason()
            );
            continue;
        }
        let (u, v) = (x.value.expect("value"), y.value.expect("value"));
        let s = x.std_error.expect("σ").hypot(y.std_error.expect("σ"));
        let d = (u - v).abs();
        assert!(
            d <= 4.5 * s && d <= 0.05 * 0.5 * (u + v).abs(),
            "{what}: {}[{}] {:?}: {u} vs {v} ({:.1} σ)",
            x.sensor,
            x.bin,
            x.channel,
            d / s
        );
    }
}

/// Iterations of the rich room: σ about 1.3 % on its noisiest channel.
const SPP: u64 = 24000;

/// Shared paths against one run per band, under BDPT and path tracing,
/// on every channel of every sensor of the rich room.
#[test]
fn shared_paths_agree_with_one_run_per_band() {
    let (scene, sensors) = (rich_room(), room_sensors());
    let shared = spectral(&scene, &sensors, Strategies::Bdpt, 3, SPP);
    assert!(
        shared
            .result
            .partial_reach
            .iter()
            .any(|n| n.contains("paths every band shares")),
        "{:?}",
        shared.result.partial_reach
    );
    let separate = spectral_with(
        &scene,
        &sensors,
        Strategies::Bdpt,
        3,
        SPP,
        BandPaths::Separate,
    );
    agree(
        "shared vs separate (bdpt)",
        &shared.rows(),
        &separate.rows(),
    );
    // Path tracing cannot reach the point and spot lights' caustics (the
    // glass ball, the mirrors): it agrees with itself, not with BDPT.
    let path = spectral(&scene, &sensors, Strategies::Path, 4, SPP);
    let path_separate = spectral_with(
        &scene,
        &sensors,
        Strategies::Path,
        4,
        SPP,
        BandPaths::Separate,
    );
    agree(
        "shared vs separate (path)",
        &path.rows(),
        &path_separate.rows(),
    );
    // One run: a band's paths cost no more than the grey run's.
    assert!(shared.result.paths * 3 < separate.result.paths);
}

/// A furnace whose two bands have albedos 0.95 and 0.2: the dim band's
/// paths are the bright band's, roulette follows the bright one, and the
/// dim band's throughput (0.2/0.95)^k is at most 1. Both read their exact
/// L_b = L_e/(1 − ρ_b) (4σ, 2 %) with error bars near their seeds' spread.
#[test]
fn a_dim_band_rides_the_paths_of_a_bright_one() {
    let scene = furnace(
        Some(json!([[400, 500], [500, 600]])),
        json!([0.95, 0.2]),
        json!(1.0),
    );
    let exact = [20.0, 1.25];
    let mut values = vec![Vec::new(); 2];
    for seed in 1..=6 {
        let run = spectral(
            &scene,
            &furnace_sensors(Value::Null),
            Strategies::Bdpt,
            seed,
            4000,
        );
        for (b, band) in ["400-500 nm", "500-600 nm"].iter().enumerate() {
            let m = row(&run, "meter", 0, Some(band));
            check(&format!("seed {seed}: meter {band}"), &m, exact[b]);
            values[b].push((m.0, m.1));
        }
    }
    // The reported σ against the spread of the six estimates: an error
    // bar of the right size (within a factor 2.5 either way at n = 6).
    for (b, v) in values.iter().enumerate() {
        let n = v.len() as f64;
        let mean = v.iter().map(|x| x.0).sum::<f64>() / n;
        let spread = (v.iter().map(|x| (x.0 - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        let sigma = (v.iter().map(|x| x.1 * x.1).sum::<f64>() / n).sqrt();
        assert!(
            spread < 2.5 * sigma && sigma < 2.5 * spread,
            "band {b}: spread {spread}, reported σ {sigma}"
        );
    }
}

/// A glTF material with a base-colour texture has a different band
/// ratio at every texel: the scene runs one run per band and says why.
#[test]
fn a_textured_scene_runs_band_by_band_and_says_why() {
    let dir = fresh_dir("spectral-textured");
    let mut b = Builder {
        materials: vec![json!({"name": "board", "pbrMetallicRoughness": {
            "baseColorTexture": {"index": 0}, "metallicFactor": 0.0}})],
        ..Builder::default()
    };
    let tri = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let uv = b.floats(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
    let mesh = b.mesh_with("board", &tri, &[0, 1, 2], Some(0), &[("TEXCOORD_0", uv)]);
    b.node(json!({"name": "board", "mesh": mesh}));
    b.scene = Some(vec![0]);
    b.extra.insert("textures".into(), json!([{"source": 0}]));
    b.extra.insert("images".into(), json!([{"uri": "t.png"}]));
    std::fs::write(dir.join("m.gltf"), b.embedded()).expect("write");
    std::fs::write(
        dir.join("t.png"),
        png(2, 1, 3, &[188, 94, 47, 255, 200, 120]),
    )
    .expect("write");
    let scene = json!({"bands_nm": [[400, 500], [500, 600]],
        "shapes": [{"name": "m", "type": "gltf", "file": "m.gltf"}],
        "lights": [{"type": "point", "position": [0.3, 0.3, -1.0], "intensity": 1.0}]});
    let sensors = json!({"sensors": [{"name": "p", "type": "irradiance_probe",
        "points": [{"position": [0.3, 0.3, -0.5], "normal": [0, 0, 1]}]}]});
    let path = dir.join("s.json");
    let name = path.to_str().expect("utf-8");
    let (st, nt) = (scene.to_string(), sensors.to_string());
    let load = |b: usize| load_texts_band(&st, name, &nt, "n.json", b);
    let run = run_bands(
        load(0).expect("loads"),
        &Settings::fixed(Strategies::Bdpt, 1, 64),
        BandPaths::Shared,
        &load,
        &mut |_, sc, s| radsense::run::run(sc, s, &mut |_, _| {}),
    )
    .expect("runs");
    let notes = run.result.partial_reach.join("\n");
    assert!(
        notes.contains("each measured by its own run")
            && notes.contains(
                "the bands cannot share paths: a material varies over its surfaces by a texture"
            ),
        "{notes}"
    );
    assert!(run.rows().iter().all(|r| r.status() == "ok"));
}

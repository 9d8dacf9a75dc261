//! Spectral scenes and photometric sensors (docs/physics.md, "Spectra";
//! docs/formats.md, "Spectra"): the analytic cases of issue 16 and the
//! bad input it lists. Statistical checks: |value − exact| ≤ 4σ and
//! ≤ 2 % relative, at fixed seeds.

use crate::support::run::{fresh_dir, radsense, text};
use radsense::estimator::Strategies;
use radsense::run::Settings;
use radsense::scene::load::load_texts_band;
use radsense::spectral_run::{run_bands, BandPaths, SpectralRun};
use radsense::spectrum::{blackbody, cie};
use serde_json::{json, Value};
use std::f64::consts::PI;

/// Run a spectral scene (JSON values) through the library, its bands
/// sharing paths where they can.
pub(crate) fn spectral(
    scene: &Value,
    sensors: &Value,
    strategies: Strategies,
    seed: u64,
    spp: u64,
) -> SpectralRun {
    spectral_with(scene, sensors, strategies, seed, spp, BandPaths::Shared)
}

/// [`spectral`] with the bands measured as `paths` says.
pub(crate) fn spectral_with(
    scene: &Value,
    sensors: &Value,
    strategies: Strategies,
    seed: u64,
    spp: u64,
    paths: BandPaths,
) -> SpectralRun {
    let (st, nt) = (scene.to_string(), sensors.to_string());
    let load = |b: usize| load_texts_band(&st, "s.json", &nt, "n.json", b);
    let first = load(0).expect("loads");
    run_bands(
        first,
        &Settings::fixed(strategies, seed, spp),
        paths,
        &load,
        &mut |_, scene, s| radsense::run::run(scene, s, &mut |_, _| {}),
    )
    .expect("runs")
}

/// The (value, σ, unit) of `sensor`[`bin`] in channel `channel`.
pub(crate) fn row(
    run: &SpectralRun,
    sensor: &str,
    bin: u32,
    channel: Option<&str>,
) -> (f64, f64, String) {
    let rows = run.rows();
    let r = rows
        .iter()
        .find(|r| r.sensor == sensor && r.bin == bin && r.channel == channel)
        .unwrap_or_else(|| panic!("no row {sensor}[{bin}] {channel:?}"));
    assert_eq!(
        r.status(),
        "ok",
        "{sensor}[{bin}] {channel:?}: {:?}",
        r.reason()
    );
    (
        r.value.expect("value"),
        r.std_error.expect("σ"),
        r.unit.to_string(),
    )
}

/// The project's statistical rule.
pub(crate) fn check(what: &str, (v, s, _): &(f64, f64, String), exact: f64) {
    let d = (v - exact).abs();
    assert!(
        d <= 4.0 * s && d <= 0.02 * exact.abs(),
        "{what}: {v} ± {s}, exact {exact} ({:.1} σ, {:.2e} relative)",
        d / s,
        d / exact.abs()
    );
}

/// A closed cube of side 2 whose walls emit `radiance` and reflect
/// `reflectance` (scenes/analytic/furnace_05.json with other values).
pub(crate) fn furnace(bands: Option<Value>, reflectance: Value, radiance: Value) -> Value {
    let mut s: Value = serde_json::from_str(
        &std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("scenes/analytic/furnace_05.json"),
        )
        .expect("scene"),
    )
    .expect("json");
    s["materials"]["wall"]["reflectance"] = reflectance;
    for shape in s["shapes"].as_array_mut().expect("shapes") {
        shape["emission"]["radiance"] = radiance.clone();
    }
    if let Some(b) = bands {
        s["bands_nm"] = b;
    }
    s
}

/// A radiance meter, an irradiance probe and a fluence probe at the
/// centre, all with `response` (none when `Value::Null`).
pub(crate) fn furnace_sensors(response: Value) -> Value {
    let mut s = json!({"sensors": [
        {"name": "meter", "type": "radiance_meter", "position": [0.1, -0.2, 0.3],
         "direction": [0.6, 0.0, 0.8], "half_angle_deg": 45.0},
        {"name": "probe", "type": "irradiance_probe",
         "points": [{"position": [0.1, 0.2, -0.3], "normal": [0, 0, 1]}]},
        {"name": "fluence", "type": "fluence_probe", "points": [{"position": [0, 0, 0]}]}
    ]});
    if !response.is_null() {
        for x in s["sensors"].as_array_mut().expect("sensors") {
            x["response"] = response.clone();
        }
    }
    s
}

/// Two bands with albedos 0.5 and 0.8: L_b = L_e,b/(1 − ρ_b) = 2 and 5
/// (radiance), π L_b (irradiance) and 4π L_b (fluence) in each band,
/// under bdpt and path.
#[test]
fn two_band_furnace() {
    let scene = furnace(
        Some(json!([[400, 500], [500, 600]])),
        json!([0.5, 0.8]),
        json!(1.0),
    );
    for strategies in [Strategies::Bdpt, Strategies::Path] {
        let run = spectral(&scene, &furnace_sensors(Value::Null), strategies, 7, 6000);
        for (band, l) in [("400-500 nm", 2.0), ("500-600 nm", 5.0)] {
            let m = row(&run, "meter", 0, Some(band));
            assert_eq!(m.2, "W m^-2 sr^-1 nm^-1");
            check(&format!("{strategies:?} meter {band}"), &m, l);
            check(
                &format!("{strategies:?} probe {band}"),
                &row(&run, "probe", 0, Some(band)),
                PI * l,
            );
            check(
                &format!("{strategies:?} fluence {band}"),
                &row(&run, "fluence", 0, Some(band)),
                4.0 * PI * l,
            );
        }
    }
}

/// Photometry of the two-band furnace: the luminance is
/// 683 Σ_b L_b ∫_b V dλ (cd m⁻²), the illuminance π times it (lx); the
/// tristimulus Y equals it, and X, Z weight x̄, z̄ the same way.
#[test]
fn photopic_and_xyz_of_a_two_band_furnace() {
    let scene = furnace(
        Some(json!([[400, 500], [500, 600]])),
        json!([0.5, 0.8]),
        json!(1.0),
    );
    let v = cie::photopic();
    let [x, y, z] = cie::xyz();
    let weigh = |t: &radsense::spectrum::Table| {
        683.0 * (2.0 * t.integral(400.0, 500.0) + 5.0 * t.integral(500.0, 600.0))
    };
    let run = spectral(
        &scene,
        &furnace_sensors(json!("photopic")),
        Strategies::Bdpt,
        3,
        6000,
    );
    let lum = row(&run, "meter", 0, Some("V"));
    assert_eq!(lum.2, "cd m^-2");
    check("luminance", &lum, weigh(v));
    let e = row(&run, "probe", 0, Some("V"));
    assert_eq!(e.2, "lx");
    check("illuminance", &e, PI * weigh(v));
    let run = spectral(
        &scene,
        &furnace_sensors(json!("cie1931_xyz")),
        Strategies::Bdpt,
        3,
        6000,
    );
    check("X", &row(&run, "meter", 0, Some("X")), weigh(x));
    let big_y = row(&run, "meter", 0, Some("Y"));
    check("Y", &big_y, weigh(y));
    // ȳ is V(λ): the same estimate, weighted by tables equal to 1e-6.
    assert!(
        (big_y.0 - lum.0).abs() <= 1e-5 * lum.0,
        "Y {} vs V {}",
        big_y.0,
        lum.0
    );
    check("Z", &row(&run, "meter", 0, Some("Z")), weigh(z));
}

/// A spectrally flat scene gives the grey answer in every band. Sharing
/// paths, every band is the grey run bit for bit (the sampling scene is the
/// grey scene and every band ratio is 1). One run per band: the first band
/// runs with the grey run's seed, so it is the grey run bit for bit, and the
/// others have their own samples.
#[test]
fn flat_spectrum_is_the_grey_answer_in_every_band() {
    let bands = json!([[380, 450], [450, 520], [520, 600], [600, 700]]);
    let scene = furnace(Some(bands), json!(0.5), json!(1.0));
    let grey = spectral(
        &furnace(None, json!(0.5), json!(1.0)),
        &furnace_sensors(Value::Null),
        Strategies::Bdpt,
        11,
        8000,
    );
    let g = grey.rows();
    assert!(
        g.iter().all(|r| r.channel.is_none()),
        "a grey run has no channels"
    );
    let grey_of = |sensor: &str| {
        let r = g.iter().find(|r| r.sensor == sensor).expect("grey row");
        (r.value.expect("value"), r.std_error.expect("σ"))
    };
    for paths in [BandPaths::Shared, BandPaths::Separate] {
        let flat = spectral_with(
            &scene,
            &furnace_sensors(Value::Null),
            Strategies::Bdpt,
            11,
            8000,
            paths,
        );
        for band in ["380-450 nm", "450-520 nm", "520-600 nm", "600-700 nm"] {
            let m = row(&flat, "meter", 0, Some(band));
            check(&format!("{paths:?}: flat meter {band}"), &m, 2.0);
            let f = row(&flat, "fluence", 0, Some(band));
            check(&format!("{paths:?}: flat fluence {band}"), &f, 8.0 * PI);
            let (gm, gs) = grey_of("meter");
            if paths == BandPaths::Shared || band == "380-450 nm" {
                // The value bit for bit; σ to rounding (a channel's σ is
                // √((w σ)²) of its band's).
                assert_eq!(
                    m.0.to_bits(),
                    gm.to_bits(),
                    "{paths:?} {band}: not the grey run"
                );
                assert!(
                    (m.1 - gs).abs() <= 1e-12 * gs,
                    "{paths:?} {band}: σ {} vs {gs}",
                    m.1
                );
                assert_eq!(f.0.to_bits(), grey_of("fluence").0.to_bits());
            } else {
                // Identical scenes, other samples: the variances of a
                // channel may add.
                assert_ne!(m.0.to_bits(), gm.to_bits(), "{band} reran band 0's samples");
            }
        }
    }
}

/// A point source of 1000 cd at h = 2 m (a grey point light of
/// 1000/683 W sr⁻¹ read by photopic probes): E = 250 lx at the nadir and
/// E(θ) = I cos³θ/h² off it.
#[test]
fn point_source_of_1000_cd_gives_250_lx_at_2_m() {
    let scene =
        json!({"lights": [{"type": "point", "position": [0, 0, 2], "intensity": 1000.0 / 683.0}]});
    let xs: [f64; 5] = [0.0, 0.5, 1.0, 2.0, 3.5];
    let points: Vec<Value> = xs
        .iter()
        .map(|x| json!({"position": [x, 0, 0], "normal": [0, 0, 1]}))
        .collect();
    let sensors = json!({"sensors": [{"name": "floor", "type": "irradiance_probe", "points": points, "response": "photopic"}]});
    let run = spectral(&scene, &sensors, Strategies::Bdpt, 1, 64);
    for (i, x) in xs.iter().enumerate() {
        let cos = 2.0 / (4.0 + x * x).sqrt();
        let exact = 1000.0 * cos.powi(3) / 4.0;
        let (v, s, unit) = row(&run, "floor", i as u32, Some("V"));
        assert_eq!(unit, "lx");
        if i == 0 {
            assert!((exact - 250.0).abs() < 1e-12);
        }
        // A point light seen from a point: every sample is exact.
        assert!(
            (v - exact).abs() <= 1e-9 * exact && s <= 1e-9 * exact,
            "x = {x}: {v} ± {s} lx, exact {exact}"
        );
    }
}

/// A blackbody at 2856 K and at 6500 K filling a black enclosure, in
/// 10 nm bands over 360–830 nm: the photopic luminance is the luminous
/// efficacy of the temperature times the total radiance given
/// (`scale`), up to the band discretisation (below 1e-4 at 10 nm).
#[test]
fn blackbody_photopic_total_is_its_luminous_efficacy() {
    let bands: Vec<Value> = (0..47)
        .map(|i| json!([360 + 10 * i, 370 + 10 * i]))
        .collect();
    for t in [2856.0, 6500.0] {
        let scene = furnace(
            Some(json!(bands)),
            json!(0.0),
            json!({"blackbody_k": t, "scale": 2.0}),
        );
        // The bands share paths: each path's 47 band values are one
        // sample, so the channel has the grey run's relative error, at a
        // 47th of the cost of one run per band.
        let run = spectral(
            &scene,
            &furnace_sensors(json!("photopic")),
            Strategies::Path,
            1,
            8192,
        );
        let (v, s, _) = row(&run, "meter", 0, Some("V"));
        let exact = blackbody::luminous_efficacy(t) * 2.0;
        // The meter's estimate scatters (MIS between hitting the walls and
        // connecting to them): 4σ, plus the 10 nm band model's own error,
        // below 1e-4 (8e-5 at 2856 K by an outside quadrature); and the
        // run must be precise enough for that to mean something.
        assert!(
            (v - exact).abs() <= 4.0 * s + 2e-4 * exact && s <= 2e-3 * exact,
            "{t} K: {v} ± {s} cd m^-2, exact {exact}"
        );
    }
    // The efficacies themselves, against published values: the maximum
    // of about 95 lm/W near 6600 K.
    assert!((blackbody::luminous_efficacy(6600.0) - 95.4).abs() < 0.5);
}

/// The command line: channels in JSON, CSV and the table; EXR layers per
/// channel for a camera.
#[test]
fn channels_in_every_output() {
    let dir = fresh_dir("spectral-out");
    let scene = furnace(
        Some(json!([[400, 500], [500, 600]])),
        json!([0.5, 0.8]),
        json!(1.0),
    );
    let mut sensors = furnace_sensors(json!("photopic"));
    sensors["sensors"][2]["response"] = json!("bands");
    sensors["sensors"].as_array_mut().expect("list").push(json!({
        "name": "cam", "type": "thin_lens", "position": [0, 0, 0], "look_at": [0, 0, 1], "up": [0, 1, 0],
        "fov_deg": 60, "resolution": [6, 4], "response": "cie1931_xyz", "image": "cam.exr"}));
    std::fs::write(dir.join("s.json"), scene.to_string()).expect("write");
    std::fs::write(dir.join("n.json"), sensors.to_string()).expect("write");
    let (s, n) = (dir.join("s.json"), dir.join("n.json"));
    let (s, n) = (s.to_str().expect("utf8"), n.to_str().expect("utf8"));
    let out = dir.join("out.json");
    let o = radsense(&[
        "run",
        s,
        "--sensors",
        n,
        "--spp",
        "256",
        "-q",
        "-o",
        out.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(&out).expect("out")).expect("json");
    let rows = v["measurements"].as_array().expect("rows");
    // meter V, probe V, fluence 2 bands, camera 24 pixels × X, Y, Z.
    assert_eq!(rows.len(), 1 + 1 + 2 + 24 * 3);
    assert_eq!(rows[0]["channel"], "V");
    assert_eq!(rows[2]["channel"], "400-500 nm");
    assert_eq!(rows[3]["unit"], "W m^-2 nm^-1");
    assert_eq!(rows[4]["channel"], "X");
    assert_eq!(rows[5]["channel"], "Y");
    assert_eq!(rows[5]["unit"], "cd m^-2");
    assert!(v["notes"]
        .as_array()
        .expect("notes")
        .iter()
        .any(|n| n.as_str().is_some_and(|n| n.contains("2 bands"))));
    // The EXR: X, Y, Z and their standard errors, equal to the rows.
    use exr::prelude::*;
    let img = read_all_flat_layers_from_file(dir.join("cam.exr")).expect("reads the image");
    let layer = &img.layer_data[0];
    let names: Vec<String> = layer
        .channel_data
        .list
        .iter()
        .map(|c| c.name.to_string())
        .collect();
    for want in ["X", "Y", "Z", "std_error.X", "std_error.Y", "std_error.Z"] {
        assert!(names.iter().any(|n| n == want), "{want} in {names:?}");
    }
    let yc = layer
        .channel_data
        .list
        .iter()
        .find(|c| c.name.to_string() == "Y")
        .expect("Y");
    let FlatSamples::F32(ys) = &yc.sample_data else {
        panic!("f32")
    };
    for k in 0..24 {
        let want = rows[4 + 3 * k + 1]["value"].as_f64().expect("Y value");
        assert!(
            (f64::from(ys[k]) - want).abs() <= 1e-6 * want.abs().max(1.0),
            "pixel {k}"
        );
    }
    // CSV: a channel column after bin.
    let o = radsense(&[
        "run",
        s,
        "--sensors",
        n,
        "--spp",
        "64",
        "-q",
        "--format",
        "csv",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let csv = text(&o.stdout);
    let mut lines = csv.lines();
    assert!(lines
        .next()
        .expect("header")
        .starts_with("sensor,bin,channel,value,"));
    assert!(lines.next().expect("row").starts_with("meter,0,V,"));
    // The table.
    let o = radsense(&["run", s, "--sensors", n, "--spp", "64"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("400-500 nm"));
}

/// `--rel-error` holds for every band, and so for every channel (a
/// non-negative weighted sum: σ_C ≤ Σ w_b σ_b ≤ E C), photopic and XYZ
/// included; `--time` is shared among the bands.
#[test]
fn stopping_rules_hold_for_every_channel() {
    let scene = furnace(
        Some(json!([[400, 500], [500, 600], [600, 700]])),
        json!([0.5, 0.8, 0.3]),
        json!(1.0),
    );
    let mut sensors = furnace_sensors(json!("cie1931_xyz"));
    sensors["sensors"][1]["response"] = json!("photopic");
    sensors["sensors"][2]["response"] = json!("bands");
    let (st, nt) = (scene.to_string(), sensors.to_string());
    let load = |b: usize| load_texts_band(&st, "s.json", &nt, "n.json", b);
    let run_with = |settings: &Settings, paths: BandPaths| {
        run_bands(
            load(0).expect("loads"),
            settings,
            paths,
            &load,
            &mut |_, sc, s| radsense::run::run(sc, s, &mut |_, _| {}),
        )
        .expect("runs")
    };
    let mut settings = Settings::fixed(Strategies::Bdpt, 5, 1);
    settings.stop.spp = None;
    settings.stop.rel_error = Some(0.01);
    for paths in [BandPaths::Shared, BandPaths::Separate] {
        let run = run_with(&settings, paths);
        let rows = run.rows();
        assert_eq!(rows.len(), 3 + 1 + 3);
        for r in &rows {
            let (v, s) = (r.value.expect("value"), r.std_error.expect("σ"));
            assert!(
                r.status() == "ok" && s <= 0.01 * v,
                "{paths:?}: {} {:?}: {v} ± {s}",
                r.sensor,
                r.channel
            );
        }
    }
    // A time budget: one run of the shared bands, or one run per band
    // with the bands together, takes about it, or the minimum work if that
    // is longer: each group's first unit per replicate, 32 × 1024
    // iterations of these one-bin sensors, done once sharing paths and
    // once per band else. The minimum is timed here, under the same load;
    // the tests run side by side on two cores, so two timings of the same
    // work differ by up to 2× (measured in CI: 0.72 s, then 1.38 s).
    let mut timed = Settings::fixed(Strategies::Bdpt, 5, 1);
    timed.stop.spp = None;
    timed.stop.time = Some(0.6);
    let minimum = Settings::fixed(Strategies::Bdpt, 5, 32 * 1024);
    for paths in [BandPaths::Shared, BandPaths::Separate] {
        let least = run_with(&minimum, paths).result.time_s;
        let limit = 2.0 * least.max(0.6) + 0.5;
        let run = run_with(&timed, paths);
        assert!(
            run.result.time_s < limit,
            "{paths:?}: 3 bands of a 0.6 s budget took {} s (the minimum work {least} s)",
            run.result.time_s
        );
        let shared_note = run
            .result
            .partial_reach
            .iter()
            .any(|n| n.contains("--time 0.6 s shared"));
        assert_eq!(shared_note, paths == BandPaths::Separate);
    }
}

//! Spectral inputs (docs/formats.md, "Spectra and photometry"): bad
//! spectral input named by file and field, glTF colours as spectra, and
//! goniometric luminaires in spectral scenes. The runs and checks are
//! those of `spectral.rs`.

use crate::spectral::{furnace, furnace_sensors, row};
use crate::support::run::{fresh_dir, radsense, text};
use radsense::estimator::Strategies;
use radsense::run::Settings;
use radsense::scene::load::load_texts_band;
use radsense::spectral_run::{run_bands, BandPaths};
use serde_json::{json, Value};

/// Bad input: each error names the file and the field.
#[test]
fn bad_spectral_input_names_file_and_field() {
    let base = furnace(
        Some(json!([[400, 500], [500, 600]])),
        json!(0.5),
        json!(1.0),
    );
    let set = |path: &[&str], v: Value| {
        let mut s = base.clone();
        let mut at = &mut s;
        for k in path {
            at = match k.parse::<usize>() {
                Ok(i) => &mut at[i],
                Err(_) => &mut at[*k],
            };
        }
        *at = v;
        s
    };
    let cases: Vec<(Value, &str, &str)> = vec![
        (
            set(&["bands_nm"], json!([[-10, 500]])),
            "bands_nm[0]",
            "0 < lo_nm < hi_nm",
        ),
        (
            set(&["bands_nm"], json!([[500, 400]])),
            "bands_nm[0]",
            "non-increasing",
        ),
        (
            set(&["bands_nm"], json!([[400, 500], [450, 600]])),
            "bands_nm[1]",
            "not overlap",
        ),
        (set(&["bands_nm"], json!([])), "bands_nm", "non-empty array"),
        (
            set(&["materials", "wall", "reflectance"], json!([0.5])),
            "materials.wall.reflectance",
            "1 values for 2 bands",
        ),
        (
            set(&["materials", "wall", "reflectance"], json!([0.5, 1.2])),
            "materials.wall.reflectance[1]",
            "[0, 1]",
        ),
        (
            set(
                &["materials", "wall", "reflectance"],
                json!({"nm": [400, 450, 450], "values": [0.1, 0.2, 0.3]}),
            ),
            "materials.wall.reflectance.nm",
            "increase strictly",
        ),
        (
            set(
                &["materials", "wall", "reflectance"],
                json!({"nm": [420, 600], "values": [0.1, 0.2]}),
            ),
            "materials.wall.reflectance",
            "outside it",
        ),
        (
            set(
                &["shapes", "0", "emission", "radiance"],
                json!({"illuminant": "D66", "scale": 1}),
            ),
            "shapes[0].emission.radiance.illuminant",
            "unknown illuminant",
        ),
        (
            set(
                &["shapes", "0", "emission", "radiance"],
                json!({"blackbody_k": -5, "scale": 1}),
            ),
            "shapes[0].emission.radiance.blackbody_k",
            "temperature",
        ),
        (
            set(&["shapes", "0", "emission", "radiance"], json!([1, -1])),
            "shapes[0].emission.radiance[1]",
            "negative",
        ),
        (
            set(
                &["materials", "wall", "reflectance"],
                json!({"blackbody_k": 3000, "scale": 1}),
            ),
            "materials.wall.reflectance",
            "a reflectance is",
        ),
    ];
    let sensors = furnace_sensors(Value::Null).to_string();
    for (scene, field, words) in cases {
        let e = match load_texts_band(&scene.to_string(), "s.json", &sensors, "n.json", 0) {
            Err(e) => e,
            Ok(_) => panic!("{field}: accepted"),
        };
        assert_eq!(e.file, "s.json");
        assert_eq!(e.field, field, "{e}");
        assert!(e.message.contains(words), "{field}: {e}");
    }
    // A spectrum in a grey scene, and responses that need bands.
    let grey = furnace(None, json!([0.5, 0.6]), json!(1.0)).to_string();
    let e = load_texts_band(&grey, "s.json", &sensors, "n.json", 0)
        .err()
        .expect("refused");
    assert!(
        e.field == "materials.wall.reflectance" && e.message.contains("bands_nm"),
        "{e}"
    );
    let grey = furnace(None, json!(0.5), json!(1.0)).to_string();
    for (response, words) in [
        (json!("cie1931_xyz"), "needs the scene's"),
        (
            json!({"nm": [400, 500], "values": [1, 1], "unit": "A"}),
            "needs the scene's",
        ),
        (json!("photopc"), "did you mean"),
    ] {
        let e = load_texts_band(
            &grey,
            "s.json",
            &furnace_sensors(response).to_string(),
            "n.json",
            0,
        )
        .err()
        .expect("refused");
        assert!(
            e.file == "n.json" && e.field == "sensors[0].response" && e.message.contains(words),
            "{e}"
        );
    }
    // A responsivity that is zero in every band.
    let e = load_texts_band(
        &base.to_string(),
        "s.json",
        &furnace_sensors(json!({"nm": [700, 800], "values": [1, 1], "unit": "A"})).to_string(),
        "n.json",
        0,
    )
    .err()
    .expect("refused");
    assert!(e.message.contains("zero in every band"), "{e}");
    // The command line exits 2 with the file and field.
    let dir = fresh_dir("spectral-bad");
    std::fs::write(
        dir.join("s.json"),
        set(&["bands_nm"], json!([[500, 400]])).to_string(),
    )
    .expect("write");
    std::fs::write(dir.join("n.json"), &sensors).expect("write");
    let o = radsense(&[
        "run",
        dir.join("s.json").to_str().expect("p"),
        "--sensors",
        dir.join("n.json").to_str().expect("p"),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("bands_nm[0]"),
        "{}",
        text(&o.stderr)
    );
}

/// glTF colours in a spectral scene: Smits spectra by default (a red
/// reflects little blue, much red, never above 1), a flat luminance on
/// request, the choice said in the warnings, and a band beyond the
/// colours' 360–830 nm refused.
#[test]
fn gltf_colours_become_spectra() {
    let dir = fresh_dir("spectral-gltf");
    std::fs::write(
        dir.join("c.gltf"),
        crate::support::gltf_builder::cornell().embedded(),
    )
    .expect("write");
    let bands = json!([[400, 480], [480, 560], [560, 640], [640, 720]]);
    let scene = |method: Option<&str>, bands: &Value| {
        let mut imp = json!({"name": "box", "type": "gltf", "file": "c.gltf"});
        if let Some(m) = method {
            imp["rgb_to_spectrum"] = json!(m);
        }
        json!({"bands_nm": bands, "shapes": [imp]}).to_string()
    };
    let sensors = json!({"sensors": [{"name": "p", "type": "irradiance_probe", "points": [{"position": [0.5, 0.5, 0.5], "normal": [0, 1, 0]}]}]}).to_string();
    let path = dir.join("s.json");
    let name = path.to_str().expect("utf8");
    let red_of = |text: &str, b: usize| {
        let d = radsense::input::parse_scene_band(text, name, b).expect("parses");
        let m = d
            .materials
            .iter()
            .find(|m| m.name == "box/red")
            .expect("red");
        let radsense::input::MaterialKind::Diffuse { reflectance } = m.kind else {
            panic!("diffuse")
        };
        (reflectance, d)
    };
    let smits = scene(None, &bands);
    let r: Vec<f64> = (0..4).map(|b| red_of(&smits, b).0).collect();
    assert!(r.iter().all(|x| (0.0..=1.0).contains(x)), "{r:?}");
    assert!(
        r[0] < 0.15 && r[3] > 0.5,
        "red (0.65, 0.05, 0.05) by band: {r:?}"
    );
    let scene_built = load_texts_band(&smits, name, &sensors, "n.json", 0).expect("builds");
    assert!(
        scene_built.warnings.iter().any(|w| w.contains("Smits")),
        "{:?}",
        scene_built.warnings
    );
    let flat = scene(Some("luminance"), &bands);
    let lum = 0.2126 * 0.65 + 0.7152 * 0.05 + 0.0722 * 0.05;
    for b in 0..4 {
        let x = red_of(&flat, b).0;
        assert!((x - lum).abs() < 1e-6, "band {b}: {x} vs {lum}");
    }
    // Beyond 830 nm there is no Smits spectrum.
    let ir = scene(None, &json!([[700, 800], [800, 900]]));
    let e = radsense::input::parse_scene_band(&ir, name, 1).expect_err("refused");
    assert!(
        e.field.ends_with("rgb_to_spectrum") && e.message.contains("800-900 nm"),
        "{e}"
    );
    // A grey scene keeps the luminance.
    let grey = json!({"shapes": [{"name": "box", "type": "gltf", "file": "c.gltf"}]}).to_string();
    assert!((red_of(&grey, 0).0 - lum).abs() < 1e-6);
}

/// A goniometric light in a spectral scene (isotropic, 1000 cd, from
/// scenes/luminaires/isotropic.ies): whatever the lamp spectrum, the
/// photopic illuminance under it is I cos³θ/h² in lux, up to the band
/// discretisation (5 nm bands: below 5e-4); the per-band values follow
/// the spectrum's shape (illuminant A rises toward the red).
#[test]
fn goniometric_light_keeps_its_candela_in_a_spectral_scene() {
    let dir = fresh_dir("spectral-gonio");
    let ies =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/luminaires/isotropic.ies");
    std::fs::copy(ies, dir.join("iso.ies")).expect("copy");
    // 5 nm bands over 380–780 nm, the range and the step of the F
    // illuminants' tables (F11 is a line spectrum: 10 nm bands err by
    // 1e-3 on it); V outside 380–780 nm holds 1e-4 of ∫V.
    let bands: Vec<Value> = (0..80).map(|i| json!([380 + 5 * i, 385 + 5 * i])).collect();
    let xs: [f64; 3] = [0.0, 1.0, 3.0];
    let points: Vec<Value> = xs
        .iter()
        .map(|x| json!({"position": [x, 0, 0], "normal": [0, 0, 1]}))
        .collect();
    for spectrum in [
        None,
        Some(json!({"blackbody_k": 5000})),
        Some(json!({"illuminant": "F11"})),
    ] {
        let mut light = json!({"type": "goniometric", "file": "iso.ies", "position": [0, 0, 2], "direction": [0, 0, -1]});
        if let Some(s) = &spectrum {
            light["spectrum"] = s.clone();
        }
        let scene = json!({"bands_nm": bands, "lights": [light]});
        let sensors = json!({"sensors": [
            {"name": "lux", "type": "irradiance_probe", "points": points, "response": "photopic"},
            {"name": "bands", "type": "irradiance_probe", "points": [points[0].clone()]}
        ]});
        let path = dir.join("s.json");
        std::fs::write(&path, scene.to_string()).expect("write");
        let name = path.to_str().expect("utf8").to_string();
        let (st, nt) = (scene.to_string(), sensors.to_string());
        let load = |b: usize| load_texts_band(&st, &name, &nt, "n.json", b);
        let run = run_bands(
            load(0).expect("loads"),
            &Settings::fixed(Strategies::Bdpt, 1, 64),
            BandPaths::Shared,
            &load,
            &mut |_, sc, s| radsense::run::run(sc, s, &mut |_, _| {}),
        )
        .expect("runs");
        for (i, x) in xs.iter().enumerate() {
            let cos = 2.0 / (4.0 + x * x).sqrt();
            let exact = 1000.0 * cos.powi(3) / 4.0;
            let (v, _, unit) = row(&run, "lux", i as u32, Some("V"));
            assert_eq!(unit, "lx");
            // Every sample is exact (a point light, point probes): what is
            // left is the band model, 1.5e-5 (A), 3.8e-5 (5000 K) and
            // 2.8e-4 (F11, a line spectrum) here.
            assert!(
                (v - exact).abs() <= 5e-4 * exact,
                "{spectrum:?} x = {x}: {v} lx, exact {exact}"
            );
        }
        if spectrum.is_none() {
            // Illuminant A: more power per nm at 650 than at 450 nm.
            let blue = row(&run, "bands", 0, Some("450-455 nm")).0;
            let red = row(&run, "bands", 0, Some("650-655 nm")).0;
            assert!(red > 2.0 * blue, "A: {red} at 650 nm vs {blue} at 450 nm");
        }
    }
}

/// What one run per band cannot take is refused before anything runs,
/// with exit 2 and the option named: never a grey run of the first band
/// that would look like the answer.
#[test]
fn options_a_spectral_run_cannot_take_are_refused() {
    let (s, n) = (
        "scenes/analytic/spectral_furnace.json",
        "sensors/analytic/spectral_furnace.json",
    );
    let dir = fresh_dir("spectral-refused");
    let state = format!("{}/c.state", dir.to_str().expect("utf8"));
    for (extra, named) in [
        (vec!["--checkpoint", state.as_str()], "--checkpoint"),
        (vec!["--resume", state.as_str()], "--resume"),
    ] {
        let mut args = vec![
            "run",
            s,
            "--sensors",
            n,
            "--spp",
            "16",
            "--band-paths",
            "separate",
        ];
        args.extend(extra);
        let o = radsense(&args);
        assert_eq!(o.status.code(), Some(2), "{named}: {}", text(&o.stderr));
        assert!(
            text(&o.stderr).contains(named),
            "{named}: {}",
            text(&o.stderr)
        );
    }
    assert!(
        !std::path::Path::new(&state).exists(),
        "a refused run wrote {state}"
    );
}

/// `--estimator auto` on a spectral scene: the pilots (of band 1, one run
/// per band; of the one run, sharing paths) choose each group's
/// estimator, every band runs with it, the output says so (the `auto`
/// array, a note), and the channels of the two-band furnace read their
/// exact values (scenes/analytic/exact.json) within 4σ and 2 %.
#[test]
fn auto_chooses_on_the_first_band_for_every_band() {
    for (paths, note) in [
        ("separate", "chosen by the pilots of band 1"),
        (
            "shared",
            "chosen by pilots of the one run that every band shares",
        ),
    ] {
        auto_in_band_paths(paths, note);
    }
}

/// `--estimator auto` on the two-band furnace with `--band-paths paths`:
/// the output says how the estimators were chosen (`note`).
fn auto_in_band_paths(paths: &str, note: &str) {
    let dir = fresh_dir(&format!("spectral-auto-{paths}"));
    let out = dir.join("auto.json");
    let o = radsense(&[
        "run",
        "scenes/analytic/spectral_furnace.json",
        "--sensors",
        "sensors/analytic/spectral_furnace.json",
        "--estimator",
        "auto",
        "--band-paths",
        paths,
        "--spp",
        "6000",
        "-q",
        "-o",
        out.to_str().expect("utf8"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).expect("output")).expect("json");
    let auto = v["auto"].as_array().expect("auto array");
    assert_eq!(auto.len(), 3, "{auto:?}");
    for c in auto {
        let e = c["estimator"].as_str().expect("estimator");
        assert!(["bdpt", "path", "light"].contains(&e), "{c}");
    }
    let notes = v["notes"].to_string();
    assert!(notes.contains(note), "{paths}: {notes}");
    let exact = [
        ("meter", "400-500 nm", 2.0),
        ("probe", "400-500 nm", 2.0 * std::f64::consts::PI),
        ("meter", "500-600 nm", 5.0),
        ("probe", "500-600 nm", 5.0 * std::f64::consts::PI),
    ];
    let rows = v["measurements"].as_array().expect("measurements");
    for (sensor, channel, want) in exact {
        let r = rows
            .iter()
            .find(|r| r["sensor"] == sensor && r["channel"] == channel)
            .unwrap_or_else(|| panic!("no {sensor} {channel}"));
        assert_eq!(r["status"], "ok", "{r}");
        let (x, s) = (
            r["value"].as_f64().expect("value"),
            r["std_error"].as_f64().expect("σ"),
        );
        let d = (x - want).abs();
        assert!(
            d <= 4.0 * s && d <= 0.02 * want,
            "{paths}: {sensor} {channel}: {x} ± {s}, exact {want}"
        );
    }
}

/// `--plot` on a spectral scene: one map per patch grid and channel,
/// `<sensor>-<channel>.svg`, in the channel's unit; a plot directory that
/// does not exist is refused before the run.
#[test]
fn plots_of_every_channel_of_a_patch_grid() {
    let dir = fresh_dir("spectral-plots");
    let d = dir.to_str().expect("utf8");
    let args = |plot: &str| {
        vec![
            "run".to_string(),
            "scenes/spectral_room.json".into(),
            "--sensors".into(),
            "sensors/spectral_room.json".into(),
            "--spp".into(),
            "64".into(),
            "-q".into(),
            "-o".into(),
            format!("{d}/out.json"),
            "--plot".into(),
            plot.to_string(),
        ]
    };
    let missing = format!("{d}/no-such-dir");
    let a: Vec<String> = args(&missing);
    let o = radsense(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(!dir.join("out.json").exists());
    let a: Vec<String> = args(d);
    let o = radsense(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let lux = std::fs::read_to_string(dir.join("floor_lux-V.svg")).expect("lux plot");
    assert!(lux.starts_with("<svg") && lux.contains("lx") && lux.contains("floor_lux (V)"));
    for band in ["380-430 nm", "730-780 nm"] {
        let svg = std::fs::read_to_string(dir.join(format!("floor_bands-{band}.svg")))
            .unwrap_or_else(|e| panic!("{band}: {e}"));
        assert!(svg.contains("W m^-2 nm^-1"), "{band}: no unit");
    }
}

/// `--preview` on a spectral scene: a camera with a `cie1931_xyz`
/// response in colour (each pixel the sRGB of its X, Y, Z rows, the white
/// point from Y), a photopic one in grey, one with `bands` skipped with
/// the reason; a camera-less scene is refused before the run.
#[test]
fn previews_of_xyz_photopic_and_band_cameras() {
    use radsense::output::preview::{tone, xyz_to_linear_srgb};
    let dir = fresh_dir("spectral-preview");
    let scene = furnace(
        Some(json!([[400, 500], [500, 600]])),
        json!([0.5, 0.8]),
        json!(1.0),
    );
    let cam = |name: &str, response: &str| {
        json!({"name": name, "type": "thin_lens", "position": [0, 0, 0], "look_at": [0, 0, 1],
               "up": [0, 1, 0], "fov_deg": 60, "resolution": [6, 4], "response": response})
    };
    let sensors = json!({"sensors": [cam("rgb", "cie1931_xyz"), cam("lum", "photopic"), cam("bands", "bands")]});
    std::fs::write(dir.join("s.json"), scene.to_string()).expect("write");
    std::fs::write(dir.join("n.json"), sensors.to_string()).expect("write");
    let (s, n, out, look) = (
        dir.join("s.json"),
        dir.join("n.json"),
        dir.join("out.json"),
        dir.join("look.png"),
    );
    let path = |p: &std::path::Path| p.to_str().expect("utf8").to_string();
    let o = radsense(&[
        "run",
        &path(&s),
        "--sensors",
        &path(&n),
        "--spp",
        "64",
        "-q",
        "-o",
        &path(&out),
        "--preview",
        &path(&look),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("\"bands\" skipped") && text(&o.stderr).contains("cie1931_xyz"),
        "{}",
        text(&o.stderr)
    );
    assert!(!dir.join("look-bands.png").exists());
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(&out).expect("out")).expect("json");
    let rows = v["measurements"].as_array().expect("rows");
    let value = |sensor: &str, channel: &str| -> Vec<f64> {
        rows.iter()
            .filter(|r| r["sensor"] == sensor && r["channel"] == channel)
            .map(|r| r["value"].as_f64().expect("value"))
            .collect()
    };
    let decode = |p: std::path::PathBuf| {
        let d = png::Decoder::new(std::io::BufReader::new(
            std::fs::File::open(&p).expect("png"),
        ));
        let mut r = d.read_info().expect("info");
        let mut buf = vec![0; r.output_buffer_size().expect("size")];
        let info = r.next_frame(&mut buf).expect("frame");
        buf.truncate(info.buffer_size());
        (info.color_type, info.width, info.height, buf)
    };
    let (x, y, z) = (value("rgb", "X"), value("rgb", "Y"), value("rgb", "Z"));
    assert_eq!(y.len(), 24);
    // The white point: the 99.5th percentile of Y (no emitter seen here
    // is left out: every pixel sees the emitting walls, so all count).
    let mut sorted = y.clone();
    sorted.sort_by(f64::total_cmp);
    let white = sorted[23];
    let (ct, w, h, rgb) = decode(dir.join("look-rgb.png"));
    assert_eq!((ct, w, h), (png::ColorType::Rgb, 6, 4));
    for k in 0..24 {
        let want: Vec<u8> = xyz_to_linear_srgb([x[k], y[k], z[k]])
            .iter()
            .map(|&c| tone(c, white))
            .collect();
        assert_eq!(&rgb[3 * k..3 * k + 3], &want[..], "pixel {k}");
    }
    let (ct, w, h, grey) = decode(dir.join("look-lum.png"));
    assert_eq!((ct, w, h), (png::ColorType::Grayscale, 6, 4));
    assert!(grey.iter().any(|&g| g > 0));
    // No camera: refused before the run, nothing written.
    let o = radsense(&[
        "run",
        "scenes/analytic/spectral_furnace.json",
        "--sensors",
        "sensors/analytic/spectral_furnace.json",
        "--spp",
        "16",
        "--preview",
        &path(&dir.join("none.png")),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("no camera"), "{}", text(&o.stderr));
}

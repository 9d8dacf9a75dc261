//! `radsense._native`: the Python bindings (docs/python.md). Each function
//! runs the library exactly as the command line does and hands back the
//! same bytes: the JSON measurement vector of `radsense run -o`, or a
//! shard's partial result (the checkpoint format). The GIL is released
//! while the estimator runs. Bad input raises `InputError` with the
//! command line's message (file, field, what was expected).

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use radsense::estimator::{Estimator, Heuristic, Strategies};
use radsense::math::sampler::SamplerKind;
use radsense::output::{rows, write_json, Sources};
use radsense::run::checkpoint::{self, Identity};
use radsense::run::inputs::{self, InputFile};
use radsense::run::{self, shard, Settings, Shard, State, Stop};
use radsense::scene::load::load_texts_band;
use radsense::scene::{load_files, load_texts, Scene};
use radsense::sensor::SensorKind;
use std::path::Path;

create_exception!(
    _native,
    InputError,
    PyException,
    "Bad input or options: the message names the file and the field, as radsense's command line does."
);

fn input_error(msg: impl Into<String>) -> PyErr {
    InputError::new_err(msg.into())
}

/// The scene, the names of its two inputs, and their hashes.
fn load(scene: &(String, String), sensors: &(String, String)) -> PyResult<(Scene, Vec<InputFile>)> {
    // (kind, value): kind "path" or a name for a text.
    let ((sk, sv), (nk, nv)) = (scene, sensors);
    match (sk.as_str(), nk.as_str()) {
        ("path", "path") => {
            let s =
                load_files(Path::new(sv), Path::new(nv)).map_err(|e| input_error(e.to_string()))?;
            Ok((s, inputs::of_files(Path::new(sv), Path::new(nv))))
        }
        _ => {
            let read = |kind: &str, v: &str| -> PyResult<(String, String)> {
                if kind == "path" {
                    let text = std::fs::read_to_string(v)
                        .map_err(|e| input_error(format!("{v}: cannot read file: {e}")))?;
                    Ok((v.to_string(), text))
                } else {
                    Ok((kind.to_string(), v.to_string()))
                }
            };
            let (sname, stext) = read(sk, sv)?;
            let (nname, ntext) = read(nk, nv)?;
            let s = load_texts(&stext, &sname, &ntext, &nname)
                .map_err(|e| input_error(e.to_string()))?;
            Ok((
                s,
                vec![
                    InputFile::of_text(&sname, &stext),
                    InputFile::of_text(&nname, &ntext),
                ],
            ))
        }
    }
}

/// The (name, JSON text) of an input given as `("path", PATH)` or
/// `(NAME, JSON_TEXT)`.
fn text_of(src: &(String, String)) -> PyResult<(String, String)> {
    if src.0 == "path" {
        let text = std::fs::read_to_string(&src.1)
            .map_err(|e| input_error(format!("{}: cannot read file: {e}", src.1)))?;
        Ok((src.1.clone(), text))
    } else {
        Ok(src.clone())
    }
}

fn name_of(src: &(String, String)) -> String {
    if src.0 == "path" {
        src.1.clone()
    } else {
        src.0.clone()
    }
}

/// The settings of the keyword arguments, checked as the command line
/// checks its options (the messages name the argument).
#[allow(clippy::too_many_arguments)]
fn settings(
    spp: Option<u64>,
    time: Option<f64>,
    rel_error: Option<f64>,
    abs_error: f64,
    estimator: &str,
    mis: &str,
    sampler: &str,
    seed: u64,
    max_depth: Option<u32>,
) -> PyResult<Settings> {
    for (name, v) in [("time", time), ("rel_error", rel_error)] {
        if let Some(x) = v {
            if !(x.is_finite() && x > 0.0) {
                return Err(input_error(format!(
                    "{name}: expected a positive number, got {x}"
                )));
            }
        }
    }
    if !(abs_error.is_finite() && abs_error >= 0.0) {
        return Err(input_error(format!(
            "abs_error: expected a number >= 0, got {abs_error}"
        )));
    }
    if spp == Some(0) {
        return Err(input_error("spp: expected at least 1"));
    }
    if spp.is_some() && (time.is_some() || rel_error.is_some()) {
        return Err(input_error(
            "spp: not with time or rel_error (one stopping rule)",
        ));
    }
    // "auto" runs its pilots with BDPT's settings (run::auto).
    let strategies = match estimator {
        "auto" => Some(Strategies::Bdpt),
        e => Strategies::from_name(e),
    }
    .ok_or_else(|| {
        input_error(format!(
            "estimator: expected {} or auto, got {estimator:?} (radiosity: use the command line)",
            Strategies::NAMES.join(", ")
        ))
    })?;
    let heuristic = Heuristic::from_name(mis).ok_or_else(|| {
        input_error(format!(
            "mis: expected {}, got {mis:?}",
            Heuristic::NAMES.join(" or ")
        ))
    })?;
    let sampler = SamplerKind::from_name(sampler).ok_or_else(|| {
        input_error(format!(
            "sampler: expected {}, got {sampler:?}",
            SamplerKind::NAMES.join(" or ")
        ))
    })?;
    Ok(Settings {
        estimator: Estimator {
            strategies,
            heuristic,
            max_depth,
            only: None,
        },
        seed,
        stop: Stop {
            spp: spp.or((time.is_none() && rel_error.is_none()).then_some(4096)),
            time,
            rel_error,
            abs_error,
        },
        sampler,
    })
}

fn pool(threads: Option<usize>) -> PyResult<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        if t == 0 {
            return Err(input_error("threads: expected at least 1"));
        }
        b = b.num_threads(t);
    }
    b.build()
        .map_err(|e| PyException::new_err(format!("cannot start threads: {e}")))
}

/// The sensors' names, units and array shapes (cameras (H, W)) as JSON.
fn meta(scene: &Scene) -> String {
    let groups: Vec<serde_json::Value> = scene
        .sensors
        .iter()
        .map(|g| {
            let shape = match &g.kind {
                SensorKind::Camera(c) => vec![c.height, c.width],
                _ => vec![g.bins()],
            };
            serde_json::json!({ "name": g.name, "unit": g.unit.symbol(), "bins": g.bins(), "shape": shape })
        })
        .collect();
    serde_json::Value::Array(groups).to_string()
}

/// The JSON measurement vector of `result`, as `radsense run -o` writes it.
fn report(
    scene: &Scene,
    names: (&str, &str),
    settings: &Settings,
    result: &run::RunResult,
) -> PyResult<String> {
    let rows = rows(scene, result);
    let mut out = Vec::new();
    let src = Sources {
        scene: names.0,
        sensors: names.1,
    };
    write_json(&mut out, &src, settings, result, &rows)
        .map_err(|e| PyException::new_err(format!("cannot render the result: {e}")))?;
    String::from_utf8(out).map_err(|e| PyException::new_err(e.to_string()))
}

/// Run a scene: `(json, sensors)` for a whole run, or `(bytes, sensors)`
/// of a shard's partial result with `shard=(k, m)`. `scene` and `sensors`
/// are `("path", PATH)` or `(NAME, JSON_TEXT)`.
#[pyfunction]
#[pyo3(signature = (scene, sensors, spp=None, time=None, rel_error=None, abs_error=0.0,
    estimator="bdpt", mis="balance", sampler="sobol", seed=1, threads=None, max_depth=None,
    shard=None))]
#[allow(clippy::too_many_arguments)]
fn run_scene(
    py: Python<'_>,
    scene: (String, String),
    sensors: (String, String),
    spp: Option<u64>,
    time: Option<f64>,
    rel_error: Option<f64>,
    abs_error: f64,
    estimator: &str,
    mis: &str,
    sampler: &str,
    seed: u64,
    threads: Option<usize>,
    max_depth: Option<u32>,
    shard: Option<(u32, u32)>,
) -> PyResult<(PyObject, String)> {
    let s = settings(
        spp, time, rel_error, abs_error, estimator, mis, sampler, seed, max_depth,
    )?;
    let shard = match shard {
        Some((k, m)) if m == 0 || k >= m => {
            return Err(input_error(format!(
                "shard: expected (k, m) with 0 <= k < m, got ({k}, {m})"
            )))
        }
        Some(_) if spp.is_none() => {
            return Err(input_error(
                "shard: needs spp (a fixed iteration count; docs/scaling.md)",
            ))
        }
        Some(_) if estimator == "auto" => {
            return Err(input_error("shard: not with estimator=\"auto\""))
        }
        Some((k, m)) => Some(Shard { index: k, count: m }),
        None => None,
    };
    let (mut sc, files) = load(&scene, &sensors)?;
    let names = (name_of(&scene), name_of(&sensors));
    let pool = pool(threads)?;
    let held = shard::held(&sc, &s, shard);
    radsense::run::memory::check_held(&sc, pool.current_num_threads(), &held, None)
        .map_err(input_error)?;
    let auto = estimator == "auto";
    let m = meta(&sc);
    if sc.is_spectral() {
        if shard.is_some() {
            return Err(input_error(
                "a spectral scene (or a sensor with a spectral response): not with shard from Python yet (the command line shards bands that share paths; docs/scaling.md)",
            ));
        }
        let ((sn, st), (nn, nt)) = (text_of(&scene)?, text_of(&sensors)?);
        let out: Result<String, String> = py.allow_threads(|| {
            pool.install(|| {
                let load = |b: usize| load_texts_band(&st, &sn, &nt, &nn, b);
                let mut bands = radsense::spectral_run::AutoBands::default();
                let mut run = radsense::spectral_run::run_bands(
                    sc,
                    &s,
                    Default::default(),
                    &load,
                    &mut |_, scene, st| {
                        if auto {
                            bands.run(scene, st, &mut |_, _| {})
                        } else {
                            run::run(scene, st, &mut |_, _| {})
                        }
                    },
                )
                .map_err(|e| match e {
                    radsense::spectral_run::SpectralError::Input(e) => e.to_string(),
                    radsense::spectral_run::SpectralError::Interrupted(..) => {
                        "interrupted".to_string()
                    }
                })?;
                run.result.partial_reach.extend(bands.note());
                let rows = run.rows();
                let mut out = Vec::new();
                let src = Sources {
                    scene: &names.0,
                    sensors: &names.1,
                };
                write_json(&mut out, &src, &s, &run.result, &rows).map_err(|e| e.to_string())?;
                String::from_utf8(out).map_err(|e| e.to_string())
            })
        });
        let json = out.map_err(input_error)?;
        return Ok((json.into_pyobject(py)?.into_any().unbind(), m));
    }
    // The estimator runs without the GIL: other Python threads go on.
    let out: Result<Vec<u8>, String> = py.allow_threads(|| {
        pool.install(|| {
            if auto {
                let result = run::auto::run_auto(&mut sc, &s, &mut |_, _| {});
                return report(&sc, (&names.0, &names.1), &s, &result)
                    .map(String::into_bytes)
                    .map_err(|e| e.to_string());
            }
            let end = run::run_state(
                &sc,
                &s,
                State::new(&sc, &s, held.clone()),
                &mut |_| {},
                &mut |_| {},
            );
            match shard {
                Some(_) => {
                    let id = Identity {
                        scene: names.0.clone(),
                        sensors: names.1.clone(),
                        inputs: files.clone(),
                        settings: s,
                        shard,
                    };
                    let gnames: Vec<&str> = sc.sensors.iter().map(|g| g.name.as_str()).collect();
                    let mut bytes = Vec::new();
                    checkpoint::write(&mut bytes, &id, &gnames, &end).map_err(|e| e.to_string())?;
                    Ok(bytes)
                }
                None => {
                    let result = run::finish(&sc, &s, end);
                    report(&sc, (&names.0, &names.1), &s, &result)
                        .map(String::into_bytes)
                        .map_err(|e| e.to_string())
                }
            }
        })
    });
    let bytes = out.map_err(PyException::new_err)?;
    let obj: PyObject = if shard.is_some() {
        PyBytes::new(py, &bytes).into_any().unbind()
    } else {
        String::from_utf8(bytes)
            .map_err(|e| PyException::new_err(e.to_string()))?
            .into_pyobject(py)?
            .into_any()
            .unbind()
    };
    Ok((obj, m))
}

/// Merge shards' partial results (`parts`: (name, bytes)) into the single
/// run's JSON measurement vector; `(json, sensors)`. The scene is read
/// from the files the parts name, or from `scene`/`sensors` as for
/// [`run_scene`] (a run of Python dicts), and must be unchanged.
#[pyfunction]
#[pyo3(signature = (parts, scene=None, sensors=None))]
fn merge_parts(
    py: Python<'_>,
    parts: Vec<(String, Vec<u8>)>,
    scene: Option<(String, String)>,
    sensors: Option<(String, String)>,
) -> PyResult<(String, String)> {
    let mut loaded = Vec::with_capacity(parts.len());
    for (name, bytes) in &parts {
        let l =
            checkpoint::read(&mut &bytes[..]).map_err(|e| input_error(format!("{name}: {e}")))?;
        loaded.push((name.clone(), l));
    }
    let Some(first) = loaded.first() else {
        return Err(input_error("merge: no parts"));
    };
    let h0 = first.1.header.clone();
    let scene_src = scene.unwrap_or(("path".into(), h0.scene.clone()));
    let sensors_src = sensors.unwrap_or(("path".into(), h0.sensors.clone()));
    let (sc, files) = load(&scene_src, &sensors_src)?;
    if let Some(d) = inputs::difference(&h0.inputs, &files) {
        return Err(input_error(format!(
            "{}: the parts cannot be merged against these inputs: {d}",
            first.0
        )));
    }
    let out = py.allow_threads(|| -> Result<String, String> {
        let (settings, state) = shard::merge_parts(loaded, &sc)?;
        let result = run::finish(&sc, &settings, state);
        report(&sc, (&h0.scene, &h0.sensors), &settings, &result).map_err(|e| e.to_string())
    });
    Ok((out.map_err(input_error)?, meta(&sc)))
}

/// The view-factor matrix of `radsense viewfactors` as JSON: between the
/// patch bins of `sensors` when given, else between the scene's shapes.
#[pyfunction]
#[pyo3(signature = (scene, sensors=None, threads=None))]
fn viewfactors(
    py: Python<'_>,
    scene: (String, String),
    sensors: Option<(String, String)>,
    threads: Option<usize>,
) -> PyResult<String> {
    let text = |src: &(String, String)| -> PyResult<String> {
        if src.0 == "path" {
            radsense::scene::load::read_text(Path::new(&src.1))
                .map_err(|e| input_error(e.to_string()))
        } else {
            Ok(src.1.clone())
        }
    };
    let sd = radsense::input::parse_scene(&text(&scene)?, &name_of(&scene))
        .map_err(|e| input_error(e.to_string()))?;
    let (ss, sensors_name) = match &sensors {
        Some(n) => (
            radsense::input::parse_sensors(&text(n)?, &name_of(n), &sd)
                .map_err(|e| input_error(e.to_string()))?,
            name_of(n),
        ),
        None => (
            radsense::input::parse_sensors(r#"{"sensors": []}"#, "(none)", &sd)
                .map_err(|e| input_error(e.to_string()))?,
            String::new(),
        ),
    };
    let sc = Scene::build(&sd, &ss).map_err(|e| input_error(e.to_string()))?;
    let use_sensors = sensors.is_some();
    let pool = pool(threads)?;
    let m = py
        .allow_threads(|| {
            pool.install(|| {
                radsense::radiosity::viewfactors::compute(&sc, use_sensors, &sensors_name)
            })
        })
        .map_err(|e| input_error(e.to_string()))?;
    serde_json::to_string(&m).map_err(|e| PyException::new_err(e.to_string()))
}

/// The analytic cases under `root` with every estimator, as `radsense
/// validate`: (the Markdown table, the number of failed checks).
#[pyfunction]
#[pyo3(signature = (root=".", scale=1.0, seed=1, threads=None))]
fn validate(
    py: Python<'_>,
    root: &str,
    scale: f64,
    seed: u64,
    threads: Option<usize>,
) -> PyResult<(String, usize)> {
    if !(scale.is_finite() && scale > 0.0) {
        return Err(input_error(format!(
            "scale: expected a positive number, got {scale}"
        )));
    }
    let pool = pool(threads)?;
    let root = Path::new(root);
    let out = py.allow_threads(|| -> Result<(String, usize), radsense::scene::InputError> {
        let cases = radsense::validate::load_cases(root)?;
        let mut checks = Vec::new();
        for case in &cases {
            for h in radsense::validate::HEURISTICS {
                for s in radsense::validate::ESTIMATORS {
                    checks.extend(pool.install(|| {
                        let seed = radsense::validate::seed_for(seed, h);
                        radsense::validate::run_case_with(root, case, s, h, seed, scale)
                    })?);
                }
            }
        }
        let failed = checks
            .iter()
            .filter(|c| c.value.is_some() && !c.passes())
            .count();
        Ok((radsense::validate::markdown(&checks), failed))
    });
    out.map_err(|e| input_error(e.to_string()))
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("InputError", m.py().get_type::<InputError>())?;
    m.add_function(wrap_pyfunction!(run_scene, m)?)?;
    m.add_function(wrap_pyfunction!(merge_parts, m)?)?;
    m.add_function(wrap_pyfunction!(viewfactors, m)?)?;
    m.add_function(wrap_pyfunction!(validate, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

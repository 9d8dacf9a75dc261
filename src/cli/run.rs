//! `radsense run`: read the settings, load the scene, run, write the
//! outputs (the measurement vector, camera images, previews).

use super::views::{summary, ViewArgs};
use super::{
    bytes_arg, check_positive, outputs, pool, progress, unsigned, usage, Failure, FormatArg,
};
use crate::estimator::{Estimator, Heuristic, Strategies};
use crate::math::sampler::SamplerKind;
use crate::output::{self, preview, Sources};
use crate::run::{RunResult, Settings, Stop};
use crate::scene::load::{load_files, load_texts, DEFAULT_SCENE, DEFAULT_SENSORS};
use crate::scene::Scene;
use clap::{Args, ValueEnum};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

/// Default iterations when no stopping rule is given.
pub const DEFAULT_SPP: u64 = 4096;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum EstimatorArg {
    Bdpt,
    Path,
    Light,
    /// Pilot runs of each, then the most efficient per sensor group.
    Auto,
    /// Deterministic radiosity (diffuse scenes only; docs/radiosity.md).
    Radiosity,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum MisArg {
    Balance,
    Power,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum SamplerArg {
    Sobol,
    Independent,
}

#[derive(Args, Debug)]
pub(super) struct RunArgs {
    /// Scene file (JSON). Without it, the embedded default scene is used.
    scene: Option<PathBuf>,
    /// Sensor file (JSON); required with a scene file.
    #[arg(long)]
    sensors: Option<PathBuf>,
    /// Iterations per sensor group (one eye subpath per bin each).
    #[arg(long, conflicts_with_all = ["time", "rel_error"], allow_negative_numbers = true, value_parser = unsigned::<u64>)]
    spp: Option<u64>,
    /// Time budget in seconds (may be combined with --rel-error).
    #[arg(long, allow_negative_numbers = true)]
    time: Option<f64>,
    /// Stop when every measurement's relative standard error is at most this.
    #[arg(long, allow_negative_numbers = true)]
    rel_error: Option<f64>,
    /// With --rel-error: a standard error at most this (in the measurement's unit) also counts as converged.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    abs_error: f64,
    /// Estimator: all BDPT strategies, the path- or light-tracing subset,
    /// auto (short pilots of each, then the most efficient per sensor group)
    /// or radiosity (deterministic, diffuse scenes only).
    #[arg(long, value_enum, default_value = "bdpt")]
    estimator: EstimatorArg,
    /// MIS heuristic.
    #[arg(long, value_enum, default_value = "balance")]
    mis: MisArg,
    /// Sampler for the leading dimensions: scrambled Sobol' (randomised QMC) or independent.
    #[arg(long, value_enum, default_value = "sobol")]
    sampler: SamplerArg,
    /// Use only strategy S,T, unweighted (verification).
    #[arg(long, value_name = "S,T")]
    strategy: Option<String>,
    /// Maximum bounces (scattering vertices); truncation biases results low.
    #[arg(long, allow_negative_numbers = true, value_parser = unsigned::<u32>)]
    max_depth: Option<u32>,
    /// Random seed.
    #[arg(long, default_value_t = 1, allow_negative_numbers = true, value_parser = unsigned::<u64>)]
    seed: u64,
    /// Worker threads (results do not depend on it); at most 4 per core.
    #[arg(long, allow_negative_numbers = true, value_parser = unsigned::<usize>)]
    pub(super) threads: Option<usize>,
    /// Refuse a run whose estimated memory exceeds this many bytes (suffix K, M, G or T: powers of 1024); default: the memory available.
    #[arg(long, value_name = "BYTES", value_parser = bytes_arg)]
    max_memory: Option<u64>,
    /// Write the measurement vector to this file.
    #[arg(short, long)]
    pub(super) output: Option<PathBuf>,
    /// Write an 8-bit grey PNG quick look of each camera (thin_lens) to this
    /// file: linear value / white point, then the sRGB curve; the white point
    /// is the 99.5th percentile of the positive pixels that see no emitter
    /// directly (brighter ones clip; an all-zero image is black), or --white.
    /// Several cameras: PATH with -<sensor name> before the extension
    /// (out.png -> out-cam.png).
    #[arg(long, value_name = "PATH.png")]
    preview: Option<PathBuf>,
    /// Format of the output (default: json for -o, a table on the terminal otherwise).
    #[arg(long, value_enum)]
    pub(super) format: Option<FormatArg>,
    /// No progress bar and no table.
    #[arg(short, long)]
    pub(super) quiet: bool,
    /// Plots, image paths and how previews look.
    #[command(flatten)]
    views: ViewArgs,
    #[command(flatten)]
    pub(super) radiosity: super::radiosity::RadiosityArgs,
}

fn parse_strategy(s: &str) -> Result<(usize, usize), Failure> {
    let bad = || usage(format!("--strategy: expected two integers S,T, got {s:?}"));
    let (a, b) = s.split_once(',').ok_or_else(bad)?;
    let st = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    if st.0 + st.1 < 2 {
        return Err(usage(format!(
            "--strategy: S + T must be at least 2, got {s:?}"
        )));
    }
    Ok(st)
}

/// The run's settings from the arguments, checked.
fn settings(a: &RunArgs) -> Result<Settings, Failure> {
    check_positive("--time", a.time)?;
    check_positive("--rel-error", a.rel_error)?;
    if !(a.abs_error.is_finite() && a.abs_error >= 0.0) {
        return Err(usage(format!(
            "--abs-error: expected a number >= 0, got {}",
            a.abs_error
        )));
    }
    // --spp 1 is allowed (its rows say unconverged: one replicate gives no
    // error bar), so that any iteration count a --time run records can be
    // rerun with --spp.
    if a.spp == Some(0) {
        return Err(usage("--spp: expected at least 1".into()));
    }
    let only = a.strategy.as_deref().map(parse_strategy).transpose()?;
    if only.is_some() && matches!(a.estimator, EstimatorArg::Auto) {
        return Err(usage(
            "--strategy: not with --estimator auto (a single strategy is no estimator to choose)"
                .into(),
        ));
    }
    let stop = Stop {
        spp: a.spp.or(if a.time.is_none() && a.rel_error.is_none() {
            Some(DEFAULT_SPP)
        } else {
            None
        }),
        time: a.time,
        rel_error: a.rel_error,
        abs_error: a.abs_error,
    };
    Ok(Settings {
        estimator: Estimator {
            strategies: match a.estimator {
                EstimatorArg::Bdpt | EstimatorArg::Auto => Strategies::Bdpt,
                EstimatorArg::Path => Strategies::Path,
                EstimatorArg::Light => Strategies::Light,
                // Radiosity runs no Monte Carlo estimator (see `cmd_run`);
                // its settings are never used.
                EstimatorArg::Radiosity => Strategies::Bdpt,
            },
            heuristic: match a.mis {
                MisArg::Balance => Heuristic::Balance,
                MisArg::Power => Heuristic::Power,
            },
            max_depth: a.max_depth,
            only,
        },
        seed: a.seed,
        stop,
        sampler: match a.sampler {
            SamplerArg::Sobol => SamplerKind::Sobol,
            SamplerArg::Independent => SamplerKind::Independent,
        },
    })
}

/// The scene and the names of its two files (for the report).
pub(super) struct Loaded {
    pub(super) scene: Scene,
    pub(super) scene_name: String,
    pub(super) sensors_name: String,
}

/// Load the scene of the arguments (the embedded default without any).
fn load(a: &RunArgs) -> Result<Loaded, Failure> {
    let (scene, scene_name, sensors_name) = match (&a.scene, &a.sensors) {
        (None, None) => {
            let (sn, nn) = (
                "scenes/default.json (embedded)",
                "sensors/default.json (embedded)",
            );
            (
                load_texts(DEFAULT_SCENE, sn, DEFAULT_SENSORS, nn)?,
                sn.to_string(),
                nn.to_string(),
            )
        }
        (Some(s), Some(n)) => (
            load_files(s, n)?,
            s.display().to_string(),
            n.display().to_string(),
        ),
        (Some(s), None) => {
            return Err(usage(format!(
                "{}: a scene needs its sensors: add --sensors SENSORS.json",
                s.display()
            )))
        }
        (None, Some(n)) => {
            return Err(usage(format!(
                "{}: --sensors needs a scene file before it",
                n.display()
            )))
        }
    };
    Ok(Loaded {
        scene,
        scene_name,
        sensors_name,
    })
}

/// Write the measurement vector (to `-o` or standard output), the camera
/// images and the previews.
fn write_outputs(
    a: &RunArgs,
    loaded: &Loaded,
    settings: &Settings,
    result: &RunResult,
    previews: Option<(&[preview::Target], &preview::Look)>,
) -> Result<(), Failure> {
    let scene = &loaded.scene;
    let rows = output::rows(scene, result);
    // How many error bars cannot be trusted: in the table's last lines,
    // and on standard error whenever no table is shown.
    let table_shown =
        !a.quiet && (a.output.is_some() || a.format.is_none_or(|f| f == FormatArg::Table));
    if let Some(line) = output::flag_summary(&rows).filter(|_| !table_shown) {
        eprintln!("radsense: warning: {line}");
    }
    let src = Sources {
        scene: &loaded.scene_name,
        sensors: &loaded.sensors_name,
    };
    let render = |f: FormatArg, w: &mut dyn Write| -> std::io::Result<()> {
        match f {
            FormatArg::Json => output::write_json(w, &src, settings, result, &rows),
            FormatArg::Csv => output::write_csv(w, &rows),
            FormatArg::Table => output::write_table(w, &src, settings, result, &rows),
        }
    };
    // With -o the table would repeat the file (19 200 lines for a camera):
    // a summary line instead.
    super::write_measurements(a.output.as_deref(), a.format, a.quiet, &render, &|path| {
        summary(path, settings, result, &rows)
    })?;
    // Camera images, relative to their sensor file (docs/cameras.md).
    let base = a.sensors.as_deref().and_then(Path::parent);
    let dest = a.views.images(base.unwrap_or(Path::new("")));
    let mut written = output::image::write_camera_images(scene, result, dest)
        .map_err(|message| Failure { code: 1, message })?;
    written.extend(a.views.write_plots(scene, result)?);
    for p in written.iter().filter(|_| !a.quiet) {
        eprintln!("wrote {}", p.display());
    }
    if let Some((targets, look)) = previews {
        let done = preview::write_previews(scene, result, targets, look)
            .map_err(|message| Failure { code: 1, message })?;
        for (name, why) in &done.skipped {
            eprintln!("radsense: note: --preview: camera {name:?} skipped: {why}");
        }
        for p in done.paths.iter().filter(|_| !a.quiet) {
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(())
}

/// The note `--estimator auto` adds when every surface is diffuse.
pub(super) const RADIOSITY_APPLIES: &str = "--estimator auto: every surface is diffuse, so --estimator radiosity also applies: deterministic values with a discretisation error instead of a standard error, often in a fraction of the time (docs/radiosity.md); auto chose among bdpt, path and light";

pub(super) fn cmd_run(a: RunArgs) -> Result<(), Failure> {
    let settings = settings(&a)?;
    let mut loaded = load(&a)?;
    for w in &loaded.scene.warnings {
        eprintln!("radsense: warning: {w}");
    }
    if a.estimator == EstimatorArg::Radiosity {
        let base = a.sensors.as_deref().and_then(Path::parent);
        outputs::check(
            a.output.as_deref(),
            &loaded.scene,
            base.unwrap_or(Path::new("")),
            None,
        )?;
        return super::radiosity::run(&super::radiosity::Request {
            scene: &loaded.scene,
            scene_name: &loaded.scene_name,
            sensors_name: &loaded.sensors_name,
            output: a.output.as_deref(),
            format: a.format,
            quiet: a.quiet,
            threads: a.threads,
            args: &a.radiosity,
        });
    }
    // Checked before the run: no camera is bad input, not a late failure.
    let previews = a
        .preview
        .as_deref()
        .map(|p| preview::plan(&loaded.scene, p))
        .transpose()
        .map_err(usage)?;
    let base = a.sensors.as_deref().and_then(Path::parent);
    outputs::check(
        a.output.as_deref(),
        &loaded.scene,
        base.unwrap_or(Path::new("")),
        previews.as_deref(),
    )?;
    let look = a.views.check(&loaded.scene)?;
    let pool = pool(a.threads)?;
    crate::run::memory::check(&loaded.scene, pool.current_num_threads(), a.max_memory)
        .map_err(usage)?;
    crate::run::interrupt::install();
    let show_progress = !a.quiet && std::io::stderr().is_terminal();
    let auto = matches!(a.estimator, EstimatorArg::Auto);
    let mut result = pool.install(|| {
        progress::run_with_progress(&mut loaded.scene, &settings, show_progress, a.quiet, auto)
    });
    if auto {
        // Auto chooses among the Monte Carlo estimators, whose error bars
        // are standard errors; radiosity's error is of another kind, so it
        // is named, not chosen (docs/radiosity.md).
        let problem = crate::radiosity::Problem {
            scene_file: &loaded.scene_name,
            sensors_file: &loaded.sensors_name,
        };
        if crate::radiosity::applies(&loaded.scene, &problem).is_ok() {
            result.partial_reach.push(RADIOSITY_APPLIES.to_string());
        }
    }
    let previews = previews.as_deref().map(|t| (t, &look));
    write_outputs(&a, &loaded, &settings, &result, previews)
}

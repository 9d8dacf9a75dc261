//! `radsense run`: read the settings, load the scene, run, write the
//! outputs (the measurement vector, camera images, previews).

use super::results::{interrupted_exit, write_outputs, Loaded, Outputs};
use super::state::{self, StateArgs};
use super::views::ViewArgs;
use super::{
    bytes_arg, check_positive, outputs, pool, progress, unsigned, usage, Failure, FormatArg,
};
use crate::estimator::{Estimator, Heuristic, Strategies};
use crate::math::sampler::SamplerKind;
use crate::output::{self, preview};
use crate::run::checkpoint::Identity;
use crate::run::inputs::InputFile;
use crate::run::{Settings, Shard, State, Stop};
use crate::scene::load::{load_files, load_texts, DEFAULT_SCENE, DEFAULT_SENSORS};
use clap::{Args, ValueEnum};
use std::io::IsTerminal;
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

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum BandPathsArg {
    /// One run whose paths every band shares, where the scene allows it.
    Shared,
    /// One run per band, each with its own seed (independent bands).
    Separate,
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
    /// Spectral scenes: shared (one run; each path carries a throughput
    /// per band, docs/physics.md "Spectra") or separate (one run per band).
    #[arg(long, value_enum, default_value = "shared")]
    band_paths: BandPathsArg,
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
    /// Format of the output (default: csv for -o FILE.csv, json for any other -o, a table on the terminal otherwise).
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
    /// Checkpoints, resumption and shards.
    #[command(flatten)]
    pub(super) state: StateArgs,
}

impl RunArgs {
    /// Where the results go.
    /// What `--estimator radiosity` reads, for the scene `loaded`.
    fn radiosity_request<'a>(&'a self, loaded: &'a Loaded) -> super::radiosity::Request<'a> {
        super::radiosity::Request {
            scene: &loaded.scene,
            scene_name: &loaded.scene_name,
            sensors_name: &loaded.sensors_name,
            output: self.output.as_deref(),
            format: self.format,
            quiet: self.quiet,
            threads: self.threads,
            args: &self.radiosity,
        }
    }

    fn outputs(&self) -> Outputs<'_> {
        Outputs {
            output: self.output.as_deref(),
            format: self.format,
            quiet: self.quiet,
            sensors: self.sensors.as_deref(),
            views: &self.views,
        }
    }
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

/// The identity of a run for its state files: the inputs as named and
/// hashed, the settings, the shard.
pub(super) fn identity(
    a: &RunArgs,
    loaded: &Loaded,
    settings: &Settings,
    shard: Option<Shard>,
) -> Identity {
    let inputs = match (&a.scene, &a.sensors) {
        (Some(s), Some(n)) => crate::run::inputs::of_files(s, n),
        _ => vec![
            InputFile::of_text(&loaded.scene_name, DEFAULT_SCENE),
            InputFile::of_text(&loaded.sensors_name, DEFAULT_SENSORS),
        ],
    };
    Identity {
        scene: loaded.scene_name.clone(),
        sensors: loaded.sensors_name.clone(),
        inputs,
        settings: *settings,
        shard,
    }
}

/// The options that a shard, a checkpoint or a resumed run cannot take,
/// checked before anything is loaded.
fn check_state_options(a: &RunArgs, shard: Option<Shard>) -> Result<(), Failure> {
    let st = &a.state;
    let any = st.checkpoint.is_some() || st.resume.is_some() || shard.is_some();
    if any && matches!(a.estimator, EstimatorArg::Auto | EstimatorArg::Radiosity) {
        let what = if shard.is_some() {
            "--shard"
        } else if st.resume.is_some() {
            "--resume"
        } else {
            "--checkpoint"
        };
        return Err(usage(format!(
            "{what}: not with --estimator {}: {} (run with the estimator it chose, the output's \"auto\" array, or checkpoint a Monte Carlo estimator)",
            if a.estimator == EstimatorArg::Auto { "auto" } else { "radiosity" },
            if a.estimator == EstimatorArg::Auto {
                "its pilots choose per sensor group, and a run of several estimators has no one state to save"
            } else {
                "radiosity is a deterministic solve with no state to save"
            }
        )));
    }
    if let Some(s) = shard {
        if a.rel_error.is_some() || a.time.is_some() || a.spp.is_none() {
            return Err(usage(format!(
                "--shard {}/{}: needs --spp N (a fixed iteration count): under --rel-error or --time each shard's work would depend on the others' results; for an error target, run rounds of shards at growing --spp and merge each round (docs/scaling.md)",
                s.index, s.count
            )));
        }
        if a.output.is_none() {
            return Err(usage(format!(
                "--shard {}/{}: needs -o PART: a shard writes its partial result there, for `radsense merge`",
                s.index, s.count
            )));
        }
        let extra = [
            ("--format", a.format.is_some()),
            ("--preview", a.preview.is_some()),
            ("--plot / --image-dir", a.views.any()),
        ];
        if let Some((opt, _)) = extra.iter().find(|(_, on)| *on) {
            return Err(usage(format!(
                "{opt}: not with --shard: a shard writes only its partial result; give {opt} to `radsense merge`"
            )));
        }
    }
    Ok(())
}

pub(super) fn cmd_run(a: RunArgs) -> Result<(), Failure> {
    let settings = settings(&a)?;
    let shard = a
        .state
        .shard
        .as_deref()
        .map(state::parse_shard)
        .transpose()?;
    check_state_options(&a, shard)?;
    let every = state::every(&a.state)?;
    let mut loaded = load(&a)?;
    for w in &loaded.scene.warnings {
        eprintln!("radsense: warning: {w}");
    }
    if loaded.scene.is_spectral() {
        let files = a.scene.as_deref().zip(a.sensors.as_deref());
        let wanted = a.band_paths == BandPathsArg::Shared && a.estimator != EstimatorArg::Radiosity;
        loaded = match super::spectral::shared_bands(files, wanted, a.quiet, loaded)? {
            // One run whose paths the bands share: a grey run's flow
            // (checkpoints, shards, signals), its rows the channels'.
            Ok(sampling) => sampling,
            Err(loaded) => return run_spectral(&a, settings, shard, loaded),
        };
    }
    if a.estimator == EstimatorArg::Radiosity {
        let base = a.sensors.as_deref().and_then(Path::parent);
        outputs::check(
            a.output.as_deref(),
            &loaded.scene,
            base.unwrap_or(Path::new("")),
            None,
        )?;
        return super::radiosity::run(&a.radiosity_request(&loaded));
    }
    let previews = plan_previews(&a, &loaded)?;
    let base = a.sensors.as_deref().and_then(Path::parent);
    if shard.is_some() {
        outputs::check_state_files(a.output.as_deref(), a.state.checkpoint.as_deref())?;
    } else {
        outputs::check(
            a.output.as_deref(),
            &loaded.scene,
            base.unwrap_or(Path::new("")),
            previews.as_deref(),
        )?;
        outputs::check_state_files(None, a.state.checkpoint.as_deref())?;
        if let (Some(o), Some(c)) = (a.output.as_deref(), a.state.checkpoint.as_deref()) {
            if output::same_file(o, c) {
                return Err(usage(format!(
                    "{}: -o and --checkpoint would both write this file",
                    c.display()
                )));
            }
        }
    }
    let look = a.views.check(&loaded.scene)?;
    let pool = pool(a.threads)?;
    let held = crate::run::shard::held(&loaded.scene, &settings, shard);
    crate::run::memory::check_held(
        &loaded.scene,
        pool.current_num_threads(),
        &held,
        a.max_memory,
    )
    .map_err(usage)?;
    let auto = matches!(a.estimator, EstimatorArg::Auto);
    let id = identity(&a, &loaded, &settings, shard);
    let start = match &a.state.resume {
        Some(path) => state::resume(path, &id, &loaded.scene, &held)?,
        None => State::new(&loaded.scene, &settings, held.clone()),
    };
    crate::run::interrupt::install();
    let show_progress = !a.quiet && std::io::stderr().is_terminal();
    if auto {
        // A signal stops the pilots and runs at their next unit, and the
        // result says so.
        crate::run::interrupt::set_exit_on_signal(false);
        let mut result = pool.install(|| {
            progress::run_with_progress(&mut loaded.scene, &settings, show_progress, a.quiet, true)
        });
        crate::run::interrupt::set_exit_on_signal(true);
        // Auto chooses among the Monte Carlo estimators, whose error bars
        // are standard errors; radiosity's error is of another kind, so it
        // is named, not chosen (docs/radiosity.md).
        let problem = crate::radiosity::Problem {
            scene_file: &loaded.scene_name,
            sensors_file: &loaded.sensors_name,
        };
        if crate::radiosity::applies(&loaded.scene, &problem).is_ok() {
            result
                .partial_reach
                .push(crate::radiosity::AUTO_NOTE.to_string());
        }
        let previews = previews.as_deref().map(|t| (t, &look));
        let out = a.outputs();
        // Rows are judged and formatted on the run's threads (--threads).
        pool.install(|| write_outputs(&out, &loaded, &settings, &result, previews))?;
        return interrupted_exit(&result, None);
    }
    let names: Vec<&str> = loaded
        .scene
        .sensors
        .iter()
        .map(|g| g.name.as_str())
        .collect();
    // A shard's -o is its state file: written at the end, and on a signal
    // (an incomplete part, which merge refuses until it is resumed).
    let state_file = if shard.is_some() {
        a.output.as_deref()
    } else {
        a.state.checkpoint.as_deref()
    };
    let mut writer = a
        .state
        .checkpoint
        .as_deref()
        .map(|path| state::Writer::new(path, every, &id, names.clone()));
    crate::run::interrupt::set_exit_on_signal(false);
    let end = pool.install(|| {
        progress::run_state_with_progress(
            &loaded.scene,
            &settings,
            show_progress,
            a.quiet,
            start,
            &mut |st| {
                if let Some(w) = writer.as_mut() {
                    w.maybe(st);
                }
            },
        )
    });
    crate::run::interrupt::set_exit_on_signal(true);
    // The state first (what a second signal must not lose), then the
    // measurement vector.
    if let Some(path) = state_file {
        let w = state::Writer::new(path, every, &id, names.clone());
        w.write(&end)?;
        if shard.is_some() {
            if let Some(c) = a.state.checkpoint.as_deref() {
                state::Writer { path: c, ..w }.write(&end)?;
            }
        }
    }
    if shard.is_some() {
        if !a.quiet {
            let held_n: u64 = end.groups.iter().map(|g| g.tally.n).sum();
            eprintln!(
                "wrote {}: shard {}/{}, {held_n} iterations of {} sensor group(s), {:.2} s",
                a.output.as_deref().unwrap_or(Path::new("")).display(),
                shard.map_or(0, |s| s.index),
                shard.map_or(1, |s| s.count),
                end.groups.len(),
                end.elapsed_s
            );
        }
        let result = crate::run::finish(&loaded.scene, &settings, end);
        return interrupted_exit(&result, state_file);
    }
    let result = crate::run::finish(&loaded.scene, &settings, end);
    let previews = previews.as_deref().map(|t| (t, &look));
    pool.install(|| write_outputs(&a.outputs(), &loaded, &settings, &result, previews))?;
    interrupted_exit(&result, state_file)
}

/// The files `--preview` will write, checked before the run: no camera is
/// bad input, not a late failure.
fn plan_previews(a: &RunArgs, loaded: &Loaded) -> Result<Option<Vec<preview::Target>>, Failure> {
    a.preview
        .as_deref()
        .map(|p| preview::plan(&loaded.scene, p))
        .transpose()
        .map_err(usage)
}

/// A spectral scene, or sensors with a spectral response, measured one
/// run per band: the options it cannot take are refused before anything
/// runs (docs/physics.md, "Spectra").
fn run_spectral(
    a: &RunArgs,
    settings: Settings,
    shard: Option<Shard>,
    loaded: Loaded,
) -> Result<(), Failure> {
    let refused = [
        ("--checkpoint", a.state.checkpoint.is_some()),
        ("--resume", a.state.resume.is_some()),
        ("--shard", shard.is_some()),
    ];
    if let Some((opt, _)) = refused.iter().find(|(_, on)| *on) {
        let why = if loaded.scene.bands.len() < 2 {
            "a scene of one band whose sensors have a spectral response (not yet)"
        } else if a.band_paths == BandPathsArg::Separate {
            "one run per band (--band-paths separate): each band is its own run"
        } else {
            "a scene whose textures keep its bands from sharing paths: each band is its own run"
        };
        return Err(usage(format!(
            "{opt}: not with {why} (docs/physics.md, \"Spectra\")"
        )));
    }
    let (Some(scene), Some(sensors)) = (a.scene.as_deref(), a.sensors.as_deref()) else {
        return Err(usage(
            "a spectral run needs its scene and sensor files".into(),
        ));
    };
    let base = sensors.parent().unwrap_or(Path::new(""));
    let previews = plan_previews(a, &loaded)?;
    outputs::check(
        a.output.as_deref(),
        &loaded.scene,
        base,
        previews.as_deref(),
    )?;
    // --plot, --image-dir and the previews' look checked before anything runs.
    let look = a.views.check(&loaded.scene)?;
    if a.estimator == EstimatorArg::Radiosity {
        // One solve per band (docs/radiosity.md, "Spectral scenes").
        let files = super::spectral::BandFiles::read(
            (scene, sensors),
            &loaded.scene,
            &loaded.scene_name,
            &loaded.sensors_name,
        )?;
        return super::radiosity::run_spectral(&a.radiosity_request(&loaded), &|b| files.load(b));
    }
    super::spectral::run(super::spectral::Request {
        settings,
        loaded,
        files: (scene, sensors),
        outputs: a.outputs(),
        threads: a.threads,
        max_memory: a.max_memory,
        auto: a.estimator == EstimatorArg::Auto,
        previews: previews.map(|t| (t, look)),
        band_paths: match a.band_paths {
            BandPathsArg::Shared => crate::spectral_run::BandPaths::Shared,
            BandPathsArg::Separate => crate::spectral_run::BandPaths::Separate,
        },
    })
}

//! `radsense run` on a spectral scene, or with sensors that have a
//! spectral response (docs/physics.md, "Spectra"). Bands that share paths
//! ([`shared_bands`]) are one run of the sampling scene, through the grey
//! run's flow (checkpoints, shards, signals); otherwise
//! `crate::spectral_run` runs the bands one by one, one progress bar
//! each ([`run_spectral`]). The channels go to the usual outputs and
//! camera EXRs get one channel per output.

use super::progress;
use super::results::{write_channel_views, write_vector, Loaded, Outputs};
use super::{pool, Failure};
use crate::output::preview;
use crate::run::Settings;
use crate::scene::load::{load_texts_band, read_text};
use crate::spectral_run::{run_bands, AutoBands, BandPaths, SpectralError};
use std::io::IsTerminal;
use std::path::Path;

/// What a spectral run needs from the command line.
pub(super) struct Request<'a> {
    /// The run's settings.
    pub(super) settings: Settings,
    /// The scene, loaded at band 0.
    pub(super) loaded: Loaded,
    /// The scene and sensor files, to load the other bands.
    pub(super) files: (&'a Path, &'a Path),
    /// Where the results go.
    pub(super) outputs: Outputs<'a>,
    /// `--threads`.
    pub(super) threads: Option<usize>,
    /// `--max-memory`.
    pub(super) max_memory: Option<u64>,
    /// `--estimator auto`: band 1's pilots choose each group's estimator,
    /// and every band runs with those choices.
    pub(super) auto: bool,
    /// `--preview`: the planned files and their look.
    pub(super) previews: Option<(Vec<preview::Target>, preview::Look)>,
    /// `--band-paths`.
    pub(super) band_paths: BandPaths,
}

/// The scene and sensor texts, read once, from which the bands beyond the
/// first are loaded.
pub(super) struct BandFiles {
    texts: Option<(String, String)>,
    scene_name: String,
    sensors_name: String,
}

impl BandFiles {
    /// Read `files` (scene, sensors) if `scene` (loaded at band 0) has
    /// more than one band.
    pub(super) fn read(
        files: (&Path, &Path),
        scene: &crate::scene::Scene,
        scene_name: &str,
        sensors_name: &str,
    ) -> Result<Self, Failure> {
        let texts = if scene.bands.len() > 1 {
            Some((read_text(files.0)?, read_text(files.1)?))
        } else {
            None
        };
        Ok(BandFiles {
            texts,
            scene_name: scene_name.to_string(),
            sensors_name: sensors_name.to_string(),
        })
    }

    /// The scene at band `b`.
    pub(super) fn load(&self, b: usize) -> Result<crate::scene::Scene, crate::input::InputError> {
        let (st, nt) = self
            .texts
            .as_ref()
            .ok_or_else(|| crate::input::InputError {
                file: self.scene_name.clone(),
                field: "bands_nm".into(),
                message: "no band beyond the first".into(),
            })?;
        load_texts_band(st, &self.scene_name, nt, &self.sensors_name, b)
    }
}

/// Run every band, then write the channels.
pub(super) fn run(req: Request<'_>) -> Result<(), Failure> {
    let Request {
        settings,
        loaded,
        files,
        outputs,
        threads,
        max_memory,
        auto,
        previews,
        band_paths,
    } = req;
    let Loaded {
        scene,
        scene_name,
        sensors_name,
    } = loaded;
    let pool = pool(threads)?;
    let held = crate::run::shard::held(&scene, &settings, None);
    crate::run::memory::check_held(&scene, pool.current_num_threads(), &held, max_memory)
        .map_err(super::usage)?;
    let count = scene.bands.len().max(1);
    let files = BandFiles::read(files, &scene, &scene_name, &sensors_name)?;
    let load = |b: usize| files.load(b);
    let show_progress = !outputs.quiet && std::io::stderr().is_terminal();
    let labels: Vec<String> = scene.bands.iter().map(|b| b.label()).collect();
    let mut auto_bands = AutoBands::default();
    let mut run_band = |b: usize, scene: &mut crate::scene::Scene, s: &Settings| {
        if !outputs.quiet && count > 1 {
            match labels.get(b) {
                Some(label) => eprintln!("radsense: band {}/{count}: {label}", b + 1),
                None => eprintln!("radsense: {count} bands, one run: the bands share paths"),
            }
        }
        if auto {
            return pool.install(|| {
                progress::with_auto_bar(show_progress, |p| auto_bands.run(scene, s, p))
            });
        }
        pool.install(|| {
            let state = progress::run_state_with_progress(
                scene,
                s,
                show_progress,
                outputs.quiet,
                crate::run::State::fresh(scene, s),
                &mut |_| {},
            );
            crate::run::finish(scene, s, state)
        })
    };
    crate::run::interrupt::install();
    // A signal ends the band being run; the run then stops (see below).
    crate::run::interrupt::set_exit_on_signal(false);
    let outcome = run_bands(scene, &settings, band_paths, &load, &mut run_band);
    crate::run::interrupt::set_exit_on_signal(true);
    let mut run = match outcome {
        Ok(run) => run,
        Err(SpectralError::Input(e)) => return Err(e.into()),
        Err(SpectralError::Interrupted(b, n)) => {
            return Err(Failure {
                code: 128 + crate::run::interrupt::signal().unwrap_or(2),
                message: format!(
                    "interrupted during band {} of {n}: a spectral run's channels need every band, so nothing was written (one run per band cannot be checkpointed: bands that share paths, the default where the scene allows it, can)",
                    b + 1
                ),
            })
        }
    };
    if auto {
        run.result.partial_reach.extend(auto_bands.note());
        let problem = crate::radiosity::Problem {
            scene_file: &scene_name,
            sensors_file: &sensors_name,
        };
        if crate::radiosity::applies(&run.scene, &problem).is_ok() {
            run.result
                .partial_reach
                .push(crate::radiosity::AUTO_NOTE.to_string());
        }
    }
    let rows = pool.install(|| run.rows());
    let names = (scene_name.as_str(), sensors_name.as_str());
    pool.install(|| write_vector(&outputs, names, &settings, &run.result, &rows))?;
    if run.result.interrupted {
        // The last band was stopped: its rows say "interrupted", and the
        // exit says so as a grey run's does.
        return super::results::interrupted_exit(&run.result, None);
    }
    let previews = previews.as_ref().map(|(t, l)| (&t[..], l));
    write_channel_views(&outputs, &run.scene, &run.channels, &rows, previews)
}

/// A spectral scene of several bands that can share paths, read from
/// `files` (scene, sensors), when `wanted` (`--band-paths shared` and a
/// Monte Carlo estimator): its sampling scene (`scene/bands.rs`) in place
/// of the band-0 scene, said on standard error unless `quiet`. `Err`
/// gives `loaded` back for one run per band.
pub(super) fn shared_bands(
    files: Option<(&Path, &Path)>,
    wanted: bool,
    quiet: bool,
    loaded: Loaded,
) -> Result<Result<Loaded, Loaded>, Failure> {
    let count = loaded.scene.bands.len();
    let Some(files) = files else {
        return Ok(Err(loaded));
    };
    if !wanted || crate::scene::bands::unshareable(&loaded.scene).is_some() {
        return Ok(Err(loaded));
    }
    let Loaded {
        scene,
        scene_name,
        sensors_name,
    } = loaded;
    let texts = BandFiles::read(files, &scene, &scene_name, &sensors_name)?;
    let shared = crate::spectral_run::sampling_scene_of(scene, &|b| texts.load(b))?;
    Ok(match shared {
        Ok(scene) => {
            if !quiet {
                eprintln!("radsense: {count} bands, one run: the bands share paths");
            }
            Ok(Loaded {
                scene,
                scene_name,
                sensors_name,
            })
        }
        Err((scene, _)) => Err(Loaded {
            scene,
            scene_name,
            sensors_name,
        }),
    })
}

//! Spectral runs (docs/physics.md, "Spectra"): a scene that declares
//! `bands_nm`, or sensors with a spectral response. Band b's scene is the
//! grey scene of the spectra's averages over that band. By default the
//! bands share paths: one run of their sampling scene (`scene/bands.rs`),
//! whose groups tally each channel ([`SharedView`]). Otherwise
//! ([`BandPaths::Separate`], or a scene that cannot share) each band runs
//! with its own seed ([`band_seed`]), so the bands are independent
//! estimates, and each sensor's channels are weighted sums of its band
//! values (`output/channels.rs`, `sensor/response.rs`).

use crate::input::InputError;
use crate::output::channels::{channel_rows, BandRow};
use crate::output::{self, Row};
use crate::run::auto::{run_auto, run_chosen, Choice};
use crate::run::{components, GroupResult, RunResult, Settings};
use crate::scene::{bands, Scene};
use crate::sensor::response::{self, Channel};

/// The seed of band `band`: the run's seed for band 0 (a one-band run is
/// the grey run, bit for bit), a SplitMix64 mix of it for the others, so
/// that the bands are independent estimates whose variances add.
pub fn band_seed(seed: u64, band: usize) -> u64 {
    if band == 0 {
        return seed;
    }
    let mut z = seed ^ (band as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The settings of band `band` of `count` after `spent` seconds of the
/// bands before it: its seed, and an even share of what is left of a time
/// budget (`--rel-error` and `--spp` hold for every band). Every band
/// still runs its first units (docs/physics.md, "Stopping rules"), so a
/// budget below the bands' minimum work is exceeded, as for a grey run.
pub fn band_settings(settings: &Settings, band: usize, count: usize, spent: f64) -> Settings {
    let mut s = *settings;
    s.seed = band_seed(settings.seed, band);
    s.stop.time = settings
        .stop
        .time
        .map(|t| ((t - spent) / (count - band) as f64).max(1e-3));
    s
}

/// The channels of every group of `scene` (a grey sensor without a
/// photometric response passes its one value through, unlabelled).
pub fn channels_of(scene: &Scene) -> Vec<Vec<Channel>> {
    scene
        .sensors
        .iter()
        .zip(&scene.responses)
        .map(|(g, r)| {
            response::channels(r.as_ref(), &scene.bands, g.unit).unwrap_or_else(|| {
                vec![Channel {
                    label: String::new(),
                    unit: g.unit.symbol().to_string(),
                    weights: vec![1.0],
                }]
            })
        })
        .collect()
}

/// A spectral run's results.
pub struct SpectralRun {
    /// The scene at band 0 (its sensors name the rows).
    pub scene: Scene,
    /// Per group, its channels.
    pub channels: Vec<Vec<Channel>>,
    /// Per band, its rows in [`output::rows`] order.
    pub bands: Vec<Vec<BandRow>>,
    /// Per band, its label (`""` for a grey scene's one band).
    pub labels: Vec<String>,
    /// The runs together: counts and times summed, notes merged, and a
    /// note on the bands.
    pub result: RunResult,
}

/// Why a spectral run has no result.
#[derive(Debug)]
pub enum SpectralError {
    /// A band's scene could not be loaded.
    Input(InputError),
    /// A signal stopped the run during band `0` of `1`, before the last:
    /// the channels need every band.
    Interrupted(usize, usize),
}

impl From<InputError> for SpectralError {
    fn from(e: InputError) -> Self {
        SpectralError::Input(e)
    }
}

/// One band's run: its result and its rows in [`output::rows`] order.
pub type BandRun = (RunResult, Vec<BandRow>);

/// The runs of all bands together: the merged result, each band's rows,
/// and each band's seed.
pub type Bands = (RunResult, Vec<Vec<BandRow>>, Vec<u64>);

/// The loop over the bands that [`run_bands`] and `radsense tradeoff`
/// share: band b gets [`band_settings`] (its seed, its share of what the
/// bands before it left of `--time`), and `visit(b, settings)` finds its
/// scene, runs it and returns its [`BandRun`]. A band that a signal
/// stopped before the last ends the loop with
/// [`SpectralError::Interrupted`].
pub fn each_band(
    count: usize,
    settings: &Settings,
    visit: &mut dyn FnMut(usize, &Settings) -> Result<BandRun, SpectralError>,
) -> Result<Bands, SpectralError> {
    let count = count.max(1);
    let s = band_settings(settings, 0, count, 0.0);
    let mut seeds = vec![s.seed];
    let (mut result, rows) = visit(0, &s)?;
    let mut bands = vec![rows];
    for b in 1..count {
        if result.interrupted {
            return Err(SpectralError::Interrupted(b - 1, count));
        }
        let s = band_settings(settings, b, count, result.time_s);
        seeds.push(s.seed);
        let (run, rows) = visit(b, &s)?;
        bands.push(rows);
        merge_band(&mut result, run);
    }
    Ok((result, bands, seeds))
}

/// A band's rows, owned.
pub fn band_rows(scene: &Scene, run: &RunResult) -> Vec<BandRow> {
    output::rows(scene, run)
        .into_iter()
        .map(BandRow::of)
        .collect()
}

/// How the bands of a spectral scene are measured (`--band-paths`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BandPaths {
    /// One run whose paths every band shares, where the scene allows it
    /// (`scene/bands.rs`; else as [`BandPaths::Separate`]).
    #[default]
    Shared,
    /// One run per band, each with its own seed: independent bands.
    Separate,
}

/// Run every band: `first` is the scene at band 0, `load(b)` loads band
/// b, and `run_band(b, scene, settings)` runs one band (a progress bar,
/// `run::run`, or `--estimator auto`, which swaps the scene's groups in
/// and out and so takes it mutably). With [`BandPaths::Shared`] and a
/// scene whose bands can share paths, `run_band` is called once, with
/// b = the band count, on the sampling scene of all bands.
pub fn run_bands(
    mut first: Scene,
    settings: &Settings,
    paths: BandPaths,
    load: &dyn Fn(usize) -> Result<Scene, InputError>,
    run_band: &mut dyn FnMut(usize, &mut Scene, &Settings) -> RunResult,
) -> Result<SpectralRun, SpectralError> {
    let count = first.bands.len().max(1);
    let labels = band_labels(&first);
    let mut unshared = None;
    if count > 1 && paths == BandPaths::Shared {
        match sampling_scene_of(first, load)? {
            Ok(mut scene) => {
                let run = run_band(count, &mut scene, settings);
                return Ok(shared_run(scene, run));
            }
            Err((back, why)) => {
                first = back;
                unshared = Some(why);
            }
        }
    }
    let (mut result, bands, seeds) = each_band(count, settings, &mut |b, s| {
        let mut loaded;
        let scene = if b == 0 {
            &mut first
        } else {
            loaded = load(b)?;
            &mut loaded
        };
        let run = run_band(b, scene, s);
        let rows = band_rows(scene, &run);
        Ok((run, rows))
    })?;
    if count > 1 {
        result.partial_reach.push(format!(
            "spectral scene: {count} bands ({}), each measured by its own run of the estimator (seeds {}{}); every channel is a weighted sum of its sensor's band values, and its standard error adds the bands' variances (docs/physics.md, \"Spectra\")",
            labels.join(", "),
            seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(", "),
            settings
                .stop
                .time
                .map_or(String::new(), |t| format!("; --time {t} s shared: each band an even share of what the bands before it left"))
        ));
        if let Some(why) = unshared {
            result.partial_reach.push(format!(
                "the bands cannot share paths: {why} (docs/physics.md, \"Spectra\")"
            ));
        }
    }
    Ok(SpectralRun {
        channels: channels_of(&first),
        scene: first,
        bands,
        labels,
        result,
    })
}

/// The sampling scene of the spectral scene `first` (its band 0; `load(b)`
/// loads band b) with its groups' channels ([`channels_of`]), or `first`
/// back and why its bands cannot share paths ([`bands::sampling_scene`]).
pub fn sampling_scene_of(
    first: Scene,
    load: &dyn Fn(usize) -> Result<Scene, InputError>,
) -> Result<Result<Scene, (Scene, String)>, InputError> {
    let (count, channels) = (first.bands.len(), channels_of(&first));
    bands::sampling_scene(first, count, load, &channels)
}

/// The results of a run of a sampling scene (`scene/bands.rs`), whose
/// groups tally one set of bins per channel (`run/components.rs`): each
/// channel becomes a band of its own rows, which the channel takes alone
/// (weight 1), so its value, standard error and verdict are its own.
fn shared_run(scene: Scene, mut result: RunResult) -> SpectralRun {
    let view = SharedView::of(&scene, &result);
    note_shared(&mut result, &scene);
    SpectralRun {
        scene,
        channels: view.channels,
        bands: view.bands,
        labels: view.labels,
        result,
    }
}

/// Add the notes of a run of the sampling scene `scene`: how its bands
/// were measured, and under `--estimator auto` (the run's `auto` choices)
/// how the estimators were chosen. The library's runs and the command
/// line's (checkpointed, sharded) both end here.
pub fn note_shared(result: &mut RunResult, scene: &Scene) {
    let labels = band_labels(scene);
    result.partial_reach.push(format!(
        "spectral scene: {} bands ({}), measured by one run whose paths every band shares: each path is sampled in the scene of the bands' largest reflectances and emissions and carries a vector of band throughputs, and every channel is tallied from its own samples, so its standard error includes the bands' correlation (docs/physics.md, \"Spectra\")",
        labels.len(),
        labels.join(", ")
    ));
    if !result.auto.is_empty() {
        result.partial_reach.push(
            "--estimator auto: each sensor group's estimator was chosen by pilots of the one run that every band shares, on its channels".into(),
        );
    }
}

/// The rows of a sampling scene's run, as [`channel_rows`] reads them:
/// per group its channels, each the one "band" it takes with weight 1,
/// and those bands' rows.
pub struct SharedView {
    /// Per group, its channels (weights one-hot over `bands`).
    pub channels: Vec<Vec<Channel>>,
    /// Per channel index k, the rows of every group's channel k.
    pub bands: Vec<Vec<BandRow>>,
    /// Per band, `""`: a channel's problems need no band label.
    pub labels: Vec<String>,
}

impl SharedView {
    /// The view of `result`, a run of the sampling scene `scene`.
    pub fn of(scene: &Scene, result: &RunResult) -> SharedView {
        let channels = channels_of(scene);
        let width = channels.iter().map(Vec::len).max().unwrap_or(0);
        let bands: Vec<Vec<BandRow>> = (0..width)
            .map(|k| {
                let groups = scene
                    .sensors
                    .iter()
                    .zip(&result.groups)
                    .zip(&channels)
                    .map(|((g, r), cs)| {
                        let n = g.bins() as usize;
                        if k < cs.len() {
                            components::component(r, k, n)
                        } else {
                            // Not read: the group has no channel k.
                            GroupResult::new(n, Some("no such channel"))
                        }
                    })
                    .collect();
                let view = RunResult {
                    groups,
                    counters: result.counters,
                    paths: result.paths,
                    time_s: result.time_s,
                    partial_reach: Vec::new(),
                    auto: result.auto.clone(),
                    interrupted: result.interrupted,
                };
                band_rows(scene, &view)
            })
            .collect();
        let channels = channels
            .into_iter()
            .map(|cs| {
                cs.into_iter()
                    .enumerate()
                    .map(|(k, c)| {
                        let mut weights = vec![0.0; width];
                        weights[k] = 1.0;
                        Channel { weights, ..c }
                    })
                    .collect()
            })
            .collect();
        SharedView {
            channels,
            bands,
            labels: vec![String::new(); width],
        }
    }

    /// The rows: group, bin, channel.
    pub fn rows<'a>(&'a self, scene: &'a Scene) -> Vec<Row<'a>> {
        channel_rows(scene, &self.channels, &self.bands, &self.labels)
    }
}

/// The label of every band (`""` for a grey scene's one band).
pub fn band_labels(scene: &Scene) -> Vec<String> {
    if scene.bands.is_empty() {
        vec![String::new()]
    } else {
        scene.bands.iter().map(|b| b.label()).collect()
    }
}

/// Add band `band`'s run to the runs before it: counts and times summed,
/// notes merged. The groups are the latest band's (the one a signal may
/// have stopped: what the interruption message counts).
fn merge_band(t: &mut RunResult, band: RunResult) {
    t.counters.add(&band.counters);
    t.paths += band.paths;
    t.time_s += band.time_s;
    for n in band.partial_reach {
        if !t.partial_reach.contains(&n) {
            t.partial_reach.push(n);
        }
    }
    t.interrupted |= band.interrupted;
    t.groups = band.groups;
}

impl SpectralRun {
    /// The rows: group, bin, channel.
    pub fn rows(&self) -> Vec<Row<'_>> {
        channel_rows(&self.scene, &self.channels, &self.bands, &self.labels)
    }
}

/// `--estimator auto` over the bands (docs/physics.md, "Choosing the
/// estimator"): the first band's pilots choose each group's estimator,
/// and every later band runs with those choices (the bands differ only in
/// reflectances and emission, and any choice is unbiased).
#[derive(Default)]
pub struct AutoBands {
    chosen: Option<Vec<Choice>>,
    /// The first band's label, and the scene's band count.
    first: (String, usize),
    /// Whether the pilots ran on a scene whose bands share paths (whose
    /// note [`note_shared`] adds).
    shared: bool,
}

impl AutoBands {
    /// Run one band: with pilots the first time, with the first band's
    /// choices after.
    pub fn run(
        &mut self,
        scene: &mut Scene,
        settings: &Settings,
        progress: &mut dyn FnMut(Option<f64>, f64),
    ) -> RunResult {
        if let Some(c) = &self.chosen {
            return run_chosen(scene, settings, c, progress);
        }
        let r = run_auto(scene, settings, progress);
        self.chosen = Some(r.auto.clone());
        self.shared = scene.band_tables.is_some();
        self.first = (
            scene.bands.first().map(|b| b.label()).unwrap_or_default(),
            scene.bands.len(),
        );
        r
    }

    /// The note a run of several bands adds (none before a band ran, with
    /// one band, whose auto is the grey run's, or for bands that shared
    /// paths, whose note is [`note_shared`]'s).
    pub fn note(&self) -> Option<String> {
        if self.chosen.is_none() || self.first.1 < 2 || self.shared {
            return None;
        }
        Some(format!(
            "--estimator auto: each sensor group's estimator was chosen by the pilots of band 1 ({}) and used for every band (the bands differ only in reflectances and emission; any choice is unbiased)",
            self.first.0
        ))
    }
}

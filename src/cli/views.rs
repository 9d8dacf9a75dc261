//! The options of `radsense run` that choose how results are shown beside
//! the measurement vector: plots of patch grids (`--plot DIR`), where the
//! camera EXRs go (`--image-dir DIR`), how previews look (`--exposure`,
//! `--white`, `--false-color`), and the one-line summary that replaces the
//! table when the measurement vector goes to a file (docs/formats.md,
//! "Command line").

use super::{usage, Failure};
use crate::output::preview::Look;
use crate::output::{image::ImageDest, plot, Row};
use crate::run::{RunResult, Settings};
use crate::scene::Scene;
use clap::Args;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub(super) struct ViewArgs {
    /// Write an SVG map of every patch grid to DIR/<sensor>.svg: false colour
    /// (viridis), isolines and a scale in the sensor's unit.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
    /// Write every camera's EXR image to DIR/<sensor>.exr, whatever the
    /// sensor file's `image` says.
    #[arg(long, value_name = "DIR")]
    image_dir: Option<PathBuf>,
    /// With --preview: exposure in stops (+1 doubles the brightness).
    #[arg(
        long,
        value_name = "EV",
        requires = "preview",
        allow_negative_numbers = true
    )]
    exposure: Option<f64>,
    /// With --preview: the value shown as white, in the camera's unit
    /// (default: the 99.5th percentile of the pixels that see no emitter).
    #[arg(
        long,
        value_name = "W",
        requires = "preview",
        allow_negative_numbers = true
    )]
    white: Option<f64>,
    /// With --preview: viridis false colour with a legend of values and the
    /// unit, instead of grey.
    #[arg(long, alias = "false-colour", requires = "preview")]
    false_color: bool,
}

/// A directory given to `flag` that must exist before the run.
fn existing_dir(flag: &str, dir: &Path) -> Result<(), Failure> {
    if dir.is_dir() {
        Ok(())
    } else {
        Err(usage(format!(
            "{flag} {}: directory does not exist",
            dir.display()
        )))
    }
}

impl ViewArgs {
    /// Whether any of these options is given.
    pub(super) fn any(&self) -> bool {
        self.plot.is_some()
            || self.image_dir.is_some()
            || self.exposure.is_some()
            || self.white.is_some()
            || self.false_color
    }

    /// Checks the options against the scene before the run (bad input is
    /// exit 2 and nothing written), and returns the preview look.
    pub(super) fn check(&self, scene: &Scene) -> Result<Look, Failure> {
        if let Some(dir) = &self.plot {
            existing_dir("--plot", dir)?;
            if !plot::has_grid(scene) {
                return Err(usage(format!(
                    "--plot {}: the run has no patch grid (a patches sensor on a rectangle) to plot",
                    dir.display()
                )));
            }
        }
        if let Some(dir) = &self.image_dir {
            existing_dir("--image-dir", dir)?;
        }
        if let Some(ev) = self.exposure {
            if !ev.is_finite() {
                return Err(usage(format!(
                    "--exposure: expected a finite number of stops, got {ev}"
                )));
            }
        }
        super::check_positive("--white", self.white)?;
        Ok(Look {
            white: self.white,
            exposure_ev: self.exposure.unwrap_or(0.0),
            false_color: self.false_color,
        })
    }

    /// Where the camera images go: `--image-dir`, or beside the sensor
    /// file (`base`) as its `image` fields say.
    pub(super) fn images<'a>(&'a self, base: &'a Path) -> ImageDest<'a> {
        match &self.image_dir {
            Some(dir) => ImageDest::Dir(dir),
            None => ImageDest::SensorFile(base),
        }
    }

    /// Writes the plots of a spectral run's channels, if asked for.
    pub(super) fn write_channel_plots(
        &self,
        scene: &Scene,
        rows: &[Row],
    ) -> Result<Vec<PathBuf>, Failure> {
        match &self.plot {
            Some(dir) => plot::write_channel_plots(scene, rows, dir)
                .map_err(|message| Failure { code: 1, message }),
            None => Ok(Vec::new()),
        }
    }

    /// Writes the plots, if asked for; returns the files written.
    pub(super) fn write_plots(
        &self,
        scene: &Scene,
        result: &RunResult,
    ) -> Result<Vec<PathBuf>, Failure> {
        match &self.plot {
            Some(dir) => plot::write_plots(scene, result, dir)
                .map_err(|message| Failure { code: 1, message }),
            None => Ok(Vec::new()),
        }
    }
}

/// The line printed instead of the table when the measurement vector goes
/// to `path`: how many measurements of how many sensors, the iterations,
/// the largest relative standard error and where it is, the time.
pub(super) fn summary(
    path: &Path,
    settings: &Settings,
    result: &RunResult,
    rows: &[Row],
) -> String {
    let sensors = rows
        .iter()
        .map(|r| r.sensor)
        .fold(Vec::<&str>::new(), |mut v, s| {
            if v.last() != Some(&s) {
                v.push(s);
            }
            v
        })
        .len();
    let iterations = {
        let (lo, hi) = rows
            .iter()
            .filter(|r| r.unreachable.is_none())
            .fold((u64::MAX, 0), |(a, b), r| {
                (a.min(r.samples), b.max(r.samples))
            });
        match (lo, hi) {
            (u64::MAX, _) => "0".to_string(),
            (a, b) if a == b => a.to_string(),
            (a, b) => format!("{a}–{b}"),
        }
    };
    let worst = rows
        .iter()
        .filter_map(|r| match (r.value, r.std_error) {
            (Some(v), Some(e)) if v != 0.0 => Some((e / v.abs(), r)),
            _ => None,
        })
        .max_by(|a, b| a.0.total_cmp(&b.0));
    let worst = match worst {
        Some((rel, r)) => format!(", largest σ/value {rel:.2e} ({}[{}])", r.sensor, r.bin),
        None => String::new(),
    };
    let unreachable = rows.iter().filter(|r| r.unreachable.is_some()).count();
    let unreachable = if unreachable > 0 {
        format!(", {unreachable} unreachable")
    } else {
        String::new()
    };
    let biased = if settings.estimator.max_depth.is_some() {
        ", biased low (--max-depth)"
    } else {
        ""
    };
    format!(
        "wrote {}: {} measurements of {sensors} sensor(s), {iterations} iterations{worst}{unreachable}{biased}, {:.2} s",
        path.display(),
        rows.len(),
        result.time_s
    )
}

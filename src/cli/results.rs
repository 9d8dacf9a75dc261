//! Writing a run's results (`radsense run` and `radsense merge`): the
//! measurement vector to `-o` or standard output, then camera images,
//! plots and previews (docs/formats.md, "Output files").

use super::views::{summary, ViewArgs};
use super::{Failure, FormatArg};
use crate::output::{self, preview, Sources};
use crate::run::{RunResult, Settings};
use crate::scene::Scene;
use std::io::Write;
use std::path::Path;

/// The scene and the names of its two files (for the report).
pub(super) struct Loaded {
    pub(super) scene: Scene,
    pub(super) scene_name: String,
    pub(super) sensors_name: String,
}

/// Where and how a run's results are written: the measurement vector
/// (`-o` or standard output, `--format`), camera images, plots and
/// previews (`radsense run` and `radsense merge` alike).
pub(super) struct Outputs<'a> {
    pub(super) output: Option<&'a Path>,
    pub(super) format: Option<FormatArg>,
    pub(super) quiet: bool,
    /// The sensor file, whose directory camera images are relative to.
    pub(super) sensors: Option<&'a Path>,
    pub(super) views: &'a ViewArgs,
}

/// Write the measurement vector (to `-o` or standard output), the camera
/// images and the previews. An interrupted run writes the measurement
/// vector only (marked `interrupted`): images, plots and previews of part
/// of a run would look finished.
pub(super) fn write_outputs(
    a: &Outputs,
    loaded: &Loaded,
    settings: &Settings,
    result: &RunResult,
    previews: Option<(&[preview::Target], &preview::Look)>,
) -> Result<(), Failure> {
    let scene = &loaded.scene;
    if scene.band_tables.is_some() {
        return write_shared_outputs(a, loaded, settings, result, previews);
    }
    let rows = output::rows(scene, result);
    let names = (loaded.scene_name.as_str(), loaded.sensors_name.as_str());
    write_vector(a, names, settings, result, &rows)?;
    if result.interrupted {
        return Ok(());
    }
    // Camera images, relative to their sensor file (docs/cameras.md).
    let base = a.sensors.and_then(Path::parent);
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

/// [`write_outputs`] for a run of a sampling scene, whose bands share
/// paths: its channels' rows (`spectral_run::SharedView`), the note that
/// says how the bands were measured, and each camera's channels in its
/// images, plots and previews.
fn write_shared_outputs(
    a: &Outputs,
    loaded: &Loaded,
    settings: &Settings,
    result: &RunResult,
    previews: Option<(&[preview::Target], &preview::Look)>,
) -> Result<(), Failure> {
    let scene = &loaded.scene;
    let mut result = result.clone();
    crate::spectral_run::note_shared(&mut result, scene);
    let view = crate::spectral_run::SharedView::of(scene, &result);
    let rows = view.rows(scene);
    let names = (loaded.scene_name.as_str(), loaded.sensors_name.as_str());
    write_vector(a, names, settings, &result, &rows)?;
    if result.interrupted {
        return Ok(());
    }
    write_channel_views(a, scene, &view.channels, &rows, previews)
}

/// A spectral run's camera images (a layer per channel), plots and
/// previews of its channel `rows` (`channels` per group).
pub(super) fn write_channel_views(
    a: &Outputs,
    scene: &Scene,
    channels: &[Vec<crate::sensor::response::Channel>],
    rows: &[output::Row],
    previews: Option<(&[preview::Target], &preview::Look)>,
) -> Result<(), Failure> {
    let base = a.sensors.and_then(Path::parent);
    let dest = a.views.images(base.unwrap_or(Path::new("")));
    let mut written = output::image::write_channel_images(scene, channels, rows, dest)
        .map_err(|message| Failure { code: 1, message })?;
    written.extend(a.views.write_channel_plots(scene, rows)?);
    if let Some((targets, look)) = previews {
        let done = preview::write_channel_previews(scene, rows, targets, look)
            .map_err(|message| Failure { code: 1, message })?;
        for (name, why) in &done.skipped {
            eprintln!("radsense: note: --preview: camera {name:?} skipped: {why}");
        }
        written.extend(done.paths);
    }
    for p in written.iter().filter(|_| !a.quiet) {
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}

/// Write the measurement vector `rows` of `result` (to `-o` or standard
/// output), with the warning line of untrustworthy error bars; `names`
/// are the scene and sensor files as the report names them.
pub(super) fn write_vector(
    a: &Outputs,
    (scene_name, sensors_name): (&str, &str),
    settings: &Settings,
    result: &RunResult,
    rows: &[output::Row],
) -> Result<(), Failure> {
    // How many error bars cannot be trusted: in the table's last lines,
    // and on standard error whenever no table is shown.
    let table_shown =
        !a.quiet && (a.output.is_some() || a.format.is_none_or(|f| f == FormatArg::Table));
    if let Some(line) = output::flag_summary(rows).filter(|_| !table_shown) {
        eprintln!("radsense: warning: {line}");
    }
    let src = Sources {
        scene: scene_name,
        sensors: sensors_name,
    };
    let render = |f: FormatArg, w: &mut dyn Write| -> std::io::Result<()> {
        match f {
            FormatArg::Json => output::write_json(w, &src, settings, result, rows),
            FormatArg::Csv => output::write_run_csv(w, result, rows),
            FormatArg::Table => output::write_table(w, &src, settings, result, rows),
        }
    };
    // With -o the table would repeat the file (19 200 lines for a camera):
    // a summary line instead.
    super::write_measurements(a.output, a.format, a.quiet, &render, &|path| {
        summary(path, settings, result, rows)
    })?;
    Ok(())
}

/// After the outputs of a run that a signal stopped: say so, and exit
/// with 128 + the signal (130 for SIGINT, 143 for SIGTERM).
pub(super) fn interrupted_exit(
    result: &RunResult,
    state_file: Option<&Path>,
) -> Result<(), Failure> {
    if !result.interrupted {
        return Ok(());
    }
    let sig = crate::run::interrupt::signal().unwrap_or(2);
    let ns = result
        .groups
        .iter()
        .filter(|g| g.unreachable.is_none())
        .map(|g| g.tally.n);
    let (lo, hi) = (ns.clone().min().unwrap_or(0), ns.max().unwrap_or(0));
    let iterations = if lo == hi {
        lo.to_string()
    } else {
        format!("{lo}–{hi}")
    };
    let resume = match state_file {
        Some(p) => format!(
            "; the state is in {p}: the same command with --resume {p} continues it",
            p = p.display()
        ),
        None => "; without --checkpoint the work done cannot be resumed".into(),
    };
    eprintln!(
        "radsense: interrupted by {} after {iterations} iterations: the results of the iterations done are marked \"interrupted\"{resume}",
        crate::run::interrupt::signal_name(sig)
    );
    Err(Failure {
        code: 128 + sig,
        message: String::new(),
    })
}

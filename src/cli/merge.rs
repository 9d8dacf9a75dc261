//! `radsense merge PARTS... -o OUT`: the measurement vector of a sharded
//! run from its parts, the same bytes as the single run's apart from
//! `time_s` and `rays` (docs/scaling.md, "Shards").

use super::results::{write_outputs, Loaded, Outputs};
use super::views::ViewArgs;
use super::{outputs, usage, Failure, FormatArg};
use crate::output::preview;
use crate::run::checkpoint;
use crate::run::shard;
use crate::scene::load::{load_files, load_texts, DEFAULT_SCENE, DEFAULT_SENSORS};
use clap::Args;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub(super) struct MergeArgs {
    /// The partial results of `radsense run ... --shard K/M -o PART`, every
    /// K from 0 to M − 1 once.
    #[arg(required = true, value_name = "PARTS")]
    parts: Vec<PathBuf>,
    /// Write the measurement vector to this file.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Format of the output (default: csv for -o FILE.csv, json for any other -o, a table on the terminal otherwise).
    #[arg(long, value_enum)]
    format: Option<FormatArg>,
    /// No summary and no table.
    #[arg(short, long)]
    quiet: bool,
    /// An 8-bit PNG quick look of each camera, as `radsense run --preview`.
    #[arg(long, value_name = "PATH.png")]
    preview: Option<PathBuf>,
    /// Plots, image paths and how previews look, as for `radsense run`.
    #[command(flatten)]
    views: ViewArgs,
}

/// Whether a scene name is the embedded default's (`radsense run`
/// without files).
fn embedded(name: &str) -> bool {
    name.ends_with(" (embedded)")
}

pub(super) fn cmd_merge(a: MergeArgs) -> Result<(), Failure> {
    // Every part's header first; the parts are read whole one at a time
    // (the merge holds the result and one part).
    let open = |p: &Path| {
        std::fs::File::open(p)
            .map(std::io::BufReader::new)
            .map_err(|e| format!("cannot read the part: {e}"))
    };
    let mut headers = Vec::with_capacity(a.parts.len());
    for p in &a.parts {
        let shown = p.display().to_string();
        let h = open(p)
            .and_then(|mut f| checkpoint::read_header(&mut f))
            .map_err(|e| usage(format!("{shown}: {e}")))?;
        headers.push((shown, h));
    }
    if headers.is_empty() {
        return Err(usage("merge: no parts".into()));
    }
    let h0 = headers[0].1.clone();
    {
        let refs: Vec<(&str, &checkpoint::Header)> =
            headers.iter().map(|(n, h)| (n.as_str(), h)).collect();
        shard::check_parts(&refs).map_err(usage)?;
    }
    // The scene, as the shards read it (paths relative to the working
    // directory), unchanged since.
    let (scene, inputs) = if embedded(&h0.scene) {
        (
            load_texts(DEFAULT_SCENE, &h0.scene, DEFAULT_SENSORS, &h0.sensors)?,
            vec![
                crate::run::inputs::InputFile::of_text(&h0.scene, DEFAULT_SCENE),
                crate::run::inputs::InputFile::of_text(&h0.sensors, DEFAULT_SENSORS),
            ],
        )
    } else {
        let (s, n) = (Path::new(&h0.scene), Path::new(&h0.sensors));
        (load_files(s, n)?, crate::run::inputs::of_files(s, n))
    };
    if let Some(d) = crate::run::inputs::difference(&h0.inputs, &inputs) {
        return Err(usage(format!(
            "{}: the parts cannot be merged against today's files: {d}",
            headers[0].0
        )));
    }
    for w in &scene.warnings {
        if !a.quiet {
            eprintln!("radsense: warning: {w}");
        }
    }
    // A spectral scene's shards ran its sampling scene: the bands sharing
    // paths (one run per band takes no --shard).
    let scene = if scene.is_spectral() {
        let (s, n) = (Path::new(&h0.scene), Path::new(&h0.sensors));
        let files = super::spectral::BandFiles::read((s, n), &scene, &h0.scene, &h0.sensors)?;
        match crate::spectral_run::sampling_scene_of(scene, &|b| files.load(b))? {
            Ok(sampling) => sampling,
            Err((_, why)) => {
                return Err(usage(format!(
                    "{}: a spectral scene whose bands cannot share paths ({why}) has no shards to merge",
                    headers[0].0
                )))
            }
        }
    } else {
        scene
    };
    let previews = a
        .preview
        .as_deref()
        .map(|p| preview::plan(&scene, p))
        .transpose()
        .map_err(usage)?;
    let sensors = (!embedded(&h0.sensors)).then(|| PathBuf::from(&h0.sensors));
    let base = sensors.as_deref().and_then(Path::parent);
    outputs::check(
        a.output.as_deref(),
        &scene,
        base.unwrap_or(Path::new("")),
        previews.as_deref(),
    )?;
    let look = a.views.check(&scene)?;
    let (settings, merged) = shard::merge_with(&headers, &scene, &mut |i| {
        open(&a.parts[i]).and_then(|mut f| checkpoint::read(&mut f))
    })
    .map_err(usage)?;
    let result = crate::run::finish(&scene, &settings, merged);
    let loaded = Loaded {
        scene,
        scene_name: h0.scene.clone(),
        sensors_name: h0.sensors.clone(),
    };
    let out = Outputs {
        output: a.output.as_deref(),
        format: a.format,
        quiet: a.quiet,
        sensors: sensors.as_deref(),
        views: &a.views,
    };
    let previews = previews.as_deref().map(|t| (t, &look));
    write_outputs(&out, &loaded, &settings, &result, previews)
}

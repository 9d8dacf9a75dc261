//! `radsense inspect SCENE [--sensors S] [--format table|json]`: what the
//! scene holds, as radsense will simulate it (`crate::inspect`).

use super::{Failure, Stdout};
use crate::inspect::{report_texts, write_text};
use crate::scene::load::read_text;
use clap::{Args, ValueEnum};
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum FormatArg {
    Table,
    Json,
}

#[derive(Args, Debug)]
pub(super) struct InspectArgs {
    /// Scene file (JSON).
    scene: PathBuf,
    /// Sensor file (JSON): adds the sensors, their bins and units.
    #[arg(long)]
    sensors: Option<PathBuf>,
    /// Tables for people, or one JSON document.
    #[arg(long, value_enum, default_value = "table")]
    format: FormatArg,
}

pub(super) fn cmd_inspect(a: InspectArgs) -> Result<(), Failure> {
    let scene_name = a.scene.display().to_string();
    let scene_text = read_text(&a.scene)?;
    let sensors = match &a.sensors {
        Some(p) => Some((read_text(p)?, p.display().to_string())),
        None => None,
    };
    let report = report_texts(
        &scene_text,
        &scene_name,
        sensors.as_ref().map(|(t, n)| (t.as_str(), n.as_str())),
    )?;
    let mut out = Stdout::new();
    match a.format {
        FormatArg::Table => out.write(|w| write_text(w, &report)),
        FormatArg::Json => out.write(|w| {
            serde_json::to_writer_pretty(&mut *w, &report).map_err(std::io::Error::other)?;
            writeln!(w)
        }),
    };
    out.finish()
}

//! `radsense viewfactors`: the view-factor matrix between the patch bins
//! of a sensor file, or between a scene's shapes (docs/radiosity.md,
//! docs/formats.md "View factors").

use super::{pool, Failure, Stdout};
use crate::input::{parse_scene, parse_sensors};
use crate::output;
use crate::scene::load::read_text;
use crate::scene::Scene;
use clap::Args;
use std::io::Write;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub(super) struct ViewfactorsArgs {
    /// Scene file (JSON).
    scene: PathBuf,
    /// Sensor file: view factors between its patch bins (`sensor[bin]`); without it, between shapes.
    #[arg(long)]
    sensors: Option<PathBuf>,
    /// Write the matrix to this file: JSON, or CSV if it ends in .csv (default: JSON on standard output).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Worker threads.
    #[arg(long)]
    threads: Option<usize>,
}

pub(super) fn cmd_viewfactors(a: ViewfactorsArgs) -> Result<(), Failure> {
    let pool = pool(a.threads)?;
    let scene_name = a.scene.display().to_string();
    let sd = parse_scene(&read_text(&a.scene)?, &scene_name)?;
    let (ss, sensors_name) = match &a.sensors {
        Some(p) => (
            parse_sensors(&read_text(p)?, &p.display().to_string(), &sd)?,
            p.display().to_string(),
        ),
        None => (
            parse_sensors(r#"{"sensors": []}"#, "(none)", &sd)?,
            String::new(),
        ),
    };
    let scene = Scene::build(&sd, &ss)?;
    let m = pool.install(|| {
        crate::radiosity::viewfactors::compute(&scene, a.sensors.is_some(), &sensors_name)
    })?;
    let csv = a
        .output
        .as_ref()
        .is_some_and(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("csv")));
    let render = |w: &mut dyn Write| -> std::io::Result<()> {
        if csv {
            crate::radiosity::viewfactors::write_csv(w, &m)
        } else {
            serde_json::to_writer_pretty(&mut *w, &m)?;
            w.write_all(b"\n")
        }
    };
    match &a.output {
        Some(path) => {
            output::write_atomically_with(path, &mut |w| render(w)).map_err(|e| Failure {
                code: 1,
                message: format!("{}: cannot write output: {e}", path.display()),
            })
        }
        None => {
            let mut out = Stdout::new();
            out.write(render);
            out.finish()
        }
    }
}

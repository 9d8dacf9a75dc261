//! `radsense run --estimator radiosity`: the deterministic radiosity
//! solution of a diffuse scene, written as the usual measurement vector
//! with a discretisation error in place of a standard error
//! (docs/radiosity.md).

use super::{pool, usage, write_measurements, Failure, FormatArg};
use crate::output;
use crate::radiosity::{self, report, Method, Options, Problem};
use crate::scene::Scene;
use clap::{Args, ValueEnum};
use std::io::Write;
use std::path::Path;

#[derive(Clone, Copy, Debug, ValueEnum)]
pub(super) enum SolverArg {
    Auto,
    Dense,
    Iterative,
}

/// The options of `run` that only radiosity reads.
#[derive(Args, Debug)]
pub(super) struct RadiosityArgs {
    /// Radiosity: largest coarse element [m] (default: 1/8 of the scene's diagonal); the reported mesh halves it.
    #[arg(long)]
    max_element: Option<f64>,
    /// Radiosity: dense LU up to 1000 unknowns and CG beyond (auto), or either.
    #[arg(long, value_enum, default_value = "auto")]
    solver: SolverArg,
}

/// What `run --estimator radiosity` reads of the command line.
pub(super) struct Request<'a> {
    /// The loaded scene with its sensors.
    pub scene: &'a Scene,
    /// The scene file's name, for the outputs.
    pub scene_name: &'a str,
    /// The sensor file's name, for the outputs.
    pub sensors_name: &'a str,
    /// `-o`.
    pub output: Option<&'a Path>,
    /// `--format`.
    pub format: Option<FormatArg>,
    /// `--quiet`.
    pub quiet: bool,
    /// `--threads`.
    pub threads: Option<usize>,
    /// The radiosity options.
    pub args: &'a RadiosityArgs,
}

/// Solve and write the outputs (`-o`, `--format`, `--quiet`): with `-o`,
/// a one-line summary instead of the table, as for the other estimators.
pub(super) fn run(a: &Request) -> Result<(), Failure> {
    let r = a.args;
    let opts = Options {
        max_element: r.max_element,
        method: match r.solver {
            SolverArg::Auto => Method::Auto,
            SolverArg::Dense => Method::Dense,
            SolverArg::Iterative => Method::Iterative,
        },
        ..Options::default()
    };
    let problem = Problem {
        scene_file: a.scene_name,
        sensors_file: a.sensors_name,
    };
    let pool = pool(a.threads)?;
    let o = pool
        .install(|| radiosity::run(a.scene, &problem, &opts))
        .map_err(|e| usage(e.to_string()))?;
    let rows = report::rows(&o);
    let (sn, nn) = (a.scene_name, a.sensors_name);
    let render = |f: FormatArg, w: &mut dyn Write| -> std::io::Result<()> {
        match f {
            FormatArg::Json => report::write_json(w, sn, nn, &opts, &o, &rows),
            FormatArg::Csv => output::write_csv(w, &rows),
            FormatArg::Table => report::write_table(w, sn, nn, &o),
        }
    };
    write_measurements(a.output, a.format, a.quiet, &render, &|path| {
        format!(
            "radsense: {} radiosity measurements of {} written to {}",
            rows.len(),
            sn,
            path.display()
        )
    })
}

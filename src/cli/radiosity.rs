//! `radsense run --estimator radiosity`: the deterministic radiosity
//! solution of a diffuse scene, written as the usual measurement vector
//! with a discretisation error in place of a standard error
//! (docs/radiosity.md).

use super::run::{FormatArg, Loaded, RunArgs};
use super::{pool, usage, Failure, Stdout};
use crate::output;
use crate::radiosity::{self, report, Method, Options, Problem};
use clap::{Args, ValueEnum};
use std::io::Write;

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

/// Solve and write the outputs of `a` (its `-o`, `--format`, `--quiet`).
pub(super) fn run(a: &RunArgs, loaded: &Loaded) -> Result<(), Failure> {
    let r = &a.radiosity;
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
        scene_file: &loaded.scene_name,
        sensors_file: &loaded.sensors_name,
    };
    let pool = pool(a.threads)?;
    let o = pool
        .install(|| radiosity::run(&loaded.scene, &problem, &opts))
        .map_err(|e| usage(e.to_string()))?;
    let rows = report::rows(&o);
    let (sn, nn) = (&loaded.scene_name, &loaded.sensors_name);
    let render = |f: FormatArg, w: &mut dyn Write| -> std::io::Result<()> {
        match f {
            FormatArg::Json => report::write_json(w, sn, nn, &opts, &o, &rows),
            FormatArg::Csv => output::write_csv(w, &rows),
            FormatArg::Table => report::write_table(w, sn, nn, &o),
        }
    };
    let print = |f: FormatArg| -> Result<(), Failure> {
        let mut out = Stdout::new();
        out.write(|w| render(f, w));
        out.finish()
    };
    match &a.output {
        Some(path) => {
            let format = a.format.unwrap_or(FormatArg::Json);
            output::write_atomically_with(path, &mut |w| render(format, w)).map_err(|e| {
                Failure {
                    code: 1,
                    message: format!("{}: cannot write output: {e}", path.display()),
                }
            })?;
            if !a.quiet {
                print(FormatArg::Table)?;
            }
        }
        None if !a.quiet || a.format.is_some() => print(a.format.unwrap_or(FormatArg::Table))?,
        None => {}
    }
    Ok(())
}

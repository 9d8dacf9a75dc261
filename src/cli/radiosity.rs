//! `radsense run --estimator radiosity`: the deterministic radiosity
//! solution of a diffuse scene, written as the usual measurement vector
//! with a discretisation error in place of a standard error
//! (docs/radiosity.md).

use super::{pool, usage, write_measurements, Failure, FormatArg};
use crate::output;
use crate::radiosity::report::{self, Context};
use crate::radiosity::{self, Method, Options, Problem};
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

impl RadiosityArgs {
    /// The solver's options.
    fn options(&self) -> Options {
        Options {
            max_element: self.max_element,
            method: match self.solver {
                SolverArg::Auto => Method::Auto,
                SolverArg::Dense => Method::Dense,
                SolverArg::Iterative => Method::Iterative,
            },
            ..Options::default()
        }
    }
}

/// Solve and write the outputs (`-o`, `--format`, `--quiet`): with `-o`,
/// a one-line summary instead of the table, as for the other estimators.
pub(super) fn run(a: &Request) -> Result<(), Failure> {
    let opts = a.args.options();
    let o = solve(a, &|p| radiosity::run(a.scene, p, &opts))?;
    let rows = report::rows(&o);
    let c = Context {
        scene: a.scene_name,
        sensors: a.sensors_name,
        opts: &opts,
        outcome: &o,
        time_s: o.seconds[3],
        notes: &[],
    };
    write(a, &c, &rows)
}

/// [`run`] for a spectral scene: one solve per band, `load(b)` loading
/// band b, and the channels of the sensors' responses
/// (`radiosity::spectral`).
pub(super) fn run_spectral(
    a: &Request,
    load: &(dyn Fn(usize) -> Result<Scene, crate::input::InputError> + Sync),
) -> Result<(), Failure> {
    let opts = a.args.options();
    let s = solve(a, &|p| {
        radiosity::spectral::run_bands(a.scene, load, p, &opts)
    })?;
    let rows = s.rows(a.scene);
    let notes = [
        s.note(),
        format!("largest residual over the bands: {:.1e}", s.residual()),
    ];
    let c = Context {
        scene: a.scene_name,
        sensors: a.sensors_name,
        opts: &opts,
        outcome: &s.outcomes[0],
        time_s: s.seconds(),
        notes: &notes,
    };
    write(a, &c, &rows)
}

/// Run `solve` for the request's files on `--threads` threads; its
/// errors are bad input (exit 2).
fn solve<T: Send>(
    a: &Request,
    solve: &(dyn Fn(&Problem) -> Result<T, radiosity::Error> + Sync),
) -> Result<T, Failure> {
    let problem = Problem {
        scene_file: a.scene_name,
        sensors_file: a.sensors_name,
    };
    pool(a.threads)?
        .install(|| solve(&problem))
        .map_err(|e| usage(e.to_string()))
}

/// Write the rows to `-o` or the terminal, as `--format` says.
fn write(a: &Request, c: &Context, rows: &[output::Row]) -> Result<(), Failure> {
    let render = |f: FormatArg, w: &mut dyn Write| -> std::io::Result<()> {
        match f {
            FormatArg::Json => report::write_json(w, c, rows),
            FormatArg::Csv => output::write_csv(w, rows),
            FormatArg::Table => report::write_table(w, c, rows),
        }
    };
    write_measurements(a.output, a.format, a.quiet, &render, &|path| {
        let flagged = report::gap_summary(rows).map_or(String::new(), |s| format!("\n{s}"));
        format!(
            "radsense: {} radiosity measurements of {} written to {}{flagged}",
            rows.len(),
            a.scene_name,
            path.display()
        )
    })
}

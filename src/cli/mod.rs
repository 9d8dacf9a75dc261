//! The command line (docs/formats.md, "Command line"): a thin shell over
//! the library. Each subcommand reads its arguments, calls the library and
//! prints; nothing in the library imports from here.
//!
//! - [`run`]: `radsense run`, the measurement vector ([`progress`] what it
//!   shows while it runs, [`views`] its plots, images and previews).
//! - [`inspect`]: `radsense inspect`, what a scene holds.
//! - [`validate`]: `radsense validate`, the analytic cases.
//! - [`bench`]: `radsense bench`, throughput and efficiency (and coverage).
//! - [`tradeoff`]: `radsense tradeoff`, the speed–accuracy trade.
//! - [`viewfactors`]: `radsense viewfactors`, the view-factor matrix; and
//!   [`radiosity`], `run --estimator radiosity`.
//! - [`state`]: `run --checkpoint`, `--resume` and `--shard`; [`merge`]:
//!   `radsense merge`, a sharded run's parts into its measurement vector
//!   ([`results`] writes both commands' outputs).

mod bench;
mod inspect;
mod merge;
mod outputs;
mod progress;
mod radiosity;
mod results;
mod run;
mod spectral;
mod state;
mod tradeoff;
mod validate;
mod viewfactors;
mod views;

use crate::scene::InputError;
use clap::{Parser, Subcommand};
use std::io::{self, Write};

#[derive(Parser, Debug)]
#[command(
    name = "radsense",
    version,
    about = "Radiometric sensor simulation: measurement vectors with error bars"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Estimate every sensor's response and write the measurement vector.
    Run(Box<run::RunArgs>),
    /// List what radsense will simulate: shapes, materials, lights, cameras, sensors, bounds, warnings.
    Inspect(inspect::InspectArgs),
    /// Measure throughput and efficiency on built-in cases.
    Bench(bench::BenchArgs),
    /// Run the analytic cases with every estimator and print the validation table.
    Validate(validate::ValidateArgs),
    /// Measure the speed-accuracy trade of every estimator on a scene: CSV and SVG plots.
    Tradeoff(tradeoff::TradeoffArgs),
    /// View factors F_ij between the patch bins of a sensor file, or between the scene's shapes.
    Viewfactors(viewfactors::ViewfactorsArgs),
    /// Combine the partial results of `run --shard K/M` into the single run's measurement vector.
    Merge(Box<merge::MergeArgs>),
}

/// The measurement vector's output format (`--format`; docs/formats.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(super) enum FormatArg {
    /// The JSON measurement vector.
    Json,
    /// One CSV row per measurement.
    Csv,
    /// A table for the terminal.
    Table,
}

/// Write the measurement vector: to `output` in `format` (JSON by
/// default) through an atomic write, then `summary` on standard output
/// unless `quiet` (the table would repeat the file); without `output`, to
/// standard output in `format` (the table by default), unless `quiet`
/// without a `--format`.
pub(super) fn write_measurements(
    output: Option<&std::path::Path>,
    format: Option<FormatArg>,
    quiet: bool,
    render: &dyn Fn(FormatArg, &mut dyn std::io::Write) -> std::io::Result<()>,
    summary: &dyn Fn(&std::path::Path) -> String,
) -> Result<(), Failure> {
    match output {
        Some(path) => {
            let format = format.unwrap_or_else(|| format_of(path));
            crate::output::write_atomically_with(path, &mut |w| render(format, w)).map_err(
                |e| Failure {
                    code: 1,
                    message: format!("{}: cannot write output: {e}", path.display()),
                },
            )?;
            if !quiet {
                let mut out = Stdout::new();
                out.line(&summary(path));
                out.finish()?;
            }
        }
        None if !quiet || format.is_some() => {
            let mut out = Stdout::new();
            out.write(|w| render(format.unwrap_or(FormatArg::Table), w));
            out.finish()?;
        }
        None => {}
    }
    Ok(())
}

/// The format `-o` writes without `--format`: CSV for a `.csv` file (as
/// a user naming it expects), JSON otherwise (docs/formats.md).
fn format_of(path: &std::path::Path) -> FormatArg {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("csv") => FormatArg::Csv,
        _ => FormatArg::Json,
    }
}

/// A failure with its exit code.
#[derive(Debug)]
pub struct Failure {
    /// Process exit code: 2 for bad input, 1 for other failures.
    pub code: i32,
    /// One-line message.
    pub message: String,
}

impl From<InputError> for Failure {
    fn from(e: InputError) -> Self {
        Failure {
            code: 2,
            message: e.to_string(),
        }
    }
}

/// A usage error (exit 2).
fn usage(msg: String) -> Failure {
    Failure {
        code: 2,
        message: msg,
    }
}

/// An optional option that must be a positive finite number.
fn check_positive(name: &str, v: Option<f64>) -> Result<(), Failure> {
    match v {
        Some(x) if !(x.is_finite() && x > 0.0) => Err(usage(format!(
            "{name}: expected a positive number, got {x}"
        ))),
        _ => Ok(()),
    }
}

/// Worker threads per available core that `--threads` may ask for: more
/// only cost memory and start-up time.
pub const THREADS_PER_CORE: usize = 4;

/// A value parser for an unsigned option: a negative number gets "must be
/// ≥ 0" rather than clap's "unexpected argument".
fn unsigned<T: std::str::FromStr>(s: &str) -> Result<T, String> {
    if let Some(rest) = s.trim().strip_prefix('-') {
        if rest.parse::<f64>().is_ok() {
            return Err(format!("must be ≥ 0, got {s}"));
        }
    }
    s.trim()
        .parse::<T>()
        .map_err(|_| format!("expected a whole number ≥ 0, got {s:?}"))
}

/// A value parser for a byte count: a whole number with an optional
/// suffix K, M, G or T (powers of 1024; `KiB`, `GB` and the like are read
/// the same way).
fn bytes_arg(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let digits = t.find(|c: char| !c.is_ascii_digit()).unwrap_or(t.len());
    let (num, suffix) = t.split_at(digits);
    let bad = || format!("expected a number of bytes such as 4000000000 or 8G, got {s:?}");
    let n: u64 = num.parse().map_err(|_| bad())?;
    let shift = match suffix
        .trim()
        .to_ascii_uppercase()
        .trim_end_matches(['B', 'I'])
    {
        "" => 0,
        "K" => 10,
        "M" => 20,
        "G" => 30,
        "T" => 40,
        _ => return Err(bad()),
    };
    n.checked_mul(1u64 << shift).ok_or_else(bad)
}

/// The worker pool of `--threads` (all cores without it), at most
/// [`THREADS_PER_CORE`] per available core (with a note when capped).
fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool, Failure> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        if t == 0 {
            return Err(usage("--threads: expected at least 1".into()));
        }
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let cap = cores * THREADS_PER_CORE;
        if t > cap {
            eprintln!(
                "radsense: note: --threads {t} capped at {cap} ({THREADS_PER_CORE} per available core, {cores} cores)"
            );
        }
        b = b.num_threads(t.min(cap));
    }
    b.build().map_err(|e| Failure {
        code: 1,
        message: format!("cannot start threads: {e}"),
    })
}

/// Standard output written as it goes (a camera's table can be millions
/// of lines). A closed pipe is the reader's choice (`| head`): writing
/// stops quietly. Any other failure (a full disk behind a redirection) is
/// an error, not an output that looks complete.
struct Stdout {
    out: io::BufWriter<io::Stdout>,
    closed: bool,
    error: Option<io::Error>,
}

impl Stdout {
    fn new() -> Self {
        Stdout {
            out: io::BufWriter::new(io::stdout()),
            closed: false,
            error: None,
        }
    }

    /// Record the outcome of a write; whether output is still wanted.
    fn keep(&mut self, r: io::Result<()>) -> bool {
        match r {
            Ok(()) => {}
            Err(e) if e.kind() == io::ErrorKind::BrokenPipe => self.closed = true,
            Err(e) => {
                self.closed = true;
                self.error.get_or_insert(e);
            }
        }
        !self.closed
    }

    /// Write one line and flush it (progress that a reader sees as it
    /// comes); false once output is no longer wanted.
    fn line(&mut self, text: &str) -> bool {
        if self.closed {
            return false;
        }
        let r = writeln!(self.out, "{text}").and_then(|()| self.out.flush());
        self.keep(r)
    }

    /// Write through `render`, buffered.
    fn write(&mut self, render: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> bool {
        if self.closed {
            return false;
        }
        let r = render(&mut self.out);
        self.keep(r)
    }

    /// Flush, and report a failure other than a closed pipe.
    fn finish(mut self) -> Result<(), Failure> {
        if !self.closed {
            let r = self.out.flush();
            self.keep(r);
        }
        match self.error {
            Some(e) => Err(Failure {
                code: 1,
                message: format!("cannot write to standard output: {e}"),
            }),
            None => Ok(()),
        }
    }
}

/// Parse the process arguments and run; returns the process exit code.
pub fn main_from_env() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    let r = match cli.command {
        Command::Run(a) => run::cmd_run(*a),
        Command::Inspect(a) => inspect::cmd_inspect(a),
        Command::Bench(a) => bench::cmd_bench(a),
        Command::Validate(a) => validate::cmd_validate(a),
        Command::Tradeoff(a) => tradeoff::cmd_tradeoff(a),
        Command::Viewfactors(a) => viewfactors::cmd_viewfactors(a),
        Command::Merge(a) => merge::cmd_merge(*a),
    };
    match r {
        Ok(()) => 0,
        Err(f) => {
            // An interrupted run has said what it did (exit 130 or 143).
            if !f.message.is_empty() {
                eprintln!("radsense: error: {}", f.message);
            }
            f.code
        }
    }
}

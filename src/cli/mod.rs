//! The command line (docs/formats.md, "Command line"): a thin shell over
//! the library. Each subcommand reads its arguments, calls the library and
//! prints; nothing in the library imports from here.
//!
//! - [`run`]: `radsense run`, the measurement vector.
//! - [`validate`]: `radsense validate`, the analytic cases.
//! - [`bench`]: `radsense bench`, throughput and efficiency.
//! - [`viewfactors`]: `radsense viewfactors`, the view-factor matrix; and
//!   [`radiosity`], `run --estimator radiosity`.

mod bench;
mod radiosity;
mod run;
mod validate;
mod viewfactors;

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
    Run(run::RunArgs),
    /// Measure throughput and efficiency on built-in cases.
    Bench(bench::BenchArgs),
    /// Run the analytic cases with every estimator and print the validation table.
    Validate(validate::ValidateArgs),
    /// View factors F_ij between the patch bins of a sensor file, or between the scene's shapes.
    Viewfactors(viewfactors::ViewfactorsArgs),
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

/// The worker pool of `--threads` (all cores without it).
fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool, Failure> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        if t == 0 {
            return Err(usage("--threads: expected at least 1".into()));
        }
        b = b.num_threads(t);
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
        Command::Run(a) => run::cmd_run(a),
        Command::Bench(a) => bench::cmd_bench(a),
        Command::Validate(a) => validate::cmd_validate(a),
        Command::Viewfactors(a) => viewfactors::cmd_viewfactors(a),
    };
    match r {
        Ok(()) => 0,
        Err(f) => {
            eprintln!("radsense: error: {}", f.message);
            f.code
        }
    }
}

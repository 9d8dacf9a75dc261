//! The command line (DESIGN.md, "Command line").

use crate::estimator::{Estimator, Heuristic, Strategies};
use crate::math::sampler::SamplerKind;
use crate::run::{self, output, Settings, Stop};
use crate::scene::{parse_scene, parse_sensors, InputError, Scene};
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

/// The embedded default scene (also shipped as scenes/default.json).
pub const DEFAULT_SCENE: &str = include_str!("../scenes/default.json");
/// The embedded default sensors (also shipped as sensors/default.json).
pub const DEFAULT_SENSORS: &str = include_str!("../sensors/default.json");
/// The embedded parallel-squares case (scenes/parallel_squares.json).
pub const SQUARES_SCENE: &str = include_str!("../scenes/parallel_squares.json");
/// Its sensors (sensors/parallel_squares.json).
pub const SQUARES_SENSORS: &str = include_str!("../sensors/parallel_squares.json");

/// Default iterations when no stopping rule is given.
pub const DEFAULT_SPP: u64 = 4096;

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
    Run(RunArgs),
    /// Measure throughput and efficiency on built-in cases.
    Bench(BenchArgs),
    /// Run the analytic cases with every estimator and print the validation table.
    Validate(ValidateArgs),
    // --- radiosity block (issue 13) ---
    /// View factors F_ij between the patch bins of a sensor file, or between the scene's shapes.
    Viewfactors(ViewfactorsArgs),
    // --- end radiosity block ---
}

// --- radiosity block (issue 13) ---
#[derive(Args, Debug)]
struct ViewfactorsArgs {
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

#[derive(Clone, Copy, Debug, ValueEnum)]
enum SolverArg {
    Auto,
    Dense,
    Iterative,
}

fn cmd_viewfactors(a: ViewfactorsArgs) -> Result<(), Failure> {
    let pool = pool(a.threads)?;
    let scene_name = a.scene.display().to_string();
    let st = read(&a.scene)?;
    let sd = parse_scene(&st, &scene_name)?;
    let (ss, sensors_name) = match &a.sensors {
        Some(p) => (
            parse_sensors(&read(p)?, &p.display().to_string(), &sd)?,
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
            run::output::write_atomically_with(path, &mut |w| render(w)).map_err(|e| Failure {
                code: 1,
                message: format!("{}: cannot write output: {e}", path.display()),
            })
        }
        None => {
            let mut out = std::io::BufWriter::new(std::io::stdout().lock());
            render(&mut out)
                .and_then(|()| out.flush())
                .map_err(|e| Failure {
                    code: 1,
                    message: format!("cannot write to standard output: {e}"),
                })
        }
    }
}

fn cmd_run_radiosity(a: &RunArgs, scene: &Scene, names: &(String, String)) -> Result<(), Failure> {
    use crate::radiosity::{self, report, Method, Options, Problem};
    let opts = Options {
        max_element: a.max_element,
        method: match a.solver {
            SolverArg::Auto => Method::Auto,
            SolverArg::Dense => Method::Dense,
            SolverArg::Iterative => Method::Iterative,
        },
        ..Options::default()
    };
    let problem = Problem {
        scene_file: &names.0,
        sensors_file: &names.1,
    };
    let pool = pool(a.threads)?;
    let o = pool
        .install(|| radiosity::run(scene, &problem, &opts))
        .map_err(|e| usage(e.to_string()))?;
    let rows = report::rows(&o);
    let render = |f: FormatArg, w: &mut dyn Write| -> std::io::Result<()> {
        match f {
            FormatArg::Json => report::write_json(w, &names.0, &names.1, &opts, &o, &rows),
            FormatArg::Csv => output::write_csv(w, &rows),
            FormatArg::Table => report::write_table(w, &names.0, &names.1, &o),
        }
    };
    let print = |f: FormatArg| -> Result<(), Failure> {
        let mut out = std::io::BufWriter::new(std::io::stdout().lock());
        match render(f, &mut out).and_then(|()| out.flush()) {
            Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(Failure {
                code: 1,
                message: format!("cannot write to standard output: {e}"),
            }),
            _ => Ok(()),
        }
    };
    match &a.output {
        Some(path) => {
            let format = a.format.unwrap_or(FormatArg::Json);
            run::output::write_atomically_with(path, &mut |w| render(format, w)).map_err(|e| {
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
// --- end radiosity block ---

#[derive(Args, Debug)]
struct ValidateArgs {
    /// Repository root holding scenes/analytic and sensors/analytic.
    #[arg(long, default_value = ".")]
    root: PathBuf,
    /// Multiply every case's iteration count by this.
    #[arg(long, default_value_t = 1.0)]
    scale: f64,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Worker threads.
    #[arg(long)]
    threads: Option<usize>,
    // --- radiosity block (issue 13) ---
    /// Print the radiosity rows instead: the diffuse analytic cases, and BDPT against radiosity on the Cornell and default rooms.
    #[arg(long)]
    radiosity: bool,
    // --- end radiosity block ---
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum EstimatorArg {
    Bdpt,
    Path,
    Light,
    // --- radiosity block (issue 13) ---
    /// Deterministic radiosity (diffuse scenes only).
    Radiosity,
    // --- end radiosity block ---
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum MisArg {
    Balance,
    Power,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum SamplerArg {
    Sobol,
    Independent,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum FormatArg {
    Json,
    Csv,
    Table,
}

#[derive(Args, Debug)]
struct RunArgs {
    /// Scene file (JSON). Without it, the embedded default scene is used.
    scene: Option<PathBuf>,
    /// Sensor file (JSON); required with a scene file.
    #[arg(long)]
    sensors: Option<PathBuf>,
    /// Iterations per sensor group (one eye subpath per bin each).
    #[arg(long, conflicts_with_all = ["time", "rel_error"])]
    spp: Option<u64>,
    /// Time budget in seconds (may be combined with --rel-error).
    #[arg(long)]
    time: Option<f64>,
    /// Stop when every measurement's relative standard error is at most this.
    #[arg(long)]
    rel_error: Option<f64>,
    /// With --rel-error: a standard error at most this (in the measurement's unit) also counts as converged.
    #[arg(long, default_value_t = 0.0)]
    abs_error: f64,
    /// Estimator: all BDPT strategies, or the path- or light-tracing subset.
    #[arg(long, value_enum, default_value = "bdpt")]
    estimator: EstimatorArg,
    /// MIS heuristic.
    #[arg(long, value_enum, default_value = "balance")]
    mis: MisArg,
    /// Sampler for the leading dimensions: scrambled Sobol' (randomised QMC) or independent.
    #[arg(long, value_enum, default_value = "sobol")]
    sampler: SamplerArg,
    /// Use only strategy S,T, unweighted (verification).
    #[arg(long, value_name = "S,T")]
    strategy: Option<String>,
    /// Maximum bounces (scattering vertices); truncation biases results low.
    #[arg(long)]
    max_depth: Option<u32>,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Worker threads (results do not depend on it).
    #[arg(long)]
    threads: Option<usize>,
    /// Write the measurement vector to this file.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Write an 8-bit grey PNG quick look of each camera (thin_lens) to this
    /// file: linear value / white point, then the sRGB curve; the white point
    /// is the 99.5th percentile of the image's positive pixels (brighter ones
    /// clip; an all-zero image is black). Several cameras: PATH with
    /// -<sensor name> before the extension (out.png -> out-cam.png).
    #[arg(long, value_name = "PATH.png")]
    preview: Option<PathBuf>,
    /// Format of the output (default: json for -o, a table on the terminal otherwise).
    #[arg(long, value_enum)]
    format: Option<FormatArg>,
    /// No progress bar and no table.
    #[arg(short, long)]
    quiet: bool,
    // --- radiosity block (issue 13) ---
    /// Radiosity: largest coarse element [m] (default: 1/8 of the scene's diagonal); the reported mesh halves it.
    #[arg(long)]
    max_element: Option<f64>,
    /// Radiosity: dense LU up to 1000 unknowns and CG beyond (auto), or either.
    #[arg(long, value_enum, default_value = "auto")]
    solver: SolverArg,
    // --- end radiosity block ---
}

#[derive(Args, Debug)]
struct BenchArgs {
    /// Iterations for the parallel-squares case.
    #[arg(long, default_value_t = 2_000_000)]
    spp: u64,
    /// Run the camera benchmark instead: throughput on the Cornell-box room
    /// (128×128, max depth 5), then bdpt and path at equal time against a
    /// long bdpt reference (RMSE), at --resolution².
    #[arg(long)]
    camera: bool,
    /// Camera benchmark: image side in pixels.
    #[arg(long, default_value_t = 256)]
    resolution: u32,
    /// Camera benchmark: iterations per pixel of the reference run.
    #[arg(long, default_value_t = 1024)]
    reference_spp: u64,
    /// Camera benchmark: seconds per equal-time run.
    #[arg(long, default_value_t = 20.0)]
    seconds: f64,
    /// Worker threads.
    #[arg(long)]
    threads: Option<usize>,
    // --- radiosity block (issue 13) ---
    /// Run the radiosity benchmark instead: form factors, memory and solves at 1k to 50k elements.
    #[arg(long)]
    radiosity: bool,
    // --- end radiosity block ---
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

fn usage(msg: String) -> Failure {
    Failure {
        code: 2,
        message: msg,
    }
}

/// Load and build a scene from texts (`*_name` are used in messages).
pub fn load_texts(
    scene_text: &str,
    scene_name: &str,
    sensors_text: &str,
    sensors_name: &str,
) -> Result<Scene, InputError> {
    let sd = parse_scene(scene_text, scene_name)?;
    let ss = parse_sensors(sensors_text, sensors_name, &sd)?;
    if ss.sensors.is_empty() {
        return Err(InputError {
            file: sensors_name.into(),
            field: "sensors".into(),
            message: "no sensors: nothing to measure".into(),
        });
    }
    Scene::build(&sd, &ss)
}

fn read(path: &Path) -> Result<String, InputError> {
    std::fs::read_to_string(path).map_err(|e| InputError {
        file: path.display().to_string(),
        field: String::new(),
        message: format!("cannot read file: {e}"),
    })
}

/// Load a scene and sensor file from disk.
pub fn load_files(scene: &Path, sensors: &Path) -> Result<Scene, InputError> {
    let st = read(scene)?;
    let nt = read(sensors)?;
    load_texts(
        &st,
        &scene.display().to_string(),
        &nt,
        &sensors.display().to_string(),
    )
}

fn parse_strategy(s: &str) -> Result<(usize, usize), Failure> {
    let bad = || usage(format!("--strategy: expected two integers S,T, got {s:?}"));
    let (a, b) = s.split_once(',').ok_or_else(bad)?;
    let st = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    if st.0 + st.1 < 2 {
        return Err(usage(format!(
            "--strategy: S + T must be at least 2, got {s:?}"
        )));
    }
    Ok(st)
}

fn check_positive(name: &str, v: Option<f64>) -> Result<(), Failure> {
    match v {
        Some(x) if !(x.is_finite() && x > 0.0) => Err(usage(format!(
            "{name}: expected a positive number, got {x}"
        ))),
        _ => Ok(()),
    }
}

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

fn cmd_run(a: RunArgs) -> Result<(), Failure> {
    check_positive("--time", a.time)?;
    check_positive("--rel-error", a.rel_error)?;
    if !(a.abs_error.is_finite() && a.abs_error >= 0.0) {
        return Err(usage(format!(
            "--abs-error: expected a number >= 0, got {}",
            a.abs_error
        )));
    }
    if a.spp.is_some_and(|n| n < 2) {
        return Err(usage(
            "--spp: expected at least 2 (an error estimate needs two replicates)".into(),
        ));
    }
    let only = a.strategy.as_deref().map(parse_strategy).transpose()?;
    let (scene, names) = match (&a.scene, &a.sensors) {
        (None, None) => (
            load_texts(
                DEFAULT_SCENE,
                "scenes/default.json (embedded)",
                DEFAULT_SENSORS,
                "sensors/default.json (embedded)",
            )?,
            (
                "scenes/default.json (embedded)".to_string(),
                "sensors/default.json (embedded)".to_string(),
            ),
        ),
        (Some(s), Some(n)) => (
            load_files(s, n)?,
            (s.display().to_string(), n.display().to_string()),
        ),
        (Some(s), None) => {
            return Err(usage(format!(
                "{}: a scene needs its sensors: add --sensors SENSORS.json",
                s.display()
            )))
        }
        (None, Some(n)) => {
            return Err(usage(format!(
                "{}: --sensors needs a scene file before it",
                n.display()
            )))
        }
    };
    for w in &scene.warnings {
        eprintln!("radsense: warning: {w}");
    }
    // --- radiosity block (issue 13) ---
    if matches!(a.estimator, EstimatorArg::Radiosity) {
        return cmd_run_radiosity(&a, &scene, &names);
    }
    // --- end radiosity block ---
    // Checked before the run: no camera is bad input, not a late failure.
    let previews = a
        .preview
        .as_deref()
        .map(|p| run::preview::plan(&scene, p))
        .transpose()
        .map_err(usage)?;
    let stop = Stop {
        spp: a.spp.or(if a.time.is_none() && a.rel_error.is_none() {
            Some(DEFAULT_SPP)
        } else {
            None
        }),
        time: a.time,
        rel_error: a.rel_error,
        abs_error: a.abs_error,
    };
    let settings = Settings {
        estimator: Estimator {
            strategies: match a.estimator {
                EstimatorArg::Bdpt => Strategies::Bdpt,
                EstimatorArg::Path => Strategies::Path,
                EstimatorArg::Light => Strategies::Light,
                EstimatorArg::Radiosity => unreachable!("handled above"),
            },
            heuristic: match a.mis {
                MisArg::Balance => Heuristic::Balance,
                MisArg::Power => Heuristic::Power,
            },
            max_depth: a.max_depth,
            only,
        },
        seed: a.seed,
        stop,
        sampler: match a.sampler {
            SamplerArg::Sobol => SamplerKind::Sobol,
            SamplerArg::Independent => SamplerKind::Independent,
        },
    };
    let pool = pool(a.threads)?;
    let show_progress = !a.quiet && std::io::stderr().is_terminal();
    let bar = show_progress.then(|| {
        let b = indicatif::ProgressBar::new(1000);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {percent:>3}% {elapsed_precise} {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let result = pool.install(|| {
        run::run(&scene, &settings, &mut |frac, elapsed| {
            if let Some(b) = &bar {
                match frac {
                    Some(f) => b.set_position((f * 1000.0) as u64),
                    None => b.set_message(format!("{elapsed:.1} s")),
                }
            }
        })
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let rows = output::rows(&scene, &result);
    let src = output::Sources {
        scene: &names.0,
        sensors: &names.1,
    };
    let render = |f: FormatArg, w: &mut dyn Write| -> std::io::Result<()> {
        match f {
            FormatArg::Json => output::write_json(w, &src, &settings, &result, &rows),
            FormatArg::Csv => output::write_csv(w, &rows),
            FormatArg::Table => output::write_table(w, &src, &settings, &result, &rows),
        }
    };
    // Standard output: written as it goes (a camera's table can be
    // millions of lines). A closed pipe is the reader's choice (`| head`);
    // any other failure (a full disk behind a redirection) is an error,
    // not an output that looks complete.
    let print = |f: FormatArg| -> Result<(), Failure> {
        let mut out = std::io::BufWriter::new(std::io::stdout().lock());
        match render(f, &mut out).and_then(|()| out.flush()) {
            Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(Failure {
                code: 1,
                message: format!("cannot write to standard output: {e}"),
            }),
            _ => Ok(()),
        }
    };
    match &a.output {
        Some(path) => {
            let format = a.format.unwrap_or(FormatArg::Json);
            run::output::write_atomically_with(path, &mut |w| render(format, w)).map_err(|e| {
                Failure {
                    code: 1,
                    message: format!("{}: cannot write output: {e}", path.display()),
                }
            })?;
            if !a.quiet {
                print(FormatArg::Table)?;
            }
        }
        None => {
            if !a.quiet || a.format.is_some() {
                print(a.format.unwrap_or(FormatArg::Table))?;
            }
        }
    }
    // Camera images, relative to their sensor file (docs/cameras.md).
    let base = a.sensors.as_deref().and_then(Path::parent);
    let written = run::image::write_camera_images(&scene, &result, base.unwrap_or(Path::new("")))
        .map_err(|message| Failure { code: 1, message })?;
    for p in written.iter().filter(|_| !a.quiet) {
        eprintln!("wrote {}", p.display());
    }
    if let Some(targets) = &previews {
        let done = run::preview::write_previews(&scene, &result, targets)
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

fn cmd_bench(a: BenchArgs) -> Result<(), Failure> {
    let pool = pool(a.threads)?;
    let threads = pool.current_num_threads();
    println!(
        "radsense {} bench: {} threads",
        env!("CARGO_PKG_VERSION"),
        threads
    );
    // --- radiosity block (issue 13) ---
    if a.radiosity {
        return pool
            .install(|| crate::radiosity::bench::run(&mut |l| println!("{l}")))
            .map_err(Failure::from);
    }
    // --- end radiosity block ---
    if a.camera {
        check_positive("--seconds", Some(a.seconds))?;
        if a.resolution == 0 || a.reference_spp == 0 {
            return Err(usage(
                "--resolution and --reference-spp: expected at least 1".into(),
            ));
        }
        return pool
            .install(|| {
                crate::bench::camera(a.resolution, 128, a.reference_spp, a.seconds, &mut |l| {
                    println!("{l}")
                })
            })
            .map_err(Failure::from);
    }
    let cases: [(&str, &str, &str, u64); 2] = [
        ("parallel_squares", SQUARES_SCENE, SQUARES_SENSORS, a.spp),
        (
            "default",
            DEFAULT_SCENE,
            DEFAULT_SENSORS,
            (a.spp / 200).max(64),
        ),
    ];
    for (name, st, nt, spp) in cases {
        let scene = load_texts(st, name, nt, name)?;
        for (strategies, sampler) in [
            (Strategies::Bdpt, SamplerKind::Sobol),
            (Strategies::Path, SamplerKind::Sobol),
            (Strategies::Light, SamplerKind::Sobol),
            (Strategies::Bdpt, SamplerKind::Independent),
        ] {
            let mut settings = Settings::fixed(strategies, 1, spp);
            settings.sampler = sampler;
            let r = pool.install(|| run::run(&scene, &settings, &mut |_, _| {}));
            let t = &r.groups[0].tally;
            let (v, e) = (t.mean(0), t.std_error(0));
            let rel = if v != 0.0 { e / v.abs() } else { f64::NAN };
            let eff = 1.0 / (rel * rel * r.time_s);
            println!(
                "{name:<17} {:<5} {:<11} spp {spp:>9}  {:>6.2} s  {:>9.3e} paths/s  {:>9.3e} rays/s  {}[0] = {v:.6} ± {e:.2e} (rel {rel:.2e})  efficiency 1/(rel² t) = {eff:.3e} /s  → rel 1e-4 in {:.2} s",
                strategies.name(),
                format!("{sampler:?}").to_lowercase(),
                r.time_s,
                r.paths as f64 / r.time_s,
                r.counters.rays as f64 / r.time_s,
                scene.sensors[0].name,
                1e8 / eff
            );
        }
    }
    Ok(())
}

fn cmd_validate(a: ValidateArgs) -> Result<(), Failure> {
    check_positive("--scale", Some(a.scale))?;
    let pool = pool(a.threads)?;
    // --- radiosity block (issue 13) ---
    if a.radiosity {
        let spp = ((4096.0 * a.scale) as u64).max(2);
        let checks = pool.install(|| crate::radiosity::verify::all(&a.root, a.seed, spp))?;
        print!("{}", crate::radiosity::verify::markdown(&checks));
        let failed = checks.iter().filter(|c| !c.passes()).count();
        return match failed {
            0 => Ok(()),
            n => Err(Failure {
                code: 1,
                message: format!("{n} of {} radiosity checks failed", checks.len()),
            }),
        };
    }
    // --- end radiosity block ---
    let cases = crate::validate::load_cases(&a.root)?;
    let mut checks = Vec::new();
    for case in &cases {
        for s in [Strategies::Bdpt, Strategies::Path, Strategies::Light] {
            checks.extend(
                pool.install(|| crate::validate::run_case(&a.root, case, s, a.seed, a.scale))?,
            );
        }
    }
    print!("{}", crate::validate::markdown(&checks));
    let failed = checks
        .iter()
        .filter(|c| c.value.is_some() && !c.passes())
        .count();
    if failed > 0 {
        return Err(Failure {
            code: 1,
            message: format!("{failed} of {} checks failed", checks.len()),
        });
    }
    Ok(())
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
        Command::Run(a) => cmd_run(a),
        Command::Bench(a) => cmd_bench(a),
        Command::Validate(a) => cmd_validate(a),
        Command::Viewfactors(a) => cmd_viewfactors(a), // radiosity block (issue 13)
    };
    match r {
        Ok(()) => 0,
        Err(f) => {
            eprintln!("radsense: error: {}", f.message);
            f.code
        }
    }
}

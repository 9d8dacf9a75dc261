//! `radsense tradeoff SCENE --sensors S [--reference R.json] [--time T]
//! [--estimators LIST] -o DIR`: the speed–accuracy trade of every
//! configuration on the user's scene (docs/tradeoff.md): `DIR/tradeoff.csv`,
//! `DIR/<sensor>.svg`, `DIR/reference.txt` (where the reference came from)
//! and a Markdown summary on standard output.

use super::{check_positive, pool, usage, Failure, Stdout};
use crate::estimator::Strategies;
use crate::output;
use crate::scene::load::{load_texts_band, read_text};
use crate::tradeoff::{self, plot, read_reference, Reference, Subject};
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub(super) struct TradeoffArgs {
    /// Scene file (JSON).
    scene: PathBuf,
    /// Sensor file (JSON).
    #[arg(long)]
    sensors: PathBuf,
    /// A measurement vector (`radsense run -o R.json`) to measure errors
    /// against; without it, a long run of the most efficient configuration.
    #[arg(long)]
    reference: Option<PathBuf>,
    /// Time budget per run in seconds: budgets double while the next run
    /// is predicted to stay within it.
    #[arg(long, default_value_t = 4.0)]
    time: f64,
    /// Estimators to compare, comma-separated (bdpt,path,light).
    #[arg(long, default_value = "bdpt,path,light")]
    estimators: String,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Worker threads.
    #[arg(long)]
    threads: Option<usize>,
    /// Output directory (created if needed).
    #[arg(short, long)]
    output: PathBuf,
    /// No progress lines on standard error.
    #[arg(short, long)]
    quiet: bool,
}

fn parse_estimators(list: &str) -> Result<Vec<Strategies>, Failure> {
    let mut out = Vec::new();
    for name in list.split(',').map(str::trim) {
        let s = Strategies::from_name(name).ok_or_else(|| {
            usage(format!(
                "--estimators: expected a comma-separated list of bdpt, path and light, got {name:?}"
            ))
        })?;
        if !out.contains(&s) {
            out.push(s);
        }
    }
    Ok(out)
}

pub(super) fn cmd_tradeoff(a: TradeoffArgs) -> Result<(), Failure> {
    check_positive("--time", Some(a.time))?;
    let estimators = parse_estimators(&a.estimators)?;
    let reference: Option<Reference> = a.reference.as_deref().map(read_reference).transpose()?;
    let mut scene = crate::scene::load_files(&a.scene, &a.sensors)?;
    for w in &scene.warnings {
        eprintln!("radsense: warning: {w}");
    }
    // A spectral scene: every band loaded once, each configuration run on
    // all of them and measured on the channels (docs/tradeoff.md).
    let mut bands = Vec::new();
    if scene.is_spectral() && scene.bands.len() > 1 {
        let (st, nt) = (read_text(&a.scene)?, read_text(&a.sensors)?);
        let (sn, nn) = (
            a.scene.display().to_string(),
            a.sensors.display().to_string(),
        );
        for b in 1..scene.bands.len() {
            bands.push(load_texts_band(&st, &sn, &nt, &nn, b)?);
        }
    }
    let subject = if scene.is_spectral() {
        bands.insert(0, scene);
        Subject::Bands(&mut bands)
    } else {
        Subject::Grey(&mut scene)
    };
    if let Some(r) = &reference {
        for (gi, g) in subject.first().sensors.iter().enumerate() {
            let name = &g.name;
            if r.group(name, &subject.keys(gi)).is_none() {
                return Err(usage(format!(
                    "{}: no value for every bin (and channel) of sensor {:?}",
                    a.reference
                        .as_deref()
                        .unwrap_or(std::path::Path::new(""))
                        .display(),
                    name
                )));
            }
        }
    }
    std::fs::create_dir_all(&a.output).map_err(|e| Failure {
        code: 1,
        message: format!("{}: cannot create the directory: {e}", a.output.display()),
    })?;
    let pool = pool(a.threads)?;
    let configs = tradeoff::configs(&estimators);
    let quiet = a.quiet;
    let trades = pool.install(|| {
        tradeoff::tradeoff(
            subject,
            &configs,
            a.time,
            reference.as_ref(),
            a.seed,
            &mut |line| {
                if !quiet {
                    eprintln!("{line}");
                }
            },
        )
    });
    let write_err = |p: &std::path::Path, e: std::io::Error| Failure {
        code: 1,
        message: format!("{}: cannot write: {e}", p.display()),
    };
    let csv = a.output.join("tradeoff.csv");
    output::write_atomically_with(&csv, &mut |w| tradeoff::write_csv(w, &trades))
        .map_err(|e| write_err(&csv, e))?;
    for g in &trades {
        let path = a.output.join(format!("{}.svg", plot::file_name(&g.sensor)));
        plot::plot_group(&path, g, &configs).map_err(|message| Failure { code: 1, message })?;
    }
    if reference.is_none() {
        // The reference the runs were measured against, for a rerun.
        let refs = a.output.join("reference.txt");
        let text: String = trades
            .iter()
            .map(|g| format!("{}: {}\n", g.sensor, g.reference))
            .collect();
        std::fs::write(&refs, text).map_err(|e| write_err(&refs, e))?;
    }
    let mut out = Stdout::new();
    out.write(|w| {
        w.write_all(
            format!(
                "# radsense tradeoff: {} + {}\n{}",
                a.scene.display(),
                a.sensors.display(),
                tradeoff::summary(&trades)
            )
            .as_bytes(),
        )
    });
    out.finish()
}

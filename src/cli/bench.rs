//! `radsense bench`: the sensor benchmark, or with `--camera` the camera
//! benchmark (docs/performance.md).

use super::{check_positive, pool, usage, Failure, Stdout};
use clap::Args;

#[derive(Args, Debug)]
pub(super) struct BenchArgs {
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
    /// Measure coverage instead: every analytic case with every estimator,
    /// --replications seeds each; the fraction of 68/95/99 % intervals
    /// that hold the exact value (docs/validation.md, "Coverage").
    #[arg(long)]
    coverage: bool,
    /// Coverage: runs (seeds) per case and estimator.
    #[arg(long, default_value_t = 100)]
    replications: u64,
    /// Coverage: multiply every case's iteration count by this.
    #[arg(long, default_value_t = 0.01)]
    scale: f64,
    /// Coverage: repository root holding scenes/analytic and sensors/analytic.
    #[arg(long, default_value = ".")]
    root: std::path::PathBuf,
    /// Worker threads.
    #[arg(long)]
    threads: Option<usize>,
    /// Run the radiosity benchmark instead: form factors, memory and solves
    /// at 1k to 50k elements (docs/performance.md).
    #[arg(long, conflicts_with = "camera")]
    radiosity: bool,
}

pub(super) fn cmd_bench(a: BenchArgs) -> Result<(), Failure> {
    if a.camera {
        check_positive("--seconds", Some(a.seconds))?;
        if a.resolution == 0 || a.reference_spp == 0 {
            return Err(usage(
                "--resolution and --reference-spp: expected at least 1".into(),
            ));
        }
    }
    if a.coverage {
        check_positive("--scale", Some(a.scale))?;
        if a.replications == 0 {
            return Err(usage("--replications: expected at least 1".into()));
        }
    }
    let pool = pool(a.threads)?;
    let mut out = Stdout::new();
    let open = out.line(&format!(
        "radsense {} bench: {} threads",
        env!("CARGO_PKG_VERSION"),
        pool.current_num_threads()
    ));
    if open {
        let mut line = |l: String| out.line(&l);
        pool.install(|| {
            if a.radiosity {
                crate::radiosity::bench::run(&mut |l| {
                    line(l.to_string());
                })
            } else if a.coverage {
                crate::bench::coverage::coverage(&a.root, a.replications, a.scale, &mut line)
                    .map(|_| ())
            } else if a.camera {
                crate::bench::camera(a.resolution, 128, a.reference_spp, a.seconds, &mut line)
            } else {
                crate::bench::sensors(a.spp, &mut line)
            }
        })?;
    }
    out.finish()
}

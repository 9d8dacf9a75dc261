//! `radsense validate`: every analytic case with every estimator, as a
//! Markdown table (docs/validation.md).

use super::{check_positive, pool, Failure, Stdout};
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub(super) struct ValidateArgs {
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
    /// Instead of checking: measure every case's reference standard errors
    /// with this many independent seeds and print the updated
    /// scenes/analytic/exact.json (a maintenance step after a change of the
    /// estimators' variance; docs/validation.md).
    #[arg(long, value_name = "SEEDS")]
    measure_sigmas: Option<u64>,
    /// With --measure-sigmas: measure only the estimators and heuristics a
    /// case has no reference for yet.
    #[arg(long, requires = "measure_sigmas")]
    only_missing: bool,
    /// Print the radiosity rows instead: the diffuse analytic cases, and
    /// BDPT against radiosity on the Cornell and default rooms
    /// (docs/radiosity.md).
    #[arg(long, conflicts_with = "measure_sigmas")]
    radiosity: bool,
}

pub(super) fn cmd_validate(a: ValidateArgs) -> Result<(), Failure> {
    check_positive("--scale", Some(a.scale))?;
    let pool = pool(a.threads)?;
    if a.radiosity {
        let spp = ((4096.0 * a.scale) as u64).max(2);
        let checks = pool.install(|| crate::radiosity::verify::all(&a.root, a.seed, spp))?;
        let mut out = Stdout::new();
        out.write(|w| w.write_all(crate::radiosity::verify::markdown(&checks).as_bytes()));
        out.finish()?;
        let failed = checks.iter().filter(|c| !c.passes()).count();
        return match failed {
            0 => Ok(()),
            n => Err(Failure {
                code: 1,
                message: format!("{n} of {} radiosity checks failed", checks.len()),
            }),
        };
    }
    if let Some(seeds) = a.measure_sigmas {
        if seeds < 2 {
            return Err(super::usage(
                "--measure-sigmas: expected at least 2 seeds".into(),
            ));
        }
        let (json, lines) = pool.install(|| {
            crate::validate::measure_reference_sigmas(&a.root, seeds, a.only_missing, &mut |case| {
                eprintln!("measuring {case}")
            })
        })?;
        for l in lines {
            eprintln!("{l}");
        }
        let mut out = Stdout::new();
        out.write(|w| w.write_all(json.as_bytes()));
        return out.finish();
    }
    let cases = crate::validate::load_cases(&a.root)?;
    let mut checks = Vec::new();
    for case in &cases {
        for h in crate::validate::HEURISTICS {
            for s in crate::validate::ESTIMATORS {
                checks.extend(pool.install(|| {
                    let seed = crate::validate::seed_for(a.seed, h);
                    crate::validate::run_case_with(&a.root, case, s, h, seed, a.scale)
                })?);
            }
        }
    }
    let mut out = Stdout::new();
    out.write(|w| w.write_all(crate::validate::markdown(&checks).as_bytes()));
    out.finish()?;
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

//! `radsense bench --coverage`: how often the error bars cover the exact
//! value (docs/validation.md, "Coverage"). Every analytic case of
//! `scenes/analytic/exact.json` runs R times per estimator with seeds
//! 1 … R; an interval m̄ ± t·σ covers when it holds the exact value, with t
//! the Student quantile of R′ − 1 degrees of freedom (R′ the filled
//! replicates, docs/theory.md §9) for two-sided 68.27 %, 95 % and 99 %.
//! The fraction covering is reported with its binomial standard error
//! √(p(1 − p)/M) over the M intervals, the count of measurements flagged
//! `unconverged`, and the 95 % coverage of the ones left `ok` (what a user
//! who trusts only `ok` rows gets).

use crate::estimator::Strategies;
use crate::run::Settings;
use crate::scene::InputError;
use crate::validate::Case;
use std::path::Path;

/// Two-sided levels of the intervals, and the standard normal quantiles
/// they correspond to.
pub const LEVELS: [(f64, f64); 3] = [(0.6827, 1.0), (0.95, 1.959_964), (0.99, 2.575_829)];

/// The Student-t quantile with `dof` degrees of freedom at the normal
/// quantile `z` (Cornish–Fisher expansion to 1/ν³; Abramowitz and Stegun
/// 26.7.5: better than 10⁻³ for ν ≥ 5).
pub fn student(z: f64, dof: f64) -> f64 {
    let (z3, z5, z7) = (z.powi(3), z.powi(5), z.powi(7));
    z + (z3 + z) / (4.0 * dof)
        + (5.0 * z5 + 16.0 * z3 + 3.0 * z) / (96.0 * dof * dof)
        + (3.0 * z7 + 19.0 * z5 + 17.0 * z3 - 15.0 * z) / (384.0 * dof.powi(3))
}

/// The coverage of one case under one estimator.
#[derive(Clone, Debug, Default)]
pub struct Coverage {
    /// Case name.
    pub case: String,
    /// Estimator name.
    pub estimator: &'static str,
    /// Iterations per run.
    pub spp: u64,
    /// Runs (seeds).
    pub runs: u64,
    /// Intervals judged: runs × reachable measurements.
    pub intervals: u64,
    /// Intervals covering the exact value, per level of [`LEVELS`].
    pub covered: [u64; 3],
    /// Measurements flagged `unconverged`.
    pub flagged: u64,
    /// 95 % intervals of `ok` measurements, and how many covered.
    pub ok: (u64, u64),
}

impl Coverage {
    /// The fraction covering at level `i` and its binomial standard error.
    pub fn fraction(&self, i: usize) -> (f64, f64) {
        fraction(self.covered[i], self.intervals)
    }

    /// The 95 % coverage of the `ok` measurements.
    pub fn ok_fraction(&self) -> (f64, f64) {
        fraction(self.ok.1, self.ok.0)
    }
}

fn fraction(k: u64, n: u64) -> (f64, f64) {
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let p = k as f64 / n as f64;
    (p, (p * (1.0 - p) / n as f64).sqrt())
}

impl Coverage {
    /// Count the interval of `row` against the exact value `exact`.
    fn add(&mut self, row: &crate::output::Row, exact: f64) {
        let (Some(v), Some(sigma)) = (row.value, row.std_error) else {
            return;
        };
        let dof = row
            .verdict
            .as_ref()
            .map_or(1, |v| v.diagnostics.replicates)
            .saturating_sub(1)
            .max(1) as f64;
        let dev = (v - exact).abs();
        // A zero-variance estimator (the centre of a glass sphere) is
        // exact up to rounding.
        let hit = dev <= 1e-12 * exact.abs();
        self.intervals += 1;
        let mut covers = [false; 3];
        for (i, &(_, z)) in LEVELS.iter().enumerate() {
            covers[i] = hit || dev <= student(z, dof) * sigma;
            self.covered[i] += u64::from(covers[i]);
        }
        if row.flagged() {
            self.flagged += 1;
        } else {
            self.ok.0 += 1;
            self.ok.1 += u64::from(covers[1]);
        }
    }
}

/// Run `case` `runs` times with `strategies` at `scale` times its
/// iterations.
pub fn case_coverage(
    root: &Path,
    case: &Case,
    strategies: Strategies,
    runs: u64,
    scale: f64,
) -> Result<Coverage, InputError> {
    let spp = ((case.spp as f64 * scale) as u64).max(2);
    let mut c = Coverage {
        case: case.name.clone(),
        estimator: strategies.name(),
        spp,
        runs,
        ..Coverage::default()
    };
    for seed in 1..=runs {
        let settings = Settings::fixed(strategies, seed, spp);
        // Spectral cases by band, their rows the channels (as `validate`).
        crate::validate::with_case_rows(root, case, &settings, |rows| {
            for e in case.exact.iter() {
                let Some(row) = crate::validate::row_of(rows, e) else {
                    continue;
                };
                c.add(row, e.value);
            }
        })?;
    }
    Ok(c)
}

/// Every case with every estimator; one Markdown row per (case, estimator)
/// handed to `out`, which returns false to stop (a closed pipe).
pub fn coverage(
    root: &Path,
    runs: u64,
    scale: f64,
    out: &mut dyn FnMut(String) -> bool,
) -> Result<Vec<Coverage>, InputError> {
    let cases = crate::validate::load_cases(root)?;
    let mut all = Vec::new();
    if !out(
        "| case | estimator | iterations | runs | intervals | 68.27 % | 95 % | 99 % | flagged | 95 %, `ok` only |\n|---|---|---|---|---|---|---|---|---|---|"
            .to_string(),
    ) {
        return Ok(all);
    }
    for case in &cases {
        for s in [Strategies::Bdpt, Strategies::Path, Strategies::Light] {
            let c = case_coverage(root, case, s, runs, scale)?;
            let cell = |(p, e): (f64, f64)| {
                if p.is_nan() {
                    "—".to_string()
                } else {
                    format!("{:.3} ± {:.3}", p, e)
                }
            };
            let line = format!(
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                c.case,
                c.estimator,
                c.spp,
                c.runs,
                c.intervals,
                cell(c.fraction(0)),
                cell(c.fraction(1)),
                cell(c.fraction(2)),
                c.flagged,
                cell(c.ok_fraction())
            );
            all.push(c);
            if !out(line) {
                return Ok(all);
            }
        }
    }
    Ok(all)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn student_quantiles_match_the_tables() {
        // t_{0.975}: 2.0395 (31 dof), 2.2281 (10), 2.5706 (5).
        assert!((student(1.959_964, 31.0) - 2.0395).abs() < 1e-3);
        assert!((student(1.959_964, 10.0) - 2.2281).abs() < 2e-3);
        assert!((student(1.959_964, 5.0) - 2.5706).abs() < 2e-2);
        // t_{0.995}, 31 dof: 2.7440.
        assert!((student(2.575_829, 31.0) - 2.7440).abs() < 2e-3);
    }
}

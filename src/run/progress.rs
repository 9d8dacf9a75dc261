//! What the run loop reports after each round ([`super::run_observed`]):
//! the fraction done and the tallies so far, and from them, for
//! `--rel-error`, how many measurements have reached the target, which one
//! is furthest from it, and whether one looks unreachable because its value
//! is consistent with zero (docs/physics.md, "Stopping rules").

use super::tally::{Tally, REPLICATES};
use super::{GroupResult, Stop, MIN_ITERATIONS_FOR_ERROR_RULE};

/// The state of a run after a round.
#[derive(Clone, Copy, Debug)]
pub struct Progress<'a> {
    /// Fraction of the work done, when the stopping rule knows it (`--spp`:
    /// iterations, `--time`: time); `None` for `--rel-error` alone.
    pub fraction: Option<f64>,
    /// Wall time since the start of the run [s].
    pub elapsed: f64,
    /// Every group's results so far, in sensor-file order.
    pub groups: &'a [GroupResult],
    /// Per group: whether it is still running.
    pub active: &'a [bool],
}

/// One measurement and its current estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement {
    /// Group index (sensor-file order).
    pub group: usize,
    /// Bin within the group.
    pub bin: usize,
    /// Current estimate, in the measurement's unit.
    pub value: f64,
    /// Its standard error, in the same unit.
    pub std_error: f64,
}

impl Measurement {
    /// Relative standard error σ/|value| (infinite for a value of 0 with
    /// σ > 0, 0 for 0 ± 0).
    pub fn rel_error(&self) -> f64 {
        if self.std_error == 0.0 {
            0.0
        } else {
            self.std_error / self.value.abs()
        }
    }
}

/// How far the measurements are from the `--rel-error` target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorStatus {
    /// Measurements at the target (σ ≤ E·|value| + A).
    pub at_target: usize,
    /// Measurements of the groups the estimator can reach.
    pub total: usize,
    /// The measurement furthest from its target: the largest
    /// σ / (E·|value| + A); `None` when all are at target.
    pub worst: Option<Measurement>,
    /// The worst of the measurements not at target whose value is within
    /// [`ZERO_Z`] standard errors of zero after [`ZERO_CHECK_ITERATIONS`]
    /// iterations: the relative target may never be met for it.
    pub zero_like: Option<Measurement>,
}

/// |value| ≤ `ZERO_Z` σ counts as consistent with zero.
pub const ZERO_Z: f64 = 2.0;

/// Iterations before a value consistent with zero is reported (four times
/// the error rule's minimum, so that σ itself has settled).
pub const ZERO_CHECK_ITERATIONS: u64 = 4 * MIN_ITERATIONS_FOR_ERROR_RULE;

impl Progress<'_> {
    /// Iterations done: the least over the groups the estimator can reach
    /// (0 if there are none).
    pub fn iterations(&self) -> u64 {
        self.groups
            .iter()
            .filter(|g| g.unreachable.is_none())
            .map(|g| g.tally.n)
            .min()
            .unwrap_or(0)
    }

    /// The state of the `--rel-error` rule of `stop` (the rule of the run
    /// loop: checked once a group has [`MIN_ITERATIONS_FOR_ERROR_RULE`]
    /// iterations in every replicate); `None` without `--rel-error`.
    pub fn error_status(&self, stop: &Stop) -> Option<ErrorStatus> {
        let e = stop.rel_error?;
        let mut s = ErrorStatus {
            at_target: 0,
            total: 0,
            worst: None,
            zero_like: None,
        };
        let (mut worst_ratio, mut zero_ratio) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        for (gi, g) in self.groups.iter().enumerate() {
            if g.unreachable.is_some() {
                continue;
            }
            let t: &Tally = &g.tally;
            s.total += t.bins();
            let checked =
                t.n >= MIN_ITERATIONS_FOR_ERROR_RULE && t.replicates_filled() == REPLICATES;
            for b in 0..t.bins() {
                let m = Measurement {
                    group: gi,
                    bin: b,
                    value: t.mean(b),
                    std_error: t.std_error(b),
                };
                let allowed = e * m.value.abs() + stop.abs_error;
                if checked && m.std_error <= allowed {
                    s.at_target += 1;
                    continue;
                }
                // Not yet checked: every measurement is as far as it can be.
                let ratio = if checked {
                    m.std_error / allowed
                } else {
                    f64::INFINITY
                };
                if s.worst.is_none() || ratio > worst_ratio {
                    worst_ratio = ratio;
                    s.worst = Some(m);
                }
                let zero = t.n >= ZERO_CHECK_ITERATIONS
                    && m.std_error > 0.0
                    && m.value.abs() <= ZERO_Z * m.std_error;
                if zero && (s.zero_like.is_none() || ratio > zero_ratio) {
                    zero_ratio = ratio;
                    s.zero_like = Some(m);
                }
            }
        }
        Some(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tally whose bin b has replicate means `mean_b + spread_b · (±1)`.
    fn group(bins: &[(f64, f64)], n_per: u64) -> GroupResult {
        let mut t = Tally::new(bins.len());
        for r in 0..REPLICATES {
            let sign = if r % 2 == 0 { 1.0 } else { -1.0 };
            let row = t.row_mut(r);
            for (b, &(m, s)) in bins.iter().enumerate() {
                row[b] = (m + sign * s) * n_per as f64;
            }
            t.count(r, n_per);
        }
        let mut g = GroupResult::new(bins.len(), None);
        g.tally = t;
        g
    }

    #[test]
    fn status_counts_targets_and_finds_the_worst_and_the_zero_like() {
        // Bin 0: 1 ± 0.0018 (at 1 %); bin 1: 10 ± 0.90; bin 2: 0.01 ± 0.32.
        let groups = [group(&[(1.0, 0.01), (10.0, 5.0), (0.01, 1.8)], 10)];
        let p = Progress {
            fraction: None,
            elapsed: 1.0,
            groups: &groups,
            active: &[true],
        };
        assert_eq!(p.iterations(), 320);
        let stop = Stop {
            rel_error: Some(0.01),
            ..Stop::default()
        };
        let s = p.error_status(&stop).expect("rel-error");
        assert_eq!((s.at_target, s.total), (1, 3));
        let worst = s.worst.expect("worst");
        assert_eq!(worst.bin, 2);
        assert_eq!(s.zero_like.map(|m| m.bin), Some(2));
        // σ of the mean of R equal replicates at ±s: s·√(R/(R−1))/√R.
        let expect = 1.8 * (REPLICATES as f64 / (REPLICATES as f64 - 1.0)).sqrt()
            / (REPLICATES as f64).sqrt();
        assert!((worst.std_error - expect).abs() < 1e-12 * expect);
        // --abs-error covers it: then bin 1 is the worst, nothing zero-like.
        let stop = Stop {
            rel_error: Some(0.01),
            abs_error: 0.4,
            ..Stop::default()
        };
        let s = p.error_status(&stop).expect("rel-error");
        assert_eq!((s.at_target, s.total), (2, 3));
        assert_eq!(s.worst.map(|m| m.bin), Some(1));
        assert_eq!(s.zero_like, None);
        assert_eq!(p.error_status(&Stop::default()), None);
    }
}

//! Whether a measurement's error bar can be trusted, and why not
//! (docs/physics.md, "Diagnostics"): the verdict on the record of
//! `run/diagnostics.rs` and the replicates of `run/tally.rs`.
//!
//! The standard error comes from the spread of R = 32 replicate means
//! (docs/theory.md §9). It is right when each replicate mean is close to
//! normal, and it cannot see a part of the value that no sample has yet
//! reached. The verdict names these cases:
//!
//! - no iteration contributed at all (0 ± 0 is then no evidence that the
//!   value is 0), or fewer than [`MIN_NONZERO`] did (a sum of a handful of
//!   events is far from normal);
//! - one sample holds more than [`ONE_SAMPLE_SHARE`] of the value and more
//!   than the relative error bar: without it the estimate would move by
//!   more than σ (a heavy tail);
//! - one replicate mean lies more than [`OUTLIER_Z`] standard deviations
//!   of the replicate means from the others (Grubbs' statistic; at most
//!   (R − 1)/√R = 5.48 for R = 32, below 4.5 with probability 1 − 10⁻⁵
//!   for normal replicate means) and holds more than [`OUTLIER_SHARE`] of
//!   the value: a rare large event that the other replicates have not
//!   drawn;
//! - an MIS strategy of a short path holds an estimated share of the value
//!   larger than σ and has contributed nothing, or so rarely that its
//!   share cannot be in σ: the error bar cannot see that share (Veach 1997
//!   §9.2; the record's module documentation);
//! - fewer than [`MIN_REPLICATES`] replicates have samples (`--spp` below
//!   that): σ then has fewer than 7 degrees of freedom.

use super::diagnostics::{strategy_of, Record, SHARE_STRIDE, TOP, TRACKED};
use super::tally::{Column, Tally, REPLICATES};
use serde::Serialize;

pub use super::diagnostics::MIN_NONZERO;

/// The largest single sample's share of the value above which (and above
/// σ/|value|) the value is said to rest on one sample.
pub const ONE_SAMPLE_SHARE: f64 = 0.1;

/// Hill's tail index below which (with the largest sample above
/// [`TAIL_SHARE`] of the value) the samples' variance is taken to be
/// infinite: the central limit theorem does not hold yet, and σ from the
/// replicates is too small.
pub const TAIL_INDEX: f64 = 2.0;

/// The share of the largest sample above which a heavy tail matters.
pub const TAIL_SHARE: f64 = 0.01;

/// Non-zero samples below which the tail is not judged: the [`TOP`]
/// largest of n exponential-tailed samples give α̂ ≈ ln(n/8), below 3 for
/// fewer than 160 (the other rules judge small counts).
pub const TAIL_MIN_SAMPLES: u64 = 200;

/// Grubbs' statistic of the replicate means above which one replicate is
/// an outlier.
pub const OUTLIER_Z: f64 = 4.5;

/// The share of the outlier replicate above which it is reported: three
/// times the fair 1/R (a replicate 4.5 standard deviations out that holds
/// 4 % of the value is a tail of the replicate means, not one event).
pub const OUTLIER_SHARE: f64 = 3.0 / 32.0;

/// Strategies with fewer contributions than this are checked for a share
/// that σ cannot hold.
pub const RARE_CONTRIBUTIONS: u32 = 16;

/// Fewer filled replicates than this: σ has too few degrees of freedom.
pub const MIN_REPLICATES: usize = 8;

/// The numbers behind a verdict (the `diagnostics` of an output row).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Diagnostics {
    /// Iterations whose total for this measurement was non-zero.
    pub nonzero_samples: u64,
    /// The largest iteration total over the sum of all (0 when the sum is 0).
    pub max_sample_share: f64,
    /// The largest replicate sum over the sum of all.
    pub max_replicate_share: f64,
    /// Grubbs' statistic of the replicate means: max |m_r − m̄| / s over
    /// the filled replicates (0 when they all agree).
    pub max_replicate_z: f64,
    /// Hill's estimate of the tail index α of the samples' distribution
    /// from the largest ones (P(X > x) ~ x^−α; the variance is infinite
    /// for α ≤ 2); `null` until enough samples are non-zero.
    pub tail_index: Option<f64>,
    /// Replicates with samples.
    pub replicates: usize,
    /// The estimated share of the value (relative) held by the strategies
    /// of short paths that have not contributed at all.
    pub unsampled_share: f64,
}

/// One reason not to trust an error bar.
#[derive(Clone, Debug, PartialEq)]
pub enum Problem {
    /// No iteration contributed.
    NoSample,
    /// Only this many iterations contributed.
    FewSamples(u64),
    /// One sample holds this share of the value.
    OneSample(f64),
    /// The largest samples fall off with this tail index (below 2).
    HeavyTail(f64, f64),
    /// One replicate holds this share, at this many standard deviations.
    OneReplicate(f64, f64),
    /// Strategy (s, t) holds about this relative share and has made this
    /// few contributions.
    Unsampled(usize, usize, f64, u32),
    /// Only this many replicates have samples.
    FewReplicates(usize),
    /// A point sensor closer to a surface than light tracing's vertices
    /// are apart (`run/near.rs`), in words.
    NearSurface(String),
    /// A reason given from outside the run (`--estimator auto`'s pilots).
    Other(String),
    /// A problem of the band (labelled) that a spectral channel sums
    /// (`output/channels.rs`).
    InBand(String, Box<Problem>),
}

/// The kinds of [`Problem`], in the order summaries list them.
pub const KINDS: [&str; 9] = [
    "no sample contributed",
    "too few samples contributed",
    "the value rests on one sample",
    "heavy tail",
    "one replicate is an outlier (heavy tail)",
    "an MIS strategy holds part of the value and has contributed too rarely",
    "too few replicates",
    "a point sensor next to a surface under light tracing",
    "estimators disagree",
];

impl Problem {
    /// Which of [`KINDS`] it is.
    pub fn kind(&self) -> usize {
        match self {
            Problem::NoSample => 0,
            Problem::FewSamples(_) => 1,
            Problem::OneSample(_) => 2,
            Problem::HeavyTail(..) => 3,
            Problem::OneReplicate(..) => 4,
            Problem::Unsampled(..) => 5,
            Problem::FewReplicates(_) => 6,
            Problem::NearSurface(_) => 7,
            Problem::Other(_) => 8,
            Problem::InBand(_, p) => p.kind(),
        }
    }

    /// The reason in words, for a measurement of `samples` iterations and
    /// `pairs` bins (pairs per iteration).
    pub fn words(&self, samples: u64, bins: u64) -> String {
        match self {
            Problem::InBand(label, p) => format!("band {label}: {}", p.words(samples, bins)),
            Problem::NoSample => format!(
                "no sample contributed in {} iterations: 0 ± 0 is no evidence that the value is 0",
                thousands(samples)
            ),
            Problem::FewSamples(c) => format!(
                "only {} of {} iterations contributed: too few for an error bar",
                thousands(*c),
                thousands(samples)
            ),
            Problem::OneSample(share) => {
                format!("{} of the value rests on one sample", percent(*share))
            }
            Problem::HeavyTail(alpha, share) => format!(
                "heavy tail: the largest samples fall off as x^-{alpha:.1} (the variance is infinite below x^-2) and the largest holds {} of the value",
                percent(*share)
            ),
            Problem::OneReplicate(share, z) => format!(
                "one of the 32 replicates holds {} of the value ({z:.1} standard deviations from the others): a heavy tail",
                percent(*share)
            ),
            Problem::Unsampled(s, t, share, count) => {
                let paths = if bins > 1 {
                    format!(" ({} paths)", thousands(samples.saturating_mul(bins)))
                } else {
                    String::new()
                };
                if *count == 0 {
                    format!(
                        "strategy ({s},{t}) holds about {share:.1e} of the value and has contributed in 0 of {} iterations{paths}",
                        thousands(samples)
                    )
                } else {
                    format!(
                        "strategy ({s},{t}) holds about {share:.1e} of the value and has contributed only {count} times in {} iterations{paths}: too rarely for its share to be in the error bar",
                        thousands(samples)
                    )
                }
            }
            Problem::FewReplicates(r) => format!(
                "only {r} of the 32 replicates have samples: the error bar has {} degrees of freedom",
                r.saturating_sub(1)
            ),
            Problem::NearSurface(s) | Problem::Other(s) => s.clone(),
        }
    }
}

/// A percentage with two significant digits.
fn percent(x: f64) -> String {
    let p = 100.0 * x;
    if p >= 10.0 {
        format!("{p:.0} %")
    } else {
        format!("{p:.1} %")
    }
}

/// An integer with thin groups of three digits: 65 536.
pub fn thousands(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

/// The verdict on one measurement.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Verdict {
    /// The numbers.
    pub diagnostics: Diagnostics,
    /// What is wrong (empty: nothing, status `ok`).
    pub problems: Vec<Problem>,
}

/// Judge bin `bin` of a group from its tally and record.
pub fn judge(t: &Tally, r: &Record, bin: usize) -> Verdict {
    judge_column(t, &t.column(bin), r, bin)
}

/// [`judge`], with the bin's column of sums already gathered.
pub fn judge_column(t: &Tally, col: &Column, r: &Record, bin: usize) -> Verdict {
    let mut d = Diagnostics {
        nonzero_samples: r.totals.nonzero.get(bin).copied().unwrap_or(0),
        replicates: t.replicates_filled(),
        ..Diagnostics::default()
    };
    let mut problems = Vec::new();
    if t.n == 0 {
        return Verdict {
            diagnostics: d,
            problems: vec![Problem::NoSample],
        };
    }
    let total = col.sum();
    let mean = col.mean();
    let sigma = col.std_error();
    if total != 0.0 {
        let top = r.totals.top.get(bin * TOP..(bin + 1) * TOP).unwrap_or(&[]);
        d.max_sample_share = top.first().copied().unwrap_or(0.0) / total.abs();
        d.tail_index = hill(top);
        d.max_replicate_share =
            col.replicates().fold(0.0f64, |m, (x, _)| m.max(x.abs())) / total.abs();
        d.max_replicate_z = replicate_z(col);
    }
    let rel_sigma = if mean != 0.0 { sigma / mean.abs() } else { 0.0 };
    // Strategies that hold a share and have contributed too rarely for it
    // to be in σ. A strategy holding A of the value in λ expected
    // contributions of similar size adds about A/√λ to σ; with c observed,
    // A > σ·max(1, 1.5√c) means c < λ/2.25 (for c ≥ 1; for c = 0 the share
    // is simply missing from σ): P(c < λ/2.25) < 2 % for λ ≥ 12.
    let base = r
        .shares
        .get(bin * SHARE_STRIDE + TRACKED)
        .copied()
        .unwrap_or(0.0);
    let mut worst: Option<(usize, f64, u32)> = None;
    if base != 0.0 && mean != 0.0 {
        for k in 0..TRACKED {
            let i = bin * TRACKED + k;
            let count = r.totals.counts.get(i).copied().unwrap_or(u32::MAX);
            if count >= RARE_CONTRIBUTIONS {
                continue;
            }
            let share = r.shares.get(bin * SHARE_STRIDE + k).copied().unwrap_or(0.0) / base;
            if count == 0 {
                d.unsampled_share += share;
            }
            let bound = sigma * (1.5 * f64::from(count).sqrt()).max(1.0);
            if share * mean.abs() > bound && worst.is_none_or(|(_, w, _)| share > w) {
                worst = Some((k, share, count));
            }
        }
    }
    if d.nonzero_samples == 0 {
        problems.push(Problem::NoSample);
    } else if d.nonzero_samples < MIN_NONZERO {
        problems.push(Problem::FewSamples(d.nonzero_samples));
    }
    if d.max_sample_share > ONE_SAMPLE_SHARE && d.max_sample_share > rel_sigma {
        problems.push(Problem::OneSample(d.max_sample_share));
    }
    if let Some(alpha) = d.tail_index {
        if alpha < TAIL_INDEX
            && d.max_sample_share > TAIL_SHARE
            && d.nonzero_samples >= TAIL_MIN_SAMPLES
        {
            problems.push(Problem::HeavyTail(alpha, d.max_sample_share));
        }
    }
    if d.max_replicate_z > OUTLIER_Z && d.max_replicate_share > OUTLIER_SHARE {
        problems.push(Problem::OneReplicate(
            d.max_replicate_share,
            d.max_replicate_z,
        ));
    }
    if let Some((k, share, count)) = worst {
        let (s, tt) = strategy_of(k);
        problems.push(Problem::Unsampled(s, tt, share, count));
    }
    if d.replicates < MIN_REPLICATES {
        problems.push(Problem::FewReplicates(d.replicates));
    }
    Verdict {
        diagnostics: d,
        problems,
    }
}

/// Hill's (1975) estimator of the tail index from the largest samples
/// x₁ ≥ … ≥ x_k: 1/α̂ = (1/(k − 1)) Σ_{i<k} ln(x_i/x_k). Sampling does
/// not change it: every point of a scrambled Sobol' sequence is uniform,
/// so each sample has the estimator's own distribution.
fn hill(top: &[f64]) -> Option<f64> {
    let k = top.len();
    let last = *top.last()?;
    if k < 3 || last <= 0.0 {
        return None;
    }
    let inv: f64 = top[..k - 1].iter().map(|x| (x / last).ln()).sum::<f64>() / (k - 1) as f64;
    Some(if inv > 0.0 { 1.0 / inv } else { f64::MAX })
}

/// Grubbs' statistic of the replicate means of bin `bin`: the largest
/// |m_r − m̄| over their standard deviation (unweighted, over the filled
/// replicates).
fn replicate_z(col: &Column) -> f64 {
    let mut means = [0.0; REPLICATES];
    let mut k = 0;
    for (s, c) in col.replicates().filter(|&(_, c)| c > 0) {
        means[k] = s / c as f64;
        k += 1;
    }
    let means = &means[..k];
    if k < 3 {
        return 0.0;
    }
    let m = means.iter().sum::<f64>() / k as f64;
    let var = means.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (k - 1) as f64;
    let dev = means.iter().fold(0.0f64, |a, x| a.max((x - m).abs()));
    if var > 0.0 && dev > 0.0 {
        dev / var.sqrt()
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_well() {
        assert_eq!(thousands(65536), "65 536");
        assert_eq!(thousands(999), "999");
        assert_eq!(thousands(1000), "1 000");
        assert_eq!(percent(0.123), "12 %");
        assert_eq!(percent(0.0123), "1.2 %");
        assert_eq!(
            Problem::Unsampled(1, 1, 1.9e-5, 0).words(16384, 4),
            "strategy (1,1) holds about 1.9e-5 of the value and has contributed in 0 of 16 384 iterations (65 536 paths)"
        );
    }
}

//! Per-bin f64 statistics from independent replicates.
//!
//! The iterations of a group are dealt, unit by unit, to R independent
//! replicates (unit u goes to replicate u mod R). Within a replicate the
//! leading dimensions follow one scrambled low-discrepancy sequence, so its
//! iterations are correlated; different replicates use independent
//! scrambles and streams, so their means are independent unbiased
//! estimates. The standard error of the overall mean comes from the spread
//! of the replicate means (the method of independent replications, as for
//! randomised QMC; Owen 2013, ch. 17). It is also exact with light-tracing
//! splats that tie one light path to many bins (docs/theory.md §9), since every splat stays inside its replicate.

/// Number of independent replicates.
pub const REPLICATES: usize = 32;

/// Every replicate, as a [`Tally::held`] mask.
pub const ALL_REPLICATES: u32 = u32::MAX;

/// Sums per replicate and bin.
#[derive(Clone, Debug, Default)]
pub struct Tally {
    /// Total iterations.
    pub n: u64,
    /// Iterations per replicate.
    pub counts: Vec<u64>,
    /// Sum of iteration totals per replicate and bin (replicate-major),
    /// for the replicates of [`Tally::held`] only, in replicate order.
    pub sums: Vec<f64>,
    bins: usize,
    /// Bit r set: the tally holds replicate r's row (all of them, but for
    /// a shard of a run, `--shard`, which keeps only the replicates it
    /// computes; docs/scaling.md).
    held: u32,
}

impl Tally {
    /// An empty tally over `bins` bins.
    pub fn new(bins: usize) -> Self {
        Self::holding(bins, ALL_REPLICATES)
    }

    /// An empty tally over `bins` bins that holds the rows of the
    /// replicates of the mask `held` only (bit r: replicate r).
    pub fn holding(bins: usize, held: u32) -> Self {
        Tally {
            n: 0,
            counts: vec![0; REPLICATES],
            sums: vec![0.0; held.count_ones() as usize * bins],
            bins,
            held,
        }
    }

    /// The replicates whose rows the tally holds (bit r: replicate r).
    pub fn held(&self) -> u32 {
        self.held
    }

    /// The position of replicate `r`'s row among the rows held.
    fn slot(&self, r: usize) -> usize {
        debug_assert!(self.held & (1 << r) != 0, "replicate {r} not held");
        (self.held & ((1u32 << r) - 1)).count_ones() as usize
    }

    /// The per-bin sums of replicate `r` (held), read only.
    pub fn row(&self, r: usize) -> &[f64] {
        let k = self.slot(r);
        &self.sums[k * self.bins..(k + 1) * self.bins]
    }

    /// Count `n` more iterations of replicate `r`, whose sums the run adds
    /// to its row ([`Tally::row_mut`]).
    pub fn count(&mut self, r: usize, n: u64) {
        self.n += n;
        self.counts[r] += n;
    }

    /// The per-bin sums of replicate `r`.
    pub fn row_mut(&mut self, r: usize) -> &mut [f64] {
        let k = self.slot(r);
        &mut self.sums[k * self.bins..(k + 1) * self.bins]
    }

    /// Number of bins.
    pub fn bins(&self) -> usize {
        self.bins
    }

    /// The held rows with their iteration counts, in replicate order.
    fn held_rows(&self) -> impl Iterator<Item = (&[f64], u64)> + Clone + '_ {
        let held = (0..REPLICATES).filter(move |&r| self.held & (1 << r) != 0);
        self.sums
            .chunks(self.bins.max(1))
            .zip(held.map(move |r| self.counts[r]))
    }

    /// Number of replicates that have samples (for a tally that holds
    /// only some rows, `--shard`, the statistics below are those of the
    /// rows held).
    pub fn replicates_filled(&self) -> usize {
        self.counts.iter().filter(|&&c| c > 0).count()
    }

    /// The sums of bin `i`, replicate by replicate, with their counts:
    /// what the statistics of one measurement read, gathered once (the
    /// rows are a bin count apart in memory).
    pub fn column(&self, i: usize) -> Column {
        let mut c = Column {
            sums: [0.0; REPLICATES],
            counts: [0; REPLICATES],
            len: 0,
            n: self.n,
        };
        for (row, count) in self.held_rows() {
            c.sums[c.len] = row[i];
            c.counts[c.len] = count;
            c.len += 1;
        }
        c
    }

    /// Mean of bin `i` over all iterations.
    pub fn mean(&self, i: usize) -> f64 {
        self.column(i).mean()
    }

    /// Standard error of [`Tally::mean`] from the replicate means:
    /// Var = R′/(R′−1) · Σ_r (n_r/n)² (m_r − m̄)² over the R′ filled
    /// replicates (the usual s²/R′ when they are equally filled). 0 with
    /// fewer than two filled replicates.
    pub fn std_error(&self, i: usize) -> f64 {
        self.column(i).std_error()
    }

    /// Standard error of the sum of all bins' means (an image's total),
    /// from the replicates' totals. It keeps the correlations between bins
    /// that taking them as independent would drop: light-tracing splats of
    /// one light path land in several pixels, and the Sobol' points of a
    /// replicate are stratified jointly over its bins.
    pub fn std_error_of_sum(&self) -> f64 {
        let totals = self.held_rows().map(|(row, c)| (row.iter().sum(), c));
        std_error_from(totals, self.n)
    }
}

/// One bin's sums per replicate held ([`Tally::column`]).
#[derive(Clone, Debug)]
pub struct Column {
    sums: [f64; REPLICATES],
    counts: [u64; REPLICATES],
    len: usize,
    n: u64,
}

impl Column {
    /// The held replicates' (sum, iterations), in replicate order.
    pub fn replicates(&self) -> impl Iterator<Item = (f64, u64)> + Clone + '_ {
        self.sums[..self.len]
            .iter()
            .copied()
            .zip(self.counts[..self.len].iter().copied())
    }

    /// The sum over all replicates.
    pub fn sum(&self) -> f64 {
        self.sums[..self.len].iter().sum()
    }

    /// The mean over all iterations ([`Tally::mean`]).
    pub fn mean(&self) -> f64 {
        if self.n == 0 {
            return 0.0;
        }
        self.sum() / self.n as f64
    }

    /// The standard error of the mean ([`Tally::std_error`]).
    pub fn std_error(&self) -> f64 {
        std_error_from(self.replicates(), self.n)
    }
}

/// The standard error of a mean over `n` iterations from each held
/// replicate's (sum, iterations) (the formula of [`Tally::std_error`]).
fn std_error_from(replicates: impl Iterator<Item = (f64, u64)> + Clone, n: u64) -> f64 {
    let rows = || replicates.clone().filter(|&(_, c)| c > 0);
    let filled = rows().count();
    if filled < 2 {
        return 0.0;
    }
    let n = n as f64;
    let m = rows().map(|(s, _)| s).sum::<f64>() / n;
    // The weighted deviations w·d are scaled by the largest before
    // they are squared, so that values up to f64's range give a
    // finite σ (squaring them raw overflows from about 1e154).
    let dev = |s: f64, c: u64| {
        let w = c as f64 / n;
        w * (s / c as f64 - m)
    };
    let scale = rows().map(|(s, c)| dev(s, c).abs()).fold(0.0, f64::max);
    if !(scale > 0.0 && scale.is_finite()) {
        return if scale == 0.0 { 0.0 } else { f64::NAN };
    }
    let f = filled as f64;
    if scale < 1e150 {
        // The squares cannot overflow: the plain sum (the same bits as
        // ever).
        let mut acc = 0.0;
        for (s, c) in rows() {
            let w = c as f64 / n;
            let d = s / c as f64 - m;
            acc += w * w * d * d;
        }
        return (acc * f / (f - 1.0)).sqrt();
    }
    let acc: f64 = rows().map(|(s, c)| (dev(s, c) / scale).powi(2)).sum();
    scale * (acc * f / (f - 1.0)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_replicates_give_the_textbook_error() {
        let mut t = Tally::new(1);
        let means: Vec<f64> = (0..REPLICATES)
            .map(|r| 1.0 + (r as f64 * 0.37).sin())
            .collect();
        for (r, m) in means.iter().enumerate() {
            t.row_mut(r)[0] += m * 10.0;
            t.count(r, 10);
        }
        let mbar = means.iter().sum::<f64>() / REPLICATES as f64;
        let s2 = means.iter().map(|m| (m - mbar).powi(2)).sum::<f64>() / (REPLICATES as f64 - 1.0);
        assert!((t.mean(0) - mbar).abs() < 1e-12);
        assert!((t.std_error(0) - (s2 / REPLICATES as f64).sqrt()).abs() < 1e-12);
    }

    /// The σ of a sum of bins from the replicate rows keeps their
    /// correlation: two bins that always move together have the σ of their
    /// sum twice the σ of one, not √2 times; anti-correlated ones 0.
    #[test]
    fn the_error_of_a_sum_keeps_the_correlation_of_bins() {
        let mut t = Tally::new(2);
        for r in 0..REPLICATES {
            let x = (r as f64 * 0.37).sin();
            t.row_mut(r)[0] += x * 10.0;
            t.row_mut(r)[1] += x * 10.0;
            t.count(r, 10);
        }
        assert!((t.std_error_of_sum() - 2.0 * t.std_error(0)).abs() < 1e-12);
        let mut u = Tally::new(2);
        for r in 0..REPLICATES {
            let x = (r as f64 * 0.37).sin();
            u.row_mut(r)[0] += (1.0 + x) * 10.0;
            u.row_mut(r)[1] += (1.0 - x) * 10.0;
            u.count(r, 10);
        }
        assert!(u.std_error(0) > 0.1 && u.std_error_of_sum() < 1e-12);
    }

    /// Values near f64's range give a finite σ: the deviations are scaled
    /// before they are squared (raw squares overflow from about 1e154).
    #[test]
    fn huge_values_give_a_finite_error() {
        let mut small = Tally::new(1);
        let mut huge = Tally::new(1);
        for r in 0..REPLICATES {
            let v = 1.0 + (r as f64 * 0.37).sin();
            small.row_mut(r)[0] += v;
            small.count(r, 1);
            huge.row_mut(r)[0] += v * 1e300;
            huge.count(r, 1);
        }
        let (a, b) = (small.std_error(0), huge.std_error(0));
        assert!(b.is_finite() && a > 0.0);
        assert!((b / 1e300 - a).abs() <= 1e-12 * a, "{a} vs {b}");
    }
}

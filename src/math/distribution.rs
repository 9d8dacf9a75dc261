//! A discrete distribution for choosing among items by weight (lights by
//! power, triangles by area).

/// Discrete distribution over `n` items proportional to given weights.
#[derive(Clone, Debug)]
pub struct Discrete {
    cdf: Vec<f64>,
    pmf: Vec<f64>,
}

impl Discrete {
    /// From non-negative weights; all-zero or empty weights give `None`.
    ///
    /// The weights are divided by the largest before they are summed, so
    /// that weights near f64::MAX (lights of huge power) do not overflow
    /// the total; a non-finite or negative weight gives `None`.
    pub fn new(weights: &[f64]) -> Option<Self> {
        let max = weights.iter().copied().fold(0.0, f64::max);
        if weights.iter().any(|w| !w.is_finite() || *w < 0.0) || max <= 0.0 {
            return None;
        }
        let raw: f64 = weights.iter().sum();
        let pmf: Vec<f64> = if raw.is_finite() {
            weights.iter().map(|w| w / raw).collect()
        } else {
            let total: f64 = weights.iter().map(|w| w / max).sum();
            weights.iter().map(|w| (w / max) / total).collect()
        };
        let mut acc = 0.0;
        let mut cdf: Vec<f64> = pmf
            .iter()
            .map(|p| {
                acc += p;
                acc
            })
            .collect();
        if let Some(last) = cdf.last_mut() {
            *last = 1.0;
        }
        Some(Discrete { cdf, pmf })
    }

    /// Pick an item with u ∈ [0,1); returns (index, probability, u rescaled
    /// to [0,1) within the chosen item for reuse).
    #[inline]
    pub fn sample(&self, u: f64) -> (usize, f64, f64) {
        let i = self
            .cdf
            .partition_point(|&c| c <= u)
            .min(self.cdf.len() - 1);
        let lo = if i == 0 { 0.0 } else { self.cdf[i - 1] };
        let p = self.pmf[i];
        let ur = if p > 0.0 {
            ((u - lo) / p).clamp(0.0, 1.0 - f64::EPSILON / 2.0)
        } else {
            0.0
        };
        (i, p, ur)
    }

    /// Probability of item `i`.
    #[inline]
    pub fn pmf(&self, i: usize) -> f64 {
        self.pmf[i]
    }

    /// Number of items.
    pub fn len(&self) -> usize {
        self.pmf.len()
    }

    /// Whether there are no items (never true for a constructed value).
    pub fn is_empty(&self) -> bool {
        self.pmf.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn picks_by_weight() {
        let d = Discrete::new(&[1.0, 0.0, 3.0]).expect("weights");
        assert_eq!(d.sample(0.1).0, 0);
        assert_eq!(d.sample(0.3).0, 2);
        assert!((d.pmf(2) - 0.75).abs() < 1e-15);
        assert_eq!(d.pmf(1), 0.0);
        assert!(Discrete::new(&[0.0]).is_none());
        // Weights whose sum overflows f64 still give the right split.
        let d = Discrete::new(&[f64::MAX, f64::MAX / 3.0]).expect("weights");
        assert!((d.pmf(0) - 0.75).abs() < 1e-15 && (d.pmf(1) - 0.25).abs() < 1e-15);
    }
}

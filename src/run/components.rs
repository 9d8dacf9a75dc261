//! The tally of a group in a scene whose bands share paths
//! (`scene/bands.rs`): one set of bins per channel of the group's
//! response, channel-major (bin k·n + i is channel k of sensor bin i).
//! Each contribution lands in every channel with the value
//! Σ_b w_kb r_b · f/p, its band ratios r_b (`estimator/bands.rs`) weighted
//! by the channel's weights, so each channel's replicate means, standard
//! error and diagnostics are those of its own samples: the bands' samples
//! are correlated (one path serves them all), and a channel's error bar
//! comes out right without their covariances.

use super::{trust, GroupResult};
use crate::estimator::Contribution;
use crate::run::diagnostics::{Record, Totals, SHARE_STRIDE, TOP, TRACKED};
use crate::run::tally::Tally;
use crate::scene::Scene;

/// How group contributions spread over the channels of its tally.
#[derive(Clone, Copy)]
pub struct Mix<'a> {
    /// Per channel, its non-zero band weights ([`SensorGroup::mix`]).
    ///
    /// [`SensorGroup::mix`]: crate::sensor::SensorGroup::mix
    weights: &'a [Vec<(u32, f64)>],
    /// The group's sensor bins n.
    bins: u32,
}

impl<'a> Mix<'a> {
    /// Group `group`'s mix, if its scene's bands share paths.
    pub fn of(scene: &'a Scene, group: u32) -> Option<Mix<'a>> {
        let g = &scene.sensors[group as usize];
        (!g.mix.is_empty()).then(|| Mix {
            weights: &g.mix,
            bins: g.bins(),
        })
    }

    /// Hand `f` the contribution `c` of each channel with a non-zero
    /// value, in channel order, in that channel's bin. Out of line: the
    /// grey loop's sink stays small enough to be inlined.
    #[inline(never)]
    pub fn each(&self, c: &Contribution, f: &mut impl FnMut(&Contribution)) {
        for (k, w) in self.weights.iter().enumerate() {
            let r: f64 = w.iter().map(|&(b, w)| w * c.bands[b as usize]).sum();
            let value = c.value * r;
            if value != 0.0 {
                f(&Contribution {
                    bin: k as u32 * self.bins + c.bin,
                    value,
                    ..*c
                });
            }
        }
    }
}

/// Send `c` to `f` as is (a group of one component), or spread over its
/// channels by `mix`.
#[inline]
pub fn spread(mix: Option<&Mix>, c: &Contribution, f: &mut impl FnMut(&Contribution)) {
    match mix {
        None => f(c),
        Some(m) => m.each(c, f),
    }
}

/// Component `k` of `r`, a group result of `bins` bins per component:
/// its tally and record restricted to bins k·bins … (k+1)·bins, numbered
/// from 0, and the flags of those bins (a flag set on sensor bin i for
/// every component, such as a point near a surface, is set on each).
pub fn component(r: &GroupResult, k: usize, bins: usize) -> GroupResult {
    let range = k * bins..(k + 1) * bins;
    let t = &r.tally;
    let mut tally = Tally::holding(bins, t.held());
    tally.n = t.n;
    tally.counts.clone_from(&t.counts);
    let held = t.held().count_ones() as usize;
    let all = t.bins();
    for slot in 0..held {
        tally.sums[slot * bins..(slot + 1) * bins]
            .copy_from_slice(&t.sums[slot * all + range.start..slot * all + range.end]);
    }
    let rec = &r.record;
    let part = |v: &[f64], stride: usize| -> Vec<f64> {
        if v.is_empty() {
            Vec::new()
        } else {
            v[range.start * stride..range.end * stride].to_vec()
        }
    };
    let record = Record {
        totals: Totals {
            nonzero: rec.totals.nonzero[range.clone()].to_vec(),
            top: part(&rec.totals.top, TOP),
            counts: rec.totals.counts[range.start * TRACKED..range.end * TRACKED].to_vec(),
        },
        shares: part(&rec.shares, SHARE_STRIDE),
    };
    let flags: Vec<(u32, trust::Problem)> = r
        .flags
        .iter()
        .filter(|(b, _)| range.contains(&(*b as usize)))
        .map(|(b, p)| (*b - range.start as u32, p.clone()))
        .collect();
    GroupResult {
        tally,
        unreachable: r.unreachable,
        record,
        flags,
    }
}

//! Shards of a fixed-count run and their exact merge (docs/scaling.md,
//! "Shards").
//!
//! The work of `--spp N` is a set of (group, replicate) pairs: replicate r
//! of group g is the units u ≡ r (mod 32) of g, whose sums its row
//! receives in unit order. A shard computes whole pairs, so each row it
//! holds is the row the single run builds, bit for bit, and the merge only
//! puts rows side by side: the same numbers as the single run whatever
//! the number of shards. The record merges exactly too: non-zero and
//! strategy counts add as integers (saturating additions of non-negative
//! numbers, in any order), the largest samples are the largest of the
//! union (a multiset), and the MIS shares come only from the units of
//! one replicate (`diagnostics::share_replicate`), which one shard holds.
//!
//! [`assign`] deals the pairs to M shards, the most expensive first, each
//! to the least loaded shard (the pairs' costs are their pairs traced, a
//! function of the settings only): a partition of the work that does not
//! change the result. With more shards than pairs some shards get nothing.

use super::checkpoint::Header;
use super::diagnostics::Record;
use super::inputs;
use super::plan::unit_iterations;
use super::state::Shard;
use super::state::State;
use super::tally::{Tally, ALL_REPLICATES, REPLICATES};
use super::{GroupResult, Settings};
use crate::estimator::Counters;
use crate::scene::Scene;

/// The iterations of each replicate of a group of `bins` bins under
/// `--spp n` (unit u of `plan::unit_iterations` iterations goes to
/// replicate u mod 32; the last unit may be short).
pub fn replicate_iterations(bins: u32, n: u64) -> [u64; REPLICATES] {
    let per = unit_iterations(bins, Some(n));
    let mut out = [0u64; REPLICATES];
    let units = n.div_ceil(per);
    for (r, slot) in out.iter_mut().enumerate() {
        let r = r as u64;
        if r >= units {
            continue;
        }
        // Units r, r + 32, … below `units`; the last unit of the run holds
        // n − (units − 1)·per iterations.
        let k = (units - 1 - r) / REPLICATES as u64 + 1;
        let last = r + (k - 1) * REPLICATES as u64;
        *slot = if last == units - 1 {
            (k - 1) * per + (n - (units - 1) * per)
        } else {
            k * per
        };
    }
    out
}

/// Per group, the replicates shard `k` of `m` computes (bit r: replicate
/// r), for groups of `bins` bins (`None`: a group the estimator cannot
/// reach, whose replicates cost nothing) under `--spp n`.
pub fn assign(bins: &[Option<u32>], n: u64, k: u32, m: u32) -> Vec<u32> {
    let mut atoms: Vec<(u64, usize, usize)> = Vec::new();
    for (g, b) in bins.iter().enumerate() {
        let its = b.map_or([0; REPLICATES], |b| replicate_iterations(b, n));
        for (r, &i) in its.iter().enumerate() {
            atoms.push((i * u64::from(b.unwrap_or(0)), g, r));
        }
    }
    // The most expensive first; ties in (group, replicate) order.
    atoms.sort_by(|a, b| b.0.cmp(&a.0).then((a.1, a.2).cmp(&(b.1, b.2))));
    let mut load = vec![0u64; m as usize];
    let mut out = vec![0u32; bins.len()];
    for (cost, g, r) in atoms {
        let (s, _) = load
            .iter()
            .enumerate()
            .min_by_key(|&(i, &l)| (l, i))
            .unwrap_or((0, &0));
        load[s] += cost.max(1);
        if s as u32 == k {
            out[g] |= 1 << r;
        }
    }
    out
}

/// Per group of `scene`, the replicates a run computes (bit r: replicate
/// r): every one, or shard `shard`'s share of a `--spp` run ([`assign`]).
pub fn held(scene: &Scene, settings: &Settings, shard: Option<Shard>) -> Vec<u32> {
    match (shard, settings.stop.spp) {
        (Some(s), Some(n)) => {
            let bins: Vec<Option<u32>> = scene
                .sensors
                .iter()
                .map(|g| {
                    super::reach::unreachable(scene, g, &settings.estimator)
                        .is_none()
                        .then_some(g.bins())
                })
                .collect();
            assign(&bins, n, s.index, s.count)
        }
        _ => vec![ALL_REPLICATES; scene.sensors.len()],
    }
}

/// One part to merge: its name (for messages) and its state.
pub struct Part<'a> {
    /// The part's file, as named.
    pub name: &'a str,
    /// Its state.
    pub state: &'a State,
}

/// The single run's state built part by part (a merge holds the result
/// and one part at a time: [`merge_with`]).
pub struct Merger {
    groups: Vec<GroupResult>,
    /// Per group and replicate: the part that held it.
    owner: Vec<[Option<String>; REPLICATES]>,
    counters: Counters,
    paths: u64,
    elapsed: f64,
    round_units: u64,
    first: Option<String>,
}

impl Default for Merger {
    fn default() -> Self {
        Merger {
            groups: Vec::new(),
            owner: Vec::new(),
            counters: Counters::default(),
            paths: 0,
            elapsed: 0.0,
            round_units: REPLICATES as u64,
            first: None,
        }
    }
}

impl Merger {
    /// Add the state of part `name` (complete, of the same run as the
    /// others): its replicates' rows and counts, its record.
    pub fn add(&mut self, name: &str, st: &State) -> Result<(), String> {
        if !st.complete {
            return Err(format!(
                "{name}: the part is incomplete (interrupted): resume it with --resume {name} and merge again"
            ));
        }
        let first = self.first.get_or_insert_with(|| name.to_string()).clone();
        if self.groups.is_empty() {
            for g in &st.groups {
                let bins = g.tally.bins();
                self.groups.push(GroupResult {
                    tally: Tally::new(bins),
                    unreachable: g.unreachable,
                    record: Record::new(bins),
                    flags: Vec::new(),
                });
                self.owner.push(Default::default());
            }
            self.round_units = st.round_units;
        }
        if st.groups.len() != self.groups.len()
            || st
                .groups
                .iter()
                .zip(&self.groups)
                .any(|(a, b)| a.tally.bins() != b.tally.bins())
        {
            return Err(format!("{name}: its sensors differ from {first}'s"));
        }
        for (g, (src, dst)) in st.groups.iter().zip(self.groups.iter_mut()).enumerate() {
            let held = st.held[g];
            for r in (0..REPLICATES).filter(|&r| held & (1 << r) != 0) {
                if let Some(prev) = &self.owner[g][r] {
                    return Err(format!(
                        "{name}: replicate {r} of sensor group {g} is also in {prev} (a part given twice?)"
                    ));
                }
                self.owner[g][r] = Some(name.to_string());
                dst.tally.row_mut(r).copy_from_slice(src.tally.row(r));
                dst.tally.counts[r] = src.tally.counts[r];
            }
            dst.record.totals.merge(&src.record.totals);
            // The one part holding the share replicate has the shares
            // (`State::new`).
            if !src.record.shares.is_empty() {
                dst.record.shares.copy_from_slice(&src.record.shares);
            }
        }
        self.counters.add(&st.counters);
        self.paths += st.paths;
        self.elapsed += st.elapsed_s;
        Ok(())
    }

    /// The single run's state, once every replicate of every group is in.
    pub fn finish(self) -> Result<State, String> {
        if self.first.is_none() {
            return Err("no parts to merge".into());
        }
        for (g, owners) in self.owner.iter().enumerate() {
            if let Some(r) = owners.iter().position(Option::is_none) {
                return Err(format!(
                    "replicate {r} of sensor group {g} is in none of the parts: a part is missing"
                ));
            }
        }
        let mut groups = self.groups;
        for g in &mut groups {
            g.tally.n = g.tally.counts.iter().sum();
        }
        let ngroups = groups.len();
        Ok(State {
            next: groups.iter().map(|g| g.tally.n).collect(),
            active: vec![false; ngroups],
            held: vec![ALL_REPLICATES; ngroups],
            groups,
            round_units: self.round_units,
            round_start: None,
            plan_done: 0,
            counters: self.counters,
            paths: self.paths,
            elapsed_s: self.elapsed,
            complete: true,
            interrupted: false,
        })
    }
}

/// Merge the states of shards that together hold every replicate of every
/// group once, into the state of the single run (each replicate held
/// exactly once, every part complete; the error names the part).
pub fn merge(parts: &[Part]) -> Result<State, String> {
    let mut m = Merger::default();
    for p in parts {
        m.add(p.name, p.state)?;
    }
    m.finish()
}

/// Merge the parts of one sharded run of `scene`, whose headers (name,
/// header) are `headers`, reading part i with `load(i)` when it is its
/// turn: the parts are checked ([`check_parts`]) before any is read
/// whole, and only the result and one part are in memory at a time. The
/// caller has checked that the scene's files are the parts' (their
/// hashes). Returns the settings and the single run's state; the error
/// names the part.
pub fn merge_with(
    headers: &[(String, Header)],
    scene: &Scene,
    load: &mut dyn FnMut(usize) -> Result<super::checkpoint::Loaded, String>,
) -> Result<(Settings, State), String> {
    let refs: Vec<(&str, &Header)> = headers.iter().map(|(n, h)| (n.as_str(), h)).collect();
    let m = check_parts(&refs)?;
    let (name0, h0) = &headers[0];
    let settings = h0
        .settings
        .settings()
        .map_err(|e| format!("{name0}: {e}"))?;
    let mut merger = Merger::default();
    for (i, (name, h)) in headers.iter().enumerate() {
        let l = load(i).map_err(|e| format!("{name}: {e}"))?;
        if l.header != *h {
            return Err(format!("{name}: the file changed while it was merged"));
        }
        let k = h.shard.map_or(0, |s| s[0]);
        let held = held(scene, &settings, Some(Shard { index: k, count: m }));
        let mut st = l.state;
        st.attach(scene, &settings, &held)
            .map_err(|e| format!("{name}: {e}"))?;
        merger.add(name, &st)?;
    }
    Ok((settings, merger.finish()?))
}

/// [`merge_with`] of parts already read (name, state file read back).
pub fn merge_parts(
    parts: Vec<(String, super::checkpoint::Loaded)>,
    scene: &Scene,
) -> Result<(Settings, State), String> {
    let headers: Vec<(String, Header)> = parts
        .iter()
        .map(|(n, l)| (n.clone(), l.header.clone()))
        .collect();
    let mut parts: Vec<Option<super::checkpoint::Loaded>> =
        parts.into_iter().map(|(_, l)| Some(l)).collect();
    merge_with(&headers, scene, &mut |i| {
        parts[i].take().ok_or_else(|| "read twice".to_string())
    })
}

/// Check that `parts` (name, header) are the shards of one run: all
/// partial results, of the same inputs, settings, sensors and shard
/// count M, each shard 0 … M − 1 exactly once. Returns M; the error names
/// the part.
pub fn check_parts(parts: &[(&str, &Header)]) -> Result<u32, String> {
    let Some(&(first, h0)) = parts.first() else {
        return Err("no parts to merge".into());
    };
    let shard_of = |name: &str, h: &Header| -> Result<[u32; 2], String> {
        match (h.kind.as_str(), h.shard) {
            ("partial", Some(s)) => Ok(s),
            _ => Err(format!(
                "{name}: not a shard's partial result (a checkpoint of a whole run?): merge takes the -o files of `run --shard K/M`"
            )),
        }
    };
    let [_, m] = shard_of(first, h0)?;
    let mut seen: Vec<Option<&str>> = vec![None; m as usize];
    for &(name, h) in parts {
        let [k, mk] = shard_of(name, h)?;
        if mk != m {
            return Err(format!(
                "{name}: shard {k} of {mk}, but {first} is a shard of {m}: parts of different splits"
            ));
        }
        if let Some(d) = inputs::difference(&h0.inputs, &h.inputs) {
            return Err(format!("{name}: not of the same run as {first}: {d}"));
        }
        if let Some((opt, a, b)) = h0.settings.difference(&h.settings) {
            return Err(format!(
                "{name}: not of the same run as {first}: {opt} is {b} there, {a} in {first}"
            ));
        }
        let groups = |h: &Header| -> Vec<(String, u64)> {
            h.groups.iter().map(|g| (g.name.clone(), g.bins)).collect()
        };
        if groups(h) != groups(h0) || h.scene != h0.scene || h.sensors != h0.sensors {
            return Err(format!(
                "{name}: not of the same run as {first}: its scene or sensors differ"
            ));
        }
        match seen.get_mut(k as usize) {
            Some(Some(other)) => {
                return Err(format!(
                    "{name}: shard {k} of {m} again (also {other}): each part once"
                ))
            }
            Some(slot) => *slot = Some(name),
            None => return Err(format!("{name}: shard {k} of {m} is out of range")),
        }
    }
    let missing: Vec<String> = seen
        .iter()
        .enumerate()
        .filter(|(_, s)| s.is_none())
        .map(|(k, _)| k.to_string())
        .collect();
    if !missing.is_empty() {
        return Err(format!(
            "shard{} {} of {m} missing: merge needs every part of the run",
            if missing.len() > 1 { "s" } else { "" },
            missing.join(", ")
        ));
    }
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The replicates' iterations add up to N, as `plan_round` deals them.
    #[test]
    fn replicate_iterations_add_up() {
        for (bins, n) in [
            (1u32, 1u64),
            (1, 4096),
            (1, 100_000),
            (240, 1000),
            (4096, 7),
            (1 << 20, 33),
        ] {
            let its = replicate_iterations(bins, n);
            assert_eq!(its.iter().sum::<u64>(), n, "{bins} bins, {n}");
            let per = unit_iterations(bins, Some(n));
            let plan = super::super::plan::plan_round(&[Some(0)], &[per], n, Some(n));
            let mut by = [0u64; REPLICATES];
            for u in plan {
                by[u.replicate()] += u.count;
            }
            assert_eq!(by, its);
        }
    }

    /// Every (group, replicate) goes to exactly one shard.
    #[test]
    fn shards_partition_the_work() {
        let bins = [Some(1u32), Some(4096), None, Some(20)];
        for m in [1u32, 2, 3, 7, 40, 200] {
            let mut seen = vec![0u32; bins.len()];
            for k in 0..m {
                for (s, o) in seen.iter_mut().zip(assign(&bins, 64, k, m)) {
                    assert_eq!(*s & o, 0);
                    *s |= o;
                }
            }
            assert!(seen.iter().all(|&s| s == ALL_REPLICATES), "{m}: {seen:?}");
        }
    }
}

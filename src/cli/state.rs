//! The options of `radsense run` for long runs and scale-out
//! (docs/scaling.md): `--checkpoint FILE [--checkpoint-every S]`,
//! `--resume FILE` and `--shard K/M`, and the state files they read and
//! write (`run/checkpoint.rs`), always through a temporary and a rename.

use super::{usage, Failure};
use crate::output;
use crate::run::checkpoint::{self, Identity};
use crate::run::{Shard, State};
use crate::scene::Scene;
use clap::Args;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Default seconds between checkpoints.
pub const DEFAULT_EVERY_S: f64 = 60.0;

#[derive(Args, Debug, Default)]
pub(super) struct StateArgs {
    /// Write the run's state to FILE every --checkpoint-every seconds, on
    /// SIGINT/SIGTERM and at the end (through a temporary and a rename);
    /// continue it with --resume FILE.
    #[arg(long, value_name = "FILE")]
    pub(super) checkpoint: Option<PathBuf>,
    /// Seconds between checkpoints (default 60).
    #[arg(
        long,
        value_name = "S",
        requires = "checkpoint",
        allow_negative_numbers = true
    )]
    pub(super) checkpoint_every: Option<f64>,
    /// Continue the run whose state FILE holds (a --checkpoint or a shard's
    /// -o): the command line must describe the same run (scene, sensors,
    /// settings), and the scene's files must be unchanged.
    #[arg(long, value_name = "FILE")]
    pub(super) resume: Option<PathBuf>,
    /// Compute only shard K of M (0 ≤ K < M) of a --spp run and write its
    /// partial result (the checkpoint format) to -o; `radsense merge`
    /// combines the parts into the single run's measurement vector.
    #[arg(long, value_name = "K/M")]
    pub(super) shard: Option<String>,
}

/// `K/M` of `--shard`.
pub(super) fn parse_shard(s: &str) -> Result<Shard, Failure> {
    let bad = || {
        usage(format!(
            "--shard: expected K/M with 0 ≤ K < M (shard K of M), got {s:?}"
        ))
    };
    let (k, m) = s.split_once('/').ok_or_else(bad)?;
    let k: u32 = k.trim().parse().map_err(|_| bad())?;
    let m: u32 = m.trim().parse().map_err(|_| bad())?;
    if m == 0 || k >= m {
        return Err(bad());
    }
    Ok(Shard { index: k, count: m })
}

/// Read the state file `path` to go on with the run `id` of `scene`.
pub(super) fn resume(
    path: &Path,
    id: &Identity,
    scene: &Scene,
    held: &[u32],
) -> Result<State, Failure> {
    let shown = path.display();
    let file = std::fs::File::open(path).map_err(|e| {
        usage(format!(
            "{shown}: --resume: cannot read the checkpoint: {e}"
        ))
    })?;
    let mut r = std::io::BufReader::new(file);
    let loaded = checkpoint::read(&mut r).map_err(|e| usage(format!("{shown}: --resume: {e}")))?;
    let groups: Vec<(&str, u64)> = scene
        .sensors
        .iter()
        .map(|g| (g.name.as_str(), g.tally_bins() as u64))
        .collect();
    if let Some(d) = checkpoint::mismatch(&loaded.header, id, &groups) {
        return Err(usage(format!(
            "{shown}: --resume: not this run's checkpoint: {d} (resume with the command line of the run that wrote it, on the same files)"
        )));
    }
    let mut state = loaded.state;
    state
        .attach(scene, &id.settings, held)
        .map_err(|e| usage(format!("{shown}: --resume: {e}")))?;
    state.interrupted = false;
    Ok(state)
}

/// Writes the state file of a run: every `every` and when asked.
pub(super) struct Writer<'a> {
    pub(super) path: &'a Path,
    pub(super) every: Duration,
    pub(super) last: Instant,
    pub(super) id: &'a Identity,
    pub(super) names: Vec<&'a str>,
    /// A periodic write that failed, said once.
    pub(super) warned: bool,
}

impl<'a> Writer<'a> {
    /// A writer of `path` every `every`, from now on.
    pub(super) fn new(
        path: &'a Path,
        every: Duration,
        id: &'a Identity,
        names: Vec<&'a str>,
    ) -> Self {
        Writer {
            path,
            every,
            last: Instant::now(),
            id,
            names,
            warned: false,
        }
    }

    /// Write `state` now.
    pub(super) fn write(&self, state: &State) -> Result<(), Failure> {
        output::write_atomically_with(self.path, &mut |w| {
            checkpoint::write(w, self.id, &self.names, state)
        })
        .map_err(|e| Failure {
            code: 1,
            message: format!("{}: cannot write the checkpoint: {e}", self.path.display()),
        })
    }

    /// Write `state` if the last write is `every` ago; a failure is a
    /// warning (the run goes on, and the last checkpoint stays in place).
    pub(super) fn maybe(&mut self, state: &State) {
        if self.last.elapsed() < self.every {
            return;
        }
        self.last = Instant::now();
        if let Err(f) = self.write(state) {
            if !self.warned {
                self.warned = true;
                eprintln!("radsense: warning: {} (the run goes on)", f.message);
            }
        }
    }
}

/// The `--checkpoint-every` interval, checked.
pub(super) fn every(a: &StateArgs) -> Result<Duration, Failure> {
    let s = a.checkpoint_every.unwrap_or(DEFAULT_EVERY_S);
    if !(s.is_finite() && s >= 0.0) {
        return Err(usage(format!(
            "--checkpoint-every: expected a number of seconds ≥ 0, got {s}"
        )));
    }
    Ok(Duration::from_secs_f64(s.min(1e9)))
}

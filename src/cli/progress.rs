//! What `radsense run` shows while it runs (docs/formats.md, "Command
//! line"): a progress bar on a terminal, in iterations for `--spp`, in
//! seconds for `--time`, and for `--rel-error` the measurements at the
//! target with the worst one's name and current relative error; and, once,
//! a note when a measurement's relative target looks unreachable because
//! its value is consistent with zero.

use crate::run::progress::{ErrorStatus, Measurement, ZERO_Z};
use crate::run::{self, Progress, RunResult, Settings, State, Stop};
use crate::scene::Scene;

/// `sensor[bin]`.
fn name(scene: &Scene, m: &Measurement) -> String {
    format!("{}[{}]", scene.sensors[m.group].name, m.bin)
}

/// The bar's message for the `--rel-error` rule.
pub(super) fn error_message(scene: &Scene, stop: &Stop, s: &ErrorStatus) -> String {
    let target = stop.rel_error.unwrap_or(0.0);
    match &s.worst {
        None => format!("all at σ/value ≤ {target:.1e}"),
        Some(m) if m.value == 0.0 && m.std_error == 0.0 => {
            format!("worst {}: no sample yet", name(scene, m))
        }
        Some(m) => format!(
            "worst {}: σ/value {:.2e} (target {target:.1e})",
            name(scene, m),
            m.rel_error()
        ),
    }
}

/// The note for a measurement whose value is consistent with zero under
/// `--rel-error`, with an `--abs-error` to suggest: the target times the
/// largest |value| of its group.
pub(super) fn zero_note(scene: &Scene, p: &Progress, stop: &Stop, m: &Measurement) -> String {
    let e = stop.rel_error.unwrap_or(0.0);
    let t = &p.groups[m.group].tally;
    let largest = (0..t.bins()).map(|b| t.mean(b).abs()).fold(0.0, f64::max);
    let unit = scene.sensors[m.group].unit.symbol();
    let suggest = if largest > 0.0 {
        format!(
            " (e.g. --abs-error {:.1e}: {e} × the largest value of {:?})",
            e * largest,
            scene.sensors[m.group].name
        )
    } else {
        String::new()
    };
    format!(
        "--rel-error {e} looks unreachable for {}: its value {:.3e} ± {:.1e} {unit} is consistent with zero (within {ZERO_Z}σ), so its relative error may never reach {e}; add --abs-error A to accept σ ≤ A{suggest}, or cap the run with --time",
        name(scene, m),
        m.value,
        m.std_error
    )
}

/// Runs with a progress bar on standard error when `bar` is true, and
/// notes (unless `quiet`) on standard error. With `auto`, every group
/// runs under the estimator its pilots chose (`run::auto`; the scene's
/// groups are swapped in turn), and the bar shows the fraction done.
pub(super) fn run_with_progress(
    scene: &mut Scene,
    settings: &Settings,
    bar: bool,
    quiet: bool,
    auto: bool,
) -> RunResult {
    if auto {
        return run_auto_with_progress(scene, settings, bar);
    }
    let state = run_state_with_progress(
        scene,
        settings,
        bar,
        quiet,
        State::fresh(scene, settings),
        &mut |_| {},
    );
    run::finish(scene, settings, state)
}

/// [`run_with_progress`] of one estimator from `state` (a fresh one, a
/// checkpoint's, a shard's), with `boundary` called between units of work
/// (checkpoints); the state at the end.
pub(super) fn run_state_with_progress(
    scene: &Scene,
    settings: &Settings,
    bar: bool,
    quiet: bool,
    state: State,
    boundary: &mut dyn FnMut(&State),
) -> State {
    let stop = settings.stop;
    let bar = bar.then(|| {
        let (len, template) = match (stop.spp, stop.rel_error, stop.time) {
            (Some(n), _, _) => (n, "{bar:40} {pos}/{len} iterations {elapsed_precise} {msg}"),
            (None, Some(_), _) => (1, "{bar:40} {pos}/{len} at target {elapsed_precise} {msg}"),
            (None, None, Some(t)) => ((t * 10.0).ceil() as u64, "{bar:40} {msg}"),
            (None, None, None) => (1, "{bar:40} {elapsed_precise} {msg}"),
        };
        let b = indicatif::ProgressBar::new(len.max(1));
        b.set_style(
            indicatif::ProgressStyle::with_template(template)
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let mut said_zero = false;
    let result = run::run_state(
        scene,
        settings,
        state,
        &mut |p| {
            let status = p.error_status(&stop);
            if let Some(b) = &bar {
                match (stop.spp, &status, stop.time) {
                    (Some(n), _, _) => {
                        b.set_position((p.fraction.unwrap_or(0.0) * n as f64).round() as u64)
                    }
                    (None, Some(s), t) => {
                        b.set_length(s.total.max(1) as u64);
                        b.set_position(s.at_target as u64);
                        let time = t.map_or(String::new(), |t| format!(", {:.1}/{t} s", p.elapsed));
                        b.set_message(format!("{}{time}", error_message(scene, &stop, s)));
                    }
                    (None, None, Some(t)) => {
                        b.set_position((p.elapsed * 10.0) as u64);
                        b.set_message(format!(
                            "{:.1}/{t} s, {} iterations",
                            p.elapsed,
                            p.iterations()
                        ));
                    }
                    (None, None, None) => {}
                }
            }
            if let Some(m) = status.as_ref().and_then(|s| s.zero_like) {
                if !said_zero && !quiet {
                    said_zero = true;
                    let note = format!("radsense: note: {}", zero_note(scene, p, &stop, &m));
                    match &bar {
                        Some(b) => b.println(note),
                        None => eprintln!("{note}"),
                    }
                }
            }
        },
        boundary,
    );
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    result
}

/// [`run_with_progress`] under `--estimator auto`: the bar in thousandths
/// of the work, when the stopping rule knows the fraction.
fn run_auto_with_progress(scene: &mut Scene, settings: &Settings, bar: bool) -> RunResult {
    with_auto_bar(bar, |show| run::auto::run_auto(scene, settings, show))
}

/// Run `f` (`--estimator auto`, or a spectral band of it) under a progress
/// bar of the fraction it reports.
pub(super) fn with_auto_bar(
    bar: bool,
    f: impl FnOnce(&mut dyn FnMut(Option<f64>, f64)) -> RunResult,
) -> RunResult {
    let bar = bar.then(|| {
        let b = indicatif::ProgressBar::new(1000);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {percent:>3}% {elapsed_precise} {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let result = f(&mut |frac: Option<f64>, elapsed: f64| {
        if let Some(b) = &bar {
            match frac {
                Some(f) => b.set_position((f * 1000.0) as u64),
                None => b.set_message(format!("{elapsed:.1} s")),
            }
        }
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    result
}

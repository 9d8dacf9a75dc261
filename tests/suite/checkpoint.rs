//! Checkpoints and interruption (docs/scaling.md): a run resumed from any
//! unit boundary gives the bytes of the run that never stopped (apart
//! from `time_s` and `rays`), a state file survives its round trip bit for
//! bit and is refused when damaged, and SIGINT/SIGTERM leave a valid
//! result marked `interrupted`, a checkpoint that resumes, and no
//! temporary.

use crate::support::run::{command, fresh_dir, temporaries, text};
use radsense::output::{rows, write_json, Sources};
use radsense::run::checkpoint::{self, Identity};
use radsense::run::{finish, run_state, Settings, State, Stop};
use radsense::scene::{load_texts, Scene};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn file(rel: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)).expect("file")
}

fn default_scene() -> Scene {
    load_texts(
        &file("scenes/default.json"),
        "scenes/default.json",
        &file("sensors/default.json"),
        "sensors/default.json",
    )
    .expect("loads")
}

fn identity(settings: &Settings) -> Identity {
    Identity {
        scene: "scenes/default.json".into(),
        sensors: "sensors/default.json".into(),
        inputs: Vec::new(),
        settings: *settings,
        shard: None,
    }
}

/// The JSON measurement vector of a finished state, without the lines of
/// `time_s` and `rays` (the two fields a resumed run may change).
pub fn json_of(scene: &Scene, settings: &Settings, state: State) -> String {
    let result = finish(scene, settings, state);
    let rows = rows(scene, &result);
    let mut out = Vec::new();
    let src = Sources {
        scene: "s",
        sensors: "n",
    };
    write_json(&mut out, &src, settings, &result, &rows).expect("json");
    without_timing(&String::from_utf8(out).expect("utf-8"))
}

/// A measurement vector without its `time_s` and `rays` lines.
pub fn without_timing(json: &str) -> String {
    json.lines()
        .filter(|l| {
            !l.trim_start().starts_with("\"time_s\"") && !l.trim_start().starts_with("\"rays\"")
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Runs `settings` on the default scene, keeping the state file of every
/// unit boundary; then resumes from each of them (through the file's
/// bytes) and compares the outputs with the run that never stopped.
fn resume_from_every_boundary(settings: Settings) -> usize {
    let scene = default_scene();
    let id = identity(&settings);
    let names: Vec<&str> = scene.sensors.iter().map(|g| g.name.as_str()).collect();
    let mut files: Vec<Vec<u8>> = Vec::new();
    let end = run_state(
        &scene,
        &settings,
        State::fresh(&scene, &settings),
        &mut |_| {},
        &mut |st| {
            let mut bytes = Vec::new();
            checkpoint::write(&mut bytes, &id, &names, st).expect("write");
            files.push(bytes);
        },
    );
    assert!(end.complete && !end.interrupted);
    let reference = json_of(&scene, &settings, end);
    assert!(files.len() >= 4, "only {} boundaries", files.len());
    let mut mid_round = 0;
    for (k, bytes) in files.iter().enumerate() {
        let loaded = checkpoint::read(&mut &bytes[..]).expect("reads back");
        // The round trip is exact: written again, the same bytes.
        let mut again = Vec::new();
        checkpoint::write(&mut again, &id, &names, &loaded.state).expect("write");
        assert_eq!(
            &again, bytes,
            "boundary {k}: the state file does not round-trip"
        );
        let mut st = loaded.state;
        let held = st.held.clone();
        st.attach(&scene, &settings, &held).expect("attach");
        if st.round_start.is_some() && st.plan_done > 0 {
            mid_round += 1;
        }
        let resumed = run_state(&scene, &settings, st, &mut |_| {}, &mut |_| {});
        assert_eq!(
            json_of(&scene, &settings, resumed),
            reference,
            "resumed from boundary {k} of {}",
            files.len()
        );
    }
    mid_round
}

/// `--spp` with an odd end (a short last unit), resumed from every unit
/// boundary, mid-round ones included (a time budget that never ends
/// makes the loop stop-able between small batches of units).
#[test]
fn a_fixed_count_run_resumed_anywhere_is_bit_identical() {
    let mut s = Settings::fixed(radsense::estimator::Strategies::Bdpt, 7, 8001);
    s.stop.time = Some(1e6);
    // One thread: batches of 16 units, so boundaries inside rounds.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    let mid = pool.install(|| resume_from_every_boundary(s));
    assert!(mid > 0, "no boundary inside a round was tested");
}

/// `--rel-error`, whose stopping rule is checked between rounds: resumed
/// from any boundary, the run checks at the same counts and stops at the
/// same one.
#[test]
fn an_error_target_run_resumed_anywhere_is_bit_identical() {
    let mut s = Settings::fixed(radsense::estimator::Strategies::Bdpt, 3, 1);
    s.stop = Stop {
        spp: None,
        time: Some(1e6),
        rel_error: Some(0.004),
        abs_error: 0.0,
    };
    resume_from_every_boundary(s);
}

/// A damaged state file is refused with the reason: truncated, a flipped
/// bit, bytes added, not a state file at all.
#[test]
fn damaged_state_files_are_refused() {
    let scene = default_scene();
    let s = Settings::fixed(radsense::estimator::Strategies::Path, 1, 64);
    let st = run_state(
        &scene,
        &s,
        State::fresh(&scene, &s),
        &mut |_| {},
        &mut |_| {},
    );
    let names: Vec<&str> = scene.sensors.iter().map(|g| g.name.as_str()).collect();
    let mut bytes = Vec::new();
    checkpoint::write(&mut bytes, &identity(&s), &names, &st).expect("write");
    assert!(checkpoint::read(&mut &bytes[..]).is_ok());
    let err = |b: &[u8]| checkpoint::read(&mut &b[..]).err().unwrap_or_default();
    assert!(err(&bytes[..bytes.len() - 3]).contains("truncated"));
    assert!(err(&bytes[..bytes.len() / 2]).contains("truncated"));
    let mut flipped = bytes.clone();
    let k = flipped.len() - 20;
    flipped[k] ^= 1;
    assert!(err(&flipped).contains("damaged"), "{}", err(&flipped));
    let mut longer = bytes.clone();
    longer.push(0);
    assert!(err(&longer).contains("after its end"));
    assert!(err(b"{\"radsense\": \"0.1.0\"}").contains("not a radsense"));
}

/// The default scene's command line with `extra` options.
fn default_run(extra: &[&str]) -> std::process::Command {
    let mut args = vec![
        "run",
        "scenes/default.json",
        "--sensors",
        "sensors/default.json",
        "-q",
    ];
    args.extend_from_slice(extra);
    command(&args)
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8")
}

/// Waits until `path` exists (the run's first checkpoint).
fn wait_for(path: &Path, child: &mut std::process::Child) {
    let t0 = Instant::now();
    while !path.exists() {
        assert!(
            child.try_wait().expect("wait").is_none(),
            "the run ended before its first checkpoint"
        );
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "no checkpoint after 60 s"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn kill(sig: &str, child: &std::process::Child) {
    let ok = std::process::Command::new("kill")
        .args([sig, &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(ok.success());
}

/// SIGINT and SIGTERM: the run finishes its unit, writes the measurement
/// vector of what is done (real sample counts, `"interrupted": true`) and
/// the checkpoint, and exits with 130 or 143; the same command with
/// `--resume` then gives the bytes of the run that was never stopped.
#[test]
fn a_signal_leaves_a_valid_result_and_a_checkpoint_that_resumes_exactly() {
    let dir = fresh_dir("ckpt-sig");
    let full = dir.join("full.json");
    let spp = "20000";
    let o = default_run(&["--spp", spp, "-o", s(&full)])
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", text(&o.stderr));
    let reference = without_timing(&std::fs::read_to_string(&full).expect("full"));
    for (sig, code) in [("-INT", 130), ("-TERM", 143)] {
        let (out, ckpt) = (dir.join("part.json"), dir.join("run.ckpt"));
        let _ = std::fs::remove_file(&ckpt);
        let common = ["--spp", spp, "-o", s(&out), "--checkpoint", s(&ckpt)];
        let mut args = common.to_vec();
        args.extend(["--checkpoint-every", "0"]);
        let mut child = default_run(&args)
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("spawns");
        wait_for(&ckpt, &mut child);
        kill(sig, &child);
        let o = child.wait_with_output().expect("wait");
        assert_eq!(o.status.code(), Some(code), "{sig}: {}", text(&o.stderr));
        assert!(text(&o.stderr).contains("--resume"), "{}", text(&o.stderr));
        let partial: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&out).expect("output")).expect("json");
        assert_eq!(partial["interrupted"], true);
        let samples: Vec<u64> = partial["measurements"]
            .as_array()
            .expect("rows")
            .iter()
            .map(|m| m["samples"].as_u64().expect("samples"))
            .collect();
        assert!(samples.iter().all(|&n| n >= 1), "{samples:?}");
        assert!(samples.iter().any(|&n| n < 20000), "{samples:?}");
        assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
        // Resumed: the run that never stopped, byte for byte.
        let mut args = common.to_vec();
        args.extend(["--resume", s(&ckpt)]);
        let o = default_run(&args).output().expect("runs");
        assert!(o.status.success(), "{}", text(&o.stderr));
        let resumed = std::fs::read_to_string(&out).expect("resumed");
        assert!(!resumed.contains("interrupted"));
        assert_eq!(without_timing(&resumed), reference, "{sig}");
        assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
    }
}

/// A second signal ends the run at once; the last checkpoint in place is
/// whole and resumes to the uninterrupted bytes; no temporary is left.
#[test]
fn a_second_signal_exits_at_once_and_keeps_the_last_checkpoint() {
    let dir = fresh_dir("ckpt-twice");
    let (full, out, ckpt) = (
        dir.join("full.json"),
        dir.join("o.json"),
        dir.join("c.ckpt"),
    );
    let spp = "20000";
    let o = default_run(&["--spp", spp, "-o", s(&full)])
        .output()
        .expect("runs");
    assert!(o.status.success());
    let common = ["--spp", spp, "-o", s(&out), "--checkpoint", s(&ckpt)];
    let mut args = common.to_vec();
    args.extend(["--checkpoint-every", "0"]);
    let mut child = default_run(&args).spawn().expect("spawns");
    wait_for(&ckpt, &mut child);
    kill("-INT", &child);
    kill("-INT", &child);
    let status = child.wait().expect("wait");
    assert!(!status.success());
    assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
    let mut args = common.to_vec();
    args.extend(["--resume", s(&ckpt)]);
    let o = default_run(&args).output().expect("runs");
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(
        without_timing(&std::fs::read_to_string(&out).expect("out")),
        without_timing(&std::fs::read_to_string(&full).expect("full"))
    );
}

/// An interrupted CSV says so in a last column; the table in a note.
#[test]
fn an_interrupted_csv_and_table_say_so() {
    let dir = fresh_dir("ckpt-csv");
    for (format, mark) in [("csv", ",interrupted"), ("table", "note: interrupted")] {
        let ckpt = dir.join(format!("{format}.ckpt"));
        let out = dir.join(format!("o.{format}"));
        let mut child = default_run(&[
            "--spp",
            "20000",
            "--format",
            format,
            "-o",
            s(&out),
            "--checkpoint",
            s(&ckpt),
            "--checkpoint-every",
            "0",
        ])
        .spawn()
        .expect("spawns");
        wait_for(&ckpt, &mut child);
        kill("-INT", &child);
        assert_eq!(child.wait().expect("wait").code(), Some(130));
        let got = std::fs::read_to_string(&out).expect("out");
        assert!(
            got.lines().next().is_some_and(|l| l.contains(mark)) || got.contains(mark),
            "{got}"
        );
    }
}

/// Resuming against changed input files, other settings or a file that
/// is not a checkpoint is refused (exit 2) with a message that names the
/// file or the option; a complete checkpoint resumes to the same output
/// without work.
#[test]
fn a_resume_of_another_run_is_refused() {
    let dir = fresh_dir("ckpt-refuse");
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let (scene, sensors) = (dir.join("scene.json"), dir.join("sensors.json"));
    std::fs::copy(root.join("scenes/default.json"), &scene).expect("copy");
    std::fs::copy(root.join("sensors/default.json"), &sensors).expect("copy");
    let (out, ckpt) = (dir.join("o.json"), dir.join("c.ckpt"));
    let run = |extra: &[&str]| {
        let mut args = vec![
            "run",
            s(&scene),
            "--sensors",
            s(&sensors),
            "-q",
            "--spp",
            "64",
            "-o",
            s(&out),
        ];
        args.extend_from_slice(extra);
        command(&args).output().expect("runs")
    };
    let o = run(&["--checkpoint", s(&ckpt)]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let first = std::fs::read_to_string(&out).expect("out");
    // Complete: resumed, the same output.
    let o = run(&["--resume", s(&ckpt)]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(
        without_timing(&std::fs::read_to_string(&out).expect("out")),
        without_timing(&first)
    );
    let refused = |o: std::process::Output, needle: &str| {
        let e = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{e}");
        assert!(
            e.contains(needle) && e.contains("c.ckpt"),
            "{needle:?} not in {e}"
        );
        assert_eq!(e.lines().count(), 1, "{e}");
    };
    let mut args = vec!["--resume", s(&ckpt), "--seed", "2"];
    refused(run(&args), "--seed");
    args.truncate(2);
    args.extend(["--estimator", "path"]);
    refused(run(&args), "--estimator");
    // A changed scene file (one byte more: the same scene, other bytes):
    // named.
    let text_now = std::fs::read_to_string(&scene).expect("scene");
    std::fs::write(&scene, format!("{text_now} ")).expect("write");
    refused(run(&["--resume", s(&ckpt)]), "scene.json has changed");
    std::fs::write(&scene, text_now).expect("write");
    // Not a checkpoint; a truncated one.
    let bytes = std::fs::read(&ckpt).expect("ckpt");
    std::fs::write(&ckpt, &bytes[..bytes.len() / 2]).expect("cut");
    refused(run(&["--resume", s(&ckpt)]), "truncated");
    std::fs::write(&ckpt, b"{}").expect("json");
    refused(run(&["--resume", s(&ckpt)]), "not a radsense");
    std::fs::remove_file(&ckpt).expect("rm");
    refused(run(&["--resume", s(&ckpt)]), "cannot read");
    // Auto and radiosity have no state to save.
    let o = run(&["--estimator", "auto", "--checkpoint", s(&ckpt)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("--estimator auto"),
        "{}",
        text(&o.stderr)
    );
    assert!(temporaries(&dir).is_empty());
}

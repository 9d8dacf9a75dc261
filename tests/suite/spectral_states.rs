//! A run whose bands share paths is one run (docs/physics.md, "Spectra"):
//! it checkpoints, resumes and shards as a grey run does, and its merged
//! or resumed channels are the single run's, byte for byte (apart from
//! the timing); one run per band still refuses state files, and says why.

use crate::checkpoint::without_timing;
use crate::support::run::{command, fresh_dir, temporaries, text};
use std::path::Path;
use std::process::Output;
use std::time::{Duration, Instant};

const SCENE: &str = "scenes/spectral_room.json";
const SENSORS: &str = "sensors/spectral_room.json";

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8")
}

/// `run` of the spectral room, quiet, with `extra`.
fn room(extra: &[&str]) -> std::process::Command {
    let mut args = vec!["run", SCENE, "--sensors", SENSORS, "-q"];
    args.extend_from_slice(extra);
    command(&args)
}

fn ok(o: Output) -> Output {
    assert!(o.status.success(), "{}", text(&o.stderr));
    o
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).expect("readable")
}

/// Three shards of the eight-band room merge to the single run's channels.
#[test]
fn shared_bands_shard_and_merge_to_the_single_run() {
    let dir = fresh_dir("spectral-shards");
    let single = dir.join("single.json");
    ok(room(&["--spp", "96", "-o", s(&single)])
        .output()
        .expect("runs"));
    let reference = without_timing(&read(&single));
    assert!(reference.contains("paths every band shares"));
    assert!(reference.contains("\"channel\": \"V\""));
    let parts: Vec<_> = (0..3)
        .map(|k| {
            let part = dir.join(format!("p{k}.rsp"));
            let spec = format!("{k}/3");
            ok(room(&["--spp", "96", "--shard", &spec, "-o", s(&part)])
                .output()
                .expect("runs"));
            part
        })
        .collect();
    let merged = dir.join("merged.json");
    let mut args = vec!["merge"];
    args.extend(parts.iter().map(|p| s(p)));
    args.extend(["-q", "-o", s(&merged)]);
    ok(command(&args).output().expect("merges"));
    assert_eq!(without_timing(&read(&merged)), reference);
    assert!(temporaries(&dir).is_empty());
}

/// SIGINT stops the run at a unit: its rows say `interrupted`, and the
/// same command with `--resume` gives the bytes of the run never stopped.
#[test]
fn shared_bands_checkpoint_and_resume_exactly() {
    let dir = fresh_dir("spectral-ckpt");
    let full = dir.join("full.json");
    let spp = "60000";
    ok(room(&["--spp", spp, "-o", s(&full)])
        .output()
        .expect("runs"));
    let reference = without_timing(&read(&full));
    let (out, ckpt) = (dir.join("part.json"), dir.join("run.ckpt"));
    let common = ["--spp", spp, "-o", s(&out), "--checkpoint", s(&ckpt)];
    let mut args = common.to_vec();
    args.extend(["--checkpoint-every", "0"]);
    let mut child = room(&args)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawns");
    let t0 = Instant::now();
    while !ckpt.exists() {
        assert!(
            child.try_wait().expect("wait").is_none(),
            "the run ended before its first checkpoint"
        );
        assert!(t0.elapsed() < Duration::from_secs(60), "no checkpoint");
        std::thread::sleep(Duration::from_millis(5));
    }
    let killed = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(killed.success());
    let o = child.wait_with_output().expect("wait");
    assert_eq!(o.status.code(), Some(130), "{}", text(&o.stderr));
    let partial: serde_json::Value = serde_json::from_str(&read(&out)).expect("json");
    assert_eq!(partial["interrupted"], true);
    let mut args = common.to_vec();
    args.extend(["--resume", s(&ckpt)]);
    ok(room(&args).output().expect("runs"));
    let resumed = read(&out);
    assert!(!resumed.contains("\"interrupted\": true"));
    assert_eq!(without_timing(&resumed), reference);
    assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
}

/// One run per band has no one state: `--checkpoint`, `--resume` and
/// `--shard` are refused, naming the option and why, and nothing is
/// written.
#[test]
fn one_run_per_band_refuses_state_files() {
    let dir = fresh_dir("spectral-separate-state");
    let state = dir.join("c.state");
    for (extra, named) in [
        (vec!["--checkpoint", s(&state)], "--checkpoint"),
        (vec!["--resume", s(&state)], "--resume"),
        (vec!["--shard", "0/2", "-o", s(&state)], "--shard"),
    ] {
        let mut args = vec!["--spp", "16", "--band-paths", "separate"];
        args.extend(extra);
        let o = room(&args).output().expect("runs");
        assert_eq!(o.status.code(), Some(2), "{named}: {}", text(&o.stderr));
        let err = text(&o.stderr);
        assert!(
            err.contains(named) && err.contains("--band-paths separate"),
            "{named}: {err}"
        );
    }
    assert!(!state.exists());
}

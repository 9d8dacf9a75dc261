//! A signal during a spectral run (docs/physics.md, "Spectra"). One run
//! per band (`--band-paths separate`): before the last band nothing is
//! written, since every channel needs every band, and the exit names the
//! band; during the last band the rows are written marked "interrupted",
//! with the exit and message of a grey run (130). Bands sharing paths are
//! one run, and a signal is a grey run's.

use crate::support::run::{command, fresh_dir, text};
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};

/// The spectral room measured in its first two bands only.
fn two_band_scene(dir: &Path) -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("scenes/spectral_room.json")).expect("scene");
    let mut scene: serde_json::Value = serde_json::from_str(&text).expect("json");
    scene["bands_nm"] = serde_json::json!([[380, 430], [430, 480]]);
    let path = dir.join("scene.json");
    std::fs::write(&path, scene.to_string()).expect("write");
    path.to_str().expect("utf-8").to_string()
}

/// Start a run and read its standard error until the line announcing
/// band `band` of 2 (0: the one run of the shared bands); return the
/// child and what it said so far.
fn run_until_band(args: &[&str], band: usize) -> (Child, String) {
    let mut child = command(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawns");
    let mut err = BufReader::new(child.stderr.take().expect("stderr"));
    let mut said = String::new();
    let wanted = match band {
        0 => "radsense: 2 bands, one run".to_string(),
        _ => format!("radsense: band {band}/2:"),
    };
    loop {
        let mut line = String::new();
        let n = err.read_line(&mut line).expect("reads");
        assert!(n > 0, "the run ended before band {band}:\n{said}");
        said.push_str(&line);
        if line.starts_with(&wanted) {
            break;
        }
    }
    // The rest of standard error is read after the exit.
    child.stderr = Some(err.into_inner());
    (child, said)
}

fn interrupt(mut child: Child, said: &mut String) -> Option<i32> {
    std::thread::sleep(std::time::Duration::from_millis(200));
    let ok = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(ok.success());
    let status = child.wait().expect("waits");
    if let Some(mut e) = child.stderr.take() {
        let mut rest = Vec::new();
        e.read_to_end(&mut rest).expect("reads");
        said.push_str(&text(&rest));
    }
    status.code()
}

/// Run the two-band room in a fresh directory under the stopping rule
/// `stop` with `-o out.json`, one run per band, and interrupt it once
/// band `band` has started (0: sharing paths, once the run has started):
/// the directory, the output path and what the run said.
fn interrupted_at(tag: &str, stop: [&str; 2], band: usize) -> (PathBuf, PathBuf, String) {
    let dir = fresh_dir(tag);
    let scene = two_band_scene(&dir);
    let out = dir.join("out.json");
    let o = out.to_str().expect("utf-8");
    let sensors = "sensors/spectral_room.json";
    let args = [
        "run",
        &scene,
        "--sensors",
        sensors,
        stop[0],
        stop[1],
        "--band-paths",
        if band == 0 { "shared" } else { "separate" },
        "-o",
        o,
    ];
    let (child, mut said) = run_until_band(&args, band);
    assert_eq!(interrupt(child, &mut said), Some(130), "{said}");
    (dir, out, said)
}

#[test]
fn a_signal_before_the_last_band_writes_nothing_and_says_which_band() {
    let (dir, out, said) = interrupted_at("spectral-sig-1", ["--spp", "100000000"], 1);
    assert!(said.contains("interrupted during band 1 of 2"), "{said}");
    assert!(!out.exists(), "a partial spectral output was written");
    let left: Vec<_> = std::fs::read_dir(&dir)
        .expect("dir")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n != "scene.json")
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn a_signal_in_the_last_band_writes_the_rows_marked_interrupted() {
    // Each band gets half of the 6 s: band 2 starts after about 3 s.
    let (_, out, said) = interrupted_at("spectral-sig-2", ["--time", "6"], 2);
    interrupted_rows(&out, &said);
}

#[test]
fn a_signal_in_a_run_of_shared_bands_writes_the_rows_marked_interrupted() {
    let (_, out, said) = interrupted_at("spectral-sig-3", ["--spp", "100000000"], 0);
    interrupted_rows(&out, &said);
}

/// The output `out` of an interrupted run, and what it said: every row
/// marked, the note and the message of an interrupted grey run.
fn interrupted_rows(out: &Path, said: &str) {
    assert!(said.contains("radsense: interrupted by SIGINT"), "{said}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out).expect("written")).expect("json");
    assert_eq!(v["interrupted"], true);
    let notes = v["notes"].as_array().expect("notes");
    assert!(notes
        .iter()
        .any(|n| n.as_str().is_some_and(|n| n.starts_with("interrupted"))));
    let rows = v["measurements"].as_array().expect("rows");
    assert!(!rows.is_empty());
    assert!(rows
        .iter()
        .all(|r| r["value"].is_number() || r["status"] != "ok"));
}

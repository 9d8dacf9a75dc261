//! Outputs that never destroy anything (docs/formats.md, "Output files"):
//! devices, FIFOs and links are written through, read-only files and
//! clashing outputs are refused before the run, concurrent writers leave
//! one complete file, and no temporary survives a signal. Devices are
//! private nodes made with mknod in a temporary directory (as root, as CI
//! runs), never the system's.

use crate::support::run::{command, fresh_dir, temporaries, text};
use std::path::Path;
use std::time::Duration;

fn mknod(path: &Path, major: u32, minor: u32) -> bool {
    std::process::Command::new("mknod")
        .arg(path)
        .args(["c", &major.to_string(), &minor.to_string()])
        .status()
        .is_ok_and(|s| s.success())
}

fn run_default(out: &Path, extra: &[&str]) -> std::process::Output {
    let o = out.to_str().expect("utf-8");
    let mut args = vec!["run", "--spp", "8", "-q", "-o", o];
    args.extend_from_slice(extra);
    command(&args).output().expect("runs")
}

fn is_char_device(p: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::symlink_metadata(p).is_ok_and(|m| m.file_type().is_char_device())
}

/// A null device (c 1 3) takes the output and stays a device; a full one
/// (c 1 7) is a write error (exit 1) and stays a device too.
#[test]
fn a_device_is_written_through_and_never_replaced() {
    let dir = fresh_dir("dev");
    let null = dir.join("null");
    let full = dir.join("full");
    if !mknod(&null, 1, 3) || !mknod(&full, 1, 7) {
        eprintln!("skipped: mknod needs root");
        return;
    }
    let o = run_default(&null, &[]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(is_char_device(&null), "the null device was replaced");
    let o = run_default(&full, &[]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("cannot write output"));
    assert!(is_char_device(&full), "the full device was replaced");
    assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
}

/// A FIFO is written through to its reader, and stays a FIFO.
#[test]
fn a_fifo_is_written_through() {
    let dir = fresh_dir("fifo");
    let fifo = dir.join("out.fifo");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("skipped: no mkfifo");
        return;
    }
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(&fifo).expect("reads the fifo"))
    };
    let o = run_default(&fifo, &[]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    // Checked before the reader is joined: a FIFO replaced by a file would
    // leave the reader waiting for ever.
    use std::os::unix::fs::FileTypeExt;
    assert!(
        std::fs::symlink_metadata(&fifo).is_ok_and(|m| m.file_type().is_fifo()),
        "the FIFO was replaced"
    );
    let got = reader.join().expect("reader");
    let v: serde_json::Value = serde_json::from_str(&got).expect("the whole JSON came through");
    assert_eq!(v["measurements"].as_array().map(Vec::len), Some(19));
}

/// `-o link.json` writes the link's target and keeps the link.
#[test]
fn a_symlink_is_written_through_to_its_target() {
    let dir = fresh_dir("link");
    let target = dir.join("target.json");
    std::fs::write(&target, "old").expect("target");
    let link = dir.join("link.json");
    std::os::unix::fs::symlink(&target, &link).expect("symlink");
    let o = run_default(&link, &[]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(std::fs::symlink_metadata(&link).is_ok_and(|m| m.file_type().is_symlink()));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&target).expect("target")).expect("json");
    assert_eq!(v["measurements"].as_array().map(Vec::len), Some(19));
}

/// A read-only file is refused before the run (exit 2) and left as it
/// was; so is `-o` naming a camera's `image` or a `--preview` file.
#[test]
fn read_only_and_clashing_outputs_are_refused_before_the_run() {
    let dir = fresh_dir("ro");
    let ro = dir.join("ro.json");
    std::fs::write(&ro, "keep").expect("file");
    let mut perm = std::fs::metadata(&ro).expect("meta").permissions();
    perm.set_readonly(true);
    std::fs::set_permissions(&ro, perm).expect("chmod");
    let o = run_default(&ro, &[]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("read-only"), "{}", text(&o.stderr));
    assert_eq!(std::fs::read_to_string(&ro).expect("file"), "keep");

    let sensors = dir.join("cam.json");
    std::fs::write(
        &sensors,
        r#"{ "sensors": [ { "name": "cam", "type": "thin_lens", "position": [0, -0.9, 1.0],
        "look_at": [0, 0.5, 0.8], "up": [0, 0, 1], "fov_deg": 80, "resolution": [8, 6],
        "image": "cam.exr" } ] }"#,
    )
    .expect("sensors");
    let s = sensors.to_str().expect("utf-8");
    let clash = dir.join("cam.exr");
    let c = clash.to_str().expect("utf-8");
    for extra in [vec!["-o", c], vec!["--preview", c]] {
        let mut args = vec![
            "run",
            "scenes/default.json",
            "--sensors",
            s,
            "--spp",
            "2",
            "-q",
        ];
        args.extend(extra.iter().copied());
        let o = command(&args).output().expect("runs");
        assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
        let err = text(&o.stderr);
        assert!(
            err.contains("cam.exr") && err.contains("would both write"),
            "{err}"
        );
        assert!(!clash.exists());
    }
}

/// Two runs writing the same file at once leave one complete output, and
/// no temporary.
#[test]
fn concurrent_writers_leave_one_complete_file() {
    let dir = fresh_dir("race");
    let out = dir.join("out");
    let o = out.to_str().expect("utf-8").to_string();
    for _ in 0..3 {
        let a = command(&["run", "--spp", "16", "-q", "-o", &o, "--format", "csv"])
            .spawn()
            .expect("a");
        let b = command(&["run", "--spp", "16", "-q", "-o", &o, "--format", "json"])
            .spawn()
            .expect("b");
        for mut c in [a, b] {
            assert!(c.wait().expect("wait").success());
        }
        let got = std::fs::read_to_string(&out).expect("out");
        let csv = got.starts_with("sensor,bin,") && got.lines().count() == 20;
        let json = serde_json::from_str::<serde_json::Value>(&got).is_ok();
        assert!(csv || json, "a mixed file:\n{got}");
        assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
    }
}

/// SIGINT and SIGTERM during a run leave no temporary and no output that
/// looks complete; a stale temporary of a dead process is swept by the
/// next write.
#[test]
fn signals_leave_no_temporary_and_stale_ones_are_swept() {
    let dir = fresh_dir("sig");
    let out = dir.join("out.json");
    let stale = dir.join(".out.json.radsense-999999999-abc.tmp");
    std::fs::write(&stale, "stale").expect("stale");
    for sig in ["-INT", "-TERM"] {
        let mut child = command(&[
            "run",
            "--time",
            "30",
            "-q",
            "-o",
            out.to_str().expect("utf-8"),
        ])
        .spawn()
        .expect("spawns");
        std::thread::sleep(Duration::from_millis(700));
        let killed = std::process::Command::new("kill")
            .args([sig, &child.id().to_string()])
            .status()
            .expect("kill");
        assert!(killed.success());
        let status = child.wait().expect("wait");
        assert!(!status.success(), "{sig}: {status:?}");
        // The run stops at its next unit: what it wrote says it was
        // interrupted (tests/suite/checkpoint.rs), or nothing was written.
        if let Ok(got) = std::fs::read_to_string(&out) {
            let v: serde_json::Value = serde_json::from_str(&got).expect("whole JSON");
            assert_eq!(v["interrupted"], true, "{sig}");
            std::fs::remove_file(&out).expect("rm");
        }
        assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
    }
    let o = run_default(&out, &[]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
}

//! Shards and the exact merge (docs/scaling.md, "Shards"): the parts of
//! `run --spp N --shard K/M`, merged, give the bytes of the single run
//! (apart from `time_s` and `rays`) for M = 1, 2, 3 and 7 and for a
//! camera; missing, repeated, incomplete or foreign parts are refused with
//! a message naming the part.

use crate::checkpoint::without_timing;
use crate::support::run::{command, fresh_dir, temporaries, text};
use std::path::{Path, PathBuf};
use std::process::Output;

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8")
}

fn ok(o: Output) -> Output {
    assert!(o.status.success(), "{}", text(&o.stderr));
    o
}

/// `run SCENE --sensors SENSORS -q extra...`.
fn run(scene: &str, sensors: &str, extra: &[&str]) -> Output {
    let mut args = vec!["run", scene, "--sensors", sensors, "-q"];
    args.extend_from_slice(extra);
    command(&args).output().expect("runs")
}

/// The M parts of a run in `dir`.
fn shards(dir: &Path, scene: &str, sensors: &str, spp: &str, m: u32) -> Vec<PathBuf> {
    (0..m)
        .map(|k| {
            let part = dir.join(format!("part-{k}-of-{m}.rsp"));
            let spec = format!("{k}/{m}");
            ok(run(
                scene,
                sensors,
                &["--spp", spp, "--shard", &spec, "-o", s(&part)],
            ));
            part
        })
        .collect()
}

fn merge(parts: &[PathBuf], out: &Path) -> Output {
    let mut args = vec!["merge"];
    args.extend(parts.iter().map(|p| s(p)));
    args.extend(["-q", "-o", s(out)]);
    command(&args).output().expect("merges")
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).expect("readable")
}

/// M = 1, 2, 3, 7 on the default scene (three sensor groups of 16, 2 and
/// 1 bins, so that the replicates of a group are spread over shards):
/// the merge is the single run's measurement vector, byte for byte, in
/// JSON and in CSV.
#[test]
fn merges_of_any_number_of_shards_equal_the_single_run() {
    let dir = fresh_dir("shards");
    let (scene, sensors, spp) = ("scenes/default.json", "sensors/default.json", "301");
    let single = dir.join("single.json");
    ok(run(scene, sensors, &["--spp", spp, "-o", s(&single)]));
    let reference = without_timing(&read(&single));
    let single_csv = dir.join("single.csv");
    ok(run(
        scene,
        sensors,
        &["--spp", spp, "--format", "csv", "-o", s(&single_csv)],
    ));
    for m in [1, 2, 3, 7] {
        let parts = shards(&dir, scene, sensors, spp, m);
        let out = dir.join(format!("merged-{m}.json"));
        ok(merge(&parts, &out));
        assert_eq!(without_timing(&read(&out)), reference, "M = {m}");
        // The parts in another order: the same bytes.
        let mut rev = parts.clone();
        rev.reverse();
        let csv = dir.join(format!("merged-{m}.csv"));
        let mut args = vec!["merge"];
        args.extend(rev.iter().map(|p| s(p)));
        args.extend(["-q", "--format", "csv", "-o", s(&csv)]);
        ok(command(&args).output().expect("merges"));
        assert_eq!(read(&csv), read(&single_csv), "M = {m}, CSV");
    }
    assert!(temporaries(&dir).is_empty());
}

/// A camera (one group of 3 072 pixels, light-tracing splats into many
/// pixels) in 3 shards: the merged vector and EXR image are the single
/// run's.
#[test]
fn a_sharded_camera_merges_to_the_single_run() {
    let dir = fresh_dir("shards-cam");
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let sensors = dir.join("cam.json");
    std::fs::write(
        &sensors,
        r#"{ "sensors": [ { "name": "cam", "type": "thin_lens", "position": [0, -0.9, 1.0],
            "look_at": [0, 0.5, 0.8], "up": [0, 0, 1], "fov_deg": 80, "resolution": [64, 48],
            "image": "cam.exr" } ] }"#,
    )
    .expect("sensors");
    let scene = root.join("scenes/default.json");
    let single = dir.join("single.json");
    ok(run(
        s(&scene),
        s(&sensors),
        &["--spp", "40", "-o", s(&single)],
    ));
    let exr = std::fs::read(dir.join("cam.exr")).expect("single image");
    std::fs::remove_file(dir.join("cam.exr")).expect("rm");
    let parts = shards(&dir, s(&scene), s(&sensors), "40", 3);
    assert!(!dir.join("cam.exr").exists(), "a shard wrote the image");
    let out = dir.join("merged.json");
    ok(merge(&parts, &out));
    assert_eq!(without_timing(&read(&out)), without_timing(&read(&single)));
    assert_eq!(
        std::fs::read(dir.join("cam.exr")).expect("merged image"),
        exr
    );
}

/// Refused parts, each with exit code 2 and one line naming the part:
/// a missing shard, a shard given twice, a part of another run (seed,
/// N, scene), a whole run's checkpoint, a file that is no part, an
/// incomplete part; and the options a shard cannot take.
#[test]
fn bad_parts_and_shard_options_are_refused() {
    let dir = fresh_dir("shards-bad");
    let (scene, sensors) = ("scenes/default.json", "sensors/default.json");
    let parts = shards(&dir, scene, sensors, "64", 3);
    let out = dir.join("out.json");
    let refused = |o: Output, needles: &[&str]| {
        let e = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{e}");
        assert_eq!(e.lines().count(), 1, "{e}");
        for n in needles {
            assert!(e.contains(n), "{n:?} not in {e}");
        }
        assert!(!out.exists(), "an output was written");
    };
    refused(merge(&parts[..2], &out), &["shard 2 of 3 missing"]);
    let twice = [
        parts[0].clone(),
        parts[1].clone(),
        parts[1].clone(),
        parts[2].clone(),
    ];
    refused(merge(&twice, &out), &["part-1-of-3.rsp", "again"]);
    // Another seed, another N, another scene.
    let other = dir.join("other-seed.rsp");
    ok(run(
        scene,
        sensors,
        &[
            "--spp",
            "64",
            "--seed",
            "2",
            "--shard",
            "2/3",
            "-o",
            s(&other),
        ],
    ));
    let mixed = [parts[0].clone(), parts[1].clone(), other.clone()];
    refused(merge(&mixed, &out), &["other-seed.rsp", "--seed"]);
    ok(run(
        scene,
        sensors,
        &["--spp", "65", "--shard", "2/3", "-o", s(&other)],
    ));
    refused(merge(&mixed, &out), &["other-seed.rsp", "--spp"]);
    ok(run(
        "scenes/parallel_squares.json",
        "sensors/parallel_squares.json",
        &["--spp", "64", "--shard", "2/3", "-o", s(&other)],
    ));
    refused(
        merge(&mixed, &out),
        &["other-seed.rsp", "not of the same run"],
    );
    // A part of another split.
    ok(run(
        scene,
        sensors,
        &["--spp", "64", "--shard", "1/2", "-o", s(&other)],
    ));
    refused(merge(&mixed, &out), &["other-seed.rsp", "of 2"]);
    // A whole run's checkpoint; a measurement vector.
    let ckpt = dir.join("whole.ckpt");
    ok(run(
        scene,
        sensors,
        &[
            "--spp",
            "64",
            "--checkpoint",
            s(&ckpt),
            "-o",
            s(&dir.join("w.json")),
        ],
    ));
    refused(
        merge(&[parts[0].clone(), ckpt], &out),
        &["whole.ckpt", "not a shard"],
    );
    refused(
        merge(&[parts[0].clone(), dir.join("w.json")], &out),
        &["w.json", "not a radsense"],
    );
    // A truncated part.
    let bytes = std::fs::read(&parts[2]).expect("part");
    let cut = dir.join("cut.rsp");
    std::fs::write(&cut, &bytes[..bytes.len() - 9]).expect("cut");
    refused(
        merge(&[parts[0].clone(), parts[1].clone(), cut], &out),
        &["cut.rsp", "truncated"],
    );
    // What a shard cannot take.
    let o = run(
        scene,
        sensors,
        &["--rel-error", "0.01", "--shard", "0/2", "-o", s(&other)],
    );
    refused(o, &["--shard", "--spp"]);
    refused(
        run(scene, sensors, &["--spp", "64", "--shard", "0/2"]),
        &["-o PART"],
    );
    refused(
        run(
            scene,
            sensors,
            &["--spp", "64", "--shard", "2/2", "-o", s(&other)],
        ),
        &["K/M"],
    );
    let o = run(
        scene,
        sensors,
        &[
            "--spp",
            "64",
            "--shard",
            "0/2",
            "--format",
            "csv",
            "-o",
            s(&other),
        ],
    );
    refused(o, &["--format"]);
    assert!(temporaries(&dir).is_empty());
}

/// A shard interrupted writes an incomplete part, which merge refuses
/// until it is resumed; resumed, the merge is the single run's.
#[test]
fn an_interrupted_shard_resumes_and_merges() {
    let dir = fresh_dir("shards-int");
    let (scene, sensors, spp) = ("scenes/default.json", "sensors/default.json", "20000");
    let single = dir.join("single.json");
    ok(run(scene, sensors, &["--spp", spp, "-o", s(&single)]));
    let mut parts = shards(&dir, scene, sensors, spp, 2);
    // Shard 1 again, interrupted.
    let part = dir.join("interrupted.rsp");
    let ckpt = dir.join("interrupted.ckpt");
    let args = [
        "--spp",
        spp,
        "--shard",
        "1/2",
        "-o",
        s(&part),
        "--checkpoint",
        s(&ckpt),
    ];
    let mut with_every = args.to_vec();
    with_every.extend(["--checkpoint-every", "0"]);
    let mut full = vec!["run", scene, "--sensors", sensors, "-q"];
    full.extend_from_slice(&with_every);
    let mut child = command(&full).spawn().expect("spawns");
    let t0 = std::time::Instant::now();
    while !ckpt.exists() {
        assert!(
            child.try_wait().expect("wait").is_none(),
            "ended before a checkpoint"
        );
        assert!(t0.elapsed().as_secs() < 60);
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let killed = std::process::Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(killed.success());
    assert_eq!(child.wait().expect("wait").code(), Some(143));
    parts[1] = part.clone();
    let out = dir.join("out.json");
    let o = merge(&parts, &out);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("incomplete"),
        "{}",
        text(&o.stderr)
    );
    let mut resume = vec!["run", scene, "--sensors", sensors, "-q"];
    resume.extend_from_slice(&args);
    resume.extend(["--resume", s(&ckpt)]);
    ok(command(&resume).output().expect("resumes"));
    ok(merge(&parts, &out));
    assert_eq!(without_timing(&read(&out)), without_timing(&read(&single)));
}

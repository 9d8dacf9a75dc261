//! The fuzzing suite (docs/validation.md, "Robustness"): mutations of the
//! shipped scenes, sensor sets and glTF file, each run by the binary,
//! which must end in exit 0 with finite output or exit 2 with one line
//! naming the file, within a time limit. CI runs a bounded number of
//! cases; `RADSENSE_FUZZ_CASES=N` (and `RADSENSE_FUZZ_SEED=S`) runs more.
//!
//! Mutation classes: a number replaced by a magnitude of 1e±300, ±1e15,
//! 0, −1, a huge count or a non-finite literal (NaN, Infinity, 1e999); a
//! value replaced by another type (string, null, array, object, bool); a
//! key removed; an array emptied or its elements repeated; an index set
//! out of range (triangle indices, glTF accessor, buffer view, node and
//! material indices).

use crate::support::run::{clean_outcome, fresh_dir, run_limited};
use serde_json::Value;
use std::path::Path;
use std::time::Duration;

/// xorshift64*: the generator's own, so cases are the same everywhere.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Every leaf and container path of `v`, as steps.
fn paths(v: &Value, at: &mut Vec<Step>, out: &mut Vec<Vec<Step>>) {
    out.push(at.clone());
    match v {
        Value::Object(m) => {
            for (k, c) in m {
                at.push(Step::Key(k.clone()));
                paths(c, at, out);
                at.pop();
            }
        }
        Value::Array(a) => {
            for (i, c) in a.iter().enumerate() {
                at.push(Step::Index(i));
                paths(c, at, out);
                at.pop();
            }
        }
        _ => {}
    }
}

#[derive(Clone, Debug)]
enum Step {
    Key(String),
    Index(usize),
}

fn get_mut<'a>(v: &'a mut Value, path: &[Step]) -> Option<&'a mut Value> {
    let mut cur = v;
    for s in path {
        cur = match s {
            Step::Key(k) => cur.get_mut(k.as_str())?,
            Step::Index(i) => cur.get_mut(*i)?,
        };
    }
    Some(cur)
}

/// The marker a non-finite literal is written as, replaced in the text.
const MARK: &str = "@@LITERAL@@";

/// Mutate one random place of `doc`.
fn mutate(doc: &mut Value, rng: &mut Rng) -> String {
    let mut all = Vec::new();
    paths(doc, &mut Vec::new(), &mut all);
    let path = all[rng.below(all.len())].clone();
    let Some(target) = get_mut(doc, &path) else {
        return String::new();
    };
    let numbers = [
        1e300,
        -1e300,
        1e-300,
        1e15,
        -1e15,
        1.1e15,
        0.0,
        -1.0,
        4294967295.0,
        1e10,
        65535.0,
        0.5,
    ];
    let what = rng.below(10);
    let desc = format!("{path:?} #{what}");
    match what {
        0..=2 => *target = Value::from(numbers[rng.below(numbers.len())]),
        3 => {
            *target = Value::from(format!(
                "{MARK}{}",
                ["NaN", "Infinity", "-Infinity", "1e999"][rng.below(4)]
            ))
        }
        4 => {
            *target = [
                Value::from("x"),
                Value::Null,
                Value::from(true),
                serde_json::json!([]),
                serde_json::json!({}),
            ][rng.below(5)]
            .clone()
        }
        5 => {
            if let Some(Step::Key(k)) = path.last() {
                if let Some(parent) = get_mut(doc, &path[..path.len() - 1]) {
                    parent.as_object_mut().map(|m| m.remove(k));
                }
            }
        }
        6 => {
            if let Value::Array(a) = target {
                if rng.below(2) == 0 {
                    a.clear();
                } else if let Some(first) = a.first().cloned() {
                    for _ in 0..rng.below(5) + 1 {
                        a.push(first.clone());
                    }
                }
            }
        }
        7 => {
            if target.is_u64() {
                *target = Value::from([99u64, 1 << 32, 12, 3][rng.below(4)]);
            }
        }
        _ => {
            if let Some(x) = target.as_f64() {
                *target = Value::from(x * [1e100, 1e-100, -1.0, 1e6][rng.below(4)]);
            }
        }
    }
    desc
}

fn text_of(v: &Value) -> String {
    let t = serde_json::to_string_pretty(v).unwrap_or_default();
    // `"@@LITERAL@@NaN"` → `NaN`.
    let mut out = String::new();
    let mut rest = t.as_str();
    while let Some(i) = rest.find(&format!("\"{MARK}")) {
        out.push_str(&rest[..i]);
        let tail = &rest[i + 1 + MARK.len()..];
        let end = tail.find('"').unwrap_or(0);
        out.push_str(&tail[..end]);
        rest = &tail[end + 1..];
    }
    out.push_str(rest);
    out
}

/// The shipped (scene, sensors) pairs.
fn pairs(root: &Path) -> Vec<(String, String)> {
    let mut v = vec![
        (
            "scenes/default.json".to_string(),
            "sensors/default.json".to_string(),
        ),
        (
            "scenes/cornell_box.json".into(),
            "sensors/cornell_box.json".into(),
        ),
        ("scenes/cornell.json".into(), "sensors/cornell.json".into()),
        (
            "scenes/parallel_squares.json".into(),
            "sensors/parallel_squares.json".into(),
        ),
    ];
    let mut names: Vec<String> = std::fs::read_dir(root.join("sensors/analytic"))
        .expect("sensors/analytic")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    for n in names {
        v.push((
            format!("scenes/analytic/{n}"),
            format!("sensors/analytic/{n}"),
        ));
    }
    v
}

fn read(root: &Path, p: &str) -> Value {
    serde_json::from_str(&std::fs::read_to_string(root.join(p)).expect("file")).expect("json")
}

/// One case: mutate the scene, the sensors or the glTF, run, check.
/// `Ok(true)` for a run that measured (exit 0), `Ok(false)` for a clean
/// refusal (exit 2).
fn case(root: &Path, k: u64, rng: &mut Rng) -> Result<bool, String> {
    let all = pairs(root);
    let (scene_p, sensors_p) = &all[rng.below(all.len())];
    let mut scene = read(root, scene_p);
    let mut sensors = read(root, sensors_p);
    let mut gltf = read(root, "scenes/cornell.gltf");
    let uses_gltf = scene_p.ends_with("cornell.json");
    let which = if uses_gltf {
        rng.below(3)
    } else {
        rng.below(2)
    };
    let mutations = 1 + rng.below(2);
    let mut what = Vec::new();
    for _ in 0..mutations {
        what.push(match which {
            0 => mutate(&mut scene, rng),
            1 => mutate(&mut sensors, rng),
            _ => mutate(&mut gltf, rng),
        });
    }
    let dir = fresh_dir("fuzz");
    let (s, n) = (dir.join("scene.json"), dir.join("sensors.json"));
    std::fs::write(&s, text_of(&scene)).expect("scene");
    std::fs::write(&n, text_of(&sensors)).expect("sensors");
    std::fs::write(dir.join("cornell.gltf"), text_of(&gltf)).expect("gltf");
    let (ss, ns) = (s.display().to_string(), n.display().to_string());
    let args = [
        "run",
        &ss,
        "--sensors",
        &ns,
        "--spp",
        "4",
        "--threads",
        "1",
        "-q",
        "--format",
        "csv",
        "--max-memory",
        "64M",
    ];
    let result = match run_limited(&args, Duration::from_secs(60)) {
        None => Err("did not end within 60 s".to_string()),
        Some((o, _)) => clean_outcome(&o, &[&ss, &ns, "cornell.gltf", "--max-memory"])
            .map(|()| o.status.success()),
    };
    let _ = std::fs::remove_dir_all(&dir);
    result.map_err(|e| format!("case {k} ({scene_p}, file {which}, {what:?}): {e}"))
}

/// The bounded CI run: a few hundred cases on two workers.
#[test]
fn mutated_inputs_end_cleanly() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cases: u64 = std::env::var("RADSENSE_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(300);
    let seed: u64 = std::env::var("RADSENSE_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10);
    let workers = 2;
    let outcomes: Vec<Result<bool, String>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..workers)
            .map(|w| {
                scope.spawn(move || {
                    (w..cases)
                        .step_by(workers as usize)
                        .map(|k| {
                            let mut rng = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15)
                                ^ (k + 1).wrapping_mul(0xD1B5_4A32_D192_ED03)
                                | 1);
                            case(root, k, &mut rng)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_default())
            .collect()
    });
    let failures: Vec<&String> = outcomes.iter().filter_map(|r| r.as_ref().err()).collect();
    let ran = outcomes.iter().filter(|r| matches!(r, Ok(true))).count();
    let refused = outcomes.iter().filter(|r| matches!(r, Ok(false))).count();
    eprintln!(
        "fuzz: {cases} cases, {ran} measured, {refused} refused cleanly, {} failed",
        failures.len()
    );
    assert!(
        failures.is_empty(),
        "{} of {cases} cases failed:\n{}",
        failures.len(),
        failures
            .iter()
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    );
    // Both outcomes occur: the mutations reach the runs, not only the parser.
    assert!(
        ran * 5 >= outcomes.len() && refused * 5 >= outcomes.len(),
        "{ran} measured, {refused} refused"
    );
}

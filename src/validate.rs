//! The analytic verification cases (docs/validation.md): scene and
//! sensor files in `scenes/analytic/` and `sensors/analytic/`, their exact
//! answers in `scenes/analytic/exact.json`, and the statistical check.
//!
//! A check passes when three things hold:
//! - |estimate − exact| ≤ 4σ, with σ the run's own standard error;
//! - |estimate − exact| ≤ 5.5 σ_ref, with σ_ref the *reference* standard
//!   error of that estimator at the case's iteration count, measured once by
//!   independent runs (`radsense validate --measure-sigmas`) and stored in
//!   exact.json. It does not depend on this run's σ, so an inflated σ
//!   cannot hide a wrong value;
//! - 0.5 ≤ σ/σ_ref ≤ 2: the run's own error bar is neither too small nor
//!   too large (with 32 replicates σ itself scatters by about 13 %).

use crate::estimator::{Heuristic, Strategies};
use crate::output;
use crate::run::{self, Settings};
use crate::scene::InputError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Bound in standard errors.
pub const K_SIGMA: f64 = 4.0;

/// Relative bound in reference standard errors.
pub const K_REFERENCE: f64 = 5.5;

/// The accepted range of σ/σ_ref.
pub const SIGMA_RATIO: (f64, f64) = (0.5, 2.0);

/// Reference relative σ below this is a zero-variance estimate (the centre
/// of a glass sphere): the estimate must then be exact to rounding.
const ZERO_VARIANCE: f64 = 1e-12;

/// One exact value.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct Exact {
    /// Sensor (group) name.
    pub sensor: String,
    /// Bin index.
    pub bin: u32,
    /// The sensor's channel (spectral cases: `"400-500 nm"`, `"V"`, …);
    /// absent for grey measurements.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub channel: Option<String>,
    /// Exact value in `unit`.
    pub value: f64,
    /// Unit symbol, as in outputs.
    pub unit: String,
    /// Estimators (`bdpt`, `path`, `light`) that provably cannot reach this
    /// measurement and must report it unreachable instead of a value.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub unreachable: Vec<String>,
    /// Reference relative standard error σ_ref/|exact| per estimator at the
    /// case's `spp` (the RMS of the reported σ over independent seeds;
    /// `radsense validate --measure-sigmas`).
    #[serde(default)]
    pub reference_sigma: BTreeMap<String, f64>,
}

/// One analytic case.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct Case {
    /// Short name.
    pub name: String,
    /// Where the exact answer comes from.
    pub source: String,
    /// Scene file, relative to `scenes/analytic/`.
    pub scene: String,
    /// Sensor file, relative to `sensors/analytic/`.
    pub sensors: String,
    /// Iterations per group used by the tests.
    pub spp: u64,
    /// Exact values.
    pub exact: Vec<Exact>,
}

/// scenes/analytic/exact.json.
#[derive(Deserialize, Serialize)]
struct CasesFile {
    about: String,
    cases: Vec<Case>,
}

/// Read `root/scenes/analytic/exact.json`.
fn load_file(root: &Path) -> Result<CasesFile, InputError> {
    let path = root.join("scenes/analytic/exact.json");
    let text = std::fs::read_to_string(&path).map_err(|e| InputError {
        file: path.display().to_string(),
        field: String::new(),
        message: format!("cannot read file: {e}"),
    })?;
    serde_json::from_str(&text).map_err(|e| InputError {
        file: path.display().to_string(),
        field: String::new(),
        message: format!("malformed cases file: {e}"),
    })
}

/// Load the cases from `root/scenes/analytic/exact.json`.
pub fn load_cases(root: &Path) -> Result<Vec<Case>, InputError> {
    Ok(load_file(root)?.cases)
}

/// The outcome of one check.
#[derive(Clone, Debug)]
pub struct Check {
    /// Case name.
    pub case: String,
    /// Estimator name.
    pub estimator: &'static str,
    /// MIS heuristic.
    pub heuristic: Heuristic,
    /// Sensor name.
    pub sensor: String,
    /// Bin.
    pub bin: u32,
    /// Exact value.
    pub exact: f64,
    /// Estimate (None if unreachable).
    pub value: Option<f64>,
    /// Its standard error.
    pub std_error: f64,
    /// Iterations.
    pub samples: u64,
    /// The reference σ_ref/|exact| of this estimator at these iterations
    /// (the stored one at the case's spp, scaled by 1/√scale); `None` if
    /// exact.json has none (the check then fails: run
    /// `radsense validate --measure-sigmas`).
    pub reference_sigma: Option<f64>,
    /// Whether the iterations are the case's own (scale 1): only then is
    /// σ/σ_ref checked (the QMC sampler converges faster than 1/√n on
    /// smooth cases, so a scaled σ_ref is only an upper estimate).
    pub at_reference_spp: bool,
    /// Whether the estimator must report the measurement unreachable.
    pub expect_unreachable: bool,
}

impl Check {
    /// Deviation in standard errors.
    pub fn z(&self) -> f64 {
        match self.value {
            // A zero-variance estimator can be exact up to rounding (the
            // centre of a glass sphere): a deviation of a few ulps is none.
            Some(v) if (v - self.exact).abs() <= 1e-12 * self.exact.abs() => 0.0,
            Some(v) if self.std_error > 0.0 => (v - self.exact) / self.std_error,
            Some(v) if v == self.exact => 0.0,
            _ => f64::INFINITY,
        }
    }

    /// Relative deviation.
    pub fn rel(&self) -> f64 {
        self.value
            .map_or(f64::INFINITY, |v| ((v - self.exact) / self.exact).abs())
    }

    /// The relative bound: [`K_REFERENCE`] reference standard errors (a
    /// rounding-level bound for a zero-variance estimate).
    pub fn rel_bound(&self) -> f64 {
        match self.reference_sigma {
            Some(r) if r < ZERO_VARIANCE => 1e-9,
            Some(r) => K_REFERENCE * r,
            None => 0.0,
        }
    }

    /// The run's σ over the reference σ (1 for a zero-variance estimate
    /// that reports σ ≈ 0).
    pub fn sigma_ratio(&self) -> f64 {
        let own = self.std_error / self.exact.abs();
        match self.reference_sigma {
            Some(r) if r < ZERO_VARIANCE => {
                if own < 1e-9 {
                    1.0
                } else {
                    f64::INFINITY
                }
            }
            Some(r) => own / r,
            None => f64::NAN,
        }
    }

    /// Whether all bounds hold (or, for a measurement the estimator
    /// provably cannot reach, whether it was reported unreachable).
    pub fn passes(&self) -> bool {
        if self.expect_unreachable {
            return self.value.is_none();
        }
        let ratio = self.sigma_ratio();
        let ratio_ok = !self.at_reference_spp || (SIGMA_RATIO.0..=SIGMA_RATIO.1).contains(&ratio);
        self.reference_sigma.is_some()
            && self.z().abs() <= K_SIGMA
            && self.rel() <= self.rel_bound()
            && ratio_ok
    }
}

/// The key of an estimator and heuristic in `reference_sigma`: `bdpt`,
/// `path`, `light` for the balance heuristic, `bdpt/power` and so on for
/// the power heuristic.
pub fn reference_key(strategies: Strategies, heuristic: Heuristic) -> String {
    match heuristic {
        Heuristic::Balance => strategies.name().to_string(),
        Heuristic::Power => format!("{}/power", strategies.name()),
    }
}

/// Run one case with one estimator and the balance heuristic; `scale`
/// multiplies the case's spp.
pub fn run_case(
    root: &Path,
    case: &Case,
    strategies: Strategies,
    seed: u64,
    scale: f64,
) -> Result<Vec<Check>, InputError> {
    run_case_with(root, case, strategies, Heuristic::Balance, seed, scale)
}

/// [`run_case`] with the MIS heuristic `heuristic`.
pub fn run_case_with(
    root: &Path,
    case: &Case,
    strategies: Strategies,
    heuristic: Heuristic,
    seed: u64,
    scale: f64,
) -> Result<Vec<Check>, InputError> {
    let spp = ((case.spp as f64 * scale) as u64).max(2);
    let mut settings = Settings::fixed(strategies, seed, spp);
    settings.estimator.heuristic = heuristic;
    with_case_rows(root, case, &settings, |rows| {
        check_rows(case, rows, strategies, heuristic, spp, scale)
    })?
}

/// The rows of one run of `case` under `settings`, handed to `f`: a
/// spectral case runs as `radsense run` runs it (its bands sharing paths)
/// and its rows are its channels (docs/physics.md, "Spectra").
pub fn with_case_rows<R>(
    root: &Path,
    case: &Case,
    settings: &Settings,
    f: impl FnOnce(&[output::Row]) -> R,
) -> Result<R, InputError> {
    let scene_path: PathBuf = root.join("scenes/analytic").join(&case.scene);
    let sensors_path: PathBuf = root.join("sensors/analytic").join(&case.sensors);
    let scene = crate::scene::load_files(&scene_path, &sensors_path)?;
    if !scene.is_spectral() {
        let result = run::run(&scene, settings, &mut |_, _| {});
        return Ok(f(&output::rows(&scene, &result)));
    }
    let (st, nt) = (
        crate::scene::load::read_text(&scene_path)?,
        crate::scene::load::read_text(&sensors_path)?,
    );
    let (sn, nn) = (
        scene_path.display().to_string(),
        sensors_path.display().to_string(),
    );
    let load = |b: usize| crate::scene::load::load_texts_band(&st, &sn, &nt, &nn, b);
    let spectral = crate::spectral_run::run_bands(
        scene,
        settings,
        Default::default(),
        &load,
        &mut |_, sc, s| run::run(sc, s, &mut |_, _| {}),
    )
    .map_err(|e| match e {
        crate::spectral_run::SpectralError::Input(e) => e,
        crate::spectral_run::SpectralError::Interrupted(..) => InputError {
            file: case.scene.clone(),
            field: String::new(),
            message: "interrupted".into(),
        },
    })?;
    Ok(f(&spectral.rows()))
}

/// The row of exact value `e` among `rows` (by sensor, bin and channel).
pub fn row_of<'r, 'a>(rows: &'r [output::Row<'a>], e: &Exact) -> Option<&'r output::Row<'a>> {
    rows.iter()
        .find(|r| r.sensor == e.sensor && r.bin == e.bin && r.channel == e.channel.as_deref())
}

/// The checks of `case`'s exact values against `rows`.
fn check_rows(
    case: &Case,
    rows: &[output::Row],
    strategies: Strategies,
    heuristic: Heuristic,
    spp: u64,
    scale: f64,
) -> Result<Vec<Check>, InputError> {
    case.exact
        .iter()
        .map(|e| {
            let row = row_of(rows, e).ok_or_else(|| InputError {
                file: "scenes/analytic/exact.json".into(),
                field: format!("cases[{}].exact", case.name),
                message: format!("no measurement {}[{}] in {}", e.sensor, e.bin, case.sensors),
            })?;
            if row.unit != e.unit {
                return Err(InputError {
                    file: "scenes/analytic/exact.json".into(),
                    field: format!("cases[{}].exact", case.name),
                    message: format!(
                        "unit of {}[{}] is {}, the file says {}",
                        e.sensor, e.bin, row.unit, e.unit
                    ),
                });
            }
            Ok(Check {
                case: case.name.clone(),
                estimator: strategies.name(),
                heuristic,
                sensor: match &e.channel {
                    Some(c) => format!("{} ({c})", e.sensor),
                    None => e.sensor.clone(),
                },
                bin: e.bin,
                exact: e.value,
                value: row.value,
                std_error: row.std_error.unwrap_or(0.0),
                samples: row.samples,
                reference_sigma: e
                    .reference_sigma
                    .get(&reference_key(strategies, heuristic))
                    .map(|r| r / scale.sqrt()),
                at_reference_spp: spp == case.spp,
                expect_unreachable: e.unreachable.iter().any(|s| s == strategies.name()),
            })
        })
        .collect()
}

/// The validation table in Markdown.
pub fn markdown(checks: &[Check]) -> String {
    let mut s = String::from("| case | measurement | exact | estimator | estimate ± σ | deviation [σ] | rel. deviation | bound (= 5.5 σ_ref) | σ/σ_ref | samples | pass |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    for c in checks {
        let est = match c.value {
            Some(v) => format!("{v:.6} ± {:.1e}", c.std_error),
            None if c.expect_unreachable => "unreachable (as expected)".into(),
            None => "unreachable".into(),
        };
        let (z, rel, ratio) = match c.value {
            Some(_) => (
                format!("{:+.2}", c.z()),
                format!("{:.1e}", c.rel()),
                format!("{:.2}", c.sigma_ratio()),
            ),
            None => ("—".into(), "—".into(), "—".into()),
        };
        let bound = match c.reference_sigma {
            _ if c.expect_unreachable => "—".into(),
            Some(_) => format!("{:.1e}", c.rel_bound()),
            None => "no σ_ref".into(),
        };
        let _ = writeln!(
            s,
            "| {} | {}[{}] | {:.6} | {} | {} | {} | {} | {} | {} | {} | {} |",
            c.case,
            c.sensor,
            c.bin,
            c.exact,
            match c.heuristic {
                Heuristic::Balance => c.estimator.to_string(),
                Heuristic::Power => format!("{} (power)", c.estimator),
            },
            est,
            z,
            rel,
            bound,
            ratio,
            c.samples,
            if c.passes() { "yes" } else { "**no**" }
        );
    }
    s
}

/// The estimators of the validation, in table order.
pub const ESTIMATORS: [Strategies; 3] = [Strategies::Bdpt, Strategies::Path, Strategies::Light];

/// The MIS heuristics of the validation, in table order.
pub const HEURISTICS: [Heuristic; 2] = [Heuristic::Balance, Heuristic::Power];

/// The seed of the rows of heuristic `h` in a validation at `seed`: the
/// power-heuristic rows run at `seed + 1000`, so that their random numbers
/// are independent of the balance rows' (at one seed the two share every
/// path, and their errors are nearly the same: a second check at the same
/// seed would add little evidence).
pub fn seed_for(seed: u64, h: Heuristic) -> u64 {
    match h {
        Heuristic::Balance => seed,
        Heuristic::Power => seed.wrapping_add(1000),
    }
}

/// Measure every case's reference σ: run each case with each estimator at
/// its spp with `seeds` independent seeds (10 001, 10 002, …, far from the
/// seeds the checks use) and store sqrt(mean σ²)/|exact| per measurement
/// and estimator (and heuristic). With `only_missing`, only the
/// (estimator, heuristic) pairs a case has no reference for yet are run.
/// Returns the updated cases file as pretty JSON, and one line per
/// measurement for people (the mean and RMS of the seeds' z, an
/// independent look at the error bars). `progress` gets each case's name.
pub fn measure_reference_sigmas(
    root: &Path,
    seeds: u64,
    only_missing: bool,
    progress: &mut dyn FnMut(&str),
) -> Result<(String, Vec<String>), InputError> {
    let mut file = load_file(root)?;
    let mut lines = Vec::new();
    for case in file.cases.iter_mut() {
        progress(&case.name);
        for (st, h) in ESTIMATORS
            .into_iter()
            .flat_map(|st| HEURISTICS.map(|h| (st, h)))
        {
            let key = reference_key(st, h);
            if only_missing
                && case.exact.iter().all(|e| {
                    e.reference_sigma.contains_key(&key)
                        || e.unreachable.iter().any(|u| u == st.name())
                })
            {
                continue;
            }
            let mut sig2 = vec![0.0; case.exact.len()];
            let mut zs = vec![Vec::new(); case.exact.len()];
            for k in 0..seeds {
                for (i, c) in run_case_with(root, case, st, h, 10_001 + k, 1.0)?
                    .iter()
                    .enumerate()
                {
                    if c.value.is_some() {
                        sig2[i] += (c.std_error / c.exact.abs()).powi(2);
                        zs[i].push(c.z());
                    }
                }
            }
            for (i, e) in case.exact.iter_mut().enumerate() {
                if zs[i].is_empty() {
                    e.reference_sigma.remove(&key);
                    continue;
                }
                let r = (sig2[i] / zs[i].len() as f64).sqrt();
                e.reference_sigma.insert(key.clone(), r);
                let finite: Vec<f64> = zs[i].iter().copied().filter(|z| z.is_finite()).collect();
                let n = finite.len().max(1) as f64;
                let mean = finite.iter().sum::<f64>() / n;
                let rms = (finite.iter().map(|z| z * z).sum::<f64>() / n).sqrt();
                lines.push(format!(
                    "{} {}[{}] {key}: σ_ref/|exact| = {r:.3e} over {} seeds; mean z {mean:+.2}, rms z {rms:.2}",
                    case.name,
                    e.sensor,
                    e.bin,
                    zs[i].len()
                ));
            }
        }
    }
    let json = serde_json::to_string_pretty(&file).map_err(|e| InputError {
        file: "scenes/analytic/exact.json".into(),
        field: String::new(),
        message: format!("cannot write the cases: {e}"),
    })?;
    Ok((json + "\n", lines))
}

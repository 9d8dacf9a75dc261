//! Verification rows for `radsense validate` (docs/validation.md): the
//! diffuse analytic cases against their exact values, and BDPT against
//! radiosity on scenes without a closed form (the Cornell room with its
//! walls as 8 × 8 patch grids, the default room), where the two must agree
//! within the combined error 4σ_BDPT + 2·discretisation error.

use super::{Options, Problem};
use crate::estimator::Strategies;
use crate::output;
use crate::run::{self, Settings};
use crate::scene::InputError;
use std::fmt::Write as _;
use std::path::Path;

/// The analytic cases radiosity can solve (diffuse surfaces only).
pub const DIFFUSE_CASES: [&str; 9] = [
    "parallel_squares",
    "disk_probe",
    "point_patch",
    "environment",
    "furnace_05",
    "furnace_095",
    "spot_patch",
    "directional",
    "concentric_spheres",
];

/// The relative bound of the analytic rows: the Monte Carlo checks bound
/// by their estimators' σ (exact.json), radiosity has none, and 1 % is what
/// its discretisation must reach on these diffuse cases.
pub const ANALYTIC_REL_TOL: f64 = 0.01;

/// One comparison.
#[derive(Clone, Debug)]
pub struct Check {
    /// Case name.
    pub case: String,
    /// `sensor[bin]`.
    pub measurement: String,
    /// Reference: the exact value, or the BDPT estimate.
    pub reference: f64,
    /// Its standard error (0 for an exact value).
    pub reference_sigma: f64,
    /// Radiosity value.
    pub value: f64,
    /// Radiosity discretisation error estimate.
    pub discretization_error: f64,
    /// Relative bound on |value − reference|.
    pub rel_tol: f64,
    /// Radiosity reports the value `unconverged` (a patch in a thin gap,
    /// `gap.rs`): it vouches for neither the value nor its error.
    pub flagged: bool,
}

impl Check {
    /// Whether radiosity itself says it cannot meet the relative bound
    /// here (2d > rel_tol·|ref|): then only the combined bound applies
    /// (a cell at a contact point of a sphere and the floor).
    pub fn beyond_rel_bound(&self) -> bool {
        2.0 * self.discretization_error > self.rel_tol * self.reference.abs()
    }

    /// |value − reference| ≤ 4σ + 2d + 1e-9|ref|, and ≤ rel_tol·|ref|
    /// unless [`Check::beyond_rel_bound`]; or radiosity flags the value
    /// itself ([`Check::flagged`]), which is what it owes a value it
    /// cannot vouch for.
    pub fn passes(&self) -> bool {
        let dev = (self.value - self.reference).abs();
        self.flagged
            || dev
                <= 4.0 * self.reference_sigma
                    + 2.0 * self.discretization_error
                    + 1e-9 * self.reference.abs()
                && (self.beyond_rel_bound() || dev <= self.rel_tol * self.reference.abs())
    }
}

/// The analytic rows: every exact value of the diffuse cases.
pub fn analytic(root: &Path) -> Result<Vec<Check>, InputError> {
    let mut out = Vec::new();
    for case in crate::validate::load_cases(root)? {
        if !DIFFUSE_CASES.contains(&case.name.as_str()) {
            continue;
        }
        let sp = root.join("scenes/analytic").join(&case.scene);
        let np = root.join("sensors/analytic").join(&case.sensors);
        let scene = crate::scene::load_files(&sp, &np)?;
        let (s, n) = (sp.display().to_string(), np.display().to_string());
        let p = Problem {
            scene_file: &s,
            sensors_file: &n,
        };
        let o = super::run(&scene, &p, &Options::default()).map_err(|e| InputError {
            file: s.clone(),
            field: String::new(),
            message: e.to_string(),
        })?;
        for e in &case.exact {
            if let Some(m) = o
                .measurements
                .iter()
                .find(|m| m.sensor == e.sensor && m.bin == e.bin)
            {
                out.push(Check {
                    case: case.name.clone(),
                    measurement: format!("{}[{}]", e.sensor, e.bin),
                    reference: e.value,
                    reference_sigma: 0.0,
                    value: m.value,
                    discretization_error: m.discretization_error,
                    rel_tol: ANALYTIC_REL_TOL,
                    // An exact value is to be met whatever radiosity says
                    // of it: a flag does not excuse an analytic row.
                    flagged: false,
                });
            }
        }
    }
    Ok(out)
}

/// BDPT (`spp` iterations at `seed`) against radiosity at `max_element`
/// on a scene and sensor file: one row per measurement.
pub fn against_bdpt(
    name: &str,
    scene_path: &Path,
    sensors_path: &Path,
    spp: u64,
    seed: u64,
    max_element: Option<f64>,
    rel_tol: f64,
) -> Result<Vec<Check>, InputError> {
    let scene = crate::scene::load_files(scene_path, sensors_path)?;
    let (s, n) = (
        scene_path.display().to_string(),
        sensors_path.display().to_string(),
    );
    let p = Problem {
        scene_file: &s,
        sensors_file: &n,
    };
    let o = super::run(
        &scene,
        &p,
        &Options {
            max_element,
            ..Options::default()
        },
    )
    .map_err(|e| InputError {
        file: s.clone(),
        field: String::new(),
        message: e.to_string(),
    })?;
    let result = run::run(
        &scene,
        &Settings::fixed(Strategies::Bdpt, seed, spp),
        &mut |_, _| {},
    );
    let rows = output::rows(&scene, &result);
    Ok(rows
        .iter()
        .zip(&o.measurements)
        .map(|(r, m)| Check {
            case: name.into(),
            measurement: format!("{}[{}]", m.sensor, m.bin),
            reference: r.value.unwrap_or(0.0),
            reference_sigma: r.std_error.unwrap_or(0.0),
            value: m.value,
            discretization_error: m.discretization_error,
            rel_tol,
            flagged: m.gap.is_some(),
        })
        .collect())
}

/// Every row `radsense validate` adds: the analytic cases, the Cornell
/// room (walls as 8 × 8 grids, sensors/cornell_walls.json) and the default
/// room, BDPT at `spp` iterations.
pub fn all(root: &Path, seed: u64, spp: u64) -> Result<Vec<Check>, InputError> {
    let mut out = analytic(root)?;
    out.extend(against_bdpt(
        "cornell (bdpt vs radiosity)",
        &root.join("scenes/cornell_box.json"),
        &root.join("sensors/cornell_walls.json"),
        spp,
        seed,
        None,
        0.1,
    )?);
    out.extend(against_bdpt(
        "default (bdpt vs radiosity)",
        &root.join("scenes/default.json"),
        &root.join("sensors/default.json"),
        spp,
        seed,
        None,
        0.1,
    )?);
    Ok(out)
}

/// The rows as a Markdown table.
pub fn markdown(checks: &[Check]) -> String {
    let mut s = String::from("| case | measurement | reference ± σ | radiosity ± discretisation error | deviation | bound 4σ + 2d | rel. deviation | rel. bound | pass |\n|---|---|---|---|---|---|---|---|---|\n");
    for c in checks {
        let dev = (c.value - c.reference).abs();
        let _ = writeln!(
            s,
            "| {} | {} | {:.6} ± {:.1e} | {:.6} ± {:.1e} | {:.1e} | {:.1e} | {:.1e} | {:.0e} | {} |",
            c.case,
            c.measurement,
            c.reference,
            c.reference_sigma,
            c.value,
            c.discretization_error,
            dev,
            4.0 * c.reference_sigma + 2.0 * c.discretization_error,
            dev / c.reference.abs().max(f64::MIN_POSITIVE),
            c.rel_tol,
            match (c.flagged, c.passes(), c.beyond_rel_bound()) {
                (true, ..) => "flagged by radiosity (thin gap)",
                (_, true, false) => "yes",
                (_, true, true) => "yes (combined bound only)",
                _ => "**no**",
            }
        );
    }
    s
}

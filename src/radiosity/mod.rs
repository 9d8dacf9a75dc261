//! Radiosity: view factors between surfaces and a deterministic solution
//! of (I − ρF)B = E for scenes whose surfaces are all diffuse, answering
//! every sensor of the measurement vector with a discretisation-error
//! estimate from one refinement (docs/radiosity.md).
//!
//! - `exact.rs`: closed forms (Howell C-11, C-14, C-41, B-13; Lambert's
//!   contour formula; polygon solid angles).
//! - Gauss–Legendre rules: `crate::math::quadrature` (shared with the spectra).
//! - `element.rs`, `mesh.rs`: elements and the mesh with its halving.
//! - `context.rs`: what the integrals need of the scene (occlusion, balls);
//!   `formfactor.rs`: view factors with visibility and error estimates.
//! - `direct.rs`: direct light from point, spot, goniometric, directional lights and
//!   the environment.
//! - `solve.rs`: nalgebra LU, CG; `system.rs`: assembling both levels.
//! - `gather.rs`: the sensors' answers; `viewfactors.rs`: the
//!   `viewfactors` command's matrix; `report.rs`: outputs.

pub mod bench;
pub mod context;
pub mod direct;
pub mod element;
pub mod exact;
pub mod formfactor;
pub mod gap;
pub mod gather;
pub mod mesh;
pub use crate::math::quadrature;
pub mod report;
pub mod solve;
pub mod spectral;
pub mod system;
pub mod verify;
pub mod viewfactors;

use crate::scene::{InputError, Scene};
pub use solve::Method;

/// The files a problem came from, for messages.
#[derive(Clone, Copy, Debug)]
pub struct Problem<'a> {
    /// Scene file name.
    pub scene_file: &'a str,
    /// Sensor file name.
    pub sensors_file: &'a str,
}

/// Settings of a radiosity run.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    /// Largest coarse element [m]; `None`: 1/8 of the scene's diagonal.
    /// The reported solution uses its halving.
    pub max_element: Option<f64>,
    /// Dense LU, CG, or by size.
    pub method: Method,
    /// Memory budget for the form-factor matrix [bytes].
    pub memory_limit: u64,
    /// Relative target for each view factor's quadrature error.
    pub target_rel: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            max_element: None,
            method: Method::Auto,
            memory_limit: solve::DEFAULT_MEMORY_LIMIT,
            target_rel: 1e-3,
        }
    }
}

/// One answered measurement.
#[derive(Clone, Debug)]
pub struct Measurement {
    /// Sensor (group) name.
    pub sensor: String,
    /// Bin.
    pub bin: u32,
    /// Value from the fine mesh (its unit).
    pub value: f64,
    /// Estimate of |value − exact|: |v_fine − v_coarse| plus the gather's
    /// quadrature estimate (same unit). Not a standard error.
    pub discretization_error: f64,
    /// Unit symbol.
    pub unit: &'static str,
    /// The thin gap the measured surface lies in [m], if any (`gap.rs`):
    /// the value and its error cannot be trusted.
    pub gap: Option<f64>,
}

/// A radiosity run's result.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// Per measurement, in sensor and bin order.
    pub measurements: Vec<Measurement>,
    /// The coarse element size used [m].
    pub max_element: f64,
    /// Fine and coarse element counts.
    pub elements: (usize, usize),
    /// Unknowns (element sides) of the fine and coarse systems.
    pub unknowns: (usize, usize),
    /// "lu" or "cg" for the fine system.
    pub method: &'static str,
    /// Residuals of the fine and coarse solves.
    pub residual: (f64, f64),
    /// CG iterations of the fine solve.
    pub iterations: usize,
    /// Largest view-factor error estimate (relative to the smaller area).
    pub form_factor_error: f64,
    /// Seconds: form factors, solves, gathers, total.
    pub seconds: [f64; 4],
    /// Bytes of the fine form-factor matrix.
    pub matrix_bytes: u64,
}

/// Failure of a radiosity run: bad input (exit 2) or a refusal (too
/// large; also exit 2, the options can fix it).
#[derive(Debug)]
pub enum Error {
    /// Input the method cannot handle, naming file and field.
    Input(InputError),
    /// The problem is too large for the chosen method.
    Refused(String),
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Error::Input(e) => write!(f, "{e}"),
            Error::Refused(s) => write!(f, "{s}"),
        }
    }
}

impl From<InputError> for Error {
    fn from(e: InputError) -> Self {
        Error::Input(e)
    }
}

/// The default coarse element size: 1/8 of the scene's diagonal [m].
pub fn default_max_element(scene: &Scene) -> f64 {
    2.0 * scene.lights.radius / 1.001 / 8.0
}

/// The note `--estimator auto` adds when every surface is diffuse
/// ([`applies`]).
pub const AUTO_NOTE: &str = "--estimator auto: every surface is diffuse, so --estimator radiosity also applies: deterministic values with a discretisation error instead of a standard error, often in a fraction of the time (docs/radiosity.md); auto chose among bdpt, path and light";

/// Whether `--estimator radiosity` can solve the scene: every surface
/// diffuse and uniform (the check [`run`] makes before meshing; every
/// sensor type is answerable, inside spheres too).
pub fn applies(scene: &Scene, p: &Problem) -> Result<(), Error> {
    mesh::reflectances(scene, p)?;
    Ok(())
}

/// Solve the scene and answer every sensor.
pub fn run(scene: &Scene, p: &Problem, o: &Options) -> Result<Outcome, Error> {
    run_sharing(scene, p, o, &mut None)
}

/// [`run`], with the form factors in `shared`: computed into it when it
/// is empty, reused when not. Reuse is for a scene of the same geometry
/// and sensors, whose mesh is the same: another band of a spectral scene
/// (`spectral.rs`), where only reflectances and lights differ.
pub fn run_sharing(
    scene: &Scene,
    p: &Problem,
    o: &Options,
    shared: &mut Option<system::Exchange>,
) -> Result<Outcome, Error> {
    let t0 = std::time::Instant::now();
    mesh::reflectances(scene, p)?;
    let max_element = o.max_element.unwrap_or_else(|| default_max_element(scene));
    if !(max_element.is_finite() && max_element > 0.0) {
        return Err(Error::Input(InputError {
            file: "--max-element".into(),
            field: String::new(),
            message: format!("expected a positive length in metres, got {max_element}"),
        }));
    }
    let coarse = mesh::count(scene, max_element);
    if solve::Packed::bytes(4 * coarse) > o.memory_limit {
        return Err(Error::Refused(format!(
            "--max-element {max_element} m gives {} elements at the halved mesh: the form-factor matrix would need at least {:.1} GB (limit {:.1} GB); use a larger --max-element",
            4 * coarse,
            solve::Packed::bytes(4 * coarse) as f64 / 1e9,
            o.memory_limit as f64 / 1e9
        )));
    }
    let mesh = mesh::build(scene, p, max_element)?;
    let mut ctx = context::Ctx::new(&scene.geometry, o.target_rel, 1e-9, 8);
    // Occluded pairs: at most orders 2 and 4 (272 shadow rays per pair).
    ctx.max_order_occluded = 4;
    let exchange = match shared.take() {
        Some(x) => x,
        None => system::exchange(&ctx, &mesh, o.memory_limit).map_err(|r| Error::Refused(r.0))?,
    };
    let solved = system::solve_with(&ctx, scene, &mesh, &exchange, o.method, o.memory_limit)
        .map_err(|r| Error::Refused(r.0))?;
    let exchange = shared.insert(exchange);
    let t2 = std::time::Instant::now();
    // Gathers are linear in the element count: a tighter target.
    let gctx = context::Ctx::new(&scene.geometry, 1e-6, 1e-12, 32);
    let g = gather::Gather {
        ctx: &gctx,
        scene,
        mesh: &mesh,
        solved: &solved,
        gaps: &exchange.gaps,
    };
    let mut measurements = Vec::new();
    for group in &scene.sensors {
        for (bin, a) in g.group(group).into_iter().enumerate() {
            measurements.push(Measurement {
                sensor: group.name.clone(),
                bin: bin as u32,
                value: a.fine,
                discretization_error: (a.fine - a.coarse).abs() + a.quadrature,
                unit: group.unit.symbol(),
                gap: a.gap,
            });
        }
    }
    Ok(Outcome {
        measurements,
        max_element,
        elements: (mesh.elems.len(), mesh.coarse_count),
        unknowns: (solved.fine.unknowns, solved.coarse.unknowns),
        method: solved.fine.solution.method,
        residual: (
            solved.fine.solution.residual,
            solved.coarse.solution.residual,
        ),
        iterations: solved.fine.solution.iterations,
        form_factor_error: solved.ff_error,
        seconds: [
            solved.ff_seconds,
            solved.solve_seconds,
            t2.elapsed().as_secs_f64(),
            t0.elapsed().as_secs_f64(),
        ],
        matrix_bytes: solved.matrix_bytes,
    })
}

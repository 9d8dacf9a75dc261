//! Bidirectional path tracing over all (s, t) strategies with MIS
//! (THEORY.md §6–7). Path tracing (s ≤ 1) and light tracing (t ≤ 1) are
//! subsets of the same strategies, with their own exact MIS weights.

pub mod connect;
pub mod mis;
pub mod vertex;
pub mod walk;

use crate::math::sampler::{Sampler, Side};
use crate::scene::Scene;
use mis::MisScratch;
use vertex::{Densities, Vertex};
use walk::{walk, WalkStart};

/// Which (s, t) strategies an estimator uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Strategies {
    /// All strategies.
    Bdpt,
    /// Path tracing with next-event estimation: s ∈ {0, 1}.
    Path,
    /// Light tracing: t ∈ {0, 1}.
    Light,
}

impl Strategies {
    /// Whether strategy (s, t) belongs to the subset.
    #[inline]
    pub fn allows(self, s: usize, t: usize) -> bool {
        match self {
            Strategies::Bdpt => true,
            Strategies::Path => s <= 1,
            Strategies::Light => t <= 1,
        }
    }

    /// Name used on the command line and in outputs.
    pub fn name(self) -> &'static str {
        match self {
            Strategies::Bdpt => "bdpt",
            Strategies::Path => "path",
            Strategies::Light => "light",
        }
    }
}

/// MIS heuristic (Veach 1997 §9.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Heuristic {
    /// w_i = p_i / Σ p_k.
    Balance,
    /// w_i = p_i² / Σ p_k².
    Power,
}

/// Estimator settings.
#[derive(Clone, Copy, Debug)]
pub struct Estimator {
    /// Strategy subset.
    pub strategies: Strategies,
    /// MIS heuristic.
    pub heuristic: Heuristic,
    /// Maximum number of scattering vertices (bounces) s + t − 2; `None`
    /// for unbounded (Russian roulette only, unbiased).
    pub max_depth: Option<u32>,
    /// Use only this one (s, t) strategy with weight 1 (for verification:
    /// each strategy alone must converge to the same answer).
    pub only: Option<(usize, usize)>,
}

impl Estimator {
    /// Whether (s, t) is evaluated at all.
    #[inline]
    fn evaluates(&self, s: usize, t: usize) -> bool {
        if s + t < 2 {
            return false;
        }
        if let Some(d) = self.max_depth {
            if s + t - 2 > d as usize {
                return false;
            }
        }
        match self.only {
            Some(st) => st == (s, t),
            None => self.strategies.allows(s, t),
        }
    }

    /// Whether strategy (s, t) could ever be evaluated (for sizing walks).
    fn may_use(&self, s_min: usize, t_min: usize) -> bool {
        match self.only {
            Some((s, t)) => s >= s_min && t >= t_min,
            None => match self.strategies {
                Strategies::Bdpt => true,
                Strategies::Path => s_min <= 1,
                Strategies::Light => t_min <= 1,
            },
        }
    }
}

/// Event counts of a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Rays cast (closest-hit and shadow).
    pub rays: u64,
    /// Contributions that were NaN or infinite (dropped, reported).
    pub nonfinite: u64,
    /// Subpaths cut at the safety length cap.
    pub truncated: u64,
}

impl Counters {
    /// Add another set of counts.
    pub fn add(&mut self, o: &Counters) {
        self.rays += o.rays;
        self.nonfinite += o.nonfinite;
        self.truncated += o.truncated;
    }
}

/// Per-thread buffers reused across paths: the hot loop allocates nothing.
#[derive(Default)]
pub struct Scratch {
    eye: Vec<Vertex>,
    light: Vec<Vertex>,
    mis: MisScratch,
}

/// Trace one eye subpath in bin `bin` of sensor group `group` and one light
/// subpath, evaluate every strategy and hand each contribution (bin, value)
/// to `splat`. Values are per-iteration estimates of the bins' responses
/// before the division by the group's bin count (done by the caller).
#[allow(clippy::too_many_arguments)]
pub fn trace_pair(
    scene: &Scene,
    est: &Estimator,
    group: u32,
    bin: u32,
    sampler: &mut Sampler,
    scratch: &mut Scratch,
    counters: &mut Counters,
    splat: &mut impl FnMut(u32, f64),
) {
    let g = &scene.sensors[group as usize];
    let dens = Densities {
        scene,
        group: g,
        bin,
    };
    let max_vertices = est.max_depth.map_or(usize::MAX, |d| d as usize + 2);
    let Scratch { eye, light, mis } = scratch;
    eye.clear();
    light.clear();

    // Eye subpath: z₀ in this bin, then a walk in radiance mode.
    let (u_pos, u_extra) = sampler.sensor_point();
    let z0p = g.sample_in_bin(bin, u_pos, u_extra);
    eye.push(Vertex::sensor(&z0p, bin, g.delta_direction()));
    if est.may_use(0, 2) {
        if let Some(ds) = g.sample_dir(bin, &z0p, sampler.sensor_dir()) {
            let cos = crate::endpoint::abs_cos(z0p.n, ds.w);
            let start = WalkStart {
                origin: z0p.p,
                from: z0p.prim,
                dir: ds.w,
                beta: eye[0].beta * ds.value * cos / ds.pdf,
                pdf_dir: if g.delta_direction() { 0.0 } else { ds.pdf },
                first_area_factor: None,
            };
            walk(
                scene,
                sampler,
                Side::Eye,
                start,
                max_vertices,
                eye,
                counters,
            );
        }
    }

    // Light subpath (only when a strategy with s ≥ 2 may be used). Its
    // last vertex at the depth limit serves only t = 0, a light path
    // landing on the sensor: without an intersectable sensor that ray is
    // not traced.
    if est.may_use(2, 0) {
        let light_max = if g.intersectable_shape().is_some() {
            max_vertices
        } else {
            max_vertices.saturating_sub(1)
        };
        connect::start_light_subpath(scene, sampler, light_max, light, counters);
    }

    // The per-vertex partial sums of the recursive MIS weight.
    if est.only.is_none() && est.strategies == Strategies::Bdpt {
        mis::prepare(eye, g.intersectable_shape().is_some(), est.heuristic);
        if let Some(y0) = light.first() {
            let hittable = dens.light_hittable(y0);
            mis::prepare(light, hittable, est.heuristic);
        }
    }
    let mut emit = |b: u32, v: f64, counters: &mut Counters| {
        if v.is_finite() {
            if v != 0.0 {
                splat(b, v);
            }
        } else {
            counters.nonfinite += 1;
        }
    };

    let ctx = connect::Ctx {
        scene,
        est,
        dens: &dens,
        group: g,
    };
    for t in 1..=eye.len() {
        let s_max = light.len().max(1);
        for s in 0..=s_max {
            if !est.evaluates(s, t) {
                continue;
            }
            if let Some((b, v)) = ctx.connect(light, eye, s, t, sampler, mis, counters) {
                emit(b, v, counters);
            }
        }
    }
    // t = 0: the light subpath itself lands on an intersectable sensor.
    if g.intersectable_shape().is_some() {
        for s in 2..=light.len() {
            if !est.evaluates(s, 0) {
                continue;
            }
            if let Some((b, v)) = ctx.hit_sensor(light, eye, s, mis) {
                emit(b, v, counters);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    //! The recursive MIS weight against the explicit reference weight, on
    //! every connection of the paths of every shipped scene.

    use super::*;
    use std::path::Path;

    fn scenes() -> Vec<(String, Scene)> {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut out = Vec::new();
        let mut pairs: Vec<(String, String)> = vec![
            ("scenes/default.json".into(), "sensors/default.json".into()),
            (
                "scenes/cornell_box.json".into(),
                "sensors/cornell_box.json".into(),
            ),
            ("scenes/cornell.json".into(), "sensors/cornell.json".into()),
        ];
        let mut names: Vec<String> = std::fs::read_dir(root.join("sensors/analytic"))
            .expect("sensors/analytic")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        for n in names {
            pairs.push((
                format!("scenes/analytic/{n}"),
                format!("sensors/analytic/{n}"),
            ));
        }
        for (sc, se) in pairs {
            let scene = crate::cli::load_files(&root.join(&sc), &root.join(&se)).expect(&sc);
            out.push((sc, scene));
        }
        // Cameras of every kind, the lens in the scene, meters, fluence.
        let sensors = r#"{ "sensors": [
          { "name": "lens", "type": "thin_lens", "position": [0, -0.9, 1.0], "look_at": [0, 0.5, 0.8],
            "up": [0, 0, 1], "fov_deg": 80, "resolution": [4, 3], "aperture_radius": 0.1,
            "focus_distance": 1.2, "lens_in_scene": true },
          { "name": "film", "type": "thin_lens", "position": [0, -0.9, 1.0], "look_at": [0, 0.5, 0.8],
            "up": [0, 0, 1], "resolution": [4, 3], "aperture_radius": 0.05, "focus_distance": 1.2,
            "quantity": "irradiance", "focal_length": 0.05, "film_size": [0.036, 0.024] },
          { "name": "pinhole", "type": "thin_lens", "position": [0, -0.9, 1.0], "look_at": [0, 0.5, 0.8],
            "up": [0, 0, 1], "fov_deg": 60, "resolution": [4, 3] } ] }"#;
        let text = std::fs::read_to_string(root.join("scenes/default.json")).expect("default");
        let scene = crate::cli::load_texts(&text, "default", sensors, "cameras").expect("cameras");
        out.push(("default + cameras".into(), scene));
        out
    }

    #[test]
    fn fast_weights_equal_the_reference() {
        let mut total = 0;
        for (name, scene) in scenes() {
            for strategies in [Strategies::Bdpt, Strategies::Path, Strategies::Light] {
                for heuristic in [Heuristic::Balance, Heuristic::Power] {
                    let est = Estimator {
                        strategies,
                        heuristic,
                        max_depth: None,
                        only: None,
                    };
                    let mut scratch = Scratch::default();
                    let mut counters = Counters::default();
                    for group in 0..scene.sensors.len() as u32 {
                        let bins = scene.sensors[group as usize].bins();
                        for it in 0..1000u64 {
                            let bin = (it % bins as u64) as u32;
                            let mut sampler = Sampler::new(&[9, group as u64, it], None);
                            trace_pair(
                                &scene,
                                &est,
                                group,
                                bin,
                                &mut sampler,
                                &mut scratch,
                                &mut counters,
                                &mut |_, _| {},
                            );
                        }
                    }
                    let (n, worst) = scratch.mis.checked;
                    assert!(
                        worst < 1e-9,
                        "{name} {} {heuristic:?}: fast and reference weights differ by {worst:e} (relative) over {n} connections",
                        strategies.name()
                    );
                    println!(
                        "{name} {} {heuristic:?}: {n} connections, worst {worst:e}",
                        strategies.name()
                    );
                    total += n;
                }
            }
        }
        assert!(total > 100_000, "only {total} connections checked");
    }
}

//! Benchmarks (`radsense bench`): throughput and efficiency of the
//! estimators, measured on embedded cases so that the command runs
//! anywhere. The figures are recorded in docs/performance.md.
//!
//! - [`sensors`]: the parallel squares and the default room, every
//!   estimator and sampler: paths/s, rays/s and the efficiency
//!   1/(σ_rel² t).
//! - [`camera`]: the Cornell-box camera, throughput and equal-time error.

mod camera;

pub use camera::{camera, cornell_camera, image_error, ImageError};

use crate::estimator::Strategies;
use crate::math::sampler::SamplerKind;
use crate::run::{self, Settings, Stop};
use crate::scene::load::{
    load_texts, DEFAULT_SCENE, DEFAULT_SENSORS, SQUARES_SCENE, SQUARES_SENSORS,
};
use crate::scene::InputError;

/// Settings for one benchmark run.
pub fn settings(strategies: Strategies, seed: u64, stop: Stop, max_depth: Option<u32>) -> Settings {
    let mut s = Settings::fixed(strategies, seed, 1);
    s.stop = stop;
    s.estimator.max_depth = max_depth;
    s
}

/// The sensor benchmark: the parallel squares at `spp` iterations and the
/// default room at `spp`/200 (at least 64), each with bdpt, path and light
/// on the Sobol' sampler and bdpt on the independent one; one line per run
/// handed to `out`, which returns false to stop early (a closed pipe).
pub fn sensors(spp: u64, out: &mut dyn FnMut(String) -> bool) -> Result<(), InputError> {
    let cases: [(&str, &str, &str, u64); 2] = [
        ("parallel_squares", SQUARES_SCENE, SQUARES_SENSORS, spp),
        (
            "default",
            DEFAULT_SCENE,
            DEFAULT_SENSORS,
            (spp / 200).max(64),
        ),
    ];
    for (name, st, nt, spp) in cases {
        let scene = load_texts(st, name, nt, name)?;
        for (strategies, sampler) in [
            (Strategies::Bdpt, SamplerKind::Sobol),
            (Strategies::Path, SamplerKind::Sobol),
            (Strategies::Light, SamplerKind::Sobol),
            (Strategies::Bdpt, SamplerKind::Independent),
        ] {
            let mut settings = Settings::fixed(strategies, 1, spp);
            settings.sampler = sampler;
            let r = run::run(&scene, &settings, &mut |_, _| {});
            let t = &r.groups[0].tally;
            let (v, e) = (t.mean(0), t.std_error(0));
            let rel = if v != 0.0 { e / v.abs() } else { f64::NAN };
            let eff = 1.0 / (rel * rel * r.time_s);
            let open = out(format!(
                "{name:<17} {:<5} {:<11} spp {spp:>9}  {:>6.2} s  {:>9.3e} paths/s  {:>9.3e} rays/s  {}[0] = {v:.6} ± {e:.2e} (rel {rel:.2e})  efficiency 1/(rel² t) = {eff:.3e} /s  → rel 1e-4 in {:.2} s",
                strategies.name(),
                format!("{sampler:?}").to_lowercase(),
                r.time_s,
                r.paths as f64 / r.time_s,
                r.counters.rays as f64 / r.time_s,
                scene.sensors[0].name,
                1e8 / eff
            ));
            if !open {
                return Ok(());
            }
        }
    }
    Ok(())
}

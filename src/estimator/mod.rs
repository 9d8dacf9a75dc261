//! Bidirectional path tracing over all (s, t) strategies with MIS
//! (docs/theory.md §6–7). Path tracing (s ≤ 1) and light tracing (t ≤ 1) are
//! subsets of the same strategies, with their own exact MIS weights.

mod bands;
pub mod connect;
mod hits;
pub mod mis;
pub mod subpath;
pub mod vertex;
pub mod walk;

use crate::math::sampler::{Sampler, SetMask, Side, ALL_SETS};
use crate::scene::Scene;
use std::cell::RefCell;
use subpath::Subpaths;
use vertex::{Densities, Vertex};
use walk::Reach;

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

    /// The first vertex of a `side` subpath (the endpoint is 0, the first
    /// surface vertex 1) at which Russian roulette may end the walk
    /// (docs/theory.md §9, "Delayed roulette"). Eye subpaths of path
    /// tracing and of BDPT always make their first two bounces, which
    /// carry most of a camera's variance, and light subpaths play roulette
    /// from their first bounce: in BDPT a longer light subpath costs a
    /// connection to every eye vertex, so the delay there costs more than
    /// it saves (docs/performance.md, "The Russian-roulette question").
    /// Light tracing keeps roulette from the first bounce on both sides.
    #[inline]
    pub fn roulette_from(self, side: Side) -> usize {
        match (self, side) {
            (Strategies::Bdpt | Strategies::Path, Side::Eye) => 3,
            _ => 1,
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

    /// The names [`Strategies::from_name`] accepts, for error messages.
    pub const NAMES: [&'static str; 3] = ["bdpt", "path", "light"];

    /// The strategies called `name` (the inverse of [`Strategies::name`]).
    pub fn from_name(name: &str) -> Option<Self> {
        [Strategies::Bdpt, Strategies::Path, Strategies::Light]
            .into_iter()
            .find(|s| s.name() == name)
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

impl Heuristic {
    /// The names [`Heuristic::from_name`] accepts, for error messages.
    pub const NAMES: [&'static str; 2] = ["balance", "power"];

    /// Name used on the command line and in outputs.
    pub fn name(self) -> &'static str {
        match self {
            Heuristic::Balance => "balance",
            Heuristic::Power => "power",
        }
    }

    /// The heuristic called `name` (the inverse of [`Heuristic::name`]).
    pub fn from_name(name: &str) -> Option<Self> {
        [Heuristic::Balance, Heuristic::Power]
            .into_iter()
            .find(|h| h.name() == name)
    }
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

    /// The leading sampler sets a pair of this estimator reads
    /// (`math::sampler`: set 0 and 1 the sensor point and direction and
    /// next-event estimation at the sensor, 2 and 3 the light subpath's
    /// start, 3 and 4 light tracing from the first light vertex, 4 the
    /// first eye bounce, 5 next-event estimation and roulette at the first
    /// eye vertex, 6 the first light bounce). The others are not computed
    /// ([`SetMask`]): path tracing traces no light subpath (sets 2, 3, 6),
    /// light tracing no eye walk (set 5). A single strategy run alone may
    /// trace both subpaths whatever the subset: all sets.
    pub fn sampler_sets(&self) -> SetMask {
        match (self.only, self.strategies) {
            (None, Strategies::Path) => 0b011_0011,
            (None, Strategies::Light) => 0b101_1111,
            _ => ALL_SETS,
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
    /// Subpaths ended after [`walk::MAX_LOSSLESS_BOUNCES`] lossless
    /// specular bounces in a row (light trapped by total internal
    /// reflection).
    pub trapped: u64,
}

impl Counters {
    /// Add another set of counts.
    pub fn add(&mut self, o: &Counters) {
        self.rays += o.rays;
        self.nonfinite += o.nonfinite;
        self.truncated += o.truncated;
        self.trapped += o.trapped;
    }
}

/// Per-thread buffers reused across paths: the hot loop allocates nothing.
#[derive(Default)]
pub struct Scratch {
    eye: Vec<Vertex>,
    light: Vec<Vertex>,
    /// 1 and the s ≥ 2 whose light vertex y_{s−1} can end a connecting
    /// edge (for light subpaths longer than [`LIST_ENDS_FROM`]).
    light_ends: Vec<usize>,
    /// 1, 2, 3, …: every s, for shorter light subpaths.
    ramp: Vec<usize>,
    weights: RefCell<AllWeights>,
    /// The band throughput vectors (a scene whose bands share paths).
    bands: bands::BandScratch,
}

/// The buffers of [`mis::reference::weights`] and its result for the
/// contribution at hand.
#[derive(Default)]
pub(crate) struct AllWeights {
    mis: mis::reference::MisScratch,
    out: Vec<f64>,
}

/// Paths of at most this many vertices (two bounces) carry the MIS weight
/// of every strategy when [`Tracer::trace_pair`] is asked for them: the
/// strategies the run's diagnostics follow one by one (docs/physics.md,
/// "Diagnostics").
pub const WEIGHED_MAX_VERTICES: usize = 4;

/// One weighted contribution f/p · w of strategy (s, t) to a bin, before
/// the division by the group's bin count.
#[derive(Clone, Copy, Debug)]
pub struct Contribution<'a> {
    /// The bin it lands in.
    pub bin: u32,
    /// The weighted contribution, finite and non-zero, in the bin's unit.
    pub value: f64,
    /// Light-subpath vertices of the strategy.
    pub s: usize,
    /// Eye-subpath vertices of the strategy.
    pub t: usize,
    /// When asked for and the path has at most [`WEIGHED_MAX_VERTICES`]
    /// vertices: the MIS weight w[s′] that every strategy s′ = 0 … s + t
    /// gives this path (0 where it cannot make it; they sum to 1); empty
    /// otherwise, and for a strategy run alone (`--strategy`).
    pub weights: &'a [f64],
    /// In a scene whose bands share paths (`scene/bands.rs`): per band,
    /// the factor that turns `value` into that band's contribution
    /// (`estimator/bands.rs`); empty otherwise.
    pub bands: &'a [f64],
}

/// Hand `splat` contribution `c` with the band ratios in `bands` (and
/// the weights of all strategies, if asked for): a scene whose bands share
/// paths.
#[inline(never)]
fn splat_bands(
    splat: &mut impl FnMut(&Contribution),
    c: Contribution,
    weights: Option<&RefCell<AllWeights>>,
    bands: &RefCell<Vec<f64>>,
) {
    let ratios = bands.borrow();
    let all = weights.map(RefCell::borrow);
    splat(&Contribution {
        weights: all.as_ref().map_or(&[], |a| &a.out),
        bands: &ratios,
        ..c
    });
}

/// Light subpaths longer than this are joined through the list of their
/// vertices that can end an edge; shorter ones try every s.
const LIST_ENDS_FROM: usize = 16;

/// An estimator at work on a scene: traces pairs of subpaths.
pub struct Tracer<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// Estimator settings.
    pub est: &'a Estimator,
}

/// Which pair [`Tracer::trace_pair`] traces, and what it reports.
#[derive(Clone, Copy, Debug)]
pub struct Pair {
    /// Sensor group (sensor-file order).
    pub group: u32,
    /// Bin of the group the eye subpath starts in.
    pub bin: u32,
    /// Whether short paths' contributions carry the weights of all their
    /// strategies ([`Contribution::weights`]; the run's MIS-share record).
    pub all_weights: bool,
}

impl Tracer<'_> {
    /// Trace one eye subpath in `pair`'s bin and one light subpath,
    /// evaluate every strategy and hand each non-zero finite contribution
    /// to `splat`. Values are per-iteration estimates of the bins'
    /// responses before the division by the group's bin count (done by the
    /// caller). Inlined into the run's one call site: the per-pair loop is
    /// the hot loop, and the call's cost is measurable
    /// (docs/performance.md).
    #[inline(always)]
    pub fn trace_pair(
        &self,
        pair: Pair,
        sampler: &mut Sampler,
        scratch: &mut Scratch,
        counters: &mut Counters,
        splat: &mut impl FnMut(&Contribution),
    ) {
        let Pair {
            group,
            bin,
            all_weights,
        } = pair;
        let (scene, est) = (self.scene, self.est);
        let g = &scene.sensors[group as usize];
        let dens = Densities {
            scene,
            group: g,
            bin,
        };
        let max_vertices = est.max_depth.map_or(usize::MAX, |d| d as usize + 2);
        let Scratch {
            eye,
            light,
            light_ends,
            ramp,
            weights,
            bands: band_scratch,
        } = scratch;
        eye.clear();
        light.clear();

        // Eye subpath: z₀ in this bin, then a walk in radiance mode.
        let eye_paths = Subpaths {
            scene,
            reach: Reach {
                max_vertices,
                roulette_from: est.strategies.roulette_from(Side::Eye),
            },
        };
        eye_paths.eye(g, bin, est.may_use(0, 2), sampler, eye, counters);

        // Light subpath (only when a strategy with s ≥ 2 may be used). Its
        // last vertex at the depth limit serves only t = 0, a light path
        // landing on the sensor: without an intersectable sensor that ray is
        // not traced.
        if est.may_use(2, 0) {
            let light_paths = Subpaths {
                scene,
                reach: Reach {
                    max_vertices: if g.intersectable_shape().is_some() {
                        max_vertices
                    } else {
                        max_vertices.saturating_sub(1)
                    },
                    roulette_from: est.strategies.roulette_from(Side::Light),
                },
            };
            light_paths.light(sampler, light, counters);
        }

        // The per-vertex partial sums of the recursive MIS weight.
        if est.only.is_none() && est.strategies == Strategies::Bdpt {
            mis::prepare(eye, g.intersectable_shape().is_some(), est.heuristic);
            if let Some(y0) = light.first() {
                let hittable = dens.light_hittable(y0);
                mis::prepare(light, hittable, est.heuristic);
            }
        }
        // The band vectors' prefixes (docs/physics.md, "Spectra").
        let band_ctx = scene.band_tables.as_deref().map(|tables| {
            bands::prefix(scene, tables, eye, &mut band_scratch.eye);
            bands::prefix(scene, tables, light, &mut band_scratch.light);
            bands::BandCtx {
                tables,
                eye: &band_scratch.eye,
                light: &band_scratch.light,
                out: &band_scratch.out,
            }
        });
        let band_out = &band_scratch.out;
        let shared = band_ctx.is_some();
        let weights = &*weights;
        let mut emit = |b: u32, v: f64, s: usize, t: usize, counters: &mut Counters| {
            if v.is_finite() {
                if v != 0.0 {
                    let c = Contribution {
                        bin: b,
                        value: v,
                        s,
                        t,
                        weights: &[],
                        bands: &[],
                    };
                    if shared {
                        // Out of line: the grey loop stays as small as it was.
                        splat_bands(splat, c, all_weights.then_some(weights), band_out);
                    } else if all_weights {
                        let all = weights.borrow();
                        splat(&Contribution {
                            weights: &all.out,
                            ..c
                        });
                    } else {
                        splat(&c);
                    }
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
            all_weights: all_weights.then_some(weights),
            bands: band_ctx,
        };
        // Only vertices that can end an edge are joined (`Ctx::connect`
        // returns nothing for the others before it reads a random number):
        // a subpath trapped in glass is nearly all specular vertices, and
        // BDPT then costs its two walks plus the joins that can be made,
        // not the product of the two lengths (docs/theory.md §9, "Trapped
        // light").
        let s_max = light.len().max(1);
        let ends: &[usize] = if light.len() > LIST_ENDS_FROM {
            light_ends.clear();
            light_ends.push(1);
            light_ends.extend((2..=light.len()).filter(|&s| ctx.connectible(&light[s - 1])));
            light_ends
        } else {
            // Short subpaths: every s, from a ramp 1, 2, 3, … kept in the
            // scratch (filling a list would cost more than it saves).
            if ramp.len() < s_max {
                ramp.clear();
                ramp.extend(1..=LIST_ENDS_FROM.max(s_max));
            }
            &ramp[..s_max]
        };
        for t in 1..=eye.len() {
            // s = 0: the eye subpath itself found an emitter.
            if est.evaluates(0, t) {
                if let Some((b, v)) = ctx.hit_light(eye, t) {
                    emit(b, v, 0, t, counters);
                }
            }
            if t >= 2 && !ctx.connectible(&eye[t - 1]) {
                continue;
            }
            for &s in ends {
                if !est.evaluates(s, t) {
                    continue;
                }
                if let Some((b, v)) = ctx.connect(light, eye, s, t, sampler, counters) {
                    emit(b, v, s, t, counters);
                }
            }
        }
        // t = 0: the light subpath itself lands on an intersectable sensor.
        if g.intersectable_shape().is_some() {
            for s in 2..=light.len() {
                if !est.evaluates(s, 0) {
                    continue;
                }
                if let Some((b, v)) = ctx.hit_sensor(light, eye, s) {
                    emit(b, v, s, 0, counters);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests;

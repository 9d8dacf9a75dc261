//! Paths shared by the bands of a spectral scene (docs/physics.md,
//! "Spectra"). The scene's B bands differ only in their materials'
//! reflectances and their lights' emission, and in each band every BSDF is
//! linear or affine in its reflectance (`bsdf/band.rs`) and every light's
//! emission one number times a band-independent shape. So one scene
//! samples the paths of every band: the *sampling scene*, whose
//! reflectances and emissions are the largest over the bands. A path's
//! band-b contribution is its sampled contribution times the ratios
//! f_b/f at its vertices and L_b/L at its light (the band throughput
//! vector, `estimator/bands.rs`). The largest is positive wherever any
//! band is, so every band's paths are sampled (unbiased), and every ratio
//! is at most 1 (f grows with the reflectance, Schlick's F included): a
//! band's throughput never exceeds the sampled one, which Russian roulette
//! follows. With the mean instead, a band of albedo ρ_b > √ρ̄ in a closed
//! room has ratios (ρ_b/ρ̄)^k that roulette on ρ̄^k does not bound, and
//! infinite variance.
//!
//! A scene whose reflectance or emission varies over a surface by a
//! texture (glTF maps) has a different ratio at every point; such a scene
//! keeps one run per band.

use super::{InputError, Scene};
use crate::bsdf::Bsdf;
use crate::light::{Light, Lights};
use crate::math::distribution::Discrete;
use crate::sensor::response::Channel;
use crate::sensor::SensorKind;

/// The per-band factors of a sampling scene.
#[derive(Clone, Debug)]
pub struct BandTables {
    /// The bands B.
    pub count: usize,
    /// Per material × B: its reflectance in band b (dimensionless; 1 for
    /// a dielectric, which has none).
    pub reflectance: Vec<f64>,
    /// Per light × B: its emission in band b over the sampling scene's,
    /// L_b / max L (0 where the light emits in no band).
    pub emission: Vec<f64>,
}

impl BandTables {
    /// Material `m`'s reflectances, one per band.
    #[inline]
    pub fn reflectances(&self, m: u32) -> &[f64] {
        let b = self.count;
        &self.reflectance[m as usize * b..(m as usize + 1) * b]
    }

    /// Light `l`'s emission ratios, one per band.
    #[inline]
    pub fn emissions(&self, l: u32) -> &[f64] {
        let b = self.count;
        &self.emission[l as usize * b..(l as usize + 1) * b]
    }
}

/// The power of light `l` in band `b` [W per nm].
fn powers_of(band_lights: &[Vec<Light>], l: usize, b: usize, radius: f64) -> f64 {
    band_lights[b][l].power(radius)
}

/// Why a spectral scene cannot share paths between its bands.
pub fn unshareable(scene: &Scene) -> Option<&'static str> {
    if scene.bands.len() < 2 {
        return Some("it has one band");
    }
    if scene.maps.iter().any(Option::is_some) {
        return Some("a material varies over its surfaces by a texture");
    }
    if scene.lights.lights.iter().any(|l| l.scaled(1.0).is_none()) {
        return Some("a light's radiance varies over it by a texture");
    }
    None
}

/// The sampling scene of a spectral scene of `count` bands: `first` is
/// its scene at band 0, `load(b)` loads band b (only its materials and
/// lights are kept), and `channels` are each group's channels' weights
/// over the bands. It is `first` with every reflectance and emission
/// replaced by its largest value over the bands, with the [`BandTables`] that turn
/// its paths into every band's. `Ok(Err((first, why)))` gives `first`
/// back when the bands do not differ only as shared paths allow
/// ([`unshareable`], or a material whose other parameters differ).
pub fn sampling_scene(
    first: Scene,
    count: usize,
    load: &dyn Fn(usize) -> Result<Scene, InputError>,
    channels: &[Vec<Channel>],
) -> Result<Result<Scene, (Scene, String)>, InputError> {
    if let Some(why) = unshareable(&first) {
        return Ok(Err((first, why.into())));
    }
    if channels.iter().flatten().any(|c| c.weights.len() != count) {
        return Ok(Err((
            first,
            "a channel's weights do not span the bands".into(),
        )));
    }
    let mut materials: Vec<Vec<Bsdf>> = vec![first.materials.clone()];
    let mut band_lights: Vec<Vec<Light>> = vec![first.lights.lights.clone()];
    for b in 1..count {
        let scene = load(b)?;
        materials.push(scene.materials);
        band_lights.push(scene.lights.lights);
    }
    let mut scene = first;
    let lights_alike = band_lights
        .iter()
        .all(|l| l.len() == scene.lights.lights.len());
    if !lights_alike || materials.iter().any(|m| m.len() != scene.materials.len()) {
        return Ok(Err((
            scene,
            "the bands have different lights or materials".into(),
        )));
    }
    // Materials: the same but for the reflectance, in every band.
    let mut reflectance = Vec::with_capacity(scene.materials.len() * count);
    for (m, own) in scene.materials.iter().enumerate() {
        for band in &materials {
            let other = band[m];
            let r = other.reflectance().unwrap_or(1.0);
            if own.with_reflectance(r) != other {
                let why = format!("material {m} differs between bands beyond its reflectance");
                return Ok(Err((scene, why)));
            }
            reflectance.push(r);
        }
    }
    // Lights: power (linear in the one emission number) gives the ratios;
    // the band of most power is the sampling scene's light.
    let radius = scene.lights.radius;
    let mut emission = Vec::with_capacity(scene.lights.lights.len() * count);
    let mut lights = Vec::with_capacity(scene.lights.lights.len());
    for l in 0..scene.lights.lights.len() {
        let powers: Vec<f64> = band_lights.iter().map(|b| b[l].power(radius)).collect();
        let (top, &p_top) = powers
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .unwrap_or((0, &0.0));
        let Some(light) = band_lights[top][l].scaled(1.0) else {
            return Ok(Err((scene, "a light varies over it by a texture".into())));
        };
        lights.push(light);
        emission.extend(
            powers
                .iter()
                .map(|&p| if p_top > 0.0 { p / p_top } else { 0.0 }),
        );
    }
    for (m, material) in scene.materials.iter_mut().enumerate() {
        let r = &reflectance[m * count..(m + 1) * count];
        if material.reflectance().is_some() {
            *material = material.with_reflectance(r.iter().copied().fold(0.0, f64::max));
        }
    }
    // Lights are chosen with the mean of the bands' own selection
    // probabilities P_lb / Σ_l P_lb (a defensive mixture: each band's
    // choice has at least 1/B of its own density). By the sampling scene's
    // powers instead, a light that is dim in its brightest band but the
    // main light of another band would be chosen rarely, with weight
    // 1/pmf, and that band's estimate would have a heavy tail.
    let lights_n = lights.len();
    let mut select = vec![0.0; lights_n];
    for b in 0..count {
        let total: f64 = (0..lights_n)
            .map(|l| powers_of(&band_lights, l, b, radius))
            .sum();
        if total > 0.0 {
            for (l, w) in select.iter_mut().enumerate() {
                *w += powers_of(&band_lights, l, b, radius) / total;
            }
        }
    }
    let center = scene.lights.center;
    scene.lights = Lights::new(lights, center, radius);
    let mixture = Discrete::new(&select);
    // Where every band would choose alike (the same relative powers, as in
    // a spectrally flat scene), the sampling scene's own choice is that
    // choice, to the last bit.
    let alike = match (&scene.lights.select, &mixture) {
        (Some(own), Some(mix)) => (0..lights_n).all(|l| (own.pmf(l) - mix.pmf(l)).abs() <= 1e-12),
        (None, None) => true,
        _ => false,
    };
    if !alike {
        scene.lights.select = mixture;
    }
    // Which pixels see one uniform emitter follows from the sampling
    // scene's radiances (a lamp dark in band 0 is lit in another).
    for g in 0..scene.sensors.len() {
        if let SensorKind::Camera(cam) = &scene.sensors[g].kind {
            let uniform = scene.uniform_emitter_pixels(cam);
            scene.sensors[g].uniform_emitter = uniform;
        }
    }
    for (g, cs) in scene.sensors.iter_mut().zip(channels) {
        g.mix = cs
            .iter()
            .map(|c| {
                (0..count as u32)
                    .zip(c.weights.iter().copied())
                    .filter(|&(_, w)| w != 0.0)
                    .collect()
            })
            .collect();
    }
    scene.band_tables = Some(std::sync::Arc::new(BandTables {
        count,
        reflectance,
        emission,
    }));
    scene.band = None;
    Ok(Ok(scene))
}

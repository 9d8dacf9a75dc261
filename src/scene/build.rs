//! Validated descriptions → the runtime [`Scene`]: shapes into BVH
//! primitives, materials into BSDFs, emitters into lights, sensors into
//! groups, and the scene's bounding sphere.

use super::surface::{bsdf_of, emission_varying, material_codes, surface_data};
use super::{sensors::build_sensor, Scene, ShapeInfo};
use crate::bsdf::Bsdf;
use crate::geometry::{Geometry, Prim, Shape};
use crate::input::{InputError, LightDesc, SceneDesc, SensorsDesc, ShapeGeometry};
use crate::light::{
    area::AreaLight, directional::DirectionalLight, environment::Environment,
    goniometric::GoniometricLight, point::PointLight, spot::SpotLight, Light, Lights,
};
use crate::math::distribution::Discrete;
use crate::sensor::SensorKind;
use glam::DVec3;

fn shape_prims(g: &ShapeGeometry) -> Vec<Shape> {
    match g {
        ShapeGeometry::Rectangle { center, u, v } => vec![Shape::Rectangle {
            center: *center,
            u: *u,
            v: *v,
        }],
        ShapeGeometry::Disk {
            center,
            normal,
            radius,
        } => vec![Shape::Disk {
            center: *center,
            normal: *normal,
            radius: *radius,
        }],
        ShapeGeometry::Sphere { center, radius } => vec![Shape::Sphere {
            center: *center,
            radius: *radius,
        }],
        ShapeGeometry::Triangles { positions, indices } => indices
            .iter()
            .map(|ix| Shape::Triangle {
                p: [
                    positions[ix[0] as usize],
                    positions[ix[1] as usize],
                    positions[ix[2] as usize],
                ],
            })
            .collect(),
    }
}

impl Scene {
    /// Build from validated scene and sensor descriptions.
    pub fn build(desc: &SceneDesc, sensors: &SensorsDesc) -> Result<Scene, InputError> {
        let materials: Vec<Bsdf> = desc.materials.iter().map(|m| bsdf_of(&m.kind)).collect();
        let mut maps: Vec<_> = desc.materials.iter().map(|m| m.maps.clone()).collect();
        let mut prims = Vec::new();
        let mut shapes = Vec::new();
        let mut lights = Vec::new();
        // A light that emits nothing is left out of a grey scene; a band's
        // scene keeps it (with power 0, never chosen), so that every band
        // of a spectral scene has the same lights at the same indices and
        // the same bounding sphere, as shared paths need (`bands.rs`).
        let keep = |emitted: f64| emitted > 0.0 || desc.band.is_some();
        for (i, s) in desc.shapes.iter().enumerate() {
            let first = prims.len() as u32;
            let parts = shape_prims(&s.geometry);
            let areas: Vec<f64> = parts.iter().map(|p| p.area()).collect();
            let count = parts.len() as u32;
            for (k, shape) in parts.into_iter().enumerate() {
                prims.push(Prim {
                    shape,
                    owner: i as u32,
                    index: k as u32,
                });
            }
            let light = match s.emission {
                Some(radiance) if keep(radiance) => {
                    let prim_dist = Discrete::new(&areas).ok_or_else(|| InputError {
                        file: desc.file.clone(),
                        field: format!("shapes[{i}]"),
                        message: "emitting shape has zero area".into(),
                    })?;
                    let varying = emission_varying(
                        desc.materials.get(s.material).and_then(|m| m.maps.as_ref()),
                    );
                    lights.push(Light::Area(AreaLight {
                        shape: i as u32,
                        radiance,
                        varying,
                        two_sided: s.two_sided,
                        first_prim: first,
                        prim_dist,
                        area: areas.iter().sum(),
                    }));
                    Some(lights.len() as u32 - 1)
                }
                _ => None,
            };
            shapes.push(ShapeInfo {
                name: s.name.clone(),
                material: s.material as u32,
                light,
                first_prim: first,
                prim_count: count,
            });
        }
        for l in &desc.lights {
            match l {
                LightDesc::Point {
                    position,
                    intensity,
                } => {
                    if keep(*intensity) {
                        lights.push(Light::Point(PointLight {
                            position: *position,
                            intensity: *intensity,
                        }));
                    }
                }
                LightDesc::Spot {
                    position,
                    direction,
                    intensity,
                    half_angle_deg,
                } => {
                    if keep(*intensity) {
                        lights.push(Light::Spot(SpotLight::new(
                            *position,
                            *direction,
                            *intensity,
                            half_angle_deg.to_radians(),
                        )));
                    }
                }
                LightDesc::Goniometric {
                    position,
                    direction,
                    up,
                    multiplier,
                    watts_per_candela,
                    luminaire,
                    ..
                } => {
                    // The table over the whole C range; a light that emits
                    // nothing (multiplier 0, an all-zero table) is left out.
                    let (c, rows) = luminaire.expanded();
                    let scale = multiplier * watts_per_candela;
                    let dark_band = scale == 0.0 && keep(0.0);
                    if let Some(mut g) = GoniometricLight::new(
                        *position,
                        *direction,
                        *up,
                        &c,
                        &luminaire.vertical_deg,
                        &rows,
                        if dark_band { 1.0 } else { scale },
                    ) {
                        if dark_band {
                            g.scale(0.0);
                        }
                        lights.push(Light::Goniometric(g));
                    }
                }
                LightDesc::Directional {
                    direction,
                    irradiance,
                } => {
                    if keep(*irradiance) {
                        lights.push(Light::Directional(DirectionalLight {
                            direction: *direction,
                            irradiance: *irradiance,
                        }));
                    }
                }
                LightDesc::Environment { radiance } => {
                    if keep(*radiance) {
                        lights.push(Light::Environment(Environment {
                            radiance: *radiance,
                        }));
                    }
                }
            }
        }
        // Camera lenses in the scene (`lens_in_scene`): black disks.
        let mut materials = materials;
        let lenses = super::lens::add_lenses(sensors, &mut prims, &mut shapes, &mut materials);
        let prim_light = prims
            .iter()
            .map(|p| shapes[p.owner as usize].light)
            .collect();
        let surfaces = surface_data(desc, &prims);
        maps.resize(materials.len(), None);
        let geometry = Geometry::with_surfaces(prims, surfaces);
        let prim_material = material_codes(
            geometry.prims(),
            |owner| shapes[owner as usize].material,
            &maps,
            |p| geometry.is_smooth(p),
        );
        let groups = sensors
            .sensors
            .iter()
            .map(|s| build_sensor(s, desc, &geometry, &shapes))
            .collect::<Vec<_>>();
        let groups = super::lens::attach(groups, &lenses);

        // Bounding sphere of geometry, sensors and point and spot lights.
        let (mut lo, mut hi) = if geometry.prims().is_empty() {
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY))
        } else {
            geometry.bounds()
        };
        let mut extend = |p: DVec3| {
            lo = lo.min(p);
            hi = hi.max(p);
        };
        for g in &groups {
            for p in g.extent_points() {
                extend(p);
            }
        }
        for l in &lights {
            if let Some(p) = l.delta_position() {
                extend(p);
            }
        }
        let (center, mut radius) = if lo.x.is_finite() {
            (0.5 * (lo + hi), 0.5 * (hi - lo).length())
        } else {
            (DVec3::ZERO, 0.0)
        };
        // A margin keeps the environment's disk strictly outside everything.
        radius = if radius > 0.0 { radius * 1.001 } else { 1.0 };
        let lights = Lights::new(lights, center, radius);
        let mut scene = Scene {
            geometry,
            shapes,
            materials,
            maps,
            lights,
            sensors: groups,
            prim_light,
            prim_material,
            warnings: desc.warnings_with(sensors),
            bands: desc.bands.clone(),
            band: desc.band,
            responses: sensors.sensors.iter().map(|s| s.response.clone()).collect(),
            band_tables: None,
        };
        for g in 0..scene.sensors.len() {
            if let SensorKind::Camera(cam) = &scene.sensors[g].kind {
                let uniform = scene.uniform_emitter_pixels(cam);
                scene.sensors[g].uniform_emitter = uniform;
            }
        }
        Ok(scene)
    }
}

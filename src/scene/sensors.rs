//! Sensor descriptions → sensor groups: patch layouts on their surfaces,
//! probes, meters and cameras.

use super::ShapeInfo;
use crate::geometry::{Geometry, Shape};
use crate::input::{
    PatchTarget, Quantity, SceneDesc, SensorDesc, SensorSpec, ShapeGeometry, ThinLensDesc,
};
use crate::math::distribution::Discrete;
use crate::sensor::meter::Meter;
use crate::sensor::patches::{PatchLayout, Patches};
use crate::sensor::probe::{ProbeKind, Probes};
use crate::sensor::thin_lens::{Film, ThinLens};
use crate::sensor::{SensorGroup, SensorKind, Unit};
use glam::DVec3;

/// The sensor group of a validated sensor-file entry; `geometry` and
/// `shapes` hold the scene shapes patches lie on.
pub(super) fn build_sensor(
    s: &SensorDesc,
    scene: &SceneDesc,
    geometry: &Geometry,
    shapes: &[ShapeInfo],
) -> SensorGroup {
    let (kind, unit) = match &s.kind {
        SensorSpec::Patches {
            target,
            grid,
            quantity,
            two_sided,
            per_triangle,
        } => {
            let unit = match quantity {
                Quantity::Irradiance => Unit::Irradiance,
                Quantity::Flux => Unit::Flux,
            };
            let rect_layout = |center: DVec3, u: DVec3, v: DVec3, prim: Option<u32>| {
                let (nu, nv) = (grid[0], grid[1]);
                let area = 4.0 * u.cross(v).length();
                let cell = area / (nu as f64 * nv as f64);
                let layout = PatchLayout::Grid {
                    rect: Shape::Rectangle { center, u, v },
                    normal: u.cross(v).normalize(),
                    nu,
                    nv,
                    prim,
                };
                (layout, vec![cell; (nu * nv) as usize], Vec::new())
            };
            let (layout, areas, prims, on_shape) = match target {
                PatchTarget::Rectangle { center, u, v } => {
                    let (l, a, p) = rect_layout(*center, *u, *v, None);
                    (l, a, p, None)
                }
                PatchTarget::On { shape } => {
                    let info = &shapes[*shape];
                    match &scene.shapes[*shape].geometry {
                        ShapeGeometry::Rectangle { center, u, v } => {
                            let (l, a, p) = rect_layout(*center, *u, *v, Some(info.first_prim));
                            (l, a, p, Some(*shape as u32))
                        }
                        _ if *per_triangle => {
                            let prims: Vec<Shape> = (0..info.prim_count)
                                .map(|k| geometry.prim(info.first_prim + k).shape)
                                .collect();
                            let areas = prims.iter().map(|p| p.area()).collect();
                            (
                                PatchLayout::PerTriangle {
                                    first_prim: info.first_prim,
                                },
                                areas,
                                prims,
                                Some(*shape as u32),
                            )
                        }
                        _ => {
                            let prims: Vec<Shape> = (0..info.prim_count)
                                .map(|k| geometry.prim(info.first_prim + k).shape)
                                .collect();
                            let areas: Vec<f64> = prims.iter().map(|p| p.area()).collect();
                            let total: f64 = areas.iter().sum();
                            // Validated shapes have positive area.
                            let prim_dist = Discrete::new(&areas).unwrap_or_else(|| {
                                Discrete::new(&[1.0])
                                    .expect("a single positive weight is a distribution")
                            });
                            (
                                PatchLayout::Whole {
                                    first_prim: info.first_prim,
                                    prim_dist,
                                },
                                vec![total],
                                prims,
                                Some(*shape as u32),
                            )
                        }
                    }
                }
            };
            let weights = areas
                .iter()
                .map(|a| match quantity {
                    Quantity::Irradiance => 1.0 / a,
                    Quantity::Flux => 1.0,
                })
                .collect();
            (
                SensorKind::Patches(Patches {
                    layout,
                    areas,
                    weights,
                    two_sided: *two_sided,
                    on_shape,
                    prims,
                }),
                unit,
            )
        }
        SensorSpec::IrradianceProbe { points } => (
            SensorKind::Probe(Probes {
                positions: points.iter().map(|p| p.0).collect(),
                kind: ProbeKind::Irradiance {
                    normals: points.iter().map(|p| p.1).collect(),
                },
            }),
            Unit::Irradiance,
        ),
        SensorSpec::FluenceProbe { points } => (
            SensorKind::Probe(Probes {
                positions: points.clone(),
                kind: ProbeKind::Fluence,
            }),
            Unit::Irradiance,
        ),
        SensorSpec::RadianceMeter {
            position,
            direction,
            half_angle_deg,
        } => (
            SensorKind::Meter(Meter::new(
                *position,
                *direction,
                half_angle_deg.to_radians(),
            )),
            Unit::Radiance,
        ),
        SensorSpec::ThinLens(c) => {
            let cam = camera(c);
            let unit = cam.unit();
            (SensorKind::Camera(cam), unit)
        }
    };
    SensorGroup {
        name: s.name.clone(),
        kind,
        unit,
        uniform_emitter: Vec::new(),
        mix: Vec::new(),
    }
}

/// The camera of a validated sensor-file entry (the lens is not yet in
/// the scene: see `lens`).
fn camera(c: &ThinLensDesc) -> ThinLens {
    let film = match (c.fov_deg, c.focal_length, c.film_size) {
        (_, Some(focal_length), Some(size)) => Film::Physical { focal_length, size },
        (fov, _, _) => Film::Fov(fov.unwrap_or(40.0).to_radians()),
    };
    let mut cam = ThinLens::new(
        c.position,
        c.look_at,
        c.up,
        c.resolution,
        c.aperture_radius,
        c.focus_distance,
        film,
        c.quantity,
    );
    cam.image = c.image.clone();
    cam
}

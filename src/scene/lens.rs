//! Camera lenses in the scene (`"lens_in_scene": true`, docs/cameras.md):
//! the aperture becomes an intersectable, absorbing disk, so that light
//! subpaths can hit it (strategy t = 0) and it occludes like a real lens.

use super::ShapeInfo;
use crate::bsdf::{diffuse::Diffuse, Bsdf};
use crate::geometry::{Prim, Shape};
use crate::input::{SensorSpec, SensorsDesc};
use crate::sensor::{SensorGroup, SensorKind};

/// The scene primitive and shape of a camera's lens disk.
#[derive(Clone, Copy, Debug)]
pub(super) struct Lens {
    prim: u32,
    shape: u32,
}

/// Appends a black disk (and one black material) for every camera with
/// `lens_in_scene`; returns, per sensor, its lens.
pub(super) fn add_lenses(
    sensors: &SensorsDesc,
    prims: &mut Vec<Prim>,
    shapes: &mut Vec<ShapeInfo>,
    materials: &mut Vec<Bsdf>,
) -> Vec<Option<Lens>> {
    let mut black = None;
    let mut out = Vec::with_capacity(sensors.sensors.len());
    for s in &sensors.sensors {
        let SensorSpec::ThinLens(c) = &s.kind else {
            out.push(None);
            continue;
        };
        if !c.lens_in_scene {
            out.push(None);
            continue;
        }
        let material = *black.get_or_insert_with(|| {
            materials.push(Bsdf::Diffuse(Diffuse { reflectance: 0.0 }));
            materials.len() as u32 - 1
        });
        let lens = Lens {
            prim: prims.len() as u32,
            shape: shapes.len() as u32,
        };
        prims.push(Prim {
            shape: Shape::Disk {
                center: c.position,
                normal: (c.look_at - c.position).normalize(),
                radius: c.aperture_radius,
            },
            owner: lens.shape,
            index: 0,
        });
        shapes.push(ShapeInfo {
            name: format!("{} (lens)", s.name),
            material,
            light: None,
            first_prim: lens.prim,
            prim_count: 1,
        });
        out.push(Some(lens));
    }
    out
}

/// Tells each camera group where its lens is in the scene.
pub(super) fn attach(mut groups: Vec<SensorGroup>, lenses: &[Option<Lens>]) -> Vec<SensorGroup> {
    for (g, lens) in groups.iter_mut().zip(lenses) {
        if let (SensorKind::Camera(c), Some(l)) = (&mut g.kind, lens) {
            c.lens_prim = Some(l.prim);
            c.lens_shape = Some(l.shape);
        }
    }
    groups
}

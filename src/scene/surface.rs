//! What a surface is at one point: the BSDF there (a textured glTF
//! material's parameters looked up at the point's texture coordinates,
//! docs/gltf.md "Textures"), with the shading normal of a mesh with vertex
//! normals (docs/theory.md §11); and, at build time, what the geometry and
//! the area lights need to know of textures, normals and cut-outs.
//!
//! Whether a primitive's BSDF varies is decided once, when the scene is
//! built, and kept as a bit of its material index: a scene without
//! textures and vertex normals pays one bit test per hit
//! ([`Scene::bsdf_at`]), and its BSDFs are the same values as before.

use std::sync::Arc;

use super::Scene;
use crate::bsdf::{
    conductor::Conductor, dielectric::Dielectric, diffuse::Diffuse, mirror::Mirror, Bsdf,
    SurfaceBsdf,
};
use crate::geometry::attributes::Attributes;
use crate::geometry::cutout::{Alpha, CutOut};
use crate::geometry::{Prim, Shape, SurfaceData};
use crate::input::{metallic_roughness, MaterialKind, MaterialMaps, SceneDesc, ShapeGeometry};
use crate::light::area::Varying;
use glam::DVec3;

/// The bit of a primitive's material code that says its BSDF varies over
/// it (a textured material, or a smooth triangle with vertex normals).
pub(super) const VARIES: u32 = 1 << 31;

/// The BSDF of a material description.
pub fn bsdf_of(kind: &MaterialKind) -> Bsdf {
    match *kind {
        MaterialKind::Diffuse { reflectance } => Bsdf::Diffuse(Diffuse { reflectance }),
        MaterialKind::Mirror { reflectance } => Bsdf::Mirror(Mirror { reflectance }),
        MaterialKind::Dielectric { ior } => Bsdf::Dielectric(Dielectric { ior }),
        MaterialKind::Conductor {
            roughness,
            reflectance,
        } => Bsdf::Conductor(Conductor {
            roughness,
            reflectance,
        }),
    }
}

/// The BSDF of a textured material where its maps read `lookup(map)`.
fn bsdf_from_maps(maps: &MaterialMaps, uv: impl Fn(u32) -> glam::DVec2) -> Bsdf {
    let at = |t: &Option<crate::input::TextureRef>, constant: [f64; 2]| {
        t.as_ref()
            .map_or(constant, |t| t.texture.sample(uv(t.uv_set)))
    };
    let [y, _] = at(&maps.base, maps.base_constant);
    let [roughness, metallic] = at(&maps.metal_rough, maps.metal_rough_constant);
    bsdf_of(&metallic_roughness(
        y,
        metallic,
        roughness,
        maps.dielectric_ior,
    ))
}

impl Scene {
    /// The BSDF at the point `p` (metres) of primitive `prim`, whose front
    /// normal is `ng`: the material's own, or, where it varies, its
    /// textures' values there and the shading normal.
    #[inline]
    pub fn bsdf_at(&self, prim: u32, p: DVec3, ng: DVec3) -> SurfaceBsdf {
        let code = self.prim_material[prim as usize];
        if code & VARIES == 0 {
            return SurfaceBsdf {
                bsdf: self.materials[code as usize],
                shading: None,
            };
        }
        self.varying_bsdf_at(prim, code & !VARIES, p, ng)
    }

    /// [`Scene::bsdf_at`] where the BSDF varies: kept out of line.
    #[inline(never)]
    fn varying_bsdf_at(&self, prim: u32, material: u32, p: DVec3, ng: DVec3) -> SurfaceBsdf {
        let g = &self.geometry;
        let b = g.barycentric(prim, p);
        let bsdf = match self.maps.get(material as usize).and_then(Option::as_ref) {
            Some(maps) if maps.bsdf_varies() => bsdf_from_maps(maps, |set| g.uv(prim, b, set)),
            _ => self.materials[material as usize],
        };
        SurfaceBsdf {
            bsdf,
            shading: g.shading_normal(prim, b, ng),
        }
    }

    /// Whether scene shape `shape` is the same everywhere: no texture, no
    /// cut-out and no smooth vertex normals (what `--estimator radiosity`
    /// needs).
    pub fn is_uniform(&self, shape: u32) -> bool {
        let Some(info) = self.shapes.get(shape as usize) else {
            return true;
        };
        let maps = self
            .maps
            .get(info.material as usize)
            .and_then(Option::as_ref);
        let prims = info.first_prim..info.first_prim + info.prim_count;
        maps.is_none() && !prims.into_iter().any(|p| self.geometry.is_smooth(p))
    }
}

/// Per scene shape, the vertex attributes and the cut-out its primitives
/// carry into the geometry (`prims` are the shapes' primitives, in order).
pub(super) fn surface_data(desc: &SceneDesc, prims: &[Prim]) -> Vec<SurfaceData> {
    let mut first = 0;
    desc.shapes
        .iter()
        .map(|s| {
            let maps = desc.materials.get(s.material).and_then(|m| m.maps.as_ref());
            let cut_out = maps.and_then(|m| cut_out_of(m));
            let attributes = match (&s.geometry, &s.attributes) {
                (ShapeGeometry::Triangles { indices, .. }, Some(a)) => {
                    let own = &prims[first..first + indices.len()];
                    let mut attrs = Attributes {
                        indices: indices.clone(),
                        uv: a.uv.clone(),
                        normals: a.normals.clone(),
                        smooth: Vec::new(),
                    };
                    attrs.mark_smooth(|t| match own[t].shape {
                        Shape::Triangle { p } => (p[1] - p[0]).cross(p[2] - p[0]).normalize(),
                        _ => DVec3::Z,
                    });
                    Some(attrs)
                }
                _ => None,
            };
            first += match &s.geometry {
                ShapeGeometry::Triangles { indices, .. } => indices.len(),
                _ => 1,
            };
            SurfaceData {
                attributes,
                cut_out,
            }
        })
        .collect()
}

/// The cut-out of a material, if it has one: its alpha is the base colour
/// map's channel 1, or the factor's.
fn cut_out_of(maps: &MaterialMaps) -> Option<CutOut> {
    let cutoff = maps.alpha_cutoff?;
    let alpha = match &maps.base {
        Some(t) => Alpha::Texture {
            texture: Arc::clone(&t.texture),
            uv_set: t.uv_set,
        },
        None => Alpha::Constant(maps.base_constant[1]),
    };
    Some(CutOut { alpha, cutoff })
}

/// How an emitting shape of material `maps` varies: its emissive texture
/// and its cut-out; `None` for a constant emitter.
pub(super) fn emission_varying(maps: Option<&Arc<MaterialMaps>>) -> Option<Box<Varying>> {
    let maps = maps?;
    let texture = maps
        .emissive
        .as_ref()
        .map(|t| (Arc::clone(&t.texture), t.uv_set));
    let cut_out = maps.alpha_cutoff.is_some();
    (texture.is_some() || cut_out).then(|| Box::new(Varying { texture, cut_out }))
}

/// The material code of every primitive: its material index, with
/// [`VARIES`] set where the BSDF varies over it.
pub(super) fn material_codes(
    prims: &[Prim],
    material_of_owner: impl Fn(u32) -> u32,
    maps: &[Option<Arc<MaterialMaps>>],
    smooth: impl Fn(u32) -> bool,
) -> Vec<u32> {
    prims
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let m = material_of_owner(p.owner);
            let textured = maps
                .get(m as usize)
                .and_then(Option::as_ref)
                .is_some_and(|maps| maps.bsdf_varies());
            if textured || smooth(i as u32) {
                m | VARIES
            } else {
                m
            }
        })
        .collect()
}

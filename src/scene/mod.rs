//! The runtime scene: geometry in one BVH, materials, lights and sensor
//! groups, built from the validated file descriptions of `crate::input`
//! ([`build`], with the camera lenses of [`lens`] and the sensor groups of
//! [`sensors`]), and loaded from files or texts ([`load`]); [`surface`]
//! gives the BSDF at a point (textures, shading normals); [`view`] says
//! which pixels of a camera see an emitter directly (for previews).

pub mod bands;
pub mod build;
mod lens;
pub mod load;
mod sensors;
pub mod surface;
mod view;

pub use crate::input::InputError;
pub use load::{load_files, load_texts};

use crate::bsdf::Bsdf;
use crate::geometry::Geometry;
use crate::input::MaterialMaps;
use crate::light::Lights;
use crate::sensor::SensorGroup;
use std::sync::Arc;

/// Where a scene shape's primitives sit in the geometry.
#[derive(Clone, Debug)]
pub struct ShapeInfo {
    /// Name from the scene file.
    pub name: String,
    /// Material index.
    pub material: u32,
    /// Light index if the shape emits.
    pub light: Option<u32>,
    /// First primitive.
    pub first_prim: u32,
    /// Number of primitives.
    pub prim_count: u32,
}

/// Everything a run needs: geometry, materials, lights and sensor groups.
pub struct Scene {
    /// Primitives and their BVH.
    pub geometry: Geometry,
    /// Per scene shape (index = `Prim::owner`).
    pub shapes: Vec<ShapeInfo>,
    /// Materials by index (a textured material's at its textures' means;
    /// [`Scene::bsdf_at`] gives the BSDF at a point).
    pub materials: Vec<Bsdf>,
    /// Per material: how it varies over its surfaces (glTF textures and
    /// cut-outs), if it does.
    pub maps: Vec<Option<Arc<MaterialMaps>>>,
    /// Lights and their selection.
    pub lights: Lights,
    /// Sensor groups, in file order.
    pub sensors: Vec<SensorGroup>,
    /// Prim index → light index, for emitters hit by eye paths.
    pub(super) prim_light: Vec<Option<u32>>,
    /// Prim index → material index, with `surface::VARIES` set where the
    /// BSDF varies over the primitive.
    pub(super) prim_material: Vec<u32>,
    /// What the glTF imports did not map, one line each (docs/gltf.md).
    pub warnings: Vec<String>,
    /// The scene's wavelength bands (`bands_nm`); empty for a grey scene.
    pub bands: Vec<crate::spectrum::Band>,
    /// The band this scene's values are the averages over (`None`: grey).
    pub band: Option<usize>,
    /// Per sensor group: its spectral response, if the file gives one.
    pub responses: Vec<Option<crate::input::ResponseDesc>>,
    /// A sampling scene's per-band factors, whose paths every band shares
    /// ([`bands`]); `None` for a grey scene or one band's scene.
    pub band_tables: Option<Arc<bands::BandTables>>,
}

impl Scene {
    /// Whether the run measures bands or channels (docs/physics.md,
    /// "Spectra"): the scene declares bands, or a sensor has a response
    /// other than the grey value.
    pub fn is_spectral(&self) -> bool {
        !self.bands.is_empty()
            || self
                .responses
                .iter()
                .flatten()
                .any(|r| *r != crate::input::ResponseDesc::Bands)
    }

    /// The light a primitive emits as, if any.
    #[inline]
    pub fn light_of_prim(&self, prim: u32) -> Option<u32> {
        self.prim_light[prim as usize]
    }

    /// The material of a primitive.
    #[inline]
    pub fn material_of_prim(&self, prim: u32) -> u32 {
        self.prim_material[prim as usize] & !surface::VARIES
    }
}

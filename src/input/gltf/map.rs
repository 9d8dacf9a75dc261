//! glTF 2.0 import: materials, punctual lights and cameras mapped to the
//! single-band radiometry of radsense (docs/gltf.md).
//!
//! - A colour becomes one number by its luminance,
//!   Y = 0.2126 R + 0.7152 G + 0.0722 B (Rec. 709 / sRGB primaries, linear).
//! - `emissiveFactor` × `KHR_materials_emissive_strength` (luminance) is
//!   taken as the Lambertian radiance L_e \[W m⁻² sr⁻¹\] of the front side
//!   (both sides for a `doubleSided` material).
//! - `KHR_lights_punctual` intensities are photometric (candela = lm sr⁻¹
//!   for point and spot lights, lux = lm m⁻² for directional lights) and are
//!   divided by [`LUMENS_PER_WATT`] = 683 lm W⁻¹ (the luminous efficacy at
//!   555 nm, the factor Blender's glTF exporter uses) to give W sr⁻¹ and
//!   W m⁻².

use glam::{DMat3, DMat4, DVec3};
use gltf::khr_lights_punctual::Kind;
use gltf::material::AlphaMode;

use super::label;
use crate::input::desc::GltfCamera;
use crate::input::desc::{LightDesc, MaterialDesc, MaterialKind};
use crate::input::json::quote;

/// Luminous efficacy used to turn glTF's lumens into watts \[lm W⁻¹\].
pub const LUMENS_PER_WATT: f64 = 683.0;

/// `metallicFactor` at or above which a material is a conductor.
pub const METALLIC_THRESHOLD: f64 = 0.5;

/// Luminance Y of a linear RGB colour (Rec. 709 weights).
pub fn luminance(rgb: [f32; 3]) -> f64 {
    0.2126 * f64::from(rgb[0]) + 0.7152 * f64::from(rgb[1]) + 0.0722 * f64::from(rgb[2])
}

/// The mapped materials of one glTF file.
#[derive(Clone, Debug)]
pub(crate) struct Mapped {
    /// One material per glTF material, then the glTF default material.
    pub materials: Vec<MaterialDesc>,
    /// Per material: emitted radiance \[W m⁻² sr⁻¹\] if > 0.
    pub emission: Vec<Option<f64>>,
    /// Per material: emits from both sides (`doubleSided` emitters).
    pub two_sided: Vec<bool>,
}

impl Mapped {
    /// Index (within [`Mapped::materials`]) of glTF material `index`, the
    /// default material for `None`.
    pub fn of_primitive(&self, index: Option<usize>) -> usize {
        index.unwrap_or(self.materials.len() - 1)
    }
}

/// Maps every material of `document` (and the glTF default material, last)
/// to a scene material named `<import>/<material name>`.
pub(crate) fn materials(
    document: &gltf::Document,
    import: &str,
    warnings: &mut Vec<String>,
) -> Mapped {
    let mut out = Mapped {
        materials: Vec::new(),
        emission: Vec::new(),
        two_sided: Vec::new(),
    };
    let mut names = std::collections::HashSet::new();
    for m in document.materials() {
        let base = label(m.name(), "materials", m.index().unwrap_or(0));
        let mut name = format!("{import}/{base}");
        if !names.insert(name.clone()) {
            name = format!("{name}#{}", out.materials.len());
            names.insert(name.clone());
        }
        let (kind, emission, notes) = material(&m);
        if !notes.is_empty() {
            warnings.push(format!("material {}: {}", quote(&base), notes.join("; ")));
        }
        out.materials.push(MaterialDesc { name, kind });
        out.two_sided.push(emission.is_some() && m.double_sided());
        out.emission.push(emission);
    }
    // The glTF default material (white, metallicFactor 1, roughnessFactor
    // 1) for primitives without one.
    out.materials.push(MaterialDesc {
        name: format!("{import}/default material"),
        kind: MaterialKind::Conductor {
            roughness: 1.0,
            reflectance: 1.0,
        },
    });
    out.two_sided.push(false);
    out.emission.push(None);
    out
}

/// One material: its kind, its emitted radiance, and what was not mapped.
fn material(m: &gltf::Material<'_>) -> (MaterialKind, Option<f64>, Vec<String>) {
    let mut notes = Vec::new();
    let pbr = m.pbr_metallic_roughness();
    let base = pbr.base_color_factor();
    let color = luminance([base[0], base[1], base[2]]).clamp(0.0, 1.0);
    let metallic = f64::from(pbr.metallic_factor());
    let roughness = f64::from(pbr.roughness_factor()).clamp(0.0, 1.0);
    let transmission = m
        .transmission()
        .map_or(0.0, |t| f64::from(t.transmission_factor()));
    let kind = if metallic >= METALLIC_THRESHOLD {
        if metallic < 1.0 {
            notes.push(format!("metallicFactor {metallic} taken as 1 (conductor)"));
        }
        if transmission > 0.0 {
            notes.push("KHR_materials_transmission ignored on a metal".into());
        }
        MaterialKind::Conductor {
            roughness,
            reflectance: color,
        }
    } else {
        if metallic > 0.0 {
            notes.push(format!("metallicFactor {metallic} taken as 0"));
        }
        if transmission > 0.0 {
            if transmission < 1.0 {
                notes.push(format!(
                    "transmissionFactor {transmission} taken as 1 (smooth dielectric)"
                ));
            }
            if roughness > 0.0 {
                notes.push(format!(
                    "roughnessFactor {roughness} not mapped (smooth dielectric)"
                ));
            }
            MaterialKind::Dielectric {
                ior: f64::from(m.ior().unwrap_or(1.5)),
            }
        } else {
            MaterialKind::Diffuse { reflectance: color }
        }
    };
    let strength = f64::from(m.emissive_strength().unwrap_or(1.0));
    let radiance = luminance(m.emissive_factor()) * strength;
    let emission = (radiance.is_finite() && radiance > 0.0).then_some(radiance);
    let textures = [
        ("baseColorTexture", pbr.base_color_texture().is_some()),
        (
            "metallicRoughnessTexture",
            pbr.metallic_roughness_texture().is_some(),
        ),
        ("normalTexture", m.normal_texture().is_some()),
        ("occlusionTexture", m.occlusion_texture().is_some()),
        ("emissiveTexture", m.emissive_texture().is_some()),
        (
            "transmissionTexture",
            m.transmission()
                .is_some_and(|t| t.transmission_texture().is_some()),
        ),
    ];
    for (what, present) in textures {
        if present {
            notes.push(format!("{what} not mapped"));
        }
    }
    if m.alpha_mode() != AlphaMode::Opaque || base[3] < 1.0 {
        notes.push(format!(
            "alpha (alphaMode {:?}, baseColorFactor alpha {}) not mapped: opaque",
            m.alpha_mode(),
            base[3]
        ));
    }
    if let Some(ext) = m.extensions() {
        for key in ext.keys() {
            notes.push(format!("extension {key} not mapped"));
        }
    }
    (kind, emission, notes)
}

/// A node's punctual light in scene units, or `None` (with a warning) if it
/// emits nothing.
pub(crate) fn light(
    light: &gltf::khr_lights_punctual::Light<'_>,
    world: &DMat4,
    node: &str,
    warnings: &mut Vec<String>,
) -> Option<LightDesc> {
    let name = label(light.name(), "KHR_lights_punctual.lights", light.index());
    let what = format!("light {} (node {})", quote(&name), quote(node));
    let value = f64::from(light.intensity()) * luminance(light.color()) / LUMENS_PER_WATT;
    if light.range().is_some() {
        warnings.push(format!("{what}: range not mapped (inverse-square falloff)"));
    }
    let position = world.transform_point3(DVec3::ZERO);
    let axis = DMat3::from_mat4(*world) * DVec3::NEG_Z;
    let Some(direction) = axis.try_normalize() else {
        warnings.push(format!(
            "{what}: the node's −Z axis is degenerate: not imported"
        ));
        return None;
    };
    if !(value.is_finite() && value > 0.0) {
        warnings.push(format!(
            "{what}: intensity {value} is not positive: not imported"
        ));
        return None;
    }
    Some(match light.kind() {
        Kind::Point => LightDesc::Point {
            position,
            intensity: value,
        },
        Kind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => {
            let outer = f64::from(outer_cone_angle).clamp(0.0, std::f64::consts::FRAC_PI_2);
            if outer <= 0.0 {
                warnings.push(format!(
                    "{what}: outerConeAngle 0 emits nothing: not imported"
                ));
                return None;
            }
            let start = crate::light::spot::FALLOFF_START_FRACTION * outer;
            if (f64::from(inner_cone_angle) - start).abs() > 1e-3 {
                warnings.push(format!(
                    "{what}: innerConeAngle {:.2}° not mapped: the falloff starts at ¾ of outerConeAngle ({:.2}°)",
                    f64::from(inner_cone_angle).to_degrees(),
                    start.to_degrees()
                ));
            }
            LightDesc::Spot {
                position,
                direction,
                intensity: value,
                half_angle_deg: outer.to_degrees(),
            }
        }
        Kind::Directional => LightDesc::Directional {
            direction,
            irradiance: value,
        },
    })
}

/// A node's perspective camera in scene coordinates; an orthographic one
/// is a warning.
pub(crate) fn camera(
    camera: &gltf::Camera<'_>,
    world: &DMat4,
    node: &str,
    warnings: &mut Vec<String>,
) -> std::result::Result<Option<GltfCamera>, String> {
    let name = label(camera.name(), "cameras", camera.index());
    let gltf::camera::Projection::Perspective(p) = camera.projection() else {
        warnings.push(format!(
            "camera {} (node {}): orthographic cameras are not mapped",
            quote(&name),
            quote(node)
        ));
        return Ok(None);
    };
    let linear = DMat3::from_mat4(*world);
    let what = || format!("camera {} (node {})", quote(&name), quote(node));
    let forward = (linear * DVec3::NEG_Z)
        .try_normalize()
        .ok_or_else(|| format!("{}: the node's −Z axis is degenerate", what()))?;
    let up = (linear * DVec3::Y)
        .try_normalize()
        .filter(|u| u.cross(forward).length() > 1e-9)
        .ok_or_else(|| format!("{}: the node's +Y axis is degenerate", what()))?;
    let yfov = f64::from(p.yfov());
    if !(yfov > 0.0 && yfov < std::f64::consts::PI) {
        return Err(format!("{}: yfov {yfov} rad is not in (0, π)", what()));
    }
    let aspect_ratio = p.aspect_ratio().map(f64::from);
    if aspect_ratio.is_some_and(|a| !(a.is_finite() && a > 0.0)) {
        return Err(format!("{}: aspectRatio must be positive", what()));
    }
    Ok(Some(GltfCamera {
        name,
        node: node.to_string(),
        position: world.transform_point3(DVec3::ZERO),
        forward,
        up,
        yfov,
        aspect_ratio,
    }))
}

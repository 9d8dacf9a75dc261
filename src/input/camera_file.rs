//! The `thin_lens` sensor of a sensor-set file (docs/formats.md,
//! "Sensor files"; docs/cameras.md): reading and validation. Lengths in metres, angles in
//! degrees.

use glam::DVec3;

use super::desc::{GltfCamera, SceneDesc, ThinLensDesc};
use super::json::{list_names, no_such_name, normalize, quote, suggestion, Node, Obj, Result};
use crate::sensor::thin_lens::Response;

/// The fields a `thin_lens` sensor may have.
pub(crate) const CAMERA_FIELDS: [&str; 15] = [
    "name",
    "type",
    "position",
    "look_at",
    "up",
    "fov_deg",
    "resolution",
    "aperture_radius",
    "focus_distance",
    "quantity",
    "image",
    "focal_length",
    "film_size",
    "lens_in_scene",
    "from_gltf",
];

/// Reads the fields of a `thin_lens` sensor (the name and type are read by
/// the caller); `scene` holds the glTF cameras `from_gltf` refers to.
pub(crate) fn parse_thin_lens(obj: &Obj<'_, '_>, scene: &SceneDesc) -> Result<ThinLensDesc> {
    let from = match obj.get("from_gltf") {
        Some(n) => Some(resolve_gltf_camera(&n, scene)?),
        None => None,
    };
    let (position, look_at, up) = match &from {
        Some((_, cam)) => {
            for key in ["position", "look_at", "up", "fov_deg", "film_size"] {
                if let Some(n) = obj.get(key) {
                    return Err(n.err(
                        "not allowed with from_gltf: the glTF camera gives the pose (position, look_at, up) and the field of view (fov_deg, film_size)",
                    ));
                }
            }
            (cam.position, cam.position + cam.forward, cam.up)
        }
        None => read_pose(obj)?,
    };
    let res_node = obj.req("resolution")?;
    let resolution: [u32; 2] =
        res_node.uints(1, "a resolution [w, h] of 2 integers >= 1 (pixels)")?;
    if u64::from(resolution[0]) * u64::from(resolution[1]) > u64::from(u32::MAX) {
        return Err(res_node.err(format!(
            "too many pixels: {} × {} exceeds {}",
            resolution[0],
            resolution[1],
            u32::MAX
        )));
    }
    let aperture_radius = match obj.get("aperture_radius") {
        Some(a) => a.non_negative("aperture radius")?,
        None => 0.0,
    };
    let focus_distance = match obj.get("focus_distance") {
        Some(z) => z.positive()?,
        None if aperture_radius > 0.0 => {
            return Err(obj.err_at(
                "focus_distance",
                "missing required field (a thin lens with aperture_radius > 0 needs its focus distance [m])",
            ))
        }
        None => 1.0,
    };
    let quantity = match obj.get("quantity") {
        None => Response::Radiance,
        Some(q) => match q.str()? {
            "radiance" => Response::Radiance,
            "irradiance" => Response::Irradiance,
            "flux" => Response::Flux,
            other => {
                let known = ["radiance", "irradiance", "flux"];
                return Err(q.err(format!(
                    "unknown quantity {} for a thin_lens camera; expected one of {}{}",
                    quote(other),
                    known.join(", "),
                    suggestion(other, known)
                )));
            }
        },
    };
    let physical = quantity != Response::Radiance;
    // Width / height of the film: the glTF camera's aspectRatio if given
    // (it must match the resolution: pixels are square), else the pixels'.
    let pixels_aspect = f64::from(resolution[0]) / f64::from(resolution[1]);
    let aspect = match &from {
        Some((label, cam)) => match cam.aspect_ratio {
            Some(a) if (a - pixels_aspect).abs() > 0.01 * pixels_aspect => {
                return Err(res_node.err(format!(
                    "the resolution {} × {} has aspect ratio {pixels_aspect:.4}, but glTF camera {} has aspectRatio {a:.4} (pixels are square: make them match)",
                    resolution[0], resolution[1], quote(label)
                )))
            }
            _ => pixels_aspect,
        },
        None => pixels_aspect,
    };
    let mut desc = ThinLensDesc {
        position,
        look_at,
        up,
        resolution,
        aperture_radius,
        focus_distance,
        quantity,
        fov_deg: None,
        focal_length: None,
        film_size: None,
        image: None,
        lens_in_scene: obj.flag("lens_in_scene")?,
        from_gltf: from.as_ref().map(|(label, _)| label.clone()),
    };
    if physical {
        if let Some(n) = obj.get("fov_deg") {
            return Err(n.err(
                "the physical quantities (irradiance, flux) take focal_length and film_size; the field of view follows from them",
            ));
        }
        if aperture_radius == 0.0 {
            return Err(obj.err_at(
                "aperture_radius",
                "a pinhole (aperture_radius 0) receives no irradiance: the physical quantities need aperture_radius > 0",
            ));
        }
        let f_node = obj.req("focal_length")?;
        let f = f_node.positive()?;
        if f >= focus_distance {
            return Err(f_node.err(format!(
                "focal_length {f} m must be below focus_distance {focus_distance} m (the film distance f·z_f/(z_f − f) must be positive)"
            )));
        }
        if let Some((_, cam)) = &from {
            // The film that gives the glTF camera's field of view.
            let d = f * focus_distance / (focus_distance - f);
            let h = 2.0 * d * (0.5 * cam.yfov).tan();
            desc.focal_length = Some(f);
            desc.film_size = Some([aspect * h, h]);
            return finish(obj, desc);
        }
        let size_node = obj.req("film_size")?;
        let what = "a film size [w, h] of 2 positive numbers (metres)";
        let items: Vec<_> = size_node.elems()?.collect();
        if items.len() != 2 {
            return Err(size_node.err(format!("expected {what}")));
        }
        desc.focal_length = Some(f);
        desc.film_size = Some([items[0].positive()?, items[1].positive()?]);
    } else if let Some((_, cam)) = &from {
        if let Some(n) = obj.get("focal_length") {
            return Err(n.err(
                "only for the physical quantities (irradiance, flux); a radiance camera from_gltf takes its field of view from the glTF camera",
            ));
        }
        desc.fov_deg = Some(2.0 * (aspect * (0.5 * cam.yfov).tan()).atan().to_degrees());
    } else {
        for key in ["focal_length", "film_size"] {
            if let Some(n) = obj.get(key) {
                return Err(n.err(
                    "only for the physical quantities (irradiance, flux); a radiance camera takes fov_deg",
                ));
            }
        }
        let fov_node = obj.req("fov_deg")?;
        let fov = fov_node.num()?;
        if !(fov > 0.0 && fov < 180.0) {
            return Err(fov_node.err(format!(
                "expected a full horizontal field of view in (0, 180) degrees, got {fov}"
            )));
        }
        desc.fov_deg = Some(fov);
    }
    finish(obj, desc)
}

/// Reads the fields every camera shares after the film: `image`, and
/// checks `lens_in_scene`.
fn finish(obj: &Obj<'_, '_>, mut desc: ThinLensDesc) -> Result<ThinLensDesc> {
    if let Some(n) = obj.get("image") {
        let name = n.name()?;
        if !name.to_ascii_lowercase().ends_with(".exr") {
            return Err(n.err(format!(
                "expected an image file name ending in .exr, got {}",
                quote(name)
            )));
        }
        desc.image = Some(name.to_string());
    }
    if desc.lens_in_scene && desc.aperture_radius == 0.0 {
        return Err(obj.err_at(
            "lens_in_scene",
            "a pinhole (aperture_radius 0) cannot be hit: \"lens_in_scene\": true needs aperture_radius > 0",
        ));
    }
    Ok(desc)
}

/// Reads `position`, `look_at` and `up` \[m\].
fn read_pose(obj: &Obj<'_, '_>) -> Result<(DVec3, DVec3, DVec3)> {
    let position = obj.req("position")?.vec3()?;
    let look_at_node = obj.req("look_at")?;
    let look_at = look_at_node.vec3()?;
    let Some(forward) = normalize(look_at - position) else {
        return Err(look_at_node.err("look_at must differ from position"));
    };
    let up_node = obj.req("up")?;
    let up = up_node.direction()?;
    if forward.cross(up).length() < 1e-9 {
        return Err(up_node
            .err("up is parallel to the viewing direction (look_at − position); it must not be"));
    }
    Ok((position, look_at, up))
}

/// Finds the glTF camera `from_gltf` names: `<import>/<camera>` or just
/// `<camera>`, where `<camera>` is the camera's or its node's name.
/// Returns its full label `<import>/<camera name>`.
fn resolve_gltf_camera<'s>(
    node: &Node<'_, '_>,
    scene: &'s SceneDesc,
) -> Result<(String, &'s GltfCamera)> {
    let wanted = node.name()?;
    let mut found: Vec<(String, &GltfCamera)> = Vec::new();
    for imp in &scene.imports {
        for cam in &imp.cameras {
            let full = format!("{}/{}", imp.name, cam.name);
            let node_full = format!("{}/{}", imp.name, cam.node);
            if [&cam.name, &cam.node, &full, &node_full].contains(&&wanted.to_string()) {
                found.push((full, cam));
            }
        }
    }
    match found.len() {
        1 => Ok(found.remove(0)),
        0 => {
            let known: Vec<String> = scene
                .imports
                .iter()
                .flat_map(|i| {
                    i.cameras
                        .iter()
                        .map(move |c| format!("{}/{}", i.name, c.name))
                })
                .collect();
            Err(node.err(no_such_name(
                "glTF camera",
                wanted,
                &format!(" in {}", scene.file),
                "cameras",
                "its glTF imports have no perspective cameras",
                known.iter().map(String::as_str),
            )))
        }
        _ => Err(node.err(format!(
            "glTF camera name {} is ambiguous: it matches {}; use one of these full names",
            quote(wanted),
            list_names(found.iter().map(|(l, _)| l.as_str()))
        ))),
    }
}

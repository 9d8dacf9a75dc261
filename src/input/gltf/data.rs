//! glTF 2.0 import: buffers and accessors. Everything is checked before
//! it is read, so a bad file is an error message and never a panic.

use std::path::Path;

use crate::input::desc::VertexAttributes;
use crate::input::limits::{length_problem, MAX_LENGTH};
use base64::Engine as _;
use glam::{DMat3, DVec3};
use gltf::Semantic;

/// The bytes of every buffer: the GLB chunk, a `data:` URI or a file next
/// to the glTF file. Each must hold at least its `byteLength`.
pub(crate) fn load_buffers(
    document: &gltf::Document,
    blob: Option<Vec<u8>>,
    dir: &Path,
) -> std::result::Result<Vec<Vec<u8>>, String> {
    let mut blob = blob;
    let mut out = Vec::new();
    for b in document.buffers() {
        let what = format!("buffers[{}]", b.index());
        let data = match b.source() {
            gltf::buffer::Source::Bin => blob.take().ok_or_else(|| {
                format!("{what} refers to the GLB binary chunk, but the file has none")
            })?,
            gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                let (_, payload) = uri.split_once(";base64,").ok_or_else(|| {
                    format!("{what}: only base64 data URIs are supported (\"data:...;base64,...\")")
                })?;
                base64::engine::general_purpose::STANDARD
                    .decode(payload)
                    .map_err(|e| format!("{what}: bad base64 data: {e}"))?
            }
            gltf::buffer::Source::Uri(uri) => {
                let p = dir.join(percent_decode(uri));
                let bytes = std::fs::read(&p)
                    .map_err(|e| format!("{what}: cannot read {}: {e}", p.display()))?;
                super::lfs::check(&bytes, &format!("{what}: {}", p.display()))?;
                bytes
            }
        };
        if data.len() < b.length() {
            return Err(format!(
                "{what} is too short: byteLength is {} but the data has {} bytes",
                b.length(),
                data.len()
            ));
        }
        out.push(data);
    }
    Ok(out)
}

/// Decodes `%xx` escapes of a relative URI (other text is kept).
pub(super) fn percent_decode(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let (Some(h), Some(l)) = (hex(bytes[i + 1]), hex(bytes[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Reads a triangle primitive's local positions and its triangles.
pub(crate) fn read_primitive(
    prim: &gltf::Primitive<'_>,
    buffers: &[Vec<u8>],
) -> std::result::Result<(Vec<DVec3>, Vec<[u32; 3]>), String> {
    use gltf::accessor::{DataType, Dimensions};
    let pos = prim
        .get(&Semantic::Positions)
        .ok_or("has no POSITION attribute")?;
    check_accessor(
        &pos,
        &[(DataType::F32, false)],
        Dimensions::Vec3,
        "POSITION",
    )?;
    let reader = prim.reader(|b| buffers.get(b.index()).map(|d| d.as_slice()));
    let positions: Vec<DVec3> = reader
        .read_positions()
        .ok_or("POSITION: accessor data lies outside its buffer view or buffer")?
        .map(|p| DVec3::new(p[0].into(), p[1].into(), p[2].into()))
        .collect();
    if positions.len() != pos.count() || positions.iter().any(|p| !p.is_finite()) {
        return Err("POSITION: the data is short or not finite".into());
    }
    let flat: Vec<u32> = match prim.indices() {
        Some(acc) => {
            let types = [
                (DataType::U8, false),
                (DataType::U16, false),
                (DataType::U32, false),
            ];
            check_accessor(&acc, &types, Dimensions::Scalar, "indices")?;
            let ix: Vec<u32> = reader
                .read_indices()
                .ok_or("indices: accessor data lies outside its buffer view or buffer")?
                .into_u32()
                .collect();
            if ix.len() != acc.count() {
                return Err("indices: the data is short".into());
            }
            if let Some((k, i)) = ix
                .iter()
                .enumerate()
                .find(|(_, &i)| i as usize >= positions.len())
            {
                return Err(format!(
                    "index {i} (indices[{k}]) is out of range: POSITION has {} vertices",
                    positions.len()
                ));
            }
            ix
        }
        None => (0..positions.len() as u32).collect(),
    };
    if !flat.len().is_multiple_of(3) || flat.is_empty() {
        return Err(format!(
            "{} vertices or indices do not make whole triangles (need a positive multiple of 3)",
            flat.len()
        ));
    }
    let tris = flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    Ok((positions, tris))
}

/// Reads the texture coordinate sets `sets` and the normals (if the
/// primitive has them) of a primitive of `count` vertices, of a node
/// whose transform has the linear part `linear` (normals take its inverse
/// transpose and are normalised). `None` when there is neither. A set a
/// material needs and the primitive lacks is an error.
pub(crate) fn read_attributes(
    prim: &gltf::Primitive<'_>,
    buffers: &[Vec<u8>],
    sets: &[u32],
    count: usize,
    linear: DMat3,
) -> std::result::Result<Option<VertexAttributes>, String> {
    use gltf::accessor::{DataType, Dimensions};
    let reader = prim.reader(|b| buffers.get(b.index()).map(|d| d.as_slice()));
    let mut out = VertexAttributes::default();
    for &set in sets {
        let what = format!("TEXCOORD_{set}");
        let acc = prim.get(&Semantic::TexCoords(set)).ok_or_else(|| {
            format!("its material has a texture that is looked up with {what}, which the primitive does not have")
        })?;
        let types = [
            (DataType::F32, false),
            (DataType::U8, true),
            (DataType::U16, true),
        ];
        check_accessor(&acc, &types, Dimensions::Vec2, &what)?;
        let uv: Vec<[f32; 2]> = reader
            .read_tex_coords(set)
            .ok_or_else(|| format!("{what}: accessor data lies outside its buffer view or buffer"))?
            .into_f32()
            .collect();
        if uv.len() != count {
            return Err(format!("{what}: {} values for {count} vertices", uv.len()));
        }
        if let Some(k) = uv
            .iter()
            .position(|c| !(c[0].is_finite() && c[1].is_finite()))
        {
            return Err(format!("{what}: the value of vertex {k} is not finite"));
        }
        let k = set as usize;
        if out.uv.len() <= k {
            out.uv.resize(k + 1, Vec::new());
        }
        out.uv[k] = uv;
    }
    if let Some(acc) = prim.get(&Semantic::Normals) {
        check_accessor(&acc, &[(DataType::F32, false)], Dimensions::Vec3, "NORMAL")?;
        let normal_matrix = linear.inverse().transpose();
        let normals: Vec<DVec3> = reader
            .read_normals()
            .ok_or("NORMAL: accessor data lies outside its buffer view or buffer")?
            .map(|n| normal_matrix * DVec3::new(n[0].into(), n[1].into(), n[2].into()))
            .collect();
        if normals.len() != count {
            return Err(format!(
                "NORMAL: {} values for {count} vertices",
                normals.len()
            ));
        }
        out.normals = Vec::with_capacity(count);
        for (k, n) in normals.iter().enumerate() {
            let unit = n.try_normalize().ok_or_else(|| {
                format!("NORMAL: the normal of vertex {k} is {n}, not a direction")
            })?;
            out.normals.push(unit);
        }
    }
    Ok((!out.uv.is_empty() || !out.normals.is_empty()).then_some(out))
}

/// Checks an accessor's type and layout so that reading it cannot fail:
/// its component type must be one of `types` with the given
/// `normalized` flag.
fn check_accessor(
    acc: &gltf::Accessor<'_>,
    types: &[(gltf::accessor::DataType, bool)],
    dims: gltf::accessor::Dimensions,
    what: &str,
) -> std::result::Result<(), String> {
    let index = acc.index();
    if acc.sparse().is_some() {
        return Err(format!(
            "{what}: accessors[{index}] is sparse (not supported)"
        ));
    }
    if !types.contains(&(acc.data_type(), acc.normalized())) || acc.dimensions() != dims {
        let allowed: Vec<String> = types
            .iter()
            .map(|(t, n)| format!("{t:?}{}", if *n { " normalized" } else { "" }))
            .collect();
        return Err(format!(
            "{what}: accessors[{index}] is {:?} {:?}{}, expected {dims:?} of {}",
            acc.dimensions(),
            acc.data_type(),
            if acc.normalized() { " normalized" } else { "" },
            allowed.join(", ")
        ));
    }
    let Some(view) = acc.view() else {
        return Err(format!("{what}: accessors[{index}] has no bufferView"));
    };
    if acc.count() == 0 {
        return Err(format!("{what}: accessors[{index}] has count 0"));
    }
    let size = acc.size();
    let stride = view.stride().unwrap_or(size);
    let end = acc.offset() + stride * (acc.count() - 1) + size;
    if stride < size || end > view.length() {
        return Err(format!(
            "{what}: accessors[{index}] needs {end} bytes of bufferViews[{}], which has {} (stride {stride})",
            view.index(),
            view.length()
        ));
    }
    if view.offset() + view.length() > view.buffer().length() {
        return Err(format!(
            "bufferViews[{}] runs past the end of buffers[{}]",
            view.index(),
            view.buffer().index()
        ));
    }
    Ok(())
}

/// Fails at the first triangle of zero area (same rule as `triangles`).
pub(crate) fn check_triangles(p: &[DVec3], tris: &[[u32; 3]]) -> std::result::Result<(), String> {
    for (t, tri) in tris.iter().enumerate() {
        let [a, b, c] = tri.map(|i| p[i as usize]);
        let (e1, e2) = (b - a, c - a);
        let cross = e1.cross(e2);
        if !cross.is_finite() || cross.length() <= 1e-12 * e1.length() * e2.length() {
            return Err(format!(
                "triangle {t} (vertices {}, {}, {}) has zero area (collinear or repeated positions)",
                tri[0], tri[1], tri[2]
            ));
        }
        let far = [a, b, c]
            .iter()
            .map(|p| p.abs().max_element())
            .fold(0.0, f64::max);
        let shortest = e1.length().min(e2.length()).min((c - b).length());
        if far > MAX_LENGTH {
            return Err(format!(
                "triangle {t}: a vertex lies {far:e} m from the origin, beyond the limit of {MAX_LENGTH:e} m (docs/formats.md, \"Limits\")"
            ));
        }
        if let Some(why) = length_problem(shortest) {
            return Err(format!("triangle {t}: an edge is {why}"));
        }
    }
    Ok(())
}

//! Checks of a glTF document's JSON before the `gltf` crate reads it
//! (docs/gltf.md, "Errors"): the crate indexes some arrays without a
//! bounds check while validating (a POSITION accessor index out of range
//! panics in gltf-json's mesh.rs), and it accepts what radsense must not
//! (an asset version other than 2.x, a non-positive `KHR_materials_ior`,
//! a node graph that places a mesh exponentially many times). Every
//! problem is a message with the JSON path of the glTF field.

use crate::input::limits::{MAX_GLTF_INSTANCES, MAX_GLTF_TRIANGLES};
use serde_json::Value;

/// The JSON text of a `.gltf` file, or the JSON chunk of a `.glb`; `None`
/// for a GLB whose header is broken (the gltf crate reports it).
pub(crate) fn json_of(bytes: &[u8]) -> Option<&[u8]> {
    if !bytes.starts_with(b"glTF") {
        return Some(bytes);
    }
    let word = |at: usize| -> Option<u32> {
        let b = bytes.get(at..at + 4)?;
        Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    let len = word(12)? as usize;
    if word(16)? != 0x4E4F_534A {
        return None;
    }
    bytes.get(20..20usize.saturating_add(len))
}

/// Checks the document `json` (see the module documentation).
pub(crate) fn check(json: &[u8]) -> Result<(), String> {
    // Malformed JSON is left to the gltf crate's message.
    let Ok(doc) = serde_json::from_slice::<Value>(json) else {
        return Ok(());
    };
    let version = doc["asset"]["version"].as_str().unwrap_or("");
    if version.split('.').next() != Some("2") {
        return Err(format!(
            "asset.version is {}: only glTF 2.0 files are supported",
            if version.is_empty() {
                "missing"
            } else {
                version
            }
        ));
    }
    let len = |key: &str| doc[key].as_array().map_or(0, Vec::len);
    let accessors = len("accessors");
    let index = |v: &Value, path: &str, n: usize, what: &str| -> Result<(), String> {
        match v.as_u64() {
            None if v.is_null() => Ok(()),
            Some(i) if (i as usize) < n && i <= u32::MAX as u64 => Ok(()),
            _ => Err(format!("{path} is {v}, but the file has {n} {what}")),
        }
    };
    for (m, mesh) in doc["meshes"].as_array().into_iter().flatten().enumerate() {
        for (p, prim) in mesh["primitives"]
            .as_array()
            .into_iter()
            .flatten()
            .enumerate()
        {
            let at = format!("meshes[{m}].primitives[{p}]");
            if let Some(attrs) = prim["attributes"].as_object() {
                for (name, v) in attrs {
                    index(
                        v,
                        &format!("{at}.attributes.{name}"),
                        accessors,
                        "accessors",
                    )?;
                }
            }
            index(
                &prim["indices"],
                &format!("{at}.indices"),
                accessors,
                "accessors",
            )?;
            index(
                &prim["material"],
                &format!("{at}.material"),
                len("materials"),
                "materials",
            )?;
        }
    }
    for (i, m) in doc["materials"]
        .as_array()
        .into_iter()
        .flatten()
        .enumerate()
    {
        let ior = &m["extensions"]["KHR_materials_ior"]["ior"];
        if let Some(x) = ior.as_f64() {
            if !(x.is_finite() && x > 0.0) {
                return Err(format!(
                    "materials[{i}].extensions.KHR_materials_ior.ior is {x}: expected an index of refraction > 0 (1 or more for real materials)"
                ));
            }
        }
    }
    check_instances(&doc)
}

/// Counts the mesh instances and triangles the node graph places (a
/// node's count is its own mesh plus its children's, memoised, so a graph
/// that doubles at every level is counted in linear time) and refuses
/// more than the limits. Cycles are left to the import's own check.
fn check_instances(doc: &Value) -> Result<(), String> {
    let nodes = doc["nodes"].as_array().map_or(&[][..], Vec::as_slice);
    let n = nodes.len();
    let triangles_of_mesh = |m: &Value| -> u64 {
        let Some(mesh) = doc["meshes"].get(m.as_u64().unwrap_or(u64::MAX) as usize) else {
            return 0;
        };
        mesh["primitives"]
            .as_array()
            .into_iter()
            .flatten()
            .map(|p| {
                let acc = p["indices"]
                    .as_u64()
                    .or_else(|| p["attributes"]["POSITION"].as_u64());
                let count = acc
                    .and_then(|a| doc["accessors"].get(a as usize))
                    .and_then(|a| a["count"].as_u64())
                    .unwrap_or(0);
                count / 3
            })
            .sum()
    };
    // (instances, triangles) per node; None while on the stack.
    let mut memo: Vec<Option<(u64, u64)>> = vec![None; n];
    let mut state = vec![0u8; n]; // 0 new, 1 on the stack, 2 done
    for root in 0..n {
        if state[root] != 0 {
            continue;
        }
        let mut stack: Vec<(usize, usize)> = vec![(root, 0)];
        state[root] = 1;
        while let Some(&(node, child)) = stack.last() {
            let children = nodes[node]["children"]
                .as_array()
                .map_or(&[][..], Vec::as_slice);
            if let Some(c) = children.get(child) {
                if let Some(top) = stack.last_mut() {
                    top.1 += 1;
                }
                let Some(c) = c.as_u64().map(|c| c as usize).filter(|&c| c < n) else {
                    return Err(format!(
                        "nodes[{node}].children[{child}] is {c}, but the file has {n} nodes"
                    ));
                };
                match state[c] {
                    0 => {
                        state[c] = 1;
                        stack.push((c, 0));
                    }
                    1 => return Err(format!("nodes[{c}]: the node hierarchy has a cycle")),
                    _ => {}
                }
                continue;
            }
            let own = u64::from(nodes[node].get("mesh").is_some());
            let own_tris = nodes[node].get("mesh").map_or(0, triangles_of_mesh);
            let (mut inst, mut tris) = (own, own_tris);
            for c in children.iter().filter_map(Value::as_u64) {
                let (ci, ct) = memo[c as usize].unwrap_or((0, 0));
                inst = inst.saturating_add(ci);
                tris = tris.saturating_add(ct);
            }
            if inst > MAX_GLTF_INSTANCES || tris > MAX_GLTF_TRIANGLES {
                return Err(format!(
                    "nodes[{node}] places {inst} mesh instances with {tris} triangles: more than the limit of {MAX_GLTF_INSTANCES} instances and {MAX_GLTF_TRIANGLES} triangles per import (docs/formats.md, \"Limits\")"
                ));
            }
            memo[node] = Some((inst, tris));
            state[node] = 2;
            stack.pop();
        }
    }
    // The roots a scene lists may repeat a node: count them too.
    let mut total = (0u64, 0u64);
    let roots: Vec<u64> = match doc["scenes"].get(doc["scene"].as_u64().unwrap_or(0) as usize) {
        Some(s) => s["nodes"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(Value::as_u64)
            .collect(),
        None => {
            let mut is_child = vec![false; n];
            for node in nodes {
                for c in node["children"].as_array().into_iter().flatten() {
                    if let Some(c) = c.as_u64().filter(|&c| (c as usize) < n) {
                        is_child[c as usize] = true;
                    }
                }
            }
            (0..n as u64).filter(|&i| !is_child[i as usize]).collect()
        }
    };
    for r in roots {
        let (i, t) = memo.get(r as usize).copied().flatten().unwrap_or((0, 0));
        total = (total.0.saturating_add(i), total.1.saturating_add(t));
    }
    if total.0 > MAX_GLTF_INSTANCES || total.1 > MAX_GLTF_TRIANGLES {
        return Err(format!(
            "the scene places {} mesh instances with {} triangles: more than the limit of {MAX_GLTF_INSTANCES} instances and {MAX_GLTF_TRIANGLES} triangles per import (docs/formats.md, \"Limits\")",
            total.0, total.1
        ));
    }
    Ok(())
}

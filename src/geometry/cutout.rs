//! Alpha cut-outs (glTF `alphaMode: MASK`, docs/gltf.md, "Cut-outs"): a
//! triangle exists only where its alpha is at least the cutoff. Every ray
//! query of [`super::Geometry`] passes where it does not: the traversal
//! rejects such a hit in its visit callback and goes on (the any-hit
//! filtering of obvhs's `ray_traverse_anyhit`, whose loop `traverse.rs`
//! is), so no ray is cast again from beyond the hit: there is no
//! self-intersection to avoid and no bound on the number of holes a ray
//! passes through.

use super::attributes::Attributes;
use crate::texture::Texture;
use glam::DVec2;
use std::sync::Arc;

/// Where the alpha of a cut-out comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum Alpha {
    /// The same alpha everywhere (a factor without a texture).
    Constant(f64),
    /// Channel 1 of a texture at texture coordinate set `uv_set`.
    Texture {
        /// The texture (its channel 1 is the alpha, factor included).
        texture: Arc<Texture>,
        /// The `TEXCOORD_n` set it is looked up with.
        uv_set: u32,
    },
}

/// A cut-out: the surface exists where alpha ≥ `cutoff`.
#[derive(Clone, Debug, PartialEq)]
pub struct CutOut {
    /// The alpha at each point.
    pub alpha: Alpha,
    /// glTF `alphaCutoff` (default 0.5), dimensionless.
    pub cutoff: f64,
}

impl CutOut {
    /// Whether the surface exists at barycentric coordinates `b` of
    /// triangle `t` of an owner with vertex attributes `attrs`.
    #[inline]
    pub fn opaque(&self, attrs: Option<&Attributes>, t: u32, b: [f64; 3]) -> bool {
        let alpha = match &self.alpha {
            Alpha::Constant(a) => *a,
            Alpha::Texture { texture, uv_set } => {
                let uv = attrs.map_or(DVec2::ZERO, |a| a.uv(t, b, *uv_set));
                texture.sample(uv)[1]
            }
        };
        alpha >= self.cutoff
    }
}

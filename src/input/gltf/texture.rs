//! glTF textures for the material mapping (docs/gltf.md, "Textures"): the
//! images of `baseColorTexture`, `metallicRoughnessTexture` and
//! `emissiveTexture`, read from a buffer view, a `data:` URI or a file
//! beside the glTF file, and decoded (PNG and JPEG, the `image` crate).
//!
//! The single-band scene takes each texture by its **mean over the
//! texels**: colours decoded from sRGB to linear first (glTF: base colour
//! and emissive textures are sRGB, metallic-roughness linear), then
//! averaged per channel. The mean of a texture times its factor is the
//! mean of the product (the factor is constant), so a material whose
//! texture varies takes its average, not the default of its factor: a
//! wooden barrel whose metallic channel is 0 stays diffuse instead of
//! becoming chrome. The variation over the surface is not mapped (a
//! warning says so). A texture that is missing, undecodable or a Git LFS
//! pointer is an error naming the image and the file.

use std::path::Path;

use base64::Engine as _;

/// Per-channel means of a decoded texture, in [0, 1]: linear RGBA.
pub(crate) type Mean = [f64; 4];

/// The sRGB decoding curve (IEC 61966-2-1) of an encoded value in [0, 1].
pub fn srgb_to_linear(c: f64) -> f64 {
    if c <= 0.040_45 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The images of one glTF file, decoded on first use.
pub(crate) struct Textures<'a> {
    buffers: &'a [Vec<u8>],
    dir: &'a Path,
    /// Per image: its texels as RGBA in [0, 1], once decoded.
    decoded: Vec<Option<Vec<[f32; 4]>>>,
}

impl<'a> Textures<'a> {
    /// The textures of `document`, with its `buffers`; relative URIs are
    /// resolved in `dir`.
    pub(crate) fn new(document: &gltf::Document, buffers: &'a [Vec<u8>], dir: &'a Path) -> Self {
        Textures {
            buffers,
            dir,
            decoded: vec![None; document.images().len()],
        }
    }

    /// The bytes of an image.
    fn bytes(&self, image: &gltf::Image<'_>, what: &str) -> Result<Vec<u8>, String> {
        match image.source() {
            gltf::image::Source::View { view, .. } => {
                let buffer = self.buffers.get(view.buffer().index()).ok_or_else(|| {
                    format!("{what}: buffers[{}] is missing", view.buffer().index())
                })?;
                let end = view.offset().checked_add(view.length());
                match end.and_then(|e| buffer.get(view.offset()..e)) {
                    Some(b) => Ok(b.to_vec()),
                    None => Err(format!(
                        "{what}: bufferViews[{}] runs past the end of buffers[{}]",
                        view.index(),
                        view.buffer().index()
                    )),
                }
            }
            gltf::image::Source::Uri { uri, .. } if uri.starts_with("data:") => {
                let (_, payload) = uri
                    .split_once(";base64,")
                    .ok_or_else(|| format!("{what}: only base64 data URIs are supported"))?;
                base64::engine::general_purpose::STANDARD
                    .decode(payload)
                    .map_err(|e| format!("{what}: bad base64 data: {e}"))
            }
            gltf::image::Source::Uri { uri, .. } => {
                let p = self.dir.join(super::data::percent_decode(uri));
                let bytes = std::fs::read(&p)
                    .map_err(|e| format!("{what}: cannot read the texture {}: {e}", p.display()))?;
                super::lfs::check(&bytes, &format!("{what}: {}", p.display()))?;
                Ok(bytes)
            }
        }
    }

    /// The per-channel mean of `image`, sRGB-decoded in R, G and B when
    /// `srgb` (colour textures); alpha is always linear.
    pub(crate) fn mean(&mut self, image: &gltf::Image<'_>, srgb: bool) -> Result<Mean, String> {
        let k = image.index();
        let what = match image.name() {
            Some(n) => format!("images[{k}] {}", crate::input::json::quote(n)),
            None => format!("images[{k}]"),
        };
        if self.decoded.get(k).is_some_and(Option::is_none) {
            let bytes = self.bytes(image, &what)?;
            super::lfs::check(&bytes, &what)?;
            let img = image::load_from_memory(&bytes)
                .map_err(|e| format!("{what}: cannot decode the image: {e}"))?
                .into_rgba32f();
            self.decoded[k] = Some(img.pixels().map(|p| p.0).collect());
        }
        let Some(Some(texels)) = self.decoded.get(k) else {
            return Err(format!("{what}: no such image"));
        };
        if texels.is_empty() {
            return Err(format!("{what}: the image has no pixels"));
        }
        let mut sum = [0.0f64; 4];
        for t in texels {
            for c in 0..4 {
                let v = f64::from(t[c]).clamp(0.0, 1.0);
                sum[c] += if srgb && c < 3 { srgb_to_linear(v) } else { v };
            }
        }
        Ok(sum.map(|s| s / texels.len() as f64))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_decoding_is_the_standard_curve() {
        assert_eq!(srgb_to_linear(0.0), 0.0);
        assert!((srgb_to_linear(1.0) - 1.0).abs() < 1e-15);
        // 188/255 → 0.5029 (the inverse of the preview's encoding of 0.5).
        assert!((srgb_to_linear(188.0 / 255.0) - 0.502_886).abs() < 1e-6);
        let b = 0.040_45;
        // Continuous at the break up to the rounding of the standard's
        // constants (2.3e-9, far below an 8-bit level).
        assert!((srgb_to_linear(b) - srgb_to_linear(b + 1e-12)).abs() < 1e-8);
    }
}

//! glTF textures for the material mapping (docs/gltf.md, "Textures"): the
//! images of `baseColorTexture`, `metallicRoughnessTexture` and
//! `emissiveTexture`, read from a buffer view, a `data:` URI or a file
//! beside the glTF file, decoded once (PNG and JPEG, the `image` crate),
//! and turned into the two-channel [`Texture`]s a material looks up at a
//! point's texture coordinates, with their samplers' wrap modes and
//! filter.
//!
//! Colour textures (base colour, emissive) are sRGB-encoded and decoded
//! to linear first, as glTF specifies; metallic-roughness and alpha are
//! linear. Each texel is then multiplied by its factor and reduced to
//! what the single-band material needs (the caller's function: a
//! luminance and an alpha, a roughness and a metalness), so a lookup at
//! run time is the parameter itself. A texture that is missing,
//! undecodable or a Git LFS pointer is an error naming the image and the
//! file.

use std::path::Path;
use std::sync::Arc;

use base64::Engine as _;

use crate::input::desc::TextureRef;
use crate::texture::{Filter, Texture, Wrap};

/// The sRGB decoding curve (IEC 61966-2-1) of an encoded value in [0, 1].
pub fn srgb_to_linear(c: f64) -> f64 {
    if c <= 0.040_45 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// A decoded image: its size and its texels as encoded, RGBA in [0, 1].
struct Decoded {
    width: u32,
    height: u32,
    texels: Vec<[f32; 4]>,
}

/// The images of one glTF file, each decoded on first use and kept for
/// the import.
pub(crate) struct Textures<'a> {
    buffers: &'a [Vec<u8>],
    dir: &'a Path,
    decoded: Vec<Option<Decoded>>,
}

impl<'a> Textures<'a> {
    /// The textures of `document`, with its `buffers`; relative URIs are
    /// resolved in `dir`.
    pub(crate) fn new(document: &gltf::Document, buffers: &'a [Vec<u8>], dir: &'a Path) -> Self {
        Textures {
            buffers,
            dir,
            decoded: document.images().map(|_| None).collect(),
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

    /// The name of `image` in messages: `images[k]`, with its name.
    pub(crate) fn label(image: &gltf::Image<'_>) -> String {
        let k = image.index();
        match image.name() {
            Some(n) => format!("images[{k}] {}", crate::input::json::quote(n)),
            None => format!("images[{k}]"),
        }
    }

    /// Decodes `image` unless it already is.
    fn decode(&mut self, image: &gltf::Image<'_>) -> Result<&Decoded, String> {
        let k = image.index();
        let what = Self::label(image);
        if self.decoded.get(k).is_some_and(Option::is_none) {
            let bytes = self.bytes(image, &what)?;
            super::lfs::check(&bytes, &what)?;
            let img = image::load_from_memory(&bytes)
                .map_err(|e| format!("{what}: cannot decode the image: {e}"))?
                .into_rgba32f();
            let (width, height) = img.dimensions();
            if width == 0 || height == 0 {
                return Err(format!("{what}: the image has no pixels"));
            }
            self.decoded[k] = Some(Decoded {
                width,
                height,
                texels: img.pixels().map(|p| p.0).collect(),
            });
        }
        match self.decoded.get(k) {
            Some(Some(d)) => Ok(d),
            _ => Err(format!("{what}: no such image")),
        }
    }

    /// The texture of `info` as a two-channel map: each texel's linear
    /// RGBA (R, G, B sRGB-decoded when `srgb`; alpha always linear),
    /// clamped to [0, 1], through `reduce`; with the texture's sampler and
    /// the `TEXCOORD_n` set `info` names.
    pub(crate) fn map(
        &mut self,
        info: &gltf::texture::Info<'_>,
        srgb: bool,
        reduce: impl Fn([f64; 4]) -> [f64; 2],
    ) -> Result<TextureRef, String> {
        let texture = info.texture();
        let image = texture.source();
        let source = Self::label(&image);
        let d = self.decode(&image)?;
        let decode = |c: f32, colour: bool| {
            let v = f64::from(c).clamp(0.0, 1.0);
            if colour && srgb {
                srgb_to_linear(v)
            } else {
                v
            }
        };
        let texels = d
            .texels
            .iter()
            .map(|t| {
                let rgba = [
                    decode(t[0], true),
                    decode(t[1], true),
                    decode(t[2], true),
                    decode(t[3], false),
                ];
                reduce(rgba).map(|x| x as f32)
            })
            .collect();
        let sampler = texture.sampler();
        let wrap = |w: gltf::texture::WrappingMode| match w {
            gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
            gltf::texture::WrappingMode::ClampToEdge => Wrap::ClampToEdge,
            gltf::texture::WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
        };
        let filter = match sampler.mag_filter() {
            Some(gltf::texture::MagFilter::Nearest) => Filter::Nearest,
            _ => Filter::Linear,
        };
        let texture = Texture::new(
            d.width,
            d.height,
            texels,
            [wrap(sampler.wrap_s()), wrap(sampler.wrap_t())],
            filter,
        )
        .ok_or_else(|| format!("{source}: the image has no pixels"))?;
        Ok(TextureRef {
            texture: Arc::new(texture),
            uv_set: info.tex_coord(),
            source,
        })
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

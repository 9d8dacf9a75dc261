//! Images sampled at texture coordinates (docs/gltf.md, "Textures"): a
//! decoded image of two linear channels per texel, its sampler's wrap
//! modes and filter, and the lookup at a point (u, v).
//!
//! Conventions are glTF 2.0's, which are OpenGL's (OpenGL 4.6 §8.14,
//! "Texture minification", and §8.14.2 for the wrap modes): texel (i, j)
//! covers [i, i + 1] × [j, j + 1] in units of texels and its value sits
//! at its centre (i + ½, j + ½); u runs along the image's rows, v down
//! its columns from the first (top) row, so (0, 0) is the top-left corner
//! of the image. Bilinear filtering interpolates the four texel centres
//! around u·W − ½, v·H − ½; nearest filtering takes the texel that holds
//! (u·W, v·H). A path tracer samples a surface at points, with no pixel
//! footprint, so there is nothing to minify: the magnification filter is
//! the one that applies, and mipmaps are not built.
//!
//! What the two channels mean is the caller's business (the glTF import
//! stores, e.g., a base colour's luminance and its alpha); texels are
//! stored already linear (sRGB decoded) and multiplied by their factors,
//! so a lookup is the value the material needs.

use glam::DVec2;

/// How a texture coordinate outside [0, 1] is brought into the image
/// (glTF `sampler.wrapS`/`wrapT`, OpenGL's wrap modes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wrap {
    /// Periodic with period 1 (`REPEAT`, 10497; glTF's default).
    Repeat,
    /// Texel indices clamped to the edge texels (`CLAMP_TO_EDGE`, 33071).
    ClampToEdge,
    /// Periodic with period 2, every other period mirrored
    /// (`MIRRORED_REPEAT`, 33648).
    MirroredRepeat,
}

/// How texels are combined at a point (glTF `sampler.magFilter`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Filter {
    /// Bilinear interpolation of the four nearest texel centres (`LINEAR`,
    /// 9729; the default when the sampler gives none).
    Linear,
    /// The texel that contains the point (`NEAREST`, 9728).
    Nearest,
}

/// A decoded image of two linear channels per texel, with its sampler.
#[derive(Clone, PartialEq)]
pub struct Texture {
    width: u32,
    height: u32,
    /// Row-major from the top row: texel (i, j) is `texels[j·width + i]`.
    texels: Vec<[f32; 2]>,
    wrap: [Wrap; 2],
    filter: Filter,
}

impl std::fmt::Debug for Texture {
    /// The size and sampler, not the texels (a texture is megabytes).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Texture")
            .field("size", &[self.width, self.height])
            .field("wrap", &self.wrap)
            .field("filter", &self.filter)
            .finish_non_exhaustive()
    }
}

impl Texture {
    /// A `width` × `height` texture of `texels` (row-major from the top
    /// row) with wrap modes `[wrapS, wrapT]` and `filter`; `None` if the
    /// image is empty or the texel count is not `width · height`.
    pub fn new(
        width: u32,
        height: u32,
        texels: Vec<[f32; 2]>,
        wrap: [Wrap; 2],
        filter: Filter,
    ) -> Option<Texture> {
        let n = u64::from(width) * u64::from(height);
        (n > 0 && texels.len() as u64 == n).then_some(Texture {
            width,
            height,
            texels,
            wrap,
            filter,
        })
    }

    /// Width and height in texels.
    pub fn size(&self) -> [u32; 2] {
        [self.width, self.height]
    }

    /// The wrap modes `[wrapS, wrapT]`.
    pub fn wrap(&self) -> [Wrap; 2] {
        self.wrap
    }

    /// The filter.
    pub fn filter(&self) -> Filter {
        self.filter
    }

    /// The mean of each channel over the texels (what a lookup averages
    /// to over one period of a REPEAT-wrapped texture).
    pub fn mean(&self) -> [f64; 2] {
        let mut sum = [0.0f64; 2];
        for t in &self.texels {
            sum[0] += f64::from(t[0]);
            sum[1] += f64::from(t[1]);
        }
        let n = self.texels.len() as f64;
        [sum[0] / n, sum[1] / n]
    }

    /// The least and the largest value of channel `c` (0 or 1) over the
    /// texels: every lookup lies between them (a bilinear mix of texels
    /// cannot leave their range).
    pub fn range(&self, c: usize) -> (f64, f64) {
        self.texels
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), t| {
                let v = f64::from(t[c]);
                (lo.min(v), hi.max(v))
            })
    }

    /// Both channels at texture coordinates `uv` (finite; glTF's u along
    /// the rows, v down from the top row), filtered and wrapped as the
    /// sampler says (module documentation). No allocation.
    #[inline]
    pub fn sample(&self, uv: DVec2) -> [f64; 2] {
        let (w, h) = (f64::from(self.width), f64::from(self.height));
        match self.filter {
            Filter::Nearest => {
                let i = wrap_index((uv.x * w).floor(), w, self.wrap[0]);
                let j = wrap_index((uv.y * h).floor(), h, self.wrap[1]);
                self.texel(i, j).map(f64::from)
            }
            Filter::Linear => {
                // OpenGL 4.6 eq. 8.9–8.11: the texel centres around the point.
                let x = uv.x * w - 0.5;
                let y = uv.y * h - 0.5;
                let (x0, y0) = (x.floor(), y.floor());
                let (a, b) = (x - x0, y - y0);
                let i0 = wrap_index(x0, w, self.wrap[0]);
                let i1 = wrap_index(x0 + 1.0, w, self.wrap[0]);
                let j0 = wrap_index(y0, h, self.wrap[1]);
                let j1 = wrap_index(y0 + 1.0, h, self.wrap[1]);
                let (t00, t10) = (self.texel(i0, j0), self.texel(i1, j0));
                let (t01, t11) = (self.texel(i0, j1), self.texel(i1, j1));
                let mix = |c: usize| {
                    let top = (1.0 - a) * f64::from(t00[c]) + a * f64::from(t10[c]);
                    let bottom = (1.0 - a) * f64::from(t01[c]) + a * f64::from(t11[c]);
                    (1.0 - b) * top + b * bottom
                };
                [mix(0), mix(1)]
            }
        }
    }

    #[inline]
    fn texel(&self, i: usize, j: usize) -> [f32; 2] {
        self.texels[j * self.width as usize + i]
    }
}

/// The texel index of the integer-valued `i` (a texel count from the
/// image's first texel, any sign) in an image `n` texels wide, by the wrap
/// mode (OpenGL 4.6 §8.14.2, Table 8.20). Computed in f64, where integer
/// values are exact, so coordinates far outside [0, 1] cannot overflow.
#[inline]
fn wrap_index(i: f64, n: f64, wrap: Wrap) -> usize {
    let k = match wrap {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::ClampToEdge => i.clamp(0.0, n - 1.0),
        Wrap::MirroredRepeat => {
            let m = i.rem_euclid(2.0 * n);
            if m < n {
                m
            } else {
                2.0 * n - 1.0 - m
            }
        }
    };
    // NaN (a non-finite coordinate, which the import refuses) lands on 0.
    (k as usize).min(n as usize - 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2 × 2 texture: channel 0 holds 1, 2 (top row), 3, 4 (bottom).
    fn t(wrap: Wrap, filter: Filter) -> Texture {
        let texels = vec![[1.0, 0.0], [2.0, 0.0], [3.0, 0.0], [4.0, 1.0]];
        Texture::new(2, 2, texels, [wrap; 2], filter).expect("texture")
    }

    fn at(t: &Texture, u: f64, v: f64) -> f64 {
        t.sample(DVec2::new(u, v))[0]
    }

    #[test]
    fn texel_centres_hold_their_values_and_bilinear_mixes_between() {
        let tex = t(Wrap::ClampToEdge, Filter::Linear);
        assert_eq!(at(&tex, 0.25, 0.25), 1.0);
        assert_eq!(at(&tex, 0.75, 0.25), 2.0);
        assert_eq!(at(&tex, 0.25, 0.75), 3.0);
        assert_eq!(at(&tex, 0.75, 0.75), 4.0);
        assert_eq!(at(&tex, 0.5, 0.5), 2.5);
        assert_eq!(at(&tex, 0.5, 0.25), 1.5);
        // Clamped: the edge texel beyond the outer centres.
        assert_eq!(at(&tex, 0.0, 0.0), 1.0);
        assert_eq!(at(&tex, -3.0, 7.0), 3.0);
        assert_eq!(tex.sample(DVec2::new(0.75, 0.75))[1], 1.0);
    }

    #[test]
    fn wrap_modes_follow_opengl() {
        let rep = t(Wrap::Repeat, Filter::Linear);
        // At u = 0 the left and right columns mix: (1 + 2)/2.
        assert_eq!(at(&rep, 0.0, 0.25), 1.5);
        assert_eq!(at(&rep, 1.25, 0.25), 1.0);
        assert_eq!(at(&rep, -0.75, 0.25), 1.0);
        assert_eq!(at(&rep, 1e12 + 0.25, 0.25), 1.0);
        let mir = t(Wrap::MirroredRepeat, Filter::Linear);
        // Mirrored: u = 1.25 is u = 0.75 of the mirrored copy.
        assert_eq!(at(&mir, 1.25, 0.25), 2.0);
        assert_eq!(at(&mir, 1.75, 0.25), 1.0);
        assert_eq!(at(&mir, -0.25, 0.25), 1.0);
        assert_eq!(at(&mir, 0.0, 0.25), 1.0);
        assert_eq!(at(&mir, 2.25, 0.25), 1.0);
        let near = t(Wrap::Repeat, Filter::Nearest);
        assert_eq!(at(&near, 0.49, 0.51), 3.0);
        assert_eq!(at(&near, 0.51, 0.49), 2.0);
        assert_eq!(at(&near, -0.01, 0.0), 2.0);
        assert_eq!(t(Wrap::Repeat, Filter::Linear).mean(), [2.5, 0.25]);
        assert!(Texture::new(2, 2, vec![[0.0; 2]; 3], [Wrap::Repeat; 2], Filter::Linear).is_none());
    }
}

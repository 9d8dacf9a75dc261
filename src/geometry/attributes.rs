//! What a mesh's vertices carry besides their positions: texture
//! coordinate sets and vertex normals (glTF `TEXCOORD_n` and `NORMAL`),
//! interpolated at a point of a triangle by its barycentric coordinates.
//!
//! The rule for vertex normals is docs/theory.md §11: the interpolated
//! normal, normalised and turned into the hemisphere of the triangle's
//! front (geometric) normal, is the *shading* normal the BSDF is
//! evaluated with; the geometric normal keeps every cosine of the path
//! integral (`crate::bsdf::shading`). A triangle whose three vertex
//! normals all equal its front normal (to [`FLAT_SINE`]) is flat: it is
//! marked so at construction and shaded with its geometric normal, so a
//! flat mesh with normals gives the same bits as one without.

use glam::{DVec2, DVec3};

/// Largest sine of the angle between a vertex normal and a triangle's
/// front normal (either orientation) for which the triangle counts as
/// flat: about 2·10⁻⁴ degrees, far below what an exporter means by a
/// smooth normal and above the rounding of normals stored in f32.
pub const FLAT_SINE: f64 = 1e-6;

/// The vertex attributes of one owner's triangles (one mesh).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Attributes {
    /// The owner's triangles as vertex indices, in primitive order
    /// (`Prim::index`).
    pub indices: Vec<[u32; 3]>,
    /// Texture coordinates per set and vertex: `uv[k][i]` is vertex i's
    /// `TEXCOORD_k` (an empty set is one no material uses).
    pub uv: Vec<Vec<[f32; 2]>>,
    /// Unit vertex normals in the world frame, one per vertex, or empty.
    pub normals: Vec<DVec3>,
    /// Per triangle: whether its vertex normals differ from its front
    /// normal (false for every triangle without normals). Filled by
    /// [`Attributes::mark_smooth`].
    pub smooth: Vec<bool>,
}

impl Attributes {
    /// Marks every triangle whose vertex normals are not all parallel to
    /// its front normal `front[t]` (unit) as smooth (see [`FLAT_SINE`]).
    pub fn mark_smooth(&mut self, front: impl Fn(usize) -> DVec3) {
        self.smooth = self
            .indices
            .iter()
            .enumerate()
            .map(|(t, ix)| {
                !self.normals.is_empty() && {
                    let n = front(t);
                    ix.iter()
                        .any(|&i| self.normals[i as usize].cross(n).length() > FLAT_SINE)
                }
            })
            .collect();
    }

    /// Whether triangle `t` has a shading normal of its own.
    #[inline]
    pub fn is_smooth(&self, t: u32) -> bool {
        self.smooth.get(t as usize).copied().unwrap_or(false)
    }

    /// Texture coordinates of set `set` at barycentric coordinates `b` of
    /// triangle `t`; (0, 0) if the owner has no such set.
    #[inline]
    pub fn uv(&self, t: u32, b: [f64; 3], set: u32) -> DVec2 {
        let (Some(ix), Some(uv)) = (self.indices.get(t as usize), self.uv.get(set as usize)) else {
            return DVec2::ZERO;
        };
        let at = |k: usize| {
            uv.get(ix[k] as usize).map_or(DVec2::ZERO, |c| {
                DVec2::new(f64::from(c[0]), f64::from(c[1]))
            })
        };
        b[0] * at(0) + b[1] * at(1) + b[2] * at(2)
    }

    /// The shading normal of smooth triangle `t` at barycentric
    /// coordinates `b`, in the hemisphere of its unit front normal `ng`:
    /// the interpolated vertex normal, normalised (Phong's
    /// interpolation). `None` for a flat triangle, or where the
    /// interpolated normal vanishes.
    #[inline]
    pub fn shading_normal(&self, t: u32, b: [f64; 3], ng: DVec3) -> Option<DVec3> {
        if !self.is_smooth(t) {
            return None;
        }
        let ix = self.indices.get(t as usize)?;
        let n = |k: usize| self.normals.get(ix[k] as usize).copied();
        let ns = (b[0] * n(0)? + b[1] * n(1)? + b[2] * n(2)?).try_normalize()?;
        Some(if ns.dot(ng) < 0.0 { -ns } else { ns })
    }
}

/// Barycentric coordinates (b0, b1, b2) of the point `x` (metres) of the
/// plane of triangle `p`: x = b0 p0 + b1 p1 + b2 p2, from the normal
/// equations of the two edges (offsets from p0, so that far-off scenes keep
/// their precision). The point need not lie exactly in the plane: it is
/// projected onto it.
#[inline]
pub fn barycentric(p: &[DVec3; 3], x: DVec3) -> [f64; 3] {
    let (e1, e2, q) = (p[1] - p[0], p[2] - p[0], x - p[0]);
    let (d11, d12, d22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
    let (q1, q2) = (q.dot(e1), q.dot(e2));
    let den = d11 * d22 - d12 * d12;
    if den <= 0.0 {
        return [1.0, 0.0, 0.0];
    }
    let b1 = (d22 * q1 - d12 * q2) / den;
    let b2 = (d11 * q2 - d12 * q1) / den;
    [1.0 - b1 - b2, b1, b2]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn barycentrics_reproduce_the_point_and_attributes_interpolate() {
        let p = [
            DVec3::new(1e5, 0.0, 0.0),
            DVec3::new(1e5 + 2.0, 0.0, 0.0),
            DVec3::new(1e5, 1.0, 0.5),
        ];
        let b = [0.2, 0.3, 0.5];
        let x = b[0] * p[0] + b[1] * p[1] + b[2] * p[2];
        let got = barycentric(&p, x);
        for k in 0..3 {
            assert!((got[k] - b[k]).abs() < 1e-9, "{got:?}");
        }
        let mut a = Attributes {
            indices: vec![[0, 1, 2]],
            uv: vec![vec![[0.0, 0.0], [1.0, 0.0], [0.0, 2.0]]],
            normals: vec![DVec3::Z, DVec3::Z, DVec3::Z],
            smooth: Vec::new(),
        };
        let uv = a.uv(0, b, 0);
        assert!((uv - DVec2::new(0.3, 1.0)).length() < 1e-12, "{uv}");
        assert_eq!(a.uv(0, b, 1), DVec2::ZERO);
        // Normals equal to the front normal (either orientation): flat.
        a.mark_smooth(|_| -DVec3::Z);
        assert!(!a.is_smooth(0));
        assert_eq!(a.shading_normal(0, b, DVec3::Z), None);
        a.normals[2] = DVec3::new(0.6, 0.0, -0.8);
        a.mark_smooth(|_| DVec3::Z);
        assert!(a.is_smooth(0));
        // Interpolated (0.3, 0, 0.1) after the flip of the third normal's
        // share: b2 · (0.6, 0, −0.8) + (b0 + b1) · (0, 0, 1).
        let ns = a.shading_normal(0, b, DVec3::Z).expect("smooth");
        let want = DVec3::new(0.3, 0.0, 0.5 - 0.4).normalize();
        assert!((ns - want).length() < 1e-12, "{ns}");
        assert!(a.shading_normal(0, b, -DVec3::Z).expect("flipped").z < 0.0);
    }
}

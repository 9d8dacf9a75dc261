//! Multiple importance sampling weights over the (s, t) strategies
//! (docs/theory.md §6, §6.1; Veach 1997 §10.2; pbrt 3rd ed. §16.3.4).
//!
//! Two implementations of one formula: [`reference::weight`], which
//! writes out the densities of the whole path and sums over every strategy
//! (O(path length); the reference, and what tests/suite/mis.rs checks), and
//! [`weight_edge`] and [`weight_hit`] ([`recursive`]), which the estimator
//! uses: the sums over the strategies that differ from (s, t) only inside
//! one subpath are kept per subpath vertex ([`prepare`]), so a connection
//! costs four direction densities and O(1) arithmetic (the recursion of
//! Georgiev 2012, "Implementing vertex connection and merging", written in
//! the pL/pE ratios below). A unit test compares the two on every
//! connection of the paths of every shipped scene ([`reference::check`]).
//!
//! For a complete path x₀ … x_{n−1} (x₀ on a light, x_{n−1} on the sensor)
//! made by strategy s, let pL[i] be the density of x_i when generated from
//! the light side and pE[i] when generated from the eye side. Then
//! p_{s+1}/p_s = pL[s]/pE[s], and the weight is 1/Σ_{s'} (p_{s'}/p_s)^β over
//! the strategies s' that can produce the path and that the estimator uses.
//! Zero densities next to delta vertices are replaced by 1: a delta vertex
//! contributes the same factor to every strategy that can use it.
//!
//! The recursive weight in pL/pE ratios (docs/theory.md §6.1).
//!
//! Strategy s' takes x₀ … x_{s'−1} from the light, the rest from the eye:
//!   p_{s'} = Π_{i<s'} pL[i] · Π_{i≥s'} pE[i],
//!   p_{s'+1}/p_{s'} = pL[s']/pE[s'],
//!   1/w_s = Σ_{s' valid} (p_{s'}/p_s)^β = 1 + E + L.
//! prepare, on each subpath v₀ v₁ …, r_k = (pdf_rev/pdf_fwd)^β at v_k:
//!   S₀ = [the other side's endpoint can be hit],
//!   S_j = [v_{j−1}, v_j not delta] + r_{j−1} · S_{j−1}.
//! weight_edge, joining y = y_{s−1} and z = z_{t−1}, with
//! a_k = (pL/pE)^β at z_k and b_k = (pE/pL)^β at y_k:
//!   E = a_{t−1} · ([z_{t−2} not delta] + a_{t−2} · S^E_{t−2}),
//!   L = b_{s−1} · ([y_{s−2} not delta] + b_{s−2} · S^L_{s−2}),
//! where a_{t−1}, a_{t−2}, b_{s−1}, b_{s−2} use the four densities the
//! edge changes; t = 1: E = a₀ · [sensor hittable];
//! s = 1: L = b₀ · [light hittable].
//!
//! Worked example, s = 2, t = 2: x₀ x₁ x₂ x₃ = y₀ y₁ z₁ z₀.
//! Stored (pdf_fwd):  pL[0] = y₀ (P(light)/A_L)   pL[1] = y₁
//!                    pE[3] = z₀ (mixture)        pE[2] = z₁
//! Stored (mis_sum):  S^L₀ = [light hittable],  S^E₀ = [sensor hittable];
//!                    S^L₁, S^E₁ are stored too and serve s = 3, t = 3.
//! Changed by the edge e:
//!   pL[2] = e.y_pdf · e.to_z           z₁ from y₁, y₁ reached from y₀
//!   pL[3] = e.z_pdf_rev · z₁.g_rev     z₀ from z₁, z₁ reached from y₁
//!   pE[1] = e.z_pdf · e.to_y           y₁ from z₁, z₁ reached from z₀
//!   pE[0] = e.y_pdf_rev · y₁.g_rev     y₀ from y₁, y₁ reached from z₁
//! Explicit:
//!   p₀ = pE0 pE1 pE2 pE3   p₁ = pL0 pE1 pE2 pE3   p₂ = pL0 pL1 pE2 pE3
//!   p₃ = pL0 pL1 pL2 pE3   p₄ = pL0 pL1 pL2 pL3
//!   1/w = v₀(p₀/p₂)^β + v₁(p₁/p₂)^β + 1 + v₃(p₃/p₂)^β + v₄(p₄/p₂)^β,
//!   v₀ = [light hittable], v₁ = [y₀ not delta] = 1,
//!   v₃ = [z₀ not delta], v₄ = [sensor hittable].
//!   p₃/p₂ = pL2/pE2,  p₄/p₂ = (pL2/pE2)(pL3/pE3),
//!   p₁/p₂ = pE1/pL1,  p₀/p₂ = (pE1/pL1)(pE0/pL0).
//! Recursive, a₁ = (pL2/pE2)^β, a₀ = (pL3/pE3)^β, b₁ = (pE1/pL1)^β,
//! b₀ = (pE0/pL0)^β, and S^E₀ = v₄, S^L₀ = v₀:
//!   1/w = 1 + (v₃ a₁ + v₄ a₁ a₀) + (v₁ b₁ + v₀ b₁ b₀)
//!       = 1 + a₁(v₃ + a₀ S^E₀) + b₁(v₁ + b₀ S^L₀) = 1 + E + L.
//! combine, one division:
//!   n_E = pL2^β (v₃ pE3^β + pL3^β S^E₀),  d_E = (pE2 pE3)^β,
//!   n_L = pE1^β (v₁ pL0^β + pE0^β S^L₀),  d_L = (pL1 pL0)^β,
//!   w = d_E d_L / (d_E d_L + n_E d_L + n_L d_E).
//! Numbers [m⁻²], both ends hittable, balance heuristic:
//!   pL = (4, 0.5, 0.2, 0.1), pE = (0.6, 0.3, 0.4, 1);
//!   p₀ … p₄ = 0.072, 0.48, 0.8, 0.4, 0.04 [m⁻⁸],
//!   Σ p_{s'}/p₂ = 0.09 + 0.6 + 1 + 0.5 + 0.05 = 2.24;
//!   E = 0.5 (1 + 0.1) = 0.55, L = 0.6 (1 + 0.15) = 0.69,
//!   1 + E + L = 2.24;
//!   n_E = 0.22, d_E = 0.4, n_L = 1.38, d_L = 2:
//!   w = 0.8 / (0.8 + 0.44 + 0.552) = 0.4464.
//! Power heuristic: 1/w = 1 + 0.2525 + 0.3681 = 1.6206 both ways.

mod recursive;
pub mod reference;

pub use recursive::{prepare, weight_edge, weight_hit};

use super::vertex::Vertex;

#[inline]
pub(super) fn remap0(x: f64) -> f64 {
    if x != 0.0 {
        x
    } else {
        1.0
    }
}

/// The subpaths and the fresh endpoint samples of one (s, t) connection.
pub struct Connection<'a> {
    /// Light subpath y₀ … (only the first s are used; s = 1 uses `light0`).
    pub light: &'a [Vertex],
    /// Eye subpath z₀ … (only the first t are used; t = 1 uses `sensor0`).
    pub eye: &'a [Vertex],
    /// Light vertices used.
    pub s: usize,
    /// Eye vertices used.
    pub t: usize,
    /// A freshly sampled light endpoint (s = 1).
    pub light0: Option<&'a Vertex>,
    /// A freshly sampled sensor endpoint (t = 1 with s ≥ 2).
    pub sensor0: Option<&'a Vertex>,
}

impl Connection<'_> {
    /// Vertex x_i of the complete path.
    #[inline]
    pub(super) fn x(&self, i: usize) -> &Vertex {
        if i < self.s {
            if i == 0 {
                if let Some(v) = self.light0 {
                    return v;
                }
            }
            &self.light[i]
        } else {
            let k = self.s + self.t - 1 - i;
            if k == 0 {
                if let Some(v) = self.sensor0 {
                    return v;
                }
            }
            &self.eye[k]
        }
    }
}

/// The edge of a connection with s ≥ 1 and t ≥ 1, between light-side
/// vertex y and eye-side vertex z, with the direction densities at both
/// ends as the contribution evaluated them (one BSDF, light or sensor
/// evaluation per end, [`crate::bsdf::PairEval`]).
#[derive(Clone, Copy, Debug)]
pub struct Edge {
    /// Area factor at z of a density leaving y: |cos θ_z| / d² (|cos θ_z|
    /// if y is at infinity, see [`Densities::pdf_dir`]).
    pub to_z: f64,
    /// Area factor at y of a density leaving z: |cos θ_y| / d² (1 if y is
    /// at infinity, whose "position" is a direction).
    pub to_y: f64,
    /// Solid-angle density of leaving y toward z in y's role (light
    /// endpoint for s = 1, else scatterer reached along `y.wo`); for y at
    /// infinity the disk density 1/(πR²).
    pub y_pdf: f64,
    /// Density of y scattering from the direction of z toward its own
    /// predecessor (s ≥ 2; unused otherwise).
    pub y_pdf_rev: f64,
    /// Solid-angle density of leaving z toward y in z's role (sensor
    /// endpoint for t = 1, else scatterer reached along `z.wo`).
    pub z_pdf: f64,
    /// Density of z scattering from the direction of y toward its own
    /// predecessor (t ≥ 2; unused otherwise).
    pub z_pdf_rev: f64,
}

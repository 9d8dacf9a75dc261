//! Goniometric light: a point whose intensity follows a luminaire's
//! photometric table (IES LM-63, EULUMDAT; docs/physics.md, "Lights").
//!
//! The table is over the type C angles of a local frame: γ from the axis
//! `axis` (γ = 0, the luminaire's nadir) and C around it, from the half-plane
//! of `u` (C = 0) toward `v` = u × axis (C = 90°), so that a luminaire
//! pointing down with u = +x has C = 90° along +y (counter-clockwise seen
//! from above, LM-63-2019 §5.14). A direction w has
//!
//!   γ = atan2(|w − (w·axis) axis|, w·axis),   C = atan2(w·v, w·u) ∈ [0, 2π).    (G1)
//!
//! The table arrives written out over C ∈ [0, 2π] (the file's symmetry
//! already applied, `crate::input::Luminaire::expanded`), nodes C_i, γ_j,
//! values I_ij [W sr⁻¹]. The intensity is the bilinear interpolant in
//! (C, γ) of the cell [C_i, C_i+1] × [γ_j, γ_j+1] holding w, 0 outside
//! [γ_0, γ_n]:
//!
//!   I(w) = (1−s)(1−t) I_ij + s(1−t) I_i+1,j + (1−s)t I_i,j+1 + s t I_i+1,j+1.      (G2)
//!
//! Power, exact for (G2): over a cell, the mean over C of (G2) is
//! A(1−t) + B t with A, B the means of the cell's two corners at γ_j and
//! at γ_j+1, so with a = γ_j, b = γ_j+1, Δ = b − a,
//!
//!   Φ_ij = ΔC [A (S0 − S1/Δ) + B S1/Δ],  S0 = cos a − cos b,
//!   S1 = ∫_a^b (γ − a) sin γ dγ = sin b − sin a − Δ cos b,                       (G3)
//!
//! and Φ = Σ Φ_ij [W]. Emission directions choose a cell with probability
//! Φ_ij/Φ and a direction uniformly in its solid angle Ω_ij = ΔC (cos a −
//! cos b) (C uniform, cos γ uniform): density p(w) = (Φ_ij/Φ)/Ω_ij [sr⁻¹],
//! exactly what [`GoniometricLight::pdf_dir`] returns. A cell has Φ_ij > 0
//! whenever any of its corners is > 0, so p > 0 wherever I > 0.

use crate::endpoint::DirSample;
use crate::math::distribution::Discrete;
use glam::DVec3;
use std::f64::consts::TAU;

/// A point light whose intensity is a photometric table.
#[derive(Clone, Debug)]
pub struct GoniometricLight {
    /// Position [m].
    pub position: DVec3,
    /// Unit γ = 0 axis.
    pub axis: DVec3,
    /// Unit direction of the C = 0 half-plane, perpendicular to `axis`.
    pub u: DVec3,
    /// Unit direction of the C = 90° half-plane, u × axis.
    pub v: DVec3,
    /// Horizontal nodes C_i [rad], 0 = C_0 < … < C_m = 2π.
    c: Vec<f64>,
    /// Vertical nodes γ_j [rad], increasing within [0, π].
    gamma: Vec<f64>,
    /// cos γ_j.
    cos_gamma: Vec<f64>,
    /// Intensities I_ij [W sr⁻¹] at (C_i, γ_j), index i·(n+1) + j.
    values: Vec<f64>,
    /// The cells by power Φ_ij, index i·n + j (n = γ nodes − 1).
    cells: Discrete,
    /// Solid-angle density of each cell's directions, (Φ_ij/Φ)/Ω_ij [sr⁻¹].
    cell_pdf: Vec<f64>,
    /// Φ of eq. (G3) [W].
    power: f64,
}

impl GoniometricLight {
    /// A light at `position` with γ = 0 along unit `axis` and C = 0 along
    /// unit `up` (perpendicular to `axis`), from a table over the horizontal
    /// angles `c_deg` (0 … 360, increasing) and the vertical angles
    /// `gamma_deg` (increasing within [0, 180]) with rows `rows[i][j]` [cd],
    /// times `scale` [W sr⁻¹ per cd]. `None` when the table is malformed or
    /// emits nothing.
    pub fn new(
        position: DVec3,
        axis: DVec3,
        up: DVec3,
        c_deg: &[f64],
        gamma_deg: &[f64],
        rows: &[Vec<f64>],
        scale: f64,
    ) -> Option<Self> {
        let (m, n) = (c_deg.len().checked_sub(1)?, gamma_deg.len().checked_sub(1)?);
        if m == 0 || n == 0 || rows.len() != m + 1 || rows.iter().any(|r| r.len() != n + 1) {
            return None;
        }
        let c: Vec<f64> = c_deg.iter().map(|d| d.to_radians()).collect();
        let gamma: Vec<f64> = gamma_deg.iter().map(|d| d.to_radians()).collect();
        let cos_gamma: Vec<f64> = gamma.iter().map(|g| g.cos()).collect();
        let values: Vec<f64> = rows.iter().flatten().map(|x| x * scale).collect();
        let at = |i: usize, j: usize| values[i * (n + 1) + j];
        let mut weights = Vec::with_capacity(m * n);
        let mut solid = Vec::with_capacity(m * n);
        for i in 0..m {
            let dc = c[i + 1] - c[i];
            for j in 0..n {
                let (a, b) = (gamma[j], gamma[j + 1]);
                let d = b - a;
                let s0 = 2.0 * (0.5 * (a + b)).sin() * (0.5 * d).sin();
                let s1 = b.sin() - a.sin() - d * b.cos();
                let q = (s1 / d).max(0.0);
                let p = (s0 - s1 / d).max(0.0);
                let lo = 0.5 * (at(i, j) + at(i + 1, j));
                let hi = 0.5 * (at(i, j + 1) + at(i + 1, j + 1));
                weights.push(dc * (lo * p + hi * q));
                solid.push(dc * (cos_gamma[j] - cos_gamma[j + 1]));
            }
        }
        let power: f64 = weights.iter().sum();
        let cells = Discrete::new(&weights)?;
        let cell_pdf = solid
            .iter()
            .enumerate()
            .map(|(k, &o)| if o > 0.0 { cells.pmf(k) / o } else { 0.0 })
            .collect();
        Some(GoniometricLight {
            position,
            axis,
            u: up,
            v: up.cross(axis),
            c,
            gamma,
            cos_gamma,
            values,
            cells,
            cell_pdf,
            power,
        })
    }

    /// (C, γ) [rad] of unit direction `w`, eq. (G1).
    pub fn angles(&self, w: DVec3) -> (f64, f64) {
        let (x, y, z) = (w.dot(self.u), w.dot(self.v), w.dot(self.axis));
        let gamma = x.hypot(y).atan2(z);
        let c = y.atan2(x);
        (if c < 0.0 { c + TAU } else { c }, gamma)
    }

    /// The cell of (C, γ) [rad] and the fractions (s, t) within it; `None`
    /// outside the vertical range.
    fn cell(&self, c: f64, gamma: f64) -> Option<(usize, usize, f64, f64)> {
        let (g0, g1) = (self.gamma[0], self.gamma[self.gamma.len() - 1]);
        if !(gamma >= g0 && gamma <= g1) {
            return None;
        }
        let find = |nodes: &[f64], x: f64| {
            let k = nodes.partition_point(|&v| v <= x).clamp(1, nodes.len() - 1) - 1;
            let f = ((x - nodes[k]) / (nodes[k + 1] - nodes[k])).clamp(0.0, 1.0);
            (k, f)
        };
        let (i, s) = find(&self.c, c);
        let (j, t) = find(&self.gamma, gamma);
        Some((i, j, s, t))
    }

    /// Intensity I(w) toward unit direction `w` [W sr⁻¹], eq. (G2).
    #[inline]
    pub fn intensity_toward(&self, w: DVec3) -> f64 {
        let (c, gamma) = self.angles(w);
        let Some((i, j, s, t)) = self.cell(c, gamma) else {
            return 0.0;
        };
        let n1 = self.gamma.len();
        let at = |i: usize, j: usize| self.values[i * n1 + j];
        let lo = at(i, j) + s * (at(i + 1, j) - at(i, j));
        let hi = at(i, j + 1) + s * (at(i + 1, j + 1) - at(i, j + 1));
        lo + t * (hi - lo)
    }

    /// Multiply every intensity, and so Φ, by `k` ≥ 0: the sampling
    /// distribution (proportional to the intensities) is unchanged.
    pub fn scale(&mut self, k: f64) {
        for v in &mut self.values {
            *v *= k;
        }
        self.power *= k;
    }

    /// Φ = Σ Φ_ij of eq. (G3) [W], exact for the interpolant (G2).
    pub fn power(&self) -> f64 {
        self.power
    }

    /// A direction from a cell chosen by power, uniform in its solid angle.
    pub fn sample_dir(&self, u: [f64; 2]) -> DirSample {
        let (k, _, u0) = self.cells.sample(u[0]);
        let n = self.gamma.len() - 1;
        let (i, j) = (k / n, k % n);
        let c = self.c[i] + u0 * (self.c[i + 1] - self.c[i]);
        let (ca, cb) = (self.cos_gamma[j], self.cos_gamma[j + 1]);
        let cos_g = (ca - u[1] * (ca - cb)).clamp(-1.0, 1.0);
        let sin_g = (1.0 - cos_g * cos_g).max(0.0).sqrt();
        let w = (cos_g * self.axis + sin_g * (c.cos() * self.u + c.sin() * self.v)).normalize();
        DirSample {
            w,
            pdf: self.cell_pdf[k],
            value: self.intensity_toward(w),
        }
    }

    /// Density of [`GoniometricLight::sample_dir`] toward unit `w` [sr⁻¹]:
    /// (Φ_ij/Φ)/Ω_ij in the cell of `w`, 0 outside the vertical range.
    pub fn pdf_dir(&self, w: DVec3) -> f64 {
        let (c, gamma) = self.angles(w);
        match self.cell(c, gamma) {
            Some((i, j, _, _)) => self.cell_pdf[i * (self.gamma.len() - 1) + j],
            None => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    //! The light against its own definitions: power (G3) on tables whose
    //! integral is known, the density of the sampler (∫ p dω = 1, the
    //! histogram of sampled directions, E[I/p] = Φ), and the frame.

    use super::*;
    use crate::math::rng::Rng;
    use crate::math::warp;
    use std::f64::consts::PI;

    fn nodes(step: f64, to: f64) -> Vec<f64> {
        (0..=((to / step).round() as usize))
            .map(|k| k as f64 * step)
            .collect()
    }

    /// A C-dependent table over 0 … 150° (zero beyond), nodes not evenly
    /// spaced in C.
    fn lumpy() -> GoniometricLight {
        let c = vec![0.0, 20.0, 90.0, 135.0, 180.0, 250.0, 300.0, 360.0];
        let g = vec![0.0, 10.0, 35.0, 60.0, 90.0, 120.0, 150.0];
        let rows: Vec<Vec<f64>> = c
            .iter()
            .map(|&cc: &f64| {
                g.iter()
                    .map(|&gg: &f64| {
                        let base = 1.0 + 0.8 * (cc.to_radians()).cos() + 0.1 * gg / 10.0;
                        if gg == 60.0 && cc == 135.0 {
                            0.0
                        } else {
                            base * (1.0 + (gg.to_radians() * 2.0).sin())
                        }
                    })
                    .collect()
            })
            .collect();
        let axis = DVec3::new(0.3, -0.4, -1.0).normalize();
        let up = DVec3::X - DVec3::X.dot(axis) * axis;
        GoniometricLight::new(DVec3::ZERO, axis, up.normalize(), &c, &g, &rows, 2.0).expect("emits")
    }

    #[test]
    fn power_is_the_integral_of_the_interpolant() {
        // Constant: 4π I exactly, whatever the nodes.
        let g = [0.0, 3.0, 50.0, 90.0, 179.0, 180.0];
        let rows = vec![vec![7.0; 6]; 2];
        let l = GoniometricLight::new(
            DVec3::ZERO,
            DVec3::Z,
            DVec3::X,
            &[0.0, 360.0],
            &g,
            &rows,
            0.5,
        )
        .expect("emits");
        assert!((l.power() - 4.0 * PI * 3.5).abs() < 1e-12, "{}", l.power());
        // Linear in γ within each cell is exact: I = γ (rad) over [0, π]
        // has Φ = 2π ∫ γ sin γ dγ = 2π².
        let g = nodes(30.0, 180.0);
        let rows = vec![g.iter().map(|d| d.to_radians()).collect::<Vec<_>>(); 2];
        let l = GoniometricLight::new(
            DVec3::ZERO,
            DVec3::Z,
            DVec3::X,
            &[0.0, 360.0],
            &g,
            &rows,
            1.0,
        )
        .expect("emits");
        assert!((l.power() - 2.0 * PI * PI).abs() < 1e-12, "{}", l.power());
        // Linear in C is exact too: I = 1 + C/2π over the sphere: 4π · 1.5.
        let c = nodes(45.0, 360.0);
        let rows: Vec<Vec<f64>> = c.iter().map(|d| vec![1.0 + d / 360.0; 3]).collect();
        let l = GoniometricLight::new(
            DVec3::ZERO,
            DVec3::Z,
            DVec3::X,
            &c,
            &[0.0, 90.0, 180.0],
            &rows,
            1.0,
        )
        .expect("emits");
        assert!((l.power() - 6.0 * PI).abs() < 1e-12, "{}", l.power());
        // An all-zero table emits nothing.
        assert!(GoniometricLight::new(
            DVec3::ZERO,
            DVec3::Z,
            DVec3::X,
            &c,
            &[0.0, 90.0],
            &vec![vec![0.0; 2]; c.len()],
            1.0
        )
        .is_none());
    }

    #[test]
    fn the_density_is_normalised_and_matches_the_sampler() {
        let l = lumpy();
        let mut rng = Rng::from_key(&[7, 0]);
        // ∫ p dω = 1 by uniform directions: E[4π p] = 1.
        let n = 400_000;
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let w = warp::uniform_sphere(rng.uniform2());
            let x = l.pdf_dir(w) / warp::UNIFORM_SPHERE_PDF;
            s += x;
            s2 += x * x;
        }
        let mean = s / n as f64;
        let sigma = ((s2 / n as f64 - mean * mean) / n as f64).sqrt();
        assert!(
            (mean - 1.0).abs() < 4.0 * sigma && (mean - 1.0).abs() < 0.01,
            "{mean} ± {sigma}"
        );
        // E[I/p] over the sampler's directions is Φ; each sample's density
        // is what pdf_dir says.
        let (mut s, mut s2) = (0.0, 0.0);
        let mut hist = vec![0u64; 6 * 8];
        for _ in 0..n {
            let d = l.sample_dir(rng.uniform2());
            assert!(
                (l.pdf_dir(d.w) - d.pdf).abs() <= 1e-9 * d.pdf,
                "{} vs {}",
                l.pdf_dir(d.w),
                d.pdf
            );
            assert!((d.value - l.intensity_toward(d.w)).abs() < 1e-12);
            let x = d.value / d.pdf;
            s += x;
            s2 += x * x;
            let (c, g) = l.angles(d.w);
            let (bc, bg) = (
                (c / TAU * 8.0) as usize,
                ((1.0 - g.cos()) / 2.0 * 6.0) as usize,
            );
            hist[bg.min(5) * 8 + bc.min(7)] += 1;
        }
        let mean = s / n as f64;
        let sigma = ((s2 / n as f64 - mean * mean) / n as f64).sqrt();
        let phi = l.power();
        assert!(
            (mean - phi).abs() < 4.0 * sigma && (mean / phi - 1.0).abs() < 0.01,
            "{mean} ± {sigma} vs {phi}"
        );
        // The histogram over 8 × 6 bins equal in C and cos γ against the
        // density integrated over each bin (midpoint rule, 60 × 60 points).
        for (k, &count) in hist.iter().enumerate() {
            let (bg, bc) = (k / 8, k % 8);
            let mut p = 0.0;
            for a in 0..60 {
                for b in 0..60 {
                    let c = (bc as f64 + (a as f64 + 0.5) / 60.0) / 8.0 * TAU;
                    let z = 1.0 - 2.0 * (bg as f64 + (b as f64 + 0.5) / 60.0) / 6.0;
                    let r = (1.0 - z * z).sqrt();
                    let w = z * l.axis + r * (c.cos() * l.u + c.sin() * l.v);
                    p += l.pdf_dir(w);
                }
            }
            let expected = p / 3600.0 * (4.0 * PI / 48.0) * n as f64;
            let sd = expected.max(1.0).sqrt();
            // The midpoint rule errs where a cell edge crosses a bin: 2 %.
            assert!(
                (count as f64 - expected).abs() < 4.0 * sd + 0.02 * expected,
                "bin {k}: {count} vs {expected}"
            );
        }
    }

    #[test]
    fn the_frame_rotates_the_pattern() {
        let l = lumpy();
        // The same table in a rotated frame: I'(R w) = I(w).
        let r = glam::DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 0.5).normalize(), 1.1);
        let mut m = l.clone();
        m.axis = r * l.axis;
        m.u = r * l.u;
        m.v = r * l.v;
        let mut rng = Rng::from_key(&[3, 1]);
        for _ in 0..10_000 {
            let w = warp::uniform_sphere(rng.uniform2());
            let (a, b) = (l.intensity_toward(w), m.intensity_toward(r * w));
            assert!((a - b).abs() <= 1e-9 * a.max(1.0), "{a} vs {b}");
        }
        // C = 90° is u × axis: for a downlight with u = +x, +y.
        let c = nodes(90.0, 360.0);
        let rows: Vec<Vec<f64>> = c
            .iter()
            .map(|&d| vec![if d == 90.0 { 5.0 } else { 1.0 }; 2])
            .collect();
        let d = GoniometricLight::new(
            DVec3::ZERO,
            -DVec3::Z,
            DVec3::X,
            &c,
            &[0.0, 180.0],
            &rows,
            1.0,
        )
        .expect("emits");
        assert!((d.intensity_toward(DVec3::Y) - 5.0).abs() < 1e-12);
        assert!((d.intensity_toward(-DVec3::Y) - 1.0).abs() < 1e-12);
    }
}

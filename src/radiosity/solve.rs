//! The radiosity system (I − ρF)B = E over element sides (Cohen & Wallace
//! eq. 2.6), stored as the symmetric G = A F (reciprocity A_i F_ij =
//! A_j F_ji, so one triangle), solved by nalgebra's dense LU up to
//! [`DENSE_MAX`] unknowns and by Jacobi-preconditioned conjugate gradients
//! on the symmetrised system (A/ρ − G)B = A E/ρ beyond (symmetric, and
//! positive definite because Σ_j G_ij ≤ A_i < A_i/ρ_i).

use nalgebra::{DMatrix, DVector};

/// Largest system solved by dense LU by default: n³/3 flops and 8n² bytes
/// (0.45 s and 8 MB at 1000 unknowns on the project's machine, 33 s at
/// 2900, where CG takes 0.5 s). Beyond, CG: O(n²) per iteration and about
/// 17 iterations (docs/radiosity.md, "Dense or iterative";
/// docs/performance.md, "Radiosity").
pub const DENSE_MAX: usize = 1000;

/// Default memory budget for the stored form factors [bytes].
pub const DEFAULT_MEMORY_LIMIT: u64 = 4 << 30;

/// How to solve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Dense LU up to [`DENSE_MAX`] unknowns, CG beyond.
    Auto,
    /// nalgebra LU (refused above the memory limit).
    Dense,
    /// Conjugate gradients on the symmetrised system.
    Iterative,
}

/// The packed upper triangle (diagonal included) of a symmetric n × n
/// matrix, row by row.
#[derive(Clone, Debug)]
pub struct Packed {
    /// Order.
    pub n: usize,
    /// Entries: row a holds columns a..n.
    pub data: Vec<f64>,
}

impl Packed {
    /// Bytes a packed matrix of order n needs.
    pub fn bytes(n: usize) -> u64 {
        (n as u64) * (n as u64 + 1) / 2 * 8
    }

    /// A zero matrix of order n.
    pub fn zeros(n: usize) -> Packed {
        Packed {
            n,
            data: vec![0.0; n * (n + 1) / 2],
        }
    }

    /// Offset of row a.
    #[inline]
    pub fn row_start(&self, a: usize) -> usize {
        a * (2 * self.n - a + 1) / 2
    }

    /// Entry (a, b), either order.
    #[inline]
    pub fn get(&self, a: usize, b: usize) -> f64 {
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.data[self.row_start(a) + b - a]
    }

    /// Add `v` to entry (a, b) (and so to (b, a)).
    #[inline]
    pub fn add(&mut self, a: usize, b: usize, v: f64) {
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        let k = self.row_start(a) + b - a;
        self.data[k] += v;
    }

    /// y = G x.
    pub fn matvec(&self, x: &[f64]) -> Vec<f64> {
        let n = self.n;
        let mut y = vec![0.0; n];
        for a in 0..n {
            let row = &self.data[self.row_start(a)..self.row_start(a) + n - a];
            let xa = x[a];
            let mut s = row[0] * xa;
            for (k, g) in row.iter().enumerate().skip(1) {
                s += g * x[a + k];
                y[a + k] += g * xa;
            }
            y[a] += s;
        }
        y
    }

    /// Row sums Σ_b G_ab.
    pub fn row_sums(&self) -> Vec<f64> {
        self.matvec(&vec![1.0; self.n])
    }
}

/// A solution and how it was found.
#[derive(Clone, Debug)]
pub struct Solution {
    /// Radiosity per unknown [W m⁻²].
    pub b: Vec<f64>,
    /// "lu" or "cg".
    pub method: &'static str,
    /// ‖(I − ρF)B − E‖_∞ / ‖E‖_∞, recomputed from G.
    pub residual: f64,
    /// CG iterations (0 for LU).
    pub iterations: usize,
}

/// Why a system was not solved.
#[derive(Clone, Debug)]
pub struct Refused(pub String);

/// The residual of B in (I − ρF)B = E with F = G/A.
pub fn residual(g: &Packed, area: &[f64], rho: &[f64], e: &[f64], b: &[f64]) -> f64 {
    let gb = g.matvec(b);
    let mut r = 0.0f64;
    let mut m = 0.0f64;
    for k in 0..g.n {
        r = r.max((b[k] - rho[k] * gb[k] / area[k] - e[k]).abs());
        m = m.max(e[k].abs());
    }
    if m > 0.0 {
        r / m
    } else {
        r
    }
}

/// Solve (I − ρF)B = E for G = A F (packed), areas, reflectances and E.
pub fn solve(
    g: &Packed,
    area: &[f64],
    rho: &[f64],
    e: &[f64],
    method: Method,
    memory_limit: u64,
) -> Result<Solution, Refused> {
    let n = g.n;
    if n == 0 {
        return Ok(Solution {
            b: Vec::new(),
            method: "none",
            residual: 0.0,
            iterations: 0,
        });
    }
    let dense = match method {
        Method::Auto => n <= DENSE_MAX,
        Method::Dense => true,
        Method::Iterative => false,
    };
    if dense {
        let bytes = 8 * (n as u64) * (n as u64);
        if bytes > memory_limit {
            return Err(Refused(format!(
                "a dense {n}-unknown system needs {:.1} GB (limit {:.1} GB): use --solver iterative (conjugate gradients), or a larger --max-element",
                bytes as f64 / 1e9,
                memory_limit as f64 / 1e9
            )));
        }
        let mut m = DMatrix::<f64>::identity(n, n);
        for a in 0..n {
            let start = g.row_start(a);
            for (k, v) in g.data[start..start + n - a].iter().enumerate() {
                let b = a + k;
                m[(a, b)] -= rho[a] * v / area[a];
                if b != a {
                    m[(b, a)] -= rho[b] * v / area[b];
                }
            }
        }
        let lu = m.lu();
        let x = lu
            .solve(&DVector::from_column_slice(e))
            .ok_or_else(|| Refused("the radiosity matrix is singular".into()))?;
        let b: Vec<f64> = x.iter().copied().collect();
        return Ok(Solution {
            residual: residual(g, area, rho, e, &b),
            b,
            method: "lu",
            iterations: 0,
        });
    }
    Ok(cg(g, area, rho, e))
}

/// Jacobi-preconditioned CG on (A/ρ − G)B = A E/ρ over the unknowns with
/// ρ > 0; the others are B = E, moved to the right-hand side.
fn cg(g: &Packed, area: &[f64], rho: &[f64], e: &[f64]) -> Solution {
    let n = g.n;
    let fixed: Vec<bool> = rho.iter().map(|&r| r <= 0.0).collect();
    let known: Vec<f64> = (0..n).map(|k| if fixed[k] { e[k] } else { 0.0 }).collect();
    let gk = g.matvec(&known);
    let diag: Vec<f64> = (0..n)
        .map(|k| if fixed[k] { 1.0 } else { area[k] / rho[k] })
        .collect();
    let rhs: Vec<f64> = (0..n)
        .map(|k| {
            if fixed[k] {
                0.0
            } else {
                area[k] * e[k] / rho[k] + gk[k]
            }
        })
        .collect();
    let op = |x: &[f64]| -> Vec<f64> {
        let gx = g.matvec(x);
        (0..n)
            .map(|k| {
                if fixed[k] {
                    x[k]
                } else {
                    diag[k] * x[k] - gx[k]
                }
            })
            .collect()
    };
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let mut x: Vec<f64> = (0..n).map(|k| rhs[k] / diag[k]).collect();
    let ax = op(&x);
    let mut r: Vec<f64> = (0..n).map(|k| rhs[k] - ax[k]).collect();
    let mut z: Vec<f64> = (0..n).map(|k| r[k] / diag[k]).collect();
    let mut p = z.clone();
    let mut rz = dot(&r, &z);
    let norm = dot(&rhs, &rhs).sqrt().max(f64::MIN_POSITIVE);
    let mut it = 0;
    while dot(&r, &r).sqrt() > 1e-13 * norm && it < 10 * n + 100 {
        let ap = op(&p);
        let alpha = rz / dot(&p, &ap);
        for k in 0..n {
            x[k] += alpha * p[k];
            r[k] -= alpha * ap[k];
        }
        for k in 0..n {
            z[k] = r[k] / diag[k];
        }
        let rz2 = dot(&r, &z);
        let beta = rz2 / rz;
        rz = rz2;
        for k in 0..n {
            p[k] = z[k] + beta * p[k];
        }
        it += 1;
    }
    let b: Vec<f64> = (0..n).map(|k| if fixed[k] { e[k] } else { x[k] }).collect();
    Solution {
        residual: residual(g, area, rho, e, &b),
        b,
        method: "cg",
        iterations: it,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lu_and_cg_agree_on_a_small_enclosure() {
        // Three unknowns with a symmetric G, row sums below the areas.
        let mut g = Packed::zeros(3);
        g.add(0, 1, 0.3);
        g.add(0, 2, 0.5);
        g.add(1, 2, 0.4);
        let area = [1.0, 0.8, 1.2];
        let rho = [0.9, 0.5, 0.0];
        let e = [1.0, 0.2, 3.0];
        let a = solve(&g, &area, &rho, &e, Method::Dense, 1 << 20).expect("lu");
        let b = solve(&g, &area, &rho, &e, Method::Iterative, 1 << 20).expect("cg");
        for k in 0..3 {
            assert!((a.b[k] - b.b[k]).abs() < 1e-10, "{:?} {:?}", a.b, b.b);
        }
        assert!(a.residual < 1e-13 && b.residual < 1e-11);
    }
}

//! The element sides that exchange light, their form-factor matrix G = A F
//! on the fine mesh, its aggregation to the coarse mesh (the coarse
//! elements are unions of fine ones, so G_coarse is a sum of G_fine
//! entries), and the two solutions.

use super::context::Ctx;
use super::direct;
use super::element::Geom;
use super::formfactor::element_pair;
use super::mesh::{Element, Mesh};
use super::solve::{solve, Method, Packed, Refused, Solution};
use rayon::prelude::*;

/// One level (fine or coarse) solved.
#[derive(Clone, Debug)]
pub struct Level {
    /// Radiosity B per element and side [W m⁻²] (sides that exchange no
    /// light have B = emission + ρ · direct).
    pub b: Vec<[f64; 2]>,
    /// Irradiance H per element and side [W m⁻²].
    pub h: Vec<[f64; 2]>,
    /// How the system was solved.
    pub solution: Solution,
    /// Unknowns.
    pub unknowns: usize,
}

/// Both levels and what it took.
#[derive(Clone, Debug)]
pub struct Solved {
    /// The fine mesh (the reported values).
    pub fine: Level,
    /// The coarse mesh (for the refinement estimate).
    pub coarse: Level,
    /// Largest view-factor error estimate relative to the row's area.
    pub ff_error: f64,
    /// Seconds spent on form factors.
    pub ff_seconds: f64,
    /// Seconds spent solving both levels.
    pub solve_seconds: f64,
    /// Bytes of the fine G.
    pub matrix_bytes: u64,
    /// Quadrature error estimate of each fine element's direct irradiance
    /// [W m⁻²].
    pub direct_error: Vec<f64>,
    /// Quadrature error estimate of each fine element side's irradiance
    /// from the view factors, its own and that of the radiosities it
    /// receives [W m⁻²] (the direct light's own is `direct_error`).
    pub h_error: Vec<[f64; 2]>,
    /// Quadrature error estimate of each fine element side's radiosity
    /// [W m⁻²]: the view factors' and the direct light's, through every
    /// interreflection.
    pub b_error: Vec<[f64; 2]>,
}

/// Sides that can see other geometry: a point of some other primitive's
/// bounding box lies strictly in front of the side's plane. A sphere's
/// outside is active when there is any other primitive, its inside always
/// (it sees itself; with nothing inside it, no light and B = 0, at the cost
/// of its cells' unknowns: whether light can reach it depends on the
/// band's lights, and the exchange is shared by every band).
pub fn active_sides(ctx: &Ctx, elems: &[Element]) -> Vec<[bool; 2]> {
    let prims = ctx.geometry.prims();
    let tol = 1e-9 * ctx.geometry_diagonal();
    let boxes: Vec<(u32, glam::DVec3, glam::DVec3)> = prims
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let (lo, hi) = p.shape.bounds();
            (k as u32, lo, hi)
        })
        .collect();
    elems
        .iter()
        .map(|e| {
            let Some(n) = e.geom.plane_normal() else {
                return [prims.len() > 1, true];
            };
            let c = e.geom.center();
            let mut out = [false; 2];
            for &(k, lo, hi) in &boxes {
                if Some(k) == e.prim {
                    continue;
                }
                // The largest and smallest of n·(corner − c) over the box.
                let mid = 0.5 * (lo + hi) - c;
                let half = 0.5 * (hi - lo);
                let centre = n.dot(mid);
                let reach = n.abs().dot(half);
                out[0] |= centre + reach > tol;
                out[1] |= centre - reach < -tol;
            }
            out
        })
        .collect()
}

/// G, the unknown index of each element side, and the largest relative
/// view-factor error.
/// The last member is the error estimate of each entry of G, packed like
/// G in f32 [m²].
pub type FormFactors = (Packed, Vec<[Option<usize>; 2]>, f64, Vec<f32>);

/// The unknown of every active side, numbered in element and side order,
/// and how many there are.
fn unknowns(active: &[[bool; 2]]) -> (Vec<[Option<usize>; 2]>, usize) {
    let mut index = Vec::with_capacity(active.len());
    let mut n = 0;
    for a in active {
        let mut ix = [None; 2];
        for s in 0..2 {
            if a[s] {
                ix[s] = Some(n);
                n += 1;
            }
        }
        index.push(ix);
    }
    (index, n)
}

/// Build G = A F over the active sides of `elems`, each pair i < j once
/// (both directions from reciprocity), see [`FormFactors`].
pub fn form_factors(
    ctx: &Ctx,
    elems: &[Element],
    active: &[[bool; 2]],
    memory_limit: u64,
) -> Result<FormFactors, Refused> {
    let (index, n) = unknowns(active);
    let bytes = Packed::bytes(n) * 3 / 2;
    if bytes > memory_limit {
        return Err(Refused(format!(
            "{n} element sides need {:.1} GB for the form-factor matrix G = AF and its error estimates (one triangle, f64 and f32), over the limit of {:.1} GB: use a larger --max-element (hierarchical radiosity, which would avoid the n² matrix, is not implemented)",
            bytes as f64 / 1e9,
            memory_limit as f64 / 1e9
        )));
    }
    // Element i's rows (its sides) are contiguous in the packed triangle:
    // cut the storage into one chunk per element and fill them in parallel.
    let mut g = Packed::zeros(n);
    let starts: Vec<usize> = index
        .iter()
        .map(|ix| ix[0].or(ix[1]).map_or(usize::MAX, |a| g.row_start(a)))
        .collect();
    let mut errors = vec![0.0f32; g.data.len()];
    let mut chunks: Vec<(usize, &mut [f64], &mut [f32])> = Vec::with_capacity(elems.len());
    let mut rest: &mut [f64] = &mut g.data;
    let mut rest_e: &mut [f32] = &mut errors;
    let mut offset = 0;
    for i in 0..elems.len() {
        if starts[i] == usize::MAX {
            continue;
        }
        let next = (i + 1..elems.len())
            .map(|k| starts[k])
            .find(|&s| s != usize::MAX)
            .unwrap_or(offset + rest.len());
        let (head, tail) = std::mem::take(&mut rest).split_at_mut(next - offset);
        let (head_e, tail_e) = std::mem::take(&mut rest_e).split_at_mut(next - offset);
        chunks.push((i, head, head_e));
        rest = tail;
        rest_e = tail_e;
        offset = next;
    }
    let packed_n = n;
    let worst = chunks
        .into_par_iter()
        .map(|(i, chunk, chunk_e)| {
            let base = starts[i];
            let row_start = |a: usize| a * (2 * packed_n - a + 1) / 2;
            let mut worst = 0.0f64;
            // A sphere cell's inside sees itself (G_ii, the diagonal).
            if let (Geom::SphereCell { .. }, Some(a)) = (elems[i].geom, index[i][1]) {
                let (v, err) = element_pair(ctx, &elems[i], &elems[i], [false, true]);
                worst = worst.max(err / elems[i].area);
                chunk[row_start(a) - base] += v[1][1];
                chunk_e[row_start(a) - base] += err as f32;
            }
            for j in i + 1..elems.len() {
                if index[j] == [None, None] {
                    continue;
                }
                let (v, err) = element_pair(ctx, &elems[i], &elems[j], active[i]);
                worst = worst.max(err / elems[i].area.min(elems[j].area));
                for si in 0..2 {
                    for sj in 0..2 {
                        if let (Some(a), Some(b)) = (index[i][si], index[j][sj]) {
                            chunk[row_start(a) - base + b - a] += v[si][sj];
                            if v[si][sj] != 0.0 {
                                chunk_e[row_start(a) - base + b - a] += err as f32;
                            }
                        }
                    }
                }
            }
            worst
        })
        .reduce(|| 0.0, f64::max);
    Ok((g, index, worst, errors))
}

/// What a level needs of an element: area [m²], reflectance, emitted
/// radiosity per side [W m⁻²], and per side whether the environment can
/// reach it (not a sphere's inside).
type Props = (f64, f64, [f64; 2], [bool; 2]);

/// A value per element and side.
type PerSide = Vec<[f64; 2]>;

/// The area and reflectance of every unknown (element side) of a level.
fn per_unknown(n: usize, index: &[[Option<usize>; 2]], elems: &[Props]) -> (Vec<f64>, Vec<f64>) {
    let (mut area, mut rho) = (vec![0.0; n], vec![0.0; n]);
    for (ix, &(a, r, ..)) in index.iter().zip(elems) {
        for k in ix.iter().flatten() {
            area[*k] = a;
            rho[*k] = r;
        }
    }
    (area, rho)
}

/// The quadrature errors of the fine level carried through the
/// interreflections: δB solves (I − ρF) δB = ρ (ε_H + ε_direct) with the
/// same G, ε_H = (1/A) Σ_b ε_ab |B_b| from the entries' error estimates
/// `errors` (every term ≥ 0, so δB bounds the first-order error of B that
/// the quadrature leaves; the refinement estimate cannot see it, as both
/// levels share G). By CG, O(n²) per iteration, whatever solved B.
/// Returns per element side the irradiance error (ε_H + (1/A) Σ G δB) and
/// the radiosity error δB (ρ ε_direct for a side that is no unknown).
fn propagated_errors(
    g: &Packed,
    errors: &[f32],
    index: &[[Option<usize>; 2]],
    props: &[Props],
    b: &[f64],
    direct_error: &[f64],
    memory_limit: u64,
) -> Result<(PerSide, PerSide), Refused> {
    let eg = Packed {
        n: g.n,
        data: errors.iter().map(|&e| f64::from(e)).collect(),
    };
    let eb = eg.matvec(&b.iter().map(|b| b.abs()).collect::<Vec<_>>());
    drop(eg);
    let (area, rho) = per_unknown(g.n, index, props);
    let mut rhs = vec![0.0; g.n];
    for (i, ix) in index.iter().enumerate() {
        for k in ix.iter().flatten() {
            rhs[*k] = rho[*k] * (eb[*k] / area[*k] + direct_error[i]);
        }
    }
    let db = solve(g, &area, &rho, &rhs, Method::Iterative, memory_limit)?.b;
    let gdb = g.matvec(&db);
    let mut h_error = Vec::with_capacity(index.len());
    let mut b_error = Vec::with_capacity(index.len());
    for (i, (ix, &(a, r, ..))) in index.iter().zip(props).enumerate() {
        let (mut h, mut be) = ([0.0; 2], [r * direct_error[i]; 2]);
        for s in 0..2 {
            if let Some(k) = ix[s] {
                h[s] = (eb[k] + gdb[k]) / a;
                be[s] = db[k];
            }
        }
        h_error.push(h);
        b_error.push(be);
    }
    Ok((h_error, b_error))
}

/// Solve one level: G over the level's sides, per-element direct
/// irradiance, areas and reflectances.
fn level(
    g: &Packed,
    index: &[[Option<usize>; 2]],
    elems: &[Props],
    direct: &[[f64; 2]],
    env: f64,
    method: Method,
    memory_limit: u64,
) -> Result<Level, Refused> {
    let (area, rho) = per_unknown(g.n, index, elems);
    let mut e = vec![0.0; g.n];
    let sums = g.row_sums();
    // The sky over the uncovered part of a side's hemisphere (none inside
    // a sphere, where rounding would leave 1 − Σ F slightly above 0).
    let sky = |k: usize, a: f64, open: bool| {
        if open {
            env * std::f64::consts::PI * (1.0 - sums[k] / a).max(0.0)
        } else {
            0.0
        }
    };
    for (i, ix) in index.iter().enumerate() {
        let (a, r, emit, open) = elems[i];
        for s in 0..2 {
            if let Some(k) = ix[s] {
                e[k] = emit[s] + r * (direct[i][s] + sky(k, a, open[s]));
            }
        }
    }
    let solution = solve(g, &area, &rho, &e, method, memory_limit)?;
    let gb = g.matvec(&solution.b);
    let mut b = Vec::with_capacity(index.len());
    let mut h = Vec::with_capacity(index.len());
    for (i, ix) in index.iter().enumerate() {
        let (a, r, emit, open) = elems[i];
        let mut bi = [0.0; 2];
        let mut hi = [0.0; 2];
        for s in 0..2 {
            match ix[s] {
                Some(k) => {
                    hi[s] = direct[i][s] + sky(k, a, open[s]) + gb[k] / a;
                    bi[s] = solution.b[k];
                }
                None => {
                    let sky = if open[s] {
                        env * std::f64::consts::PI
                    } else {
                        0.0
                    };
                    hi[s] = direct[i][s] + sky;
                    bi[s] = emit[s] + r * hi[s];
                }
            }
        }
        b.push(bi);
        h.push(hi);
    }
    Ok(Level {
        b,
        h,
        unknowns: g.n,
        solution,
    })
}

/// What light exchange between elements depends on: the geometry, not
/// the reflectances or the lights. The G = A F of the fine mesh and its
/// aggregate over the coarse one, computed once and solved with any
/// reflectances and emission on the same mesh (the bands of a spectral
/// scene, `radiosity::spectral`).
pub struct Exchange {
    active: Vec<[bool; 2]>,
    g: Packed,
    index: Vec<[Option<usize>; 2]>,
    ff_error: f64,
    errors: Vec<f32>,
    gc: Packed,
    cindex: Vec<[Option<usize>; 2]>,
    /// Seconds spent on the form factors.
    pub seconds: f64,
    /// Per fine element and side, its thin gap (`gap.rs`): geometry too,
    /// so every band reads the same.
    pub gaps: Vec<[Option<f64>; 2]>,
}

/// The form factors of `mesh` (fine and coarse), and its thin gaps.
pub fn exchange(ctx: &Ctx, mesh: &Mesh, memory_limit: u64) -> Result<Exchange, Refused> {
    let t0 = std::time::Instant::now();
    let active = active_sides(ctx, &mesh.elems);
    let (g, index, ff_error, errors) = form_factors(ctx, &mesh.elems, &active, memory_limit)?;
    // Coarse: a side is active if any quarter's is; G aggregates exactly.
    let nc = mesh.coarse_count;
    let mut cactive = vec![[false; 2]; nc];
    for (i, e) in mesh.elems.iter().enumerate() {
        for s in 0..2 {
            cactive[e.coarse as usize][s] |= active[i][s];
        }
    }
    let (cindex, m) = unknowns(&cactive);
    let mut gc = Packed::zeros(m);
    for (i, ei) in mesh.elems.iter().enumerate() {
        for si in 0..2 {
            let Some(a) = index[i][si] else { continue };
            let Some(ca) = cindex[ei.coarse as usize][si] else {
                continue;
            };
            for (j, ej) in mesh.elems.iter().enumerate().skip(i) {
                for sj in 0..2 {
                    if j == i && sj < si {
                        continue;
                    }
                    let Some(b) = index[j][sj] else { continue };
                    let Some(cb) = cindex[ej.coarse as usize][sj] else {
                        continue;
                    };
                    let v = g.get(a, b);
                    if v != 0.0 {
                        // An off-diagonal fine pair inside one coarse pair
                        // appears once in the fine triangle but twice in
                        // the coarse one when ca == cb.
                        let w = if ca == cb && a != b { 2.0 * v } else { v };
                        gc.add(ca, cb, w);
                    }
                }
            }
        }
    }
    Ok(Exchange {
        active,
        g,
        index,
        ff_error,
        errors,
        gc,
        cindex,
        seconds: t0.elapsed().as_secs_f64(),
        gaps: super::gap::find(ctx, mesh),
    })
}

/// Direct light and both solves of `mesh` (its reflectances and
/// emission, `scene`'s lights) with the form factors `x` of its geometry.
pub fn solve_with(
    ctx: &Ctx,
    scene: &crate::scene::Scene,
    mesh: &Mesh,
    x: &Exchange,
    method: Method,
    memory_limit: u64,
) -> Result<Solved, Refused> {
    let t0 = std::time::Instant::now();
    let Exchange {
        active,
        g,
        index,
        ff_error,
        errors,
        gc,
        cindex,
        ..
    } = x;
    let (ff_error, index, cindex) = (*ff_error, &index[..], &cindex[..]);
    let (direct, direct_error): (Vec<[f64; 2]>, Vec<f64>) = mesh
        .elems
        .par_iter()
        .map(|e| direct::delta_on(ctx, scene, e))
        .unzip();
    let ff_seconds = x.seconds + t0.elapsed().as_secs_f64();
    let t1 = std::time::Instant::now();
    let env = direct::environment(scene);
    let open = |e: &Element| [true, !matches!(e.geom, Geom::SphereCell { .. })];
    let props: Vec<Props> = mesh
        .elems
        .iter()
        .map(|e| (e.area, e.rho, e.emit, open(e)))
        .collect();
    let fine = level(g, index, &props, &direct, env, method, memory_limit)?;
    let (h_error, b_error) = propagated_errors(
        g,
        errors,
        index,
        &props,
        &fine.solution.b,
        &direct_error,
        memory_limit,
    )?;
    // Coarse: direct light aggregates exactly (area-weighted).
    let nc = mesh.coarse_count;
    let mut cprops: Vec<Props> = vec![(0.0, 0.0, [0.0; 2], [true; 2]); nc];
    let mut cdirect = vec![[0.0; 2]; nc];
    for (i, e) in mesh.elems.iter().enumerate() {
        let c = e.coarse as usize;
        for s in 0..2 {
            debug_assert!(active[i][s] || index[i][s].is_none());
            cdirect[c][s] += e.area * direct[i][s];
        }
        cprops[c] = (cprops[c].0 + e.area, e.rho, e.emit, open(e));
    }
    for c in 0..nc {
        for d in cdirect[c].iter_mut() {
            *d /= cprops[c].0;
        }
    }
    let coarse = level(gc, cindex, &cprops, &cdirect, env, method, memory_limit)?;
    Ok(Solved {
        fine,
        coarse,
        ff_error,
        ff_seconds,
        solve_seconds: t1.elapsed().as_secs_f64(),
        matrix_bytes: Packed::bytes(g.n),
        direct_error,
        h_error,
        b_error,
    })
}

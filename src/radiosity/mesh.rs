//! The mesh: every scene surface cut into elements (a patch sensor's grid
//! on its rectangle, refined so that no element exceeds `max_element`),
//! and the mesh's halving for the refinement estimate (each coarse element
//! split in four; docs/radiosity.md, "Discretisation error").

use super::element::Geom;
use super::Problem;
use crate::bsdf::Bsdf;
use crate::geometry::Shape;
use crate::light::Light;
use crate::scene::{InputError, Scene};
use crate::sensor::patches::PatchLayout;
use crate::sensor::SensorKind;
use std::f64::consts::PI;

/// One element of the mesh.
#[derive(Clone, Debug)]
pub struct Element {
    /// Its shape.
    pub geom: Geom,
    /// Area [m²].
    pub area: f64,
    /// The scene primitive it lies on (`None`: a virtual surface that does
    /// not occlude).
    pub prim: Option<u32>,
    /// The scene shape it belongs to.
    pub shape: Option<u32>,
    /// Diffuse reflectance ρ (both sides).
    pub rho: f64,
    /// Emitted radiosity π L_e per side [front, back] [W m⁻²].
    pub emit: [f64; 2],
    /// Index of the coarse element it halves (itself in a coarse mesh).
    pub coarse: u32,
}

/// A mesh of the scene's surfaces: the fine elements (four per coarse
/// element, in coarse order) and, per primitive, its range of fine
/// elements.
#[derive(Clone, Debug)]
pub struct Mesh {
    /// Fine elements; element 4c + k is the k-th quarter of coarse element c.
    pub elems: Vec<Element>,
    /// Coarse element count.
    pub coarse_count: usize,
    /// Per scene primitive: its fine elements.
    pub prim_elems: Vec<std::ops::Range<u32>>,
    /// Per rectangle primitive: its coarse grid (nu, nv) and rectangle.
    pub prim_grid: Vec<Option<(u32, u32, Shape)>>,
}

fn gcd(a: u32, b: u32) -> u32 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// The grid a rectangle primitive is cut into before refinement: the least
/// common multiple of the grids of the patch sensors on it.
fn base_grid(scene: &Scene, prim: u32) -> (u32, u32) {
    let mut g = (1u32, 1u32);
    for s in &scene.sensors {
        if let SensorKind::Patches(p) = &s.kind {
            if let PatchLayout::Grid {
                nu,
                nv,
                prim: Some(q),
                ..
            } = p.layout
            {
                if q == prim {
                    g = (g.0 / gcd(g.0, nu) * nu, g.1 / gcd(g.1, nv) * nv);
                }
            }
        }
    }
    g
}

/// The coarse elements of one primitive.
pub fn cut(shape: &Shape, grid: (u32, u32), max_element: f64) -> Vec<Geom> {
    let steps = |len: f64| (len / max_element).ceil().clamp(1.0, 1e6) as u32;
    match *shape {
        Shape::Rectangle { center, u, v } => {
            let (ku, kv) = (
                steps(2.0 * u.length() / grid.0 as f64),
                steps(2.0 * v.length() / grid.1 as f64),
            );
            let (nu, nv) = (grid.0 * ku, grid.1 * kv);
            let (e1, e2) = (2.0 * u / nu as f64, 2.0 * v / nv as f64);
            let c0 = center - u - v;
            let mut out = Vec::with_capacity((nu * nv) as usize);
            for j in 0..nv {
                for i in 0..nu {
                    out.push(Geom::Quad {
                        corner: c0 + i as f64 * e1 + j as f64 * e2,
                        e1,
                        e2,
                    });
                }
            }
            out
        }
        Shape::Triangle { p } => {
            let mut out = vec![Geom::Tri { p }];
            while out[0].size() > max_element && out.len() < 1 << 20 {
                out = out.iter().flat_map(|g| g.split()).collect();
            }
            out
        }
        Shape::Disk {
            center,
            normal,
            radius,
        } => {
            let (a, b) = normal.any_orthonormal_pair();
            let e = [a, b];
            if radius <= max_element {
                return vec![Geom::Sector {
                    center,
                    normal,
                    e,
                    r: [0.0, radius],
                    phi: [0.0, 2.0 * PI],
                }];
            }
            let nr = steps(radius);
            let nf = steps(2.0 * PI * radius).max(4);
            let mut out = Vec::new();
            for i in 0..nr {
                for k in 0..nf {
                    out.push(Geom::Sector {
                        center,
                        normal,
                        e,
                        r: [
                            radius * i as f64 / nr as f64,
                            radius * (i + 1) as f64 / nr as f64,
                        ],
                        phi: [
                            2.0 * PI * k as f64 / nf as f64,
                            2.0 * PI * (k + 1) as f64 / nf as f64,
                        ],
                    });
                }
            }
            out
        }
        Shape::Sphere { center, radius } => {
            let nz = steps(PI * radius);
            let nf = if nz == 1 {
                1
            } else {
                steps(2.0 * PI * radius).max(4)
            };
            let mut out = Vec::new();
            for i in 0..nz {
                for k in 0..nf {
                    out.push(Geom::SphereCell {
                        center,
                        radius,
                        z: [
                            -1.0 + 2.0 * i as f64 / nz as f64,
                            -1.0 + 2.0 * (i + 1) as f64 / nz as f64,
                        ],
                        phi: [
                            2.0 * PI * k as f64 / nf as f64,
                            2.0 * PI * (k + 1) as f64 / nf as f64,
                        ],
                    });
                }
            }
            out
        }
    }
}

/// The number of coarse elements [`build`] would make (without making
/// them), so that a too-fine mesh is refused before memory is spent.
pub fn count(scene: &Scene, max_element: f64) -> usize {
    let steps = |len: f64| (len / max_element).ceil().clamp(1.0, 1e12);
    let mut n = 0.0f64;
    for (k, prim) in scene.geometry.prims().iter().enumerate() {
        n += match prim.shape {
            Shape::Rectangle { u, v, .. } => {
                let g = base_grid(scene, k as u32);
                g.0 as f64
                    * steps(2.0 * u.length() / g.0 as f64)
                    * g.1 as f64
                    * steps(2.0 * v.length() / g.1 as f64)
            }
            Shape::Triangle { .. } => {
                let mut m = 1.0;
                let mut s = prim.shape.bounds();
                let mut size = (s.1 - s.0).length();
                while size > max_element && m < 1e12 {
                    m *= 4.0;
                    size *= 0.5;
                }
                s.0 = s.1;
                m
            }
            Shape::Disk { radius, .. } if radius > max_element => {
                steps(radius) * steps(2.0 * PI * radius).max(4.0)
            }
            Shape::Disk { .. } => 1.0,
            Shape::Sphere { radius, .. } => {
                let nz = steps(PI * radius);
                nz * if nz == 1.0 {
                    1.0
                } else {
                    steps(2.0 * PI * radius).max(4.0)
                }
            }
        };
    }
    n.min(usize::MAX as f64 / 8.0) as usize
}

/// The shape name for messages.
pub fn shape_name(scene: &Scene, shape: u32) -> &str {
    scene
        .shapes
        .get(shape as usize)
        .map_or("?", |s| s.name.as_str())
}

/// The reflectance of every shape, or an error naming each shape whose
/// material is not diffuse.
pub fn reflectances(scene: &Scene, p: &Problem) -> Result<Vec<f64>, InputError> {
    let mut bad = Vec::new();
    let mut rho = Vec::with_capacity(scene.shapes.len());
    for (i, s) in scene.shapes.iter().enumerate() {
        if !scene.is_uniform(i as u32) {
            bad.push(format!(
                "\"{}\" (textured, cut out or with vertex normals: it varies over the surface)",
                s.name
            ));
            rho.push(0.0);
            continue;
        }
        match scene.materials.get(s.material as usize) {
            Some(Bsdf::Diffuse(d)) => rho.push(d.reflectance),
            Some(m) => {
                bad.push(format!("\"{}\" ({})", s.name, material_kind(m)));
                rho.push(0.0);
            }
            None => bad.push(format!("\"{}\" (no material)", s.name)),
        }
    }
    if !bad.is_empty() {
        return Err(InputError {
            file: p.scene_file.into(),
            field: "shapes[].material".into(),
            message: format!(
                "--estimator radiosity needs diffuse materials, the same all over each shape; not diffuse or not uniform: {} (use --estimator bdpt)",
                bad.join(", ")
            ),
        });
    }
    Ok(rho)
}

fn material_kind(m: &Bsdf) -> &'static str {
    match m {
        Bsdf::Diffuse(_) => "diffuse",
        Bsdf::Mirror(_) => "mirror",
        Bsdf::Dielectric(_) => "dielectric",
        Bsdf::Conductor(_) => "conductor",
    }
}

/// Mesh the scene: coarse elements no larger than `max_element` [m]
/// (patch grids kept), each halved into four fine ones.
pub fn build(scene: &Scene, p: &Problem, max_element: f64) -> Result<Mesh, InputError> {
    let rho = reflectances(scene, p)?;
    let mut coarse = Vec::new();
    let mut prim_coarse = Vec::with_capacity(scene.geometry.prims().len());
    let mut prim_grid = Vec::with_capacity(scene.geometry.prims().len());
    for (k, prim) in scene.geometry.prims().iter().enumerate() {
        let shape = prim.owner;
        let info = &scene.shapes[shape as usize];
        let emit = match info.light.and_then(|l| scene.lights.lights.get(l as usize)) {
            Some(Light::Area(a)) => {
                let b = PI * a.radiance;
                [b, if a.two_sided { b } else { 0.0 }]
            }
            _ => [0.0, 0.0],
        };
        let grid = match prim.shape {
            Shape::Rectangle { .. } => base_grid(scene, k as u32),
            _ => (1, 1),
        };
        let start = coarse.len() as u32;
        let cells = cut(&prim.shape, grid, max_element);
        prim_grid.push(match prim.shape {
            Shape::Rectangle { u, .. } => {
                let nu = (cells.len() as u32).min(match cells.first() {
                    Some(Geom::Quad { e1, .. }) => (2.0 * u.length() / e1.length()).round() as u32,
                    _ => 1,
                });
                Some((nu.max(1), cells.len() as u32 / nu.max(1), prim.shape))
            }
            _ => None,
        });
        for g in cells {
            let area = g.area();
            if !(area > 0.0 && area.is_finite()) {
                return Err(InputError {
                    file: p.scene_file.into(),
                    field: format!("shapes[\"{}\"]", info.name),
                    message:
                        "an element of zero area: the shape is degenerate at this --max-element"
                            .into(),
                });
            }
            coarse.push(Element {
                geom: g,
                area,
                prim: Some(k as u32),
                shape: Some(shape),
                rho: rho[shape as usize],
                emit,
                coarse: coarse.len() as u32,
            });
        }
        prim_coarse.push(start..coarse.len() as u32);
    }
    let mut mesh = refine(coarse, prim_coarse);
    mesh.prim_grid = prim_grid;
    Ok(mesh)
}

/// Split every coarse element in four.
fn refine(coarse: Vec<Element>, prim_coarse: Vec<std::ops::Range<u32>>) -> Mesh {
    let mut elems = Vec::with_capacity(4 * coarse.len());
    for (c, e) in coarse.iter().enumerate() {
        for g in e.geom.split() {
            elems.push(Element {
                geom: g,
                area: g.area(),
                coarse: c as u32,
                ..e.clone()
            });
        }
    }
    Mesh {
        elems,
        coarse_count: coarse.len(),
        prim_elems: prim_coarse
            .into_iter()
            .map(|r| 4 * r.start..4 * r.end)
            .collect(),
        prim_grid: Vec::new(),
    }
}

impl Mesh {
    /// The fine element of primitive `prim` containing the surface point `p`.
    pub fn element_at(&self, prim: u32, p: glam::DVec3) -> Option<u32> {
        let r = self.prim_elems.get(prim as usize)?.clone();
        if let Some(Some((nu, nv, rect))) = self.prim_grid.get(prim as usize) {
            let (s, t) = rect.rect_coords(p)?;
            let (fs, ft) = (s * *nu as f64, t * *nv as f64);
            let i = (fs as u32).min(nu - 1);
            let j = (ft as u32).min(nv - 1);
            let k = u32::from(fs - i as f64 >= 0.5) + 2 * u32::from(ft - j as f64 >= 0.5);
            return Some(r.start + 4 * (j * nu + i) + k);
        }
        for eps in [1e-9, 1e-6, 1e-3] {
            if let Some(k) = r
                .clone()
                .find(|&k| self.elems[k as usize].geom.contains(p, eps))
            {
                return Some(k);
            }
        }
        // Rounding beyond every slack: the nearest centre.
        r.min_by(|&a, &b| {
            let da = (self.elems[a as usize].geom.center() - p).length_squared();
            let db = (self.elems[b as usize].geom.center() - p).length_squared();
            da.total_cmp(&db)
        })
    }
}

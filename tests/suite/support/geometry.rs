//! Helpers shared by the geometry test crates (tests/suite/geometry.rs,
//! tests/suite/robustness.rs); each uses a subset.
#![allow(dead_code)]

use glam::DVec3;
use radsense::geometry::*;
use std::f64::consts::PI;

/// splitmix64: a tiny deterministic RNG so every test is reproducible.
pub struct Rng(pub u64);

impl Rng {
    pub fn u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    pub fn f64(&mut self) -> f64 {
        (self.u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn pair(&mut self) -> [f64; 2] {
        [self.f64(), self.f64()]
    }
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.f64()
    }
    pub fn cube(&mut self, h: f64) -> DVec3 {
        DVec3::new(self.range(-h, h), self.range(-h, h), self.range(-h, h))
    }
    pub fn sphere(&mut self) -> DVec3 {
        let z = 1.0 - 2.0 * self.f64();
        let s = (1.0 - z * z).max(0.0).sqrt();
        let phi = 2.0 * PI * self.f64();
        DVec3::new(s * phi.cos(), s * phi.sin(), z)
    }
    /// Uniform on the hemisphere around `n` (reflecting a sphere sample).
    pub fn hemisphere(&mut self, n: DVec3) -> DVec3 {
        let d = self.sphere();
        if d.dot(n) < 0.0 {
            -d
        } else {
            d
        }
    }
}

pub fn v3(x: f64, y: f64, z: f64) -> DVec3 {
    DVec3::new(x, y, z)
}

pub fn rect(center: DVec3, u: DVec3, v: DVec3) -> Shape {
    Shape::Rectangle { center, u, v }
}

pub fn ball(center: DVec3, radius: f64) -> Shape {
    Shape::Sphere { center, radius }
}

pub fn prim(shape: Shape, owner: u32, index: u32) -> Prim {
    Prim {
        shape,
        owner,
        index,
    }
}

/// A geometry of the given shapes, each its own owner.
pub fn scene(shapes: &[Shape]) -> Geometry {
    let prims = shapes.iter().enumerate();
    Geometry::new(prims.map(|(i, &s)| prim(s, i as u32, 0)).collect())
}

/// The closest hit from `o` towards `towards` (any length).
pub fn cast(g: &Geometry, o: DVec3, towards: DVec3, from: Option<u32>) -> Option<Hit> {
    g.intersect(&Ray::new(o, towards.normalize()), from)
}

pub fn near(a: DVec3, b: DVec3) -> bool {
    (a - b).length() < 1e-12 * (1.0 + a.length())
}

#[track_caller]
pub fn assert_hit(h: Option<Hit>, t: f64, p: DVec3, n: DVec3) {
    let h = h.expect("expected a hit");
    assert!((h.t - t).abs() < 1e-12 * (1.0 + t), "t {} != {t}", h.t);
    assert!(
        near(h.p, p) && near(h.n, n),
        "p {} n {} != {p} {n}",
        h.p,
        h.n
    );
}

#[track_caller]
pub fn assert_misses(g: &Geometry, rays: &[(DVec3, DVec3)]) {
    for &(o, d) in rays {
        assert!(cast(g, o, d, None).is_none(), "{o} towards {d} hit");
    }
}

//! The strategies without a connecting edge: an eye subpath that finds an
//! emitter by itself (s = 0) and a light subpath that lands on an
//! intersectable sensor by itself (t = 0), each weighted by MIS
//! (docs/theory.md §6).

use super::connect::Ctx;
use super::mis::Connection;
use super::vertex::{Kind, Vertex};

impl Ctx<'_> {
    /// Strategy (0, t): eye vertex z_{t−1} lies on an emitter (or is an
    /// escaped ray reaching the environment); L_e toward its predecessor,
    /// per projected solid angle like W_e for t = 0.
    #[inline]
    pub fn hit_light(&self, eye: &[Vertex], t: usize) -> Option<(u32, f64)> {
        let z = &eye[t - 1];
        let le = self.emitted(z, z.wo);
        let c = Connection {
            light: &[],
            eye,
            s: 0,
            t,
            light0: None,
            sensor0: None,
        };
        if le <= 0.0 {
            return None;
        }
        if let Some(bands) = &self.bands {
            bands.hit_light(self.dens.light_of(z), t);
        }
        Some((eye[0].bin, z.beta * le * self.weight(&c, None, eye[0].bin)))
    }

    /// Strategy (s, 0): light vertex y_{s−1} lies on the sensor's surface.
    #[inline]
    pub fn hit_sensor(&self, light: &[Vertex], eye: &[Vertex], s: usize) -> Option<(u32, f64)> {
        let y = &light[s - 1];
        if y.kind != Kind::Surface {
            return None;
        }
        let prim = y.prim?;
        if Some(self.scene.geometry.prim(prim).owner) != self.group.intersectable_shape() {
            return None;
        }
        let hint = self.group.bin_at_surface(y.p, prim)?;
        let (b, we) = self.group.importance_at(y.p, y.n, hint, y.wo)?;
        if we == 0.0 {
            return None;
        }
        // W_e is per projected solid angle here, like L_e for s = 0.
        let c = Connection {
            light,
            eye,
            s,
            t: 0,
            light0: None,
            sensor0: None,
        };
        if let Some(bands) = &self.bands {
            bands.hit_sensor(s);
        }
        Some((b, y.beta * we * self.weight(&c, None, b)))
    }
}

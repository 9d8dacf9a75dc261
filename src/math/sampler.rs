//! The random numbers of one eye–light path pair, by purpose.
//!
//! The first dimensions of a pair, the ones that carry most of the
//! variance (the sensor point, the first directions, next-event and
//! light-tracing connections of the first vertices), come from an
//! Owen-scrambled Sobol' sequence (Burley 2020, "Practical Hash-based Owen
//! Scrambling", via the `sobol_burley` crate) indexed by the pair's
//! iteration within its replicate; everything else from the pair's own
//! xoshiro stream. Each purpose always reads the same dimensions, grouped
//! into 4-D sets so that quantities integrated together (the sensor point
//! and the light point of direct lighting) are stratified jointly.
//!
//! Every point of a scrambled sequence is uniformly distributed, so each
//! pair is an unbiased sample; pairs of one replicate are correlated, so
//! errors are estimated from independent replicates (`run::tally`). The
//! crate's f32 output is completed to 53 bits with uniform jitter below its
//! 2⁻²⁴ resolution, which keeps every coordinate exactly uniform.

use super::rng::Rng;
use sobol_burley::parts::{
    hash, hash_int4, owen_scramble_int4_rev, owen_scramble_rev, sobol_rev, Int4,
};
use std::sync::OnceLock;

/// How the leading dimensions are sampled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SamplerKind {
    /// Independent uniform random numbers everywhere.
    Independent,
    /// Randomised quasi-Monte Carlo in the leading dimensions.
    Sobol,
}

/// Which subpath a vertex belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// Eye (sensor) subpath.
    Eye,
    /// Light subpath.
    Light,
}

const SETS: usize = 7;
/// 2⁻²⁴ (the f32 step of the Sobol' values) / 2³² (the jitter's bits).
const JITTER: f64 = 1.0 / (1u64 << 56) as f64;

/// The Sobol' generator matrices of the sets, applied to each hex digit of
/// the top 16 bits of a (bit-reversed) index: `[set][digit][value]`. The
/// sequence is linear over GF(2) in the index bits, so a point is the XOR of
/// four entries, the same value `sobol_burley::parts::sobol_int4_rev` finds
/// by looping over the index's set bits (up to 16 XORs of four lanes).
type DigitTable = [[[[u32; 4]; 16]; 4]; SETS];

fn digit_table() -> &'static DigitTable {
    static TABLE: OnceLock<Box<DigitTable>> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut t = Box::new([[[[0u32; 4]; 16]; 4]; SETS]);
        for (set, digits) in t.iter_mut().enumerate() {
            for (d, values) in digits.iter_mut().enumerate() {
                for (v, lanes) in values.iter_mut().enumerate() {
                    let index_rev = (v as u32) << (28 - 4 * d);
                    for (lane, x) in lanes.iter_mut().enumerate() {
                        *x = sobol_rev(index_rev, (4 * set + lane) as u32);
                    }
                }
            }
        }
        t
    })
}

/// The leading dimensions of one pair: point `index` of the scrambled
/// sequence, computed as `sobol_burley::sample_4d(index, set, scramble)`
/// does (and bit-identical to it), with the index shuffle done once per pair
/// and the matrix product by table.
struct Qmc {
    table: &'static DigitTable,
    /// The top 16 bits of the shuffled, bit-reversed index.
    digits: u32,
    scramble: u32,
}

impl Qmc {
    fn new(index: u32, scramble: u32) -> Self {
        // As in `sobol_burley::sample_4d`.
        let shuffled = owen_scramble_rev(index.reverse_bits(), hash(scramble ^ 0x79c68e4a));
        Qmc {
            table: digit_table(),
            digits: shuffled >> 16,
            scramble,
        }
    }

    #[inline]
    fn sample_4d(&self, set: usize) -> [f32; 4] {
        let t = &self.table[set];
        let d = self.digits as usize;
        let mut x = [0u32; 4];
        for (k, row) in t.iter().enumerate() {
            let e = &row[(d >> (12 - 4 * k)) & 15];
            for (a, b) in x.iter_mut().zip(e) {
                *a ^= b;
            }
        }
        // Owen scrambling per dimension, as in `sobol_burley::sample_4d`.
        let seed = self.scramble.wrapping_mul(0x9c8f2d3b);
        let scramble = Int4::from([seed; 4])
            ^ Int4::from([set as u32; 4])
            ^ Int4::from([0x912f69ba, 0x174f18ab, 0x691e72ca, 0xb40cc1b8]);
        owen_scramble_int4_rev(Int4::from(x), hash_int4(scramble))
            .reverse_bits()
            .to_f32_norm()
    }
}

/// Random numbers for one pair.
pub struct Sampler {
    rng: Rng,
    qmc: Option<Qmc>,
    cache: [[f64; 4]; SETS],
    have: u8,
}

impl Sampler {
    /// A sampler whose tail stream is keyed by `key` and whose leading
    /// dimensions, for `Some((index, scramble))`, are point `index` (< 2¹⁶)
    /// of the Sobol' sequence scrambled by `scramble`.
    pub fn new(key: &[u64], qmc: Option<(u32, u32)>) -> Self {
        Sampler {
            rng: Rng::from_key(key),
            qmc: qmc.map(|(index, scramble)| Qmc::new(index, scramble)),
            cache: [[0.0; 4]; SETS],
            have: 0,
        }
    }

    /// The pair's own stream, for everything without a fixed dimension.
    #[inline]
    pub fn rng(&mut self) -> &mut Rng {
        &mut self.rng
    }

    #[inline]
    fn set(&mut self, s: usize) -> [f64; 4] {
        if self.have & (1 << s) == 0 {
            self.cache[s] = match &self.qmc {
                Some(qmc) => {
                    let q = qmc.sample_4d(s);
                    // 32 random bits below each f32 value's 2⁻²⁴ step.
                    let (a, b) = (self.rng.next_u64(), self.rng.next_u64());
                    let bits = [a as u32, (a >> 32) as u32, b as u32, (b >> 32) as u32];
                    let mut out = [0.0; 4];
                    for ((o, v), j) in out.iter_mut().zip(q).zip(bits) {
                        *o = (v as f64 + j as f64 * JITTER).min(1.0 - f64::EPSILON / 2.0);
                    }
                    out
                }
                None => [
                    self.rng.uniform(),
                    self.rng.uniform(),
                    self.rng.uniform(),
                    self.rng.uniform(),
                ],
            };
            self.have |= 1 << s;
        }
        self.cache[s]
    }

    /// Sensor point in its bin: (2-D position, extra for choosing a primitive).
    pub fn sensor_point(&mut self) -> ([f64; 2], f64) {
        let (a, b) = (self.set(0), self.set(1));
        ([a[0], a[1]], b[3])
    }

    /// First direction of the eye subpath.
    pub fn sensor_dir(&mut self) -> [f64; 2] {
        let b = self.set(1);
        [b[0], b[1]]
    }

    /// Light subpath origin: (light choice, primitive choice, position, direction).
    pub fn light_start(&mut self) -> (f64, f64, [f64; 2], [f64; 2]) {
        let (c, d) = (self.set(2), self.set(3));
        (d[0], d[1], [c[0], c[1]], [c[2], c[3]])
    }

    /// Next-event estimation at eye vertex `k`: (light choice, light point).
    pub fn nee(&mut self, k: usize) -> (f64, [f64; 2]) {
        match k {
            0 => {
                let (a, b) = (self.set(0), self.set(1));
                (b[2], [a[2], a[3]])
            }
            1 => {
                let f = self.set(5);
                (f[2], [f[0], f[1]])
            }
            _ => (self.rng.uniform(), self.rng.uniform2()),
        }
    }

    /// Light-tracing connection from light vertex `k`: (bin choice, point, extra).
    pub fn sensor_connection(&mut self, k: usize) -> (f64, [f64; 2], f64) {
        if k == 1 {
            let (d, e) = (self.set(3), self.set(4));
            (e[0], [d[2], d[3]], e[1])
        } else {
            (self.rng.uniform(), self.rng.uniform2(), self.rng.uniform())
        }
    }

    /// BSDF sample at vertex `k` of a subpath.
    pub fn bsdf(&mut self, side: Side, k: usize) -> [f64; 2] {
        match (side, k) {
            (Side::Eye, 1) => {
                let e = self.set(4);
                [e[2], e[3]]
            }
            (Side::Light, 1) => {
                let g = self.set(6);
                [g[0], g[1]]
            }
            _ => self.rng.uniform2(),
        }
    }

    /// Russian roulette at vertex `k` of a subpath.
    pub fn roulette(&mut self, side: Side, k: usize) -> f64 {
        match (side, k) {
            (Side::Eye, 1) => self.set(5)[3],
            (Side::Light, 1) => self.set(6)[2],
            _ => self.rng.uniform(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sobol_points_are_stratified_and_uniform() {
        // 1024 points of one scramble: each of 32 × 32 cells of the sensor
        // point's 2-D projection holds exactly one point (a (0, 10, 2)-net).
        let mut cells = vec![0u32; 1024];
        let mut mean = 0.0;
        for i in 0..1024 {
            let mut s = Sampler::new(&[i as u64], Some((i, 12345)));
            let (p, _) = s.sensor_point();
            assert!(p.iter().all(|u| (0.0..1.0).contains(u)));
            cells[(p[0] * 32.0) as usize * 32 + (p[1] * 32.0) as usize] += 1;
            mean += p[0];
        }
        assert!(cells.iter().all(|&c| c == 1), "not stratified");
        assert!((mean / 1024.0 - 0.5).abs() < 1e-3);
    }

    #[test]
    fn table_points_equal_the_crates_points() {
        let mut rng = Rng::from_key(&[7]);
        for _ in 0..20000 {
            let index = (rng.next_u64() & 0xffff) as u32;
            let scramble = rng.next_u64() as u32;
            let q = Qmc::new(index, scramble);
            for set in 0..SETS {
                let ours = q.sample_4d(set);
                let theirs = sobol_burley::sample_4d(index, set as u32, scramble);
                assert_eq!(ours.map(f32::to_bits), theirs.map(f32::to_bits));
            }
        }
    }
}

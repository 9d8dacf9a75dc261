//! Counter-based random streams.
//!
//! Every path gets its own stream, keyed by (seed, group, iteration, bin), so
//! results depend only on the seed and the sample counts, never on how the
//! work is spread over threads (docs/architecture.md, "Seams": Run).

/// SplitMix64 finaliser: a bijective 64-bit mixer (Steele et al. 2014).
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// xoshiro256++ (Blackman & Vigna 2019): 2^256 − 1 period, passes BigCrush.
#[derive(Clone, Debug)]
pub struct Rng {
    s: [u64; 4],
}

impl Rng {
    /// A stream for the given key words. Distinct keys give independent
    /// streams (the state is filled by SplitMix64 from a hash of the key).
    pub fn from_key(key: &[u64]) -> Self {
        let mut h = 0x6a09_e667_f3bc_c908_u64;
        for &k in key {
            h = mix64(h ^ mix64(k.wrapping_add(0x9e37_79b9_7f4a_7c15)));
        }
        let mut x = h;
        let mut next = || {
            x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
            mix64(x)
        };
        let s = [next(), next(), next(), next()];
        Rng { s }
    }

    /// The next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = (s[0].wrapping_add(s[3])).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in [0, 1) with 53 random bits.
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Two uniforms in [0, 1).
    #[inline]
    pub fn uniform2(&mut self) -> [f64; 2] {
        [self.uniform(), self.uniform()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_differ_and_are_uniform() {
        let mut a = Rng::from_key(&[1, 0, 0, 0]);
        let mut b = Rng::from_key(&[1, 0, 0, 1]);
        assert_ne!(a.next_u64(), b.next_u64());
        let n = 200_000;
        let mut sum = 0.0;
        let mut sum2 = 0.0;
        for _ in 0..n {
            let u = a.uniform();
            assert!((0.0..1.0).contains(&u));
            sum += u;
            sum2 += u * u;
        }
        let mean = sum / n as f64;
        let var = sum2 / n as f64 - mean * mean;
        // mean 1/2 with σ = sqrt(1/12/n) ≈ 6.5e-4; variance 1/12.
        assert!((mean - 0.5).abs() < 4.0 * (1.0 / 12.0 / n as f64).sqrt());
        assert!((var - 1.0 / 12.0).abs() < 2e-3);
    }
}

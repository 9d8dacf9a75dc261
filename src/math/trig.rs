//! Sine and cosine for the sampling warps, without a libm call.
//!
//! The warps only need angles that are a known multiple of π/4 away from a
//! point of [−π/4, π/4] (the concentric map) or a fraction of a full turn
//! (azimuths), so the range reduction is exact and only the kernel remains:
//! the minimax polynomials of fdlibm's `__kernel_sin` / `__kernel_cos`
//! (Sun Microsystems 1993, also in musl and FreeBSD's msun), whose
//! approximation error on |x| ≤ π/4 is below 2⁻⁵⁸. With rounding, both
//! results are within 1.2·10⁻¹⁶ of `f64::sin_cos` on a dense grid (the test
//! below asserts 10⁻¹⁵). That is what keeps the warps' densities exact to
//! rounding: the callers' densities are functions of the resulting
//! direction, not of this computation.

use std::f64::consts::FRAC_PI_2;

// fdlibm k_sin.c: sin x ≈ x + x³·(S1 + x²·(S2 + … + x²·S6)) on [−π/4, π/4]
// (the shortest decimals of fdlibm's bit patterns, given alongside).
const S1: f64 = -0.16666666666666632; // 0xBFC55555_55555549
const S2: f64 = 0.00833333333332249; // 0x3F811111_1110F8A6
const S3: f64 = -0.0001984126982985795; // 0xBF2A01A0_19C161D5
const S4: f64 = 2.7557313707070068e-6; // 0x3EC71DE3_57B1FE7D
const S5: f64 = -2.5050760253406863e-8; // 0xBE5AE5E6_8A2B9CEB
const S6: f64 = 1.58969099521155e-10; // 0x3DE5D93A_5ACFD57C
                                      // fdlibm k_cos.c: cos x ≈ 1 − x²/2 + x⁴·(C1 + x²·(C2 + … + x²·C6)).
const C1: f64 = 0.0416666666666666; // 0x3FA55555_5555554C
const C2: f64 = -0.001388888888887411; // 0xBF56C16C_16C15177
const C3: f64 = 2.480158728947673e-5; // 0x3EFA01A0_19CB1590
const C4: f64 = -2.7557314351390663e-7; // 0xBE927E4F_809C52AD
const C5: f64 = 2.087572321298175e-9; // 0x3E21EE9E_BDB4B1C4
const C6: f64 = -1.1359647557788195e-11; // 0xBDA8FAE9_BE8838D4

/// (sin x, cos x) for |x| ≤ π/4 (slightly beyond is fine), absolute error
/// ≤ 3·10⁻¹⁶.
#[inline]
pub fn sin_cos_reduced(x: f64) -> (f64, f64) {
    let z = x * x;
    let s = x + x * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
    // fdlibm's refinement of 1 − z/2 for |x| > 0.3 only matters for the
    // relative error near cos x = 0.7; the absolute error is ≤ 1 ulp of 1
    // without it.
    let c = 1.0 - 0.5 * z + z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
    (s, c)
}

/// (sin 2πt, cos 2πt) for a fraction of a turn t ∈ [0, 1], absolute error
/// ≤ 3·10⁻¹⁶ (the angle 2πt itself is never rounded).
#[inline]
pub fn sin_cos_turns(t: f64) -> (f64, f64) {
    debug_assert!((0.0..=1.0).contains(&t), "{t}");
    // Nearest quarter turn k and the remainder f ∈ [−1/2, 1/2] quarter
    // turns: 4t is exact and so is 4t − k (Sterbenz for k ≥ 1).
    let q = 4.0 * t;
    let k = (q + 0.5) as u32;
    let f = q - k as f64;
    let (s, c) = sin_cos_reduced(f * FRAC_PI_2);
    // Rotate by k quarter turns.
    match k & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_4, PI};

    #[test]
    fn reduced_kernel_matches_std_on_a_dense_grid() {
        let n = 1_000_000;
        let mut worst = 0.0f64;
        for i in 0..=n {
            // Slightly past ±π/4, as rounding of the callers' arguments may be.
            let x = (1.0 + 1e-12) * FRAC_PI_4 * (2.0 * i as f64 / n as f64 - 1.0);
            let (s, c) = sin_cos_reduced(x);
            let (rs, rc) = x.sin_cos();
            worst = worst.max((s - rs).abs()).max((c - rc).abs());
        }
        assert!(worst <= 1e-15, "{worst:e}");
        assert_eq!(sin_cos_reduced(0.0), (0.0, 1.0));
        // The constants are fdlibm's bit patterns.
        let bits = [
            (S1, 0xBFC5_5555_5555_5549),
            (S2, 0x3F81_1111_1110_F8A6),
            (S3, 0xBF2A_01A0_19C1_61D5),
            (S4, 0x3EC7_1DE3_57B1_FE7D),
            (S5, 0xBE5A_E5E6_8A2B_9CEB),
            (S6, 0x3DE5_D93A_5ACF_D57C),
            (C1, 0x3FA5_5555_5555_554C),
            (C2, 0xBF56_C16C_16C1_5177),
            (C3, 0x3EFA_01A0_19CB_1590),
            (C4, 0xBE92_7E4F_809C_52AD),
            (C5, 0x3E21_EE9E_BDB4_B1C4),
            (C6, 0xBDA8_FAE9_BE88_38D4),
        ];
        for (c, b) in bits {
            assert_eq!(c.to_bits(), b, "{c:e}");
        }
    }

    #[test]
    fn turns_match_std_on_a_dense_grid() {
        let n = 1_000_000;
        let mut worst = 0.0f64;
        for i in 0..=n {
            let t = i as f64 / n as f64;
            let (s, c) = sin_cos_turns(t);
            // The reference's argument 2πt is rounded (by up to 7·10⁻¹⁶ at
            // t → 1), which adds to the difference.
            let (rs, rc) = (2.0 * PI * t).sin_cos();
            worst = worst.max((s - rs).abs()).max((c - rc).abs());
        }
        assert!(worst <= 1.5e-15, "{worst:e}");
        // Exact at the quarter turns.
        assert_eq!(sin_cos_turns(0.25), (1.0, 0.0));
        assert_eq!(sin_cos_turns(0.5), (0.0, -1.0));
        assert_eq!(sin_cos_turns(0.75), (-1.0, 0.0));
        assert_eq!(sin_cos_turns(1.0), (0.0, 1.0));
    }
}

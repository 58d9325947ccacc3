//! The sines and cosines of the three joint angles at once, for the
//! forward dynamics (four calls a control step under RK4, where glibc's
//! `sincos`, called three times, was a quarter of their instructions).

// fdlibm's constants as fdlibm writes them (each the double nearest to
// its digits; the tests below check the bits of the three parts of π/2).
#![allow(clippy::excessive_precision)]

/// `(sin qᵢ, cos qᵢ)` of three angles, rad.
///
/// For `|qᵢ| ≤ 2¹⁹·π/2` (far beyond any angle a robot reaches) it is
/// straight-line code on the three lanes together, which the compiler
/// turns into vector instructions: the angle reduced by multiples of π/2
/// in three parts (Cody and Waite; the first two have 33 bits each, so
/// their products with the multiple are exact), then fdlibm's minimax
/// polynomials on `[−π/4, π/4]` (`__kernel_sin`, `__kernel_cos`),
/// evaluated by Estrin's scheme. Beyond, and for angles that are not
/// finite, it is [`f64::sin_cos`].
///
/// Against `f64::sin_cos` (`tests/test_trig.rs`): at most one ulp apart
/// over `[−4, 4]` rad and near every multiple of π/2 up to 64, at most two
/// up to `2¹⁹·π/2` (where the reduced angle's own rounding, which fdlibm
/// carries as a tail, adds one). The forward dynamics of a run differ from
/// those through `f64::sin_cos` by a rounding: `docs/PERFORMANCE.md`
/// bounds what it moves.
///
/// ```
/// let [(s, c), _, _] = delta_dyn::model::sin_cos3([0.5, 1.0, -2.0]);
/// assert!((s - 0.5f64.sin()).abs() <= f64::EPSILON * s.abs());
/// assert!((c - 0.5f64.cos()).abs() <= f64::EPSILON * c.abs());
/// ```
// Always inlined: out of line, its result goes through memory (about 50
// instructions a call, measured in the forward dynamics).
#[inline(always)]
pub fn sin_cos3(q: [f64; 3]) -> [(f64, f64); 3] {
    if !q.iter().all(|x| x.abs() <= REDUCED_MAX) {
        return q.map(f64::sin_cos);
    }
    // Four lanes (the last one idle), each step a loop without branches:
    // the shape the compiler vectorizes.
    let x = [q[0], q[1], q[2], 0.0];
    // k = round(x 2/π) by the 1.5·2⁵² trick: the sum's low mantissa bits
    // hold k (two's complement), its quadrant in the last two.
    let biased = x.map(|x| x * FRAC_2_PI + ROUND);
    let mut r = [0.0; 4];
    for i in 0..4 {
        let k = biased[i] - ROUND;
        // Three parts: the products of the first two are exact, and near
        // a multiple of π/2 (r small, as cos q near q = π/2) the third
        // keeps r's relative error near one rounding.
        r[i] = ((x[i] - k * PIO2_1) - k * PIO2_2) - k * PIO2_2T;
    }
    let mut sin = [0.0; 4];
    let mut cos = [0.0; 4];
    for i in 0..4 {
        let z = r[i] * r[i];
        // fdlibm __kernel_sin (its tail y = 0); the sign copied from r,
        // which it always has on [−π/4, π/4], so that sin(−0) = −0.
        // The polynomials by Estrin's scheme rather than Horner's: half
        // the chain of dependent operations (without FMA on x86-64 each
        // Horner step is a product then a sum), for roundings far below
        // the last bit of the result.
        let (z2, z4) = (z * z, z * z * (z * z));
        let ps = (S1 + z * S2) + z2 * (S3 + z * S4) + z4 * (S5 + z * S6);
        sin[i] = (r[i] + z * r[i] * ps).copysign(r[i]);
        // fdlibm __kernel_cos: 1 − z/2 split so that its rounding is kept.
        let pc = z * ((C1 + z * C2) + z2 * (C3 + z * C4) + z4 * (C5 + z * C6));
        let hz = 0.5 * z;
        let w = 1.0 - hz;
        cos[i] = w + (((1.0 - w) - hz) + z * pc);
    }
    // Quadrant n: (s, c), (c, −s), (−s, −c), (−c, s), by bit masks.
    let mut out = [(0.0, 0.0); 3];
    for i in 0..3 {
        let n = biased[i].to_bits();
        let swap = 0u64.wrapping_sub(n & 1);
        let (s, c) = (sin[i].to_bits(), cos[i].to_bits());
        let sv = (s & !swap) | (c & swap);
        let cv = (c & !swap) | (s & swap);
        out[i] = (
            f64::from_bits(sv ^ ((n & 2) << 62)),
            f64::from_bits(cv ^ ((n.wrapping_add(1) & 2) << 62)),
        );
    }
    out
}

/// The largest |angle| reduced by the three-part π/2: `k` then has at
/// most 20 bits, and `k · PIO2_1`, `k · PIO2_2` are exact.
const REDUCED_MAX: f64 = 524_288.0 * core::f64::consts::FRAC_PI_2;
/// 1.5 · 2⁵²: adding it rounds to an integer, kept in the low bits.
const ROUND: f64 = 6_755_399_441_055_744.0;
const FRAC_2_PI: f64 = core::f64::consts::FRAC_2_PI;
/// π/2 in three parts: 33 bits, the next 33 bits, and the rest rounded
/// (fdlibm's `pio2_1`, `pio2_2`, `pio2_2t`).
const PIO2_1: f64 = 1.570_796_326_734_125_614_17;
const PIO2_2: f64 = 6.077_100_506_303_965_976_60e-11;
const PIO2_2T: f64 = 2.022_266_248_795_950_631_54e-21;
// fdlibm's coefficients (k_sin.c, k_cos.c).
const S1: f64 = -1.666_666_666_666_663_243_48e-1;
const S2: f64 = 8.333_333_333_322_489_461_24e-3;
const S3: f64 = -1.984_126_982_985_794_931_34e-4;
const S4: f64 = 2.755_731_370_707_006_767_89e-6;
const S5: f64 = -2.505_076_025_340_686_341_95e-8;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;
const C1: f64 = 4.166_666_666_666_660_190_37e-2;
const C2: f64 = -1.388_888_888_887_410_957_49e-3;
const C3: f64 = 2.480_158_728_947_672_941_78e-5;
const C4: f64 = -2.755_731_435_139_066_330_35e-7;
const C5: f64 = 2.087_572_321_298_174_827_90e-9;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_parts_of_pi_over_2_are_fdlibms_and_the_first_two_have_33_bits() {
        assert_eq!(PIO2_1.to_bits(), 0x3FF9_21FB_5440_0000);
        assert_eq!(PIO2_2.to_bits(), 0x3DD0_B461_1A60_0000);
        assert_eq!(PIO2_2T.to_bits(), 0x3BA3_198A_2E03_7073);
        // 53 − 33 = 20 trailing zero bits: a product with |k| < 2²⁰ is exact.
        assert!(PIO2_1.to_bits().trailing_zeros() >= 20 && PIO2_2.to_bits().trailing_zeros() >= 20);
        assert_eq!(PIO2_1 + PIO2_2, core::f64::consts::FRAC_PI_2);
        assert_eq!(REDUCED_MAX * FRAC_2_PI, 524_288.0);
    }
}

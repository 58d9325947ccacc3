//! Four lanes of a float in a register, where the CPU has AVX2: four
//! `f64` fill an AVX register, four `f32` an SSE one. The lane-wise
//! operations the packed learning steps ([`packed`](crate::packed), one
//! network an MF a lane; [`lockstep`](crate::lockstep), a joint a lane)
//! are written with, each the scalar operation lane by lane.
//!
//! AVX2 is found at run time (`pulp`, whose token proves it and whose
//! `unsafe` stays in that crate): the crate's own build needs no
//! `-C target-cpu`.

use core::arch::x86_64::{
    __m128, __m128d, __m256d, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_LE_OQ, _CMP_LT_OQ, _CMP_NLE_UQ,
};
use pulp::x86::V3;

use crate::real::Real;

/// Four lanes of a float, and the lane-wise operations on them: a value
/// of four lanes (`V`), and a comparison's result in the same type, every
/// bit of a lane set where it holds.
pub(crate) trait Lanes: Copy {
    /// The float of a lane.
    type F: Real;
    /// The token that proves AVX2.
    fn token(self) -> V3;
    /// Four lanes.
    type V: Copy;
    /// `x` in every lane.
    fn sp(self, x: Self::F) -> Self::V;
    /// The lanes `a`.
    fn v(self, a: [Self::F; 4]) -> Self::V;
    /// The lanes of `a`.
    fn arr(self, a: Self::V) -> [Self::F; 4];
    fn add(self, a: Self::V, b: Self::V) -> Self::V;
    fn sub(self, a: Self::V, b: Self::V) -> Self::V;
    fn mul(self, a: Self::V, b: Self::V) -> Self::V;
    fn div(self, a: Self::V, b: Self::V) -> Self::V;
    /// `|a|`: the sign bit cleared, as `abs`.
    fn abs(self, a: Self::V) -> Self::V;
    /// `−a`: the sign bit flipped, as `-x`.
    fn neg(self, a: Self::V) -> Self::V;
    fn lt(self, a: Self::V, b: Self::V) -> Self::V;
    fn le(self, a: Self::V, b: Self::V) -> Self::V;
    fn gt(self, a: Self::V, b: Self::V) -> Self::V;
    fn ge(self, a: Self::V, b: Self::V) -> Self::V;
    /// `!(a <= b)`, a NaN included.
    fn not_le(self, a: Self::V, b: Self::V) -> Self::V;
    fn and(self, a: Self::V, b: Self::V) -> Self::V;
    fn or(self, a: Self::V, b: Self::V) -> Self::V;
    /// `!a & b`.
    fn and_not(self, a: Self::V, b: Self::V) -> Self::V;
    /// Every bit set.
    fn ones(self) -> Self::V;
    /// `if m { a } else { b }` lane by lane.
    fn sel(self, m: Self::V, a: Self::V, b: Self::V) -> Self::V;
    /// One bit per lane of a mask.
    fn bits(self, m: Self::V) -> u32;
    /// Lanes `[a0, a0, a1, a1]`.
    fn first_pairs(self, a: Self::V) -> Self::V;
    /// Lanes `[a2, a3, a2, a3]`.
    fn last_twice(self, a: Self::V) -> Self::V;
    /// Two lanes, `[a, b]`: a pair of sums taken together.
    type P: Copy;
    /// Lane `k` (`k < 4`) of `a` in every lane.
    fn lane(self, a: Self::V, k: usize) -> Self::V;
    /// The pairs `[a_k, b_k]` of `a`'s and `b`'s lanes, `k` = 0 … 3.
    fn pairs(self, a: Self::V, b: Self::V) -> [Self::P; 4];
    /// `a + b`, lane by lane.
    fn padd(self, a: Self::P, b: Self::P) -> Self::P;
    /// The two lanes of a pair.
    fn parr(self, a: Self::P) -> [Self::F; 2];
    /// `1 / s_0` and `1 / s_1`, each in every lane.
    fn inv_bcast(self, s: Self::P) -> (Self::V, Self::V);
    /// The transpose of four rows of four lanes.
    fn transpose(self, rows: [Self::V; 4]) -> [Self::V; 4];
    /// The lanes, whole numbers in `[0, 2³¹)`, as integers (one
    /// conversion for the four).
    fn whole(self, a: Self::V) -> [u32; 4];
}

/// Four `f64` lanes in an AVX register, on the token that proves AVX2.
#[derive(Clone, Copy)]
pub(crate) struct F64x4(pub(crate) V3);

impl Lanes for F64x4 {
    type F = f64;
    type V = __m256d;
    #[inline(always)]
    fn token(self) -> V3 {
        self.0
    }
    #[inline(always)]
    fn sp(self, x: f64) -> __m256d {
        self.0.avx._mm256_set1_pd(x)
    }
    #[inline(always)]
    fn v(self, a: [f64; 4]) -> __m256d {
        self.0.avx._mm256_setr_pd(a[0], a[1], a[2], a[3])
    }
    #[inline(always)]
    fn arr(self, a: __m256d) -> [f64; 4] {
        pulp::bytemuck::cast(a)
    }
    #[inline(always)]
    fn add(self, a: __m256d, b: __m256d) -> __m256d {
        self.0.avx._mm256_add_pd(a, b)
    }
    #[inline(always)]
    fn sub(self, a: __m256d, b: __m256d) -> __m256d {
        self.0.avx._mm256_sub_pd(a, b)
    }
    #[inline(always)]
    fn mul(self, a: __m256d, b: __m256d) -> __m256d {
        self.0.avx._mm256_mul_pd(a, b)
    }
    #[inline(always)]
    fn div(self, a: __m256d, b: __m256d) -> __m256d {
        self.0.avx._mm256_div_pd(a, b)
    }
    #[inline(always)]
    fn abs(self, a: __m256d) -> __m256d {
        self.0.avx._mm256_andnot_pd(self.sp(-0.0), a)
    }
    #[inline(always)]
    fn neg(self, a: __m256d) -> __m256d {
        self.0.avx._mm256_xor_pd(self.sp(-0.0), a)
    }
    #[inline(always)]
    fn lt(self, a: __m256d, b: __m256d) -> __m256d {
        self.0.avx._mm256_cmp_pd::<_CMP_LT_OQ>(a, b)
    }
    #[inline(always)]
    fn le(self, a: __m256d, b: __m256d) -> __m256d {
        self.0.avx._mm256_cmp_pd::<_CMP_LE_OQ>(a, b)
    }
    #[inline(always)]
    fn gt(self, a: __m256d, b: __m256d) -> __m256d {
        self.0.avx._mm256_cmp_pd::<_CMP_GT_OQ>(a, b)
    }
    #[inline(always)]
    fn ge(self, a: __m256d, b: __m256d) -> __m256d {
        self.0.avx._mm256_cmp_pd::<_CMP_GE_OQ>(a, b)
    }
    #[inline(always)]
    fn not_le(self, a: __m256d, b: __m256d) -> __m256d {
        self.0.avx._mm256_cmp_pd::<_CMP_NLE_UQ>(a, b)
    }
    #[inline(always)]
    fn and(self, a: __m256d, b: __m256d) -> __m256d {
        self.0.avx._mm256_and_pd(a, b)
    }
    #[inline(always)]
    fn or(self, a: __m256d, b: __m256d) -> __m256d {
        self.0.avx._mm256_or_pd(a, b)
    }
    #[inline(always)]
    fn and_not(self, a: __m256d, b: __m256d) -> __m256d {
        self.0.avx._mm256_andnot_pd(a, b)
    }
    #[inline(always)]
    fn ones(self) -> __m256d {
        self.sp(f64::from_bits(u64::MAX))
    }
    #[inline(always)]
    fn sel(self, m: __m256d, a: __m256d, b: __m256d) -> __m256d {
        self.0.avx._mm256_blendv_pd(b, a, m)
    }
    #[inline(always)]
    fn bits(self, m: __m256d) -> u32 {
        self.0.avx._mm256_movemask_pd(m) as u32
    }
    #[inline(always)]
    fn first_pairs(self, a: __m256d) -> __m256d {
        self.0.avx2._mm256_permute4x64_pd::<0b01_01_00_00>(a)
    }
    #[inline(always)]
    fn last_twice(self, a: __m256d) -> __m256d {
        self.0.avx2._mm256_permute4x64_pd::<0b11_10_11_10>(a)
    }
    type P = __m128d;
    #[inline(always)]
    fn lane(self, a: __m256d, k: usize) -> __m256d {
        let avx2 = self.0.avx2;
        match k {
            0 => avx2._mm256_permute4x64_pd::<0b00_00_00_00>(a),
            1 => avx2._mm256_permute4x64_pd::<0b01_01_01_01>(a),
            2 => avx2._mm256_permute4x64_pd::<0b10_10_10_10>(a),
            _ => avx2._mm256_permute4x64_pd::<0b11_11_11_11>(a),
        }
    }
    #[inline(always)]
    fn pairs(self, a: __m256d, b: __m256d) -> [__m128d; 4] {
        let avx = self.0.avx;
        // [a0, b0, a2, b2] and [a1, b1, a3, b3].
        let (even, odd) = (avx._mm256_unpacklo_pd(a, b), avx._mm256_unpackhi_pd(a, b));
        [
            avx._mm256_castpd256_pd128(even),
            avx._mm256_castpd256_pd128(odd),
            avx._mm256_extractf128_pd::<1>(even),
            avx._mm256_extractf128_pd::<1>(odd),
        ]
    }
    #[inline(always)]
    fn padd(self, a: __m128d, b: __m128d) -> __m128d {
        self.0.sse2._mm_add_pd(a, b)
    }
    #[inline(always)]
    fn parr(self, a: __m128d) -> [f64; 2] {
        pulp::bytemuck::cast(a)
    }
    #[inline(always)]
    fn inv_bcast(self, s: __m128d) -> (__m256d, __m256d) {
        let (sse2, avx2) = (self.0.sse2, self.0.avx2);
        let inv = sse2._mm_div_pd(sse2._mm_set1_pd(1.0), s);
        let hi = sse2._mm_unpackhi_pd(inv, inv);
        (
            avx2._mm256_broadcastsd_pd(inv),
            avx2._mm256_broadcastsd_pd(hi),
        )
    }
    #[inline(always)]
    fn whole(self, a: __m256d) -> [u32; 4] {
        pulp::bytemuck::cast(self.0.avx._mm256_cvttpd_epi32(a))
    }
    #[inline(always)]
    fn transpose(self, [r0, r1, r2, r3]: [__m256d; 4]) -> [__m256d; 4] {
        let avx = self.0.avx;
        let (t0, t1) = (
            avx._mm256_unpacklo_pd(r0, r1),
            avx._mm256_unpackhi_pd(r0, r1),
        );
        let (t2, t3) = (
            avx._mm256_unpacklo_pd(r2, r3),
            avx._mm256_unpackhi_pd(r2, r3),
        );
        [
            avx._mm256_permute2f128_pd::<0x20>(t0, t2),
            avx._mm256_permute2f128_pd::<0x20>(t1, t3),
            avx._mm256_permute2f128_pd::<0x31>(t0, t2),
            avx._mm256_permute2f128_pd::<0x31>(t1, t3),
        ]
    }
}

/// Four `f32` lanes in an SSE register (VEX-encoded in the AVX2 code).
#[derive(Clone, Copy)]
pub(crate) struct F32x4(pub(crate) V3);

impl Lanes for F32x4 {
    type F = f32;
    type V = __m128;
    #[inline(always)]
    fn token(self) -> V3 {
        self.0
    }
    #[inline(always)]
    fn sp(self, x: f32) -> __m128 {
        self.0.sse._mm_set1_ps(x)
    }
    #[inline(always)]
    fn v(self, a: [f32; 4]) -> __m128 {
        self.0.sse._mm_setr_ps(a[0], a[1], a[2], a[3])
    }
    #[inline(always)]
    fn arr(self, a: __m128) -> [f32; 4] {
        pulp::bytemuck::cast(a)
    }
    #[inline(always)]
    fn add(self, a: __m128, b: __m128) -> __m128 {
        self.0.sse._mm_add_ps(a, b)
    }
    #[inline(always)]
    fn sub(self, a: __m128, b: __m128) -> __m128 {
        self.0.sse._mm_sub_ps(a, b)
    }
    #[inline(always)]
    fn mul(self, a: __m128, b: __m128) -> __m128 {
        self.0.sse._mm_mul_ps(a, b)
    }
    #[inline(always)]
    fn div(self, a: __m128, b: __m128) -> __m128 {
        self.0.sse._mm_div_ps(a, b)
    }
    #[inline(always)]
    fn abs(self, a: __m128) -> __m128 {
        self.0.sse._mm_andnot_ps(self.sp(-0.0), a)
    }
    #[inline(always)]
    fn neg(self, a: __m128) -> __m128 {
        self.0.sse._mm_xor_ps(self.sp(-0.0), a)
    }
    #[inline(always)]
    fn lt(self, a: __m128, b: __m128) -> __m128 {
        self.0.sse._mm_cmplt_ps(a, b)
    }
    #[inline(always)]
    fn le(self, a: __m128, b: __m128) -> __m128 {
        self.0.sse._mm_cmple_ps(a, b)
    }
    #[inline(always)]
    fn gt(self, a: __m128, b: __m128) -> __m128 {
        self.0.sse._mm_cmpgt_ps(a, b)
    }
    #[inline(always)]
    fn ge(self, a: __m128, b: __m128) -> __m128 {
        self.0.sse._mm_cmpge_ps(a, b)
    }
    #[inline(always)]
    fn not_le(self, a: __m128, b: __m128) -> __m128 {
        self.0.sse._mm_cmpnle_ps(a, b)
    }
    #[inline(always)]
    fn and(self, a: __m128, b: __m128) -> __m128 {
        self.0.sse._mm_and_ps(a, b)
    }
    #[inline(always)]
    fn or(self, a: __m128, b: __m128) -> __m128 {
        self.0.sse._mm_or_ps(a, b)
    }
    #[inline(always)]
    fn and_not(self, a: __m128, b: __m128) -> __m128 {
        self.0.sse._mm_andnot_ps(a, b)
    }
    #[inline(always)]
    fn ones(self) -> __m128 {
        self.sp(f32::from_bits(u32::MAX))
    }
    #[inline(always)]
    fn sel(self, m: __m128, a: __m128, b: __m128) -> __m128 {
        self.0.sse4_1._mm_blendv_ps(b, a, m)
    }
    #[inline(always)]
    fn bits(self, m: __m128) -> u32 {
        self.0.sse._mm_movemask_ps(m) as u32
    }
    #[inline(always)]
    fn first_pairs(self, a: __m128) -> __m128 {
        self.0.sse._mm_unpacklo_ps(a, a)
    }
    #[inline(always)]
    fn last_twice(self, a: __m128) -> __m128 {
        self.0.sse._mm_movehl_ps(a, a)
    }
    type P = __m128;
    #[inline(always)]
    fn lane(self, a: __m128, k: usize) -> __m128 {
        let sse = self.0.sse;
        match k {
            0 => sse._mm_shuffle_ps::<0b00_00_00_00>(a, a),
            1 => sse._mm_shuffle_ps::<0b01_01_01_01>(a, a),
            2 => sse._mm_shuffle_ps::<0b10_10_10_10>(a, a),
            _ => sse._mm_shuffle_ps::<0b11_11_11_11>(a, a),
        }
    }
    #[inline(always)]
    fn pairs(self, a: __m128, b: __m128) -> [__m128; 4] {
        let sse = self.0.sse;
        // [a0, b0, a1, b1] and [a2, b2, a3, b3]; lanes 2 and 3 of a pair
        // are not used.
        let (lo, hi) = (sse._mm_unpacklo_ps(a, b), sse._mm_unpackhi_ps(a, b));
        [lo, sse._mm_movehl_ps(lo, lo), hi, sse._mm_movehl_ps(hi, hi)]
    }
    #[inline(always)]
    fn padd(self, a: __m128, b: __m128) -> __m128 {
        self.0.sse._mm_add_ps(a, b)
    }
    #[inline(always)]
    fn parr(self, a: __m128) -> [f32; 2] {
        let a = self.arr(a);
        [a[0], a[1]]
    }
    #[inline(always)]
    fn inv_bcast(self, s: __m128) -> (__m128, __m128) {
        let sse = self.0.sse;
        // Lanes 2 and 3 are not sums: their quotients are not used.
        let inv = sse._mm_div_ps(self.sp(1.0), s);
        (
            sse._mm_shuffle_ps::<0b00_00_00_00>(inv, inv),
            sse._mm_shuffle_ps::<0b01_01_01_01>(inv, inv),
        )
    }
    #[inline(always)]
    fn whole(self, a: __m128) -> [u32; 4] {
        pulp::bytemuck::cast(self.0.sse2._mm_cvttps_epi32(a))
    }
    #[inline(always)]
    fn transpose(self, [r0, r1, r2, r3]: [__m128; 4]) -> [__m128; 4] {
        let sse = self.0.sse;
        let (t0, t1) = (sse._mm_unpacklo_ps(r0, r1), sse._mm_unpacklo_ps(r2, r3));
        let (t2, t3) = (sse._mm_unpackhi_ps(r0, r1), sse._mm_unpackhi_ps(r2, r3));
        [
            sse._mm_movelh_ps(t0, t1),
            sse._mm_movehl_ps(t1, t0),
            sse._mm_movelh_ps(t2, t3),
            sse._mm_movehl_ps(t3, t2),
        ]
    }
}

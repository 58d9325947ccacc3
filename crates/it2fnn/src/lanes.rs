//! The learning step of a 2 × 2 network in packed registers, where the
//! CPU has AVX2: the four MFs side by side in one register (lower and
//! upper ramps in two), the four rules in another, every operation on the
//! four at once and every branch a select. Four `f64` lanes fill an AVX
//! register, four `f32` lanes an SSE one.
//!
//! The same bits, counts and refusals as the scalar step
//! ([`learning`](crate::learning)), which stays the definition: each
//! packed operation is the scalar one lane by lane, every sum is taken in
//! the scalar step's order, and a step the scalar code would refuse (an
//! overflow of `τ`, `f` or `q`) is handed back to it untouched, so that it
//! reports the error. The tests below compare the two bit for bit.
//!
//! AVX2 is found at run time (`pulp`, whose token proves it and whose
//! `unsafe` stays in that crate): the crate's own build needs no
//! `-C target-cpu`.

use core::arch::x86_64::{
    __m128, __m256d, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_LE_OQ, _CMP_LT_OQ, _CMP_NLE_UQ,
};
use num_traits::{Float, One, Zero};
use pulp::x86::V3;

use crate::config::Config;
use crate::learning::{CBounds, GuardStats};
use crate::membership::TrapezoidIt2;
use crate::network::Params;
use crate::real::{Real, clamp_counted, clamp_finite};

/// Four lanes of a float, and the lane-wise operations on them: a value
/// of four lanes (`V`), and a comparison's result in the same type, every
/// bit of a lane set where it holds.
trait Lanes: Copy {
    /// The float of a lane.
    type F: Real;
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
    /// How many lanes of a mask are set.
    #[inline(always)]
    fn count(self, m: Self::V) -> u32 {
        self.bits(m).count_ones()
    }
    /// Lanes `[a0, a0, a1, a1]`.
    fn first_pairs(self, a: Self::V) -> Self::V;
    /// Lanes `[a2, a3, a2, a3]`.
    fn last_twice(self, a: Self::V) -> Self::V;
    /// The sums of `a`'s and of `b`'s four lanes, `[Σ a, Σ b]`, each in
    /// lane order, the two taken together. The scalar sums start from
    /// `+0`, which changes a sum only where every term is `−0` (to `+0`):
    /// the same bits where no term is `−0` (strengths, their squares),
    /// and for any terms once `+0` is added to the result.
    fn sum2(self, a: Self::V, b: Self::V) -> [Self::F; 2];
    /// `1 / Σ a` and `1 / Σ b` ([`sum2`](Self::sum2)), each in every lane.
    fn inv_sums(self, a: Self::V, b: Self::V) -> (Self::V, Self::V);
    /// The transpose of four rows of four lanes.
    fn transpose(self, rows: [Self::V; 4]) -> [Self::V; 4];
}

/// Four `f64` lanes in an AVX register, on the token that proves AVX2.
#[derive(Clone, Copy)]
struct F64x4(V3);

impl Lanes for F64x4 {
    type F = f64;
    type V = __m256d;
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
    #[inline(always)]
    fn sum2(self, a: __m256d, b: __m256d) -> [f64; 2] {
        pulp::bytemuck::cast(self.sum2_v(a, b))
    }
    #[inline(always)]
    fn inv_sums(self, a: __m256d, b: __m256d) -> (__m256d, __m256d) {
        let (sse2, avx2) = (self.0.sse2, self.0.avx2);
        let inv = sse2._mm_div_pd(sse2._mm_set1_pd(1.0), self.sum2_v(a, b));
        let hi = sse2._mm_unpackhi_pd(inv, inv);
        (
            avx2._mm256_broadcastsd_pd(inv),
            avx2._mm256_broadcastsd_pd(hi),
        )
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

impl F64x4 {
    /// [`sum2`](Lanes::sum2) in the two lanes of an SSE register.
    #[inline(always)]
    fn sum2_v(self, a: __m256d, b: __m256d) -> core::arch::x86_64::__m128d {
        let (avx, sse2) = (self.0.avx, self.0.sse2);
        // [a0, b0, a2, b2] and [a1, b1, a3, b3].
        let (even, odd) = (avx._mm256_unpacklo_pd(a, b), avx._mm256_unpackhi_pd(a, b));
        let s = avx._mm256_castpd256_pd128(even);
        let s = sse2._mm_add_pd(s, avx._mm256_castpd256_pd128(odd));
        let s = sse2._mm_add_pd(s, avx._mm256_extractf128_pd::<1>(even));
        sse2._mm_add_pd(s, avx._mm256_extractf128_pd::<1>(odd))
    }
}

/// Four `f32` lanes in an SSE register (VEX-encoded in the AVX2 code).
#[derive(Clone, Copy)]
struct F32x4(V3);

impl Lanes for F32x4 {
    type F = f32;
    type V = __m128;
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
    #[inline(always)]
    fn sum2(self, a: __m128, b: __m128) -> [f32; 2] {
        let s = self.arr(self.sum2_v(a, b));
        [s[0], s[1]]
    }
    #[inline(always)]
    fn inv_sums(self, a: __m128, b: __m128) -> (__m128, __m128) {
        let sse = self.0.sse;
        // Lanes 2 and 3 are not sums: their quotients are not used.
        let inv = sse._mm_div_ps(self.sp(1.0), self.sum2_v(a, b));
        (
            sse._mm_shuffle_ps::<0b00_00_00_00>(inv, inv),
            sse._mm_shuffle_ps::<0b01_01_01_01>(inv, inv),
        )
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

impl F32x4 {
    /// [`sum2`](Lanes::sum2) in lanes 0 and 1.
    #[inline(always)]
    fn sum2_v(self, a: __m128, b: __m128) -> __m128 {
        let sse = self.0.sse;
        // [a0, b0, a1, b1] and [a2, b2, a3, b3].
        let (lo, hi) = (sse._mm_unpacklo_ps(a, b), sse._mm_unpackhi_ps(a, b));
        let s = sse._mm_add_ps(lo, sse._mm_movehl_ps(lo, lo));
        let s = sse._mm_add_ps(s, hi);
        sse._mm_add_ps(s, sse._mm_movehl_ps(hi, hi))
    }
}

/// The four MFs `[e 1, e 2, ė 1, ė 2]` of `p` as `[c, c̄, α, ᾱ]`, each one
/// value of four lanes (an MF's fields are four lanes in memory).
#[inline(always)]
fn load_mfs<L: Lanes>(x: L, p: &Params<L::F, 2, 2>) -> [L::V; 4] {
    let row = |m: &TrapezoidIt2<L::F>| x.v([m.c_lower, m.c_upper, m.alpha_lower, m.alpha_upper]);
    x.transpose([
        row(&p.mf_e[0]),
        row(&p.mf_e[1]),
        row(&p.mf_de[0]),
        row(&p.mf_de[1]),
    ])
}

/// [`load_mfs`] the other way.
#[inline(always)]
fn store_mfs<L: Lanes>(x: L, p: &mut Params<L::F, 2, 2>, fields: [L::V; 4]) {
    let rows = x.transpose(fields);
    for (m, row) in p.mf_e.iter_mut().chain(p.mf_de.iter_mut()).zip(rows) {
        let [c_lower, c_upper, alpha_lower, alpha_upper] = x.arr(row);
        *m = TrapezoidIt2 {
            c_lower,
            c_upper,
            alpha_lower,
            alpha_upper,
        };
    }
}

/// The ramps `μ = clamp(N / 2c, 0, 1)` and their base points' rates (Eqs.
/// 35–38) of `ramp_and_rate`, lane by lane, with the lanes whose
/// numerator is a breakpoint (`|N| ≤ tol c`).
#[inline(always)]
fn ramps<L: Lanes>(x: L, num: L::V, c: L::V, b: L::F, tol: L::F) -> (L::V, L::V, L::V) {
    let zero = x.sp(L::F::zero());
    let two_c = x.add(c, c);
    // The regions of `ramp_in`: on the ramp for 0 < N < 2c, below it for
    // N ≤ 0, above it otherwise (a NaN included).
    let on = x.and(x.gt(num, zero), x.lt(num, two_c));
    let below = x.le(num, zero);
    let mu = x.sel(on, x.div(num, two_c), x.sel(below, zero, x.sp(L::F::one())));
    let rate_above = x.div(x.mul(x.mul(x.sp(-(b + b)), c), c), num);
    let rate = x.sel(on, x.mul(x.sp(-b), c), x.sel(below, zero, rate_above));
    let bp = x.le(x.abs(num), x.mul(x.sp(tol), c));
    (mu, rate, bp)
}

/// `clamp(a, 0, ρ c)` lane by lane (the scalar `project_alpha`), and the
/// lanes where it acted.
#[inline(always)]
fn project_alpha<L: Lanes>(x: L, a: L::V, c: L::V, rho: L::F) -> (L::V, L::V) {
    let zero = x.sp(L::F::zero());
    let top = x.mul(x.sp(rho), c);
    let ge = x.ge(a, zero);
    let inside = x.and(ge, x.le(a, top));
    (
        x.sel(inside, a, x.sel(ge, top, zero)),
        x.and_not(inside, x.ones()),
    )
}

/// The inputs of one learning step besides the network: `[e, ė, ë]`, the
/// feedback `τ_fb` and the period `dt`.
#[derive(Clone, Copy)]
struct StepInput<F> {
    x: [F; 3],
    tau_fb: F,
    dt: F,
    type2: bool,
}

/// The learning step of [`Slit2fnn::step`](crate::Slit2fnn::step) for a
/// 2 × 2 network from `p`, as the scalar `learning_step` and `learn`
/// do it. Returns `τ_NN`, or `None`, having touched nothing, for a step
/// the scalar code refuses.
///
/// The MF lanes are `[e 1, e 2, ė 1, ė 2]`, the rule lanes `[(1, 1), (1,
/// 2), (2, 1), (2, 2)]` (the order of `f`).
#[inline(always)]
fn step<L: Lanes>(
    x: L,
    p: &mut Params<L::F, 2, 2>,
    stats: &mut GuardStats,
    cfg: &Config<L::F>,
    bounds: &CBounds<L::F, 2, 2>,
    input: StepInput<L::F>,
) -> Option<L::F> {
    let (zero, one) = (L::F::zero(), L::F::one());
    let StepInput {
        x: [e, de, dde],
        tau_fb,
        dt,
        type2,
    } = input;
    let b = crate::learning::beta_sgn(cfg, tau_fb);
    let g = &cfg.guards;
    let [cl, cu, al, au] = load_mfs(x, p);
    // N = c − α + s x and N̄ = c̄ + ᾱ + s x, s the MF's sign (s x is −x
    // or x to the bit).
    let sx = x.v([-e, e, -de, de]);
    let (mu_l, rate_l, bp_l) = ramps(x, x.add(x.sub(cl, al), sx), cl, b, g.breakpoint_tol);
    let (mu_u, rate_u, bp_u) = ramps(x, x.add(x.add(cu, au), sx), cu, b, g.breakpoint_tol);
    // Layer 3 (Eqs. 19, 20), e's MF times ė's.
    let rules = |mu: L::V| x.mul(x.first_pairs(mu), x.last_twice(mu));
    let (w_l, w_u) = (rules(mu_l), rules(mu_u));
    // Eqs. (26), (27), one division for both sums.
    let (inv_l, inv_u) = x.inv_sums(w_l, w_u);
    let (w_l, w_u) = (x.mul(w_l, inv_l), x.mul(w_u, inv_u));
    // Eqs. (31)–(38) and their guards, computed before the consequents'
    // longer chain of dependent operations (so that they overlap it) and
    // stored after its checks.
    let sdt = x.sp(dt);
    let cl_new = x.add(cl, x.mul(sdt, rate_l));
    let cu_new = x.add(cu, x.mul(sdt, rate_u));
    let (al_new, au_new) = if type2 {
        // α̇ = ċ + s ẋ, ᾱ̇ = −c̄̇ − s ẋ: they keep each numerator constant.
        let sxd = x.v([-de, de, -dde, dde]);
        let da_l = x.add(rate_l, sxd);
        let da_u = x.sub(x.neg(rate_u), sxd);
        (x.add(al, x.mul(sdt, da_l)), x.add(au, x.mul(sdt, da_u)))
    } else {
        (al, au)
    };
    // `clamp_moved`: only the bound the base points move towards.
    let [[lo0, hi0], [lo1, hi1]] = bounds.e;
    let [[lo2, hi2], [lo3, hi3]] = bounds.de;
    let down = b >= zero;
    let (keep_l, keep_u, bound) = if down {
        let lo = x.v([lo0, lo1, lo2, lo3]);
        (x.ge(cl_new, lo), x.ge(cu_new, lo), lo)
    } else {
        let hi = x.v([hi0, hi1, hi2, hi3]);
        (x.le(cl_new, hi), x.le(cu_new, hi), hi)
    };
    let cl_new = x.sel(keep_l, cl_new, bound);
    let cu_new = x.sel(keep_u, cu_new, bound);
    let rho = g.alpha_max_ratio;
    let (al_new, pa_l) = project_alpha(x, al_new, cl_new, rho);
    let (au_new, pa_u) = project_alpha(x, au_new, cu_new, rho);
    // The FOU `|c̄ − c| ≤ α + ᾱ`, repaired where it fails.
    let gap = x.abs(x.sub(cu_new, cl_new));
    let invalid = x.not_le(gap, x.add(al_new, au_new));
    let (mut cl_new, mut cu_new, mut al_new, mut au_new) = (cl_new, cu_new, al_new, au_new);
    // The counts, on the rare steps where some guard acted.
    let kept = x.and(keep_l, keep_u);
    let acted = x.or(x.or(x.or(bp_l, bp_u), x.or(pa_l, pa_u)), invalid);
    let mut n = [0u32; 4];
    if x.bits(acted) != 0 || x.bits(kept) != 0b1111 {
        n[0] = x.count(bp_l) + x.count(bp_u);
        n[1] = 8 - x.count(keep_l) - x.count(keep_u);
        n[2] = x.count(pa_l) + x.count(pa_u);
        if x.bits(invalid) != 0 {
            n[3] = x.count(invalid);
            let mean = x.div(x.add(cl_new, cu_new), x.sp(L::F::lit(2.0)));
            let (al2, pa2_l) = project_alpha(x, al_new, mean, rho);
            let (au2, pa2_u) = project_alpha(x, au_new, mean, rho);
            n[2] += x.count(x.and(invalid, pa2_l)) + x.count(x.and(invalid, pa2_u));
            cl_new = x.sel(invalid, mean, cl_new);
            cu_new = x.sel(invalid, mean, cu_new);
            al_new = x.sel(invalid, al2, al_new);
            au_new = x.sel(invalid, au2, au_new);
        }
    }

    // Eqs. (24), (25), (28).
    let f = x.v([p.f[0][0], p.f[0][1], p.f[1][0], p.f[1][1]]);
    let q = p.q;
    let one_q = one - q;
    let [y_l, y_r] = x.sum2(x.mul(w_l, f), x.mul(w_u, f)).map(|y| y + zero);
    let tau_nn = q * y_l + one_q * y_r;
    if !(tau_fb - tau_nn).is_finite() {
        return None;
    }

    // Eq. (39): ḟ = −β sgn w / D_f, w = q W̃ + (1 − q) W̃̄.
    let w = x.add(x.mul(x.sp(q), w_l), x.mul(x.sp(one_q), w_u));
    // D_f = Σ w², and S = Σ f (W̃ − W̃̄) of Eq. (40).
    let [d_f, big_s] = x.sum2(x.mul(w, w), x.mul(f, x.sub(w_l, w_u)));
    let big_s = big_s + zero;
    let gain = dt * b / d_f;
    let f_new = x.sub(f, x.mul(x.sp(gain), w));
    let f_max = g.f_max;
    let mut f_bounded = 0u32;
    let f_new = if x.bits(x.not_le(x.abs(f_new), x.sp(f_max))) != 0 {
        let f_new = x.arr(f_new);
        if f_new.iter().any(|v| !v.is_finite()) {
            return None;
        }
        x.v(f_new.map(|v| clamp_counted(v, -f_max, f_max, &mut f_bounded)))
    } else {
        f_new
    };
    // Eq. (40), regularized, clamped to [0, 1].
    let (mut q_new, mut q_clamped, mut q_regularized) = (q, 0u32, 0u32);
    if type2 {
        let eps = g.q_epsilon;
        let q_next = q - dt * b * big_s / (big_s * big_s + eps * eps);
        q_new = clamp_finite(q_next, zero, one, &mut q_clamped)?;
        q_regularized = u32::from(big_s.abs() < eps);
    }

    store_mfs(x, p, [cl_new, cu_new, al_new, au_new]);
    let f = x.arr(f_new);
    p.f = [[f[0], f[1]], [f[2], f[3]]];
    p.q = q_new;
    let add = |a: &mut u64, b: u32| {
        if b != 0 {
            crate::learning::add_count(a, b);
        }
    };
    add(&mut stats.f_bounded, f_bounded);
    add(&mut stats.breakpoint, n[0]);
    add(&mut stats.c_bounded, n[1]);
    add(&mut stats.alpha_projected, n[2]);
    add(&mut stats.fou_repaired, n[3]);
    add(&mut stats.q_clamped, q_clamped);
    add(&mut stats.q_regularized, q_regularized);
    Some(tau_nn)
}

/// [`step`] where the network is 2 × 2 (`f64` or `f32`) and the CPU has
/// AVX2, `None` (and nothing touched) otherwise or where the scalar step
/// must run.
#[inline(always)]
pub(crate) fn try_step<F: Real, const I: usize, const J: usize>(
    p: &mut Params<F, I, J>,
    stats: &mut GuardStats,
    cfg: &Config<F>,
    bounds: &CBounds<F, I, J>,
    [e, de, dde, tau_fb, dt]: [F; 5],
    type2: bool,
) -> Option<F> {
    use core::any::Any;
    // Comparisons of types, decided at compile time, and first: other
    // sizes must not pay for looking up AVX2 (18 instructions a 3 x 3 step).
    let p = (p as &mut dyn Any).downcast_mut::<Params<F, 2, 2>>()?;
    let bounds = (bounds as &dyn Any).downcast_ref::<CBounds<F, 2, 2>>()?;
    // Found once: `V3::try_new` tests a dozen features.
    static V3_TOKEN: std::sync::OnceLock<Option<V3>> = std::sync::OnceLock::new();
    let v3 = (*V3_TOKEN.get_or_init(V3::try_new))?;
    let input = StepInput {
        x: [e, de, dde],
        tau_fb,
        dt,
        type2,
    };
    let (p, cfg, input) = (p as &mut dyn Any, cfg as &dyn Any, &input as &dyn Any);
    if let (Some(p), Some(cfg), Some(&input)) = (
        p.downcast_mut::<Params<f64, 2, 2>>(),
        cfg.downcast_ref::<Config<f64>>(),
        input.downcast_ref::<StepInput<f64>>(),
    ) {
        let bounds = (bounds as &dyn Any).downcast_ref::<CBounds<f64, 2, 2>>()?;
        let tau_nn = v3.vectorize(move || step(F64x4(v3), p, stats, cfg, bounds, input))?;
        return (&tau_nn as &dyn Any).downcast_ref::<F>().copied();
    }
    let p = p.downcast_mut::<Params<f32, 2, 2>>()?;
    let cfg = cfg.downcast_ref::<Config<f32>>()?;
    let input = *input.downcast_ref::<StepInput<f32>>()?;
    let bounds = (bounds as &dyn Any).downcast_ref::<CBounds<f32, 2, 2>>()?;
    let tau_nn = v3.vectorize(move || step(F32x4(v3), p, stats, cfg, bounds, input))?;
    (&tau_nn as &dyn Any).downcast_ref::<F>().copied()
}

#[cfg(test)]
mod tests {
    use crate::{Config, GuardStats, Guards, Kind, Params, Real, Slit2fnn, Snapshot, TrapezoidIt2};

    /// splitmix64: a small, fixed sequence of random numbers.
    struct Rng(u64);
    impl Rng {
        fn u(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.u()
        }
        /// Log-uniform in `[lo, hi]`, `lo > 0`.
        fn log(&mut self, lo: f64, hi: f64) -> f64 {
            (lo.ln() + (hi.ln() - lo.ln()) * self.u()).exp()
        }
        fn signed(&mut self, lo: f64, hi: f64) -> f64 {
            let v = self.log(lo, hi);
            if self.u() < 0.5 { -v } else { v }
        }
        fn one_in(&mut self, n: u32) -> bool {
            self.u() * f64::from(n) < 1.0
        }
    }

    /// `x` as an `f64`.
    fn wide<F: Real>(x: F) -> f64 {
        Real::to_f64(x)
    }

    /// The largest finite value of `F`.
    fn big<F: Real>() -> f64 {
        wide(F::max_value())
    }

    fn config<F: Real>(r: &mut Rng) -> Config<F> {
        let l = F::lit;
        // Now and then a rate so large that an update overflows.
        let beta = if r.one_in(10) {
            r.log(big::<F>() * 1e-2, big::<F>() * 0.99)
        } else {
            r.log(1e-3, 1e3)
        };
        let (delta, c0_e, c0_de) = (r.log(1e-3, 10.0), r.log(1e-3, 1.0), r.log(1e-2, 10.0));
        let (f0, q0) = (r.range(-10.0, 10.0), r.u());
        let guards = Guards {
            q_epsilon: l(r.log(1e-3, 1.0)),
            alpha_max_ratio: l(r.range(0.05, 0.99)),
            c_min_ratio: l(r.range(0.3, 1.0)),
            c_max_ratio: l(r.range(1.0, 3.0)),
            breakpoint_tol: l(if r.one_in(3) { 0.0 } else { r.range(0.0, 0.5) }),
            // Now and then consequents so large that τ overflows.
            f_max: l(if r.one_in(10) {
                big::<F>() * 0.99
            } else {
                r.log(1e-2, 100.0)
            }),
        };
        Config {
            beta: l(beta),
            delta: l(delta),
            c0_e: l(c0_e),
            c0_de: l(c0_de),
            f0: l(f0),
            q0: l(q0),
            alpha0_ratio: l(r.range(0.0, wide(guards.alpha_max_ratio))),
            guards,
            ..Config::default()
        }
    }

    /// A network of `cfg` away from its initial one (valid but for
    /// rounding, which `set_params` finds).
    fn params<F: Real>(r: &mut Rng, cfg: &Config<F>, kind: Kind) -> Params<F, 2, 2> {
        let rho = wide(cfg.guards.alpha_max_ratio);
        let l = F::lit;
        let mf = |r: &mut Rng, input: u8, k: usize| loop {
            let [lo, hi] = cfg.c_bounds(input, k).map(wide);
            let c_lower = r.range(lo, hi);
            let c_upper = if kind == Kind::Type1 || r.one_in(3) {
                c_lower
            } else {
                r.range(lo, hi)
            };
            let m = if kind == Kind::Type1 {
                TrapezoidIt2::symmetric(l(c_lower), F::zero())
            } else {
                TrapezoidIt2 {
                    c_lower: l(c_lower),
                    c_upper: l(c_upper),
                    alpha_lower: l(r.range(0.0, rho * c_lower)),
                    alpha_upper: l(r.range(0.0, rho * c_upper)),
                }
            };
            if m.fou_valid() {
                break m;
            }
        };
        let f_top = wide(cfg.guards.f_max).min(big::<F>() * 0.6);
        Params {
            mf_e: [mf(r, 1, 0), mf(r, 1, 1)],
            mf_de: [mf(r, 2, 0), mf(r, 2, 1)],
            f: [[0.0; 2]; 2].map(|row| row.map(|_: f64| l(r.range(-1.5, 1.5) * f_top))),
            q: l(if r.one_in(4) {
                f64::from(u8::from(r.one_in(2)))
            } else {
                r.u()
            }),
        }
    }

    /// Every learned value's bits, and the counters.
    fn bits<F: Real>(s: &Snapshot<F, 2, 2>) -> (Vec<u64>, GuardStats) {
        let p = &s.params;
        let b = |x: F| wide(x).to_bits();
        let mut v: Vec<u64> = p
            .mf_e
            .iter()
            .chain(&p.mf_de)
            .flat_map(|m| [m.c_lower, m.c_upper, m.alpha_lower, m.alpha_upper].map(b))
            .collect();
        v.extend(p.f.iter().flatten().map(|&f| b(f)));
        v.push(b(p.q));
        (v, s.stats)
    }

    /// The packed step against the scalar one, bit for bit, over random
    /// configurations, networks and inputs from 1e-6 to far beyond their
    /// MFs (and to overflow), with every guard and refusal made to act.
    fn packed_is_scalar<F: Real>() {
        if !std::is_x86_feature_detected!("avx2") {
            eprintln!("no AVX2 here: the packed step never runs");
            return;
        }
        let l = F::lit;
        let mut r = Rng(14);
        let (mut total, mut refused, mut steps) = (GuardStats::default(), 0u32, 0u32);
        let mut fields = std::collections::BTreeSet::new();
        for _case in 0..3000 {
            let cfg = config::<F>(&mut r);
            assert!(cfg.validate().is_ok(), "{cfg:?}");
            let kind = if r.one_in(5) {
                Kind::Type1
            } else {
                Kind::Type2
            };
            let p = params(&mut r, &cfg, kind);
            let mut a = if kind == Kind::Type1 {
                Slit2fnn::<F, 2, 2>::new_type1(cfg).unwrap()
            } else {
                Slit2fnn::<F, 2, 2>::new(cfg).unwrap()
            };
            if a.set_params(p).is_err() {
                continue;
            }
            let mut b = a.clone();
            let scale = [wide(cfg.c0_e), wide(cfg.c0_de)];
            for _ in 0..20 {
                let x = |r: &mut Rng| {
                    let s = scale[usize::from(r.one_in(2))];
                    l(if r.one_in(40) {
                        r.signed(big::<F>() * 1e-10, big::<F>() * 1e-8)
                    } else {
                        r.signed(1e-6 * s, 10.0 * s)
                    })
                };
                let (e, de) = (x(&mut r), x(&mut r));
                let prev = if r.one_in(4) { None } else { Some(x(&mut r)) };
                let tau_fb = l(if r.one_in(50) {
                    r.signed(big::<F>() * 0.95, big::<F>() * 0.999)
                } else {
                    r.signed(1e-6, 1e3)
                });
                let dt = l(if r.one_in(4) { 1.0 } else { r.log(1e-4, 1.0) });
                for c in [&mut a, &mut b] {
                    let mut s = c.snapshot();
                    s.prev_de = prev;
                    c.restore(&s).unwrap();
                }
                // Half the steps through `learning_step` (as `step_feedback`
                // does), half through `step_with_saturation` against PD and
                // the scalar learning step, with dt, inputs and saturation
                // now and then ones its checks refuse.
                let whole = r.one_in(2);
                let (ra, rb) = if whole {
                    let (e, dt) = match r.u() {
                        u if u < 0.02 => (e, l(0.0)),
                        u if u < 0.04 => (e, l(1.5)),
                        u if u < 0.06 => (e, F::nan()),
                        u if u < 0.08 => (F::infinity(), dt),
                        _ => (e, dt),
                    };
                    let sat = r.one_in(10);
                    let ra = a
                        .step_with_saturation(e, de, dt, sat)
                        .map(|o| [o.tau, o.tau_pd, o.tau_nn]);
                    let tau_pd = cfg.kp * e + cfg.kd * de;
                    let ok = tau_pd.is_finite() && dt > F::zero() && dt <= F::one();
                    let rb = if ok && !sat {
                        let rb = b.learning_step_scalar(e, de, tau_pd, dt);
                        if rb.is_ok() {
                            let mut s = b.snapshot();
                            s.prev_de = Some(de);
                            b.restore(&s).unwrap();
                        }
                        rb.map(|tau_nn| [tau_pd - tau_nn, tau_pd, tau_nn])
                    } else {
                        b.step_with_saturation(e, de, dt, sat)
                            .map(|o| [o.tau, o.tau_pd, o.tau_nn])
                    };
                    (ra, rb)
                } else {
                    let ra = a.learning_step(e, de, tau_fb, dt).map(|t| [t; 3]);
                    let rb = b.learning_step_scalar(e, de, tau_fb, dt).map(|t| [t; 3]);
                    (ra, rb)
                };
                let same = match (&ra, &rb) {
                    (Ok(x), Ok(y)) => x.map(|v| wide(v).to_bits()) == y.map(|v| wide(v).to_bits()),
                    (Err(x), Err(y)) => format!("{x:?}") == format!("{y:?}"),
                    _ => false,
                };
                let at = format!(
                    "whole {whole}, e {e:?}, de {de:?}, prev {prev:?}, tau_fb {tau_fb:?}, dt {dt:?}, {cfg:?}"
                );
                assert!(same, "{ra:?} vs {rb:?} at {at}");
                assert_eq!(bits(&a.snapshot()), bits(&b.snapshot()), "at {at}");
                if let Err(e) = rb {
                    refused += 1;
                    let what = format!("{e:?}");
                    fields.insert(
                        what.split_whitespace()
                            .take(5)
                            .collect::<Vec<_>>()
                            .join(" "),
                    );
                }
                steps += 1;
            }
            total += *b.stats();
        }
        // Every guard acted, and the scalar step refused steps of each kind.
        eprintln!("{steps} steps, {refused} refused ({fields:?}), {total:?}");
        assert!(steps > 50_000, "{steps} steps");
        assert!(total.saturation_frozen > 0, "no saturated step");
        let GuardStats {
            q_regularized,
            q_clamped,
            alpha_projected,
            c_bounded,
            fou_repaired,
            breakpoint,
            f_bounded,
            ..
        } = total;
        for (name, n) in [
            ("q_regularized", q_regularized),
            ("q_clamped", q_clamped),
            ("alpha_projected", alpha_projected),
            ("c_bounded", c_bounded),
            ("fou_repaired", fou_repaired),
            ("breakpoint", breakpoint),
            ("f_bounded", f_bounded),
        ] {
            assert!(n > 0, "{name} never acted");
        }
        assert!(
            fields.len() >= 5,
            "each refusal (tau, f, q; dt, e) met: {fields:?}"
        );
    }

    #[test]
    fn the_packed_f64_step_is_the_scalar_step_to_the_bit() {
        packed_is_scalar::<f64>();
    }

    #[test]
    fn the_packed_f32_step_is_the_scalar_step_to_the_bit() {
        packed_is_scalar::<f32>();
    }
}

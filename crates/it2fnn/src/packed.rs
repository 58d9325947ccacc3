//! The learning step in packed registers, where the CPU has AVX2, for
//! networks of 2 to 4 MFs an input: every operation on four lanes at once
//! and every branch a select. Four `f64` lanes fill an AVX register, four
//! `f32` lanes an SSE one.
//!
//! - 2 × 2 ([`step_2x2`]): the four MFs side by side in one register
//!   (lower and upper ramps in two), the four rules in another.
//! - Other grids ([`step_grid`]): each input's MFs in a register of their
//!   own, the rules in one register a MF of `e`; an input with fewer than
//!   four MFs repeats its last one in the spare lanes, which are computed
//!   but neither counted nor stored.
//!
//! The same bits, counts and refusals as the scalar step
//! ([`learning`](crate::learning)), which stays the definition: each
//! packed operation is the scalar one lane by lane, every sum is taken in
//! the scalar step's order, and a step the scalar code would refuse (an
//! overflow of `τ`, `f` or `q`) is handed back to it untouched, so that it
//! reports the error. The tests below compare the two bit for bit.
//!
//! The MFs' laws and guards are [`lane_laws`](crate::lane_laws)' (shared
//! with the joints' lockstep), the lane operations
//! [`lanes`](crate::lanes)'.

use num_traits::{Float, One, Zero};
use pulp::x86::V3;

use crate::config::{Config, Guards};
use crate::lane_laws::{
    Fuzzified, MfCounts, MfLaws, Mfs, RampFactors, fuzzify, learn_mf, load_mfs, mf_rows, padded,
};
use crate::lanes::{F32x4, F64x4, Lanes};
use crate::learning::{CBounds, GuardStats, StepCounts};
use crate::network::Params;
use crate::real::{Real, clamp_counted, clamp_finite};

/// What every learning law of one step shares.
#[derive(Clone, Copy)]
struct Laws<F> {
    /// `β sgn(τ_PD)`.
    b: F,
    /// The period, s.
    dt: F,
    /// `b ≥ 0`: the base points move down (`clamp_moved`).
    down: bool,
    type2: bool,
}

/// One network's [`learn_mf`] counts, only of the lanes of `real` (one
/// bit a lane): the guards' lanes kept until the FOU's check, and all
/// counted there only if some guard acted (rarely), the repair within the
/// same test.
struct Acted<'a, V> {
    breakpoint: [V; 2],
    kept: [V; 2],
    projected: [V; 2],
    real: u32,
    n: &'a mut StepCounts,
}

impl<L: Lanes> MfCounts<L> for Acted<'_, L::V> {
    #[inline(always)]
    fn kept(&mut self, _: L, keep: [L::V; 2]) {
        self.kept = keep;
    }
    #[inline(always)]
    fn projected(&mut self, _: L, projected: [L::V; 2]) {
        self.projected = projected;
    }
    #[inline(always)]
    fn checked(&mut self, x: L, invalid: L::V) -> bool {
        let real = self.real;
        let count = |m: L::V| (x.bits(m) & real).count_ones();
        let ([bp_l, bp_u], [keep_l, keep_u], [pa_l, pa_u]) =
            (self.breakpoint, self.kept, self.projected);
        let kept = x.and(keep_l, keep_u);
        let acted = x.or(x.or(x.or(bp_l, bp_u), x.or(pa_l, pa_u)), invalid);
        if x.bits(acted) & real == 0 && x.bits(kept) & real == real {
            return false;
        }
        let n = &mut *self.n;
        n.breakpoint += count(bp_l) + count(bp_u);
        n.c_bounded += 2 * real.count_ones() - count(keep_l) - count(keep_u);
        n.alpha_projected += count(pa_l) + count(pa_u);
        true
    }
    #[inline(always)]
    fn repaired(&mut self, x: L, invalid: L::V, [pa_l, pa_u]: [L::V; 2]) {
        let count = |m: L::V| (x.bits(m) & self.real).count_ones();
        self.n.fou_repaired += count(invalid);
        self.n.alpha_projected += count(pa_l) + count(pa_u);
    }
}

/// [`learn_mf`] on one network's MFs `m`, the same laws in every lane,
/// its guards counted ([`Acted`]).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn learn_mfs<L: Lanes>(
    x: L,
    m: Mfs<L::V>,
    r: &Fuzzified<L::V>,
    sxd: impl FnOnce() -> L::V,
    bounds: [[L::F; 4]; 2],
    laws: Laws<L::F>,
    g: &Guards<L::F>,
    real: u32,
    n: &mut StepCounts,
) -> Mfs<L::V> {
    let mf_laws = MfLaws {
        dt: x.sp(laws.dt),
        rho: x.sp(g.alpha_max_ratio),
        down: laws.down,
        type2: laws.type2,
    };
    let none = x.sp(L::F::zero());
    let mut a = Acted {
        breakpoint: r.bp,
        kept: [none; 2],
        projected: [none; 2],
        real,
        n,
    };
    learn_mf(x, m, r, sxd, &bounds, mf_laws, real, &mut a)
}

/// The sums over rows `r < R` and lanes `k < K` of `a`'s and of `b`'s
/// lanes, `[Σ a, Σ b]`, each in row-major order (the scalar order of the
/// rules), the two taken together. The scalar sums start from `+0`, which
/// changes a sum only where every term is `−0` (to `+0`): the same bits
/// where no term is `−0` (strengths, their squares), and for any terms
/// once `+0` is added to the result.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn sums<L: Lanes, const R: usize, const K: usize>(x: L, a: [L::V; R], b: [L::V; R]) -> L::P {
    // Index loops of constant bounds: LLVM unrolls them (the iterator
    // adapters' `nth` stayed calls).
    let mut s = x.pairs(a[0], b[0])[0];
    for r in 0..R {
        let p = x.pairs(a[r], b[r]);
        for k in 0..K {
            if r + k > 0 {
                s = x.padd(s, p[k]);
            }
        }
    }
    s
}

/// The consequents' and `q`'s step, with `τ_NN`: what [`consequents`]
/// gives.
struct Consequents<F, V, const R: usize> {
    tau_nn: F,
    f: [V; R],
    q: F,
    f_bounded: u32,
    q_clamped: u32,
    q_regularized: u32,
}

/// Eqs. (24), (25), (28), then (39), (40) and their guards, as the scalar
/// `infer` and `learn` do it, for rules in `R` rows of `K` lanes (the
/// order of `f`): the normalized strengths `w_l`, `w_u`, the consequents
/// `f` and `q`. `None` for a step the scalar code refuses (`τ`, `f` or `q`
/// overflowing).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn consequents<L: Lanes, const R: usize, const K: usize>(
    x: L,
    w_l: [L::V; R],
    w_u: [L::V; R],
    f: [L::V; R],
    q: L::F,
    tau_fb: L::F,
    laws: Laws<L::F>,
    g: &Guards<L::F>,
) -> Option<Consequents<L::F, L::V, R>> {
    let (zero, one) = (L::F::zero(), L::F::one());
    let one_q = one - q;
    let (y_l, y_r) = (
        core::array::from_fn(|r| x.mul(w_l[r], f[r])),
        core::array::from_fn(|r| x.mul(w_u[r], f[r])),
    );
    let [y_l, y_r] = x.parr(sums::<L, R, K>(x, y_l, y_r)).map(|y| y + zero);
    let tau_nn = q * y_l + one_q * y_r;
    if !(tau_fb - tau_nn).is_finite() {
        return None;
    }
    // Eq. (39): ḟ = −β sgn w / D_f, w = q W̃ + (1 − q) W̃̄.
    let (sq, sone_q) = (x.sp(q), x.sp(one_q));
    let w: [L::V; R] = core::array::from_fn(|r| x.add(x.mul(sq, w_l[r]), x.mul(sone_q, w_u[r])));
    // D_f = Σ w², and S = Σ f (W̃ − W̃̄) of Eq. (40).
    let (w2, fd) = (
        core::array::from_fn(|r| x.mul(w[r], w[r])),
        core::array::from_fn(|r| x.mul(f[r], x.sub(w_l[r], w_u[r]))),
    );
    let [d_f, big_s] = x.parr(sums::<L, R, K>(x, w2, fd));
    let big_s = big_s + zero;
    let Laws { b, dt, type2, .. } = laws;
    let gain = x.sp(dt * b / d_f);
    let mut f_new: [L::V; R] = core::array::from_fn(|r| x.sub(f[r], x.mul(gain, w[r])));
    let f_max = g.f_max;
    let mut f_bounded = 0u32;
    let lanes = (1u32 << K) - 1;
    let mut over = 0;
    for v in f_new {
        over |= x.bits(x.not_le(x.abs(v), x.sp(f_max)));
    }
    if over & lanes != 0 {
        for v in &mut f_new {
            let mut a = x.arr(*v);
            for v in a.iter_mut().take(K) {
                // `clamp_finite_sym` by its parts, so that the common path
                // (nothing to clamp) stays without its call.
                if !v.is_finite() {
                    return None;
                }
                *v = clamp_counted(*v, -f_max, f_max, &mut f_bounded);
            }
            *v = x.v(a);
        }
    }
    // Eq. (40), regularized, clamped to [0, 1].
    let (mut q_new, mut q_clamped, mut q_regularized) = (q, 0u32, 0u32);
    if type2 {
        let eps = g.q_epsilon;
        let q_next = q - dt * b * big_s / (big_s * big_s + eps * eps);
        q_new = clamp_finite(q_next, zero, one, &mut q_clamped)?;
        q_regularized = u32::from(big_s.abs() < eps);
    }
    Some(Consequents {
        tau_nn,
        f: f_new,
        q: q_new,
        f_bounded,
        q_clamped,
        q_regularized,
    })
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

impl<F: Real> StepInput<F> {
    /// The laws' shared factors under `cfg`.
    #[inline(always)]
    fn laws(&self, cfg: &Config<F>) -> Laws<F> {
        let b = crate::learning::beta_sgn(cfg, self.tau_fb);
        Laws {
            b,
            dt: self.dt,
            down: b >= F::zero(),
            type2: self.type2,
        }
    }
}

/// The learning step of [`Slit2fnn::step`](crate::controller::Slit2fnn::step) for a
/// 2 × 2 network from `p`, as the scalar `learning_step` and `learn`
/// do it. Returns `τ_NN`, or `None`, having touched nothing, for a step
/// the scalar code refuses.
///
/// The four MFs share a register, lanes `[e 1, e 2, ė 1, ė 2]`, and the
/// four rules another, lanes `[(1, 1), (1, 2), (2, 1), (2, 2)]` (the
/// order of `f`).
#[inline(always)]
fn step_2x2<L: Lanes>(
    x: L,
    p: &mut Params<L::F, 2, 2>,
    stats: &mut GuardStats,
    cfg: &Config<L::F>,
    bounds: &CBounds<L::F, 2, 2>,
    input: StepInput<L::F>,
) -> Option<L::F> {
    let [e, de, dde] = input.x;
    let laws = input.laws(cfg);
    let g = &cfg.guards;
    let m = load_mfs(x, [&p.mf_e[0], &p.mf_e[1], &p.mf_de[0], &p.mf_de[1]]);
    let r = fuzzify(
        x,
        m,
        x.v([-e, e, -de, de]),
        RampFactors::splat(x, laws.b, g.breakpoint_tol),
    );
    // Layer 3 (Eqs. 19, 20), e's MF times ė's.
    let rules = |mu: L::V| x.mul(x.first_pairs(mu), x.last_twice(mu));
    let (w_l, w_u) = (rules(r.mu[0]), rules(r.mu[1]));
    // Eqs. (26), (27), one division for both sums.
    let (inv_l, inv_u) = x.inv_bcast(sums::<L, 1, 4>(x, [w_l], [w_u]));
    let (w_l, w_u) = (x.mul(w_l, inv_l), x.mul(w_u, inv_u));
    // Eqs. (31)–(38) and their guards, computed before the consequents'
    // longer chain of dependent operations (so that they overlap it) and
    // stored after its checks.
    let [[lo0, hi0], [lo1, hi1]] = bounds.e;
    let [[lo2, hi2], [lo3, hi3]] = bounds.de;
    let bounds = [[lo0, lo1, lo2, lo3], [hi0, hi1, hi2, hi3]];
    let mut n = StepCounts::default();
    let sxd = || x.v([-de, de, -dde, dde]);
    let m = learn_mfs(x, m, &r, sxd, bounds, laws, g, 0b1111, &mut n);
    let f = x.v([p.f[0][0], p.f[0][1], p.f[1][0], p.f[1][1]]);
    let out = consequents::<L, 1, 4>(x, [w_l], [w_u], [f], p.q, input.tau_fb, laws, g)?;
    let [e0, e1, d0, d1] = mf_rows(x, m);
    (p.mf_e, p.mf_de) = ([e0, e1], [d0, d1]);
    let f = x.arr(out.f[0]);
    p.f = [[f[0], f[1]], [f[2], f[3]]];
    p.q = out.q;
    n.add_to::<true>(stats, out.f_bounded, out.q_clamped, out.q_regularized);
    Some(out.tau_nn)
}

/// [`step_2x2`] for an `I × J` network with `I`, `J` ≤ 4: each input's
/// MFs in a register of their own (a shorter input's last MF repeated in
/// the spare lanes), the rules in `I` registers, rule `(i, j)` in lane
/// `j` of register `i`.
#[inline(always)]
fn step_grid<L: Lanes, const I: usize, const J: usize>(
    x: L,
    p: &mut Params<L::F, I, J>,
    stats: &mut GuardStats,
    cfg: &Config<L::F>,
    bounds: &CBounds<L::F, I, J>,
    input: StepInput<L::F>,
) -> Option<L::F> {
    let [e, de, dde] = input.x;
    let laws = input.laws(cfg);
    let g = &cfg.guards;
    let rf = RampFactors::splat(x, laws.b, g.breakpoint_tol);
    let (me, md) = (
        load_mfs(x, padded(&p.mf_e.each_ref())),
        load_mfs(x, padded(&p.mf_de.each_ref())),
    );
    let re = fuzzify(x, me, x.v([-e, e, -e, e]), rf);
    let rd = fuzzify(x, md, x.v([-de, de, -de, de]), rf);
    // Layer 3 (Eqs. 19, 20), e's MF times ė's.
    let rules =
        |k: usize| -> [L::V; I] { core::array::from_fn(|i| x.mul(x.lane(re.mu[k], i), rd.mu[k])) };
    let (w_l, w_u) = (rules(0), rules(1));
    // Eqs. (26), (27), one division for both sums.
    let (inv_l, inv_u) = x.inv_bcast(sums::<L, I, J>(x, w_l, w_u));
    let (w_l, w_u) = (w_l.map(|w| x.mul(w, inv_l)), w_u.map(|w| x.mul(w, inv_u)));
    // Eqs. (31)–(38) and their guards (see `step_2x2`).
    let bounds_e = [0, 1].map(|side| padded(&bounds.e.map(|b| b[side])));
    let bounds_de = [0, 1].map(|side| padded(&bounds.de.map(|b| b[side])));
    let mut n = StepCounts::default();
    let sxd_e = || x.v([-de, de, -de, de]);
    let sxd_de = || x.v([-dde, dde, -dde, dde]);
    let real_e = (1u32 << I) - 1;
    let real_de = (1u32 << J) - 1;
    let me = learn_mfs(x, me, &re, sxd_e, bounds_e, laws, g, real_e, &mut n);
    let md = learn_mfs(x, md, &rd, sxd_de, bounds_de, laws, g, real_de, &mut n);
    let f = core::array::from_fn(|i| {
        let row = &p.f[i];
        x.v(core::array::from_fn(|j| {
            if j < J { row[j] } else { L::F::zero() }
        }))
    });
    let out = consequents::<L, I, J>(x, w_l, w_u, f, p.q, input.tau_fb, laws, g)?;
    let (re, rd) = (mf_rows(x, me), mf_rows(x, md));
    p.mf_e = core::array::from_fn(|i| re[i]);
    p.mf_de = core::array::from_fn(|j| rd[j]);
    for (row, v) in p.f.iter_mut().zip(out.f) {
        let v = x.arr(v);
        *row = core::array::from_fn(|j| v[j]);
    }
    p.q = out.q;
    n.add_to::<true>(stats, out.f_bounded, out.q_clamped, out.q_regularized);
    Some(out.tau_nn)
}

/// One packed step, [`step_2x2`] or [`step_grid`], whichever fits the
/// network: what `V3::vectorize` runs with AVX2 enabled. A closure there
/// is a function of its own, without AVX2, that LLVM need not inline (it
/// did not, for the grid steps: every intrinsic became a call); this
/// `call` is inlined always.
struct Step<'a, L: Lanes, const I: usize, const J: usize> {
    x: L,
    p: &'a mut Params<L::F, I, J>,
    stats: &'a mut GuardStats,
    cfg: &'a Config<L::F>,
    bounds: &'a CBounds<L::F, I, J>,
    /// By reference: the whole `Step` then fits the registers `vectorize`
    /// passes it in (8 words).
    input: &'a StepInput<L::F>,
}

impl<L: Lanes, const I: usize, const J: usize> pulp::NullaryFnOnce for Step<'_, L, I, J> {
    type Output = Option<L::F>;
    #[inline(always)]
    fn call(self) -> Option<L::F> {
        use core::any::Any;
        let Self {
            x,
            p,
            stats,
            cfg,
            bounds,
            input,
        } = self;
        // The kind tested once, each kind's step compiled with its own
        // constant (as the scalar `learn_as`): tested inside, it joined
        // two branches' registers in the middle of the step.
        let (type1, type2) = (
            StepInput {
                type2: false,
                ..*input
            },
            StepInput {
                type2: true,
                ..*input
            },
        );
        let two = (p as &mut dyn Any).downcast_mut::<Params<L::F, 2, 2>>();
        if let Some(p) = two {
            let bounds = (bounds as &dyn Any).downcast_ref::<CBounds<L::F, 2, 2>>()?;
            return if input.type2 {
                step_2x2(x, p, stats, cfg, bounds, type2)
            } else {
                step_2x2(x, p, stats, cfg, bounds, type1)
            };
        }
        if input.type2 {
            step_grid(x, p, stats, cfg, bounds, type2)
        } else {
            step_grid(x, p, stats, cfg, bounds, type1)
        }
    }
}

/// The token that proves AVX2, where the CPU has it. Found once:
/// `V3::try_new` tests a dozen features.
#[inline(always)]
pub(crate) fn avx2() -> Option<V3> {
    static V3_TOKEN: std::sync::OnceLock<Option<V3>> = std::sync::OnceLock::new();
    *V3_TOKEN.get_or_init(V3::try_new)
}

/// The packed step where the network has 2 to 4 MFs per input (`f64` or
/// `f32`) and the CPU has AVX2, `None` (and nothing touched) otherwise or
/// where the scalar step must run.
#[inline(always)]
pub(crate) fn try_step<F: Real, const I: usize, const J: usize>(
    p: &mut Params<F, I, J>,
    stats: &mut GuardStats,
    cfg: &Config<F>,
    bounds: &CBounds<F, I, J>,
    [e, de, dde, tau_fb, dt]: [F; 5],
    type2: bool,
) -> Option<F> {
    use core::any::TypeId;
    // Decided at compile time, and first: other sizes must not pay for
    // looking up AVX2 (it cost the 3 x 3 step 18 instructions when that
    // step was scalar).
    if !(2..=4).contains(&I) || !(2..=4).contains(&J) {
        return None;
    }
    let v3 = avx2()?;
    let input = StepInput {
        x: [e, de, dde],
        tau_fb,
        dt,
        type2,
    };
    // The float type, compared at compile time.
    if TypeId::of::<F>() == TypeId::of::<f64>() {
        packed(F64x4(v3), p, stats, cfg, bounds, &input)
    } else {
        packed(F32x4(v3), p, stats, cfg, bounds, &input)
    }
}

/// [`Step`] on the lanes `x` where `F` is their float, `None` otherwise.
#[inline(always)]
fn packed<L: Lanes, F: Real, const I: usize, const J: usize>(
    x: L,
    p: &mut Params<F, I, J>,
    stats: &mut GuardStats,
    cfg: &Config<F>,
    bounds: &CBounds<F, I, J>,
    input: &StepInput<F>,
) -> Option<F> {
    use core::any::Any;
    let p = (p as &mut dyn Any).downcast_mut::<Params<L::F, I, J>>()?;
    let cfg = (cfg as &dyn Any).downcast_ref::<Config<L::F>>()?;
    let bounds = (bounds as &dyn Any).downcast_ref::<CBounds<L::F, I, J>>()?;
    let input = (input as &dyn Any).downcast_ref::<StepInput<L::F>>()?;
    let tau_nn = x.token().vectorize(Step {
        x,
        p,
        stats,
        cfg,
        bounds,
        input,
    })?;
    (&tau_nn as &dyn Any).downcast_ref::<F>().copied()
}

#[cfg(test)]
mod tests {
    use crate::controller::Slit2fnn;
    use crate::kind::Kind;
    use crate::learning::GuardStats;
    use crate::real::Real;
    use crate::test_cases::{Rng, big, bits, config, every_guard_acted, params, wide};

    /// The packed step against the scalar one, bit for bit, over random
    /// configurations, networks and inputs from 1e-6 to far beyond their
    /// MFs (and to overflow), with every guard and refusal made to act.
    // Long on purpose: one bit-for-bit comparison over every grid, guard
    // and refusal.
    fn packed_is_scalar<F: Real, const I: usize, const J: usize>(cases: u32) {
        if !std::is_x86_feature_detected!("avx2") {
            eprintln!("no AVX2 here: the packed step never runs");
            return;
        }
        let l = F::lit;
        let mut r = Rng(14 + 10 * I as u64 + J as u64);
        let (mut total, mut refused, mut steps) = (GuardStats::default(), 0u32, 0u32);
        let mut fields = std::collections::BTreeSet::new();
        for _case in 0..cases {
            let cfg = config::<F>(&mut r);
            assert!(cfg.validate().is_ok(), "{cfg:?}");
            let kind = if r.one_in(5) {
                Kind::Type1
            } else {
                Kind::Type2
            };
            let p = params(&mut r, &cfg, kind);
            let mut a = if kind == Kind::Type1 {
                Slit2fnn::<F, I, J>::new_type1(cfg).unwrap()
            } else {
                Slit2fnn::<F, I, J>::new(cfg).unwrap()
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
        assert!(steps > cases * 16, "{steps} steps");
        every_guard_acted(&total);
        assert!(
            fields.len() >= 5,
            "each refusal (tau, f, q; dt, e) met: {fields:?}"
        );
    }

    #[test]
    fn the_packed_f64_step_is_the_scalar_step_to_the_bit() {
        packed_is_scalar::<f64, 2, 2>(3000);
    }

    #[test]
    fn the_packed_f32_step_is_the_scalar_step_to_the_bit() {
        packed_is_scalar::<f32, 2, 2>(3000);
    }

    #[test]
    fn the_packed_3x3_steps_are_the_scalar_steps_to_the_bit() {
        packed_is_scalar::<f64, 3, 3>(3000);
        packed_is_scalar::<f32, 3, 3>(3000);
    }

    /// Every other size the packed step takes (2 to 4 MFs an input), with
    /// the spare lanes of the shorter inputs.
    #[test]
    fn the_packed_steps_of_other_grids_are_the_scalar_steps_to_the_bit() {
        packed_is_scalar::<f64, 2, 3>(1000);
        packed_is_scalar::<f32, 3, 2>(1000);
        packed_is_scalar::<f64, 4, 2>(1000);
        packed_is_scalar::<f32, 2, 4>(1000);
        packed_is_scalar::<f64, 4, 4>(1000);
        packed_is_scalar::<f32, 4, 3>(1000);
    }
}

//! The MFs' learning laws and guards (Eqs. 31–38) and the clamps, written
//! once for both packed steps: one network's ([`packed`](crate::packed), an
//! MF a lane) and the joints' ([`lockstep`](crate::lockstep), a joint a
//! lane). What differs is only how each step's choices are taken
//! ([`Choice`]: a branch for one network, a select lane by lane) and
//! counted ([`MfCounts`]).

use num_traits::{One, Zero};

use crate::lanes::Lanes;
use crate::membership::TrapezoidIt2;
use crate::real::Real;

/// The fields of four MFs, each field one value of four lanes.
#[derive(Clone, Copy)]
pub(crate) struct Mfs<V> {
    pub(crate) cl: V,
    pub(crate) cu: V,
    pub(crate) al: V,
    pub(crate) au: V,
}

/// The MFs `rows` as lanes: an MF's fields are four lanes in memory, so
/// four rows loaded and transposed.
#[inline(always)]
pub(crate) fn load_mfs<L: Lanes>(x: L, rows: [&TrapezoidIt2<L::F>; 4]) -> Mfs<L::V> {
    let row = |m: &TrapezoidIt2<L::F>| x.v([m.c_lower, m.c_upper, m.alpha_lower, m.alpha_upper]);
    let [cl, cu, al, au] = x.transpose(rows.map(row));
    Mfs { cl, cu, al, au }
}

/// [`load_mfs`] the other way: the four lanes' MFs.
#[inline(always)]
pub(crate) fn mf_rows<L: Lanes>(x: L, m: Mfs<L::V>) -> [TrapezoidIt2<L::F>; 4] {
    x.transpose([m.cl, m.cu, m.al, m.au]).map(|row| {
        let [c_lower, c_upper, alpha_lower, alpha_upper] = x.arr(row);
        TrapezoidIt2 {
            c_lower,
            c_upper,
            alpha_lower,
            alpha_upper,
        }
    })
}

/// `a` in four lanes, its last value repeated where it has fewer: the
/// repeated lanes compute what the last one does, and are not counted or
/// stored.
#[inline(always)]
pub(crate) fn padded<T: Copy, const N: usize>(a: &[T; N]) -> [T; 4] {
    core::array::from_fn(|k| a[k.min(N - 1)])
}

/// The ramps `μ = clamp(N / 2c, 0, 1)` and their base points' rates (Eqs.
/// 35–38) of `ramp_and_rate`, lane by lane, with the lanes whose
/// numerator is a breakpoint (`|N| ≤ tol c`).
#[inline(always)]
pub(crate) fn ramps<L: Lanes>(
    x: L,
    num: L::V,
    c: L::V,
    b: RampFactors<L::V>,
) -> (L::V, L::V, L::V) {
    let zero = x.sp(L::F::zero());
    let two_c = x.add(c, c);
    // The regions of `ramp_in`: on the ramp for 0 < N < 2c, below it for
    // N ≤ 0, above it otherwise (a NaN included).
    let on = x.and(x.gt(num, zero), x.lt(num, two_c));
    let below = x.le(num, zero);
    let mu = x.sel(on, x.div(num, two_c), x.sel(below, zero, x.sp(L::F::one())));
    let rate_above = x.div(x.mul(x.mul(b.neg_2b, c), c), num);
    let rate = x.sel(on, x.mul(b.neg_b, c), x.sel(below, zero, rate_above));
    let bp = x.le(x.abs(num), x.mul(b.tol, c));
    (mu, rate, bp)
}

/// What [`ramps`] takes of the laws, lane by lane: `−(b + b)` and `−b`
/// for `b = β sgn(τ_PD)`, and the breakpoint tolerance (a fraction of
/// `c`). One network's step has the same in every lane, the joints'
/// (`lockstep`) a joint's in each.
#[derive(Clone, Copy)]
pub(crate) struct RampFactors<V> {
    pub(crate) neg_2b: V,
    pub(crate) neg_b: V,
    pub(crate) tol: V,
}

impl<V> RampFactors<V> {
    /// The factors of `b` and `tol`, the same in every lane.
    #[inline(always)]
    pub(crate) fn splat<L: Lanes<V = V>>(x: L, b: L::F, tol: L::F) -> Self {
        Self {
            neg_2b: x.sp(-(b + b)),
            neg_b: x.sp(-b),
            tol: x.sp(tol),
        }
    }
}

/// Layer 2 of four MFs as the learning step needs it: `[lower, upper]`
/// memberships, base point rates and breakpoint lanes.
#[derive(Clone, Copy)]
pub(crate) struct Fuzzified<V> {
    pub(crate) mu: [V; 2],
    pub(crate) rate: [V; 2],
    pub(crate) bp: [V; 2],
}

/// [`Fuzzified`] of the MFs `m` at `s x` (each lane's MF sign times its
/// input: `−x` or `x` to the bit), with the laws' factors `b`.
#[inline(always)]
pub(crate) fn fuzzify<L: Lanes>(
    x: L,
    m: Mfs<L::V>,
    sx: L::V,
    b: RampFactors<L::V>,
) -> Fuzzified<L::V> {
    // N = c − α + s x and N̄ = c̄ + ᾱ + s x.
    let (mu_l, rate_l, bp_l) = ramps(x, x.add(x.sub(m.cl, m.al), sx), m.cl, b);
    let (mu_u, rate_u, bp_u) = ramps(x, x.add(x.add(m.cu, m.au), sx), m.cu, b);
    Fuzzified {
        mu: [mu_l, mu_u],
        rate: [rate_l, rate_u],
        bp: [bp_l, bp_u],
    }
}

/// `clamp(v, lo, hi)` lane by lane (`lo` for a NaN, which fails the
/// first comparison), and the lanes where it acted.
#[inline(always)]
pub(crate) fn clamp_acted<L: Lanes>(x: L, v: L::V, lo: L::V, hi: L::V) -> (L::V, L::V) {
    let ge = x.ge(v, lo);
    let inside = x.and(ge, x.le(v, hi));
    (
        x.sel(inside, v, x.sel(ge, hi, lo)),
        x.and_not(inside, x.ones()),
    )
}

/// `clamp(a, 0, ρ c)` lane by lane (the scalar `project_alpha`), and the
/// lanes where it acted.
#[inline(always)]
pub(crate) fn project_alpha<L: Lanes>(x: L, a: L::V, c: L::V, rho: L::V) -> (L::V, L::V) {
    clamp_acted(x, a, x.sp(L::F::zero()), x.mul(rho, c))
}

/// A choice the MFs' laws make each step: the same for every lane
/// (`bool`: one network's step, taken as a branch) or lane by lane
/// ([`Lanewise`]: a joint a lane, taken as a select).
pub(crate) trait Choice<L: Lanes>: Copy {
    /// `a()` where the choice holds and `b()` elsewhere, value by value.
    fn pick<const K: usize>(
        self,
        x: L,
        a: impl FnOnce() -> [L::V; K],
        b: impl FnOnce() -> [L::V; K],
    ) -> [L::V; K];
}

impl<L: Lanes> Choice<L> for bool {
    #[inline(always)]
    fn pick<const K: usize>(
        self,
        _: L,
        a: impl FnOnce() -> [L::V; K],
        b: impl FnOnce() -> [L::V; K],
    ) -> [L::V; K] {
        if self { a() } else { b() }
    }
}

/// A choice lane by lane: a comparison's result, every bit of a lane set
/// where it holds.
#[derive(Clone, Copy)]
pub(crate) struct Lanewise<V>(pub(crate) V);

impl<L: Lanes> Choice<L> for Lanewise<L::V> {
    #[inline(always)]
    #[allow(clippy::needless_range_loop)]
    fn pick<const K: usize>(
        self,
        x: L,
        a: impl FnOnce() -> [L::V; K],
        b: impl FnOnce() -> [L::V; K],
    ) -> [L::V; K] {
        let (a, b) = (a(), b());
        let mut out = a;
        // A loop, not `array::from_fn`, whose closure LLVM compiles
        // without AVX2 and need not inline (see `lockstep::input_step`).
        for k in 0..K {
            out[k] = x.sel(self.0, a[k], b[k]);
        }
        out
    }
}

/// What the MFs' laws take of one step, lane by lane: the period, s, the
/// α projection's ratio `ρ`, and the choices `b ≥ 0` (the base points
/// move down: `clamp_moved`) and type 2.
#[derive(Clone, Copy)]
pub(crate) struct MfLaws<V, C> {
    pub(crate) dt: V,
    pub(crate) rho: V,
    pub(crate) down: C,
    pub(crate) type2: C,
}

/// What takes the counts of [`learn_mf`]'s guards, each as the lanes
/// where it acted, given as soon as it has: the joints' tally adds it at
/// once, one network's [`Acted`] keeps the lanes until the FOU's check.
pub(crate) trait MfCounts<L: Lanes> {
    /// Where the lower and the upper base point stayed within its bound.
    fn kept(&mut self, x: L, keep: [L::V; 2]);
    /// Where `α` and `ᾱ` were projected onto `[0, ρ c]`.
    fn projected(&mut self, x: L, projected: [L::V; 2]);
    /// Where the FOU fails (`invalid`), before it is repaired: `false`
    /// if no lane's does, so that the repair is skipped (a counter that
    /// has seen every guard so far may answer for them all at once).
    fn checked(&mut self, x: L, invalid: L::V) -> bool;
    /// Where the FOU was repaired, and where the repair projected `α` and
    /// `ᾱ` again (within those lanes): only on steps where a live lane
    /// was.
    fn repaired(&mut self, x: L, invalid: L::V, projected: [L::V; 2]);
}

/// One Euler step of Eqs. (31)–(38) for the MFs `m` fuzzified as `r`, and
/// their guards, as the scalar `learn_mfs`, each guard's lanes given to
/// `n`: the one description of the MFs' laws for the packed step (an MF
/// a lane) and the joints' (`lockstep`, a joint a lane). `sxd` gives each
/// lane's MF sign times its input's rate (asked for type 2 only), `bounds`
/// each lane's `c` bounds, `[lo, hi]`; `live` (one bit a lane) the lanes
/// whose repair is needed.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn learn_mf<L: Lanes, C: Choice<L>>(
    x: L,
    m: Mfs<L::V>,
    r: &Fuzzified<L::V>,
    sxd: impl FnOnce() -> L::V,
    bounds: &[[L::F; 4]; 2],
    laws: MfLaws<L::V, C>,
    live: u32,
    n: &mut impl MfCounts<L>,
) -> Mfs<L::V> {
    let dt = laws.dt;
    let [rate_l, rate_u] = r.rate;
    let cl = x.add(m.cl, x.mul(dt, rate_l));
    let cu = x.add(m.cu, x.mul(dt, rate_u));
    // α̇ = ċ + s ẋ, ᾱ̇ = −c̄̇ − s ẋ (type 2 only): they keep each numerator
    // constant.
    let [al, au] = laws.type2.pick(
        x,
        || {
            let sxd = sxd();
            let da_l = x.add(rate_l, sxd);
            let da_u = x.sub(x.neg(rate_u), sxd);
            [x.add(m.al, x.mul(dt, da_l)), x.add(m.au, x.mul(dt, da_u))]
        },
        || [m.al, m.au],
    );
    // `clamp_moved`: only the bound the base points move towards.
    let [bound, keep_l, keep_u] = laws.down.pick(
        x,
        || {
            let lo = x.v(bounds[0]);
            [lo, x.ge(cl, lo), x.ge(cu, lo)]
        },
        || {
            let hi = x.v(bounds[1]);
            [hi, x.le(cl, hi), x.le(cu, hi)]
        },
    );
    n.kept(x, [keep_l, keep_u]);
    let cl = x.sel(keep_l, cl, bound);
    let cu = x.sel(keep_u, cu, bound);
    let (al, pa_l) = project_alpha(x, al, cl, laws.rho);
    let (au, pa_u) = project_alpha(x, au, cu, laws.rho);
    n.projected(x, [pa_l, pa_u]);
    // The FOU `|c̄ − c| ≤ α + ᾱ`, repaired where it fails (rarely: the
    // repair is computed only then).
    let invalid = x.not_le(x.abs(x.sub(cu, cl)), x.add(al, au));
    if !n.checked(x, invalid) || x.bits(invalid) & live == 0 {
        return Mfs { cl, cu, al, au };
    }
    let mean = x.div(x.add(cl, cu), x.sp(L::F::lit(2.0)));
    let (al2, pa2_l) = project_alpha(x, al, mean, laws.rho);
    let (au2, pa2_u) = project_alpha(x, au, mean, laws.rho);
    n.repaired(x, invalid, [x.and(invalid, pa2_l), x.and(invalid, pa2_u)]);
    Mfs {
        cl: x.sel(invalid, mean, cl),
        cu: x.sel(invalid, mean, cu),
        al: x.sel(invalid, al2, al),
        au: x.sel(invalid, au2, au),
    }
}

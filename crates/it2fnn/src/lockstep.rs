//! The learning steps of a chunk of 2 to 4 joints' controllers in
//! lockstep, a joint a lane, where the CPU has AVX2: what
//! [`Joints`](crate::joints::Joints) runs on each chunk of its joints.
//!
//! One network's step is a long chain of dependent operations (`e` →
//! ramps → strengths → their normalization → the consequents' gain), and
//! one step is more micro-operations than the CPU's reorder buffer holds,
//! so the next joint's step cannot start while this one's chain waits
//! (`docs/PERFORMANCE.md`, "Where a run's time goes"). Here every
//! operation of the scalar step ([`learning`](crate::learning)) is taken
//! for all the joints at once, each joint's operands in its own lane:
//! the joints' chains are in flight together, and no value crosses lanes.
//!
//! The same bits, counts and refusals as each joint's own step, which
//! stays the definition: each lane computes the scalar step's operations
//! in the scalar step's order, every branch is a select, and a step any
//! joint's scalar code would refuse (an overflow of `τ`, `f` or `q`) is
//! handed back untouched, so that the joints step one by one and the
//! refusing one reports the error. The tests (`joints`) compare the two
//! bit for bit. Each joint keeps its own configuration and kind; its
//! learned parameters and last `ė` live in lanes between the steps taken
//! in lockstep ([`LaneState`]), gathered from the joints once and written
//! back when the joints are read or step one by one, and its counters
//! stay its own.

use core::any::{Any, TypeId};

use num_traits::{Float, One, Zero};

use crate::controller::Slit2fnn;
use crate::kind::Kind;
use crate::lane_laws::{
    Lanewise, MfCounts, MfLaws, Mfs, RampFactors, clamp_acted, fuzzify, learn_mf,
};
use crate::lanes::{F32x4, F64x4, Lanes};
use crate::learning::StepCounts;
use crate::membership::TrapezoidIt2;
use crate::packed::avx2;
use crate::real::Real;

/// What one joint gives the step: `[e, ė, τ_fb]` (rad, rad/s, N·m).
pub(crate) type JointInput<F> = [F; 3];

/// Each joint's configuration as the lanes take it, a joint a lane (the
/// spare lanes repeating the last joint): built once from the joints, so
/// that each factor is one load a step instead of one insert a joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LaneConfig<F, const I: usize, const J: usize> {
    beta: [F; 4],
    delta: [F; 4],
    tol: [F; 4],
    rho: [F; 4],
    f_max: [F; 4],
    q_epsilon: [F; 4],
    /// 1 for a type-2 joint, 0 for a type-1 one.
    type2: [F; 4],
    /// `[lo, hi]` of each MF of `e`, then of `ė` (`Config::c_bounds`).
    bounds_e: [[[F; 4]; 2]; I],
    bounds_de: [[[F; 4]; 2]; J],
}

/// `f` of each of `joints` (1 to 4) in its lane, the spare lanes
/// repeating the last joint.
fn lanes_of<T, F>(joints: &[T], f: impl Fn(&T) -> F) -> [F; 4] {
    core::array::from_fn(|k| f(&joints[k.min(joints.len() - 1)]))
}

impl<F: Real, const I: usize, const J: usize> LaneConfig<F, I, J> {
    /// The lanes of `joints` (1 to 4).
    pub(crate) fn of(joints: &[Slit2fnn<F, I, J>]) -> Self {
        let lane = |f: &dyn Fn(&Slit2fnn<F, I, J>) -> F| lanes_of(joints, f);
        let g = |f: fn(&crate::config::Guards<F>) -> F| lane(&|c| f(&c.config.guards));
        Self {
            beta: lane(&|c| c.config.beta),
            delta: lane(&|c| c.config.delta),
            tol: g(|g| g.breakpoint_tol),
            rho: g(|g| g.alpha_max_ratio),
            f_max: g(|g| g.f_max),
            q_epsilon: g(|g| g.q_epsilon),
            type2: lane(&|c| {
                if c.kind == Kind::Type2 {
                    F::one()
                } else {
                    F::zero()
                }
            }),
            bounds_e: core::array::from_fn(|m| [0, 1].map(|side| lane(&|c| c.c_bounds.e[m][side]))),
            bounds_de: core::array::from_fn(|m| {
                [0, 1].map(|side| lane(&|c| c.c_bounds.de[m][side]))
            }),
        }
    }
}

/// One MF of every joint, a field a lane vector.
#[derive(Debug, Clone, Copy, PartialEq)]
struct MfLanes<F> {
    cl: [F; 4],
    cu: [F; 4],
    al: [F; 4],
    au: [F; 4],
}

/// The joints' learned parameters as lanes, a joint a lane (the spare
/// lanes a copy of the last joint, which they stay: they take its
/// inputs), and their configuration: while a [`Joints`](crate::joints::Joints)
/// steps in lockstep, these are its joints' parameters, and the joints'
/// own are written from them only when read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LaneState<F, const I: usize, const J: usize> {
    config: LaneConfig<F, I, J>,
    /// The MFs in two banks: a step reads bank `bank` and writes the
    /// other, each MF as soon as it has learned (so that its lanes need
    /// not be held in registers until the step's checks are passed), and
    /// makes it the current one only once they are.
    mf_e: [[MfLanes<F>; I]; 2],
    mf_de: [[MfLanes<F>; J]; 2],
    bank: usize,
    f: [[[F; 4]; J]; I],
    q: [F; 4],
    /// Each joint's `ė` of its last step, and 1 where it has one (0 before
    /// its first step, where `ë` is taken as 0).
    prev_de: [F; 4],
    has_prev: [F; 4],
}

impl<F: Real, const I: usize, const J: usize> LaneState<F, I, J> {
    /// The lanes of `joints` (2 to 4 of them).
    pub(crate) fn of(joints: &[Slit2fnn<F, I, J>]) -> Self {
        let p =
            |f: &dyn Fn(&crate::network::Params<F, I, J>) -> F| lanes_of(joints, |j| f(&j.params));
        let mf = |m: &dyn Fn(&crate::network::Params<F, I, J>) -> TrapezoidIt2<F>| MfLanes {
            cl: p(&|p| m(p).c_lower),
            cu: p(&|p| m(p).c_upper),
            al: p(&|p| m(p).alpha_lower),
            au: p(&|p| m(p).alpha_upper),
        };
        Self {
            config: LaneConfig::of(joints),
            mf_e: [core::array::from_fn(|m| mf(&|p| p.mf_e[m])); 2],
            mf_de: [core::array::from_fn(|m| mf(&|p| p.mf_de[m])); 2],
            bank: 0,
            f: core::array::from_fn(|i| core::array::from_fn(|j| p(&|p| p.f[i][j]))),
            q: p(&|p| p.q),
            prev_de: lanes_of(joints, |j| j.prev_de.unwrap_or_else(F::zero)),
            has_prev: lanes_of(joints, |j| {
                if j.prev_de.is_some() {
                    F::one()
                } else {
                    F::zero()
                }
            }),
        }
    }

    /// Joint `k`'s `ė` of its last step.
    pub(crate) fn prev_de(&self, k: usize) -> Option<F> {
        (self.has_prev[k] > F::zero()).then_some(self.prev_de[k])
    }

    /// What the lanes hold of each joint (its parameters and last `ė`)
    /// written into `joints`.
    pub(crate) fn write_into(&self, joints: &mut [Slit2fnn<F, I, J>]) {
        for (k, j) in joints.iter_mut().enumerate() {
            j.params = self.params(k);
            j.prev_de = self.prev_de(k);
        }
    }

    /// Joint `k`'s parameters.
    pub(crate) fn params(&self, k: usize) -> crate::network::Params<F, I, J> {
        let mf = |m: &MfLanes<F>| TrapezoidIt2 {
            c_lower: m.cl[k],
            c_upper: m.cu[k],
            alpha_lower: m.al[k],
            alpha_upper: m.au[k],
        };
        crate::network::Params {
            mf_e: self.mf_e[self.bank].each_ref().map(mf),
            mf_de: self.mf_de[self.bank].each_ref().map(mf),
            f: self.f.map(|row| row.map(|v| v[k])),
            q: self.q[k],
        }
    }
}

/// A chunk of joints' learning steps in lockstep at inputs `x` after
/// `dt`, `lanes` being their [`LaneState`] (built here if `None`), each
/// joint's `τ_NN` written into `tau_nn[..joints.len()]`; or `false`,
/// having touched nothing, where this CPU or these sizes have no lockstep
/// (fewer than 2 or more than 4 joints, no AVX2) or a joint's scalar step
/// would refuse its update.
///
/// The caller has checked what each joint's `step_feedback` checks (the
/// inputs finite, `dt` in range) and that no joint is frozen or
/// saturated.
#[inline(always)]
pub(crate) fn try_step<F: Real, const I: usize, const J: usize>(
    joints: &mut [Slit2fnn<F, I, J>],
    lanes: &mut Option<LaneState<F, I, J>>,
    x: &[JointInput<F>],
    dt: F,
    tau_nn: &mut [F; 4],
) -> bool {
    match joints.len() {
        2 => sized::<F, I, J, 2>(joints, lanes, x, dt, tau_nn),
        3 => sized::<F, I, J, 3>(joints, lanes, x, dt, tau_nn),
        4 => sized::<F, I, J, 4>(joints, lanes, x, dt, tau_nn),
        _ => false,
    }
}

/// [`try_step`] on a chunk of `N` joints.
#[inline(always)]
fn sized<F: Real, const I: usize, const J: usize, const N: usize>(
    joints: &mut [Slit2fnn<F, I, J>],
    lanes: &mut Option<LaneState<F, I, J>>,
    x: &[JointInput<F>],
    dt: F,
    tau_nn: &mut [F; 4],
) -> bool {
    // At most 16 MFs, for the counts' digits (`Tally`).
    if I + J > 16 {
        return false;
    }
    let (Ok(joints), Ok(x)) = (
        <&mut [Slit2fnn<F, I, J>; N]>::try_from(joints),
        <&[JointInput<F>; N]>::try_from(x),
    ) else {
        return false;
    };
    let Some(v3) = avx2() else {
        return false;
    };
    let lanes = lanes.get_or_insert_with(|| LaneState::of(joints));
    // The float type, compared at compile time.
    let out = if TypeId::of::<F>() == TypeId::of::<f64>() {
        packed(F64x4(v3), joints, lanes, x, dt)
    } else {
        packed(F32x4(v3), joints, lanes, x, dt)
    };
    match out {
        Some(t) => {
            tau_nn[..N].copy_from_slice(&t);
            true
        }
        None => false,
    }
}

/// [`Step`] on the lanes `l` where `F` is their float, `None` otherwise.
#[inline(always)]
fn packed<L: Lanes, F: Real, const I: usize, const J: usize, const N: usize>(
    l: L,
    joints: &mut [Slit2fnn<F, I, J>; N],
    lanes: &mut LaneState<F, I, J>,
    x: &[JointInput<F>; N],
    dt: F,
) -> Option<[F; N]> {
    let joints = (joints as &mut dyn Any).downcast_mut::<[Slit2fnn<L::F, I, J>; N]>()?;
    let lanes = (lanes as &mut dyn Any).downcast_mut::<LaneState<L::F, I, J>>()?;
    let x = (x as &dyn Any).downcast_ref::<[JointInput<L::F>; N]>()?;
    let dt = *(&dt as &dyn Any).downcast_ref::<L::F>()?;
    let tau_nn = l.token().vectorize(Step {
        l,
        joints,
        lanes,
        x,
        dt,
    })?;
    (&tau_nn as &dyn Any).downcast_ref::<[F; N]>().copied()
}

/// The step as `V3::vectorize` runs it, with AVX2 enabled (see
/// `packed::Step`).
struct Step<'a, L: Lanes, const I: usize, const J: usize, const N: usize> {
    l: L,
    joints: &'a mut [Slit2fnn<L::F, I, J>; N],
    lanes: &'a mut LaneState<L::F, I, J>,
    x: &'a [JointInput<L::F>; N],
    dt: L::F,
}

impl<L: Lanes, const I: usize, const J: usize, const N: usize> pulp::NullaryFnOnce
    for Step<'_, L, I, J, N>
{
    type Output = Option<[L::F; N]>;
    #[inline(always)]
    fn call(self) -> Self::Output {
        step(self.l, self.joints, self.lanes, self.x, self.dt)
    }
}

/// Bit `k` of a lane mask's bits, as a count.
#[inline(always)]
fn bit(bits: u32, k: usize) -> u32 {
    (bits >> k) & 1
}

/// Up to four guards' counts of one step, a joint a lane, in one float
/// a lane: each count a digit of base 64, a mask and its digit's weight
/// added where a guard acted. Counting costs two operations and no
/// branch, and one register holds the four. Exact: a step of at most 16
/// MFs counts each guard fewer than 64 times (twice a MF at most), so the
/// sum stays below 2²⁴, whole in `f32` as in `f64`.
#[derive(Clone, Copy)]
struct Tally<V> {
    sum: V,
}

/// The digits of the MFs' tally ([`mf_step`]).
const BREAKPOINT: u32 = 0;
const C_BOUNDED: u32 = 1;
const ALPHA_PROJECTED: u32 = 2;
const FOU_REPAIRED: u32 = 3;
/// The digits of the consequents' tally.
const F_BOUNDED: u32 = 0;
const Q_CLAMPED: u32 = 1;
const Q_REGULARIZED: u32 = 2;

impl<V: Copy> Tally<V> {
    /// The weight of digit `d`, `64^d`.
    #[inline(always)]
    fn weight<L: Lanes<V = V>>(l: L, d: u32) -> V {
        l.sp(L::F::lit(f64::from(1u32 << (6 * d))))
    }

    /// `m`'s lanes counted in digit `d`.
    #[inline(always)]
    fn count<L: Lanes<V = V>>(&mut self, l: L, d: u32, m: V) {
        self.sum = l.add(self.sum, l.and(m, Self::weight(l, d)));
    }

    /// The lanes not in `m` counted in digit `d`.
    #[inline(always)]
    fn count_not<L: Lanes<V = V>>(&mut self, l: L, d: u32, m: V) {
        self.sum = l.add(self.sum, l.and_not(m, Self::weight(l, d)));
    }

    /// One lane's sum, as an integer, as its four digits.
    #[inline(always)]
    fn split(v: u32) -> [u32; 4] {
        [0, 1, 2, 3].map(|d| (v >> (6 * d)) & 63)
    }
}

impl<L: Lanes> MfCounts<L> for Tally<L::V> {
    #[inline(always)]
    fn kept(&mut self, l: L, [keep_l, keep_u]: [L::V; 2]) {
        self.count_not(l, C_BOUNDED, keep_l);
        self.count_not(l, C_BOUNDED, keep_u);
    }
    #[inline(always)]
    fn projected(&mut self, l: L, [pa_l, pa_u]: [L::V; 2]) {
        self.count(l, ALPHA_PROJECTED, pa_l);
        self.count(l, ALPHA_PROJECTED, pa_u);
    }
    #[inline(always)]
    fn checked(&mut self, _: L, _: L::V) -> bool {
        true
    }
    #[inline(always)]
    fn repaired(&mut self, l: L, invalid: L::V, [pa_l, pa_u]: [L::V; 2]) {
        self.count(l, FOU_REPAIRED, invalid);
        self.count(l, ALPHA_PROJECTED, pa_l);
        self.count(l, ALPHA_PROJECTED, pa_u);
    }
}

/// The laws' factors of one step, a joint a lane.
#[derive(Clone, Copy)]
struct Laws<V> {
    ramp: RampFactors<V>,
    /// The period in every lane; `ρ`, `β sgn(τ_fb) ≥ 0` and the type-2
    /// joints a joint a lane.
    mf: MfLaws<V, Lanewise<V>>,
}

/// An MF of an input `x` whose rate is `xd`: its lower and upper
/// memberships (Eqs. 10–17), and the MF after one step of Eqs. (31)–(38)
/// and their guards ([`learn_mf`]), breakpoints counted. `EVEN`: its
/// 0-based index is even, and its sign −1 (`mf_sign`): `−x` to the bit.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn mf_step<L: Lanes, const EVEN: bool>(
    l: L,
    [x, xd]: [L::V; 2],
    mf: &MfLanes<L::F>,
    bounds: &[[L::F; 4]; 2],
    laws: &Laws<L::V>,
    n: &mut Tally<L::V>,
) -> ([L::V; 2], MfLanes<L::F>) {
    let (sx, sxd) = if EVEN { (l.neg(x), l.neg(xd)) } else { (x, xd) };
    let mf = Mfs {
        cl: l.v(mf.cl),
        cu: l.v(mf.cu),
        al: l.v(mf.al),
        au: l.v(mf.au),
    };
    let r = fuzzify(l, mf, sx, laws.ramp);
    n.count(l, BREAKPOINT, r.bp[0]);
    n.count(l, BREAKPOINT, r.bp[1]);
    // Every lane live: the spare lanes repeat the last joint.
    let next = learn_mf(l, mf, &r, || sxd, bounds, laws.mf, 0b1111, n);
    let next = MfLanes {
        cl: l.arr(next.cl),
        cu: l.arr(next.cu),
        al: l.arr(next.al),
        au: l.arr(next.au),
    };
    (r.mu, next)
}

/// The `K` MFs of an input `x` whose rate is `xd`, from bank `old` of
/// `banks`: their memberships, each MF fuzzified and then stepped
/// ([`mf_step`]) into the other bank at once (its step reads only the MF
/// and the laws), so that no MF's lanes are held until the step's end.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn input_step<L: Lanes, const K: usize>(
    l: L,
    x: [L::V; 2],
    banks: &mut [[MfLanes<L::F>; K]; 2],
    old: usize,
    bounds: &[[[L::F; 4]; 2]; K],
    laws: &Laws<L::V>,
    n: &mut Tally<L::V>,
) -> [[L::V; 2]; K] {
    let [b0, b1] = banks;
    let (from, to) = if old == 0 { (b0, b1) } else { (b1, b0) };
    let mut mu = [[l.sp(L::F::zero()); 2]; K];
    // Loops, not closures in `array::from_fn`: a closure is a function of
    // its own, compiled without AVX2, that LLVM need not inline (it did
    // not, and every operation became a call). Two MFs a turn, so that
    // their signs are known at compile time.
    for m in (0..K).step_by(2) {
        (mu[m], to[m]) = mf_step::<L, true>(l, x, &from[m], &bounds[m], laws, n);
        if m + 1 < K {
            let m = m + 1;
            (mu[m], to[m]) = mf_step::<L, false>(l, x, &from[m], &bounds[m], laws, n);
        }
    }
    mu
}

/// `clamp_counted(v, lo, hi)` lane by lane, without its count.
#[inline(always)]
fn clamp<L: Lanes>(l: L, v: L::V, lo: L::V, hi: L::V) -> L::V {
    clamp_acted(l, v, lo, hi).0
}

/// `v`'s lanes of the live joints finite (an infinity or a NaN fails).
#[inline(always)]
fn finite<L: Lanes>(l: L, v: L::V, live: u32) -> bool {
    l.bits(l.le(l.abs(v), l.sp(L::F::max_value()))) & live == live
}

/// The joints' inputs as lanes, `[e, ė, τ_fb]`, joint `k` in lane `k`
/// (the spare lanes repeating the last joint): the rows transposed.
#[inline(always)]
fn gather<L: Lanes, const N: usize>(x: &[JointInput<L::F>; N], l: L) -> [L::V; 3] {
    let zero = L::F::zero();
    let rows = lanes_of(x, |&[e, de, tau_fb]| l.v([e, de, tau_fb, zero]));
    let [e, de, tau_fb, _] = l.transpose(rows);
    [e, de, tau_fb]
}

/// The joints' step: `learning_step` of each, a joint a lane.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
// One function on purpose (195 lines): the joints' whole learning step
// in lockstep, so that every lane stays in registers from the MFs to the
// consequents in one inlined body.
fn step<L: Lanes, const I: usize, const J: usize, const N: usize>(
    l: L,
    js: &mut [Slit2fnn<L::F, I, J>; N],
    state: &mut LaneState<L::F, I, J>,
    x: &[JointInput<L::F>; N],
    dt: L::F,
) -> Option<[L::F; N]> {
    let lanes = &state.config;
    let (zero, one) = (L::F::zero(), L::F::one());
    let live = (1u32 << N) - 1;
    let [e, de, tau_fb] = gather(x, l);
    let (vzero, vone) = (l.sp(zero), l.sp(one));
    // `ẋ2 = ë` by backward difference, 0 on a joint's first step (the
    // scalar `dde`).
    let dde = l.sel(
        l.gt(l.v(state.has_prev), vzero),
        l.div(l.sub(de, l.v(state.prev_de)), l.sp(dt)),
        vzero,
    );
    let c = |a: &[L::F; 4]| l.v(*a);
    // `β sgn(τ_fb)` with the smoothed sign of Eq. (61).
    let b = l.mul(
        c(&lanes.beta),
        l.div(tau_fb, l.add(l.abs(tau_fb), c(&lanes.delta))),
    );
    let laws = Laws {
        ramp: RampFactors {
            neg_2b: l.neg(l.add(b, b)),
            neg_b: l.neg(b),
            tol: c(&lanes.tol),
        },
        mf: MfLaws {
            dt: l.sp(dt),
            rho: c(&lanes.rho),
            down: Lanewise(l.ge(b, vzero)),
            type2: Lanewise(l.gt(c(&lanes.type2), vzero)),
        },
    };
    let mut n = Tally { sum: vzero };
    // Layer 2 and the MFs' learning, each input's MFs from the current
    // bank into the other.
    let old = state.bank;
    let mu_e = input_step(
        l,
        [e, de],
        &mut state.mf_e,
        old,
        &lanes.bounds_e,
        &laws,
        &mut n,
    );
    let mu_de = input_step(
        l,
        [de, dde],
        &mut state.mf_de,
        old,
        &lanes.bounds_de,
        &laws,
        &mut n,
    );
    // Layers 3–7 (`infer`), every sum from +0 in the rules' order.
    let mut w_l = [[vzero; J]; I];
    let mut w_u = [[vzero; J]; I];
    let (mut s_l, mut s_u) = (vzero, vzero);
    for i in 0..I {
        for j in 0..J {
            w_l[i][j] = l.mul(mu_e[i][0], mu_de[j][0]);
            w_u[i][j] = l.mul(mu_e[i][1], mu_de[j][1]);
            s_l = l.add(s_l, w_l[i][j]);
            s_u = l.add(s_u, w_u[i][j]);
        }
    }
    let (inv_l, inv_u) = (l.div(vone, s_l), l.div(vone, s_u));
    let mut f = [[vzero; J]; I];
    for i in 0..I {
        for j in 0..J {
            f[i][j] = l.v(state.f[i][j]);
        }
    }
    let q = l.v(state.q);
    let one_q = l.sub(vone, q);
    let (mut y_l, mut y_r) = (vzero, vzero);
    for i in 0..I {
        for j in 0..J {
            w_l[i][j] = l.mul(w_l[i][j], inv_l);
            w_u[i][j] = l.mul(w_u[i][j], inv_u);
            y_l = l.add(y_l, l.mul(w_l[i][j], f[i][j]));
            y_r = l.add(y_r, l.mul(w_u[i][j], f[i][j]));
        }
    }
    let tau_nn = l.add(l.mul(q, y_l), l.mul(one_q, y_r));
    if !finite(l, l.sub(tau_fb, tau_nn), live) {
        return None;
    }
    // Eq. (39): ḟ = −β sgn w / D_f, w = q W̃ + (1 − q) W̃̄, with D_f = Σ w²
    // and S = Σ f (W̃ − W̃̄) of Eq. (40).
    let mut w = [[vzero; J]; I];
    let (mut d_f, mut big_s) = (vzero, vzero);
    for i in 0..I {
        for j in 0..J {
            w[i][j] = l.add(l.mul(q, w_l[i][j]), l.mul(one_q, w_u[i][j]));
            d_f = l.add(d_f, l.mul(w[i][j], w[i][j]));
            big_s = l.add(big_s, l.mul(f[i][j], l.sub(w_l[i][j], w_u[i][j])));
        }
    }
    let gain = l.div(l.mul(laws.mf.dt, b), d_f);
    let mut f_new = [[vzero; J]; I];
    for i in 0..I {
        for j in 0..J {
            f_new[i][j] = l.sub(f[i][j], l.mul(gain, w[i][j]));
        }
    }
    // `clamp_finite_sym` of each consequent: within `±f_max` kept,
    // clamped (and counted) if finite, refused otherwise.
    let mut cons = Tally { sum: vzero };
    let f_max = c(&lanes.f_max);
    let neg_f_max = l.neg(f_max);
    for i in 0..I {
        for j in 0..J {
            let v = f_new[i][j];
            let inside = l.le(l.abs(v), f_max);
            if l.bits(inside) & live != live {
                if !finite(l, v, live) {
                    return None;
                }
                f_new[i][j] = clamp(l, v, neg_f_max, f_max);
                cons.count_not(l, F_BOUNDED, inside);
            }
        }
    }
    // Eq. (40), regularized, clamped to [0, 1]: the type-2 joints.
    let eps = c(&lanes.q_epsilon);
    let q_next = l.sub(
        q,
        l.div(
            l.mul(l.mul(laws.mf.dt, b), big_s),
            l.add(l.mul(big_s, big_s), l.mul(eps, eps)),
        ),
    );
    // `clamp_finite` of `q`, as for `f`.
    let t2 = l.bits(laws.mf.type2.0) & live;
    let q_out = l.and_not(
        l.and(l.ge(q_next, vzero), l.le(q_next, vone)),
        laws.mf.type2.0,
    );
    let mut q_next = q_next;
    if l.bits(q_out) & live != 0 {
        if l.bits(l.le(l.abs(q_next), l.sp(L::F::max_value()))) & t2 != t2 {
            return None;
        }
        q_next = clamp(l, q_next, vzero, vone);
        cons.count(l, Q_CLAMPED, q_out);
    }
    let q_new = l.sel(laws.mf.type2.0, q_next, q);
    cons.count(
        l,
        Q_REGULARIZED,
        l.and(l.lt(l.abs(big_s), eps), laws.mf.type2.0),
    );
    // Nothing below can fail: the learned MFs made current.
    state.bank = 1 - old;
    for i in 0..I {
        for j in 0..J {
            state.f[i][j] = l.arr(f_new[i][j]);
        }
    }
    state.q = l.arr(q_new);
    state.prev_de = l.arr(de);
    state.has_prev = [one; 4];
    let tau_nn = l.arr(tau_nn);
    // The joints where some guard acted.
    let acted = l.bits(l.or(l.gt(n.sum, vzero), l.gt(cons.sum, vzero))) & live;
    if acted != 0 {
        let (mfs, cons) = (l.whole(n.sum), l.whole(cons.sum));
        for (k, j) in js.iter_mut().enumerate() {
            if bit(acted, k) == 1 {
                let m = Tally::<L::V>::split(mfs[k]);
                let c = Tally::<L::V>::split(cons[k]);
                StepCounts {
                    breakpoint: m[BREAKPOINT as usize],
                    c_bounded: m[C_BOUNDED as usize],
                    alpha_projected: m[ALPHA_PROJECTED as usize],
                    fou_repaired: m[FOU_REPAIRED as usize],
                }
                .add_to::<false>(
                    &mut j.stats,
                    c[F_BOUNDED as usize],
                    c[Q_CLAMPED as usize],
                    c[Q_REGULARIZED as usize],
                );
            }
        }
    }
    Some(core::array::from_fn(|k| tau_nn[k]))
}

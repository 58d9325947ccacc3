//! The sliding-mode learning laws, Eqs. (31)–(40), with the smoothed sign
//! of Eq. (61), integrated by forward Euler at the control period, and the
//! guards of `docs/MODEL.md` §6.

use crate::config::{Config, Guards};
use crate::error::Error;
use crate::firing::Layers;
use crate::kind::Kind;
use crate::membership::{RampRegion, TrapezoidIt2, mf_sign, ramp_in};
use crate::network::Params;
use crate::real::{Real, clamp_counted, clamp_finite, clamp_finite_sym, clamp_moved};

/// How often each guard acted since construction or the last
/// [`reset`](GuardStats::reset). Counters saturate at `u64::MAX`.
///
/// A guard acting on several parameters in one step counts once per
/// parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GuardStats {
    /// Steps where `|S| < ε` in the regularized `q` law (Eq. 40).
    pub q_regularized: u64,
    /// Times `q` was clamped to [0, 1].
    pub q_clamped: u64,
    /// Times a blurring degree was projected onto `[0, ρ c]`.
    pub alpha_projected: u64,
    /// Times a base point was clamped to its bounds.
    pub c_bounded: u64,
    /// Times an MF's FOU was repaired (`|c̄ − c| > α + ᾱ`: both base points
    /// set to their mean, then α projected again).
    pub fou_repaired: u64,
    /// Times a ramp numerator of Eqs. (35)–(38) was within
    /// `breakpoint_tol × c` of zero.
    pub breakpoint: u64,
    /// Times a consequent `f_ij` was clamped to `±f_max`.
    #[cfg_attr(feature = "serde", serde(default))]
    pub f_bounded: u64,
    /// Steps whose learning was frozen because the actuator saturated
    /// ([`Feedback::saturated`](crate::controller::Feedback)).
    #[cfg_attr(feature = "serde", serde(default))]
    pub saturation_frozen: u64,
}

impl GuardStats {
    /// Sets every counter to zero.
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// The sum of all counters.
    pub fn total(&self) -> u64 {
        [
            self.q_regularized,
            self.q_clamped,
            self.alpha_projected,
            self.c_bounded,
            self.fou_repaired,
            self.breakpoint,
            self.f_bounded,
            self.saturation_frozen,
        ]
        .iter()
        .fold(0u64, |a, &b| a.saturating_add(b))
    }
}

impl core::ops::AddAssign for GuardStats {
    /// Adds another set of counters (e.g. to sum the joints of a robot),
    /// saturating like the counters themselves.
    fn add_assign(&mut self, o: Self) {
        let add = |a: &mut u64, b: u64| *a = a.saturating_add(b);
        add(&mut self.q_regularized, o.q_regularized);
        add(&mut self.q_clamped, o.q_clamped);
        add(&mut self.alpha_projected, o.alpha_projected);
        add(&mut self.c_bounded, o.c_bounded);
        add(&mut self.fou_repaired, o.fou_repaired);
        add(&mut self.breakpoint, o.breakpoint);
        add(&mut self.f_bounded, o.f_bounded);
        add(&mut self.saturation_frozen, o.saturation_frozen);
    }
}

/// Smoothed sign of Eq. (61): `τ_PD / (|τ_PD| + δ)`.
#[inline]
pub fn smooth_sign<F: Real>(tau_pd: F, delta: F) -> F {
    tau_pd / (tau_pd.abs() + delta)
}

/// Eqs. (35)–(38): `ċ = −2β c² sgn(τ_PD) μ / N` for a base point `c` whose
/// ramp numerator is `n` (so that `μ = clamp(n / 2c, 0, 1)`), with
/// `beta_sgn = β sgn(τ_PD)`.
///
/// Evaluated in closed form so that it never divides by a vanishing `n`:
/// `−β sgn c` inside the ramp (`0 < n < 2c`), `−2β sgn c² / n` where μ = 1
/// (`n ≥ 2c > 0`), 0 where μ = 0.
#[inline]
pub fn c_rate<F: Real>(c: F, n: F, beta_sgn: F) -> F {
    ramp_and_rate(c, n, beta_sgn, F::zero(), &mut 0).1
}

/// The ramp `μ` of a membership function ([`membership::ramp`], the same
/// bits) and its base point's rate [`c_rate`], adding 1 to `breakpoints`
/// if `n` is a breakpoint (`|n| ≤ tol`, with `tol = breakpoint_tol × c`),
/// from one test of the region `n` is in ([`ramp_in`]): the learning step
/// needs all three, and each float comparison costs four instructions on
/// a Cortex-M4F (`breakpoint_tol < 1`, so `tol < c`).
///
/// [`membership::ramp`]: crate::membership::ramp
#[inline(always)]
pub(crate) fn ramp_and_rate<F: Real>(
    c: F,
    n: F,
    beta_sgn: F,
    tol: F,
    breakpoints: &mut u32,
) -> (F, F) {
    let (mu, region) = ramp_in(n, c, tol, breakpoints);
    let rate = match region {
        RampRegion::Below => F::zero(),
        RampRegion::On => -beta_sgn * c,
        RampRegion::Above => -(beta_sgn + beta_sgn) * c * c / n,
    };
    (mu, rate)
}

/// Layer 2 of one input's `N` MFs as the learning step needs it: the
/// memberships, each base point's rate and how many numerators are
/// breakpoints, from one region test per ramp ([`ramp_and_rate`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Fuzzified<F, const N: usize> {
    /// Lower and upper memberships (what [`fuzzify`](crate::membership::fuzzify) returns).
    pub(crate) mu: ([F; N], [F; N]),
    /// Rates `ċ`, `c̄̇` per MF (Eqs. 35–38).
    dc: [[F; 2]; N],
    /// How many of the numerators are breakpoints (`|N| ≤ breakpoint_tol × c`).
    breakpoints: u32,
}

/// [`Fuzzified`] of input `x` in `mfs`, with `beta_sgn = β sgn(τ_PD)` and
/// the breakpoint tolerance `breakpoint_tol` (a fraction of `c`).
#[inline(always)]
pub(crate) fn fuzzify_for_learning<F: Real, const N: usize>(
    mfs: &[TrapezoidIt2<F>; N],
    x: F,
    beta_sgn: F,
    breakpoint_tol: F,
) -> Fuzzified<F, N> {
    let mut out = Fuzzified {
        mu: ([F::zero(); N], [F::zero(); N]),
        dc: [[F::zero(); 2]; N],
        breakpoints: 0,
    };
    for (k, m) in mfs.iter().enumerate() {
        let s = mf_sign::<F>(k);
        let (n_lower, n_upper) = (m.lower_numerator(s, x), m.upper_numerator(s, x));
        let (tol_lower, tol_upper) = (breakpoint_tol * m.c_lower, breakpoint_tol * m.c_upper);
        let bp = &mut out.breakpoints;
        let (mu_lower, dc_lower) = ramp_and_rate(m.c_lower, n_lower, beta_sgn, tol_lower, bp);
        let (mu_upper, dc_upper) = ramp_and_rate(m.c_upper, n_upper, beta_sgn, tol_upper, bp);
        out.mu.0[k] = mu_lower;
        out.mu.1[k] = mu_upper;
        out.dc[k] = [dc_lower, dc_upper];
    }
    out
}

/// How often each MF guard acted in one learning step: local counters,
/// added to the saturating [`GuardStats`] once at the end of the step
/// ([`add_to`](Self::add_to)) instead of a saturating add in memory per
/// event.
///
/// The packed step (`lanes`) counts in the same struct.
#[derive(Default)]
pub(crate) struct StepCounts {
    pub(crate) breakpoint: u32,
    pub(crate) c_bounded: u32,
    pub(crate) alpha_projected: u32,
    pub(crate) fou_repaired: u32,
}

impl StepCounts {
    /// These counts and the consequents' (`f` bounded, `q` clamped, `q`
    /// regularized) added to `stats`: the one list of which count goes to
    /// which counter.
    ///
    /// `TESTED`: a counter is touched only when its guard acted. Most are
    /// not, most steps, and a 64-bit saturating add is about seven
    /// instructions on the Cortex-M4F against two for the test. Without
    /// it, every counter is added, for a step already known to have
    /// counted something (the joints in lockstep test that once a joint):
    /// on x86-64 a saturating add costs what the test would.
    ///
    /// The consequents' three are arguments, not fields: as fields of this
    /// struct, which the MFs' step updates in memory, they cost the
    /// firmware 5 instructions a joint step.
    #[inline(always)]
    pub(crate) fn add_to<const TESTED: bool>(
        self,
        stats: &mut GuardStats,
        f_bounded: u32,
        q_clamped: u32,
        q_regularized: u32,
    ) {
        let add = |a: &mut u64, b: u32| {
            if !TESTED || b != 0 {
                add_count(a, b);
            }
        };
        add(&mut stats.f_bounded, f_bounded);
        add(&mut stats.breakpoint, self.breakpoint);
        add(&mut stats.c_bounded, self.c_bounded);
        add(&mut stats.alpha_projected, self.alpha_projected);
        add(&mut stats.fou_repaired, self.fou_repaired);
        add(&mut stats.q_clamped, q_clamped);
        add(&mut stats.q_regularized, q_regularized);
    }
}

/// `clamp(a, 0, ρ c)`, the α projection of `docs/MODEL.md` §6, counting
/// when it acted.
#[inline(always)]
fn project_alpha<F: Real>(a: F, c: F, g: &Guards<F>, n: &mut StepCounts) -> F {
    clamp_counted(a, F::zero(), g.alpha_max_ratio * c, &mut n.alpha_projected)
}

/// One Euler step of Eqs. (31)–(38) for the MFs of one input, each MF
/// followed at once by its guards, in order: `c` bounds, α projection,
/// FOU repair (then α projection again, which a zero gap cannot break).
/// Each MF's update reads only its own state before the step, so one pass
/// MF by MF gives what all the updates and then all the guards would.
/// `TYPE2` is the network's [`Kind`] (`true` for [`Kind::Type2`]).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn learn_mfs<F: Real, const N: usize, const TYPE2: bool, const DOWN: bool>(
    mfs: &mut [TrapezoidIt2<F>; N],
    bounds: &[[F; 2]; N],
    fuzzified: &Fuzzified<F, N>,
    x_dot: F,
    dt: F,
    g: &Guards<F>,
    n: &mut StepCounts,
) {
    for (k, (m, &[lo, hi])) in mfs.iter_mut().zip(bounds).enumerate() {
        let s = mf_sign::<F>(k);
        // Eqs. (35)–(38), from the state before the step (computed with
        // the memberships).
        let [dc_lower, dc_upper] = fuzzified.dc[k];
        let (mut a_lower, mut a_upper) = (m.alpha_lower, m.alpha_upper);
        if TYPE2 {
            // Eqs. (31)–(34): they keep each ramp numerator constant.
            let da_lower = dc_lower + s * x_dot;
            let da_upper = -dc_upper - s * x_dot;
            a_lower = a_lower + dt * da_lower;
            a_upper = a_upper + dt * da_upper;
        }
        // The guards. Every rate of Eqs. (35)–(38) has the sign of
        // −β sgn (c > 0, and n > 0 where it divides), and the base points
        // start within their bounds (validated, then kept there), so a
        // base point can cross only the bound it moves towards.
        let c_lower = clamp_moved(m.c_lower + dt * dc_lower, lo, hi, DOWN, &mut n.c_bounded);
        let c_upper = clamp_moved(m.c_upper + dt * dc_upper, lo, hi, DOWN, &mut n.c_bounded);
        // Stored before the FOU test and overwritten only when repaired:
        // built first and stored after it, the two versions were joined
        // before the store (four moves and a jump per MF on the
        // Cortex-M4F).
        *m = TrapezoidIt2 {
            c_lower,
            c_upper,
            alpha_lower: project_alpha(a_lower, c_lower, g, n),
            alpha_upper: project_alpha(a_upper, c_upper, g, n),
        };
        if !m.fou_valid() {
            let mean = (c_lower + c_upper) / F::lit(2.0);
            n.fou_repaired += 1;
            *m = TrapezoidIt2 {
                c_lower: mean,
                c_upper: mean,
                alpha_lower: project_alpha(m.alpha_lower, mean, g, n),
                alpha_upper: project_alpha(m.alpha_upper, mean, g, n),
            };
        }
    }
}

/// The `c` guard's bounds of every MF ([`Config::c_bounds`]): they depend
/// on the configuration only, so a controller computes them once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CBounds<F, const I: usize, const J: usize> {
    /// `[lo, hi]` per MF of `e`.
    pub(crate) e: [[F; 2]; I],
    /// `[lo, hi]` per MF of `ė`.
    pub(crate) de: [[F; 2]; J],
}

impl<F: Real, const I: usize, const J: usize> CBounds<F, I, J> {
    /// The bounds of `cfg`.
    pub(crate) fn of(cfg: &Config<F>) -> Self {
        Self {
            e: core::array::from_fn(|k| cfg.c_bounds(1, k)),
            de: core::array::from_fn(|k| cfg.c_bounds(2, k)),
        }
    }
}

/// What one step of Eqs. (31)–(38) reads besides the MFs themselves.
struct MfStep<'a, F, const I: usize, const J: usize> {
    fuzzified: (&'a Fuzzified<F, I>, &'a Fuzzified<F, J>),
    x_dot: [F; 2],
    dt: F,
}

impl<F: Real, const I: usize, const J: usize> MfStep<'_, F, I, J> {
    /// Both inputs' MFs of a network of kind `TYPE2`, their base points
    /// moving down (`DOWN`, when `β sgn ≥ 0`) or up.
    #[inline(always)]
    fn learn<const TYPE2: bool, const DOWN: bool>(
        &self,
        params: &mut Params<F, I, J>,
        bounds: &CBounds<F, I, J>,
        g: &Guards<F>,
        n: &mut StepCounts,
    ) {
        let (fe, fde) = self.fuzzified;
        let (xd, dt) = (self.x_dot, self.dt);
        learn_mfs::<F, I, TYPE2, DOWN>(&mut params.mf_e, &bounds.e, fe, xd[0], dt, g, n);
        learn_mfs::<F, J, TYPE2, DOWN>(&mut params.mf_de, &bounds.de, fde, xd[1], dt, g, n);
    }
}

/// `Some(x)` as `Ok`, `None` as the overflow of `field` to `value`.
fn finite_or<F: Real>(field: &'static str, checked: Option<F>, value: F) -> Result<F, Error> {
    checked.ok_or(Error::NonFiniteUpdate {
        field,
        value: value.to_f64(),
    })
}

/// `*a = a.saturating_add(b)`: a step's count of a guard added to its
/// counter.
#[inline(always)]
pub(crate) fn add_count(a: &mut u64, b: u32) {
    if cfg!(target_pointer_width = "64") {
        *a = a.saturating_add(u64::from(b));
    } else {
        add_count_by_words(a, b);
    }
}

/// [`add_count`] where a `u64` is two words (the Cortex-M4F): the high
/// word changes only when the low one carries, so the common case is a
/// 32-bit add (8 instructions a joint step fewer there). A 64-bit target
/// adds with saturation in two instructions, and there this version is
/// slower.
#[inline(always)]
fn add_count_by_words(a: &mut u64, b: u32) {
    let (low, carry) = (*a as u32).overflowing_add(b);
    *a = if carry {
        a.saturating_add(u64::from(b))
    } else {
        (*a & !u64::from(u32::MAX)) | u64::from(low)
    };
}

/// The inputs of one learning step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LearnInput<'a, F, const I: usize, const J: usize> {
    /// Layer 2 of the forward pass with its numerators and base point
    /// rates, for `e` and `ė` ([`fuzzify_for_learning`]).
    pub fuzzified: (&'a Fuzzified<F, I>, &'a Fuzzified<F, J>),
    /// `β sgn(τ_PD)` of this step ([`beta_sgn`]).
    pub beta_sgn: F,
    /// `[ẋ1, ẋ2] = [ė, ë]`.
    pub x_dot: [F; 2],
    /// Control period, s.
    pub dt: F,
}

/// `β sgn(τ_PD)` with the smoothed sign of Eq. (61): the factor every
/// learning law of Eqs. (31)–(40) shares.
#[inline(always)]
pub(crate) fn beta_sgn<F: Real>(cfg: &Config<F>, tau_pd: F) -> F {
    cfg.beta * smooth_sign(tau_pd, cfg.delta)
}

/// One forward-Euler step of Eqs. (31)–(40) from `p`, whose forward pass
/// at the current inputs is `layers` (and `input.fuzzified` its layer 2),
/// followed by the guards (`bounds` being `cfg`'s).
///
/// Updates `p` and `stats`, or returns an error and touches neither if the
/// update overflowed.
#[inline(always)]
pub(crate) fn learn<F: Real, const I: usize, const J: usize>(
    params: &mut Params<F, I, J>,
    layers: &Layers<F, I, J>,
    input: LearnInput<'_, F, I, J>,
    cfg: &Config<F>,
    bounds: &CBounds<F, I, J>,
    kind: Kind,
    stats: &mut GuardStats,
) -> Result<(), Error> {
    // The kind tested once, and the laws compiled for each: tested where
    // the laws differ (per MF, and for q), it cost 40 instructions a joint
    // step on the Cortex-M4F, against a second copy of the learning laws'
    // code (2.6 KB there).
    match kind {
        Kind::Type2 => learn_as::<F, I, J, true>(params, layers, input, cfg, bounds, stats),
        Kind::Type1 => learn_as::<F, I, J, false>(params, layers, input, cfg, bounds, stats),
    }
}

/// [`learn`] for a network of kind `TYPE2` (`true` for [`Kind::Type2`]).
#[inline(always)]
// One function on purpose: Eqs. 31–40 in the paper's order, on the hot
// path (one inlined body, no calls between the laws).
fn learn_as<F: Real, const I: usize, const J: usize, const TYPE2: bool>(
    params: &mut Params<F, I, J>,
    layers: &Layers<F, I, J>,
    input: LearnInput<'_, F, I, J>,
    cfg: &Config<F>,
    bounds: &CBounds<F, I, J>,
    stats: &mut GuardStats,
) -> Result<(), Error> {
    let LearnInput {
        fuzzified,
        beta_sgn,
        x_dot,
        dt,
    } = input;

    // Consequents and q first, into locals: they are the only parameters
    // that can overflow with no bound to saturate at, and a rejected step
    // must leave the state untouched. (An overflowing base point or
    // blurring degree, from an input jump so large that ẋ is infinite,
    // saturates at its bound in the guards below.)
    // Eq. (39): ḟ_ij = −β sgn w_ij / D_f with w = q W̃ + (1 − q) W̃̄.
    let q = params.q;
    let one_q = F::one() - q;
    let mut d_f = F::zero();
    let mut big_s = F::zero();
    for i in 0..I {
        for j in 0..J {
            let w = q * layers.w_lower_norm[i][j] + one_q * layers.w_upper_norm[i][j];
            d_f = d_f + w * w;
            big_s =
                big_s + params.f[i][j] * (layers.w_lower_norm[i][j] - layers.w_upper_norm[i][j]);
        }
    }
    let gain = dt * beta_sgn / d_f;
    let mut f = params.f;
    let f_max = cfg.guards.f_max;
    let mut f_bounded = 0u32;
    for i in 0..I {
        for j in 0..J {
            let w = q * layers.w_lower_norm[i][j] + one_q * layers.w_upper_norm[i][j];
            let fij = f[i][j] - gain * w;
            f[i][j] = finite_or("f", clamp_finite_sym(fij, f_max, &mut f_bounded), fij)?;
        }
    }
    // Eq. (40), regularized: q̇ = −β sgn S / (S² + ε²), then clamped to
    // [0, 1]. The type-1 network has S = 0 and no use for q (its q stays
    // the validated one, within [0, 1]).
    let eps = cfg.guards.q_epsilon;
    let mut q_new = q;
    let mut q_regularized = 0;
    let mut q_clamped = 0;
    if TYPE2 {
        let q_next = q - dt * beta_sgn * big_s / (big_s * big_s + eps * eps);
        q_new = finite_or(
            "q",
            clamp_finite(q_next, F::zero(), F::one(), &mut q_clamped),
            q_next,
        )?;
        q_regularized = u32::from(big_s.abs() < eps);
    }

    // Nothing below can fail: update in place.
    params.f = f;
    let g = &cfg.guards;
    let mut n = StepCounts {
        breakpoint: fuzzified.0.breakpoints + fuzzified.1.breakpoints,
        ..StepCounts::default()
    };
    // The direction the base points move in (`clamp_moved`) is fixed for
    // the whole step: tested once, not once per base point.
    let mfs = MfStep {
        fuzzified,
        x_dot,
        dt,
    };
    if beta_sgn >= F::zero() {
        mfs.learn::<TYPE2, true>(params, bounds, g, &mut n);
    } else {
        mfs.learn::<TYPE2, false>(params, bounds, g, &mut n);
    }
    params.q = q_new;
    n.add_to::<true>(stats, f_bounded, q_clamped, q_regularized);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::add_count_by_words;

    /// The two-word add is the saturating add, at every carry and at the
    /// top of the range.
    #[test]
    fn the_two_word_count_add_saturates_as_the_64_bit_one() {
        let lows: [u32; 6] = [0, 1, 2, 0x7fff_ffff, 0xffff_fffe, 0xffff_ffff];
        let highs: [u32; 5] = [0, 1, 0x7fff_ffff, 0xffff_fffe, 0xffff_ffff];
        for high in highs {
            for low in lows {
                let a = (u64::from(high) << 32) | u64::from(low);
                for b in [1, 2, 16, 0x8000_0000, u32::MAX] {
                    let mut by_words = a;
                    add_count_by_words(&mut by_words, b);
                    assert_eq!(by_words, a.saturating_add(u64::from(b)), "{a:#x} + {b:#x}");
                }
            }
        }
    }
}

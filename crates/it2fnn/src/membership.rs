//! Layer 2: fuzzification with the trapezoidal interval type-2 membership
//! functions of Eqs. (10)–(17), in the paper's arrangement.
//!
//! Every MF is a shoulder centred on zero: MF number `k` (1-based, the
//! paper's `i` for `x1` and `j` for `x2`) has the sign `s_k = (−1)^k`, so
//! odd `k` are decreasing shoulders (1 for large negative `x`) and even `k`
//! increasing ones. With that sign the eight piecewise definitions collapse
//! to two formulas (`docs/MODEL.md` §2):
//!
//! ```text
//! lower  μ_k(x) = clamp((c_k − α_k + s_k x) / (2 c_k), 0, 1)   Eqs. (10), (11), (14), (15)
//! upper  μ̄_k(x) = clamp((c̄_k + ᾱ_k + s_k x) / (2 c̄_k), 0, 1)   Eqs. (12), (13), (16), (17)
//! ```
//!
//! The numerators `N = c − α + s x` (lower) and `N̄ = c̄ + ᾱ + s x` (upper)
//! are what the learning laws divide by (Eqs. 35–38), so they are exposed.

use crate::real::Real;

/// The sign `s_k = (−1)^k` of MF number `k`, given its 0-based array index
/// (`index = k − 1`): −1 for the decreasing shoulders (k = 1, 3, 5, …), +1
/// for the increasing ones (k = 2, 4, 6, …).
#[inline]
pub fn mf_sign<F: Real>(index: usize) -> F {
    if index % 2 == 0 { -F::one() } else { F::one() }
}

/// The trapezoid ramp `clamp(n / (2c), 0, 1)` shared by lower, upper and
/// type-1 MFs, given the ramp numerator `n` and half-width `c > 0`.
#[inline]
pub fn ramp<F: Real>(n: F, c: F) -> F {
    ramp_in(n, c, F::zero(), &mut 0).0
}

/// Where a ramp numerator `n` lies: below the ramp (`n ≤ 0`, μ = 0), on
/// it (`0 < n < 2c`), or above it (`n ≥ 2c`, μ = 1). The learning laws of
/// the base points (Eqs. 35–38) take a different form in each.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum RampRegion {
    Below,
    On,
    Above,
}

/// [`ramp`] and the region of `n` it was found in, adding 1 to
/// `breakpoints` if `n` is within `tol ≥ 0` of zero (`|n| ≤ tol`, a
/// breakpoint of the learning laws; `tol < c`), from one test of the
/// region: `n / 2c` is in `(0, 1]` on the ramp and at least 1 above it, so
/// this is `clamp(n / (2c), 0, 1)` to the bit.
///
/// The common case, on the ramp and away from its foot, is tested first:
/// `tol < n < 2c`, two comparisons (each four instructions on a
/// Cortex-M4F) for the region and the breakpoint both. The count is added
/// to in the rarer branches only: returned as a flag and summed, it cost
/// 12 instructions a joint step there.
#[inline(always)]
pub(crate) fn ramp_in<F: Real>(n: F, c: F, tol: F, breakpoints: &mut u32) -> (F, RampRegion) {
    let two_c = c + c;
    if n > tol {
        if n < two_c {
            (n / two_c, RampRegion::On)
        } else {
            (F::one(), RampRegion::Above)
        }
    } else if n <= F::zero() {
        *breakpoints += u32::from(n >= -tol);
        (F::zero(), RampRegion::Below)
    } else if n <= tol {
        // 0 < n ≤ tol < 2c.
        *breakpoints += 1;
        (n / two_c, RampRegion::On)
    } else {
        // A NaN, which fails every comparison, as in `clamp`.
        (F::one(), RampRegion::Above)
    }
}

/// One trapezoidal interval type-2 MF: the base points and blurring degrees
/// of its lower and upper membership functions (Sec. 3.2, layer 2).
///
/// Units are those of the input: rad for the joint error `e`, rad/s for
/// its derivative `ė`.
///
/// The FOU is valid (lower ≤ upper everywhere, and the lower MF is not
/// identically zero) when `c > 0`, `0 ≤ α < c` for both, and
/// `|c̄ − c| ≤ α + ᾱ`. `docs/MODEL.md` §2 states the first two, which suffice
/// while `c = c̄`; the third is needed once the two base points learn apart
/// (Eqs. 35 and 36 move them at different rates when only one of them is
/// saturated), and follows from comparing the two MFs at their breakpoints.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TrapezoidIt2<F> {
    /// Base point of the lower MF, `c` (input units, > 0).
    pub c_lower: F,
    /// Base point of the upper MF, `c̄` (input units, > 0).
    pub c_upper: F,
    /// Blurring degree of the lower MF, `α` (input units, `0 ≤ α < c`).
    pub alpha_lower: F,
    /// Blurring degree of the upper MF, `ᾱ` (input units, `0 ≤ ᾱ < c̄`).
    pub alpha_upper: F,
}

impl<F: Real> TrapezoidIt2<F> {
    /// An MF with equal lower and upper base point `c` and blurring degree
    /// `alpha` on both sides.
    pub fn symmetric(c: F, alpha: F) -> Self {
        Self {
            c_lower: c,
            c_upper: c,
            alpha_lower: alpha,
            alpha_upper: alpha,
        }
    }

    /// Ramp numerator of the lower MF, `N = c − α + s x`.
    #[inline]
    pub fn lower_numerator(&self, sign: F, x: F) -> F {
        self.c_lower - self.alpha_lower + sign * x
    }

    /// Ramp numerator of the upper MF, `N̄ = c̄ + ᾱ + s x`.
    #[inline]
    pub fn upper_numerator(&self, sign: F, x: F) -> F {
        self.c_upper + self.alpha_upper + sign * x
    }

    /// Lower membership `μ(x)` for an MF of sign `sign` (Eqs. 10, 11, 14, 15).
    #[inline]
    pub fn lower(&self, sign: F, x: F) -> F {
        ramp(self.lower_numerator(sign, x), self.c_lower)
    }

    /// Upper membership `μ̄(x)` for an MF of sign `sign` (Eqs. 12, 13, 16, 17).
    #[inline]
    pub fn upper(&self, sign: F, x: F) -> F {
        ramp(self.upper_numerator(sign, x), self.c_upper)
    }

    /// The FOU condition `|c̄ − c| ≤ α + ᾱ` (see the type's docs).
    #[inline]
    pub fn fou_valid(&self) -> bool {
        (self.c_upper - self.c_lower).abs() <= self.alpha_lower + self.alpha_upper
    }
}

/// Lower and upper memberships of one input in all its `N` MFs.
#[inline]
pub fn fuzzify<F: Real, const N: usize>(mfs: &[TrapezoidIt2<F>; N], x: F) -> ([F; N], [F; N]) {
    let mut lower = [F::zero(); N];
    let mut upper = [F::zero(); N];
    for (k, mf) in mfs.iter().enumerate() {
        let s = mf_sign::<F>(k);
        lower[k] = mf.lower(s, x);
        upper[k] = mf.upper(s, x);
    }
    (lower, upper)
}

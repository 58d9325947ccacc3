//! The float types the controller runs on.

use num_traits::Float;

/// A float type the controller can run on: `f32` (Cortex-M4F firmware) or
/// `f64` (simulation).
///
/// Only IEEE-754 basic operations (`+ − × ÷`, comparisons, `abs`) are used
/// by the network and its learning laws, so an `f32` controller gives the
/// same bits on every machine that implements IEEE-754 single precision.
pub trait Real: Float + core::fmt::Debug + Default + Send + Sync + 'static {
    /// Converts an `f64` constant (a default, a literal) to this type,
    /// rounding to nearest.
    fn lit(x: f64) -> Self;
    /// Widens (or keeps) the value as an `f64`, for reports and tests.
    fn to_f64(self) -> f64;
}

impl Real for f32 {
    #[inline]
    fn lit(x: f64) -> Self {
        x as f32
    }
    #[inline]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
}

impl Real for f64 {
    #[inline]
    fn lit(x: f64) -> Self {
        x
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self
    }
}

/// Clamps `x` to `[lo, hi]` (`lo ≤ hi`), adding 1 to `count` when it
/// acted (`x` outside `[lo, hi]`, or NaN): how the guards count. A NaN
/// fails the first comparison and maps to `lo`, so no NaN passes.
///
/// Written with comparisons rather than `max`/`min`: the Cortex-M4F has no
/// `vmaxnm`, so those become calls to `libm::fmaxf`/`fminf` there. Counted
/// from the comparisons the clamp makes anyway (no third compare of the
/// result with `x`: each float compare is four instructions on a
/// Cortex-M4F).
#[inline]
pub(crate) fn clamp_counted<F: Real>(x: F, lo: F, hi: F, count: &mut u32) -> F {
    if x >= lo {
        if x <= hi {
            x
        } else {
            *count += 1;
            hi
        }
    } else {
        *count += 1;
        lo
    }
}

/// [`clamp_counted`] for `x` moved from a value already in `[lo, hi]` in a
/// known direction (`down`: not up): only the bound it moved towards can
/// be crossed, so only that one is compared (one float comparison instead
/// of two; four instructions each on a Cortex-M4F). A NaN maps to the
/// bound it is compared with.
#[inline]
pub(crate) fn clamp_moved<F: Real>(x: F, lo: F, hi: F, down: bool, count: &mut u32) -> F {
    if down {
        if x >= lo {
            x
        } else {
            *count += 1;
            lo
        }
    } else if x <= hi {
        x
    } else {
        *count += 1;
        hi
    }
}

/// [`clamp_counted`] for a value that must also be finite: `Some(x)` for
/// `x` in `[lo, hi]`, `Some` of the bound it crossed (counted) for a finite
/// `x` outside, `None` for an infinity or a NaN. The same bits and counts
/// as a finiteness test followed by [`clamp_counted`], from the two
/// comparisons of the clamp alone on the common path (the finiteness test
/// is four more instructions on a Cortex-M4F, and a value within its
/// bounds is finite).
#[inline(always)]
pub(crate) fn clamp_finite<F: Real>(x: F, lo: F, hi: F, count: &mut u32) -> Option<F> {
    if x >= lo && x <= hi {
        Some(x)
    } else {
        clamp_finite_outside(x, lo, hi, count)
    }
}

/// [`clamp_finite`] for a symmetric range `[−bound, bound]`: one
/// comparison of `|x|` on the common path.
#[inline(always)]
pub(crate) fn clamp_finite_sym<F: Real>(x: F, bound: F, count: &mut u32) -> Option<F> {
    if x.abs() <= bound {
        Some(x)
    } else {
        clamp_finite_outside(x, -bound, bound, count)
    }
}

/// What [`clamp_finite`] does with a value not in `[lo, hi]`. Inlined:
/// out of line, the call made the common path keep its values in
/// registers a call preserves, and cost 17 instructions a joint step on
/// the Cortex-M4F.
#[inline(always)]
fn clamp_finite_outside<F: Real>(x: F, lo: F, hi: F, count: &mut u32) -> Option<F> {
    x.is_finite().then(|| clamp_counted(x, lo, hi, count))
}

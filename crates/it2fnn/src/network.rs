//! The IT2FNN's learned parameters and its forward pass (layers 1–7).

use crate::config::Config;
use crate::error::Error;
use crate::firing::{Layers, infer};
use crate::membership::{TrapezoidIt2, fuzzify};
use crate::real::Real;

/// The learned state of one IT2FNN: antecedents of both inputs, crisp
/// consequents and the type-reduction weight.
///
/// `I` and `J` are the numbers of MFs of the error `e` and of its
/// derivative `ė` (the paper's I and J); there are `I × J` rules.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "F: crate::real::Real + serde::Serialize",
        deserialize = "F: crate::real::Real + serde::Deserialize<'de>"
    ))
)]
pub struct Params<F, const I: usize, const J: usize> {
    /// The MFs of the error `e` = x1 (rad), MF `i + 1` at index `i`.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_arrays"))]
    pub mf_e: [TrapezoidIt2<F>; I],
    /// The MFs of the error rate `ė` = x2 (rad/s).
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_arrays"))]
    pub mf_de: [TrapezoidIt2<F>; J],
    /// Crisp consequents `f_ij` (Eq. 21), N·m.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_arrays::nested"))]
    pub f: [[F; J]; I],
    /// Type-reduction weight `q` of Eq. (28), in [0, 1].
    pub q: F,
}

fn bad<F: Real>(field: &'static str, input: u8, mf: usize, v: F, allowed: &'static str) -> Error {
    Error::InvalidParams {
        field,
        input,
        mf: (mf + 1).min(255) as u8,
        value: v.to_f64(),
        allowed,
    }
}

fn validate_mfs<F: Real, const N: usize>(
    mfs: &[TrapezoidIt2<F>; N],
    input: u8,
    cfg: &Config<F>,
) -> Result<(), Error> {
    let g = &cfg.guards;
    for (k, m) in mfs.iter().enumerate() {
        let [lo, hi] = cfg.c_bounds(input, k);
        for (name, c) in [("c_lower", m.c_lower), ("c_upper", m.c_upper)] {
            if !(c.is_finite() && c >= lo && c <= hi) {
                return Err(bad(
                    name,
                    input,
                    k,
                    c,
                    "[c_min_ratio, c_max_ratio] x initial c",
                ));
            }
        }
        for (name, a, c) in [
            ("alpha_lower", m.alpha_lower, m.c_lower),
            ("alpha_upper", m.alpha_upper, m.c_upper),
        ] {
            if !(a.is_finite() && a >= F::zero() && a <= g.alpha_max_ratio * c) {
                return Err(bad(name, input, k, a, "[0, alpha_max_ratio x c]"));
            }
        }
        if !m.fou_valid() {
            let gap = (m.c_upper - m.c_lower).abs();
            return Err(bad(
                "c_upper - c_lower",
                input,
                k,
                gap,
                "|c_upper - c_lower| <= alpha_lower + alpha_upper",
            ));
        }
    }
    Ok(())
}

impl<F: Real, const I: usize, const J: usize> Params<F, I, J> {
    /// Compile-time check that each input has a decreasing and an
    /// increasing shoulder, which the positive-lower-firing invariant needs.
    const AT_LEAST_TWO_MFS: () = assert!(I >= 2 && J >= 2, "I and J must be at least 2");

    /// The initial network of a configuration (`docs/MODEL.md` §8): MFs nested
    /// in shoulder pairs with `α = alpha0_ratio × c`, all `f = f0`, `q = q0`.
    pub fn initial(cfg: &Config<F>) -> Self {
        let () = Self::AT_LEAST_TWO_MFS;
        let mf = |input: u8, k: usize| {
            let c = cfg.initial_c(input, k);
            TrapezoidIt2::symmetric(c, cfg.alpha0_ratio * c)
        };
        Self {
            mf_e: core::array::from_fn(|k| mf(1, k)),
            mf_de: core::array::from_fn(|k| mf(2, k)),
            f: [[cfg.f0; J]; I],
            q: cfg.q0,
        }
    }

    /// The type-1 network of a configuration: the same, with the FOU
    /// collapsed (`α = ᾱ = 0`, `c = c̄`).
    pub fn initial_type1(cfg: &Config<F>) -> Self {
        let mut p = Self::initial(cfg);
        for m in p.mf_e.iter_mut().chain(p.mf_de.iter_mut()) {
            m.alpha_lower = F::zero();
            m.alpha_upper = F::zero();
        }
        p
    }

    /// Checks that the parameters are finite and inside the region the
    /// guards of `cfg` keep them in: `c` within its bounds, `0 ≤ α ≤ ρ c`,
    /// a valid FOU, `q ∈ [0, 1]`.
    pub fn validate(&self, cfg: &Config<F>) -> Result<(), Error> {
        let () = Self::AT_LEAST_TWO_MFS;
        validate_mfs(&self.mf_e, 1, cfg)?;
        validate_mfs(&self.mf_de, 2, cfg)?;
        for row in &self.f {
            for (j, &f) in row.iter().enumerate() {
                if !f.is_finite() {
                    return Err(bad("f", 0, j, f, "finite values"));
                }
            }
        }
        if !(self.q >= F::zero() && self.q <= F::one()) {
            return Err(bad("q", 0, 0, self.q, "[0, 1]"));
        }
        Ok(())
    }

    /// The forward pass (layers 1–7) at inputs `e` (rad) and `ė` (rad/s),
    /// returning every layer's output.
    ///
    /// The inputs must be finite and the parameters valid (as
    /// [`validate`](Self::validate) checks); the controller guarantees both.
    // Inlined into the step, the layers the learning laws do not read are
    // never stored (docs/PERFORMANCE.md: −50 instructions on x86).
    #[inline]
    pub fn forward(&self, e: F, de: F) -> Layers<F, I, J> {
        let mu_e = fuzzify(&self.mf_e, e);
        let mu_de = fuzzify(&self.mf_de, de);
        infer([e, de], mu_e, mu_de, &self.f, self.q)
    }
}

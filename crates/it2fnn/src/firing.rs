//! Layers 3–7: firing strengths (Eqs. 18–20), crisp consequents (Eq. 21),
//! products (Eqs. 22–23), normalization and left/right points (Eqs. 24–27)
//! and the q-weighted type reduction (Eq. 28).

use crate::real::Real;

/// Every layer's output of one forward pass, for inspection and tests.
///
/// Rule `(i, j)` pairs MF `i + 1` of the error `e` with MF `j + 1` of its
/// derivative `ė` (arrays are 0-based, the paper's indices 1-based).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "F: crate::real::Real + serde::Serialize",
        deserialize = "F: crate::real::Real + serde::Deserialize<'de>"
    ))
)]
pub struct Layers<F, const I: usize, const J: usize> {
    /// Layer 1: the inputs `x1 = e` (rad) and `x2 = ė` (rad/s).
    pub x: [F; 2],
    /// Layer 2: lower memberships of `e`, `μ_1i`.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_arrays"))]
    pub mu_e_lower: [F; I],
    /// Layer 2: upper memberships of `e`, `μ̄_1i`.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_arrays"))]
    pub mu_e_upper: [F; I],
    /// Layer 2: lower memberships of `ė`, `μ_2j`.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_arrays"))]
    pub mu_de_lower: [F; J],
    /// Layer 2: upper memberships of `ė`, `μ̄_2j`.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_arrays"))]
    pub mu_de_upper: [F; J],
    /// Layer 3: lower firing strengths `W_ij` (Eq. 19).
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_arrays::nested"))]
    pub w_lower: [[F; J]; I],
    /// Layer 3: upper firing strengths `W̄_ij` (Eq. 20).
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_arrays::nested"))]
    pub w_upper: [[F; J]; I],
    /// Layer 5: `y_l^ij = f_ij W_ij` (Eq. 22), N·m.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_arrays::nested"))]
    pub y_lower: [[F; J]; I],
    /// Layer 5: `y_r^ij = f_ij W̄_ij` (Eq. 23), N·m.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_arrays::nested"))]
    pub y_upper: [[F; J]; I],
    /// Layer 6: normalized lower strengths `W̃_ij` (Eq. 26); they sum to 1.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_arrays::nested"))]
    pub w_lower_norm: [[F; J]; I],
    /// Layer 6: normalized upper strengths `W̃̄_ij` (Eq. 27); they sum to 1.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_arrays::nested"))]
    pub w_upper_norm: [[F; J]; I],
    /// Layer 6: left end point `y_l = Σ W̃_ij f_ij` (Eq. 24), N·m.
    pub y_l: F,
    /// Layer 6: right end point `y_r = Σ W̃̄_ij f_ij` (Eq. 25), N·m.
    pub y_r: F,
    /// Layer 7: the network output `τ_NN = q y_l + (1 − q) y_r` (Eq. 28), N·m.
    pub tau_nn: F,
}

/// Layers 3–7 from the memberships of layer 2, the consequents `f` (Eq. 21)
/// and the type-reduction weight `q`.
///
/// The caller guarantees that at least one lower firing strength is
/// positive (the valid-FOU invariant), so both normalizations divide by a
/// positive sum.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn infer<F: Real, const I: usize, const J: usize>(
    x: [F; 2],
    mu_e: ([F; I], [F; I]),
    mu_de: ([F; J], [F; J]),
    f: &[[F; J]; I],
    q: F,
) -> Layers<F, I, J> {
    let zero = [[F::zero(); J]; I];
    let mut out = Layers {
        x,
        mu_e_lower: mu_e.0,
        mu_e_upper: mu_e.1,
        mu_de_lower: mu_de.0,
        mu_de_upper: mu_de.1,
        w_lower: zero,
        w_upper: zero,
        y_lower: zero,
        y_upper: zero,
        w_lower_norm: zero,
        w_upper_norm: zero,
        y_l: F::zero(),
        y_r: F::zero(),
        tau_nn: F::zero(),
    };
    let (mut sum_lower, mut sum_upper) = (F::zero(), F::zero());
    for i in 0..I {
        for j in 0..J {
            // Product t-norm (Eqs. 19, 20), then Eqs. (22), (23).
            let wl = mu_e.0[i] * mu_de.0[j];
            let wu = mu_e.1[i] * mu_de.1[j];
            out.w_lower[i][j] = wl;
            out.w_upper[i][j] = wu;
            out.y_lower[i][j] = f[i][j] * wl;
            out.y_upper[i][j] = f[i][j] * wu;
            sum_lower = sum_lower + wl;
            sum_upper = sum_upper + wu;
        }
    }
    // Eqs. (26), (27), then (24), (25). One division per sum, not per rule.
    let (inv_lower, inv_upper) = (F::one() / sum_lower, F::one() / sum_upper);
    for i in 0..I {
        for j in 0..J {
            let nl = out.w_lower[i][j] * inv_lower;
            let nu = out.w_upper[i][j] * inv_upper;
            out.w_lower_norm[i][j] = nl;
            out.w_upper_norm[i][j] = nu;
            out.y_l = out.y_l + nl * f[i][j];
            out.y_r = out.y_r + nu * f[i][j];
        }
    }
    // Eq. (28): type reduction without Karnik–Mendel iterations.
    out.tau_nn = q * out.y_l + (F::one() - q) * out.y_r;
    out
}

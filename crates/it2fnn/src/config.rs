//! Configuration: PD gains, learning rate, initial network and guards,
//! every field with its unit, default, source and allowed range.

use crate::error::Error;
use crate::real::Real;

/// The guards that keep the sliding-mode learning laws well defined where
/// the paper's continuous-time laws break (`docs/MODEL.md` §6).
///
/// Each guard is counted every time it acts, in
/// [`GuardStats`](crate::learning::GuardStats).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "F: crate::real::Real + serde::Serialize",
        deserialize = "F: crate::real::Real + serde::Deserialize<'de>"
    ))
)]
pub struct Guards<F> {
    /// Regularization `ε` of the `q` law, N·m: Eq. (40)'s `1/S` becomes
    /// `S / (S² + ε²)`, since `S = Σ f_ij (W̃_ij − W̃̄_ij)` is 0 at the start
    /// (all `f = 0`). Default 0.1 (`docs/MODEL.md` §6: kept `q` moving inside
    /// (0, 1) in sim 1, where 0.01 left it at a bound 62 % of the time).
    /// Counted as `q_regularized` on steps where `|S| < ε`, i.e. where the
    /// regularized rate is less than half the ideal one. Range: > 0.
    pub q_epsilon: F,
    /// Largest blurring degree as a fraction `ρ` of its base point:
    /// α is projected onto `[0, ρ c]` after each step, since Eqs. (31)–(34)
    /// move α with the input and would leave `0 ≤ α < c`. Default 0.9,
    /// our choice: it keeps every lower MF at least `(1 − ρ)/2 = 0.05` on
    /// its own half-line, so the lower firing sum never vanishes.
    /// Counted as `alpha_projected`. Range: [0, 1).
    pub alpha_max_ratio: F,
    /// Smallest base point, as a fraction of the MF's initial `c`: Eqs.
    /// (35)–(38) grow or shrink `c` exponentially. Default 0.01 (two
    /// decades below the start, our choice). Counted as `c_bounded`.
    /// Range: (0, 1].
    pub c_min_ratio: F,
    /// Largest base point, as a multiple of the MF's initial `c`. Default
    /// 100 (two decades above the start, our choice). Counted as
    /// `c_bounded`. Range: [1, ∞).
    pub c_max_ratio: F,
    /// Tolerance, as a fraction of `c`, within which the ramp numerator
    /// `N = c − α + s x` of Eqs. (35)–(38) counts as zero. There the paper's
    /// quotient `c² μ / N` is 0/0; the crate evaluates it in closed form
    /// (`c/2` inside the ramp, `c²/N` where μ = 1, 0 where μ = 0), so it
    /// never divides by a vanishing `N`, and counts the event as
    /// `breakpoint`. Default 1e-6. Range: [0, 1).
    pub breakpoint_tol: F,
    /// Largest magnitude of a consequent `f_ij`, N·m: Eq. (39) moves every
    /// `f` for as long as `τ_PD` keeps its sign, which a load the actuator
    /// cannot carry makes last forever. `τ_NN` is a weighted mean of the
    /// `f`, so this also bounds the network's torque. Default
    /// [`F_MAX_DEFAULT`] (`docs/MODEL.md` §6 gives the sweep it comes
    /// from). Counted as `f_bounded`. Range: > 0.
    pub f_max: F,
}

/// The default of [`Guards::f_max`], N·m.
pub const F_MAX_DEFAULT: f64 = 100.0;

impl<F: Real> Default for Guards<F> {
    fn default() -> Self {
        Self {
            q_epsilon: F::lit(0.1),
            alpha_max_ratio: F::lit(0.9),
            c_min_ratio: F::lit(0.01),
            c_max_ratio: F::lit(100.0),
            breakpoint_tol: F::lit(1e-6),
            f_max: F::lit(F_MAX_DEFAULT),
        }
    }
}

/// Configuration of one joint's SLIT2FNN (PD + IT2FNN in parallel).
///
/// Defaults are `docs/MODEL.md` §8 unless a field says otherwise.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "F: crate::real::Real + serde::Serialize",
        deserialize = "F: crate::real::Real + serde::Deserialize<'de>"
    ))
)]
pub struct Config<F> {
    /// Proportional gain `K_P` of Eq. (29), N·m/rad. Default 80. Range: ≥ 0.
    pub kp: F,
    /// Derivative gain `K_D` of Eq. (29), N·m·s/rad. Default 5. Range: ≥ 0.
    pub kd: F,
    /// Learning rate `β` of Eqs. (35)–(40), N·m/s: ideally `τ_NN` moves at
    /// `2β` (Eq. 60), and stability needs `β > Ṫ/2`. Default 2.0.
    /// Range: > 0.
    pub beta: F,
    /// Smoothing `δ` of the sign function `τ_PD / (|τ_PD| + δ)` (Eq. 61),
    /// N·m. Default 0.05 (the paper's value). Range: > 0.
    pub delta: F,
    /// Initial base point of the first two MFs of the error `e`, rad.
    /// MFs 2p+1 and 2p+2 start at `(p + 1)` times this value (our
    /// arrangement for more than two MFs: nested shoulder pairs). Default
    /// 0.05. Range: > 0.
    pub c0_e: F,
    /// Initial base point of the first two MFs of `ė`, rad/s; further MFs as
    /// for `c0_e`. Default 0.5. Range: > 0.
    pub c0_de: F,
    /// Initial blurring degree as a fraction of `c` (lower and upper).
    /// Default 0.2. Range: [0, `guards.alpha_max_ratio`].
    pub alpha0_ratio: F,
    /// Initial consequents `f_ij`, N·m. Default 0. Range: finite.
    pub f0: F,
    /// Initial type-reduction weight `q` of Eq. (28). Default 0.5.
    /// Range: [0, 1].
    pub q0: F,
    /// The guards of `docs/MODEL.md` §6.
    pub guards: Guards<F>,
}

impl<F: Real> Default for Config<F> {
    fn default() -> Self {
        Self {
            kp: F::lit(80.0),
            kd: F::lit(5.0),
            beta: F::lit(2.0),
            delta: F::lit(0.05),
            c0_e: F::lit(0.05),
            c0_de: F::lit(0.5),
            alpha0_ratio: F::lit(0.2),
            f0: F::zero(),
            q0: F::lit(0.5),
            guards: Guards::default(),
        }
    }
}

/// Checks `lo ≤ x ≤ hi` (or `<` where `open` says so) and finiteness.
pub(crate) fn check<F: Real>(
    field: &'static str,
    x: F,
    ok: bool,
    allowed: &'static str,
) -> Result<(), Error> {
    if x.is_finite() && ok {
        Ok(())
    } else {
        Err(Error::InvalidConfig {
            field,
            value: x.to_f64(),
            allowed,
        })
    }
}

impl<F: Real> Config<F> {
    /// Checks every field against its documented range.
    ///
    /// ```
    /// let mut cfg = it2fnn::Config::<f64>::default();
    /// assert!(cfg.validate().is_ok());
    /// cfg.beta = -1.0;
    /// let err = cfg.validate().unwrap_err();
    /// assert_eq!(err.to_string(), "invalid configuration: `beta` = -1 is outside (0, inf)");
    /// ```
    pub fn validate(&self) -> Result<(), Error> {
        let z = F::zero();
        let one = F::one();
        let g = &self.guards;
        check("kp", self.kp, self.kp >= z, "[0, inf)")?;
        check("kd", self.kd, self.kd >= z, "[0, inf)")?;
        check("beta", self.beta, self.beta > z, "(0, inf)")?;
        check("delta", self.delta, self.delta > z, "(0, inf)")?;
        check("c0_e", self.c0_e, self.c0_e > z, "(0, inf)")?;
        check("c0_de", self.c0_de, self.c0_de > z, "(0, inf)")?;
        check("f0", self.f0, true, "finite values")?;
        check("q0", self.q0, self.q0 >= z && self.q0 <= one, "[0, 1]")?;
        check("guards.q_epsilon", g.q_epsilon, g.q_epsilon > z, "(0, inf)")?;
        check(
            "guards.alpha_max_ratio",
            g.alpha_max_ratio,
            g.alpha_max_ratio >= z && g.alpha_max_ratio < one,
            "[0, 1)",
        )?;
        check(
            "guards.c_min_ratio",
            g.c_min_ratio,
            g.c_min_ratio > z && g.c_min_ratio <= one,
            "(0, 1]",
        )?;
        check(
            "guards.c_max_ratio",
            g.c_max_ratio,
            g.c_max_ratio >= one,
            "[1, inf)",
        )?;
        check(
            "guards.breakpoint_tol",
            g.breakpoint_tol,
            g.breakpoint_tol >= z && g.breakpoint_tol < one,
            "[0, 1)",
        )?;
        check("guards.f_max", g.f_max, g.f_max > z, "(0, inf) N·m")?;
        check(
            "alpha0_ratio",
            self.alpha0_ratio,
            self.alpha0_ratio >= z && self.alpha0_ratio <= g.alpha_max_ratio,
            "[0, guards.alpha_max_ratio]",
        )?;
        Ok(())
    }

    /// The bounds `[lo, hi]` the `c` guard keeps the base points of MF
    /// `index` (0-based) of input `input` (1 = e, 2 = ė) in:
    /// `c_min_ratio` and `c_max_ratio` times its initial base point.
    pub fn c_bounds(&self, input: u8, index: usize) -> [F; 2] {
        let c_init = self.initial_c(input, index);
        [
            self.guards.c_min_ratio * c_init,
            self.guards.c_max_ratio * c_init,
        ]
    }

    /// Initial base point of MF `index` (0-based) of input `input` (1 = e,
    /// 2 = ė): pairs of shoulders nested at 1, 2, 3, … times `c0`.
    pub fn initial_c(&self, input: u8, index: usize) -> F {
        let c0 = if input == 1 { self.c0_e } else { self.c0_de };
        let pair = F::lit((index / 2) as f64);
        c0 * (F::one() + pair)
    }
}

//! `Slit2fnn`: one joint's PD controller and IT2FNN in parallel (Fig. 6).

use crate::config::Config;
use crate::error::Error;
use crate::firing::{Layers, infer};
use crate::kind::Kind;
use crate::learning::{CBounds, GuardStats, LearnInput, beta_sgn, fuzzify_for_learning, learn};
use crate::network::Params;
use crate::real::Real;

/// What one control step produced, N·m.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Output<F> {
    /// The torque to apply, `τ = τ_PD − τ_NN` (Eq. 30).
    pub tau: F,
    /// The PD term `τ_PD = K_P e + K_D ė` (Eq. 29).
    pub tau_pd: F,
    /// The network's output `τ_NN` (Eq. 28).
    pub tau_nn: F,
}

/// The inputs of [`Slit2fnn::step_feedback`]: the errors, the existing
/// controller's command, and whether the actuator saturated.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Feedback<F> {
    /// The error `e = q_d − q`, rad.
    pub e: F,
    /// Its rate `ė = q̇_d − q̇`, rad/s.
    pub de: F,
    /// The existing controller's command `τ_fb`, N·m.
    pub tau_fb: F,
    /// Whether the actuator did not apply the torque it was last commanded
    /// (it saturated): a drive knows it from its current limit, or from the
    /// applied torque differing from `τ_fb − τ_NN`. Learning is frozen while
    /// it holds (anti-windup).
    pub saturated: bool,
}

/// Everything a controller learned and remembers, to save and restore a run
/// exactly (with the `serde` feature it serializes losslessly; through JSON
/// with `serde_json`, turn on its `float_roundtrip` feature, without which
/// its parser may round the last bit).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "F: crate::real::Real + serde::Serialize",
        deserialize = "F: crate::real::Real + serde::Deserialize<'de>"
    ))
)]
pub struct Snapshot<F, const I: usize, const J: usize> {
    /// Type-2 or type-1.
    pub kind: Kind,
    /// The learned parameters.
    pub params: Params<F, I, J>,
    /// `ė` of the last step (rad/s), used for the next `ë`.
    pub prev_de: Option<F>,
    /// Whether learning was frozen.
    pub frozen: bool,
    /// The guard counters.
    pub stats: GuardStats,
}

/// One joint's self-learning controller: a PD controller and an IT2FNN in
/// parallel, the network learning online with the sliding-mode laws of
/// Eqs. (31)–(40) until it carries the load and `τ_PD → 0`.
///
/// `I` and `J` are the numbers of MFs of the error and of its rate (the
/// defaults, 2 × 2 = 4 rules, are the paper's smallest network).
///
/// The error convention is `e = q_d − q`, `ė = q̇_d − q̇` (`docs/MODEL.md` §1).
///
/// ```
/// use it2fnn::{Config, Slit2fnn};
///
/// let mut ctl = Slit2fnn::<f64>::new(Config::default())?;
/// let out = ctl.step(0.01, 0.0, 1e-3)?;
/// assert_eq!(out.tau_pd, 80.0 * 0.01);      // K_P e, K_P = 80 N·m/rad
/// assert_eq!(out.tau_nn, 0.0);              // all f = 0 at the start
/// assert_eq!(out.tau, out.tau_pd - out.tau_nn);
/// // The network learned from that step: τ_NN moved against τ_PD's sign
/// // (it is subtracted), by about 2β·dt·sgn(τ_PD) (Eq. 60).
/// let next = ctl.step(0.01, 0.0, 1e-3)?;
/// assert!(next.tau_nn < 0.0);
/// # Ok::<(), it2fnn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Slit2fnn<F, const I: usize = 2, const J: usize = 2> {
    // Crate-visible for the joints' step in lockstep (`lockstep`), which
    // steps several controllers' state at once.
    pub(crate) config: Config<F>,
    /// The `c` guard's bounds, from `config` once.
    pub(crate) c_bounds: CBounds<F, I, J>,
    pub(crate) kind: Kind,
    pub(crate) params: Params<F, I, J>,
    initial: Params<F, I, J>,
    /// `ė` of the previous step, for `ẋ2 = ë` by backward difference.
    pub(crate) prev_de: Option<F>,
    pub(crate) frozen: bool,
    pub(crate) stats: GuardStats,
}

fn input<F: Real>(name: &'static str, x: F, ok: bool, allowed: &'static str) -> Result<(), Error> {
    if x.is_finite() && ok {
        Ok(())
    } else {
        Err(Error::InvalidInput {
            input: name,
            value: x.to_f64(),
            allowed,
        })
    }
}

/// The longest step a controller takes, s: `dt` is in `(0, MAX_DT_S]`. A
/// control period is milliseconds; a step of seconds is a caller's unit
/// error (ms for s), and one Euler step of the learning laws over it would
/// move every consequent by `β·dt` at once.
pub const MAX_DT_S: f64 = 1.0;

/// What the drive applies, `τ_fb − τ_NN`, must be a number: checked
/// before anything is learned, so a refused step changes nothing.
fn check_applied<F: Real>(tau_fb: F, tau_nn: F) -> Result<(), Error> {
    input(
        "tau",
        tau_fb - tau_nn,
        true,
        "finite values (τ_fb − τ_NN overflowed)",
    )
}

/// Checks a step's `dt` (s): in `(0, MAX_DT_S]`, as every step does.
pub fn check_dt<F: Real>(dt: F) -> Result<(), Error> {
    let max = F::from(MAX_DT_S).unwrap_or_else(F::one);
    input("dt", dt, dt > F::zero() && dt <= max, "(0, 1] s")
}

impl<F: Real, const I: usize, const J: usize> Slit2fnn<F, I, J> {
    /// A type-2 controller with the initial network of `config`.
    pub fn new(config: Config<F>) -> Result<Self, Error> {
        config.validate()?;
        // The initial network of a valid configuration is valid: c at its
        // initial value lies inside [c_min_ratio, c_max_ratio] × c, and
        // α0 = alpha0_ratio × c ≤ alpha_max_ratio × c.
        Ok(Self::from_valid(
            config,
            Params::initial(&config),
            Kind::Type2,
        ))
    }

    /// The type-1 counterpart: the same network with the FOU collapsed
    /// (`α = ᾱ = 0`, `c = c̄`, so `y_l = y_r` and `q` has no effect) and the
    /// same laws on `c` and `f` (Eqs. 35–39).
    pub fn new_type1(config: Config<F>) -> Result<Self, Error> {
        config.validate()?;
        let p = Params::initial_type1(&config);
        Ok(Self::from_valid(config, p, Kind::Type1))
    }

    /// A type-2 controller starting from (and resetting to) `params`, which
    /// must satisfy [`Params::validate`].
    pub fn with_params(config: Config<F>, params: Params<F, I, J>) -> Result<Self, Error> {
        config.validate()?;
        params.validate(&config)?;
        Ok(Self::from_valid(config, params, Kind::Type2))
    }

    /// The controller of a configuration and parameters already validated.
    fn from_valid(config: Config<F>, params: Params<F, I, J>, kind: Kind) -> Self {
        Self {
            config,
            c_bounds: CBounds::of(&config),
            kind,
            params,
            initial: params,
            prev_de: None,
            frozen: false,
            stats: GuardStats::default(),
        }
    }

    /// One control step at inputs `e` (rad), `ė` (rad/s) after `dt` (s)
    /// since the previous one: computes `τ_PD` (Eq. 29) and `τ_NN` (Eq. 28)
    /// with the current network, then, unless frozen, takes one Euler step
    /// of the learning laws.
    ///
    /// On an error (a non-finite input, `dt` outside `(0, 1]` s
    /// ([`MAX_DT_S`]), an output or an update that would overflow) nothing
    /// is changed.
    #[inline]
    pub fn step(&mut self, e: F, de: F, dt: F) -> Result<Output<F>, Error> {
        self.step_with_saturation(e, de, dt, false)
    }

    /// [`step`](Self::step) told whether the actuator saturated (did not
    /// apply the torque last commanded): while `saturated`, learning is
    /// frozen — anti-windup, as in [`step_feedback`](Self::step_feedback)
    /// with this controller's own PD as the drive — and the step is
    /// counted as `saturation_frozen`. With `saturated` false it is `step`.
    ///
    /// ```
    /// use it2fnn::{Config, Slit2fnn};
    ///
    /// let mut ctl = Slit2fnn::<f64>::new(Config::default())?;
    /// let out = ctl.step_with_saturation(0.01, 0.0, 1e-3, true)?;
    /// assert_eq!(out.tau, 80.0 * 0.01); // the PD, τ_NN still 0
    /// assert_eq!(ctl.stats().saturation_frozen, 1);
    /// assert_eq!(ctl.params().f, [[0.0; 2]; 2]); // nothing learned
    /// # Ok::<(), it2fnn::Error>(())
    /// ```
    pub fn step_with_saturation(
        &mut self,
        e: F,
        de: F,
        dt: F,
        saturated: bool,
    ) -> Result<Output<F>, Error> {
        // A non-finite e or ė makes τ_PD non-finite (K_P, K_D are finite
        // and ≥ 0, and 0 × ∞ is NaN), so one test of τ_PD covers the three
        // on the common path; the inputs are named, in the same order as
        // before, only when it fails.
        let tau_pd = self.config.kp * e + self.config.kd * de;
        if !tau_pd.is_finite() {
            self.check_inputs(e, de)?;
        }
        check_dt(dt)?;
        input(
            "tau_pd",
            tau_pd,
            true,
            "finite values (K_P e + K_D de overflowed)",
        )?;
        let tau_nn = self.learn_beside(e, de, tau_pd, dt, saturated)?;
        Ok(Output {
            tau: tau_pd - tau_nn,
            tau_pd,
            tau_nn,
        })
    }

    /// One step of feedback-error learning beside an existing controller
    /// (a drive's PD, PID or cascade, whatever it is): returns the network's
    /// torque `τ_NN`, N·m — the drive applies `τ_fb − τ_NN` —, and learns
    /// with the drive's command `τ_fb` as the sliding variable of
    /// Eqs. (31)–(40) in place of `τ_PD`, until the network carries the
    /// load and `τ_fb → 0`. [`step`](Self::step) is this with the
    /// controller's own PD as the drive.
    ///
    /// While `fb.saturated` (the actuator did not apply the torque it was
    /// commanded), learning is frozen — anti-windup: a command the actuator
    /// cannot follow would otherwise wind the consequents up — and the
    /// step is counted as `saturation_frozen`.
    ///
    /// ```
    /// use it2fnn::{Config, Feedback, Slit2fnn};
    ///
    /// let mut net = Slit2fnn::<f32>::new(Config::default())?;
    /// let (e, de, dt) = (0.01, 0.0, 1e-3);
    /// let tau_fb = 120.0 * e + 4.0 * de; // the drive's own PD
    /// let tau_nn = net.step_feedback(Feedback { e, de, tau_fb, saturated: false }, dt)?;
    /// let applied = tau_fb - tau_nn;   // N·m to the motor
    /// # let _ = applied;
    /// # Ok::<(), it2fnn::Error>(())
    /// ```
    ///
    /// On an error (a non-finite input, `dt` outside `(0, 1]` s
    /// ([`MAX_DT_S`]), an output or an update that would overflow) nothing
    /// is changed.
    pub fn step_feedback(&mut self, fb: Feedback<F>, dt: F) -> Result<F, Error> {
        self.check_inputs(fb.e, fb.de)?;
        check_dt(dt)?;
        input("tau_fb", fb.tau_fb, true, "finite values")?;
        self.learn_beside(fb.e, fb.de, fb.tau_fb, dt, fb.saturated)
    }

    /// `τ_NN` at `(e, ė)` and, unless frozen or `saturated`, one learning
    /// step with `tau_fb` as the sliding variable. Inputs already checked.
    fn learn_beside(&mut self, e: F, de: F, tau_fb: F, dt: F, saturated: bool) -> Result<F, Error> {
        let tau_nn = if self.frozen || saturated {
            let tau_nn = self.params.forward(e, de).tau_nn;
            check_applied(tau_fb, tau_nn)?;
            if !self.frozen {
                self.stats.saturation_frozen = self.stats.saturation_frozen.saturating_add(1);
            }
            tau_nn
        } else {
            self.learning_step(e, de, tau_fb, dt)?
        };
        self.prev_de = Some(de);
        Ok(tau_nn)
    }

    /// `τ_NN` at `(e, ė)` and one learning step; on an error nothing is
    /// changed. A network of 2 to 4 MFs an input (`f64` or `f32`) on an
    /// x86-64 CPU with AVX2 steps in packed registers (`lanes`), to the
    /// same bits as the scalar code.
    pub(crate) fn learning_step(&mut self, e: F, de: F, tau_fb: F, dt: F) -> Result<F, Error> {
        #[cfg(all(feature = "simd", target_arch = "x86_64"))]
        {
            let dde = self.dde(de, dt);
            if let Some(tau_nn) = crate::packed::try_step(
                &mut self.params,
                &mut self.stats,
                &self.config,
                &self.c_bounds,
                [e, de, dde, tau_fb, dt],
                self.kind == Kind::Type2,
            ) {
                return Ok(tau_nn);
            }
        }
        self.learning_step_scalar(e, de, tau_fb, dt)
    }

    /// `ẋ2 = ë` at `ė` (ẋ1 = x2 = ė exactly): a backward difference over
    /// `dt`, 0 on the first step (docs/MODEL.md §5).
    #[inline(always)]
    pub(crate) fn dde(&self, de: F, dt: F) -> F {
        self.prev_de.map_or(F::zero(), |p| (de - p) / dt)
    }

    /// [`learning_step`](Self::learning_step) by the scalar code, the
    /// definition the packed step (`lanes`) is checked against.
    pub(crate) fn learning_step_scalar(
        &mut self,
        e: F,
        de: F,
        tau_fb: F,
        dt: F,
    ) -> Result<F, Error> {
        // The forward pass with, from the same region tests, what the
        // learning laws need of layer 2 (`fuzzify_for_learning`).
        let b = beta_sgn(&self.config, tau_fb);
        let p = &self.params;
        let tol = self.config.guards.breakpoint_tol;
        let fe = fuzzify_for_learning(&p.mf_e, e, b, tol);
        let fde = fuzzify_for_learning(&p.mf_de, de, b, tol);
        let layers = infer([e, de], fe.mu, fde.mu, &p.f, p.q);
        check_applied(tau_fb, layers.tau_nn)?;
        let dde = self.dde(de, dt);
        let li = LearnInput {
            fuzzified: (&fe, &fde),
            beta_sgn: b,
            x_dot: [de, dde],
            dt,
        };
        learn(
            &mut self.params,
            &layers,
            li,
            &self.config,
            &self.c_bounds,
            self.kind,
            &mut self.stats,
        )?;
        Ok(layers.tau_nn)
    }

    fn check_inputs(&self, e: F, de: F) -> Result<(), Error> {
        input("e", e, true, "finite values")?;
        input("de", de, true, "finite values")
    }

    /// Every layer's output at inputs `e`, `ė`, without learning.
    pub fn forward(&self, e: F, de: F) -> Result<Layers<F, I, J>, Error> {
        self.check_inputs(e, de)?;
        Ok(self.params.forward(e, de))
    }

    /// Stops learning: `step` still returns `τ_NN` of the frozen network.
    pub fn freeze(&mut self) {
        self.frozen = true;
    }

    /// Resumes learning after [`freeze`](Self::freeze).
    pub fn unfreeze(&mut self) {
        self.frozen = false;
    }

    /// Whether learning is frozen.
    pub fn is_frozen(&self) -> bool {
        self.frozen
    }

    /// Returns to the initial network and clears the step history and the
    /// guard counters. Freezing is kept as it is.
    pub fn reset(&mut self) {
        self.params = self.initial;
        self.prev_de = None;
        self.stats.reset();
    }

    /// The learned parameters (copy them to save them; with the `serde`
    /// feature they serialize exactly).
    pub fn params(&self) -> &Params<F, I, J> {
        &self.params
    }

    /// Restores learned parameters saved earlier. They are validated first
    /// (and, for a type-1 controller, must have a collapsed FOU); on an
    /// error the controller is unchanged. The step history is cleared, so
    /// the next step takes `ë = 0`.
    pub fn set_params(&mut self, params: Params<F, I, J>) -> Result<(), Error> {
        params.validate(&self.config)?;
        if self.kind == Kind::Type1 {
            for (input, mfs) in [(1u8, &params.mf_e[..]), (2, &params.mf_de[..])] {
                for (k, m) in mfs.iter().enumerate() {
                    if m.alpha_lower != F::zero()
                        || m.alpha_upper != F::zero()
                        || m.c_lower != m.c_upper
                    {
                        return Err(Error::InvalidParams {
                            field: "alpha (type-1 network)",
                            input,
                            mf: (k + 1).min(255) as u8,
                            value: m.alpha_lower.max(m.alpha_upper).to_f64(),
                            allowed: "alpha = 0 and c_lower = c_upper",
                        });
                    }
                }
            }
        }
        self.params = params;
        self.prev_de = None;
        Ok(())
    }

    /// Everything the controller learned and remembers (see [`Snapshot`]).
    pub fn snapshot(&self) -> Snapshot<F, I, J> {
        Snapshot {
            kind: self.kind,
            params: self.params,
            prev_de: self.prev_de,
            frozen: self.frozen,
            stats: self.stats,
        }
    }

    /// Restores a [`Snapshot`] taken from a controller of the same kind:
    /// afterwards this controller steps exactly as the one it was taken
    /// from. The snapshot is validated first; on an error nothing changes.
    pub fn restore(&mut self, snap: &Snapshot<F, I, J>) -> Result<(), Error> {
        if snap.kind != self.kind {
            return Err(Error::KindMismatch {
                expected: self.kind,
                found: snap.kind,
            });
        }
        if let Some(p) = snap.prev_de {
            input("prev_de", p, true, "finite values")?;
        }
        self.set_params(snap.params)?;
        self.prev_de = snap.prev_de;
        self.frozen = snap.frozen;
        self.stats = snap.stats;
        Ok(())
    }

    /// How often each guard acted.
    pub fn stats(&self) -> &GuardStats {
        &self.stats
    }

    /// Sets the guard counters to zero.
    pub fn reset_stats(&mut self) {
        self.stats.reset();
    }

    /// The configuration.
    pub fn config(&self) -> &Config<F> {
        &self.config
    }

    /// Type-2 or its type-1 counterpart.
    pub fn kind(&self) -> Kind {
        self.kind
    }
}

//! Controllers with a model of the robot, possibly wrong: PD with gravity
//! compensation and computed torque.

use crate::control::controller::{ControlInput, ControlOutput, Controller};
use crate::control::feedback::{Pd, PdGains};
use crate::error::{Error, check};
use crate::model::kinematics::Delta;
use crate::model::params::DeltaParams;
use serde::{Deserialize, Serialize};

fn check_mass_scale(mass_scale: f64) -> Result<(), Error> {
    check("mass_scale", mass_scale, mass_scale > 0.0, "(0, inf)")
}

/// The controller's own model of the robot: the true parameters with every
/// mass scaled by `mass_scale` (checked by the configurations).
fn model(params: &DeltaParams, mass_scale: f64) -> Result<Delta, Error> {
    Delta::new(params.with_mass_scale(mass_scale))
}

/// Settings of [`PdGravity`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PdGravityConfig {
    /// `K_P`, N·m/rad. Default: [`PdGains::default`]'s. Range: ≥ 0.
    pub kp: f64,
    /// `K_D`, N·m·s/rad. Default: [`PdGains::default`]'s. Range: ≥ 0.
    pub kd: f64,
    /// Every mass of the model times this (1 = exact; 1.2 = 20 % heavy).
    /// Default 1. Range: > 0.
    pub mass_scale: f64,
}

impl Default for PdGravityConfig {
    fn default() -> Self {
        let pd = PdGains::default();
        Self {
            kp: pd.kp,
            kd: pd.kd,
            mass_scale: 1.0,
        }
    }
}

impl PdGravityConfig {
    /// Checks the gains and the mass scale.
    pub fn validate(&self) -> Result<(), Error> {
        self.pd().validate()?;
        check_mass_scale(self.mass_scale)
    }

    /// The PD part's gains.
    pub fn pd(&self) -> PdGains {
        PdGains {
            kp: self.kp,
            kd: self.kd,
        }
    }
}

/// PD plus the model's gravity torque at the measured configuration:
/// `τ = K_P e + K_D ė + T_g(q)`.
#[derive(Debug, Clone)]
pub struct PdGravity {
    pd: Pd,
    model: Delta,
    /// The payload the model assumes, kg. Default 0 (it does not know).
    pub payload_estimate_kg: f64,
}

impl PdGravity {
    /// PD with gravity compensation from a model of `params`.
    pub fn new(config: PdGravityConfig, params: &DeltaParams) -> Result<Self, Error> {
        config.validate()?;
        Ok(Self {
            pd: Pd::new(config.pd())?,
            model: model(params, config.mass_scale)?,
            payload_estimate_kg: 0.0,
        })
    }
}

impl Controller for PdGravity {
    fn name(&self) -> &str {
        "pd-gravity"
    }
    fn control(&mut self, i: &ControlInput<'_>) -> Result<ControlOutput, Error> {
        let fb = self.pd.control(i)?.tau;
        let g = self.model.gravity_torque(&i.q, self.payload_estimate_kg)?;
        Ok(ControlOutput {
            tau: fb + g,
            tau_pd: fb,
            tau_nn: -g,
        })
    }
    fn reset(&mut self) {}
}

/// Settings of [`ComputedTorque`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ComputedTorqueConfig {
    /// Natural frequency of the error dynamics, rad/s: `K_P = ω²`,
    /// `K_D = 2ω` (critically damped). Default 40 (our choice: the error
    /// decays as e^{−40 t}). Range: > 0.
    pub omega: f64,
    /// Every mass of the model times this (1 = exact; 1.2 = 20 % heavy).
    /// Default 1. Range: > 0.
    pub mass_scale: f64,
}

impl Default for ComputedTorqueConfig {
    fn default() -> Self {
        Self {
            omega: 40.0,
            mass_scale: 1.0,
        }
    }
}

impl ComputedTorqueConfig {
    /// Checks `omega` and the mass scale.
    pub fn validate(&self) -> Result<(), Error> {
        check("omega", self.omega, self.omega > 0.0, "(0, inf) rad/s")?;
        check_mass_scale(self.mass_scale)
    }
}

/// Computed torque: `τ = A(q) (q̈_d + K_D ė + K_P e) + T_cc q̇ + T_g + F(q̇)`
/// from the controller's model.
#[derive(Debug, Clone)]
pub struct ComputedTorque {
    omega: f64,
    model: Delta,
    /// The payload the model assumes, kg. Default 0.
    pub payload_estimate_kg: f64,
}

impl ComputedTorque {
    /// Computed torque with a model of `params`.
    pub fn new(config: ComputedTorqueConfig, params: &DeltaParams) -> Result<Self, Error> {
        config.validate()?;
        Ok(Self {
            omega: config.omega,
            model: model(params, config.mass_scale)?,
            payload_estimate_kg: 0.0,
        })
    }
}

impl Controller for ComputedTorque {
    fn name(&self) -> &str {
        "computed-torque"
    }
    fn control(&mut self, i: &ControlInput<'_>) -> Result<ControlOutput, Error> {
        let w = self.omega;
        let v = i.reference.qdd + i.de() * (2.0 * w) + i.e() * (w * w);
        let k = self.model.kin(&i.q)?;
        let t = self.model.terms(&k, &i.qd, self.payload_estimate_kg);
        let feedback = t.mass * (i.de() * (2.0 * w) + i.e() * (w * w));
        let tau = t.mass * v + t.coriolis + t.gravity + t.friction;
        Ok(ControlOutput {
            tau,
            tau_pd: feedback,
            tau_nn: feedback - tau,
        })
    }
    fn reset(&mut self) {}
}

//! Feedback controllers on each joint: PD (Eq. 29) and PID with
//! anti-windup, with their gains as run descriptions hold them.

use crate::control::controller::{ControlInput, ControlOutput, Controller};
use crate::error::{Error, check};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// PD gains of Eq. (29). The defaults are the SLIT2FNN's own
/// (`it2fnn::Config::default()`, `docs/MODEL.md` §8): 80 N·m/rad and
/// 5 N·m·s/rad.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PdGains {
    /// `K_P`, N·m/rad. Range: ≥ 0.
    pub kp: f64,
    /// `K_D`, N·m·s/rad. Range: ≥ 0.
    pub kd: f64,
}

impl Default for PdGains {
    fn default() -> Self {
        let c = it2fnn::Config::<f64>::default();
        Self { kp: c.kp, kd: c.kd }
    }
}

impl PdGains {
    /// Checks both gains.
    pub fn validate(&self) -> Result<(), Error> {
        check("kp", self.kp, self.kp >= 0.0, "[0, inf) N·m/rad")?;
        check("kd", self.kd, self.kd >= 0.0, "[0, inf) N·m·s/rad")
    }
}

/// PD on each joint (Eq. 29): `τ = K_P e + K_D ė`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Pd {
    gains: PdGains,
}

impl Pd {
    /// A PD controller with validated gains.
    pub fn new(gains: PdGains) -> Result<Self, Error> {
        gains.validate()?;
        Ok(Self { gains })
    }

    /// Its gains.
    pub fn gains(&self) -> &PdGains {
        &self.gains
    }
}

impl Controller for Pd {
    fn name(&self) -> &str {
        "pd"
    }
    fn control(&mut self, i: &ControlInput<'_>) -> Result<ControlOutput, Error> {
        let tau = i.e() * self.gains.kp + i.de() * self.gains.kd;
        Ok(ControlOutput {
            tau,
            tau_pd: tau,
            tau_nn: Vector3::zeros(),
        })
    }
    fn reset(&mut self) {}
}

/// No controller: zero torque on every joint. Beside a
/// [`Drive`](crate::sim::drive::Drive) the drive alone controls the robot (the
/// baseline a retrofit is measured against).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct NoTorque;

impl Controller for NoTorque {
    fn name(&self) -> &str {
        "none"
    }
    fn control(&mut self, _: &ControlInput<'_>) -> Result<ControlOutput, Error> {
        Ok(ControlOutput::default())
    }
    fn reset(&mut self) {}
}

/// PID gains with a bound on the integral term.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PidGains {
    /// `K_P`, N·m/rad. Default: [`PdGains::default`]'s. Range: ≥ 0.
    pub kp: f64,
    /// `K_I`, N·m/(rad·s). Default 400 (our choice: removes the gravity
    /// offset within about 0.2 s at the default PD gains). Range: ≥ 0.
    pub ki: f64,
    /// `K_D`, N·m·s/rad. Default: [`PdGains::default`]'s. Range: ≥ 0.
    pub kd: f64,
    /// Bound on `|K_I ∫e|`, N·m. Default 20 (our choice: about twice the
    /// largest holding torque with a 5 kg payload). Range: ≥ 0.
    pub integral_limit_nm: f64,
    /// Conditional integration (anti-windup): the integral holds while
    /// the actuator's torque limit cut the last torque in the direction
    /// the error would move it
    /// ([`ControlInput::at_torque_limit`](crate::control::controller::ControlInput::at_torque_limit));
    /// the slew limit does not count. Default off, the integral bounded
    /// only (the earlier results' PID; `docs/RETROFIT.md` measures both).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub conditional_integration: bool,
}

impl Default for PidGains {
    fn default() -> Self {
        let pd = PdGains::default();
        Self {
            kp: pd.kp,
            ki: 400.0,
            kd: pd.kd,
            integral_limit_nm: 20.0,
            conditional_integration: false,
        }
    }
}

impl PidGains {
    /// Checks every gain.
    pub fn validate(&self) -> Result<(), Error> {
        self.pd().validate()?;
        check("ki", self.ki, self.ki >= 0.0, "[0, inf) N·m/(rad·s)")?;
        check(
            "integral_limit_nm",
            self.integral_limit_nm,
            self.integral_limit_nm >= 0.0,
            "[0, inf) N·m",
        )
    }

    /// The proportional and derivative gains.
    pub fn pd(&self) -> PdGains {
        PdGains {
            kp: self.kp,
            kd: self.kd,
        }
    }
}

/// PID on each joint with a clamped integral (anti-windup):
/// `τ = K_P e + K_I ∫e + K_D ė`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Pid {
    gains: PidGains,
    integral: Vector3<f64>,
}

impl Pid {
    /// A PID controller with validated gains.
    pub fn new(gains: PidGains) -> Result<Self, Error> {
        gains.validate()?;
        Ok(Self {
            gains,
            integral: Vector3::zeros(),
        })
    }

    /// Its gains.
    pub fn gains(&self) -> &PidGains {
        &self.gains
    }
}

impl Controller for Pid {
    fn name(&self) -> &str {
        "pid"
    }
    fn control(&mut self, i: &ControlInput<'_>) -> Result<ControlOutput, Error> {
        let g = &self.gains;
        let e = i.e();
        let lim = g.integral_limit_nm;
        let step = e * (g.ki * i.dt);
        for k in 0..3 {
            // Integrating toward the side the limit holds would only wind
            // the integral up.
            let winds_up = f64::from(i.at_torque_limit[k]) * step[k] > 0.0;
            if !(g.conditional_integration && winds_up) {
                self.integral[k] = (self.integral[k] + step[k]).clamp(-lim, lim);
            }
        }
        let tau = e * g.kp + self.integral + i.de() * g.kd;
        Ok(ControlOutput {
            tau,
            tau_pd: tau,
            tau_nn: Vector3::zeros(),
        })
    }
    fn reset(&mut self) {
        self.integral = Vector3::zeros();
    }
    fn integral_term(&self) -> Option<Vector3<f64>> {
        Some(self.integral)
    }
}

//! The `Controller` trait that scenarios call at the control period, and
//! the classical and model-based controllers.

use crate::error::{Error, check};
use crate::kinematics::Delta;
use crate::params::DeltaParams;
use crate::trajectory::JointRef;
use it2fnn::GuardStats;
use nalgebra::Vector3;

/// What a controller sees at one control step.
#[derive(Debug, Clone, Copy)]
pub struct ControlInput<'a> {
    /// Time, s.
    pub t: f64,
    /// Control period, s.
    pub dt: f64,
    /// Measured joint angles, rad (with sensor noise, if any).
    pub q: Vector3<f64>,
    /// Measured joint rates, rad/s.
    pub qd: Vector3<f64>,
    /// The joint reference.
    pub reference: &'a JointRef,
}

impl ControlInput<'_> {
    /// `e = q_d − q`, rad.
    pub fn e(&self) -> Vector3<f64> {
        self.reference.q - self.q
    }
    /// `ė = q̇_d − q̇`, rad/s.
    pub fn de(&self) -> Vector3<f64> {
        self.reference.qd - self.qd
    }
}

/// A controller's torques, N·m, always with `tau = tau_pd − tau_nn` (the
/// sign convention of Eq. 30). Controllers without a learned or model part
/// report all of `tau` as `tau_pd`; model-based ones report their model
/// torque, negated, as `tau_nn`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControlOutput {
    /// The torque to apply.
    pub tau: Vector3<f64>,
    /// The feedback (PD) part.
    pub tau_pd: Vector3<f64>,
    /// The learned part (τ = τ_PD − τ_NN for SLIT2FNN).
    pub tau_nn: Vector3<f64>,
}

/// The learning state of one joint's network, for logs and plots.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointLearning {
    /// The type-reduction weight `q` (Eq. 28).
    pub q: f64,
    /// Smallest and largest base point of the error MFs (lower and upper), rad.
    pub c_e: [f64; 2],
    /// Smallest and largest base point of the error-rate MFs, rad/s.
    pub c_de: [f64; 2],
    /// Smallest and largest blurring degree relative to its base point.
    pub alpha_ratio: [f64; 2],
    /// Smallest and largest consequent `f_ij`, N·m.
    pub f: [f64; 2],
    /// How often each guard acted.
    pub guards: GuardStats,
}

/// A joint-space controller for the three arms, called at the control
/// period.
pub trait Controller: Send {
    /// A short name (`pd`, `slit2fnn`, …).
    fn name(&self) -> &str;
    /// The torques for this step.
    fn control(&mut self, input: &ControlInput<'_>) -> Result<ControlOutput, Error>;
    /// Back to the initial state (learned parameters, integrators).
    fn reset(&mut self);
    /// The learning state of each joint, for controllers that learn.
    fn learning(&self) -> Option<[JointLearning; 3]> {
        None
    }
}

/// PD on each joint (Eq. 29): `τ = K_P e + K_D ė`.
#[derive(Debug, Clone, PartialEq)]
pub struct Pd {
    /// Proportional gain, N·m/rad. Default 80 (NOTES.md §6).
    pub kp: f64,
    /// Derivative gain, N·m·s/rad. Default 5 (NOTES.md §6).
    pub kd: f64,
}

impl Default for Pd {
    fn default() -> Self {
        Self { kp: 80.0, kd: 5.0 }
    }
}

impl Pd {
    /// A validated PD controller.
    pub fn new(kp: f64, kd: f64) -> Result<Self, Error> {
        check("kp", kp, kp >= 0.0, "[0, inf)")?;
        check("kd", kd, kd >= 0.0, "[0, inf)")?;
        Ok(Self { kp, kd })
    }
}

impl Controller for Pd {
    fn name(&self) -> &str {
        "pd"
    }
    fn control(&mut self, i: &ControlInput<'_>) -> Result<ControlOutput, Error> {
        let tau = i.e() * self.kp + i.de() * self.kd;
        Ok(ControlOutput {
            tau,
            tau_pd: tau,
            tau_nn: Vector3::zeros(),
        })
    }
    fn reset(&mut self) {}
}

/// PID on each joint with a clamped integral (anti-windup):
/// `τ = K_P e + K_I ∫e + K_D ė`.
#[derive(Debug, Clone, PartialEq)]
pub struct Pid {
    /// Proportional gain, N·m/rad. Default 80 (as PD).
    pub kp: f64,
    /// Integral gain, N·m/(rad·s). Default 400 (our choice: removes the
    /// gravity offset within about 0.2 s at the default PD gains).
    pub ki: f64,
    /// Derivative gain, N·m·s/rad. Default 5 (as PD).
    pub kd: f64,
    /// Bound on `|K_I ∫e|`, N·m. Default 20 (our choice: about twice the
    /// largest holding torque with a 5 kg payload).
    pub integral_limit_nm: f64,
    integral: Vector3<f64>,
}

impl Default for Pid {
    fn default() -> Self {
        Self {
            kp: 80.0,
            ki: 400.0,
            kd: 5.0,
            integral_limit_nm: 20.0,
            integral: Vector3::zeros(),
        }
    }
}

impl Pid {
    /// A validated PID controller.
    pub fn new(kp: f64, ki: f64, kd: f64, integral_limit_nm: f64) -> Result<Self, Error> {
        check("kp", kp, kp >= 0.0, "[0, inf)")?;
        check("ki", ki, ki >= 0.0, "[0, inf)")?;
        check("kd", kd, kd >= 0.0, "[0, inf)")?;
        check(
            "integral_limit_nm",
            integral_limit_nm,
            integral_limit_nm >= 0.0,
            "[0, inf)",
        )?;
        Ok(Self {
            kp,
            ki,
            kd,
            integral_limit_nm,
            integral: Vector3::zeros(),
        })
    }
}

impl Controller for Pid {
    fn name(&self) -> &str {
        "pid"
    }
    fn control(&mut self, i: &ControlInput<'_>) -> Result<ControlOutput, Error> {
        let e = i.e();
        let lim = self.integral_limit_nm;
        self.integral = (self.integral + e * (self.ki * i.dt)).map(|v| v.clamp(-lim, lim));
        let tau = e * self.kp + self.integral + i.de() * self.kd;
        Ok(ControlOutput {
            tau,
            tau_pd: tau,
            tau_nn: Vector3::zeros(),
        })
    }
    fn reset(&mut self) {
        self.integral = Vector3::zeros();
    }
}

/// The controller's own model of the robot, possibly wrong: the true
/// parameters with every mass scaled by `mass_scale` and a payload
/// estimate.
fn model(params: &DeltaParams, mass_scale: f64) -> Result<Delta, Error> {
    check("mass_scale", mass_scale, mass_scale > 0.0, "(0, inf)")?;
    Delta::new(params.with_mass_scale(mass_scale))
}

/// PD plus the model's gravity torque at the measured configuration:
/// `τ = K_P e + K_D ė + T_g(q)`.
#[derive(Debug, Clone)]
pub struct PdGravity {
    /// The PD part.
    pub pd: Pd,
    model: Delta,
    /// The payload the model assumes, kg. Default 0 (it does not know).
    pub payload_estimate_kg: f64,
}

impl PdGravity {
    /// PD with gravity compensation from `params` with masses scaled by
    /// `mass_scale` (1 = exact model).
    pub fn new(pd: Pd, params: &DeltaParams, mass_scale: f64) -> Result<Self, Error> {
        Ok(Self {
            pd,
            model: model(params, mass_scale)?,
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

/// Computed torque: `τ = A(q) (q̈_d + K_D ė + K_P e) + T_cc q̇ + T_g + F(q̇)`
/// from the controller's model.
#[derive(Debug, Clone)]
pub struct ComputedTorque {
    /// Natural frequency of the error dynamics, rad/s: `K_P = ω²`,
    /// `K_D = 2ω` (critically damped). Default 40 (our choice: the error
    /// decays as e^{−40 t}).
    pub omega: f64,
    model: Delta,
    /// The payload the model assumes, kg. Default 0.
    pub payload_estimate_kg: f64,
}

impl ComputedTorque {
    /// Computed torque with error dynamics of natural frequency `omega`
    /// rad/s and a model with masses scaled by `mass_scale` (1 = exact;
    /// 1.2 = 20 % too heavy).
    pub fn new(omega: f64, params: &DeltaParams, mass_scale: f64) -> Result<Self, Error> {
        check("omega", omega, omega > 0.0, "(0, inf)")?;
        Ok(Self {
            omega,
            model: model(params, mass_scale)?,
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

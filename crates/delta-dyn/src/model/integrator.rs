//! Fixed-step integrators of the robot's state under a held torque.

use crate::error::Error;
use crate::model::kinematics::Delta;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Joint angles and rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Joint angles, rad.
    pub q: Vector3<f64>,
    /// Joint rates, rad/s.
    pub qd: Vector3<f64>,
}

/// Which fixed-step method advances the plant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Integrator {
    /// Classical fourth-order Runge–Kutta (default).
    #[default]
    Rk4,
    /// Semi-implicit (symplectic) Euler: q̇ first, then q with the new q̇.
    SemiImplicitEuler,
}

impl Integrator {
    /// Advances `s` by `dt` seconds with the torque `tau` held (zero-order
    /// hold) and `payload_kg` on the platform.
    pub fn step(
        &self,
        robot: &Delta,
        s: &State,
        tau: &Vector3<f64>,
        payload_kg: f64,
        dt: f64,
    ) -> Result<State, Error> {
        Ok(self.step_and_position(robot, s, tau, payload_kg, dt)?.0)
    }

    /// As [`step`](Self::step), also returning the tool-centre point at
    /// `s` (m), which the first evaluation of the dynamics computes anyway.
    pub fn step_and_position(
        &self,
        robot: &Delta,
        s: &State,
        tau: &Vector3<f64>,
        payload_kg: f64,
        dt: f64,
    ) -> Result<(State, Vector3<f64>), Error> {
        let acc =
            |q: &Vector3<f64>, qd: &Vector3<f64>| robot.forward_dynamics(q, qd, tau, payload_kg);
        let (a0, x0) = robot.forward_dynamics_and_position(&s.q, &s.qd, tau, payload_kg)?;
        let state = match self {
            Integrator::Rk4 => {
                let k1v = s.qd;
                let k1a = a0;
                let k2v = s.qd + k1a * (0.5 * dt);
                let k2a = acc(&(s.q + k1v * (0.5 * dt)), &k2v)?;
                let k3v = s.qd + k2a * (0.5 * dt);
                let k3a = acc(&(s.q + k2v * (0.5 * dt)), &k3v)?;
                let k4v = s.qd + k3a * dt;
                let k4a = acc(&(s.q + k3v * dt), &k4v)?;
                State {
                    q: s.q + (k1v + (k2v + k3v) * 2.0 + k4v) * (dt / 6.0),
                    qd: s.qd + (k1a + (k2a + k3a) * 2.0 + k4a) * (dt / 6.0),
                }
            }
            Integrator::SemiImplicitEuler => {
                let qd = s.qd + a0 * dt;
                State {
                    q: s.q + qd * dt,
                    qd,
                }
            }
        };
        Ok((state, x0))
    }
}

//! Codourey's virtual-work dynamics (paper Eqs. 2–4):
//!
//! ```text
//! τ = A(q) q̈ + T_cc q̇ + T_g + F_v q̇ + F_c sgn(q̇)
//! A = I_L + m_n JᵀJ,   T_cc q̇ = m_n Jᵀ (J̇ q̇),   T_g = −Jᵀ G_n − G_L
//! ```
//!
//! with `I_L` the arm inertia (rod, motor, elbow point mass), `m_n` the
//! platform mass with its forearm share and the payload, `G_n = −m_n g ẑ`,
//! and `G_L` the generalized gravity force of the arms and elbows. `T_cc`
//! is `Jᵀ m_n J̇` (`docs/MODEL.md` §7: the paper prints `J`). This is exact
//! Lagrangian mechanics for rigid arms, point masses at the elbows and a
//! point mass at the platform, so it conserves `½ q̇ᵀ A q̇ + V` without
//! friction.

use crate::error::{Error, check};
use crate::{Delta, KinState};
use nalgebra::{Matrix3, Vector3};

/// Checks a payload mass (named `field` in the error): finite and ≥ 0 kg.
/// The one payload check of runs and of direct model calls; the dynamics
/// themselves do not repeat it on the hot path.
pub fn check_payload(field: &'static str, kg: f64) -> Result<(), Error> {
    check(field, kg, kg >= 0.0, "[0, inf) kg")
}

/// The terms of the equation of motion at one state, N·m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynTerms {
    /// Mass matrix `A(q)`, kg·m².
    pub mass: Matrix3<f64>,
    /// Coriolis/centripetal torque `Jᵀ m_n J̇ q̇`.
    pub coriolis: Vector3<f64>,
    /// Gravity torque `T_g` (the torque that holds the robot still is
    /// `T_g` plus friction at rest, i.e. `T_g`).
    pub gravity: Vector3<f64>,
    /// Friction torque `F_v q̇ + F_c q̇ / √(q̇² + ω_s²)`.
    pub friction: Vector3<f64>,
}

impl Delta {
    /// Platform mass with its forearm share and the payload, kg.
    pub fn moving_mass(&self, payload_kg: f64) -> f64 {
        self.params().platform_effective_mass() + payload_kg
    }

    /// Joint friction `F_v q̇ + F_c q̇ / √(q̇² + ω_s²)`, N·m: the Coulomb sign
    /// is smoothed within a few `coulomb_smoothing_rad_s` of rest (see
    /// [`DeltaParams`](crate::DeltaParams)) and within 0.5 % of exact beyond
    /// 10 ω_s. (An algebraic sigmoid: a third of the cost of `tanh`, which
    /// the integrator evaluates 12 times per control step.)
    pub fn friction(&self, qd: &Vector3<f64>) -> Vector3<f64> {
        let p = self.params();
        let ws2 = p.coulomb_smoothing_rad_s * p.coulomb_smoothing_rad_s;
        qd.map(|w| p.viscous_friction_nms * w + p.coulomb_friction_nm * w / (w * w + ws2).sqrt())
    }

    /// Generalized gravity force of the arms and elbows, `G_L`, N·m, from
    /// `cos q`.
    fn arm_gravity(&self, cos_q: &Vector3<f64>) -> Vector3<f64> {
        let p = self.params();
        let w = p.gravity_m_s2 * p.arm_length_m * (0.5 * p.arm_mass_kg + p.elbow_effective_mass());
        cos_q * w
    }

    /// All terms of the equation of motion at `(q, q̇)` given the kinematics
    /// `k` at `q`.
    pub fn terms(&self, k: &KinState, qd: &Vector3<f64>, payload_kg: f64) -> DynTerms {
        let p = self.params();
        let mn = self.moving_mass(payload_kg);
        let jt = k.j.transpose();
        let mass = Matrix3::from_diagonal_element(p.arm_inertia()) + jt * k.j * mn;
        let coriolis = jt * k.jdot_qdot(qd) * mn;
        // T_g = −Jᵀ G_n − G_L with G_n = −m_n g ẑ.
        let gravity = jt * Vector3::new(0.0, 0.0, mn * p.gravity_m_s2) - self.arm_gravity(&k.cos_q);
        DynTerms {
            mass,
            coriolis,
            gravity,
            friction: self.friction(qd),
        }
    }

    /// The mass matrix `A(q)`, kg·m².
    pub fn mass_matrix(&self, q: &Vector3<f64>, payload_kg: f64) -> Result<Matrix3<f64>, Error> {
        Ok(self
            .terms(&self.kin(q)?, &Vector3::zeros(), payload_kg)
            .mass)
    }

    /// The gravity torque `T_g(q)`, N·m: the torque that holds the robot
    /// at rest at `q`.
    pub fn gravity_torque(&self, q: &Vector3<f64>, payload_kg: f64) -> Result<Vector3<f64>, Error> {
        Ok(self
            .terms(&self.kin(q)?, &Vector3::zeros(), payload_kg)
            .gravity)
    }

    /// The Coriolis/centripetal torque `Jᵀ m_n J̇ q̇`, N·m.
    pub fn coriolis_torque(
        &self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        payload_kg: f64,
    ) -> Result<Vector3<f64>, Error> {
        Ok(self.terms(&self.kin(q)?, qd, payload_kg).coriolis)
    }

    /// `τ(q, q̇, q̈)` (Eq. 4), N·m.
    pub fn inverse_dynamics(
        &self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        qdd: &Vector3<f64>,
        payload_kg: f64,
    ) -> Result<Vector3<f64>, Error> {
        let t = self.terms(&self.kin(q)?, qd, payload_kg);
        Ok(t.mass * qdd + t.coriolis + t.gravity + t.friction)
    }

    /// `q̈(q, q̇, τ)` (Eq. 4 solved for q̈), rad/s².
    pub fn forward_dynamics(
        &self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        tau: &Vector3<f64>,
        payload_kg: f64,
    ) -> Result<Vector3<f64>, Error> {
        let t = self.terms(&self.kin(q)?, qd, payload_kg);
        let rhs = tau - t.coriolis - t.gravity - t.friction;
        // A is symmetric positive definite (I_L > 0 on the diagonal).
        let chol = t.mass.cholesky().ok_or(Error::Singular {
            condition: f64::INFINITY,
            limit: self.params().max_condition,
        })?;
        let qdd = chol.solve(&rhs);
        if qdd.iter().all(|v| v.is_finite()) {
            Ok(qdd)
        } else {
            // Only next to a parallel singularity, where J blows up.
            Err(Error::Singular {
                condition: f64::INFINITY,
                limit: self.params().max_condition,
            })
        }
    }
}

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
use crate::model::kinematics::{Arms, Delta, KinState};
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
        self.lumped.platform_mass + payload_kg
    }

    /// Joint friction `F_v q̇ + F_c q̇ / √(q̇² + ω_s²)`, N·m: the Coulomb sign
    /// is smoothed within a few `coulomb_smoothing_rad_s` of rest (see
    /// [`DeltaParams`](crate::model::params::DeltaParams)) and within 0.5 % of exact beyond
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
        cos_q * self.lumped.arm_weight
    }

    /// All terms of the equation of motion at `(q, q̇)` given the kinematics
    /// `k` at `q`.
    pub fn terms(&self, k: &KinState, qd: &Vector3<f64>, payload_kg: f64) -> DynTerms {
        let p = self.params();
        let mn = self.moving_mass(payload_kg);
        let jt = k.j.transpose();
        let mass = Matrix3::from_diagonal_element(self.lumped.arm_inertia) + jt * k.j * mn;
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
    ///
    /// Solved without forming `J`, `S⁻¹` or `A`: the same mechanics with the
    /// forearm forces `λ` as unknowns. The arms obey `I_L q̈ = τ' + D λ`
    /// with `τ' = τ − F(q̇) + G_L`, the platform `m_n Ẍ = −m_n g ẑ − Sᵀ λ`,
    /// and the chain `S Ẍ = D q̈ + c` (the derivative of `S Ẋ = D q̇`, with
    /// `c_i = s_i · E_i'' q̇_i² − |Ẋ − E_i' q̇_i|²`), so
    ///
    /// ```text
    /// (S Sᵀ / m_n + D² / I_L) λ = −(D τ' / I_L + c + g S ẑ),   q̈ = (τ' + D λ) / I_L
    /// ```
    ///
    /// a symmetric positive definite 3×3 system and `Ẋ` by Cramer's rule
    /// (`S⁻¹`'s columns are `s_1 × s_2`, `s_2 × s_0`, `s_0 × s_1` over
    /// `det S`). Eliminating `λ` gives back `A q̈ = τ − T_cc q̇ − T_g − F`
    /// (Eqs. 2–4); this form takes a quarter fewer instructions and 2
    /// divisions instead of 29, about 40 % less time (`docs/PERFORMANCE.md`),
    /// and agrees with it to rounding (`crates/delta-dyn/tests/test_dynamics.rs`).
    pub fn forward_dynamics(
        &self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        tau: &Vector3<f64>,
        payload_kg: f64,
    ) -> Result<Vector3<f64>, Error> {
        Ok(self
            .forward_dynamics_and_position(q, qd, tau, payload_kg)?
            .0)
    }

    /// As [`forward_dynamics`](Self::forward_dynamics), also returning the
    /// tool-centre point at `q` (m), which it computes on the way.
    pub fn forward_dynamics_and_position(
        &self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        tau: &Vector3<f64>,
        payload_kg: f64,
    ) -> Result<(Vector3<f64>, Vector3<f64>), Error> {
        let p = self.params();
        let sc = crate::model::kinematics::joint_sin_cos(q);
        let x = self.fk_sc(q, &sc)?;
        let arms = self.arms(&x, &sc);
        let Arms { s, d, .. } = arms;
        let (mn, il) = (self.moving_mass(payload_kg), self.lumped.arm_inertia);
        let singular = || Error::Singular {
            condition: f64::INFINITY,
            limit: p.max_condition,
        };
        // Ẋ = S⁻¹ D q̇ by Cramer's rule.
        let (cols, det) = arms.s_inverse_columns();
        if det == 0.0 {
            return Err(singular());
        }
        // Two divisions in all (here and for λ): a division costs as much
        // as ten products on the hot path.
        let xd = (cols[0] * (d[0] * qd[0]) + cols[1] * (d[1] * qd[1]) + cols[2] * (d[2] * qd[2]))
            * (1.0 / det);
        let g = p.gravity_m_s2;
        let tp =
            tau - self.friction(qd) + self.arm_gravity(&Vector3::new(sc[0].1, sc[1].1, sc[2].1));
        // The system times m_n I_L: (I_L S Sᵀ + m_n D²) λ =
        // −m_n (D τ' + I_L (c + g S ẑ)), the same λ without dividing.
        let rhs = Vector3::from_fn(|i, _| {
            let c = arms.chain_term(i, &xd, qd[i]);
            -mn * (d[i] * tp[i] + il * (c + g * s[i].z))
        });
        // M is symmetric positive definite (S regular): solved through its
        // adjugate.
        let m = |i: usize, j: usize| il * s[i].dot(&s[j]);
        let (m00, m11, m22) = (
            m(0, 0) + mn * d[0] * d[0],
            m(1, 1) + mn * d[1] * d[1],
            m(2, 2) + mn * d[2] * d[2],
        );
        let (m01, m02, m12) = (m(0, 1), m(0, 2), m(1, 2));
        let (a, b, c) = (
            m11 * m22 - m12 * m12,
            m02 * m12 - m01 * m22,
            m01 * m12 - m02 * m11,
        );
        let (e, f, h) = (
            m00 * m22 - m02 * m02,
            m01 * m02 - m00 * m12,
            m00 * m11 - m01 * m01,
        );
        let det_m = m00 * a + m01 * b + m02 * c;
        if !(det_m > 0.0) {
            return Err(singular());
        }
        let lambda = Vector3::new(
            a * rhs[0] + b * rhs[1] + c * rhs[2],
            b * rhs[0] + e * rhs[1] + f * rhs[2],
            c * rhs[0] + f * rhs[1] + h * rhs[2],
        ) * (1.0 / det_m);
        let qdd = (tp + d.component_mul(&lambda)) * self.lumped.inv_arm_inertia;
        if qdd.iter().all(|v| v.is_finite()) {
            Ok((qdd, x))
        } else {
            // Only next to a parallel singularity, where J blows up.
            Err(singular())
        }
    }
}

//! Closed-form inverse and forward kinematics, the Jacobian `Ẋ = J q̇` and
//! the velocity product `J̇ q̇`.
//!
//! Arm `i` has the horizontal unit vector `u_i` (its plane), its shoulder
//! at `R u_i` and its elbow at `E_i = (R + L_a cos q_i) u_i − L_a sin q_i ẑ`.
//! The forearm vector `s_i = X + r u_i − E_i` has length `L_b`; its time
//! derivative gives `s_iᵀ Ẋ = (s_i · E_i') q̇_i`, i.e. `S Ẋ = D q̇` with the
//! rows `s_iᵀ` in `S` and `D = diag(s_i · E_i')`, so `J = S⁻¹ D`.

use crate::error::Error;
use crate::model::params::{DeltaParams, HOME};
use nalgebra::{Matrix3, Vector3};

/// A validated Delta robot: its parameters and the quantities derived from
/// them once.
#[derive(Debug, Clone, PartialEq)]
pub struct Delta {
    params: DeltaParams,
    /// Horizontal unit vector of each arm's plane.
    u: [Vector3<f64>; 3],
    /// Lateral unit vector of each arm's plane, `ẑ × u`.
    v: [Vector3<f64>; 3],
    /// The lumped masses the dynamics use at every evaluation.
    pub(crate) lumped: Lumped,
}

/// The lumped-mass constants of the dynamics, computed once from the
/// parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Lumped {
    /// `I_L`, kg·m² ([`DeltaParams::arm_inertia`]).
    pub arm_inertia: f64,
    /// `1 / I_L`, 1/(kg·m²).
    pub inv_arm_inertia: f64,
    /// The platform's effective mass without payload, kg.
    pub platform_mass: f64,
    /// `g L_a (m_a / 2 + m_e)`: `G_L = w cos q`, N·m.
    pub arm_weight: f64,
}

/// The kinematic quantities at one configuration, shared by the Jacobian
/// and the dynamics so that they are computed once per evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KinState {
    /// Joint angles, rad.
    pub q: Vector3<f64>,
    /// Tool-centre point, m.
    pub x: Vector3<f64>,
    /// Forearm vectors `s_i` (platform joint minus elbow), m.
    pub s: [Vector3<f64>; 3],
    /// Elbow velocity per unit joint rate, `∂E_i/∂q_i`, m/rad.
    pub de: [Vector3<f64>; 3],
    /// Its derivative `∂²E_i/∂q_i²`, m/rad².
    pub dde: [Vector3<f64>; 3],
    /// The Jacobian `J = S⁻¹ D`, m/rad.
    pub j: Matrix3<f64>,
    /// `S⁻¹`, 1/m.
    pub s_inv: Matrix3<f64>,
    /// `cos q_i`, kept for the gravity term.
    pub cos_q: Vector3<f64>,
}

impl KinState {
    /// `J̇ q̇` (m/s²) from the closed form: differentiating `S Ẋ = D q̇` gives
    /// `S (J̇ q̇)_i = s_i · E_i'' q̇_i² − |ṡ_i|²` with `ṡ_i = Ẋ − E_i' q̇_i`.
    pub fn jdot_qdot(&self, qd: &Vector3<f64>) -> Vector3<f64> {
        let xd = self.j * qd;
        let rhs = Vector3::from_fn(|i, _| {
            let sd = xd - self.de[i] * qd[i];
            self.s[i].dot(&self.dde[i]) * qd[i] * qd[i] - sd.norm_squared()
        });
        self.s_inv * rhs
    }

    /// `J⁻¹ v` without inverting `J`: `(s_i · v) / (s_i · E_i')` (joint rates
    /// from a tool-centre velocity, rad/s per m/s).
    pub fn solve_joint(&self, v: &Vector3<f64>) -> Vector3<f64> {
        Vector3::from_fn(|i, _| self.s[i].dot(v) / self.s[i].dot(&self.de[i]))
    }

    /// The Frobenius condition number `‖J‖_F ‖J⁻¹‖_F` (∞ when singular),
    /// with `J⁻¹ = D⁻¹ S`: row `i` of `J⁻¹` is `s_i / (s_i · E_i')`.
    pub fn condition(&self) -> f64 {
        let d = Vector3::from_fn(|i, _| self.s[i].dot(&self.de[i]));
        Arms {
            s: self.s,
            de: self.de,
            dde: self.dde,
            d,
        }
        .condition()
    }
}

/// The per-arm vectors of one configuration: what the Jacobian, its
/// derivative and the dynamics are made of.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Arms {
    /// Forearm vectors `s_i`, m.
    pub s: [Vector3<f64>; 3],
    /// `∂E_i/∂q_i`, m/rad.
    pub de: [Vector3<f64>; 3],
    /// `∂²E_i/∂q_i²`, m/rad².
    pub dde: [Vector3<f64>; 3],
    /// `D = diag(s_i · E_i')`, m²/rad.
    pub d: Vector3<f64>,
}

impl Arms {
    /// `S⁻¹` by Cramer's rule: its columns `s_1 × s_2`, `s_2 × s_0`,
    /// `s_0 × s_1` (still to be divided by `det S`) and `det S`.
    pub(crate) fn s_inverse_columns(&self) -> ([Vector3<f64>; 3], f64) {
        let s = &self.s;
        let cols = [s[1].cross(&s[2]), s[2].cross(&s[0]), s[0].cross(&s[1])];
        let det = s[0].dot(&cols[0]);
        (cols, det)
    }

    /// `c_i = s_i · E_i'' q̇_i² − |Ẋ − E_i' q̇_i|²`, the velocity term of the
    /// chain's acceleration `S Ẍ = D q̈ + c`, for arm `i` at rate `qd_i`
    /// with the tool-centre velocity `xd`.
    pub(crate) fn chain_term(&self, i: usize, xd: &Vector3<f64>, qd_i: f64) -> f64 {
        let sd = xd - self.de[i] * qd_i;
        self.s[i].dot(&self.dde[i]) * qd_i * qd_i - sd.norm_squared()
    }

    /// The Frobenius condition number `‖J‖_F ‖J⁻¹‖_F` (∞ when singular)
    /// without forming `J`: `J = S⁻¹ D` has the columns
    /// `(s_1 × s_2) d_0 / det S`, … (Cramer's rule) and `J⁻¹ = D⁻¹ S` the
    /// rows `s_i / d_i`.
    pub(crate) fn condition(&self) -> f64 {
        let s = &self.s;
        let (cols, det) = self.s_inverse_columns();
        let j_sq: f64 = (0..3)
            .map(|i| cols[i].norm_squared() * self.d[i] * self.d[i])
            .sum::<f64>()
            / (det * det);
        let inv_sq: f64 = (0..3)
            .map(|i| s[i].norm_squared() / (self.d[i] * self.d[i]))
            .sum();
        let c = (j_sq * inv_sq).sqrt();
        if c.is_finite() { c } else { f64::INFINITY }
    }
}

impl Delta {
    /// Validates `params` and checks that the home (0, 0, −0.6769) m is
    /// reachable, inside the joint limits and well conditioned.
    pub fn new(params: DeltaParams) -> Result<Self, Error> {
        params.validate()?;
        let frame = |deg: f64| {
            let (s, c) = deg.to_radians().sin_cos();
            (Vector3::new(c, s, 0.0), Vector3::new(-s, c, 0.0))
        };
        let [f0, f1, f2] = params.shoulder_angles_deg.map(frame);
        let lumped = Lumped {
            arm_inertia: params.arm_inertia(),
            inv_arm_inertia: 1.0 / params.arm_inertia(),
            platform_mass: params.platform_effective_mass(),
            arm_weight: params.gravity_m_s2
                * params.arm_length_m
                * (0.5 * params.arm_mass_kg + params.elbow_effective_mass()),
        };
        let d = Self {
            params,
            u: [f0.0, f1.0, f2.0],
            v: [f0.1, f1.1, f2.1],
            lumped,
        };
        let home = Vector3::from(HOME);
        let q = d
            .inverse_kinematics(&home)
            .map_err(|e| Error::HomeUnreachable {
                reason: Box::new(e),
            })?;
        d.kin_checked(&q).map_err(|e| Error::HomeUnreachable {
            reason: Box::new(e),
        })?;
        Ok(d)
    }

    /// The parameters.
    pub fn params(&self) -> &DeltaParams {
        &self.params
    }

    /// The elbow position of arm `i` (0-based) at angle `qi`, m.
    pub fn elbow(&self, i: usize, qi: f64) -> Vector3<f64> {
        let (s, c) = qi.sin_cos();
        self.elbow_sc(i, s, c)
    }

    /// The elbow from `sin q_i`, `cos q_i` (computed once per evaluation).
    fn elbow_sc(&self, i: usize, s: f64, c: f64) -> Vector3<f64> {
        let p = &self.params;
        self.u[i] * (p.base_radius_m + p.arm_length_m * c) - Vector3::z() * (p.arm_length_m * s)
    }

    /// The horizontal unit vector of arm `i`'s plane.
    pub fn arm_direction(&self, i: usize) -> Vector3<f64> {
        self.u[i]
    }

    /// Closed-form inverse kinematics, elbow-out branch: the joint angles
    /// (rad) that put the tool-centre point at `x` (m).
    ///
    /// In arm `i`'s plane, with `a` and `c` the radial and vertical
    /// coordinates of the platform joint from the shoulder and `b` the
    /// lateral one, the forearm constraint is `A cos q + B sin q = K` with
    /// `A = −2 a L_a`, `B = 2 c L_a`, `K = L_b² − L_a² − a² − b² − c²`, so
    /// `q = atan2(B, A) + acos(K / √(A² + B²))`.
    pub fn inverse_kinematics(&self, x: &Vector3<f64>) -> Result<Vector3<f64>, Error> {
        let p = &self.params;
        let (la, lb) = (p.arm_length_m, p.forearm_length_m);
        let mut q = Vector3::zeros();
        for i in 0..3 {
            let a = x.dot(&self.u[i]) + p.platform_radius_m - p.base_radius_m;
            let b = x.dot(&self.v[i]);
            let c = x.z;
            let (ca, cb) = (-2.0 * a * la, 2.0 * c * la);
            let k = lb * lb - la * la - (a * a + b * b + c * c);
            let rho = (ca * ca + cb * cb).sqrt();
            let ratio = k / rho;
            if !(rho > 0.0 && ratio.abs() <= 1.0) {
                return Err(Error::Unreachable {
                    point: (*x).into(),
                    arm: i + 1,
                });
            }
            let mut qi = cb.atan2(ca) + ratio.acos();
            if qi > core::f64::consts::PI {
                qi -= 2.0 * core::f64::consts::PI;
            }
            q[i] = qi;
        }
        self.check_limits(&q)?;
        Ok(q)
    }

    /// Checks the configured joint limits.
    pub fn check_limits(&self, q: &Vector3<f64>) -> Result<(), Error> {
        let p = &self.params;
        for i in 0..3 {
            if !(q[i] >= p.joint_min_rad && q[i] <= p.joint_max_rad) {
                return Err(Error::OutOfLimit {
                    joint: i + 1,
                    position: q[i],
                    min: p.joint_min_rad,
                    max: p.joint_max_rad,
                });
            }
        }
        Ok(())
    }

    /// Closed-form forward kinematics: the tool-centre point (m) at joint
    /// angles `q` (rad), the lower intersection of the three spheres of
    /// radius `L_b` centred at `E_i − r u_i`.
    pub fn forward_kinematics(&self, q: &Vector3<f64>) -> Result<Vector3<f64>, Error> {
        self.fk_sc(q, &joint_sin_cos(q))
    }

    pub(crate) fn fk_sc(
        &self,
        q: &Vector3<f64>,
        sc: &Vector3<(f64, f64)>,
    ) -> Result<Vector3<f64>, Error> {
        let r = self.params.platform_radius_m;
        let lb = self.params.forearm_length_m;
        let c = [0, 1, 2].map(|i| self.elbow_sc(i, sc[i].0, sc[i].1) - self.u[i] * r);
        let none = || Error::NoAssembly { q: (*q).into() };
        // Trilateration: the point at L_b from the three centres is the
        // centres' circumcentre `o` moved along the triangle's normal
        // `n = a × b` (a, b the edges from c_0). In the frame of the
        // centres (x along a) this takes three square roots and two
        // divisions, one after the other; written with the Gram quantities
        // D = |a|², P = a·b, Q = |b|², N = |n|² it takes one of each, side
        // by side:
        //   o = c_0 + a/2 + (D b − P a) (Q − P) / (2N),
        //   x = o ± n √((L_b² − D/4) N − D (Q − P)²/4) / N.
        // The forward dynamics wait for this chain four times an RK4 step
        // (docs/PERFORMANCE.md).
        let (a, b) = (c[1] - c[0], c[2] - c[0]);
        let n = a.cross(&b);
        let (dd, pp, qq, nn) = (a.dot(&a), a.dot(&b), b.dot(&b), n.dot(&n));
        // Distinct centres not in a line: |a| > 0 and the triangle's
        // height over a above 1e-12 |a| (N = |a|² h²).
        if !(dd > 0.0 && nn > 1e-24 * dd * dd) {
            return Err(none());
        }
        let qp = qq - pp;
        // N² times the squared distance from o to the point.
        let h2 = (lb * lb - 0.25 * dd) * nn - 0.25 * dd * qp * qp;
        if !(h2 >= 0.0) {
            return Err(none());
        }
        let inv_n = 1.0 / nn;
        let o = c[0] + a * 0.5 + (b * dd - a * pp) * (0.5 * qp * inv_n);
        // The lower of the two points: along −n if n points up.
        let down = if n.z < 0.0 { n } else { -n };
        Ok(o + down * (h2.sqrt() * inv_n))
    }

    /// The kinematic quantities at `q` with the tool-centre point `x`
    /// (from [`forward_kinematics`](Self::forward_kinematics) or a known
    /// reference). Errors only if `S` or `D` is exactly singular.
    pub fn kin_at(&self, q: &Vector3<f64>, x: &Vector3<f64>) -> Result<KinState, Error> {
        self.kin_at_sc(q, x, &joint_sin_cos(q))
    }

    /// The forearm vectors and elbow derivatives of every arm at the
    /// tool-centre point `x`, from `sin q_i`, `cos q_i`.
    pub(crate) fn arms(&self, x: &Vector3<f64>, sc: &Vector3<(f64, f64)>) -> Arms {
        let p = &self.params;
        let (la, off) = (p.arm_length_m, p.platform_radius_m - p.base_radius_m);
        // Component by component (u_i is horizontal): the hot path of the
        // dynamics, 3 evaluations per RK4 stage.
        let arm = |i: usize| {
            let (sn, cs) = sc[i];
            let (ux, uy) = (self.u[i].x, self.u[i].y);
            let radial = off - la * cs;
            let s = Vector3::new(x.x + ux * radial, x.y + uy * radial, x.z + la * sn);
            let de = Vector3::new(-la * sn * ux, -la * sn * uy, -la * cs);
            let dde = Vector3::new(-la * cs * ux, -la * cs * uy, la * sn);
            (s, de, dde)
        };
        let [a0, a1, a2] = [arm(0), arm(1), arm(2)];
        let s = [a0.0, a1.0, a2.0];
        let de = [a0.1, a1.1, a2.1];
        Arms {
            s,
            de,
            dde: [a0.2, a1.2, a2.2],
            d: Vector3::new(s[0].dot(&de[0]), s[1].dot(&de[1]), s[2].dot(&de[2])),
        }
    }

    fn kin_at_sc(
        &self,
        q: &Vector3<f64>,
        x: &Vector3<f64>,
        sc: &Vector3<(f64, f64)>,
    ) -> Result<KinState, Error> {
        let p = &self.params;
        let Arms { s, de, dde, d } = self.arms(x, sc);
        let sm = Matrix3::from_rows(&[s[0].transpose(), s[1].transpose(), s[2].transpose()]);
        let singular = || Error::Singular {
            condition: f64::INFINITY,
            limit: p.max_condition,
        };
        let s_inv = sm.try_inverse().ok_or_else(singular)?;
        if d.iter().any(|&di| di == 0.0) {
            return Err(singular());
        }
        let j = s_inv * Matrix3::from_diagonal(&d);
        Ok(KinState {
            q: *q,
            x: *x,
            s,
            de,
            dde,
            j,
            s_inv,
            cos_q: sc.map(|v| v.1),
        })
    }

    /// The kinematic quantities at `q`, through forward kinematics.
    pub fn kin(&self, q: &Vector3<f64>) -> Result<KinState, Error> {
        let sc = joint_sin_cos(q);
        let x = self.fk_sc(q, &sc)?;
        self.kin_at_sc(q, &x, &sc)
    }

    /// As [`kin`](Self::kin), and also an error if `q` is outside the joint
    /// limits or the condition number exceeds `max_condition`.
    pub fn kin_checked(&self, q: &Vector3<f64>) -> Result<KinState, Error> {
        self.check_limits(q)?;
        self.condition_checked(self.kin(q)?)
    }

    /// As [`kin_at`](Self::kin_at), with the checks of
    /// [`kin_checked`](Self::kin_checked).
    pub fn kin_at_checked(&self, q: &Vector3<f64>, x: &Vector3<f64>) -> Result<KinState, Error> {
        self.check_limits(q)?;
        self.condition_checked(self.kin_at(q, x)?)
    }

    fn condition_checked(&self, k: KinState) -> Result<KinState, Error> {
        let condition = k.condition();
        if !(condition <= self.params.max_condition) {
            return Err(Error::Singular {
                condition,
                limit: self.params.max_condition,
            });
        }
        Ok(k)
    }

    /// The Jacobian `J` with `Ẋ = J q̇` at `q` (m/rad), checked against the
    /// joint limits and the singularity bound.
    pub fn jacobian(&self, q: &Vector3<f64>) -> Result<Matrix3<f64>, Error> {
        Ok(self.kin_checked(q)?.j)
    }

    /// `J̇ q̇` at `(q, q̇)`, m/s².
    pub fn jdot_qdot(&self, q: &Vector3<f64>, qd: &Vector3<f64>) -> Result<Vector3<f64>, Error> {
        Ok(self.kin_checked(q)?.jdot_qdot(qd))
    }
}

/// `(sin qᵢ, cos qᵢ)` of the joint angles, as every kinematic and dynamic
/// quantity takes them ([`sin_cos3`](crate::model::trig::sin_cos3)): one evaluation,
/// so that the forward kinematics inside the dynamics and on their own
/// give the same bits.
#[inline]
pub(crate) fn joint_sin_cos(q: &Vector3<f64>) -> Vector3<(f64, f64)> {
    let [a, b, c] = crate::model::trig::sin_cos3([q.x, q.y, q.z]);
    Vector3::new(a, b, c)
}

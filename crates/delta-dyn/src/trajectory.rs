//! Reference trajectories of the tool-centre point, their joint-space
//! references through IK and the Jacobian, and the workspace check.

use crate::error::Error;
use crate::kinematics::Delta;
use crate::params::HOME;
use nalgebra::Vector3;

/// Position, velocity and acceleration of the tool-centre point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Position, m.
    pub x: Vector3<f64>,
    /// Velocity, m/s.
    pub xd: Vector3<f64>,
    /// Acceleration, m/s².
    pub xdd: Vector3<f64>,
}

/// A reference for the tool-centre point: `X`, `Ẋ`, `Ẍ` at any time.
pub trait Trajectory: Send + Sync {
    /// A short name (`circle`, `helix`, `pick-place`, `waypoints`).
    fn name(&self) -> &str;
    /// The reference at `t` seconds.
    fn pose(&self, t: f64) -> Pose;
}

/// The joint-space reference at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointRef {
    /// Time, s.
    pub t: f64,
    /// The tool-centre reference.
    pub pose: Pose,
    /// `q_d = IK(X)`, rad.
    pub q: Vector3<f64>,
    /// `q̇_d = J⁻¹ Ẋ`, rad/s.
    pub qd: Vector3<f64>,
    /// `q̈_d = J⁻¹ (Ẍ − J̇ q̇_d)`, rad/s².
    pub qdd: Vector3<f64>,
}

/// The joint reference of `traj` at `t`.
pub fn joint_reference(robot: &Delta, traj: &dyn Trajectory, t: f64) -> Result<JointRef, Error> {
    let pose = traj.pose(t);
    let q = robot.inverse_kinematics(&pose.x)?;
    let k = robot.kin_at(&q, &pose.x)?;
    let qd = k.solve_joint(&pose.xd);
    let qdd = k.solve_joint(&(pose.xdd - k.jdot_qdot(&qd)));
    Ok(JointRef {
        t,
        pose,
        q,
        qd,
        qdd,
    })
}

/// Checks `traj` every `step` seconds over `[0, duration]`: every point
/// must be reachable, inside the joint limits and away from singularities.
/// The error says when and where the trajectory leaves the workspace.
pub fn check_workspace(
    robot: &Delta,
    traj: &dyn Trajectory,
    duration: f64,
    step: f64,
) -> Result<(), Error> {
    let n = (duration / step).ceil() as usize;
    for k in 0..=n {
        let t = (k as f64 * step).min(duration);
        let x = traj.pose(t).x;
        let res = robot
            .inverse_kinematics(&x)
            .and_then(|q| robot.kin_at_checked(&q, &x));
        if let Err(reason) = res {
            return Err(Error::LeavesWorkspace {
                time: t,
                point: x.into(),
                reason: Box::new(reason),
            });
        }
    }
    Ok(())
}

/// A circle in a horizontal plane, optionally with a sinusoidal height:
/// `x = cx + r cos(ω t + φ)`, `y = cy + r sin(ω t + φ)`,
/// `z = z0 − a sin(2π f t)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Circle {
    /// Name reported by [`Trajectory::name`].
    pub name: &'static str,
    /// Centre (x, y), m.
    pub center: [f64; 2],
    /// Radius, m.
    pub radius: f64,
    /// Angular rate ω, rad/s.
    pub omega: f64,
    /// Phase φ, rad.
    pub phase: f64,
    /// Mean height z0, m.
    pub z0: f64,
    /// Height amplitude a, m.
    pub z_amp: f64,
    /// Height frequency f, Hz.
    pub z_freq: f64,
}

impl Circle {
    /// The circle of Eq. (62): centre (0.1, 0), radius 0.1 m, one lap in
    /// 4 s, starting at (0, 0, −0.6769).
    pub fn paper() -> Self {
        Self {
            name: "circle",
            center: [0.1, 0.0],
            radius: 0.1,
            omega: core::f64::consts::FRAC_PI_2,
            phase: core::f64::consts::PI,
            z0: HOME[2],
            z_amp: 0.0,
            z_freq: 0.0,
        }
    }

    /// The trajectory of Eq. (63), which we call `helix`: the same circle
    /// with `z = −0.025 sin(2π t) − 0.6769`.
    pub fn helix() -> Self {
        Self {
            name: "helix",
            z_amp: 0.025,
            z_freq: 1.0,
            ..Self::paper()
        }
    }
}

impl Trajectory for Circle {
    fn name(&self) -> &str {
        self.name
    }
    fn pose(&self, t: f64) -> Pose {
        let (w, r) = (self.omega, self.radius);
        let (s, c) = (w * t + self.phase).sin_cos();
        let wz = 2.0 * core::f64::consts::PI * self.z_freq;
        let (sz, cz) = (wz * t).sin_cos();
        Pose {
            x: Vector3::new(
                self.center[0] + r * c,
                self.center[1] + r * s,
                self.z0 - self.z_amp * sz,
            ),
            xd: Vector3::new(-r * w * s, r * w * c, -self.z_amp * wz * cz),
            xdd: Vector3::new(-r * w * w * c, -r * w * w * s, self.z_amp * wz * wz * sz),
        }
    }
}

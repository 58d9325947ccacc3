//! Reference trajectories of the tool-centre point, their joint-space
//! references through IK and the Jacobian, and the workspace check.

use crate::Delta;
use crate::error::Error;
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

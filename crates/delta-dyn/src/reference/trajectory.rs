//! Reference trajectories of the tool-centre point, their joint-space
//! references through IK and the Jacobian, and the workspace check.

use crate::error::Error;
use crate::model::kinematics::Delta;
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
    reference(robot, traj, t, false)
}

/// The joint reference at `t`, and with `check` an error if it is within
/// the joint limits but too close to a singularity (`max_condition`).
fn reference(robot: &Delta, traj: &dyn Trajectory, t: f64, check: bool) -> Result<JointRef, Error> {
    let pose = traj.pose(t);
    let q = robot.inverse_kinematics(&pose.x)?;
    // Row by row, without S⁻¹: `S Ẋ = D q̇` gives q̇_i = s_i·Ẋ / d_i, and
    // its derivative `S Ẍ = D q̈ + c` (c as in `forward_dynamics`, with the
    // reference's own Ẋ) gives q̈_i = (s_i·Ẍ − c_i) / d_i.
    let a = robot.arms(&pose.x, &crate::model::kinematics::joint_sin_cos(&q));
    let limit = robot.params().max_condition;
    if a.d.iter().any(|&d| d == 0.0) {
        return Err(Error::Singular {
            condition: f64::INFINITY,
            limit,
        });
    }
    if check {
        let condition = a.condition();
        if !(condition <= limit) {
            return Err(Error::Singular { condition, limit });
        }
    }
    let qd = Vector3::from_fn(|i, _| a.s[i].dot(&pose.xd) / a.d[i]);
    let qdd = Vector3::from_fn(|i, _| {
        let c = a.chain_term(i, &pose.xd, qd[i]);
        (a.s[i].dot(&pose.xdd) - c) / a.d[i]
    });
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
    walk(robot, traj, duration, step, |_| ())
}

/// As [`check_workspace`], keeping the joint reference of every point
/// (`t = k step`, the last at `duration`): a run whose control period is
/// `step` reads its references from here instead of computing them again.
pub fn workspace_references(
    robot: &Delta,
    traj: &dyn Trajectory,
    duration: f64,
    step: f64,
) -> Result<Vec<JointRef>, Error> {
    let mut refs = Vec::with_capacity((duration / step).ceil() as usize + 1);
    walk(robot, traj, duration, step, |r| refs.push(r))?;
    Ok(refs)
}

fn walk(
    robot: &Delta,
    traj: &dyn Trajectory,
    duration: f64,
    step: f64,
    mut keep: impl FnMut(JointRef),
) -> Result<(), Error> {
    let n = (duration / step).ceil() as usize;
    for k in 0..=n {
        let t = (k as f64 * step).min(duration);
        match reference(robot, traj, t, true) {
            Ok(r) => keep(r),
            Err(reason) => {
                return Err(Error::LeavesWorkspace {
                    time: t,
                    point: traj.pose(t).x.into(),
                    reason: Box::new(reason),
                });
            }
        }
    }
    Ok(())
}

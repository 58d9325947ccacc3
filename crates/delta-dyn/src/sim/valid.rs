//! A run description that passed every check, with its robot and its
//! reference built: what is run.

use crate::error::Error;
use crate::model::kinematics::Delta;
use crate::reference::trajectory::{
    JointRef, Trajectory, check_workspace, joint_reference, workspace_references,
};
use crate::sim::check::check_spec;
use crate::sim::spec::{Event, RunSpec};
use nalgebra::Vector3;
use std::sync::Arc;

/// A [`RunSpec`] that passed every check, with its robot and trajectory
/// built: it can only be run or read, never changed into an invalid one.
///
/// ```
/// use delta_dyn::sim::{Cancel, NullSink, Preset, RunSpec};
///
/// let sim1 = RunSpec::preset(Preset::Sim1).validate()?;
/// let report = sim1.run(&mut NullSink, &Cancel::new())?;
/// assert_eq!(report.scenario, "sim1");
/// assert!(report.takeover_time_s.is_some()); // SLIT2FNN takes over
/// # Ok::<(), delta_dyn::Error>(())
/// ```
#[derive(Clone)]
pub struct ValidRun {
    spec: RunSpec,
    robot: Delta,
    trajectory: Arc<dyn Trajectory>,
    /// The joint reference at every control step, from the workspace
    /// check (runs of at most [`MAX_KEPT_REFERENCES`] steps).
    references: Option<Arc<Vec<JointRef>>>,
}

impl core::fmt::Debug for ValidRun {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("ValidRun")
            .field("spec", &self.spec)
            .finish_non_exhaustive()
    }
}

/// Most points at which the reference is checked against the workspace
/// before a run (more are checked as the run goes).
const MAX_WORKSPACE_CHECKS: f64 = 1e6;

/// Most control steps whose joint references a valid run keeps from its
/// workspace check (152 bytes each: 15 MB at most), so that the loop does
/// not compute them again; longer runs compute them as they go.
pub const MAX_KEPT_REFERENCES: usize = 100_000;

impl ValidRun {
    /// Validates `spec`: its numbers, the robot (and its home), the
    /// controller's settings, the trajectory's parameters, and that the
    /// trajectory stays reachable, inside the joint limits and away from
    /// singularities at every control step (the error says when and
    /// where).
    pub fn new(spec: RunSpec) -> Result<Self, Error> {
        let trajectory = match &spec.trajectory {
            crate::reference::spec::TrajectorySpec::External {} => None,
            t => Some(t.build()?),
        };
        Self::checked(spec, trajectory)
    }

    /// As [`new`](Self::new), for a description whose trajectory is the
    /// caller's own ([`TrajectorySpec::External`](crate::reference::spec::TrajectorySpec)):
    /// `trajectory`, checked against the workspace like the others.
    pub fn with_trajectory(
        mut spec: RunSpec,
        trajectory: Arc<dyn Trajectory>,
    ) -> Result<Self, Error> {
        spec.trajectory = crate::reference::spec::TrajectorySpec::External {};
        Self::checked(spec, Some(trajectory))
    }

    fn checked(spec: RunSpec, trajectory: Option<Arc<dyn Trajectory>>) -> Result<Self, Error> {
        check_spec(&spec)?;
        let robot = Delta::new(spec.robot.clone())?;
        let trajectory = match trajectory {
            Some(t) => t,
            None => spec.trajectory.build()?,
        };
        // At every control step, or at 1e6 points of a longer run (the run
        // itself stops with the time where its reference leaves).
        let every = spec.dt_s.max(spec.duration_s / MAX_WORKSPACE_CHECKS);
        let steps = (spec.duration_s / spec.dt_s).round();
        let references = if every == spec.dt_s && steps <= MAX_KEPT_REFERENCES as f64 {
            let r = workspace_references(&robot, trajectory.as_ref(), spec.duration_s, every)?;
            Some(Arc::new(r))
        } else {
            check_workspace(&robot, trajectory.as_ref(), spec.duration_s, every)?;
            None
        };
        Ok(Self {
            spec,
            robot,
            trajectory,
            references,
        })
    }

    /// Whether `spec` has this run's trajectory, robot kinematics
    /// ([`DeltaParams::same_kinematics`](crate::model::params::DeltaParams::same_kinematics)),
    /// control period and duration: its workspace walk would find this
    /// run's check and joint references, bit for bit. Never for a caller's
    /// own trajectory (two of them cannot be compared).
    pub(crate) fn same_workspace(&self, spec: &RunSpec) -> bool {
        !matches!(
            spec.trajectory,
            crate::reference::spec::TrajectorySpec::External {}
        ) && spec.trajectory == self.spec.trajectory
            && spec.dt_s == self.spec.dt_s
            && spec.duration_s == self.spec.duration_s
            && spec.robot.same_kinematics(&self.spec.robot)
    }

    /// As [`new`](Self::new) for a `spec` of `known`'s workspace
    /// ([`same_workspace`](Self::same_workspace)): every check but the
    /// walk, whose result and references are `known`'s.
    pub(crate) fn with_workspace_of(spec: RunSpec, known: &ValidRun) -> Result<Self, Error> {
        debug_assert!(known.same_workspace(&spec));
        check_spec(&spec)?;
        let robot = Delta::new(spec.robot.clone())?;
        Ok(Self {
            spec,
            robot,
            trajectory: known.trajectory.clone(),
            references: known.references.clone(),
        })
    }

    /// Whether the two hold the same kept joint references (one walk).
    #[cfg(test)]
    pub(crate) fn shares_references_with(&self, other: &ValidRun) -> bool {
        match (&self.references, &other.references) {
            (Some(a), Some(b)) => Arc::ptr_eq(a, b),
            _ => false,
        }
    }

    /// The description.
    pub fn spec(&self) -> &RunSpec {
        &self.spec
    }

    /// The plant.
    pub fn robot(&self) -> &Delta {
        &self.robot
    }

    /// The reference.
    pub fn trajectory(&self) -> &dyn Trajectory {
        self.trajectory.as_ref()
    }

    /// Control steps in the run.
    pub fn steps(&self) -> usize {
        (self.spec.duration_s / self.spec.dt_s).round() as usize
    }

    /// The joint reference of step `k` at `t = k dt`: kept from the
    /// workspace check, or computed.
    pub(crate) fn reference(&self, k: usize, t: f64) -> Result<JointRef, Error> {
        match self.references.as_deref().and_then(|r| r.get(k)) {
            Some(r) => Ok(*r),
            None => joint_reference(&self.robot, self.trajectory.as_ref(), t),
        }
    }

    /// The payload at `t`, kg: the last payload event at or before `t`, or
    /// the initial payload.
    pub fn payload_at(&self, t: f64) -> f64 {
        let mut best: Option<(f64, f64)> = None;
        for e in &self.spec.events {
            if let Event::Payload { at_s, kg } = *e
                && at_s <= t
                && best.is_none_or(|(b, _)| at_s >= b)
            {
                best = Some((at_s, kg));
            }
        }
        best.map_or(self.spec.payload_kg, |(_, kg)| kg)
    }

    pub(crate) fn disturbance_at(&self, t: f64) -> Vector3<f64> {
        let mut d = Vector3::zeros();
        for e in &self.spec.events {
            if let Event::Disturbance {
                from_s,
                to_s,
                torque_nm,
            } = *e
                && t >= from_s
                && t < to_s
            {
                d += Vector3::from(torque_nm);
            }
        }
        d
    }
}

impl RunSpec {
    /// Checks every field, the robot, the controller's settings and that
    /// the trajectory stays in the workspace: the one validation of a run.
    pub fn validate(self) -> Result<ValidRun, Error> {
        ValidRun::new(self)
    }
}

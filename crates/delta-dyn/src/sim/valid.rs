//! A run description that passed every check, with its robot and its
//! reference built: what is run.

use crate::control::controller::Controller;
use crate::control::feedback::{NoTorque, Pd};
use crate::error::Error;
use crate::model::kinematics::Delta;
use crate::reference::trajectory::{
    JointRef, Trajectory, check_workspace, joint_reference, workspace_references,
};
use crate::sim::cancel::Cancel;
use crate::sim::check::check_spec;
use crate::sim::report::Report;
use crate::sim::sink::Sink;
use crate::sim::spec::{Event, RunSpec};
use crate::sim::stepper::Stepper;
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
    references: Option<Arc<[JointRef]>>,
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
            Some(r.into())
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

    /// Runs the description's controller (after PD alone until the switch,
    /// if there is one), streaming every control step to `sink`; stops with
    /// [`Error::Interrupted`] once `cancel` is cancelled.
    pub fn run(&self, sink: &mut dyn Sink, cancel: &Cancel) -> Result<Report, Error> {
        let (mut first, mut second) = self.controllers()?;
        self.run_with(
            first.as_mut(),
            second.as_mut().map(|c| c.as_mut() as &mut dyn Controller),
            sink,
            cancel,
        )
    }

    /// The description's controllers, as [`run`](Self::run) uses them:
    /// the controller alone, or, with a switch, the one that runs before
    /// it ([`before_switch`](Self::before_switch)) and the controller
    /// second.
    #[allow(clippy::type_complexity)]
    pub fn controllers(&self) -> Result<(Box<dyn Controller>, Option<Box<dyn Controller>>), Error> {
        let ctl = self.spec.controller.build(&self.spec.robot)?;
        Ok(match self.before_switch()? {
            Some(first) => (first, Some(ctl)),
            None => (ctl, None),
        })
    }

    /// What runs before the description's switch, if it has one: PD with
    /// the controller's gains (the default gains for a controller without
    /// a PD part, or the caller's own), or, beside a [`Drive`], no torque
    /// of its own (the drive alone; the run's controller joins it at the
    /// switch, a retrofit).
    ///
    /// [`Drive`]: crate::sim::Drive
    pub fn before_switch(&self) -> Result<Option<Box<dyn Controller>>, Error> {
        Ok(match self.spec.switch_at_s {
            None => None,
            Some(_) if self.spec.drive.is_some() => Some(Box::new(NoTorque)),
            Some(_) => Some(Box::new(Pd::new(
                self.spec.controller.pd_gains().unwrap_or_default(),
            )?)),
        })
    }

    /// Runs `first` (and `second` from the switch on, when the description
    /// has one) in place of the description's controller: for controllers
    /// of your own on the [`Controller`] trait.
    pub fn run_with(
        &self,
        first: &mut dyn Controller,
        mut second: Option<&mut dyn Controller>,
        sink: &mut dyn Sink,
        cancel: &Cancel,
    ) -> Result<Report, Error> {
        let mut step = Stepper::new(std::borrow::Cow::Borrowed(self))?;
        let reads_learning = sink.reads_learning();
        let switch_at = if second.is_some() {
            self.spec.switch_at_s
        } else {
            None
        };
        while !step.done() {
            if cancel.is_cancelled() {
                return Err(Error::Interrupted { time: step.t() });
            }
            let switched = switch_at.is_some_and(|ts| step.t() >= ts);
            let ctl: &mut dyn Controller = match (switched, second.as_deref_mut()) {
                (true, Some(c)) => c,
                _ => &mut *first,
            };
            let out = ctl.control(&step.input())?;
            let learning = if reads_learning {
                ctl.learning()
            } else {
                ctl.learns()
                    .then(|| [crate::control::controller::JointLearning::default(); 3])
            };
            step.apply(&out, usize::from(switched), learning, sink)?;
        }
        let last: &dyn Controller = match (switch_at, second.as_deref()) {
            (Some(_), Some(c)) => c,
            _ => first,
        };
        let controller = match (switch_at, second.as_deref()) {
            // Beside a drive, the first is no torque (the drive alone).
            (Some(_), Some(c)) if self.spec.drive.is_some() => c.name().to_string(),
            (Some(_), Some(c)) => format!("{}+{}", first.name(), c.name()),
            _ => first.name().to_string(),
        };
        Ok(step.report(controller, last.learning()))
    }
}

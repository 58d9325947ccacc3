//! Running a validated description: the closed loop of plant, reference,
//! controller, sensor noise and events, streamed to a sink, summed up in a
//! [`Report`].

use crate::error::{Error, check};
use crate::{
    ActuatorState, Cancel, ControlInput, ControlOutput, Controller, Delta, Event, Gaussian,
    JointRef, MetricsAccumulator, NoTorque, Pd, Report, RunSpec, Sample, Sink, State, Takeover,
    Trajectory, check_payload, check_workspace, joint_reference, workspace_references,
};
use it2fnn::GuardStats;
use nalgebra::Vector3;
use std::sync::Arc;
use std::time::Instant;

/// A [`RunSpec`] that passed every check, with its robot and trajectory
/// built: it can only be run or read, never changed into an invalid one.
///
/// ```
/// use delta_dyn::{Cancel, NullSink, Preset, RunSpec};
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

/// Most control steps of a run (`duration_s / dt_s`).
pub const MAX_STEPS: f64 = 1e8;
/// Most plant integration steps of a run (control steps × substeps ×
/// drive ticks): about half an hour of computing on one core.
pub const MAX_PLANT_STEPS: f64 = 1e9;
/// Most plant integration steps per control period.
pub const MAX_SUBSTEPS: u32 = 1000;
/// Most points at which the reference is checked against the workspace
/// before a run (more are checked as the run goes).
const MAX_WORKSPACE_CHECKS: f64 = 1e6;

/// Most control steps whose joint references a valid run keeps from its
/// workspace check (152 bytes each: 15 MB at most), so that the loop does
/// not compute them again; longer runs compute them as they go.
pub const MAX_KEPT_REFERENCES: usize = 100_000;

/// Every check of a run description, in one place.
pub(crate) fn check_spec(s: &RunSpec) -> Result<(), Error> {
    check("duration_s", s.duration_s, s.duration_s > 0.0, "(0, inf) s")?;
    check(
        "dt_s",
        s.dt_s,
        s.dt_s > 0.0 && s.dt_s <= s.duration_s,
        "(0, duration_s] s",
    )?;
    check(
        "substeps",
        f64::from(s.substeps),
        (1..=MAX_SUBSTEPS).contains(&s.substeps),
        "1 to 1000",
    )?;
    // Bounded work: a run that could not end in hours is refused before
    // it starts (and no step count overflows).
    let steps = s.duration_s / s.dt_s;
    check(
        "control steps",
        steps,
        steps <= MAX_STEPS,
        "at most 1e8 control steps (duration_s / dt_s: 27.8 h at 1 kHz)",
    )?;
    let ticks = s.drive.as_ref().map_or(1, |d| d.ticks.max(1));
    let plant = steps * f64::from(s.substeps) * f64::from(ticks);
    check(
        "plant steps",
        plant,
        plant <= MAX_PLANT_STEPS,
        "at most 1e9 plant steps (duration_s / dt_s × substeps × drive ticks)",
    )?;
    check(
        "payload_kg",
        s.payload_kg,
        s.payload_kg >= 0.0,
        "[0, inf) kg",
    )?;
    // A reference has to be sampled: a pick-and-place cycle of fewer than
    // ten control periods aliases into a motion that is not the one asked
    // for (a 1 ns cycle read every 1 ms is a robot standing still).
    if let crate::TrajectorySpec::PickPlace(p) = &s.trajectory {
        check(
            "pick-place cycle_s",
            p.cycle_s,
            p.cycle_s >= 10.0 * s.dt_s,
            "[10 dt_s, inf) s: at least ten control periods a cycle",
        )?;
    }
    if let Some(t) = s.switch_at_s {
        check("switch_at_s", t, t >= 0.0, "[0, inf) s")?;
    }
    for e in &s.events {
        match *e {
            Event::Payload { at_s, kg } => {
                check("payload event at_s", at_s, at_s >= 0.0, "[0, inf) s")?;
                check_payload("payload event kg", kg)?;
            }
            Event::Disturbance {
                from_s,
                to_s,
                torque_nm,
            } => {
                check("disturbance from_s", from_s, from_s >= 0.0, "[0, inf) s")?;
                check("disturbance to_s", to_s, to_s >= from_s, "[from_s, inf) s")?;
                for t in torque_nm {
                    check("disturbance torque_nm", t, true, "finite values")?;
                }
            }
        }
    }
    if let Some(n) = &s.noise {
        check(
            "noise q_std_rad",
            n.q_std_rad,
            n.q_std_rad >= 0.0,
            "[0, inf) rad",
        )?;
        check(
            "noise qd_std_rad_s",
            n.qd_std_rad_s,
            n.qd_std_rad_s >= 0.0,
            "[0, inf) rad/s",
        )?;
    }
    if let Some(a) = &s.actuator {
        a.validate()?;
    }
    if let Some(d) = &s.drive {
        d.validate()?;
    }
    s.controller.validate()
}

impl ValidRun {
    /// Validates `spec`: its numbers, the robot (and its home), the
    /// controller's settings, the trajectory's parameters, and that the
    /// trajectory stays reachable, inside the joint limits and away from
    /// singularities at every control step (the error says when and
    /// where).
    pub fn new(spec: RunSpec) -> Result<Self, Error> {
        let trajectory = match &spec.trajectory {
            crate::TrajectorySpec::External {} => None,
            t => Some(t.build()?),
        };
        Self::checked(spec, trajectory)
    }

    /// As [`new`](Self::new), for a description whose trajectory is the
    /// caller's own ([`TrajectorySpec::External`](crate::TrajectorySpec)):
    /// `trajectory`, checked against the workspace like the others.
    pub fn with_trajectory(
        mut spec: RunSpec,
        trajectory: Arc<dyn Trajectory>,
    ) -> Result<Self, Error> {
        spec.trajectory = crate::TrajectorySpec::External {};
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
    /// ([`DeltaParams::same_kinematics`](crate::DeltaParams::same_kinematics)),
    /// control period and duration: its workspace walk would find this
    /// run's check and joint references, bit for bit. Never for a caller's
    /// own trajectory (two of them cannot be compared).
    pub(crate) fn same_workspace(&self, spec: &RunSpec) -> bool {
        !matches!(spec.trajectory, crate::TrajectorySpec::External {})
            && spec.trajectory == self.spec.trajectory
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
    fn reference(&self, k: usize, t: f64) -> Result<JointRef, Error> {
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

    fn disturbance_at(&self, t: f64) -> Vector3<f64> {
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

    /// The description's controllers, as [`run`](Self::run) uses them: the
    /// controller alone, or, with a switch, PD with its gains first (no
    /// torque of its own beside a [`Drive`](crate::Drive): the drive alone)
    /// and the controller second.
    #[allow(clippy::type_complexity)]
    pub fn controllers(&self) -> Result<(Box<dyn Controller>, Option<Box<dyn Controller>>), Error> {
        let c = &self.spec.controller;
        let ctl = c.build(&self.spec.robot)?;
        Ok(match self.spec.switch_at_s {
            // Beside a drive, the drive is the controller before the
            // switch: the run's controller joins it then (a retrofit).
            Some(_) if self.spec.drive.is_some() => (Box::new(NoTorque), Some(ctl)),
            Some(_) => (
                Box::new(Pd::new(c.pd_gains().unwrap_or_default())?),
                Some(ctl),
            ),
            None => (ctl, None),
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
                ctl.learns().then(|| [crate::JointLearning::default(); 3])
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

/// A run in progress, one control step at a time: the closed loop of
/// [`ValidRun::run_with`] opened, for callers that compute the torque
/// themselves between steps (a policy, an environment for reinforcement
/// learning). Each step: read [`input`](Self::input) (the measured state
/// and the reference at [`t`](Self::t)), compute a [`ControlOutput`], and
/// [`apply`](Self::apply) it; after the last step, [`report`](Self::report).
///
/// ```
/// use delta_dyn::{ControlOutput, NullSink, Preset, RunSpec, Stepper};
///
/// let run = RunSpec { duration_s: 0.5, ..RunSpec::preset(Preset::Sim1) }.validate()?;
/// let mut s = Stepper::new(std::borrow::Cow::Owned(run))?;
/// while !s.done() {
///     let i = s.input();
///     let tau = i.e() * 80.0 + i.de() * 5.0; // PD, by hand
///     s.apply(&ControlOutput { tau, tau_pd: tau, ..Default::default() }, 0, None, &mut NullSink)?;
/// }
/// assert_eq!(s.report("my-pd".into(), None).metrics.samples, 500);
/// # Ok::<(), delta_dyn::Error>(())
/// ```
pub struct Stepper<'a> {
    run: std::borrow::Cow<'a, ValidRun>,
    k: usize,
    n: usize,
    state: State,
    noise: Option<(crate::Noise, Gaussian)>,
    all: MetricsAccumulator,
    window: MetricsAccumulator,
    takeover: Takeover,
    max_payload: f64,
    payload: f64,
    reference: JointRef,
    measured: (Vector3<f64>, Vector3<f64>),
    actuator: Option<ActuatorState>,
    /// The drive's controller and its ticks per control period.
    drive: Option<(Box<dyn Controller>, u32)>,
    /// The drive's command at the start of this period.
    tau_fb: Option<Vector3<f64>>,
    start: Instant,
}

impl core::fmt::Debug for Stepper<'_> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Stepper")
            .field("k", &self.k)
            .field("n", &self.n)
            .field("state", &self.state)
            .finish_non_exhaustive()
    }
}

impl<'a> Stepper<'a> {
    /// The run at its start: at rest at the reference's first point.
    pub fn new(run: std::borrow::Cow<'a, ValidRun>) -> Result<Self, Error> {
        let spec = &run.spec;
        let traj = run.trajectory.as_ref();
        let q0 = run.robot.inverse_kinematics(&traj.pose(0.0).x)?;
        // The report's window starts at the switch when it falls inside
        // the run (sim 2: the 8 s after the network joins).
        let window_from = spec
            .switch_at_s
            .filter(|&t| t > 0.0 && t < spec.duration_s)
            .unwrap_or(0.0);
        let mut s = Self {
            k: 0,
            n: run.steps(),
            state: State {
                q: q0,
                qd: Vector3::zeros(),
            },
            noise: spec.noise.map(|n| (n, Gaussian::new(spec.seed))),
            all: MetricsAccumulator::new(0.0, f64::INFINITY),
            window: MetricsAccumulator::new(window_from, f64::INFINITY),
            takeover: Takeover::default(),
            max_payload: spec.payload_kg,
            payload: spec.payload_kg,
            reference: run.reference(0, 0.0)?,
            measured: (q0, Vector3::zeros()),
            actuator: spec.actuator.map(ActuatorState::new),
            drive: match &spec.drive {
                Some(d) => Some((d.controller.build(&spec.robot)?, d.ticks)),
                None => None,
            },
            tau_fb: None,
            start: Instant::now(),
            run,
        };
        if s.n > 0 {
            s.observe()?;
        }
        Ok(s)
    }

    /// The run.
    pub fn run(&self) -> &ValidRun {
        &self.run
    }

    /// Whether every control step has been applied.
    pub fn done(&self) -> bool {
        self.k >= self.n
    }

    /// The index of the next control step.
    pub fn step_index(&self) -> usize {
        self.k
    }

    /// The time of the next control step, s.
    pub fn t(&self) -> f64 {
        self.k as f64 * self.run.spec.dt_s
    }

    /// The true joint state now (the plant's, not the measured one).
    pub fn state(&self) -> &State {
        &self.state
    }

    /// The payload now, kg.
    pub fn payload_kg(&self) -> f64 {
        self.payload
    }

    /// What a controller sees at this step: the measured `q`, `q̇` (with
    /// the sensor noise and the encoder, if any), the joint reference, the
    /// drive's command (with a drive) and the actuator's saturation status.
    pub fn input(&self) -> ControlInput<'_> {
        ControlInput {
            t: self.t(),
            dt: self.run.spec.dt_s,
            q: self.measured.0,
            qd: self.measured.1,
            reference: &self.reference,
            tau_fb: self.tau_fb,
            saturated: self.saturated(),
        }
    }

    /// The saturation status the actuator reports now.
    fn saturated(&self) -> [bool; 3] {
        self.actuator
            .as_ref()
            .map_or([false; 3], ActuatorState::saturated)
    }

    /// The drive's period, s.
    fn tick_s(&self) -> f64 {
        let ticks = self.drive.as_ref().map_or(1, |d| d.1);
        self.run.spec.dt_s / f64::from(ticks)
    }

    /// The reference, payload and measurement of step `k`, and the drive's
    /// command from that measurement.
    fn observe(&mut self) -> Result<(), Error> {
        let t = self.t();
        let h = self.tick_s();
        self.payload = self.run.payload_at(t);
        self.max_payload = self.max_payload.max(self.payload);
        self.reference = self.run.reference(self.k, t)?;
        self.measured = measure(&self.state, &mut self.noise, &mut self.actuator, h);
        let saturated = self.saturated();
        if let Some((drive, _)) = self.drive.as_mut() {
            let (q, qd) = self.measured;
            let tau = drive_command(drive.as_mut(), t, h, (q, qd), &self.reference, saturated)?;
            self.tau_fb = Some(tau);
        }
        Ok(())
    }

    /// Applies `out` (from controller number `controller`, 0 or 1 after a
    /// switch, with its `learning` state) for one control period: the
    /// sample goes to `sink` and the metrics, the plant advances, and the
    /// next step is observed. A non-finite torque or state is
    /// [`Error::Diverged`].
    pub fn apply(
        &mut self,
        out: &ControlOutput,
        controller: usize,
        learning: Option<[crate::JointLearning; 3]>,
        sink: &mut dyn Sink,
    ) -> Result<(), Error> {
        if self.done() {
            return Err(Error::InvalidParam {
                field: "step",
                value: self.k as f64,
                allowed: "fewer steps than the run has",
            });
        }
        let t = self.t();
        let (ticks, h_tick) = (self.drive.as_ref().map_or(1, |d| d.1), self.tick_s());
        let substeps = self.run.spec.substeps;
        let h = h_tick / f64::from(substeps);
        let payload = self.payload;
        // The controller's command due now (delayed by the actuator),
        // held over the period; the drive's own loop adds to it each tick.
        let command = match self.actuator.as_mut() {
            Some(a) => a.delay(out.tau),
            None => out.tau,
        };
        for j in 0..ticks {
            let tj = t + f64::from(j) * h_tick;
            let tau_fb = if j == 0 {
                self.tau_fb
            } else {
                self.drive_tick(tj, h_tick)?
            };
            let run = &*self.run;
            let want = match tau_fb {
                Some(fb) => fb + command,
                None => command,
            };
            let applied = match self.actuator.as_mut() {
                Some(a) => a.limit(want, tj, h_tick),
                None => want,
            };
            let tau = applied + run.disturbance_at(tj);
            if !tau.iter().all(|v| v.is_finite()) {
                return Err(Error::Diverged {
                    time: tj,
                    what: "torque",
                });
            }
            let failed = |cause| Error::PlantFailed {
                time: tj,
                torque_nm: tau.amax(),
                cause: Box::new(cause),
            };
            let integrator = run.spec.integrator;
            let mut done = 0;
            if j == 0 {
                // The first stage's forward kinematics is the sample's tool
                // position (the same bits): not computed twice.
                let (next, x) = integrator
                    .step_and_position(&run.robot, &self.state, &tau, payload, h)
                    .map_err(failed)?;
                let sample = Sample {
                    t,
                    q: self.state.q,
                    q_ref: self.reference.q,
                    qd: self.state.qd,
                    qd_ref: self.reference.qd,
                    x,
                    x_ref: self.reference.pose.x,
                    tau,
                    // Beside a drive, the feedback part is the drive's.
                    tau_pd: tau_fb.map_or(out.tau_pd, |fb| fb + out.tau_pd),
                    tau_nn: out.tau_nn,
                    payload_kg: payload,
                    controller,
                    learning,
                };
                sink.record(&sample)?;
                self.all.add(&sample);
                self.window.add(&sample);
                self.takeover.add(&sample);
                self.state = next;
                done = 1;
            }
            for _ in done..substeps {
                self.state = integrator
                    .step(&run.robot, &self.state, &tau, payload, h)
                    .map_err(failed)?;
            }
            if !(self
                .state
                .q
                .iter()
                .chain(self.state.qd.iter())
                .all(|v| v.is_finite()))
            {
                return Err(Error::Diverged {
                    time: tj + h_tick,
                    what: "joint state",
                });
            }
        }
        if let Some(a) = self.actuator.as_mut() {
            a.end_period();
        }
        self.k += 1;
        if !self.done() {
            self.observe()?;
        }
        Ok(())
    }

    /// One drive period inside the control period, at `t` (not the
    /// first): the drive measures and computes its command.
    fn drive_tick(&mut self, t: f64, h: f64) -> Result<Option<Vector3<f64>>, Error> {
        let saturated = self.saturated();
        let run = &*self.run;
        let Some((drive, _)) = self.drive.as_mut() else {
            return Ok(None);
        };
        let reference = joint_reference(&run.robot, run.trajectory.as_ref(), t)?;
        let measured = measure(&self.state, &mut self.noise, &mut self.actuator, h);
        drive_command(drive.as_mut(), t, h, measured, &reference, saturated).map(Some)
    }

    /// The report of the steps applied, for a controller named `controller`
    /// whose final learning state is `learning` (for the guard counters).
    /// Beside a drive the report names both: `pd-drive+slit2fnn`, or
    /// `pd-drive` for the drive alone (controller `none`).
    pub fn report(
        &self,
        controller: String,
        learning: Option<[crate::JointLearning; 3]>,
    ) -> Report {
        let spec = &self.run.spec;
        let controller = match (&self.drive, controller.as_str()) {
            (None, _) => controller,
            (Some((d, _)), "none") => format!("{}-drive", d.name()),
            (Some((d, _)), c) => format!("{}-drive+{c}", d.name()),
        };
        let end = self.k as f64 * spec.dt_s;
        let guard_counts = learning.map(|j| {
            j.iter().fold(GuardStats::default(), |mut a, l| {
                a += l.guards;
                a
            })
        });
        let wall_time_s = self.start.elapsed().as_secs_f64();
        Report {
            scenario: spec.display_name().to_string(),
            controller,
            duration_s: spec.duration_s,
            dt_s: spec.dt_s,
            payload_kg: self.max_payload,
            metrics: self.all.finish_at(end),
            window: self.window.finish_at(end),
            takeover_time_s: self.takeover.overall(),
            takeover_per_joint_s: self.takeover.per_joint(),
            guard_counts,
            actuator: self.actuator.as_ref().map(|a| a.stats),
            wall_time_s,
            real_time_factor: if wall_time_s > 0.0 {
                spec.duration_s / wall_time_s
            } else {
                f64::INFINITY
            },
        }
    }
}

/// The drive's command at `t` from what it measures, its period `h` s.
fn drive_command(
    drive: &mut dyn Controller,
    t: f64,
    h: f64,
    (q, qd): (Vector3<f64>, Vector3<f64>),
    reference: &JointRef,
    saturated: [bool; 3],
) -> Result<Vector3<f64>, Error> {
    let input = ControlInput {
        t,
        dt: h,
        q,
        qd,
        reference,
        tau_fb: None,
        saturated,
    };
    Ok(drive.control(&input)?.tau)
}

/// What the sensors report of `state`: the angle and rate with the sensor
/// noise, if any, through the encoder, if any (`h` s after the previous
/// measurement).
fn measure(
    state: &State,
    noise: &mut Option<(crate::Noise, Gaussian)>,
    actuator: &mut Option<ActuatorState>,
    h: f64,
) -> (Vector3<f64>, Vector3<f64>) {
    let (mut qm, mut qdm) = (state.q, state.qd);
    if let Some((cfg, g)) = noise.as_mut() {
        qm += Vector3::from_fn(|_, _| g.normal() * cfg.q_std_rad);
        qdm += Vector3::from_fn(|_, _| g.normal() * cfg.qd_std_rad_s);
    }
    match actuator.as_mut() {
        Some(a) => a.measure(qm, qdm, h),
        None => (qm, qdm),
    }
}

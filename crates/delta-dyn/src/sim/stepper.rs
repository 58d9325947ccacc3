//! The closed loop of plant, reference, controller, sensor noise, events,
//! actuator and drive, one control step at a time, streamed to a sink and
//! summed up in a [`Report`](crate::sim::Report).

use crate::control::controller::JointLearning;
use crate::control::controller::{ControlInput, ControlOutput, Controller};
use crate::error::Error;
use crate::model::integrator::State;
use crate::reference::trajectory::{JointRef, joint_reference};
use crate::sim::actuator::ActuatorState;
use crate::sim::metrics::{MetricsAccumulator, Takeover};
use crate::sim::noise::Gaussian;
use crate::sim::report::Report;
use crate::sim::sink::{ActuatorSample, Sample, Sink};
use crate::sim::valid::ValidRun;
use it2fnn::GuardStats;
use nalgebra::Vector3;
use std::time::Instant;

/// A run in progress, one control step at a time: the closed loop of
/// [`ValidRun::run_with`] opened, for callers that compute the torque
/// themselves between steps (a policy, an environment for reinforcement
/// learning). Each step: read [`input`](Self::input) (the measured state
/// and the reference at [`t`](Self::t)), compute a [`ControlOutput`], and
/// [`apply`](Self::apply) it; after the last step, [`report`](Self::report).
///
/// ```
/// use delta_dyn::control::ControlOutput;
/// use delta_dyn::sim::{NullSink, Preset, RunSpec, Stepper};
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
    noise: Option<(crate::sim::spec::Noise, Gaussian)>,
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
    /// What the controller beside the drive learns from this period: the
    /// command, or its P and D parts ([`Drive::learn_from_pd`]).
    ///
    /// [`Drive::learn_from_pd`]: crate::sim::drive::Drive::learn_from_pd
    learn_fb: Option<Vector3<f64>>,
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
        let spec = &run.spec();
        let traj = run.trajectory();
        let q0 = run.robot().inverse_kinematics(&traj.pose(0.0).x)?;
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
            actuator: spec
                .actuator
                .map(|a| ActuatorState::new(a, spec.drive.map_or(1, |d| d.ticks))),
            drive: match &spec.drive {
                Some(d) => Some((d.controller.build(&spec.robot)?, d.ticks)),
                None => None,
            },
            tau_fb: None,
            learn_fb: None,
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
        self.k as f64 * self.run.spec().dt_s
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
            dt: self.run.spec().dt_s,
            q: self.measured.0,
            qd: self.measured.1,
            reference: &self.reference,
            tau_fb: self.learn_fb,
            saturated: self.saturated(),
            at_torque_limit: self
                .actuator
                .as_ref()
                .map_or([0; 3], ActuatorState::reported_at_torque_limit),
        }
    }

    /// The saturation status the actuator reports now.
    fn saturated(&self) -> [bool; 3] {
        self.actuator
            .as_ref()
            .map_or([false; 3], ActuatorState::saturated)
    }

    /// What a drive's own controller knows of its actuator: the reported
    /// saturation status and, always, where the torque limit cut.
    fn drive_status(&self) -> ([bool; 3], [i8; 3]) {
        (
            self.saturated(),
            self.actuator
                .as_ref()
                .map_or([0; 3], ActuatorState::at_torque_limit),
        )
    }

    /// The drive's period, s.
    fn tick_s(&self) -> f64 {
        let ticks = self.drive.as_ref().map_or(1, |d| d.1);
        self.run.spec().dt_s / f64::from(ticks)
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
        let status = self.drive_status();
        let learn_from_pd = self.run.spec().drive.is_some_and(|d| d.learn_from_pd);
        if let Some((drive, _)) = self.drive.as_mut() {
            let (q, qd) = self.measured;
            let tau = drive_command(drive.as_mut(), t, h, (q, qd), &self.reference, status)?;
            self.tau_fb = Some(tau);
            self.learn_fb = Some(match drive.integral_term() {
                Some(i) if learn_from_pd => tau - i,
                _ => tau,
            });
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
        learning: Option<[JointLearning; 3]>,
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
        // The controller's command due now (delayed by the actuator),
        // held over the period; the drive's own loop adds to it each tick.
        let command = match self.actuator.as_mut() {
            Some(a) => a.delay(out.tau),
            None => out.tau,
        };
        let measured = self.measured;
        let mut taken: Option<Sample> = None;
        let (mut lo, mut hi, mut sum) = (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
            Vector3::zeros(),
        );
        for j in 0..ticks {
            let tj = t + f64::from(j) * h_tick;
            let tau_fb = if j == 0 {
                self.tau_fb
            } else {
                self.drive_tick(tj, h_tick)?
            };
            let (applied, disturbance) = self.applied_torque(tau_fb, command, tj, h_tick)?;
            lo = lo.inf(&applied);
            hi = hi.sup(&applied);
            sum += applied;
            // The step's sample is taken on its first drive tick.
            let sample = (j == 0).then(|| Sampled {
                // Beside a drive, the feedback part is the drive's.
                tau_pd: tau_fb.map_or(out.tau_pd, |fb| fb + out.tau_pd),
                tau_nn: out.tau_nn,
                controller,
                learning,
                measured,
                disturbance,
            });
            let s = self.advance(tj, h_tick, &(applied + disturbance), sample)?;
            taken = taken.or(s);
        }
        // The sample is recorded once the period's ticks are known.
        if let Some(mut s) = taken {
            s.actuator.tau_min = lo;
            s.actuator.tau_max = hi;
            s.actuator.tau_mean = sum / f64::from(ticks);
            s.actuator.saturated = self
                .actuator
                .as_ref()
                .map_or([false; 3], ActuatorState::limited_now);
            sink.record(&s)?;
            self.all.add(&s);
            self.window.add(&s);
            self.takeover.add(&s);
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

    /// The torque on the plant during the drive tick at `tj` (of `h` s):
    /// the drive's command `tau_fb` plus the controller's `command`, as
    /// old as the command latency, through the actuator's limits; and the
    /// disturbance added to it.
    fn applied_torque(
        &mut self,
        tau_fb: Option<Vector3<f64>>,
        command: Vector3<f64>,
        tj: f64,
        h: f64,
    ) -> Result<(Vector3<f64>, Vector3<f64>), Error> {
        let want = match tau_fb {
            Some(fb) => fb + command,
            None => command,
        };
        let applied = match self.actuator.as_mut() {
            Some(a) => {
                let arrived = a.transport(want);
                a.limit(arrived, tj, h)
            }
            None => want,
        };
        let disturbance = self.run.disturbance_at(tj);
        if !(applied + disturbance).iter().all(|v| v.is_finite()) {
            return Err(Error::Diverged {
                time: tj,
                what: "torque",
            });
        }
        Ok((applied, disturbance))
    }

    /// Integrates the plant over one drive tick at `tj` (of `h_tick` s)
    /// under `tau`, in the description's substeps; with `sample`, returns
    /// the step's sample from the state at `tj` (its actuator's statistics
    /// over the period still to fill).
    fn advance(
        &mut self,
        tj: f64,
        h_tick: f64,
        tau: &Vector3<f64>,
        sample: Option<Sampled>,
    ) -> Result<Option<Sample>, Error> {
        let run = &*self.run;
        let substeps = run.spec().substeps;
        let h = h_tick / f64::from(substeps);
        let payload = self.payload;
        let failed = |cause| Error::PlantFailed {
            time: tj,
            torque_nm: tau.amax(),
            cause: Box::new(cause),
        };
        let integrator = run.spec().integrator;
        let mut done = 0;
        let mut taken = None;
        if let Some(parts) = sample {
            // The first stage's forward kinematics is the sample's tool
            // position (the same bits): not computed twice.
            let (next, x) = integrator
                .step_and_position(run.robot(), &self.state, tau, payload, h)
                .map_err(failed)?;
            let sample = Sample {
                t: tj,
                q: self.state.q,
                q_ref: self.reference.q,
                qd: self.state.qd,
                qd_ref: self.reference.qd,
                x,
                x_ref: self.reference.pose.x,
                tau: *tau,
                tau_pd: parts.tau_pd,
                tau_nn: parts.tau_nn,
                payload_kg: payload,
                controller: parts.controller,
                learning: parts.learning,
                actuator: ActuatorSample {
                    q_measured: parts.measured.0,
                    qd_measured: parts.measured.1,
                    disturbance: parts.disturbance,
                    ..ActuatorSample::default()
                },
            };
            taken = Some(sample);
            self.state = next;
            done = 1;
        }
        for _ in done..substeps {
            self.state = integrator
                .step(run.robot(), &self.state, tau, payload, h)
                .map_err(failed)?;
        }
        let mut state = self.state.q.iter().chain(self.state.qd.iter());
        if !state.all(|v| v.is_finite()) {
            return Err(Error::Diverged {
                time: tj + h_tick,
                what: "joint state",
            });
        }
        Ok(taken)
    }

    /// One drive period inside the control period, at `t` (not the
    /// first): the drive measures and computes its command.
    fn drive_tick(&mut self, t: f64, h: f64) -> Result<Option<Vector3<f64>>, Error> {
        let status = self.drive_status();
        let run = &*self.run;
        let Some((drive, _)) = self.drive.as_mut() else {
            return Ok(None);
        };
        let reference = joint_reference(run.robot(), run.trajectory(), t)?;
        let measured = measure(&self.state, &mut self.noise, &mut self.actuator, h);
        drive_command(drive.as_mut(), t, h, measured, &reference, status).map(Some)
    }

    /// The report of the steps applied, for a controller named `controller`
    /// whose final learning state is `learning` (for the guard counters).
    /// Beside a drive the report names both: `pd-drive+slit2fnn`, or
    /// `pd-drive` for the drive alone (controller `none`).
    pub fn report(&self, controller: String, learning: Option<[JointLearning; 3]>) -> Report {
        let spec = &self.run.spec();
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

/// What a step's sample takes from the controller's output.
struct Sampled {
    tau_pd: Vector3<f64>,
    tau_nn: Vector3<f64>,
    controller: usize,
    learning: Option<[JointLearning; 3]>,
    /// What the controllers saw: `q`, `q̇`.
    measured: (Vector3<f64>, Vector3<f64>),
    disturbance: Vector3<f64>,
}

/// The drive's command at `t` from what it measures, its period `h` s.
fn drive_command(
    drive: &mut dyn Controller,
    t: f64,
    h: f64,
    (q, qd): (Vector3<f64>, Vector3<f64>),
    reference: &JointRef,
    (saturated, at_torque_limit): ([bool; 3], [i8; 3]),
) -> Result<Vector3<f64>, Error> {
    let input = ControlInput {
        t,
        dt: h,
        q,
        qd,
        reference,
        tau_fb: None,
        saturated,
        at_torque_limit,
    };
    Ok(drive.control(&input)?.tau)
}

/// What the sensors report of `state`: the angle and rate with the sensor
/// noise, if any, through the encoder, if any (`h` s after the previous
/// measurement).
fn measure(
    state: &State,
    noise: &mut Option<(crate::sim::spec::Noise, Gaussian)>,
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

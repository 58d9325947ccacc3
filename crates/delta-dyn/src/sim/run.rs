//! Running a validated description: the closed loop of plant, reference,
//! controller, sensor noise and events, streamed to a sink, summed up in a
//! [`Report`].

use crate::error::{Error, check};
use crate::{
    Cancel, ControlInput, Controller, Delta, Event, Gaussian, MetricsAccumulator, Pd, Report,
    RunSpec, Sample, Sink, State, Takeover, Trajectory, check_payload, check_workspace,
    joint_reference,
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
}

impl core::fmt::Debug for ValidRun {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("ValidRun")
            .field("spec", &self.spec)
            .finish_non_exhaustive()
    }
}

/// Every check of a run description, in one place.
fn check_spec(s: &RunSpec) -> Result<(), Error> {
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
        s.substeps >= 1,
        "1 or more",
    )?;
    check(
        "payload_kg",
        s.payload_kg,
        s.payload_kg >= 0.0,
        "[0, inf) kg",
    )?;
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
    s.controller.validate()
}

impl ValidRun {
    /// Validates `spec`: its numbers, the robot (and its home), the
    /// controller's settings, the trajectory's parameters, and that the
    /// trajectory stays reachable, inside the joint limits and away from
    /// singularities at every control step (the error says when and
    /// where).
    pub fn new(spec: RunSpec) -> Result<Self, Error> {
        check_spec(&spec)?;
        let robot = Delta::new(spec.robot.clone())?;
        let trajectory = spec.trajectory.build()?;
        check_workspace(&robot, trajectory.as_ref(), spec.duration_s, spec.dt_s)?;
        Ok(Self {
            spec,
            robot,
            trajectory,
        })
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
        let c = &self.spec.controller;
        let mut ctl = c.build(&self.spec.robot)?;
        match self.spec.switch_at_s {
            Some(_) => {
                let mut pd = Pd::new(c.pd_gains().unwrap_or_default())?;
                self.run_with(&mut pd, Some(ctl.as_mut()), sink, cancel)
            }
            None => self.run_with(ctl.as_mut(), None, sink, cancel),
        }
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
        let start = Instant::now();
        let spec = &self.spec;
        let robot = &self.robot;
        let traj = self.trajectory.as_ref();
        let n = self.steps();
        let dt = spec.dt_s;
        let h = dt / f64::from(spec.substeps);
        let q0 = robot.inverse_kinematics(&traj.pose(0.0).x)?;
        let mut state = State {
            q: q0,
            qd: Vector3::zeros(),
        };
        let mut noise = spec.noise.map(|n| (n, Gaussian::new(spec.seed)));
        // The report's window starts at the switch when it falls inside
        // the run (sim 2: the 8 s after the network joins).
        let window_from = spec
            .switch_at_s
            .filter(|&t| t > 0.0 && t < spec.duration_s)
            .unwrap_or(0.0);
        let mut all = MetricsAccumulator::new(0.0, f64::INFINITY);
        let mut window = MetricsAccumulator::new(window_from, f64::INFINITY);
        let mut takeover = Takeover::default();
        let mut max_payload = spec.payload_kg;
        let switch_at = if second.is_some() {
            spec.switch_at_s
        } else {
            None
        };
        for k in 0..n {
            let t = k as f64 * dt;
            if cancel.is_cancelled() {
                return Err(Error::Interrupted { time: t });
            }
            let payload = self.payload_at(t);
            max_payload = max_payload.max(payload);
            let reference = joint_reference(robot, traj, t)?;
            let (mut qm, mut qdm) = (state.q, state.qd);
            if let Some((cfg, g)) = noise.as_mut() {
                qm += Vector3::from_fn(|_, _| g.normal() * cfg.q_std_rad);
                qdm += Vector3::from_fn(|_, _| g.normal() * cfg.qd_std_rad_s);
            }
            let input = ControlInput {
                t,
                dt,
                q: qm,
                qd: qdm,
                reference: &reference,
            };
            let switched = switch_at.is_some_and(|ts| t >= ts);
            let ctl: &mut dyn Controller = match (switched, second.as_deref_mut()) {
                (true, Some(c)) => c,
                _ => &mut *first,
            };
            let out = ctl.control(&input)?;
            let tau = out.tau + self.disturbance_at(t);
            let x = robot.forward_kinematics(&state.q)?;
            let sample = Sample {
                t,
                q: state.q,
                q_ref: reference.q,
                qd: state.qd,
                qd_ref: reference.qd,
                x,
                x_ref: reference.pose.x,
                tau,
                tau_pd: out.tau_pd,
                tau_nn: out.tau_nn,
                payload_kg: payload,
                controller: usize::from(switched),
                learning: ctl.learning(),
            };
            if !tau.iter().all(|v| v.is_finite()) {
                return Err(Error::Diverged {
                    time: t,
                    what: "torque",
                });
            }
            sink.record(&sample)?;
            all.add(&sample);
            window.add(&sample);
            takeover.add(&sample);
            for _ in 0..spec.substeps {
                state = spec.integrator.step(robot, &state, &tau, payload, h)?;
            }
            if !(state.q.iter().chain(state.qd.iter()).all(|v| v.is_finite())) {
                return Err(Error::Diverged {
                    time: t + dt,
                    what: "joint state",
                });
            }
        }
        let last: &dyn Controller = match (switch_at, second.as_deref()) {
            (Some(_), Some(c)) => c,
            _ => first,
        };
        let guard_counts = last.learning().map(|j| {
            j.iter().fold(GuardStats::default(), |mut a, l| {
                a += l.guards;
                a
            })
        });
        let controller = match (switch_at, second.as_deref()) {
            (Some(_), Some(c)) => format!("{}+{}", first.name(), c.name()),
            _ => first.name().to_string(),
        };
        let end = n as f64 * dt;
        let wall_time_s = start.elapsed().as_secs_f64();
        Ok(Report {
            scenario: spec.display_name().to_string(),
            controller,
            duration_s: spec.duration_s,
            dt_s: dt,
            payload_kg: max_payload,
            metrics: all.finish_at(end),
            window: window.finish_at(end),
            takeover_time_s: takeover.overall(),
            takeover_per_joint_s: takeover.per_joint(),
            guard_counts,
            wall_time_s,
            real_time_factor: if wall_time_s > 0.0 {
                spec.duration_s / wall_time_s
            } else {
                f64::INFINITY
            },
        })
    }
}

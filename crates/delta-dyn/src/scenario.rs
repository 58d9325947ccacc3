//! Closed-loop scenarios: a robot, a trajectory, a controller, a control
//! period and events, run to time series and metrics.

use crate::controller::{ControlInput, Controller};
use crate::error::{Error, check};
use crate::integrator::{Integrator, State};
use crate::kinematics::Delta;
use crate::metrics::{Metrics, MetricsAccumulator, Takeover};
use crate::noise::Gaussian;
use crate::sink::{Sample, Sink};
use crate::trajectory::{Circle, Trajectory, check_workspace, joint_reference};
use it2fnn::GuardStats;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Something that happens during a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Event {
    /// From `at_s` on, the payload is `kg` (sim 3: 2 kg at 4 s).
    Payload {
        /// When, s.
        at_s: f64,
        /// The new payload, kg.
        kg: f64,
    },
    /// A torque added to the controller's during `[from_s, to_s)`.
    Disturbance {
        /// Start, s.
        from_s: f64,
        /// End, s.
        to_s: f64,
        /// The torque per joint, N·m.
        torque_nm: [f64; 3],
    },
}

/// Seeded Gaussian noise on the measured `q` and `q̇`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Noise {
    /// Standard deviation on `q`, rad.
    pub q_std_rad: f64,
    /// Standard deviation on `q̇`, rad/s.
    pub qd_std_rad_s: f64,
    /// Seed of the generator.
    pub seed: u64,
}

/// A closed-loop experiment.
#[derive(Clone)]
pub struct Scenario {
    /// Name (`sim1`, `sim2`, `sim3`, or the trajectory's).
    pub name: String,
    /// The plant.
    pub robot: Delta,
    /// The reference.
    pub trajectory: Arc<dyn Trajectory>,
    /// Duration, s.
    pub duration_s: f64,
    /// Control period, s. Default 1 ms (NOTES.md §6).
    pub dt_s: f64,
    /// Plant integration steps per control period. Default 1: RK4 at 1 ms
    /// is accurate far below the errors of interest (computed torque with
    /// the exact model tracks the circle to ~2e-6 rad).
    pub substeps: u32,
    /// The integrator.
    pub integrator: Integrator,
    /// Payload at the start, kg.
    pub payload_kg: f64,
    /// Events, in any order.
    pub events: Vec<Event>,
    /// Sensor noise, if any.
    pub noise: Option<Noise>,
    /// When the second controller takes over (sim 2: the IT2FNN joins at
    /// 8 s), if a second one is given to [`run`](Self::run).
    pub switch_at_s: Option<f64>,
    /// Start of the window of [`Summary::window`], s.
    pub window_from_s: f64,
}

impl core::fmt::Debug for Scenario {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Scenario")
            .field("name", &self.name)
            .field("trajectory", &self.trajectory.name())
            .field("duration_s", &self.duration_s)
            .field("dt_s", &self.dt_s)
            .field("payload_kg", &self.payload_kg)
            .field("events", &self.events)
            .field("switch_at_s", &self.switch_at_s)
            .finish_non_exhaustive()
    }
}

/// What a run returns: the metrics over the whole run and over the window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Controller name(s), `first+second` after a switch.
    pub controller: String,
    /// Duration, s.
    pub duration_s: f64,
    /// Control period, s.
    pub dt_s: f64,
    /// Largest payload during the run, kg.
    pub payload_kg: f64,
    /// Metrics over the whole run.
    pub metrics: Metrics,
    /// Metrics over `[window_from_s, duration_s)`.
    pub window: Metrics,
    /// When every joint's network took over for good, s (None if not, or
    /// if no learning controller ran).
    pub takeover_time_s: Option<f64>,
    /// The same per joint.
    pub takeover_per_joint_s: [Option<f64>; 3],
    /// Guard counters summed over the joints at the end (learning
    /// controllers only).
    pub guard_counts: Option<GuardStats>,
    /// Control steps run.
    pub steps: usize,
}

impl Scenario {
    /// A scenario with the defaults: 1 ms control period, one RK4 step per
    /// period, no payload, no events.
    pub fn new(
        name: impl Into<String>,
        robot: Delta,
        trajectory: Arc<dyn Trajectory>,
        duration_s: f64,
    ) -> Self {
        Self {
            name: name.into(),
            robot,
            trajectory,
            duration_s,
            dt_s: 1e-3,
            substeps: 1,
            integrator: Integrator::Rk4,
            payload_kg: 0.0,
            events: Vec::new(),
            noise: None,
            switch_at_s: None,
            window_from_s: 0.0,
        }
    }

    /// Sim 1 (NOTES.md §7): the circle of Eq. (62), 8 s, from rest at
    /// (0, 0, −0.6769).
    pub fn sim1(robot: Delta) -> Self {
        Self::new("sim1", robot, Arc::new(Circle::paper()), 8.0)
    }

    /// Sim 2: the circle for 16 s; PD alone for the first 8 s, the
    /// learning controller joins at 8 s.
    pub fn sim2(robot: Delta) -> Self {
        Self {
            switch_at_s: Some(8.0),
            window_from_s: 8.0,
            ..Self::new("sim2", robot, Arc::new(Circle::paper()), 16.0)
        }
    }

    /// Sim 3: Eq. (63) (`helix`), 8 s, a 2 kg payload added at 4 s.
    pub fn sim3(robot: Delta) -> Self {
        Self {
            events: vec![Event::Payload { at_s: 4.0, kg: 2.0 }],
            ..Self::new("sim3", robot, Arc::new(Circle::helix()), 8.0)
        }
    }

    /// Control steps in the run.
    pub fn steps(&self) -> usize {
        (self.duration_s / self.dt_s).round() as usize
    }

    /// Checks the settings and that the trajectory stays in the workspace
    /// at every control step.
    pub fn validate(&self) -> Result<(), Error> {
        check(
            "duration_s",
            self.duration_s,
            self.duration_s > 0.0,
            "(0, inf)",
        )?;
        check(
            "dt_s",
            self.dt_s,
            self.dt_s > 0.0 && self.dt_s <= self.duration_s,
            "(0, duration_s]",
        )?;
        check(
            "substeps",
            f64::from(self.substeps),
            self.substeps >= 1,
            "1 or more",
        )?;
        check(
            "payload_kg",
            self.payload_kg,
            self.payload_kg >= 0.0,
            "[0, inf)",
        )?;
        check(
            "window_from_s",
            self.window_from_s,
            self.window_from_s >= 0.0 && self.window_from_s < self.duration_s,
            "[0, duration_s)",
        )?;
        if let Some(t) = self.switch_at_s {
            check("switch_at_s", t, t >= 0.0, "[0, inf)")?;
        }
        for e in &self.events {
            match *e {
                Event::Payload { at_s, kg } => {
                    check("payload event at_s", at_s, at_s >= 0.0, "[0, inf)")?;
                    check("payload event kg", kg, kg >= 0.0, "[0, inf)")?;
                }
                Event::Disturbance {
                    from_s,
                    to_s,
                    torque_nm,
                } => {
                    check("disturbance from_s", from_s, from_s >= 0.0, "[0, inf)")?;
                    check("disturbance to_s", to_s, to_s >= from_s, "[from_s, inf)")?;
                    for t in torque_nm {
                        check("disturbance torque_nm", t, true, "finite values")?;
                    }
                }
            }
        }
        if let Some(n) = &self.noise {
            check(
                "noise q_std_rad",
                n.q_std_rad,
                n.q_std_rad >= 0.0,
                "[0, inf)",
            )?;
            check(
                "noise qd_std_rad_s",
                n.qd_std_rad_s,
                n.qd_std_rad_s >= 0.0,
                "[0, inf)",
            )?;
        }
        check_workspace(
            &self.robot,
            self.trajectory.as_ref(),
            self.duration_s,
            self.dt_s,
        )
    }

    /// The payload at `t`, kg: the last payload event at or before `t`.
    pub fn payload_at(&self, t: f64) -> f64 {
        let mut best: Option<(f64, f64)> = None;
        for e in &self.events {
            if let Event::Payload { at_s, kg } = *e
                && at_s <= t
                && best.is_none_or(|(b, _)| at_s >= b)
            {
                best = Some((at_s, kg));
            }
        }
        best.map_or(self.payload_kg, |(_, kg)| kg)
    }

    fn disturbance_at(&self, t: f64) -> Vector3<f64> {
        let mut d = Vector3::zeros();
        for e in &self.events {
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

    /// Runs the scenario with `first` (and `second` from `switch_at_s` on),
    /// sending every control step to `sink`. Validates first.
    pub fn run(
        &self,
        first: &mut dyn Controller,
        mut second: Option<&mut dyn Controller>,
        sink: &mut dyn Sink,
    ) -> Result<Summary, Error> {
        self.validate()?;
        let robot = &self.robot;
        let traj = self.trajectory.as_ref();
        let n = self.steps();
        let dt = self.dt_s;
        let h = dt / f64::from(self.substeps);
        let q0 = robot.inverse_kinematics(&traj.pose(0.0).x)?;
        let mut state = State {
            q: q0,
            qd: Vector3::zeros(),
        };
        let mut noise = self.noise.map(|n| (n, Gaussian::new(n.seed)));
        let mut all = MetricsAccumulator::new(0.0, f64::INFINITY);
        let mut window = MetricsAccumulator::new(self.window_from_s, f64::INFINITY);
        let mut takeover = Takeover::default();
        let mut max_payload = self.payload_kg;
        let switch_at = if second.is_some() {
            self.switch_at_s
        } else {
            None
        };
        for k in 0..n {
            let t = k as f64 * dt;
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
            for _ in 0..self.substeps {
                state = self.integrator.step(robot, &state, &tau, payload, h)?;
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
        let name = match (switch_at, second.as_deref()) {
            (Some(_), Some(c)) => format!("{}+{}", first.name(), c.name()),
            _ => first.name().to_string(),
        };
        let end = n as f64 * dt;
        let fix = |m: Metrics| Metrics { to_s: end, ..m };
        Ok(Summary {
            scenario: self.name.clone(),
            controller: name,
            duration_s: self.duration_s,
            dt_s: dt,
            payload_kg: max_payload,
            metrics: fix(all.finish()),
            window: fix(window.finish()),
            takeover_time_s: takeover.overall(),
            takeover_per_joint_s: takeover.per_joint(),
            guard_counts,
            steps: n,
        })
    }
}

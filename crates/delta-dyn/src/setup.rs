//! Building runs from names and configuration files: the one place where a
//! command line, a Python call or a TOML file becomes a [`Scenario`] and its
//! controllers, so that every front end runs the same code.

use crate::controller::{ComputedTorque, Controller, Pd, PdGravity, Pid};
use crate::error::{Error, check};
use crate::kinematics::Delta;
use crate::learning_ctl::learning_controller;
use crate::metrics::Metrics;
use crate::params::DeltaParams;
use crate::pick_place::PickPlace;
use crate::scenario::{Event, Noise, Scenario, Summary};
use crate::sink::Sink;
use crate::trajectory::{Circle, Trajectory};
use crate::waypoints::Waypoints;
use it2fnn::{GuardStats, Kind};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The controllers a run can use, by their command-line names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// PD + interval type-2 FNN (the paper's SLIT2FNN).
    Slit2fnn,
    /// PD + type-1 FNN with the same learning laws.
    T1fnn,
    /// PD alone.
    Pd,
    /// PID with anti-windup.
    Pid,
    /// PD with model-based gravity compensation.
    PdGravity,
    /// Model-based computed torque.
    ComputedTorque,
}

impl ControllerKind {
    /// Every kind, in the order tables list them.
    pub const ALL: [ControllerKind; 6] = [
        ControllerKind::Pd,
        ControllerKind::Pid,
        ControllerKind::PdGravity,
        ControllerKind::ComputedTorque,
        ControllerKind::T1fnn,
        ControllerKind::Slit2fnn,
    ];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Slit2fnn => "slit2fnn",
            ControllerKind::T1fnn => "t1fnn",
            ControllerKind::Pd => "pd",
            ControllerKind::Pid => "pid",
            ControllerKind::PdGravity => "pd-gravity",
            ControllerKind::ComputedTorque => "computed-torque",
        }
    }

    /// Whether it learns (and so reports a takeover time and guards).
    pub fn learns(self) -> bool {
        matches!(self, ControllerKind::Slit2fnn | ControllerKind::T1fnn)
    }
}

impl std::str::FromStr for ControllerKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self, Error> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| Error::UnknownName {
                what: "controller",
                name: s.to_string(),
                allowed: "slit2fnn, t1fnn, pd, pid, pd-gravity, computed-torque",
            })
    }
}

/// PD gains, N·m/rad and N·m·s/rad.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PdConfig {
    /// `K_P`, N·m/rad. Default 80 (NOTES.md §6).
    pub kp: f64,
    /// `K_D`, N·m·s/rad. Default 5 (NOTES.md §6).
    pub kd: f64,
}

impl Default for PdConfig {
    fn default() -> Self {
        Self { kp: 80.0, kd: 5.0 }
    }
}

/// PID gains (see [`Pid`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PidConfig {
    /// `K_P`, N·m/rad. Default 80.
    pub kp: f64,
    /// `K_I`, N·m/(rad·s). Default 400.
    pub ki: f64,
    /// `K_D`, N·m·s/rad. Default 5.
    pub kd: f64,
    /// Bound on the integral term, N·m. Default 20.
    pub integral_limit_nm: f64,
}

impl Default for PidConfig {
    fn default() -> Self {
        let p = Pid::default();
        Self {
            kp: p.kp,
            ki: p.ki,
            kd: p.kd,
            integral_limit_nm: p.integral_limit_nm,
        }
    }
}

/// The model of a model-based controller.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ModelConfig {
    /// Every mass of the model times this (1 = exact; 1.2 = 20 % heavy).
    pub mass_scale: f64,
    /// Natural frequency of computed torque's error dynamics, rad/s.
    /// Default 40.
    pub omega: f64,
}

impl Default for ModelConfig {
    fn default() -> Self {
        Self {
            mass_scale: 1.0,
            omega: 40.0,
        }
    }
}

/// The learning controllers' network: MFs per input and the `it2fnn`
/// configuration (its PD gains are the SLIT2FNN's).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NetworkConfig {
    /// MFs of the error `e` (the paper's I), 2 to 5. Default 2.
    pub mfs_e: usize,
    /// MFs of `ė` (the paper's J), 2 to 5. Default 2.
    pub mfs_de: usize,
    /// The network and its learning laws.
    pub it2fnn: it2fnn::Config<f64>,
}

impl Default for NetworkConfig {
    fn default() -> Self {
        Self {
            mfs_e: 2,
            mfs_de: 2,
            it2fnn: it2fnn::Config::default(),
        }
    }
}

/// Every controller's settings, as in `--controller-config ctl.toml`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerConfig {
    /// PD (also the PD of sim 2's first half).
    pub pd: PdConfig,
    /// PID.
    pub pid: PidConfig,
    /// PD with gravity compensation: its model.
    pub pd_gravity: ModelConfig,
    /// Computed torque: its model and error dynamics.
    pub computed_torque: ModelConfig,
    /// SLIT2FNN and T1FNN.
    pub network: NetworkConfig,
}

impl ControllerConfig {
    /// Parses TOML (missing keys take their defaults).
    pub fn from_toml_str(s: &str) -> Result<Self, Error> {
        toml::from_str(s).map_err(|e| Error::Toml {
            path: "<string>".into(),
            message: crate::error::toml_message(s, &e),
        })
    }

    /// Reads a TOML file.
    pub fn from_toml_file(path: impl AsRef<std::path::Path>) -> Result<Self, Error> {
        crate::error::load_toml(path.as_ref())
    }

    /// The settings as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_default()
    }

    /// Builds a controller of `kind` for the robot `params`.
    pub fn build(
        &self,
        kind: ControllerKind,
        params: &DeltaParams,
    ) -> Result<Box<dyn Controller>, Error> {
        let pd = Pd::new(self.pd.kp, self.pd.kd)?;
        Ok(match kind {
            ControllerKind::Pd => Box::new(pd),
            ControllerKind::Pid => {
                let p = &self.pid;
                Box::new(Pid::new(p.kp, p.ki, p.kd, p.integral_limit_nm)?)
            }
            ControllerKind::PdGravity => {
                Box::new(PdGravity::new(pd, params, self.pd_gravity.mass_scale)?)
            }
            ControllerKind::ComputedTorque => {
                let m = &self.computed_torque;
                Box::new(ComputedTorque::new(m.omega, params, m.mass_scale)?)
            }
            ControllerKind::Slit2fnn | ControllerKind::T1fnn => {
                let n = &self.network;
                let k = if kind == ControllerKind::Slit2fnn {
                    Kind::Type2
                } else {
                    Kind::Type1
                };
                learning_controller(k, n.mfs_e, n.mfs_de, n.it2fnn)?
            }
        })
    }
}

/// A trajectory by name: `circle`, `helix`, `pick-place` (optionally
/// `pick-place:CYCLE_S`) or `waypoints:FILE.csv`.
pub fn trajectory_by_name(spec: &str) -> Result<Arc<dyn Trajectory>, Error> {
    let unknown = || Error::UnknownName {
        what: "trajectory",
        name: spec.to_string(),
        allowed: "circle, helix, pick-place, pick-place:CYCLE_S, waypoints:FILE.csv",
    };
    Ok(match spec.split_once(':') {
        None => match spec {
            "circle" => Arc::new(Circle::paper()),
            "helix" => Arc::new(Circle::helix()),
            "pick-place" => Arc::new(PickPlace::default()),
            _ => return Err(unknown()),
        },
        Some(("waypoints", file)) => Arc::new(Waypoints::from_csv(file)?),
        Some(("pick-place", cycle)) => {
            let c: f64 = cycle.trim_end_matches('s').parse().map_err(|_| unknown())?;
            Arc::new(PickPlace::with_cycle(c)?)
        }
        Some(_) => return Err(unknown()),
    })
}

/// Everything one run needs, with the defaults of the paper's sim 3 (helix,
/// 2 kg from 4 s, 8 s at 1 kHz, SLIT2FNN).
#[derive(Debug, Clone, PartialEq)]
pub struct RunSettings {
    /// Trajectory name (see [`trajectory_by_name`]).
    pub trajectory: String,
    /// The controller.
    pub controller: ControllerKind,
    /// Payload added at `payload_at_s`, kg.
    pub payload_kg: f64,
    /// When the payload is added, s (0 = from the start).
    pub payload_at_s: f64,
    /// Duration, s.
    pub duration_s: f64,
    /// Control period, s.
    pub dt_s: f64,
    /// Plant integration steps per control period.
    pub substeps: u32,
    /// Sensor noise, if any.
    pub noise: Option<Noise>,
    /// Sim 2's switch: PD alone until this time, then the controller.
    pub switch_at_s: Option<f64>,
    /// The robot.
    pub robot: DeltaParams,
    /// The controllers' settings.
    pub controllers: ControllerConfig,
}

impl Default for RunSettings {
    fn default() -> Self {
        Self {
            trajectory: "helix".into(),
            controller: ControllerKind::Slit2fnn,
            payload_kg: 2.0,
            payload_at_s: 4.0,
            duration_s: 8.0,
            dt_s: 1e-3,
            substeps: 1,
            noise: None,
            switch_at_s: None,
            robot: DeltaParams::default(),
            controllers: ControllerConfig::default(),
        }
    }
}

impl RunSettings {
    /// The paper's sim 1, 2 or 3 (NOTES.md §7) with `controller`.
    pub fn preset(name: &str, controller: ControllerKind) -> Result<Self, Error> {
        let d = Self {
            controller,
            ..Self::default()
        };
        Ok(match name {
            "sim1" => Self {
                trajectory: "circle".into(),
                payload_kg: 0.0,
                payload_at_s: 0.0,
                ..d
            },
            "sim2" => Self {
                trajectory: "circle".into(),
                payload_kg: 0.0,
                payload_at_s: 0.0,
                duration_s: 16.0,
                switch_at_s: Some(8.0),
                ..d
            },
            "sim3" => d,
            _ => {
                return Err(Error::UnknownName {
                    what: "preset",
                    name: name.into(),
                    allowed: "sim1, sim2, sim3",
                });
            }
        })
    }

    /// The preset these settings are, if any (`sim1`, `sim2`, `sim3`).
    pub fn preset_name(&self) -> Option<&'static str> {
        ["sim1", "sim2", "sim3"].into_iter().find(|n| {
            Self::preset(n, self.controller).is_ok_and(|p| {
                p.trajectory == self.trajectory
                    && p.payload_kg == self.payload_kg
                    && (p.payload_kg == 0.0 || p.payload_at_s == self.payload_at_s)
                    && p.duration_s == self.duration_s
                    && p.dt_s == self.dt_s
                    && p.switch_at_s == self.switch_at_s
                    && self.noise.is_none()
            })
        })
    }

    /// The scenario (validated when run).
    pub fn scenario(&self) -> Result<Scenario, Error> {
        check(
            "payload_kg",
            self.payload_kg,
            self.payload_kg >= 0.0,
            "[0, inf)",
        )?;
        check(
            "payload_at_s",
            self.payload_at_s,
            self.payload_at_s >= 0.0,
            "[0, inf)",
        )?;
        let robot = Delta::new(self.robot.clone())?;
        let traj = trajectory_by_name(&self.trajectory)?;
        let name = self.preset_name().map_or_else(
            || {
                self.trajectory
                    .split(':')
                    .next()
                    .unwrap_or("run")
                    .to_string()
            },
            String::from,
        );
        let mut sc = Scenario::new(name, robot, traj, self.duration_s);
        sc.dt_s = self.dt_s;
        sc.substeps = self.substeps;
        sc.noise = self.noise;
        sc.switch_at_s = self.switch_at_s;
        // The window of the report starts at the switch (sim 2: 8 s), if the
        // switch happens during the run.
        if let Some(t) = self.switch_at_s
            && t > 0.0
            && t < self.duration_s
        {
            sc.window_from_s = t;
        }
        if self.payload_kg > 0.0 {
            if self.payload_at_s == 0.0 {
                sc.payload_kg = self.payload_kg;
            } else {
                sc.events.push(Event::Payload {
                    at_s: self.payload_at_s,
                    kg: self.payload_kg,
                });
            }
        }
        Ok(sc)
    }

    /// Runs it, streaming samples to `sink`; `wall_time_s` is measured here.
    pub fn run(&self, sink: &mut dyn Sink) -> Result<Report, Error> {
        let sc = self.scenario()?;
        let mut ctl = self.controllers.build(self.controller, sc.robot.params())?;
        let start = std::time::Instant::now();
        let summary = match self.switch_at_s {
            // Sim 2: PD alone first, with the PD gains of the configuration.
            Some(_) => {
                let mut pd = Pd::new(self.controllers.pd.kp, self.controllers.pd.kd)?;
                sc.run(&mut pd, Some(ctl.as_mut()), sink)?
            }
            None => sc.run(ctl.as_mut(), None, sink)?,
        };
        Ok(Report::new(&summary, start.elapsed().as_secs_f64()))
    }
}

/// The machine-readable result of a run: the field names of the CLI's
/// `--summary` file and of Python's `simulate`, stable across versions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// Scenario name (`sim1`, `sim2`, `sim3`, or the trajectory's).
    pub scenario: String,
    /// Controller name (`pd+slit2fnn` after sim 2's switch).
    pub controller: String,
    /// Duration, s.
    pub duration_s: f64,
    /// Control period, s.
    pub dt_s: f64,
    /// Largest payload during the run, kg.
    pub payload_kg: f64,
    /// RMSE of `q_d − q` per joint over the whole run, rad.
    pub rmse_joint_rad: [f64; 3],
    /// RMSE of `X_d − X` per axis over the whole run, m.
    pub rmse_position_m: [f64; 3],
    /// Largest `|q_d − q|` per joint, rad.
    pub max_abs_error_joint_rad: [f64; 3],
    /// Largest `|X_d − X|` per axis, m.
    pub max_abs_error_position_m: [f64; 3],
    /// When every joint's network took over for good, s; null when not
    /// applicable.
    pub takeover_time_s: Option<f64>,
    /// Guard counters summed over the joints; null for non-learning
    /// controllers.
    pub guard_counts: Option<GuardStats>,
    /// Metrics over the window after sim 2's switch (the whole run
    /// otherwise).
    pub window: Metrics,
    /// Wall-clock time of the run, s.
    pub wall_time_s: f64,
    /// Simulated seconds per wall-clock second.
    pub real_time_factor: f64,
}

impl Report {
    /// The report of a run that took `wall_time_s`.
    pub fn new(s: &Summary, wall_time_s: f64) -> Self {
        let m = &s.metrics;
        Self {
            scenario: s.scenario.clone(),
            controller: s.controller.clone(),
            duration_s: s.duration_s,
            dt_s: s.dt_s,
            payload_kg: s.payload_kg,
            rmse_joint_rad: m.rmse_joint_rad,
            rmse_position_m: m.rmse_position_m,
            max_abs_error_joint_rad: m.max_abs_error_joint_rad,
            max_abs_error_position_m: m.max_abs_error_position_m,
            takeover_time_s: s.takeover_time_s,
            guard_counts: s.guard_counts,
            window: s.window,
            wall_time_s,
            real_time_factor: if wall_time_s > 0.0 {
                s.duration_s / wall_time_s
            } else {
                f64::INFINITY
            },
        }
    }
}

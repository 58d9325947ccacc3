//! What a front end asks for: a base description (default, a preset, a
//! run file or a log) and the options given on top of it. The CLI's flags
//! and Python's keywords both fill a [`RunOverrides`]; this is the one
//! place where they become a [`RunSpec`].

use delta_dyn::Error;
use delta_dyn::control::{ControllerConfig, ControllerKind, ControllerSpec, Tuning};
use delta_dyn::model::DeltaParams;
use delta_dyn::reference::{PickPlace, TrajectorySpec, Waypoints};
use delta_dyn::sim::{Actuator, Drive, Noise, Preset, RunSpec};
use std::path::{Path, PathBuf};

/// Where a run description starts from before options are applied.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Base {
    /// [`RunSpec::default`]: the helix, no payload, SLIT2FNN, 8 s at 1 kHz.
    #[default]
    Default,
    /// One of the paper's experiments.
    Preset(Preset),
    /// A run file (TOML, or JSON for `.json`) or an MCAP log (`.mcap`),
    /// whose stored description replays the logged run.
    File(PathBuf),
    /// A description given whole (Python's `spec=` dict).
    Spec(Box<RunSpec>),
}

impl Base {
    /// The description.
    pub fn spec(&self) -> Result<RunSpec, Error> {
        match self {
            Base::Default => Ok(RunSpec::default()),
            Base::Preset(p) => Ok(RunSpec::preset(*p)),
            Base::File(path) => load_spec(path),
            Base::Spec(s) => Ok((**s).clone()),
        }
    }
}

/// Reads a run description from a TOML or JSON run file, or from the
/// metadata of an MCAP log, by the file's extension (`.mcap`, `.json`,
/// anything else TOML).
pub fn load_spec(path: &Path) -> Result<RunSpec, Error> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if ext.eq_ignore_ascii_case("mcap") {
        return delta_log::spec_from_log(path);
    }
    let name = path.display().to_string();
    let text = delta_dyn::input::read_input(path)?;
    let named = |e: Error| match e {
        Error::Parse { message, .. } => Error::Parse {
            path: name.clone(),
            message,
        },
        other => other,
    };
    if ext.eq_ignore_ascii_case("json") {
        RunSpec::from_json_str(&text).map_err(named)
    } else {
        RunSpec::from_toml_str(&text).map_err(named)
    }
}

/// The trajectory syntax of the command line and of Python's
/// `trajectory=`: `circle`, `helix`, `pick-place`, `pick-place:CYCLE_S`
/// (e.g. `pick-place:1.5` or `pick-place:1.5s`) or `waypoints:FILE.csv`
/// (the file is read now: the description holds its points).
pub fn parse_trajectory(text: &str) -> Result<TrajectorySpec, Error> {
    let unknown = || Error::UnknownName {
        what: "trajectory",
        name: text.to_string(),
        allowed: "circle, helix, pick-place, pick-place:CYCLE_S, waypoints:FILE.csv",
    };
    Ok(match text.split_once(':') {
        None => match text {
            "circle" => TrajectorySpec::Circle {},
            "helix" => TrajectorySpec::Helix {},
            "pick-place" => TrajectorySpec::PickPlace(PickPlace::default()),
            _ => return Err(unknown()),
        },
        Some(("pick-place", cycle)) => {
            let cycle_s: f64 = cycle.trim_end_matches('s').parse().map_err(|_| unknown())?;
            TrajectorySpec::PickPlace(PickPlace {
                cycle_s,
                ..PickPlace::default()
            })
        }
        Some(("waypoints", file)) => TrajectorySpec::Waypoints {
            points: Waypoints::read_csv_points(file)?,
        },
        Some(_) => return Err(unknown()),
    })
}

/// The controller `kind` for a run whose base has `base`: the base's own
/// settings when it is that kind and no settings file is given, otherwise
/// the settings of `config` (or the defaults).
pub fn controller_for(
    kind: ControllerKind,
    base: &ControllerSpec,
    config: Option<&ControllerConfig>,
) -> ControllerSpec {
    match config {
        None if base.kind() == kind => *base,
        None => kind.default_spec(),
        Some(c) => c.spec(kind),
    }
}

/// Options on top of a [`Base`], each `None` when not given. Units are SI
/// (the CLI converts `2kg`, `500ms` before).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunOverrides {
    /// Where the description starts.
    pub base: Base,
    /// The name reports give the run.
    pub name: Option<String>,
    /// The trajectory.
    pub trajectory: Option<TrajectorySpec>,
    /// The controller ([`controller_for`]).
    pub controller: Option<ControllerKind>,
    /// The controller with its settings, given whole (Python's
    /// `controller={"kind": "pid", "ki": 300}`); wins over `controller`.
    pub controller_spec: Option<ControllerSpec>,
    /// Every controller's settings (`--controller-config`).
    pub controller_config: Option<ControllerConfig>,
    /// Gains set on the controller where it has them.
    pub tuning: Tuning,
    /// The robot.
    pub robot: Option<DeltaParams>,
    /// Payload, kg: replaces the payload schedule with one step of this
    /// mass at `payload_at_s` (or the base's step time).
    pub payload_kg: Option<f64>,
    /// When the payload arrives, s (0 = from the start).
    pub payload_at_s: Option<f64>,
    /// Duration, s.
    pub duration_s: Option<f64>,
    /// Control period, s.
    pub dt_s: Option<f64>,
    /// Plant integration steps per control period.
    pub substeps: Option<u32>,
    /// PD alone until this time, then the controller, s.
    pub switch_at_s: Option<f64>,
    /// Sensor noise on `q`, rad ([`Noise::from_q_std`]).
    pub noise_q_std_rad: Option<f64>,
    /// Seed of the noise.
    pub seed: Option<u64>,
    /// The actuator's limits, encoder and delay.
    pub actuator: ActuatorOverrides,
    /// The existing drive the controller works beside.
    pub drive: DriveOverrides,
}

/// Actuator fields given on top of the base's actuator (or the ideal one):
/// each `None` when not given. See [`Actuator`] for units and ranges.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ActuatorOverrides {
    /// The whole actuator (Python's `actuator={...}`); the fields below
    /// apply on top of it.
    pub whole: Option<Actuator>,
    /// Torque saturation, N·m.
    pub torque_limit_nm: Option<f64>,
    /// Torque slew-rate limit, N·m/s.
    pub slew_nm_per_s: Option<f64>,
    /// Encoder counts per revolution.
    pub encoder_counts: Option<u32>,
    /// Computation delay, control periods.
    pub delay_periods: Option<u32>,
    /// Whether the drive reports saturation to the controller.
    pub report_saturation: Option<bool>,
}

impl ActuatorOverrides {
    /// Whether any field is given.
    pub fn any(&self) -> bool {
        self.whole.is_some()
            || self.torque_limit_nm.is_some()
            || self.slew_nm_per_s.is_some()
            || self.encoder_counts.is_some()
            || self.delay_periods.is_some()
            || self.report_saturation.is_some()
    }

    /// The actuator of a description whose base has `base`.
    pub fn apply(&self, base: Option<Actuator>) -> Option<Actuator> {
        if !self.any() {
            return base;
        }
        let mut a = self.whole.or(base).unwrap_or_default();
        if let Some(v) = self.torque_limit_nm {
            a.torque_limit_nm = Some(v);
        }
        if let Some(v) = self.slew_nm_per_s {
            a.slew_nm_per_s = Some(v);
        }
        if let Some(v) = self.encoder_counts {
            a.encoder_counts = Some(v);
        }
        if let Some(v) = self.delay_periods {
            a.delay_periods = v;
        }
        if let Some(v) = self.report_saturation {
            a.report_saturation = v;
        }
        Some(a)
    }
}

/// Drive fields given on top of the base's drive (or
/// [`Drive::default`], PD with the default gains at the control rate).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DriveOverrides {
    /// The drive's controller kind, with the base drive's settings when it
    /// is that kind (the defaults otherwise).
    pub kind: Option<ControllerKind>,
    /// The drive's controller with its settings, given whole (Python's
    /// `drive={"kind": "pid", "ki": 50}`); wins over `kind`.
    pub spec: Option<ControllerSpec>,
    /// Drive periods per control period.
    pub ticks: Option<u32>,
    /// The drive's gains (`kp`, `kd`; `beta` is not a drive gain).
    pub tuning: Tuning,
}

impl DriveOverrides {
    /// Whether any field is given.
    pub fn any(&self) -> bool {
        self.kind.is_some()
            || self.spec.is_some()
            || self.ticks.is_some()
            || self.tuning.kp.is_some()
            || self.tuning.kd.is_some()
            || self.tuning.beta.is_some()
    }

    /// The drive of a description whose base has `base`; an error names a
    /// gain the drive's controller does not have.
    pub fn apply(&self, base: Option<Drive>) -> Result<Option<Drive>, Error> {
        if !self.any() {
            return Ok(base);
        }
        let mut d = base.unwrap_or_default();
        if let Some(c) = self.spec {
            d.controller = c;
        } else if let Some(kind) = self.kind {
            d.controller = controller_for(kind, &d.controller, None);
        }
        if let Some(t) = self.ticks {
            d.ticks = t;
        }
        let unused = d.controller.tune(&self.tuning);
        if let Some(name) = unused.first() {
            return Err(Error::UnknownName {
                what: "gain for the drive",
                name: format!("{name} (drive {})", d.controller.kind()),
                allowed: "kp and kd for a pd, pid or pd-gravity drive",
            });
        }
        Ok(Some(d))
    }
}

impl RunOverrides {
    /// The description: the base with every given option applied, and the
    /// names (`kp`, `kd`, `beta`) of tuning gains the controller does not
    /// have. Not validated: see [`RunSpec::validate`].
    ///
    /// A preset changed in what defines its scenario (trajectory, payload,
    /// duration, period, substeps, switch, noise, actuator, drive) is no
    /// longer the paper's experiment: unless a name is given it is then named after its
    /// trajectory.
    pub fn apply(&self) -> Result<(RunSpec, Vec<&'static str>), Error> {
        let mut s = self.base.spec()?;
        let scenario_changed = self.trajectory.is_some()
            || self.payload_kg.is_some()
            || self.payload_at_s.is_some()
            || self.duration_s.is_some()
            || self.dt_s.is_some()
            || self.substeps.is_some()
            || self.switch_at_s.is_some()
            || self.noise_q_std_rad.is_some()
            || self.actuator.any()
            || self.drive.any();
        if scenario_changed {
            s.name = None;
        }
        if let Some(n) = &self.name {
            s.name = Some(n.clone());
        }
        if let Some(t) = &self.trajectory {
            s.trajectory = t.clone();
        }
        if let Some(c) = self.controller_spec {
            s.controller = c;
        } else if self.controller.is_some() || self.controller_config.is_some() {
            let kind = self.controller.unwrap_or(s.controller.kind());
            s.controller = controller_for(kind, &s.controller, self.controller_config.as_ref());
        }
        let unused = s.controller.tune(&self.tuning);
        if let Some(r) = &self.robot {
            s.robot = r.clone();
        }
        if self.payload_kg.is_some() || self.payload_at_s.is_some() {
            let (kg, at) = s.payload_step();
            s.set_payload_step(
                self.payload_kg.unwrap_or(kg),
                self.payload_at_s.unwrap_or(at),
            );
        }
        if let Some(v) = self.duration_s {
            s.duration_s = v;
        }
        if let Some(v) = self.dt_s {
            s.dt_s = v;
        }
        if let Some(v) = self.substeps {
            s.substeps = v;
        }
        if let Some(v) = self.switch_at_s {
            s.switch_at_s = Some(v);
        }
        if let Some(q) = self.noise_q_std_rad {
            s.noise = Some(Noise::from_q_std(q));
        }
        if let Some(v) = self.seed {
            s.seed = v;
        }
        s.actuator = self.actuator.apply(s.actuator);
        s.drive = self.drive.apply(s.drive)?;
        // A payload or a switch asked for must happen inside the run (a
        // description's own events past its end are left alone: a replay
        // of a log's first second keeps the log's later payload step).
        let inside = |field, t: f64| {
            if t < s.duration_s {
                Ok(())
            } else {
                Err(Error::InvalidParam {
                    field,
                    value: t,
                    allowed: "[0, duration_s) s: inside the run",
                })
            }
        };
        if self.payload_kg.is_some_and(|kg| kg > 0.0) || self.payload_at_s.is_some() {
            inside("payload event at_s", s.payload_step().1)?;
        }
        if let Some(t) = self.switch_at_s {
            inside("switch_at_s", t)?;
        }
        Ok((s, unused))
    }

    /// As [`spec`](Self::spec), for a front end that supplies no controller
    /// of its own (the command line): a description naming the caller's
    /// own controller (`external`, from a Python run's log) is an error
    /// here, before any run.
    pub fn spec_to_run(&self) -> Result<RunSpec, Error> {
        let s = self.spec()?;
        if s.controller.kind() == ControllerKind::External {
            return Err(Error::External {
                what: "controller",
                message: "the description was run with the caller's own controller (kind = \"external\"); \
                          give one with --controller, or replay it from Python with that controller"
                    .into(),
            });
        }
        Ok(s)
    }

    /// As [`apply`](Self::apply), and an error naming the first tuning gain
    /// the controller does not have (for a front end running one
    /// controller, where such a gain is a mistake).
    pub fn spec(&self) -> Result<RunSpec, Error> {
        let (s, unused) = self.apply()?;
        match unused.first() {
            None => Ok(s),
            Some(name) => Err(Error::UnknownName {
                what: "gain for this controller",
                name: format!("{name} (controller {})", s.controller.kind()),
                allowed: "kp and kd for pd, pid, pd-gravity, slit2fnn, t1fnn; beta for slit2fnn, t1fnn",
            }),
        }
    }
}

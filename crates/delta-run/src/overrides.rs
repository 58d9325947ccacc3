//! What a front end asks for: a base description (default, a preset, a
//! run file or a log) and the options given on top of it
//! ([`crate::options`]). The CLI's flags and Python's keywords both fill
//! a [`RunOverrides`]; this is the one place where they become a
//! [`RunSpec`] and the run's [`Outputs`].

use crate::options::{self, Applying, Group, OPTIONS, RunOption, Value};
use crate::outputs::Outputs;
use delta_dyn::Error;
use delta_dyn::control::{ControllerConfig, ControllerKind, ControllerSpec, Gain};
use delta_dyn::model::DeltaParams;
use delta_dyn::reference::{PickPlace, TrajectorySpec, Waypoints};
use delta_dyn::sim::{Actuator, Preset, RunSpec};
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

/// The options a front end gave, each once, applied on top of their base
/// in the order of [`OPTIONS`]: the one way a front end's options become
/// a description.
///
/// ```
/// use delta_dyn::control::ControllerKind;
/// use delta_dyn::sim::Preset;
/// use delta_run::overrides::RunOverrides;
///
/// // What `delta-cli run --preset sim3 --controller pd --payload 1kg` fills.
/// let spec = RunOverrides::default()
///     .with("preset", Preset::Sim3)?
///     .with("controller", ControllerKind::Pd)?
///     .with("payload", 1.0)?
///     .spec()?;
/// assert_eq!(spec.payload_step(), (1.0, 4.0)); // sim 3's step time is kept
/// assert_eq!(spec.display_name(), "helix"); // no longer the paper's sim 3
/// # Ok::<(), delta_dyn::Error>(())
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunOverrides {
    /// Each option given (its index in [`OPTIONS`]) with its value.
    given: Vec<(usize, Value)>,
}

/// What the options make: the description, the outputs, and what was
/// learned applying them.
#[derive(Debug, Clone)]
pub struct Applied {
    /// The description (not validated: see [`RunSpec::validate`]).
    pub spec: RunSpec,
    /// The outputs asked for (a front end adds their `source`).
    pub outputs: Outputs,
    /// Every controller's settings, when given.
    pub config: Option<ControllerConfig>,
    /// The names of the gains given that the run's controller does not
    /// have (`kp`, `kd`, `beta`).
    pub unused_gains: Vec<&'static str>,
}

impl RunOverrides {
    /// Gives `option` the value `value` (again: the last one counts).
    pub fn set(&mut self, option: &'static RunOption, value: Value) {
        let Some(i) = OPTIONS.iter().position(|o| std::ptr::eq(o, option)) else {
            return;
        };
        self.given.retain(|(j, _)| *j != i);
        self.given.push((i, value));
    }

    /// [`set`](Self::set) by the option's name; an error for a name that
    /// is no option's.
    pub fn with(mut self, name: &str, value: impl Into<Value>) -> Result<Self, Error> {
        let option = options::get(name).ok_or_else(|| Error::UnknownName {
            what: "option",
            name: name.to_string(),
            allowed: "the names of delta_run::options::OPTIONS",
        })?;
        self.set(option, value.into());
        Ok(self)
    }

    /// Removes `option` if it was given.
    pub fn unset(&mut self, option: &RunOption) {
        self.given.retain(|(i, _)| OPTIONS[*i].name != option.name);
    }

    /// The value given to the option named `name`.
    pub fn get(&self, name: &str) -> Option<&Value> {
        self.given
            .iter()
            .find(|(i, _)| OPTIONS[*i].name == name)
            .map(|(_, v)| v)
    }

    /// Whether the user gave `option`.
    pub fn gives(&self, option: &RunOption) -> bool {
        self.given
            .iter()
            .any(|(i, _)| OPTIONS[*i].name == option.name)
    }

    /// The options given, in the order of [`OPTIONS`].
    pub fn given(&self) -> Vec<(&'static RunOption, &Value)> {
        let mut g: Vec<_> = self.given.iter().map(|(i, v)| (*i, v)).collect();
        g.sort_by_key(|(i, _)| *i);
        g.into_iter().map(|(i, v)| (&OPTIONS[i], v)).collect()
    }

    /// The file the description starts from (`--spec FILE`,
    /// `--spec-from LOG`), if one was given: an error in a value no option
    /// set is the file's, and names it.
    pub fn base_file(&self) -> Option<&Path> {
        self.given()
            .into_iter()
            .find_map(|(o, v)| match (o.group, v) {
                (Group::Base, Value::Path(p)) => Some(p.as_path()),
                _ => None,
            })
    }

    /// The files the given options read (a run file, a log, a robot or
    /// controllers' TOML, a waypoint CSV), each with the option that names
    /// it in both front ends' spellings (`--spec, spec=`): no output of the
    /// run may land on one ([`delta_files::check_outputs`]).
    pub fn input_files(&self) -> Vec<(String, PathBuf)> {
        self.given()
            .into_iter()
            .filter_map(|(o, v)| {
                v.read_from(o.kind)
                    .map(|p| (o.spellings(), p.to_path_buf()))
            })
            .collect()
    }

    /// The description, the outputs and the gains the controller lacks:
    /// the base options first, then every other in the order of
    /// [`OPTIONS`], then their checks that need the whole description. A
    /// preset changed in what defines its scenario
    /// ([`RunOption::scenario`]) is no longer the paper's experiment:
    /// unless a name is given it is then named after its trajectory.
    pub fn apply(&self) -> Result<Applied, Error> {
        let given = self.given();
        let mut a = Applying::default();
        for (o, v) in given.iter().filter(|(o, _)| o.group == Group::Base) {
            (o.apply)(&mut a, v)?;
        }
        a.spec = a.base.spec()?;
        if given.iter().any(|(o, _)| o.scenario) {
            a.spec.name = None;
        }
        for (o, v) in given.iter().filter(|(o, _)| o.group != Group::Base) {
            (o.apply)(&mut a, v)?;
        }
        for (o, v) in &given {
            if let Some(after) = o.after {
                after(&a.spec, v)?;
            }
        }
        a.outputs.inputs = self.input_files();
        Ok(Applied {
            spec: a.spec,
            outputs: a.outputs,
            config: a.config,
            unused_gains: a.unused_gains,
        })
    }

    /// As [`apply`](Self::apply), the description alone, for a front end
    /// running one controller ([`Applied::one_controller`]).
    pub fn spec(&self) -> Result<RunSpec, Error> {
        Ok(self.apply()?.one_controller()?.spec)
    }

    /// As [`spec`](Self::spec), for a front end that supplies no
    /// controller of its own ([`Applied::built_in`]).
    pub fn spec_to_run(&self) -> Result<RunSpec, Error> {
        Ok(self.apply()?.one_controller()?.built_in()?.spec)
    }
}

impl Applied {
    /// These, or an error naming the first gain the controller does not
    /// have: for a front end running one controller, such a gain is a
    /// mistake.
    pub fn one_controller(self) -> Result<Self, Error> {
        match self.unused_gains.first() {
            None => Ok(self),
            Some(name) => Err(Error::UnknownName {
                what: "gain for this controller",
                name: format!("{name} (controller {})", self.spec.controller.kind()),
                allowed: Gain::OF_CONTROLLERS,
            }),
        }
    }

    /// These, for a front end that supplies no controller of its own (the
    /// command line): a description naming the caller's own controller
    /// (`external`, from a Python run's log) is an error here, before any
    /// run.
    pub fn built_in(self) -> Result<Self, Error> {
        let this = self.runnable_trajectory()?;
        if this.spec.controller.kind() == ControllerKind::External {
            return Err(Error::External {
                what: "controller",
                message: "the description was run with the caller's own controller (kind = \"external\"); \
                          give one with --controller, or replay it from Python with that controller"
                    .into(),
            });
        }
        Ok(this)
    }

    /// These, or an error if the description's trajectory is the caller's
    /// own (a Python function, `kind = "external"`), which no front end
    /// but the one that has it can run: said before any run (a sweep would
    /// otherwise fail each of its runs).
    pub fn runnable_trajectory(self) -> Result<Self, Error> {
        if matches!(self.spec.trajectory, TrajectorySpec::External {}) {
            return Err(Error::External {
                what: "trajectory",
                message: "the description was run with the caller's own trajectory (a Python function, kind = \"external\"); \
                          give one with --trajectory, or replay it from Python with that function"
                    .into(),
            });
        }
        Ok(self)
    }
}

macro_rules! value_from {
    ($($t:ty => $v:ident),* $(,)?) => {$(
        impl From<$t> for Value {
            fn from(x: $t) -> Self {
                Value::$v(x.into())
            }
        }
    )*};
}

value_from!(
    f64 => Number,
    u32 => Count,
    u64 => Seed,
    bool => Switch,
    Preset => Preset,
    TrajectorySpec => Trajectory,
    ControllerKind => ControllerKind,
    ControllerSpec => Controller,
    DeltaParams => Robot,
    ControllerConfig => ControllerConfig,
    Actuator => Actuator,
    RunSpec => Spec,
    PathBuf => Path,
);

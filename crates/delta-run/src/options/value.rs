//! The value a front end gives an option.

use delta_dyn::Error;
use delta_dyn::control::{ControllerConfig, ControllerKind, ControllerSpec};
use delta_dyn::model::DeltaParams;
use delta_dyn::reference::TrajectorySpec;
use delta_dyn::sim::{Actuator, Preset, RunSpec};
use delta_log::LogCompression;
use std::path::PathBuf;

/// An option's value, in SI units: what the command line's text or a
/// Python argument became.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Value {
    /// A number.
    Number(f64),
    /// A count.
    Count(u32),
    /// A seed.
    Seed(u64),
    /// On or off.
    Switch(bool),
    /// A text.
    Text(String),
    /// A file or folder.
    Path(PathBuf),
    /// One of the paper's experiments.
    Preset(Preset),
    /// A reference.
    Trajectory(TrajectorySpec),
    /// A reference read from a file (`waypoints:FILE.csv`): the file, kept
    /// so that no output of the run may land on it, and its reference.
    TrajectoryFile(PathBuf, TrajectorySpec),
    /// A controller by name (its settings from the base or the defaults).
    ControllerKind(ControllerKind),
    /// A controller with its settings.
    Controller(ControllerSpec),
    /// The robot.
    Robot(Box<DeltaParams>),
    /// Every controller's settings.
    ControllerConfig(Box<ControllerConfig>),
    /// The actuator section.
    Actuator(Actuator),
    /// A run description.
    Spec(Box<RunSpec>),
    /// How a log is compressed.
    Compression(LogCompression),
}

/// The error of a value of the wrong kind for `option` (a front end's
/// mistake, reported rather than panicked on).
pub(crate) fn wrong(option: &str, want: &str, got: &Value) -> Error {
    Error::External {
        what: "option",
        message: format!("`{option}` takes {want}, not {got:?}"),
    }
}

impl Value {
    /// The file this value was read from, for an option of kind `kind`
    /// that reads one (a run file, a log, a robot or controllers' TOML, a
    /// waypoint CSV); None for any other (outputs included).
    pub fn read_from(&self, kind: crate::options::Kind) -> Option<&std::path::Path> {
        use crate::options::Kind;
        match (self, kind) {
            (Value::TrajectoryFile(p, _), _) => Some(p),
            (
                Value::Path(p),
                Kind::Robot | Kind::ControllerConfig | Kind::RunFile | Kind::LogFile,
            ) => Some(p),
            _ => None,
        }
    }

    /// The number of a number option.
    pub fn number(&self, option: &str) -> Result<f64, Error> {
        match self {
            Value::Number(v) => Ok(*v),
            other => Err(wrong(option, "a number", other)),
        }
    }

    /// The count of a count option.
    pub fn count(&self, option: &str) -> Result<u32, Error> {
        match self {
            Value::Count(v) => Ok(*v),
            other => Err(wrong(option, "a count", other)),
        }
    }

    /// The seed of a seed option.
    pub fn seed(&self, option: &str) -> Result<u64, Error> {
        match self {
            Value::Seed(v) => Ok(*v),
            other => Err(wrong(option, "a seed", other)),
        }
    }

    /// The state of a switch.
    pub fn switch(&self, option: &str) -> Result<bool, Error> {
        match self {
            Value::Switch(v) => Ok(*v),
            other => Err(wrong(option, "true or false", other)),
        }
    }

    /// The text of a text option.
    pub fn text(&self, option: &str) -> Result<String, Error> {
        match self {
            Value::Text(v) => Ok(v.clone()),
            other => Err(wrong(option, "a text", other)),
        }
    }

    /// The path of a file option.
    pub fn path(&self, option: &str) -> Result<PathBuf, Error> {
        match self {
            Value::Path(v) => Ok(v.clone()),
            other => Err(wrong(option, "a path", other)),
        }
    }
}

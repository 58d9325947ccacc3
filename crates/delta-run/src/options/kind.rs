//! The kinds of value an option takes, and how the command line's text
//! (and `python -m slit2fnn.sweep`'s) becomes one.

use crate::options::value::Value;
use crate::overrides::parse_trajectory;
use crate::units;
use delta_dyn::control::ControllerKind;
use delta_dyn::sim::{Drive, Preset};
use delta_log::LogCompression;

/// An option's kind of value: how each front end reads it and what the
/// stub says it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Kind {
    /// A mass, kg (`2kg`, `500g`, a bare number of kg).
    Mass,
    /// A time, s (`4s`, `500ms`, `250us`, a bare number of s).
    Time,
    /// A torque, N·m (`12Nm`).
    Torque,
    /// A torque rate, N·m/s (`2000Nm/s`).
    TorqueRate,
    /// A plain number in the option's unit.
    Number,
    /// A count (0 to 2³² − 1).
    Count,
    /// A seed (0 to 2⁶⁴ − 1).
    Seed,
    /// On or off. On the command line a flag, which sets `flag_sets`.
    Switch {
        /// The value the command line's flag sets.
        flag_sets: bool,
    },
    /// A text.
    Text,
    /// One of the paper's experiments (`sim1`, `sim2`, `sim3`).
    Preset,
    /// A reference: `circle`, `helix`, `pick-place[:CYCLE_S]`,
    /// `waypoints:FILE.csv`; in Python also a dict, a function or points.
    Trajectory,
    /// A controller by name; in Python also its settings (a dict), a
    /// `Slit2fnn` / `T1fnn`, or an object of the caller's.
    Controller,
    /// A drive's controller by name ([`Drive::KINDS`]); in Python also
    /// its settings (a dict).
    DriveController,
    /// The robot: a TOML file; in Python also a `DeltaRobot` or a dict.
    Robot,
    /// Every controller's settings: a TOML file; in Python also a dict.
    ControllerConfig,
    /// The actuator section whole: in Python a dict.
    Actuator,
    /// A run description: a run file (TOML, JSON) or an MCAP log; in
    /// Python also a dict.
    RunFile,
    /// An MCAP log whose run is replayed.
    LogFile,
    /// A file to write.
    OutputFile,
    /// A folder to write into.
    OutputFolder,
    /// How a log is compressed (`none`, `lz4`, `zstd`).
    Compression,
}

impl Kind {
    /// The names it takes, with what each is, where it takes a name from
    /// a list (in the order help texts list them).
    pub fn choices(self) -> Option<Vec<(&'static str, &'static str)>> {
        let kinds = |ks: &[ControllerKind]| ks.iter().map(|k| (k.name(), k.about())).collect();
        match self {
            Kind::Preset => Some(Preset::ALL.iter().map(|p| (p.name(), p.about())).collect()),
            Kind::Controller => Some(kinds(&ControllerKind::NAMED)),
            Kind::DriveController => Some(kinds(&Drive::KINDS)),
            Kind::Compression => Some(LogCompression::ALL.iter().map(|(_, n)| (*n, "")).collect()),
            _ => None,
        }
    }

    /// Whether its value is a file or folder (whose name need not be
    /// UTF-8).
    pub fn is_path(self) -> bool {
        matches!(
            self,
            Kind::Robot
                | Kind::ControllerConfig
                | Kind::RunFile
                | Kind::LogFile
                | Kind::OutputFile
                | Kind::OutputFolder
        )
    }

    /// Whether its text may start with `-` on the command line (a
    /// negative number, refused by the range check with the option's
    /// name, rather than taken for a flag).
    pub fn takes_hyphen(self) -> bool {
        matches!(
            self,
            Kind::Mass | Kind::Time | Kind::Torque | Kind::TorqueRate | Kind::Number
        )
    }

    /// The value of `text` as the command line writes it (units where the
    /// kind has them, SI without); a message naming the text otherwise. A
    /// file is named, not read (it is read when applied), but for
    /// `waypoints:FILE.csv`, whose points the description holds.
    ///
    /// ```
    /// use delta_run::options::{Kind, Value};
    /// assert_eq!(Kind::Time.parse_text("500ms"), Ok(Value::Number(0.5)));
    /// assert_eq!(Kind::Count.parse_text("3"), Ok(Value::Count(3)));
    /// assert!(Kind::Count.parse_text("x").is_err());
    /// ```
    pub fn parse_text(self, text: &str) -> Result<Value, String> {
        let named = |e: delta_dyn::Error| e.to_string();
        Ok(match self {
            Kind::Mass => Value::Number(units::mass(text)?),
            Kind::Time => Value::Number(units::time(text)?),
            Kind::Torque => Value::Number(units::torque(text)?),
            Kind::TorqueRate => Value::Number(units::torque_rate(text)?),
            Kind::Number => Value::Number(units::number(text)?),
            Kind::Count => Value::Count(text.parse().map_err(|e| format!("{e}"))?),
            Kind::Seed => Value::Seed(text.parse().map_err(|e| format!("{e}"))?),
            Kind::Switch { .. } => Value::Switch(match text {
                "true" | "yes" | "on" | "1" => true,
                "false" | "no" | "off" | "0" => false,
                _ => return Err(format!("`{text}` is not true or false")),
            }),
            Kind::Text => Value::Text(text.to_string()),
            Kind::Preset => Value::Preset(text.parse().map_err(named)?),
            Kind::Trajectory => match text.strip_prefix("waypoints:") {
                Some(file) => {
                    Value::TrajectoryFile(file.into(), parse_trajectory(text).map_err(named)?)
                }
                None => Value::Trajectory(parse_trajectory(text).map_err(named)?),
            },
            Kind::Controller | Kind::DriveController => {
                Value::ControllerKind(text.parse().map_err(named)?)
            }
            k if k.is_path() => Value::Path(text.into()),
            Kind::Actuator => {
                return Err("the actuator section has no text form: give its fields".into());
            }
            Kind::Compression => Value::Compression(text.parse()?),
            _ => return Err("this option has no text form".into()),
        })
    }
}

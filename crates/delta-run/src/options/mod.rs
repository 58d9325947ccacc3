//! Every option a run takes from a front end, declared once: its name on
//! the command line and in Python, the field of the run description it
//! sets, its kind of value and unit, its help, the commands that take it,
//! whether a sweep can vary it, which checked fields it sets (for "(set by
//! …)" messages), and how it is applied. The CLI's flags, Python's
//! keywords, the sweep's axes and row columns, `python -m slit2fnn.sweep`'s
//! arguments, the options table of `docs/OPTIONS.md` and the Python stub
//! all come from [`OPTIONS`].
//!
//! The defaults stay [`RunSpec::default`]'s and the range checks stay the
//! run's one validation ([`ValidRun`]): an option only says what it sets.
//!
//! ```
//! use delta_run::options::{self, Value};
//! use delta_run::overrides::RunOverrides;
//!
//! let payload = options::get("payload").unwrap();
//! assert_eq!(payload.flag, Some("--payload"));
//! assert_eq!(payload.keyword, Some("payload"));
//! let value = payload.kind.parse_text("500g").unwrap();
//! assert_eq!(value, Value::Number(0.5));
//! let mut over = RunOverrides::default();
//! over.set(payload, value);
//! assert_eq!(over.spec()?.payload_kg, 0.5);
//! # Ok::<(), delta_dyn::Error>(())
//! ```
//!
//! [`RunSpec::default`]: delta_dyn::sim::RunSpec::default
//! [`ValidRun`]: delta_dyn::sim::ValidRun

pub(crate) mod apply;
pub(crate) mod kind;
pub(crate) mod naming;
pub(crate) mod table;
pub(crate) mod value;

pub use apply::Applying;
pub use kind::Kind;
pub use naming::{Hint, hint, set_by};
pub use table::OPTIONS;
pub use value::Value;

use delta_dyn::Error;
use delta_dyn::sim::RunSpec;

/// What an option belongs to, which decides the commands that take it
/// ([`RunOption::takes`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Group {
    /// Where the description starts (a preset, a run file, a log): at most
    /// one, applied before every other option.
    Base,
    /// What defines the scenario (every command that runs one).
    Scenario,
    /// The one controller of a run (`compare` and `sweep` take a list).
    Controller,
    /// A gain set on the controller (a `sweep` varies it as an axis).
    Gain,
    /// What a run writes (`run` and `simulate` only).
    Output,
}

/// The commands that take options, on the command line and in Python.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Command {
    /// `delta-cli run`, Python's `simulate` and `run_spec`.
    Run,
    /// `delta-cli compare` and Python's `compare`.
    Compare,
    /// `delta-cli sweep`, Python's `sweep` and `python -m slit2fnn.sweep`.
    Sweep,
}

/// An option's sweep axis: a sweep varies it over a grid of values or a
/// Monte Carlo range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SweepAxis {
    /// The flag of `delta-cli sweep` (`--payloads`).
    pub flag: &'static str,
    /// The keyword of Python's `sweep` (`payloads`).
    pub keyword: &'static str,
    /// The column of a sweep's rows, and the key of the plan's axes and a
    /// run's point (`payload_kg`).
    pub column: &'static str,
    /// Its place among the axes: the order of the columns and of a grid's
    /// expansion (the last axis varies fastest), and which of a Monte
    /// Carlo point's draws it takes.
    pub slot: usize,
    /// Its help on the command line.
    pub help: &'static str,
}

/// A check of an option's value made once the whole description is made.
pub type AfterCheck = fn(&RunSpec, &Value) -> Result<(), Error>;

/// One option of a run. See the module documentation.
pub struct RunOption {
    /// Its name, which front ends and errors use to refer to it.
    pub name: &'static str,
    /// Its flag on the command line, if it has one (`--payload-at`).
    pub flag: Option<&'static str>,
    /// Its keyword in Python, if it has one (`payload_at`).
    pub keyword: Option<&'static str>,
    /// The field (or section) of the run description it sets, for the
    /// docs (`payload_kg`, `actuator.torque_limit_nm`).
    pub field: &'static str,
    /// Its kind of value, which says how each front end reads it.
    pub kind: Kind,
    /// Its unit, SI (empty for what has none).
    pub unit: &'static str,
    /// What it does, one line (the CLI's help; the stub's docs).
    pub help: &'static str,
    /// The name of its value in the CLI's help (`FILE`); none: the name in
    /// capitals.
    pub value_name: Option<&'static str>,
    /// The section of the CLI's help it is listed under; none: with the
    /// options.
    pub heading: Option<&'static str>,
    /// What it belongs to.
    pub group: Group,
    /// Whether it changes what defines a scenario: a preset changed so is
    /// no longer the paper's experiment and loses its name.
    pub scenario: bool,
    /// Its default as the CLI's help shows it, from the one place the
    /// default lives ([`RunSpec::default`], `it2fnn::Config::default`);
    /// none where there is none to show.
    pub default: fn() -> Option<String>,
    /// The checked fields (an [`Error::InvalidParam`]'s `field`) whose
    /// value it sets: an error on one names this option.
    pub sets: &'static [&'static str],
    /// Checked fields it sets in part (a step count it multiplies): named
    /// when no option of [`sets`](Self::sets) was given.
    pub also_sets: &'static [&'static str],
    /// Its sweep axis, if a sweep can vary it.
    pub axis: Option<SweepAxis>,
    /// Applies a value to the description being made.
    pub apply: fn(&mut Applying, &Value) -> Result<(), Error>,
    /// A check made once every option is applied (that a payload asked for
    /// arrives inside the run).
    pub after: Option<AfterCheck>,
}

impl core::fmt::Debug for RunOption {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("RunOption")
            .field("name", &self.name)
            .finish_non_exhaustive()
    }
}

impl PartialEq for RunOption {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

impl RunOption {
    /// Whether `command` takes this option. A sweep takes an option with
    /// an axis as the axis, and the option itself only where its flag
    /// differs from the axis' (`--payload` beside `--payloads`).
    pub fn takes(&self, command: Command) -> bool {
        match (self.group, command) {
            (Group::Base | Group::Scenario, Command::Run | Command::Compare) => true,
            (Group::Base | Group::Scenario, Command::Sweep) => {
                self.axis.is_none_or(|a| Some(a.flag) != self.flag)
            }
            (Group::Controller | Group::Output, Command::Run) => true,
            (Group::Gain, Command::Run | Command::Compare) => true,
            _ => false,
        }
    }

    /// Its spellings in both front ends, for messages that either may
    /// show: `--spec, spec=`, or the one it has.
    pub fn spellings(&self) -> String {
        match (self.flag, self.keyword) {
            (Some(f), Some(k)) => format!("{f}, {k}="),
            (Some(f), None) => f.to_string(),
            (None, Some(k)) => format!("{k}="),
            (None, None) => self.name.to_string(),
        }
    }

    /// How the command line shows its value (`<PAYLOAD_AT>`, `<FILE>`).
    pub fn value_name(&self) -> String {
        self.value_name
            .map_or_else(|| self.name.to_uppercase(), str::to_string)
    }
}

/// The option named `name`.
pub fn get(name: &str) -> Option<&'static RunOption> {
    OPTIONS.iter().find(|o| o.name == name)
}

/// The option whose Python keyword is `keyword`.
pub fn by_keyword(keyword: &str) -> Option<&'static RunOption> {
    OPTIONS.iter().find(|o| o.keyword == Some(keyword))
}

/// The options with a sweep axis, in the axes' order.
pub fn axes() -> Vec<&'static RunOption> {
    let mut a: Vec<&'static RunOption> = OPTIONS.iter().filter(|o| o.axis.is_some()).collect();
    a.sort_by_key(|o| o.axis.map(|x| x.slot));
    a
}

/// The option whose sweep axis has the row column `column`.
pub fn by_axis_column(column: &str) -> Option<&'static RunOption> {
    OPTIONS
        .iter()
        .find(|o| o.axis.is_some_and(|a| a.column == column))
}

/// The option whose sweep axis has the Python keyword `keyword`.
pub fn by_axis_keyword(keyword: &str) -> Option<&'static RunOption> {
    OPTIONS
        .iter()
        .find(|o| o.axis.is_some_and(|a| a.keyword == keyword))
}

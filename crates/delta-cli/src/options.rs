//! The run options of `delta_run::options` as clap arguments: each
//! subcommand takes those its command takes, with the option's flag, help,
//! unit parser, default and heading; `sweep` takes the sweep axes too.
//! Nothing here names an option: they all come from the one table.

use clap::builder::{
    PathBufValueParser, PossibleValue, PossibleValuesParser, TypedValueParser, ValueParser,
};
use clap::{Arg, ArgAction, ArgGroup, ArgMatches};
use delta_dyn::control::ControllerKind;
use delta_run::options::{self, Command, Kind, OPTIONS, RunOption, Value};
use delta_run::overrides::RunOverrides;
use delta_run::sweep::{Axis, SweepAxes};
use std::marker::PhantomData;

/// Which command's options a subcommand takes.
pub trait Scope {
    /// The command.
    const COMMAND: Command;
}

/// `run`'s options.
#[derive(Debug, Clone)]
pub struct RunScope;
impl Scope for RunScope {
    const COMMAND: Command = Command::Run;
}

/// `compare`'s options.
#[derive(Debug, Clone)]
pub struct CompareScope;
impl Scope for CompareScope {
    const COMMAND: Command = Command::Compare;
}

/// `sweep`'s options and axes.
#[derive(Debug, Clone)]
pub struct SweepScope;
impl Scope for SweepScope {
    const COMMAND: Command = Command::Sweep;
}

/// The run options (and, for a sweep, the axes) a subcommand was given.
#[derive(Debug, Clone)]
pub struct OptionArgs<S> {
    /// The options given.
    pub over: RunOverrides,
    /// The sweep axes given (a sweep's only).
    pub axes: SweepAxes,
    scope: PhantomData<S>,
}

/// The options of `command` that the command line gives.
fn flagged(command: Command) -> impl Iterator<Item = (&'static RunOption, &'static str)> {
    OPTIONS
        .iter()
        .filter(move |o| o.takes(command))
        .filter_map(|o| o.flag.map(|f| (o, f)))
}

/// The clap id of a sweep axis' argument.
fn axis_id(column: &str) -> String {
    format!("axis {column}")
}

/// A parser of a name from a list, with each name's help, mapped to the
/// option's value.
fn choice_parser(kind: Kind, names: Vec<(&'static str, &'static str)>) -> ValueParser {
    let values = names.into_iter().map(|(n, about)| {
        let v = PossibleValue::new(n);
        if about.is_empty() { v } else { v.help(about) }
    });
    ValueParser::new(PossibleValuesParser::new(values).try_map(move |s| kind.parse_text(&s)))
}

/// The argument of option `o`, under `flag`.
fn arg_of(o: &'static RunOption, flag: &'static str) -> Arg {
    let help = match (o.default)() {
        Some(d) => format!("{} [default: {d}]", o.help),
        None => o.help.to_string(),
    };
    let mut a = Arg::new(o.name)
        .long(flag.trim_start_matches("--"))
        .help(help);
    a = match o.kind {
        Kind::Switch { .. } => a.action(ArgAction::SetTrue),
        kind => {
            let parser = match kind.choices() {
                Some(names) => choice_parser(kind, names),
                // A file's name need not be UTF-8.
                None if kind.is_path() => {
                    ValueParser::new(PathBufValueParser::new().map(Value::Path))
                }
                None => ValueParser::new(move |s: &str| kind.parse_text(s)),
            };
            a.value_name(o.value_name())
                .value_parser(parser)
                .allow_hyphen_values(kind.takes_hyphen())
        }
    };
    match o.heading {
        Some(h) => a.help_heading(h),
        None => a,
    }
}

impl<S: Scope> clap::Args for OptionArgs<S> {
    fn augment_args(mut cmd: clap::Command) -> clap::Command {
        let mut base = Vec::new();
        for (o, flag) in flagged(S::COMMAND) {
            if o.group == options::Group::Base {
                base.push(o.name);
            }
            cmd = cmd.arg(arg_of(o, flag));
        }
        if S::COMMAND == Command::Sweep {
            for o in options::axes() {
                let Some(axis) = o.axis else { continue };
                cmd = cmd.arg(
                    Arg::new(axis_id(axis.column))
                        .long(axis.flag.trim_start_matches("--"))
                        .help(axis.help)
                        .value_name(axis.keyword.to_uppercase())
                        .value_parser(|s: &str| s.parse::<Axis>())
                        .allow_hyphen_values(true),
                );
            }
        }
        cmd.group(ArgGroup::new("base").args(base).multiple(false))
    }

    fn augment_args_for_update(cmd: clap::Command) -> clap::Command {
        Self::augment_args(cmd)
    }
}

impl<S: Scope> clap::FromArgMatches for OptionArgs<S> {
    fn from_arg_matches(m: &ArgMatches) -> Result<Self, clap::Error> {
        let mut over = RunOverrides::default();
        for (o, _) in flagged(S::COMMAND) {
            match o.kind {
                Kind::Switch { flag_sets } => {
                    if m.get_flag(o.name) {
                        over.set(o, Value::Switch(flag_sets));
                    }
                }
                _ => {
                    if let Some(v) = m.get_one::<Value>(o.name) {
                        over.set(o, v.clone());
                    }
                }
            }
        }
        let mut axes = SweepAxes::default();
        if S::COMMAND == Command::Sweep {
            for o in options::axes() {
                let Some(axis) = o.axis else { continue };
                if let Some(v) = m.get_one::<Axis>(&axis_id(axis.column)) {
                    axes.set(axis.column, v.clone())
                        .map_err(|e| clap::Error::raw(clap::error::ErrorKind::InvalidValue, e))?;
                }
            }
        }
        Ok(Self {
            over,
            axes,
            scope: PhantomData,
        })
    }

    fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
        *self = Self::from_arg_matches(m)?;
        Ok(())
    }
}

/// The parser of a controller's name (of `--controllers`).
pub fn controller_kind() -> impl TypedValueParser<Value = ControllerKind> {
    let values = ControllerKind::NAMED
        .iter()
        .map(|k| PossibleValue::new(k.name()).help(k.about()));
    PossibleValuesParser::new(values).try_map(|s| s.parse::<ControllerKind>())
}

/// The parser of a preset's name (of `defaults --preset`).
pub fn preset() -> impl TypedValueParser<Value = delta_dyn::sim::Preset> {
    let values = delta_dyn::sim::Preset::ALL
        .iter()
        .map(|p| PossibleValue::new(p.name()).help(p.about()));
    PossibleValuesParser::new(values).try_map(|s| s.parse::<delta_dyn::sim::Preset>())
}

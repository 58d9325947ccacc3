//! The project's own tools. The files made from the one table of run
//! options (`delta_run::options::OPTIONS`): `docs/OPTIONS.md`, and the
//! keyword types of the Python stub (`_native.pyi`, between its
//! `generated` markers). `cargo run -p slit2fnn-tools --bin gen` writes
//! them; the test command checks that they are current
//! (`tests/test_generated.rs`). The measurement programs of
//! `docs/PERFORMANCE.md` are this crate's other binaries.

use delta_run::options::{self, Command, Group, Kind, OPTIONS, RunOption};

/// The files made from the table, relative to the repository's root.
pub const OPTIONS_DOC: &str = "docs/OPTIONS.md";
/// The Python stub, whose generated block this crate writes.
pub const STUB: &str = "crates/py-slit2fnn/python/slit2fnn/_native.pyi";

/// The line that opens the stub's generated block.
const BEGIN: &str = "# <generated from delta_run::options::OPTIONS by `cargo run -p slit2fnn-tools --bin gen`: do not edit>";
/// The line that closes it.
const END: &str = "# </generated>";

/// The Python type of a keyword of kind `kind`, in the stub (`None` always
/// allowed: a keyword left at `None` is not given).
fn python_type(kind: Kind) -> String {
    let literal = |k: Kind| {
        k.choices()
            .map(|c| {
                let names: Vec<String> = c.iter().map(|(n, _)| format!("{n:?}")).collect();
                format!("Literal[{}]", names.join(", "))
            })
            .unwrap_or_else(|| "str".into())
    };
    let t = match kind {
        Kind::Mass | Kind::Time | Kind::Torque | Kind::TorqueRate | Kind::Number => "float".into(),
        Kind::Count | Kind::Seed => "int".into(),
        Kind::Switch { .. } => "bool".into(),
        Kind::Text => "str".into(),
        Kind::Preset | Kind::Compression => literal(kind),
        Kind::Trajectory => {
            "Union[str, Dict[str, Any], Callable[[float], Tuple[ArrayLike, ArrayLike, ArrayLike]], ArrayLike]".into()
        }
        Kind::Controller => {
            "Union[ControllerName, Dict[str, Any], Slit2fnn, T1fnn, ControllerObject, ControllerFunction]".into()
        }
        Kind::DriveController => format!("Union[{}, Dict[str, Any]]", literal(kind)),
        Kind::Robot => "Union[DeltaRobot, Dict[str, Any], Path]".into(),
        Kind::ControllerConfig | Kind::RunFile => "Union[Dict[str, Any], Path]".into(),
        Kind::Actuator => "Dict[str, Any]".into(),
        Kind::LogFile | Kind::OutputFile | Kind::OutputFolder => "Path".into(),
        _ => "Any".into(),
    };
    format!("Optional[{t}]")
}

/// The help of an option with its unit, for a stub comment or a table.
fn help_with_unit(o: &RunOption) -> String {
    if o.unit.is_empty() {
        o.help.to_string()
    } else {
        format!("{} [{}]", o.help, o.unit)
    }
}

/// The keyword options of `command` (the positional `spec` aside).
fn keywords(command: Command) -> impl Iterator<Item = (&'static RunOption, &'static str)> {
    OPTIONS
        .iter()
        .filter(move |o| o.takes(command))
        .filter_map(|o| o.keyword.map(|k| (o, k)))
        .filter(|(_, k)| *k != "spec")
}

/// The stub's generated block: the keyword types of `simulate` /
/// `run_spec` (`RunOptions`) and of `sweep_plan` / `sweep`
/// (`SweepOptions`), as `TypedDict`s for `**options: Unpack[...]`.
pub fn stub_block() -> String {
    let mut out = vec![BEGIN.to_string()];
    out.push(String::new());
    out.push("class RunOptions(TypedDict, total=False):".into());
    out.push(
        "    \"\"\"The keywords of `simulate` and `run_spec`: every run option (docs/OPTIONS.md).\"\"\""
            .into(),
    );
    for (o, k) in keywords(Command::Run) {
        out.push(format!("    #: {}", help_with_unit(o)));
        out.push(format!("    {k}: {}", python_type(o.kind)));
    }
    out.push(String::new());
    out.push("class SweepOptions(TypedDict, total=False):".into());
    out.push(
        "    \"\"\"The keywords of `sweep_plan` and `sweep`: the scenario's options, the sweep axes, the controllers and the draws.\"\"\""
            .into(),
    );
    for (o, k) in keywords(Command::Sweep) {
        out.push(format!("    #: {}", help_with_unit(o)));
        out.push(format!("    {k}: {}", python_type(o.kind)));
    }
    for o in options::axes() {
        let Some(a) = o.axis else { continue };
        out.push(format!(
            "    #: sweep axis: {} (a list of values, `uniform(LO, HI)`, or \"0,2,5\" / \"LO..HI\")",
            a.help
        ));
        out.push(format!("    {}: Optional[AxisValues]", a.keyword));
    }
    out.push(
        "    #: the controllers run at every point (names, or a string \"pd,slit2fnn\")".into(),
    );
    out.push("    controllers: Optional[Union[str, Sequence[ControllerName]]]".into());
    out.push("    #: Monte Carlo draws per controller (ranges allowed); none: the grid".into());
    out.push("    monte_carlo: Optional[int]".into());
    out.push(END.to_string());
    out.join("\n")
}

/// `text` with its generated block replaced by `block`: an error when the
/// markers are not there once each.
pub fn with_block(text: &str, block: &str) -> Result<String, String> {
    let start = text
        .find(BEGIN)
        .ok_or_else(|| format!("no line `{BEGIN}`"))?;
    let end = text[start..]
        .find(END)
        .map(|i| start + i + END.len())
        .ok_or_else(|| format!("no line `{END}` after the block's start"))?;
    if text[end..].contains(BEGIN) {
        return Err("two generated blocks".into());
    }
    Ok(format!("{}{block}{}", &text[..start], &text[end..]))
}

/// Where an option is taken, for the table.
fn commands(o: &RunOption) -> String {
    let names: Vec<&str> = [
        (Command::Run, "run"),
        (Command::Compare, "compare"),
        (Command::Sweep, "sweep"),
    ]
    .into_iter()
    .filter(|(c, _)| o.takes(*c))
    .map(|(_, n)| n)
    .collect();
    if names.is_empty() {
        "—".into()
    } else {
        names.join(", ")
    }
}

/// A table cell: `|` escaped, code in backticks.
fn code(s: Option<&str>) -> String {
    s.map_or_else(|| "—".into(), |s| format!("`{s}`"))
}

/// `docs/OPTIONS.md`: every run option, by group.
pub fn options_doc() -> String {
    let mut out = vec![
        "# Run options".to_string(),
        String::new(),
        "Every option a run takes, on the command line (`delta-cli run`, `compare`,".into(),
        "`sweep`) and in Python (`slit2fnn.simulate`, `run_spec`, `sweep`), with the".into(),
        "field of the run description it sets. Generated from the one declaration of".into(),
        "the options, `delta_run::options::OPTIONS`".into(),
        "(`crates/delta-run/src/options/table.rs`), by `cargo run -p slit2fnn-tools".into(),
        "--bin gen`; the test command fails when this file is stale. Units are SI; on".into(),
        "the command line a mass, time or torque also takes its unit (`2kg`, `500ms`,".into(),
        "`12Nm`). Defaults are the default run description's (`RunSpec::default()`,".into(),
        "`docs/MODEL.md`); every range is checked by the run's one validation, and an".into(),
        "error names the flag or keyword that set the refused value.".into(),
    ];
    let groups = [
        (Group::Base, "Where the description starts (at most one)"),
        (Group::Scenario, "The scenario"),
        (Group::Controller, "The controller"),
        (Group::Gain, "Gains (on the controller, where it has them)"),
        (Group::Output, "Outputs"),
    ];
    for (g, title) in groups {
        out.push(String::new());
        out.push(format!("## {title}"));
        out.push(String::new());
        out.push("| flag | keyword | sets | default | commands | sweep axis | what |".into());
        out.push("|---|---|---|---|---|---|---|".into());
        for o in OPTIONS.iter().filter(|o| o.group == g) {
            let axis = o.axis.map_or_else(
                || "—".into(),
                |a| format!("`{}` / `{}` (column `{}`)", a.flag, a.keyword, a.column),
            );
            out.push(format!(
                "| {} | {} | {} | {} | {} | {} | {} |",
                code(o.flag),
                code(o.keyword),
                o.field.replace('|', "\\|"),
                (o.default)().map_or_else(|| "—".into(), |d| format!("`{d}`")),
                commands(o),
                axis,
                help_with_unit(o).replace('|', "\\|"),
            ));
        }
    }
    out.push(String::new());
    out.join("\n")
}

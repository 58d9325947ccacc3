//! The project's own tools. The files made from the one table of run
//! options (`delta_run::options::OPTIONS`): `docs/OPTIONS.md`, and the
//! keyword types of the Python package (`slit2fnn/options.py`, between its
//! `generated` markers, which the stub of the native module imports). `cargo run -p slit2fnn-tools --bin gen` writes
//! them; the test command checks that they are current
//! (`tests/test_generated.rs`). The measurement programs of
//! `docs/PERFORMANCE.md` are this crate's other binaries.

use delta_run::options::{self, Command, Group, Kind, OPTIONS, RunOption};

/// The files made from the table, relative to the repository's root.
pub const OPTIONS_DOC: &str = "docs/OPTIONS.md";
/// The Python module of the options' types, whose generated block this
/// crate writes.
pub const STUB: &str = "crates/py-slit2fnn/python/slit2fnn/options.py";

/// The line that opens the stub's generated block.
const BEGIN: &str = "# <generated from delta_run::options::OPTIONS by `cargo run -p slit2fnn-tools --bin gen`: do not edit>";
/// The line that closes it.
const END: &str = "# </generated>";

/// The Python type of a keyword of kind `kind`, in the stub (`None` always
/// allowed: a keyword left at `None` is not given).
/// The names a kind takes as a `Literal` (`str` for a kind without a list).
fn literal(k: Kind) -> String {
    k.choices()
        .map(|c| {
            let names: Vec<String> = c.iter().map(|(n, _)| format!("{n:?}")).collect();
            format!("Literal[{}]", names.join(", "))
        })
        .unwrap_or_else(|| "str".into())
}

fn python_type(kind: Kind) -> String {
    let t = match kind {
        Kind::Preset => "PresetName".into(),
        Kind::Controller => "Controller".into(),
        Kind::DriveController => "Union[DriveName, Dict[str, Any]]".into(),
        Kind::Mass | Kind::Time | Kind::Torque | Kind::TorqueRate | Kind::Number => "float".into(),
        Kind::Count | Kind::Seed => "int".into(),
        Kind::Switch { .. } => "bool".into(),
        Kind::Text => "str".into(),
        Kind::Compression => literal(kind),
        Kind::Trajectory => "Union[str, Dict[str, Any], TrajectoryFunction, ArrayLike]".into(),
        Kind::Robot => "Robot".into(),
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

/// One `TypedDict` of keywords, with each key's help as a comment.
fn typed_dict(
    out: &mut Vec<String>,
    name: &str,
    doc: &str,
    keys: impl Iterator<Item = (&'static RunOption, &'static str)>,
) {
    out.push(String::new());
    out.push(String::new());
    out.push(format!("class {name}(TypedDict, total=False):"));
    out.push(format!("    \"\"\"{doc}\"\"\""));
    out.push(String::new());
    for (o, k) in keys {
        out.push(format!("    #: {}", help_with_unit(o)));
        out.push(format!("    {k}: {}", python_type(o.kind)));
    }
}

/// The generated block of `slit2fnn/options.py`: the keyword types of
/// `simulate` / `run_spec` (`RunOptions`), of `sim1` … `sim3`
/// (`PresetOptions`: without the preset and the controller, which they
/// name) and of `sweep_plan` / `run_sweep` (`SweepOptions`), as
/// `TypedDict`s for `**options: Unpack[...]`.
pub fn stub_block() -> String {
    let mut out = vec![BEGIN.to_string()];
    out.push(String::new());
    for (name, doc, kind) in [
        (
            "PresetName",
            "One of the paper's experiments.",
            Kind::Preset,
        ),
        (
            "ControllerName",
            "A built-in controller's name.",
            Kind::Controller,
        ),
        ("DriveName", "A drive's controller.", Kind::DriveController),
    ] {
        // A union of literals, as type checkers read `Literal[a, b]`, so that
        // the runtime object is the union stubtest compares.
        let names: Vec<String> = kind
            .choices()
            .unwrap_or_default()
            .iter()
            .map(|(n, _)| format!("Literal[{n:?}]"))
            .collect();
        out.push(format!("#: {doc}"));
        let line = format!("{name}: TypeAlias = Union[{}]", names.join(", "));
        if line.len() <= 120 {
            out.push(line);
        } else {
            // As `ruff format` splits a line past the project's 120 columns.
            out.push(format!("{name}: TypeAlias = Union["));
            out.extend(names.iter().map(|n| format!("    {n},")));
            out.push("]".into());
        }
    }
    typed_dict(
        &mut out,
        "RunOptions",
        "The keywords of `simulate` and `run_spec`: every run option (docs/OPTIONS.md).",
        keywords(Command::Run),
    );
    typed_dict(
        &mut out,
        "PresetOptions",
        "The keywords of `sim1`, `sim2` and `sim3`: the run options but the preset and the controller.",
        keywords(Command::Run)
            .filter(|(o, _)| o.group != Group::Base && o.group != Group::Controller),
    );
    typed_dict(
        &mut out,
        "SweepOptions",
        "The keywords of `sweep_plan` and `run_sweep`: the scenario's options, the sweep axes, the controllers and the draws.",
        keywords(Command::Sweep),
    );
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
    out.push(String::new());
    out.push(String::new());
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

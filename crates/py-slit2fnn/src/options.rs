//! Python's keywords for a run's options, from the one table
//! (`delta_run::options`): each keyword is read by its option's kind of
//! value, and an error names the keywords that set what it refused.
//! Nothing here names an option.

use crate::convert::{dict_to_json, from_json, from_py, number, path, text, value_error};
use crate::joint::{PySlit2fnn, PyT1fnn};
use crate::robot::PyDeltaRobot;
use crate::user::{PyController, PyTrajectory, User};
use delta_dyn::control::ControllerConfig;
use delta_run::options::{self, Command, Group, Kind, OPTIONS, RunOption, Value};
use delta_run::overrides::RunOverrides;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};

/// A keyword's value as its option takes it (`None`: the value is one of
/// the caller's Python objects, kept in `user`).
// Long on purpose: one arm a kind of value, each the Python forms that
// kind takes; nothing here names an option.
fn value_of(
    o: &RunOption,
    key: &str,
    v: &Bound<'_, PyAny>,
    user: &mut User,
) -> PyResult<Option<Value>> {
    let is_str = v.is_instance_of::<PyString>();
    let is_dict = v.is_instance_of::<PyDict>();
    Ok(Some(match o.kind {
        Kind::Mass | Kind::Time | Kind::Torque | Kind::TorqueRate | Kind::Number => {
            Value::Number(number(key, v)?)
        }
        Kind::Count => Value::Count(number(key, v)?),
        Kind::Seed => Value::Seed(number(key, v)?),
        Kind::Switch { .. } => Value::Switch(
            v.extract()
                .map_err(|_| PyTypeError::new_err(format!("`{key}` must be True or False")))?,
        ),
        Kind::Text => Value::Text(text(key, v)?),
        Kind::Preset => Value::Preset(text(key, v)?.parse().map_err(value_error)?),
        Kind::Compression => {
            let name: String = v.extract().map_err(|_| {
                PyTypeError::new_err(format!("`{key}` must be a str: none, lz4 or zstd"))
            })?;
            Value::Compression(name.parse().map_err(value_error)?)
        }
        Kind::Trajectory if is_str => Kind::Trajectory
            .parse_text(&v.extract::<String>()?)
            .map_err(value_error)?,
        Kind::Trajectory if is_dict => Value::Trajectory(from_py(key, v)?),
        Kind::Trajectory if v.is_callable() => {
            user.trajectory = Some(PyTrajectory::new(v, user.raised.clone()));
            return Ok(None);
        }
        Kind::Trajectory => {
            let rows: Vec<Vec<f64>> = v.extract().map_err(|_| {
                PyTypeError::new_err(format!(
                    "`{key}` must be a name (\"helix\", \"pick-place:1.5\"), a dict, a function t -> (x, xd, xdd), or an (N, 3) / (N, 4) array"
                ))
            })?;
            user.points = Some(rows);
            return Ok(None);
        }
        Kind::Controller | Kind::DriveController if is_str => {
            Value::ControllerKind(v.extract::<String>()?.parse().map_err(value_error)?)
        }
        Kind::Controller | Kind::DriveController if is_dict => Value::Controller(from_py(key, v)?),
        Kind::Controller => {
            if let Ok(j) = v.cast::<PySlit2fnn>() {
                Value::Controller(j.borrow().controller_spec())
            } else if let Ok(j) = v.cast::<PyT1fnn>() {
                Value::Controller(j.borrow().controller_spec())
            } else {
                let own = PyController::new(v, user.raised.clone())?.ok_or_else(|| {
                    PyTypeError::new_err(format!(
                        "`{key}` must be a name, a dict of settings, a Slit2fnn/T1fnn, an object with step(t, q, qd, q_ref, qd_ref, qdd_ref), or such a function"
                    ))
                })?;
                user.controller = Some(own);
                return Ok(None);
            }
        }
        Kind::DriveController => {
            return Err(PyTypeError::new_err(format!(
                "`{key}` must be a controller name (\"pd\", \"pid\", ...) or a dict of its settings"
            )));
        }
        Kind::Robot => match v.cast::<PyDeltaRobot>() {
            Ok(r) => Value::Robot(Box::new(r.get().robot.params().clone())),
            Err(_) if is_dict => Value::Robot(Box::new(PyDeltaRobot::params_from(
                Some(key),
                Some(v.cast::<PyDict>()?),
            )?)),
            Err(_) => Value::Path(v.extract().map_err(|_| {
                PyTypeError::new_err(format!(
                    "`{key}` must be a DeltaRobot, a dict of its parameters or a TOML file"
                ))
            })?),
        },
        Kind::ControllerConfig if is_dict => {
            let d = v.cast::<PyDict>()?;
            let c: ControllerConfig =
                crate::convert::deserialize(Some(key), dict_to_json(d)?).map_err(value_error)?;
            Value::ControllerConfig(Box::new(c))
        }
        Kind::ControllerConfig => Value::Path(v.extract().map_err(|_| {
            PyTypeError::new_err(format!("`{key}` must be a dict of sections or a TOML file"))
        })?),
        Kind::Actuator => Value::Actuator(from_py(key, v)?),
        Kind::RunFile if is_dict => Value::Spec(Box::new(from_py(key, v)?)),
        Kind::RunFile | Kind::LogFile | Kind::OutputFile | Kind::OutputFolder => {
            Value::Path(path(key, v)?)
        }
        _ => {
            return Err(PyTypeError::new_err(format!(
                "`{key}` has no Python form yet"
            )));
        }
    }))
}

/// Parses `spec` (the positional description) and the keywords of a
/// command's call into its options, and the caller's Python objects into
/// `user`. `extra(key, value)` is offered every keyword first (it returns
/// whether it took it): the sweep's axes and own keywords.
pub(crate) fn parse(
    command: Command,
    spec: Option<&Bound<'_, PyAny>>,
    kwargs: Option<&Bound<'_, PyDict>>,
    user: &mut User,
    extra: &mut dyn FnMut(&str, &Bound<'_, PyAny>) -> PyResult<bool>,
) -> PyResult<RunOverrides> {
    let mut over = RunOverrides::default();
    let spec_kw = spec.into_iter().map(|s| ("spec".to_string(), s.clone()));
    let given: Vec<(String, Bound<'_, PyAny>)> = kwargs
        .into_iter()
        .flat_map(|d| d.iter())
        .map(|(k, v)| Ok((k.extract::<String>()?, v)))
        .collect::<PyResult<_>>()?;
    for (key, v) in spec_kw.chain(given) {
        if v.is_none() || extra(&key, &v)? {
            continue;
        }
        let o = options::by_keyword(&key)
            .filter(|o| o.takes(command))
            .ok_or_else(|| not_taken(command, &key))?;
        if o.group == Group::Base
            && let Some((other, _)) = over
                .given()
                .into_iter()
                .find(|(g, _)| g.group == Group::Base)
        {
            return Err(PyTypeError::new_err(format!(
                "give `{}` or `{}`, not both: each says where the description starts",
                other.keyword.unwrap_or(other.name),
                key
            )));
        }
        if let Some(value) = value_of(o, &key, &v, user)? {
            over.set(o, value);
        }
    }
    Ok(over)
}

/// The error of a keyword `command` does not take.
fn not_taken(command: Command, key: &str) -> PyErr {
    let output = options::by_keyword(key).is_some_and(|o| o.group == Group::Output);
    if output && command == Command::Sweep {
        let outs: Vec<String> = OPTIONS
            .iter()
            .filter(|o| o.group == Group::Output)
            .filter_map(|o| o.keyword.map(|k| format!("`{k}`")))
            .collect();
        return PyTypeError::new_err(format!(
            "a sweep's outputs are `out` and `mcap_dir`, not {}",
            outs.join(", ")
        ));
    }
    PyTypeError::new_err(format!("unexpected keyword argument `{key}`"))
}

/// The keyword of an option, as the user types it.
fn keyword(o: &RunOption) -> String {
    format!("`{}`", o.keyword.unwrap_or(o.name))
}

/// A run's error in the user's words: where keywords the user gave set
/// the field an invalid parameter names, "(set by `duration`)"; where a
/// field the user did not give is out of range because of one they did,
/// what to change.
pub(crate) fn run_error(e: delta_dyn::Error, over: &RunOverrides) -> PyErr {
    let named = match &e {
        delta_dyn::Error::InvalidParam { field, .. } => {
            let keys: Vec<String> = options::set_by(field, |o| over.gives(o))
                .into_iter()
                .map(keyword)
                .collect();
            if keys.is_empty() {
                options::hint(field)
                    .map(|h| format!(" ({})", h.render(keyword)))
                    .or_else(|| {
                        let file = over.base_file()?;
                        Some(format!(
                            " (in the description read from {})",
                            file.display()
                        ))
                    })
            } else {
                Some(format!(" (set by {})", keys.join(" and ")))
            }
        }
        _ => None,
    };
    value_error(format!("{e}{}", named.unwrap_or_default()))
}

/// The run options, as the table declares them: a list of dicts (`name`,
/// `flag`, `keyword`, `kind`, `unit`, `help`, `group`, `commands`,
/// `axis`), for `python -m slit2fnn.sweep`'s arguments and for reading.
#[pyfunction]
pub(crate) fn run_options(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    let items: Vec<Bound<'_, PyAny>> = OPTIONS
        .iter()
        .map(|o| {
            let commands: Vec<&str> = [
                (Command::Run, "run"),
                (Command::Compare, "compare"),
                (Command::Sweep, "sweep"),
            ]
            .into_iter()
            .filter(|(c, _)| o.takes(*c))
            .map(|(_, n)| n)
            .collect();
            let v = serde_json::json!({
                "name": o.name,
                "flag": o.flag,
                "keyword": o.keyword,
                "kind": format!("{:?}", o.kind).split_whitespace().next().unwrap_or_default(),
                "switch_flag_sets": match o.kind { Kind::Switch { flag_sets } => Some(flag_sets), _ => None },
                "choices": o.kind.choices().map(|c| c.into_iter().map(|(n, _)| n).collect::<Vec<_>>()),
                "unit": o.unit,
                "help": o.help,
                "group": format!("{:?}", o.group).to_lowercase(),
                "commands": commands,
                "axis": o.axis.map(|a| serde_json::json!({
                    "flag": a.flag, "keyword": a.keyword, "column": a.column, "help": a.help, "slot": a.slot,
                })),
            });
            from_json(py, &v)
        })
        .collect::<PyResult<_>>()?;
    PyList::new(py, items)
}

/// The value of option `name` from `text` as the command line writes it
/// (units where the option has them): a float, an int, a bool or a str
/// for the keyword of the same option.
#[pyfunction]
pub(crate) fn option_from_text<'py>(
    py: Python<'py>,
    name: &str,
    text: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let o = options::get(name).ok_or_else(|| value_error(format!("no option `{name}`")))?;
    let v = match o.kind {
        // The keyword reads the text itself (a trajectory's syntax, a
        // preset's or controller's name, a file).
        Kind::Trajectory
        | Kind::Preset
        | Kind::Controller
        | Kind::DriveController
        | Kind::Compression
        | Kind::Text
        | Kind::Robot
        | Kind::ControllerConfig
        | Kind::RunFile
        | Kind::LogFile
        | Kind::OutputFile
        | Kind::OutputFolder => serde_json::json!(text),
        kind => match kind.parse_text(text).map_err(value_error)? {
            Value::Number(x) => serde_json::json!(x),
            Value::Count(x) => serde_json::json!(x),
            Value::Seed(x) => serde_json::json!(x),
            Value::Switch(x) => serde_json::json!(x),
            _ => serde_json::json!(text),
        },
    };
    from_json(py, &v)
}

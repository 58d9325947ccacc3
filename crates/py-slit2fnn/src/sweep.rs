//! The native half of `slit2fnn.sweep`: a sweep's plan from the keywords of
//! `delta-cli sweep`, and batches of its runs (or of given descriptions)
//! run through `delta_run`, the GIL released, one row dict per run. The
//! scheduling (threads, Dask) is Python's.

use crate::convert::{deserialize, from_json, from_py, number, to_json, value_error};
use crate::options::{parse, run_error};
use crate::user::User;
use delta_dyn::Error;
use delta_dyn::control::ControllerKind;
use delta_dyn::sim::{Cancel, RunSpec, WorkspaceChecks};
use delta_run::options::{self, Command};
use delta_run::sweep::{
    Axis, EmittedRun, Row, RowFormat, SweepAxes, SweepPlan, SweepPoint, SweepRun, sweep_row,
};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};
use std::path::PathBuf;

/// A sweep axis' keyword: a list of values, a string `"0,2,5"` or
/// `"LO..HI"`, or the JSON form `{"values": [...]}` / `{"range": [LO,
/// HI]}` (what `slit2fnn.uniform(LO, HI)` gives).
fn axis(key: &str, v: &Bound<'_, PyAny>) -> PyResult<Axis> {
    if v.is_instance_of::<PyString>() {
        return v
            .extract::<String>()?
            .parse()
            .map_err(|e: String| value_error(format!("`{key}`: {e}")));
    }
    let a = if v.is_instance_of::<PyDict>() {
        from_py::<Axis>(key, v)?
    } else {
        Axis::Values(v.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "`{key}` must be a list of numbers, slit2fnn.uniform(LO, HI) or a string like `0,2,5` or `0..5`"
            ))
        })?)
    };
    match a {
        Axis::Values(values) => {
            Axis::values(values).map_err(|e| value_error(format!("`{key}`: {e}")))
        }
        Axis::Range(lo, hi) if lo.is_finite() && hi.is_finite() && lo <= hi => {
            Ok(Axis::Range(lo, hi))
        }
        Axis::Range(lo, hi) => Err(value_error(format!(
            "`{key}`: the range {lo} to {hi} is not from a finite number to a finite number above it"
        ))),
    }
}

/// The plan of a sweep, as JSON: the base description from `spec` and the
/// run's keywords a sweep takes, and the sweep's: `controllers` (names),
/// each sweep axis' keyword (a list of values, `slit2fnn.uniform(LO,
/// HI)`, or a string `"0,2,5"` / `"LO..HI"`), `monte_carlo` (draws per
/// controller). The same expansion as `delta-cli sweep`.
#[pyfunction]
#[pyo3(signature = (spec = None, **options))]
pub(crate) fn sweep_plan(
    spec: Option<&Bound<'_, PyAny>>,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<String> {
    let mut axes = SweepAxes::default();
    let mut controllers: Vec<ControllerKind> = Vec::new();
    let mut monte_carlo = None;
    let mut user = User::default();
    let over = parse(Command::Sweep, spec, options, &mut user, &mut |key, v| {
        if let Some(a) = options::by_axis_keyword(key).and_then(|o| o.axis) {
            axes.set(a.column, axis(key, v)?).map_err(value_error)?;
            return Ok(true);
        }
        match key {
            "controllers" => {
                let names: Vec<String> = if v.is_instance_of::<PyString>() {
                    v.extract::<String>()?
                        .split(',')
                        .map(|s| s.trim().to_string())
                        .collect()
                } else {
                    v.extract().map_err(|_| {
                        PyTypeError::new_err(
                            "`controllers` must be a list of names or a string like `pd,slit2fnn`",
                        )
                    })?
                };
                controllers = names
                    .iter()
                    .map(|n| n.parse())
                    .collect::<Result<_, Error>>()
                    .map_err(value_error)?;
            }
            "monte_carlo" => monte_carlo = Some(number::<usize>(key, v)?),
            _ => return Ok(false),
        }
        Ok(true)
    })?;
    user.none("a sweep")?;
    let applied = over
        .apply()
        .and_then(|a| a.one_controller())
        .map_err(|e| run_error(e, &over))?;
    let plan = SweepPlan {
        controllers: if controllers.is_empty() {
            vec![applied.spec.controller.kind()]
        } else {
            controllers
        },
        base: applied.spec,
        config: applied.config,
        axes,
        monte_carlo,
    };
    let axis_named = |e: Error| match &e {
        Error::RangeWithoutDraws { axis, .. } => {
            value_error(format!("`{}`: {e} (give monte_carlo=N)", python_key(axis)))
        }
        Error::InAxis { axis, .. } => value_error(format!("`{}`: {e}", python_key(axis))),
        _ => value_error(e),
    };
    plan.len().map_err(axis_named)?;
    // A bad axis value is refused before any run, naming the keyword.
    plan.check_axes().map_err(axis_named)?;
    serde_json::to_string(&plan).map_err(value_error)
}

/// The keyword of the sweep axis whose row column is `column`.
fn python_key(column: &str) -> &str {
    options::by_axis_column(column)
        .and_then(|o| o.axis)
        .map_or(column, |a| a.keyword)
}

fn plan_of(plan: &str) -> PyResult<SweepPlan> {
    serde_json::from_str(plan).map_err(|e| value_error(format!("sweep plan: {e}")))
}

/// The number of runs of a plan.
#[pyfunction]
pub(crate) fn sweep_len(plan: &str) -> PyResult<usize> {
    plan_of(plan)?.len().map_err(value_error)
}

fn rows<'py>(py: Python<'py>, rows: Vec<Row>) -> PyResult<Bound<'py, PyList>> {
    let items: Vec<Bound<'py, PyAny>> = rows
        .iter()
        .map(|r| from_json(py, &serde_json::to_value(r).map_err(value_error)?))
        .collect::<PyResult<_>>()?;
    PyList::new(py, items)
}

/// The runs `ids` of a plan, one after the other with the GIL released:
/// one row dict per run (a failed run is a row with its `error`); their
/// MCAP logs into `mcap_dir` when given.
#[pyfunction]
#[pyo3(signature = (plan, ids, mcap_dir = None))]
pub(crate) fn sweep_runs<'py>(
    py: Python<'py>,
    plan: &str,
    ids: Vec<usize>,
    mcap_dir: Option<PathBuf>,
) -> PyResult<Bound<'py, PyList>> {
    let plan = plan_of(plan)?;
    let n = plan.len().map_err(value_error)?;
    if let Some(&bad) = ids.iter().find(|&&i| i >= n) {
        return Err(value_error(format!(
            "run {bad} is outside the sweep's {n} runs"
        )));
    }
    let out = py.detach(|| {
        let cancel = Cancel::new();
        let checks = WorkspaceChecks::new();
        ids.iter()
            .filter_map(|&i| {
                plan.run_at(i)
                    .ok()
                    .and_then(|r| sweep_row(&r, mcap_dir.as_deref(), &cancel, &checks))
            })
            .collect::<Vec<_>>()
    });
    rows(py, out)
}

/// The expanded runs `ids` of a plan: dicts of `run`, `controller`,
/// `point` and `spec` (what `delta-cli sweep --emit-specs` writes).
#[pyfunction]
pub(crate) fn sweep_specs<'py>(
    py: Python<'py>,
    plan: &str,
    ids: Vec<usize>,
) -> PyResult<Bound<'py, PyList>> {
    let plan = plan_of(plan)?;
    let items: Vec<Bound<'py, PyAny>> = ids
        .iter()
        .map(|&i| {
            let r = plan.run_at(i).map_err(value_error)?;
            from_json(
                py,
                &serde_json::to_value(EmittedRun::from(&r)).map_err(value_error)?,
            )
        })
        .collect::<PyResult<_>>()?;
    PyList::new(py, items)
}

/// Given run descriptions as `(id, spec)` pairs (`spec` a dict, or its
/// JSON text), one row dict per run, the GIL released while they run; a
/// description that is not valid is a row with its error.
#[pyfunction]
#[pyo3(signature = (items, mcap_dir = None))]
pub(crate) fn run_rows<'py>(
    py: Python<'py>,
    items: Vec<(usize, Bound<'py, PyAny>)>,
    mcap_dir: Option<PathBuf>,
) -> PyResult<Bound<'py, PyList>> {
    let specs: Vec<(usize, Result<RunSpec, Error>)> = items
        .iter()
        .map(|(id, s)| {
            let parsed = if s.is_instance_of::<PyString>() {
                RunSpec::from_json_str(&s.extract::<String>()?)
            } else {
                deserialize(None, to_json(s)?).map_err(|message| Error::Parse {
                    path: format!("run {id}"),
                    message,
                })
            };
            Ok((*id, parsed))
        })
        .collect::<PyResult<_>>()?;
    let out = py.detach(|| {
        let cancel = Cancel::new();
        let checks = WorkspaceChecks::new();
        specs
            .into_iter()
            .filter_map(|(id, spec)| match spec {
                Err(e) => Some(Row::new(id, "", &SweepPoint::default(), 0, Err(&e))),
                Ok(spec) => {
                    let r = SweepRun {
                        run: id,
                        controller: spec.controller.kind(),
                        point: SweepPoint::default(),
                        spec,
                    };
                    sweep_row(&r, mcap_dir.as_deref(), &cancel, &checks)
                }
            })
            .collect::<Vec<_>>()
    });
    rows(py, out)
}

/// The columns of a sweep row, in order (the CSV header of
/// `delta-cli sweep`).
#[pyfunction]
pub(crate) fn sweep_row_fields() -> Vec<String> {
    delta_run::sweep::row_fields()
}

/// The format of a rows file by its name: `"csv"` or `"jsonl"` (JSON
/// lines); `ValueError` for a name of no known format
/// (`RowFormat::for_path`, the rule of `delta-cli sweep`).
#[pyfunction]
pub(crate) fn sweep_row_format(out: PathBuf) -> PyResult<&'static str> {
    match RowFormat::for_path(&out).map_err(value_error)? {
        RowFormat::JsonLines => Ok("jsonl"),
        _ => Ok("csv"),
    }
}

//! `slit2fnn.simulate` and `slit2fnn.run_spec`: the keywords parsed into
//! the run path's options (`crate::options`), the run made by `delta_run`
//! (the CLI's path), returned as numpy arrays plus the report.

use crate::arrays::Columns;
use crate::convert::{from_json, value_error};
use crate::options::{parse, run_error};
use crate::user::User;
use delta_dyn::sim::{Cancel, RunSpec};
use delta_run::options::Command;
use delta_run::outputs::{Job, Outcome, Outputs};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::time::Duration;

/// How often a run looks for Ctrl-C (Python's signal handlers), s.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Who writes a Python run's logs, for their `run` metadata.
const SOURCE: &str = concat!("slit2fnn ", env!("CARGO_PKG_VERSION"), " (Python)");

fn spec_dict<'py>(py: Python<'py>, spec: &RunSpec) -> PyResult<Bound<'py, PyAny>> {
    from_json(py, &serde_json::to_value(spec).map_err(value_error)?)
}

/// Runs `job` on a worker thread while this one, the GIL released between
/// checks, looks for signals: Ctrl-C cancels the run (its log is finished
/// truncated) and raises `KeyboardInterrupt`. A Python controller or
/// trajectory takes the GIL for each of its calls meanwhile.
fn run_interruptible(
    py: Python<'_>,
    job: impl FnOnce(&Cancel) -> Result<Outcome, delta_dyn::Error> + Send,
) -> PyResult<Result<Outcome, delta_dyn::Error>> {
    let cancel = Cancel::new();
    let (tx, rx) = std::sync::mpsc::channel();
    let mut signal: Option<PyErr> = None;
    std::thread::scope(|scope| {
        let c = cancel.clone();
        scope.spawn(move || {
            let _ = tx.send(job(&c));
        });
        let mut rx = rx;
        loop {
            // The receiver goes into the GIL-free wait and comes back.
            let (back, got) = py.detach(move || {
                let got = rx.recv_timeout(SIGNAL_POLL);
                (rx, got)
            });
            rx = back;
            match got {
                Ok(result) => return Ok(result),
                Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                    if signal.is_none()
                        && let Err(e) = py.check_signals()
                    {
                        cancel.cancel();
                        signal = Some(e);
                    }
                }
                Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(value_error("the run stopped without a result"));
                }
            }
        }
    })
    .and_then(|r| match signal {
        Some(e) => Err(e),
        None => Ok(r),
    })
}

/// Runs a closed-loop scenario and returns a dict: the report's fields
/// (`rmse_joint_rad`, `rmse_position_m`, `takeover_time_s`, `guard_counts`,
/// ...), `spec` (the run description, to replay it with `simulate(spec)`),
/// and numpy arrays over time (`t` (N,), `q`, `q_ref`, `qd`, `qd_ref`,
/// `x`, `x_ref`, `tau`, `tau_pd`, `tau_nn` (N, 3), `payload` (N,),
/// `learning_q` (N, 3; NaN while no network runs), ...). Units: s, rad,
/// rad/s, m, N·m, kg.
///
/// `spec`: a run description (dict), or the path of a run file
/// (.toml/.json) or MCAP log (.mcap) to replay; keywords override it:
/// every run option (`slit2fnn.run_options()`, `docs/OPTIONS.md`), the
/// outputs among them. The GIL is released while it runs; Ctrl-C stops it.
#[pyfunction]
#[pyo3(signature = (spec = None, **options))]
pub(crate) fn simulate<'py>(
    py: Python<'py>,
    spec: Option<&Bound<'py, PyAny>>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut user = User::default();
    let over = parse(Command::Run, spec, options, &mut user, &mut |_, _| {
        Ok(false)
    })?;
    let applied = over
        .apply()
        .and_then(|a| a.one_controller())
        .map_err(|e| run_error(e, &over))?;
    let spec = user.complete(applied.spec)?;
    let outputs = Outputs {
        source: SOURCE.to_string(),
        ..applied.outputs
    };
    // User code's own exception wins over the error it caused.
    let raised = |e: delta_dyn::Error| user.raised.take().unwrap_or_else(|| run_error(e, &over));
    let has_trajectory_fn = user.trajectory.is_some();
    let valid = match user.trajectory {
        Some(f) => delta_dyn::sim::ValidRun::with_trajectory(spec.clone(), std::sync::Arc::new(f)),
        None => spec.clone().validate(),
    }
    .map_err(raised)?;
    let job = Job::new(valid, &outputs).map_err(|e| run_error(e, &over))?;
    let mut rec =
        Columns::for_run(job.steps()).map_err(pyo3::exceptions::PyMemoryError::new_err)?;
    // With Python code in the loop, the loop runs here with the GIL held
    // (the code looks for Ctrl-C itself); otherwise on a worker thread with
    // the GIL released.
    let python_in_loop = has_trajectory_fn || user.controller.is_some();
    let never = Cancel::new();
    let result = match user.controller {
        None if python_in_loop => job.run(&never, Some(&mut rec)),
        None => run_interruptible(py, |c| job.run(c, Some(&mut rec)))?,
        Some(mut ctl) => {
            ctl.reset_py(py)?;
            job.run_own(&never, Some(&mut rec), &mut ctl)
        }
    };
    let (report, learned) = match result.map_err(raised)? {
        Outcome::Completed {
            report, learned, ..
        } => (report, learned),
        Outcome::Interrupted { at_s, .. } => {
            return Err(user
                .raised
                .take()
                .unwrap_or_else(|| value_error(format!("interrupted at t = {at_s:.3} s"))));
        }
    };
    let d = from_json(py, &serde_json::to_value(&*report).map_err(value_error)?)?
        .cast_into::<PyDict>()?;
    d.set_item("spec", spec_dict(py, &spec)?)?;
    if let Some(l) = learned {
        let json = |v: &[delta_dyn::control::NetworkView; 3]| {
            from_json(py, &serde_json::to_value(v).map_err(value_error)?)
        };
        d.set_item("network_start", json(&l.start)?)?;
        d.set_item("network_end", json(&l.end)?)?;
    }
    rec.into_arrays(py, &d)?;
    Ok(d)
}

/// The run description (a dict, JSON form) that `simulate` would run with
/// these arguments, without running it: `spec` (a description as a dict,
/// or a run file or MCAP log) and the run's keywords
/// (`slit2fnn.run_options()`, `docs/OPTIONS.md`), as `simulate` takes them.
#[pyfunction]
#[pyo3(signature = (spec = None, **options))]
pub(crate) fn run_spec<'py>(
    py: Python<'py>,
    spec: Option<&Bound<'py, PyAny>>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut user = User::default();
    let over = parse(Command::Run, spec, options, &mut user, &mut |_, _| {
        Ok(false)
    })?;
    user.none("a run description")?;
    spec_dict(
        py,
        &user.complete(over.spec().map_err(|e| run_error(e, &over))?)?,
    )
}

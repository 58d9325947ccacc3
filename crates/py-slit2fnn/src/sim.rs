//! `slit2fnn.simulate` and `slit2fnn.run_spec`: keyword arguments parsed
//! into the run path's description and outputs, the run made by
//! `delta_run` (the CLI's path), returned as numpy arrays plus the report.

use crate::convert::{Holds, deserialize, dict_to_json, from_json, shown, to_json, value_error};
use crate::joint::{PySlit2fnn, PyT1fnn};
use crate::robot::PyDeltaRobot;
use crate::user::{PyController, PyTrajectory, Raised};
use delta_dyn::control::{ControllerConfig, Tuning};
use delta_dyn::sim::{Cancel, Recorder, RunSpec, Sample};
use delta_run::{Base, Job, Outcome, Outputs, RunInput, RunOverrides};
use numpy::IntoPyArray;
use numpy::ndarray::{Array1, Array2};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::path::PathBuf;
use std::time::Duration;

/// How often a run looks for Ctrl-C (Python's signal handlers), s.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

fn arrays<'py>(py: Python<'py>, d: &Bound<'py, PyDict>, samples: &[Sample]) -> PyResult<()> {
    let n = samples.len();
    let col3 = |f: &dyn Fn(&Sample) -> [f64; 3]| -> PyResult<Bound<'py, PyAny>> {
        let flat: Vec<f64> = samples.iter().flat_map(f).collect();
        Ok(Array2::from_shape_vec((n, 3), flat)
            .map_err(value_error)?
            .into_pyarray(py)
            .into_any())
    };
    let v = |x: &delta_dyn::Vector3<f64>| [x.x, x.y, x.z];
    d.set_item(
        "t",
        Array1::from_vec(samples.iter().map(|s| s.t).collect()).into_pyarray(py),
    )?;
    d.set_item("q", col3(&|s| v(&s.q))?)?;
    d.set_item("q_ref", col3(&|s| v(&s.q_ref))?)?;
    d.set_item("qd", col3(&|s| v(&s.qd))?)?;
    d.set_item("qd_ref", col3(&|s| v(&s.qd_ref))?)?;
    d.set_item("x", col3(&|s| v(&s.x))?)?;
    d.set_item("x_ref", col3(&|s| v(&s.x_ref))?)?;
    d.set_item("tau", col3(&|s| v(&s.tau))?)?;
    d.set_item("tau_pd", col3(&|s| v(&s.tau_pd))?)?;
    d.set_item("tau_nn", col3(&|s| v(&s.tau_nn))?)?;
    d.set_item(
        "payload",
        Array1::from_vec(samples.iter().map(|s| s.payload_kg).collect()).into_pyarray(py),
    )?;
    let learn = |f: &dyn Fn(&delta_dyn::control::JointLearning) -> f64| {
        col3(&|s| {
            s.learning
                .map_or([f64::NAN; 3], |l| [f(&l[0]), f(&l[1]), f(&l[2])])
        })
    };
    d.set_item("learning_q", learn(&|l| l.q)?)?;
    d.set_item("learning_c_e_max", learn(&|l| l.c_e[1])?)?;
    d.set_item("learning_f_min", learn(&|l| l.f[0])?)?;
    d.set_item("learning_f_max", learn(&|l| l.f[1])?)?;
    d.set_item("learning_guards", learn(&|l| l.guards.total() as f64)?)?;
    Ok(())
}

/// A value of the description's JSON form (a dict, or a string for the
/// enums), through serde.
fn from_py<T: serde::de::DeserializeOwned>(key: &str, v: &Bound<'_, PyAny>) -> PyResult<T> {
    deserialize(Some(key), to_json(v)?).map_err(value_error)
}

/// A keyword's list of numbers (a list, tuple or 1-D array).
fn numbers(key: &str, v: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    v.extract().map_err(|_| {
        PyTypeError::new_err(format!("`{key}` must be a list or 1-D array of numbers"))
    })
}

/// A keyword's text: a `TypeError` naming the keyword for what is not a str.
pub(crate) fn text(key: &str, v: &Bound<'_, PyAny>) -> PyResult<String> {
    v.extract()
        .map_err(|_| PyTypeError::new_err(format!("`{key}` must be a str")))
}

pub(crate) fn path(key: &str, v: &Bound<'_, PyAny>) -> PyResult<PathBuf> {
    v.extract()
        .map_err(|_| PyTypeError::new_err(format!("`{key}` must be a path (str or os.PathLike)")))
}

/// A keyword's number: a `TypeError` for what is not a number, a
/// `ValueError` naming the values the keyword takes for a number it cannot
/// hold (a negative or huge count, a fraction where a count is asked).
pub(crate) fn number<T: Holds + for<'a> FromPyObject<'a, 'a>>(
    key: &str,
    v: &Bound<'_, PyAny>,
) -> PyResult<T> {
    v.extract().map_err(|_| {
        let numeric = ["__index__", "__float__"]
            .iter()
            .any(|m| v.hasattr(*m).unwrap_or(false));
        if !numeric {
            return PyTypeError::new_err(format!("`{key}` must be a number"));
        }
        let given = shown(v).map(|t| format!(" = {t}")).unwrap_or_default();
        PyValueError::new_err(format!("`{key}`{given} is not {}", T::holds()))
    })
}

/// What a run takes from Python besides its description: the caller's own
/// controller and reference, and a reference given as points (whose times
/// need the control period).
#[derive(Default)]
pub(crate) struct User {
    controller: Option<PyController>,
    trajectory: Option<PyTrajectory>,
    /// `(N, 3)` points at the control period, or `(N, 4)` rows `t, x, y, z`.
    points: Option<Vec<Vec<f64>>>,
    raised: Raised,
}

impl User {
    /// An error if any Python object was given: a description (or a sweep)
    /// holds only data.
    pub(crate) fn none(&self, what: &str) -> PyResult<()> {
        if self.controller.is_some() || self.trajectory.is_some() {
            return Err(PyTypeError::new_err(format!(
                "{what} holds only data: a Python controller or trajectory function runs with `simulate`"
            )));
        }
        Ok(())
    }

    /// The description with the points of an array reference filled in.
    fn complete(&self, mut spec: RunSpec) -> PyResult<RunSpec> {
        if let Some(rows) = &self.points {
            let dt = spec.dt_s;
            let points = rows
                .iter()
                .enumerate()
                .map(|(k, r)| match r.as_slice() {
                    [x, y, z] => Ok([k as f64 * dt, *x, *y, *z]),
                    [t, x, y, z] => Ok([*t, *x, *y, *z]),
                    _ => Err(PyTypeError::new_err(format!(
                        "`trajectory`: row {k} has {} values; give an (N, 3) array of points at the control period or an (N, 4) array of t, x, y, z",
                        r.len()
                    ))),
                })
                .collect::<PyResult<Vec<[f64; 4]>>>()?;
            spec.trajectory = delta_dyn::reference::TrajectorySpec::Waypoints { points };
        }
        if self.controller.is_some() {
            spec.controller = delta_dyn::control::ControllerSpec::External {};
        }
        if self.trajectory.is_some() {
            spec.trajectory = delta_dyn::reference::TrajectorySpec::External {};
        }
        Ok(spec)
    }
}

/// The keywords of `simulate` and `run_spec`, parsed: the description's
/// options, the outputs, the Python objects.
fn parse(
    spec: Option<&Bound<'_, PyAny>>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<(RunOverrides, Outputs, User)> {
    parse_with(spec, kwargs, &mut |_, _| Ok(false))
}

/// As [`parse`], with `extra(key, value)` offered every keyword first (it
/// returns whether it took it): the sweep's axes.
pub(crate) fn parse_with(
    spec: Option<&Bound<'_, PyAny>>,
    kwargs: Option<&Bound<'_, PyDict>>,
    extra: &mut dyn FnMut(&str, &Bound<'_, PyAny>) -> PyResult<bool>,
) -> PyResult<(RunOverrides, Outputs, User)> {
    let mut o = RunOverrides::default();
    let mut user = User::default();
    let mut out = Outputs {
        source: concat!("slit2fnn ", env!("CARGO_PKG_VERSION"), " (Python)").to_string(),
        ..Outputs::default()
    };
    o.base = match spec {
        None => Base::Default,
        Some(s) if s.is_instance_of::<PyDict>() => Base::Spec(Box::new(from_py("spec", s)?)),
        Some(s) => Base::File(path("spec", s)?),
    };
    let mut tuning = Tuning::default();
    for (k, v) in kwargs.into_iter().flat_map(|d| d.iter()) {
        let key: String = k.extract()?;
        if v.is_none() {
            continue;
        }
        let v = &v;
        if extra(&key, v)? {
            continue;
        }
        match key.as_str() {
            "preset" => {
                if spec.is_some() {
                    return Err(PyTypeError::new_err(
                        "give a run description (`spec`) or a `preset`, not both",
                    ));
                }
                o.base = Base::Preset(text(&key, v)?.parse().map_err(value_error)?);
            }
            "name" => o.name = Some(text(&key, v)?),
            "trajectory" => {
                if v.is_instance_of::<PyString>() {
                    o.trajectory = Some(
                        delta_run::parse_trajectory(&v.extract::<String>()?)
                            .map_err(value_error)?,
                    );
                } else if v.is_instance_of::<PyDict>() {
                    o.trajectory = Some(from_py("trajectory", v)?);
                } else if v.is_callable() {
                    user.trajectory = Some(PyTrajectory::new(v, user.raised.clone()));
                } else {
                    let rows: Vec<Vec<f64>> = v.extract().map_err(|_| {
                        PyTypeError::new_err(
                            "`trajectory` must be a name (\"helix\", \"pick-place:1.5\"), a dict, a function t -> (x, xd, xdd), or an (N, 3) / (N, 4) array",
                        )
                    })?;
                    user.points = Some(rows);
                }
            }
            "controller" => {
                if v.is_instance_of::<PyString>() {
                    let name: String = v.extract()?;
                    o.controller = Some(name.parse().map_err(value_error)?);
                } else if v.is_instance_of::<PyDict>() {
                    o.controller_spec = Some(from_py("controller", v)?);
                } else if let Ok(j) = v.cast::<PySlit2fnn>() {
                    o.controller_spec = Some(j.borrow().controller_spec());
                } else if let Ok(j) = v.cast::<PyT1fnn>() {
                    o.controller_spec = Some(j.borrow().controller_spec());
                } else {
                    user.controller = Some(PyController::new(v, user.raised.clone())?.ok_or_else(|| {
                        PyTypeError::new_err(
                            "`controller` must be a name, a dict of settings, a Slit2fnn/T1fnn, an object with step(t, q, qd, q_ref, qd_ref, qdd_ref), or such a function",
                        )
                    })?);
                }
            }
            "controller_config" => {
                let d = v.cast::<PyDict>().map_err(|_| {
                    PyTypeError::new_err("`controller_config` must be a dict of sections")
                })?;
                let c: ControllerConfig = deserialize(Some("controller_config"), dict_to_json(d)?)
                    .map_err(value_error)?;
                c.validate().map_err(value_error)?;
                o.controller_config = Some(c);
            }
            "robot" => {
                o.robot = Some(match v.cast::<PyDeltaRobot>() {
                    Ok(r) => r.get().robot.params().clone(),
                    Err(_) => PyDeltaRobot::params_from(
                        Some("robot"),
                        Some(v.cast::<PyDict>().map_err(|_| {
                            PyTypeError::new_err(
                                "`robot` must be a DeltaRobot or a dict of its parameters",
                            )
                        })?),
                    )?,
                })
            }
            "payload" => o.payload_kg = Some(number(&key, v)?),
            "payload_at" => o.payload_at_s = Some(number(&key, v)?),
            "duration" => o.duration_s = Some(number(&key, v)?),
            "dt" => o.dt_s = Some(number(&key, v)?),
            "substeps" => o.substeps = Some(number(&key, v)?),
            "switch_at" => o.switch_at_s = Some(number(&key, v)?),
            "noise" => o.noise_q_std_rad = Some(number(&key, v)?),
            "seed" => o.seed = Some(number(&key, v)?),
            "actuator" => o.actuator.whole = Some(from_py("actuator", v)?),
            "torque_limit" => o.actuator.torque_limit_nm = Some(number(&key, v)?),
            "slew" => o.actuator.slew_nm_per_s = Some(number(&key, v)?),
            "encoder_counts" => o.actuator.encoder_counts = Some(number(&key, v)?),
            "delay" => o.actuator.delay_periods = Some(number(&key, v)?),
            "report_saturation" => {
                o.actuator.report_saturation = Some(v.extract().map_err(|_| {
                    PyTypeError::new_err("`report_saturation` must be True or False")
                })?)
            }
            "drive" => {
                if v.is_instance_of::<PyString>() {
                    let name: String = v.extract()?;
                    o.drive.kind = Some(name.parse().map_err(value_error)?);
                } else if v.is_instance_of::<PyDict>() {
                    o.drive.spec = Some(from_py("drive", v)?);
                } else {
                    return Err(PyTypeError::new_err(
                        "`drive` must be a controller name (\"pd\", \"pid\", ...) or a dict of its settings",
                    ));
                }
            }
            "drive_ticks" => o.drive.ticks = Some(number(&key, v)?),
            "drive_kp" => o.drive.tuning.kp = Some(number(&key, v)?),
            "drive_kd" => o.drive.tuning.kd = Some(number(&key, v)?),
            "kp" => tuning.kp = Some(number(&key, v)?),
            "kd" => tuning.kd = Some(number(&key, v)?),
            "beta" => tuning.beta = Some(number(&key, v)?),
            "mcap" => out.mcap = Some(path(&key, v)?),
            "log_rate" => out.log_rate_hz = Some(number(&key, v)?),
            "log_compression" => {
                let name: String = v.extract().map_err(|_| {
                    PyTypeError::new_err("log_compression: a string, none, lz4 or zstd")
                })?;
                out.log_compression = name.parse().map_err(value_error)?;
            }
            "summary" => out.summary = Some(path(&key, v)?),
            "plots" => out.plots = Some(path(&key, v)?),
            other => {
                return Err(PyTypeError::new_err(format!(
                    "unexpected keyword argument `{other}`"
                )));
            }
        }
    }
    o.tuning = tuning;
    Ok((o, out, user))
}

/// A run's error in the user's words: where keywords the user gave set
/// the field an invalid parameter names, "(set by `duration`)" (which
/// inputs set which field is `delta_run::set_by`'s table).
pub(crate) fn run_error(e: delta_dyn::Error, over: &RunOverrides) -> PyErr {
    let keys: Vec<String> = match &e {
        delta_dyn::Error::InvalidParam { field, .. } => delta_run::set_by(field, |i| over.gives(i))
            .into_iter()
            .map(|i| format!("`{}`", keyword(i)))
            .collect(),
        _ => Vec::new(),
    };
    if keys.is_empty() {
        value_error(e)
    } else {
        value_error(format!("{e} (set by {})", keys.join(" and ")))
    }
}

/// The keyword of `input`, as [`parse_with`] takes it.
fn keyword(input: RunInput) -> &'static str {
    use RunInput::*;
    match input {
        Payload => "payload",
        PayloadAt => "payload_at",
        Duration => "duration",
        Dt => "dt",
        Substeps => "substeps",
        SwitchAt => "switch_at",
        Trajectory => "trajectory",
        Noise => "noise",
        TorqueLimit => "torque_limit",
        Slew => "slew",
        EncoderCounts => "encoder_counts",
        Delay => "delay",
        DriveTicks => "drive_ticks",
    }
}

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
/// (.toml/.json) or MCAP log (.mcap) to replay; keywords override it (see
/// `run_spec`). Outputs: `mcap`, `log_rate` (Hz), `summary` (JSON), `plots`
/// (a folder). The GIL is released while it runs; Ctrl-C stops it.
#[pyfunction]
#[pyo3(signature = (spec = None, **options))]
pub(crate) fn simulate<'py>(
    py: Python<'py>,
    spec: Option<&Bound<'py, PyAny>>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (over, outputs, user) = parse(spec, options)?;
    let spec = user.complete(over.spec().map_err(|e| run_error(e, &over))?)?;
    // User code's own exception wins over the error it caused.
    let raised = |e: delta_dyn::Error| user.raised.take().unwrap_or_else(|| run_error(e, &over));
    let has_trajectory_fn = user.trajectory.is_some();
    let valid = match user.trajectory {
        Some(f) => delta_dyn::sim::ValidRun::with_trajectory(spec.clone(), std::sync::Arc::new(f)),
        None => spec.clone().validate(),
    }
    .map_err(raised)?;
    // The outputs' one checked number is the log rate, set only by its keyword.
    let job = Job::new(valid, &outputs).map_err(|e| match &e {
        delta_dyn::Error::InvalidParam {
            field: "log_rate_hz",
            ..
        } => value_error(format!("{e} (set by `log_rate`)")),
        _ => value_error(e),
    })?;
    let mut rec = Recorder::new();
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
            match spec.switch_at_s {
                // Beside a drive, the drive alone before the switch.
                Some(_) if spec.drive.is_some() => {
                    let mut none = delta_dyn::control::NoTorque;
                    job.run_with(&never, Some(&mut rec), &mut none, Some(&mut ctl))
                }
                // Sim 2's first half: PD with the default gains (the
                // caller's controller has none the description knows).
                Some(_) => {
                    let mut pd = delta_dyn::control::Pd::default();
                    job.run_with(&never, Some(&mut rec), &mut pd, Some(&mut ctl))
                }
                None => job.run_with(&never, Some(&mut rec), &mut ctl, None),
            }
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
    arrays(py, &d, &rec.samples)?;
    Ok(d)
}

/// The membership functions of one joint's network (a `Slit2fnn` or
/// `T1fnn`, or one joint's entry of a run's `network_start` /
/// `network_end`, a dict of `mf_e`, `mf_de`, `f` and `q`) for `input`
/// ("e", rad, or "de", rad/s): a dict of `x` (n,) and `lower`, `upper`
/// (number of MFs, n), computed with the controller crate's own formulas
/// (Eqs. 10–17). Without `x` (finite numbers), `n` points (2 to
/// 1,000,000) over 1.3 times the MFs' widest support.
#[pyfunction]
#[pyo3(signature = (network, input = None, x = None, n = None))]
pub(crate) fn membership_curves<'py>(
    py: Python<'py>,
    network: &Bound<'py, PyAny>,
    input: Option<&Bound<'py, PyAny>>,
    x: Option<&Bound<'py, PyAny>>,
    n: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let net: delta_dyn::control::NetworkView = if let Ok(j) = network.cast::<PySlit2fnn>() {
        j.borrow().view()
    } else if let Ok(j) = network.cast::<PyT1fnn>() {
        j.borrow().view()
    } else {
        deserialize(Some("network"), to_json(network)?).map_err(|e| {
            value_error(format!(
                "`network` must be a Slit2fnn, a T1fnn or one joint's entry of a run's `network_end` ({e})"
            ))
        })?
    };
    let input = input.map(|v| text("input", v)).transpose()?;
    let which = match input.as_deref().unwrap_or("e") {
        "e" => 0,
        "de" => 1,
        other => {
            return Err(value_error(format!(
                "invalid parameter: `input` = {other:?} is not \"e\" or \"de\""
            )));
        }
    };
    let mfs = if which == 0 { &net.mf_e } else { &net.mf_de };
    let xs = match x {
        Some(v) => {
            let xs: Vec<f64> = numbers("x", v)?;
            if let Some(bad) = xs.iter().find(|v| !v.is_finite()) {
                return Err(value_error(format!(
                    "invalid parameter: `x` holds {bad}, and its values must be finite"
                )));
            }
            xs
        }
        None => {
            // More points than any plot can show; a count of 10^9 would
            // take gigabytes before the user saw anything.
            const POINTS: std::ops::RangeInclusive<usize> = 2..=1_000_000;
            let n = n
                .map(|v| number::<usize>("n", v))
                .transpose()?
                .unwrap_or(201);
            if !POINTS.contains(&n) {
                return Err(value_error(format!(
                    "invalid parameter: `n` = {n} is outside {}..={}",
                    POINTS.start(),
                    POINTS.end()
                )));
            }
            let half = 1.3
                * mfs
                    .iter()
                    .map(|m| (m.c_upper + m.alpha_upper).max(m.c_lower + m.alpha_lower))
                    .fold(0.0f64, f64::max);
            (0..n)
                .map(|k| -half + 2.0 * half * k as f64 / (n - 1) as f64)
                .collect()
        }
    };
    let (mut lo, mut up) = (Vec::new(), Vec::new());
    for k in 0..mfs.len() {
        for &xv in &xs {
            let (l, u) = net.membership(which, k, xv).unwrap_or((f64::NAN, f64::NAN));
            lo.push(l);
            up.push(u);
        }
    }
    let shape = (mfs.len(), xs.len());
    let d = PyDict::new(py);
    d.set_item("x", Array1::from_vec(xs).into_pyarray(py))?;
    d.set_item(
        "lower",
        Array2::from_shape_vec(shape, lo)
            .map_err(value_error)?
            .into_pyarray(py),
    )?;
    d.set_item(
        "upper",
        Array2::from_shape_vec(shape, up)
            .map_err(value_error)?
            .into_pyarray(py),
    )?;
    Ok(d)
}

/// The run description (a dict, JSON form) that `simulate` would run with
/// these arguments, without running it: `spec` (dict or file) and the
/// keywords `preset` ("sim1" | "sim2" | "sim3"), `name`, `trajectory`
/// ("circle", "helix", "pick-place:1.5", "waypoints:FILE.csv" or a dict),
/// `controller` (a name), `controller_config` (dict of sections), `robot`
/// (DeltaRobot or dict), `payload` (kg), `payload_at` (s), `duration` (s),
/// `dt` (s), `substeps`, `switch_at` (s), `noise` (rad), `seed`, `kp`,
/// `kd`, `beta`; a retrofit (docs/RETROFIT.md): `torque_limit` (N·m),
/// `slew` (N·m/s), `encoder_counts`, `delay` (control periods),
/// `report_saturation` (bool), `actuator` (a dict of the section),
/// `drive` (a controller name or dict), `drive_ticks`, `drive_kp`,
/// `drive_kd`.
#[pyfunction]
#[pyo3(signature = (spec = None, **options))]
pub(crate) fn run_spec<'py>(
    py: Python<'py>,
    spec: Option<&Bound<'py, PyAny>>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let (over, _, user) = parse(spec, options)?;
    user.none("a run description")?;
    spec_dict(
        py,
        &user.complete(over.spec().map_err(|e| run_error(e, &over))?)?,
    )
}

//! Python code in the Rust closed loop: a controller written in Python (an
//! object with `step(t, q, qd, q_ref, qd_ref, qdd_ref)` and an optional
//! `reset()`, or a plain callable with those arguments) and a reference
//! written as a function `t -> (x, xd, xdd)`. They run inside the same
//! loop as the built-in ones (same plant, integrator, metrics, log), on the
//! caller's thread with the GIL held (the loop is Python-bound then), and
//! look for Ctrl-C every [`SIGNAL_EVERY`] calls. An exception raised by
//! user code stops the run and is re-raised as it is (traceback intact).

use delta_dyn::control::{ControlInput, ControlOutput, Controller};
use delta_dyn::reference::{Pose, Trajectory};
use delta_dyn::sim::RunSpec;
use delta_dyn::{Error, Vector3};
use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};
use std::sync::{Arc, Mutex};

/// Calls between two looks for signals (Ctrl-C): at 1 kHz, a quarter of a
/// simulated second; a few milliseconds of wall time.
pub(crate) const SIGNAL_EVERY: u64 = 256;

/// Where user code's first exception waits for the run to end.
#[derive(Debug, Clone, Default)]
pub(crate) struct Raised(Arc<Mutex<Option<PyErr>>>);

impl Raised {
    fn keep(&self, e: PyErr) {
        let mut slot = self.0.lock().unwrap_or_else(|p| p.into_inner());
        slot.get_or_insert(e);
    }

    /// The exception, if user code raised one.
    pub(crate) fn take(&self) -> Option<PyErr> {
        self.0.lock().unwrap_or_else(|p| p.into_inner()).take()
    }
}

/// Five (3,) float64 arrays handed to the controller, reused every step so
/// that a call allocates nothing (a controller keeping them must copy).
struct Arrays([Py<PyArray1<f64>>; 5]);

impl Arrays {
    fn new(py: Python<'_>) -> Self {
        Self(std::array::from_fn(|_| {
            PyArray1::zeros(py, 3, false).unbind()
        }))
    }

    /// Writes `values` into the arrays. An array the controller changed in
    /// what it is (made read-only, resized, reshaped, given another dtype)
    /// is replaced by a fresh one, so that every step sees that step's
    /// values (a read-only array kept would show the first step's for the
    /// rest of the run; a resized one cannot take three values).
    fn fill(&mut self, py: Python<'_>, values: [&Vector3<f64>; 5]) {
        // The float64 descriptor once a step, not once an array.
        let f64_type = numpy::dtype::<f64>(py);
        for (a, v) in self.0.iter_mut().zip(values) {
            if !write(a.bind(py), v, &f64_type) {
                *a = PyArray1::zeros(py, 3, false).unbind();
                write(a.bind(py), v, &f64_type);
            }
        }
    }
}

/// Writes `v` into `a` if `a` is still what [`Arrays`] made (three values
/// of `f64_type`, one-dimensional, contiguous, writeable); whether it did.
fn write(
    a: &Bound<'_, PyArray1<f64>>,
    v: &Vector3<f64>,
    f64_type: &Bound<'_, numpy::PyArrayDescr>,
) -> bool {
    use numpy::PyArrayDescrMethods;
    if a.ndim() != 1 || a.shape() != [3] || !a.dtype().is_equiv_to(f64_type) {
        return false;
    }
    match a.try_readwrite() {
        Ok(mut w) => match w.as_slice_mut() {
            Ok(s) => {
                s.copy_from_slice(v.as_slice());
                true
            }
            Err(_) => false,
        },
        Err(_) => false,
    }
}

/// A controller written in Python.
pub(crate) struct PyController {
    obj: Py<PyAny>,
    call: Py<PyAny>,
    name: String,
    arrays: Option<Arrays>,
    raised: Raised,
    steps: u64,
}

impl PyController {
    /// `obj` with a `step` method, or a callable; `None` if it is neither.
    pub(crate) fn new(obj: &Bound<'_, PyAny>, raised: Raised) -> PyResult<Option<Self>> {
        let call = match obj.getattr("step") {
            Ok(m) if m.is_callable() => m,
            _ if obj.is_callable() => obj.clone(),
            _ => return Ok(None),
        };
        let name = match obj.getattr("name") {
            Ok(n) => n.extract::<String>().ok(),
            Err(_) => None,
        }
        .or_else(|| obj.getattr("__name__").ok().and_then(|n| n.extract().ok()))
        .unwrap_or_else(|| {
            obj.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_else(|_| "python".into())
        });
        Ok(Some(Self {
            obj: obj.clone().unbind(),
            call: call.unbind(),
            name,
            arrays: None,
            raised,
            steps: 0,
        }))
    }

    /// Calls the object's `reset()`, if it has one.
    pub(crate) fn reset_py(&self, py: Python<'_>) -> PyResult<()> {
        match self.obj.bind(py).getattr("reset") {
            Ok(r) if r.is_callable() => r.call0().map(drop),
            _ => Ok(()),
        }
    }

    fn torque(&self, v: &Bound<'_, PyAny>, t: f64) -> PyResult<Vector3<f64>> {
        let bad = |what: String| {
            PyValueError::new_err(format!(
                "controller `{}` at step {} (t = {t:.3} s): {what}; expected 3 finite torques in N·m",
                self.name, self.steps
            ))
        };
        // Tuples and lists first: a failed numpy conversion costs an
        // exception object every step.
        let tau: Vec<f64> = if v.is_instance_of::<PyTuple>() || v.is_instance_of::<PyList>() {
            v.extract()
                .map_err(|_| bad("returned a sequence that is not numbers".into()))?
        } else if let Ok(a) = v.extract::<numpy::PyReadonlyArrayDyn<'_, f64>>() {
            if a.shape() != [3] {
                // numpy's way of writing a shape: (2,), (3, 1)
                let dims: Vec<String> = a.shape().iter().map(|d| d.to_string()).collect();
                let shape = match dims.len() {
                    1 => format!("({},)", dims[0]),
                    _ => format!("({})", dims.join(", ")),
                };
                return Err(bad(format!("returned an array of shape {shape}")));
            }
            a.as_array().iter().copied().collect()
        } else {
            v.extract::<Vec<f64>>().map_err(|_| {
                bad(format!(
                    "returned a {}",
                    v.get_type()
                        .name()
                        .map(|n| n.to_string())
                        .unwrap_or_default()
                ))
            })?
        };
        if tau.len() != 3 {
            return Err(bad(format!("returned {} values", tau.len())));
        }
        if let Some(x) = tau.iter().find(|x| !x.is_finite()) {
            return Err(bad(format!("returned {x}")));
        }
        Ok(Vector3::new(tau[0], tau[1], tau[2]))
    }
}

impl Controller for PyController {
    fn name(&self) -> &str {
        &self.name
    }

    fn control(&mut self, i: &ControlInput<'_>) -> Result<ControlOutput, Error> {
        let r = i.reference;
        let steps = self.steps;
        let out = Python::attach(|py| -> PyResult<Vector3<f64>> {
            if steps % SIGNAL_EVERY == SIGNAL_EVERY - 1 {
                py.check_signals()?;
            }
            let arrays = self.arrays.get_or_insert_with(|| Arrays::new(py));
            arrays.fill(py, [&i.q, &i.qd, &r.q, &r.qd, &r.qdd]);
            let [q, qd, q_ref, qd_ref, qdd_ref] = &arrays.0;
            let v = self.call.bind(py).call1((
                i.t,
                q.bind(py),
                qd.bind(py),
                q_ref.bind(py),
                qd_ref.bind(py),
                qdd_ref.bind(py),
            ))?;
            self.torque(&v, i.t)
        });
        self.steps += 1;
        match out {
            Ok(tau) => Ok(ControlOutput {
                tau,
                tau_pd: tau,
                tau_nn: Vector3::zeros(),
            }),
            Err(e) => {
                let interrupt = Python::attach(|py| {
                    e.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py)
                });
                self.raised.keep(e);
                Err(if interrupt {
                    // A valid, truncated log, as for a cancelled run.
                    Error::Interrupted { time: i.t }
                } else {
                    Error::External {
                        what: "controller",
                        message: format!("`{}` failed at t = {:.3} s", self.name, i.t),
                    }
                })
            }
        }
    }

    fn reset(&mut self) {
        self.steps = 0;
        if let Err(e) = Python::attach(|py| self.reset_py(py)) {
            self.raised.keep(e);
        }
    }
}

/// A reference written in Python: `f(t) -> (x, xd, xdd)`, each three
/// numbers (m, m/s, m/s²).
pub(crate) struct PyTrajectory {
    f: Py<PyAny>,
    raised: Raised,
    calls: std::sync::atomic::AtomicU64,
}

impl PyTrajectory {
    pub(crate) fn new(f: &Bound<'_, PyAny>, raised: Raised) -> Self {
        Self {
            f: f.clone().unbind(),
            raised,
            calls: std::sync::atomic::AtomicU64::new(0),
        }
    }

    fn call(&self, t: f64) -> PyResult<Pose> {
        let n = self
            .calls
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        Python::attach(|py| {
            if n % SIGNAL_EVERY == SIGNAL_EVERY - 1 {
                py.check_signals()?;
            }
            let v = self.f.bind(py).call1((t,))?;
            let parts: (Vec<f64>, Vec<f64>, Vec<f64>) = v.extract().map_err(|_| {
                PyValueError::new_err(format!(
                    "trajectory at t = {t:.3} s: expected (x, xd, xdd), three sequences of 3 numbers (m, m/s, m/s²)"
                ))
            })?;
            let v3 = |name: &str, a: &[f64]| -> PyResult<Vector3<f64>> {
                if a.len() != 3 || a.iter().any(|x| !x.is_finite()) {
                    return Err(PyValueError::new_err(format!(
                        "trajectory at t = {t:.3} s: `{name}` = {a:?} is not 3 finite numbers"
                    )));
                }
                Ok(Vector3::new(a[0], a[1], a[2]))
            };
            Ok(Pose {
                x: v3("x", &parts.0)?,
                xd: v3("xd", &parts.1)?,
                xdd: v3("xdd", &parts.2)?,
            })
        })
    }
}

impl Trajectory for PyTrajectory {
    fn name(&self) -> &str {
        "external"
    }

    fn pose(&self, t: f64) -> Pose {
        match self.call(t) {
            Ok(p) => p,
            Err(e) => {
                // The first error is kept and re-raised; the NaN point makes
                // the run stop at once.
                self.raised.keep(e);
                let nan = Vector3::repeat(f64::NAN);
                Pose {
                    x: nan,
                    xd: nan,
                    xdd: nan,
                }
            }
        }
    }
}

/// What a run takes from Python besides its description: the caller's own
/// controller and reference, and a reference given as points (whose times
/// need the control period).
#[derive(Default)]
pub(crate) struct User {
    /// The caller's own controller.
    pub(crate) controller: Option<PyController>,
    /// The caller's own reference, a function of time.
    pub(crate) trajectory: Option<PyTrajectory>,
    /// `(N, 3)` points at the control period, or `(N, 4)` rows `t, x, y, z`.
    pub(crate) points: Option<Vec<Vec<f64>>>,
    /// The first exception the caller's code raised.
    pub(crate) raised: Raised,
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
    pub(crate) fn complete(&self, mut spec: RunSpec) -> PyResult<RunSpec> {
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

//! `slit2fnn._native.JointLoop`: the control periods of
//! `slit2fnn.mujoco.track` (`delta_dyn::sim::JointLoop`), reading the
//! joints from and writing the commands into MuJoCo's own arrays, so that
//! Python's loop is one call here and one `mj_step` a period.

use crate::convert::value_error;
use crate::joints::{Bank, build, configs, guard_counts, states};
use delta_dyn::control::{FeedbackBank, PidGains};
use delta_dyn::sim::{Gears, JointControl, JointLoop};
use it2fnn::Output;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyFloatingPointError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The controller a loop steps.
enum Ctl {
    /// SLIT2FNN or T1FNN on every joint.
    Bank(Box<dyn Bank>),
    /// PD or PID.
    Feedback(FeedbackBank),
    /// A Python function `(e, de, saturated) -> (tau, tau_pd, tau_nn)`
    /// (computed torque, a user's controller), and the exception it last
    /// raised (raised again as it is, a KeyboardInterrupt included).
    Python(Py<PyAny>, Option<PyErr>),
}

impl JointControl for Ctl {
    fn control(
        &mut self,
        e: &[f64],
        de: &[f64],
        dt: f64,
        saturated: &[bool],
        out: &mut [Output<f64>],
    ) -> Result<(), delta_dyn::Error> {
        match self {
            Ctl::Bank(b) => b.control(e, de, dt, saturated, out),
            Ctl::Feedback(f) => f.control(e, de, dt, saturated, out),
            Ctl::Python(f, raised) => Python::attach(|py| {
                let mut external = |e: PyErr| {
                    let message = e.to_string();
                    *raised = Some(e);
                    delta_dyn::Error::External {
                        what: "the controller",
                        message,
                    }
                };
                let got = match f.call1(py, (e.to_vec(), de.to_vec(), saturated.to_vec())) {
                    Ok(g) => g,
                    Err(e) => return Err(external(e)),
                };
                let (tau, tau_pd, tau_nn): (Vec<f64>, Vec<f64>, Vec<f64>) = match got.extract(py) {
                    Ok(t) => t,
                    Err(e) => return Err(external(e)),
                };
                delta_dyn::Error::check_per_joint(
                    e.len(),
                    &[
                        ("tau", tau.len()),
                        ("tau_pd", tau_pd.len()),
                        ("tau_nn", tau_nn.len()),
                    ],
                )?;
                for (k, o) in out.iter_mut().enumerate() {
                    *o = Output {
                        tau: tau[k],
                        tau_pd: tau_pd[k],
                        tau_nn: tau_nn[k],
                    };
                }
                Ok(())
            }),
        }
    }
}

/// Indices into one of MuJoCo's arrays, each checked against its length.
fn indices(name: &str, ix: Vec<i64>, len: usize, n: usize) -> PyResult<Vec<usize>> {
    if ix.len() != n {
        return Err(value_error(format!(
            "`{name}` has {} indices, one per joint expected ({n})",
            ix.len()
        )));
    }
    ix.into_iter()
        .map(|i| {
            usize::try_from(i)
                .ok()
                .filter(|&i| i < len)
                .ok_or_else(|| value_error(format!("`{name}` index {i} is outside 0..{len}")))
        })
        .collect()
}

/// A (steps, n) float64 array as a row-major vector.
fn rows(name: &str, a: &PyReadonlyArray2<'_, f64>, n: usize) -> PyResult<Vec<f64>> {
    if a.shape()[1] != n || a.shape()[0] == 0 {
        return Err(value_error(format!(
            "`{name}` has shape {:?}, (steps, {n}) expected",
            a.shape()
        )));
    }
    Ok(a.as_array().iter().copied().collect())
}

/// The control periods of a run on MuJoCo's arrays `qpos`, `qvel` and
/// `ctrl` (the `MjData`'s own, kept): `step()` reads the joints at
/// `qpos_index`/`dof_index`, steps the controller, and writes the clipped
/// commands at `act_index`.
#[pyclass(name = "JointLoop", module = "slit2fnn._native")]
pub(crate) struct PyJointLoop {
    inner: Option<JointLoop<Ctl>>,
    qpos: Py<PyArray1<f64>>,
    qvel: Py<PyArray1<f64>>,
    ctrl: Py<PyArray1<f64>>,
    iq: Vec<usize>,
    idof: Vec<usize>,
    iact: Vec<usize>,
    q: Vec<f64>,
    qd: Vec<f64>,
    c: Vec<f64>,
    /// The joints' names, for messages.
    names: Vec<String>,
}

#[pymethods]
impl PyJointLoop {
    #[new]
    #[pyo3(signature = (controller, settings, gear, lo, hi, dt, q_ref, qd_ref, qpos, qvel, ctrl, qpos_index, dof_index, act_index, names))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        controller: &Bound<'_, PyAny>,
        settings: &Bound<'_, PyDict>,
        gear: Vec<f64>,
        lo: Vec<f64>,
        hi: Vec<f64>,
        dt: f64,
        q_ref: PyReadonlyArray2<'_, f64>,
        qd_ref: PyReadonlyArray2<'_, f64>,
        qpos: Bound<'_, PyArray1<f64>>,
        qvel: Bound<'_, PyArray1<f64>>,
        ctrl: Bound<'_, PyArray1<f64>>,
        qpos_index: Vec<i64>,
        dof_index: Vec<i64>,
        act_index: Vec<i64>,
        names: Vec<String>,
    ) -> PyResult<Self> {
        let n = gear.len();
        let ctl = if let Ok(name) = controller.extract::<String>() {
            match name.as_str() {
                "slit2fnn" | "t1fnn" => {
                    let (i, j, cfgs) = configs(n, Some(settings))?;
                    Ctl::Bank(build(name == "t1fnn", i, j, cfgs)?)
                }
                "pd" | "pid" => {
                    let get = |key: &str| -> PyResult<Vec<f64>> {
                        match settings.get_item(key)? {
                            Some(v) => v.extract(),
                            None => Ok(vec![0.0; n]),
                        }
                    };
                    let (kp, kd, ki, lim) = (
                        get("kp")?,
                        get("kd")?,
                        get("ki")?,
                        get("integral_limit_nm")?,
                    );
                    if [kp.len(), kd.len(), ki.len(), lim.len()]
                        .iter()
                        .any(|&l| l != n)
                    {
                        return Err(value_error(format!(
                            "the gains must have one value per joint ({n})"
                        )));
                    }
                    let gains = (0..n)
                        .map(|k| PidGains {
                            kp: kp[k],
                            kd: kd[k],
                            ki: ki[k],
                            integral_limit_nm: lim[k],
                            conditional_integration: false,
                        })
                        .collect();
                    Ctl::Feedback(FeedbackBank::new(gains).map_err(value_error)?)
                }
                other => {
                    return Err(value_error(format!(
                        "controller {other:?} has no native loop"
                    )));
                }
            }
        } else if controller.is_callable() {
            Ctl::Python(controller.clone().unbind(), None)
        } else {
            return Err(PyTypeError::new_err(
                "controller: a name or a function (e, de, saturated) -> torques",
            ));
        };
        let (q_ref, qd_ref) = (rows("q_ref", &q_ref, n)?, rows("qd_ref", &qd_ref, n)?);
        let inner =
            JointLoop::new(ctl, Gears { gear, lo, hi }, dt, q_ref, qd_ref).map_err(value_error)?;
        let iq = indices("qpos_index", qpos_index, qpos.len(), n)?;
        let idof = indices("dof_index", dof_index, qvel.len(), n)?;
        let iact = indices("act_index", act_index, ctrl.len(), n)?;
        Ok(Self {
            inner: Some(inner),
            qpos: qpos.unbind(),
            qvel: qvel.unbind(),
            ctrl: ctrl.unbind(),
            iq,
            idof,
            iact,
            q: vec![0.0; n],
            qd: vec![0.0; n],
            c: vec![0.0; n],
            names,
        })
    }

    /// One control period: reads the joints, writes the commands. False
    /// when the reference has no period left (nothing written).
    fn step(&mut self, py: Python<'_>) -> PyResult<bool> {
        let inner = self
            .inner
            .as_mut()
            .ok_or_else(|| value_error("the loop has finished"))?;
        {
            let borrowed = |e| value_error(format!("MuJoCo's arrays are borrowed elsewhere: {e}"));
            let qpos = self.qpos.bind(py).try_readonly().map_err(borrowed)?;
            let qvel = self.qvel.bind(py).try_readonly().map_err(borrowed)?;
            let (qpos, qvel) = (qpos.as_array(), qvel.as_array());
            for (k, (&i, &j)) in self.iq.iter().zip(&self.idof).enumerate() {
                self.q[k] = qpos[i];
                self.qd[k] = qvel[j];
            }
        }
        let more = match inner.step(&self.q, &self.qd, &mut self.c) {
            Ok(more) => more.is_some(),
            Err(e) => {
                if let Ctl::Python(_, raised) = inner.control_mut() {
                    if let Some(err) = raised.take() {
                        return Err(err);
                    }
                }
                return Err(match e {
                    delta_dyn::Error::BadCommand { joint, value, time } => {
                        PyFloatingPointError::new_err(format!(
                            "the command of joint {:?} is {value:e} at t = {time} s: the closed loop is unstable here \
                         (lower gains, a smaller bandwidth or a shorter control_dt keep it stable)",
                            self.names.get(joint).map_or("?", String::as_str)
                        ))
                    }
                    other => value_error(other),
                });
            }
        };
        if more {
            let mut ctrl =
                self.ctrl.bind(py).try_readwrite().map_err(|e| {
                    value_error(format!("MuJoCo's ctrl is borrowed elsewhere: {e}"))
                })?;
            let mut ctrl = ctrl.as_array_mut();
            for (&a, &c) in self.iact.iter().zip(&self.c) {
                ctrl[a] = c;
            }
        }
        Ok(more)
    }

    /// The periods taken.
    #[getter]
    fn taken(&self) -> usize {
        self.inner.as_ref().map_or(0, JointLoop::taken)
    }

    /// Ends the run: the record as (periods taken, n) arrays `q`, `qd`,
    /// `tau`, `tau_pd`, `tau_nn`, `ctrl`, `saturated`, each joint's
    /// `takeover_s` (s, or None), and, for a learning
    /// controller, `guard_counts` and `network_end` (lists of one dict a
    /// joint).
    fn finish<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let inner = self
            .inner
            .take()
            .ok_or_else(|| value_error("the loop has finished"))?;
        let n = self.iq.len();
        let (r, ctl) = inner.finish();
        let d = PyDict::new(py);
        let shape = |len: usize| (len / n, n);
        for (name, v) in [
            ("q", r.q),
            ("qd", r.qd),
            ("tau", r.tau),
            ("tau_pd", r.tau_pd),
            ("tau_nn", r.tau_nn),
            ("ctrl", r.ctrl),
        ] {
            let a = Array2::from_shape_vec(shape(v.len()), v).map_err(value_error)?;
            d.set_item(name, a.into_pyarray(py))?;
        }
        let s =
            Array2::from_shape_vec(shape(r.saturated.len()), r.saturated).map_err(value_error)?;
        d.set_item("saturated", s.into_pyarray(py))?;
        d.set_item("takeover_s", r.takeover_s)?;
        if let Ctl::Bank(b) = &ctl {
            d.set_item("guard_counts", guard_counts(py, b.as_ref())?)?;
            d.set_item("network_end", states(py, b.as_ref())?)?;
        }
        Ok(d)
    }
}

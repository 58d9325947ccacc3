//! `slit2fnn.Joints`: any number of joints' SLIT2FNN (or T1FNN)
//! controllers stepped in one call from NumPy arrays
//! (`delta_dyn::control::JointBank`).

use crate::convert::{dict_to_json, from_json, value_error};
use crate::joint::{Joint, config_json};
use delta_dyn::control::JointBank;
use delta_dyn::sim::JointControl;
use it2fnn::{Config, Feedback, MfGrid, Output, Slit2fnn, with_mf_grid};
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArrayLike1};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// `(tau, tau_pd, tau_nn)`, an array of one value per joint each.
type Torques<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
);

/// What Python needs of a `JointBank<I, J>` whatever `I` and `J`; its
/// step is `JointControl::control`.
pub(crate) trait Bank: JointControl + Send + Sync {
    fn len(&self) -> usize;
    fn step_feedback(
        &mut self,
        fb: &[Feedback<f64>],
        dt: f64,
        tau_nn: &mut [f64],
    ) -> Result<(), delta_dyn::Error>;
    /// Joint `k` (`k < len`) lent to `f`.
    fn with_joint(&self, k: usize, f: &mut dyn FnMut(&dyn Joint) -> PyResult<()>) -> PyResult<()>;
    /// Joint `k` (`k < len`) lent mutably to `f`.
    fn with_joint_mut(
        &mut self,
        k: usize,
        f: &mut dyn FnMut(&mut dyn Joint) -> PyResult<()>,
    ) -> PyResult<()>;
    fn boxed_clone(&self) -> Box<dyn Bank>;
}

impl<const I: usize, const J: usize> Bank for JointBank<I, J> {
    fn len(&self) -> usize {
        JointBank::len(self)
    }
    fn step_feedback(
        &mut self,
        fb: &[Feedback<f64>],
        dt: f64,
        tau_nn: &mut [f64],
    ) -> Result<(), delta_dyn::Error> {
        JointBank::step_feedback(self, fb, dt, tau_nn)
    }
    fn with_joint(&self, k: usize, f: &mut dyn FnMut(&dyn Joint) -> PyResult<()>) -> PyResult<()> {
        match self.joint(k) {
            Some(j) => f(&j),
            None => Ok(()),
        }
    }
    fn with_joint_mut(
        &mut self,
        k: usize,
        f: &mut dyn FnMut(&mut dyn Joint) -> PyResult<()>,
    ) -> PyResult<()> {
        match self.joint_mut(k) {
            Some(j) => f(j),
            None => Ok(()),
        }
    }
    fn boxed_clone(&self) -> Box<dyn Bank> {
        Box::new(self.clone())
    }
}

/// The bank of `configs` (one per joint), `mfs_e × mfs_de` rules each.
pub(crate) fn build(
    type1: bool,
    mfs_e: usize,
    mfs_de: usize,
    configs: Vec<Config<f64>>,
) -> PyResult<Box<dyn Bank>> {
    struct Make(bool, Vec<Config<f64>>);
    impl MfGrid for Make {
        type Output = Result<Box<dyn Bank>, delta_dyn::Error>;
        fn build<const I: usize, const J: usize>(self) -> Self::Output {
            let joints = self
                .1
                .into_iter()
                .map(|c| {
                    if self.0 {
                        Slit2fnn::<f64, I, J>::new_type1(c)
                    } else {
                        Slit2fnn::<f64, I, J>::new(c)
                    }
                })
                .collect::<Result<Vec<_>, _>>()?;
            Ok(Box::new(JointBank::new(joints)?))
        }
    }
    with_mf_grid(mfs_e, mfs_de, Make(type1, configs))
        .map_err(value_error)?
        .map_err(value_error)
}

/// Each joint's settings from the keyword arguments: a number for every
/// joint, or a sequence of one per joint (`guards` and the MF counts are
/// shared).
pub(crate) fn configs(
    n: usize,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<(usize, usize, Vec<Config<f64>>)> {
    let v = match kwargs {
        Some(d) => dict_to_json(d)?,
        None => serde_json::Value::Object(Default::default()),
    };
    let obj = v
        .as_object()
        .ok_or_else(|| PyTypeError::new_err("keyword arguments expected"))?;
    let guards = obj.get("guards").and_then(|g| g.as_object());
    let nested = guards
        .into_iter()
        .flatten()
        .map(|(k, v)| (format!("guards.{k}"), v));
    let top = obj.iter().map(|(k, v)| (k.clone(), v));
    for (key, value) in top.chain(nested) {
        if let serde_json::Value::Array(a) = value {
            if a.len() != n {
                return Err(value_error(format!(
                    "`{key}` has {} values, one per joint expected ({n})",
                    a.len()
                )));
            }
        }
    }
    let mut grid = None;
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let joint = pick(obj, k);
        let (i, j, cfg) = config_json(serde_json::Value::Object(joint)).map_err(|e| {
            Python::attach(|py| {
                if n > 1 {
                    value_error(format!("joint {k}: {}", e.value(py)))
                } else {
                    e
                }
            })
        })?;
        if grid.is_some_and(|g| g != (i, j)) {
            return Err(value_error(
                "`mfs_e` and `mfs_de` are shared: one number for every joint",
            ));
        }
        grid = Some((i, j));
        out.push(cfg);
    }
    let (i, j) = grid.unwrap_or((2, 2));
    Ok((i, j, out))
}

/// Joint `k`'s settings: each sequence's value `k` (in `guards` too).
fn pick(
    obj: &serde_json::Map<String, serde_json::Value>,
    k: usize,
) -> serde_json::Map<String, serde_json::Value> {
    obj.iter()
        .map(|(key, value)| {
            let v = match value {
                serde_json::Value::Array(a) => a[k].clone(),
                serde_json::Value::Object(g) => serde_json::Value::Object(pick(g, k)),
                other => other.clone(),
            };
            (key.clone(), v)
        })
        .collect()
}

/// A 1-D array of `n` values from `x`, or a ValueError naming it.
fn values<T: numpy::Element + Copy>(
    name: &'static str,
    x: &PyArrayLike1<'_, T, AllowTypeChange>,
    n: usize,
) -> PyResult<Vec<T>> {
    let v = x.as_array();
    delta_dyn::Error::check_per_joint(n, &[(name, v.len())]).map_err(value_error)?;
    Ok(v.to_vec())
}

/// Every joint's learned parameters, a list of one dict a joint (as
/// `Slit2fnn.state`).
pub(crate) fn states<'py>(py: Python<'py>, bank: &dyn Bank) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for k in 0..bank.len() {
        bank.with_joint(k, &mut |j| list.append(j.state(py)?))?;
    }
    Ok(list)
}

/// Every joint's guard counters, a list of one dict a joint.
pub(crate) fn guard_counts<'py>(py: Python<'py>, bank: &dyn Bank) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for k in 0..bank.len() {
        bank.with_joint(k, &mut |j| {
            list.append(from_json(
                py,
                &serde_json::to_value(j.stats()).map_err(value_error)?,
            )?)
        })?;
    }
    Ok(list)
}

/// Any number of joints' SLIT2FNN controllers (or T1FNN, with
/// `controller="t1fnn"`) stepped in one call. Keyword arguments as
/// `Slit2fnn`'s; each number may also be a sequence of one value per
/// joint (`kp=[80, 80, 40, ...]`).
#[pyclass(name = "Joints", module = "slit2fnn._native")]
pub(crate) struct PyJoints {
    bank: Box<dyn Bank>,
    type1: bool,
    mfs: (usize, usize),
}

impl PyJoints {
    fn outputs<'py>(py: Python<'py>, out: &[Output<f64>]) -> Torques<'py> {
        (
            out.iter()
                .map(|o| o.tau)
                .collect::<Vec<_>>()
                .into_pyarray(py),
            out.iter()
                .map(|o| o.tau_pd)
                .collect::<Vec<_>>()
                .into_pyarray(py),
            out.iter()
                .map(|o| o.tau_nn)
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )
    }

    fn saturated(
        &self,
        saturated: Option<PyArrayLike1<'_, bool, AllowTypeChange>>,
    ) -> PyResult<Vec<bool>> {
        let n = self.bank.len();
        match saturated {
            None => Ok(vec![false; n]),
            Some(s) => values("saturated", &s, n),
        }
    }

    fn step_errors<'py>(
        &mut self,
        py: Python<'py>,
        e: Vec<f64>,
        de: Vec<f64>,
        dt: f64,
        saturated: Vec<bool>,
    ) -> PyResult<Torques<'py>> {
        let bank = &mut self.bank;
        let out = py
            .detach(|| {
                let mut out = vec![Output::default(); e.len()];
                bank.control(&e, &de, dt, &saturated, &mut out)
                    .map(|()| out)
            })
            .map_err(value_error)?;
        Ok(Self::outputs(py, &out))
    }
}

#[pymethods]
impl PyJoints {
    #[new]
    #[pyo3(signature = (n, controller = "slit2fnn", **settings))]
    fn new(n: i64, controller: &str, settings: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let type1 = match controller {
            "slit2fnn" => false,
            "t1fnn" => true,
            other => {
                return Err(value_error(format!(
                    "controller {other:?}: allowed are \"slit2fnn\" and \"t1fnn\""
                )));
            }
        };
        // Far beyond any robot's joints, and small enough to allocate.
        const MAX_JOINTS: i64 = 4096;
        if !(1..=MAX_JOINTS).contains(&n) {
            return Err(value_error(format!(
                "n = {n} joints is outside 1..={MAX_JOINTS}"
            )));
        }
        let n = n as usize;
        let (i, j, configs) = configs(n, settings)?;
        Ok(Self {
            bank: build(type1, i, j, configs)?,
            type1,
            mfs: (i, j),
        })
    }

    /// The number of joints.
    fn __len__(&self) -> usize {
        self.bank.len()
    }

    /// "slit2fnn" or "t1fnn".
    #[getter]
    fn controller(&self) -> &'static str {
        if self.type1 { "t1fnn" } else { "slit2fnn" }
    }

    /// MFs per input, (I, J), shared by every joint.
    #[getter]
    fn mfs(&self) -> (usize, usize) {
        self.mfs
    }

    /// One control step of every joint at errors e (rad) and rates de
    /// (rad/s), arrays of n, after dt (s): returns (tau, tau_pd, tau_nn),
    /// arrays of n in N·m, tau = tau_pd − tau_nn (as `Slit2fnn.step` for
    /// one joint). `saturated` (n booleans) freezes learning where set.
    #[pyo3(signature = (e, de, dt, saturated = None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        e: PyArrayLike1<'py, f64, AllowTypeChange>,
        de: PyArrayLike1<'py, f64, AllowTypeChange>,
        dt: f64,
        saturated: Option<PyArrayLike1<'py, bool, AllowTypeChange>>,
    ) -> PyResult<Torques<'py>> {
        let n = self.bank.len();
        let (e, de) = (values("e", &e, n)?, values("de", &de, n)?);
        let sat = self.saturated(saturated)?;
        self.step_errors(py, e, de, dt, sat)
    }

    /// `step` from measured and reference states: e = q_ref − q,
    /// de = qd_ref − qd (arrays of n, rad and rad/s).
    #[pyo3(signature = (q, qd, q_ref, qd_ref, dt, saturated = None))]
    #[allow(clippy::too_many_arguments)]
    fn step_states<'py>(
        &mut self,
        py: Python<'py>,
        q: PyArrayLike1<'py, f64, AllowTypeChange>,
        qd: PyArrayLike1<'py, f64, AllowTypeChange>,
        q_ref: PyArrayLike1<'py, f64, AllowTypeChange>,
        qd_ref: PyArrayLike1<'py, f64, AllowTypeChange>,
        dt: f64,
        saturated: Option<PyArrayLike1<'py, bool, AllowTypeChange>>,
    ) -> PyResult<Torques<'py>> {
        let n = self.bank.len();
        let (q, qd) = (values("q", &q, n)?, values("qd", &qd, n)?);
        let (q_ref, qd_ref) = (values("q_ref", &q_ref, n)?, values("qd_ref", &qd_ref, n)?);
        let e = q_ref.iter().zip(&q).map(|(r, q)| r - q).collect();
        let de = qd_ref.iter().zip(&qd).map(|(r, q)| r - q).collect();
        let sat = self.saturated(saturated)?;
        self.step_errors(py, e, de, dt, sat)
    }

    /// Beside an existing controller whose commands are `tau_fb` (n
    /// values, N·m): returns the networks' torques tau_nn (apply
    /// tau_fb − tau_nn) and learns from tau_fb; `saturated` freezes
    /// learning where set (anti-windup).
    #[pyo3(signature = (e, de, tau_fb, dt, saturated = None))]
    fn step_feedback<'py>(
        &mut self,
        py: Python<'py>,
        e: PyArrayLike1<'py, f64, AllowTypeChange>,
        de: PyArrayLike1<'py, f64, AllowTypeChange>,
        tau_fb: PyArrayLike1<'py, f64, AllowTypeChange>,
        dt: f64,
        saturated: Option<PyArrayLike1<'py, bool, AllowTypeChange>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.bank.len();
        let (e, de) = (values("e", &e, n)?, values("de", &de, n)?);
        let tau_fb = values("tau_fb", &tau_fb, n)?;
        let sat = self.saturated(saturated)?;
        let fb: Vec<Feedback<f64>> = (0..n)
            .map(|k| Feedback {
                e: e[k],
                de: de[k],
                tau_fb: tau_fb[k],
                saturated: sat[k],
            })
            .collect();
        let bank = &mut self.bank;
        let out = py
            .detach(|| {
                let mut out = vec![0.0; n];
                bank.step_feedback(&fb, dt, &mut out).map(|()| out)
            })
            .map_err(value_error)?;
        Ok(out.into_pyarray(py))
    }

    /// The learned parameters, a list of one dict per joint (as
    /// `Slit2fnn.state`).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        states(py, self.bank.as_ref())
    }

    /// Restores every joint from a list like `state`: all validated
    /// first, nothing changes on an error.
    fn load_state(&mut self, state: &Bound<'_, PyList>) -> PyResult<()> {
        delta_dyn::Error::check_per_joint(self.bank.len(), &[("state", state.len())])
            .map_err(value_error)?;
        let mut next = self.bank.boxed_clone();
        for (k, item) in state.iter().enumerate() {
            let d = item
                .cast::<PyDict>()
                .map_err(|_| PyTypeError::new_err(format!("state[{k}] must be a dict")))?;
            next.with_joint_mut(k, &mut |j| {
                j.load_state(d).map_err(|e| {
                    Python::attach(|py| value_error(format!("state[{k}]: {}", e.value(py))))
                })
            })?;
        }
        self.bank = next;
        Ok(())
    }

    /// Stops every joint's learning.
    fn freeze(&mut self) -> PyResult<()> {
        self.each_mut(|j| j.freeze(true))
    }

    /// Resumes every joint's learning.
    fn unfreeze(&mut self) -> PyResult<()> {
        self.each_mut(|j| j.freeze(false))
    }

    /// Back to the initial networks; clears the histories and counters.
    fn reset(&mut self) -> PyResult<()> {
        self.each_mut(|j| j.reset())
    }

    /// How often each guard acted, a list of one dict per joint.
    #[getter]
    fn guard_counts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        guard_counts(py, self.bank.as_ref())
    }

    fn __repr__(&self) -> String {
        format!(
            "Joints({}, controller={:?}, mfs_e={}, mfs_de={})",
            self.bank.len(),
            self.controller(),
            self.mfs.0,
            self.mfs.1
        )
    }
}

impl PyJoints {
    fn each_mut(&mut self, mut f: impl FnMut(&mut dyn Joint)) -> PyResult<()> {
        for k in 0..self.bank.len() {
            self.bank.with_joint_mut(k, &mut |j| {
                f(j);
                Ok(())
            })?;
        }
        Ok(())
    }
}

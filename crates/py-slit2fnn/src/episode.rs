//! `slit2fnn._native.Episode`: a run advanced one action at a time, the
//! native half of the Gymnasium environment (`slit2fnn.envs`). Same plant,
//! reference, noise and metrics as `simulate`, through delta-dyn's
//! `Stepper`.

use crate::convert::{from_json, value_error};
use delta_dyn::control::{ControlOutput, Controller, ControllerKind, ControllerSpec};
use delta_dyn::sim::{NullSink, RunSpec, Stepper};
use delta_dyn::{Error, Vector3};
use numpy::ndarray::Array1;
use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::borrow::Cow;

/// What `Episode.step` returns: observation, reward, ended early, why.
type StepResult<'py> = (Bound<'py, PyArray1<f64>>, f64, bool, Option<String>);

/// The length of an observation: q, q̇ (measured), q_ref, q̇_ref, e, ė (3
/// each) and the payload.
pub(crate) const OBSERVATION: usize = 19;

/// One episode of a run: `observation()`, then `apply(action)` until
/// `done`; `report()` at the end. With `residual`, the action (N·m) is
/// added to that built-in controller's torque.
#[pyclass(name = "Episode", module = "slit2fnn._native", unsendable)]
pub(crate) struct PyEpisode {
    step: Stepper<'static>,
    residual: Option<Box<dyn Controller>>,
    /// Why the episode ended early (the robot left its workspace or the
    /// state stopped being finite).
    ended: Option<String>,
    last_tau: Vector3<f64>,
}

fn v3(v: &[f64]) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

#[pymethods]
impl PyEpisode {
    /// An episode of the run described by `spec` (a dict, as
    /// `run_spec` returns), with the built-in controller `residual` (a
    /// name: its settings are the description's when it is that
    /// controller, the defaults otherwise) under the actions, or none.
    #[new]
    #[pyo3(signature = (spec, residual = None))]
    fn new(spec: &Bound<'_, PyAny>, residual: Option<String>) -> PyResult<Self> {
        let spec: RunSpec =
            crate::convert::deserialize(Some("spec"), crate::convert::to_json(spec)?)
                .map_err(value_error)?;
        let residual = match residual {
            None => None,
            Some(name) => {
                let kind: ControllerKind = name.parse().map_err(value_error)?;
                let c: ControllerSpec =
                    delta_run::overrides::controller_for(kind, &spec.controller, None);
                Some(c.build(&spec.robot).map_err(value_error)?)
            }
        };
        let run = spec.validate().map_err(value_error)?;
        Ok(Self {
            step: Stepper::new(Cow::Owned(run)).map_err(value_error)?,
            residual,
            ended: None,
            last_tau: Vector3::zeros(),
        })
    }

    /// The observation now (float64, 19 values): measured q (rad) and q̇
    /// (rad/s), q_ref, q̇_ref, e = q_ref − q, ė = q̇_ref − q̇, payload (kg).
    fn observation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let i = self.step.input();
        let r = i.reference;
        let mut o = Vec::with_capacity(OBSERVATION);
        for v in [i.q, i.qd, r.q, r.qd, i.e(), i.de()] {
            o.extend_from_slice(v.as_slice());
        }
        o.push(self.step.payload_kg());
        Array1::from_vec(o).into_pyarray(py)
    }

    /// Applies `action` (3 torques, N·m, added to the residual controller's
    /// when there is one) for one control period. Returns whether the
    /// episode ended early (the robot left its workspace, or its state
    /// stopped being finite) and why; the step that ends it is not applied.
    fn apply(&mut self, action: Vec<f64>) -> PyResult<(bool, Option<String>)> {
        if action.len() != 3 || action.iter().any(|a| !a.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "action at step {} (t = {:.3} s): {action:?} is not 3 finite torques in N·m",
                self.step.step_index(),
                self.step.t()
            )));
        }
        if let Some(why) = &self.ended {
            return Ok((true, Some(why.clone())));
        }
        if self.step.done() {
            return Err(PyValueError::new_err(
                "the episode is over (truncated at its end): reset it",
            ));
        }
        let a = v3(&action);
        let mut out = match self.residual.as_mut() {
            Some(c) => c.control(&self.step.input()).map_err(value_error)?,
            None => ControlOutput::default(),
        };
        let learning = self.residual.as_ref().and_then(|c| c.learning());
        out.tau += a;
        out.tau_nn -= a; // the action is the learned part: τ = τ_PD − τ_NN
        self.last_tau = out.tau;
        let left = match self.step.apply(&out, 0, learning, &mut NullSink) {
            Ok(()) => self
                .step
                .run()
                .robot()
                .check_limits(&self.step.state().q)
                .err()
                .map(|e| e.to_string()),
            Err(
                e @ (Error::Diverged { .. }
                | Error::NoAssembly { .. }
                | Error::Unreachable { .. }
                | Error::Singular { .. }
                | Error::OutOfLimit { .. }),
            ) => Some(e.to_string()),
            Err(e) => return Err(value_error(e)),
        };
        self.ended = left.clone();
        Ok((left.is_some(), left))
    }

    /// One environment step in one call: clips `action` to ±`limit` N·m,
    /// applies it, and returns the new observation, the reward
    /// `−|e|² − weight |u|²`, whether the episode ended early, and why. `e`
    /// (rad) is the measured error, or with `true_error` the true one (the
    /// plant's state, without the sensor noise); `u` (N·m) is the applied
    /// torque, or with `penalize_action` the action alone (the residual's
    /// own torque is then free).
    #[pyo3(signature = (action, limit, weight, penalize_action = false, true_error = false))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: Vec<f64>,
        limit: f64,
        weight: f64,
        penalize_action: bool,
        true_error: bool,
    ) -> PyResult<StepResult<'py>> {
        let clipped: Vec<f64> = action
            .iter()
            .map(|a| {
                if a.is_nan() {
                    *a
                } else {
                    a.clamp(-limit, limit)
                }
            })
            .collect();
        let (ended, why) = self.apply(clipped.clone())?;
        let obs = self.observation(py);
        let i = self.step.input();
        let e = if true_error {
            i.reference.q - self.step.state().q
        } else {
            i.e()
        };
        let u = if penalize_action && clipped.len() == 3 {
            v3(&clipped)
        } else {
            self.last_tau
        };
        let reward = -e.norm_squared() - weight * u.norm_squared();
        Ok((obs, reward, ended, why))
    }

    /// Whether every control step of the run has been applied (the
    /// episode is truncated there).
    #[getter]
    fn done(&self) -> bool {
        self.step.done()
    }

    /// The time of the next step, s.
    #[getter]
    fn t(&self) -> f64 {
        self.step.t()
    }

    /// The torque applied at the last step (action plus residual), N·m.
    #[getter]
    fn last_tau(&self) -> (f64, f64, f64) {
        (self.last_tau.x, self.last_tau.y, self.last_tau.z)
    }

    /// The true joint state (not the measured one): (q, q̇), rad and rad/s.
    #[getter]
    fn state(&self) -> ([f64; 3], [f64; 3]) {
        let s = self.step.state();
        (s.q.into(), s.qd.into())
    }

    /// The report of the steps applied so far (the `simulate` fields).
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let name = match &self.residual {
            Some(c) => format!("{}+policy", c.name()),
            None => "policy".into(),
        };
        let r = self
            .step
            .report(name, self.residual.as_ref().and_then(|c| c.learning()));
        from_json(py, &serde_json::to_value(&r).map_err(value_error)?)
    }
}

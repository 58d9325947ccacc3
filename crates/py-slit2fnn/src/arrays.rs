//! A run's samples as numpy arrays over time, for `simulate`'s result.

use crate::convert::value_error;
use delta_dyn::control::JointLearning;
use delta_dyn::sim::Sample;
use numpy::IntoPyArray;
use numpy::ndarray::{Array1, Array2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Sets the arrays of `samples` in `d`: `t` (N,), `q`, `q_ref`, `qd`,
/// `qd_ref`, `x`, `x_ref`, `tau`, `tau_pd`, `tau_nn` (N, 3), `payload`
/// (N,), and the learning state's `learning_*` (N, 3; NaN while no network
/// runs).
pub(crate) fn arrays<'py>(
    py: Python<'py>,
    d: &Bound<'py, PyDict>,
    samples: &[Sample],
) -> PyResult<()> {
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
    let learn = |f: &dyn Fn(&JointLearning) -> f64| {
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

//! A run's samples as numpy arrays over time, for `simulate`'s result:
//! the run writes each sample's values straight into the arrays' columns
//! (reserved for the whole run), which then become numpy arrays without a
//! copy.

use crate::convert::value_error;
use delta_dyn::Error;
use delta_dyn::sim::{Sample, Sink};
use numpy::IntoPyArray;
use numpy::ndarray::{Array1, Array2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The arrays of three values a step, in the order `record` fills them:
/// the sample's vectors.
const VECTORS: [&str; 9] = [
    "q", "q_ref", "qd", "qd_ref", "x", "x_ref", "tau", "tau_pd", "tau_nn",
];

/// The learning state's arrays, a value a joint (NaN while no network
/// runs): `q`, the largest `c` of the error's MFs, the smallest and the
/// largest consequent, the guards' total.
const LEARNING: [&str; 5] = [
    "learning_q",
    "learning_c_e_max",
    "learning_f_min",
    "learning_f_max",
    "learning_guards",
];

/// A sink that keeps the values `simulate` returns, in columns.
pub(crate) struct Columns {
    t: Vec<f64>,
    payload: Vec<f64>,
    vectors: [Vec<f64>; 9],
    learning: [Vec<f64>; 5],
}

impl Columns {
    /// Columns for a run of `steps` control steps.
    pub(crate) fn with_capacity(steps: usize) -> Self {
        Self {
            t: Vec::with_capacity(steps),
            payload: Vec::with_capacity(steps),
            vectors: std::array::from_fn(|_| Vec::with_capacity(3 * steps)),
            learning: std::array::from_fn(|_| Vec::with_capacity(3 * steps)),
        }
    }

    /// Sets the arrays in `d`: `t` (N,), `q`, `q_ref`, `qd`, `qd_ref`, `x`,
    /// `x_ref`, `tau`, `tau_pd`, `tau_nn` (N, 3), `payload` (N,), and the
    /// learning state's `learning_*` (N, 3; NaN while no network runs).
    pub(crate) fn into_arrays<'py>(self, py: Python<'py>, d: &Bound<'py, PyDict>) -> PyResult<()> {
        let n = self.t.len();
        d.set_item("t", Array1::from_vec(self.t).into_pyarray(py))?;
        let named = VECTORS.into_iter().zip(self.vectors);
        let learned = LEARNING.into_iter().zip(self.learning);
        for (key, flat) in named.chain(learned) {
            let a = Array2::from_shape_vec((n, 3), flat).map_err(value_error)?;
            d.set_item(key, a.into_pyarray(py))?;
        }
        d.set_item("payload", Array1::from_vec(self.payload).into_pyarray(py))?;
        Ok(())
    }
}

impl Sink for Columns {
    // Written out, not looped over `VECTORS` and `LEARNING`: the run calls
    // it every step, and the tables' functions would be calls through
    // pointers.
    fn record(&mut self, s: &Sample) -> Result<(), Error> {
        self.t.push(s.t);
        self.payload.push(s.payload_kg);
        let [q, q_ref, qd, qd_ref, x, x_ref, tau, tau_pd, tau_nn] = &mut self.vectors;
        for (col, v) in [
            (q, &s.q),
            (q_ref, &s.q_ref),
            (qd, &s.qd),
            (qd_ref, &s.qd_ref),
            (x, &s.x),
            (x_ref, &s.x_ref),
            (tau, &s.tau),
            (tau_pd, &s.tau_pd),
            (tau_nn, &s.tau_nn),
        ] {
            col.extend_from_slice(v.as_slice());
        }
        let [q, c_e, f_min, f_max, guards] = &mut self.learning;
        match &s.learning {
            Some(l) => {
                for j in l {
                    q.push(j.q);
                    c_e.push(j.c_e[1]);
                    f_min.push(j.f[0]);
                    f_max.push(j.f[1]);
                    guards.push(j.guards.total() as f64);
                }
            }
            None => {
                for col in [q, c_e, f_min, f_max, guards] {
                    col.extend_from_slice(&[f64::NAN; 3]);
                }
            }
        }
        Ok(())
    }
}

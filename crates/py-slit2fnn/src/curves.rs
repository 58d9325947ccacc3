//! `slit2fnn.membership_curves`: a network's membership functions as
//! curves, computed with the controller crate's own formulas.

use crate::convert::{deserialize, number, numbers, text, to_json, value_error};
use crate::joint::{PySlit2fnn, PyT1fnn};
use numpy::IntoPyArray;
use numpy::ndarray::{Array1, Array2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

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

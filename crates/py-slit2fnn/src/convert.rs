//! Conversions between Python objects, JSON values and the crates' types,
//! and the mapping of errors to Python exceptions.

use numpy::{AllowTypeChange, PyArrayLikeDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::Value;

/// A crate error as `ValueError` (the messages name the input and range).
pub(crate) fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A crate's type from the JSON of a Python value; the error names the
/// field where it failed, under `key` when given: "`spec.duration_s`:
/// invalid type: string \"a\", expected f64" (serde alone says where
/// only for text it parsed itself).
pub(crate) fn deserialize<T: serde::de::DeserializeOwned>(
    key: Option<&str>,
    v: Value,
) -> Result<T, String> {
    delta_dyn::input::deserialize_at(key.unwrap_or_default(), v)
        .map_err(|(at, e)| delta_dyn::input::at_field(&at, &e.to_string()))
}

/// A Python value (number, bool, string, list/tuple, dict, None, numpy
/// array) as JSON, for serde.
pub(crate) fn to_json(obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(Value::Bool(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        if let Ok(v) = obj.extract::<i64>() {
            return Ok(Value::from(v));
        }
        if let Ok(v) = obj.extract::<u64>() {
            return Ok(Value::from(v));
        }
        // Past 64 bits, the number a float holds, as JSON would read it.
        return obj
            .extract::<f64>()
            .ok()
            .and_then(serde_json::Number::from_f64)
            .map(Value::Number)
            .ok_or_else(|| {
                let what = shown(obj).unwrap_or_else(|| {
                    let bits = obj.call_method0("bit_length").map(|b| b.to_string());
                    format!("an int of {} bits", bits.unwrap_or_default())
                });
                PyValueError::new_err(format!("{what} is not {}", f64::holds()))
            });
    }
    if obj.is_instance_of::<PyFloat>() {
        let v: f64 = obj.extract()?;
        return serde_json::Number::from_f64(v)
            .map(Value::Number)
            .ok_or_else(|| PyValueError::new_err(format!("{v} is not a finite number")));
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(Value::String(obj.extract()?));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        return dict_to_json(d);
    }
    // numpy arrays and scalars (np.float32(2), np.int64(3)): their Python
    // value, a list or a number.
    if obj.hasattr("tolist")? && !obj.is_instance_of::<PyList>() {
        return to_json(&obj.call_method0("tolist")?);
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut out = Vec::new();
        for item in obj.try_iter()? {
            out.push(to_json(&item?)?);
        }
        return Ok(Value::Array(out));
    }
    if let Ok(v) = obj.extract::<f64>() {
        return serde_json::Number::from_f64(v)
            .map(Value::Number)
            .ok_or_else(|| PyValueError::new_err(format!("{v} is not a finite number")));
    }
    Err(PyTypeError::new_err(format!(
        "cannot use a {} here",
        obj.get_type().name()?
    )))
}

/// The values a keyword's number type holds, for the messages of
/// a number it cannot hold ([`number`], [`to_json`]).
pub(crate) trait Holds {
    /// The values, in words ("an int in 0..=4294967295").
    fn holds() -> String;
}

impl Holds for f64 {
    fn holds() -> String {
        format!("a number within ±{:e}", f64::MAX)
    }
}

/// The counts' types: every int from 0 to the type's largest.
macro_rules! holds_count {
    ($($t:ty),*) => {$(
        impl Holds for $t {
            fn holds() -> String {
                format!("an int in 0..={}", <$t>::MAX)
            }
        }
    )*};
}

holds_count!(u32, u64, usize);

/// A value's text as the user gave it, for a message, when it is short
/// enough to read (an int's can be thousands of digits).
pub(crate) fn shown(v: &Bound<'_, PyAny>) -> Option<String> {
    v.str()
        .ok()
        .map(|t| t.to_string())
        .filter(|t| !t.is_empty() && t.chars().count() <= 32)
}

/// A dict (string keys) as a JSON object.
pub(crate) fn dict_to_json(d: &Bound<'_, PyDict>) -> PyResult<Value> {
    let mut m = serde_json::Map::new();
    for (k, v) in d.iter() {
        let key: String = k
            .extract()
            .map_err(|_| PyTypeError::new_err("keys must be strings"))?;
        let value = to_json(&v).map_err(|e| {
            // Name the key: `beta`: nan is not a finite number.
            let py = d.py();
            let msg = e.value(py).to_string();
            if e.is_instance_of::<PyValueError>(py) {
                PyValueError::new_err(format!("`{key}`: {msg}"))
            } else if e.is_instance_of::<PyTypeError>(py) {
                PyTypeError::new_err(format!("`{key}`: {msg}"))
            } else {
                e
            }
        })?;
        m.insert(key, value);
    }
    Ok(Value::Object(m))
}

/// A JSON value as a Python object.
pub(crate) fn from_json<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) if n.is_i64() => i.into_pyobject(py)?.into_any(),
            (_, Some(f)) => f.into_pyobject(py)?.into_any(),
            _ => py.None().into_bound(py),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(a) => {
            let items: Vec<Bound<'py, PyAny>> = a
                .iter()
                .map(|x| from_json(py, x))
                .collect::<PyResult<_>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, from_json(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// Points of an array of shape `(3,)` or `(N, 3)`, and whether it was a
/// batch. Any numeric dtype converts to float64; other shapes are a
/// `TypeError` naming `name`.
pub(crate) fn points(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<(Vec<[f64; 3]>, bool)> {
    let a: PyArrayLikeDyn<'_, f64, AllowTypeChange> = obj.extract().map_err(|e| {
        PyTypeError::new_err(format!(
            "`{name}` must be a numeric array of shape (3,) or (N, 3): {e}"
        ))
    })?;
    let shape = a.shape().to_vec();
    let v = a.as_array();
    match shape.as_slice() {
        [3] => Ok((vec![[v[[0]], v[[1]], v[[2]]]], false)),
        [_, 3] => Ok((
            (0..shape[0])
                .map(|i| [v[[i, 0]], v[[i, 1]], v[[i, 2]]])
                .collect(),
            true,
        )),
        _ => Err(PyTypeError::new_err(format!(
            "`{name}` must have shape (3,) or (N, 3), got {shape:?}"
        ))),
    }
}

/// Several same-shaped point arrays.
pub(crate) fn same_points(
    args: &[(&str, &Bound<'_, PyAny>)],
) -> PyResult<(Vec<Vec<[f64; 3]>>, bool)> {
    let mut out = Vec::new();
    let mut batched = None;
    for (name, a) in args {
        let (p, b) = points(name, a)?;
        if let Some((n, bb)) = batched {
            if n != p.len() || bb != b {
                return Err(PyTypeError::new_err(format!(
                    "`{name}` must have the same shape as `{}`",
                    args[0].0
                )));
            }
        }
        batched = Some((p.len(), b));
        out.push(p);
    }
    Ok((out, batched.is_some_and(|b| b.1)))
}

/// A value of the description's JSON form (a dict, or a string for the
/// enums), through serde; the error names the field under `key`.
pub(crate) fn from_py<T: serde::de::DeserializeOwned>(
    key: &str,
    v: &Bound<'_, PyAny>,
) -> PyResult<T> {
    deserialize(Some(key), to_json(v)?).map_err(value_error)
}

/// A keyword's list of numbers (a list, tuple or 1-D array).
pub(crate) fn numbers(key: &str, v: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    v.extract().map_err(|_| {
        PyTypeError::new_err(format!("`{key}` must be a list or 1-D array of numbers"))
    })
}

/// A keyword's text: a `TypeError` naming the keyword for what is not a str.
pub(crate) fn text(key: &str, v: &Bound<'_, PyAny>) -> PyResult<String> {
    v.extract()
        .map_err(|_| PyTypeError::new_err(format!("`{key}` must be a str")))
}

/// A keyword's path: a str or an `os.PathLike`.
pub(crate) fn path(key: &str, v: &Bound<'_, PyAny>) -> PyResult<std::path::PathBuf> {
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

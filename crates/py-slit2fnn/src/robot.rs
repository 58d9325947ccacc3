//! `slit2fnn.DeltaRobot`: the robot model of `delta-dyn`.

use crate::convert::{dict_to_json, from_json, points, same_points, value_error};
use delta_dyn::model::{Delta, DeltaParams};
use delta_dyn::{Matrix3, Vector3};
use numpy::IntoPyArray;
use numpy::ndarray::{Array1, Array2, Array3};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A Delta robot. Keyword arguments are the TOML keys of `delta-dyn`'s
/// `DeltaParams` (SI units: `base_radius_m`, `arm_length_m`, `arm_mass_kg`,
/// `shoulder_angles_deg`, ...); missing ones take the Rust defaults.
#[pyclass(name = "DeltaRobot", module = "slit2fnn._native", frozen)]
pub(crate) struct PyDeltaRobot {
    pub(crate) robot: Delta,
}

fn vec_out<'py>(py: Python<'py>, v: Vec<Vector3<f64>>, batched: bool) -> Bound<'py, PyAny> {
    if batched {
        let flat: Vec<f64> = v.iter().flat_map(|x| [x.x, x.y, x.z]).collect();
        Array2::from_shape_vec((v.len(), 3), flat).map_or_else(
            |_| py.None().into_bound(py),
            |a| a.into_pyarray(py).into_any(),
        )
    } else {
        Array1::from_vec(vec![v[0].x, v[0].y, v[0].z])
            .into_pyarray(py)
            .into_any()
    }
}

fn mat_out<'py>(py: Python<'py>, m: Vec<Matrix3<f64>>, batched: bool) -> Bound<'py, PyAny> {
    let row_major = |a: &Matrix3<f64>| {
        (0..3)
            .flat_map(move |r| (0..3).map(move |c| a[(r, c)]))
            .collect::<Vec<f64>>()
    };
    if batched {
        let flat: Vec<f64> = m.iter().flat_map(row_major).collect();
        Array3::from_shape_vec((m.len(), 3, 3), flat).map_or_else(
            |_| py.None().into_bound(py),
            |a| a.into_pyarray(py).into_any(),
        )
    } else {
        Array2::from_shape_vec((3, 3), row_major(&m[0])).map_or_else(
            |_| py.None().into_bound(py),
            |a| a.into_pyarray(py).into_any(),
        )
    }
}

/// Applies `f` to every point of a `(3,)` or `(N, 3)` array, with the GIL
/// released while it computes.
fn map_points<T: Send>(
    py: Python<'_>,
    name: &str,
    obj: &Bound<'_, PyAny>,
    f: impl Fn(&Vector3<f64>) -> Result<T, delta_dyn::Error> + Send + Sync,
) -> PyResult<(Vec<T>, bool)> {
    let (pts, b) = points(name, obj)?;
    let out = py
        .detach(|| {
            pts.iter()
                .map(|x| f(&Vector3::from(*x)))
                .collect::<Result<Vec<_>, _>>()
        })
        .map_err(value_error)?;
    Ok((out, b))
}

/// Applies `f` to three same-shaped point arrays, row by row.
fn triples<'py>(
    py: Python<'py>,
    args: [(&str, &Bound<'py, PyAny>); 3],
    f: impl Fn(&Vector3<f64>, &Vector3<f64>, &Vector3<f64>) -> Result<Vector3<f64>, delta_dyn::Error>,
) -> PyResult<Bound<'py, PyAny>> {
    let (v, b) = same_points(&args)?;
    let out = (0..v[0].len())
        .map(|i| {
            f(
                &Vector3::from(v[0][i]),
                &Vector3::from(v[1][i]),
                &Vector3::from(v[2][i]),
            )
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(value_error)?;
    // Finite inputs can still overflow (1e308 squared): an error, never a
    // NaN handed back.
    if let Some(i) = out.iter().position(|r| !r.iter().all(|x| x.is_finite())) {
        return Err(value_error(format!(
            "the result at row {i} is not finite: the inputs ({}, {}, {}) are too large for this model",
            args[0].0, args[1].0, args[2].0
        )));
    }
    Ok(vec_out(py, out, b))
}

fn payload_ok(payload: f64) -> PyResult<()> {
    delta_dyn::model::check_payload("payload", payload).map_err(value_error)
}

impl PyDeltaRobot {
    /// Parameters from keyword arguments, or from the dict of keyword
    /// `key` (its errors then name it: `robot.arm_length_m`).
    pub(crate) fn params_from(
        key: Option<&str>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<DeltaParams> {
        match kwargs {
            None => Ok(DeltaParams::default()),
            Some(d) => crate::convert::deserialize(key, dict_to_json(d)?).map_err(|e| {
                value_error(match key {
                    Some(_) => e,
                    None => format!("DeltaRobot: {e}"),
                })
            }),
        }
    }
}

#[pymethods]
impl PyDeltaRobot {
    #[new]
    #[pyo3(signature = (**params))]
    fn new(params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let p = Self::params_from(None, params)?;
        Ok(Self {
            robot: Delta::new(p).map_err(value_error)?,
        })
    }

    /// A robot from a TOML file of `DeltaParams` keys.
    #[staticmethod]
    fn from_toml(path: std::path::PathBuf) -> PyResult<Self> {
        let p = DeltaParams::from_toml_file(&path).map_err(value_error)?;
        Ok(Self {
            robot: Delta::new(p).map_err(value_error)?,
        })
    }

    /// The parameters as a dict of the TOML keys.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = serde_json::to_value(self.robot.params()).map_err(value_error)?;
        from_json(py, &v)
    }

    /// The parameters as TOML text.
    fn to_toml(&self) -> String {
        self.robot.params().to_toml()
    }

    /// Joint angles (rad) reaching tool-centre points `p` (m): shape (3,) or
    /// (N, 3). Raises ValueError for an unreachable point.
    fn inverse_kinematics<'py>(
        &self,
        py: Python<'py>,
        p: Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (out, b) = map_points(py, "p", &p, |x| self.robot.inverse_kinematics(x))?;
        Ok(vec_out(py, out, b))
    }

    /// Tool-centre points (m) at joint angles `q` (rad): (3,) or (N, 3).
    fn forward_kinematics<'py>(
        &self,
        py: Python<'py>,
        q: Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (out, b) = map_points(py, "q", &q, |x| self.robot.forward_kinematics(x))?;
        Ok(vec_out(py, out, b))
    }

    /// The Jacobian `J` (m/rad, Ẋ = J q̇): (3, 3), or (N, 3, 3) for a batch.
    fn jacobian<'py>(&self, py: Python<'py>, q: Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (out, b) = map_points(py, "q", &q, |x| self.robot.jacobian(x))?;
        Ok(mat_out(py, out, b))
    }

    /// The mass matrix `A(q)` (kg·m²) with `payload` kg on the platform.
    #[pyo3(signature = (q, payload = 0.0))]
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: Bound<'py, PyAny>,
        payload: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        payload_ok(payload)?;
        let (out, b) = map_points(py, "q", &q, |x| self.robot.mass_matrix(x, payload))?;
        Ok(mat_out(py, out, b))
    }

    /// The torque (N·m) that holds the robot at rest at `q`.
    #[pyo3(signature = (q, payload = 0.0))]
    fn gravity_torque<'py>(
        &self,
        py: Python<'py>,
        q: Bound<'py, PyAny>,
        payload: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        payload_ok(payload)?;
        let (out, b) = map_points(py, "q", &q, |x| self.robot.gravity_torque(x, payload))?;
        Ok(vec_out(py, out, b))
    }

    /// Torques τ (N·m) for angles q (rad), rates qd (rad/s), accelerations
    /// qdd (rad/s²), with friction and `payload` kg.
    #[pyo3(signature = (q, qd, qdd, payload = 0.0))]
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: Bound<'py, PyAny>,
        qd: Bound<'py, PyAny>,
        qdd: Bound<'py, PyAny>,
        payload: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        payload_ok(payload)?;
        let f = |a: &Vector3<f64>, b: &Vector3<f64>, c: &Vector3<f64>| {
            self.robot.inverse_dynamics(a, b, c, payload)
        };
        triples(py, [("q", &q), ("qd", &qd), ("qdd", &qdd)], f)
    }

    /// Accelerations q̈ (rad/s²) under torques tau (N·m) at (q, qd).
    #[pyo3(signature = (q, qd, tau, payload = 0.0))]
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: Bound<'py, PyAny>,
        qd: Bound<'py, PyAny>,
        tau: Bound<'py, PyAny>,
        payload: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        payload_ok(payload)?;
        let f = |a: &Vector3<f64>, b: &Vector3<f64>, c: &Vector3<f64>| {
            self.robot.forward_dynamics(a, b, c, payload)
        };
        triples(py, [("q", &q), ("qd", &qd), ("tau", &tau)], f)
    }

    /// The robot with `payload` kg on the platform as a MuJoCo model (MJCF
    /// text): arms on hinges, the platform on three slides, the forearms as
    /// tendons held at their length by equality constraints, motors on the
    /// shoulders. Load it with ``mujoco.MjModel.from_xml_string``; the
    /// keyframe ``home`` is the paper's home.
    #[pyo3(signature = (payload = 0.0))]
    fn to_mjcf(&self, payload: f64) -> PyResult<String> {
        payload_ok(payload)?;
        self.robot.to_mjcf(payload).map_err(value_error)
    }

    fn __repr__(&self) -> String {
        let p = self.robot.params();
        format!(
            "DeltaRobot(base_radius_m={}, arm_length_m={}, forearm_length_m={}, ...)",
            p.base_radius_m, p.arm_length_m, p.forearm_length_m
        )
    }
}

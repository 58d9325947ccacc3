//! `slit2fnn.simulate` and the presets: closed-loop runs of `delta-dyn`,
//! returned as numpy arrays plus the CLI summary's metrics.

use crate::convert::{dict_to_json, from_json, value_error};
use crate::robot::PyDeltaRobot;
use delta_dyn::{
    ControllerConfig, ControllerKind, Noise, Recorder, RunSettings, Sample, Sink, Tee,
};
use delta_log::McapSink;
use numpy::IntoPyArray;
use numpy::ndarray::{Array1, Array2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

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
    let learn = |f: &dyn Fn(&delta_dyn::JointLearning) -> f64| {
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

fn run<'py>(
    py: Python<'py>,
    s: RunSettings,
    mcap: Option<std::path::PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let sc = s.scenario().map_err(value_error)?;
    sc.validate().map_err(value_error)?;
    let mut log = match &mcap {
        Some(p) => {
            let meta = delta_log::run_metadata(
                &s,
                &sc,
                concat!("slit2fnn ", env!("CARGO_PKG_VERSION"), " (Python)"),
            );
            Some(McapSink::create(p, sc.robot.clone(), s.dt_s, None, meta).map_err(value_error)?)
        }
        None => None,
    };
    let mut rec = Recorder::new();
    // The GIL is released while the simulation runs.
    let result = py.detach(|| {
        let mut sinks: Vec<&mut (dyn Sink + Send)> = vec![&mut rec];
        if let Some(l) = log.as_mut() {
            sinks.push(l);
        }
        s.run(&mut Tee(sinks))
    });
    let report = match result {
        Ok(r) => r,
        Err(e) => {
            if let Some(l) = log {
                l.abandon();
            }
            return Err(value_error(e));
        }
    };
    if let Some(l) = log {
        l.finish().map_err(value_error)?;
    }
    let d = from_json(py, &serde_json::to_value(&report).map_err(value_error)?)?
        .cast_into::<PyDict>()?;
    arrays(py, &d, &rec.samples)?;
    Ok(d)
}

#[allow(clippy::too_many_arguments)]
fn settings(
    trajectory: String,
    controller: &str,
    payload: f64,
    payload_at: f64,
    duration: f64,
    dt: f64,
    robot: Option<&Bound<'_, PyAny>>,
    controller_config: Option<&Bound<'_, PyDict>>,
    noise: Option<f64>,
    seed: Option<u64>,
    switch_at: Option<f64>,
) -> PyResult<RunSettings> {
    let robot = match robot {
        None => delta_dyn::DeltaParams::default(),
        Some(r) => match r.cast::<PyDeltaRobot>() {
            Ok(pr) => pr.get().robot.params().clone(),
            Err(_) => PyDeltaRobot::params_from(Some(r.cast::<PyDict>().map_err(|_| {
                pyo3::exceptions::PyTypeError::new_err(
                    "`robot` must be a DeltaRobot or a dict of its parameters",
                )
            })?))?,
        },
    };
    let controllers = match controller_config {
        None => ControllerConfig::default(),
        Some(d) => serde_json::from_value(dict_to_json(d)?)
            .map_err(|e| value_error(format!("controller_config: {e}")))?,
    };
    let noise = match noise {
        Some(s) if !(s >= 0.0) => {
            return Err(value_error(format!(
                "invalid parameter: `noise` = {s} is outside [0, inf) rad"
            )));
        }
        Some(s) => Some(Noise {
            q_std_rad: s,
            qd_std_rad_s: 10.0 * s,
            seed: seed.unwrap_or(1),
        }),
        None => None,
    };
    for (name, v) in [("payload", payload), ("payload_at", payload_at)] {
        if !(v >= 0.0 && v.is_finite()) {
            return Err(value_error(format!(
                "invalid parameter: `{name}` = {v} is outside [0, inf)"
            )));
        }
    }
    Ok(RunSettings {
        trajectory,
        controller: controller.parse::<ControllerKind>().map_err(value_error)?,
        payload_kg: payload,
        payload_at_s: payload_at,
        duration_s: duration,
        dt_s: dt,
        substeps: 1,
        noise,
        switch_at_s: switch_at,
        robot,
        controllers,
    })
}

/// Runs a closed-loop scenario and returns a dict: the CLI summary's fields
/// (`rmse_joint_rad`, `rmse_position_m`, `takeover_time_s`, `guard_counts`,
/// ...) and numpy arrays over time (`t` (N,), `q`, `q_ref`, `qd`, `qd_ref`,
/// `x`, `x_ref`, `tau`, `tau_pd`, `tau_nn` (N, 3), `payload` (N,),
/// `learning_q` (N, 3; NaN while no network runs), ...). Units: s, rad,
/// rad/s, m, N·m, kg. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (trajectory = "helix".to_string(), controller = "slit2fnn", payload = 2.0, payload_at = 4.0, duration = 8.0, dt = 1e-3, robot = None, controller_config = None, seed = None, mcap = None, noise = None, switch_at = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn simulate<'py>(
    py: Python<'py>,
    trajectory: String,
    controller: &str,
    payload: f64,
    payload_at: f64,
    duration: f64,
    dt: f64,
    robot: Option<&Bound<'py, PyAny>>,
    controller_config: Option<&Bound<'py, PyDict>>,
    seed: Option<u64>,
    mcap: Option<std::path::PathBuf>,
    noise: Option<f64>,
    switch_at: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = settings(
        trajectory,
        controller,
        payload,
        payload_at,
        duration,
        dt,
        robot,
        controller_config,
        noise,
        seed,
        switch_at,
    )?;
    run(py, s, mcap)
}

fn preset<'py>(
    py: Python<'py>,
    name: &str,
    controller: &str,
    mcap: Option<std::path::PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = RunSettings::preset(
        name,
        controller.parse::<ControllerKind>().map_err(value_error)?,
    )
    .map_err(value_error)?;
    run(py, s, mcap)
}

/// Sim 1 of the paper (NOTES.md §7): the circle, 8 s, from rest.
#[pyfunction]
#[pyo3(signature = (controller = "slit2fnn", mcap = None))]
pub(crate) fn sim1<'py>(
    py: Python<'py>,
    controller: &str,
    mcap: Option<std::path::PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    preset(py, "sim1", controller, mcap)
}

/// Sim 2: the circle, 16 s; PD alone until 8 s, then the controller.
#[pyfunction]
#[pyo3(signature = (controller = "slit2fnn", mcap = None))]
pub(crate) fn sim2<'py>(
    py: Python<'py>,
    controller: &str,
    mcap: Option<std::path::PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    preset(py, "sim2", controller, mcap)
}

/// Sim 3: the helix (Eq. 63), 8 s, 2 kg added at 4 s.
#[pyfunction]
#[pyo3(signature = (controller = "slit2fnn", mcap = None))]
pub(crate) fn sim3<'py>(
    py: Python<'py>,
    controller: &str,
    mcap: Option<std::path::PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    preset(py, "sim3", controller, mcap)
}

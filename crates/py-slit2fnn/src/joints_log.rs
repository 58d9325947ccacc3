//! `slit2fnn._native.JointsLog`: the MCAP log of a `slit2fnn.mujoco.track`
//! run (`delta_log::joints_log`), opened before the run and written from
//! its record after it.

use crate::convert::value_error;
use delta_log::joints_log::{
    FixedShapes, JointsLog, JointsLogOptions, JointsRecord, LogEvent, SceneFrames, Shape, ShapeKind,
};
use numpy::PyReadonlyArrayDyn;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// An array's values in row-major order, whatever its memory layout.
fn flat<T: numpy::Element + Copy>(a: &PyReadonlyArrayDyn<'_, T>) -> Vec<T> {
    a.as_array().iter().copied().collect()
}

/// An array of the record by name, its values in row-major order
/// (`dtype` names the element type for the message: float64, bool).
fn record_array<T: numpy::Element + Copy>(
    record: &Bound<'_, PyDict>,
    name: &str,
    dtype: &str,
) -> PyResult<Vec<T>> {
    let v = record
        .get_item(name)?
        .ok_or_else(|| value_error(format!("the record has no `{name}`")))?;
    let a: PyReadonlyArrayDyn<'_, T> = v
        .extract()
        .map_err(|_| value_error(format!("the record's `{name}` must be a {dtype} array")))?;
    Ok(flat(&a))
}

/// Shapes from (kind, size, rgba): kind `cube`, `sphere` or `cylinder`.
fn to_shapes(shapes: Vec<(String, [f64; 3], [f64; 4])>) -> PyResult<Vec<Shape>> {
    shapes
        .into_iter()
        .map(|(kind, size_m, rgba)| {
            let kind = match kind.as_str() {
                "cube" => ShapeKind::Cube,
                "sphere" => ShapeKind::Sphere,
                "cylinder" => ShapeKind::Cylinder,
                other => {
                    return Err(value_error(format!(
                        "shape kind `{other}`: cube, sphere or cylinder"
                    )));
                }
            };
            Ok(Shape { kind, size_m, rgba })
        })
        .collect()
}

/// A log opened at its path before the run (`path` checked against the
/// run's `inputs`, each a name and a path: a log over the model it runs is
/// refused); `write` writes it once.
#[pyclass(name = "JointsLog", module = "slit2fnn._native")]
pub struct PyJointsLog {
    log: Option<JointsLog>,
}

#[pymethods]
impl PyJointsLog {
    /// The 3-D scene's rate at most, Hz.
    #[classattr]
    const SCENE_RATE_HZ: f64 = delta_log::joints_log::SCENE_RATE_HZ;

    #[new]
    #[pyo3(signature = (path, joints, metadata, compression = None, inputs = Vec::new()))]
    fn new(
        path: PathBuf,
        joints: Vec<String>,
        metadata: BTreeMap<String, String>,
        compression: Option<String>,
        inputs: Vec<(String, PathBuf)>,
    ) -> PyResult<Self> {
        delta_files::check_outputs(&[("mcap", Some(path.as_path()))], &inputs)
            .map_err(value_error)?;
        let compression = match compression {
            Some(c) => c
                .parse()
                .map_err(|e: String| value_error(format!("`log_compression`: {e}")))?,
            None => Default::default(),
        };
        let options = JointsLogOptions {
            joints,
            metadata,
            compression,
        };
        let log = JointsLog::create(&path, options).map_err(value_error)?;
        Ok(Self { log: Some(log) })
    }

    /// Writes the log from `record` (the (steps, n) arrays `q`, `q_ref`,
    /// `qd`, `qd_ref`, `tau`, `tau_pd`, `tau_nn`, `ctrl`, `saturated` and
    /// the (steps,) `t`), the actuators' `gear`, the `scene` (the fixed
    /// shapes with their positions and orientations or None; the moving
    /// shapes as (kind, size, rgba), frame times, positions, orientations,
    /// and the reference's positions and orientations or None) and the `events`
    /// ((t, kind, description)); returns the messages per topic.
    #[pyo3(signature = (record, gear, scene = None, events = Vec::new()))]
    #[allow(clippy::type_complexity)]
    fn write(
        &mut self,
        py: Python<'_>,
        record: &Bound<'_, PyDict>,
        gear: Vec<f64>,
        scene: Option<(
            Option<(
                Vec<(String, [f64; 3], [f64; 4])>,
                PyReadonlyArrayDyn<'_, f64>,
                PyReadonlyArrayDyn<'_, f64>,
            )>,
            Vec<(String, [f64; 3], [f64; 4])>,
            PyReadonlyArrayDyn<'_, f64>,
            PyReadonlyArrayDyn<'_, f64>,
            PyReadonlyArrayDyn<'_, f64>,
            Option<(PyReadonlyArrayDyn<'_, f64>, PyReadonlyArrayDyn<'_, f64>)>,
        )>,
        events: Vec<(f64, String, String)>,
    ) -> PyResult<BTreeMap<&'static str, u64>> {
        let log = self
            .log
            .take()
            .ok_or_else(|| value_error("the log is already written"))?;
        let get = |name: &str| record_array::<f64>(record, name, "float64");
        let (t, q, q_ref, qd, qd_ref) = (
            get("t")?,
            get("q")?,
            get("q_ref")?,
            get("qd")?,
            get("qd_ref")?,
        );
        let (tau, tau_pd, tau_nn, ctrl) =
            (get("tau")?, get("tau_pd")?, get("tau_nn")?, get("ctrl")?);
        let saturated: Vec<bool> = record_array(record, "saturated", "bool")?;
        let scene = match scene {
            Some((fixed, shapes, ts, pos, ori, reference)) => {
                let fixed = match fixed {
                    Some((shapes, p, o)) => Some((to_shapes(shapes)?, flat(&p), flat(&o))),
                    None => None,
                };
                let reference = reference.map(|(p, o)| (flat(&p), flat(&o)));
                Some((
                    fixed,
                    to_shapes(shapes)?,
                    flat(&ts),
                    flat(&pos),
                    flat(&ori),
                    reference,
                ))
            }
            None => None,
        };
        let events: Vec<LogEvent> = events
            .into_iter()
            .map(|(t_s, kind, description)| LogEvent {
                t_s,
                kind,
                description,
            })
            .collect();
        py.detach(|| {
            let record = JointsRecord {
                t_s: &t,
                q: &q,
                q_ref: &q_ref,
                qd: &qd,
                qd_ref: &qd_ref,
                tau: &tau,
                tau_pd: &tau_pd,
                tau_nn: &tau_nn,
                ctrl: &ctrl,
                gear: &gear,
                saturated: &saturated,
            };
            let frames = scene
                .as_ref()
                .map(|(fixed, shapes, ts, pos, ori, reference)| SceneFrames {
                    fixed: fixed.as_ref().map(|(shapes, p, o)| FixedShapes {
                        shapes,
                        position_m: p,
                        orientation: o,
                    }),
                    shapes,
                    t_s: ts,
                    position_m: pos,
                    orientation: ori,
                    reference: reference
                        .as_ref()
                        .map(|(p, o)| (p.as_slice(), o.as_slice())),
                });
            log.write(&record, frames.as_ref(), &events)
        })
        .map_err(value_error)
    }
}

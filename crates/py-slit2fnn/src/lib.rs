//! Python bindings of the slit2fnn crates: the module `slit2fnn._native`,
//! re-exported by the `slit2fnn` package. Thin: every number comes from
//! `it2fnn`, `delta-dyn` and `delta-run`.

mod arrays;
mod convert;
mod curves;
mod episode;
mod joint;
mod joint_loop;
mod joints;
mod joints_log;
mod options;
mod robot;
mod sim;
mod sweep;
mod user;

use pyo3::prelude::*;

/// The native module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // NumPy's C API is loaded with the module. rust-numpy panics when its
    // first use is interrupted (a Ctrl-C pending while it imports NumPy
    // raised a PanicException from the first `simulate` of a process); here
    // an interrupted import is an ordinary KeyboardInterrupt from `import
    // slit2fnn`, and every later use finds the API loaded.
    m.py().import("numpy")?;
    let _ = numpy::PyArray1::<f64>::zeros(m.py(), 0, false);
    m.add_class::<robot::PyDeltaRobot>()?;
    m.add_class::<joint::PySlit2fnn>()?;
    m.add_class::<joint::PyT1fnn>()?;
    m.add_class::<joints::PyJoints>()?;
    m.add_class::<joint_loop::PyJointLoop>()?;
    m.add_class::<joints_log::PyJointsLog>()?;
    m.add_class::<episode::PyEpisode>()?;
    m.add_function(wrap_pyfunction!(sim::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sim::run_spec, m)?)?;
    m.add_function(wrap_pyfunction!(curves::membership_curves, m)?)?;
    m.add_function(wrap_pyfunction!(options::run_options, m)?)?;
    m.add_function(wrap_pyfunction!(options::option_from_text, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_plan, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_len, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_runs, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_specs, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::run_rows, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_row_fields, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_row_format, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // The names the Python half lists (compare's controllers, the presets),
    // from the crates' own lists.
    let controllers: Vec<&str> = delta_dyn::control::ControllerKind::ALL
        .iter()
        .map(|k| k.name())
        .collect();
    m.add(
        "CONTROLLERS",
        pyo3::types::PyTuple::new(m.py(), controllers)?,
    )?;
    let presets: Vec<&str> = delta_dyn::sim::Preset::ALL
        .iter()
        .map(|p| p.name())
        .collect();
    m.add("PRESETS", pyo3::types::PyTuple::new(m.py(), presets)?)?;
    Ok(())
}

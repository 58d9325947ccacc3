//! Python bindings of the slit2fnn crates: the module `slit2fnn._native`,
//! re-exported by the `slit2fnn` package. Thin: every number comes from
//! `it2fnn`, `delta-dyn` and `delta-run`.

mod convert;
mod joint;
mod robot;
mod sim;

use pyo3::prelude::*;

/// The native module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<robot::PyDeltaRobot>()?;
    m.add_class::<joint::PySlit2fnn>()?;
    m.add_class::<joint::PyT1fnn>()?;
    m.add_function(wrap_pyfunction!(sim::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sim::run_spec, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

//! The native part of the Python package `gaitgen` (`gaitgen._native`): models, inverse
//! dynamics on NumPy arrays, cycles and their gradients, measured trials, and forward
//! tracking. The package
//! re-exports everything from `gaitgen/__init__.py`; `gaitgen/_native.pyi` has the types.
//!
//! Every error is a `gaitgen.GaitgenError` (a `ValueError`) with the message the command line
//! gives, or a `TypeError` for an argument of the wrong type. Long calls release the GIL.

use pyo3::prelude::*;

mod arrays;
mod cycle;
mod measured;
mod model;
mod track;

pyo3::create_exception!(
    gaitgen,
    GaitgenError,
    pyo3::exceptions::PyValueError,
    "An input gaitgen refuses: a spec, cycle or trial file with a problem (its message says \
     where), or an array of the wrong shape or with a value that is not finite."
);

/// A `GaitgenError` with `message`.
pub(crate) fn error(message: impl std::fmt::Display) -> PyErr {
    GaitgenError::new_err(message.to_string())
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("GaitgenError", m.py().get_type::<GaitgenError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<model::Model>()?;
    m.add_class::<cycle::Cycle>()?;
    m.add_function(wrap_pyfunction!(cycle::fit_cycle, m)?)?;
    m.add_function(wrap_pyfunction!(measured::id, m)?)?;
    m.add_function(wrap_pyfunction!(track::track, m)?)?;
    Ok(())
}

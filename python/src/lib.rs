//! `affmetrics._affmetrics`: the compiled core of the `affmetrics` Python
//! package. Every number comes from the `affmetrics` crate (its public API
//! only); this crate reads NumPy arrays (in place when they are C-contiguous
//! `uint16`), releases the GIL while computing, and turns the library's JSON
//! documents and errors into Python objects and exceptions.

mod arrays;
mod convert;
mod evaluator;
mod functions;
mod logits;
mod options;
mod score;
mod sod;

use pyo3::prelude::*;

/// The compiled module; `affmetrics/__init__.py` wraps it.
#[pymodule]
fn _affmetrics(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("UMD", affmetrics::classes::UMD.to_vec())?;
    m.add("CHOC", affmetrics::classes::CHOC.to_vec())?;
    // The library's limits, so that the Python layer never re-types them.
    m.add("MAX_JOBS", affmetrics::evaluate::MAX_JOBS)?;
    m.add("MAX_RESAMPLES", affmetrics::stats::MAX_RESAMPLES)?;
    m.add("DEFAULT_MAX_PIXELS", affmetrics::io::DEFAULT_MAX_PIXELS)?;
    m.add_class::<evaluator::PyEvaluator>()?;
    m.add_class::<sod::PySodEvaluator>()?;
    m.add_function(wrap_pyfunction!(functions::confusion, m)?)?;
    m.add_function(wrap_pyfunction!(functions::weighted_fbeta, m)?)?;
    m.add_function(wrap_pyfunction!(functions::rescale_mask, m)?)?;
    m.add_function(wrap_pyfunction!(functions::occupancy, m)?)?;
    m.add_function(wrap_pyfunction!(score::score, m)?)?;
    m.add_function(wrap_pyfunction!(functions::read_mask, m)?)?;
    m.add_function(wrap_pyfunction!(functions::_panic_for_tests, m)?)?;
    Ok(())
}

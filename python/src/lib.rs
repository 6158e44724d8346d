//! The `evoi` Python module (`evoi._evoi`): models from numpy arrays, domain files and the
//! generators; every method of the registry; the query math; elicitation sessions; and
//! simulated-user studies, whole or in shards.
//!
//! Every long computation releases the GIL. Errors are `EvoiError` subclasses (see `error`).

mod arrays;
mod build;
mod domains;
mod error;
mod model;
mod query;
mod session;
mod study;

use evoi_methods::Method;
use pyo3::prelude::*;

#[pymodule]
fn _evoi(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("EvoiError", py.get_type::<error::EvoiError>())?;
    m.add("InvalidInputError", py.get_type::<error::InvalidInputError>())?;
    m.add("SolverError", py.get_type::<error::SolverError>())?;
    m.add("LimitError", py.get_type::<error::LimitError>())?;
    m.add("MAX_ARRAY_ELEMENTS", arrays::MAX_ARRAY_ELEMENTS)?;
    // The methods this build runs, and how to get the others.
    let names: Vec<String> = Method::LISTED.iter().filter(|m| m.is_built()).map(Method::name).collect();
    m.add("METHODS", names)?;
    let missing = pyo3::types::PyDict::new(py);
    for method in Method::LISTED.iter().filter(|m| !m.is_built()) {
        let why = method.check_built().err().map(|e| e.to_string()).unwrap_or_default();
        missing.set_item(method.name(), why)?;
    }
    m.add("UNAVAILABLE_METHODS", missing)?;
    m.add_class::<model::Model>()?;
    m.add_class::<query::QueryResult>()?;
    m.add_class::<query::Score>()?;
    m.add_class::<session::Session>()?;
    m.add_class::<study::Study>()?;
    m.add_function(wrap_pyfunction!(domains::load_domain, m)?)?;
    m.add_function(wrap_pyfunction!(domains::parse_domain, m)?)?;
    m.add_function(wrap_pyfunction!(domains::rock, m)?)?;
    m.add_function(wrap_pyfunction!(domains::driving, m)?)?;
    m.add_function(wrap_pyfunction!(query::posterior, m)?)?;
    m.add_function(wrap_pyfunction!(study::run_study, m)?)?;
    Ok(())
}

//! The one mapping from [`graspcore::GraspError`] to `graspidx.exceptions`.

use graspcore::GraspError;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

/// The `graspidx.exceptions` class name for each core error variant.
fn class_name(e: &GraspError) -> &'static str {
    match e {
        GraspError::InvalidProblem(_) => "InvalidProblemError",
        GraspError::InvalidTask(_) => "InvalidTaskError",
        GraspError::TooManyCandidates(_) => "TooManyCandidatesError",
        GraspError::ResultTooLarge(_) => "ResultTooLargeError",
        GraspError::InvalidArgument(_) => "InvalidArgumentError",
        GraspError::Interrupted => "GraspError",
        GraspError::Simulation(_) => "SimulationError",
    }
}

/// The message without the variant's prefix (the exception class already says it).
fn message(e: &GraspError) -> String {
    match e {
        GraspError::InvalidProblem(m)
        | GraspError::InvalidTask(m)
        | GraspError::TooManyCandidates(m)
        | GraspError::ResultTooLarge(m)
        | GraspError::InvalidArgument(m)
        | GraspError::Simulation(m) => m.clone(),
        GraspError::Interrupted => e.to_string(),
    }
}

/// Converts a core error into the matching `graspidx.exceptions` exception.
pub fn to_py(py: Python<'_>, e: GraspError) -> PyErr {
    let build = || -> PyResult<PyErr> {
        let module = py.import("graspidx.exceptions")?;
        let class = module.getattr(class_name(&e))?;
        let value = class.call1((message(&e),))?;
        Ok(PyErr::from_value(value))
    };
    build().unwrap_or_else(|import_err| {
        PyRuntimeError::new_err(format!(
            "{e} (and graspidx.exceptions failed: {import_err})"
        ))
    })
}

/// An `InvalidProblemError` / `InvalidArgumentError` raised by the binding's own checks.
pub fn problem(py: Python<'_>, msg: String) -> PyErr {
    to_py(py, GraspError::InvalidProblem(msg))
}

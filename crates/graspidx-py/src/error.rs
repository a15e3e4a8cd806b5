//! The one mapping from [`graspcore::GraspError`] to `graspidx.exceptions`.
//!
//! The classes are Python's (`graspidx.exceptions`, which has the hierarchy with `ValueError`
//! and `MemoryError` bases); each is bound here by type with PyO3's `import_exception!`,
//! imported and cached on first use, so an error is never looked up by name as it is raised.

use graspcore::GraspError;
use pyo3::prelude::*;

/// The `graspidx.exceptions` classes the core's errors become.
pub mod exc {
    pyo3::import_exception!(graspidx.exceptions, GraspError);
    pyo3::import_exception!(graspidx.exceptions, InvalidProblemError);
    pyo3::import_exception!(graspidx.exceptions, InvalidTaskError);
    pyo3::import_exception!(graspidx.exceptions, TooManyCandidatesError);
    pyo3::import_exception!(graspidx.exceptions, ResultTooLargeError);
    pyo3::import_exception!(graspidx.exceptions, InvalidArgumentError);
    pyo3::import_exception!(graspidx.exceptions, SimulationError);
    pyo3::import_exception!(graspidx.exceptions, ResourceLimitError);
}

/// Converts a core error into the matching `graspidx.exceptions` exception, the message
/// without the variant's prefix (the class already says it).
pub fn to_py(_py: Python<'_>, e: GraspError) -> PyErr {
    match e {
        GraspError::InvalidProblem(m) => exc::InvalidProblemError::new_err(m),
        GraspError::InvalidTask(m) => exc::InvalidTaskError::new_err(m),
        GraspError::TooManyCandidates(m) => exc::TooManyCandidatesError::new_err(m),
        GraspError::ResultTooLarge(m) => exc::ResultTooLargeError::new_err(m),
        GraspError::InvalidArgument(m) => exc::InvalidArgumentError::new_err(m),
        GraspError::Simulation(m) => exc::SimulationError::new_err(m),
        GraspError::ResourceLimit(m) => exc::ResourceLimitError::new_err(m),
        GraspError::Interrupted => exc::GraspError::new_err(e.to_string()),
    }
}

/// An `InvalidProblemError` raised by the binding's own checks.
pub fn problem(py: Python<'_>, msg: String) -> PyErr {
    to_py(py, GraspError::InvalidProblem(msg))
}

//! `_core.Problem`: a core problem validated once, which every entry point takes.

use crate::args::count_arg;
use crate::convert::{problem_of, RegionSpec};
use crate::error::to_py;
use graspcore::Problem;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyType};
use std::sync::Arc;

/// A validated grasp-planning problem: regions, per-finger sampling parameters, the
/// uncertainty convention and the contact model. `graspidx.Problem` builds one and hands it
/// to `plan`, `evaluate`, the measures and the range passes; it pickles by its arguments.
#[pyclass(frozen, module = "graspidx._core", name = "Problem")]
pub struct NativeProblem {
    pub(crate) problem: Arc<Problem>,
    pub(crate) dim: usize,
    regions: Vec<(String, Py<PyDict>)>,
    uncertainty: String,
    contact: String,
}

#[pymethods]
impl NativeProblem {
    /// Builds and checks the problem (`InvalidProblemError` / `TooManyCandidatesError` naming
    /// what is wrong).
    #[new]
    #[pyo3(signature = (dim, regions, samples, uncertainty="relative", contact="point_friction"))]
    fn new(
        py: Python<'_>,
        dim: &Bound<'_, PyAny>,
        regions: Vec<RegionSpec<'_>>,
        samples: Vec<Bound<'_, PyAny>>,
        uncertainty: &str,
        contact: &str,
    ) -> PyResult<Self> {
        let dim = count_arg(py, dim, "dim")?;
        let samples = samples
            .iter()
            .enumerate()
            .map(|(i, n)| count_arg(py, n, &format!("samples[{i}]")))
            .collect::<PyResult<Vec<usize>>>()?;
        let problem = problem_of(py, dim, &regions, samples, uncertainty, contact)?;
        Ok(NativeProblem {
            problem: Arc::new(problem),
            dim,
            regions: regions
                .iter()
                .map(|(k, d)| Ok((k.clone(), d.copy()?.unbind())))
                .collect::<PyResult<_>>()?,
            uncertainty: uncertainty.to_owned(),
            contact: contact.to_owned(),
        })
    }

    /// 2 (planar) or 3 (spatial).
    #[getter]
    fn dim(&self) -> usize {
        self.dim
    }

    /// Number of fingers.
    #[getter]
    fn fingers(&self) -> usize {
        self.problem.fingers()
    }

    /// The sampling parameter of each finger, as given.
    #[getter]
    fn samples(&self) -> Vec<usize> {
        self.problem.samples().to_vec()
    }

    /// The samples each finger's region takes from its parameter.
    #[getter]
    fn sample_counts(&self) -> Vec<usize> {
        self.problem.sample_counts()
    }

    /// Number of candidate grasps (the product of the sample counts).
    #[getter]
    fn count(&self, py: Python<'_>) -> PyResult<u64> {
        self.problem.candidate_count().map_err(|e| to_py(py, e))
    }

    /// The uncertainty convention, `"relative"` or `"absolute"`.
    #[getter]
    fn uncertainty(&self) -> &str {
        &self.uncertainty
    }

    /// The contact model's name.
    #[getter]
    fn contact(&self) -> &str {
        self.problem.contact().name()
    }

    /// Pickles by the constructor's arguments (Dask ships problems to its workers).
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> (
        Bound<'py, PyType>,
        (usize, Vec<(String, Py<PyDict>)>, Vec<usize>, String, String),
    ) {
        (
            py.get_type::<NativeProblem>(),
            (
                self.dim,
                self.regions
                    .iter()
                    .map(|(k, d)| (k.clone(), d.clone_ref(py)))
                    .collect(),
                self.problem.samples().to_vec(),
                self.uncertainty.clone(),
                self.contact.clone(),
            ),
        )
    }
}

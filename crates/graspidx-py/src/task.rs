//! `_core.Task`: a task (index weights, classical measures, friction cones) validated once,
//! which the planning entry points take.

use crate::error::to_py;
use graspcore::measures::{Measure, MeasuredTask};
use graspcore::GraspError;
use pyo3::prelude::*;
use pyo3::types::PyType;

/// The arguments a task is built from, kept for pickling.
type TaskArgs = (Vec<f64>, Vec<(String, f64)>, f64, usize, Option<f64>, bool);

/// A validated task: the five index weights, `(measure, weight)` pairs, the friction
/// coefficient, cone edges and torque scale of the linearized friction cones, and whether
/// force closure is required. `graspidx.Task` builds one; it pickles by its arguments.
#[pyclass(frozen, module = "graspidx._core", name = "Task")]
pub struct NativeTask {
    pub(crate) task: MeasuredTask,
    args: TaskArgs,
}

impl NativeTask {
    /// The index-only task of the five weights (for a task that uses no measures).
    pub(crate) fn index_task(&self, py: Python<'_>) -> PyResult<graspcore::Task> {
        graspcore::Task::new(self.task.weights()).map_err(|e| to_py(py, e))
    }
}

#[pymethods]
impl NativeTask {
    /// Builds and checks the task (`InvalidTaskError` naming what is wrong).
    #[new]
    #[pyo3(signature = (weights, measures=Vec::new(), friction=0.5, cone_edges=crate::args::IntArg::Default(8), torque_scale=None, require_force_closure=false))]
    #[pyo3(
        text_signature = "(weights, measures=..., friction=0.5, cone_edges=8, torque_scale=None, require_force_closure=False)"
    )]
    fn new(
        py: Python<'_>,
        weights: Vec<f64>,
        measures: Vec<(String, f64)>,
        friction: f64,
        cone_edges: crate::args::IntArg<'_>,
        torque_scale: Option<f64>,
        require_force_closure: bool,
    ) -> PyResult<Self> {
        let cone_edges = cone_edges.count(py, "cone_edges")?;
        let build = || -> graspcore::Result<MeasuredTask> {
            let pairs = measures
                .iter()
                .map(|(n, w)| match Measure::from_name(n) {
                    Ok(m) => Ok((m, *w)),
                    Err(GraspError::InvalidArgument(m)) => Err(GraspError::InvalidTask(m)),
                    Err(e) => Err(e),
                })
                .collect::<graspcore::Result<Vec<_>>>()?;
            let task = MeasuredTask::new(&weights, &pairs)?
                .friction(friction)
                .cone_edges(cone_edges)
                .torque_scale(torque_scale)
                .require_force_closure(require_force_closure);
            task.validate()?;
            Ok(task)
        };
        let task = build().map_err(|e| to_py(py, e))?;
        Ok(NativeTask {
            task,
            args: (
                weights,
                measures,
                friction,
                cone_edges,
                torque_scale,
                require_force_closure,
            ),
        })
    }

    /// Whether planning needs the classical measures (a measure in the task, or force
    /// closure required).
    #[getter]
    fn uses_measures(&self) -> bool {
        self.task.uses_measures()
    }

    /// Pickles by the constructor's arguments (Dask ships tasks to its workers).
    fn __reduce__<'py>(&self, py: Python<'py>) -> (Bound<'py, PyType>, TaskArgs) {
        (py.get_type::<NativeTask>(), self.args.clone())
    }
}

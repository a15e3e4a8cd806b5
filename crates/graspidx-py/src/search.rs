//! `plan` and `evaluate`: the search entry points.

use crate::args::{opt_int_arg, threads_arg, IntArg};
use crate::convert::contact_sets;
use crate::error::{problem, to_py};
use crate::measured::{columns, measure_bounds_array, names_dict};
use crate::problem::NativeProblem;
use crate::task::NativeTask;
use graspcore::measures::Measure;
use graspcore::search::{self, Keep, Observer, SearchOptions};
use graspcore::{Bounds, Candidate, GraspError, Plan, N_INDICES};
use numpy::{IntoPyArray, PyArray1, PyArrayMethods, PyReadonlyArray3};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::time::Duration;

/// Progress shared between the search threads and the polling Python thread.
#[derive(Default)]
struct Shared {
    done: AtomicU64,
    total: AtomicU64,
    cancel: AtomicBool,
}

pub(crate) struct Relay(Arc<Shared>);

impl Observer for Relay {
    fn progress(&self, done: u64, total: u64) -> bool {
        self.0.done.fetch_max(done, Ordering::Relaxed);
        self.0.total.store(total, Ordering::Relaxed);
        !self.0.cancel.load(Ordering::Relaxed)
    }
}

pub(crate) fn array2<'py>(
    py: Python<'py>,
    data: Vec<f64>,
    cols: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let rows = data.len() / cols.max(1);
    Ok(data.into_pyarray(py).reshape([rows, cols])?.into_any())
}

/// Bounds as the `(2, 5)` array the Python side reads: minima, then maxima.
pub fn bounds_array<'py>(py: Python<'py>, bounds: &Bounds) -> PyResult<Bound<'py, PyAny>> {
    let mut flat = bounds.min.to_vec();
    flat.extend_from_slice(&bounds.max);
    array2(py, flat, N_INDICES)
}

/// The Python form of one candidate: `index`, `samples`, `positions`, `raw`, `normalized`,
/// `composite`, and for a task with measures `measures` and `measures_normalized` (dicts by
/// name of [`Plan::measures`]).
pub(crate) fn candidate_dict<'py>(
    py: Python<'py>,
    c: &Candidate,
    which: &[Measure],
    dim: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("index", c.index)?;
    d.set_item("samples", c.samples.clone())?;
    let pos: Vec<f64> = c.positions.iter().flat_map(|p| p[..dim].to_vec()).collect();
    d.set_item("positions", array2(py, pos, dim)?)?;
    d.set_item("raw", c.raw.to_vec().into_pyarray(py))?;
    d.set_item("normalized", c.normalized.to_vec().into_pyarray(py))?;
    d.set_item("composite", c.composite)?;
    if !which.is_empty() {
        d.set_item("measures", names_dict(py, which, &c.measures)?)?;
        d.set_item(
            "measures_normalized",
            names_dict(py, which, &c.measures_normalized)?,
        )?;
    }
    Ok(d)
}

/// The Python form of a plan: `count`, `excluded`, `bounds` (2, 5), `top` (a list of
/// [`candidate_dict`]s) and, with `keep="all"`, `raw`, `normalized`, `composite`. A task
/// with measures adds `not_force_closure`, `measure_bounds` (2, 8), `measure_names` and,
/// with `keep="all"`, the dicts `measures` and `measures_normalized` of arrays.
pub fn plan_dict<'py>(py: Python<'py>, plan: Plan, dim: usize) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let which = &plan.measures;
    d.set_item("count", plan.count)?;
    d.set_item("excluded", plan.excluded)?;
    d.set_item("bounds", bounds_array(py, &plan.bounds)?)?;
    if !which.is_empty() {
        d.set_item("not_force_closure", plan.summary.not_force_closure)?;
        d.set_item("measure_bounds", measure_bounds_array(py, &plan.summary)?)?;
        let names: Vec<&str> = which.iter().map(|m| m.name()).collect();
        d.set_item("measure_names", names)?;
    }
    let top = plan
        .top
        .iter()
        .map(|c| candidate_dict(py, c, which, dim))
        .collect::<PyResult<Vec<_>>>()?;
    d.set_item("top", top)?;
    if let Some(all) = plan.all {
        d.set_item("raw", array2(py, all.raw, N_INDICES)?)?;
        d.set_item("normalized", array2(py, all.normalized, N_INDICES)?)?;
        d.set_item("composite", all.composite.into_pyarray(py))?;
        if !which.is_empty() {
            d.set_item("measures", columns(py, which, &all.measures)?)?;
            d.set_item(
                "measures_normalized",
                columns(py, which, &all.measures_normalized)?,
            )?;
        }
    }
    Ok(d)
}

/// Runs `work` on a worker thread; meanwhile polls for Ctrl-C and calls `progress(done,
/// total)` on this thread about every `poll` seconds.
pub(crate) fn run_interruptible<T: Send + 'static>(
    py: Python<'_>,
    progress: Option<&Bound<'_, PyAny>>,
    poll: f64,
    work: impl FnOnce(&Relay) -> Result<T, GraspError> + Send + 'static,
) -> PyResult<T> {
    let shared = Arc::new(Shared::default());
    let relay = Relay(shared.clone());
    let (tx, rx) = mpsc::channel();
    // A Mutex makes the receiver shareable with the GIL-free closures below.
    let rx = Mutex::new(rx);
    let recv = |timeout: Option<Duration>| match rx.lock() {
        Ok(r) => match timeout {
            Some(t) => r.recv_timeout(t),
            None => r.recv().map_err(|_| mpsc::RecvTimeoutError::Disconnected),
        },
        Err(_) => Err(mpsc::RecvTimeoutError::Disconnected),
    };
    let handle = std::thread::Builder::new()
        .name("graspidx-search".into())
        .spawn(move || {
            let out = work(&relay);
            // The receiver may be gone if the caller was interrupted; nothing to do then.
            let _ = tx.send(out);
        })
        .map_err(|e| problem(py, format!("cannot start the search thread: {e}")))?;
    let wait = Duration::from_secs_f64(poll.clamp(0.001, 10.0));
    let mut last = u64::MAX;
    let outcome = loop {
        let got = py.detach(|| recv(Some(wait)));
        match got {
            Ok(out) => break out,
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                break Err(GraspError::InvalidArgument("the search thread died".into()))
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {}
        }
        let stop = py.check_signals().and_then(|()| {
            let done = shared.done.load(Ordering::Relaxed);
            let total = shared.total.load(Ordering::Relaxed);
            match progress {
                // The total is known from the search's first report on; none before it.
                Some(cb) if done != last && total > 0 => {
                    last = done;
                    cb.call1((done, total)).map(|_| ())
                }
                _ => Ok(()),
            }
        });
        if let Err(err) = stop {
            shared.cancel.store(true, Ordering::Relaxed);
            // Wait for the workers to notice (they stop at the next chunk).
            py.detach(|| {
                let _ = recv(None);
                let _ = handle.join();
            });
            return Err(err);
        }
    };
    let _ = py.detach(|| handle.join());
    if let (Some(cb), Ok(_)) = (progress, &outcome) {
        let total = shared.total.load(Ordering::Relaxed);
        if total > 0 {
            cb.call1((total, total))?;
        }
    }
    outcome.map_err(|e| to_py(py, e))
}

/// Plans the optimal grasp with the core's one search (`graspcore::search`), for a task of
/// indices and measures alike. Returns [`plan_dict`]'s dict.
#[pyfunction]
#[pyo3(signature = (problem, task, *, keep="best", top=IntArg::Default(10), threads=None, progress=None, poll=0.05, max_all_bytes=None, prune=true))]
#[pyo3(
    text_signature = "(problem, task, *, keep=\"best\", top=10, threads=None, progress=None, poll=0.05, max_all_bytes=None, prune=True)"
)]
#[allow(clippy::too_many_arguments)]
pub fn plan<'py>(
    py: Python<'py>,
    problem: &Bound<'py, NativeProblem>,
    task: &Bound<'py, NativeTask>,
    keep: &str,
    top: IntArg<'py>,
    threads: Option<Bound<'py, PyAny>>,
    progress: Option<Bound<'py, PyAny>>,
    poll: f64,
    max_all_bytes: Option<Bound<'py, PyAny>>,
    prune: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let top = top.count(py, "top")?;
    let threads = threads_arg(py, threads.as_ref())?;
    let max_all_bytes: Option<u64> = opt_int_arg(
        py,
        max_all_bytes.as_ref(),
        "max_all_bytes",
        0,
        u64::MAX as i128,
    )?;
    let (problem_, dim) = (problem.get().problem.clone(), problem.get().dim);
    let keep = match keep {
        "best" => Keep::Best,
        "all" => Keep::All,
        other => {
            return Err(to_py(
                py,
                GraspError::InvalidArgument(format!(
                    "keep must be \"best\" or \"all\", got {other:?}"
                )),
            ))
        }
    };
    let options = SearchOptions::default()
        .keep(keep)
        .top(top)
        .threads(threads)
        .max_all_bytes(max_all_bytes)
        .prune(prune);
    let task = task.get().task.clone();
    let result = run_interruptible(py, progress.as_ref(), poll, move |relay| {
        search::plan_with_measures(&problem_, &task, &options, relay)
    })?;
    plan_dict(py, result, dim)
}

/// Raw indices `(M, 5)` of `M` contact sets `positions` of shape `(M, nf, dim)`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (problem, positions, *, normals=None, threads=None))]
pub fn evaluate<'py>(
    py: Python<'py>,
    problem: &Bound<'py, NativeProblem>,
    positions: PyReadonlyArray3<'py, f64>,
    normals: Option<PyReadonlyArray3<'py, f64>>,
    threads: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let threads = threads_arg(py, threads.as_ref())?;
    let (problem_, dim) = (problem.get().problem.clone(), problem.get().dim);
    let (points, normals, m) = contact_sets(py, &problem_, dim, &positions, normals.as_ref())?;
    let raw = run_interruptible(py, None, 0.05, move |relay| {
        search::evaluate_observed(&problem_, &points, normals.as_deref(), threads, relay)
    })?;
    let flat: Vec<f64> = raw.into_iter().flatten().collect();
    Ok(PyArray1::from_vec(py, flat)
        .reshape([m, N_INDICES])?
        .into_any())
}

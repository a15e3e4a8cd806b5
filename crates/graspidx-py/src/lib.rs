//! `graspidx._core`: the thin PyO3 layer over `graspcore`.
//!
//! Every wrapper checks shapes, copies numpy data into owned Rust values, runs the core with
//! the GIL released and hands numpy arrays back. Errors go through [`error::to_py`], the one
//! mapping from core errors to the `graspidx.exceptions` hierarchy. Long searches run on a
//! worker thread while the calling thread polls for Ctrl-C and drives the progress callback.

mod convert;
mod error;
mod measured;
mod measures;
mod ranges;
mod search;
mod simulate;

use pyo3::prelude::*;

/// The native module. Users import `graspidx`, never this.
#[pymodule]
mod _core {
    #[pymodule_export]
    use crate::convert::sample_region;
    #[pymodule_export]
    use crate::measured::measured_assemble_range;
    #[pymodule_export]
    use crate::measured::measured_bounds_range;
    #[pymodule_export]
    use crate::measured::measured_top_range;
    #[pymodule_export]
    use crate::measured::measures_need_normals;
    #[pymodule_export]
    use crate::measured::plan_measured;
    #[pymodule_export]
    use crate::measures::evaluate_measures;
    #[pymodule_export]
    use crate::ranges::assemble;
    #[pymodule_export]
    use crate::ranges::bounds_range;
    #[pymodule_export]
    use crate::ranges::top_range;
    #[pymodule_export]
    use crate::search::evaluate;
    #[pymodule_export]
    use crate::search::plan;
    #[pymodule_export]
    use crate::simulate::default_block;
    #[pymodule_export]
    use crate::simulate::simulate;

    use pyo3::prelude::*;

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("INDEX_NAMES", graspcore::INDEX_NAMES.to_vec())?;
        m.add("CHUNK", graspcore::search::CHUNK)?;
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        Ok(())
    }
}

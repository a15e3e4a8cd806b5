//! `graspidx._core`: the thin PyO3 layer over `graspcore`.
//!
//! Every wrapper checks shapes, copies numpy data into owned Rust values, runs the core with
//! the GIL released and hands numpy arrays back. Errors go through [`error::to_py`], the one
//! mapping from core errors to the `graspidx.exceptions` hierarchy. Long searches run on a
//! worker thread while the calling thread polls for Ctrl-C and drives the progress callback.

mod args;
mod convert;
mod error;
mod forces;
mod measured;
mod measures;
mod problem;
mod search;
mod shards;
mod simulate;
mod task;

use pyo3::prelude::*;

/// The native module. Users import `graspidx`, never this.
#[pymodule]
mod _core {
    #[pymodule_export]
    use crate::convert::check_region;
    #[pymodule_export]
    use crate::convert::region_sample_count;
    #[pymodule_export]
    use crate::convert::sample_region;
    #[pymodule_export]
    use crate::forces::grasp_matrix;
    #[pymodule_export]
    use crate::forces::internal_forces;
    #[pymodule_export]
    use crate::measured::measures_need_normals;
    #[pymodule_export]
    use crate::measures::evaluate_measures;
    #[pymodule_export]
    use crate::problem::NativeProblem;
    #[pymodule_export]
    use crate::search::evaluate;
    #[pymodule_export]
    use crate::search::plan;
    #[pymodule_export]
    use crate::shards::assemble;
    #[pymodule_export]
    use crate::shards::bounds_range;
    #[pymodule_export]
    use crate::shards::climbed_floor;
    #[pymodule_export]
    use crate::shards::seed_floor;
    #[pymodule_export]
    use crate::shards::seed_summary;
    #[pymodule_export]
    use crate::shards::top_range;
    #[pymodule_export]
    use crate::simulate::check_hand;
    #[pymodule_export]
    use crate::simulate::check_hybrid_task;
    #[pymodule_export]
    use crate::simulate::default_block;
    #[pymodule_export]
    use crate::simulate::rifds;
    #[pymodule_export]
    use crate::simulate::simulate;
    #[pymodule_export]
    use crate::task::NativeTask;

    use pyo3::prelude::*;

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        use graspcore::measures::{MEASURES, MEASURE_NAMES};
        use graspcore::Direction;
        let direction = |d: Direction| match d {
            Direction::Minimize => "minimize",
            Direction::Maximize => "maximize",
        };
        m.add("INDEX_NAMES", graspcore::INDEX_NAMES.to_vec())?;
        m.add(
            "INDEX_DIRECTIONS",
            graspcore::DIRECTIONS.map(direction).to_vec(),
        )?;
        m.add("MEASURE_NAMES", MEASURE_NAMES.to_vec())?;
        m.add(
            "MEASURE_DIRECTIONS",
            MEASURES.map(|x| direction(x.direction())).to_vec(),
        )?;
        m.add(
            "WRENCH_MEASURES",
            MEASURES
                .iter()
                .filter(|x| x.needs_normals())
                .map(|x| x.name())
                .collect::<Vec<_>>(),
        )?;
        m.add("REGION_KINDS", crate::convert::region_kinds(m.py())?)?;
        m.add("MAX_FINGERS", graspcore::MAX_FINGERS)?;
        m.add(
            "COINCIDENCE_TOLERANCE",
            graspcore::search::COINCIDENCE_TOLERANCE,
        )?;
        m.add("CONSTANT_RTOL", graspcore::model::composite::CONSTANT_RTOL)?;
        m.add(
            "SEED_STIFFNESS",
            graspcore::emulator::SEED_STIFFNESS
                .map(|r| r.to_vec())
                .to_vec(),
        )?;
        m.add("CHUNK", graspcore::search::CHUNK)?;
        m.add("MAX_COORDINATE", graspcore::model::geometry::MAX_COORDINATE)?;
        m.add(
            "MAX_REGION_SAMPLES",
            graspcore::model::geometry::MAX_REGION_SAMPLES,
        )?;
        m.add(
            "BYTES_PER_SAMPLE",
            graspcore::model::geometry::BYTES_PER_SAMPLE,
        )?;
        m.add("MAX_THREADS", graspcore::search::MAX_THREADS)?;
        m.add("MAX_CONE_EDGES", graspcore::measures::MAX_CONE_EDGES)?;
        m.add("MAX_HULL_POINTS", graspcore::measures::MAX_HULL_POINTS)?;
        m.add("MAX_FRICTION", graspcore::measures::MAX_FRICTION)?;
        m.add("MAX_TORQUE_SCALE", graspcore::measures::MAX_TORQUE_SCALE)?;
        m.add("MAX_SUBSTEPS", graspcore::emulator::MAX_SUBSTEPS)?;
        m.add(
            "MAX_EMULATED_FINGERS",
            graspcore::emulator::MAX_EMULATED_FINGERS,
        )?;
        m.add("MAX_PHYSICS_STEPS", graspcore::emulator::MAX_PHYSICS_STEPS)?;
        m.add("MAX_SAMPLES", graspcore::emulator::MAX_SAMPLES)?;
        m.add("MAX_LOAD_CASES", graspcore::mechanics::MAX_LOAD_CASES)?;
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        Ok(())
    }
}

//! The exhaustive two-pass search. Start at [`plan`] and [`evaluate`] (`driver.rs`). Pass 1
//! reduces the raw-index bounds, pass 2 scores and keeps a top-k; with `Keep::Best` both run
//! over cells of candidates (`pass1.rs`, `pass2.rs`) and skip every cell whose certified
//! intervals (`intervals.rs`) show it cannot change the result. [`shards`] runs the passes
//! over explicit index ranges, for planning in pieces. The files' import order is in
//! docs/architecture.md; how the pruning works, in docs/performance.md.

mod cells;
mod driver;
mod intervals;
mod pass1;
mod pass2;
mod policy;
pub mod shards;
mod shared;
pub mod terms;
mod topk;
mod work;

pub use crate::kernel::sampled::COINCIDENCE_TOLERANCE;
pub use crate::progress::{Observer, Silent};
pub use crate::threads::MAX_THREADS;
pub use driver::{
    evaluate, evaluate_observed, plan, plan_with_measures, AllValues, Candidate, Keep, Plan,
    SearchOptions, EVALUATE_CHUNK,
};
pub use terms::MeasuredBounds;
pub use work::CHUNK;

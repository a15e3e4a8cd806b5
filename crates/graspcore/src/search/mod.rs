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
mod topk;
mod work;

pub use crate::kernel::sampled::COINCIDENCE_TOLERANCE;
pub(crate) use crate::progress::Progress;
pub use crate::progress::{Observer, Silent};
pub(crate) use driver::{check_all_size, with_kernel, with_threads};
pub use driver::{
    evaluate, evaluate_observed, plan, AllValues, Candidate, Keep, Plan, SearchOptions, CHUNK,
    EVALUATE_CHUNK, MAX_THREADS,
};
pub(crate) use topk::{merge_top, TopK};

//! The exhaustive two-pass search: [`plan`] and [`evaluate`] ([`driver`]), the pruned
//! passes over cells of candidates ([`prune`]), and the passes over explicit index ranges
//! for planning in pieces ([`shards`]). docs/architecture.md shows how the files depend on
//! each other; docs/performance.md explains the pruned search.

mod cells;
mod driver;
mod intervals;
mod pass1;
mod pass2;
mod policy;
mod progress;
pub mod shards;
mod shared;
mod topk;
mod work;

pub use crate::kernel::sampled::COINCIDENCE_TOLERANCE;
pub(crate) use driver::with_threads;
pub use driver::{evaluate, plan, AllValues, Candidate, Keep, Plan, SearchOptions, CHUNK};
pub use progress::{Observer, Silent};

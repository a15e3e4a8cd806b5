//! # graspcore
//!
//! The pure-Rust core of graspidx: optimal grasp planning for multi-fingered hands with the
//! non-dimensionalized composite grasp index of Kim, Yi, Oh and Suh (Mechatronics 14, 2004).
//!
//! The crate is layered, each layer importing only from those below it, its sibling modules
//! neither importing each other (docs/architecture.md; `tests/layers.rs` enforces it):
//! * [`error`]: the one error type; [`progress`]: the [`Observer`] of every long call;
//!   [`threads`]: the worker threads of every parallel call;
//! * [`model`]: regions, contact models, `G` and `B`, the five indices, the problem, the
//!   composite: the definitions (docs/model.md);
//! * [`certify`]: certified singular-value brackets; [`mechanics`]: friction cones, NNLS
//!   and the internal forces of a grasp;
//! * [`kernel`]: the sampled problem and the kernels that evaluate candidates;
//! * [`search`]: the exhaustive two-pass search, [`plan`] and [`evaluate`], and its shards
//!   for distributed planning (docs/performance.md);
//! * [`measures`]: classical grasp quality measures (force closure, Ferrari-Canny epsilon,
//!   wrench-space volume, ...) with linearized friction cones;
//! * [`emulator`] (beside [`kernel`], on [`model`] and [`mechanics`] only): the hand emulator
//!   that runs a planned grasp on the seed's task.
//!
//! The conventions reproduce the seed's Tables 2 and 3 to every printed digit.

pub mod certify;
pub mod emulator;
pub mod error;
pub mod kernel;
pub mod measures;
pub mod mechanics;
pub mod model;
pub mod progress;
pub mod search;
pub mod threads;

pub use error::{GraspError, Result};
pub use model::composite::{Bounds, Scorer};
pub use model::geometry::{
    Dim, KindInfo, Params, Patch, PatchShape, Point, Reference, Region, Segment, Surface, Value,
    KINDS,
};
pub use model::indices::{
    idx, Direction, Raw, UncertaintyMode, DIRECTIONS, INDEX_NAMES, N_INDICES,
};
pub use model::problem::{ContactModel, Problem, Task, MAX_FINGERS};
pub use search::{evaluate, plan, Candidate, Keep, Observer, Plan, SearchOptions, Silent};

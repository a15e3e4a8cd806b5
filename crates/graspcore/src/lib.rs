//! # graspcore
//!
//! The pure-Rust core of graspidx: optimal grasp planning for multi-fingered hands with the
//! non-dimensionalized composite grasp index of Kim, Yi, Oh and Suh (Mechatronics 14, 2004).
//!
//! Where to start reading:
//! * [`geometry`]: feasible grasp regions and their sampling;
//! * [`jacobian`]: the grasp Jacobian `G` and the stiffness mapping `B` (reference forms);
//! * [`indices`]: the five raw indices by their definitions;
//! * [`planar`]: the exact fast kernel the planar search runs on;
//! * [`candidates`]: the sampled problem and the kernels that evaluate candidates;
//! * [`composite`]: normalization over the candidate set and the weighted-min composite;
//! * [`search`]: the parallel two-pass exhaustive search, [`plan`] and [`evaluate`];
//! * [`ranges`]: the two passes over explicit index ranges, for distributed planning;
//! * [`measures`]: classical grasp quality measures (force closure, Ferrari-Canny epsilon,
//!   wrench-space volume, ...) with linearized friction cones.
//!
//! The conventions are those of the project's MODEL.md; they reproduce the seed's Tables 2
//! and 3 to every printed digit.

mod blocks;
mod bordered;
pub mod candidates;
pub mod composite;
pub mod control;
pub mod error;
pub mod geometry;
pub mod indices;
pub mod jacobian;
pub mod measures;
pub mod planar;
pub mod problem;
mod prune;
pub mod ranges;
mod relative;
pub mod search;
mod spectrum;

pub use composite::{Bounds, Scorer};
pub use error::{GraspError, Result};
pub use geometry::{Dim, Patch, PatchShape, Point, Region, Segment};
pub use indices::{Direction, Raw, UncertaintyMode, DIRECTIONS, INDEX_NAMES, N_INDICES};
pub use problem::{ContactModel, Problem, Task};
pub use search::{evaluate, plan, Candidate, Keep, Observer, Plan, SearchOptions, Silent};

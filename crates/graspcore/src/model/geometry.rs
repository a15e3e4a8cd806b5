//! Feasible grasp regions and their sampling (docs/model.md, sections 1 and 5): the path the
//! rest of the crate names them by. The points and vector helpers live in
//! [`super::space`], the region kinds in [`super::regions`] (one file per kind, one
//! registry); this module re-exports both.

pub use super::regions::*;
pub use super::space::{check_coordinates, Dim, Point, MAX_COORDINATE};
pub(crate) use super::space::{cross, distance, dot_n, norm};

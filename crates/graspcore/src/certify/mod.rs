//! Certified singular-value brackets of small symmetric matrices ([`spectrum`]): what lets
//! the search decide a candidate's index, or a whole cell's, without an SVD.
//! docs/performance.md explains how the search uses them.

pub(crate) mod force_block;
pub(crate) mod spectrum;

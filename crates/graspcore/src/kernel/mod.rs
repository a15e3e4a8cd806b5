//! Candidate evaluation: the problem sampled once ([`sampled`]), its per-sample blocks of
//! `G` and `B` ([`blocks`]), the planar closed forms ([`planar`]) and the kernels that turn
//! a candidate's sample indices into raw indices or a pruned score ([`candidates`]); plus
//! what certifies many candidates at once: row factorizations ([`rows`]) and relative
//! bounds over a cell ([`relative_bounds`]); the order the search visits each finger's
//! samples in ([`order`]).

pub(crate) mod blocks;
pub mod candidates;
pub(crate) mod order;
pub mod planar;
pub(crate) mod relative_bounds;
pub(crate) mod rows;
pub mod sampled;

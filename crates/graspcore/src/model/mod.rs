//! What a grasp problem is, by definition: points and vectors ([`space`]), the region kinds
//! and their registry ([`regions`], re-exported with the points by [`geometry`]), the
//! contact models ([`contact`]), the grasp Jacobian `G` and stiffness mapping `B`
//! ([`jacobian`]), the five raw indices ([`indices`]), the validated [`problem::Problem`]
//! and [`problem::Task`] ([`problem`]), normalization and the composite ([`composite`]).
//! The conventions are written out in docs/model.md.

pub mod composite;
pub mod contact;
pub mod geometry;
pub mod indices;
pub mod jacobian;
pub mod problem;
pub mod regions;
pub mod space;

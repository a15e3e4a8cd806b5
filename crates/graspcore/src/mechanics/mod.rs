//! Contact mechanics that several layers share: linearized friction cones ([`cones`]), the
//! least-squares solvers ([`nnls`]) and the internal forces that keep a grasp's contacts in
//! their cones ([`internal`]). The measures, the emulator and the executions' bindings all
//! import them from here, downwards.

pub mod cones;
pub mod internal;
pub mod nnls;

pub use cones::{tangents, MAX_CONE_EDGES, MAX_FRICTION};
pub use internal::{
    internal_forces, size_internal_forces, ContactFrame, InternalForceProblem, InternalForceSizing,
    InternalForceSpec, MAX_LOAD_CASES, NULL_SPACE_CUTOFF,
};
pub use nnls::nnls;

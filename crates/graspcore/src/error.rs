//! The errors of the core, one enum with a variant per domain.
//!
//! Every way user input can be wrong ends here, never in a panic: the binding crate maps each
//! variant to its own Python exception (`graspidx.exceptions`).

use thiserror::Error;

/// Everything that can go wrong in `graspcore`.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GraspError {
    /// The grasp problem (regions, samples, positions) is malformed or degenerate.
    #[error("invalid problem: {0}")]
    InvalidProblem(String),
    /// The task (weights, preset) is malformed.
    #[error("invalid task: {0}")]
    InvalidTask(String),
    /// The number of candidates does not fit the 64-bit flat index.
    #[error("too many candidates: {0}")]
    TooManyCandidates(String),
    /// Materializing every candidate (`keep = all`) would need more memory than allowed.
    #[error("result too large: {0}")]
    ResultTooLarge(String),
    /// A call would take more memory, threads or work than a documented limit or the system
    /// allows (docs/guarantees.md lists the limits); the message names the knob.
    #[error("resource limit: {0}")]
    ResourceLimit(String),
    /// The search was stopped by its observer (for example on Ctrl-C).
    #[error("search interrupted")]
    Interrupted,
    /// A search or evaluation option is out of range (thread count, `top`, ...).
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// The hand emulator was given bad input or went unstable.
    #[error("simulation error: {0}")]
    Simulation(String),
}

/// The result type of the crate.
pub type Result<T> = std::result::Result<T, GraspError>;

/// Shorthand for an [`GraspError::InvalidProblem`] built from a format string.
macro_rules! problem_err {
    ($($arg:tt)*) => { $crate::error::GraspError::InvalidProblem(format!($($arg)*)) };
}
pub(crate) use problem_err;

//! The hand emulator: a planar hand of 2 to [`MAX_EMULATED_FINGERS`] two-joint fingers (three,
//! the seed's hand, by default) with DC motors, gearheads and encoders executing the seed's hybrid position/force task (Section 5; docs/model.md, section 7) under
//! compliance control, so that a planned grasp can be judged on the task it was planned for.
//!
//! Where to start reading:
//! * [`simulate`] (in `sim.rs`): the fixed-step loop, the [`Trace`] and its [`Metrics`];
//! * [`HybridTask`] and [`default_block`] (`task.rs`): the task, the object, the frames;
//! * [`Hand`] (`hand.rs`): the hardware and controller settings and their defaults;
//! * [`prepare`] (`setup.rs`): contacts, RIFDS, internal forces, bases, initial equilibrium;
//! * `controller.rs`: the compliance law; `plant.rs`: the physics step;
//! * [`rifds`], [`rijds`] (`stiffness.rs`); [`Motor`] (`motor.rs`); the internal forces are
//!   [`crate::mechanics::internal`]'s;
//!   `encoder.rs`, `finger.rs`, `contact.rs`: the component models.
//!
//! Numerics: physics step 0.1 ms by default, semi-implicit (symplectic) Euler for the
//! mechanics and the exact solution of the windings' RL circuits over each step (their
//! `L/R = 37 us` is below the step, where explicit Euler diverges); control period 1 ms with
//! zero-order hold. Runs are deterministic: the same inputs give bitwise-identical traces.
//!
//! Defaults worth knowing: fingertip friction coefficient 0.5, wall friction coefficient 0.3
//! ([`Hand`]); 66:1 gearheads at 70 %, 24 V, 1 A current limit; fingers of two 0.07 m links
//! with a 4 mm fingertip, bases placed for each grasp; the hand works in a horizontal plane
//! (no gravity).
//!
//! ```no_run
//! use graspcore::emulator::{simulate, Hand, HybridTask};
//! let grasp = [[-0.02, -0.01, 0.0], [0.02, -0.01, 0.0], [0.0, -0.24, 0.0]];
//! let trace = simulate(&grasp, &HybridTask::default(), &Hand::default())?;
//! println!("mean wall force {:.3} N", trace.metrics.wall_force_mean);
//! # Ok::<(), graspcore::GraspError>(())
//! ```

mod contact;
mod controller;
mod encoder;
mod finger;
mod hand;
mod motor;
mod plant;
mod setup;
mod sim;
mod stiffness;
mod task;

/// The internal forces and their solver live in [`crate::mechanics`], shared with the
/// executions; re-exported here, where the emulator's users have found them.
pub use crate::mechanics::{
    internal_forces, nnls, size_internal_forces, ContactFrame, InternalForceProblem,
    InternalForceSizing, InternalForceSpec, MAX_LOAD_CASES, NULL_SPACE_CUTOFF,
};
pub use contact::{place_on_block, ContactParams, FacePoint};
pub use encoder::{EncoderParams, VelocityFilter};
pub use finger::{FingerParams, MAX_EMULATED_FINGERS};
pub use hand::{Hand, HandBuilder, MAX_SUBSTEPS};
pub use motor::{AmplifierParams, Gearhead, Motor, MotorParams, RlStep};
pub use setup::{prepare, Setup};
pub use sim::{simulate, simulate_observed, Metrics, Trace, MAX_PHYSICS_STEPS, MAX_SAMPLES};
pub use stiffness::{
    operational_stiffness, rifds, rijds, validate_operational_stiffness, STIFFNESS_FLOOR,
};
pub use task::{
    default_block, default_regions, Block, DefaultBlock, HybridTask, HybridTaskBuilder,
    DEFAULT_TRANSIENT, SEED_STIFFNESS,
};

/// Shorthand for a [`crate::GraspError::Simulation`] built from a format string.
macro_rules! sim_err {
    ($($arg:tt)*) => { $crate::error::GraspError::Simulation(format!($($arg)*)) };
}
pub(crate) use sim_err;

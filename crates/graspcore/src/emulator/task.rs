//! What the hand is asked to do: the grasped object ([`Block`], [`default_block`]) and the
//! hybrid position/force task of the seed's Section 5 ([`HybridTask`], built with
//! [`HybridTaskBuilder`]).
//!
//! Frames. The world (hand) frame has `x` along the wall and `y` into it: the wall is the line
//! `y = wall_y` and the object lies below it, pushed in `+y`. The object's operational frame
//! `O_o` has its origin at the centre of the block's wall-side face; its axes coincide with the
//! world axes when the object's angle is 90 degrees (the block "upright", its long axis pointing
//! at the wall). Grasp positions are given in `O_o`, as everywhere in graspidx.

use super::sim_err;
use super::stiffness::validate_operational_stiffness;
use crate::error::Result;

/// The seed's operational stiffness, eq. (26): rows/columns `(x, y, rotation)`, N/m, N/rad,
/// N m/rad.
pub const SEED_STIFFNESS: [[f64; 3]; 3] =
    [[3000.0, 0.0, 120.0], [0.0, 600.0, 0.0], [120.0, 0.0, 18.0]];

/// A rectangular block, the object the emulated hand holds.
///
/// In the operational frame the block spans `x` in `[-width/2, width/2]` and `y` in
/// `[-height, 0]`: the face `y = 0` is the one that touches the wall. The centre of mass is the
/// geometric centre `(0, -height/2)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Block {
    /// Extent along the wall (operational `x`), metres.
    pub width: f64,
    /// Extent perpendicular to the wall (operational `y`), metres.
    pub height: f64,
    /// Mass, kilograms.
    pub mass: f64,
    /// Moment of inertia about the centre of mass, kg m^2.
    pub inertia: f64,
}

impl Block {
    /// A uniform block of the given size and mass (`inertia = m (w^2 + h^2) / 12`).
    pub fn uniform(width: f64, height: f64, mass: f64) -> Block {
        Block {
            width,
            height,
            mass,
            inertia: mass * (width * width + height * height) / 12.0,
        }
    }

    /// The centre of mass in the operational frame.
    pub fn center_of_mass(&self) -> [f64; 2] {
        [0.0, -0.5 * self.height]
    }

    pub(crate) fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("width", self.width),
            ("height", self.height),
            ("mass", self.mass),
            ("inertia", self.inertia),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(sim_err!("object {name} must be finite and > 0, got {v}"));
            }
        }
        Ok(())
    }
}

/// The default object of the hybrid experiment, a wooden bar (600 kg/m^3, 30 mm thick),
/// with the feasible grasp regions suggested for it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultBlock {
    /// The block: 0.04 m wide, 0.24 m tall, 0.1728 kg.
    pub block: Block,
    /// Suggested feasible grasp regions (segments `[start, end]` in the operational frame,
    /// `z = 0`): finger 1 on the left face 5-15 mm from the wall, finger 2 on the right face
    /// 25-50 mm from the wall, finger 3 on the far (bottom) face. The seed's `K_o` (eq. 26) is achievable with
    /// positive diagonal fingertip stiffness at every point of these regions.
    pub regions: [[[f64; 3]; 2]; 3],
}

/// The block of the default hybrid experiment (seed Fig. 11) and its suggested regions.
///
/// Why a tall bar: with diagonal fingertip stiffness, `K_o = G^T K_f G` gives
/// `Kpp - Kxp^2/Kxx - Kyp^2/Kyy = sum kx (y - ybar)^2 + sum ky (x - xbar)^2`, the
/// stiffness-weighted spread of the contacts. The seed's eq. (26) asks 13.2 N m of it with
/// `Kxx = 3000 N/m`, so the `x`-stiff contacts must spread about 66 mm (standard deviation) in
/// `y`, with their weighted mean 40 mm below the operational origin (`Kxp / Kxx`). A bar
/// 0.24 m long, held near the wall by two side fingers and at its far end by the third, can
/// do that; the seed's printed grasp positions cannot, and a cube of the size of the seed's
/// peg cannot either.
pub fn default_block() -> DefaultBlock {
    let (w, h) = (0.04, 0.24);
    let half = 0.5 * w;
    DefaultBlock {
        block: Block::uniform(w, h, 600.0 * w * h * 0.03),
        regions: [
            [[-half, -0.005, 0.0], [-half, -0.015, 0.0]],
            [[half, -0.025, 0.0], [half, -0.05, 0.0]],
            [[-0.01, -h, 0.0], [0.01, -h, 0.0]],
        ],
    }
}

/// The suggested grasp regions of [`default_block`] for a hand of `fingers` fingers: the
/// three of [`DefaultBlock::regions`], and for four fingers (the seed's Fig. 14 hand) a fourth
/// on the left face 100-140 mm from the wall. `None` for other finger counts. The seed's `K_o`
/// (eq. 26) is achievable with positive diagonal fingertip stiffness at every grasp of the
/// four regions too (checked by the tests on a grid of them).
pub fn default_regions(fingers: usize) -> Option<Vec<[[f64; 3]; 2]>> {
    let db = default_block();
    let half = 0.5 * db.block.width;
    let mut regions = db.regions.to_vec();
    match fingers {
        3 => {}
        4 => regions.push([[-half, -0.10, 0.0], [-half, -0.14, 0.0]]),
        _ => return None,
    }
    Some(regions)
}

/// The default start-up time left out of the wall-force figures, s. On a run shorter than
/// it the figures take every sample; any other transient longer than the run is refused.
pub const DEFAULT_TRANSIENT: f64 = 2.0;

/// The seed's hybrid position/force task (Section 5): move along the wall at `speed` while
/// pressing `force` into it, orientation held, with the operational stiffness `K_o`.
///
/// The virtual trajectory of the operational frame is `x_v(t) = start_x + speed t`,
/// `y_v = wall_y + force / Kyy` (inside the wall), angle `orientation`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HybridTask {
    speed: f64,
    force: f64,
    stiffness: [[f64; 3]; 3],
    orientation: f64,
    duration: f64,
    start_x: f64,
    wall_y: f64,
    transient: f64,
    object: Block,
}

impl Default for HybridTask {
    /// The seed's experiment: 0.000417 m/s, 3.0 N, eq. (26), 90 degrees, 43 s, from
    /// `x = 0.088 m` against a wall at `y = 0.110 m`, metrics after a 2 s transient, on
    /// [`default_block`].
    fn default() -> Self {
        HybridTask {
            speed: 0.000417,
            force: 3.0,
            stiffness: SEED_STIFFNESS,
            orientation: std::f64::consts::FRAC_PI_2,
            duration: 43.0,
            start_x: 0.088,
            wall_y: 0.110,
            transient: DEFAULT_TRANSIENT,
            object: default_block().block,
        }
    }
}

impl HybridTask {
    /// A builder starting from [`HybridTask::default`].
    pub fn builder() -> HybridTaskBuilder {
        HybridTaskBuilder {
            task: HybridTask::default(),
        }
    }

    /// Speed of the virtual trajectory along the wall (`x`), m/s.
    pub fn speed(&self) -> f64 {
        self.speed
    }
    /// Desired force into the wall, N.
    pub fn force(&self) -> f64 {
        self.force
    }
    /// Desired operational stiffness `K_o`, rows/columns `(x, y, rotation)`.
    pub fn stiffness(&self) -> [[f64; 3]; 3] {
        self.stiffness
    }
    /// Desired object angle, radians (90 degrees: upright, pointing at the wall).
    pub fn orientation(&self) -> f64 {
        self.orientation
    }
    /// Task duration, s.
    pub fn duration(&self) -> f64 {
        self.duration
    }
    /// `x` of the operational frame at `t = 0`, m (world frame).
    pub fn start_x(&self) -> f64 {
        self.start_x
    }
    /// `y` of the wall, m (world frame).
    pub fn wall_y(&self) -> f64 {
        self.wall_y
    }
    /// Start-up time left out of the wall-force metrics, s.
    pub fn transient(&self) -> f64 {
        self.transient
    }
    /// The grasped object.
    pub fn object(&self) -> Block {
        self.object
    }
    /// How far the virtual trajectory sits inside the wall, `force / Kyy`, m.
    pub fn virtual_depth(&self) -> f64 {
        self.force / self.stiffness[1][1]
    }

    /// Checks every field (also done by [`HybridTaskBuilder::build`]).
    ///
    /// # Errors
    /// [`crate::GraspError::Simulation`] naming the bad field: a duration `<= 0`, a force
    /// `<= 0`, a non-symmetric or non-positive-definite `K_o`, a non-zero `Kxy`, non-finite
    /// numbers, a transient longer than the duration (other than [`DEFAULT_TRANSIENT`]), a
    /// bad object.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("speed", self.speed),
            ("force", self.force),
            ("orientation", self.orientation),
            ("duration", self.duration),
            ("start_x", self.start_x),
            ("wall_y", self.wall_y),
            ("transient", self.transient),
        ] {
            if !v.is_finite() {
                return Err(sim_err!("task {name} must be finite, got {v}"));
            }
        }
        if self.duration <= 0.0 {
            return Err(sim_err!("duration must be > 0 s, got {}", self.duration));
        }
        if self.force <= 0.0 {
            return Err(sim_err!(
                "force into the wall must be > 0 N, got {}",
                self.force
            ));
        }
        if self.transient < 0.0 {
            return Err(sim_err!("transient must be >= 0 s, got {}", self.transient));
        }
        // The default transient on a shorter run keeps the documented fallback (the figures
        // over every sample); any other transient must leave samples after it.
        if self.transient > self.duration && self.transient != DEFAULT_TRANSIENT {
            return Err(sim_err!(
                "transient ({} s) must not exceed the duration ({} s): no sample would be left \
                 for the wall-force figures",
                self.transient,
                self.duration
            ));
        }
        validate_operational_stiffness(&self.stiffness)?;
        self.object.validate()
    }
}

/// Builder of a [`HybridTask`]; every setter takes SI units.
#[derive(Debug, Clone, Copy)]
pub struct HybridTaskBuilder {
    task: HybridTask,
}

impl HybridTaskBuilder {
    /// Speed along the wall, m/s (default 0.000417).
    #[must_use]
    pub fn speed(mut self, v: f64) -> Self {
        self.task.speed = v;
        self
    }
    /// Force into the wall, N (default 3.0).
    #[must_use]
    pub fn force(mut self, f: f64) -> Self {
        self.task.force = f;
        self
    }
    /// Operational stiffness `K_o` (default eq. 26).
    #[must_use]
    pub fn stiffness(mut self, k: [[f64; 3]; 3]) -> Self {
        self.task.stiffness = k;
        self
    }
    /// Object angle, radians (default pi/2).
    #[must_use]
    pub fn orientation(mut self, rad: f64) -> Self {
        self.task.orientation = rad;
        self
    }
    /// Object angle, degrees (default 90).
    #[must_use]
    pub fn orientation_deg(mut self, deg: f64) -> Self {
        self.task.orientation = deg.to_radians();
        self
    }
    /// Duration, s (default 43).
    #[must_use]
    pub fn duration(mut self, s: f64) -> Self {
        self.task.duration = s;
        self
    }
    /// Start `x` of the operational frame, m (default 0.088).
    #[must_use]
    pub fn start_x(mut self, x: f64) -> Self {
        self.task.start_x = x;
        self
    }
    /// Wall position `y`, m (default 0.110).
    #[must_use]
    pub fn wall_y(mut self, y: f64) -> Self {
        self.task.wall_y = y;
        self
    }
    /// Transient left out of the wall-force metrics, s (default 2).
    #[must_use]
    pub fn transient(mut self, s: f64) -> Self {
        self.task.transient = s;
        self
    }
    /// The grasped object (default [`default_block`]).
    #[must_use]
    pub fn object(mut self, b: Block) -> Self {
        self.task.object = b;
        self
    }

    /// The validated task.
    ///
    /// # Errors
    /// See [`HybridTask::validate`].
    pub fn build(self) -> Result<HybridTask> {
        self.task.validate()?;
        Ok(self.task)
    }
}

//! The emulated hand: 2 to [`MAX_EMULATED_FINGERS`] planar two-joint fingers
//! ([`FingerParams`] each), their drives ([`MotorParams`], [`Gearhead`], [`AmplifierParams`],
//! [`EncoderParams`], alike for every joint), the contacts ([`ContactParams`]), friction
//! coefficients, controller settings and the two time steps, gathered in [`Hand`] and built
//! with [`HandBuilder`].

use super::contact::ContactParams;
use super::encoder::EncoderParams;
use super::finger::{FingerParams, MAX_EMULATED_FINGERS};
use super::motor::{AmplifierParams, Gearhead, MotorParams};
use super::sim_err;
use crate::error::Result;

/// Everything about the hand and its controller. [`Default`] is the seed's hardware
/// (2342-024CR motors, 66:1 gearheads, HEDM-5500B encoders, 24 V), a fingertip friction
/// coefficient of 0.5 (rubber on wood), a wall friction coefficient of 0.3 (wood on the wall),
/// a 1 ms control period and a 0.1 ms physics step, on three fingers (the seed's hand; 2 to
/// [`MAX_EMULATED_FINGERS`] with [`HandBuilder::fingers`]). Finger bases are placed for each
/// grasp unless given ([`HandBuilder::bases`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Hand {
    pub(crate) motor: MotorParams,
    pub(crate) gear: Gearhead,
    pub(crate) amplifier: AmplifierParams,
    pub(crate) encoder: EncoderParams,
    pub(crate) fingers: Vec<FingerParams>,
    pub(crate) contact: ContactParams,
    pub(crate) bases: Option<Vec<[f64; 2]>>,
    pub(crate) finger_friction: f64,
    pub(crate) wall_friction: f64,
    pub(crate) control_period: f64,
    pub(crate) physics_step: f64,
    pub(crate) damping_ratio: f64,
    pub(crate) cone_safety: f64,
    pub(crate) min_normal_force: f64,
    pub(crate) friction_feedforward: bool,
}

impl Default for Hand {
    fn default() -> Self {
        Hand {
            motor: MotorParams::default(),
            gear: Gearhead::default(),
            amplifier: AmplifierParams::default(),
            encoder: EncoderParams::default(),
            fingers: vec![FingerParams::default(); 3],
            contact: ContactParams::default(),
            bases: None,
            finger_friction: 0.5,
            wall_friction: 0.3,
            control_period: 1e-3,
            physics_step: 1e-4,
            damping_ratio: 0.7,
            cone_safety: 2.0,
            min_normal_force: 0.5,
            friction_feedforward: true,
        }
    }
}

/// Most physics steps per control period (`control_period / physics_step`); a finer
/// physics step is refused by [`Hand::validate`]. The default is 10.
pub const MAX_SUBSTEPS: usize = 1000;

impl Hand {
    /// A builder starting from [`Hand::default`].
    pub fn builder() -> HandBuilder {
        HandBuilder {
            hand: Hand::default(),
        }
    }
    /// Motor constants.
    pub fn motor(&self) -> &MotorParams {
        &self.motor
    }
    /// Gearhead.
    pub fn gear(&self) -> &Gearhead {
        &self.gear
    }
    /// Amplifier.
    pub fn amplifier(&self) -> &AmplifierParams {
        &self.amplifier
    }
    /// Encoders.
    pub fn encoder(&self) -> &EncoderParams {
        &self.encoder
    }
    /// The geometry of finger 1 (every finger's, unless set per finger with
    /// [`HandBuilder::finger_params`]). A built hand has at least two fingers.
    pub fn finger(&self) -> &FingerParams {
        &self.fingers[0]
    }
    /// The geometry of every finger, finger 1 first.
    pub fn fingers(&self) -> &[FingerParams] {
        &self.fingers
    }
    /// Number of fingers.
    pub fn finger_count(&self) -> usize {
        self.fingers.len()
    }
    /// Contact stiffness and damping.
    pub fn contact(&self) -> &ContactParams {
        &self.contact
    }
    /// Explicit finger bases (world frame, m, one per finger), if given.
    pub fn bases(&self) -> Option<&[[f64; 2]]> {
        self.bases.as_deref()
    }
    /// Fingertip-object friction coefficient.
    pub fn finger_friction(&self) -> f64 {
        self.finger_friction
    }
    /// Object-wall friction coefficient.
    pub fn wall_friction(&self) -> f64 {
        self.wall_friction
    }
    /// Control period, s.
    pub fn control_period(&self) -> f64 {
        self.control_period
    }
    /// Physics step, s.
    pub fn physics_step(&self) -> f64 {
        self.physics_step
    }
    /// Physics steps per control period.
    pub fn substeps(&self) -> usize {
        (self.control_period / self.physics_step).round() as usize
    }

    /// Checks every field (done by [`HandBuilder::build`] and by `simulate`).
    ///
    /// # Errors
    /// [`crate::GraspError::Simulation`] naming the field: a friction coefficient `<= 0`, a
    /// physics step that does not divide the control period, non-positive or non-finite
    /// constants, and so on.
    pub fn validate(&self) -> Result<()> {
        self.motor.validate()?;
        self.encoder.validate()?;
        let nf = self.fingers.len();
        if !(2..=MAX_EMULATED_FINGERS).contains(&nf) {
            return Err(sim_err!(
                "the emulated hand has 2 to MAX_EMULATED_FINGERS = {MAX_EMULATED_FINGERS} \
                 fingers, got fingers = {nf}"
            ));
        }
        for (i, f) in self.fingers.iter().enumerate() {
            f.validate().map_err(|e| match e {
                crate::GraspError::Simulation(m) if nf > 1 && i > 0 => {
                    crate::GraspError::Simulation(format!("finger {}: {m}", i + 1))
                }
                e => e,
            })?;
        }
        self.contact.validate()?;
        for (name, v) in [
            ("finger friction coefficient", self.finger_friction),
            ("wall friction coefficient", self.wall_friction),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(sim_err!("{name} must be > 0, got {v}"));
            }
        }
        let g = &self.gear;
        if !(g.ratio.is_finite() && g.ratio > 0.0) {
            return Err(sim_err!("gear ratio must be > 0, got {}", g.ratio));
        }
        if !(g.efficiency > 0.0 && g.efficiency <= 1.0) {
            return Err(sim_err!(
                "gear efficiency must be in (0, 1], got {}",
                g.efficiency
            ));
        }
        let a = &self.amplifier;
        for (name, v) in [
            ("amplifier supply voltage", a.supply_voltage),
            ("amplifier current limit", a.current_limit),
            ("amplifier integral time", a.integral_time),
            ("damping ratio", self.damping_ratio),
            ("cone safety factor", self.cone_safety),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(sim_err!("{name} must be finite and > 0, got {v}"));
            }
        }
        if self.cone_safety < 1.0 {
            return Err(sim_err!(
                "cone safety factor must be >= 1, got {}",
                self.cone_safety
            ));
        }
        if !(self.min_normal_force.is_finite() && self.min_normal_force >= 0.0) {
            return Err(sim_err!(
                "minimum normal force must be >= 0 N, got {}",
                self.min_normal_force
            ));
        }
        let (cp, ps) = (self.control_period, self.physics_step);
        if !(cp.is_finite() && cp > 0.0) {
            return Err(sim_err!("control period must be > 0 s, got {cp}"));
        }
        if !(ps.is_finite() && ps > 0.0) {
            return Err(sim_err!("physics step must be > 0 s, got {ps}"));
        }
        let ratio = cp / ps;
        let n = ratio.round();
        if n < 1.0 || (ratio - n).abs() > 1e-9 * n {
            return Err(sim_err!(
                "the physics step {ps} s does not divide the control period {cp} s (ratio \
                 {ratio}); choose a step of control_period / n"
            ));
        }
        if n > MAX_SUBSTEPS as f64 {
            return Err(sim_err!(
                "physics_step {ps} s gives {n} physics steps per control period of {cp} s, more \
                 than the limit MAX_SUBSTEPS = {MAX_SUBSTEPS}; choose a larger physics_step"
            ));
        }
        if let Some(b) = &self.bases {
            if b.len() != nf {
                return Err(sim_err!(
                    "bases must give one (x, y) point per finger: {nf} fingers, {} bases",
                    b.len()
                ));
            }
            if b.iter().flatten().any(|v| !v.is_finite()) {
                return Err(sim_err!("finger bases must be finite, got {b:?}"));
            }
        }
        Ok(())
    }
}

/// Builder of a [`Hand`].
#[derive(Debug, Clone)]
pub struct HandBuilder {
    hand: Hand,
}

impl HandBuilder {
    /// Motor constants (default 2342-024CR).
    #[must_use]
    pub fn motor(mut self, m: MotorParams) -> Self {
        self.hand.motor = m;
        self
    }
    /// Gearhead ratio and efficiency (default 66:1, 0.7).
    #[must_use]
    pub fn gear(mut self, ratio: f64, efficiency: f64) -> Self {
        self.hand.gear = Gearhead { ratio, efficiency };
        self
    }
    /// Amplifier (default 24 V, 1 A).
    #[must_use]
    pub fn amplifier(mut self, a: AmplifierParams) -> Self {
        self.hand.amplifier = a;
        self
    }
    /// Supply voltage, V (default 24).
    #[must_use]
    pub fn supply_voltage(mut self, v: f64) -> Self {
        self.hand.amplifier.supply_voltage = v;
        self
    }
    /// Current limit, A (default 1.0).
    #[must_use]
    pub fn current_limit(mut self, a: f64) -> Self {
        self.hand.amplifier.current_limit = a;
        self
    }
    /// Encoders (default 4000 edges/rev, 30 Hz velocity filter).
    #[must_use]
    pub fn encoder(mut self, e: EncoderParams) -> Self {
        self.hand.encoder = e;
        self
    }
    /// Number of fingers, 2 to [`MAX_EMULATED_FINGERS`] (default 3), each with finger 1's
    /// geometry. Checked by [`HandBuilder::build`].
    #[must_use]
    pub fn fingers(mut self, n: usize) -> Self {
        let f = self.hand.fingers.first().copied().unwrap_or_default();
        self.hand.fingers = vec![f; n];
        self
    }
    /// The geometry of every finger (default 0.07 m + 0.07 m links).
    #[must_use]
    pub fn finger(mut self, f: FingerParams) -> Self {
        self.hand.fingers.fill(f);
        self
    }
    /// One geometry per finger, finger 1 first; their number is the hand's finger count.
    #[must_use]
    pub fn finger_params(mut self, fingers: Vec<FingerParams>) -> Self {
        self.hand.fingers = fingers;
        self
    }
    /// Link lengths of every finger, m.
    #[must_use]
    pub fn link_lengths(mut self, l1: f64, l2: f64) -> Self {
        for f in &mut self.hand.fingers {
            f.link1 = l1;
            f.link2 = l2;
        }
        self
    }
    /// Contact stiffness and damping.
    #[must_use]
    pub fn contact(mut self, c: ContactParams) -> Self {
        self.hand.contact = c;
        self
    }
    /// Explicit finger bases, world frame, m, one per finger (default: placed for each
    /// grasp).
    #[must_use]
    pub fn bases(mut self, b: &[[f64; 2]]) -> Self {
        self.hand.bases = Some(b.to_vec());
        self
    }
    /// Fingertip-object friction coefficient (default 0.5).
    #[must_use]
    pub fn finger_friction(mut self, mu: f64) -> Self {
        self.hand.finger_friction = mu;
        self
    }
    /// Object-wall friction coefficient (default 0.3).
    #[must_use]
    pub fn wall_friction(mut self, mu: f64) -> Self {
        self.hand.wall_friction = mu;
        self
    }
    /// Control period, s (default 1e-3).
    #[must_use]
    pub fn control_period(mut self, s: f64) -> Self {
        self.hand.control_period = s;
        self
    }
    /// Physics step, s (default 1e-4); must divide the control period.
    #[must_use]
    pub fn physics_step(mut self, s: f64) -> Self {
        self.hand.physics_step = s;
        self
    }
    /// Damping ratio of the fingertip impedance (default 0.7).
    #[must_use]
    pub fn damping_ratio(mut self, z: f64) -> Self {
        self.hand.damping_ratio = z;
        self
    }
    /// Friction-cone safety factor for sizing internal forces (default 2).
    #[must_use]
    pub fn cone_safety(mut self, s: f64) -> Self {
        self.hand.cone_safety = s;
        self
    }
    /// Smallest planned fingertip normal force, N (default 0.5).
    #[must_use]
    pub fn min_normal_force(mut self, f: f64) -> Self {
        self.hand.min_normal_force = f;
        self
    }
    /// Whether the controller feeds forward the motors' friction at the desired joint rates
    /// (default true).
    #[must_use]
    pub fn friction_feedforward(mut self, on: bool) -> Self {
        self.hand.friction_feedforward = on;
        self
    }

    /// The validated hand.
    ///
    /// # Errors
    /// See [`Hand::validate`].
    pub fn build(self) -> Result<Hand> {
        self.hand.validate()?;
        Ok(self.hand)
    }
}

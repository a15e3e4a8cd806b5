//! The actuators: a DC motor ([`MotorParams`], with a standalone [`Motor`] for checks), its
//! planetary [`Gearhead`] and the voltage-limited current amplifier ([`AmplifierParams`]).
//!
//! The winding is an RL circuit with back-EMF, `L di/dt = V - R i - k_e w`. Its time constant
//! `L/R` (37 us for the 2342-024CR) is shorter than the 0.1 ms physics step, where explicit
//! Euler is unstable, so [`RlStep`] integrates it exactly over the step with `V` and the
//! back-EMF held constant (zero-order hold), and also returns the step-average current that
//! drives the rotor. The rotor is `J dw/dt = k_t i - b w - tau_c tanh(w / w_s) - tau_load`,
//! stepped semi-implicitly.

use super::sim_err;
use crate::error::Result;

/// Electrical and mechanical constants of a DC motor. [`Default`]: MicroMo DC-Micromotor
/// 2342-024CR (docs/model.md, section 7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorParams {
    /// Terminal resistance, ohm (7.1).
    pub resistance: f64,
    /// Rotor inductance, H (265e-6).
    pub inductance: f64,
    /// Torque constant, N m/A (0.0261).
    pub torque_constant: f64,
    /// Back-EMF constant, V s/rad (0.0261, i.e. 2.73 mV/rpm).
    pub back_emf_constant: f64,
    /// Rotor inertia, kg m^2 (5.8 g cm^2 = 5.8e-7).
    pub rotor_inertia: f64,
    /// Viscous friction, N m s/rad (5e-7; with the Coulomb term the no-load current is
    /// about 40 mA and the no-load speed about 8680 rpm at 24 V).
    pub viscous_friction: f64,
    /// Coulomb friction torque, N m (0.6e-3).
    pub coulomb_friction: f64,
    /// Speed below which Coulomb friction is smoothed, `tau_c tanh(w / w_s)`, rad/s (0.5).
    pub friction_speed: f64,
}

impl Default for MotorParams {
    fn default() -> Self {
        MotorParams {
            resistance: 7.1,
            inductance: 265e-6,
            torque_constant: 0.0261,
            back_emf_constant: 0.0261,
            rotor_inertia: 5.8e-7,
            viscous_friction: 5e-7,
            coulomb_friction: 0.6e-3,
            friction_speed: 0.5,
        }
    }
}

impl MotorParams {
    /// Electrical time constant `L / R`, s.
    pub fn electrical_time_constant(&self) -> f64 {
        self.inductance / self.resistance
    }

    /// Mechanical time constant `R J / (k_t k_e)`, s.
    pub fn mechanical_time_constant(&self) -> f64 {
        self.resistance * self.rotor_inertia / (self.torque_constant * self.back_emf_constant)
    }

    /// Stall current at `voltage`, `V / R`, A.
    pub fn stall_current(&self, voltage: f64) -> f64 {
        voltage / self.resistance
    }

    /// Steady free-running speed at `voltage` (rad/s, voltage > 0): the root of
    /// `k_t (V - k_e w) / R = b w + tau_c` (Coulomb friction saturated).
    pub fn no_load_speed(&self, voltage: f64) -> f64 {
        let r = self.resistance;
        (self.torque_constant * voltage / r - self.coulomb_friction)
            / (self.torque_constant * self.back_emf_constant / r + self.viscous_friction)
    }

    /// Friction torque at rotor speed `w`, N m.
    pub fn friction(&self, w: f64) -> f64 {
        self.viscous_friction * w + self.coulomb_friction * (w / self.friction_speed).tanh()
    }

    pub(crate) fn validate(&self) -> Result<()> {
        for (name, v, strict) in [
            ("resistance", self.resistance, true),
            ("inductance", self.inductance, true),
            ("torque_constant", self.torque_constant, true),
            ("back_emf_constant", self.back_emf_constant, true),
            ("rotor_inertia", self.rotor_inertia, true),
            ("friction_speed", self.friction_speed, true),
            ("viscous_friction", self.viscous_friction, false),
            ("coulomb_friction", self.coulomb_friction, false),
        ] {
            if !v.is_finite() || v < 0.0 || (strict && v == 0.0) {
                let want = if strict { "> 0" } else { ">= 0" };
                return Err(sim_err!("motor {name} must be finite and {want}, got {v}"));
            }
        }
        Ok(())
    }
}

/// A planetary gearhead between motor and joint: joint angle = motor angle / `ratio`; the
/// joint receives `efficiency * ratio` times the rotor's net torque. [`Default`]: Faulhaber
/// 23/1, 66:1, 70 %.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gearhead {
    /// Reduction ratio (66).
    pub ratio: f64,
    /// Efficiency in (0, 1] (0.7).
    pub efficiency: f64,
}

impl Default for Gearhead {
    fn default() -> Self {
        Gearhead {
            ratio: 66.0,
            efficiency: 0.7,
        }
    }
}

/// The current amplifier: a PI current loop at the physics step, deadbeat on the nominal
/// `R` and `L`, output limited to `+-supply_voltage`, command limited to `+-current_limit`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AmplifierParams {
    /// Supply (output voltage limit), V (24).
    pub supply_voltage: f64,
    /// Current command limit, A (1.0, below the 3.4 A stall current).
    pub current_limit: f64,
    /// Integral time of the current loop (removes the back-EMF error), s (1e-3).
    pub integral_time: f64,
}

impl Default for AmplifierParams {
    fn default() -> Self {
        AmplifierParams {
            supply_voltage: 24.0,
            current_limit: 1.0,
            integral_time: 1e-3,
        }
    }
}

/// The exact one-step solution of the winding's RL circuit for a fixed step `dt`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RlStep {
    /// `exp(-dt R / L)`.
    pub decay: f64,
    /// Step-average of the decaying part: `(1 - decay) L / (R dt)`.
    pub average: f64,
    resistance: f64,
}

impl RlStep {
    /// Precomputes the step for `params` and `dt` seconds.
    pub fn new(params: &MotorParams, dt: f64) -> RlStep {
        let x = dt * params.resistance / params.inductance;
        let decay = (-x).exp();
        RlStep {
            decay,
            average: -(-x).exp_m1() / x,
            resistance: params.resistance,
        }
    }

    /// Advances current `i` over one step with terminal voltage `v` and back-EMF `emf` held:
    /// returns `(i at the end of the step, mean current over the step)`.
    #[inline]
    pub fn advance(&self, i: f64, v: f64, emf: f64) -> (f64, f64) {
        let i_inf = (v - emf) / self.resistance;
        let d = i - i_inf;
        (i_inf + d * self.decay, i_inf + d * self.average)
    }
}

/// One motor on its own, with a load torque on its shaft: for checking the motor model
/// (free speed, stall current, electrical time constant).
#[derive(Debug, Clone, PartialEq)]
pub struct Motor {
    params: MotorParams,
    rl: RlStep,
    dt: f64,
    current: f64,
    speed: f64,
    angle: f64,
}

impl Motor {
    /// A motor at rest with zero current, stepped every `dt` seconds.
    ///
    /// # Errors
    /// [`crate::GraspError::Simulation`] for bad parameters or `dt <= 0`.
    pub fn new(params: MotorParams, dt: f64) -> Result<Motor> {
        params.validate()?;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(sim_err!("motor time step must be > 0 s, got {dt}"));
        }
        Ok(Motor {
            params,
            rl: RlStep::new(&params, dt),
            dt,
            current: 0.0,
            speed: 0.0,
            angle: 0.0,
        })
    }

    /// One step with terminal `voltage` (V) and `load` torque (N m) opposing the rotor.
    pub fn step(&mut self, voltage: f64, load: f64) {
        let p = &self.params;
        let (i_next, i_mean) =
            self.rl
                .advance(self.current, voltage, p.back_emf_constant * self.speed);
        let torque = p.torque_constant * i_mean - p.friction(self.speed) - load;
        self.speed += self.dt * torque / p.rotor_inertia;
        self.angle += self.dt * self.speed;
        self.current = i_next;
    }

    /// One step with the rotor held at rest (locked-rotor test).
    pub fn step_locked(&mut self, voltage: f64) {
        self.speed = 0.0;
        self.current = self.rl.advance(self.current, voltage, 0.0).0;
    }

    /// Winding current, A.
    pub fn current(&self) -> f64 {
        self.current
    }
    /// Rotor speed, rad/s.
    pub fn speed(&self) -> f64 {
        self.speed
    }
    /// Rotor angle, rad.
    pub fn angle(&self) -> f64 {
        self.angle
    }
}

//! The incremental encoders (HEDM-5500B): quantization of the motor angle and the filtered
//! finite-difference velocity the controller works with.
//!
//! The encoder counts edges of the motor shaft, `count = floor(theta_m / step)` with
//! `step = 2 pi / edges_per_rev`, the motor angle measured from the homing position
//! (joint angle 0). The controller sees only counts: it reads the joint angle as the centre of
//! the count's interval and its rate as a first-order low-pass filtered difference of those
//! readings over one control period.

use super::sim_err;
use crate::error::Result;

/// Encoder and velocity-estimate parameters. [`Default`]: 4000 edges per revolution
/// (1000 counts, quadrature), 30 Hz velocity filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EncoderParams {
    /// Edges per motor revolution (4000).
    pub edges_per_rev: u32,
    /// Cut-off of the first-order velocity filter, Hz (30).
    pub velocity_cutoff: f64,
}

impl Default for EncoderParams {
    fn default() -> Self {
        EncoderParams {
            edges_per_rev: 4000,
            velocity_cutoff: 30.0,
        }
    }
}

impl EncoderParams {
    /// Motor angle of one edge, rad.
    pub fn step(&self) -> f64 {
        std::f64::consts::TAU / f64::from(self.edges_per_rev)
    }

    /// The count of a motor angle (rad).
    #[inline]
    pub fn count(&self, motor_angle: f64) -> i64 {
        // Saturating float-to-int conversion; the stability check stops runaway states long
        // before this could saturate.
        (motor_angle / self.step()).floor() as i64
    }

    /// The motor angle the controller reads for a count: the centre of its interval, rad.
    #[inline]
    pub fn angle(&self, count: i64) -> f64 {
        (count as f64 + 0.5) * self.step()
    }

    pub(crate) fn validate(&self) -> Result<()> {
        if self.edges_per_rev == 0 {
            return Err(sim_err!("encoder edges per revolution must be >= 1"));
        }
        if !(self.velocity_cutoff.is_finite() && self.velocity_cutoff > 0.0) {
            return Err(sim_err!(
                "velocity filter cut-off must be finite and > 0 Hz, got {}",
                self.velocity_cutoff
            ));
        }
        Ok(())
    }
}

/// Filtered-difference velocity estimator of one angle, sampled every `period` seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocityFilter {
    alpha: f64,
    inv_period: f64,
    last: f64,
    value: f64,
}

impl VelocityFilter {
    /// A filter with cut-off `cutoff_hz`, starting at rest at angle `angle`.
    pub fn new(cutoff_hz: f64, period: f64, angle: f64) -> VelocityFilter {
        VelocityFilter {
            alpha: -(-std::f64::consts::TAU * cutoff_hz * period).exp_m1(),
            inv_period: 1.0 / period,
            last: angle,
            value: 0.0,
        }
    }

    /// Feeds the next angle reading, returns the velocity estimate.
    #[inline]
    pub fn update(&mut self, angle: f64) -> f64 {
        let raw = (angle - self.last) * self.inv_period;
        self.last = angle;
        self.value += self.alpha * (raw - self.value);
        self.value
    }
}

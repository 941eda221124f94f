//! Encoder counts ↔ joint angle for the arm (thesis §10.2.3).
//!
//! Each arm motor carries an optical incremental encoder of 5000 pulses per revolution on the
//! motor shaft, read through its A and B channels by an interrupt routine on the MCU (§10.2.3).
//! The MCU reports a signed running count per joint ([`super::arm_messages::EncoderCounts`]).
//!
//! ```text
//! q = sign · 2π · (counts − zero_counts) / (counts_per_rev · gear_ratio)
//! ```
//!
//! - `counts_per_rev`: counts per *motor* revolution as the firmware counts them: 5000 when it
//!   counts one edge of channel A per pulse ([`THESIS_COUNTS_PER_REV`]), 20000 with full
//!   ×4 quadrature decoding.
//! - `gear_ratio`: motor revolutions per joint revolution (> 0).
//! - `sign`: +1 or −1, to match the URDF joint axis.
//! - `zero_counts`: the count at q = 0 (the homing position).

use std::f64::consts::TAU;

/// Counts per motor revolution of the thesis' encoders (§10.2.3: 5000 pulses per revolution).
pub const THESIS_COUNTS_PER_REV: f64 = 5000.0;

/// Errors of [`JointEncoder::new`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum JointEncoderError {
    #[error("encoder counts per revolution must be finite and positive, got {0}")]
    CountsPerRev(f64),
    #[error(
        "gear ratio (motor revolutions per joint revolution) must be finite and positive, got {0}"
    )]
    GearRatio(f64),
}

/// The scale between one joint's encoder counts and its angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointEncoder {
    counts_per_rev: f64,
    gear_ratio: f64,
    sign: f64,
    zero_counts: i64,
}

impl JointEncoder {
    /// `counts_per_rev` and `gear_ratio` as in the module doc; `reversed` flips the sign.
    pub fn new(
        counts_per_rev: f64,
        gear_ratio: f64,
        reversed: bool,
    ) -> Result<Self, JointEncoderError> {
        if !(counts_per_rev.is_finite() && counts_per_rev > 0.0) {
            return Err(JointEncoderError::CountsPerRev(counts_per_rev));
        }
        if !(gear_ratio.is_finite() && gear_ratio > 0.0) {
            return Err(JointEncoderError::GearRatio(gear_ratio));
        }
        Ok(JointEncoder {
            counts_per_rev,
            gear_ratio,
            sign: if reversed { -1.0 } else { 1.0 },
            zero_counts: 0,
        })
    }

    /// The thesis' 5000-count encoders behind a gearbox of `gear_ratio`.
    pub fn thesis(gear_ratio: f64) -> Result<Self, JointEncoderError> {
        JointEncoder::new(THESIS_COUNTS_PER_REV, gear_ratio, false)
    }

    /// The same scale with q = 0 at `zero_counts`.
    pub fn with_zero(self, zero_counts: i64) -> Self {
        JointEncoder {
            zero_counts,
            ..self
        }
    }

    /// Radians per count.
    pub fn radians_per_count(&self) -> f64 {
        self.sign * TAU / (self.counts_per_rev * self.gear_ratio)
    }

    /// The joint angle in rad of an encoder count.
    pub fn radians(&self, counts: i32) -> f64 {
        (i64::from(counts) - self.zero_counts) as f64 * self.radians_per_count()
    }

    /// The encoder count nearest to a joint angle (for the emulator), saturating at the i32
    /// range; NaN gives the zero count.
    pub fn counts(&self, radians: f64) -> i32 {
        let counts = (radians / self.radians_per_count()).round() + self.zero_counts as f64;
        if counts.is_nan() {
            return self
                .zero_counts
                .clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32;
        }
        counts.clamp(f64::from(i32::MIN), f64::from(i32::MAX)) as i32
    }
}

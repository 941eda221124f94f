//! The outer-loop lateral position PD of §11.2: Scenarios I and IV leave x and y uncontrolled
//! (the under-actuation), so "an outer-loop proportional-derivative controller is implemented
//! ... to stabilize the UAV lateral position. The outputs of this controller are the reference
//! commands for the roll and pitch angles in the model-based controllers."
//!
//! The desired horizontal acceleration `a = kp·(p_d − p) + kd·(ṗ_d − ṗ)` (in I) is produced by
//! tilting the thrust: with `R = Rz(ψ)·Ry(Θ)·Rx(Φ)` the thrust direction R·ẑ gives, for small
//! angles, `a_x = g·(Θ·cos ψ + Φ·sin ψ)`, `a_y = g·(Θ·sin ψ − Φ·cos ψ)`, so
//!
//! ```text
//! Θ_ref = (a_x·cos ψ + a_y·sin ψ)/g,     Φ_ref = (a_x·sin ψ − a_y·cos ψ)/g
//! ```
//!
//! with the tilt (Φ, Θ) scaled down to `max_tilt` when larger. The thesis gives no gains; the
//! defaults are chosen: kp = 2 s⁻², kd = 2.5 s⁻¹ (ω_n = 1.4 rad/s, ζ = 0.88, an order of
//! magnitude slower than the attitude loops of Table 11.3, Λ_E ≈ 10–13 s⁻¹), max tilt 0.25 rad.
//! The references' rates and accelerations are left zero (set-points for the inner loop).

use crate::control::{Desired, Measured};
use crate::error::SimError;
use aerovdc_model::{rotation_zyx, GRAVITY};
use nalgebra::Vector3;
#[cfg(not(feature = "std"))]
use num_traits::Float;

/// Gains of the lateral PD.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LateralPdGains {
    /// (s⁻²).
    pub kp: f64,
    /// (s⁻¹).
    pub kd: f64,
    /// Largest commanded tilt √(Φ² + Θ²) (rad).
    pub max_tilt: f64,
}

impl Default for LateralPdGains {
    fn default() -> Self {
        LateralPdGains {
            kp: 2.0,
            kd: 2.5,
            max_tilt: 0.25,
        }
    }
}

/// `(roll_ref, pitch_ref)` from the desired and measured horizontal position and velocity
/// (in I) at yaw `yaw`.
pub fn lateral_pd(
    desired_xy: [f64; 2],
    desired_vxy: [f64; 2],
    measured_xy: [f64; 2],
    measured_vxy: [f64; 2],
    yaw: f64,
    gains: &LateralPdGains,
) -> Result<(f64, f64), SimError> {
    let all = desired_xy
        .iter()
        .chain(&desired_vxy)
        .chain(&measured_xy)
        .chain(&measured_vxy)
        .chain([&yaw, &gains.kp, &gains.kd, &gains.max_tilt]);
    if !all.into_iter().all(|x| x.is_finite()) {
        return Err(SimError::NonFinite("lateral PD input"));
    }
    let ax =
        gains.kp * (desired_xy[0] - measured_xy[0]) + gains.kd * (desired_vxy[0] - measured_vxy[0]);
    let ay =
        gains.kp * (desired_xy[1] - measured_xy[1]) + gains.kd * (desired_vxy[1] - measured_vxy[1]);
    let (s, c) = yaw.sin_cos();
    let mut pitch = (ax * c + ay * s) / GRAVITY;
    let mut roll = (ax * s - ay * c) / GRAVITY;
    let tilt = roll.hypot(pitch);
    let max = gains.max_tilt.abs();
    if tilt > max {
        roll *= max / tilt;
        pitch *= max / tilt;
    }
    Ok((roll, pitch))
}

/// Applies [`lateral_pd`] to a desired trajectory and a measurement: overwrites the roll and
/// pitch references of `desired` (value; rate and acceleration zero). The measured velocity is
/// `ᴵṖ = R·v_B0`.
pub fn apply_lateral_pd(
    desired: &mut Desired,
    measured: &Measured,
    gains: &LateralPdGains,
) -> Result<(), SimError> {
    let e = measured.euler;
    let v = rotation_zyx(e[0], e[1], e[2])
        * Vector3::new(
            measured.velocity[0],
            measured.velocity[1],
            measured.velocity[2],
        );
    let p = &desired.base_position;
    let (roll, pitch) = lateral_pd(
        [p.value[0], p.value[1]],
        [p.rate[0], p.rate[1]],
        [measured.position[0], measured.position[1]],
        [v.x, v.y],
        e[2],
        gains,
    )?;
    let eu = &mut desired.base_euler;
    eu.value[0] = roll;
    eu.value[1] = pitch;
    for k in 0..2 {
        eu.rate[k] = 0.0;
        eu.accel[k] = 0.0;
    }
    Ok(())
}

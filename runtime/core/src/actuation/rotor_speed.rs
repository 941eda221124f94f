//! Thrust ↔ rotor speed: `F = kT·q̇²` (3.28), (A.5), with kT = kT·ρ·D⁴ of the model.
//!
//! Rotors are unidirectional: a rotor spins in its own sense ([`SpinDirection`]) and its thrust
//! is never negative, so a non-positive thrust maps to speed 0.

use aerovdc_model::Model;
use aerovdc_model::SpinDirection;
#[cfg(not(feature = "std"))]
use num_traits::Float;
use thiserror::Error;

/// Why a thrust or speed could not be converted.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum RotorSpeedError {
    #[error("{what} = {value} is not finite")]
    NonFinite { what: &'static str, value: f64 },
    #[error("thrust coefficient kT = {0} must be finite and > 0")]
    BadThrustCoefficient(f64),
    #[error("{thrusts} thrusts and {speeds} speed slots for a model with {rotors} rotors")]
    LengthMismatch {
        rotors: usize,
        thrusts: usize,
        speeds: usize,
    },
}

fn check_k_thrust(k_thrust: f64) -> Result<(), RotorSpeedError> {
    if k_thrust.is_finite() && k_thrust > 0.0 {
        Ok(())
    } else {
        Err(RotorSpeedError::BadThrustCoefficient(k_thrust))
    }
}

/// The signed rotor speed q̇_p = s·√(F/kT) (rad/s) giving thrust F (N), inverting (A.5); s is
/// the spin sign (ccw +1). F ≤ 0 gives 0.
pub fn rotor_speed(
    thrust: f64,
    k_thrust: f64,
    direction: SpinDirection,
) -> Result<f64, RotorSpeedError> {
    if !thrust.is_finite() {
        return Err(RotorSpeedError::NonFinite {
            what: "thrust",
            value: thrust,
        });
    }
    check_k_thrust(k_thrust)?;
    Ok(direction.sign() * (thrust.max(0.0) / k_thrust).sqrt())
}

/// The thrust F = kT·q̇² (N) of a rotor at speed q̇_p (rad/s), either sign (A.5).
pub fn rotor_thrust(speed: f64, k_thrust: f64) -> Result<f64, RotorSpeedError> {
    if !speed.is_finite() {
        return Err(RotorSpeedError::NonFinite {
            what: "rotor speed",
            value: speed,
        });
    }
    check_k_thrust(k_thrust)?;
    Ok(k_thrust * speed * speed)
}

/// [`rotor_speed`] for every rotor of `model`, into `speeds` (no allocation).
pub fn rotor_speeds(
    model: &Model,
    thrusts: &[f64],
    speeds: &mut [f64],
) -> Result<(), RotorSpeedError> {
    let m = model.n_rotors();
    if thrusts.len() != m || speeds.len() != m {
        return Err(RotorSpeedError::LengthMismatch {
            rotors: m,
            thrusts: thrusts.len(),
            speeds: speeds.len(),
        });
    }
    for ((rotor, &thrust), speed) in model.rotors.iter().zip(thrusts).zip(speeds.iter_mut()) {
        *speed = rotor_speed(thrust, rotor.k_thrust, rotor.direction)?;
    }
    Ok(())
}

//! From the controller's base wrench to ESC pulses (thesis §11.2).
//!
//! - [`allocation`]: the required base wrench F_B0 = [0, 0, F_z, M_x, M_y, M_z] of (6.19) to
//!   rotor thrusts, with thrust limits, PX4-style sequential desaturation and coupled rotor
//!   groups (§11.2: "a pair of propellers are coupled together treating the UAV as a standard
//!   quad-copter").
//! - [`mod@rotor_speed`]: thrust ↔ rotor speed, `F = kT·q̇²` (3.28), (A.5).
//! - [`thrust_pwm`]: the thrust → PWM map (11.1)/(A.13), its inverse, the ESC range and the
//!   battery-voltage compensation suggested in §11.2.2.
//! - [`speed_loop`]: a rotor-speed loop for base-wrench controllers and the model-based
//!   rotor-speed estimate for ESC links that carry no speed.
//!
//! The least-squares identification of (11.1) from measured samples is in `aerovdc-flight`
//! (`thrust_fit`).
//!
//! Everything called per control cycle is allocation-free: matrices are precomputed at
//! construction into fixed-capacity arrays of [`MAX_ROTORS`] entries.

pub mod allocation;
pub mod rotor_speed;
pub mod speed_loop;
pub mod thrust_pwm;

pub use crate::control::MAX_ROTORS;
pub use allocation::{
    Allocation, AllocationError, Allocator, AllocatorConfig, Saturation, ThrustLimits,
};
pub use rotor_speed::{rotor_speed, rotor_speeds, rotor_thrust, RotorSpeedError};
pub use speed_loop::{speed_loop_torque, spin_inertias, SpeedObserver, SPEED_LOOP_TIME};
pub use thrust_pwm::{BatteryCompensation, EscRange, PwmClamp, PwmCommand, PwmMapError, ThrustPwm};

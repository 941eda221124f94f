//! The controllers of aerovdc and what they need each cycle, written against the generated
//! kernels through typed interfaces (thesis Ch. 4–8, §11.1.2, §11.2).
//!
//! - [`control`]: the controller interface — [`control::Desired`], [`control::Measured`],
//!   [`control::Command`] and trait [`control::Controller`] (fixed capacity, no heap);
//! - [`vdc`]: the eight VDC controllers (Scenarios I–IV, lumped (Ch. 6–7) or with rotor
//!   dynamics (Ch. 8)), adaptation (4.3) with projection, their configuration;
//! - [`pid`]: the per-DOF PID baseline of §11.1.2;
//! - [`reach`]: whether Scenario IV can fly a mission's tilts within the arm's reach;
//! - [`actuation`]: allocation, thrust ↔ speed, the thrust → PWM map (11.1), the speed loop;
//! - [`motor`]: the dc motor and ESC model (A.8)–(A.13);
//! - [`trajectory`], [`missions`], [`generic_mission`], [`lateral`]: quintic schedules, the
//!   thesis missions and the generic one for any robot, the outer lateral PD of §11.2;
//! - [`takeoff_landing`]: the ground phases of a mission that starts and ends on the ground;
//! - [`land_detector`]: touchdown detection in stages after PX4's multicopter land detector;
//! - [`filter`]: low-pass filters and differentiation (§10.3);
//! - [`euler`]: Euler-angle kinematics (3.15)–(3.16).
//!
//! `#![no_std]` without the `std` feature (on by default): everything allocates only at
//! construction, and math comes from libm.

#![cfg_attr(not(feature = "std"), no_std)]

extern crate alloc;

pub mod actuation;
pub mod control;
pub mod ee_kinematics;
pub mod error;
pub mod euler;
pub mod filter;
pub mod generic_mission;
pub mod land_detector;
pub mod lateral;
pub mod mission_file;
pub mod missions;
pub mod motor;
pub mod pid;
pub mod reach;
pub mod takeoff_landing;
pub mod trajectory;
pub mod vdc;

pub use error::SimError;

/// What every module of this crate uses from `alloc` (and, without `std`, the float methods
/// of libm through `num_traits::Float`).
#[allow(unused_imports)]
pub(crate) mod prelude {
    pub use alloc::borrow::ToOwned;
    pub use alloc::boxed::Box;
    pub use alloc::string::{String, ToString};
    pub use alloc::vec;
    pub use alloc::vec::Vec;
    pub use alloc::{format, sync::Arc};
    #[cfg(not(feature = "std"))]
    pub use num_traits::Float;
}

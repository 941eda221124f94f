//! The robot model of aerovdc and its URDF front-end.
//!
//! - The [`Model`]: base B0, arm B1..Bn, end-effector B(n+1), rotors P1..Pm (thesis §3.1), with
//!   poses, inertias (θ of (3.22)) and the rotor aerodynamics of (3.28). Without the `urdf`
//!   feature these types are `no_std` (with `alloc`), so the controllers of `aerovdc-core` can
//!   be built from a model on a target without an operating system.
//! - [`urdf`] (feature `urdf`, on by default): file → validated [`Model`], with errors naming
//!   the file and the link or joint (conventions, "URDF input").

#![cfg_attr(not(feature = "std"), no_std)]

extern crate alloc;

mod model;
#[cfg(feature = "urdf")]
pub mod urdf;

pub use model::*;
#[cfg(feature = "urdf")]
pub use urdf::{load_model, parse_model, UrdfError, UrdfErrorKind};
